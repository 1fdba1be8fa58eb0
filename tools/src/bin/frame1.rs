//! Runs bundled frame 1 at a given static load and prints counts and the last periods.
//!
//! `cargo run --release -p compactor-tools --bin frame1 -- 250 [frame1 [bare]]`

use compactor_core::ode::Tolerances;
use compactor_core::simulate::{EventLog, PeriodStats, Simulation};
use compactor_core::Scenario;

fn main() {
    let m_a: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(250.0);
    let scenario = std::env::args().nth(2).unwrap_or_else(|| "frame1".into());
    let s = Scenario::bundled_with_overrides(&scenario, &[format!("m_a={m_a}")]).expect("bundled");
    let mut sim = Simulation::new(&s.params, Tolerances::default()).expect("valid");
    if std::env::args().nth(3).as_deref() == Some("bare") {
        // For profiling: the run alone, no observers.
        sim.run_periods(200, &mut ()).expect("run");
        println!("{:?}", sim.counts());
        return;
    }
    let mut obs = (PeriodStats::default(), EventLog::default());
    let t0 = std::time::Instant::now();
    sim.run_periods(200, &mut obs).expect("run");
    let dt = t0.elapsed();
    println!("{:?} in {:?}", sim.counts(), dt);
    for p in &obs.0.periods()[194..] {
        println!(
            "k={} peak={:.0} N min={:.0} contact={:.5} s flight={:.5} s td={} dzp={:.3e} m W={:.2} J plate_p2p={:.3e} frame_p2p={:.3e}",
            p.index, p.peak_force_n, p.min_force_n, p.contact_time_s, p.flight_time_s, p.touchdowns,
            p.plastic_settlement_m, p.soil_energy_j, p.plate_p2p_m, p.frame_p2p_m
        );
    }
    for e in obs.1.events.iter().rev().take(6).rev() {
        println!(
            "{:.9} {:?} {:.3} -> {:.3}",
            e.t_s, e.kind, e.force_before_n, e.force_after_n
        );
    }
}
