//! `boundaries.csv` and the mode pictures with the refined boundaries drawn over them.

use std::path::PathBuf;

use super::{csv_float, grid_axes, mode_cell, slices, title};
use crate::journal::{key, CellSet, MapIdentity};
use crate::output::OutputDir;
use crate::plot::{CategoryMap, Figure};

/// The bytes of `boundaries.csv`: one row per label change, with the lower cell's coordinates
/// (every axis), the refined first-axis location, the labels on its two sides, and whether
/// every change between the two cells was found (`resolved`, with a `note` on why not).
pub(crate) fn boundaries_csv(
    id: &MapIdentity,
    boundaries: &[compactor_core::boundaries::Boundary],
) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let first = &id.axes[0].name;
    let mut header: Vec<String> = id.axes.iter().skip(1).map(|a| a.name.clone()).collect();
    header.extend([
        format!("{first}_below"),
        format!("{first}_above"),
        format!("boundary_{first}"),
        format!("bracket_lo_{first}"),
        format!("bracket_hi_{first}"),
        "mode_below".into(),
        "mode_above".into(),
        "kind".into(),
        "method".into(),
        "period_below".into(),
        "period_above".into(),
        "changes_in_bracket".into(),
        "resolved".into(),
        "note".into(),
    ]);
    w.write_record(&header)?;
    for b in boundaries {
        let mut row: Vec<String> = b.coords.iter().skip(1).map(|v| csv_float(*v)).collect();
        let above = id.coords(b.cell + 1)[0];
        row.extend([
            csv_float(b.coords[0]),
            csv_float(above),
            csv_float(b.at),
            csv_float(b.bracket[0]),
            csv_float(b.bracket[1]),
            b.below.to_string(),
            b.above.to_string(),
            b.kind.to_string(),
            b.method.to_string(),
            b.period_below.map_or_else(String::new, |p| p.to_string()),
            b.period_above.map_or_else(String::new, |p| p.to_string()),
            b.changes_in_bracket.to_string(),
            b.incomplete.is_none().to_string(),
            b.incomplete.map_or_else(String::new, |i| i.to_string()),
        ]);
        w.write_record(&row)?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}

/// The position of a boundary's kind in [`segment_kinds`].
pub(crate) fn kind_index(kind: compactor_core::boundaries::BoundaryKind) -> usize {
    use compactor_core::boundaries::BoundaryKind;
    use compactor_core::continuation::SpecialKind;
    match kind {
        BoundaryKind::Bifurcation(SpecialKind::PeriodDoubling) => 0,
        BoundaryKind::Bifurcation(SpecialKind::Fold) => 1,
        BoundaryKind::Bifurcation(SpecialKind::NeimarkSacker) => 2,
        BoundaryKind::Bifurcation(SpecialKind::Grazing) => 3,
        _ => 4,
    }
}

/// How each kind of boundary is drawn in `modes-boundaries`: black for the bifurcations the
/// continued orbit located (solid, long and short dashes), white for grazing and for a change
/// found by bisection, so each reads on every mode colour and apart from the others.
pub(crate) fn segment_kinds() -> Vec<crate::plot::SegmentKind> {
    let kind = |label: &str, color: u32, dash| crate::plot::SegmentKind {
        label: label.to_string(),
        color: crate::plot::Rgb::hex(color),
        dash,
    };
    vec![
        kind("period doubling", 0x000000, None),
        kind("fold (a jump)", 0x000000, Some((9, 5))),
        kind("Neimark-Sacker (a beat)", 0x000000, Some((3, 3))),
        kind("grazing (lift-off)", 0xFFFFFF, None),
        kind("other change (bisection)", 0xFFFFFF, Some((6, 4))),
    ]
}

/// Writes `boundaries.csv` and, per slice, `modes-boundaries{slice}.png/.svg`: the mode picture
/// with each refined boundary drawn as a line at its location across its row. For a map
/// without sweeps (`cells` complete).
pub(crate) fn write_boundaries(
    out: &OutputDir,
    id: &MapIdentity,
    cells: &CellSet,
    boundaries: &[compactor_core::boundaries::Boundary],
) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = vec![out.write_bytes("boundaries.csv", &boundaries_csv(id, boundaries)?)?];
    let axes = grid_axes(id);
    let per = axes.cell_count();
    let ny = axes.y.len();
    // Half the row height in data units, for the segments.
    let half = |iy: usize| -> (f64, f64) {
        let y = &axes.y;
        if ny < 2 {
            return (y[0] - 0.5, y[0] + 0.5);
        }
        let lo = if iy == 0 {
            y[0] - 0.5 * (y[1] - y[0])
        } else {
            0.5 * (y[iy - 1] + y[iy])
        };
        let hi = if iy + 1 == ny {
            y[ny - 1] + 0.5 * (y[ny - 1] - y[ny - 2])
        } else {
            0.5 * (y[iy] + y[iy + 1])
        };
        (lo, hi)
    };
    for slice in slices(id) {
        let range = slice.first..slice.first + per;
        let modes = range
            .clone()
            .map(|i| mode_cell(cells.get(&key(None, i))))
            .collect();
        let nx = axes.x.len();
        let segments = boundaries
            .iter()
            .filter(|b| range.contains(&b.cell))
            .map(|b| {
                let iy = (b.cell - slice.first) / nx;
                let (y0, y1) = half(iy);
                ([(b.at, y0), (b.at, y1)], kind_index(b.kind))
            })
            .collect();
        let map = CategoryMap::new(axes.clone(), crate::plot::mode_categories(), modes)
            .segments(segments, segment_kinds())
            .title(title(
                id,
                "operating modes, boundaries refined to 0.01 Hz",
                None,
                &slice,
            ));
        files.extend(map.save_in(out, &format!("modes-boundaries{}", slice.suffix))?);
    }
    Ok(files)
}
