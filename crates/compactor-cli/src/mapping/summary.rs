//! What a map says when it is done: the run's summary on stderr (cells, rate, counts per mode,
//! the warnings of unresolved and failed cells), a shard's counts, the files an earlier map left
//! that this one retired, and a cell's coordinates in words. `map` and `merge` both report so.

use std::path::Path;

use super::files::{self as mapfiles, RunInfo, Summary};
use crate::context::Context;
use crate::journal::{self, key, CellSet, MapIdentity};
use crate::numfmt::num;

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
pub(crate) fn shard_summary(id: &MapIdentity, cells: &CellSet) -> Summary {
    let mut s = Summary::default();
    for dir in id.sweep.directions() {
        let rocking = id.scenario.model() == "rocking";
        let mut counts: Vec<(compactor_core::modes::Mode, usize)> =
            compactor_core::modes::Mode::of_model(rocking)
                .map(|m| (m, 0))
                .collect();
        let mut doubles = counts.clone();
        for ((d, i), c) in cells {
            if *d != key(dir, 0).0 {
                continue;
            }
            mapfiles::count_cell(&mut counts, &mut doubles, &c.class);
            match c.class.mode {
                compactor_core::modes::Mode::Unresolved => s.unresolved += 1,
                compactor_core::modes::Mode::Failed => {
                    s.failed += 1;
                    if s.first_error.is_none() {
                        s.first_error = Some((*i, c.class.error.clone().unwrap_or_default()));
                    }
                }
                _ => {}
            }
        }
        s.counts.push((journal::sweep_name(dir), counts));
        s.double_impacts.push(doubles);
    }
    s
}

/// The coordinates of cell `i` in words: `f = 30 Hz, m_a = 0 kg`.
pub(crate) fn describe_cell(id: &MapIdentity, i: usize) -> String {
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
pub(crate) fn report(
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
