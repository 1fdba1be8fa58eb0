//! `compactor simulate`: one run of a scenario, written as a time series, an event list, a JSON
//! summary and the force plot of the last four exciter periods (the paper's Figure 4a).
//!
//! Flow: args -> typed [`Plan`] (validated, every error names its flag) -> run (the core's
//! [`Simulation`] with a [`Recorder`], an [`EventLog`] and [`PeriodStats`]) -> every output
//! rendered to bytes ([`render`], no I/O) -> written atomically into `--out`. Nothing is written
//! unless the run and all renderings succeeded, so a failed run leaves no half-written file.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context as _};
use clap::Args;
use compactor_core::ccc::{steady_state_values, CccOptions, CccValues, SteadyOptions};
use compactor_core::model::{HybridModel, PlateState};
use compactor_core::modes::{classify_run, ClassifyOptions, SteadyState};
use compactor_core::ode::Tolerances;
use compactor_core::series::finite_range;
use compactor_core::simulate::{
    EventLog, EventRecord, PeriodFigures, PeriodStats, Recorder, RunCounts, Simulation,
};
use compactor_core::Scenario;

use crate::context::Context;
use crate::inputs::Inputs;
use crate::numfmt::{num, percent_below_100, plural};
use crate::output::OutputSet;
use crate::plot::{LinePlot, Panel, Series, PALETTE};
use crate::scenario_arg::{finite_f64, PointArgs, ScenarioArgs};

/// Examples shown under `compactor simulate --help`.
pub(crate) const AFTER_HELP: &str = "\
Examples:
  compactor simulate --scenario frame1 --m-a 250 --periods 200 --out runs/f1
  compactor simulate --scenario cone-example --freq 54 --set soil.cone.shear_modulus_pa=4e7 --out runs/cone-54
  compactor simulate --scenario ./my-plate.toml --seconds 2 --dt 1e-4 --record-last 20 --out runs/mine

Writes into --out (each file atomically; nothing when the run fails):
  timeseries.csv   t_s, z1_m, z2_m, v1_m_s, v2_m_s, gap_m, z_e_m, z_p_m, F_b_N, F_ex_N, F_r_N,
                   angle_rad, phase (L loading, U unloading, F flight); every --dt and at every event
  events.csv       t_s, kind, from, to, force_before_N, force_after_N (events in the recorded span)
  summary.json     scenario, parameters, tolerances, counts, wall time, figures of the last periods,
                   the steady state's mode and its compaction values (CMV, RMV, k_B, Omega; docs/ccc.md)
  forces.png/.svg  F_b and F_ex over the last four exciter periods";

/// Default number of recorded periods when `--record-last` is not given (100 000 rows at the
/// default `--dt`): longer runs record only their end.
pub(crate) const DEFAULT_RECORD_CAP_PERIODS: u64 = 1000;

/// Most rows `timeseries.csv` may get; more is an error naming `--dt` and `--record-last`.
pub(crate) const MAX_ROWS: f64 = 5.0e6;

/// Periods per chunk of the run (progress and bounded memory for the per-period figures).
const CHUNK_PERIODS: u64 = 500;

/// Arguments of `compactor simulate`.
#[derive(Debug, Clone, Args)]
pub(crate) struct SimulateArgs {
    /// The scenario and its overrides.
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// The operating point, when not the scenario's.
    #[command(flatten)]
    pub(crate) point: PointArgs,
    /// Number of exciter periods to simulate (default 200).
    #[arg(
        long,
        value_name = "N",
        conflicts_with = "seconds",
        help_heading = "Run"
    )]
    pub(crate) periods: Option<u64>,
    /// Simulated time in seconds, instead of --periods.
    #[arg(long, value_name = "T", value_parser = finite_f64, allow_hyphen_values = true, help_heading = "Run")]
    pub(crate) seconds: Option<f64>,
    /// Output interval of timeseries.csv in seconds (default: the exciter period / 100).
    #[arg(long, value_name = "S", value_parser = finite_f64, allow_hyphen_values = true, help_heading = "Run")]
    pub(crate) dt: Option<f64>,
    /// Record only the last N periods in timeseries.csv and events.csv (default: all, but at
    /// most 1000).
    #[arg(long = "record-last", value_name = "N", help_heading = "Run")]
    pub(crate) record_last: Option<u64>,
    /// Relative tolerance of the integrator (default 1e-8).
    #[arg(long, value_name = "TOL", value_parser = finite_f64, allow_hyphen_values = true, help_heading = "Run")]
    pub(crate) rtol: Option<f64>,
    /// Give up after this many integrator steps (default 50 000 000).
    #[arg(long = "max-steps", value_name = "N", help_heading = "Run")]
    pub(crate) max_steps: Option<u64>,
    /// Most step attempts of the integrator in one exciter period (default 100000): a run that
    /// needs more fails at once with a message, instead of running for minutes.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(100..), help_heading = "Run")]
    pub(crate) max_steps_per_period: Option<u64>,
    /// Number of last periods whose figures summary.json lists.
    #[arg(
        long = "summary-periods",
        value_name = "N",
        default_value_t = 10,
        help_heading = "Output"
    )]
    pub(crate) summary_periods: usize,
    /// Output directory (created if needed).
    #[arg(long, value_name = "DIR", help_heading = "Output")]
    pub(crate) out: PathBuf,
    /// Where timeseries.csv goes instead of --out: `-` for stdout (only the table goes there;
    /// the summary moves to stderr), or a path. Never the scenario: refused (exit status 2).
    #[arg(long, value_name = "PATH|-")]
    pub(crate) csv: Option<crate::output::Target>,
}

/// What to run, validated.
#[derive(Debug, Clone)]
pub(crate) struct Plan {
    /// The scenario with overrides applied.
    pub(crate) scenario: Scenario,
    /// Whole periods to run.
    pub(crate) periods: u64,
    /// End time, s (`periods * T`, or `--seconds`).
    pub(crate) t_end_s: f64,
    /// Output interval, s.
    pub(crate) dt_s: f64,
    /// Start of the recorded span, s.
    pub(crate) record_from_s: f64,
    /// True when the default cap shortened the recorded span.
    pub(crate) record_capped: bool,
    /// Integration settings.
    pub(crate) tolerances: Tolerances,
}

impl Plan {
    /// Validates `args`; every error names the flag and the fix.
    pub(crate) fn new(args: &SimulateArgs) -> anyhow::Result<Self> {
        let scenario = args.scenario.resolve_any_model(&args.point)?;
        let period_s = scenario.params.exciter.period_s();
        let (periods, t_end_s) = match (args.periods, args.seconds) {
            (Some(_), Some(_)) => bail!("give --periods or --seconds, not both"),
            (Some(0), None) => bail!("--periods 0: expected at least 1 period"),
            (Some(n), None) => (n, n as f64 * period_s),
            (None, Some(t)) if t <= 0.0 => {
                bail!("--seconds {t}: expected a positive time in seconds, e.g. --seconds 2")
            }
            (None, Some(t)) if t * (1.0 + 1e-12) < period_s => bail!(
                "--seconds {t}: shorter than one exciter period (T = {} s at {} Hz); the \
                 summary's figures are of whole periods: give at least --seconds {} (or \
                 --periods 1)",
                num(period_s),
                num(scenario.params.exciter.freq_hz),
                num(period_s)
            ),
            (None, Some(t)) => (((t / period_s) * (1.0 + 1e-12)).floor() as u64, t),
            (None, None) => (200, 200.0 * period_s),
        };
        let dt_s = args.dt.unwrap_or(period_s / 100.0);
        if dt_s <= 0.0 {
            bail!(
                "--dt {dt_s}: expected a positive output interval in seconds (default T/100 = {} s)",
                num(period_s / 100.0)
            );
        }
        let total_periods = (t_end_s / period_s).ceil() as u64;
        let (record_periods, record_capped) = match args.record_last {
            Some(0) => bail!("--record-last 0: expected at least 1 period (or leave it out)"),
            Some(n) => (n.min(total_periods), false),
            None if total_periods > DEFAULT_RECORD_CAP_PERIODS => {
                (DEFAULT_RECORD_CAP_PERIODS, true)
            }
            None => (total_periods, false),
        };
        let record_from_s = (t_end_s - record_periods as f64 * period_s).max(0.0);
        let rows = (t_end_s - record_from_s) / dt_s;
        if rows > MAX_ROWS {
            bail!(
                "--dt {} over {} s gives {rows:.3e} rows in timeseries.csv (at most {MAX_ROWS:e}): \
                 choose a larger --dt or a smaller --record-last",
                num(dt_s),
                num(t_end_s - record_from_s)
            );
        }
        let mut tolerances = Tolerances::default();
        if let Some(r) = args.rtol {
            tolerances.rtol = r;
            if tolerances.validate().is_err() {
                bail!(
                    "--rtol {}: expected a relative tolerance from {:e} to {:e} (the range the \
                     integrator honours), e.g. --rtol 1e-8",
                    num(r),
                    Tolerances::MIN_TOL,
                    Tolerances::MAX_TOL
                );
            }
        }
        if let Some(m) = args.max_steps {
            if m == 0 {
                bail!("--max-steps 0: expected at least 1 step (or leave it out)");
            }
            tolerances.max_steps = m;
        }
        if let Some(m) = args.max_steps_per_period {
            tolerances.max_steps_per_period = m;
        }
        Ok(Self {
            scenario,
            periods,
            t_end_s,
            dt_s,
            record_from_s,
            record_capped,
            tolerances,
        })
    }
}

/// What a run produced, before any formatting.
#[derive(Debug, Clone)]
pub(crate) struct RunResult {
    /// The recorded samples (from `record_from_s`).
    pub(crate) rows: Vec<PlateState>,
    /// The events in the recorded span.
    pub(crate) events: Vec<EventRecord>,
    /// Figures of the last periods (at most `--summary-periods`).
    pub(crate) last_periods: Vec<PeriodFigures>,
    /// Largest `F_b` of any period of the run, N.
    pub(crate) peak_force_run_n: f64,
    /// Work and event counts.
    pub(crate) counts: RunCounts,
    /// The tolerances in force (with the period cap on the step).
    pub(crate) tolerances: Tolerances,
    /// Wall time of the integration, s.
    pub(crate) wall_s: f64,
    /// The steady state the machine reaches from rest (the map's classification of this point:
    /// mode, period, leading Floquet multiplier, Newton iterations, ...).
    pub(crate) steady_state: SteadyState,
    /// The compaction values of that steady state (`None` when its run failed).
    pub(crate) compaction_values: Option<CccValues>,
}

/// The steady state the machine reaches from `sim`, standing at rest (the map's classification
/// of this point on `sim`'s model), and its compaction values; a failed classification is the
/// summary's failed steady state, without values.
pub(crate) fn steady_state_from_rest<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    plan: &Plan,
) -> anyhow::Result<(SteadyState, Option<CccValues>)> {
    match classify_run(sim, &ClassifyOptions::default()) {
        Ok(c) => {
            let values =
                steady_state_values(sim, &c, &SteadyOptions::default(), &CccOptions::default())
                    .with_context(|| {
                        format!(
                            "sampling the steady state of `{}` for its compaction values",
                            plan.scenario.name
                        )
                    })?;
            Ok((c, Some(values)))
        }
        Err(e) => Ok((SteadyState::from(e), None)),
    }
}

/// Runs `plan`; `progress` is told the periods done so far.
pub(crate) fn run_plan(
    plan: &Plan,
    keep_periods: usize,
    mut progress: impl FnMut(u64),
) -> anyhow::Result<RunResult> {
    let start = Instant::now();
    let what = || format!("simulating `{}`", plan.scenario.name);
    let mut sim = Simulation::new(&plan.scenario.params, plan.tolerances).with_context(what)?;
    let mut rec = Recorder::from_time(plan.dt_s, plan.record_from_s);
    let mut log = EventLog::default();
    let mut stats = PeriodStats::default();
    let mut last: Vec<PeriodFigures> = Vec::new();
    let mut peak = f64::NEG_INFINITY;
    let mut keep = |stats: &mut PeriodStats, log: &mut EventLog| {
        peak = peak.max(finite_range(stats.periods().iter().map(|p| &p.peak_force_n)).1);
        last.extend_from_slice(stats.periods());
        let drop = last.len().saturating_sub(keep_periods);
        last.drain(..drop);
        stats.clear();
        log.events.retain(|e| e.t_s >= plan.record_from_s);
    };
    let mut done = 0;
    while done < plan.periods {
        let n = CHUNK_PERIODS.min(plan.periods - done);
        let mut obs = (&mut rec, &mut log, &mut stats);
        sim.run_periods(n, &mut obs).with_context(what)?;
        keep(&mut stats, &mut log);
        done += n;
        progress(done);
    }
    if sim.t_s() < plan.t_end_s {
        let mut obs = (&mut rec, &mut log, &mut stats);
        sim.run_until(plan.t_end_s, &mut obs).with_context(what)?;
        keep(&mut stats, &mut log);
    }
    let mut from_rest =
        Simulation::new(&plan.scenario.params, plan.tolerances).with_context(what)?;
    let (steady_state, compaction_values) = steady_state_from_rest(&mut from_rest, plan)?;
    Ok(RunResult {
        rows: rec.rows().to_vec(),
        events: log.events,
        last_periods: last,
        peak_force_run_n: peak,
        counts: sim.counts(),
        tolerances: *sim.tolerances(),
        wall_s: start.elapsed().as_secs_f64(),
        steady_state,
        compaction_values,
    })
}

use super::simulate_files::simulation_files;
pub(crate) use super::simulate_files::{events_csv, timeseries_csv};

pub(crate) use super::simulate_summary::{Counts, LastSummary, RunInfo, Summary};

/// The forces figure: F_b and F_ex in kN over the last four periods of the recording.
pub(crate) fn forces_figure_data(
    rows: &[PlateState],
    period_s: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let t_last = rows.last().map_or(0.0, |r| r.t_s);
    let from = t_last - 4.0 * period_s * (1.0 + 1e-9);
    let sel: Vec<&PlateState> = rows.iter().filter(|r| r.t_s >= from).collect();
    (
        sel.iter().map(|r| r.t_s).collect(),
        sel.iter().map(|r| r.soil_force_n / 1e3).collect(),
        sel.iter().map(|r| r.exciter_force_n / 1e3).collect(),
    )
}

/// Every output file of a run as `(name, bytes)`, in writing order; no I/O.
pub(crate) fn render(
    args: &SimulateArgs,
    plan: &Plan,
    r: &RunResult,
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let p = &plan.scenario.params;
    let summary = Summary {
        scenario_arg: args.scenario.spec(),
        overrides: args.scenario.override_strings(&args.point),
        scenario: &plan.scenario,
        tolerances: r.tolerances,
        run: RunInfo {
            period_s: p.exciter.period_s(),
            t_end_s: plan.t_end_s,
            periods: r.counts.periods,
            output_interval_s: plan.dt_s,
            recorded_from_s: plan.record_from_s,
            timeseries_rows: r.rows.len(),
            events_rows: r.events.len(),
        },
        counts: Counts::from(&r.counts),
        wall_time_s: r.wall_s,
        last_periods_summary: LastSummary::of(r),
        last_periods: &r.last_periods,
        steady_state: &r.steady_state,
        compaction_values: r.compaction_values.as_ref(),
    };
    let (t, fb, fex) = forces_figure_data(&r.rows, p.exciter.period_s());
    let fig = LinePlot::new("t [s]")
        .title(forces_title(&plan.scenario.name, p))
        .panel(
            Panel::new("force [kN]")
                .series(Series::new("F_b (soil)", &t, &fb).color(PALETTE[0]))
                .series(Series::new("F_ex (exciter)", &t, &fex).color(PALETTE[1])),
        );
    simulation_files(
        timeseries_csv(&r.rows)?,
        events_csv(&r.events)?,
        &summary,
        &fig,
    )
}

/// The force plot's title: `name` (the scenario, with its model where it is not the vertical
/// one), the operating point and the window drawn.
pub(super) fn forces_title(name: &str, p: &compactor_core::ModelParams) -> String {
    format!(
        "{name}: f = {} Hz, m_a = {} kg, last four exciter periods",
        num(p.exciter.freq_hz),
        num(p.load.added_mass_kg)
    )
}

/// One line on the steady state: its label (with a rocking plate's double impact), period, and
/// what the leading multiplier means.
pub(crate) fn steady_line(c: &SteadyState) -> String {
    let period = c
        .period
        .map(|p| format!(", period {p}"))
        .unwrap_or_default();
    let mu = match (c.multiplier_modulus, c.multiplier_arg_deg, c.period) {
        (Some(m), Some(a), Some(p)) => format!(
            "; leading Floquet multiplier {} at {} deg: a disturbance shrinks to {} % of itself every {}",
            num(m),
            num(a),
            percent_below_100(m),
            plural(p as usize, "period")
        ),
        _ => String::new(),
    };
    let note = c
        .note
        .as_ref()
        .map(|n| format!(" ({n})"))
        .unwrap_or_default();
    format!(
        "  steady state from rest: {}{period}{mu}{note}\n",
        c.label()
    )
}

/// The short human summary printed on stdout.
pub(crate) fn human_summary(plan: &Plan, r: &RunResult, out_dir: &str) -> String {
    let c = &r.counts;
    let last = LastSummary::of(r);
    let p = &plan.scenario.params;
    let mut s = format!(
        "{}: f = {} Hz, m_a = {} kg, {} ({} s)\n",
        plan.scenario.name,
        num(p.exciter.freq_hz),
        num(p.load.added_mass_kg),
        plural(c.periods as usize, "period"),
        num(plan.t_end_s)
    );
    s += &format!(
        "  steps {} (rejected {}), RHS evaluations {}, events {} (peaks {}, valleys {}, lift-offs {}, touchdowns {})\n",
        c.steps, c.rejected_steps, c.rhs_evals, c.events(), c.force_peaks, c.force_valleys, c.lift_offs, c.touchdowns
    );
    s += &format!(
        "  last {}: peak F_b {} kN, contact fraction {}, touchdowns per period {}\n",
        plural(last.periods, "period"),
        num(last.peak_force_n / 1e3),
        num(last.contact_fraction),
        num(last.touchdowns_per_period)
    );
    s += &steady_line(&r.steady_state);
    if let Some(v) = &r.compaction_values {
        s += &format!(
            "  compaction values of the steady state ({} periods): {}\n",
            v.periods,
            crate::ccc_text::values_line(v)
        );
    }
    s += &format!(
        "  wall time {} s; wrote {} to {out_dir}/timeseries.csv, {}, summary.json, forces.png, forces.svg\n",
        num(r.wall_s),
        plural(r.rows.len(), "row"),
        plural(r.events.len(), "event")
    );
    s
}

/// The files `simulate` writes into `--out`.
fn writes(name: &str) -> bool {
    name == "timeseries.csv" || writes_besides_table(name)
}

/// The files `simulate --csv PATH` writes into `--out`.
fn writes_besides_table(name: &str) -> bool {
    matches!(
        name,
        "events.csv" | "summary.json" | "forces.png" | "forces.svg"
    )
}

/// Runs `compactor simulate`.
pub(crate) fn run(args: &SimulateArgs, ctx: &mut Context) -> anyhow::Result<()> {
    // No output may replace the scenario file.
    let inputs = Inputs::new().scenario(args.scenario.spec());
    inputs.check_target("--csv", args.csv.as_ref())?;
    let names = if args.csv.is_some() {
        writes_besides_table
    } else {
        writes
    };
    let out_dir = inputs.check_dir("--out", &args.out, names)?;
    let plan = Plan::new(args)?;
    if plan.scenario.model == compactor_core::scenario::rocking::ModelKind::Rocking {
        return super::simulate_rocking::run(args, &plan, &out_dir, ctx);
    }
    args.scenario
        .announce(ctx, &args.point, &plan.scenario, &[]);
    // Create the directory first, so a bad --out (or --csv) fails before a long run; files
    // come after.
    let set = OutputSet::begin_checked(&out_dir)?;
    crate::output::check_table_target(args.csv.as_ref())?;
    if plan.record_capped {
        ctx.note(format!(
            "recording the last {DEFAULT_RECORD_CAP_PERIODS} periods only (from t = {} s); \
             give --record-last N to record more",
            num(plan.record_from_s)
        ));
    }
    let bar = crate::progress::bar(plan.periods, "periods", ctx.global().quiet);
    let result = run_plan(&plan, args.summary_periods, |done| bar.set_position(done));
    bar.finish_and_clear();
    let result = result.map_err(|e| {
        let text = crate::context::describe_error(&e);
        match crate::limits::step_budget_advice(&text) {
            Some(advice) => anyhow::anyhow!("{text}; {advice}"),
            None => e,
        }
    })?;
    let mut files = render(args, &plan, &result)?;
    // With --csv the table goes there, not into --out.
    let table = match &args.csv {
        Some(_) => files
            .iter()
            .position(|(n, _)| n == "timeseries.csv")
            .map(|i| files.remove(i).1),
        None => None,
    };
    set.dir().write_files(&files)?;
    let out = set.path().display().to_string();
    set.commit()?;
    let summary = human_summary(&plan, &result, &out);
    match (&args.csv, table) {
        (Some(target), Some(bytes)) => {
            // Said once the table is written: not before a full disk's error, nor after `| head`.
            crate::output::write_table(target, ctx, "timeseries.csv", &bytes)?;
            let said = summary.replace(&format!("{out}/timeseries.csv"), &target.to_string());
            ctx.info(said.trim_end());
        }
        _ => ctx.out.write_all(summary.as_bytes())?,
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[test]
    fn a_shrinking_disturbance_never_reads_100_percent() {
        for (m, want) in [
            (0.92, "92"),
            (0.5, "50"),
            (0.994, "99"),
            (0.995, "99.5"),
            (0.9996, "99.96"),
            (0.99995, "99.995"),
            (0.999_999_9, "99.9999"),
        ] {
            assert_eq!(percent_below_100(m), want, "{m}");
        }
        for i in 0..1000 {
            let m = 0.99 + 1e-5 * i as f64;
            let p: f64 = percent_below_100(m).parse().unwrap();
            assert!(p < 100.0, "{m}: {p}");
        }
    }

    #[derive(Parser)]
    struct T {
        #[command(flatten)]
        a: SimulateArgs,
    }

    fn args(extra: &[&str]) -> SimulateArgs {
        let mut v = vec!["simulate", "--scenario", "frame1", "--out", "unused"];
        v.extend_from_slice(extra);
        T::parse_from(v).a
    }

    #[test]
    fn plan_defaults_and_caps() {
        let p = Plan::new(&args(&[])).unwrap();
        let period = 1.0 / 51.0;
        assert_eq!(p.periods, 200);
        assert!((p.dt_s - period / 100.0).abs() < 1e-15);
        assert_eq!(p.record_from_s, 0.0);
        let p = Plan::new(&args(&["--periods", "5000"])).unwrap();
        assert!(p.record_capped);
        assert!((p.record_from_s - 4000.0 * period).abs() < 1e-9);
        let p = Plan::new(&args(&["--seconds", "0.5", "--record-last", "3"])).unwrap();
        assert_eq!(p.periods, 25);
        assert!((p.record_from_s - (0.5 - 3.0 * period)).abs() < 1e-12);
    }

    #[test]
    fn bad_values_name_their_flag() {
        for (flags, needle) in [
            (&["--periods", "0"][..], "--periods 0"),
            (&["--seconds", "-1"][..], "--seconds -1"),
            (&["--dt", "0"][..], "--dt 0"),
            (&["--rtol", "2"][..], "--rtol 2"),
            (
                &["--rtol", "0.5"][..],
                "--rtol 0.5: expected a relative tolerance from 1e-13 to 1e-4",
            ),
            (&["--rtol", "1e-20"][..], "--rtol 1e-20: expected"),
            (&["--record-last", "0"][..], "--record-last 0"),
            (&["--dt", "1e-9", "--periods", "100"][..], "larger --dt"),
        ] {
            let e = format!("{:#}", Plan::new(&args(flags)).unwrap_err());
            assert!(e.contains(needle), "{flags:?}: {e}");
        }
    }

    #[test]
    fn short_run_renders_every_file() {
        let a = args(&["--periods", "12", "--m-a", "250"]);
        let plan = Plan::new(&a).unwrap();
        let r = run_plan(&plan, 10, |_| {}).unwrap();
        assert_eq!(r.counts.periods, 12);
        assert_eq!(r.last_periods.len(), 10);
        assert_eq!(r.last_periods[9].index, 11);
        let files = render(&a, &plan, &r).unwrap();
        let names: Vec<&str> = files.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(
            names,
            [
                "timeseries.csv",
                "events.csv",
                "summary.json",
                "forces.png",
                "forces.svg"
            ]
        );
        let ts = String::from_utf8(files[0].1.clone()).unwrap();
        assert!(ts.starts_with("t_s,z1_m,z2_m,v1_m_s,"), "{}", &ts[..80]);
        // Frame 1 under 250 kg jumps: the steady state's values, CMV flagged by the mode.
        let json: serde_json::Value = serde_json::from_slice(&files[2].1).unwrap();
        assert_eq!(json["steady_state"]["mode"], "double_jump");
        let v = &json["compaction_values"];
        assert!(v["rmv"]["value"].as_f64().unwrap() > 50.0, "{v}");
        assert!(v["rmv"]["invalid"].is_null(), "{v}");
        assert_eq!(v["cmv"]["invalid"]["reason"], "mode");
        assert_eq!(v["cmv"]["invalid"]["mode"], "double_jump");
        assert!(v["omega_j"]["value"].as_f64().unwrap() > 10.0);
        assert_eq!(v["periods"], 16);
        let said = human_summary(&plan, &r, "out");
        assert!(
            said.contains("  compaction values of the steady state (16 periods): CMV "),
            "{said}"
        );
        assert!(said.contains("(not meaningful in double jump)"), "{said}");
        let svg = String::from_utf8(files[4].1.clone()).unwrap();
        for needle in ["force [kN]", "t [s]", "frame1", "m_a = 250 kg", "51 Hz"] {
            assert!(svg.contains(needle), "`{needle}` missing from the SVG");
        }
    }
}
