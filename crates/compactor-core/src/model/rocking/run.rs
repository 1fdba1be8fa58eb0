//! [`RockingRun`]: a small runner for the rocking model with the vertical
//! [`Simulation`](crate::simulate::Simulation)'s clock (a stop on every period boundary, steps
//! capped at `T/8`, the per-period step budget), until the runs are generic over the model.

use serde::Serialize;

use super::{Edge, RockingGeometry, RockingModel, RockingState, State, STATE_LEN};
use crate::model::{EventKind, Phase};
use crate::ode::{Dopri5, SolverError, Stats, StepResult, Tolerances};
use crate::params::ModelParams;
use crate::simulate::SimError;

/// One edge's transition, as observers see it. When both edges switch at one instant, each has
/// its record, in edge order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EdgeEvent {
    /// Event time, s.
    pub t_s: f64,
    /// The edge that switched.
    pub edge: Edge,
    /// Which transition.
    pub kind: EventKind,
    /// Its phase before.
    pub from: Phase,
    /// Its phase after.
    pub to: Phase,
    /// Its soil force just before, N.
    pub force_before_n: f64,
    /// Its soil force just after, N (differs only at an elastic-soil touchdown).
    pub force_after_n: f64,
    /// True when the integrator located this edge's event; false for an edge that crossed
    /// with the located one and switched in the same reset.
    pub located: bool,
}

/// One accepted step of a [`RockingRun`]: evaluate any instant inside it.
pub struct RockingStepView<'a> {
    /// Start of the step, s.
    pub t_start_s: f64,
    /// End of the step (an event time if the step ended in one), s.
    pub t_end_s: f64,
    /// The phases throughout the step.
    pub phases: [Phase; 2],
    model: &'a RockingModel,
    solver: &'a Dopri5<STATE_LEN>,
    end: &'a State,
}

impl RockingStepView<'_> {
    /// The raw state at `t` in `[t_start_s, t_end_s]`, from the dense output.
    pub fn raw_at(&self, t: f64) -> State {
        if t == self.t_end_s {
            return *self.end;
        }
        let mut y = [0.0; STATE_LEN];
        self.solver.interpolate(t, &mut y);
        y
    }

    /// The state at `t` in the step with all derived quantities.
    pub fn state_at(&self, t: f64) -> RockingState {
        self.model.observe_in(self.phases, t, &self.raw_at(t))
    }
}

/// Receives what a [`RockingRun`] does; every method has a no-op default.
pub trait RockingObserver {
    /// After each accepted step (before the event that may end it).
    fn on_step(&mut self, _step: &RockingStepView<'_>) {}
    /// At each edge's transition.
    fn on_event(&mut self, _event: &EdgeEvent) {}
    /// At each period boundary `t = (index + 1) T`, with the exact state there.
    fn on_period(&mut self, _index: u64, _state: &RockingState) {}
}

impl RockingObserver for () {}

/// Samples a run on the grid `k dt` from the dense output, and keeps every edge event.
#[derive(Debug, Clone, Default)]
pub struct RockingRecorder {
    dt_s: f64,
    next_k: u64,
    /// The samples, in time order.
    pub rows: Vec<RockingState>,
    /// The edge events, in order.
    pub events: Vec<EdgeEvent>,
}

impl RockingRecorder {
    /// Samples every `dt_s` seconds from `from_s` on.
    pub fn new(dt_s: f64, from_s: f64) -> Self {
        Self {
            dt_s,
            next_k: (from_s / dt_s).ceil().max(0.0) as u64,
            rows: Vec::new(),
            events: Vec::new(),
        }
    }
}

impl RockingObserver for RockingRecorder {
    fn on_step(&mut self, step: &RockingStepView<'_>) {
        loop {
            let t = self.next_k as f64 * self.dt_s;
            if t > step.t_end_s {
                return;
            }
            if t >= step.t_start_s {
                self.rows.push(step.state_at(t));
            }
            self.next_k += 1;
        }
    }

    fn on_event(&mut self, event: &EdgeEvent) {
        self.events.push(*event);
    }
}

/// One rocking-plate run: the model, its integrator and its clock.
#[derive(Debug, Clone)]
pub struct RockingRun {
    model: RockingModel,
    solver: Dopri5<STATE_LEN>,
    period_s: f64,
    period_index: u64,
}

impl RockingRun {
    /// A run from the static equilibrium (both edges in contact, at rest), the exciter switched
    /// on at t = 0 at full frequency.
    pub fn new(
        params: &ModelParams,
        geometry: &RockingGeometry,
        tol: Tolerances,
    ) -> Result<Self, SimError> {
        params.validate()?;
        geometry.validate()?;
        let (y0, phases) = RockingModel::new(params, geometry).equilibrium();
        Self::with_state(params, geometry, tol, 0.0, y0, phases)
    }

    /// A run from a raw state and the edges' phases at `t0_s` (a period boundary, for the
    /// periods to line up).
    pub fn with_state(
        params: &ModelParams,
        geometry: &RockingGeometry,
        tol: Tolerances,
        t0_s: f64,
        y0: State,
        phases: [Phase; 2],
    ) -> Result<Self, SimError> {
        params.validate()?;
        geometry.validate()?;
        let mut model = RockingModel::new(params, geometry);
        model.set_phases(phases);
        let period_s = params.exciter.period_s();
        // As the vertical Simulation: the same cap, so both take the same steps.
        let tol = Tolerances {
            h_max_s: tol.h_max_s.min(period_s / 8.0),
            ..tol
        };
        let mut solver = Dopri5::new(tol)?;
        solver.reset(&model, t0_s, y0, false)?;
        Ok(Self {
            model,
            solver,
            period_s,
            period_index: (t0_s / period_s + 1e-9).floor().max(0.0) as u64,
        })
    }

    /// The model (parameters, geometry, phases).
    pub fn model(&self) -> &RockingModel {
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

    /// Current raw state and the edges' phases.
    pub fn raw_state(&self) -> (State, [Phase; 2]) {
        (*self.solver.y(), self.model.phases())
    }

    /// Current state with all derived quantities.
    pub fn state(&self) -> RockingState {
        self.model.observe(self.solver.t(), self.solver.y())
    }

    /// The integrator's work counters.
    pub fn stats(&self) -> Stats {
        self.solver.stats()
    }

    /// Runs `n` whole excitation periods from the current period boundary.
    pub fn run_periods(
        &mut self,
        n: u64,
        observer: &mut impl RockingObserver,
    ) -> Result<(), SimError> {
        let end = self.period_index + n;
        let steps_at_start = self.solver.stats().accepted_steps;
        while self.period_index < end {
            let boundary = (self.period_index + 1) as f64 * self.period_s;
            self.advance_to(boundary, steps_at_start, observer)?;
            self.period_index += 1;
            observer.on_period(self.period_index - 1, &self.state());
        }
        Ok(())
    }

    fn attempts(&self) -> u64 {
        let st = self.solver.stats();
        st.accepted_steps + st.rejected_steps
    }

    /// Integrates to `t_stop` (at most the current period's end).
    fn advance_to(
        &mut self,
        t_stop: f64,
        steps_at_start: u64,
        observer: &mut impl RockingObserver,
    ) -> Result<(), SimError> {
        let tol = *self.solver.tolerances();
        let attempts_at_start = self.attempts();
        loop {
            let phases = self.model.phases();
            let result = self.solver.step(&mut self.model, t_stop)?;
            let (t_old, t, index) = match result {
                StepResult::Done => return Ok(()),
                StepResult::Step { t_old, t } => (t_old, t, None),
                StepResult::Event {
                    t_old, t, index, ..
                } => (t_old, t, Some(index)),
            };
            let mut y_end = *self.solver.y();
            if index.is_some() {
                self.solver.interpolate(t, &mut y_end);
            }
            observer.on_step(&RockingStepView {
                t_start_s: t_old,
                t_end_s: t,
                phases,
                model: &self.model,
                solver: &self.solver,
                end: &y_end,
            });
            if let Some(index) = index {
                let (located, _) = Edge::of_slot(index);
                let after = self.solver.y();
                for (e, kind) in Edge::BOTH.into_iter().zip(self.model.switched()) {
                    let Some(kind) = kind else { continue };
                    let i = e.index();
                    observer.on_event(&EdgeEvent {
                        t_s: t,
                        edge: e,
                        kind,
                        from: phases[i],
                        to: self.model.phases()[i],
                        force_before_n: self.model.soil_force_in_phase(e, phases[i], &y_end),
                        force_after_n: self.model.soil_force_in_phase(
                            e,
                            self.model.phases()[i],
                            after,
                        ),
                        located: e == located,
                    });
                }
            }
            if self.attempts() - attempts_at_start > tol.max_steps_per_period {
                return Err(SolverError::TooManyStepsPerPeriod {
                    time_s: self.solver.t(),
                    period_index: self.period_index,
                    max_steps_per_period: tol.max_steps_per_period,
                }
                .into());
            }
            if self.solver.stats().accepted_steps - steps_at_start > tol.max_steps {
                return Err(SolverError::TooManySteps {
                    time_s: self.solver.t(),
                    max_steps: tol.max_steps,
                }
                .into());
            }
        }
    }
}
