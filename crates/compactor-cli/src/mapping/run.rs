//! A map computed: its journal opened or resumed under the writer's lock, the cells left to do
//! on a rayon pool (each appended to the journal as it is done), then its files, all of them or
//! none, through the output set; or, for a shard, only its journal.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use compactor_core::map::Sweep;

use super::dir as mapdir;
use super::files::{self as mapfiles, RunInfo};
use super::plan::MapSetup;
use super::refine::refine_boundaries;
use super::summary::{note_retired, report, shard_summary};
use crate::context::Context;
use crate::inputs::Inputs;
use crate::journal::{key, CellRecord, MapHeader, SweepMode};
use crate::limits::worker_pool;
use crate::numfmt::plural;
use crate::output::{path_component, OutputDir, OutputSet, Target};

/// Where a map's files go: `--out` (default `runs/map-SCENARIO`) and `--csv`.
pub(crate) struct MapOutput {
    /// The output directory, `None` for the default.
    pub(crate) dir: Option<PathBuf>,
    /// Where `map.csv` goes instead of the directory (`-` for stdout).
    pub(crate) csv: Option<Target>,
}

/// How a run computes its cells and continues what is there.
pub(crate) struct RunPolicy {
    /// The shard (K, N) this run computes; `None` for the whole map.
    pub(crate) shard: Option<(usize, usize)>,
    /// Continue the journal found in the output directory (`--resume`).
    pub(crate) resume: bool,
    /// Worker threads, `None` for one per core.
    pub(crate) threads: Option<usize>,
    /// Refine the boundaries between cells of different modes (`--boundaries`).
    pub(crate) boundaries: bool,
    /// Compute nothing: classify this many sampled cells for a cost estimate (`--dry-run`).
    pub(crate) dry_run: Option<usize>,
}

/// A map to compute, checked: its cells, where its files go and how the run goes.
pub(crate) struct MapPlan {
    /// The cells: identity and spec.
    pub(crate) setup: MapSetup,
    /// Where the files go.
    pub(crate) output: MapOutput,
    /// How the run goes.
    pub(crate) policy: RunPolicy,
}

impl MapPlan {
    /// The plan of `setup` with `output` and `policy`, refused (as a usage error) where they
    /// contradict each other: a table or boundaries from a shard, boundaries of a sweep, a
    /// shard beyond the map's cells.
    pub(crate) fn new(
        setup: MapSetup,
        output: MapOutput,
        policy: RunPolicy,
    ) -> anyhow::Result<Self> {
        let id = &setup.identity;
        let running = policy.dry_run.is_none();
        if output.csv.is_some() && policy.shard.is_some() && running {
            crate::usage_bail!(
                "--csv with --shard: a shard writes only its journal, no map.csv; the table comes \
                 from `compactor merge` when all shards are done"
            );
        }
        if policy.boundaries && id.sweep != SweepMode::None {
            crate::usage_bail!(
                "--boundaries needs the whole map without sweeps: run it without --sweep (the \
                 boundaries of a sweep are its jumps; see the hysteresis picture)"
            );
        }
        if policy.boundaries && policy.shard.is_some() {
            crate::usage_bail!(
                "--boundaries needs the whole map, and a shard holds only every N-th cell, not the \
                 neighbours a boundary lies between: compute the shards without --boundaries, then \
                 refine the boundaries of the whole map when all shards are done with `compactor \
                 merge --boundaries DIR --out DIR`"
            );
        }
        if let (Some((k, n)), true) = (policy.shard, running) {
            let nf = id.axes[0].values.len();
            if id.sweep == SweepMode::None {
                crate::shard::check_count(k, n, id.num_cells(), ("cell", "cells"))?;
            } else {
                let many = "frequency lines (with --sweep a shard is whole lines)";
                crate::shard::check_count(k, n, id.num_cells() / nf, ("frequency line", many))?;
            }
        }
        Ok(Self {
            setup,
            output,
            policy,
        })
    }
}

/// Computes the map of `plan` (started at `start`) and writes its files, saying on stderr what
/// it did.
pub(crate) fn run(plan: &MapPlan, start: Instant, ctx: &mut Context) -> anyhow::Result<()> {
    let setup = &plan.setup;
    let id = &setup.identity;
    let out_path = plan.output.dir.clone().unwrap_or_else(|| {
        PathBuf::from(format!("runs/map-{}", path_component(&id.scenario.name)))
    });
    let journal_name = match plan.policy.shard {
        Some((k, n)) => format!("shard-{k}-of-{n}.jsonl"),
        None => mapdir::JOURNAL.into(),
    };
    // No output may replace the scenario file or the map's journal (which --resume reads).
    let journal_path = out_path.join(&journal_name);
    let inputs = Inputs::new().scenario(id.scenario.spec.as_str()).kept(
        "the journal this map keeps for --resume",
        journal_path.display(),
        &journal_path,
    );
    inputs.check_target("--csv", plan.output.csv.as_ref())?;
    // With --csv the table goes there, and an earlier map.csv in --out stays.
    let names: fn(&str) -> bool = if plan.output.csv.is_some() {
        |n| n != "map.csv" && mapfiles::is_map_file(n)
    } else {
        mapfiles::is_map_file
    };
    let out_dir = inputs.check_dir("--out", &out_path, names)?;
    // A --csv or --out that cannot take the map's files fails now, not after the map.
    crate::output::check_table_target(plan.output.csv.as_ref())?;
    let out = OutputDir::create(&out_path)?;
    // Held until the map's files are in place: no other run writes this journal meanwhile.
    let _lock = mapdir::lock(ctx, out.path(), &journal_name)?;
    let jpath = out.join(&journal_name);
    let header = MapHeader::new(id.clone(), plan.policy.shard);
    let targets = header.target_cells();
    let dirs = id.sweep.directions();
    let target_count = targets.len() * dirs.len();

    if plan.policy.shard.is_none() && !jpath.exists() {
        let doing = "computing it again and replacing them";
        mapdir::check_finished_files(ctx, out.path(), id, doing)?;
    }
    let (mut cells, writer) =
        mapdir::open_journal(ctx, &jpath, &header, plan.policy.resume, target_count)?;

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

    let pool = worker_pool(plan.policy.threads)?;
    let threads = pool.current_num_threads();
    let bar = crate::progress::bar(todo_cells as u64, "cells", ctx.global().quiet);
    let spec = &setup.spec;
    let run_dir = |dir: Option<Sweep>, list: &[usize]| {
        let done = |r: &compactor_core::map::CellResult| {
            writer.append(&CellRecord::new(r.index, dir, &r.clone().into()));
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
            cells.insert(key(dir, r.index), r.into());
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
    if let Some((k, n)) = plan.policy.shard {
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
    let boundaries = if plan.policy.boundaries {
        Some(refine_boundaries(ctx, &pool, spec, id, &cells)?)
    } else {
        None
    };
    // All of the map's files, or none: staged, then moved into place together.
    let opts = mapfiles::FileOptions {
        csv: plan.output.csv.is_none(),
        boundaries: boundaries.as_deref(),
        ..mapfiles::FileOptions::default()
    };
    // What an earlier map here wrote and this one will not (with --csv elsewhere, its map.csv
    // stays: the new table may be going to that very file).
    let mut earlier = mapfiles::earlier_map_files(out.path());
    if plan.output.csv.is_some() {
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
    match &plan.output.csv {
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
