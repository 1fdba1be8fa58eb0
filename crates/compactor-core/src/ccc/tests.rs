//! Synthetic signals with known components: every value against its closed form, and every
//! reason a value is not meaningful.

use std::f64::consts::{PI, TAU};

use super::*;

const RATE: f64 = 3200.0;

/// `n` samples at 3200 Hz from `t0`.
fn times(n: usize, t0: f64) -> Vec<f64> {
    (0..n).map(|i| t0 + i as f64 / RATE).collect()
}

/// A plate on a Kelvin–Voigt soil `F = W + k z + c z'` with `z = Z sin(ωt)` plus, in the
/// acceleration, components at f/2 and 2f of known amplitude.
struct Synthetic {
    t: Vec<f64>,
    a: Vec<f64>,
    z: Vec<f64>,
    f: Vec<f64>,
}

fn synthetic(freq: f64, n: usize, (k, c): (f64, f64), (a_half, a2): (f64, f64)) -> Synthetic {
    let w = TAU * freq;
    let amp = 1.2e-3;
    let t = times(n, 0.37);
    let z: Vec<f64> = t.iter().map(|t| amp * (w * t).sin() + 0.02).collect();
    let a: Vec<f64> = t
        .iter()
        .map(|t| {
            9.81 - w * w * amp * (w * t).sin()
                + a_half * (0.5 * w * t + 0.3).cos()
                + a2 * (2.0 * w * t - 0.7).sin()
        })
        .collect();
    let f: Vec<f64> = t
        .iter()
        .map(|t| 3.4e4 + k * amp * (w * t).sin() + c * w * amp * (w * t).cos())
        .collect();
    Synthetic { t, a, z, f }
}

fn window(s: &Synthetic, freq: f64, mode: Mode) -> Window<'_> {
    Window::model(&s.t, &s.a, &s.z, &s.f, freq, mode, Some(1))
}

#[test]
fn every_value_equals_its_closed_form() {
    // 51 Hz at 3200 Hz: 62.75 samples per period, no period a whole number of samples.
    let (freq, k, c) = (51.0, 5.7e7, 2.3e5);
    let (a_half, a2) = (4.0, 12.0);
    let s = synthetic(freq, 1600, (k, c), (a_half, a2));
    let v = compute(
        &window(&s, freq, Mode::PeriodicLossOfContact),
        &CccOptions::default(),
    )
    .unwrap();
    let w = TAU * freq;
    let a1 = w * w * 1.2e-3;
    assert_eq!(
        v.periods, 24,
        "0.5 s at 51 Hz: 25.5 periods, 24 of them a multiple of 2"
    );
    let rel = |got: f64, want: f64| ((got - want) / want).abs();
    assert!(
        rel(v.cmv.value, 300.0 * a2 / a1) < 1e-9,
        "CMV {}",
        v.cmv.value
    );
    assert!(
        rel(v.rmv.value, 300.0 * a_half / a1) < 1e-9,
        "RMV {}",
        v.rmv.value
    );
    assert!(
        rel(v.k_b_n_per_m.value, k) < 1e-9,
        "k_B {}",
        v.k_b_n_per_m.value
    );
    // ∮ (k z + c z') dz = π c ω Z² per period; the trapezoid rule's error is (ωh)²/6.
    let omega = PI * c * w * 1.2e-3f64.powi(2);
    let h = w / RATE;
    assert!(
        rel(v.omega_j.value, omega) < 1.5 * h * h / 6.0,
        "Omega {}",
        v.omega_j.value
    );
    assert!(rel(v.force_lead_deg, (c * w / k).atan().to_degrees()) < 1e-9);
    for q in Quantity::ALL {
        assert!(v.get(q).is_meaningful(), "{q:?}: {:?}", v.get(q));
    }
}

#[test]
fn linear_signals_have_no_harmonics_to_rounding() {
    let s = synthetic(35.0, 1600, (4.9e7, 2.1e5), (0.0, 0.0));
    let v = compute(
        &window(&s, 35.0, Mode::ContinuousContact),
        &CccOptions::default(),
    )
    .unwrap();
    assert!(v.cmv.value < 1e-10 && v.rmv.value < 1e-10, "{v:?}");
    // In continuous contact CMV reads only the soil's nonlinearity: not meaningful there.
    assert_eq!(
        v.cmv.invalid,
        Some(Invalid::Mode {
            mode: Mode::ContinuousContact
        })
    );
    assert!(v.rmv.is_meaningful() && v.k_b_n_per_m.is_meaningful() && v.omega_j.is_meaningful());
}

/// The stretch is a whole number of the motion's periods: with p = 3 it is a multiple of 6,
/// and Omega of a period-3 motion is the loop over whole cycles of it.
#[test]
fn the_stretch_is_a_multiple_of_two_and_of_the_period() {
    let s = synthetic(51.0, 1600, (5.7e7, 2.3e5), (0.0, 0.0));
    let mut w = window(&s, 51.0, Mode::PeriodN);
    w.period = Some(3);
    let v = compute(&w, &CccOptions::default()).unwrap();
    assert_eq!(v.periods, 24);
    w.period = Some(5);
    let v = compute(&w, &CccOptions::default()).unwrap();
    assert_eq!(v.periods, 20);
    assert!((v.t_end_s - v.t_start_s - 20.0 / 51.0).abs() < 1e-12);
    assert_eq!(
        v.cmv.invalid,
        Some(Invalid::Mode {
            mode: Mode::PeriodN
        })
    );
    assert_eq!(
        v.rmv.invalid,
        Some(Invalid::Mode {
            mode: Mode::PeriodN
        })
    );
    assert!(v.omega_j.is_meaningful());
}

#[test]
fn every_mode_has_its_table_row() {
    use Mode::*;
    let rows = [
        (ContinuousContact, [false, true, true, true]),
        (PeriodicLossOfContact, [true, true, true, true]),
        (DoubleJump, [false, true, false, true]),
        (Period2Alternating, [false, true, false, true]),
        (PeriodN, [false, false, false, true]),
        (Chaotic, [false, false, false, false]),
        (QuasiPeriodic, [false, false, false, false]),
        (Unresolved, [false, false, false, false]),
        (Failed, [false, false, false, false]),
        (Rocking, [false, false, false, false]),
    ];
    assert_eq!(rows.len(), Mode::ALL.len());
    for (mode, want) in rows {
        let got = Quantity::ALL.map(|q| meaningful_in(q, mode));
        assert_eq!(got, want, "{mode:?}");
    }
}

#[test]
fn data_problems_are_named_before_the_mode() {
    let opts = CccOptions::default();
    let mut s = synthetic(51.0, 1600, (5.7e7, 2.3e5), (2.0, 6.0));
    // Too few periods: 0.1 s is 5 periods at 51 Hz, 4 used.
    let short = Synthetic {
        t: s.t[..320].to_vec(),
        a: s.a[..320].to_vec(),
        z: s.z[..320].to_vec(),
        f: s.f[..320].to_vec(),
    };
    let v = compute(&window(&short, 51.0, Mode::DoubleJump), &opts).unwrap();
    assert_eq!(v.periods, 4);
    assert_eq!(
        v.cmv.invalid,
        Some(Invalid::TooFewPeriods {
            periods: 4,
            needed: 8
        })
    );
    assert!(
        v.cmv.value.is_finite(),
        "a value is computed when it can be"
    );
    // Less than one unit of periods: nothing to compute.
    let tiny = Synthetic {
        t: s.t[..70].to_vec(),
        a: s.a[..70].to_vec(),
        z: s.z[..70].to_vec(),
        f: s.f[..70].to_vec(),
    };
    let v = compute(&window(&tiny, 51.0, Mode::PeriodicLossOfContact), &opts).unwrap();
    assert!(v.cmv.value.is_nan() && v.omega_j.value.is_nan());
    assert_eq!(v.periods, 0);
    // The frequency changed inside the window.
    let mut w = window(&s, 51.0, Mode::PeriodicLossOfContact);
    w.freq_range_hz = Some((50.0, 51.5));
    let v = compute(&w, &opts).unwrap();
    assert!(matches!(
        v.k_b_n_per_m.invalid,
        Some(Invalid::FrequencyNotConstant { .. })
    ));
    w.freq_range_hz = Some((50.9, 51.1));
    assert!(compute(&w, &opts).unwrap().k_b_n_per_m.is_meaningful());
    // A clipped sensor.
    w.clipped_samples = 3;
    let v = compute(&w, &opts).unwrap();
    assert_eq!(v.rmv.invalid, Some(Invalid::ClippedSensor { samples: 3 }));
    // Gaps: a few are left out of the fit (Omega, a loop integral, is flagged at any); many
    // flag every value. The fitted values do not notice a few.
    s.a[500] = f64::NAN;
    s.f[900] = f64::NAN;
    let w = window(&s, 51.0, Mode::PeriodicLossOfContact);
    let v = compute(&w, &opts).unwrap();
    assert_eq!(v.gaps, 2);
    assert!(v.k_b_n_per_m.is_meaningful() && v.cmv.is_meaningful());
    assert!((v.k_b_n_per_m.value - 5.7e7).abs() < 1e-9 * 5.7e7);
    assert!(matches!(v.omega_j.invalid, Some(Invalid::Gaps { .. })));
    for i in 0..40 {
        s.z[100 + 7 * i] = f64::NAN;
    }
    let v = compute(&window(&s, 51.0, Mode::PeriodicLossOfContact), &opts).unwrap();
    assert!(
        matches!(v.cmv.invalid, Some(Invalid::Gaps { samples: 42, .. })),
        "{:?}",
        v.cmv
    );
}

#[test]
fn no_motion_has_no_fundamental() {
    let t = times(1600, 0.0);
    let still = vec![9.81; t.len()];
    let z = vec![0.01; t.len()];
    let fb = vec![3e4; t.len()];
    let w = Window::model(&t, &still, &z, &fb, 51.0, Mode::ContinuousContact, Some(1));
    let v = compute(&w, &CccOptions::default()).unwrap();
    assert_eq!(v.cmv.invalid, Some(Invalid::NoFundamental));
    assert_eq!(v.k_b_n_per_m.invalid, Some(Invalid::NoFundamental));
    assert!(v.cmv.value.is_nan() && v.k_b_n_per_m.value.is_nan());
    assert!(v.omega_j.value.abs() < 1e-9, "{}", v.omega_j.value);
}

#[test]
fn bad_signals_are_errors_that_say_what_is_wrong() {
    let s = synthetic(51.0, 400, (5.7e7, 2.3e5), (0.0, 0.0));
    let mut w = window(&s, 51.0, Mode::ContinuousContact);
    w.freq_hz = 0.0;
    let e = compute(&w, &CccOptions::default()).unwrap_err();
    assert!(e.to_string().contains("exciter frequency 0 Hz"), "{e}");
    w.freq_hz = 51.0;
    w.contact_force_n = &s.f[..10];
    let e = compute(&w, &CccOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .contains("contact force has 10 samples for 400"),
        "{e}"
    );
    // 200 Hz sampling of 51 Hz: 2f = 102 Hz is above half the rate.
    let t: Vec<f64> = (0..100).map(|i| i as f64 / 200.0).collect();
    let x = vec![0.0; 100];
    let w = Window::model(&t, &x, &x, &x, 51.0, Mode::ContinuousContact, None);
    let e = compute(&w, &CccOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("200 Hz sampling of a 51 Hz exciter"),
        "{e}"
    );
    let t = vec![0.0, 1.0, 0.5];
    let x = vec![0.0; 3];
    let w = Window::model(&t, &x, &x, &x, 51.0, Mode::ContinuousContact, None);
    assert_eq!(
        compute(&w, &CccOptions::default()),
        Err(CccError::TimeNotIncreasing {
            index: 2,
            time_s: 0.5,
            previous_s: 1.0
        })
    );
    let w = Window::model(
        &t[..1],
        &x[..1],
        &x[..1],
        &x[..1],
        51.0,
        Mode::ContinuousContact,
        None,
    );
    let e = compute(&w, &CccOptions::default()).unwrap_err();
    assert_eq!(e, CccError::TooFewTimes { samples: 1 });
    assert_eq!(
        e.to_string(),
        "compaction values: time axis: 1 samples (expected at least 2 finite, increasing times)"
    );
}

/// A map cell whose classification stands but whose sampling run fails (here a step limit
/// below the two periods sampled) has each of its four values flagged `sampling_failed`, not
/// left empty without a reason; with the limit it was classified with, the same cell has values.
#[test]
fn a_failed_sampling_run_flags_every_value() {
    use crate::modes::{classify_run, ClassifyOptions};
    use crate::ode::Tolerances;
    use crate::simulate::Simulation;

    let mut p = crate::Scenario::bundled("frame1").unwrap().params;
    p.exciter.freq_hz = 46.0;
    let tol = Tolerances::default();
    let mut sim = Simulation::new(&p, tol).unwrap();
    let c = classify_run(&mut sim, &ClassifyOptions::default()).unwrap();
    let (y, phase) = sim.raw_state();
    let few_steps = Tolerances {
        max_steps: 3,
        ..tol
    };
    let mut short = Simulation::with_state(&p, few_steps, sim.t_s(), y, phase).unwrap();
    let v = steady::cell_values(&mut short, &c);
    for q in Quantity::ALL {
        let x = v.get(q);
        assert_eq!(x.invalid, Some(Invalid::SamplingFailed), "{q:?}: {v:?}");
        assert!(x.value.is_nan(), "{q:?}: {v:?}");
        assert_eq!(x.invalid.unwrap().name(), "sampling_failed");
    }
    let ok = steady::cell_values(&mut sim, &c);
    assert!(
        ok.omega_j.is_meaningful() && ok.k_b_n_per_m.value > 0.0,
        "{ok:?}"
    );
}

/// Each quantity's field name is the one its value serialises under in [`CccValues`] (what the
/// tables name their columns by), and its flag's is its name with `_flag`.
#[test]
fn each_quantity_names_its_field_and_its_flag() {
    let mut values = CccValues::empty(50.0, 0, Invalid::SamplingFailed);
    // A value of its own each, so that two quantities swapped in the names would show.
    (values.cmv.value, values.rmv.value) = (1.0, 2.0);
    (values.k_b_n_per_m.value, values.omega_j.value) = (3.0, 4.0);
    let v = serde_json::to_value(values).unwrap();
    for q in Quantity::ALL {
        let own = serde_json::to_value(values.get(q)).unwrap();
        assert_eq!(v[q.field_name()], own, "{q}: {v}");
        assert_eq!(q.flag_name(), format!("{q}_flag"));
    }
}
