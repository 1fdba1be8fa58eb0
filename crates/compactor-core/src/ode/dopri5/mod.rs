//! [`Dopri5`]: adaptive Dormand–Prince 5(4) with PI step control, dense output and event location.
//!
//! The solver owns every buffer it uses (stages, dense-output coefficients, event values), all
//! fixed-size arrays: a step never allocates. It is reused across runs with [`Dopri5::reset`].

// Stage loops index several arrays in step; iterator zips would hide the tableau.
#![allow(clippy::needless_range_loop)]

mod control;
mod dense;
mod events;
#[cfg(test)]
mod tests;

use super::tolerances::Tolerances;

use serde::Serialize;
use thiserror::Error;

use crate::ode::system::{EventAction, SpeedHooks, MAX_EVENTS};
use crate::ode::tableau::*;

/// `ln 1e-4`: the floor of the previous error in the PI controller (Hairer's `facold`).
const LN_ERR_FLOOR: f64 = -9.210_340_371_976_182;

/// Why the integrator could not go on. Every variant carries the time.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SolverError {
    /// The step size fell below what `f64` resolves at `t`.
    #[error("step size underflow at t = {time_s} s (h = {h_s:e} s): the problem is too stiff or discontinuous for the tolerance")]
    StepSizeTooSmall {
        /// Simulation time, s.
        time_s: f64,
        /// The step size it fell to, s.
        h_s: f64,
    },
    /// The state or its derivative became NaN or infinite.
    #[error("non-finite state at t = {time_s} s (component {component})")]
    NonFiniteState {
        /// Simulation time, s.
        time_s: f64,
        /// Index of the first non-finite state component.
        component: usize,
    },
    /// More steps than [`Tolerances::max_steps`].
    #[error("step limit of {max_steps} reached at t = {time_s} s")]
    TooManySteps {
        /// Simulation time, s.
        time_s: f64,
        /// The step limit.
        max_steps: u64,
    },
    /// More step attempts in one exciter period than [`Tolerances::max_steps_per_period`].
    #[error("step budget of {max_steps_per_period} steps per exciter period (max_steps_per_period) exhausted in period {period_index} (t = {time_s} s): the parameters are too stiff for this period, or the budget is too small")]
    TooManyStepsPerPeriod {
        /// Simulation time, s.
        time_s: f64,
        /// The exciter period, 0-based.
        period_index: u64,
        /// The budget: accepted and rejected steps per exciter period.
        max_steps_per_period: u64,
    },
    /// Events pile up at one instant.
    #[error(
        "{count} events within {window_s:e} s at t = {time_s} s (Zeno behaviour or chattering)"
    )]
    Zeno {
        /// Simulation time, s.
        time_s: f64,
        /// Events located in the window.
        count: u32,
        /// The window, s.
        window_s: f64,
    },
    /// A settings value out of range ([`Tolerances::validate`]): the field, its value and the
    /// accepted range.
    #[error("tolerances: {0}")]
    BadTolerances(String),
}

/// The first step after a (re)start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FirstStep {
    /// Hairer's `hinit` from the derivative.
    Choose,
    /// The last step size, where there is one.
    Keep,
}

/// Work counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Stats {
    /// Right-hand-side evaluations.
    pub num_rhs: u64,
    /// Accepted steps.
    pub accepted_steps: u64,
    /// Rejected steps.
    pub rejected_steps: u64,
    /// Located events.
    pub events: u64,
}

/// What one call of [`Dopri5::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepResult {
    /// An accepted step from `t_old` to the solver's new time; the dense output covers it.
    Step {
        /// Time at the start of the step, s.
        t_old: f64,
        /// Time at its end (at the event for an event), s.
        t: f64,
    },
    /// An accepted step from `t_old` ended at event `index` located at `t`. The dense output
    /// covers `[t_old, t]` with the state *before* the reset; the solver's state is after it.
    Event {
        /// Time at the start of the step, s.
        t_old: f64,
        /// Time at its end (at the event for an event), s.
        t: f64,
        /// Which event function fired.
        index: usize,
        /// What the system did about it.
        action: EventAction,
    },
    /// Already at `t_stop`; nothing done.
    Done,
}

/// Adaptive Dormand–Prince 5(4) for a fixed-size state.
#[derive(Debug, Clone)]
pub struct Dopri5<const N: usize> {
    tol: Tolerances,
    t: f64,
    y: [f64; N],
    /// Derivative at (t, y): the FSAL stage.
    f: [f64; N],
    h: f64,
    /// ln of the last accepted step's error (at least 1e-4).
    ln_err_old: f64,
    last_rejected: bool,
    // Scratch: stages and the trial solution.
    k: [[f64; N]; 6],
    y_stage: [f64; N],
    y_new: [f64; N],
    f_new: [f64; N],
    atol: [f64; N],
    // Dense output of the last accepted step: y(t_old + θh) = r0 + θ(r1 + (1-θ)(r2 + θ(r3 + (1-θ) r4))).
    dense_t_old: f64,
    dense_h: f64,
    rcont: [[f64; N]; 5],
    // Events.
    active: u32,
    num_events: usize,
    g_prev: [f64; MAX_EVENTS],
    g_tmp: [f64; MAX_EVENTS],
    zeno_count: u32,
    last_event_t: f64,
    /// No step taken since the last reset or event: probe unarmed events.
    fresh: bool,
    stats: Stats,
}

impl<const N: usize> Dopri5<N> {
    /// A solver with the given settings; call [`reset`](Self::reset) before stepping.
    pub fn new(tol: Tolerances) -> Result<Self, SolverError> {
        tol.validate()?;
        Ok(Self {
            tol,
            t: 0.0,
            y: [0.0; N],
            f: [0.0; N],
            h: 0.0,
            ln_err_old: LN_ERR_FLOOR,
            last_rejected: false,
            k: [[0.0; N]; 6],
            y_stage: [0.0; N],
            y_new: [0.0; N],
            f_new: [0.0; N],
            atol: [0.0; N],
            dense_t_old: 0.0,
            dense_h: 0.0,
            rcont: [[0.0; N]; 5],
            active: 0,
            num_events: 0,
            g_prev: [0.0; MAX_EVENTS],
            g_tmp: [0.0; MAX_EVENTS],
            zeno_count: 0,
            last_event_t: f64::NEG_INFINITY,
            fresh: true,
            stats: Stats::default(),
        })
    }

    /// The settings.
    pub(crate) fn tolerances(&self) -> &Tolerances {
        &self.tol
    }

    /// Current time, s.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn y(&self) -> &[f64; N] {
        &self.y
    }

    /// The step size the controller proposes next, s.
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Work counters since construction (not cleared by `reset`).
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Starts from `(t0, y0)`: evaluates the derivative, chooses an initial step (Hairer's
    /// `hinit`) and arms the system's events.
    pub fn reset<S: SpeedHooks<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        y0: [f64; N],
    ) -> Result<(), SolverError> {
        self.start(sys, t0, y0, FirstStep::Choose)
    }

    fn start<S: SpeedHooks<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        y0: [f64; N],
        first: FirstStep,
    ) -> Result<(), SolverError> {
        debug_assert!(sys.num_events() <= MAX_EVENTS);
        self.t = t0;
        self.y = y0;
        let scale = sys.scale();
        for i in 0..N {
            self.atol[i] = self.tol.atol * scale[i];
        }
        // Through the forcing hook (the same derivative, by `rhs_forced`'s contract), so a
        // system that keeps the forcing's angle has it for the first step's stages.
        let u = sys.forcing(t0);
        sys.rhs_forced(t0, u, &self.y, &mut self.f);
        self.stats.num_rhs += 1;
        self.check_finite(t0)?;
        if first == FirstStep::Choose || self.h <= 0.0 {
            self.h = self.initial_step(sys);
        }
        self.ln_err_old = LN_ERR_FLOOR;
        self.last_rejected = false;
        self.dense_t_old = t0;
        self.dense_h = 0.0;
        self.zeno_count = 0;
        self.last_event_t = f64::NEG_INFINITY;
        self.rearm(sys);
        Ok(())
    }

    /// Replaces the state at the current time (after an external change such as a
    /// renormalisation) and restarts without FSAL, keeping the step size.
    pub fn set_state<S: SpeedHooks<N>>(&mut self, sys: &S, y: [f64; N]) -> Result<(), SolverError> {
        let t = self.t;
        self.start(sys, t, y, FirstStep::Keep)
    }

    fn rearm<S: SpeedHooks<N>>(&mut self, sys: &S) {
        self.num_events = sys.num_events();
        self.active = sys.active_events();
        if self.num_events > 0 {
            sys.events(self.t, &self.y, &mut self.g_prev[..self.num_events]);
        }
        self.fresh = true;
    }

    #[inline]
    fn check_finite(&self, t: f64) -> Result<(), SolverError> {
        // One branch-free pass first: `0 x` is ±0 for a finite `x` and NaN otherwise, so the
        // sum is exactly 0 unless a component is not finite (then look for which).
        let mut nan_if_any = 0.0;
        for i in 0..N {
            nan_if_any += 0.0 * self.y[i] + 0.0 * self.f[i];
        }
        if nan_if_any == 0.0 {
            return Ok(());
        }
        self.non_finite_component(t)
    }

    #[cold]
    fn non_finite_component(&self, t: f64) -> Result<(), SolverError> {
        for i in 0..N {
            if !self.y[i].is_finite() || !self.f[i].is_finite() {
                return Err(SolverError::NonFiniteState {
                    time_s: t,
                    component: i,
                });
            }
        }
        Ok(())
    }

    /// Computes stages for a step of `h` from the current state; returns the squared error norm
    /// (the mean of the squared scaled errors).
    fn attempt<S: SpeedHooks<N>>(&mut self, sys: &S, h: f64) -> f64 {
        let t = self.t;
        let y = self.y;
        let k1 = self.f;
        let [k2, k3, k4, k5, k6, _] = &mut self.k;
        let ys = &mut self.y_stage;
        // The time-only forcing of the interior stages together (the system may share work
        // between them); the last stage and the FSAL derivative share the step's end.
        let mut u = [[0.0; 2]; 4];
        sys.forcings_after(t, &[C2 * h, C3 * h, C4 * h, C5 * h], &mut u);
        let u_end = sys.forcing(t + h);
        for i in 0..N {
            ys[i] = y[i] + h * (A21 * k1[i]);
        }
        sys.rhs_forced(t + C2 * h, u[0], ys, k2);
        for i in 0..N {
            ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        sys.rhs_forced(t + C3 * h, u[1], ys, k3);
        for i in 0..N {
            ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        sys.rhs_forced(t + C4 * h, u[2], ys, k4);
        for i in 0..N {
            ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        sys.rhs_forced(t + C5 * h, u[3], ys, k5);
        for i in 0..N {
            ys[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        sys.rhs_forced(t + h, u_end, ys, k6);
        for i in 0..N {
            self.y_new[i] =
                y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i]);
        }
        sys.rhs_forced(t + h, u_end, &self.y_new, &mut self.f_new);
        self.stats.num_rhs += 6;
        let k7 = &self.f_new;
        // Four partial sums: the additions need not wait for each other.
        let mut s = [0.0; 4];
        for i in 0..N {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sk = self.atol[i] + self.tol.rtol * y[i].abs().max(self.y_new[i].abs());
            let r = e / sk;
            s[i % 4] += r * r;
        }
        ((s[0] + s[1]) + (s[2] + s[3])) / N as f64
    }

    /// Builds the dense output for the accepted trial step, looks for events, and commits.
    fn accept<S: SpeedHooks<N>>(
        &mut self,
        sys: &mut S,
        h: f64,
        t_end: f64,
    ) -> Result<StepResult, SolverError> {
        let t_old = self.t;
        {
            let k1 = &self.f;
            let [_, k3, k4, k5, k6, _] = &self.k;
            let k7 = &self.f_new;
            for i in 0..N {
                let ydiff = self.y_new[i] - self.y[i];
                let bspl = h * k1[i] - ydiff;
                self.rcont[0][i] = self.y[i];
                self.rcont[1][i] = ydiff;
                self.rcont[2][i] = bspl;
                self.rcont[3][i] = ydiff - h * k7[i] - bspl;
                self.rcont[4][i] = h
                    * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            }
        }
        self.dense_t_old = t_old;
        self.dense_h = h;
        self.stats.accepted_steps += 1;

        if let Some((index, t_event)) = self.find_event(sys, t_old, t_end) {
            let mut y_event = [0.0; N];
            self.interpolate(t_event, &mut y_event);
            self.stats.events += 1;
            if t_event - self.last_event_t <= self.tol.zeno_window_s {
                self.zeno_count += 1;
                if self.zeno_count >= self.tol.max_zeno_events {
                    return Err(SolverError::Zeno {
                        time_s: t_event,
                        count: self.zeno_count,
                        window_s: self.tol.zeno_window_s,
                    });
                }
            } else {
                self.zeno_count = 0;
            }
            self.last_event_t = t_event;
            let action = sys.on_event(index, t_event, &mut y_event);
            // Restart without FSAL from the reset state, keeping the proposed step.
            self.t = t_event;
            self.y = y_event;
            // Through the forcing hook, as at the start: the next step's stages read its angle.
            let u = sys.forcing(t_event);
            sys.rhs_forced(t_event, u, &self.y, &mut self.f);
            self.stats.num_rhs += 1;
            self.check_finite(t_event)?;
            // The new phase may move on a shorter time scale than the old one: cap the step by
            // the initial-step heuristic on the new state (a bounce right after a long smooth
            // stretch would otherwise start with a step far longer than its flight).
            self.h = self.h.min(self.initial_step(sys));
            self.rearm(sys);
            return Ok(StepResult::Event {
                t_old,
                t: t_event,
                index,
                action,
            });
        }
        self.t = t_end;
        self.y = self.y_new;
        self.f = self.f_new;
        self.check_finite(t_end)?;
        Ok(StepResult::Step { t_old, t: t_end })
    }
}
