//! The solver against closed forms (an oscillator, bouncing balls), its event location and
//! the errors that name their time.

use super::*;
use crate::ode::system::System;

/// Harmonic oscillator x'' = -x.
struct Oscillator;
impl System<2> for Oscillator {
    fn rhs(&self, _t: f64, y: &[f64; 2], d: &mut [f64; 2]) {
        d[0] = y[1];
        d[1] = -y[0];
    }
}

impl SpeedHooks<2> for Oscillator {}

fn run_to<S: SpeedHooks<N>, const N: usize>(
    s: &mut Dopri5<N>,
    sys: &mut S,
    t_stop: f64,
) -> Vec<(usize, f64)> {
    let mut events = Vec::new();
    loop {
        match s.step(sys, t_stop).unwrap() {
            StepResult::Done => return events,
            StepResult::Event {
                index, t, action, ..
            } => {
                events.push((index, t));
                if action == EventAction::Stop {
                    return events;
                }
            }
            StepResult::Step { .. } => {}
        }
    }
}

/// A stop a few ulp beyond the present time (a section just before a period boundary, then
/// the boundary) is a sliver step, not a collapse of the step size: it lands.
#[test]
fn a_sliver_to_the_stop_lands_instead_of_failing_as_too_small_a_step() {
    let mut s = Dopri5::new(Tolerances::default()).unwrap();
    s.reset(&Oscillator, 0.0, [1.0, 0.0]).unwrap();
    run_to(&mut s, &mut Oscillator, 10.0);
    assert_eq!(s.t(), 10.0);
    let h_before = s.step_size();
    for ulps in [1.0, 3.0, 5.0, 10.0, 15.0] {
        let t_stop = s.t() + ulps * f64::EPSILON * s.t();
        run_to(&mut s, &mut Oscillator, t_stop);
        assert!(s.t() <= t_stop && t_stop - s.t() <= 4.0 * f64::EPSILON * t_stop);
    }
    // The slivers leave the step-size proposal as it was (a 1e-15 s step would otherwise
    // start the next one from ten times that).
    assert_eq!(s.step_size(), h_before);
    assert!((s.y()[0] - s.t().cos()).abs() < 1e-7);
}

/// A solver at rtol = atol = 1e-10 standing at `x = 1, x' = 0` of the [`Oscillator`].
fn fine_oscillator() -> Dopri5<2> {
    let tol = Tolerances {
        rtol: 1e-10,
        atol: 1e-10,
        ..Default::default()
    };
    let mut s = Dopri5::new(tol).unwrap();
    s.reset(&Oscillator, 0.0, [1.0, 0.0]).unwrap();
    s
}

#[test]
fn oscillator_matches_closed_form_and_dense_output_too() {
    let mut s = fine_oscillator();
    let mut max_dense_err: f64 = 0.0;
    let t_end = 20.0;
    loop {
        match s.step(&mut Oscillator, t_end).unwrap() {
            StepResult::Done => break,
            StepResult::Step { t_old, t } => {
                let mut y = [0.0; 2];
                for j in 1..4 {
                    let tm = t_old + (t - t_old) * j as f64 / 4.0;
                    s.interpolate(tm, &mut y);
                    max_dense_err = max_dense_err.max((y[0] - tm.cos()).abs());
                }
            }
            StepResult::Event { .. } => unreachable!(),
        }
    }
    assert_eq!(s.t(), t_end);
    assert!(
        (s.y()[0] - t_end.cos()).abs() < 2e-9,
        "{}",
        s.y()[0] - t_end.cos()
    );
    assert!((s.y()[1] + t_end.sin()).abs() < 2e-9);
    assert!(max_dense_err < 1e-8, "dense output error {max_dense_err}");
    // Cost regression guard: the step count of this problem is a property of the method.
    let st = s.stats();
    assert!(st.accepted_steps > 300 && st.accepted_steps < 700, "{st:?}");
    // One evaluation at reset and one in the initial-step heuristic.
    assert_eq!(st.num_rhs, 6 * (st.accepted_steps + st.rejected_steps) + 2);
}

/// The dense output's rate: `-sin t` inside the steps (its error is of the interpolant's
/// order, a little coarser than its values), and exactly the right-hand side at both ends
/// of every step (the interpolant is C¹, so an extremum is located by its sign change).
#[test]
fn dense_output_rate_is_the_derivative_and_continuous_at_the_steps() {
    let mut s = fine_oscillator();
    let mut max_rate_err: f64 = 0.0;
    let mut d = [0.0; 2];
    loop {
        let y_old = *s.y();
        match s.step(&mut Oscillator, 20.0).unwrap() {
            StepResult::Done => break,
            StepResult::Step { t_old, t } => {
                s.interpolate_rate(t_old, &mut d);
                assert!((d[0] - y_old[1]).abs() < 1e-14 && (d[1] + y_old[0]).abs() < 1e-14);
                for j in 1..8 {
                    let tm = t_old + (t - t_old) * j as f64 / 8.0;
                    s.interpolate_rate(tm, &mut d);
                    max_rate_err = max_rate_err.max((d[0] + tm.sin()).abs());
                }
                // Ends: the derivative the solver itself has there (f(y) = (y1, -y0)).
                s.interpolate_rate(t, &mut d);
                let y = *s.y();
                assert!((d[0] - y[1]).abs() < 1e-14 && (d[1] + y[0]).abs() < 1e-14);
            }
            StepResult::Event { .. } => unreachable!(),
        }
    }
    assert!(
        max_rate_err < 1e-7,
        "dense output rate error {max_rate_err}"
    );
}

/// A ball falling under gravity, bouncing with restitution `e` at x = 0.
struct Ball {
    restitution: f64,
}
const G: f64 = 9.81;
impl System<2> for Ball {
    fn rhs(&self, _t: f64, y: &[f64; 2], d: &mut [f64; 2]) {
        d[0] = y[1];
        d[1] = -G;
    }

    fn num_events(&self) -> usize {
        1
    }

    fn events(&self, _t: f64, y: &[f64; 2], g: &mut [f64]) {
        g[0] = y[0];
    }

    fn on_event(&mut self, _i: usize, _t: f64, y: &mut [f64; 2]) -> EventAction {
        y[0] = 0.0;
        y[1] *= -self.restitution;
        EventAction::Continue
    }
}

impl SpeedHooks<2> for Ball {}

#[test]
fn bouncing_ball_event_times_match_closed_form() {
    let e = 0.8;
    let h0 = 1.0;
    let mut ball = Ball { restitution: e };
    let mut s = Dopri5::new(Tolerances::default()).unwrap();
    s.reset(&ball, 0.0, [h0, 0.0]).unwrap();
    // Bounces accumulate at t_inf = t1 (1 + 2e/(1-e)) = 9 t1 = 4.06 s: stop well before.
    let events = run_to(&mut s, &mut ball, 3.5);
    let v1 = (2.0 * G * h0).sqrt();
    let mut t_exact = v1 / G;
    let mut v = v1;
    assert!(events.len() >= 8, "{events:?}");
    for (k, &(_, t)) in events.iter().enumerate() {
        assert!((t - t_exact).abs() < 1e-10, "bounce {k}: {t} vs {t_exact}");
        v *= e;
        t_exact += 2.0 * v / G;
    }
}

/// The hooks' generic method (`forcings_after`) is kept off trait objects: a system can
/// still be handed around as `&dyn SpeedHooks<N>`.
#[test]
fn a_system_can_be_a_trait_object() {
    let s: &dyn SpeedHooks<2> = &Oscillator;
    let mut d = [0.0; 2];
    s.rhs_forced(0.0, s.forcing(0.0), &[1.0, 0.0], &mut d);
    assert_eq!(d, [0.0, -1.0]);
}

/// `y' = (1, 1e308)`: the second component overflows to infinity while every stage stays
/// finite (and the error estimate with them), so only the state check can catch it.
struct Overflowing;
impl System<2> for Overflowing {
    fn rhs(&self, _t: f64, _y: &[f64; 2], d: &mut [f64; 2]) {
        *d = [1.0, 1e308];
    }
}

impl SpeedHooks<2> for Overflowing {}

#[test]
fn a_state_that_overflows_is_an_error_naming_its_component() {
    let mut s = Dopri5::new(Tolerances::default()).unwrap();
    s.reset(&Overflowing, 0.0, [0.0, 1.7e308]).unwrap();
    let err = loop {
        match s.step(&mut Overflowing, 100.0) {
            Ok(StepResult::Done) => panic!("integrated past an overflow"),
            Ok(_) => {}
            Err(e) => break e,
        }
    };
    match err {
        SolverError::NonFiniteState { component, time_s } => {
            assert_eq!(component, 1);
            assert!(time_s > 0.0 && time_s < 100.0, "{time_s}");
        }
        other => panic!("unexpected {other:?}"),
    }
    // A NaN in the initial state is caught at the reset, with its index.
    let e = s.reset(&Overflowing, 0.0, [f64::NAN, 0.0]).unwrap_err();
    assert_eq!(
        e,
        SolverError::NonFiniteState {
            time_s: 0.0,
            component: 0
        }
    );
}

/// The ball with its event evaluations counted.
struct CountingBall {
    ball: Ball,
    evaluations: std::cell::Cell<u64>,
}
impl System<2> for CountingBall {
    fn rhs(&self, t: f64, y: &[f64; 2], d: &mut [f64; 2]) {
        self.ball.rhs(t, y, d);
    }

    fn num_events(&self) -> usize {
        1
    }

    fn events(&self, t: f64, y: &[f64; 2], g: &mut [f64]) {
        self.evaluations.set(self.evaluations.get() + 1);
        self.ball.events(t, y, g);
    }

    fn on_event(&mut self, i: usize, t: f64, y: &mut [f64; 2]) -> EventAction {
        self.ball.on_event(i, t, y)
    }
}

impl SpeedHooks<2> for CountingBall {}

/// Late in a long run the clock's resolution (an ulp of 3.6e-12 s at 3e4 s) is coarser than
/// the 1e-12 s event tolerance: the root search stops at adjacent floats instead of
/// spending its whole iteration budget (200) on a bracket that cannot shrink.
#[test]
fn an_event_late_in_a_long_run_is_located_at_the_clocks_resolution_without_spinning() {
    let t0 = 3.0e4;
    let mut ball = CountingBall {
        ball: Ball { restitution: 0.8 },
        evaluations: std::cell::Cell::new(0),
    };
    let mut s = Dopri5::new(Tolerances::default()).unwrap();
    s.reset(&ball, t0, [1.0, 0.0]).unwrap();
    let events = run_to(&mut s, &mut ball, t0 + 1.0);
    let t_exact = t0 + (2.0 / G).sqrt();
    assert!(!events.is_empty());
    let ulp = f64::EPSILON * t0;
    assert!(
        (events[0].1 - t_exact).abs() < 1e-10 + 4.0 * ulp,
        "{events:?}"
    );
    let per_event = ball.evaluations.get() as f64 / events.len() as f64;
    // Sampling and the Illinois iterations of a well-bracketed root: some tens, not 200.
    assert!(per_event < 80.0, "{per_event} event evaluations per event");
}

#[test]
fn zeno_ball_stops_with_an_error_at_its_accumulation_point() {
    let e = 0.8;
    let mut ball = Ball { restitution: e };
    let mut s = Dopri5::new(Tolerances::default()).unwrap();
    s.reset(&ball, 0.0, [1.0, 0.0]).unwrap();
    let t_inf = (2.0f64 / G).sqrt() * (1.0 + 2.0 * e / (1.0 - e));
    let err = loop {
        match s.step(&mut ball, 10.0) {
            Ok(StepResult::Done) => panic!("integrated past the Zeno point"),
            Ok(_) => {}
            Err(e) => break e,
        }
    };
    match err {
        SolverError::Zeno { time_s, count, .. } => {
            assert!((time_s - t_inf).abs() < 1e-6, "{time_s} vs {t_inf}");
            assert_eq!(count, 100);
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(s.stats().events < 2000, "{:?}", s.stats());
}

#[test]
fn inelastic_ball_bounces_match_closed_form_while_flights_are_resolved() {
    // Restitution 0.5: flights halve; bounce k is at (v1/g)(1 + 2 sum_{j=1..k-1} e^j).
    let e = 0.5;
    let mut ball = Ball { restitution: e };
    let mut s = Dopri5::new(Tolerances::default()).unwrap();
    s.reset(&ball, 0.0, [1.0, 0.0]).unwrap();
    let v1 = (2.0 * G).sqrt();
    let mut t_exact = v1 / G;
    let mut v = v1;
    for k in 0..25 {
        let t = loop {
            match s.step(&mut ball, 10.0).unwrap() {
                StepResult::Event { t, .. } => break t,
                StepResult::Done => panic!("bounce {k} missed"),
                StepResult::Step { .. } => {}
            }
        };
        assert!((t - t_exact).abs() < 1e-10, "bounce {k}: {t} vs {t_exact}");
        v *= e;
        t_exact += 2.0 * v / G;
    }
}

/// y' = 0 with event functions of time only, so the steps are as long as h_max allows.
struct Clock<F: Fn(f64, &mut [f64])> {
    n: usize,
    g: F,
}
impl<F: Fn(f64, &mut [f64])> System<1> for Clock<F> {
    fn rhs(&self, _t: f64, _y: &[f64; 1], d: &mut [f64; 1]) {
        d[0] = 0.0;
    }

    fn num_events(&self) -> usize {
        self.n
    }

    fn events(&self, t: f64, _y: &[f64; 1], g: &mut [f64]) {
        (self.g)(t, g)
    }

    fn on_event(&mut self, _i: usize, _t: f64, _y: &mut [f64; 1]) -> EventAction {
        EventAction::Stop
    }
}

impl<F: Fn(f64, &mut [f64])> SpeedHooks<1> for Clock<F> {}

fn big_steps(samples: usize) -> Dopri5<1> {
    Dopri5::new(Tolerances {
        h_max_s: 1.0,
        event_samples: samples,
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn earliest_of_two_events_in_one_step_wins() {
    let mut sys = Clock {
        n: 2,
        g: |t, g| {
            g[0] = 0.3 - t;
            g[1] = 0.2 - t;
        },
    };
    let mut s = big_steps(0);
    s.reset(&sys, 0.0, [0.0]).unwrap();
    let ev = run_to(&mut s, &mut sys, 1.0);
    assert_eq!(ev.len(), 1);
    assert_eq!(ev[0].0, 1);
    assert!((ev[0].1 - 0.2).abs() < 1e-12);
}

#[test]
fn grazing_double_root_inside_one_step_is_found() {
    // Dips below zero on (0.35, 0.65) only, inside the last (long) step, whose ends are both
    // positive; three interior samples are at most 0.25 apart.
    let g = |t: f64, g: &mut [f64]| g[0] = (t - 0.5) * (t - 0.5) - 0.0225;
    let mut sys = Clock { n: 1, g };
    // With interior samples, and even with the step's ends alone (the slope at the start
    // shows the function falling while the end is higher: a minimum inside is searched).
    for samples in [Tolerances::default().event_samples, 0] {
        let mut s = big_steps(samples);
        s.reset(&sys, 0.0, [0.0]).unwrap();
        let ev = run_to(&mut s, &mut sys, 1.0);
        assert_eq!(ev.len(), 1, "samples {samples}");
        assert!((ev[0].1 - 0.35).abs() < 1e-12, "{ev:?}");
    }
}

#[test]
fn function_starting_at_zero_does_not_fire() {
    // g = t starts at exactly zero and rises: no event; g = 0.5 - t then fires once.
    let mut sys = Clock {
        n: 2,
        g: |t, g| {
            g[0] = t;
            g[1] = 0.5 - t;
        },
    };
    let mut s = big_steps(3);
    s.reset(&sys, 0.0, [0.0]).unwrap();
    let ev = run_to(&mut s, &mut sys, 1.0);
    assert_eq!(ev.len(), 1);
    assert_eq!(ev[0].0, 1);
}

struct Blowup;
impl System<1> for Blowup {
    fn rhs(&self, _t: f64, y: &[f64; 1], d: &mut [f64; 1]) {
        d[0] = y[0] * y[0];
    }
}

impl SpeedHooks<1> for Blowup {}

#[test]
fn finite_time_blowup_is_an_error_carrying_its_time() {
    // y' = y², y(0) = 1: y = 1/(1-t) blows up at t = 1.
    let mut s = Dopri5::new(Tolerances::default()).unwrap();
    s.reset(&Blowup, 0.0, [1.0]).unwrap();
    let err = loop {
        match s.step(&mut Blowup, 2.0) {
            Ok(StepResult::Done) => panic!("integrated through a singularity"),
            Ok(_) => {}
            Err(e) => break e,
        }
    };
    let t = match err {
        SolverError::StepSizeTooSmall { time_s, .. }
        | SolverError::NonFiniteState { time_s, .. } => time_s,
        other => panic!("unexpected {other:?}"),
    };
    assert!((t - 1.0).abs() < 1e-3, "{t}");
    assert!(err.to_string().contains("t = "));
}

#[test]
fn the_error_floor_constant_is_ln_1e_minus_4() {
    assert_eq!(LN_ERR_FLOOR, (1e-4f64).ln());
}
