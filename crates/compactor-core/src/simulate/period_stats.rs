//! [`PeriodStats`]: the figures of every excitation period ([`PeriodFigures`]) and their sums
//! over a stretch ([`PeriodTotals`]).

use serde::Serialize;

use super::{Observer, StepView, GL3_MIDDLE_WEIGHT, GL3_NODE, GL3_OUTER_WEIGHT};
use crate::model::{HybridModel, Observation, Transition};
use crate::series::finite_range;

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
    pub(crate) fn mean_period_peak_n(figs: &[PeriodFigures]) -> f64 {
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
    fn new<M: HybridModel<N>, const N: usize>(s: &M::Observed) -> Self {
        let mut a = Acc {
            t_start: s.t_s(),
            peak: f64::NEG_INFINITY,
            min: f64::INFINITY,
            contact: 0.0,
            flight: 0.0,
            touchdowns: 0,
            z_p0: s.settlement_m(),
            w0: s.soil_work_j(),
            w_ex: 0.0,
            plate: (f64::INFINITY, f64::NEG_INFINITY),
            frame: (f64::INFINITY, f64::NEG_INFINITY),
        };
        let (x, tracked) = M::observed_section(s);
        a.sample(M::section_force_n(&x), tracked.as_ref());
        a
    }

    /// A sample of the plate's soil force and its tracked quantities (the plate's and the
    /// frame's heave first).
    #[inline]
    fn sample(&mut self, f_b: f64, tracked: &[f64]) {
        let (plate, frame) = (tracked[0], tracked[1]);
        self.peak = self.peak.max(f_b);
        self.min = self.min.min(f_b);
        self.plate = (self.plate.0.min(plate), self.plate.1.max(plate));
        self.frame = (self.frame.0.min(frame), self.frame.1.max(frame));
    }

    #[inline]
    fn sample_step<M: HybridModel<N>, const N: usize>(
        &mut self,
        step: &StepView<'_, M, N>,
        t: f64,
    ) {
        let (x, tracked) = step.section_at(t);
        self.sample(M::section_force_n(&x), tracked.as_ref());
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

/// [`StepView::exciter_work_j`] (the same 3-point Gauss–Legendre quadrature of `P_ex = -F_ex
/// z1'`) with the exciter force at the three nodes from one `sin_cos` at the middle node, by the
/// model's angle addition ([`SpeedHooks::forcings_after`](crate::ode::SpeedHooks::forcings_after)): within a few ulp of the force at each
/// node, for two sines less a step (this observer watches every step of a map cell's search).
fn exciter_work_j<M: HybridModel<N>, const N: usize>(step: &StepView<'_, M, N>) -> f64 {
    let h = step.t_end_s - step.t_start_s;
    let mid = step.t_start_s + 0.5 * h;
    let off = 0.5 * h * GL3_NODE;
    let mut f = [[0.0; 2]; 3];
    step.model().forcings_after(mid, &[-off, 0.0, off], &mut f);
    let model = step.model();
    let power = |k: usize, t: f64| model.exciter_power_with_forcing_w(f[k], &step.raw_at(t));
    0.5 * h
        * (GL3_OUTER_WEIGHT * (power(0, mid - off) + power(2, mid + off))
            + GL3_MIDDLE_WEIGHT * power(1, mid))
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for PeriodStats {
    fn on_step(&mut self, step: &StepView<'_, M, N>) {
        let Some(acc) = self.cur.as_mut() else {
            let s = step.state_at(step.t_start_s);
            self.cur = Some(Acc::new::<M, N>(&s));
            return self.on_step(step);
        };
        let dt = step.t_end_s - step.t_start_s;
        if M::in_contact(step.phase) {
            acc.contact += dt;
        } else {
            acc.flight += dt;
        }
        acc.w_ex += exciter_work_j(step);
        let n = self.samples_per_step;
        for j in 1..=n {
            let t = step.t_start_s + dt * j as f64 / (n + 1) as f64;
            acc.sample_step(step, t);
        }
        // A step that ends in an event is sampled there by `on_event` (a lift-off's located
        // instant has F_b a sliver below zero, which is the root, not tension).
        if step.event_index.is_none() {
            acc.sample_step(step, step.t_end_s);
        }
    }

    fn on_event(&mut self, e: &M::Event, before: &M::Observed, after: &M::Observed) {
        if let Some(acc) = self.cur.as_mut() {
            let (_, tracked) = M::observed_section(before);
            acc.sample(M::event_force_n(before, after), tracked.as_ref());
            let (x, tracked) = M::observed_section(after);
            acc.sample(M::section_force_n(&x), tracked.as_ref());
            if e.plate_touchdown() {
                acc.touchdowns += 1;
            }
        }
    }

    fn on_period(&mut self, index: u64, state: &M::Observed) {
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
                plastic_settlement_m: state.settlement_m() - acc.z_p0,
                soil_energy_j: state.soil_work_j() - acc.w0,
                exciter_energy_j: acc.w_ex,
                plate_p2p_m: acc.plate.1 - acc.plate.0,
                frame_p2p_m: acc.frame.1 - acc.frame.0,
            });
        }
        self.cur = Some(Acc::new::<M, N>(state));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::Tolerances;
    use crate::simulate::Simulation;
    use crate::Scenario;

    /// Sums, over every step, the work by the shared-sine quadrature and by the direct one.
    #[derive(Default)]
    struct BothWorks {
        shared: f64,
        direct: f64,
        /// The steps' differences and sizes, in absolute value.
        apart: f64,
        size: f64,
        steps: u64,
    }

    impl Observer for BothWorks {
        fn on_step(&mut self, step: &StepView<'_>) {
            let (a, b) = (exciter_work_j(step), step.exciter_work_j());
            self.apart += (a - b).abs();
            self.size += b.abs();
            self.shared += a;
            self.direct += b;
            self.steps += 1;
        }
    }

    /// Frame 1 with lift-off (steps of every phase and length, events among them): the steps'
    /// works by one `sin_cos` agree with the direct sines' to rounding, and so does their sum.
    #[test]
    fn the_exciter_work_by_one_sine_a_step_is_the_direct_quadratures() {
        let mut p = Scenario::bundled("frame1").expect("bundled").params;
        p.exciter.freq_hz = 40.0;
        p.load.added_mass_kg = 250.0;
        let mut sim = Simulation::new(&p, Tolerances::default()).expect("valid");
        let mut both = BothWorks::default();
        sim.run_periods(20, &mut both).expect("runs");
        assert!(both.steps > 500, "{}", both.steps);
        assert!(
            both.apart <= 1e-13 * both.size,
            "{:e} of {:e}",
            both.apart,
            both.size
        );
        assert!(
            (both.shared - both.direct).abs() <= 1e-12 * both.direct.abs(),
            "{} {}",
            both.shared,
            both.direct
        );
    }
}
