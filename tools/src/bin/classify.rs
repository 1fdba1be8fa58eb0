//! Classifies a bundled scenario over a list of static loads.
//!
//! `cargo run --release -p compactor-tools --bin classify -- frame1 0 250 500 1000`

use compactor_core::modes::{classify, ClassifyOptions};
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "frame1".into());
    let extra: Vec<String> = std::env::var("SET")
        .map(|s| s.split(',').map(String::from).collect())
        .unwrap_or_default();
    for m_a in args {
        let mut ov = extra.clone();
        ov.push(format!("m_a={m_a}"));
        let s = Scenario::bundled_with_overrides(&name, &ov).expect("scenario");
        let t0 = std::time::Instant::now();
        let c = classify(
            &s.params,
            Tolerances::default(),
            &ClassifyOptions::default(),
        )
        .unwrap_or_else(compactor_core::modes::SteadyState::from);
        println!(
            "{name} f={} m_a={m_a:>6}: {:<26} p={:?} td={:?} peak={:.0} meanpk={:.0} contact={:.3} lyap={:?} periods={} steps={} {:?} chaotic_transient={:?} {:.1} ms {}",
            s.params.exciter.freq_hz, c.mode.name(), c.period, c.touchdowns, c.peak_force_n, c.mean_peak_force_n,
            c.contact_fraction, c.lyapunov_per_s, c.periods_run, c.steps, c.stop, c.chaotic_transient_periods,
            t0.elapsed().as_secs_f64() * 1e3, c.note.as_deref().unwrap_or("")
        );
    }
}
