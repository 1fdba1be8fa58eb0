//! Step counts and event times of a 200-period frame-1 run against the tolerances.
//!
//! `cargo run --release -p compactor-tools --bin tolsweep`

use compactor_core::ode::Tolerances;
use compactor_core::simulate::{EventLog, Simulation};
use compactor_core::Scenario;

fn main() {
    let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()]).expect("bundled");
    let reference = {
        let tol = Tolerances {
            rtol: 1e-12,
            atol: 1e-12,
            ..Default::default()
        };
        let mut sim = Simulation::new(&s.params, tol).expect("valid");
        let mut log = EventLog::default();
        sim.run_periods(50, &mut log).expect("run");
        log.events
    };
    for (rtol, atol) in [
        (1e-8, 1e-8),
        (1e-8, 1e-7),
        (1e-8, 1e-6),
        (1e-8, 1e-5),
        (1e-9, 1e-7),
        (1e-10, 1e-8),
        (1e-11, 1e-11),
    ] {
        let tol = Tolerances {
            rtol,
            atol,
            ..Default::default()
        };
        let mut sim = Simulation::new(&s.params, tol).expect("valid");
        let mut log = EventLog::default();
        let t0 = std::time::Instant::now();
        sim.run_periods(50, &mut log).expect("run");
        let max_dt = log
            .events
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a.t_s - b.t_s).abs())
            .fold(0.0, f64::max);
        let mut sim2 = Simulation::new(&s.params, tol).expect("valid");
        sim2.run_periods(200, &mut ()).expect("run");
        println!("rtol {rtol:e} atol {atol:e}: 200p steps {} rhs {} rej {} ({:?} for 50p) | 50p max |dt_event| vs 1e-12 ref = {max_dt:.2e} s (n={} vs {})",
            sim2.counts().steps, sim2.counts().rhs_evals, sim2.counts().rejected_steps, t0.elapsed(), log.events.len(), reference.len());
    }
}
