//! `compactor merge`: join the shard files of `compactor map --shard K/N` into the files a
//! single run writes (the same `map.csv`, byte for byte); with `--boundaries`, refine the
//! whole map's boundaries as `compactor map --boundaries` does (the same `boundaries.csv`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context as _};
use clap::Args;

use crate::context::Context;
use crate::inputs::Inputs;
use crate::journal::{self, sweep_name, CellSet, JournalFile};
use crate::limits::{parse_threads, worker_pool, MAX_MAP_CELLS};
use crate::mapping::dir as mapdir;
use crate::mapping::files::{self as mapfiles, RunInfo};
use crate::mapping::plan::MapSetup;
use crate::mapping::refine::refine_boundaries;
use crate::mapping::summary::{describe_cell, note_retired, report};
use crate::numfmt::plural;
use crate::output::{path_component, OutputDir, OutputSet};

/// Examples shown under `compactor merge --help`.
pub(crate) const AFTER_HELP: &str = "\
Examples:
  compactor merge big --out big                       every shard-*-of-*.jsonl in big/
  compactor merge node*/shard-*.jsonl --out map       shard files from several machines

  compactor merge --boundaries big --out big          the same, with boundaries.csv (as
                                                      `compactor map --boundaries` writes it)
  compactor merge --partial big --out big/preview    what the shards hold so far

Refuses shards of different maps (scenario, axes, options or tool version differ), and names
missing or duplicated cells; --partial draws the missing cells as \"not computed\" instead and
marks every file as partial. Exit status 3 when some cells are unresolved or failed, or
(--boundaries) a pair of cells may hold more changes than were found.";

/// Arguments of `compactor merge`.
#[derive(Debug, Clone, Args)]
pub(crate) struct MergeArgs {
    /// Shard files (`shard-K-of-N.jsonl`) or directories holding them.
    #[arg(value_name = "SHARD|DIR", required = true)]
    pub(crate) inputs: Vec<PathBuf>,
    /// Output directory (default runs/map-SCENARIO).
    #[arg(long, value_name = "DIR")]
    pub(crate) out: Option<PathBuf>,
    /// Preview an unfinished map: write the cells there are, the missing ones as "not
    /// computed" (map.json says `"partial": true`). A directory without shard files gives its
    /// `journal.jsonl` (a single run in progress).
    #[arg(long)]
    pub(crate) partial: bool,
    /// Find every mode change between neighbouring cells of different modes along the
    /// frequency axis, each to 0.01 Hz, as `compactor map --boundaries` does for the same map
    /// (the same boundaries.csv): writes boundaries.csv and modes-boundaries.png/.svg. Computes, reading
    /// the map's scenario again; needs every cell (not with --partial) and a map without
    /// --sweep.
    #[arg(long)]
    pub(crate) boundaries: bool,
    /// With --boundaries: worker threads (default: one per core; at most 4 per core).
    #[arg(long, value_name = "N", value_parser = parse_threads, requires = "boundaries")]
    pub(crate) threads: Option<usize>,
}

fn is_shard_name(name: &str) -> bool {
    name.starts_with("shard-") && name.ends_with(".jsonl") && name.contains("-of-")
}

/// The shard files named by `inputs` (directories expand to their shard files), sorted.
fn shard_files(inputs: &[PathBuf], partial: bool) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .with_context(|| format!("cannot list `{}`", p.display()))?
                .filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|f| {
                    f.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(is_shard_name)
                })
                .collect();
            if found.is_empty() && partial && p.join("journal.jsonl").is_file() {
                found.push(p.join("journal.jsonl"));
            }
            if found.is_empty() {
                bail!(
                    "`{}` holds no shard files (shard-K-of-N.jsonl, written by `compactor map \
                     --shard K/N`)",
                    p.display()
                );
            }
            found.sort();
            files.extend(found);
        } else if p.is_file() {
            files.push(p.clone());
        } else {
            bail!("`{}`: no such file or directory", p.display());
        }
    }
    files.sort();
    files.dedup();
    Ok(files)
}

/// Runs `compactor merge`.
pub(crate) fn run(args: &MergeArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let start = Instant::now();
    if args.boundaries && args.partial {
        crate::usage_bail!(
            "--boundaries with --partial: a boundary is refined between two computed \
             neighbours, so it needs every cell of the map; run `compactor merge --boundaries` \
             without --partial when all shards are done"
        );
    }
    let files = shard_files(&args.inputs, args.partial)?;
    let mut shards: Vec<JournalFile> = Vec::with_capacity(files.len());
    for f in &files {
        let s = journal::read(f)?;
        // The merged map is held in memory whole: refuse before reading the other shards.
        let id = &s.header.identity;
        let total = id.num_cells() * id.sweep.directions().len();
        if total > MAX_MAP_CELLS {
            bail!(
                "`{}`: the merged map would have {total} cells, more than the {MAX_MAP_CELLS} \
                 one merge may hold in memory (each shard's own file stays usable)",
                f.display()
            );
        }
        shards.push(s);
    }
    let first = &shards[0];
    // The tool version of every shard, before anything else: cells of two versions may differ
    // even where the command lines are the same.
    let versions: Vec<String> = shards
        .iter()
        .map(|s| format!("`{}` {}", s.path.display(), s.header.identity.tool_version))
        .collect();
    if shards
        .iter()
        .any(|s| s.header.identity.tool_version != first.header.identity.tool_version)
    {
        bail!(
            "the shards were computed by different compactor versions ({}); rerun the shards of \
             the other versions with one version",
            versions.join(", ")
        );
    }
    let this = env!("CARGO_PKG_VERSION");
    if first.header.identity.tool_version != this {
        ctx.note(format!(
            "the shards were computed by compactor {}, this is {this}: map.json records {}",
            first.header.identity.tool_version, first.header.identity.tool_version
        ));
    }
    let splits: Vec<usize> = shards
        .iter()
        .filter_map(|s| s.header.shard.map(|x| x.1))
        .collect();
    if splits.iter().any(|n| *n != splits[0])
        || (!splits.is_empty() && splits.len() != shards.len())
    {
        let what: Vec<String> = shards
            .iter()
            .map(|s| match s.header.shard {
                Some((k, n)) => format!("`{}` shard {k}/{n}", s.path.display()),
                None => format!("`{}` a whole map's journal", s.path.display()),
            })
            .collect();
        bail!(
            "the files split the map in different ways ({}); merge the shards of one --shard K/N \
             split",
            what.join(", ")
        );
    }
    for s in &shards[1..] {
        if s.header.fingerprint != first.header.fingerprint {
            let what = first.header.identity.differences(&s.header.identity);
            bail!(
                "`{}` and `{}` are shards of different maps ({}); merge only the shards of one \
                 `compactor map` command line",
                first.path.display(),
                s.path.display(),
                if what.is_empty() {
                    "fingerprints differ".to_string()
                } else {
                    what.join("; ")
                }
            );
        }
    }
    let id = first.header.identity.clone();
    for s in &shards {
        if s.torn_tail {
            ctx.note(format!(
                "`{}`: dropped a torn last line (a cell in flight when it stopped)",
                s.path.display()
            ));
        }
    }

    // Join, refusing a cell that two files both hold.
    let mut cells = CellSet::new();
    let mut owner: BTreeMap<(u8, usize), &Path> = BTreeMap::new();
    let mut dups: Vec<String> = Vec::new();
    for s in &shards {
        for (k, c) in &s.cells {
            if let Some(prev) = owner.get(k) {
                if dups.len() < 10 {
                    dups.push(format!(
                        "cell {} ({}) in `{}` and `{}`",
                        k.1,
                        describe_cell(&id, k.1),
                        prev.display(),
                        s.path.display()
                    ));
                }
                continue;
            }
            owner.insert(*k, &s.path);
            cells.insert(*k, c.clone());
        }
    }
    if !dups.is_empty() {
        bail!(
            "duplicate cells (is one shard given twice, or shards of two splits mixed?): {}",
            dups.join("; ")
        );
    }
    let missing_count = missing(&id, &cells).count();
    if missing_count > 0 && !args.partial {
        let show: Vec<String> = missing(&id, &cells)
            .take(10)
            .map(|(d, i)| {
                let dir = if d.is_some() {
                    format!(" sweep {}", sweep_name(d))
                } else {
                    String::new()
                };
                format!("cell {i}{dir} ({})", describe_cell(&id, i))
            })
            .collect();
        let hint = match first.header.shard {
            Some((_, n)) => absent_shards(&shards, n),
            None => String::new(),
        };
        bail!(
            "{missing_count} of {} missing: {}{}{hint}",
            plural(id.num_cells() * id.sweep.directions().len(), "cell"),
            show.join("; "),
            if missing_count > show.len() {
                "; ..."
            } else {
                ""
            }
        );
    }

    let out_path = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!("runs/map-{}", path_component(&id.scenario.name)))
    });
    // Before the boundaries are refined: no file of the merged map may replace a file merged
    // or, with --boundaries, the scenario read again.
    let mut inputs = Inputs::new();
    for f in &files {
        inputs.push("a file this command merges", f.display(), f);
    }
    if args.boundaries {
        inputs = inputs.scenario(&id.scenario.spec);
    }
    let out_dir = inputs.check_dir("--out", &out_path, mapfiles::is_map_file)?;

    // With --boundaries, the map rebuilt to refine them: refused (a sweep, a scenario changed
    // since) before anything is made in --out.
    let setup = if args.boundaries {
        if id.sweep != journal::SweepMode::None {
            crate::usage_bail!(
                "--boundaries needs a map without sweeps, and these shards are of a map with \
                 --sweep (the boundaries of a sweep are its jumps; see the hysteresis picture)"
            );
        }
        if id.tool_version != env!("CARGO_PKG_VERSION") {
            ctx.note(format!(
                "the boundaries are refined by compactor {}, the cells were computed by {}",
                env!("CARGO_PKG_VERSION"),
                id.tool_version
            ));
        }
        let setup = MapSetup::from_identity(&id)
            .context("--boundaries: cannot rebuild the map to refine its boundaries")?;
        Some((setup, worker_pool(args.threads)?))
    } else {
        None
    };
    // The map's files in --out have one writer at a time (a `compactor map` into it, or
    // another merge), and another map's are refused as `compactor map` refuses them.
    let lock_dir = OutputDir::create(&out_path)?;
    let _lock = mapdir::lock(ctx, lock_dir.path(), mapdir::JOURNAL)?;
    mapdir::check_merge_target(ctx, lock_dir.path(), &id)?;

    // The refined boundaries, before any file is written (all of them, or none).
    let boundaries = match &setup {
        Some((setup, pool)) => Some(refine_boundaries(ctx, pool, &setup.spec, &id, &cells)?),
        None => None,
    };
    let earlier = mapfiles::earlier_map_files(&out_path);
    let set = OutputSet::begin_checked(&out_dir)?;
    let info = RunInfo {
        wall_time_s: start.elapsed().as_secs_f64(),
        threads: None,
        computed: 0,
        merged_from: files.iter().map(|f| f.display().to_string()).collect(),
    };
    // With every cell there, --partial has nothing to mark: the map is finished, and says so
    // (a finished map's files titled PARTIAL, over its own directory, would tell the next
    // reader it is not).
    let partial = args.partial && missing_count > 0;
    let opts = mapfiles::FileOptions {
        partial,
        boundaries: boundaries.as_deref(),
        ..mapfiles::FileOptions::default()
    };
    let summary = mapfiles::write_outputs_with(set.dir(), &id, &cells, &info, &opts)?;
    let out = set.path().to_path_buf();
    let (files, retired) = set.commit_replacing(&earlier)?;
    let total = cells.len();
    report(ctx, &id, &summary, &info, total);
    note_retired(ctx, &out, &retired);
    if partial {
        ctx.note(format!(
            "partial: {} of {} cells computed, {} not computed yet (drawn as \"not computed\"; \
             map.json says \"partial\": true)",
            total,
            total + summary.not_computed,
            summary.not_computed
        ));
    } else if args.partial {
        let all = if total == 1 {
            "the one cell is computed".to_string()
        } else {
            format!("all {total} cells are computed")
        };
        ctx.note(format!(
            "--partial: {all}, so this is the finished map (map.json says \"partial\": false)"
        ));
    }
    ctx.note(format!(
        "merged {} into {} ({})",
        crate::numfmt::plural(shards.len(), "shard file"),
        out.display(),
        crate::numfmt::plural(files.len(), "file")
    ));
    Ok(())
}

/// The cells of the map that `cells` lacks, as (direction, index), in order; nothing is
/// collected (a merge of an unfinished map counts them and names the first few).
fn missing<'a>(
    id: &'a journal::MapIdentity,
    cells: &'a CellSet,
) -> impl Iterator<Item = (Option<compactor_core::map::Sweep>, usize)> + 'a {
    id.sweep.directions().into_iter().flat_map(move |dir| {
        (0..id.num_cells())
            .filter(move |&i| !cells.contains_key(&journal::key(dir, i)))
            .map(move |i| (dir, i))
    })
}

/// The hint after the missing cells of shards split `N` ways: the first few shard numbers
/// that have no file and the count of the others, or that a shard stopped early. Walks the
/// shards there are, never the `N` (a header may say 10^8).
fn absent_shards(shards: &[JournalFile], n: usize) -> String {
    const SHOWN: usize = 5;
    let mut have: Vec<usize> = shards
        .iter()
        .filter_map(|s| s.header.shard.map(|x| x.0))
        .collect();
    have.sort_unstable();
    have.dedup();
    let absent = n.saturating_sub(have.len());
    if absent == 0 {
        return "; a shard stopped early: rerun it with --resume".into();
    }
    let mut first = Vec::with_capacity(SHOWN);
    let mut next = have.iter().peekable();
    let mut k = 0;
    while first.len() < SHOWN && k < n {
        if next.peek() == Some(&&k) {
            next.next();
        } else {
            first.push(format!("{k}/{n}"));
        }
        k += 1;
    }
    let more = match absent - first.len() {
        0 => String::new(),
        m => format!(" and {m} more"),
    };
    format!(
        "; no file for {} {}{more} (run `compactor map ... --shard K/N` for them)",
        if absent == 1 { "shard" } else { "shards" },
        first.join(", ")
    )
}
