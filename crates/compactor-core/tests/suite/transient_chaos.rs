//! Transient chaos: a cell's label is its attractor. A run that is chaotic for a while and then
//! settles onto a stable orbit before the horizon (`chaos_horizon_periods`) is labelled by the
//! orbit, with the chaotic transient's length; a run still chaotic at the horizon stays chaotic.

use compactor_core::map::{AxisParam, CellBuilder, StandardBuilder};
use compactor_core::modes::{classify, ClassifyOptions, Decision, Mode, SteadyState};
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

/// Frame 1 at frequency `f_hz`, added mass `m_a_kg` and soil stiffness `k_e` (with `k_p` and
/// `c_e` scaled as the first map's soil axis scales them).
fn frame1(f_hz: f64, m_a_kg: f64, k_e: f64) -> compactor_core::params::ModelParams {
    StandardBuilder {
        base: Scenario::bundled("frame1").expect("bundled").params,
        params: vec![
            AxisParam::FreqHz,
            AxisParam::AddedMassKg,
            AxisParam::SoilStiffness,
        ],
    }
    .params(&[f_hz, m_a_kg, k_e])
    .expect("the cell's parameters")
}

/// The cell's note is the text of its decision.
fn note_is_the_decision(c: &SteadyState) {
    let d = c.decision.as_ref().expect("a decision");
    assert_eq!(c.note.as_deref(), Some(d.to_string().as_str()), "{d:?}");
}

/// Where the 62 Hz, 400 kg run's samples follow its double jump to `loose_tol` (about 1250
/// periods from rest; they repeat to the period test's tolerance some 300 periods later).
const TRANSIENT_LO: u32 = 1100;
const TRANSIENT_HI: u32 = 1450;

/// Frame 1 with Table 1's soil at 62 Hz and 400 kg: chaotic for about 1600 periods from rest (a
/// positive exponent), then a stable double jump. The map labelled it chaotic.
#[test]
fn frame1_at_62_hz_and_400_kg_is_a_double_jump_after_a_chaotic_transient() {
    let mut p = Scenario::bundled("frame1").expect("bundled").params;
    p.exciter.freq_hz = 62.0;
    p.load.added_mass_kg = 400.0;
    let opts = ClassifyOptions::default();
    let c = classify(&p, Tolerances::default(), &opts).expect("the run classifies");
    assert_eq!(c.mode, Mode::DoubleJump, "{:?}", c.note);
    assert_eq!(c.period, Some(2));
    let transient = c.chaotic_transient_periods.expect("a chaotic transient");
    assert!(
        (TRANSIENT_LO..=TRANSIENT_HI).contains(&transient),
        "{transient}"
    );
    let note = c.note.clone().expect("a note");
    assert!(
        note.contains(&format!("after a chaotic transient of {transient} periods")),
        "{note}"
    );
    assert!(
        matches!(c.decision, Some(Decision::SettledAfterChaos { period: 2, transient_periods, .. }) if transient_periods == transient),
        "{:?}",
        c.decision
    );
    note_is_the_decision(&c);
    assert!(c.multiplier_modulus.is_some_and(|m| m < 1.0), "{c:?}");
    // Without the watch up to the horizon the transient is taken for the attractor.
    let short = ClassifyOptions {
        chaos_horizon_periods: 0,
        ..opts
    };
    let c = classify(&p, Tolerances::default(), &short).expect("the run classifies");
    chaotic_by_its_exponent(&c);
}

/// `c` is labelled chaotic, by a positive exponent, with no transient reported, and its note
/// is that decision's.
fn chaotic_by_its_exponent(c: &SteadyState) {
    assert_eq!(c.mode, Mode::Chaotic, "{:?}", c.note);
    assert_eq!(c.chaotic_transient_periods, None);
    assert!(
        matches!(c.decision, Some(Decision::ChaoticByExponent { .. })),
        "{:?}",
        c.decision
    );
    note_is_the_decision(c);
}

/// Frame 1 at 62 Hz without load on the first map's second-softest soil stays chaotic up to
/// 20,000 periods from rest: it is chaotic at the horizon, with no transient reported, and it
/// ran to the horizon.
#[test]
fn a_cell_chaotic_to_the_horizon_stays_chaotic() {
    let opts = ClassifyOptions::default();
    let c = classify(&frame1(62.0, 0.0, 5.625e7), Tolerances::default(), &opts)
        .expect("the run classifies");
    chaotic_by_its_exponent(&c);
    assert!(c.lyapunov_per_s.is_some_and(|l| l > 0.0), "{c:?}");
    assert!(
        c.periods_run >= opts.chaos_horizon_periods,
        "{}",
        c.periods_run
    );
}
