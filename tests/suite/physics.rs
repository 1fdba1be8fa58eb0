//! Physics of the core model against closed forms and limits.
//!
//! Every test prints what it measured (`cargo test -p compactor-tests -- --nocapture`).

use compactor_core::model::EventKind;
use compactor_core::model::{idx, Phase};
use compactor_core::simulate::{
    EventLog, EventRecord, Observer, PeriodStats, Recorder, Simulation, StepView,
};
use compactor_core::LoadMode;
use compactor_core::ModelParams;
use compactor_core::Scenario;
use compactor_tests::*;

/// Least-squares fit of `mean + a sin θt + b cos θt` to samples on a uniform grid covering whole
/// periods (where sin, cos and 1 are discretely orthogonal, so the projection is the least-squares
/// solution). Returns `(mean, X = a + i b, max residual)`.
fn fit_harmonic(t: &[f64], x: &[f64], omega: f64) -> (f64, C, f64) {
    let n = t.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let (mut a, mut b) = (0.0, 0.0);
    for (&ti, &xi) in t.iter().zip(x) {
        let (s, c) = (omega * ti).sin_cos();
        a += (xi - mean) * s;
        b += (xi - mean) * c;
    }
    let (a, b) = (2.0 * a / n, 2.0 * b / n);
    let resid = t
        .iter()
        .zip(x)
        .map(|(&ti, &xi)| {
            let (s, c) = (omega * ti).sin_cos();
            (xi - mean - a * s - b * c).abs()
        })
        .fold(0.0, f64::max);
    (mean, C::new(a, b), resid)
}

/// Test 1: Linear continuous contact. Elastic soil (`k_p = None`) and a large static load keep the
/// plate on the soil (`min F_b > 0`, checked, and no event at all), so the motion stays in phase
/// U and the system is linear: its steady state must be the closed-form 2-DOF complex frequency
/// response [`contact_response`] about the static equilibrium. Both load modes (the frame inertia
/// is `m_f + m_a` or `m_f`).
///
/// Set-up: the WBB 530 on the frame-1 soil at 30 Hz (at 51 Hz the soil-force amplitude of about
/// 86 kN would exceed any reasonable static weight), `m_a = 3000 kg`. The slowest free mode is the
/// frame on its buffers, decaying like `exp(-t/τ)`, `τ = 2 M_f / c_r` = 0.45 s in mass mode; the
/// start from rest excites it with about `θ/ω_f` ≈ 8 times the frame's forced amplitude
/// (`ω_f = sqrt(k_r/M_f)`, the velocity mismatch `θ X2` at t = 0), so 400 periods (13.3 s = 29 τ)
/// leave it at ~1e-12 of that: far below the tolerance (in load mode force `τ` is 0.05 s). The fit uses the last
/// 10 periods, 64 samples per period, from the dense output.
///
/// Tolerance: relative 1e-6 on the complex amplitude `|X_sim - X_cf| / |X_cf|` (amplitude and
/// phase together), as the issue demands; at rtol = 1e-10 the integration error is far below it.
/// The fit residual (a non-harmonic component) and the mean offset from the static equilibrium
/// must be below 1e-6 of the amplitude too.
#[test]
fn continuous_contact_matches_closed_form_frequency_response() {
    let (k_e, c_e) = frame1_soil_springs();
    for mode in [LoadMode::Mass, LoadMode::Force] {
        let p = wbb_params(k_e, c_e, None, 3000.0, mode, 30.0);
        let period = p.exciter.period_s();
        let omega = p.exciter.omega_rad_s();
        let (n_total, n_fit, per_period) = (400u64, 10u64, 64u32);
        let dt = period / per_period as f64;
        let t_from = (n_total - n_fit) as f64 * period;
        let mut sim = Simulation::new(&p, tol(1e-10)).unwrap();
        let mut obs = (
            Recorder::from_time(dt, t_from - 0.25 * dt),
            PeriodStats::default(),
            EventLog::default(),
        );
        sim.run_periods(n_total, &mut obs).unwrap();
        let (rec, stats, log) = obs;
        assert!(
            log.events.is_empty(),
            "{mode:?}: the plate must stay in contact, got {:?}",
            log.events.first()
        );
        let min_fb = stats
            .periods()
            .iter()
            .map(|q| q.min_force_n)
            .fold(f64::INFINITY, f64::min);
        assert!(min_fb > 0.0, "{mode:?}: min F_b = {min_fb}");
        assert_eq!(sim.model().phase(), Phase::Unloading);

        let rows: Vec<_> = rec
            .rows()
            .iter()
            .filter(|r| r.t_s < t_from + n_fit as f64 * period - 0.5 * dt)
            .collect();
        assert_eq!(rows.len(), (n_fit * per_period as u64) as usize);
        let t: Vec<f64> = rows.iter().map(|r| r.t_s).collect();
        let z1: Vec<f64> = rows.iter().map(|r| r.z1_m).collect();
        let z2: Vec<f64> = rows.iter().map(|r| r.z2_m).collect();
        let (z1s, z2s) = static_positions(&p);
        let (x1_cf, x2_cf) = contact_response(&p);
        for (name, x, zs, cf) in [("z1", &z1, z1s, x1_cf), ("z2", &z2, z2s, x2_cf)] {
            let (mean, fit, resid) = fit_harmonic(&t, x, omega);
            let err = (fit - cf).abs() / cf.abs();
            let amp_err = rel(fit.abs(), cf.abs());
            let phase_err = (fit.arg() - cf.arg()).abs();
            let mean_err = (mean - zs).abs() / cf.abs();
            eprintln!(
                "{mode:?} {name}: |X| = {:.6e} m (closed form {:.6e}), phase {:.9} rad \
                 (closed form {:.9}); rel. complex error {err:.2e}, amplitude {amp_err:.2e}, \
                 phase {phase_err:.2e} rad; mean offset {mean_err:.2e}, residual {:.2e} of |X|; \
                 min F_b = {min_fb:.0} N",
                fit.abs(),
                cf.abs(),
                fit.arg(),
                cf.arg(),
                resid / cf.abs()
            );
            assert!(err < 1e-6, "{mode:?} {name}: relative error {err:e}");
            assert!(mean_err < 1e-6, "{mode:?} {name}: mean offset {mean_err:e}");
            assert!(resid / cf.abs() < 1e-6, "{mode:?} {name}: residual");
        }
    }
}

/// A map cell's amplitudes are the orbit's: on linear continuous contact (as the test above,
/// elastic soil, 3000 kg, 30 Hz) `plate_p2p_m` and `frame_p2p_m` are `2 |X1|` and `2 |X2|` of
/// the closed-form response, to 1e-7 (the crests between the integrator's steps are located
/// on the dense output; the step ends alone fell short by 2.1e-6 here at rtol 1e-10, by up to
/// (π/n)²/2 of the amplitude with n steps per period, and differently for every step sequence).
#[test]
fn a_cells_amplitudes_are_the_closed_form_ones_on_linear_contact() {
    use compactor_core::modes::{classify, ClassifyOptions, Mode, StopReason};
    let (k_e, c_e) = frame1_soil_springs();
    for mode in [LoadMode::Mass, LoadMode::Force] {
        let p = wbb_params(k_e, c_e, None, 3000.0, mode, 30.0);
        let c = classify(&p, tol(1e-10), &ClassifyOptions::default()).expect("the run classifies");
        assert_eq!(c.mode, Mode::ContinuousContact, "{mode:?}: {:?}", c.note);
        // The orbit's figures, not those of a stretch of time stepping.
        assert_eq!(c.stop, StopReason::OrbitConverged, "{mode:?}: {:?}", c.note);
        let (x1, x2) = contact_response(&p);
        for (name, got, cf) in [
            ("plate", c.plate_p2p_m, 2.0 * x1.abs()),
            ("frame", c.frame_p2p_m, 2.0 * x2.abs()),
        ] {
            let err = rel(got, cf);
            eprintln!(
                "{mode:?} {name} p2p: {got:.9e} m, closed form {cf:.9e} m, rel. error {err:.1e}"
            );
            assert!(
                err < 1e-7,
                "{mode:?} {name}: p2p {got} against {cf}: {err:e}"
            );
        }
    }
}

/// Closed form of the free flight (no soil force) from a given state at t = 0: returns
/// `(z1, z2, z1', z2')` at `t`.
///
/// With `m1 = m_b + m_e`, `m2 = M_f` (frame inertia), `w2 = (m_f + m_a) g`, `M = m1 + m2`,
/// `μ = m1 m2 / M`, MODEL.md's equations with `F_b = 0` separate into
///
/// ```text
/// centre of mass zc = (m1 z1 + m2 z2)/M:   M zc'' = m1 g + w2 - F_ex           (free fall + exciter)
/// relative u = z1 - z2:   μ u'' + c_r u' + k_r u = μ (g - w2/m2) - (μ/m1) F_ex  (damped oscillator)
/// ```
///
/// and `z1 = zc + (m2/M) u`, `z2 = zc - (m1/M) u`. In load mode "mass" `w2/m2 = g`; in mode
/// "force" the load's weight acts without inertia and shifts the oscillator's rest point.
fn free_flight(p: &ModelParams, y0: [f64; 4], t: f64) -> [f64; 4] {
    let m1 = p.machine.lower_mass_kg();
    let m2 = p.frame_inertia_kg();
    let w2 = p.frame_weight_n();
    let big_m = m1 + m2;
    let mu = m1 * m2 / big_m;
    let (kr, cr) = (
        p.machine.buffer_stiffness_n_per_m,
        p.machine.buffer_damping_ns_per_m,
    );
    let th = p.exciter.omega_rad_s();
    let phi = p.exciter.phase_rad;
    let amp = p.exciter_amplitude_n();
    let [z1, z2, v1, v2] = y0;
    // Centre of mass.
    let (zc0, vc0) = ((m1 * z1 + m2 * z2) / big_m, (m1 * v1 + m2 * v2) / big_m);
    let ac = (m1 * G + w2) / big_m;
    let k = amp / (big_m * th * th);
    let zc = zc0
        + vc0 * t
        + 0.5 * ac * t * t
        + k * ((th * t + phi).sin() - phi.sin() - th * t * phi.cos());
    let vc = vc0 + ac * t + k * th * ((th * t + phi).cos() - phi.cos());
    // Relative coordinate: constant + harmonic particular solution + decaying free oscillation.
    let u_const = mu * (G - w2 / m2) / kr;
    let u_amp = C::new(-(mu / m1) * amp * phi.cos(), -(mu / m1) * amp * phi.sin())
        / C::new(kr - mu * th * th, th * cr);
    let up = |t: f64| {
        let (s, c) = (th * t).sin_cos();
        (
            u_amp.re * s + u_amp.im * c,
            th * (u_amp.re * c - u_amp.im * s),
        )
    };
    let sigma = cr / (2.0 * mu);
    let wd = (kr / mu - sigma * sigma).sqrt();
    let (up0, dup0) = up(0.0);
    let c1 = (z1 - z2) - u_const - up0;
    let c2 = ((v1 - v2) - dup0 + sigma * c1) / wd;
    let (s, c) = (wd * t).sin_cos();
    let e = (-sigma * t).exp();
    let (upt, dupt) = up(t);
    let u = u_const + upt + e * (c1 * c + c2 * s);
    let du = dupt + e * (-sigma * (c1 * c + c2 * s) + wd * (-c1 * s + c2 * c));
    [
        zc + m2 / big_m * u,
        zc - m1 / big_m * u,
        vc + m2 / big_m * du,
        vc - m1 / big_m * du,
    ]
}

/// Test 2: Free in the air. Start in phase F with the soil surface 2 m below the plate, buffers
/// compressed as at rest on the ground, the plate moving down and the frame up, and a partly
/// deformed surface (`z_e = 0.1 mm`). Over 20 periods (0.39 s, the plate falls 0.7 to 0.9 m) the gap
/// stays positive (no event, checked), and the motion must equal [`free_flight`]: the centre of
/// mass in free fall plus the exciter's term, the relative coordinate a forced damped oscillator
/// from its initial conditions; the surface relaxes as `z_e0 exp(-k_e t / c_e)`. Both load modes.
///
/// Tolerance: the relative coordinate `u = z1 - z2` (a few mm) and the centre-of-mass excursion
/// `zc - zc0 - vc0 t` (0.67 m in load mode mass, 0.91 m in mode force: gravity, less the exciter's
/// net upward impulse, as it starts at φ0 = 0) are checked separately, each relative to its
/// own size, to 1e-6 as for the contact response: comparing `z1` alone would let an error in the
/// millimetre oscillation hide under the metre of free fall. Velocities likewise (relative to
/// `max |u'|` and to `g t`). The relaxing surface to 1e-6 of `z_e0`.
#[test]
fn free_flight_matches_closed_form() {
    let (k_e, c_e) = frame1_soil_springs();
    for mode in [LoadMode::Mass, LoadMode::Force] {
        let p = wbb_params(k_e, c_e, Some(1.2e8), 250.0, mode, 51.0);
        let (z1, v1, v2, z_e0) = (0.01, 0.3, -0.1, 1e-4);
        let z2 = z1 + p.frame_weight_n() / p.machine.buffer_stiffness_n_per_m;
        let z_p = z1 + 2.0;
        let y0 = [z1, v1, z2, v2, z_e0, z_p, 0.0, 0.0];
        let period = p.exciter.period_s();
        let n = 20;
        let mut sim = Simulation::with_state(&p, tol(1e-10), 0.0, y0, Phase::Flight).unwrap();
        let mut obs = (Recorder::new(period / 16.0), EventLog::default());
        sim.run_periods(n, &mut obs).unwrap();
        let (rec, log) = obs;
        assert!(log.events.is_empty(), "{mode:?}: {:?}", log.events);
        assert!(
            sim.state().gap_m > 1.0,
            "{mode:?}: gap {}",
            sim.state().gap_m
        );
        assert_eq!(rec.rows().len(), 16 * n as usize + 1);

        let m1 = p.machine.lower_mass_kg();
        let m2 = p.frame_inertia_kg();
        let big_m = m1 + m2;
        let zc0 = (m1 * z1 + m2 * z2) / big_m;
        let vc0 = (m1 * v1 + m2 * v2) / big_m;
        let (mut e_u, mut e_du, mut e_zc, mut e_vc, mut e_ze) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let (mut s_u, mut s_du, mut s_zc, mut s_vc) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for r in rec.rows() {
            let [c1, c2, cv1, cv2] = free_flight(&p, [z1, z2, v1, v2], r.t_s);
            let (u, du) = (r.z1_m - r.z2_m, r.v1_m_s - r.v2_m_s);
            let zc = (m1 * r.z1_m + m2 * r.z2_m) / big_m;
            let vc = (m1 * r.v1_m_s + m2 * r.v2_m_s) / big_m;
            let zc_cf = (m1 * c1 + m2 * c2) / big_m;
            let vc_cf = (m1 * cv1 + m2 * cv2) / big_m;
            e_u = e_u.max((u - (c1 - c2)).abs());
            e_du = e_du.max((du - (cv1 - cv2)).abs());
            e_zc = e_zc.max((zc - zc_cf).abs());
            e_vc = e_vc.max((vc - vc_cf).abs());
            s_u = s_u.max((c1 - c2).abs());
            s_du = s_du.max((cv1 - cv2).abs());
            s_zc = s_zc.max((zc_cf - zc0 - vc0 * r.t_s).abs());
            s_vc = s_vc.max((vc_cf - vc0).abs());
            let ze_cf = z_e0 * (-k_e / c_e * r.t_s).exp();
            e_ze = e_ze.max((r.z_e_m - ze_cf).abs() / z_e0);
            assert_eq!(r.soil_force_n, 0.0);
        }
        let (r_u, r_du, r_zc, r_vc) = (e_u / s_u, e_du / s_du, e_zc / s_zc, e_vc / s_vc);
        eprintln!(
            "{mode:?}: max rel. error u {r_u:.2e} (|u| <= {s_u:.3e} m), u' {r_du:.2e}, \
             zc {r_zc:.2e} (fall {s_zc:.3} m), zc' {r_vc:.2e}, z_e {e_ze:.2e}; final gap {:.3} m",
            sim.state().gap_m
        );
        for (name, r) in [
            ("u", r_u),
            ("u'", r_du),
            ("zc", r_zc),
            ("zc'", r_vc),
            ("z_e", e_ze),
        ] {
            assert!(r < 1e-6, "{mode:?} {name}: relative error {r:e}");
        }
    }
}

/// Largest deviation of positions (`z1, z2, z_e, z_p`), velocities and `F_b` from a reference
/// state, over every step end and every dense-output point in between (4 per step).
struct Deviation {
    y0: compactor_core::model::State,
    f0: f64,
    pos: f64,
    vel: f64,
    force: f64,
}

impl Observer for Deviation {
    fn on_step(&mut self, step: &StepView<'_>) {
        for j in 1..=4 {
            let t = step.t_start_s + (step.t_end_s - step.t_start_s) * j as f64 / 4.0;
            let y = step.raw_at(t);
            for i in [idx::Z1, idx::Z2, idx::ZE, idx::ZP] {
                self.pos = self.pos.max((y[i] - self.y0[i]).abs());
            }
            for i in [idx::V1, idx::V2] {
                self.vel = self.vel.max((y[i] - self.y0[i]).abs());
            }
            self.force = self
                .force
                .max((step.state_at(t).soil_force_n - self.f0).abs());
        }
    }
}

/// Test 3: Static equilibrium without excitation stays at rest. With `e = 0` or `m_e = 0` the exciter
/// force vanishes and MODEL.md's default initial state is an exact equilibrium, so nothing may
/// move: drift of every position below 1e-12 m over 100 periods (the issue's figure). That is far
/// above the round-off of the equilibrium itself (the force residual of a few ulp of the weight,
/// 1e-12 N, gives accelerations ~1e-14 m/s² and displacements ~1e-23 m against the soil spring)
/// and far below any physical motion. Plastic and elastic soil, `m_a = 0` and 1000 kg, both load
/// modes; and no event may fire (a spurious valley/peak chatter at rest would show here).
#[test]
fn static_equilibrium_without_excitation_stays_at_rest() {
    for (name, zero) in [("frame1", "e=0"), ("frame2", "m_e=0"), ("frame3", "e=0")] {
        for k_p in ["k_p=inf", "k_p=1.2e8"] {
            for (m_a, mode) in [
                ("m_a=0", "mass"),
                ("m_a=1000", "mass"),
                ("m_a=1000", "force"),
            ] {
                let ov = [
                    zero.into(),
                    k_p.into(),
                    m_a.into(),
                    format!("load.mode={mode}"),
                ];
                let p = Scenario::bundled_with_overrides(name, &ov).unwrap().params;
                assert_eq!(p.exciter_amplitude_n(), 0.0);
                let mut sim = Simulation::new(&p, Default::default()).unwrap();
                let (y0, _) = sim.raw_state();
                let mut dev = Deviation {
                    y0,
                    f0: sim.state().soil_force_n,
                    pos: 0.0,
                    vel: 0.0,
                    force: 0.0,
                };
                sim.run_periods(100, &mut dev).unwrap();
                let c = sim.counts();
                eprintln!(
                    "{name} {ov:?}: max |Δz| = {:.2e} m, max |Δv| = {:.2e} m/s, max |ΔF_b| = \
                     {:.2e} N, {} steps, {} events",
                    dev.pos,
                    dev.vel,
                    dev.force,
                    c.steps,
                    c.events()
                );
                assert!(dev.pos < 1e-12, "{name} {ov:?}: drift {:e} m", dev.pos);
                assert_eq!(c.events(), 0, "{name} {ov:?}: {c:?}");
                assert_eq!(c.periods, 100);
            }
        }
    }
}

/// The exact largest soil force of every period: each step is sampled at 32 points of the dense
/// output and the best sample refined by golden-section search (the step's interpolant is a
/// smooth polynomial, unimodal near its maximum) to 1e-14 s. A step-end sampling such as
/// `PeriodStats`' would be off by up to ~1e-3 relative on elastic soil, where the peak is no event.
#[derive(Default)]
struct PeakForces {
    peaks: Vec<f64>,
    cur: f64,
}

impl Observer for PeakForces {
    fn on_step(&mut self, step: &StepView<'_>) {
        if step.phase == Phase::Flight {
            return;
        }
        const N: usize = 32;
        let (a, b) = (step.t_start_s, step.t_end_s);
        let f = |t: f64| step.state_at(t.clamp(a, b)).soil_force_n;
        let ts = |j: usize| a + (b - a) * j as f64 / N as f64;
        let jb = (0..=N)
            .max_by(|&i, &j| f(ts(i)).total_cmp(&f(ts(j))))
            .unwrap();
        let (mut lo, mut hi) = (ts(jb.saturating_sub(1)), ts((jb + 1).min(N)));
        let r = 0.5 * (5f64.sqrt() - 1.0);
        while hi - lo > 1e-14 {
            let (c, d) = (hi - r * (hi - lo), lo + r * (hi - lo));
            if f(c) >= f(d) {
                hi = d;
            } else {
                lo = c;
            }
        }
        self.cur = self.cur.max(f(0.5 * (lo + hi))).max(f(ts(jb)));
    }
    fn on_event(
        &mut self,
        _e: &EventRecord,
        before: &compactor_core::model::PlateState,
        _a: &compactor_core::model::PlateState,
    ) {
        self.cur = self.cur.max(before.soil_force_n);
    }
    fn on_period(&mut self, _i: u64, _s: &compactor_core::model::PlateState) {
        self.peaks.push(self.cur);
        self.cur = 0.0;
    }
}

/// Test 6: `k_p -> ∞` converges to the elastic model (`k_p = None`). Frame 1 at `m_a = 1000 kg`
/// (periodic loss of contact, period 1) for 30 periods from the same static state: the exact
/// per-period peak force (see [`PeakForces`]) and the lift-off and touchdown times (same sequence,
/// one to one) of `k_p = 1e10, 1e11, 1e12` against the elastic run. Integrated at rtol 1e-11 so
/// that the integration error (~1e-9 s, ~1e-8 relative) stays well below the smallest difference
/// measured (~3e-4 relative, ~1.5e-7 s at `k_p = 1e12`).
///
/// What the limit must look like. On elastic soil the largest force of a period is the
/// Kelvin–Voigt impact at touchdown, `F0 = c_e (z1' - z_e')`, after which the force falls at a rate
/// `s = -F_b'(0+)`. With the plastic spring in series the force instead follows that elastic target
/// as a first-order lag of time constant `τ = c_e / k_p` (the L law `τ F_L' = x - F_L`), so it
/// peaks below it: for a target `F0 - s t` the lag's maximum is `F0 - s τ ln(1 + F0/(s τ))`, a
/// deficit `Δ = s τ ln(1 + F0/(s τ))`, that is `∝ ln(k_p) / k_p`, not exactly `1/k_p`. The times are
/// shifted by the same lag, `∝ τ`. Checks:
///
/// - event times: each tenfold `k_p` shrinks the largest difference by a factor in [8, 12.5]
///   (`∝ 1/k_p`), and at `1e12` it is below `2 τ`;
/// - peak force: the largest relative difference equals the lag-law deficit `Δ/F0` computed from the
///   elastic run's own touchdowns (`F0` and `s` from the state just after each jump) to within
///   25 % at every `k_p`. What is left is mainly the plate's smaller deceleration while the force
///   lags, which raises the target by about `c_e F0 τ / (m_b + m_e)`: relative to `Δ` a
///   correction of order `c_e F0 / ((m_b + m_e) s ln(F0/(s τ)))`, about 0.1 to 0.2 here, fading
///   only logarithmically, and not of one sign: with Table 1's soil the ratio is 1.05 at 1e10,
///   0.85 at 1e11, 0.89 at 1e12 (so the test does not ask it to approach 1 monotonically).
///   The deficit shrinks by a factor in [5, 12.5] per decade (`10 L / (L + ln 10)` with
///   `L = ln(F0/(s τ))` of 6 to 10 gives 7 to 8).
#[test]
fn large_plastic_stiffness_converges_to_elastic_soil() {
    let params = |k_p: &str| {
        Scenario::bundled_with_overrides("frame1", &["m_a=1000".into(), k_p.into()])
            .unwrap()
            .params
    };
    let run = |k_p: &str| {
        let p = params(k_p);
        let mut sim = Simulation::new(&p, tol(1e-11)).unwrap();
        let mut obs = (
            PeakForces::default(),
            EventLog::default(),
            TouchdownRates {
                k_e: p.soil.stiffness_n_per_m,
                c_e: p.soil.damping_ns_per_m,
                jumps: Vec::new(),
            },
        );
        sim.run_periods(30, &mut obs).unwrap();
        let events: Vec<_> = obs
            .1
            .events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::LiftOff | EventKind::Touchdown))
            .map(|e| (e.kind, e.t_s))
            .collect();
        (obs.0.peaks, events, sim.counts(), obs.2.jumps)
    };
    let (peaks_el, ev_el, c_el, jumps) = run("k_p=inf");
    assert!(ev_el.len() >= 50, "{ev_el:?}");
    assert_eq!(
        c_el.force_peaks + c_el.force_valleys,
        0,
        "elastic soil has no L phase"
    );
    let c_e = params("k_p=inf").soil.damping_ns_per_m;
    let mut last = None::<(f64, f64, f64)>;
    for k_p in [1e10, 1e11, 1e12] {
        let (peaks, ev, c, _) = run(&format!("k_p={k_p:e}"));
        assert_eq!(peaks.len(), peaks_el.len());
        assert_eq!(ev.len(), ev_el.len(), "k_p = {k_p:e}: event count");
        let df = peaks
            .iter()
            .zip(&peaks_el)
            .map(|(a, b)| rel(*a, *b))
            .fold(0.0, f64::max);
        let dt = ev
            .iter()
            .zip(&ev_el)
            .map(|(a, b)| {
                assert_eq!(a.0, b.0, "k_p = {k_p:e}: event sequence");
                (a.1 - b.1).abs()
            })
            .fold(0.0, f64::max);
        let tau = c_e / k_p;
        let lag = jumps
            .iter()
            .map(|&(f0, s)| s * tau * (1.0 + f0 / (s * tau)).ln() / f0)
            .fold(0.0, f64::max);
        let ratios = last.map(|(f, t, _)| (f / df, t / dt));
        let agreement = df / lag;
        eprintln!(
            "k_p = {k_p:e}: max rel. peak-force difference {df:.3e} (lag law {lag:.3e}, ratio \
             {:.3}), max event-time difference {dt:.3e} s = {:.3} τ, shrink factors (force, time) \
             {ratios:?}, {} steps",
            agreement,
            dt / tau,
            c.steps
        );
        if let Some((rf, rt)) = ratios {
            assert!(
                (5.0..12.5).contains(&rf),
                "k_p = {k_p:e}: force shrink {rf}"
            );
            assert!((8.0..12.5).contains(&rt), "k_p = {k_p:e}: time shrink {rt}");
        }
        assert!(
            (0.75..1.25).contains(&agreement),
            "k_p = {k_p:e}: {df:e} vs lag law {lag:e}"
        );
        last = Some((df, dt, agreement));
        if k_p == 1e12 {
            assert!(dt < 2.0 * tau, "k_p = 1e12: {dt:e} s");
        }
    }
}

/// At every elastic-soil touchdown: the force jump `F0` and its initial rate of fall
/// `s = -F_b'(0+) = -(k_e z1' + c_e z1'')`, from the state just after the jump.
struct TouchdownRates {
    k_e: f64,
    c_e: f64,
    jumps: Vec<(f64, f64)>,
}

impl Observer for TouchdownRates {
    fn on_event(
        &mut self,
        e: &EventRecord,
        _b: &compactor_core::model::PlateState,
        a: &compactor_core::model::PlateState,
    ) {
        if e.kind == EventKind::Touchdown {
            let rate = self.k_e * a.v1_m_s + self.c_e * a.a1_m_s2;
            self.jumps.push((a.soil_force_n, -rate));
        }
    }
}

/// Test 7: The default initial state is MODEL.md's static equilibrium, recomputed here from the
/// parameters alone: `F_b = (m_b + m_e + m_f + m_a) g`, `k_r (z2 - z1) = (m_f + m_a) g`,
/// `z_e = F_b/k_e`, `z_p = F_b/k_p` (0 for elastic soil), `z1 = z_e + z_p` (no gap), at rest, no
/// acceleration, phase U for `φ0 = 0`. Tolerance: relative 1e-14, a few ulp (each quantity is one
/// or two roundings from the parameters).
///
/// The load mode "force" must give the same static state (bit for bit: the weight is the same) but
/// different dynamics, because the frame inertia is `m_f` only: the exact values are checked
/// against closed forms in tests 1 and 2 (both modes); here, with the exciter on, the frame
/// amplitude over the first periods must differ between the modes.
#[test]
fn initial_state_is_the_static_equilibrium_and_load_mode_force_differs_only_in_dynamics() {
    let ulp = 1e-14;
    for name in ["frame1", "frame2", "frame3"] {
        for k_p in ["k_p=inf", "k_p=3e8"] {
            for m_a in [0.0, 250.0, 3000.0] {
                let mut states = Vec::new();
                let mut frame_p2p = Vec::new();
                for mode in ["mass", "force"] {
                    let ov = [
                        k_p.into(),
                        format!("m_a={m_a}"),
                        format!("load.mode={mode}"),
                    ];
                    let p = Scenario::bundled_with_overrides(name, &ov).unwrap().params;
                    let m = &p.machine;
                    let w = (m.plate_mass_kg + m.eccentric_mass_kg + m.frame_mass_kg + m_a) * G;
                    let w2 = (m.frame_mass_kg + m_a) * G;
                    let (k_e, k_r) = (p.soil.stiffness_n_per_m, m.buffer_stiffness_n_per_m);
                    let mut sim = Simulation::new(&p, Default::default()).unwrap();
                    let s = sim.state();
                    let ctx = format!("{name} {ov:?}");
                    assert!(
                        rel(s.soil_force_n, w) < ulp,
                        "{ctx}: F_b {}",
                        s.soil_force_n
                    );
                    assert!(rel(k_r * (s.z2_m - s.z1_m), w2) < ulp, "{ctx}: buffer");
                    assert!(rel(s.z_e_m, w / k_e) < ulp, "{ctx}: z_e");
                    match p.soil.plastic_stiffness_n_per_m {
                        Some(kp) => assert!(rel(s.z_p_m, w / kp) < ulp, "{ctx}: z_p"),
                        None => assert_eq!(s.z_p_m, 0.0, "{ctx}: z_p"),
                    }
                    assert!(rel(s.z1_m, s.z_e_m + s.z_p_m) < ulp, "{ctx}: z1");
                    assert_eq!((s.v1_m_s, s.v2_m_s, s.t_s), (0.0, 0.0, 0.0), "{ctx}");
                    // Accelerations: force residuals of a few ulp of the weight.
                    assert!(
                        s.a1_m_s2.abs() < 1e-11 && s.a2_m_s2.abs() < 1e-11,
                        "{ctx}: {s:?}"
                    );
                    assert_eq!(s.phase, Phase::Unloading, "{ctx}");
                    assert_eq!(s.gap_m, 0.0, "{ctx}");
                    assert!(
                        rel(
                            s.soil_force_n,
                            w - s.exciter_force_n
                                - s.a1_m_s2 * m.lower_mass_kg()
                                - s.a2_m_s2 * p.frame_inertia_kg()
                        ) < ulp,
                        "{ctx}: eq. 5"
                    );
                    states.push(sim.raw_state());
                    let mut st = PeriodStats::default();
                    sim.run_periods(5, &mut st).unwrap();
                    frame_p2p.push(
                        st.periods()
                            .iter()
                            .map(|q| q.frame_p2p_m)
                            .fold(0.0, f64::max),
                    );
                }
                assert_eq!(
                    states[0], states[1],
                    "{name} {k_p} m_a={m_a}: same static state"
                );
                let d = rel(frame_p2p[1], frame_p2p[0]);
                if m_a > 0.0 {
                    assert!(d > 0.1, "{name} {k_p} m_a={m_a}: frame p2p {frame_p2p:?}");
                } else {
                    assert_eq!(
                        frame_p2p[0], frame_p2p[1],
                        "{name}: m_a = 0, modes coincide"
                    );
                }
            }
        }
    }
    // An exciter that starts by pushing the plate down (φ0 = 270°) starts plastic soil in L,
    // at the same force (docs/model.md §4).
    let p = Scenario::bundled_with_overrides("frame1", &["phi0=270".into()])
        .unwrap()
        .params;
    let s = Simulation::new(&p, Default::default()).unwrap().state();
    assert_eq!(s.phase, Phase::Loading);
    assert!(rel(s.soil_force_n, p.total_weight_n()) < ulp);
}

/// Soil force and plastic settlement seen at every step end and event.
#[derive(Default)]
struct TensionWatch {
    min_force_n: f64,
    z_p_m: Vec<f64>,
}

impl Observer for TensionWatch {
    fn on_step(&mut self, step: &StepView<'_>) {
        let s = step.state_at(step.t_end_s);
        self.min_force_n = self.min_force_n.min(s.soil_force_n);
        self.z_p_m.push(s.z_p_m);
    }
    fn on_event(
        &mut self,
        e: &EventRecord,
        before: &compactor_core::model::PlateState,
        after: &compactor_core::model::PlateState,
    ) {
        // A located lift-off lies a sliver past the root of F_b: only `after` counts there.
        if e.kind != EventKind::LiftOff {
            self.min_force_n = self.min_force_n.min(before.soil_force_n);
        }
        self.min_force_n = self.min_force_n.min(after.soil_force_n);
        self.z_p_m.push(after.z_p_m);
    }
}

fn frame1_with(ov: &[&str]) -> ModelParams {
    let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
    Scenario::bundled_with_overrides("frame1", &ov)
        .unwrap()
        .params
}

/// A phase of a whole number of turns (`sin(2π)` is not 0 in floating point) starts as phase 0:
/// the phase is reduced modulo a turn and the starting soil phase follows the force's actual
/// motion, so there is no tension, settlement never reverses and events happen. The largest
/// phase accepted (1e6 degrees) runs as well; beyond it the scenario is refused.
#[test]
fn phase_a_multiple_of_a_turn_starts_without_tension() {
    let refused = Scenario::bundled_with_overrides("frame1", &["phi0=1e300".to_string()]);
    assert!(refused.is_err(), "{refused:?}");
    for phi0 in ["360", "-360", "720", "1e6", "-1e6", "0", "180", "270"] {
        let p = frame1_with(&[&format!("phi0={phi0}")]);
        let mut sim = Simulation::new(&p, Default::default()).unwrap();
        let mut watch = TensionWatch::default();
        let mut stats = PeriodStats::default();
        sim.run_periods(5, &mut (&mut watch, &mut stats)).unwrap();
        let falls = watch.z_p_m.windows(2).filter(|w| w[1] < w[0]).count();
        let peak = stats
            .periods()
            .iter()
            .map(|q| q.peak_force_n)
            .fold(0.0, f64::max);
        let min = stats
            .periods()
            .iter()
            .map(|q| q.min_force_n)
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "phi0 = {phi0}: min F_b {:.3e} N (stats {min:.3e}), peak {peak:.3e} N, {} events, z_p fell {falls} times",
            watch.min_force_n,
            sim.counts().events()
        );
        assert!(
            watch.min_force_n >= -FORCE_FLOOR_N,
            "phi0 = {phi0}: tension {}",
            watch.min_force_n
        );
        assert!(
            min >= -FORCE_FLOOR_N,
            "phi0 = {phi0}: PeriodStats min {min}"
        );
        assert_eq!(falls, 0, "phi0 = {phi0}: plastic settlement reversed");
        assert!(
            sim.counts().events() > 5,
            "phi0 = {phi0}: {:?}",
            sim.counts()
        );
        assert!(
            peak > 1.5 * p.total_weight_n(),
            "phi0 = {phi0}: exciter dead? peak {peak}"
        );
    }
}

/// A phase of a whole turn is the same run as phase 0, to the bit after reduction
/// (asked: 1e-9 relative).
#[test]
fn phase_360_degrees_is_the_run_of_phase_0() {
    let run = |phi0: &str| {
        let p = frame1_with(&[&format!("phi0={phi0}")]);
        let mut sim = Simulation::new(&p, Default::default()).unwrap();
        let mut strobe = compactor_core::simulate::Stroboscope::default();
        sim.run_periods(20, &mut strobe).unwrap();
        strobe.samples
    };
    let zero = run("0");
    for phi0 in ["360", "-360", "720"] {
        let other = run(phi0);
        assert_eq!(zero.len(), other.len());
        for ((_, a), (_, b)) in zero.iter().zip(&other) {
            for i in 0..a.len() {
                assert!(
                    (a[i] - b[i]).abs() <= 1e-9 * a[i].abs().max(1e-12),
                    "phi0 = {phi0}: component {i}: {} vs {}",
                    a[i],
                    b[i]
                );
            }
        }
    }
}

/// The per-period minimum soil force is the true minimum, not clamped to 0. A run deliberately
/// started in L with the soil in tension (`F_L = -20 kN`, a state no event law produces) is
/// reported with that tension. (Starting in L while the force falls produces no tension: the
/// peak event's dead band fires at once.)
#[test]
fn min_force_reports_tension_when_there_is_some() {
    let p = frame1_with(&["phi0=0"]);
    let model = compactor_core::model::PlateModel::new(&p);
    let (mut y0, _) = model.equilibrium();
    y0[compactor_core::model::idx::FL] = -2.0e4;
    let mut sim = Simulation::with_state(&p, Default::default(), 0.0, y0, Phase::Loading).unwrap();
    let mut watch = TensionWatch::default();
    let mut stats = PeriodStats::default();
    sim.run_periods(1, &mut (&mut watch, &mut stats)).unwrap();
    let fig = stats.periods()[0];
    eprintln!(
        "forced L start: min F_b {:.3e} N, PeriodStats min {:.3e} N",
        watch.min_force_n, fig.min_force_n
    );
    assert!(watch.min_force_n < -1e3, "{}", watch.min_force_n);
    assert!(fig.min_force_n < -1e3, "{fig:?}");
    let totals = compactor_core::simulate::PeriodTotals::of(stats.periods());
    assert_eq!(totals.min_force_n, fig.min_force_n);
}

/// A cell that cannot be integrated says so up front, naming the value.
#[test]
fn absurd_time_scales_are_refused_naming_the_key() {
    for (ov, key) in [
        ("k_e=1e20", "soil.stiffness_n_per_m"),
        ("k_r=1e30", "machine.buffer_stiffness_n_per_m"),
        ("f=1e-6", "exciter.freq_hz"),
        ("c_e=1e-3", "soil.damping_ns_per_m"),
        ("c_r=1e12", "machine.buffer_damping_ns_per_m"),
    ] {
        let err = Scenario::bundled_with_overrides("frame1", &[ov.to_string()]).unwrap_err();
        let msg = err.to_string();
        eprintln!("{ov}: {msg}");
        assert!(msg.contains(key), "{ov}: {msg}");
        assert!(msg.contains("steps per exciter period"), "{ov}: {msg}");
    }
    let mut p = frame1_with(&[]);
    p.exciter.phase_rad = f64::NAN;
    let err = p.validate().unwrap_err();
    assert_eq!(err.field, "exciter.phase_deg");
    p.exciter.phase_rad = f64::INFINITY;
    assert_eq!(p.validate().unwrap_err().field, "exciter.phase_deg");
}

/// The time-scale check refuses nothing the project maps: k_e 2.5e7..1.5e8 N/m, any k_p
/// (elastic included), f 1..200 Hz, m_a 0..10000 kg, in both load modes, and the bundled frames.
#[test]
fn time_scale_check_accepts_the_mapped_ranges() {
    for frame in ["frame1", "frame2", "frame3"] {
        for k_e in ["2.5e7", "1.5e8"] {
            for k_p in ["inf", "1e15", "3e8"] {
                for f in ["1", "200"] {
                    for m_a in ["0", "10000"] {
                        for mode in ["mass", "force"] {
                            let ov: Vec<String> = [
                                format!("k_e={k_e}"),
                                format!("k_p={k_p}"),
                                format!("f={f}"),
                                format!("m_a={m_a}"),
                                format!("load.mode={mode}"),
                            ]
                            .into();
                            let r = Scenario::bundled_with_overrides(frame, &ov);
                            assert!(r.is_ok(), "{frame} {ov:?}: {}", r.unwrap_err());
                        }
                    }
                }
            }
        }
    }
}

/// The per-period step budget stops a run quickly with an error naming the setting.
#[test]
fn step_budget_per_period_stops_the_run() {
    let p = frame1_with(&["m_a=250"]);
    let tol = compactor_core::ode::Tolerances {
        max_steps_per_period: 20,
        ..Default::default()
    };
    let mut sim = Simulation::new(&p, tol).unwrap();
    let err = sim.run_periods(10, &mut ()).unwrap_err();
    let msg = err.to_string();
    eprintln!("{msg}");
    assert!(
        msg.contains("max_steps_per_period") && msg.contains("period 0"),
        "{msg}"
    );
    // The default budget is far above what a period needs.
    let mut sim = Simulation::new(&p, Default::default()).unwrap();
    sim.run_periods(10, &mut ()).unwrap();
}
