//! The files of a finished map, from its identity and its cells alone: `map.csv`, `map.json`,
//! the mode and peak-force pictures per slice, (for `--sweep both`) the hysteresis map, and
//! `map.html` ([`crate::html`]).
//!
//! `compactor map` and `compactor merge` both end here, so a map joined from shards is the same
//! map, byte for byte in `map.csv`, as one computed in a single run. Run facts that differ
//! between runs (wall time, threads) go only into `map.json`.

use std::path::PathBuf;

use compactor_core::map::{compare_sweeps, AxisParam, Sweep, SweepDifference};
use compactor_core::modes::{Mode, SteadyState};
use compactor_core::series::finite_range;
use serde_json::json;

use crate::journal::{key, sweep_name, CellSet, MapCell, MapIdentity, SweepMode};
use crate::numfmt::num;
use crate::output::OutputDir;
use crate::plot::{
    mode_code, Category, CategoryCell, CategoryMap, Figure, GridAxes, Rgb, ValueMap,
};

mod boundaries;
mod columns;
mod compaction;

pub(crate) use boundaries::{kind_index, segment_kinds, write_boundaries};

/// Facts of the run that produced the cells, for `map.json` and the summary.
#[derive(Debug, Clone, Default)]
pub(crate) struct RunInfo {
    /// Seconds from start to the final files.
    pub(crate) wall_time_s: f64,
    /// Worker threads (none for a merge).
    pub(crate) threads: Option<usize>,
    /// Cells computed in this run (the rest came from a journal or from shards).
    pub(crate) computed: usize,
    /// Shard files joined (merge only).
    pub(crate) merged_from: Vec<String>,
}

/// What the files say, for the summary on stderr.
#[derive(Debug, Clone, Default)]
pub(crate) struct Summary {
    /// Per direction (`none`, `up`, `down`): cells per mode, in [`Mode::ALL`] order.
    pub(crate) counts: Vec<(&'static str, Vec<(Mode, usize)>)>,
    /// Per direction, as `counts`: of each mode's cells those with the qualifier double
    /// impact (all zero but on the rocking model).
    pub(crate) double_impacts: Vec<Vec<(Mode, usize)>>,
    /// Unresolved cells over all directions.
    pub(crate) unresolved: usize,
    /// Failed cells over all directions, with the first error.
    pub(crate) failed: usize,
    /// The error of the first failed cell.
    pub(crate) first_error: Option<(usize, String)>,
    /// Cells where up and down differ (`--sweep both`), in any way ([`compare_sweeps`]).
    pub(crate) hysteresis: Option<usize>,
    /// Of those, the cells of the same mode and period whose orbits differ in amplitude
    /// ([`SweepDifference::Amplitude`]).
    pub(crate) hysteresis_amplitude: usize,
    /// Cells not computed yet (a partial map, [`write_partial_outputs`]), over all directions.
    pub(crate) not_computed: usize,
    /// Files written.
    pub(crate) files: Vec<PathBuf>,
}

/// A float for `map.csv`: the shortest text that reads back to the same bits (plain decimals
/// between 1e-4 and 1e15, scientific outside), empty for NaN.
pub(crate) fn csv_float(v: f64) -> String {
    if v.is_nan() {
        return String::new();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf" } else { "-inf" }.into();
    }
    let a = v.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The columns of `map.csv` after the coordinates (and the sweep): the figures, the
/// per-edge figures of a map on the rocking model (`edges`), then the cell index.
pub(crate) fn figure_columns(edges: bool) -> impl Iterator<Item = &'static str> {
    let edge_names: &[&'static str] = if edges { &columns::EDGE_NAMES } else { &[] };
    columns::NAMES
        .into_iter()
        .chain(columns::COMPACTION_NAMES)
        .chain(edge_names.iter().copied())
        .chain(["cell"])
}

fn figure_fields(c: &MapCell, cell: usize, edges: bool) -> Vec<String> {
    let edge_fields = if edges {
        columns::edge_fields(c.class.edges.as_ref())
    } else {
        Vec::new()
    };
    columns::fields(&c.class)
        .chain(columns::compaction_fields(c.compaction.as_ref()))
        .chain(edge_fields)
        .chain([cell.to_string()])
        .collect()
}

/// The bytes of `map.csv`: a header, then one row per cell in cell order (for `--sweep both`
/// all up rows, then all down rows).
pub(crate) fn map_csv(id: &MapIdentity, cells: &CellSet) -> anyhow::Result<Vec<u8>> {
    map_csv_as(id, cells, false)
}

/// The `mode` of a cell of a partial map that is not computed yet.
pub(crate) const NOT_COMPUTED: &str = "not_computed";

/// [`map_csv`]; with `partial`, a cell missing from `cells` is a row with its coordinates, `mode`
/// [`NOT_COMPUTED`], no figures and its cell index.
fn map_csv_as(id: &MapIdentity, cells: &CellSet, partial: bool) -> anyhow::Result<Vec<u8>> {
    let sweeping = id.sweep != SweepMode::None;
    let edges = id.scenario.model() == "rocking";
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head: Vec<String> = id.axes.iter().map(|a| a.name.clone()).collect();
    if sweeping {
        head.push("sweep".into());
    }
    head.extend(figure_columns(edges).map(str::to_string));
    w.write_record(&head)?;
    for dir in id.sweep.directions() {
        for i in 0..id.num_cells() {
            let c = cells.get(&key(dir, i));
            if c.is_none() && !partial {
                anyhow::bail!("cell {i} ({}) is missing", sweep_name(dir));
            }
            let mut row: Vec<String> = id.coords(i).into_iter().map(csv_float).collect();
            if sweeping {
                row.push(sweep_name(dir).into());
            }
            match c {
                Some(c) => row.extend(figure_fields(c, i, edges)),
                None => {
                    let n = figure_columns(edges).count();
                    row.push(NOT_COMPUTED.into());
                    row.extend((2..n).map(|_| String::new()));
                    row.push(i.to_string());
                }
            }
            w.write_record(&row)?;
        }
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}

/// A slice of the map: one picture's cells (all combinations of the first two axes) at fixed
/// values of the others.
struct Slice {
    /// First cell index of the slice.
    first: usize,
    /// File name suffix, e.g. `-k2`, empty when the map has one slice.
    suffix: String,
    /// What is fixed, for the title, e.g. `k_e = 4.08e7 N/m`.
    fixed: String,
}

fn slices(id: &MapIdentity) -> Vec<Slice> {
    let per = id
        .axes
        .iter()
        .take(2)
        .map(|a| a.values.len())
        .product::<usize>();
    let n = id.num_cells() / per.max(1);
    (0..n)
        .map(|s| {
            let first = s * per;
            let coords = id.coords(first);
            let (mut suffix, mut fixed) = (String::new(), Vec::new());
            let mut rest = s;
            for (j, a) in id.axes.iter().enumerate().skip(2) {
                let i = rest % a.values.len();
                rest /= a.values.len();
                if a.values.len() > 1 {
                    if matches!(
                        a.param,
                        AxisParam::SoilStiffness | AxisParam::SoilStiffnessOnly
                    ) {
                        suffix.push_str(&format!("-k{i}"));
                    } else {
                        suffix.push_str(&format!("-x{}-{i}", j - 2));
                    }
                }
                let symbol = a.label.split(" [").next().unwrap_or(&a.name);
                let text = format!("{symbol} = {} {}", num(coords[j]), a.unit);
                fixed.push(text.trim_end().to_string());
            }
            Slice {
                first,
                suffix,
                fixed: fixed.join(", "),
            }
        })
        .collect()
}

fn grid_axes(id: &MapIdentity) -> GridAxes {
    let x = &id.axes[0];
    let (yv, yl) = match id.axes.get(1) {
        Some(y) => (y.values.clone(), y.label.clone()),
        None => (vec![0.0], String::new()),
    };
    GridAxes::new(x.values.clone(), x.label.clone(), yv, yl)
}

fn title(id: &MapIdentity, what: &str, dir: Option<Sweep>, slice: &Slice) -> String {
    let mut t = format!("{}: {what}", id.scenario.name);
    if let Some(d) = dir {
        t.push_str(&format!(", sweep {}", sweep_name(Some(d))));
    }
    if !slice.fixed.is_empty() {
        t.push_str(&format!(", {}", slice.fixed));
    }
    t
}

/// Which of a map's files [`write_outputs_with`] writes, and how.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FileOptions<'b> {
    /// Missing cells are "not computed" ([`write_partial_outputs`]); default false.
    pub(crate) partial: bool,
    /// `map.csv` goes into the directory; false when `--csv` sends it elsewhere (map.json
    /// then does not list it). Default true.
    pub(crate) csv: bool,
    /// The refined boundaries (`--boundaries` of `map` and `merge`): written by
    /// [`write_boundaries`] before `map.json`, which lists their files. Not with `partial` (a
    /// boundary needs both its cells). Default none.
    pub(crate) boundaries: Option<&'b [compactor_core::boundaries::Boundary]>,
}

impl Default for FileOptions<'_> {
    fn default() -> Self {
        Self {
            partial: false,
            csv: true,
            boundaries: None,
        }
    }
}

/// The category code of a cell not computed yet, in the pictures of a partial map.
const NOT_COMPUTED_CODE: u8 = 200;

/// The colour of a cell not computed yet: a dark grey, apart from unresolved's light grey.
pub(crate) const NOT_COMPUTED_COLOR: Rgb = Rgb::hex(0x707070);

/// [`write_outputs`] with the choices of `opts`.
pub(crate) fn write_outputs_with(
    out: &OutputDir,
    id: &MapIdentity,
    cells: &CellSet,
    info: &RunInfo,
    opts: &FileOptions,
) -> anyhow::Result<Summary> {
    let partial = opts.partial;
    if opts.boundaries.is_some() && (partial || id.sweep != SweepMode::None) {
        anyhow::bail!(
            "boundaries are refined only on a whole map without sweeps (a boundary lies between \
             two computed neighbours along frequency)"
        );
    }
    let mut summary = Summary::default();
    if opts.csv {
        summary
            .files
            .push(out.write_bytes("map.csv", &map_csv_as(id, cells, partial)?)?);
    }

    // Counts per direction.
    let edges = id.scenario.model() == "rocking";
    for dir in id.sweep.directions() {
        let mut counts: Vec<(Mode, usize)> = Mode::of_model(edges).map(|m| (m, 0)).collect();
        let mut doubles = counts.clone();
        for i in 0..id.num_cells() {
            let Some(c) = cells.get(&key(dir, i)) else {
                summary.not_computed += 1;
                continue;
            };
            count_cell(&mut counts, &mut doubles, &c.class);
            match c.class.mode {
                Mode::Unresolved => summary.unresolved += 1,
                Mode::Failed => {
                    summary.failed += 1;
                    if summary.first_error.is_none() {
                        summary.first_error = Some((i, c.class.error.clone().unwrap_or_default()));
                    }
                }
                _ => {}
            }
        }
        summary.counts.push((sweep_name(dir), counts));
        summary.double_impacts.push(doubles);
    }

    // Pictures.
    let axes = grid_axes(id);
    let per = axes.cell_count();
    let all_kn: Vec<f64> = cells.values().map(|c| c.class.peak_force_n / 1e3).collect();
    let (lo, hi) = finite_range(&all_kn);
    let dirs = id.sweep.directions();
    let computed = cells.len();
    let title = |what: &str, dir: Option<Sweep>, slice: &Slice| {
        let t = title(id, what, dir, slice);
        if partial {
            format!(
                "PARTIAL ({computed} of {} cells): {t}",
                id.num_cells() * dirs.len()
            )
        } else {
            t
        }
    };
    let mut categories = crate::plot::mode_categories_of(id.scenario.model() == "rocking");
    if partial {
        categories.push(Category {
            code: NOT_COMPUTED_CODE,
            label: "not computed".into(),
            color: NOT_COMPUTED_COLOR,
        });
    }
    let range_of = |slice: &Slice| slice.first..slice.first + per;
    for slice in slices(id) {
        for &dir in &dirs {
            let tag = if dirs.len() > 1 {
                format!("-{}", sweep_name(dir))
            } else {
                String::new()
            };
            let range = slice.first..slice.first + per;
            let modes = range
                .clone()
                .map(|i| mode_cell(cells.get(&key(dir, i))))
                .collect();
            let map = CategoryMap::new(axes.clone(), categories.clone(), modes).title(title(
                "operating modes",
                dir,
                &slice,
            ));
            summary
                .files
                .extend(map.save_in(out, &format!("modes{tag}{}", slice.suffix))?);
            let values = range
                .clone()
                .map(|i| {
                    cells
                        .get(&key(dir, i))
                        .map_or(f64::NAN, |c| c.class.peak_force_n / 1e3)
                })
                .collect();
            let mut vmap = ValueMap::new(axes.clone(), values, "peak F_b [kN]").title(title(
                "peak soil force",
                dir,
                &slice,
            ));
            if partial {
                let mask_of = range
                    .map(|i| (!cells.contains_key(&key(dir, i))).then_some(0))
                    .collect();
                vmap = vmap.masked(vec![(NOT_COMPUTED_COLOR, "not computed".into())], mask_of);
            }
            if lo < hi {
                vmap = vmap.range(lo, hi);
            }
            summary
                .files
                .extend(vmap.save_in(out, &format!("peak_force{tag}{}", slice.suffix))?);
            let of_slice: Vec<_> = range_of(&slice).map(|i| cells.get(&key(dir, i))).collect();
            for pic in &compaction::PICTURES {
                let map = compaction::value_map(pic, axes.clone(), &of_slice, cells, partial)
                    .title(title(pic.what, dir, &slice));
                summary
                    .files
                    .extend(map.save_in(out, &format!("{}{tag}{}", pic.stem, slice.suffix))?);
            }
        }
        if id.sweep == SweepMode::Both {
            let (up, down) = (Some(Sweep::Up), Some(Sweep::Down));
            let (mut differ, mut amplitude_only) = (0, 0);
            let hcells = (slice.first..slice.first + per)
                .map(|i| {
                    let (Some(a), Some(b)) = (cells.get(&key(up, i)), cells.get(&key(down, i)))
                    else {
                        return CategoryCell::new(NOT_COMPUTED_CODE);
                    };
                    let d = compare_sweeps(&a.class, &b.class);
                    differ += usize::from(d != SweepDifference::Same);
                    amplitude_only += usize::from(d == SweepDifference::Amplitude);
                    CategoryCell::new(match d {
                        SweepDifference::Same => 0,
                        SweepDifference::Period => 1,
                        SweepDifference::Mode => 2,
                        SweepDifference::Amplitude => 3,
                    })
                })
                .collect();
            *summary.hysteresis.get_or_insert(0) += differ;
            summary.hysteresis_amplitude += amplitude_only;
            let mut cats = vec![
                Category {
                    code: 0,
                    label: "same orbit".into(),
                    color: Rgb::hex(0xDDDDDD),
                },
                Category {
                    code: 3,
                    label: "amplitude differs (two orbits)".into(),
                    color: Rgb::hex(0x56B4E9),
                },
                Category {
                    code: 1,
                    label: "period differs".into(),
                    color: Rgb::hex(0xE69F00),
                },
                Category {
                    code: 2,
                    label: "mode differs".into(),
                    color: Rgb::hex(0xD55E00),
                },
            ];
            if partial {
                cats.push(Category {
                    code: NOT_COMPUTED_CODE,
                    label: "not computed".into(),
                    color: NOT_COMPUTED_COLOR,
                });
            }
            let map = CategoryMap::new(axes.clone(), cats, hcells).title(title(
                "up and down sweeps differ",
                None,
                &slice,
            ));
            summary
                .files
                .extend(map.save_in(out, &format!("hysteresis{}", slice.suffix))?);
        }
    }

    // The page with every cell's figures.
    let page_slices: Vec<(usize, String)> =
        slices(id).into_iter().map(|s| (s.first, s.fixed)).collect();
    let page = crate::html::map_page(id, cells, &summary, partial, &page_slices, opts.boundaries);
    summary
        .files
        .push(out.write_bytes("map.html", page.as_bytes())?);

    if let Some(b) = opts.boundaries {
        summary.files.extend(write_boundaries(out, id, cells, b)?);
    }

    // map.json last: it lists the other files. `counts` is per mode over the whole map; a
    // map with sweeps adds the same per direction under `counts_by_sweep`.
    let per_mode = |c: &[(Mode, usize)]| -> serde_json::Value {
        c.iter()
            .map(|(m, n)| (m.to_string(), json!(n)))
            .collect::<serde_json::Map<_, _>>()
            .into()
    };
    let rocking = id.scenario.model() == "rocking";
    let mut total_counts: Vec<(Mode, usize)> = Mode::of_model(rocking).map(|m| (m, 0)).collect();
    for (_, c) in &summary.counts {
        for (m, n) in c {
            if let Some(e) = total_counts.iter_mut().find(|(t, _)| t == m) {
                e.1 += n;
            }
        }
    }
    let by_sweep: Option<serde_json::Map<String, serde_json::Value>> =
        (summary.counts.len() > 1 || summary.counts.iter().any(|(d, _)| *d != "none")).then(|| {
            summary
                .counts
                .iter()
                .map(|(dir, c)| (dir.to_string(), per_mode(c)))
                .collect()
        });
    let files: Vec<String> = summary
        .files
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    let total = id.num_cells() * dirs.len();
    let mut doc = json!({
        "tool": "compactor",
        "tool_version": id.tool_version,
        "fingerprint": id.fingerprint(),
        "scenario": id.scenario,
        "axes": id.axes,
        "sweep": id.sweep,
        "tolerances": id.tolerances,
        "classify": id.classify,
        "partial": partial,
        "cells": total,
        "cells_not_computed": summary.not_computed,
        "counts": per_mode(&total_counts),
        "counts_by_sweep": by_sweep,
        "unresolved": summary.unresolved,
        "failed": summary.failed,
        "hysteresis_cells": summary.hysteresis,
        "hysteresis_amplitude_cells": summary.hysteresis.map(|_| summary.hysteresis_amplitude),
        "run": {
            "wall_time_s": info.wall_time_s,
            "threads": info.threads,
            "cells_computed": info.computed,
            "cells_per_s": if info.wall_time_s > 0.0 { info.computed as f64 / info.wall_time_s } else { 0.0 },
            "merged_from": info.merged_from,
        },
        "files": files,
    });
    if rocking {
        let mut doubles: Vec<(Mode, usize)> = Mode::of_model(true).map(|m| (m, 0)).collect();
        for c in &summary.double_impacts {
            for (m, n) in c {
                if let Some(e) = doubles.iter_mut().find(|(t, _)| t == m) {
                    e.1 += n;
                }
            }
        }
        doc["double_impact_counts"] = per_mode(&doubles);
    }
    summary
        .files
        .extend(out.write_files(&[crate::export::json("map.json", &doc)?])?);
    Ok(summary)
}

/// Counts `class` in its mode's entry of `counts`, and of `doubles` where it has the qualifier
/// double impact.
pub(crate) fn count_cell(
    counts: &mut [(Mode, usize)],
    doubles: &mut [(Mode, usize)],
    class: &SteadyState,
) {
    let double = class.edges.is_some_and(|e| e.double_impact);
    for (c, d) in counts.iter_mut().zip(doubles.iter_mut()) {
        if c.0 == class.mode {
            c.1 += 1;
            d.1 += usize::from(double);
        }
    }
}

/// The summary lines for stderr: counts per mode (non-zero ones), per direction.
pub(crate) fn describe_counts(summary: &Summary) -> Vec<String> {
    summary
        .counts
        .iter()
        .enumerate()
        .map(|(k, (dir, c))| {
            let doubles = |j: usize| {
                summary
                    .double_impacts
                    .get(k)
                    .and_then(|d| d.get(j))
                    .map_or(0, |e| e.1)
            };
            let list = c
                .iter()
                .enumerate()
                .filter(|(_, (_, n))| *n > 0)
                .map(|(j, (m, n))| match doubles(j) {
                    0 => format!("{} {n}", m.label()),
                    d => format!("{} {n} ({d} with double impact)", m.label()),
                })
                .collect::<Vec<_>>()
                .join(", ");
            if *dir == "none" {
                list
            } else {
                format!("sweep {dir}: {list}")
            }
        })
        .collect()
}

/// The mode picture's cell of a classification (`p` written in period-n cells), or the "not
/// computed" cell of a partial map.
fn mode_cell(c: Option<&MapCell>) -> CategoryCell {
    let Some(c) = c else {
        return CategoryCell::new(NOT_COMPUTED_CODE);
    };
    let cell = CategoryCell::new(mode_code(c.class.mode));
    match (c.class.mode, c.class.period) {
        (Mode::PeriodN, Some(p)) => cell.text(p.to_string()),
        _ => cell,
    }
}

/// Is `name` one of the names a map's output set can write ([`write_outputs_with`]):
/// `map.csv`, `map.json`, `map.html`, `boundaries.csv`, or a picture `modes`, `modes-up`,
/// `modes-down`, `peak_force`, `peak_force-up`, `peak_force-down`, `hysteresis`,
/// `modes-boundaries`, or a compaction value's `cmv`, `rmv`, `k_b`, `omega` (with `-up`,
/// `-down`), followed by the map's slice tags (`-k<i>`, `-x<j>-<i>`), as `.png` or
/// `.svg`? Nothing else: not a journal, not `modes-1.png` or `peak_force-20261218.svg`.
pub(crate) fn is_map_file(name: &str) -> bool {
    if matches!(name, "map.csv" | "map.json" | "map.html" | "boundaries.csv") {
        return true;
    }
    let Some(stem) = name
        .strip_suffix(".png")
        .or_else(|| name.strip_suffix(".svg"))
    else {
        return false;
    };
    const PICTURES: [&str; 20] = [
        "modes-boundaries",
        "modes-up",
        "modes-down",
        "modes",
        "peak_force-up",
        "peak_force-down",
        "peak_force",
        "hysteresis",
        "cmv-up",
        "cmv-down",
        "cmv",
        "rmv-up",
        "rmv-down",
        "rmv",
        "k_b-up",
        "k_b-down",
        "k_b",
        "omega-up",
        "omega-down",
        "omega",
    ];
    let digits = |d: &str| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit());
    PICTURES.iter().any(|base| {
        let rest = match stem.strip_prefix(base) {
            Some("") => return true,
            Some(rest) => rest,
            None => return false,
        };
        // Slice tags, any number of them: -k<i>, or -x<j>-<i>.
        let Some(rest) = rest.strip_prefix('-') else {
            return false;
        };
        let mut tokens = rest.split('-');
        while let Some(t) = tokens.next() {
            let ok = if let Some(i) = t.strip_prefix('k') {
                digits(i)
            } else if let Some(j) = t.strip_prefix('x') {
                digits(j) && tokens.next().is_some_and(digits)
            } else {
                false
            };
            if !ok {
                return false;
            }
        }
        true
    })
}

/// The files an earlier map in `dir` wrote, as its `map.json` lists them (`files`), that are a
/// map's names ([`is_map_file`]); empty without a readable `map.json`. What a new map in `dir`
/// does not write again of these is retired with its commit
/// ([`crate::output::OutputSet::commit_replacing`]): a run without `--boundaries` after one with
/// them leaves no `boundaries.csv` that describes the earlier run. Only these: a file that no map
/// of ours listed is never touched.
pub(crate) fn earlier_map_files(dir: &std::path::Path) -> Vec<String> {
    let Ok(bytes) = std::fs::read(dir.join("map.json")) else {
        return Vec::new();
    };
    let Ok(doc) = serde_json::from_slice::<serde_json::Value>(&bytes) else {
        return Vec::new();
    };
    doc["files"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|f| f.as_str())
        .filter(|f| is_map_file(f))
        .map(str::to_string)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_floats_are_shortest_and_exact() {
        assert_eq!(csv_float(30.0), "30");
        assert_eq!(csv_float(30.5), "30.5");
        assert_eq!(csv_float(2.5e7), "25000000");
        assert_eq!(csv_float(1.2345e-7), "1.2345e-7");
        assert_eq!(csv_float(f64::NAN), "");
        assert_eq!(csv_float(0.0), "0");
        let v = 1.0 / 3.0;
        assert_eq!(csv_float(v).parse::<f64>().unwrap().to_bits(), v.to_bits());
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_is_map_file() {
        use crate::mapping::files::is_map_file;
        assert!(is_map_file("boundaries.csv") && is_map_file("modes-boundaries-k3.svg"));
        assert!(is_map_file("peak_force-up-x0-2.png") && is_map_file("hysteresis-k1-x1-0.png"));
        for other in [
            "journal.jsonl",
            "modes-mine.png",
            "modes-1.png",
            "peak_force-20261218.svg",
            "modes-up-up.png",
            "hysteresis-up.png",
            "modes-x12.png",
            "notes.csv",
        ] {
            assert!(!is_map_file(other), "{other}");
        }
    }
}
