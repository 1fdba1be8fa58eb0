//! [`Dopri5`]: adaptive Dormand–Prince 5(4) with PI step control, dense output and event location.
//!
//! The solver owns every buffer it uses (stages, dense-output coefficients, event values), all
//! fixed-size arrays: a step never allocates. It is reused across runs with [`Dopri5::reset`].

// Stage loops index several arrays in step; iterator zips would hide the tableau.
#![allow(clippy::needless_range_loop)]

use serde::Serialize;
use thiserror::Error;

use crate::ode::system::{EventAction, System, MAX_EVENTS, MAX_EVENT_SAMPLES};
use crate::ode::tableau::*;

/// `ln 1e-4`: the floor of the previous error in the PI controller (Hairer's `facold`).
const LN_ERR_FLOOR: f64 = -9.210_340_371_976_182;

/// Integration settings. Every field has a documented default ([`Tolerances::default`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerances {
    /// Relative tolerance of the local error. Default `1e-8`.
    pub rtol: f64,
    /// Absolute tolerance, multiplied by each component's [`System::scale`]. Default `1e-8`.
    pub atol: f64,
    /// Events are located to this width of the bracketing interval, s. Default `1e-12`.
    pub event_time_tol_s: f64,
    /// Interior points per step at which event functions are checked besides the step's end, so
    /// a double root inside one step (a grazing contact) is not missed. Default 3, at most 16.
    pub event_samples: usize,
    /// Largest step, s. Default `inf` (the driver may set a fraction of the period).
    pub h_max_s: f64,
    /// Most accepted steps in one call of a driver before it gives up. Default 50 000 000.
    pub max_steps: u64,
    /// Most step attempts (accepted and rejected) in one exciter period before a driver with a
    /// period clock ([`Simulation`](crate::simulate::Simulation)) gives up with
    /// [`SolverError::TooManyStepsPerPeriod`]: a cell that cannot be integrated fails in well
    /// under a second instead of running minutes into `max_steps`. A smooth period takes about
    /// 50 to 100 steps. Default 100 000.
    pub max_steps_per_period: u64,
    /// Events closer together than this count as piling up (Zeno behaviour), s. Default `1e-9`.
    pub zeno_window_s: f64,
    /// Most events in a row, each within `zeno_window_s` of the previous one, before the run
    /// is declared Zeno (chattering) and stops with an error. Default 100.
    pub max_zeno_events: u32,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: 1e-8,
            event_time_tol_s: 1e-12,
            event_samples: 3,
            h_max_s: f64::INFINITY,
            max_steps: 50_000_000,
            max_steps_per_period: 100_000,
            zeno_window_s: 1e-9,
            max_zeno_events: 100,
        }
    }
}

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
    #[error("step budget of {max_steps_per_period} steps per exciter period exhausted in period {period_index} (t = {time_s} s): the parameters are too stiff for this period, or raise max_steps_per_period")]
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
    /// A settings value out of range.
    #[error("tolerances: {0}")]
    BadTolerances(String),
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
        let bad = |m: &str| Err(SolverError::BadTolerances(m.to_string()));
        if !(tol.rtol > 0.0 && tol.rtol < 1.0) {
            return bad("rtol must lie in (0, 1)");
        }
        if !(tol.atol > 0.0 && tol.atol.is_finite()) {
            return bad("atol must be a finite value > 0");
        }
        if !(tol.event_time_tol_s > 0.0 && tol.event_time_tol_s.is_finite()) {
            return bad("event_time_tol_s must be a finite value > 0");
        }
        if tol.h_max_s.is_nan() || tol.h_max_s <= 0.0 {
            return bad("h_max_s must be > 0");
        }
        if tol.max_steps_per_period == 0 {
            return bad("max_steps_per_period must be at least 1");
        }
        if tol.event_samples > MAX_EVENT_SAMPLES {
            return bad("event_samples must be at most 16");
        }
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
    pub fn tolerances(&self) -> &Tolerances {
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
    /// `hinit`) unless `keep_step` and a step is known, and arms the system's events.
    pub fn reset<S: System<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        y0: [f64; N],
        keep_step: bool,
    ) -> Result<(), SolverError> {
        debug_assert!(sys.num_events() <= MAX_EVENTS);
        self.t = t0;
        self.y = y0;
        let scale = sys.scale();
        for i in 0..N {
            self.atol[i] = self.tol.atol * scale[i];
        }
        sys.rhs(t0, &self.y, &mut self.f);
        self.stats.num_rhs += 1;
        self.check_finite(t0)?;
        if !(keep_step && self.h > 0.0) {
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
    pub fn set_state<S: System<N>>(&mut self, sys: &S, y: [f64; N]) -> Result<(), SolverError> {
        let t = self.t;
        self.reset(sys, t, y, true)
    }

    fn rearm<S: System<N>>(&mut self, sys: &S) {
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

    fn norm(&self, v: &[f64; N], y: &[f64; N]) -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            let sk = self.atol[i] + self.tol.rtol * y[i].abs();
            let r = v[i] / sk;
            s += r * r;
        }
        (s / N as f64).sqrt()
    }

    fn initial_step<S: System<N>>(&mut self, sys: &S) -> f64 {
        let d0 = self.norm(&self.y, &self.y);
        let d1 = self.norm(&self.f, &self.y);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(self.tol.h_max_s);
        for i in 0..N {
            self.y_stage[i] = self.y[i] + h0 * self.f[i];
        }
        sys.rhs(self.t + h0, &self.y_stage, &mut self.f_new);
        self.stats.num_rhs += 1;
        let mut diff = [0.0; N];
        for i in 0..N {
            diff[i] = self.f_new[i] - self.f[i];
        }
        let d2 = self.norm(&diff, &self.y) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(0.2)
        };
        (100.0 * h0).min(h1).min(self.tol.h_max_s)
    }

    /// `θ` and `1 - θ` of `t` in the last accepted step, `None` before any step.
    #[inline]
    fn dense_theta(&self, t: f64) -> Option<(f64, f64)> {
        if self.dense_h == 0.0 {
            return None;
        }
        let th = (t - self.dense_t_old) / self.dense_h;
        Some((th, 1.0 - th))
    }

    /// Evaluates the dense output of the last accepted step at `t` (inside that step).
    pub fn interpolate(&self, t: f64, out: &mut [f64; N]) {
        let Some((th, th1)) = self.dense_theta(t) else {
            *out = self.y;
            return;
        };
        let r = &self.rcont;
        for i in 0..N {
            out[i] = r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
        }
    }

    /// The time derivative of the dense output of the last accepted step at `t` (inside that
    /// step), per second. At the step's ends it is the right-hand side there (`k1` and the
    /// FSAL stage), so the interpolant is C¹ from one accepted step to the next; not across an
    /// event's reset or a [`set_state`](Self::set_state), and at an event inside a step it is
    /// the polynomial's rate there, not the right-hand side of the located state.
    pub fn interpolate_rate(&self, t: f64, out: &mut [f64; N]) {
        let Some((th, th1)) = self.dense_theta(t) else {
            *out = self.f;
            return;
        };
        let r = &self.rcont;
        for i in 0..N {
            // y = r0 + θ C, C = r1 + (1-θ) B, B = r2 + θ A, A = r3 + (1-θ) r4.
            let a = r[3][i] + th1 * r[4][i];
            let b = r[2][i] + th * a;
            let c = r[1][i] + th1 * b;
            let db = a - th * r[4][i];
            let dc = th1 * db - b;
            out[i] = (c + th * dc) / self.dense_h;
        }
    }

    /// One accepted step towards `t_stop` (never past it), with event location.
    pub fn step<S: System<N>>(
        &mut self,
        sys: &mut S,
        t_stop: f64,
    ) -> Result<StepResult, SolverError> {
        let remaining = t_stop - self.t;
        if remaining <= 4.0 * f64::EPSILON * self.t.abs().max(1e-300) {
            return Ok(StepResult::Done);
        }
        let mut h = self.h.min(self.tol.h_max_s);
        loop {
            // Land exactly on t_stop rather than leave a sliver (as Hairer's dopri5).
            let h_try = if 1.01 * h >= remaining { remaining } else { h };
            let h_min = 16.0 * f64::EPSILON * self.t.abs().max(1e-3);
            // A sliver to the stop (a few ulp, as between a section just before a period
            // boundary and the boundary) is taken as it is: only a step the controller shrank
            // below `h_min` is a collapse.
            let sliver = h_try == remaining && h_try < h_min;
            if h_try < h_min && !sliver {
                return Err(SolverError::StepSizeTooSmall {
                    time_s: self.t,
                    h_s: h_try,
                });
            }
            let t_end = if h_try == remaining {
                t_stop
            } else {
                self.t + h_try
            };
            // The squared norm: the step waits for the controller, so a square root less on
            // that path is a shorter step.
            let err_sq = self.attempt(sys, h_try);
            if err_sq.is_finite() && err_sq <= 1.0 {
                // Accepted. PI controller (Hairer's dopri5: beta = 0.04), in logarithms with
                // the previous error's log kept, so a step costs one ln and one exp, and the
                // new step is a product (the factor's reciprocal taken inside the exp).
                const BETA: f64 = 0.04;
                const EXPO1: f64 = 0.2 - BETA * 0.75;
                const SAFE: f64 = 0.9;
                // One ln serves both: ln is monotonic, so ln(max(err, 1e-4)) is
                // max(ln err, ln 1e-4) exactly.
                let ln_err = 0.5 * err_sq.max(1e-300).ln();
                // h_try / fac with fac = (err^EXPO1 / err_old^BETA / SAFE) in [0.1, 5].
                let growth =
                    (SAFE * (BETA * self.ln_err_old - EXPO1 * ln_err).exp()).clamp(0.2, 10.0);
                let mut h_new = h_try * growth;
                if self.last_rejected {
                    h_new = h_new.min(h_try);
                }
                self.ln_err_old = if err_sq >= 1e-8 { ln_err } else { LN_ERR_FLOOR };
                self.last_rejected = false;
                // A sliver says nothing of the step size: the proposal before it stands.
                self.h = if sliver {
                    h
                } else {
                    h_new.min(self.tol.h_max_s)
                };
                return self.accept(sys, h_try, t_end);
            }
            self.stats.rejected_steps += 1;
            self.last_rejected = true;
            h = if err_sq.is_finite() {
                const SAFE: f64 = 0.9;
                // err^0.2 = (err^2)^0.1
                h_try / (err_sq.powf(0.1) / SAFE).min(10.0)
            } else {
                h_try * 0.25
            };
        }
    }

    /// Computes stages for a step of `h` from the current state; returns the squared error norm
    /// (the mean of the squared scaled errors).
    fn attempt<S: System<N>>(&mut self, sys: &S, h: f64) -> f64 {
        let t = self.t;
        let y = self.y;
        let k1 = self.f;
        let [k2, k3, k4, k5, k6, _] = &mut self.k;
        let ys = &mut self.y_stage;
        // The time-only forcing of the interior stages together (the system may share work
        // between them); the last stage and the FSAL derivative share the step's end.
        let mut u = [0.0; 4];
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
    fn accept<S: System<N>>(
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
            sys.rhs(t_event, &self.y, &mut self.f);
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

    /// The earliest event in `[t_old, t_end]`. Updates `g_prev` to the values at `t_end` when
    /// there is none.
    ///
    /// Each active event function is sampled at the step's end and at `event_samples` interior
    /// points of the dense output. An event is found where a sample interval goes from `> 0` to
    /// `<= 0`, and also where the samples have an interior local minimum above zero but the
    /// function dips to zero between them (a grazing contact): the minimum is then searched on
    /// the dense output. When one event is located, every other active function is evaluated at
    /// that instant: one that is already `<= 0` crossed first and wins.
    ///
    /// A function that is not strictly positive at the start of the first step after a reset is
    /// probed a little later (`PROBE` of the first sample interval): if it has risen by then, it
    /// is armed from there. So a function that starts at exactly zero after a reset and moves
    /// away never fires at the reset, while one that rises and falls back within the first
    /// interval (a short flight) is still caught.
    fn find_event<S: System<N>>(
        &mut self,
        sys: &S,
        t_old: f64,
        t_end: f64,
    ) -> Option<(usize, f64)> {
        const PROBE: f64 = 1e-3;
        let m = self.num_events;
        if m == 0 || self.active == 0 {
            return None;
        }
        let mut g_end = [0.0; MAX_EVENTS];
        if t_end == t_old + self.dense_h {
            // f_new is f(t_end, y_new) exactly: the last stage was evaluated there.
            sys.events_with_rate(t_end, &self.y_new, &self.f_new, &mut g_end[..m]);
        } else {
            sys.events(t_end, &self.y_new, &mut g_end[..m]);
        }
        if self.no_event_possible(sys, t_end - t_old, &g_end) {
            // What the full search below would conclude, without its interior samples.
            self.fresh = false;
            self.g_prev = g_end; // whole arrays: a fixed-size copy, not a memcpy call
            return None;
        }
        let n = self.tol.event_samples + 1;
        let mut y_s = [0.0; N];
        // Sample times and values; row 0 is the start (per event: t_a, g_prev).
        let mut ts = [0.0; MAX_EVENT_SAMPLES + 2];
        let mut gs = [[0.0; MAX_EVENTS]; MAX_EVENT_SAMPLES + 2];
        let mut t_a = [t_old; MAX_EVENTS];
        if self.fresh {
            self.fresh = false;
            let t_probe = t_old + PROBE * (t_end - t_old) / n as f64;
            self.interpolate(t_probe, &mut y_s);
            sys.events(t_probe, &y_s, &mut self.g_tmp[..m]);
            for i in 0..m {
                if self.g_prev[i] <= 0.0 && self.g_tmp[i] > 0.0 {
                    self.g_prev[i] = self.g_tmp[i];
                    t_a[i] = t_probe;
                }
            }
        }
        ts[0] = t_old;
        gs[0] = self.g_prev;
        for j in 1..=n {
            let t_s = if j == n {
                t_end
            } else {
                t_old + (t_end - t_old) * (j as f64 / n as f64)
            };
            ts[j] = t_s;
            if j == n {
                gs[j] = g_end;
            } else {
                self.interpolate(t_s, &mut y_s);
                sys.events(t_s, &y_s, &mut gs[j][..m]);
            }
        }
        let mut best: Option<(usize, f64)> = None;
        for i in 0..m {
            if self.active & (1 << i) == 0 {
                continue;
            }
            let start = |k: usize| if k == 0 { t_a[i] } else { ts[k] };
            // First sign change, and the interval it is in.
            let mut cross = None;
            for k in 1..=n {
                if gs[k - 1][i] > 0.0 && gs[k][i] <= 0.0 {
                    cross = Some(k);
                    break;
                }
            }
            let mut root =
                cross.map(|k| self.locate(sys, i, start(k - 1), ts[k], gs[k - 1][i], gs[k][i]));
            // Grazing dips before that interval: interior local minima of the samples, and a
            // minimum inside the first interval when the function falls at the step's start.
            let last = cross.map_or(n, |k| k - 1);
            if cross != Some(1) && gs[0][i] > 0.0 && gs[1][i] > 0.0 && gs[1][i] > gs[0][i] {
                let t0 = start(0);
                let t_probe = t0 + 1e-3 * (ts[1] - t0);
                self.interpolate(t_probe, &mut y_s);
                sys.events(t_probe, &y_s, &mut self.g_tmp[..m]);
                if self.g_tmp[i] < gs[0][i] {
                    let (t_min, g_min) = self.minimize(sys, i, t0, ts[1]);
                    if g_min <= 0.0 {
                        let r = self.locate(sys, i, t0, t_min, gs[0][i], g_min);
                        if root.is_none_or(|t| r < t) {
                            root = Some(r);
                        }
                    }
                }
            }
            // ... and inside the last interval when the function rises again at the step's end.
            if cross.is_none() && gs[n][i] > 0.0 && gs[n - 1][i] > gs[n][i] {
                let t1 = ts[n - 1].max(start(n - 1));
                let t_probe = t_end - 1e-3 * (t_end - t1);
                self.interpolate(t_probe, &mut y_s);
                sys.events(t_probe, &y_s, &mut self.g_tmp[..m]);
                if self.g_tmp[i] < gs[n][i] {
                    let (t_min, g_min) = self.minimize(sys, i, t1, t_end);
                    if g_min <= 0.0 {
                        let r = self.locate(sys, i, t1, t_min, gs[n - 1][i], g_min);
                        if root.is_none_or(|t| r < t) {
                            root = Some(r);
                        }
                    }
                }
            }
            for k in 1..last {
                let (g0, g1, g2) = (gs[k - 1][i], gs[k][i], gs[k + 1][i]);
                if g0 > 0.0 && g1 > 0.0 && g2 > 0.0 && g1 <= g0 && g1 <= g2 {
                    let (t_min, g_min) = self.minimize(sys, i, start(k - 1), ts[k + 1]);
                    if g_min <= 0.0 {
                        let r = self.locate(sys, i, start(k - 1), t_min, g0, g_min);
                        if root.is_none_or(|t| r < t) {
                            root = Some(r);
                        }
                        break;
                    }
                }
            }
            if let Some(r) = root {
                if best.is_none_or(|(_, tb)| r < tb) {
                    best = Some((i, r));
                }
            }
        }
        // Every other active function at the chosen instant: one already at or below zero
        // crossed earlier (its crossing was hidden inside a sample interval).
        if let Some((i_best, t_best)) = best {
            self.interpolate(t_best, &mut y_s);
            sys.events(t_best, &y_s, &mut self.g_tmp[..m]);
            let g_at = self.g_tmp;
            let mut out = (i_best, t_best);
            for i in 0..m {
                if i == i_best || self.active & (1 << i) == 0 || g_at[i] > 0.0 {
                    continue;
                }
                // The last sample before t_best where function i was positive.
                let mut k = 0;
                while k < n && ts[k + 1] < t_best && gs[k + 1][i] > 0.0 {
                    k += 1;
                }
                let t0 = if k == 0 { t_a[i] } else { ts[k] };
                if gs[k][i] > 0.0 && t0 < t_best {
                    let r = self.locate(sys, i, t0, t_best, gs[k][i], g_at[i]);
                    if r < out.1 {
                        out = (i, r);
                    }
                }
            }
            return Some(out);
        }
        self.g_prev = gs[n];
        None
    }

    /// The cheap bound test before the interior samples: true when no active event function can
    /// reach zero inside the step, so [`find_event`](Self::find_event) would find nothing.
    ///
    /// Each component of the dense output stays within `dev_i = (|r2| + |r3| + |r4|/4) / 4` of
    /// its chord (`θ(1-θ) <= 1/4` in `y(θ) = r0 + θ r1 + θ(1-θ)(r2 + θ(r3 + (1-θ) r4))`); the
    /// system turns that into how far each function can fall below its own chord
    /// ([`System::event_chord_slack`]). When both ends of every active function are above twice
    /// that slack (a margin for rounding), the function is positive on the whole step. A system
    /// that gives no slack is always searched in full.
    fn no_event_possible<S: System<N>>(&self, sys: &S, h: f64, g_end: &[f64; MAX_EVENTS]) -> bool {
        let r = &self.rcont;
        let mut dev = [0.0; N];
        for i in 0..N {
            dev[i] = 0.25 * (r[2][i].abs() + r[3][i].abs() + 0.25 * r[4][i].abs());
        }
        (0..self.num_events)
            .filter(|&i| self.active & (1 << i) != 0)
            .all(|i| match sys.event_chord_slack(i, &dev, h) {
                Some(slack) => self.g_prev[i].min(g_end[i]) > 2.0 * slack,
                None => false,
            })
    }

    /// Golden-section search for the minimum of event function `i` on `[a, b]` (dense output).
    fn minimize<S: System<N>>(&mut self, sys: &S, i: usize, mut a: f64, mut b: f64) -> (f64, f64) {
        const R: f64 = 0.618_033_988_749_894_8;
        let m = self.num_events;
        let mut y = [0.0; N];
        let mut eval = |s: &mut Self, t: f64| {
            s.interpolate(t, &mut y);
            sys.events(t, &y, &mut s.g_tmp[..m]);
            s.g_tmp[i]
        };
        let mut c = b - R * (b - a);
        let mut d = a + R * (b - a);
        let mut gc = eval(self, c);
        let mut gd = eval(self, d);
        for _ in 0..40 {
            if gc.min(gd) <= 0.0 || b - a <= self.tol.event_time_tol_s {
                break;
            }
            if gc < gd {
                b = d;
                d = c;
                gd = gc;
                c = b - R * (b - a);
                gc = eval(self, c);
            } else {
                a = c;
                c = d;
                gc = gd;
                d = a + R * (b - a);
                gd = eval(self, d);
            }
        }
        if gc <= gd {
            (c, gc)
        } else {
            (d, gd)
        }
    }

    /// Illinois (modified regula falsi) on the dense output: `g_i(a) > 0 >= g_i(b)`. Stops at
    /// a bracket of `event_time_tol_s`, or of two adjacent floats where the clock cannot
    /// resolve the tolerance.
    fn locate<S: System<N>>(
        &mut self,
        sys: &S,
        i: usize,
        mut a: f64,
        mut b: f64,
        mut ga: f64,
        mut gb: f64,
    ) -> f64 {
        let m = self.num_events;
        let mut y = [0.0; N];
        let mut side = 0i8;
        for _ in 0..200 {
            if b - a <= self.tol.event_time_tol_s {
                break;
            }
            let mut c = (a * gb - b * ga) / (gb - ga);
            if !(c > a && c < b) {
                c = 0.5 * (a + b);
                // a and b adjacent floats: late in a long run (t = 1e4 s, an ulp of 2e-12 s)
                // the tolerance can lie below the clock's resolution.
                if !(c > a && c < b) {
                    break;
                }
            }
            self.interpolate(c, &mut y);
            sys.events(c, &y, &mut self.g_tmp[..m]);
            let gc = self.g_tmp[i];
            if gc > 0.0 {
                a = c;
                ga = gc;
                if side == 1 {
                    gb *= 0.5;
                }
                side = 1;
            } else {
                b = c;
                gb = gc;
                if side == -1 {
                    ga *= 0.5;
                }
                side = -1;
            }
        }
        // The first point at or after the crossing: the event is never placed before it.
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator x'' = -x.
    struct Oscillator;
    impl System<2> for Oscillator {
        fn rhs(&self, _t: f64, y: &[f64; 2], d: &mut [f64; 2]) {
            d[0] = y[1];
            d[1] = -y[0];
        }
    }

    fn run_to<S: System<N>, const N: usize>(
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
        s.reset(&Oscillator, 0.0, [1.0, 0.0], false).unwrap();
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
        s.reset(&Oscillator, 0.0, [1.0, 0.0], false).unwrap();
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

    #[test]
    fn bouncing_ball_event_times_match_closed_form() {
        let e = 0.8;
        let h0 = 1.0;
        let mut ball = Ball { restitution: e };
        let mut s = Dopri5::new(Tolerances::default()).unwrap();
        s.reset(&ball, 0.0, [h0, 0.0], false).unwrap();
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

    /// The trait's generic method (`forcings_after`) is kept off trait objects: a system can
    /// still be handed around as `&dyn System<N>`.
    #[test]
    fn a_system_can_be_a_trait_object() {
        let s: &dyn System<2> = &Oscillator;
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

    #[test]
    fn a_state_that_overflows_is_an_error_naming_its_component() {
        let mut s = Dopri5::new(Tolerances::default()).unwrap();
        s.reset(&Overflowing, 0.0, [0.0, 1.7e308], false).unwrap();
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
        let e = s
            .reset(&Overflowing, 0.0, [f64::NAN, 0.0], false)
            .unwrap_err();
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
        s.reset(&ball, t0, [1.0, 0.0], false).unwrap();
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
        s.reset(&ball, 0.0, [1.0, 0.0], false).unwrap();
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
        s.reset(&ball, 0.0, [1.0, 0.0], false).unwrap();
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
        s.reset(&sys, 0.0, [0.0], false).unwrap();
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
            s.reset(&sys, 0.0, [0.0], false).unwrap();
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
        s.reset(&sys, 0.0, [0.0], false).unwrap();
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

    #[test]
    fn finite_time_blowup_is_an_error_carrying_its_time() {
        // y' = y², y(0) = 1: y = 1/(1-t) blows up at t = 1.
        let mut s = Dopri5::new(Tolerances::default()).unwrap();
        s.reset(&Blowup, 0.0, [1.0], false).unwrap();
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

    #[test]
    fn bad_tolerances_are_rejected() {
        let t = Tolerances {
            rtol: 0.0,
            ..Default::default()
        };
        assert!(matches!(
            Dopri5::<1>::new(t),
            Err(SolverError::BadTolerances(_))
        ));
    }
}
