//! Test 4: the energy balance of docs/model.md §6 closes period by period.
//!
//! The model is wrapped in [`EnergyModel`], which adds four quadratures to the state (exciter work
//! `W_ex = ∫ -F_ex z1' dt`, buffer dissipation `D_r = ∫ c_r (z1' - z2')² dt`, soil dashpot
//! dissipation `D_e = ∫ c_e z_e'² dt`, plastic work `W_p = ∫ F_b z_p' dt`) and forwards events and
//! resets to the model; the same Dormand–Prince integrator drives it, stopping on every period
//! boundary. Per period the balance
//!
//! ```text
//! W_ex = ΔK + ΔV_g + ΔV_r + ΔV_e + D_r + D_e + W_p
//! ```
//!
//! (`K` kinetic, `V_g` gravity, `V_r = ½ k_r (z1 - z2)²`, `V_e = ½ k_e z_e²`) holds only if the
//! model's forces are consistent with one another: a wrong sign or factor in the buffer force, the
//! soil law of any phase, the L-phase series spring or an event reset breaks it. The powers are
//! computed from MODEL.md's formulas, not from the model's internals (only `z_e'` and `z_p'` are
//! read from the model's right-hand side, because they *are* the soil law under test).
//!
//! Tolerance: at the default tolerances (rtol 1e-8) the residual relative to the period's exciter
//! work must be below 1e-6, the issue's figure. It is integration error: periods spent in flight
//! (steps capped at T/8, far below the error tolerance) close to ~5e-9, periods with a contact
//! phase (every step there is tolerance-limited: 1e-8 of a 1 m/s plate velocity is already 3e-6 J of
//! kinetic energy per step) to a few 1e-7, so 1e-6 holds with a margin of about 1.3 on the lift-off
//! runs. The same runs at rtol 1e-11 must close to 1e-8: the residual falls in proportion to the
//! tolerance, where a missing or wrong term would leave a floor (see the last test, where leaving
//! out `D_e` gives a residual of order 1). The event resets move `z_e` by at most the located gap
//! (~1e-12 s times the approach speed), far below all this.
//!
//! Also checked: the model's own soil work `W_soil = ∫ F_b z1' dt` (state 7) grows per period by
//! `ΔV_e + D_e + W_p`, the energy that went into the soil.

use compactor_core::model::{idx, PlateModel};
use compactor_core::ode::{Dopri5, StepResult, Tolerances};
use compactor_core::{LoadMode, ModelParams, Scenario};
use compactor_tests::*;

/// One period's energy terms, J.
#[derive(Debug, Clone, Copy)]
struct Balance {
    w_ex: f64,
    d_mech: f64,
    d_r: f64,
    d_e: f64,
    w_p: f64,
    d_soil_work: f64,
    d_v_e: f64,
}

impl Balance {
    fn residual(&self) -> f64 {
        self.w_ex - (self.d_mech + self.d_r + self.d_e + self.w_p)
    }
    fn soil_residual(&self) -> f64 {
        self.d_soil_work - (self.d_v_e + self.d_e + self.w_p)
    }
}

/// Runs `n` periods from the static equilibrium; returns the per-period balances and the
/// number of events of each kind (peak, valley, lift-off, touchdown).
fn run(p: &ModelParams, tol: Tolerances, n: u64) -> (Vec<Balance>, [u64; 4]) {
    let mut model = PlateModel::new(p);
    let (y0, phase) = model.equilibrium();
    model.set_phase(phase);
    let mut sys = EnergyModel { model };
    let mut y = [0.0; ENERGY_LEN];
    y[..y0.len()].copy_from_slice(&y0);
    let period = p.exciter.period_s();
    // As the Simulation driver: the step is capped at T/8.
    let tol = Tolerances {
        h_max_s: period / 8.0,
        ..tol
    };
    let mut solver = Dopri5::<ENERGY_LEN>::new(tol).unwrap();
    solver.reset(&sys, 0.0, y).unwrap();
    let mut counts = [0u64; 4];
    let mut out = Vec::new();
    let mut prev = *solver.y();
    for k in 1..=n {
        let t_stop = k as f64 * period;
        loop {
            match solver.step(&mut sys, t_stop).unwrap() {
                StepResult::Done => break,
                StepResult::Event { index, .. } => counts[index] += 1,
                StepResult::Step { .. } => {}
            }
        }
        assert_eq!(solver.t(), t_stop);
        let cur = *solver.y();
        let ve = |y: &[f64; ENERGY_LEN]| 0.5 * p.soil.stiffness_n_per_m * y[idx::ZE] * y[idx::ZE];
        out.push(Balance {
            w_ex: cur[eidx::W_EX] - prev[eidx::W_EX],
            d_mech: sys.mechanical_energy(&cur) - sys.mechanical_energy(&prev),
            d_r: cur[eidx::D_R] - prev[eidx::D_R],
            d_e: cur[eidx::D_E] - prev[eidx::D_E],
            w_p: cur[eidx::W_P] - prev[eidx::W_P],
            d_soil_work: cur[idx::WSOIL] - prev[idx::WSOIL],
            d_v_e: ve(&cur) - ve(&prev),
        });
        prev = cur;
    }
    (out, counts)
}

/// Worst per-period residuals relative to `W_ex`: (balance, soil work), and the worst absolute
/// balance residual in J.
fn worst(bal: &[Balance]) -> (f64, f64, f64) {
    bal.iter().fold((0.0, 0.0, 0.0), |(a, b, c), x| {
        (
            f64::max(a, x.residual().abs() / x.w_ex.abs()),
            f64::max(b, x.soil_residual().abs() / x.w_ex.abs()),
            f64::max(c, x.residual().abs()),
        )
    })
}

/// Runs at the default tolerances (rtol 1e-8) and demands the issue's 1e-6; runs again at
/// rtol 1e-11 and demands 1e-8: the residual must fall with the tolerance (it is integration
/// error, about proportional to rtol), where a modelling error would leave a floor.
fn check(name: &str, p: &ModelParams, n: u64, expect: impl Fn(&[u64; 4]) -> bool) {
    for (rtol, limit) in [(1e-8, 1e-6), (1e-11, 1e-8)] {
        let (bal, counts) = run(p, tol(rtol), n);
        assert!(expect(&counts), "{name}: event counts {counts:?}");
        let (w, ws, wa) = worst(&bal);
        let last = bal.last().unwrap();
        eprintln!(
            "{name}, rtol {rtol:e}: {n} periods, events (peak, valley, lift-off, touchdown) \
             {counts:?}; worst residual {w:.2e} of W_ex ({wa:.2e} J), soil-work residual \
             {ws:.2e}; last period W_ex = {:.3} J, ΔE_mech = {:.3} J, D_r = {:.3} J, \
             D_e = {:.3} J, W_p = {:.3} J",
            last.w_ex, last.d_mech, last.d_r, last.d_e, last.w_p
        );
        for (k, b) in bal.iter().enumerate() {
            assert!(b.w_ex > 0.0, "{name}: period {k}: {b:?}");
            let r = b.residual().abs() / b.w_ex;
            assert!(
                r < limit,
                "{name}, rtol {rtol:e}: period {k}: residual {r:e}: {b:?}"
            );
            let r = b.soil_residual().abs() / b.w_ex;
            assert!(
                r < limit,
                "{name}, rtol {rtol:e}: period {k}: soil-work {r:e}: {b:?}"
            );
        }
    }
}

/// Lift-off every period or every other one, plastic soil: frame 1 at `m_a = 250 kg` (the double
/// jump), 100 periods. Every event kind except the valley occurs.
#[test]
fn energy_balance_closes_with_lift_off_on_plastic_soil() {
    let p = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()])
        .unwrap()
        .params;
    check("frame1 m_a=250", &p, 100, |c| {
        c[0] > 40 && c[2] > 40 && c[3] > 40
    });
}

/// The same on elastic soil, where the touchdown is the Kelvin–Voigt impact (a force jump): the
/// velocities stay continuous, so no energy may appear or vanish at the jump.
#[test]
fn energy_balance_closes_with_lift_off_on_elastic_soil() {
    let p = Scenario::bundled_with_overrides("frame1", &["m_a=250".into(), "k_p=inf".into()])
        .unwrap()
        .params;
    check("frame1 m_a=250 k_p=inf", &p, 100, |c| {
        c[2] > 40 && c[3] > 40
    });
}

/// Continuous contact, on plastic soil (so the force cycles through L and U with peak and valley
/// events and the plastic spring works every period) and on elastic soil (the linear case of
/// test 1): frame-1 soil, 30 Hz, `m_a = 3000 kg`, both load modes. No lift-off may occur.
#[test]
fn energy_balance_closes_in_continuous_contact() {
    let (k_e, c_e) = frame1_soil_springs();
    for mode in [LoadMode::Mass, LoadMode::Force] {
        let p = wbb_params(k_e, c_e, Some(1.2e8), 3000.0, mode, 30.0);
        check(&format!("contact plastic {mode:?}"), &p, 100, |c| {
            c[0] > 90 && c[1] > 90 && c[2] == 0 && c[3] == 0
        });
        let p = wbb_params(k_e, c_e, None, 3000.0, mode, 30.0);
        check(&format!("contact elastic {mode:?}"), &p, 100, |c| {
            c.iter().all(|&n| n == 0)
        });
    }
}

/// The bookkeeping itself can fail: dropping the soil dashpot's dissipation breaks the balance by
/// orders of magnitude more than the tolerance (a guard against a vacuous comparison).
#[test]
fn energy_balance_without_a_term_does_not_close() {
    let p = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()])
        .unwrap()
        .params;
    let (bal, _) = run(&p, Tolerances::default(), 20);
    let worst = bal
        .iter()
        .map(|b| (b.residual() + b.d_e).abs() / b.w_ex)
        .fold(0.0, f64::max);
    assert!(worst > 1e-2, "{worst}");
}

/// The drive power figure (`PeriodFigures::exciter_energy_j`, Gauss–Legendre on the dense
/// output) against physics, in two steady periodic states (frame 1 at `m_a = 1000 kg`, periodic
/// loss of contact; the frame-1 soil at 30 Hz under 3000 kg, continuous contact), over the last 5
/// of 300 periods:
///
/// 1. it equals the exciter work `W_ex` that [`EnergyModel`] integrates as an ODE state (a
///    different quadrature on a different step sequence) to 1e-6 of `W_ex`;
/// 2. it closes the steady-state balance of docs/model.md §6, `W_ex + W Δs = ΔW_soil + D_r`, with
///    `ΔW_soil` and `Δs` (the plastic settlement of the period) from `PeriodStats` and the
///    buffer dissipation `D_r` from `EnergyModel`, to 1e-6 of `W_ex` (measured: 2e-9 and 2e-8;
///    what is left of the transient plus integration error).
///
/// The gravity term `W Δs` matters: the machine sinks with the settling soil and gravity does
/// work. Without it, "exciter energy = soil energy + buffer dissipation" misses by
/// `W Δs / W_ex`, which must be far above the tolerance in the plastic cases (so the test
/// distinguishes the two statements).
#[test]
fn exciter_energy_per_period_closes_the_steady_state_balance() {
    use compactor_core::simulate::{PeriodStats, Simulation};
    let (k_e, c_e) = frame1_soil_springs();
    let cases = [
        (
            "frame1 m_a=1000",
            Scenario::bundled_with_overrides("frame1", &["m_a=1000".into()])
                .unwrap()
                .params,
        ),
        (
            "contact 30 Hz m_a=3000",
            wbb_params(k_e, c_e, Some(1.2e8), 3000.0, LoadMode::Mass, 30.0),
        ),
    ];
    let n = 300;
    for (name, p) in cases {
        let (bal, _) = run(&p, Tolerances::default(), n);
        let mut sim = Simulation::new(&p, Tolerances::default()).unwrap();
        let mut stats = PeriodStats::default();
        sim.run_periods(n, &mut stats).unwrap();
        let w = p.total_weight_n();
        let pairs = stats.periods().iter().zip(&bal).enumerate();
        for (k, (f, b)) in pairs.skip((n - 5) as usize) {
            let r1 = (f.exciter_energy_j - b.w_ex).abs() / b.w_ex;
            assert!(
                r1 < 1e-6,
                "{name}: period {k}: PeriodStats {} J vs EnergyModel {} J ({r1:e})",
                f.exciter_energy_j,
                b.w_ex
            );
            let gravity = w * f.plastic_settlement_m;
            let r2 = (f.exciter_energy_j + gravity - f.soil_energy_j - b.d_r).abs() / b.w_ex;
            let naive = (f.exciter_energy_j - f.soil_energy_j - b.d_r).abs() / b.w_ex;
            eprintln!(
                "{name}: period {k}: W_ex {:.4} J, ΔW_soil {:.4} J, D_r {:.4} J, W Δs {:.4} J; \
                 balance residual {r2:.1e}, without W Δs {naive:.1e}; vs EnergyModel {r1:.1e}",
                f.exciter_energy_j, f.soil_energy_j, b.d_r, gravity
            );
            assert!(r2 < 1e-6, "{name}: period {k}: residual {r2:e}");
            assert!(
                naive > 1e-3,
                "{name}: period {k}: W Δs is only {naive:e} of W_ex"
            );
        }
    }
}
