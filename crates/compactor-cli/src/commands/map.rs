//! `compactor map`: classify the operating mode over frequency × load × soil stiffness (and any
//! other scenario value), in parallel, journalled, resumable and shardable.
//!
//! Args -> [`MapSetup`] (axes, cell builder, identity) -> journal -> cells on a rayon pool ->
//! [`mapfiles::write_outputs_with`]. The physics is the core's ([`MapSpec::run`],
//! [`MapSpec::run_sweep`]); this file only decides which cells to run and where they go.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context as _};
use clap::Args;
use compactor_core::map::{AxisParam, Sweep};
use compactor_core::modes::ClassifyOptions;
use compactor_core::ode::Tolerances;

use crate::context::Context;
use crate::inputs::Inputs;
use crate::journal::{key, CellRecord, MapHeader, SweepMode};
use crate::limits::{parse_threads, worker_pool};
use crate::mapping::dir as mapdir;
use crate::mapping::files::{self as mapfiles, RunInfo};
use crate::mapping::hints::{axis_flag, axis_unit_hint, extra_axis_hints};
use crate::mapping::plan::{
    axis, check_extra_axis, check_grid, read_scenario, Given, Grid, MapSetup,
};
use crate::mapping::refine::refine_boundaries;
use crate::mapping::summary::{note_retired, report, shard_summary};
use crate::numfmt::plural;
use crate::output::{path_component, OutputDir, OutputSet};
use crate::range::{KeyRange, RangeSpec, Resolution};
use crate::scenario_arg::{announce, spec_or_default};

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
/// Reads the scenario and builds axes, builder and identity from the arguments.
fn setup_from_args(args: &MapArgs) -> anyhow::Result<MapSetup> {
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
    let grid = Grid {
        axes,
        sweep: args.sweep,
        tol,
        opts,
    };
    let given = Given {
        shard: args.shard,
        max_periods: args.max_periods.is_some(),
        transient: args.transient.is_some(),
        load: args.load.is_some(),
    };
    check_grid(base, &grid, &given)?;
    Ok(MapSetup::new(spec_arg, &args.set, scenario, grid))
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
    let setup = setup_from_args(args)?;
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
        let flag = axis_flag(p, args.load.is_some());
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
            let a = setup_from_args(&map_args(argv)).unwrap();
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
        let a = setup_from_args(&map_args(&["--freq", "44,47", "--load", "0"])).unwrap();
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
