//! The [`Observer`] trait (no-op defaults; `()`, `&mut O` and tuples of observers are
//! observers) and the observers that record a run: [`Recorder`], [`GridSampler`],
//! [`ForceSampler`], [`EventLog`].

use super::{EventRecord, StepView};
use crate::model::{HybridModel, Observation, PlateModel, PlateState, STATE_LEN};
use crate::series::TimeSeries;

/// Receives what a run of model `M` does. Every method has a no-op default; `()` observes
/// nothing.
pub trait Observer<M: HybridModel<N> = PlateModel, const N: usize = STATE_LEN> {
    /// After each accepted step (before the event that may end it).
    fn on_step(&mut self, _step: &StepView<'_, M, N>) {}
    /// At each transition, with the states just before and just after the reset.
    fn on_event(&mut self, _event: &M::Event, _before: &M::Observed, _after: &M::Observed) {}
    /// At each period boundary `t = (index + 1) T`, with the exact state there.
    fn on_period(&mut self, _index: u64, _state: &M::Observed) {}
    /// When a `run_*` call ends.
    fn on_finish(&mut self, _state: &M::Observed) {}
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for () {}

impl<M: HybridModel<N>, const N: usize, O: Observer<M, N> + ?Sized> Observer<M, N> for &mut O {
    fn on_step(&mut self, s: &StepView<'_, M, N>) {
        (**self).on_step(s)
    }
    fn on_event(&mut self, e: &M::Event, b: &M::Observed, a: &M::Observed) {
        (**self).on_event(e, b, a)
    }
    fn on_period(&mut self, i: u64, s: &M::Observed) {
        (**self).on_period(i, s)
    }
    fn on_finish(&mut self, s: &M::Observed) {
        (**self).on_finish(s)
    }
}

macro_rules! tuple_observer {
    ($($name:ident),+) => {
        impl<M: HybridModel<N>, const N: usize, $($name: Observer<M, N>),+> Observer<M, N>
            for ($($name,)+)
        {
            #[allow(non_snake_case)]
            fn on_step(&mut self, s: &StepView<'_, M, N>) {
                let ($($name,)+) = self;
                $($name.on_step(s);)+
            }
            #[allow(non_snake_case)]
            fn on_event(&mut self, e: &M::Event, b: &M::Observed, a: &M::Observed) {
                let ($($name,)+) = self;
                $($name.on_event(e, b, a);)+
            }
            #[allow(non_snake_case)]
            fn on_period(&mut self, i: u64, st: &M::Observed) {
                let ($($name,)+) = self;
                $($name.on_period(i, st);)+
            }
            #[allow(non_snake_case)]
            fn on_finish(&mut self, st: &M::Observed) {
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

/// Samples the run at a uniform interval from the dense output, plus every event instant
/// (the state after the reset). `O` is the model's observation ([`PlateState`] for the
/// vertical model).
#[derive(Debug, Clone)]
pub struct Recorder<O: Observation = PlateState> {
    dt_s: f64,
    from_s: f64,
    next_k: u64,
    rows: Vec<O>,
}

impl<O: Observation> Recorder<O> {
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
    pub fn rows(&self) -> &[O] {
        &self.rows
    }

    fn push(&mut self, s: O) {
        match self.rows.last() {
            Some(last) if s.t_s() <= last.t_s() => {
                // An event on a grid point: keep the later (post-event) state.
                if s.t_s() == last.t_s() {
                    *self.rows.last_mut().expect("non-empty") = s;
                }
            }
            _ => self.rows.push(s),
        }
    }

    /// The samples as a [`TimeSeries`] with the observation's channels
    /// ([`Observation::columns`]; for the vertical model `z1, z2, v1, v2, a1, a2, gap, z_e,
    /// z_p, F_b, F_ex, F_r, angle, phase`, phase: 0 = L, 1 = U, 2 = F).
    pub fn to_series(&self) -> TimeSeries {
        let t: Vec<f64> = self.rows.iter().map(|r| r.t_s()).collect();
        let mut s = TimeSeries::new(t).expect("recorder times increase strictly");
        for (name, unit, f) in O::columns() {
            s.add_channel(name, unit, self.rows.iter().map(f).collect())
                .expect("lengths match");
        }
        s
    }
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for Recorder<M::Observed> {
    fn on_step(&mut self, step: &StepView<'_, M, N>) {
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

    fn on_event(&mut self, e: &M::Event, _before: &M::Observed, after: &M::Observed) {
        use crate::model::Transition;
        if e.t_s() >= self.from_s {
            self.push(*after);
        }
    }
}

/// The instants `k / rate_hz`, `k = first ..= last`, visited step by step: the clock of a
/// sampling observer. `k / rate_hz` rather than `k * dt` keeps the grid free of accumulated
/// rounding.
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    rate_hz: f64,
    next: u64,
    last: u64,
}

impl Grid {
    pub(crate) fn new(rate_hz: f64, first: u64, last: u64) -> Self {
        Self {
            rate_hz,
            next: first,
            last,
        }
    }

    /// The number of instants, capped for a buffer's capacity.
    pub(crate) fn len_hint(&self) -> usize {
        self.last
            .saturating_sub(self.next)
            .saturating_add(1)
            .min(1 << 24) as usize
    }

    /// Where the run must end to reach the last grid point, s (half a sample past it).
    pub(crate) fn end_s(&self) -> f64 {
        (self.last as f64 + 0.5) / self.rate_hz
    }

    /// Calls `f` at each instant not yet visited up to `t_end_s` (one before `t_start_s`, by
    /// rounding, is taken at `t_start_s`).
    pub(crate) fn visit(&mut self, t_start_s: f64, t_end_s: f64, mut f: impl FnMut(f64)) {
        while self.next <= self.last {
            let t = self.next as f64 / self.rate_hz;
            if t > t_end_s {
                break;
            }
            f(t.max(t_start_s));
            self.next += 1;
        }
    }
}

/// Samples the run on the grid `k / rate_hz` for `k` in `first..=last`, from the dense output
/// only (no event rows, unlike [`Recorder`]): a sensor's sampling, exact to the integrator's
/// interpolation. `O` is the model's observation ([`PlateState`] for the vertical model).
#[derive(Debug, Clone)]
pub struct GridSampler<O = PlateState> {
    grid: Grid,
    rows: Vec<O>,
}

impl<O> GridSampler<O> {
    /// Samples at `k / rate_hz`, `k = first ..= last`.
    pub fn new(rate_hz: f64, first: u64, last: u64) -> Self {
        let grid = Grid::new(rate_hz, first, last);
        Self {
            rows: Vec::with_capacity(grid.len_hint()),
            grid,
        }
    }

    /// Where the run must end to reach the last grid point, s (half a sample past it).
    pub fn end_s(&self) -> f64 {
        self.grid.end_s()
    }

    /// The samples so far, in time order.
    pub fn rows(&self) -> &[O] {
        &self.rows
    }

    /// The samples.
    pub fn into_rows(self) -> Vec<O> {
        self.rows
    }
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for GridSampler<M::Observed> {
    fn on_step(&mut self, step: &StepView<'_, M, N>) {
        let rows = &mut self.rows;
        self.grid.visit(step.t_start_s, step.t_end_s, |t| {
            rows.push(step.state_at(t))
        });
    }
}

/// Given instants in any order, visited sorted step by step: the clock of an observer that
/// samples at a measurement's times.
#[derive(Debug, Clone)]
pub(crate) struct Instants {
    times_s: Vec<f64>,
    order: Vec<usize>,
    next: usize,
}

impl Instants {
    pub(crate) fn new(times_s: Vec<f64>) -> Self {
        let mut order: Vec<usize> = (0..times_s.len()).collect();
        order.sort_by(|&a, &b| times_s[a].total_cmp(&times_s[b]));
        Self {
            times_s,
            order,
            next: 0,
        }
    }

    /// The instants, s, as given.
    pub(crate) fn times_s(&self) -> &[f64] {
        &self.times_s
    }

    /// True once every instant was visited.
    pub(crate) fn done(&self) -> bool {
        self.next == self.times_s.len()
    }

    /// Calls `f(i, t)` for each instant `t = times_s[i]` not yet visited up to `t_end_s`; one
    /// before `t_start_s` (not reached by this run) is passed over.
    pub(crate) fn visit(&mut self, t_start_s: f64, t_end_s: f64, mut f: impl FnMut(usize, f64)) {
        while let Some(&i) = self.order.get(self.next) {
            let t = self.times_s[i];
            if t > t_end_s {
                break;
            }
            if t >= t_start_s {
                f(i, t);
            }
            self.next += 1;
        }
    }
}

/// Samples the soil force `F_b` at given instants, from the dense output: for comparisons with a
/// measurement whose sample times are not a uniform simulation grid.
///
/// The instants may come in any order (they are visited sorted); `ForceSampler::force_n` answers
/// in the order given. Instants the run never reaches stay `NaN`; an instant on an event takes the
/// force before the event (continuous there on plastic soil).
#[derive(Debug, Clone)]
pub struct ForceSampler {
    at: Instants,
    force_n: Vec<f64>,
}

impl ForceSampler {
    /// A sampler for `times_s`.
    pub(crate) fn new(times_s: Vec<f64>) -> Self {
        let n = times_s.len();
        Self {
            at: Instants::new(times_s),
            force_n: vec![f64::NAN; n],
        }
    }

    /// The instants, s, as given.
    pub(crate) fn times_s(&self) -> &[f64] {
        self.at.times_s()
    }

    /// `F_b` at each instant, N, in the order given (`NaN` where not reached).
    pub(crate) fn force_n(&self) -> &[f64] {
        &self.force_n
    }

    /// True once every instant was sampled.
    pub fn done(&self) -> bool {
        self.at.done()
    }
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for ForceSampler {
    fn on_step(&mut self, step: &StepView<'_, M, N>) {
        let force_n = &mut self.force_n;
        self.at.visit(step.t_start_s, step.t_end_s, |i, t| {
            force_n[i] = M::section_force_n(&step.section_at(t).0)
        });
    }
}

/// Every event of the run, in order. `E` is the model's transition ([`EventRecord`] for the
/// vertical model).
#[derive(Debug, Clone)]
pub struct EventLog<E = EventRecord> {
    /// The events.
    pub events: Vec<E>,
}

impl<E> Default for EventLog<E> {
    fn default() -> Self {
        Self { events: Vec::new() }
    }
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for EventLog<M::Event> {
    fn on_event(&mut self, e: &M::Event, _b: &M::Observed, _a: &M::Observed) {
        self.events.push(*e);
    }
}
