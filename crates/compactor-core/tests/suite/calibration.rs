//! The calibration curve (`compactor_core::ccc::calibration`) and `optimize`'s
//! `require_meaningful`, against what nobody tuned: the linear soil's closed form (`k_B = k_e` at
//! every point, CMV at the numerical floor), independent classifications either side of every
//! mode change the curve reports, 1 and N threads, and the values at `k_e (1 ± h)` of the chosen
//! point computed here.

use compactor_core::ccc::calibration::CalibrationPoint;
use compactor_core::ccc::{
    calibrate, classify_with_values, CalibrationSpec, CccOptions, CccValues, Quantity,
    SteadyOptions,
};
use compactor_core::map::AxisParam;
use compactor_core::modes::{classify, ClassifyOptions, Mode};
use compactor_core::ode::Tolerances;
use compactor_core::optimize::{optimize, Criterion, LatticeAxis, OptimizeSpec};
use compactor_core::params::ModelParams;
use compactor_core::Scenario;

fn scenario(name: &str, overrides: &[&str]) -> ModelParams {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::bundled_with_overrides(name, &o).unwrap().params
}

fn mode_at(spec: &CalibrationSpec, k: f64) -> Mode {
    classify(&spec.params_at(k), spec.tol, &spec.classify).map_or(Mode::Failed, |c| c.mode)
}

/// The mode and the values of `p` with its soil stiffness times `factor`, sampled as
/// `simulate` samples (the default steady and CCC options).
fn values_at_stiffness(p: &ModelParams, factor: f64) -> (Mode, CccValues) {
    let mut q = *p;
    AxisParam::SoilStiffness.apply(p, &mut q, factor * p.soil.stiffness_n_per_m);
    let (c, v) = classify_with_values(
        &q,
        Tolerances::default(),
        &ClassifyOptions::default(),
        &SteadyOptions::default(),
        &CccOptions::default(),
    )
    .unwrap();
    (c.mode, v.unwrap())
}

/// On a purely elastic linear soil in continuous contact the contact force is `k_e z + c_e z'`:
/// `k_B` from it is `k_e` at every point (the frame enters only a stiffness from the plate's side,
/// docs/ccc.md), CMV is at the floor, and `k_B` is usable over the whole range.
#[test]
fn on_a_linear_soil_k_b_tracks_k_e_at_every_point() {
    let mut spec = CalibrationSpec::new(scenario("frame1", &["k_p=inf", "e=0.004", "m_a=3000"]));
    spec.points = 5;
    let cal = calibrate(&spec).unwrap();
    // Five log-spaced points from 0.5 to 3 times k_e, the scenario's own between the 2nd and 3rd.
    assert_eq!(cal.points.len(), 6, "the scenario's k_e is added");
    assert!(cal.points[2].scenario && cal.points.iter().filter(|p| p.scenario).count() == 1);
    let k0 = spec.base.soil.stiffness_n_per_m;
    assert!((cal.points[0].k_e_n_per_m / (0.5 * k0) - 1.0).abs() < 1e-12);
    assert!((cal.points[5].k_e_n_per_m / (3.0 * k0) - 1.0).abs() < 1e-12);
    for p in &cal.points {
        assert_eq!(p.mode, Mode::ContinuousContact, "at {}", p.k_e_n_per_m);
        let k_b = p.value(Quantity::KB);
        println!(
            "k_e {:.6e}  k_B {k_b:.6e}  CMV {:.2e}",
            p.k_e_n_per_m,
            p.value(Quantity::Cmv)
        );
        assert!(
            ((k_b - p.k_e_n_per_m) / p.k_e_n_per_m).abs() < 1e-6,
            "k_B {k_b} vs k_e {}",
            p.k_e_n_per_m
        );
        assert!(p.value(Quantity::Cmv) < 1e-5);
        assert!(!p.meaningful(Quantity::Cmv) && p.usable(Quantity::KB));
    }
    let r = cal.usable(Quantity::KB);
    assert_eq!(r.len(), 1);
    assert_eq!(
        (r[0].from_n_per_m, r[0].to_n_per_m),
        (cal.points[0].k_e_n_per_m, cal.points[5].k_e_n_per_m)
    );
    assert!(cal.usable(Quantity::Cmv).is_empty());
    assert!(cal.changes.is_empty() && cal.nearest.is_none());
}

/// Frame 1 at 51 Hz is the paper's double jump: RMV is large at the scenario's k_e, and every mode
/// change of the curve lies where independent classifications at its two neighbouring points, and
/// at its final bracket's ends, differ.
#[test]
fn frame1_shows_its_mode_changes_where_independent_classifications_differ() {
    let mut spec = CalibrationSpec::new(scenario("frame1", &[]));
    spec.points = 6;
    spec.rel_width = 1e-3;
    let cal = calibrate(&spec).unwrap();
    let here: &CalibrationPoint = cal.scenario_point().unwrap();
    assert_eq!(here.mode, Mode::DoubleJump);
    assert!(
        here.value(Quantity::Rmv) > 100.0,
        "RMV {}",
        here.value(Quantity::Rmv)
    );
    assert!(
        !cal.changes.is_empty(),
        "{:?}",
        cal.points.iter().map(|p| p.mode).collect::<Vec<_>>()
    );
    for c in &cal.changes {
        let (a, b) = (&cal.points[c.between.0], &cal.points[c.between.1]);
        let (ma, mb) = (mode_at(&spec, a.k_e_n_per_m), mode_at(&spec, b.k_e_n_per_m));
        assert_eq!((ma, mb), (a.mode, b.mode));
        assert_ne!(ma, mb);
        let [lo, hi] = c.bracket_n_per_m;
        assert!(hi / lo - 1.0 <= spec.rel_width && lo >= a.k_e_n_per_m && hi <= b.k_e_n_per_m);
        assert_eq!(mode_at(&spec, lo), c.from);
        assert_eq!(mode_at(&spec, hi), c.to);
        assert_ne!(c.from, c.to);
    }
    // The nearest change is the one nearest in ln k_e, and says how far.
    let n = cal.nearest.unwrap();
    let k0 = cal.scenario_k_e_n_per_m;
    let at = cal.changes[n.change].at_n_per_m;
    assert!(cal
        .changes
        .iter()
        .all(|c| (c.at_n_per_m / k0).ln().abs() >= (at / k0).ln().abs()));
    assert!((n.relative - (at / k0 - 1.0)).abs() < 1e-12);
}

#[test]
fn one_and_several_threads_give_the_same_curve() {
    let mut spec = CalibrationSpec::new(scenario("frame1", &[]));
    spec.points = 4;
    spec.factors = (0.6, 1.2);
    spec.rel_width = 1e-2;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        format!("{:?}", pool.install(|| calibrate(&spec)).unwrap())
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn bad_settings_are_refused_naming_them() {
    let base = scenario("frame1", &[]);
    let bad = |f: &dyn Fn(&mut CalibrationSpec)| {
        let mut s = CalibrationSpec::new(base);
        f(&mut s);
        calibrate(&s).unwrap_err()
    };
    assert_eq!(bad(&|s| s.factors = (1.5, 3.0)).setting, "factors");
    assert_eq!(bad(&|s| s.factors = (0.5, f64::NAN)).setting, "factors");
    assert_eq!(bad(&|s| s.factors = (1.0, 1.0)).setting, "factors");
    assert_eq!(bad(&|s| s.points = 2).setting, "points");
    assert_eq!(bad(&|s| s.rel_width = 0.0).setting, "rel_width");
    let e = bad(&|s| s.points = 2).to_string();
    assert!(
        e.contains("points = 2") && e.contains("expected 3 to"),
        "{e}"
    );
}

/// Frame 1's optimisation under soil power over `freq_lo_hz..=freq_hi_hz` (1 Hz) and 200 to
/// 400 kg, with `safe` the safe modes, a 0.5 Hz margin and a coarse pass over every second point.
fn frame1_soil_power(freq_lo_hz: f64, freq_hi_hz: f64, safe: &[Mode]) -> OptimizeSpec {
    let mut spec = OptimizeSpec::new(
        scenario("frame1", &[]),
        LatticeAxis::new(freq_lo_hz, freq_hi_hz, 1.0),
        LatticeAxis::new(200.0, 400.0, 100.0),
    );
    spec.criterion = Criterion::SoilPower;
    spec.safe_modes = safe.to_vec();
    spec.margin_hz = 0.5;
    spec.coarse_every = 2;
    spec
}

/// Frame 1 under soil power, with double jump allowed: the unconstrained optimum is in double
/// jump, where CMV is not meaningful. Requiring CMV moves the choice to a point whose mode CMV is
/// made for and where CMV rises with stiffness, checked here from the values at `k_e (1 ± h)`.
#[test]
fn require_meaningful_moves_the_optimum_out_of_double_jump() {
    let mut spec = frame1_soil_power(44.0, 56.0, &[Mode::PeriodicLossOfContact, Mode::DoubleJump]);
    let free = optimize(&spec).best.expect("a feasible point");
    println!(
        "free: {} Hz {} kg {:?}",
        free.freq_hz, free.load_kg, free.class.mode
    );
    assert_eq!(free.class.mode, Mode::DoubleJump);

    spec.require_meaningful = Some(Quantity::Cmv);
    let r = optimize(&spec);
    let best = r.best.expect("a feasible point with a usable CMV");
    println!(
        "with CMV: {} Hz {} kg {:?}",
        best.freq_hz, best.load_kg, best.class.mode
    );
    assert_ne!((best.freq_hz, best.load_kg), (free.freq_hz, free.load_kg));
    assert_eq!(best.class.mode, Mode::PeriodicLossOfContact);
    let p = spec.params_at(best.freq_hz, best.load_kg);
    let values = |f: f64| {
        let (mode, v) = values_at_stiffness(&p, f);
        (mode, v.cmv)
    };
    let (m, here) = values(1.0);
    assert!(m == Mode::PeriodicLossOfContact && here.is_meaningful());
    let (ml, lo) = (values(0.95).0, values(0.95).1.value);
    let (mh, hi) = (values(1.05).0, values(1.05).1.value);
    assert!(ml == m && mh == m && hi > lo, "CMV {lo} .. {hi}");
    assert!(r
        .evaluated
        .iter()
        .any(|e| e.verdict == compactor_core::optimize::Verdict::NotMeaningful));
}

/// Omega is meaningful in periodic loss of contact, but there it falls as the soil stiffens (a
/// stiffer soil gives way less under each blow, so the contact force does less work on it: the
/// calibration curve of frame 1 at 40 and 45 Hz falls over the whole range). With only that
/// mode safe, requiring Omega refuses the free optimum although its mode suits Omega: the
/// refusal is the slope's, checked here from the values at `k_e (1 ± h)`.
#[test]
fn require_meaningful_refuses_a_meaningful_value_that_falls_with_stiffness() {
    let mut spec = frame1_soil_power(40.0, 46.0, &[Mode::PeriodicLossOfContact]);
    let free = optimize(&spec).best.expect("a feasible point");
    assert_eq!(free.class.mode, Mode::PeriodicLossOfContact);
    assert!(compactor_core::ccc::meaningful_in(
        Quantity::Omega,
        free.class.mode
    ));
    let p = spec.params_at(free.freq_hz, free.load_kg);
    let omega = |f: f64| {
        let (mode, v) = values_at_stiffness(&p, f);
        (mode, v.omega_j)
    };
    let (ml, lo) = omega(1.0 - spec.stiffness_step);
    let (mh, hi) = omega(1.0 + spec.stiffness_step);
    assert!(lo.is_meaningful() && hi.is_meaningful() && ml == mh);
    assert!(hi.value < lo.value, "Omega {} .. {}", lo.value, hi.value);

    spec.require_meaningful = Some(Quantity::Omega);
    let r = optimize(&spec);
    if let Some(b) = &r.best {
        assert_ne!((b.freq_hz, b.load_kg), (free.freq_hz, free.load_kg));
    }
    let at_free = r
        .evaluated
        .iter()
        .find(|e| (e.freq_hz, e.load_kg) == (free.freq_hz, free.load_kg))
        .expect("the free optimum is evaluated");
    assert_eq!(
        at_free.verdict,
        compactor_core::optimize::Verdict::NotMeaningful
    );
}
