//! `compactor map`: classify the operating mode over frequency × load × soil stiffness (and any
//! other scenario value), in parallel, journalled, resumable and shardable.
//!
//! Flags ([`MapArgs`]) -> a checked [`MapPlan`] (its cells, output and run policy) -> the run
//! ([`mapping::run`](crate::mapping::run)) or the dry run. The map domain lives in
//! [`crate::mapping`]; this file turns flags into its types.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use compactor_core::boundaries::BoundaryOptions;

use crate::accuracy_arg::AccuracyArgs;
use crate::context::Context;
use crate::journal::SweepMode;
use crate::limits::{parse_threads, worker_pool};
use crate::mapping::hints::warn_of_axes;
use crate::mapping::run::{MapOutput, MapPlan, RunPolicy};
use crate::range::{KeyRange, RangeSpec};
use crate::scenario_arg::ScenarioArgs;
use crate::shard::{parse_shard_arg, parse_shards, ShardArg};

mod axes;
#[cfg(test)]
mod tests;

/// The default step of `--freq`, Hz.
const FREQ_STEP_HZ: f64 = 0.5;
/// The default step of `--load`, kg.
const LOAD_STEP_KG: f64 = 100.0;
/// The default step of `--load-force`, N.
const FORCE_STEP_N: f64 = 1000.0;
/// The default number of values of `--soil-stiffness` and `--axis`.
const AXIS_VALUES: usize = 5;

/// Examples shown under `compactor map --help`.
pub(crate) fn after_help() -> String {
    format!(
        "\
Ranges: 30..60 (the flag's default resolution), 30..60:0.5 (step), 30..60/61 (count),
log:2.5e7..1.5e8/5 (log spacing), 250 (one value), 35,51,54 (a list).
Default resolutions: --freq step {FREQ_STEP_HZ} Hz, --load step {LOAD_STEP_KG} kg, --load-force \
step {FORCE_STEP_N} N,
--soil-stiffness and --axis {AXIS_VALUES} values.

Examples:
  compactor map --scenario frame1 --freq 30..60
  compactor map --scenario frame1 --freq 20..70:0.5 --load 0..3000:100 --soil-stiffness 2.5e7..1.5e8/5
  compactor map --scenario cone-example --freq 30..60 --axis soil.cone.shear_modulus_pa=1e7..4e7/4
  compactor map --scenario frame1 --freq 40..60 --load 0..1000 --sweep both
  compactor map --scenario frame1 --freq 20..70 --load 0..3000 --shard 3/8 --out big
  compactor merge big --out big          (after all 8 shards)
  compactor merge --boundaries big --out big   (the same, with the boundaries refined)
  compactor map ... --shard auto --resume --out big   (in a Slurm array; --shards N for a
                                                      Kubernetes Indexed Job or AWS Batch)
  compactor map --scenario frame1 --freq 30..60 --resume      (continue after Ctrl-C)

Writes into --out (default runs/map-SCENARIO): map.csv (one row per cell), map.json,
map.html (a self-contained page: hover or tap a cell for its figures), modes[-k<i>].png/.svg and peak_force[-k<i>].png/.svg (one per soil stiffness), journal.jsonl
(--shard: shard-K-of-N.jsonl only). Exit status 3 when some cells are unresolved or failed,
or (--boundaries) a pair of cells may hold more changes than were found."
    )
}

/// The help of `--boundaries`, with the core's bounds of a pair's search.
fn boundaries_help() -> String {
    let b = BoundaryOptions::default();
    let step = crate::numfmt::num(2.0 * b.tol);
    format!(
        "Find every mode change between neighbouring cells of different modes along the \
         frequency axis, each to {step} Hz (by the continued orbit's multiplier at a period \
         doubling, fold, Neimark-Sacker or grazing point, by bisection on the label otherwise), \
         searching the stretch between the two cells at {step} Hz: writes boundaries.csv and \
         modes-boundaries.png/.svg. A pair of cells whose search stopped short ({} \
         classifications, {} changes, or labels alternating at {step} Hz) is marked `resolved` \
         false there, with a warning. Not with --sweep; not with --shard either: give it to \
         `compactor merge` when all shards are done",
        b.max_evaluations, b.max_changes
    )
}

/// Arguments of `compactor map`.
#[derive(Debug, Clone, Args)]
pub(crate) struct MapArgs {
    /// The scenario of every cell, with its overrides.
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,

    #[arg(
        long,
        help = format!("Excitation frequency f in Hz: the fastest axis, across the pictures \
                        (default step {FREQ_STEP_HZ})"),
        value_name = "RANGE",
        allow_hyphen_values = true,
        help_heading = "Axes"
    )]
    pub(crate) freq: RangeSpec,
    #[arg(
        long,
        help = format!("Static load m_a in kg, up the pictures (default step {LOAD_STEP_KG}; \
                        default: the scenario's m_a)"),
        visible_alias = "m-a",
        value_name = "RANGE",
        allow_hyphen_values = true,
        help_heading = "Axes"
    )]
    pub(crate) load: Option<RangeSpec>,
    #[arg(
        long,
        help = format!("Static load as a hold-down force m_a g in N, instead of --load \
                        (default step {FORCE_STEP_N})"),
        value_name = "RANGE",
        allow_hyphen_values = true,
        conflicts_with = "load",
        help_heading = "Axes"
    )]
    pub(crate) load_force: Option<RangeSpec>,
    #[arg(
        long,
        help = format!("Soil stiffness k_e in N/m, one picture per value (default \
                        {AXIS_VALUES} values); k_p keeps the scenario's k_p/k_e and c_e follows \
                        the cone model's c_e ∝ √k_e"),
        value_name = "RANGE",
        allow_hyphen_values = true,
        help_heading = "Axes"
    )]
    pub(crate) soil_stiffness: Option<RangeSpec>,
    /// With --soil-stiffness: vary k_e alone (k_p and c_e as in the scenario).
    #[arg(long, requires = "soil_stiffness", help_heading = "Axes")]
    pub(crate) soil_stiffness_only: bool,
    #[arg(
        long = "axis",
        help = format!("Any other scenario value as an axis, KEY=RANGE (repeatable; default \
                        {AXIS_VALUES} values), e.g. `m_f=300,385,450`, or \
                        `soil.cone.shear_modulus_pa=1e7..4e7/4` in a scenario with a \
                        [soil.cone] table (cone-example)"),
        value_name = "KEY=RANGE",
        allow_hyphen_values = true,
        help_heading = "Axes"
    )]
    pub(crate) axis: Vec<KeyRange>,

    /// Continuation along frequency: each cell starts from its neighbour's end state; `both`
    /// also draws where up and down differ (hysteresis).
    #[arg(long, value_enum, default_value_t = SweepMode::None, help_heading = "Run")]
    pub(crate) sweep: SweepMode,
    /// Worker threads (default: one per core; at most 4 per core).
    #[arg(long, value_name = "N", value_parser = parse_threads, help_heading = "Run")]
    pub(crate) threads: Option<usize>,
    /// Compute only shard K of N (0-based; every N-th cell from K, whole frequency lines with
    /// --sweep) into shard-K-of-N.jsonl; join the shards with `compactor merge`. `auto` takes
    /// K (and N under Slurm) from the array index of Slurm, a Kubernetes Indexed Job or AWS
    /// Batch.
    #[arg(long = "shard", value_name = "K/N|auto", value_parser = parse_shard_arg, help_heading = "Run")]
    pub(crate) shard_arg: Option<ShardArg>,
    /// With --shard auto: the number of shards (Kubernetes `completions`, the AWS Batch array
    /// size; under Slurm the task ID is then the shard number instead of its position).
    #[arg(long, value_name = "N", value_parser = parse_shards, help_heading = "Run")]
    pub(crate) shards: Option<usize>,
    /// With --shard auto --shards N: added to the array index, e.g. -1 for a Slurm array
    /// counted from 1, or 1000 for the second array of 1000 tasks.
    #[arg(
        long,
        value_name = "M",
        requires = "shards",
        allow_hyphen_values = true,
        help_heading = "Run"
    )]
    pub(crate) shard_offset: Option<i64>,
    /// Compute nothing and write nothing: print the number of cells (per shard with --shards N
    /// or --shard) and the map's cost, from a few sampled cells classified and timed.
    #[arg(long, help_heading = "Run")]
    pub(crate) dry_run: bool,
    /// With --dry-run: cells to classify for the cost estimate.
    #[arg(long, value_name = "N", requires = "dry_run", default_value_t = crate::dry_run::DEFAULT_SAMPLE, value_parser = crate::dry_run::parse_sample, help_heading = "Run")]
    pub(crate) sample: usize,
    /// Continue an interrupted map from its journal (only unfinished cells are computed).
    #[arg(long, help_heading = "Run")]
    pub(crate) resume: bool,
    /// Output directory (default runs/map-SCENARIO).
    #[arg(long, value_name = "DIR", help_heading = "Run")]
    pub(crate) out: Option<PathBuf>,
    /// Where map.csv goes instead of --out: `-` for stdout (only the table goes there; notes
    /// stay on stderr), or a path; the other files still go into --out. Never the scenario or
    /// the map's journal: refused (exit status 2).
    #[arg(long, value_name = "PATH|-", help_heading = "Run")]
    pub(crate) csv: Option<crate::output::Target>,

    #[command(flatten)]
    pub(crate) accuracy: AccuracyArgs,
    #[arg(long, help = boundaries_help())]
    pub(crate) boundaries: bool,
}

/// The shard this run computes, (K, N): `--shard K/N`, or for `--shard auto` the batch
/// engine's array index in `env` ([`crate::shard::resolve`]), said on stderr; with `--shards N
/// --dry-run` alone, (0, N) (the dry run describes N shards, the cell limit applies to each).
fn resolve_shard(
    args: &MapArgs,
    ctx: &mut Context,
    env: &dyn Fn(&str) -> Option<String>,
) -> anyhow::Result<Option<(usize, usize)>> {
    let Some(arg) = &args.shard_arg else {
        if args.shards.is_some() && !args.dry_run {
            crate::usage_bail!(
                "--shards N goes with --shard auto (the number of shards of the array) or \
                 --dry-run (to see how the cells fall into N shards); for one shard give --shard \
                 K/N"
            );
        }
        return Ok(args.shards.map(|n| (0, n)));
    };
    let s = crate::shard::resolve(arg, args.shards, args.shard_offset, env)?;
    if !s.source.is_empty() {
        ctx.info(format!("shard: {}/{} ({})", s.k, s.n, s.source));
    }
    Ok(Some((s.k, s.n)))
}

/// The plan of `compactor map ARGS`, checked, with the shard from `env`.
fn plan(
    args: &MapArgs,
    ctx: &mut Context,
    env: &dyn Fn(&str) -> Option<String>,
) -> anyhow::Result<MapPlan> {
    let shard = resolve_shard(args, ctx, env)?;
    let setup = axes::setup(args, shard)?;
    let output = MapOutput {
        dir: args.out.clone(),
        csv: args.csv.clone(),
    };
    let policy = RunPolicy {
        shard,
        resume: args.resume,
        threads: args.threads,
        boundaries: args.boundaries,
        dry_run: args.dry_run.then_some(args.sample),
    };
    MapPlan::new(setup, output, policy)
}

/// Runs `compactor map`.
pub(crate) fn run(args: &MapArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let start = Instant::now();
    let plan = plan(args, ctx, &crate::shard::process_env)?;
    warn_of_axes(
        ctx,
        &plan.setup,
        args.scenario.scenario.as_deref(),
        args.load.is_some(),
    );
    let Some(sample) = plan.policy.dry_run else {
        return crate::mapping::run::run(&plan, start, ctx);
    };
    let pool = worker_pool(plan.policy.threads)?;
    let shards = plan.policy.shard.map(|(_, n)| n);
    let text = crate::dry_run::report(&plan.setup, shards, sample, &pool);
    ctx.out.write_all(text.as_bytes())?;
    Ok(())
}
