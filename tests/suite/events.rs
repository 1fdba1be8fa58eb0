//! Test 5: event times converge as the tolerance tightens, and the soil force is continuous
//! across every event (except the Kelvin–Voigt impact of elastic soil, which must have its
//! closed-form size).

use compactor_core::model::{EventKind, PlateState};
use compactor_core::simulate::{EventLog, EventRecord, Observer, Simulation};
use compactor_core::{ModelParams, Scenario};
use compactor_tests::*;

/// Every event with the full states just before and just after its reset.
#[derive(Default)]
struct Transitions {
    all: Vec<(EventRecord, PlateState, PlateState)>,
}

impl Observer for Transitions {
    fn on_event(&mut self, e: &EventRecord, before: &PlateState, after: &PlateState) {
        self.all.push((*e, *before, *after));
    }
}

fn frame1(ov: &[&str]) -> ModelParams {
    let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
    Scenario::bundled_with_overrides("frame1", &ov)
        .unwrap()
        .params
}

/// Lift-off and touchdown times of a 50-period run.
fn contact_events(p: &ModelParams, rtol: f64) -> Vec<(EventKind, f64)> {
    let mut sim = Simulation::new(p, tol(rtol)).unwrap();
    let mut log = EventLog::default();
    sim.run_periods(50, &mut log).unwrap();
    log.events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::LiftOff | EventKind::Touchdown))
        .map(|e| (e.kind, e.t_s))
        .collect()
}

/// Frame 1 at `m_a = 250 kg` (the double jump: a lift-off and a touchdown every other period),
/// plastic and elastic soil, 50 periods at rtol = atol = 1e-8 (the default) and 1e-11: the same
/// event sequence, and every lift-off and touchdown time agrees to 1e-9 s (the figure; the
/// root finder itself brackets each time to 1e-12 s, so what is measured is how far the
/// integration error at rtol 1e-8 moves the events after 50 periods). The last events of the run
/// are reported.
#[test]
fn lift_off_and_touchdown_times_converge_with_the_tolerance() {
    for (name, p) in [
        ("plastic", frame1(&["m_a=250"])),
        ("elastic", frame1(&["m_a=250", "k_p=inf"])),
    ] {
        let coarse = contact_events(&p, 1e-8);
        let fine = contact_events(&p, 1e-11);
        assert!(coarse.len() >= 40, "{name}: {} events", coarse.len());
        assert_eq!(coarse.len(), fine.len(), "{name}: event count");
        let mut worst = 0.0f64;
        for (a, b) in coarse.iter().zip(&fine) {
            assert_eq!(a.0, b.0, "{name}: event sequence");
            worst = worst.max((a.1 - b.1).abs());
        }
        let last: Vec<String> = coarse[coarse.len() - 4..]
            .iter()
            .zip(&fine[fine.len() - 4..])
            .map(|(a, b)| format!("{:?} {:.9} s (Δ {:.1e} s)", a.0, b.1, a.1 - b.1))
            .collect();
        eprintln!(
            "{name}: {} lift-offs/touchdowns, max |Δt| (rtol 1e-8 vs 1e-11) = {worst:.2e} s; \
             last: {last:?}",
            coarse.len()
        );
        assert!(worst < 1e-9, "{name}: event times differ by {worst:e} s");
    }
}

/// Continuity of `F_b` across every event, on runs that produce all four kinds: frame 1 at
/// `m_a = 250 kg` (peaks, lift-offs, touchdowns) and in continuous contact (frame-1 soil, 30 Hz,
/// `m_a = 3000 kg`: peaks and valleys every period), plastic soil.
///
/// Tolerance [`FORCE_FLOOR_N`] = 1e-3 N (1e-8 of the peak force): each event is located to
/// `Δt <= 1e-12 s` on the interpolant, and the event functions are `F_b` itself (lift-off) or
/// `∝ F_b'` (peak, valley: `F_b` is stationary there), so the force on the two sides of a reset may
/// differ by at most `|F_b'| Δt`, below 1e-4 N here; a reset that got the force wrong would be off
/// by newtons to kilonewtons. Positions and velocities must not change at all (the resets touch
/// only `z_e` and `F_L`), `z_e` by at most the located gap (1e-12 s times a few m/s), and the plate
/// acceleration follows the force.
#[test]
fn soil_force_is_continuous_across_every_event_on_plastic_soil() {
    let (k_e, c_e) = frame1_soil_springs();
    for (name, p) in [
        ("frame1 m_a=250", frame1(&["m_a=250"])),
        (
            "contact",
            wbb_params(k_e, c_e, Some(1.2e8), 3000.0, Default::default(), 30.0),
        ),
    ] {
        let mut sim = Simulation::new(&p, Default::default()).unwrap();
        let mut tr = Transitions::default();
        sim.run_periods(50, &mut tr).unwrap();
        let mut kinds = [0usize; 4];
        let (mut df, mut dze, mut da) = (0.0f64, 0.0f64, 0.0f64);
        for (e, b, a) in &tr.all {
            kinds[EventKind::ALL.iter().position(|k| *k == e.kind).unwrap()] += 1;
            assert_eq!(e.force_before_n, b.soil_force_n);
            assert_eq!(e.force_after_n, a.soil_force_n);
            df = df.max((a.soil_force_n - b.soil_force_n).abs());
            dze = dze.max((a.z_e_m - b.z_e_m).abs());
            da = da.max((a.a1_m_s2 - b.a1_m_s2).abs());
            assert_eq!(
                (b.z1_m, b.z2_m, b.v1_m_s, b.v2_m_s, b.z_p_m),
                (a.z1_m, a.z2_m, a.v1_m_s, a.v2_m_s, a.z_p_m),
                "{name}: {e:?}"
            );
            assert!(
                (a.soil_force_n - b.soil_force_n).abs() <= FORCE_FLOOR_N,
                "{name}: {e:?}"
            );
            assert!((a.z_e_m - b.z_e_m).abs() < 1e-11, "{name}: {e:?}");
        }
        eprintln!(
            "{name}: events (peak, valley, lift-off, touchdown) {kinds:?}; max |ΔF_b| = {df:.2e} N, \
             max |Δz_e| = {dze:.2e} m, max |Δz1''| = {da:.2e} m/s²"
        );
        assert!(
            da <= FORCE_FLOOR_N / p.machine.lower_mass_kg() + 1e-9,
            "{name}: {da}"
        );
        if name == "contact" {
            assert!(
                kinds[0] >= 49 && kinds[1] >= 49 && kinds[2] == 0,
                "{kinds:?}"
            );
        } else {
            assert!(
                kinds[0] >= 20 && kinds[2] >= 20 && kinds[3] >= 20,
                "{kinds:?}"
            );
        }
    }
}

/// On elastic soil `F_b` is continuous at lift-off, and at touchdown it jumps from 0 to the
/// Kelvin–Voigt impact force `c_e z1' + k_e z_e` of the instant (docs/model.md §2), computed here
/// from the state *before* the reset (the surface still relaxing, `z_e' = -(k_e/c_e) z_e`, so
/// this is `c_e (z1' - z_e')`, `c_e` times the approach speed). Tolerance: relative 1e-9; the
/// reset closes the located gap (≤ 1e-12 s times the approach speed) and changes `k_e z_e` by
/// < 1e-4 N, 1e-9 of a jump of ~100 kN. The jump must be large (the check is not vacuous), and
/// the velocities continuous.
#[test]
fn elastic_touchdown_jump_is_the_kelvin_voigt_impact() {
    let p = frame1(&["m_a=250", "k_p=inf"]);
    let (k_e, c_e) = (p.soil.stiffness_n_per_m, p.soil.damping_ns_per_m);
    let mut sim = Simulation::new(&p, Default::default()).unwrap();
    let mut tr = Transitions::default();
    sim.run_periods(50, &mut tr).unwrap();
    let (mut n_td, mut worst, mut smallest) = (0, 0.0f64, f64::INFINITY);
    let mut lift_df = 0.0f64;
    for (e, b, a) in &tr.all {
        assert_eq!((b.v1_m_s, b.v2_m_s), (a.v1_m_s, a.v2_m_s));
        match e.kind {
            EventKind::Touchdown => {
                n_td += 1;
                assert_eq!(b.soil_force_n, 0.0);
                let approach = b.v1_m_s + k_e / c_e * b.z_e_m;
                assert!(approach > 0.0, "{e:?}");
                let expect = c_e * b.v1_m_s + k_e * b.z_e_m;
                let r = rel(a.soil_force_n, expect);
                worst = worst.max(r);
                smallest = smallest.min(a.soil_force_n);
                assert!(r < 1e-9, "{e:?}: {} vs {expect}", a.soil_force_n);
                assert!(rel(expect, c_e * approach) < 1e-12);
            }
            EventKind::LiftOff => {
                lift_df = lift_df.max((a.soil_force_n - b.soil_force_n).abs());
                assert!(
                    (a.soil_force_n - b.soil_force_n).abs() <= FORCE_FLOOR_N,
                    "{e:?}"
                );
            }
            other => panic!("no {other:?} on elastic soil"),
        }
    }
    eprintln!(
        "elastic: {n_td} touchdowns, jump = c_e z1' + k_e z_e to {worst:.2e} relative, smallest \
         jump {smallest:.0} N; max |ΔF_b| at lift-off {lift_df:.2e} N"
    );
    assert!(n_td >= 20 && smallest > 1e3, "{n_td} {smallest}");
}

/// The most negative soil force anywhere in contact (32 dense-output points per step in L or U),
/// and every force-valley event that started the plastic spring at a negative force.
#[derive(Default)]
struct TensionWatch {
    min_force: (f64, f64),
    negative_valleys: Vec<(f64, f64)>,
}

impl Observer for TensionWatch {
    fn on_step(&mut self, step: &compactor_core::simulate::StepView<'_>) {
        if step.phase == compactor_core::model::Phase::Flight {
            return;
        }
        for j in 0..=32 {
            let t = step.t_start_s + (step.t_end_s - step.t_start_s) * j as f64 / 32.0;
            let f = step.state_at(t).soil_force_n;
            if f < self.min_force.0 {
                self.min_force = (f, t);
            }
        }
    }
    fn on_event(&mut self, e: &EventRecord, _b: &PlateState, a: &PlateState) {
        if e.kind == EventKind::ForceValley && a.soil_force_n < 0.0 {
            self.negative_valleys.push((e.t_s, a.soil_force_n));
        }
    }
}

/// A grazing lift-off must not be missed: the soil cannot pull, so in contact `F_b` may not fall
/// below zero by more than the event-location overshoot ([`FORCE_FLOOR_N`] = 1e-3 N, against
/// ~1e-5 N measured at located lift-offs) anywhere, and a force valley may not re-arm the plastic
/// spring at a negative force. Near the boundary between continuous contact and loss of contact
/// the force minimum of a period just touches zero: `F_b` dips below zero for a few tens of
/// microseconds, a double root of the lift-off function inside one step, which needs a
/// micro-flight (a lift-off and a touchdown).
///
/// Reproductions (WBB 530 on the frame-1 soil rounded to `k_e = 4.08e7 N/m`, `c_e = 1.46e5 N s/m`,
/// 30 Hz, default tolerances): elastic soil, `m_a = 1907 kg`: in phase U `F_b` reaches -0.089 N
/// at t = 0.242596 s inside the step [0.2422769, 0.2426177] s with no event (with
/// `event_samples = 16` or rtol 1e-10 the same dip is a lift-off and a touchdown); plastic soil
/// (`k_p = 1.2e8`), `m_a = 1860.5 kg`: force valleys at t = 2.4092 s and 2.4759 s start phase L
/// at F_b = -0.0090 N and -0.0103 N. Those two sit on a knife edge in `m_a`, so the test also
/// scans `m_a` from 1850 to 1950 kg in steps of 1 kg (elastic and plastic, 60 periods each):
/// a change that merely moves the knife edge does not make it pass.
#[test]
fn grazing_lift_off_is_not_missed() {
    // The rounded frame-1 values: the reproductions sit on a knife edge in m_a.
    let (k_e, c_e) = (4.08e7, 1.46e5);
    let mut failures = Vec::new();
    let mut runs: Vec<(Option<f64>, f64, u64)> =
        vec![(None, 1907.0, 20), (Some(1.2e8), 1860.5, 100)];
    for i in 0..=100 {
        let m_a = 1850.0 + i as f64;
        runs.push((None, m_a, 60));
        runs.push((Some(1.2e8), m_a, 60));
    }
    for (k_p, m_a, periods) in runs {
        let p = wbb_params(k_e, c_e, k_p, m_a, Default::default(), 30.0);
        let mut sim = Simulation::new(&p, Default::default()).unwrap();
        let mut w = TensionWatch::default();
        sim.run_periods(periods, &mut w).unwrap();
        if w.min_force.0 < -FORCE_FLOOR_N || !w.negative_valleys.is_empty() {
            failures.push(format!(
                "k_p = {k_p:?}, m_a = {m_a}: min F_b {:.3e} N at {:.6} s, valleys at a negative \
                 force {:?}",
                w.min_force.0, w.min_force.1, w.negative_valleys
            ));
        }
    }
    eprintln!(
        "{} runs where the soil pulls:\n  {}",
        failures.len(),
        failures.join("\n  ")
    );
    assert!(
        failures.is_empty(),
        "the soil pulls in {} runs",
        failures.len()
    );
}

/// The most negative gap anywhere in flight (32 dense-output points per step).
#[derive(Default)]
struct GapWatch {
    min_gap: (f64, f64),
}

impl Observer for GapWatch {
    fn on_step(&mut self, step: &compactor_core::simulate::StepView<'_>) {
        if step.phase != compactor_core::model::Phase::Flight {
            return;
        }
        for j in 0..=32 {
            let t = step.t_start_s + (step.t_end_s - step.t_start_s) * j as f64 / 32.0;
            let s = step.state_at(t);
            let gap = s.z_e_m + s.z_p_m - s.z1_m;
            if gap < self.min_gap.0 {
                self.min_gap = (gap, t);
            }
        }
    }
}

/// A grazing touchdown must not be missed (the issue: "a grazing contact, a double root inside
/// one step: the plate touches the surface and leaves again, is not silently missed"): in flight
/// the gap may not become negative by more than the event-location overshoot (1e-11 m: the gap
/// closes at most at a few m/s, times the 1e-12 s bracket, measured ≤ 1e-12 m at located
/// touchdowns) anywhere on the dense output.
///
/// Reproductions (WBB 530 on the rounded frame-1 soil `k_e = 4.08e7 N/m`, `c_e = 1.46e5 N s/m`,
/// `k_p = 1.2e8 N/m`, 54 Hz, default tolerances): `m_a = 546 kg`: the plate is 1.08e-7 m inside
/// the soil surface at t = 0.617125 s, in the flight step [0.6170891, 0.6176627] s, and no
/// touchdown fires (with `event_samples = 8` the run has a touchdown, a peak and a lift-off
/// more); `m_a = 408 kg`: -7.5e-9 m at t = 0.579893 s, missed even at rtol 1e-12. Plus a scan of
/// `m_a` from 380 to 600 kg in steps of 2 kg, 60 periods each.
#[test]
fn grazing_touchdown_is_not_missed() {
    let (k_e, c_e) = (4.08e7, 1.46e5);
    let mut runs: Vec<(f64, u64)> = vec![(546.0, 100), (408.0, 100)];
    runs.extend((0..=110).map(|i| (380.0 + 2.0 * i as f64, 60)));
    let mut failures = Vec::new();
    for (m_a, periods) in runs {
        let p = wbb_params(k_e, c_e, Some(1.2e8), m_a, Default::default(), 54.0);
        let mut sim = Simulation::new(&p, Default::default()).unwrap();
        let mut w = GapWatch::default();
        sim.run_periods(periods, &mut w).unwrap();
        if w.min_gap.0 < -1e-11 {
            failures.push(format!(
                "m_a = {m_a}: gap {:.3e} m at {:.6} s",
                w.min_gap.0, w.min_gap.1
            ));
        }
    }
    eprintln!(
        "{} runs where the plate passes into the soil:\n  {}",
        failures.len(),
        failures.join("\n  ")
    );
    assert!(
        failures.is_empty(),
        "missed touchdowns in {} runs",
        failures.len()
    );
}

/// The plate model with the cheap bound test and the FSAL event shortcut switched off: every
/// step's interior is sampled and every event function computed from scratch. (The forcing is
/// delegated too, so that the stages see the same exciter force as the model's own.)
struct AlwaysSampled(compactor_core::model::PlateModel);

impl compactor_core::ode::System<8> for AlwaysSampled {
    fn rhs(&self, t: f64, y: &[f64; 8], d: &mut [f64; 8]) {
        self.0.rhs(t, y, d)
    }

    fn num_events(&self) -> usize {
        self.0.num_events()
    }

    fn active_events(&self) -> u32 {
        self.0.active_events()
    }

    fn events(&self, t: f64, y: &[f64; 8], g: &mut [f64]) {
        self.0.events(t, y, g)
    }

    fn on_event(&mut self, i: usize, t: f64, y: &mut [f64; 8]) -> compactor_core::ode::EventAction {
        self.0.on_event(i, t, y)
    }

    fn scale(&self) -> [f64; 8] {
        self.0.scale()
    }
}

impl compactor_core::ode::SpeedHooks<8> for AlwaysSampled {
    fn forcing(&self, t: f64) -> compactor_core::ode::Forcing {
        self.0.forcing(t)
    }

    fn forcings_after<const K: usize>(
        &self,
        t: f64,
        offsets_s: &[f64; K],
        out: &mut [compactor_core::ode::Forcing; K],
    ) where
        Self: Sized,
    {
        self.0.forcings_after(t, offsets_s, out)
    }

    fn rhs_forced(
        &self,
        t: f64,
        forcing: compactor_core::ode::Forcing,
        y: &[f64; 8],
        d: &mut [f64; 8],
    ) {
        self.0.rhs_forced(t, forcing, y, d)
    }
}

/// The interior event samples are skipped only where the chord bound proves no event
/// function can reach zero, so the run is the same to the bit as with every interior sampled:
/// same events at the same instants, same final state (plastic soil with flights, continuous
/// contact with valleys, elastic soil).
#[test]
fn skipping_interior_event_samples_changes_nothing() {
    use compactor_core::ode::{Dopri5, StepResult, Tolerances};
    for ov in [
        &["m_a=250"][..],
        &["m_a=3000", "f=30"],
        &["m_a=250", "k_p=inf"],
        &["m_a=400"],
    ] {
        let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
        let p = Scenario::bundled_with_overrides("frame1", &ov)
            .unwrap()
            .params;
        let run = |fast: bool| {
            let mut model = compactor_core::model::PlateModel::new(&p);
            let (y0, phase) = model.equilibrium();
            model.set_phase(phase);
            let tol = Tolerances {
                h_max_s: p.exciter.period_s() / 8.0,
                ..Default::default()
            };
            let mut s = Dopri5::<8>::new(tol).unwrap();
            let mut events = Vec::new();
            let mut slow = AlwaysSampled(model.clone());
            if fast {
                s.reset(&model, 0.0, y0).unwrap();
            } else {
                s.reset(&slow, 0.0, y0).unwrap();
            }
            loop {
                let r = if fast {
                    s.step(&mut model, 2.0).unwrap()
                } else {
                    s.step(&mut slow, 2.0).unwrap()
                };
                match r {
                    StepResult::Done => break,
                    StepResult::Event { t, index, .. } => events.push((index, t)),
                    StepResult::Step { .. } => {}
                }
            }
            (events, *s.y(), s.stats())
        };
        let (fast, slow) = (run(true), run(false));
        eprintln!("{ov:?}: {} events, {:?}", fast.0.len(), fast.2);
        assert!(fast.0.len() > 50, "{ov:?}");
        assert_eq!(fast.0, slow.0, "{ov:?}: events");
        assert_eq!(fast.1, slow.1, "{ov:?}: final state");
        assert_eq!(fast.2.accepted_steps, slow.2.accepted_steps, "{ov:?}");
    }
}
