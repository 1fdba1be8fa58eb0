//! The source paper's findings for its three time frames, as checks on the bundled scenarios,
//! which carry Table 1's machine, frequencies and soil (`tests/table1.rs` pins those values).
//!
//! The paper does not give the static load m_a. With Table 1's soil, the converged classifier
//! reproduces all three findings for m_a from 310 to 380 kg (`compactor map --freq F --load
//! 0..1000:5 --max-periods 20000` per frame): frame 1 is a double jump from 120 to 380 kg,
//! frame 2 periodic from 310 kg, frame 3 periodic loss of contact at every load. The scenario
//! files choose 350, 340 and 350 kg inside that range. These tests check observables
//! (touchdowns per period, contact, force levels) and MODEL.md's labels, at the edges of that
//! range as well as at the defaults, so a change of physics that moves a boundary by more than
//! 10 kg into the range fails here.

use compactor_core::modes::{classify, ClassifyOptions, Mode, SteadyState};
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

fn at(name: &str, m_a: Option<f64>, extra: &[&str]) -> SteadyState {
    let mut o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    if let Some(m_a) = m_a {
        o.push(format!("m_a={m_a}"));
    }
    let s = Scenario::bundled_with_overrides(name, &o).expect("bundled scenario");
    classify(&s.params, Tolerances::default(), &converged()).expect("the run classifies")
}

/// The classifier given time to converge: near a period doubling (frame 2 at 310 to 330 kg)
/// the transient takes up to 6000 periods.
fn converged() -> ClassifyOptions {
    ClassifyOptions {
        max_periods: 20_000,
        ..ClassifyOptions::default()
    }
}

fn default_load_kg(name: &str) -> f64 {
    Scenario::bundled(name).unwrap().params.load.added_mass_kg
}

/// The loads where all three findings hold: both ends (10 kg inside) and the defaults.
const COMMON_RANGE_KG: [f64; 3] = [320.0, 350.0, 370.0];

/// Frame 1, 51 Hz: double jump, "a soil-force spike every other exciter period".
#[test]
fn frame1_at_51_hz_is_a_double_jump() {
    for m_a in [None, Some(150.0), Some(250.0)]
        .into_iter()
        .chain(COMMON_RANGE_KG.map(Some))
    {
        let c = at("frame1", m_a, &[]);
        assert_eq!(c.mode, Mode::DoubleJump, "m_a {m_a:?}: {c:?}");
        assert_eq!((c.period, c.touchdowns), (Some(2), Some(1)), "m_a {m_a:?}");
        assert_eq!(c.min_force_n, 0.0);
    }
    // A heavier hold-down brings a touchdown into every period.
    assert_eq!(at("frame1", Some(450.0), &[]).touchdowns, Some(2));
    assert_eq!(
        at("frame1", Some(1000.0), &[]).mode,
        Mode::PeriodicLossOfContact
    );
}

/// Frame 2, 54 Hz, stiffer soil (second pass), with a lower vertical load than frame 1:
/// periodic, with a higher contact force than frame 1.
#[test]
fn frame2_at_54_hz_is_periodic_with_higher_force_than_frame1() {
    assert!(default_load_kg("frame2") < default_load_kg("frame1"));
    let f1 = at("frame1", None, &[]);
    let f2 = at("frame2", None, &[]);
    assert!(f2.period.is_some(), "{f2:?}");
    assert!(
        f2.peak_force_n > 1.3 * f1.peak_force_n,
        "{} vs {}",
        f2.peak_force_n,
        f1.peak_force_n
    );
    for m_a in COMMON_RANGE_KG {
        let f2 = at("frame2", Some(m_a), &[]);
        let f1 = at("frame1", Some(m_a), &[]);
        assert!(f2.period.is_some(), "m_a {m_a}: {f2:?}");
        assert!(f2.peak_force_n > 1.3 * f1.peak_force_n, "m_a {m_a}");
    }
}

/// Frame 3, 35 Hz: periodic loss of contact, and no double jump for any soil stiffness from
/// half to twice its k_e, at any load from 0 to 2000 kg. (At twice the stiffness without
/// hold-down the motion is period 3 with two touchdowns: not a double jump either.)
#[test]
fn frame3_at_35_hz_never_double_jumps_from_half_to_twice_its_stiffness() {
    let k0 = Scenario::bundled("frame3")
        .unwrap()
        .params
        .soil
        .stiffness_n_per_m;
    for factor in [0.5, 0.71, 1.0, 1.41, 2.0] {
        let k = format!("soil.k_e={}", k0 * factor);
        for m_a in [0.0, 350.0, 1000.0, 2000.0] {
            let c = at("frame3", Some(m_a), &[&k]);
            assert_ne!(c.mode, Mode::DoubleJump, "k x{factor} m_a {m_a}: {c:?}");
            assert!(c.period.is_some(), "k x{factor} m_a {m_a}: {c:?}");
            if factor == 1.0 {
                assert_eq!(c.mode, Mode::PeriodicLossOfContact, "m_a {m_a}: {c:?}");
            }
        }
    }
    assert_eq!(at("frame3", None, &[]).mode, Mode::PeriodicLossOfContact);
}

/// Frame 3's soil: raising the frequency brings double jump (from 51 Hz at its default load).
#[test]
fn frame3_soil_reaches_double_jump_at_a_higher_frequency() {
    assert_eq!(
        at("frame3", None, &["f=48"]).mode,
        Mode::PeriodicLossOfContact
    );
    let c = at("frame3", None, &["f=53"]);
    assert_eq!(c.mode, Mode::DoubleJump, "{c:?}");
    assert_eq!((c.period, c.touchdowns), (Some(2), Some(1)));
}
