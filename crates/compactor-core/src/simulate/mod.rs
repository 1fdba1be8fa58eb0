//! Runs: [`Simulation`] drives the plate model through excitation periods and feeds
//! [`Observer`]s; [`Recorder`], [`EventLog`], [`PeriodStats`] and [`Stroboscope`] are the
//! observers most runs need.
//!
//! The run stops on every period boundary `t_k = k T` (`T = 1/f`, counted from t = 0), so each
//! accepted step lies inside one period and the stroboscopic samples are exact states, not
//! interpolations.
//!
//! ```
//! use compactor_core::{Scenario, simulate::{Simulation, PeriodStats}, ode::Tolerances};
//! let s = Scenario::bundled("frame1").unwrap();
//! let mut sim = Simulation::new(&s.params, Tolerances::default()).unwrap();
//! let mut stats = PeriodStats::default();
//! sim.run_periods(20, &mut stats).unwrap();
//! assert_eq!(stats.periods().len(), 20);
//! assert!(stats.periods()[19].peak_force_n > 0.0);
//! ```

mod observers;
mod period_stats;
mod stroboscope;

pub use observers::{EventLog, ForceSampler, GridSampler, Observer, Recorder};
pub(crate) use observers::{Grid, Instants};
pub use period_stats::{PeriodFigures, PeriodStats, PeriodTotals};
pub use stroboscope::{Stroboscope, SECTION_LEN, SECTION_NAMES};

use serde::Serialize;
use thiserror::Error;

use crate::model::{EventKind, HybridModel, Phase, PlateModel, State, Transition, STATE_LEN};
use crate::ode::{Dopri5, SolverError, StepResult, Tolerances};
use crate::scenario::params::{ModelParams, ParamError};

/// Why a run failed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// The parameters are out of range.
    #[error("invalid parameters: {0}")]
    Invalid(#[from] ParamError),
    /// The integrator gave up (the error carries the time).
    #[error(transparent)]
    Solver(#[from] SolverError),
}

/// A located event of the vertical model as observers see it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EventRecord {
    /// Event time, s.
    pub t_s: f64,
    /// Which transition.
    pub kind: EventKind,
    /// Phase before.
    pub from: Phase,
    /// Phase after.
    pub to: Phase,
    /// Soil force just before the event, N.
    pub force_before_n: f64,
    /// Soil force just after, N (differs only at an elastic-soil touchdown).
    pub force_after_n: f64,
}

impl Transition for EventRecord {
    fn t_s(&self) -> f64 {
        self.t_s
    }

    fn kind(&self) -> EventKind {
        self.kind
    }

    fn plate_peak_n(&self) -> Option<f64> {
        (self.kind == EventKind::ForcePeak).then_some(self.force_before_n)
    }

    fn plate_touchdown(&self) -> bool {
        self.kind == EventKind::Touchdown
    }
}

/// One accepted step, as observers see it: evaluate any instant inside it.
pub struct StepView<'a, M: HybridModel<N> = PlateModel, const N: usize = STATE_LEN> {
    /// Start of the step, s.
    pub t_start_s: f64,
    /// End of the step (an event time if the step ended in one), s.
    pub t_end_s: f64,
    /// The phase throughout the step.
    pub phase: M::Phase,
    /// The event slot that ends the step, if one does (its reset comes after this view).
    pub event_index: Option<usize>,
    model: &'a M,
    solver: &'a Dopri5<N>,
    end: Option<&'a [f64; N]>,
}

impl<M: HybridModel<N>, const N: usize> StepView<'_, M, N> {
    /// The state at `t` in `[t_start_s, t_end_s]`, from the dense output.
    pub fn state_at(&self, t: f64) -> M::Observed {
        let y = self.raw_at(t);
        self.model.observe_in(self.phase, t, &y)
    }

    /// The model (parameters; its phase may already be the one after the step's event).
    pub(crate) fn model(&self) -> &M {
        self.model
    }

    /// Exciter power at `t` in the step, W: the mechanical power the drive delivers to the
    /// unbalance.
    pub fn exciter_power_w(&self, t: f64) -> f64 {
        let y = self.raw_at(t);
        self.model.exciter_power_w(t, &y)
    }

    /// `∫ P_ex dt` over the step, J, by 3-point Gauss–Legendre quadrature on the dense output
    /// (exact for polynomials of degree 5; the dense output is a quartic and `F_ex` a sine
    /// over about T/50). The reference the observers' cheaper quadrature is tested against.
    #[cfg(test)]
    pub(crate) fn exciter_work_j(&self) -> f64 {
        let h = self.t_end_s - self.t_start_s;
        let mid = self.t_start_s + 0.5 * h;
        let off = 0.5 * h * GL3_NODE;
        0.5 * h
            * (GL3_OUTER_WEIGHT
                * (self.exciter_power_w(mid - off) + self.exciter_power_w(mid + off))
                + GL3_MIDDLE_WEIGHT * self.exciter_power_w(mid))
    }

    /// The time derivative of the raw state at `t` in the step, from the dense output (whose
    /// extremes between the step's ends it locates: the interpolant is C¹).
    pub(crate) fn raw_rate_at(&self, t: f64) -> [f64; N] {
        let mut d = [0.0; N];
        self.solver.interpolate_rate(t, &mut d);
        d
    }

    /// The model's section components and tracked quantities at `t` in the step, from the raw
    /// state (cheap: no exciter force).
    #[inline]
    pub(crate) fn section_at(&self, t: f64) -> (M::Section, M::Tracked) {
        self.model.section_in(self.phase, &self.raw_at(t))
    }

    /// The raw state vector at `t` in the step.
    pub fn raw_at(&self, t: f64) -> [f64; N] {
        match self.end {
            Some(y) if t == self.t_end_s => *y,
            _ => {
                let mut y = [0.0; N];
                self.solver.interpolate(t, &mut y);
                y
            }
        }
    }
}

impl StepView<'_> {
    /// The vertical model's event that ends the step, if one does.
    pub fn event(&self) -> Option<EventKind> {
        self.event_index.map(EventKind::from_index)
    }
}

/// Gauss–Legendre, 3 points on [-1, 1]: nodes `0, ±sqrt(3/5)`, weights `8/9` and `5/9`.
const GL3_NODE: f64 = 0.774_596_669_241_483_4;
const GL3_OUTER_WEIGHT: f64 = 5.0 / 9.0;
const GL3_MIDDLE_WEIGHT: f64 = 8.0 / 9.0;

/// Work and event counts of a simulation so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct RunCounts {
    /// Accepted integrator steps.
    pub steps: u64,
    /// Rejected integrator steps.
    pub rejected_steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Force peaks (L → U).
    pub force_peaks: u64,
    /// Force valleys (U → L).
    pub force_valleys: u64,
    /// Lift-offs (U → F).
    pub lift_offs: u64,
    /// Touchdowns (F → L/U).
    pub touchdowns: u64,
    /// Completed excitation periods.
    pub periods: u64,
}

impl RunCounts {
    /// All events.
    pub fn events(&self) -> u64 {
        self.force_peaks + self.force_valleys + self.lift_offs + self.touchdowns
    }
}

/// One plate compactor run: the model, its integrator and its clock. Generic over the model
/// ([`HybridModel`]); the default is the vertical model, which [`Simulation::new`] builds.
#[derive(Debug, Clone)]
pub struct Simulation<M: HybridModel<N> = PlateModel, const N: usize = STATE_LEN> {
    model: M,
    solver: Dopri5<N>,
    period_s: f64,
    /// Index of the period the clock is in (`t` in `[k T, (k+1) T)`).
    period_index: u64,
    counts: RunCounts,
    steps_at_start: u64,
}

impl Simulation {
    /// A run from MODEL.md's default initial state: static equilibrium in contact, at rest,
    /// exciter switched on at t = 0 at full frequency. The step is capped at `T/8` unless
    /// `tol.h_max_s` is smaller.
    pub fn new(params: &ModelParams, tol: Tolerances) -> Result<Self, SimError> {
        params.validate()?;
        let model = PlateModel::new(params);
        let (y0, phase) = model.equilibrium();
        Self::with_state(params, tol, 0.0, y0, phase)
    }

    /// A run from a given raw state and phase at `t0_s` (which should be a period boundary for
    /// the per-period figures to line up).
    pub fn with_state(
        params: &ModelParams,
        tol: Tolerances,
        t0_s: f64,
        y0: State,
        phase: Phase,
    ) -> Result<Self, SimError> {
        params.validate()?;
        Self::of_model(PlateModel::new(params), tol, t0_s, y0, phase)
    }
}

impl<M: HybridModel<N>, const N: usize> Simulation<M, N> {
    /// A run of `model` (built from validated parameters) from raw state `y0` in `phase` at
    /// `t0_s`. The step is capped at `T/8` unless `tol.h_max_s` is smaller.
    pub(crate) fn of_model(
        mut model: M,
        tol: Tolerances,
        t0_s: f64,
        y0: [f64; N],
        phase: M::Phase,
    ) -> Result<Self, SimError> {
        model.set_phase(phase);
        let period_s = model.period_s();
        let tol = Tolerances {
            h_max_s: tol.h_max_s.min(period_s / 8.0),
            ..tol
        };
        let mut solver = Dopri5::new(tol)?;
        solver.reset(&model, t0_s, y0)?;
        let period_index = (t0_s / period_s + 1e-9).floor().max(0.0) as u64;
        Ok(Self {
            model,
            solver,
            period_s,
            period_index,
            counts: RunCounts::default(),
            steps_at_start: 0,
        })
    }

    /// The model (parameters, phase).
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Excitation period `T`, s.
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Current time, s.
    pub fn t_s(&self) -> f64 {
        self.solver.t()
    }

    /// Current raw state vector and phase.
    pub fn raw_state(&self) -> ([f64; N], M::Phase) {
        (*self.solver.y(), self.model.phase())
    }

    /// Current state with all derived quantities.
    pub fn state(&self) -> M::Observed {
        self.model.observe(self.solver.t(), self.solver.y())
    }

    /// Replaces the state (same time), e.g. for a renormalised Lyapunov partner.
    pub fn set_state(&mut self, y: [f64; N], phase: M::Phase) -> Result<(), SimError> {
        self.model.set_phase(phase);
        self.solver.set_state(&self.model, y)?;
        Ok(())
    }

    /// Counts so far (a model with several contact points counts each point's transitions).
    pub fn counts(&self) -> RunCounts {
        let st = self.solver.stats();
        RunCounts {
            steps: st.accepted_steps,
            rejected_steps: st.rejected_steps,
            rhs_evals: st.num_rhs,
            ..self.counts
        }
    }

    /// The integration settings in force (with the period cap applied).
    pub fn tolerances(&self) -> &Tolerances {
        self.solver.tolerances()
    }

    /// Runs `n` whole excitation periods from the current period boundary.
    pub fn run_periods(
        &mut self,
        n: u64,
        observer: &mut impl Observer<M, N>,
    ) -> Result<(), SimError> {
        let end = self.period_index + n;
        self.steps_at_start = self.solver.stats().accepted_steps;
        while self.period_index < end {
            let boundary = (self.period_index + 1) as f64 * self.period_s;
            self.advance_to(boundary, observer)?;
            self.period_index += 1;
            self.counts.periods += 1;
            observer.on_period(self.period_index - 1, &self.state());
        }
        observer.on_finish(&self.state());
        Ok(())
    }

    /// Runs until `t_end_s` (period boundaries on the way are reported).
    pub fn run_until(
        &mut self,
        t_end_s: f64,
        observer: &mut impl Observer<M, N>,
    ) -> Result<(), SimError> {
        self.steps_at_start = self.solver.stats().accepted_steps;
        while self.solver.t() < t_end_s {
            let boundary = (self.period_index + 1) as f64 * self.period_s;
            if boundary <= t_end_s {
                self.advance_to(boundary, observer)?;
                self.period_index += 1;
                self.counts.periods += 1;
                observer.on_period(self.period_index - 1, &self.state());
            } else {
                self.advance_to(t_end_s, observer)?;
                break;
            }
        }
        observer.on_finish(&self.state());
        Ok(())
    }

    /// Step attempts (accepted and rejected) so far.
    fn attempts(&self) -> u64 {
        let st = self.solver.stats();
        st.accepted_steps + st.rejected_steps
    }

    /// Integrates to `t_stop`, which lies in the current period (at most its end).
    fn advance_to(
        &mut self,
        t_stop: f64,
        observer: &mut impl Observer<M, N>,
    ) -> Result<(), SimError> {
        let max_steps = self.solver.tolerances().max_steps;
        let budget = self.solver.tolerances().max_steps_per_period;
        let attempts_at_start = self.attempts();
        loop {
            let phase = self.model.phase();
            let result = self.solver.step(&mut self.model, t_stop)?;
            let taken = self.solver.stats().accepted_steps - self.steps_at_start;
            match result {
                StepResult::Done => return Ok(()),
                StepResult::Step { t_old, t } => {
                    let view = StepView {
                        t_start_s: t_old,
                        t_end_s: t,
                        phase,
                        event_index: None,
                        model: &self.model,
                        solver: &self.solver,
                        end: Some(self.solver.y()),
                    };
                    observer.on_step(&view);
                }
                StepResult::Event {
                    t_old, t, index, ..
                } => {
                    let mut y_before = [0.0; N];
                    self.solver.interpolate(t, &mut y_before);
                    let view = StepView {
                        t_start_s: t_old,
                        t_end_s: t,
                        phase,
                        event_index: Some(index),
                        model: &self.model,
                        solver: &self.solver,
                        end: Some(&y_before),
                    };
                    observer.on_step(&view);
                    let before = self.model.observe_in(phase, t, &y_before);
                    let after = self.state();
                    let counts = &mut self.counts;
                    self.model.transitions(
                        t,
                        index,
                        phase,
                        &y_before,
                        self.solver.y(),
                        &mut |e: M::Event| {
                            match e.kind() {
                                EventKind::ForcePeak => counts.force_peaks += 1,
                                EventKind::ForceValley => counts.force_valleys += 1,
                                EventKind::LiftOff => counts.lift_offs += 1,
                                EventKind::Touchdown => counts.touchdowns += 1,
                            }
                            observer.on_event(&e, &before, &after);
                        },
                    );
                }
            }
            if self.attempts() - attempts_at_start > budget {
                return Err(SolverError::TooManyStepsPerPeriod {
                    time_s: self.solver.t(),
                    period_index: self.period_index,
                    max_steps_per_period: budget,
                }
                .into());
            }
            if taken > max_steps {
                return Err(SolverError::TooManySteps {
                    time_s: self.solver.t(),
                    max_steps,
                }
                .into());
            }
        }
    }
}
