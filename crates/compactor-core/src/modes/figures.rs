//! The figures of a classified steady state: over the last window of the time stepping, or over
//! one turn of a verified orbit.

use super::blows::ForceExtremaLog;
use super::extremes::{Extremes, RangesOf};
use super::orbit_search::OrbitSearch;
use super::stepping::Stepping;
use super::{ClassifyOptions, Mode, SteadyState, StopReason};
use crate::model::{ForceExtremum, HybridModel, Stretch, Transition};
use crate::orbits::shooting::OrbitOf;
use crate::simulate::{
    EventLog, PeriodFigures, PeriodStats, PeriodTotals, RunCounts, SimError, Simulation,
};

/// The mode of a steady state with period `p`, smallest force `min_force_n`, `touchdowns` over
/// the window and `touchdowns_per_period` per `p` periods.
pub(super) fn periodic_mode(
    min_force_n: f64,
    touchdowns: u32,
    p: usize,
    touchdowns_per_period: u32,
) -> Mode {
    if min_force_n > 0.0 && touchdowns == 0 {
        Mode::ContinuousContact
    } else {
        match p {
            1 => Mode::PeriodicLossOfContact,
            2 if touchdowns_per_period < 2 => Mode::DoubleJump,
            2 => Mode::Period2Alternating,
            _ => Mode::PeriodN,
        }
    }
}

/// The figures per edge of `model` over the stretch `figs` (from `t_from`), and a periodic
/// steady state's label `rocking` where its edges alternate.
fn set_edges<M: HybridModel<N>, const N: usize>(
    c: &mut SteadyState,
    model: &M,
    figs: &[PeriodFigures],
    events: &[M::Event],
    force_extrema: &[ForceExtremum],
    t_from: f64,
    ranges: &RangesOf<M, N>,
) {
    let stretch = Stretch {
        events,
        t_from_s: t_from,
        periods: figs.len(),
        period: c.period.map(|p| p as usize),
        section_hi: ranges.section_hi(),
        tracked_span: &ranges.tracked_spans(),
        force_extrema,
    };
    c.edges = model.edge_figures(&stretch);
    if c.mode.is_periodic() && c.edges.is_some_and(|e| e.rocking(c.contact_fraction)) {
        c.mode = Mode::Rocking;
    }
}

/// The steady-state figures over `figs` (whole periods), with the force peaks of `events` from
/// `t_from` and the amplitudes of `ranges`. Mode and period are left to the caller.
pub(super) fn figures<M: HybridModel<N>, const N: usize>(
    figs: &[PeriodFigures],
    events: &[M::Event],
    t_from: f64,
    ranges: &RangesOf<M, N>,
) -> SteadyState {
    let peaks: Vec<f64> = events
        .iter()
        .filter(|e| e.t_s() >= t_from)
        .filter_map(|e| e.plate_peak_n())
        .collect();
    let totals = PeriodTotals::of(figs);
    let total_s = totals.duration_s;
    let mean_peak = if peaks.is_empty() {
        PeriodTotals::mean_period_peak_n(figs)
    } else {
        peaks.iter().sum::<f64>() / peaks.len() as f64
    };
    SteadyState {
        peak_force_n: totals.peak_force_n,
        mean_peak_force_n: mean_peak,
        min_force_n: totals.min_force_n,
        contact_fraction: totals.contact_fraction(),
        plate_p2p_m: ranges.tracked_span(0),
        frame_p2p_m: ranges.tracked_span(1),
        settlement_rate_m_s: totals.plastic_settlement_m / total_s,
        soil_power_w: totals.soil_energy_j / total_s,
        soil_energy_per_period_j: totals.soil_energy_j / figs.len().max(1) as f64,
        exciter_power_w: totals.exciter_energy_j / total_s,
        ..SteadyState::empty(Mode::Unresolved, StopReason::PeriodConfirmed)
    }
}

/// The figures over the last window of the time stepping: the last `window(p)` periods rounded
/// up to whole `p` (mode, period and touchdowns per period then set), or without a period the
/// last chunk (touchdowns per period on average, stopped at `max_periods`).
pub(super) fn window_classification<M: HybridModel<N>, const N: usize>(
    model: &M,
    st: &Stepping<M, N>,
    p: Option<usize>,
    opts: &ClassifyOptions,
) -> SteadyState {
    let window = p.map_or(opts.chunk_periods.max(1) as usize, |p| {
        opts.window(p).div_ceil(p) * p
    });
    let figs = st.periods.periods();
    let figs = &figs[figs.len().saturating_sub(window)..];
    let t_from = figs.first().map(|f| f.t_start_s).unwrap_or(0.0);
    let mut c = figures::<M, N>(figs, &st.log.events, t_from, &st.ranges);
    c.newton_iterations = st.search.iterations;
    let totals = PeriodTotals::of(figs);
    match p {
        Some(p) => {
            let td = PeriodTotals::of(&figs[figs.len() - p..]).touchdowns;
            c.mode = periodic_mode(c.min_force_n, totals.touchdowns, p, td);
            (c.period, c.touchdowns) = (Some(p as u32), Some(td));
            c.stop = StopReason::PeriodConfirmed;
        }
        None => {
            let td = totals.touchdowns as f64 / figs.len().max(1) as f64;
            c.touchdowns = Some(td.round() as u32);
            c.stop = StopReason::MaxPeriods;
        }
    }
    set_edges(
        &mut c,
        model,
        figs,
        &st.log.events,
        &st.blows.extrema,
        t_from,
        &st.ranges,
    );
    c
}

/// The figures of a stable, verified orbit: `sim` stands on it at its section; it runs to the
/// next period boundary and then `p` periods, and stands there (on the orbit) on return.
pub(super) fn orbit_classification<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    orbit: &OrbitOf<M, N>,
    search: &OrbitSearch<M, N>,
    start: RunCounts,
) -> Result<SteadyState, SimError> {
    let next = (sim.t_s() / sim.period_s()).floor() + 1.0;
    sim.run_until(next * sim.period_s(), &mut ())?;
    let p = orbit.period as usize;
    let mut periods = PeriodStats::default();
    let mut log = EventLog::default();
    let mut ranges = RangesOf::<M, N>::default();
    let mut extremes = Extremes::<M::Tracked>::default();
    let mut blows = ForceExtremaLog::default();
    sim.run_periods(
        p as u64,
        &mut (
            &mut periods,
            &mut log,
            &mut ranges,
            &mut extremes,
            &mut blows,
        ),
    )?;
    let figs = periods.periods();
    blows.close_cycle(p as f64 * sim.period_s());
    let t_from = figs.first().map(|f| f.t_start_s).unwrap_or(0.0);
    let mut c = figures::<M, N>(figs, &log.events, t_from, &ranges);
    // The orbit's own amplitudes, crests between the steps included.
    c.plate_p2p_m = extremes.span(0);
    c.frame_p2p_m = extremes.span(1);
    let td = PeriodTotals::of(figs).touchdowns;
    c.mode = periodic_mode(c.min_force_n, td, p, td);
    c.period = Some(orbit.period);
    c.touchdowns = Some(td);
    c.stop = StopReason::OrbitConverged;
    set_edges(
        &mut c,
        sim.model(),
        figs,
        &log.events,
        &blows.extrema,
        t_from,
        &ranges,
    );
    c.set_multiplier(orbit);
    c.newton_iterations = search.iterations;
    set_counts(&mut c, sim, search, start);
    Ok(c)
}

/// The run's cost since `start` into `c`: periods (Newton's trial runs included), steps, events.
pub(super) fn set_counts<M: HybridModel<N>, const N: usize>(
    c: &mut SteadyState,
    sim: &Simulation<M, N>,
    search: &OrbitSearch<M, N>,
    start: RunCounts,
) {
    let counts = sim.counts();
    c.periods_run = counts.periods - start.periods + search.periods_integrated;
    c.steps = counts.steps - start.steps;
    c.events = counts.events() - start.events();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_of_periodic_steady_states_follow_period_and_touchdowns() {
        assert_eq!(periodic_mode(10.0, 0, 1, 0), Mode::ContinuousContact);
        // Any flight, however short, is loss of contact, whatever the force minimum says.
        assert_eq!(periodic_mode(0.0, 0, 1, 0), Mode::PeriodicLossOfContact);
        assert_eq!(periodic_mode(0.0, 4, 1, 1), Mode::PeriodicLossOfContact);
        assert_eq!(periodic_mode(0.0, 2, 2, 1), Mode::DoubleJump);
        assert_eq!(periodic_mode(0.0, 4, 2, 2), Mode::Period2Alternating);
        assert_eq!(periodic_mode(0.0, 3, 3, 3), Mode::PeriodN);
    }
}
