//! `summary.json` of `compactor simulate`, on either model: the scenario and overrides, the
//! run's counts and cost, and the figures of the last recorded periods.

use compactor_core::ccc::CccValues;
use compactor_core::model::EventKind;
use compactor_core::modes::SteadyState;
use compactor_core::ode::Tolerances;
use compactor_core::simulate::{PeriodFigures, PeriodTotals, RunCounts};
use compactor_core::Scenario;
use serde::Serialize;

use super::simulate::RunResult;

/// `summary.json`.
#[derive(Debug, Serialize)]
pub(crate) struct Summary<'a> {
    /// The `--scenario` argument as given.
    pub(crate) scenario_arg: &'a str,
    /// The overrides applied, as `key=value`.
    pub(crate) overrides: Vec<String>,
    /// Scenario name, description, source, cone soil and all model parameters.
    pub(crate) scenario: &'a Scenario,
    /// Integration settings in force.
    pub(crate) tolerances: Tolerances,
    /// What was run and recorded.
    pub(crate) run: RunInfo,
    /// Work and event counts.
    pub(crate) counts: Counts,
    /// Wall time of the integration, s.
    pub(crate) wall_time_s: f64,
    /// Figures over the last periods.
    pub(crate) last_periods_summary: LastSummary,
    /// Per-period figures of the last periods, oldest first.
    pub(crate) last_periods: &'a [PeriodFigures],
    /// The steady state reached from rest, classified as a map cell is.
    pub(crate) steady_state: &'a SteadyState,
    /// The compaction values of that steady state, each with why it is not meaningful
    /// (`null` when its run failed).
    pub(crate) compaction_values: Option<&'a CccValues>,
}

/// What was run.
#[derive(Debug, Serialize)]
pub(crate) struct RunInfo {
    /// Exciter period, s.
    pub(crate) period_s: f64,
    /// Simulated time, s.
    pub(crate) t_end_s: f64,
    /// Completed periods.
    pub(crate) periods: u64,
    /// Output interval of timeseries.csv, s.
    pub(crate) output_interval_s: f64,
    /// Start of the recorded span, s.
    pub(crate) recorded_from_s: f64,
    /// Rows in timeseries.csv.
    pub(crate) timeseries_rows: usize,
    /// Rows in events.csv.
    pub(crate) events_rows: usize,
}

/// Counts, with events per kind.
#[derive(Debug, Serialize)]
pub(crate) struct Counts {
    /// Accepted steps.
    pub(crate) steps: u64,
    /// Rejected steps.
    pub(crate) rejected_steps: u64,
    /// Right-hand-side evaluations.
    pub(crate) rhs_evals: u64,
    /// All events.
    pub(crate) events: u64,
    /// Events per kind (`force_peak`, `force_valley`, `lift_off`, `touchdown`).
    pub(crate) events_by_kind: std::collections::BTreeMap<String, u64>,
}

impl From<&RunCounts> for Counts {
    fn from(c: &RunCounts) -> Self {
        let by_kind = EventKind::ALL
            .iter()
            .map(|k| {
                let n = match k {
                    EventKind::ForcePeak => c.force_peaks,
                    EventKind::ForceValley => c.force_valleys,
                    EventKind::LiftOff => c.lift_offs,
                    EventKind::Touchdown => c.touchdowns,
                };
                (k.to_string(), n)
            })
            .collect();
        Self {
            steps: c.steps,
            rejected_steps: c.rejected_steps,
            rhs_evals: c.rhs_evals,
            events: c.events(),
            events_by_kind: by_kind,
        }
    }
}

/// Figures over the last periods of the run.
#[derive(Debug, Clone, Copy, Serialize)]
pub(crate) struct LastSummary {
    /// Number of periods these figures cover.
    pub(crate) periods: usize,
    /// Largest `F_b`, N.
    pub(crate) peak_force_n: f64,
    /// Largest `F_b` of the whole run, N.
    pub(crate) peak_force_run_n: f64,
    /// Share of the time in contact (L or U).
    pub(crate) contact_fraction: f64,
    /// Touchdowns per period.
    pub(crate) touchdowns_per_period: f64,
}

impl LastSummary {
    pub(crate) fn of(r: &RunResult) -> Self {
        let t = PeriodTotals::of(&r.last_periods);
        Self {
            periods: t.periods,
            peak_force_n: t.peak_force_n,
            peak_force_run_n: r.peak_force_run_n,
            contact_fraction: t.contact_fraction(),
            touchdowns_per_period: t.touchdowns_per_period(),
        }
    }
}
