//! `--boundaries` of `compactor map` and `compactor merge`: the map's label changes found by
//! the core, with a progress bar and what was found on stderr.

use std::time::Instant;

use anyhow::bail;
use compactor_core::map::{AxisParam, CellOutcome, MapSpec, ScenarioBuilder};

use crate::context::Context;
use crate::journal::{key, CellSet, MapIdentity, SweepMode};

/// The map's label changes along its first axis, refined ([`compactor_core::boundaries`]) on
/// `pool`, with a progress bar, a note of what was found and a warning naming the pairs of
/// cells that may hold more: the one path of `compactor map
/// --boundaries` and `compactor merge --boundaries`, so both give the same `boundaries.csv`.
/// `cells` is the whole map without sweeps.
pub(crate) fn refine_boundaries(
    ctx: &mut Context,
    pool: &rayon::ThreadPool,
    spec: &MapSpec<ScenarioBuilder>,
    id: &MapIdentity,
    cells: &CellSet,
) -> anyhow::Result<Vec<compactor_core::boundaries::Boundary>> {
    use compactor_core::boundaries::{changes, refine, BoundaryOptions};
    if id.sweep != SweepMode::None {
        bail!("boundaries are refined only on a map without sweeps (this one has --sweep)");
    }
    let started = Instant::now();
    // A failed cell has no label to change, so the refinement leaves it out as `changes` would.
    let results: Vec<compactor_core::map::CellResult> = (0..id.num_cells())
        .filter_map(|i| {
            cells
                .get(&key(None, i))
                .filter(|c| c.class.mode != compactor_core::modes::Mode::Failed)
                .map(|c| compactor_core::map::CellResult {
                    index: i,
                    coords: spec.coords(i),
                    outcome: CellOutcome::Classified(c.class.clone()),
                    compaction: c.compaction,
                })
        })
        .collect();
    let first_is_freq = id.axes[0].param == AxisParam::FreqHz;
    let n = changes(spec, &results).len();
    let bar = crate::progress::bar(n as u64, "boundaries", ctx.global().quiet);
    let found = pool.install(|| {
        refine(
            spec,
            &results,
            first_is_freq,
            &BoundaryOptions::default(),
            &|| bar.inc(1),
        )
    });
    bar.finish_and_clear();
    let by_continuation = found
        .iter()
        .filter(|b| b.method == compactor_core::boundaries::Method::Continuation)
        .count();
    let unit = &id.axes[0].unit;
    ctx.note(format!(
        "{} refined to 0.01 {unit} in {:.1} s, between {} of cells ({} by the continued orbit, \
         {} by bisection)",
        crate::numfmt::plural(found.len(), "boundary"),
        started.elapsed().as_secs_f64(),
        crate::numfmt::plural(n, "pair"),
        by_continuation,
        found.len() - by_continuation
    ));
    let mut open: Vec<&compactor_core::boundaries::Boundary> =
        found.iter().filter(|b| b.incomplete.is_some()).collect();
    open.dedup_by_key(|b| b.cell);
    if let (Some(first), Some(why)) = (open.first(), open.first().and_then(|b| b.incomplete)) {
        let n_first = first.changes_in_bracket;
        let fmt = crate::mapping::files::csv_float;
        let at: Vec<String> = id.axes[1..]
            .iter()
            .zip(&first.coords[1..])
            .map(|(a, v)| format!(" at {} = {}", a.name, fmt(*v)))
            .collect();
        ctx.warn(format!(
            "{} of {n} pairs of cells may hold more changes than boundaries.csv lists between \
             them (`resolved` false, with a `note`); the first, {} to {} {unit}{} ({n_first} \
             change{} found): {why}. A finer step of the first axis gives narrower brackets",
            open.len(),
            fmt(first.coords[0]),
            fmt(id.coords(first.cell + 1)[0]),
            at.concat(),
            if n_first == 1 { "" } else { "s" },
        ));
    }
    Ok(found)
}
