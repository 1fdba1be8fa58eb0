//! `compactor map`: classify the operating mode over frequency × load × soil stiffness (and any
//! other scenario value), in parallel, journalled, resumable and shardable.
//!
//! Args -> [`MapSetup`] (axes, cell builder, identity) -> journal -> cells on a rayon pool ->
//! [`mapfiles::write_outputs`]. The physics is the core's ([`MapSpec::run`],
//! [`MapSpec::run_sweep`]); this file only decides which cells to run and where they go.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context as _};
use clap::Args;
use compactor_core::map::{AxisParam, MapSpec, ScenarioBuilder, Sweep};
use compactor_core::modes::ClassifyOptions;
use compactor_core::ode::Tolerances;
use compactor_core::params::HOLD_DOWN_BOUND;
use compactor_core::scenario::{bundled_with_table, resolve_key};
use compactor_core::{ModelParams, Scenario, ScenarioError};

use crate::app::Context;
use crate::inputs::Inputs;
use crate::journal::{
    self, key, scenario_values, AxisInfo, CellRecord, CellSet, MapHeader, MapIdentity,
    ScenarioInfo, SweepMode,
};
use crate::limits::{parse_threads, worker_pool, MAX_MAP_CELLS};
use crate::mapdir;
use crate::mapfiles::{self, RunInfo, Summary};
use crate::numfmt::{num, plural};
use crate::output::{path_component, OutputDir, OutputSet};
use crate::range::{KeyRange, RangeSpec, Resolution};
use crate::scenario_arg::{announce, load_scenario, spec_or_default, Overrides};

mod boundaries;

pub use boundaries::refine_boundaries;

/// Examples shown under `compactor map --help`.
pub const AFTER_HELP: &str = "\
Ranges: 30..60 (the flag's default resolution), 30..60:0.5 (step), 30..60/61 (count),
log:2.5e7..1.5e8/5 (log spacing), 250 (one value), 35,51,54 (a list).
Default resolutions: --freq step 0.5 Hz, --load step 100 kg, --load-force step 1000 N,
--soil-stiffness and --axis 5 values.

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
or (--boundaries) a pair of cells may hold more changes than were found.";

/// Arguments of `compactor map`.
#[derive(Debug, Clone, Args)]
pub struct MapArgs {
    #[arg(
        long,
        value_name = "NAME|PATH",
        help_heading = "Scenario",
        help = crate::scenario_arg::scenario_help()
    )]
    pub scenario: Option<String>,
    /// Override a scenario value for every cell, KEY=VALUE (repeatable), as in `compactor
    /// scenarios --set`.
    #[arg(long = "set", value_name = "KEY=VALUE", help_heading = "Scenario")]
    pub set: Vec<String>,

    /// Excitation frequency f in Hz: the fastest axis, across the pictures (default step 0.5).
    #[arg(
        long,
        value_name = "RANGE",
        allow_hyphen_values = true,
        help_heading = "Axes"
    )]
    pub freq: RangeSpec,
    /// Static load m_a in kg, up the pictures (default step 100; default: the scenario's m_a).
    #[arg(
        long,
        visible_alias = "m-a",
        value_name = "RANGE",
        allow_hyphen_values = true,
        help_heading = "Axes"
    )]
    pub load: Option<RangeSpec>,
    /// Static load as a hold-down force m_a g in N, instead of --load (default step 1000).
    #[arg(
        long,
        value_name = "RANGE",
        allow_hyphen_values = true,
        conflicts_with = "load",
        help_heading = "Axes"
    )]
    pub load_force: Option<RangeSpec>,
    /// Soil stiffness k_e in N/m, one picture per value (default 5 values); k_p keeps the
    /// scenario's k_p/k_e and c_e follows the cone model's c_e ∝ √k_e.
    #[arg(
        long,
        value_name = "RANGE",
        allow_hyphen_values = true,
        help_heading = "Axes"
    )]
    pub soil_stiffness: Option<RangeSpec>,
    /// With --soil-stiffness: vary k_e alone (k_p and c_e as in the scenario).
    #[arg(long, requires = "soil_stiffness", help_heading = "Axes")]
    pub soil_stiffness_only: bool,
    /// Any other scenario value as an axis, KEY=RANGE (repeatable; default 5 values), e.g.
    /// `m_f=300,385,450`, or `soil.cone.shear_modulus_pa=1e7..4e7/4` in a scenario with a
    /// [soil.cone] table (cone-example).
    #[arg(
        long = "axis",
        value_name = "KEY=RANGE",
        allow_hyphen_values = true,
        help_heading = "Axes"
    )]
    pub axis: Vec<KeyRange>,

    /// Continuation along frequency: each cell starts from its neighbour's end state; `both`
    /// also draws where up and down differ (hysteresis).
    #[arg(long, value_enum, default_value_t = SweepMode::None, help_heading = "Run")]
    pub sweep: SweepMode,
    /// Worker threads (default: one per core; at most 4 per core).
    #[arg(long, value_name = "N", value_parser = parse_threads, help_heading = "Run")]
    pub threads: Option<usize>,
    /// Compute only shard K of N (0-based; every N-th cell from K, whole frequency lines with
    /// --sweep) into shard-K-of-N.jsonl; join the shards with `compactor merge`. `auto` takes
    /// K (and N under Slurm) from the array index of Slurm, a Kubernetes Indexed Job or AWS
    /// Batch.
    #[arg(long = "shard", value_name = "K/N|auto", value_parser = parse_shard_arg, help_heading = "Run")]
    pub shard_arg: Option<ShardArg>,
    /// With --shard auto: the number of shards (Kubernetes `completions`, the AWS Batch array
    /// size; under Slurm the task ID is then the shard number instead of its position).
    #[arg(long, value_name = "N", value_parser = parse_shards, help_heading = "Run")]
    pub shards: Option<usize>,
    /// With --shard auto --shards N: added to the array index, e.g. -1 for a Slurm array
    /// counted from 1, or 1000 for the second array of 1000 tasks.
    #[arg(
        long,
        value_name = "M",
        requires = "shards",
        allow_hyphen_values = true,
        help_heading = "Run"
    )]
    pub shard_offset: Option<i64>,
    /// The shard this run computes, (K, N): `--shard K/N`, or `--shard auto` resolved from the
    /// environment ([`resolve_shard`], at the start of [`run`]); not a flag.
    #[arg(skip)]
    pub shard: Option<(usize, usize)>,
    /// Compute nothing and write nothing: print the number of cells (per shard with --shards N
    /// or --shard) and the map's cost, from a few sampled cells classified and timed.
    #[arg(long, help_heading = "Run")]
    pub dry_run: bool,
    /// With --dry-run: cells to classify for the cost estimate.
    #[arg(long, value_name = "N", requires = "dry_run", default_value_t = crate::dry_run::DEFAULT_SAMPLE, value_parser = crate::dry_run::parse_sample, help_heading = "Run")]
    pub sample: usize,
    /// Continue an interrupted map from its journal (only unfinished cells are computed).
    #[arg(long, help_heading = "Run")]
    pub resume: bool,
    /// Output directory (default runs/map-SCENARIO).
    #[arg(long, value_name = "DIR", help_heading = "Run")]
    pub out: Option<PathBuf>,
    /// Where map.csv goes instead of --out: `-` for stdout (only the table goes there; notes
    /// stay on stderr), or a path; the other files still go into --out. Never the scenario or
    /// the map's journal: refused (exit status 2).
    #[arg(long, value_name = "PATH|-", help_heading = "Run")]
    pub csv: Option<crate::output::Target>,

    /// Relative tolerance of the integrator (default 1e-8).
    #[arg(long, value_name = "TOL", value_parser = crate::scenario_arg::relative_tolerance, help_heading = "Accuracy")]
    pub rtol: Option<f64>,
    /// Most step attempts of the integrator in one exciter period (default 100000): a cell
    /// that needs more fails at once with a message, instead of running for minutes.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(100..), help_heading = "Accuracy")]
    pub max_steps_per_period: Option<u64>,
    /// Most exciter periods of the run from rest, transient included (default 2000), before a
    /// cell without a periodic orbit is decided by its Lyapunov exponent. The exponent's window
    /// (300 periods, growing to at most 20000 while inconclusive) and the orbit solver's
    /// attempts (about 600) come on top: `periods_run` in map.csv says what a cell took.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..), help_heading = "Accuracy")]
    pub max_periods: Option<u64>,
    /// Periods dropped before classification starts (default 100).
    #[arg(long, value_name = "N", help_heading = "Accuracy")]
    pub transient: Option<u64>,
    /// Largest period looked for (default 32).
    #[arg(long, value_name = "P", value_parser = clap::value_parser!(u32).range(1..=1000), help_heading = "Accuracy")]
    pub p_max: Option<u32>,
    /// Find every mode change between neighbouring cells of different modes along the
    /// frequency axis, each to 0.01 Hz (by the continued orbit's multiplier at a period
    /// doubling, fold, Neimark-Sacker or grazing point, by bisection on the label otherwise),
    /// searching the stretch between the two cells at 0.01 Hz: writes boundaries.csv and
    /// modes-boundaries.png/.svg. A pair of cells whose search stopped short (160
    /// classifications, 32 changes, or labels alternating at 0.01 Hz) is marked `resolved`
    /// false there, with a warning. Not with --sweep; not with --shard either: give it to
    /// `compactor merge` when all shards are done.
    #[arg(long)]
    pub boundaries: bool,
}

pub use crate::shard::parse_shard;
use crate::shard::{parse_shard_arg, parse_shards, ShardArg};

/// `args` with [`MapArgs::shard`] set from `--shard K/N` or, for `--shard auto`, from the
/// batch engine's array index in `env` ([`crate::shard::resolve`]); says on stderr where an
/// automatic shard came from.
pub fn resolve_shard(
    args: &MapArgs,
    ctx: &mut Context,
    env: &dyn Fn(&str) -> Option<String>,
) -> anyhow::Result<MapArgs> {
    let mut resolved = args.clone();
    if args.shard_arg.is_none() && args.shards.is_some() {
        if !args.dry_run {
            crate::usage_bail!(
                "--shards N goes with --shard auto (the number of shards of the array) or \
                 --dry-run (to see how the cells fall into N shards); for one shard give --shard \
                 K/N"
            );
        }
        // The dry run describes N shards; the cell limit applies to each.
        resolved.shard = args.shards.map(|n| (0, n));
    }
    if let Some(arg) = &args.shard_arg {
        let s = crate::shard::resolve(arg, args.shards, args.shard_offset, env)?;
        if !s.source.is_empty() {
            ctx.info(format!("shard: {}/{} ({})", s.k, s.n, s.source));
        }
        resolved.shard = Some((s.k, s.n));
    }
    Ok(resolved)
}

/// A map ready to run: its identity and its spec.
pub struct MapSetup {
    /// What the map is (the journal header).
    pub identity: MapIdentity,
    /// What the core runs: the scenario (`--set` applied) and what each axis varies, a key
    /// axis (`--axis`) set in the scenario per cell by the core.
    pub spec: MapSpec<ScenarioBuilder>,
}

fn axis(name: &str, unit: &str, label: &str, param: AxisParam, values: Vec<f64>) -> AxisInfo {
    AxisInfo {
        name: name.into(),
        unit: unit.into(),
        label: label.into(),
        param,
        values,
    }
}

/// Reads `--scenario SPEC` with the `--set` overrides `set`.
fn read_scenario(spec: &str, set: &[String]) -> anyhow::Result<Scenario> {
    let overrides = Overrides {
        set: set.to_vec(),
        ..Overrides::default()
    };
    load_scenario(spec, &overrides)
}

/// What varies along the map's axes and how each cell is classified: the part of a map that
/// [`MapSetup::from_args`] takes from the flags and [`MapSetup::from_identity`] from a journal.
struct MapPlan {
    axes: Vec<AxisInfo>,
    sweep: SweepMode,
    tol: Tolerances,
    opts: ClassifyOptions,
}

impl MapSetup {
    /// Reads the scenario and builds axes, builder and identity from the arguments.
    pub fn from_args(args: &MapArgs) -> anyhow::Result<Self> {
        let spec_arg = spec_or_default(args.scenario.as_deref());
        let scenario = read_scenario(spec_arg, &args.set)?;
        let base = &scenario.params;

        let mut axes = vec![axis(
            "freq_hz",
            "Hz",
            "f [Hz]",
            AxisParam::FreqHz,
            args.freq.values("--freq", Resolution::Step(0.5))?,
        )];
        if let Some(r) = &args.load_force {
            let v = r.values("--load-force", Resolution::Step(1000.0))?;
            let p = AxisParam::HoldDownForceN;
            axes.push(axis("hold_down_n", "N", "m_a g [N]", p, v));
        } else {
            let v = match &args.load {
                Some(r) => r.values("--load", Resolution::Step(100.0))?,
                None => vec![base.load.added_mass_kg],
            };
            axes.push(axis("m_a_kg", "kg", "m_a [kg]", AxisParam::AddedMassKg, v));
        }
        if let Some(r) = &args.soil_stiffness {
            let v = r.values("--soil-stiffness", Resolution::Count(5))?;
            let p = if args.soil_stiffness_only {
                AxisParam::SoilStiffnessOnly
            } else {
                AxisParam::SoilStiffness
            };
            axes.push(axis("k_e_n_per_m", "N/m", "k_e [N/m]", p, v));
        }
        for kr in &args.axis {
            let values = kr
                .range
                .values(&format!("--axis {}", kr.key), Resolution::Count(5))?;
            check_extra_axis(&kr.key, &values, &scenario)?;
            if axes.iter().any(|a| a.name == kr.key) {
                bail!("--axis {}: this axis is given twice", kr.key);
            }
            let p = AxisParam::Key {
                key: kr.key.clone(),
                unit: String::new(),
            };
            axes.push(axis(&kr.key, "", &kr.key, p, values));
        }

        check_cell_count(&axes, args)?;

        let tol = Tolerances {
            rtol: args.rtol.unwrap_or(Tolerances::default().rtol),
            max_steps_per_period: args
                .max_steps_per_period
                .unwrap_or(Tolerances::default().max_steps_per_period),
            ..Tolerances::default()
        };
        let d = ClassifyOptions::default();
        let opts = ClassifyOptions {
            max_periods: args.max_periods.unwrap_or(d.max_periods),
            transient_periods: args.transient.unwrap_or(d.transient_periods),
            p_max: args.p_max.map(|p| p as usize).unwrap_or(d.p_max),
            ..d
        };
        check_periods(&opts, args.max_periods.is_some(), args.transient.is_some())?;
        check_standard_values(base, &axes, args)?;
        let plan = MapPlan {
            axes,
            sweep: args.sweep,
            tol,
            opts,
        };
        Self::assemble(spec_arg, &args.set, scenario, plan)
    }

    /// The map a journal's header describes, rebuilt to compute more of it (`compactor merge
    /// --boundaries` refines the boundaries of merged shards with the very spec `compactor
    /// map` used): the scenario is read again as the shards' `--scenario` named it (a path
    /// relative to where `compactor map` ran), and the rebuilt identity must mean the map of
    /// `id` (the tool version aside), so a scenario whose values changed since (a comment is no
    /// change), or a header this version cannot rebuild, is refused with what differs.
    pub fn from_identity(id: &MapIdentity) -> anyhow::Result<Self> {
        let sc = &id.scenario;
        let scenario = read_scenario(&sc.spec, &sc.overrides).with_context(|| {
            format!(
                "the map's scenario `{}` (the shards' --scenario, read again to refine the \
                 boundaries; a path is relative to where `compactor map` ran)",
                sc.spec
            )
        })?;
        let values = scenario_values(&scenario);
        if values != sc.values {
            let mut now = id.clone();
            now.scenario.values = values;
            bail!(
                "the map's scenario is not the shards' any more ({}): the boundaries would not \
                 be those of the shards' cells; restore the file, or compute the map again",
                id.differences(&now).join("; ")
            );
        }
        // The settings as the journal holds them, typed: checked as a flag's value would be.
        id.tolerances
            .validate()
            .map_err(|e| anyhow::anyhow!("the map's tolerances: {e}"))?;
        id.classify
            .validate()
            .map_err(|e| anyhow::anyhow!("the map's classification options: {e}"))?;
        let plan = MapPlan {
            axes: id.axes.clone(),
            sweep: id.sweep,
            tol: id.tolerances,
            opts: id.classify,
        };
        let mut setup = Self::assemble(&sc.spec, &sc.overrides, scenario, plan)?;
        setup.identity.tool_version.clone_from(&id.tool_version);
        if setup.identity.fingerprint() != id.fingerprint() {
            let what = id.differences(&setup.identity);
            bail!(
                "this compactor cannot rebuild the map of the shards ({}): compute the boundaries \
                 with the version that computed the cells",
                if what.is_empty() {
                    "fingerprints differ".to_string()
                } else {
                    what.join("; ")
                }
            );
        }
        Ok(setup)
    }

    /// The identity and spec of `plan` on `scenario` (`--scenario spec`, `--set` overrides
    /// `set` applied).
    fn assemble(
        spec_arg: &str,
        set: &[String],
        scenario: Scenario,
        plan: MapPlan,
    ) -> anyhow::Result<Self> {
        let values = scenario_values(&scenario);
        let MapPlan {
            axes,
            sweep,
            tol,
            opts,
        } = plan;
        let identity = MapIdentity {
            tool_version: env!("CARGO_PKG_VERSION").into(),
            scenario: ScenarioInfo {
                name: scenario.name.clone(),
                spec: spec_arg.to_string(),
                description: scenario.description.clone(),
                source: scenario.source.clone(),
                overrides: set.to_vec(),
                values,
            },
            axes: axes.clone(),
            sweep,
            tolerances: tol,
            classify: opts,
        };
        let spec = MapSpec {
            axes: axes
                .iter()
                .map(|a| compactor_core::map::Axis {
                    name: a.name.clone(),
                    unit: a.unit.clone(),
                    values: a.values.clone(),
                })
                .collect(),
            builder: ScenarioBuilder {
                params: axes.iter().map(|a| a.param.clone()).collect(),
                scenario,
            },
            tol,
            opts,
        };
        Ok(Self { identity, spec })
    }
}

/// Refuses a map whose run (or shard) would hold more than [`MAX_MAP_CELLS`] cells, before
/// any cell, journal entry or index list is allocated; the message points to `--shard`.
fn check_cell_count(axes: &[AxisInfo], args: &MapArgs) -> anyhow::Result<()> {
    // In f64: a product of several 100 000-value axes overflows usize.
    let per_dir: f64 = axes.iter().map(|a| a.values.len() as f64).product();
    let dirs = args.sweep.directions().len() as f64;
    let total = per_dir * dirs;
    let (shard, n) = match args.shard {
        Some((_, n)) => {
            // With --sweep, shards are whole frequency lines.
            let nf = axes[0].values.len() as f64;
            let lines = if args.sweep == SweepMode::None {
                per_dir
            } else {
                per_dir / nf
            };
            let per_line = if args.sweep == SweepMode::None {
                1.0
            } else {
                nf
            };
            ((lines / n as f64).ceil() * per_line * dirs, n)
        }
        None => (total, 1),
    };
    // Beyond this even the cell indices of a shard's header overflow; no split helps.
    const MAX_TOTAL: f64 = 1e15;
    if shard <= MAX_MAP_CELLS as f64 && total <= MAX_TOTAL {
        return Ok(());
    }
    let sizes = axes
        .iter()
        .map(|a| a.values.len().to_string())
        .collect::<Vec<_>>()
        .join(" x ");
    let sweeps = if dirs > 1.0 { " x 2 sweeps" } else { "" };
    if total > MAX_TOTAL {
        bail!(
            "the map has {total:.0} cells ({sizes}{sweeps}), more than the {MAX_TOTAL:e} any \
             set of shards can compute; choose coarser axes"
        );
    }
    let need = (total / MAX_MAP_CELLS as f64).ceil();
    let what = if n > 1 {
        format!("its shard 1 of {n} has {shard:.0} cells")
    } else {
        format!("{total:.0} cells")
    };
    bail!(
        "the map has {total:.0} cells ({sizes}{sweeps}): {what}, more than the {MAX_MAP_CELLS} \
         one run may hold in memory; split it with --shard K/N for N >= {need:.0} (each shard \
         holds only its own cells; `compactor merge` joins at most {MAX_MAP_CELLS} cells into \
         one map.csv), or choose coarser axes"
    )
}

/// Refuses `--max-periods` not above `--transient`: a cell would have no period left to be
/// classified in (every cell came out `chaotic` with infinite forces, exit status 0).
fn check_periods(
    opts: &ClassifyOptions,
    max_given: bool,
    transient_given: bool,
) -> anyhow::Result<()> {
    if opts.max_periods > opts.transient_periods {
        return Ok(());
    }
    let given = |yes: bool| if yes { "" } else { " (the default)" };
    crate::usage_bail!(
        "--max-periods {}{} is not above --transient {}{}: a cell needs periods after its \
         transient to be classified; give a --max-periods above {} or a smaller --transient",
        opts.max_periods,
        given(max_given),
        opts.transient_periods,
        given(transient_given),
        opts.transient_periods
    )
}

/// Refuses a value of a standard axis that gives no valid model (a negative frequency, say),
/// naming its flag, before any cell runs: each value applied alone to the scenario.
fn check_standard_values(
    base: &ModelParams,
    axes: &[AxisInfo],
    args: &MapArgs,
) -> anyhow::Result<()> {
    for axis in axes.iter().filter(|a| a.param.key().is_none()) {
        let p = &axis.param;
        let flag = axis_flag(p, args);
        for &v in &axis.values {
            let mut model = *base;
            p.apply(base, &mut model, v);
            if let Err(e) = model.validate() {
                crate::usage_bail!("{flag} {v}: {e}");
            }
        }
    }
    Ok(())
}

/// The first of `values` for which `hint_at` finds a suspect value, what it found, and
/// ` (and N more values of the axis)` for the others it finds (nothing for none).
fn first_suspect<T>(
    values: &[f64],
    mut hint_at: impl FnMut(f64) -> Option<T>,
) -> Option<(f64, T, String)> {
    let mut first = None;
    let mut count = 0usize;
    for &v in values {
        if let Some(found) = hint_at(v) {
            count += 1;
            first.get_or_insert((v, found));
        }
    }
    let (v, found) = first?;
    let more = match count - 1 {
        0 => String::new(),
        1 => " (and 1 more value of the axis)".to_string(),
        n => format!(" (and {n} more values of the axis)"),
    };
    Some((v, found, more))
}

/// The warnings for the values of the `--axis` scenario keys that make a value look like a
/// unit slip ([`Scenario::suspect_units`]) where the scenario alone does not: one per axis, at
/// its first such value, with the count of the others.
fn extra_axis_hints(spec: &MapSpec<ScenarioBuilder>) -> Vec<String> {
    let b = &spec.builder;
    let mut hints = Vec::new();
    for (i, (p, axis)) in b.params.iter().zip(&spec.axes).enumerate() {
        let Some(key) = p.key() else { continue };
        // Every value was set when the map was set up; one that fails here fails its cells.
        if let Some((v, h, more)) = first_suspect(&axis.values, |v| b.suspect_unit(i, v)) {
            hints.push(format!(
                "--axis {key}={}: {h}{more}; the map is computed with the values as given",
                num(v)
            ));
        }
    }
    hints
}

/// The flag that gave a standard axis.
fn axis_flag(p: &AxisParam, args: &MapArgs) -> &'static str {
    match p {
        AxisParam::FreqHz => "--freq",
        AxisParam::AddedMassKg if args.load.is_some() => "--load",
        AxisParam::AddedMassKg => "--m-a",
        AxisParam::HoldDownForceN => "--load-force",
        _ => "--soil-stiffness",
    }
}

/// The warning for the values of one standard axis that look like a unit slip
/// ([`ModelParams::suspect_units`]) on the keys the axis sets: at its first such value, with
/// the count of the others; `goes_on` ends it (what the command does with them). Also used by
/// `bifurcation` (its frequencies) and `optimize` (its lattice).
pub(crate) fn axis_unit_hint(
    base: &ModelParams,
    p: &AxisParam,
    values: &[f64],
    flag: &str,
    goes_on: &str,
) -> Option<String> {
    let (v, h, more) = first_suspect(values, |v| p.suspect_unit(base, v))?;
    let what = if matches!(p, AxisParam::HoldDownForceN) {
        // The user gave a force: the mass's advice (grams, or newtons given as kilograms)
        // does not fit; the bound does.
        format!(
            "a hold-down force of {} N is m_a = {} kg: expected {HOLD_DOWN_BOUND}",
            num(v),
            num(h.value.round())
        )
    } else {
        h.to_string()
    };
    Some(format!("{flag} {}: {what}{more}; {goes_on}", num(v)))
}

/// Refuses an `--axis` key that the scenario does not have, or that another flag covers.
fn check_extra_axis(key: &str, values: &[f64], scenario: &Scenario) -> anyhow::Result<()> {
    // The key as the override will resolve it: `load.m_a` is `load.added_mass_kg` as much as
    // `m_a` is (a map with `--axis load.m_a=0,1000` once said so in its columns while `--load`'s
    // default set every cell's mass).
    let full = resolve_key(key);
    let covered = [
        ("exciter.freq_hz", "--freq"),
        ("load.added_mass_kg", "--load"),
        ("soil.stiffness_n_per_m", "--soil-stiffness"),
    ];
    if let Some((_, flag)) = covered.iter().find(|(k, _)| *k == full) {
        bail!("--axis {key}: use {flag} for this axis");
    }
    let with = |v: f64| scenario.with([(key, v)]);
    let (first, last) = (values[0], values[values.len() - 1]);
    if let (Ok(a), Ok(b)) = (with(first), with(last)) {
        if first != last && a.params == b.params {
            bail!(
                "--axis {key}: {first} and {last} give the same model, so `{key}` is not a \
                 scenario value the model reads (check the spelling; `compactor scenarios \
                 --verbose --scenario {}` lists the values)",
                a.name
            );
        }
    }
    match with(first) {
        Err(
            e @ (ScenarioError::Override { .. }
            | ScenarioError::Parse { .. }
            | ScenarioError::Soil { .. }),
        ) => {
            // A key under a table the scenario lacks (`soil.cone.*` in a scenario whose soil
            // is given by k_e and c_e) cannot be fixed by spelling: say which table is missing
            // and which scenarios have it, not "give a dotted key" (the key given was one).
            if let Some(table) = scenario.missing_table(key) {
                let have = bundled_with_table(&table);
                let elsewhere = match have.first() {
                    Some(s) => format!(
                        "; the keys of [{table}] need a scenario with that table, such as \
                         --scenario {s}"
                    ),
                    None => String::new(),
                };
                let direct = if table == "soil.cone" {
                    " (its soil is given by k_e and c_e: vary those with --soil-stiffness or \
                     --axis c_e=...)"
                } else {
                    ""
                };
                bail!(
                    "--axis {key}: scenario `{}` has no [{table}] table{direct}, so `{key}` is \
                     not one of its values{elsewhere}",
                    scenario.origin()
                );
            }
            Err(anyhow::Error::new(e).context(format!(
                "--axis {key}: not a scenario value that can vary (give a dotted scenario key \
                 such as `machine.buffer_stiffness_n_per_m` or a paper symbol such as `m_f`, \
                 `k_p`, `e`; `compactor scenarios --verbose` lists the values)"
            )))
        }
        _ => Ok(()),
    }
}

/// Runs `compactor map`.
pub fn run(args: &MapArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let start = Instant::now();
    let args = &resolve_shard(args, ctx, &crate::shard::process_env)?;
    if args.csv.is_some() && args.shard.is_some() && !args.dry_run {
        crate::usage_bail!(
            "--csv with --shard: a shard writes only its journal, no map.csv; the table comes \
             from `compactor merge` when all shards are done"
        );
    }
    let setup = MapSetup::from_args(args)?;
    let id = &setup.identity;
    if args.boundaries && id.sweep != SweepMode::None {
        crate::usage_bail!(
            "--boundaries needs the whole map without sweeps: run it without --sweep (the \
             boundaries of a sweep are its jumps; see the hysteresis picture)"
        );
    }
    if args.boundaries && args.shard.is_some() {
        crate::usage_bail!(
            "--boundaries needs the whole map, and a shard holds only every N-th cell, not the \
             neighbours a boundary lies between: compute the shards without --boundaries, then \
             refine the boundaries of the whole map when all shards are done with `compactor \
             merge --boundaries DIR --out DIR`"
        );
    }
    if let (Some((k, n)), false) = (args.shard, args.dry_run) {
        let nf = id.axes[0].values.len();
        if id.sweep == SweepMode::None {
            crate::shard::check_count(k, n, id.num_cells(), ("cell", "cells"))?;
        } else {
            let many = "frequency lines (with --sweep a shard is whole lines)";
            crate::shard::check_count(k, n, id.num_cells() / nf, ("frequency line", many))?;
        }
    }
    let builder = &setup.spec.builder;
    let scenario = &builder.scenario;
    let replaced: Vec<&str> = builder
        .params
        .iter()
        .filter(|p| p.key().is_none())
        .flat_map(AxisParam::fields)
        .collect();
    announce(
        ctx,
        args.scenario.as_deref(),
        scenario,
        &id.scenario.overrides,
        &replaced,
    );
    for (axis, p) in id.axes.iter().zip(&builder.params) {
        if p.key().is_some() {
            continue;
        }
        let goes_on = "the map is computed with the values as given";
        let flag = axis_flag(p, args);
        if let Some(hint) = axis_unit_hint(&scenario.params, p, &axis.values, flag, goes_on) {
            ctx.warn(hint);
        }
    }
    for hint in extra_axis_hints(&setup.spec) {
        ctx.warn(hint);
    }
    if args.dry_run {
        let pool = worker_pool(args.threads)?;
        let shards = args.shard.map(|(_, n)| n);
        let text = crate::dry_run::report(&setup, shards, args.sample, &pool);
        ctx.out.write_all(text.as_bytes())?;
        return Ok(());
    }
    let out_path = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!("runs/map-{}", path_component(&id.scenario.name)))
    });
    let journal_name = match args.shard {
        Some((k, n)) => format!("shard-{k}-of-{n}.jsonl"),
        None => mapdir::JOURNAL.into(),
    };
    // No output may replace the scenario file or the map's journal (which --resume reads).
    let journal_path = out_path.join(&journal_name);
    let inputs = Inputs::new()
        .scenario(spec_or_default(args.scenario.as_deref()))
        .kept(
            "the journal this map keeps for --resume",
            journal_path.display(),
            &journal_path,
        );
    inputs.check_target("--csv", args.csv.as_ref())?;
    // With --csv the table goes there, and an earlier map.csv in --out stays.
    let names: fn(&str) -> bool = if args.csv.is_some() {
        |n| n != "map.csv" && mapfiles::is_map_file(n)
    } else {
        mapfiles::is_map_file
    };
    let out_dir = inputs.check_dir("--out", &out_path, names)?;
    // A --csv or --out that cannot take the map's files fails now, not after the map.
    crate::output::check_table_target(args.csv.as_ref())?;
    let out = OutputDir::create(&out_path)?;
    // Held until the map's files are in place: no other run writes this journal meanwhile.
    let _lock = mapdir::lock(ctx, out.path(), &journal_name)?;
    let jpath = out.join(&journal_name);
    let header = MapHeader::new(id.clone(), args.shard);
    let targets = header.target_cells();
    let dirs = id.sweep.directions();
    let target_count = targets.len() * dirs.len();

    if args.shard.is_none() && !jpath.exists() {
        let doing = "computing it again and replacing them";
        mapdir::check_finished_files(ctx, out.path(), id, doing)?;
    }
    let (mut cells, writer) =
        mapdir::open_journal(ctx, &jpath, &header, args.resume, target_count)?;

    // What is left to do.
    let todo: Vec<(Option<Sweep>, Vec<usize>)> = dirs
        .iter()
        .map(|&dir| {
            let left = if id.sweep == SweepMode::None {
                targets
                    .iter()
                    .copied()
                    .filter(|&i| !cells.contains_key(&key(dir, i)))
                    .collect()
            } else {
                // Lines along frequency: a line is redone unless all its cells are there.
                let nf = id.axes[0].values.len();
                let mut lines: Vec<usize> = targets.iter().map(|i| i / nf).collect();
                lines.dedup();
                lines
                    .into_iter()
                    .filter(|l| (l * nf..(l + 1) * nf).any(|i| !cells.contains_key(&key(dir, i))))
                    .collect()
            };
            (dir, left)
        })
        .collect();
    let nf = id.axes[0].values.len();
    let todo_cells: usize = todo
        .iter()
        .map(|(d, v)| if d.is_some() { v.len() * nf } else { v.len() })
        .sum();

    let pool = worker_pool(args.threads)?;
    let threads = pool.current_num_threads();
    let bar = crate::progress::bar(todo_cells as u64, "cells", ctx.global().quiet);
    let spec = &setup.spec;
    let run_dir = |dir: Option<Sweep>, list: &[usize]| {
        let done = |r: &compactor_core::map::CellResult| {
            writer.append(&CellRecord::new(r.index, dir, &r.class));
            bar.inc(1);
        };
        let results = match dir {
            None => spec.run(list, done),
            Some(d) => spec.run_sweep(list, d, done),
        };
        (dir, results)
    };
    let results = pool.install(|| match todo.as_slice() {
        [(d1, l1), (d2, l2)] => {
            let (a, b) = rayon::join(|| run_dir(*d1, l1), || run_dir(*d2, l2));
            vec![a, b]
        }
        _ => todo.iter().map(|(d, l)| run_dir(*d, l)).collect(),
    });
    bar.finish_and_clear();
    for (dir, rs) in results {
        for r in rs {
            cells.insert(key(dir, r.index), r.class);
        }
    }
    // The journal's state is reported after the map's files, when it is known whether they
    // were written (a full disk stops both).
    let journal_result = writer.finish();

    let info = RunInfo {
        wall_time_s: start.elapsed().as_secs_f64(),
        threads: Some(threads),
        computed: todo_cells,
        merged_from: Vec::new(),
    };
    if let Some((k, n)) = args.shard {
        // A shard's journal is all it writes: losing it is an error, not a warning.
        journal_result
            .context("the shard's cells could not all be saved (rerun it with --resume)")?;
        let summary = shard_summary(id, &cells);
        report(ctx, id, &summary, &info, target_count);
        let when = if n == 1 {
            "when it is done".to_string()
        } else {
            format!("when all {n} shards are done")
        };
        ctx.note(format!(
            "shard {k}/{n}: {target_count} of {} in {}; {when}, join them with `compactor merge \
             {} --out DIR`",
            plural(id.num_cells() * dirs.len(), "cell"),
            jpath.display(),
            out.path().display()
        ));
        return Ok(());
    }
    // The refined boundaries, before any file is written (all of them, or none).
    let boundaries = if args.boundaries {
        Some(refine_boundaries(ctx, &pool, spec, id, &cells)?)
    } else {
        None
    };
    // All of the map's files, or none: staged, then moved into place together.
    let opts = mapfiles::FileOptions {
        csv: args.csv.is_none(),
        boundaries: boundaries.as_deref(),
        ..mapfiles::FileOptions::default()
    };
    // What an earlier map here wrote and this one will not (with --csv elsewhere, its map.csv
    // stays: the new table may be going to that very file).
    let mut earlier = mapfiles::earlier_map_files(out.path());
    if args.csv.is_some() {
        earlier.retain(|f| f != "map.csv");
    }
    let written = OutputSet::begin_checked(&out_dir).and_then(|set| {
        let summary = mapfiles::write_outputs_with(set.dir(), id, &cells, &info, &opts)?;
        let (files, retired) = set.commit_replacing(&earlier)?;
        Ok((summary, files, retired))
    });
    let (summary, files, retired) = match (written, journal_result) {
        (Ok(w), Ok(())) => w,
        (Ok(w), Err(e)) => {
            ctx.warn(format!(
                "{e:#}; the map's files are written, but --resume could not continue it"
            ));
            w
        }
        (Err(e), Ok(())) => return Err(e),
        (Err(e), Err(j)) => return Err(e.context(format!("{j:#}"))),
    };
    report(ctx, id, &summary, &info, target_count);
    note_retired(ctx, out.path(), &retired);
    let with = if boundaries.is_some() {
        ", boundaries.csv"
    } else {
        ""
    };
    match &args.csv {
        None => ctx.note(format!(
            "wrote {} in {} (map.csv, map.json, map.html{with}, pictures)",
            plural(files.len(), "file"),
            out.path().display()
        )),
        Some(target) => {
            // Said once map.csv is written: not before a full disk's error, nor after `| head`.
            crate::output::write_table(target, ctx, "map.csv", &mapfiles::map_csv(id, &cells)?)?;
            ctx.note(format!(
                "wrote {} in {} (map.json, map.html{with}, pictures); map.csv to {target}",
                plural(files.len(), "file"),
                out.path().display()
            ));
        }
    }
    Ok(())
}

/// Says which files of an earlier map in `dir` the new one took away (it did not write them:
/// `boundaries.csv` after a run without `--boundaries`, the slices of another grid).
pub(crate) fn note_retired(ctx: &mut Context, dir: &Path, retired: &[String]) {
    if !retired.is_empty() {
        ctx.note(format!(
            "removed {} of an earlier map in {} that this one does not write: {}",
            crate::numfmt::plural(retired.len(), "file"),
            dir.display(),
            retired.join(", ")
        ));
    }
}

/// Counts of a shard's cells (no pictures are drawn for a shard).
fn shard_summary(id: &MapIdentity, cells: &CellSet) -> Summary {
    let mut s = Summary::default();
    for dir in id.sweep.directions() {
        let mut counts: Vec<(compactor_core::modes::Mode, usize)> =
            compactor_core::modes::Mode::ALL
                .iter()
                .map(|m| (*m, 0))
                .collect();
        for ((d, i), c) in cells {
            if *d != key(dir, 0).0 {
                continue;
            }
            if let Some(e) = counts.iter_mut().find(|(m, _)| *m == c.mode) {
                e.1 += 1;
            }
            match c.mode {
                compactor_core::modes::Mode::Unresolved => s.unresolved += 1,
                compactor_core::modes::Mode::Failed => {
                    s.failed += 1;
                    if s.first_error.is_none() {
                        s.first_error = Some((*i, c.error.clone().unwrap_or_default()));
                    }
                }
                _ => {}
            }
        }
        s.counts.push((journal::sweep_name(dir), counts));
    }
    s
}

/// The coordinates of cell `i` in words: `f = 30 Hz, m_a = 0 kg`.
pub fn describe_cell(id: &MapIdentity, i: usize) -> String {
    id.axes
        .iter()
        .zip(id.coords(i))
        .map(|(a, v)| {
            format!("{} = {} {}", a.name, num(v), a.unit)
                .trim_end()
                .to_string()
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The summary on stderr: time, rate, counts per mode; warnings for unresolved and failed cells.
pub fn report(
    ctx: &mut Context,
    id: &MapIdentity,
    summary: &Summary,
    info: &RunInfo,
    total: usize,
) {
    let rate = if info.wall_time_s > 0.0 {
        info.computed as f64 / info.wall_time_s
    } else {
        0.0
    };
    let threads = info
        .threads
        .map(|t| format!(" on {}", crate::numfmt::plural(t, "thread")))
        .unwrap_or_default();
    let cells = |n: usize| crate::numfmt::plural(n, "cell");
    ctx.note(format!(
        "{} ({} computed) in {:.1} s, {:.1} cells/s{threads}",
        cells(total),
        info.computed,
        info.wall_time_s,
        rate
    ));
    for line in mapfiles::describe_counts(summary) {
        ctx.note(line);
    }
    if let Some(h) = summary.hysteresis {
        let differ = if h == 1 { "differs" } else { "differ" };
        let amp = summary.hysteresis_amplitude;
        let how = if h == 0 {
            String::new()
        } else {
            format!(
                " ({} in mode or period, {amp} in amplitude only: two coexisting orbits, peak \
                 soil force or plate amplitude more than {} % apart)",
                h - amp,
                num(compactor_core::map::SWEEP_FIGURE_REL_TOL * 100.0)
            )
        };
        ctx.note(format!(
            "{} {differ} between the up and down sweeps{how}",
            cells(h)
        ));
    }
    if summary.unresolved > 0 {
        ctx.warn(format!(
            "{} unresolved: the note column of map.csv says why for each (a longer \
             --max-periods or a larger --p-max may decide them)",
            cells(summary.unresolved)
        ));
    }
    if summary.failed > 0 {
        let (i, e) = summary.first_error.clone().unwrap_or_default();
        let advice = crate::limits::step_budget_advice(&e).map(|a| format!("; {a}"));
        ctx.warn(format!(
            "{} failed (the error column of map.csv says why), e.g. cell {i} at {}: {e}{}",
            cells(summary.failed),
            describe_cell(id, i),
            advice.unwrap_or_default()
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use compactor_core::map::CellBuilder;

    fn map_args(args: &[&str]) -> MapArgs {
        use clap::Parser;
        let mut argv = vec!["compactor", "map"];
        argv.extend(args);
        let cli = crate::cli::Cli::try_parse_from(argv).unwrap();
        let crate::cli::Command::Map(args) = cli.command else {
            panic!("not a map");
        };
        args
    }

    /// A journal's identity rebuilds the setup of the command line that wrote it: the same
    /// identity and the same parameters in every cell (what `merge --boundaries` relies on).
    #[test]
    fn the_identity_rebuilds_the_setup_of_its_command_line() {
        for argv in [
            &["--freq", "44..47:1.5", "--load", "0,350"][..],
            &[
                "--scenario",
                "frame3",
                "--freq",
                "30,40",
                "--load-force",
                "1000",
                "--soil-stiffness",
                "5e7,8e7",
                "--soil-stiffness-only",
                "--axis",
                "m_f=300,385",
                "--set",
                "e=0.03",
                "--rtol",
                "1e-7",
                "--max-periods",
                "500",
                "--transient",
                "20",
                "--p-max",
                "8",
                "--max-steps-per-period",
                "5000",
            ],
        ] {
            let a = MapSetup::from_args(&map_args(argv)).unwrap();
            let b = MapSetup::from_identity(&a.identity).unwrap();
            assert_eq!(a.identity, b.identity, "{argv:?}");
            assert_eq!(a.spec.tol, b.spec.tol);
            assert_eq!(a.spec.opts, b.spec.opts);
            for i in 0..a.spec.num_cells() {
                let c = a.spec.coords(i);
                assert_eq!(
                    a.spec.builder.params(&c).unwrap(),
                    b.spec.builder.params(&c).unwrap(),
                    "{argv:?} cell {i}"
                );
            }
        }
    }

    /// A header this version cannot rebuild is refused with what differs, not guessed at.
    #[test]
    fn an_identity_that_does_not_rebuild_is_refused() {
        let a = MapSetup::from_args(&map_args(&["--freq", "44,47", "--load", "0"])).unwrap();
        let mut id = a.identity.clone();
        id.scenario
            .values
            .insert("machine.frame_mass_kg".into(), serde_json::json!(1.0));
        let e = format!("{:#}", MapSetup::from_identity(&id).err().unwrap());
        assert!(e.contains("changed since"), "{e}");
        // A setting no flag gives is the journal's too (it was rebuilt from defaults once).
        let mut id = a.identity.clone();
        id.classify.rel_tol = 1e-3;
        let b = MapSetup::from_identity(&id).unwrap();
        assert_eq!(
            (b.spec.opts.rel_tol, b.identity.classify.rel_tol),
            (1e-3, 1e-3)
        );
        // Settings out of range are refused, named.
        let mut id = a.identity.clone();
        id.classify.p_max = 0;
        let e = format!("{:#}", MapSetup::from_identity(&id).err().unwrap());
        assert!(
            e.contains("the map's classification options: p_max = 0"),
            "{e}"
        );
        let mut id = a.identity;
        id.tolerances.rtol = 0.5;
        let e = format!("{:#}", MapSetup::from_identity(&id).err().unwrap());
        assert!(
            e.contains("the map's tolerances") && e.contains("rtol = 0.5"),
            "{e}"
        );
    }

    #[test]
    fn auto_shard_fills_the_shard_and_says_where_from() {
        use clap::Parser;
        let cli = crate::cli::Cli::try_parse_from([
            "compactor",
            "map",
            "--freq",
            "30..60",
            "--shard",
            "auto",
            "--shards",
            "8",
        ])
        .unwrap();
        let crate::cli::Command::Map(args) = cli.command else {
            panic!("not a map");
        };
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let env = |n: &str| (n == "JOB_COMPLETION_INDEX").then(|| "5".to_string());
        {
            let mut ctx = Context::new(&mut out, &mut err, Default::default());
            let r = resolve_shard(&args, &mut ctx, &env).unwrap();
            assert_eq!(r.shard, Some((5, 8)));
        }
        let said = String::from_utf8(err).unwrap();
        assert!(
            said.contains("shard: 5/8 (JOB_COMPLETION_INDEX=5)"),
            "{said}"
        );
    }
}
