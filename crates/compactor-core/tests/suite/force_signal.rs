//! The force-signal classifier (for measured recordings) against the live classifier: a
//! simulated soil force alone must give the same period and touchdowns.

use compactor_core::modes::{classify_force_signal, classify_run, ClassifyOptions, Mode};
use compactor_core::ode::Tolerances;
use compactor_core::simulate::{Recorder, Simulation};
use compactor_core::Scenario;

fn live_and_signal(
    name: &str,
    m_a: f64,
) -> (
    Mode,
    Option<u32>,
    Option<u32>,
    Mode,
    Option<u32>,
    Option<u32>,
) {
    let s = Scenario::bundled_with_overrides(name, &[format!("m_a={m_a}")]).unwrap();
    let mut sim = Simulation::new(&s.params, Tolerances::default()).unwrap();
    let live = classify_run(&mut sim, &ClassifyOptions::default()).expect("the run classifies");
    // Record 40 more periods of F_b from where the classification stopped (a period boundary).
    let t0 = sim.t_s();
    let period = sim.period_s();
    let mut rec = Recorder::from_time(period / 200.0, t0);
    sim.run_periods(40, &mut rec).unwrap();
    let series = rec.to_series();
    let sig = classify_force_signal(
        series.time_s(),
        series.values("F_b").unwrap(),
        t0,
        period,
        1.0,
        1e-4,
        32,
    );
    // The classifier cuts periods at the quietest exciter phase: one part-period is lost.
    assert!(sig.periods >= 39, "{}", sig.periods);
    (
        live.mode,
        live.period,
        live.touchdowns,
        sig.mode,
        sig.period,
        sig.touchdowns,
    )
}

#[test]
fn periodic_loss_of_contact_from_force_alone() {
    let (m, p, td, sm, sp, std) = live_and_signal("frame3", 1000.0);
    assert_eq!((m, p, td), (Mode::PeriodicLossOfContact, Some(1), Some(1)));
    assert_eq!((sm, sp, std), (m, p, td));
}

#[test]
fn double_jump_from_force_alone() {
    let (m, p, td, sm, sp, std) = live_and_signal("frame1", 300.0);
    assert_eq!((m, p, td), (Mode::DoubleJump, Some(2), Some(1)));
    assert_eq!((sm, sp, std), (m, p, td));
}

#[test]
fn continuous_contact_from_force_alone() {
    let (m, p, _, sm, sp, std) = live_and_signal("frame3", 3000.0);
    assert_eq!((m, p), (Mode::ContinuousContact, Some(1)));
    assert_eq!((sm, sp, std), (m, p, Some(0)));
}
