//! How one cell's label and chaotic transient vary with the initial state: classifies frame 1 at
//! one operating point from rest and from rest with the frame displaced by `j * 1e-9` m
//! (`j = 1..=K` and `-1..=-K`), and prints per run the mode, period, touchdowns, the reported
//! transient, periods run and the figures, then the spread of the transients on stderr. A
//! transient's length is exponentially sensitive to the initial state, so a test pins its
//! distribution and the settled attractor, not one run's length.
//!
//! `cargo run --release -p compactor-tools --bin spread -- [f_hz] [m_a_kg] [k_e] [K]`
//! (default 62 Hz, 400 kg, Table 1's soil, K 8); `HORIZON=n` sets `chaos_horizon_periods`.

use compactor_core::map::{AxisParam, CellBuilder, StandardBuilder};
use compactor_core::model::idx;
use compactor_core::modes::{classify_run, ClassifyOptions};
use compactor_core::ode::Tolerances;
use compactor_core::simulate::Simulation;
use compactor_core::Scenario;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut num = |d: f64| args.next().map_or(d, |a| a.parse().expect("a number"));
    let (f_hz, m_a_kg, k_e, k) = (num(62.0), num(400.0), num(f64::NAN), num(8.0) as i64);
    let mut p = Scenario::bundled("frame1").expect("bundled").params;
    p.exciter.freq_hz = f_hz;
    p.load.added_mass_kg = m_a_kg;
    if k_e.is_finite() {
        // The soil scaled as the first map's soil axis scales it.
        let b = StandardBuilder {
            base: p,
            params: vec![AxisParam::SoilStiffness],
        };
        p = b.params(&[k_e]).expect("the soil stiffness");
    }
    let mut opts = ClassifyOptions::default();
    if let Ok(h) = std::env::var("HORIZON") {
        opts.chaos_horizon_periods = h.parse().expect("HORIZON");
    }
    println!("j,mode,period,touchdowns,transient,periods_run,peak_force_n,plate_p2p_m,soil_power_w,multiplier");
    let mut transients = Vec::new();
    for j in std::iter::once(0).chain((1..=k).flat_map(|j| [j, -j])) {
        let mut sim = Simulation::new(&p, Tolerances::default()).expect("sim");
        let (mut y, phase) = sim.raw_state();
        y[idx::Z2] += j as f64 * 1e-9;
        sim.set_state(y, phase).expect("state");
        let c = classify_run(&mut sim, &opts).expect("classifies");
        println!(
            "{j},{},{:?},{:?},{:?},{},{:.9e},{:.9e},{:.9e},{:?}",
            c.mode.name(),
            c.period,
            c.touchdowns,
            c.chaotic_transient_periods,
            c.periods_run,
            c.peak_force_n,
            c.plate_p2p_m,
            c.soil_power_w,
            c.multiplier_modulus
        );
        transients.extend(c.chaotic_transient_periods);
    }
    transients.sort_unstable();
    eprintln!(
        "{} of {} settled; transients {transients:?}",
        transients.len(),
        2 * k + 1
    );
}
