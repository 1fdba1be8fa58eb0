//! Periodic orbits by Newton's method and their Floquet multipliers, against physics nobody
//! tuned: the closed form of the linear case, long time stepping, and a reference map made by
//! long time stepping alone.

use compactor_core::model::Phase;
use compactor_core::modes::{classify, ClassifyOptions, Mode, StopReason};
use compactor_core::ode::Tolerances;
use compactor_core::params::ModelParams;
use compactor_core::shooting::{free_coords, reduce, shoot, Reduced, Section, ShootingOptions};
use compactor_core::simulate::Simulation;
use compactor_core::Scenario;
use nalgebra::{Complex, Matrix4};

fn scenario(name: &str, overrides: &[&str]) -> ModelParams {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::bundled_with_overrides(name, &o).unwrap().params
}

/// A run from rest, `periods` long, then a quarter period on: the section and its phase.
fn section_after(p: &ModelParams, periods: u64) -> (Simulation, Section) {
    section_after_with(p, periods, Tolerances::default())
}

fn section_after_with(p: &ModelParams, periods: u64, tol: Tolerances) -> (Simulation, Section) {
    let mut sim = Simulation::new(p, tol).unwrap();
    sim.run_periods(periods, &mut ()).unwrap();
    let t0 = sim.t_s() + 0.25 * sim.period_s();
    sim.run_until(t0, &mut ()).unwrap();
    let s = Section::of(&sim);
    (sim, s)
}

/// Continuous contact on a purely elastic soil is linear: `x' = A x + b(t)` with the state
/// `(z1, z1', z2, z2')`, so the stroboscopic map is affine and its multipliers are
/// `exp(λ_i T)` for the eigenvalues `λ_i` of `A`, computed here from the masses, springs and
/// dashpots alone.
#[test]
fn linear_continuous_contact_multipliers_are_the_exponentials_of_the_eigenvalues() {
    // A small eccentric and a heavy hold-down keep the plate on the soil.
    for (f, m_a) in [(30.0, 2000.0), (51.0, 2000.0), (70.0, 3000.0)] {
        let p = scenario(
            "frame1",
            &[
                "k_p=inf",
                "e=0.004",
                &format!("m_a={m_a}"),
                &format!("f={f}"),
            ],
        );
        let (_, start) = section_after(&p, 20);
        assert_eq!(start.phase, Phase::Unloading);
        let scale: Reduced = [1e-4, 1e-2, 1e-4, 1e-2, 1e-4, 1e4];
        let orbit = shoot(
            &p,
            Tolerances::default(),
            &start,
            1,
            &scale,
            &ShootingOptions::default(),
        )
        .orbit
        .unwrap();
        let a = linear_system(&p);
        let period = 1.0 / f;
        let mut expect: Vec<Complex<f64>> = a
            .complex_eigenvalues()
            .iter()
            .map(|l| (l * period).exp())
            .collect();
        expect.sort_by(|x, y| y.norm().total_cmp(&x.norm()).then(y.im.total_cmp(&x.im)));
        let mut got: Vec<Complex<f64>> = orbit
            .multipliers
            .iter()
            .map(|m| Complex::new(m.re, m.im))
            .collect();
        got.sort_by(|x, y| y.norm().total_cmp(&x.norm()).then(y.im.total_cmp(&x.im)));
        assert_eq!(got.len(), 4);
        for (g, e) in got.iter().zip(&expect) {
            assert!(
                (g - e).norm() < 1e-5 * expect[0].norm().max(1e-3),
                "f {f}: {got:?} vs {expect:?}"
            );
        }
        assert!(orbit.is_stable());
        // The matrix itself, in the coordinates' own units, is the transition matrix e^{AT} of
        // (z1 - z_p, z1', z2 - z_p, z2') (z_p stays put on elastic soil): what goes_to predicts
        // a deviation's return with.
        let phi = (a * period).exp();
        let jac = orbit.jacobian.expect("shoot keeps the Jacobian");
        for i in 0..4 {
            for j in 0..4 {
                let err = (jac[i][j] - phi[(i, j)]) * scale[j] / scale[i];
                assert!(
                    err.abs() < 1e-5,
                    "f {f}: [{i}][{j}] {} vs {}",
                    jac[i][j],
                    phi[(i, j)]
                );
            }
        }
        // And the map's cell says the same: continuous contact, period 1, this multiplier.
        let c = classify(&p, Tolerances::default(), &ClassifyOptions::default())
            .expect("the run classifies");
        assert_eq!(c.mode, Mode::ContinuousContact, "f {f}: {c:?}");
        assert_eq!(c.stop, StopReason::OrbitConverged);
        let lead = c.multiplier_modulus.unwrap();
        assert!(
            (lead - expect[0].norm()).abs() < 1e-5,
            "{lead} vs {}",
            expect[0]
        );
    }
}

/// Where long time stepping converges anyway, the Newton orbit is where it converges to: the
/// run, 1500 periods on, stands on the orbit to 1e-8 of each coordinate's amplitude. Both at
/// rtol 1e-10: at the default 1e-8 the two differ by up to 4e-8 (frame 1's frame motion), the
/// difference of two step sequences (the run's and Newton's fresh starts at the section), not of
/// the orbits.
#[test]
fn newton_orbit_equals_the_end_of_long_time_stepping() {
    for (name, m_a) in [("frame3", 350.0), ("frame1", 350.0), ("frame1", 1000.0)] {
        let p = scenario(name, &[&format!("m_a={m_a}")]);
        let tol = Tolerances {
            rtol: 1e-10,
            atol: 1e-10,
            ..Tolerances::default()
        };
        let (mut sim, start) = section_after_with(&p, 100, tol);
        // Amplitudes from one period of the run.
        let mut lo = [f64::INFINITY; 6];
        let mut hi = [f64::NEG_INFINITY; 6];
        let mut probe = sim.clone();
        for k in 1..=64 {
            probe
                .run_until(start.t0_s + k as f64 / 64.0 * 2.0 * sim.period_s(), &mut ())
                .unwrap();
            let u = reduce(&probe.raw_state().0);
            for i in 0..6 {
                lo[i] = lo[i].min(u[i]);
                hi[i] = hi[i].max(u[i]);
            }
        }
        let scale: Reduced = std::array::from_fn(|i| (hi[i] - lo[i]).max(1e-6));
        let c = classify(&p, Tolerances::default(), &ClassifyOptions::default())
            .expect("the run classifies");
        let period = c.period.unwrap();
        let orbit = shoot(&p, tol, &start, period, &scale, &ShootingOptions::default())
            .orbit
            .unwrap();
        assert!(orbit.is_stable(), "{name} {m_a}: {orbit:?}");
        let t_end = start.t0_s + (1500 * period) as f64 * sim.period_s();
        sim.run_until(t_end, &mut ()).unwrap();
        let (y, phase) = sim.raw_state();
        assert_eq!(phase, orbit.phase);
        let u = reduce(&y);
        for &i in free_coords(phase) {
            let d = ((u[i] - orbit.state[i]) / scale[i]).abs();
            assert!(
                d < 1e-8,
                "{name} {m_a}: coordinate {i} off by {d:e} of its amplitude"
            );
        }
    }
}

/// The labels of the README's map agree cell by cell with a reference computed once by long
/// time stepping alone (up to 20,000 periods, release build, before the shooting solver:
/// `tests/golden/reference_frame1_time_stepping.csv`). The reference leaves five cells
/// unresolved that the orbit search decides, each for a reason its note gives:
/// two long periods above p_max (64 and 50, closed by Newton), a torus (points on a closed
/// curve) and two weakly chaotic cells whose exponent is positive beyond its error once averaged
/// over more periods than the reference ran.
#[test]
fn labels_agree_with_the_long_time_stepping_reference() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/golden/reference_frame1_time_stepping.csv"
    ))
    .unwrap();
    let explained: &[(f64, f64, &str)] = &[
        (53.0, 0.0, "chaotic"),
        (54.0, 250.0, "quasi_periodic"),
        (55.0, 250.0, "period_n"),
        (56.0, 250.0, "chaotic"),
        (58.0, 250.0, "period_n"),
    ];
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (cf, cm, cmode, cp) = (col("freq_hz"), col("m_a_kg"), col("mode"), col("period"));
    let mut cells = 0;
    for line in lines {
        let v: Vec<&str> = line.split(',').collect();
        let (f, m_a): (f64, f64) = (v[cf].parse().unwrap(), v[cm].parse().unwrap());
        let p = scenario("frame1", &[&format!("f={f}"), &format!("m_a={m_a}")]);
        let c = classify(&p, Tolerances::default(), &ClassifyOptions::default())
            .expect("the run classifies");
        let period = c.period.map(|p| p.to_string()).unwrap_or_default();
        cells += 1;
        if let Some((_, _, why)) = explained.iter().find(|(a, b, _)| *a == f && *b == m_a) {
            assert_eq!(v[cmode], "unresolved", "{f} Hz {m_a} kg");
            assert_eq!(c.mode.name(), *why, "{f} Hz {m_a} kg: {c:?}");
            assert!(c.note.is_some(), "{f} Hz {m_a} kg");
            continue;
        }
        assert_eq!(
            (c.mode.name(), period.as_str()),
            (v[cmode], v[cp]),
            "{f} Hz {m_a} kg: {c:?}"
        );
        assert_ne!(c.mode, Mode::Unresolved);
    }
    assert_eq!(cells, 279);
}

/// Stroboscopic samples (z1 - z_p, z1', z2 - z_p, z2', z_e) of a run from rest, one per
/// period, after `skip` periods.
fn strobe(p: &ModelParams, skip: u64, n: usize) -> Vec<[f64; 5]> {
    let mut sim = Simulation::new(p, Tolerances::default()).unwrap();
    sim.run_periods(skip, &mut ()).unwrap();
    (0..n)
        .map(|_| {
            sim.run_periods(1, &mut ()).unwrap();
            let (y, _) = sim.raw_state();
            [y[0] - y[5], y[1], y[2] - y[5], y[3], y[4]]
        })
        .collect()
}

/// The largest difference between the last 64 samples and those `lag` periods before, each
/// component relative to its own range over the samples.
fn recurrence(x: &[[f64; 5]], lag: usize) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..5 {
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
                (a.min(s[i]), b.max(s[i]))
            });
        for k in x.len() - 64..x.len() {
            worst = worst.max((x[k][i] - x[k - lag][i]).abs() / (hi - lo));
        }
    }
    worst
}

/// The first map's frame-1 soil scaled to k_e = 1.1875e8 N/m (`--soil-stiffness`: c_e with the
/// square root of the ratio, k_p with the ratio) at 47 Hz and 200 kg.
fn cascade_cell() -> ModelParams {
    let r: f64 = 1.1875e8 / 5.7e7;
    let c_e = format!("c_e={}", 2.3e5 * r.sqrt());
    let k_p = format!("k_p={}", 3.2e8 * r);
    scenario("frame1", &["f=47", "m_a=200", "k_e=1.1875e8", &c_e, &k_p])
}

/// Near the end of a period-doubling cascade (orbits of period 8, 16 and 32 unstable, their
/// leading multipliers real and below -1) the run from rest settles on a period-64 orbit. Its
/// half period recurs to 1e-3 of the amplitude, which once sent Newton to the unstable
/// period-32 orbit and left the cell `unresolved`. Long time stepping, which knows nothing of
/// Newton, decides: after 6000 periods the samples recur at 64 to the integration error and
/// not at 32.
#[test]
fn a_period_64_orbit_at_the_end_of_a_cascade_is_found() {
    let p = cascade_cell();
    let c = classify(&p, Tolerances::default(), &ClassifyOptions::default())
        .expect("the run classifies");
    assert_eq!(c.mode, Mode::PeriodN, "{:?}", c.note);
    assert_eq!(c.period, Some(64), "{:?}", c.note);
    assert!(c.multiplier_modulus.unwrap() < 1.0);
    let x = strobe(&p, 6000, 400);
    assert!(recurrence(&x, 64) < 1e-6, "{}", recurrence(&x, 64));
    assert!(recurrence(&x, 32) > 1e-4, "{}", recurrence(&x, 32));
}

/// Just past a Neimark–Sacker point the period-2 orbit has a complex pair of modulus slightly
/// above 1 and the motion turns on a torus around it: no period recurs. Once the search kept a
/// long, meaningless unstable orbit instead of the period-2 one and the cell ended
/// `unresolved`. Long time stepping checks the torus: nothing up to 256 periods recurs.
#[test]
fn a_torus_around_an_unstable_period_2_orbit_is_quasi_periodic() {
    let p = soft_cell(59.5, 0.0);
    let c = classify(&p, Tolerances::default(), &ClassifyOptions::default())
        .expect("the run classifies");
    assert_eq!(c.mode, Mode::QuasiPeriodic, "{:?}", c.note);
    let m = c.multiplier_modulus.unwrap();
    assert!(m > 1.0 && m < 1.05, "{m}");
    assert!(c.multiplier_arg_deg.unwrap().abs() > 10.0);
    let x = strobe(&p, 3000, 600);
    let best = (1..=256)
        .map(|lag| recurrence(&x, lag))
        .fold(f64::INFINITY, f64::min);
    assert!(best > 1e-4, "{best}");
}

/// Frame 1 on the first map's softest soil (k_e = 2.5e7 N/m, c_e and k_p scaled with it).
fn soft_cell(f_hz: f64, m_a_kg: f64) -> ModelParams {
    let r: f64 = 2.5e7 / 5.7e7;
    let c_e = format!("c_e={}", 2.3e5 * r.sqrt());
    let k_p = format!("k_p={}", 3.2e8 * r);
    let f = format!("f={f_hz}");
    let m_a = format!("m_a={m_a_kg}");
    scenario("frame1", &[&f, &m_a, "k_e=2.5e7", &c_e, &k_p])
}

/// At 62 Hz without load a stable period-2 orbit (|μ| = 0.99) has chaos around it, 0.07 to 0.36
/// of the amplitude away, whose distance to the orbit is sometimes smaller after a few returns
/// than at the first. A test of the distance took that for convergence and labelled the cell
/// a double jump; the returns do not follow the orbit's linearisation. Long time stepping,
/// which knows nothing of Newton, decides: after 3000 periods from rest nothing up to 64 periods
/// recurs (a run going to the period-2 orbit would recur at 2 to 1e-3 long before).
#[test]
fn chaos_around_a_stable_orbit_is_not_taken_for_convergence_to_it() {
    let p = soft_cell(62.0, 0.0);
    let c = classify(&p, Tolerances::default(), &ClassifyOptions::default())
        .expect("the run classifies");
    assert_eq!(c.mode, Mode::Chaotic, "{:?}", c.note);
    let x = strobe(&p, 3000, 400);
    let best = (1..=64)
        .map(|lag| recurrence(&x, lag))
        .fold(f64::INFINITY, f64::min);
    assert!(best > 1e-2, "{best}");
}

/// At 59.5 Hz and 100 kg the run spirals slowly into a period-2 orbit (|μ| = 0.998, a complex
/// pair): its distance rises and falls with the turn, from 0.05 to 0.2 of the amplitude, while
/// its returns follow the orbit's linearisation to 2 to 3 %. The cell is the double jump, found
/// long before the run would recur to the classifier's tolerance (thousands of periods), and long
/// time stepping confirms it: the samples close at period 2 three times better after 4000
/// periods than after 2000 (|μ|^1000 = 0.15 predicts seven times), and not at period 1.
#[test]
fn a_slow_spiral_into_a_stable_orbit_is_taken_without_waiting_for_it() {
    let p = soft_cell(59.5, 100.0);
    let c = classify(&p, Tolerances::default(), &ClassifyOptions::default())
        .expect("the run classifies");
    assert_eq!(c.mode, Mode::DoubleJump, "{:?}", c.note);
    assert_eq!(c.period, Some(2));
    assert_eq!(c.stop, StopReason::OrbitConverged);
    let m = c.multiplier_modulus.unwrap();
    assert!(m > 0.99 && m < 1.0, "{m}");
    assert!(c.periods_run < 1000, "{}", c.periods_run);
    let early = recurrence(&strobe(&p, 2000, 200), 2);
    let late = recurrence(&strobe(&p, 4000, 200), 2);
    assert!(late < early / 3.0, "{early} {late}");
    let one = recurrence(&strobe(&p, 4000, 200), 1);
    assert!(one > 5.0 * late, "{early} {late} {one}");
}

/// `A` of continuous contact on elastic soil, `x' = A x + b(t)` with `x = (z1, z1', z2, z2')`, from
/// the masses, springs and dashpots alone.
fn linear_system(p: &ModelParams) -> Matrix4<f64> {
    let m = &p.machine;
    let (m1, m2) = (m.lower_mass_kg(), p.frame_inertia_kg());
    let (k_r, c_r) = (m.buffer_stiffness_n_per_m, m.buffer_damping_ns_per_m);
    let (k_e, c_e) = (p.soil.stiffness_n_per_m, p.soil.damping_ns_per_m);
    #[rustfmt::skip]
    let a = Matrix4::new(
        0.0, 1.0, 0.0, 0.0,
        -(k_r + k_e) / m1, -(c_r + c_e) / m1, k_r / m1, c_r / m1,
        0.0, 0.0, 0.0, 1.0,
        k_r / m2, c_r / m2, -k_r / m2, -c_r / m2,
    );
    a
}

/// The closed-form multipliers `exp(λ_i T)` of continuous contact on elastic soil (see the test
/// above), largest modulus first.
fn linear_multipliers(p: &ModelParams) -> Vec<Complex<f64>> {
    let period = p.exciter.period_s();
    let mut v: Vec<Complex<f64>> = linear_system(p)
        .complex_eigenvalues()
        .iter()
        .map(|l| (l * period).exp())
        .collect();
    v.sort_by(|x, y| y.norm().total_cmp(&x.norm()));
    v
}

/// The linear continuous-contact branch, continued from 20 to 70 Hz, has no special point, and
/// its leading multiplier follows the closed form at every point.
#[test]
fn the_linear_branch_has_no_bifurcation_and_follows_the_closed_form() {
    use compactor_core::continuation::{follow_attractors, BranchEnd, ContinuationOptions};
    let base = scenario("frame1", &["k_p=inf", "e=0.004", "m_a=3000"]);
    let branches = follow_attractors(
        &base,
        20.0,
        70.0,
        Tolerances::default(),
        &ClassifyOptions::default(),
        &ContinuationOptions::default(),
    )
    .unwrap();
    assert_eq!(branches.len(), 1);
    let b = &branches[0];
    assert_eq!(b.end, BranchEnd::Reached);
    assert!(b.special.is_empty(), "{:?}", b.special);
    assert!(b.points.len() >= 200, "{}", b.points.len());
    for pt in &b.points {
        let mut p = base;
        p.exciter.freq_hz = pt.freq_hz;
        let expect = linear_multipliers(&p)[0].norm();
        let got = pt.leading.modulus();
        assert!(
            (got - expect).abs() < 1e-5,
            "{} Hz: {got} vs {expect}",
            pt.freq_hz
        );
        assert!(pt.stable && pt.min_force_n > 0.0 && pt.touchdowns == 0);
    }
}

/// Frame 1 at 350 kg doubles its period between the map cells at 47 Hz (periodic loss of
/// contact) and 47.5 Hz (period 2): the continuation places the period doubling inside that
/// interval, with its multiplier at -1, and the classifier agrees on both sides of it.
#[test]
fn the_period_doubling_lies_between_the_map_cells_where_the_label_changes() {
    use compactor_core::continuation::{
        follow_attractors, BranchEnd, ContinuationOptions, SpecialKind,
    };
    let base = scenario("frame1", &["m_a=350"]);
    let opts = ClassifyOptions::default();
    let branches = follow_attractors(
        &base,
        40.0,
        50.0,
        Tolerances::default(),
        &opts,
        &ContinuationOptions::default(),
    )
    .unwrap();
    let pd = branches[0]
        .special
        .iter()
        .find(|s| s.kind == SpecialKind::PeriodDoubling)
        .expect("a period doubling on the period-1 branch");
    assert_eq!(pd.period, 1);
    assert!(pd.freq_hz > 47.0 && pd.freq_hz < 47.5, "{}", pd.freq_hz);
    assert!(pd.bracket_hz[1] - pd.bracket_hz[0] <= 0.01);
    assert!((pd.multiplier.re + 1.0).abs() < 0.02, "{:?}", pd.multiplier);
    let at = |f: f64| {
        let mut p = base;
        p.exciter.freq_hz = f;
        classify(&p, Tolerances::default(), &opts).expect("the run classifies")
    };
    let below = at(pd.bracket_hz[0] - 0.02);
    let above = at(pd.bracket_hz[1] + 0.02);
    assert_eq!(below.period, Some(1), "{below:?}");
    assert_eq!(above.period, Some(2), "{above:?}");
    // The branch beyond it is the period-2 attractor the machine goes to.
    assert!(branches.iter().any(|b| b.period == 2 && b.points[0].stable));
    // Continued down from 50 Hz, the period-2 branch meets the same doubling from its own side:
    // it merges there into the period-1 orbit (once it ran on past it as "period 2", its two
    // halves equal to 1e-6, and the doubling had no mark going down).
    let down = follow_attractors(
        &base,
        50.0,
        40.0,
        Tolerances::default(),
        &opts,
        &ContinuationOptions::default(),
    )
    .unwrap();
    assert_eq!(down[0].period, 2);
    assert!(
        matches!(down[0].end, BranchEnd::Merged { period: 1, .. }),
        "{:?}",
        down[0].end
    );
    let pd_down = down[0]
        .special
        .iter()
        .find(|s| s.kind == SpecialKind::PeriodDoubling)
        .expect("the period doubling, met from the period-2 side");
    assert_eq!(pd_down.period, 1);
    assert!(
        (pd_down.freq_hz - pd.freq_hz).abs() <= 0.01,
        "down {} Hz, up {} Hz",
        pd_down.freq_hz,
        pd.freq_hz
    );
    assert!(
        (pd_down.multiplier.re + 1.0).abs() < 0.02,
        "{:?}",
        pd_down.multiplier
    );
    // Beyond it the period-1 orbit is the attractor, continued on down.
    assert!(down.iter().any(|b| b.period == 1 && b.points[0].stable));
}

/// A cell of the first map sits 0.004 Hz below a period doubling (60 Hz, 600 kg, the soil scaled
/// to k_e = 2.5e7 N/m): its period-1 orbit's leading multiplier is -1 to within the
/// finite-difference Jacobian's accuracy and the run from rest creeps along it, so neither
/// Newton's verification nor time stepping decides within the budget, and the cell once ended
/// `unresolved`. It is labelled by that orbit, with a note that says so; the continuation,
/// which shares nothing with that decision but Newton, puts the doubling within 0.01 Hz.
#[test]
fn a_cell_at_a_period_doubling_is_labelled_by_its_orbit_and_says_so() {
    use compactor_core::continuation::{follow_attractors, ContinuationOptions, SpecialKind};
    let r: f64 = 2.5e7 / 5.7e7;
    let c_e = format!("c_e={}", 2.3e5 * r.sqrt());
    let k_p = format!("k_p={}", 3.2e8 * 2.5e7 / 5.7e7);
    let p = scenario("frame1", &["f=60", "m_a=600", "k_e=2.5e7", &c_e, &k_p]);
    let c = classify(&p, Tolerances::default(), &ClassifyOptions::default())
        .expect("the run classifies");
    assert!(matches!(c.period, Some(1) | Some(2)), "{c:?}");
    assert!(
        c.note
            .as_deref()
            .is_some_and(|n| n.contains("at a bifurcation")),
        "{:?}",
        c.note
    );
    assert!((c.multiplier_modulus.unwrap() - 1.0).abs() < 1e-3);
    let branches = follow_attractors(
        &p,
        59.0,
        61.0,
        Tolerances::default(),
        &ClassifyOptions::default(),
        &ContinuationOptions::default(),
    )
    .unwrap();
    let pd = branches[0]
        .special
        .iter()
        .find(|s| s.kind == SpecialKind::PeriodDoubling)
        .expect("a period doubling near 60 Hz");
    assert!((pd.freq_hz - 60.0).abs() < 0.01, "{}", pd.freq_hz);
}

/// The two folds of a hysteresis lie inside the jumps of the up and down sweeps. Frame 1 on a
/// lightly damped soil (c_e = 5e4 N s/m instead of Table 1's 2.3e5) at 1000 kg: sweeping up,
/// the machine stays on the low period-1 branch to 30.5 Hz and jumps onto the high one (60 %
/// more peak force) at 30.75; sweeping down it stays high to 29.25 Hz and drops at 29.0.
/// Continued from 26 Hz up (and from 34 Hz down), the period-1 branch is one S: it turns at a
/// fold inside the up sweep's jump, runs back unstable (a real multiplier above +1) and turns
/// again at a fold inside the down sweep's jump; both continuations put the two folds at the
/// same frequencies.
#[test]
fn the_ends_of_a_hysteresis_lie_inside_the_jumps_of_the_sweeps() {
    use compactor_core::continuation::{follow_attractors, ContinuationOptions, SpecialKind};
    use compactor_core::map::{BifurcationSpec, Sweep};
    let base = scenario("frame1", &["c_e=5e4", "m_a=1000"]);
    let freqs: Vec<f64> = (0..=32).map(|i| 26.0 + 0.25 * f64::from(i)).collect();
    let sweep = |dir| {
        let spec = BifurcationSpec {
            freqs_hz: freqs.clone(),
            transient_periods: 200,
            sample_periods: 32,
        };
        let pts = spec
            .sweep(&base, dir, Tolerances::default(), &|| {})
            .unwrap();
        pts.iter()
            .map(|p| {
                assert!(p.error.is_none(), "{:?}", p.error);
                let hi = p.peak_force_n.iter().copied().fold(f64::MIN, f64::max);
                let lo = p.peak_force_n.iter().copied().fold(f64::MAX, f64::min);
                assert!(hi - lo < 1e-3 * hi, "{} Hz: not period 1", p.freq_hz);
                (p.freq_hz, hi)
            })
            .collect::<Vec<_>>()
    };
    // The largest jump of each sweep, as (last frequency before, first after).
    let jump = |s: &[(f64, f64)]| {
        let (i, _) = s
            .windows(2)
            .map(|w| (w[1].1 / w[0].1).ln().abs())
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (i, r)| if r > best.1 { (i, r) } else { best },
            );
        (s[i].0, s[i + 1].0, (s[i + 1].1 / s[i].1).ln().abs())
    };
    let (up, down) = (sweep(Sweep::Up), sweep(Sweep::Down));
    let (up_before, up_after, up_size) = jump(&up);
    let (down_before, down_after, down_size) = jump(&down);
    assert_eq!((up_before, up_after), (30.5, 30.75));
    assert_eq!((down_before, down_after), (29.25, 29.0));
    assert!(up_size > 0.3 && down_size > 0.3, "{up_size} {down_size}");
    // Between the jumps the two sweeps are on different branches.
    let at = |s: &[(f64, f64)], f: f64| s.iter().find(|x| x.0 == f).unwrap().1;
    assert!(at(&down, 30.0) > 1.3 * at(&up, 30.0));

    let folds = |from: f64, to: f64| {
        let branches = follow_attractors(
            &base,
            from,
            to,
            Tolerances::default(),
            &ClassifyOptions::default(),
            &ContinuationOptions::default(),
        )
        .unwrap();
        let first = branches[0].clone();
        assert_eq!(first.period, 1);
        let kinds: Vec<_> = first.special.iter().map(|s| s.kind).collect();
        assert_eq!(
            kinds,
            [SpecialKind::Fold, SpecialKind::Fold],
            "{:?}",
            first.special
        );
        let (a, b) = (first.special[0], first.special[1]);
        assert!(a.stable_before && !a.stable_after && !b.stable_before && b.stable_after);
        // Between the folds the branch is unstable through a real multiplier above +1.
        let middle: Vec<_> = first.points.iter().filter(|p| !p.stable).collect();
        assert!(middle.len() >= 5, "{}", middle.len());
        for p in middle {
            assert!(
                p.leading.re > 1.0 && p.leading.im.abs() < 1e-9,
                "{:?}",
                p.leading
            );
            assert!(p.freq_hz > 29.0 && p.freq_hz < 30.75, "{}", p.freq_hz);
        }
        (a.freq_hz, b.freq_hz)
    };
    let (up_first, up_second) = folds(26.0, 34.0);
    assert!(up_first > up_before && up_first < up_after, "{up_first}");
    assert!(
        up_second > down_after && up_second < down_before,
        "{up_second}"
    );
    let (down_first, down_second) = folds(34.0, 26.0);
    assert!(
        (down_first - up_second).abs() < 0.01,
        "{down_first} {up_second}"
    );
    assert!(
        (down_second - up_first).abs() < 0.01,
        "{down_second} {up_first}"
    );
}

/// Every special point of frame 1's branches at 350 kg, 40..70 Hz, is located to 0.01 Hz (its
/// bracket), and the continuations up from 40 Hz and down from 70 Hz put each of the period-2
/// branch's points (a grazing, two Neimark–Sacker points) and the period doubling it is born at
/// at the same frequency: to 0.01 Hz, the Neimark–Sacker points to 0.025 Hz. That tolerance is
/// the noise's: a Neimark–Sacker point is where a complex pair's modulus crosses 1, here at
/// 0.0135 per Hz, and the finite-difference multipliers carry a noise of about 1e-4, so the
/// bisection places the crossing within 1e-4 / 0.0135 = 0.0074 Hz of the true one on either
/// side, and each side's bracket of 0.01 Hz adds up to 0.005 Hz.
#[test]
fn special_points_are_located_to_a_hundredth_of_a_hertz_from_either_side() {
    use compactor_core::continuation::{follow_attractors, ContinuationOptions, SpecialKind};
    let base = scenario("frame1", &["m_a=350"]);
    let points = |from: f64, to: f64| {
        let branches = follow_attractors(
            &base,
            from,
            to,
            Tolerances::default(),
            &ClassifyOptions::default(),
            &ContinuationOptions::default(),
        )
        .unwrap();
        // The period-2 orbits' points, and the period doubling they are born at (on the
        // period-1 branch going up; met from the period-2 side going down).
        let (mut out, mut pd): (Vec<(SpecialKind, f64)>, Vec<f64>) = (Vec::new(), Vec::new());
        for b in &branches {
            for s in &b.special {
                assert!(s.bracket_hz[1] - s.bracket_hz[0] <= 0.01, "{s:?}");
                assert!(s.bracket_hz[0] <= s.freq_hz && s.freq_hz <= s.bracket_hz[1]);
                if s.period == 2 {
                    out.push((s.kind, s.freq_hz));
                } else if s.kind == SpecialKind::PeriodDoubling {
                    pd.push(s.freq_hz);
                }
            }
        }
        out.sort_by(|a, b| a.1.total_cmp(&b.1));
        (out, pd)
    };
    let (up, pd_up) = points(40.0, 70.0);
    let (down, pd_down) = points(70.0, 40.0);
    assert!(
        pd_up.len() == 1 && pd_down.len() == 1 && (pd_up[0] - pd_down[0]).abs() <= 0.01,
        "up {pd_up:?}, down {pd_down:?}"
    );
    let kinds: Vec<_> = up.iter().map(|p| p.0).collect();
    assert_eq!(
        kinds,
        [
            SpecialKind::Grazing,
            SpecialKind::NeimarkSacker,
            SpecialKind::NeimarkSacker
        ],
        "{up:?}"
    );
    assert_eq!(up.len(), down.len(), "{up:?} {down:?}");
    for (u, d) in up.iter().zip(&down) {
        assert_eq!(u.0, d.0);
        let within = if u.0 == SpecialKind::NeimarkSacker {
            0.025
        } else {
            0.01
        };
        assert!((u.1 - d.1).abs() <= within, "{up:?} {down:?}");
    }
}

/// A cell of the first map (53.5 Hz, 200 kg, the soil scaled to k_e = 8.75e7 N/m) converges,
/// during the Lyapunov window, onto a stable period-206 orbit whose multiplier keeps the
/// exponent near zero: the window, which would grow to `lyapunov_max_periods` for a conclusive
/// exponent, ends once the samples recur as the long-period test asks, and Newton closes that
/// orbit there.
#[test]
fn a_run_that_converges_to_a_long_period_in_the_lyapunov_window_ends_the_window_there() {
    use compactor_core::modes::Decision;
    let r: f64 = 8.75e7 / 5.7e7;
    let c_e = format!("c_e={}", 2.3e5 * r.sqrt());
    let k_p = format!("k_p={}", 3.2e8 * r);
    let p = scenario("frame1", &["f=53.5", "m_a=200", "k_e=8.75e7", &c_e, &k_p]);
    let opts = ClassifyOptions::default();
    let c = classify(&p, Tolerances::default(), &opts).expect("the run classifies");
    assert_eq!(
        (c.mode, c.period),
        (Mode::PeriodN, Some(206)),
        "{:?}",
        c.note
    );
    assert!(c.multiplier_modulus.is_some_and(|m| m < 1.0), "{c:?}");
    let Some(Decision::LongPeriodInWindow { exponent, .. }) = c.decision else {
        panic!("{:?}", c.decision);
    };
    assert!(!exponent.is_conclusive(&opts), "{exponent:?}");
    // Well short of a window grown to its longest.
    assert!(
        2 * exponent.periods < opts.lyapunov_max_periods,
        "the window ran on: {exponent:?}"
    );
}
