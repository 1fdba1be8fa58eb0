//! `compactor optimize`: the frequency and static load, within the machine's limits, that
//! maximise plastic settlement (or soil power) per second in a safe mode with a margin to the
//! nearest mode boundary. The search is the core's ([`compactor_core::optimize::optimize`]);
//! this file parses the limits, runs it on a rayon pool and writes `optimum.json`,
//! `evaluated.csv` and `optimize.png/.svg`.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context as _};
use clap::{Args, ValueEnum};
use compactor_core::ccc::{meaningful_in, Quantity};
use compactor_core::map::AxisParam;
use compactor_core::modes::Mode;
use compactor_core::optimize::{
    optimize, BoundaryDistance, Candidate, Criterion, LatticeAxis, OptimizeResult, OptimizeSpec,
};
use compactor_core::Scenario;
use serde_json::{json, Value};

use crate::accuracy_arg::AccuracyArgs;
use crate::context::Context;
use crate::export;
use crate::inputs::Inputs;
use crate::journal::Float;
use crate::limits::{parse_threads, worker_pool};
use crate::mapping::files::csv_float;
use crate::mapping::hints::axis_unit_hint;
use crate::numfmt::num;
use crate::output::{path_component, OutputSet};
use crate::plot::optimize::{criterion_display, optimize_figure};
use crate::plot::Figure;
use crate::range::{RangeSpec, Resolution, MAX_VALUES};
use crate::scenario_arg::{finite_f64, PointArgs, ScenarioArgs};

/// Examples shown under `compactor optimize --help`.
pub(crate) const AFTER_HELP: &str = "\
Feasible: the mode is one of --safe, the drive power is at most --max-power-kw, and the mode is the
same at f ± margin and f ± margin/2 (same load; a probe beyond --freq moves to the range's end).
Search: a coarse pass on every --coarse-th lattice point of both axes (their margins checked too,
so the picture's feasible region is decided on every coarse cell; --quick skips that), then hill
climbs on the fine lattice from the --starts best feasible coarse points.

Examples:
  compactor optimize --scenario frame1 --freq 30..60 --m-a 0..2000 --out runs/opt-f1
  compactor optimize --scenario frame1 --freq 30..60 --m-a 0..2000 --max-power-kw 8
  compactor optimize --scenario frame3 --freq 30..45 --m-a 0..1500 --criterion soil-power \\
      --safe continuous --margin-hz 2

Writes into --out (default runs/optimize-SCENARIO): optimum.json (the point, its figures, the
margin found each side, the three next best, classifications vs lattice cells), evaluated.csv
(every classified point) and optimize.png/.svg (the criterion over the coarse cells, infeasible
cells grey, the optimum and the next best marked). Exit status 1 when no point is feasible
(the files are written first).";

/// What is maximised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum CriterionArg {
    /// Plastic settlement per second (mm/s).
    Settlement,
    /// Energy into the soil per second (kW).
    SoilPower,
}

impl From<CriterionArg> for Criterion {
    fn from(c: CriterionArg) -> Self {
        match c {
            CriterionArg::Settlement => Criterion::SettlementRate,
            CriterionArg::SoilPower => Criterion::SoilPower,
        }
    }
}

/// Arguments of `compactor optimize`.
#[derive(Debug, Clone, Args)]
pub(crate) struct OptimizeArgs {
    /// The scenario and its overrides.
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,

    /// The machine's frequency range in Hz, START..END (a step may follow: 30..60:0.5).
    #[arg(
        long,
        value_name = "RANGE",
        allow_hyphen_values = true,
        help_heading = "Limits"
    )]
    pub(crate) freq: RangeSpec,
    /// Frequency lattice step in Hz (default 0.5).
    #[arg(long, value_name = "HZ", value_parser = finite_f64, help_heading = "Limits")]
    pub(crate) freq_step: Option<f64>,
    /// The static load range m_a in kg, START..END, up to the largest load (a step may follow).
    #[arg(
        long = "m-a",
        visible_alias = "load",
        value_name = "RANGE",
        allow_hyphen_values = true,
        help_heading = "Limits"
    )]
    pub(crate) m_a: RangeSpec,
    /// Load lattice step in kg (default 50).
    #[arg(long, value_name = "KG", value_parser = finite_f64, help_heading = "Limits")]
    pub(crate) m_a_step: Option<f64>,
    /// Largest mean drive power in kW (the exciter's work on the plate per second), e.g. the
    /// hydraulic motor's limit. Default: no limit.
    #[arg(long, value_name = "KW", value_parser = finite_f64, help_heading = "Limits")]
    pub(crate) max_power_kw: Option<f64>,

    /// What to maximise.
    #[arg(long, value_enum, default_value_t = CriterionArg::Settlement, help_heading = "Goal")]
    pub(crate) criterion: CriterionArg,
    /// Safe modes, comma-separated: continuous, plc (periodic loss of contact), double-jump,
    /// period2, period-n, chaotic.
    #[arg(long, value_name = "MODES", value_delimiter = ',', value_parser = parse_mode, default_value = "continuous,plc", help_heading = "Goal")]
    pub(crate) safe: Vec<Mode>,
    /// Required distance to the nearest mode change along frequency, Hz.
    #[arg(long, value_name = "HZ", value_parser = finite_f64, default_value_t = 1.0, help_heading = "Goal")]
    pub(crate) margin_hz: f64,
    /// Require a compaction value (cmv, rmv, k_b, omega) to be meaningful at the chosen point:
    /// its mode one in which the value can be trusted (docs/ccc.md) and the value rising with
    /// soil stiffness there (k_e ± 5 %, the soil scaled as `map --k-e` scales it).
    #[arg(long, value_name = "VALUE", value_parser = parse_quantity, help_heading = "Goal")]
    pub(crate) require_meaningful: Option<Quantity>,

    /// Coarse pass on every N-th lattice point of each axis.
    #[arg(long, value_name = "N", default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..), help_heading = "Search")]
    pub(crate) coarse: u32,
    /// Check margins only where the search needs them: fewer classifications, but the picture's
    /// safe cells away from the optimum are then not checked for their margin.
    #[arg(long, help_heading = "Search")]
    pub(crate) quick: bool,
    /// Hill climbs from the N best feasible coarse points.
    #[arg(long, value_name = "N", default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..), help_heading = "Search")]
    pub(crate) starts: u32,
    /// Worker threads (default: one per core; at most 4 per core).
    #[arg(long, value_name = "N", value_parser = parse_threads, help_heading = "Search")]
    pub(crate) threads: Option<usize>,
    /// Output directory (default runs/optimize-SCENARIO).
    #[arg(long, value_name = "DIR", help_heading = "Search")]
    pub(crate) out: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) accuracy: AccuracyArgs,
}

/// A mode of `--safe`: the short names, or any mode's file name (`periodic_loss_of_contact`).
pub(crate) fn parse_mode(text: &str) -> Result<Mode, String> {
    let t = text.trim();
    let m = match t {
        "continuous" | "cc" => Some(Mode::ContinuousContact),
        "plc" => Some(Mode::PeriodicLossOfContact),
        "double-jump" => Some(Mode::DoubleJump),
        "period2" => Some(Mode::Period2Alternating),
        "period-n" => Some(Mode::PeriodN),
        _ => t.replace('-', "_").parse().ok(),
    };
    match m {
        Some(Mode::Unresolved | Mode::Failed) | None => Err(format!(
            "`{t}`: expected continuous, plc, double-jump, period2, period-n or chaotic"
        )),
        Some(m) => Ok(m),
    }
}

/// A value of `--require-meaningful`: its name in tables (`cmv`, `rmv`, `k_b`, `omega`).
pub(crate) fn parse_quantity(text: &str) -> Result<Quantity, String> {
    let t = text.trim().to_ascii_lowercase().replace('-', "_");
    t.parse()
        .map_err(|_| format!("`{text}`: expected cmv, rmv, k_b or omega"))
}

/// The lattice of one axis from its range and step flag.
fn lattice(
    flag: &str,
    range: &RangeSpec,
    step_flag: &str,
    step: Option<f64>,
    default_step: f64,
) -> anyhow::Result<LatticeAxis> {
    let (lo, hi, step) = match range {
        RangeSpec::Linear { start, end, res } => {
            let s = match (res, step) {
                (Some(Resolution::Step(_)), Some(_)) => {
                    bail!("{flag}: the step is given twice (in the range and with {step_flag})")
                }
                (Some(Resolution::Step(s)), None) => *s,
                (Some(Resolution::Count(_)), _) => bail!(
                    "{flag}: expected START..END or START..END:STEP (the optimiser works on a \
                     lattice of steps, not a count), e.g. 30..60:0.5"
                ),
                (None, s) => s.unwrap_or(default_step),
            };
            (*start, *end, s)
        }
        RangeSpec::List(v) if v.len() == 1 => (v[0], v[0], step.unwrap_or(default_step)),
        _ => bail!(
            "{flag}: expected a range START..END within which to choose (e.g. 30..60), not a \
             list or log spacing"
        ),
    };
    if step.is_nan() || step <= 0.0 {
        bail!("{step_flag} {step}: expected a step above 0");
    }
    let ax = LatticeAxis::new(lo, hi, step);
    if (hi - lo) / step + 1.0 > MAX_VALUES as f64 {
        bail!("{flag}: more than {MAX_VALUES} lattice values; give a larger {step_flag}");
    }
    Ok(ax)
}

/// The spec from the arguments (scenario, limits, goal, search settings).
pub(crate) fn spec_from_args(args: &OptimizeArgs) -> anyhow::Result<(Scenario, OptimizeSpec)> {
    let scenario = args.scenario.resolve(&PointArgs::NONE)?;
    let freq = lattice("--freq", &args.freq, "--freq-step", args.freq_step, 0.5)?;
    let load = lattice("--m-a", &args.m_a, "--m-a-step", args.m_a_step, 50.0)?;
    if freq.lo <= 0.0 {
        bail!("--freq {}: expected frequencies above 0 Hz", freq.lo);
    }
    if load.lo < 0.0 {
        bail!("--m-a {}: expected loads of at least 0 kg", load.lo);
    }
    if args.margin_hz.is_nan() || args.margin_hz < 0.0 {
        bail!("--margin-hz {}: expected 0 or more", args.margin_hz);
    }
    if let Some(p) = args.max_power_kw {
        if p.is_nan() || p <= 0.0 {
            bail!("--max-power-kw {p}: expected a power above 0 kW");
        }
    }
    let mut spec = OptimizeSpec::new(scenario.params, freq, load);
    spec.criterion = args.criterion.into();
    spec.safe_modes = args.safe.clone();
    spec.margin_hz = args.margin_hz;
    spec.max_power_w = args.max_power_kw.map(|kw| kw * 1e3);
    spec.coarse_every = args.coarse as usize;
    spec.starts = args.starts as usize;
    spec.coarse_margins = !args.quick;
    if let Some(q) = args.require_meaningful {
        if !spec.safe_modes.iter().any(|&m| meaningful_in(q, m)) {
            crate::usage_bail!(
                "--require-meaningful {}: the value is meaningful in none of the --safe modes \
                 (expected --safe to hold a mode where it is: {}; see docs/ccc.md)",
                q,
                meaningful_modes(q)
            );
        }
        spec.require_meaningful = Some(q);
    }
    spec.tol = args.accuracy.tol.tolerances();
    spec.opts = args.accuracy.classify.options()?;
    Ok((scenario, spec))
}

/// The modes of `--safe` in which `q` is meaningful, in its words.
fn meaningful_modes(q: Quantity) -> String {
    [
        ("continuous", Mode::ContinuousContact),
        ("plc", Mode::PeriodicLossOfContact),
        ("double-jump", Mode::DoubleJump),
        ("period2", Mode::Period2Alternating),
        ("period-n", Mode::PeriodN),
    ]
    .iter()
    .filter(|(_, m)| meaningful_in(q, *m))
    .map(|(n, _)| *n)
    .collect::<Vec<_>>()
    .join(", ")
}

fn boundary_json(b: &BoundaryDistance) -> Value {
    json!({
        "distance_hz": b.distance_hz.map(Float),
        "bracket_hz": Float(b.bracket_hz),
        "searched_hz": Float(b.searched_hz),
        "mode_beyond": b.beyond.map(|m| m.name()),
    })
}

fn candidate_json(c: &Candidate) -> Value {
    let k = &c.class;
    let mut v = json!({
        "freq_hz": Float(c.freq_hz),
        "m_a_kg": Float(c.load_kg),
        "mode": k.mode.name(),
        "period": k.period,
        "touchdowns": k.touchdowns,
        "peak_force_kn": Float(k.peak_force_n / 1e3),
        "settlement_rate_mm_s": Float(k.settlement_rate_m_s * 1e3),
        "soil_power_kw": Float(k.soil_power_w / 1e3),
        "drive_power_kw": Float(k.exciter_power_w / 1e3),
        "contact_fraction": Float(k.contact_fraction),
        "periods_run": k.periods_run,
    });
    if let Some(b) = &c.boundaries {
        v["mode_boundary_below"] = boundary_json(&b.below);
        v["mode_boundary_above"] = boundary_json(&b.above);
    }
    v
}

/// The document of `optimum.json`.
pub(crate) fn optimum_json(
    scenario: &str,
    spec: &OptimizeSpec,
    r: &OptimizeResult,
    wall_time_s: f64,
    threads: usize,
) -> Value {
    json!({
        "tool": "compactor",
        "tool_version": env!("CARGO_PKG_VERSION"),
        "scenario": scenario,
        "criterion": spec.criterion.to_string(),
        "limits": {
            "freq_hz": spec.freq_hz,
            "m_a_kg": spec.load_kg,
            "max_drive_power_kw": spec.max_power_w.map(|w| Float(w / 1e3)),
        },
        "safe_modes": spec.safe_modes.iter().map(|m| m.name()).collect::<Vec<_>>(),
        "margin_hz": Float(spec.margin_hz),
        "require_meaningful": spec.require_meaningful.map(|q| q.to_string()),
        "optimum": r.best.as_ref().map(candidate_json),
        "next_best": r.next.iter().map(candidate_json).collect::<Vec<_>>(),
        "evaluations": r.evaluations,
        "lattice_cells": r.lattice_cells,
        "coarse_cells": r.coarse_cells,
        "evaluated_share": Float(r.evaluations as f64 / r.lattice_cells.max(1) as f64),
        "run": { "wall_time_s": Float(wall_time_s), "threads": threads },
    })
}

/// The bytes of `evaluated.csv`: one row per classified point, by load then frequency.
pub(crate) fn evaluated_csv(spec: &OptimizeSpec, r: &OptimizeResult) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "freq_hz",
        "m_a_kg",
        "coarse",
        "verdict",
        "criterion",
        "mode",
        "period",
        "touchdowns",
        "peak_force_n",
        "settlement_rate_m_s",
        "soil_power_w",
        "exciter_power_w",
        "contact_fraction",
        "periods_run",
        "error",
    ])?;
    let opt = |v: Option<u32>| v.map(|x| x.to_string()).unwrap_or_default();
    for e in &r.evaluated {
        let c = &e.class;
        w.write_record([
            csv_float(e.freq_hz),
            csv_float(e.load_kg),
            e.coarse.to_string(),
            e.verdict.to_string(),
            csv_float(spec.criterion.value(c)),
            c.mode.to_string(),
            opt(c.period),
            opt(c.touchdowns),
            csv_float(c.peak_force_n),
            csv_float(c.settlement_rate_m_s),
            csv_float(c.soil_power_w),
            csv_float(c.exciter_power_w),
            csv_float(c.contact_fraction),
            c.periods_run.to_string(),
            c.error.clone().unwrap_or_default(),
        ])?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}

fn boundary_words(b: &BoundaryDistance, side: &str) -> String {
    match (b.distance_hz, b.beyond) {
        (Some(d), Some(m)) => format!("{} Hz {side} (to {})", num(round2(d)), m.label()),
        _ => format!("none within {} Hz {side}", num(round2(b.searched_hz))),
    }
}

fn round2(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

fn point_words(spec: &OptimizeSpec, c: &Candidate) -> String {
    let (v, label) = criterion_display(spec.criterion, c.value);
    format!(
        "f = {} Hz, m_a = {} kg: {} {} {}, drive power {} kW, {}",
        num(c.freq_hz),
        num(c.load_kg),
        label.split(" [").next().unwrap_or(label),
        num(round3(v)),
        label.split('[').nth(1).unwrap_or("").trim_end_matches(']'),
        num(round3(c.class.exciter_power_w / 1e3)),
        c.class.mode.label()
    )
}

fn round3(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let p = 10f64.powi(2 - v.abs().log10().floor() as i32);
    (v * p).round() / p
}

/// Runs `compactor optimize`.
pub(crate) fn run(args: &OptimizeArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let start = Instant::now();
    let (scenario, spec) = spec_from_args(args)?;
    let name = scenario.name.clone();
    let replaced = ["exciter.freq_hz", "load.added_mass_kg"];
    args.scenario
        .announce(ctx, &PointArgs::NONE, &scenario, &replaced);
    // The lattice, as a map's axis values are checked.
    for (flag, p, axis) in [
        ("--freq", AxisParam::FreqHz, &spec.freq_hz),
        ("--m-a", AxisParam::AddedMassKg, &spec.load_kg),
    ] {
        let goes_on = "the search covers the range as given";
        if let Some(hint) = axis_unit_hint(&spec.base, &p, &axis.values(), flag, goes_on) {
            ctx.warn(hint);
        }
    }
    let out_path = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("runs/optimize-{}", path_component(&name))));
    // No file of the search may replace the scenario file.
    let out_dir =
        Inputs::new()
            .scenario(args.scenario.spec())
            .check_dir("--out", &out_path, |n| {
                matches!(
                    n,
                    "evaluated.csv" | "optimize.png" | "optimize.svg" | "optimum.json"
                )
            })?;
    // Created first, so a bad --out fails before the search; the files are staged.
    let set = OutputSet::begin_checked(&out_dir)?;
    let pool = worker_pool(args.threads)?;
    let threads = pool.current_num_threads();
    let running = crate::progress::spinner(
        "classifying the coarse pass, the hill climbs and the margins",
        ctx.global().quiet,
    );
    let r = pool.install(|| optimize(&spec));
    running.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();

    let mut files = vec![export::file("evaluated.csv", evaluated_csv(&spec, &r)?)];
    let figure = optimize_figure(&name, &spec, &r).rendered("optimize");
    files.extend(figure.context("drawing optimize.png")?);
    let json = optimum_json(&name, &spec, &r, wall, threads);
    files.push(export::json("optimum.json", &json)?);
    set.dir().write_files(&files)?;
    let out = set.path().to_path_buf();
    set.commit()?;

    let share = 100.0 * r.evaluations as f64 / r.lattice_cells.max(1) as f64;
    let Some(best) = &r.best else {
        bail!(
            "no feasible operating point among {} classified points (wrote {} anyway): relax \
             --safe, --margin-hz or --max-power-kw, or widen --freq / --m-a",
            r.evaluations,
            out.display()
        );
    };
    writeln!(ctx.out, "optimum: {}", point_words(&spec, best))?;
    let k = &best.class;
    writeln!(
        ctx.out,
        "  peak F_b {} kN, soil power {} kW, settlement {} mm/s, period {}",
        num(round3(k.peak_force_n / 1e3)),
        num(round3(k.soil_power_w / 1e3)),
        num(round3(k.settlement_rate_m_s * 1e3)),
        k.period
            .map(|p| p.to_string())
            .unwrap_or_else(|| "-".into())
    )?;
    if let Some(b) = &best.boundaries {
        writeln!(
            ctx.out,
            "  nearest mode change: {}; {}",
            boundary_words(&b.below, "below"),
            boundary_words(&b.above, "above")
        )?;
    }
    for (i, n) in r.next.iter().enumerate() {
        writeln!(ctx.out, "next best #{}: {}", i + 2, point_words(&spec, n))?;
    }
    writeln!(
        ctx.out,
        "classified {} ({} coarse) for a lattice of {} ({share:.1} %) in {wall:.1} s on {}",
        crate::numfmt::plural(r.evaluations, "point"),
        r.coarse_cells,
        crate::numfmt::plural(r.lattice_cells, "cell"),
        crate::numfmt::plural(threads, "thread")
    )?;
    let unresolved = r
        .evaluated
        .iter()
        .filter(|e| matches!(e.class.mode, Mode::Unresolved | Mode::Failed))
        .count();
    if unresolved > 0 {
        ctx.note(format!(
            "{unresolved} points unresolved or failed (counted as unsafe; see evaluated.csv)"
        ));
    }
    ctx.note(format!(
        "wrote optimum.json, evaluated.csv, optimize.png/.svg in {}",
        out.display()
    ));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn safe_modes_parse_by_short_and_file_name() {
        assert_eq!(parse_mode("plc"), Ok(Mode::PeriodicLossOfContact));
        assert_eq!(parse_mode("continuous"), Ok(Mode::ContinuousContact));
        assert_eq!(parse_mode("double_jump"), Ok(Mode::DoubleJump));
        assert_eq!(parse_mode("period-n"), Ok(Mode::PeriodN));
        assert!(parse_mode("unresolved").unwrap_err().contains("plc"));
        assert!(parse_mode("fast").unwrap_err().contains("`fast`"));
    }

    #[test]
    fn lattice_takes_a_step_once_and_names_the_flag() {
        let r: RangeSpec = "30..60".parse().unwrap();
        let a = lattice("--freq", &r, "--freq-step", None, 0.5).unwrap();
        assert_eq!((a.lo, a.hi, a.step, a.len()), (30.0, 60.0, 0.5, 61));
        let r: RangeSpec = "30..60:2".parse().unwrap();
        assert_eq!(
            lattice("--freq", &r, "--freq-step", None, 0.5)
                .unwrap()
                .step,
            2.0
        );
        let e = lattice("--freq", &r, "--freq-step", Some(1.0), 0.5).unwrap_err();
        assert!(e.to_string().contains("given twice"), "{e}");
        let r: RangeSpec = "30..60/7".parse().unwrap();
        let e = lattice("--freq", &r, "--freq-step", None, 0.5).unwrap_err();
        assert!(e.to_string().starts_with("--freq: "), "{e}");
        let r: RangeSpec = "35,40".parse().unwrap();
        let e = lattice("--m-a", &r, "--m-a-step", None, 50.0).unwrap_err();
        assert!(e.to_string().contains("not a list"), "{e}");
        let r: RangeSpec = "0..100".parse().unwrap();
        let e = lattice("--m-a", &r, "--m-a-step", Some(-1.0), 50.0).unwrap_err();
        assert!(e.to_string().contains("--m-a-step -1"), "{e}");
    }

    #[test]
    fn three_significant_digits() {
        assert_eq!(round3(4.5678), 4.57);
        assert_eq!(round3(12345.0), 12300.0);
        assert_eq!(round3(0.0012345), 0.00123);
    }
}
