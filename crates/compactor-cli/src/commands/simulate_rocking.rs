//! `compactor simulate` on the rocking model (`model = "rocking"` or `--model rocking`): the same
//! plan, run and atomic writing as the vertical model's, with the rocking plate's outputs:
//! heave and pitch of plate and frame and each edge's motion, force and phase in
//! `timeseries.csv`, one row per edge that switched in `events.csv`, both edges' forces in the
//! force plot. The geometry's assumed values (MODEL.md's defaults, not in the source paper) are
//! named in `summary.json` and in the report. The steady state from rest is classified on the
//! rocking model (its label, double impact among them) with its compaction values, as the
//! vertical run's is.

use std::time::Instant;

use anyhow::Context as _;
use compactor_core::ccc::CccValues;
use compactor_core::model::rocking::{EdgeEvent, RockingGeometry, RockingRun, RockingState};
use compactor_core::modes::SteadyState;
use compactor_core::ode::Tolerances;
use compactor_core::scenario::rocking::{ValueSource, ROCKING_KEYS};
use compactor_core::simulate::{EventLog, Recorder, RunCounts};
use compactor_core::Scenario;
use serde::Serialize;

use super::simulate::{
    forces_title, Counts, Plan, RunInfo, SimulateArgs, DEFAULT_RECORD_CAP_PERIODS,
};
use super::simulate_files::simulation_files;
use crate::context::Context;
use crate::inputs::CheckedDir;
use crate::numfmt::{num, plural};
use crate::output::OutputSet;
use crate::plot::{LinePlot, Panel, Series, PALETTE};
use crate::series_csv::SeriesCsvWriter;

/// Periods per chunk of the run (progress, and the event list trimmed to the recorded span).
const CHUNK_PERIODS: u64 = 500;

/// What a rocking run produced.
#[derive(Debug, Clone)]
pub(crate) struct RockingResult {
    /// The recorded samples (from `record_from_s`).
    pub(crate) rows: Vec<RockingState>,
    /// The edge events in the recorded span.
    pub(crate) events: Vec<EdgeEvent>,
    /// Work and event counts (each edge's transitions counted).
    pub(crate) counts: RunCounts,
    /// The tolerances in force.
    pub(crate) tolerances: Tolerances,
    /// Wall time of the integration, s.
    pub(crate) wall_s: f64,
    /// The steady state the plate reaches from rest (a map cell's classification of this
    /// point on the rocking model).
    pub(crate) steady_state: SteadyState,
    /// Its compaction values, a centre sensor's (`None` when its classification failed).
    pub(crate) compaction_values: Option<CccValues>,
}

/// Runs `plan` on the rocking model; `progress` is told the periods done so far.
pub(crate) fn run_plan(
    plan: &Plan,
    mut progress: impl FnMut(u64),
) -> anyhow::Result<RockingResult> {
    let start = Instant::now();
    let what = || format!("simulating `{}` on the rocking model", plan.scenario.name);
    let geometry = plan.scenario.rocking.geometry;
    let mut sim = RockingRun::rocking(&plan.scenario.params, &geometry, plan.tolerances)
        .with_context(what)?;
    let mut rec = Recorder::from_time(plan.dt_s, plan.record_from_s);
    let mut log = EventLog::default();
    let mut done = 0;
    while done < plan.periods {
        let n = CHUNK_PERIODS.min(plan.periods - done);
        sim.run_periods(n, &mut (&mut rec, &mut log))
            .with_context(what)?;
        log.events.retain(|e| e.t_s >= plan.record_from_s);
        done += n;
        progress(done);
    }
    if sim.t_s() < plan.t_end_s {
        sim.run_until(plan.t_end_s, &mut (&mut rec, &mut log))
            .with_context(what)?;
        log.events.retain(|e| e.t_s >= plan.record_from_s);
    }
    let mut from_rest = RockingRun::rocking(&plan.scenario.params, &geometry, plan.tolerances)
        .with_context(what)?;
    let (steady_state, compaction_values) =
        super::simulate::steady_state_from_rest(&mut from_rest, plan)?;
    Ok(RockingResult {
        rows: rec.rows().to_vec(),
        events: log.events,
        counts: sim.counts(),
        tolerances: *sim.tolerances(),
        wall_s: start.elapsed().as_secs_f64(),
        steady_state,
        compaction_values,
    })
}

/// The header of the rocking model's `timeseries.csv`.
pub(crate) const TIMESERIES_HEADER: [&str; 26] = [
    "t_s",
    "z1_m",
    "pitch1_rad",
    "z2_m",
    "pitch2_rad",
    "v1_m_s",
    "v2_m_s",
    "a1_m_s2",
    "F_b_N",
    "F_ex_N",
    "F_h_N",
    "angle_rad",
    "z_front_m",
    "v_front_m_s",
    "gap_front_m",
    "z_e_front_m",
    "z_p_front_m",
    "F_b_front_N",
    "z_rear_m",
    "v_rear_m_s",
    "gap_rear_m",
    "z_e_rear_m",
    "z_p_rear_m",
    "F_b_rear_N",
    "phase_front",
    "phase_rear",
];

/// `timeseries.csv` as bytes.
pub(crate) fn timeseries_csv(rows: &[RockingState]) -> anyhow::Result<Vec<u8>> {
    let mut w = SeriesCsvWriter::new(TIMESERIES_HEADER, rows.len() * 400)?;
    for r in rows {
        let (f, b) = (&r.front, &r.rear);
        let values = [
            r.z1_m,
            r.pitch1_rad,
            r.z2_m,
            r.pitch2_rad,
            r.v1_m_s,
            r.v2_m_s,
            r.a1_m_s2,
            r.soil_force_n,
            r.exciter_force_n,
            r.exciter_horizontal_n,
            r.exciter_angle_rad,
            f.z_m,
            f.v_m_s,
            f.gap_m,
            f.z_e_m,
            f.z_p_m,
            f.force_n,
            b.z_m,
            b.v_m_s,
            b.gap_m,
            b.z_e_m,
            b.z_p_m,
            b.force_n,
        ];
        let (mut pf, mut pb) = ([0u8; 4], [0u8; 4]);
        let phases = [
            &*f.phase.code().encode_utf8(&mut pf),
            &*b.phase.code().encode_utf8(&mut pb),
        ];
        w.row(r.t_s, values, &phases)?;
    }
    w.finish()
}

/// The header of the rocking model's `events.csv`.
pub(crate) const EVENTS_HEADER: [&str; 8] = [
    "t_s",
    "edge",
    "kind",
    "from",
    "to",
    "force_before_N",
    "force_after_N",
    "located",
];

/// `events.csv` as bytes: one row per edge that switched (`located` false for an edge that
/// crossed with the located one in the same reset).
pub(crate) fn events_csv(events: &[EdgeEvent]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(EVENTS_HEADER)?;
    for e in events {
        w.write_record([
            format!("{:?}", e.t_s),
            e.edge.to_string(),
            e.kind.to_string(),
            e.from.code().to_string(),
            e.to.code().to_string(),
            format!("{:?}", e.force_before_n),
            format!("{:?}", e.force_after_n),
            e.located.to_string(),
        ])?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}

/// One geometry value in `summary.json`.
#[derive(Debug, Serialize)]
pub(crate) struct GeometryValue {
    /// Its key in the `[rocking]` table.
    pub(crate) key: &'static str,
    /// Its value as the table writes it.
    pub(crate) value: String,
    /// `scenario` or `assumed`.
    pub(crate) source: ValueSource,
}

/// The rocking model's `summary.json`.
#[derive(Debug, Serialize)]
pub(crate) struct RockingSummary<'a> {
    /// `rocking`.
    pub(crate) model: &'static str,
    /// The `--scenario` argument as given.
    pub(crate) scenario_arg: &'a str,
    /// The overrides applied, as `key=value`.
    pub(crate) overrides: Vec<String>,
    /// Scenario name, description, source and the model parameters.
    pub(crate) scenario: &'a Scenario,
    /// The geometry, each value with where it came from.
    pub(crate) geometry: Vec<GeometryValue>,
    /// What the assumed values are.
    pub(crate) assumed: &'static str,
    /// Integration settings in force.
    pub(crate) tolerances: Tolerances,
    /// What was run and recorded.
    pub(crate) run: RunInfo,
    /// Work and event counts (each edge's transitions).
    pub(crate) counts: Counts,
    /// Events in the recorded span per edge and kind.
    pub(crate) recorded_events_by_edge: std::collections::BTreeMap<String, u64>,
    /// The steady state from rest, with its figures per edge.
    pub(crate) steady_state: &'a SteadyState,
    /// Its compaction values, a centre sensor's.
    pub(crate) compaction_values: Option<&'a CccValues>,
    /// Wall time of the integration, s.
    pub(crate) wall_time_s: f64,
}

/// The force figure's series over the last four periods: time, F_b front, F_b rear, F_ex, kN.
type ForceSeries = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

fn forces_figure_data(rows: &[RockingState], period_s: f64) -> ForceSeries {
    let t_last = rows.last().map_or(0.0, |r| r.t_s);
    let from = t_last - 4.0 * period_s * (1.0 + 1e-9);
    let sel: Vec<&RockingState> = rows.iter().filter(|r| r.t_s >= from).collect();
    (
        sel.iter().map(|r| r.t_s).collect(),
        sel.iter().map(|r| r.front.force_n / 1e3).collect(),
        sel.iter().map(|r| r.rear.force_n / 1e3).collect(),
        sel.iter().map(|r| r.exciter_force_n / 1e3).collect(),
    )
}

/// Every output file of a rocking run as `(name, bytes)`, in writing order; no I/O.
pub(crate) fn render(
    args: &SimulateArgs,
    plan: &Plan,
    r: &RockingResult,
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let p = &plan.scenario.params;
    let mut by_edge = std::collections::BTreeMap::new();
    for e in &r.events {
        *by_edge.entry(format!("{}_{}", e.edge, e.kind)).or_insert(0) += 1;
    }
    let summary = RockingSummary {
        model: "rocking",
        scenario_arg: args.scenario.spec(),
        overrides: args.scenario.override_strings(&args.point),
        scenario: &plan.scenario,
        geometry: plan
            .scenario
            .rocking
            .values()
            .into_iter()
            .map(|(key, value, source)| GeometryValue { key, value, source })
            .collect(),
        assumed: RockingGeometry::ASSUMED,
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
        recorded_events_by_edge: by_edge,
        steady_state: &r.steady_state,
        compaction_values: r.compaction_values.as_ref(),
        wall_time_s: r.wall_s,
    };
    let (t, front, rear, fex) = forces_figure_data(&r.rows, p.exciter.period_s());
    let title = forces_title(&format!("{} (rocking)", plan.scenario.name), p);
    let fig = LinePlot::new("t [s]").title(title).panel(
        Panel::new("force [kN]")
            .series(Series::new("F_b front edge", &t, &front).color(PALETTE[0]))
            .series(Series::new("F_b rear edge", &t, &rear).color(PALETTE[2]))
            .series(Series::new("F_ex (exciter)", &t, &fex).color(PALETTE[1])),
    );
    simulation_files(
        timeseries_csv(&r.rows)?,
        events_csv(&r.events)?,
        &summary,
        &fig,
    )
}

/// The short report on stdout.
pub(crate) fn human_summary(plan: &Plan, r: &RockingResult, out_dir: &str) -> String {
    let c = &r.counts;
    let p = &plan.scenario.params;
    let spec = &plan.scenario.rocking;
    let assumed: Vec<&str> = ROCKING_KEYS
        .iter()
        .zip(spec.sources)
        .filter(|(_, s)| *s == ValueSource::Assumed)
        .map(|(k, _)| *k)
        .collect();
    let mut s = format!(
        "{} on the rocking model: f = {} Hz, m_a = {} kg, {} ({} s)\n",
        plan.scenario.name,
        num(p.exciter.freq_hz),
        num(p.load.added_mass_kg),
        plural(c.periods as usize, "period"),
        num(plan.t_end_s)
    );
    if !assumed.is_empty() {
        s += &format!(
            "  geometry: {} assumed ({}): {}\n",
            plural(assumed.len(), "value"),
            assumed.join(", "),
            RockingGeometry::ASSUMED
        );
    }
    s += &format!(
        "  steps {} (rejected {}), RHS evaluations {}, edge events {} (peaks {}, valleys {}, lift-offs {}, touchdowns {})\n",
        c.steps, c.rejected_steps, c.rhs_evals, c.events(), c.force_peaks, c.force_valleys, c.lift_offs, c.touchdowns
    );
    if let (Some(first), Some(last)) = (r.rows.first(), r.rows.last()) {
        let range = |f: fn(&RockingState) -> f64| {
            r.rows
                .iter()
                .map(f)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x), hi.max(x))
                })
        };
        let (lo, hi) = range(|x| x.pitch1_rad);
        s += &format!(
            "  recorded {}..{} s: plate pitch {}..{} mrad, peak F_b front {} kN, rear {} kN\n",
            num(first.t_s),
            num(last.t_s),
            num(lo * 1e3),
            num(hi * 1e3),
            num(range(|x| x.front.force_n).1 / 1e3),
            num(range(|x| x.rear.force_n).1 / 1e3)
        );
    }
    s += &super::simulate::steady_line(&r.steady_state);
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

/// `compactor simulate` on the rocking model, from the validated `plan` into the checked
/// `--out` directory: the vertical run's flow (directory first, nothing written unless the run
/// and every rendering succeeded, `--csv` for the table).
pub(crate) fn run(
    args: &SimulateArgs,
    plan: &Plan,
    out_dir: &CheckedDir,
    ctx: &mut Context,
) -> anyhow::Result<()> {
    args.scenario
        .announce(ctx, &args.point, &plan.scenario, &[]);
    let set = OutputSet::begin_checked(out_dir)?;
    crate::output::check_table_target(args.csv.as_ref())?;
    if plan.record_capped {
        ctx.note(format!(
            "recording the last {DEFAULT_RECORD_CAP_PERIODS} periods only (from t = {} s); \
             give --record-last N to record more",
            num(plan.record_from_s)
        ));
    }
    let bar = crate::progress::bar(plan.periods, "periods", ctx.global().quiet);
    let result = run_plan(plan, |done| bar.set_position(done));
    bar.finish_and_clear();
    let result = result.map_err(|e| {
        let text = crate::context::describe_error(&e);
        match crate::limits::step_budget_advice(&text) {
            Some(advice) => anyhow::anyhow!("{text}; {advice}"),
            None => e,
        }
    })?;
    let mut files = render(args, plan, &result)?;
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
    let summary = human_summary(plan, &result, &out);
    match (&args.csv, table) {
        (Some(target), Some(bytes)) => {
            crate::output::write_table(target, ctx, "timeseries.csv", &bytes)?;
            let said = summary.replace(&format!("{out}/timeseries.csv"), &target.to_string());
            ctx.info(said.trim_end());
        }
        _ => ctx.out.write_all(summary.as_bytes())?,
    }
    Ok(())
}
