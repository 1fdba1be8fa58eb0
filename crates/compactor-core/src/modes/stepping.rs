//! The time-stepping stage: chunks of periods after the transient, each looked at by the orbit
//! search, then by the period test; clear chaos may stop it early.

use super::blows::ForceExtremaLog;
use super::extremes::{reduced_scale, section_scale, RangesOf};
use super::lyapunov::{lyapunov_sampled, LyapunovEstimate};
use super::orbit_search::{near_recurrences, OrbitSearch, LONG_PERIOD_FACTOR};
use super::period::detect_period;
use super::ClassifyOptions;
use crate::model::{HybridModel, PlateModel, STATE_LEN};
use crate::orbits::shooting::OrbitOf;
use crate::simulate::{EventLog, PeriodStats, RunCounts, SimError, Simulation, Stroboscope};

/// What one cell's run has recorded so far, shared by the stages up to the exponent.
pub(super) struct Stepping<M: HybridModel<N> = PlateModel, const N: usize = STATE_LEN> {
    /// The stroboscopic samples, the last `keep_long` kept.
    pub(super) strobe: Stroboscope<M::Section>,
    /// Per-period figures; the last ones are the steady-state window.
    pub(super) periods: PeriodStats,
    pub(super) log: EventLog<M::Event>,
    /// The total soil force's turns (a model with two edges only).
    pub(super) blows: ForceExtremaLog,
    /// The amplitudes over the last chunk.
    pub(super) ranges: RangesOf<M, N>,
    pub(super) search: OrbitSearch<M, N>,
    /// The last `keep` samples and the section scale after the last chunk.
    pub(super) samples: Vec<M::Section>,
    pub(super) scale: M::Section,
    pub(super) floor: M::Section,
    /// Periods run since the start of the cell.
    pub(super) run: u64,
    pub(super) start: RunCounts,
    chunk: u64,
    keep: usize,
    keep_long: usize,
}

/// A stable orbit that the run goes to, and the run standing on it at its section.
pub(super) type Reached<M = PlateModel, const N: usize = STATE_LEN> =
    (OrbitOf<M, N>, Simulation<M, N>);

impl<M: HybridModel<N>, const N: usize> Stepping<M, N> {
    pub(super) fn new(sim: &Simulation<M, N>, opts: &ClassifyOptions) -> Self {
        let keep = opts.window(opts.p_max) + opts.p_max;
        let floor = sim.model().section_floor();
        Self {
            strobe: Stroboscope::default(),
            periods: PeriodStats::default(),
            log: EventLog::default(),
            blows: ForceExtremaLog::default(),
            ranges: RangesOf::<M, N>::default(),
            search: OrbitSearch::default(),
            samples: Vec::new(),
            scale: section_scale(&RangesOf::<M, N>::default(), &floor),
            floor,
            run: 0,
            start: sim.counts(),
            chunk: opts.probe_periods,
            keep,
            // Enough for a period up to LONG_PERIOD_FACTOR p_max to show twice.
            keep_long: keep.max(2 * LONG_PERIOD_FACTOR * opts.p_max + 1),
        }
    }

    /// Runs one chunk (the first `probe_periods`, then `chunk_periods`, none past `limit`) and
    /// lets the orbit search look at it.
    pub(super) fn chunk(
        &mut self,
        sim: &mut Simulation<M, N>,
        opts: &ClassifyOptions,
        limit: u64,
    ) -> Result<Option<Reached<M, N>>, SimError> {
        let n = self.chunk.max(1).min(limit - self.run);
        self.chunk = opts.chunk_periods;
        let mut chunk_ranges = RangesOf::<M, N>::default();
        let events_before = self.log.events.len();
        sim.run_periods(
            n,
            &mut (
                &mut self.strobe,
                &mut self.periods,
                &mut self.log,
                &mut chunk_ranges,
                &mut self.blows,
            ),
        )?;
        self.run += n;
        self.ranges = chunk_ranges;
        let samples = &mut self.strobe.samples;
        if samples.len() > self.keep_long {
            samples.drain(..samples.len() - self.keep_long);
        }
        let from = samples.len().saturating_sub(self.keep);
        self.samples = samples[from..].iter().map(|s| s.1).collect();
        self.scale = section_scale(&self.ranges, &self.floor);
        // The periodic orbit by Newton's method, where the samples nearly recur.
        self.search.seek(
            sim,
            &self.samples,
            &reduced_scale::<M, N>(&self.ranges, &self.floor),
            &self.log.events[events_before..],
            opts,
        )
    }
}

/// How the time stepping ended.
pub(super) enum Stepped<M: HybridModel<N> = PlateModel, const N: usize = STATE_LEN> {
    /// The orbit search found an orbit the run goes to.
    Orbit(Box<Reached<M, N>>),
    /// The period test confirmed period `p` (two consecutive chunks agree).
    Period(usize),
    /// Clearly chaotic early: the run stands at the end of the exponent's window.
    Chaotic(LyapunovEstimate),
    /// `max_periods` without a period.
    MaxPeriods,
}

/// Steps in chunks up to `max_periods`: the orbit search and the period test look at every
/// chunk, and once, after `early_chaos_periods`, clear chaos may end the run.
pub(super) fn step_until_period<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    st: &mut Stepping<M, N>,
    opts: &ClassifyOptions,
) -> Result<Stepped<M, N>, SimError> {
    let mut candidate = None;
    let mut early_tried = false;
    while st.run < opts.max_periods {
        if let Some(reached) = st.chunk(sim, opts, opts.max_periods)? {
            return Ok(Stepped::Orbit(Box::new(reached)));
        }
        // Long time stepping as the fallback: a period counts once two consecutive checks agree.
        let p = detect_period(&st.samples, &st.scale, opts);
        if let Some(p) = p.filter(|_| p == candidate) {
            return Ok(Stepped::Period(p));
        }
        candidate = p;
        if !early_tried && opts.early_chaos_periods > 0 && st.run >= opts.early_chaos_periods {
            if let Some(e) = early_chaos(sim, st, opts, &mut early_tried)? {
                return Ok(Stepped::Chaotic(e));
            }
        }
    }
    Ok(Stepped::MaxPeriods)
}

/// Clear chaos need not wait for the maximum: once, without any near recurrence or orbit in
/// view, an exponent positive beyond three errors over the next window decides (on a copy: a
/// run that is not clearly chaotic goes on).
fn early_chaos<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    st: &Stepping<M, N>,
    opts: &ClassifyOptions,
    tried: &mut bool,
) -> Result<Option<LyapunovEstimate>, SimError> {
    if opts.lyapunov_periods == 0
        || st.search.elsewhere.is_some()
        || !near_recurrences(&st.samples, &st.scale, opts).is_empty()
    {
        return Ok(None);
    }
    *tried = true;
    let mut probe = sim.clone();
    let window = ClassifyOptions {
        lyapunov_max_periods: opts.lyapunov_periods,
        ..*opts
    };
    let e = lyapunov_sampled(&mut probe, &st.scale, &window, &mut Vec::new())?;
    if e.is_positive(opts) && e.per_s > (opts.lyapunov_sigmas + 1.0) * e.error_per_s {
        *sim = probe;
        return Ok(Some(e));
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modes::tests_common::linear_contact_after_transient;

    #[test]
    fn without_newton_time_stepping_confirms_the_linear_cells_period_one() {
        let (mut sim, mut st, opts) = linear_contact_after_transient();
        let stepped = step_until_period(&mut sim, &mut st, &opts).unwrap();
        assert!(
            matches!(stepped, Stepped::Period(1)),
            "after {} periods",
            st.run
        );
        // A few chunks after the transient: the period is proposed, then confirmed.
        let transient = opts.transient_periods.min(opts.max_periods);
        assert!(st.run > transient && st.run <= transient + 4 * opts.chunk_periods);
    }
}
