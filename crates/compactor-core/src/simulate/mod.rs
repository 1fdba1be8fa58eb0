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

use serde::Serialize;
use thiserror::Error;

use crate::model::{EventKind, Phase, PlateModel, PlateState, State, STATE_LEN};
use crate::ode::{Dopri5, SolverError, StepResult, Tolerances};
use crate::scenario::params::{ModelParams, ParamError};
use crate::series::{finite_range, TimeSeries};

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

/// A located event as observers see it.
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

/// One accepted step, as observers see it: evaluate any instant inside it.
pub struct StepView<'a> {
    /// Start of the step, s.
    pub t_start_s: f64,
    /// End of the step (an event time if the step ended in one), s.
    pub t_end_s: f64,
    /// The phase throughout the step.
    pub phase: Phase,
    /// The event that ends the step, if one does (its reset comes after this view).
    pub event: Option<EventKind>,
    model: &'a PlateModel,
    solver: &'a Dopri5<STATE_LEN>,
    end: Option<&'a State>,
}

impl StepView<'_> {
    /// The state at `t` in `[t_start_s, t_end_s]`, from the dense output.
    pub fn state_at(&self, t: f64) -> PlateState {
        let y = self.raw_at(t);
        self.model.observe_in(self.phase, t, &y)
    }

    /// The soil force at the end of the step, N (cheap: no derived quantities).
    pub fn end_force_n(&self) -> f64 {
        let y = self.raw_at(self.t_end_s);
        self.model.soil_force_in_phase(self.phase, &y)
    }

    /// Section components ([`SECTION_NAMES`]) and `z2 - z_p` at `t` in the step, from the raw
    /// state (cheap: no exciter force).
    pub fn section_at(&self, t: f64) -> ([f64; SECTION_LEN], f64) {
        use crate::model::idx;
        let y = self.raw_at(t);
        let f_b = self.model.soil_force_in_phase(self.phase, &y);
        (
            [
                y[idx::Z1] - y[idx::Z2],
                y[idx::V1],
                y[idx::V2],
                f_b,
                y[idx::Z1] - y[idx::ZP],
                y[idx::ZE],
            ],
            y[idx::Z2] - y[idx::ZP],
        )
    }

    /// Exciter power `P_ex = -F_ex z1'` at `t` in the step, W: the mechanical power the drive
    /// delivers to the unbalance (`F_ex` acts upward, `z` points down).
    pub fn exciter_power_w(&self, t: f64) -> f64 {
        let y = self.raw_at(t);
        -self.model.exciter_force_n(t) * y[crate::model::idx::V1]
    }

    /// `∫ P_ex dt` over the step, J, by 3-point Gauss–Legendre quadrature on the dense output
    /// (exact for polynomials of degree 5; the dense output is a quartic and `F_ex` a sine
    /// over about T/50).
    pub fn exciter_work_j(&self) -> f64 {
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
    pub fn raw_rate_at(&self, t: f64) -> State {
        let mut d = [0.0; STATE_LEN];
        self.solver.interpolate_rate(t, &mut d);
        d
    }

    /// The raw state vector at `t` in the step.
    pub fn raw_at(&self, t: f64) -> State {
        match self.end {
            Some(y) if t == self.t_end_s => *y,
            _ => {
                let mut y = [0.0; STATE_LEN];
                self.solver.interpolate(t, &mut y);
                y
            }
        }
    }
}

/// Gauss–Legendre, 3 points on [-1, 1]: nodes `0, ±sqrt(3/5)`, weights `8/9` and `5/9`.
const GL3_NODE: f64 = 0.774_596_669_241_483_4;
const GL3_OUTER_WEIGHT: f64 = 5.0 / 9.0;
const GL3_MIDDLE_WEIGHT: f64 = 8.0 / 9.0;

/// Receives what a run does. Every method has a no-op default; `()` observes nothing.
pub trait Observer {
    /// After each accepted step (before the event that may end it).
    fn on_step(&mut self, _step: &StepView<'_>) {}
    /// At each event, with the states just before and just after the reset.
    fn on_event(&mut self, _event: &EventRecord, _before: &PlateState, _after: &PlateState) {}
    /// At each period boundary `t = (index + 1) T`, with the exact state there.
    fn on_period(&mut self, _index: u64, _state: &PlateState) {}
    /// When a `run_*` call ends.
    fn on_finish(&mut self, _state: &PlateState) {}
}

impl Observer for () {}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn on_step(&mut self, s: &StepView<'_>) {
        (**self).on_step(s)
    }
    fn on_event(&mut self, e: &EventRecord, b: &PlateState, a: &PlateState) {
        (**self).on_event(e, b, a)
    }
    fn on_period(&mut self, i: u64, s: &PlateState) {
        (**self).on_period(i, s)
    }
    fn on_finish(&mut self, s: &PlateState) {
        (**self).on_finish(s)
    }
}

macro_rules! tuple_observer {
    ($($name:ident),+) => {
        impl<$($name: Observer),+> Observer for ($($name,)+) {
            #[allow(non_snake_case)]
            fn on_step(&mut self, s: &StepView<'_>) {
                let ($($name,)+) = self;
                $($name.on_step(s);)+
            }
            #[allow(non_snake_case)]
            fn on_event(&mut self, e: &EventRecord, b: &PlateState, a: &PlateState) {
                let ($($name,)+) = self;
                $($name.on_event(e, b, a);)+
            }
            #[allow(non_snake_case)]
            fn on_period(&mut self, i: u64, st: &PlateState) {
                let ($($name,)+) = self;
                $($name.on_period(i, st);)+
            }
            #[allow(non_snake_case)]
            fn on_finish(&mut self, st: &PlateState) {
                let ($($name,)+) = self;
                $($name.on_finish(st);)+
            }
        }
    };
}
tuple_observer!(A, B);
tuple_observer!(A, B, C);
tuple_observer!(A, B, C, D);
tuple_observer!(A, B, C, D, E);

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

/// One plate compactor run: the model, its integrator and its clock.
#[derive(Debug, Clone)]
pub struct Simulation {
    model: PlateModel,
    solver: Dopri5<STATE_LEN>,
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
        let mut model = PlateModel::new(params);
        model.set_phase(phase);
        let period_s = params.exciter.period_s();
        let tol = Tolerances {
            h_max_s: tol.h_max_s.min(period_s / 8.0),
            ..tol
        };
        let mut solver = Dopri5::new(tol)?;
        solver.reset(&model, t0_s, y0, false)?;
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
    pub fn model(&self) -> &PlateModel {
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
    pub fn raw_state(&self) -> (State, Phase) {
        (*self.solver.y(), self.model.phase())
    }

    /// Current state with all derived quantities.
    pub fn state(&self) -> PlateState {
        self.model.observe(self.solver.t(), self.solver.y())
    }

    /// Replaces the state (same time), e.g. for a renormalised Lyapunov partner.
    pub fn set_state(&mut self, y: State, phase: Phase) -> Result<(), SimError> {
        self.model.set_phase(phase);
        self.solver.set_state(&self.model, y)?;
        Ok(())
    }

    /// Counts so far.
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
    pub fn run_periods(&mut self, n: u64, observer: &mut impl Observer) -> Result<(), SimError> {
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
        observer: &mut impl Observer,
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
    fn advance_to(&mut self, t_stop: f64, observer: &mut impl Observer) -> Result<(), SimError> {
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
                        event: None,
                        model: &self.model,
                        solver: &self.solver,
                        end: Some(self.solver.y()),
                    };
                    observer.on_step(&view);
                }
                StepResult::Event {
                    t_old, t, index, ..
                } => {
                    let mut y_before = [0.0; STATE_LEN];
                    self.solver.interpolate(t, &mut y_before);
                    let view = StepView {
                        t_start_s: t_old,
                        t_end_s: t,
                        phase,
                        event: Some(EventKind::from_index(index)),
                        model: &self.model,
                        solver: &self.solver,
                        end: Some(&y_before),
                    };
                    observer.on_step(&view);
                    let kind = EventKind::from_index(index);
                    match kind {
                        EventKind::ForcePeak => self.counts.force_peaks += 1,
                        EventKind::ForceValley => self.counts.force_valleys += 1,
                        EventKind::LiftOff => self.counts.lift_offs += 1,
                        EventKind::Touchdown => self.counts.touchdowns += 1,
                    }
                    let before = self.model.observe_in(phase, t, &y_before);
                    let after = self.state();
                    let record = EventRecord {
                        t_s: t,
                        kind,
                        from: phase,
                        to: self.model.phase(),
                        force_before_n: before.soil_force_n,
                        force_after_n: after.soil_force_n,
                    };
                    observer.on_event(&record, &before, &after);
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

/// Samples the run at a uniform interval from the dense output, plus every event instant.
#[derive(Debug, Clone)]
pub struct Recorder {
    dt_s: f64,
    from_s: f64,
    next_k: u64,
    rows: Vec<PlateState>,
}

impl Recorder {
    /// Samples every `dt_s` seconds from t = 0.
    pub fn new(dt_s: f64) -> Self {
        Self::from_time(dt_s, 0.0)
    }

    /// Samples every `dt_s` seconds on the grid `k dt`, for `t >= from_s` only.
    pub fn from_time(dt_s: f64, from_s: f64) -> Self {
        Self {
            dt_s,
            from_s,
            next_k: (from_s / dt_s).ceil().max(0.0) as u64,
            rows: Vec::new(),
        }
    }

    /// The samples, in time order.
    pub fn rows(&self) -> &[PlateState] {
        &self.rows
    }

    fn push(&mut self, s: PlateState) {
        match self.rows.last() {
            Some(last) if s.t_s <= last.t_s => {
                // An event on a grid point: keep the later (post-event) state.
                if s.t_s == last.t_s {
                    *self.rows.last_mut().expect("non-empty") = s;
                }
            }
            _ => self.rows.push(s),
        }
    }

    /// The samples as a [`TimeSeries`] with channels `z1, z2, v1, v2, a1, a2, gap, z_e, z_p,
    /// F_b, F_ex, F_r, angle, phase` (phase: 0 = L, 1 = U, 2 = F).
    pub fn to_series(&self) -> TimeSeries {
        let t: Vec<f64> = self.rows.iter().map(|r| r.t_s).collect();
        let mut s = TimeSeries::new(t).expect("recorder times increase strictly");
        type Column = (&'static str, &'static str, fn(&PlateState) -> f64);
        let cols: [Column; 14] = [
            ("z1", "m", |r| r.z1_m),
            ("z2", "m", |r| r.z2_m),
            ("v1", "m/s", |r| r.v1_m_s),
            ("v2", "m/s", |r| r.v2_m_s),
            ("a1", "m/s^2", |r| r.a1_m_s2),
            ("a2", "m/s^2", |r| r.a2_m_s2),
            ("gap", "m", |r| r.gap_m),
            ("z_e", "m", |r| r.z_e_m),
            ("z_p", "m", |r| r.z_p_m),
            ("F_b", "N", |r| r.soil_force_n),
            ("F_ex", "N", |r| r.exciter_force_n),
            ("F_r", "N", |r| r.buffer_force_n),
            ("angle", "rad", |r| r.exciter_angle_rad),
            ("phase", "-", |r| match r.phase {
                Phase::Loading => 0.0,
                Phase::Unloading => 1.0,
                Phase::Flight => 2.0,
            }),
        ];
        for (name, unit, f) in cols {
            s.add_channel(name, unit, self.rows.iter().map(f).collect())
                .expect("lengths match");
        }
        s
    }
}

impl Observer for Recorder {
    fn on_step(&mut self, step: &StepView<'_>) {
        loop {
            let t = self.next_k as f64 * self.dt_s;
            if t > step.t_end_s {
                break;
            }
            if t >= step.t_start_s && t >= self.from_s {
                self.push(step.state_at(t));
            }
            self.next_k += 1;
        }
    }

    fn on_event(&mut self, e: &EventRecord, _before: &PlateState, after: &PlateState) {
        if e.t_s >= self.from_s {
            self.push(*after);
        }
    }
}

/// Samples the run on the grid `k / rate_hz` for `k` in `first..=last`, from the dense output
/// only (no event rows, unlike [`Recorder`]): a sensor's sampling, exact to the integrator's
/// interpolation. `k / rate_hz` rather than `k * dt` keeps the grid free of accumulated rounding.
#[derive(Debug, Clone)]
pub struct GridSampler {
    rate_hz: f64,
    next: u64,
    last: u64,
    rows: Vec<PlateState>,
}

impl GridSampler {
    /// Samples at `k / rate_hz`, `k = first ..= last`.
    pub fn new(rate_hz: f64, first: u64, last: u64) -> Self {
        Self {
            rate_hz,
            next: first,
            last,
            rows: Vec::with_capacity(
                last.saturating_sub(first).saturating_add(1).min(1 << 24) as usize
            ),
        }
    }

    /// Where the run must end to reach the last grid point, s (half a sample past it).
    pub fn end_s(&self) -> f64 {
        (self.last as f64 + 0.5) / self.rate_hz
    }

    /// The samples so far, in time order.
    pub fn rows(&self) -> &[PlateState] {
        &self.rows
    }

    /// The samples.
    pub fn into_rows(self) -> Vec<PlateState> {
        self.rows
    }
}

impl Observer for GridSampler {
    fn on_step(&mut self, step: &StepView<'_>) {
        while self.next <= self.last {
            let t = self.next as f64 / self.rate_hz;
            if t > step.t_end_s {
                break;
            }
            self.rows.push(step.state_at(t.max(step.t_start_s)));
            self.next += 1;
        }
    }
}

/// Samples the soil force `F_b` at given instants, from the dense output: for comparisons with a
/// measurement whose sample times are not a uniform simulation grid.
///
/// The instants may come in any order (they are visited sorted); [`ForceSampler::force_n`] answers
/// in the order given. Instants the run never reaches stay `NaN`; an instant on an event takes the
/// force before the event (continuous there on plastic soil).
#[derive(Debug, Clone)]
pub struct ForceSampler {
    times_s: Vec<f64>,
    order: Vec<usize>,
    force_n: Vec<f64>,
    next: usize,
}

impl ForceSampler {
    /// A sampler for `times_s`.
    pub fn new(times_s: Vec<f64>) -> Self {
        let mut order: Vec<usize> = (0..times_s.len()).collect();
        order.sort_by(|&a, &b| times_s[a].total_cmp(&times_s[b]));
        let n = times_s.len();
        Self {
            times_s,
            order,
            force_n: vec![f64::NAN; n],
            next: 0,
        }
    }

    /// The instants, s, as given.
    pub fn times_s(&self) -> &[f64] {
        &self.times_s
    }

    /// `F_b` at each instant, N, in the order given (`NaN` where not reached).
    pub fn force_n(&self) -> &[f64] {
        &self.force_n
    }

    /// True once every instant was sampled.
    pub fn done(&self) -> bool {
        self.next == self.times_s.len()
    }
}

impl Observer for ForceSampler {
    fn on_step(&mut self, step: &StepView<'_>) {
        while let Some(&i) = self.order.get(self.next) {
            let t = self.times_s[i];
            if t > step.t_end_s {
                break;
            }
            if t >= step.t_start_s {
                self.force_n[i] = step.section_at(t).0[3];
            }
            self.next += 1;
        }
    }
}

/// Every event of the run, in order.
#[derive(Debug, Clone, Default)]
pub struct EventLog {
    /// The events.
    pub events: Vec<EventRecord>,
}

impl Observer for EventLog {
    fn on_event(&mut self, e: &EventRecord, _b: &PlateState, _a: &PlateState) {
        self.events.push(*e);
    }
}

/// Figures of one excitation period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PeriodFigures {
    /// Period index `k` (`t` in `[k T, (k+1) T)`).
    pub index: u64,
    /// Start of the period, s.
    pub t_start_s: f64,
    /// Largest soil force, N.
    pub peak_force_n: f64,
    /// Smallest soil force, N: the true minimum of the samples (step ends, events), 0 when the
    /// plate flew, negative if the soil was ever in tension (never clamped).
    pub min_force_n: f64,
    /// Time in contact (L or U), s.
    pub contact_time_s: f64,
    /// Time in flight, s.
    pub flight_time_s: f64,
    /// Touchdowns in the period.
    pub touchdowns: u32,
    /// Plastic settlement `Δz_p`, m.
    pub plastic_settlement_m: f64,
    /// Work done on the soil `∫ F_b z1' dt`, J.
    pub soil_energy_j: f64,
    /// Work done by the exciter on the plate `∫ -F_ex z1' dt`, J: in a steady state the mean
    /// mechanical energy the drive must deliver per period to keep the unbalance at constant
    /// speed (vertical model: the horizontal force component does no work). Gauss–Legendre
    /// (3 points) on each step's dense output.
    pub exciter_energy_j: f64,
    /// Peak-to-peak of the plate relative to the plastic surface, `z1 - z_p`, m.
    pub plate_p2p_m: f64,
    /// Peak-to-peak of the frame relative to the plastic surface, `z2 - z_p`, m.
    pub frame_p2p_m: f64,
}

/// Sums and extremes of [`PeriodFigures`] over a stretch of periods.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PeriodTotals {
    /// Periods covered.
    pub periods: usize,
    /// Time covered (contact + flight), s.
    pub duration_s: f64,
    /// Time in contact, s.
    pub contact_time_s: f64,
    /// Largest soil force, N (`-inf` for no periods).
    pub peak_force_n: f64,
    /// Smallest soil force, N (`inf` for no periods).
    pub min_force_n: f64,
    /// Touchdowns.
    pub touchdowns: u32,
    /// Plastic settlement, m.
    pub plastic_settlement_m: f64,
    /// Work done on the soil, J.
    pub soil_energy_j: f64,
    /// Work done by the exciter, J.
    pub exciter_energy_j: f64,
}

impl PeriodTotals {
    /// The totals of `figs`.
    pub fn of(figs: &[PeriodFigures]) -> Self {
        Self {
            periods: figs.len(),
            duration_s: figs
                .iter()
                .map(|f| f.contact_time_s + f.flight_time_s)
                .sum(),
            contact_time_s: figs.iter().map(|f| f.contact_time_s).sum(),
            peak_force_n: finite_range(figs.iter().map(|f| &f.peak_force_n)).1,
            min_force_n: finite_range(figs.iter().map(|f| &f.min_force_n)).0,
            touchdowns: figs.iter().map(|f| f.touchdowns).sum(),
            plastic_settlement_m: figs.iter().map(|f| f.plastic_settlement_m).sum(),
            soil_energy_j: figs.iter().map(|f| f.soil_energy_j).sum(),
            exciter_energy_j: figs.iter().map(|f| f.exciter_energy_j).sum(),
        }
    }

    /// Share of the time in contact (`NaN` for no time).
    pub fn contact_fraction(&self) -> f64 {
        if self.duration_s > 0.0 {
            self.contact_time_s / self.duration_s
        } else {
            f64::NAN
        }
    }

    /// Touchdowns per period.
    pub fn touchdowns_per_period(&self) -> f64 {
        self.touchdowns as f64 / self.periods.max(1) as f64
    }

    /// Mean of the per-period peak forces, N.
    pub fn mean_period_peak_n(figs: &[PeriodFigures]) -> f64 {
        figs.iter().map(|f| f.peak_force_n).sum::<f64>() / figs.len().max(1) as f64
    }
}

/// Collects [`PeriodFigures`] for every period. Extremes are taken at step ends, at
/// `samples_per_step` interior points (default 0) and at events: force peaks are exact events on
/// plastic soil; on elastic soil the peak is the largest step-end value (steps are about T/50).
#[derive(Debug, Clone, Default)]
pub struct PeriodStats {
    periods: Vec<PeriodFigures>,
    cur: Option<Acc>,
    /// Interior samples per step for the extrema besides the step end. Default 0.
    pub samples_per_step: usize,
}

#[derive(Debug, Clone, Copy)]
struct Acc {
    t_start: f64,
    peak: f64,
    min: f64,
    contact: f64,
    flight: f64,
    touchdowns: u32,
    z_p0: f64,
    w0: f64,
    w_ex: f64,
    plate: (f64, f64),
    frame: (f64, f64),
}

impl Acc {
    fn new(s: &PlateState) -> Self {
        let mut a = Acc {
            t_start: s.t_s,
            peak: f64::NEG_INFINITY,
            min: f64::INFINITY,
            contact: 0.0,
            flight: 0.0,
            touchdowns: 0,
            z_p0: s.z_p_m,
            w0: s.soil_work_j,
            w_ex: 0.0,
            plate: (f64::INFINITY, f64::NEG_INFINITY),
            frame: (f64::INFINITY, f64::NEG_INFINITY),
        };
        a.sample(s);
        a
    }

    fn sample(&mut self, s: &PlateState) {
        self.sample_section((section_of(s), s.z2_m - s.z_p_m));
    }

    fn sample_section(&mut self, (x, frame): ([f64; SECTION_LEN], f64)) {
        let f_b = x[3];
        self.peak = self.peak.max(f_b);
        self.min = self.min.min(f_b);
        self.plate = (self.plate.0.min(x[4]), self.plate.1.max(x[4]));
        self.frame = (self.frame.0.min(frame), self.frame.1.max(frame));
    }
}

impl PeriodStats {
    /// Figures of every completed period.
    pub fn periods(&self) -> &[PeriodFigures] {
        &self.periods
    }

    /// Forgets the periods collected so far (keeps the one in progress).
    pub fn clear(&mut self) {
        self.periods.clear();
    }
}

impl Observer for PeriodStats {
    fn on_step(&mut self, step: &StepView<'_>) {
        let Some(acc) = self.cur.as_mut() else {
            let s = step.state_at(step.t_start_s);
            self.cur = Some(Acc::new(&s));
            return self.on_step(step);
        };
        let dt = step.t_end_s - step.t_start_s;
        if step.phase == Phase::Flight {
            acc.flight += dt;
        } else {
            acc.contact += dt;
        }
        acc.w_ex += step.exciter_work_j();
        let n = self.samples_per_step;
        for j in 1..=n {
            let t = step.t_start_s + dt * j as f64 / (n + 1) as f64;
            acc.sample_section(step.section_at(t));
        }
        // A step that ends in an event is sampled there by `on_event` (a lift-off's located
        // instant has F_b a sliver below zero, which is the root, not tension).
        if step.event.is_none() {
            acc.sample_section(step.section_at(step.t_end_s));
        }
    }

    fn on_event(&mut self, e: &EventRecord, before: &PlateState, after: &PlateState) {
        if let Some(acc) = self.cur.as_mut() {
            if e.kind == EventKind::LiftOff {
                // The lift-off is the root of F_b; its located instant lies at or just after
                // it (F_b a sliver below zero, within the location tolerance): it counts as 0.
                let mut at_root = *before;
                at_root.soil_force_n = 0.0;
                acc.sample(&at_root);
            } else {
                acc.sample(before);
            }
            acc.sample(after);
            if e.kind == EventKind::Touchdown {
                acc.touchdowns += 1;
            }
        }
    }

    fn on_period(&mut self, index: u64, state: &PlateState) {
        if let Some(acc) = self.cur.take() {
            self.periods.push(PeriodFigures {
                index,
                t_start_s: acc.t_start,
                peak_force_n: acc.peak,
                min_force_n: if acc.flight > 0.0 {
                    acc.min.min(0.0)
                } else {
                    acc.min
                },
                contact_time_s: acc.contact,
                flight_time_s: acc.flight,
                touchdowns: acc.touchdowns,
                plastic_settlement_m: state.z_p_m - acc.z_p0,
                soil_energy_j: state.soil_work_j - acc.w0,
                exciter_energy_j: acc.w_ex,
                plate_p2p_m: acc.plate.1 - acc.plate.0,
                frame_p2p_m: acc.frame.1 - acc.frame.0,
            });
        }
        self.cur = Some(Acc::new(state));
    }
}

/// Number of components of a stroboscopic sample.
pub const SECTION_LEN: usize = 6;

/// Names of the stroboscopic sample's components.
pub const SECTION_NAMES: [&str; SECTION_LEN] = ["z1-z2", "v1", "v2", "F_b", "z1-z_p", "z_e"];

/// The relative state once per period, at `t_k = k T` (the Poincaré section). Components:
/// [`SECTION_NAMES`]; absolute positions drift with settlement and are left out.
#[derive(Debug, Clone, Default)]
pub struct Stroboscope {
    /// `(period index, sample)` for every boundary passed.
    pub samples: Vec<(u64, [f64; SECTION_LEN])>,
}

/// The section components of a state.
pub fn section_of(s: &PlateState) -> [f64; SECTION_LEN] {
    [
        s.z1_m - s.z2_m,
        s.v1_m_s,
        s.v2_m_s,
        s.soil_force_n,
        s.z1_m - s.z_p_m,
        s.z_e_m,
    ]
}

impl Observer for Stroboscope {
    fn on_period(&mut self, index: u64, state: &PlateState) {
        self.samples.push((index + 1, section_of(state)));
    }
}
