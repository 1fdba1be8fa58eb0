//! [`Marker`]: a labelled point drawn on top of a heat map (an optimum, the next best points).

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{plot_err, LABEL_PX};
use super::{Rgb, FONT};

/// How a marker is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum MarkerShape {
    /// A filled star-like cross in a ring: the point that matters most.
    Star,
    /// An open circle.
    Circle,
}

/// A point in data coordinates with a shape, a colour and a short label beside it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Marker {
    /// x in data units (e.g. Hz).
    pub(crate) x: f64,
    /// y in data units (e.g. kg).
    pub(crate) y: f64,
    /// The shape.
    pub(crate) shape: MarkerShape,
    /// Its colour (drawn with a contrasting outline).
    pub(crate) color: Rgb,
    /// Text to the upper right, e.g. `1` or `optimum`.
    pub(crate) label: String,
}

impl Marker {
    /// A marker at (`x`, `y`).
    pub(crate) fn new(
        x: f64,
        y: f64,
        shape: MarkerShape,
        color: Rgb,
        label: impl Into<String>,
    ) -> Self {
        Self {
            x,
            y,
            shape,
            color,
            label: label.into(),
        }
    }
}

/// Draws `markers` on `chart`, in order (later ones on top), then their labels, each on a
/// white patch at the first of four places beside its marker that covers no marker and no
/// label placed before it, so a label near another marker stays readable.
pub(crate) fn draw_markers<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    markers: &[Marker],
) -> anyhow::Result<()> {
    let text = TextStyle::from((FONT, LABEL_PX + 2))
        .pos(Pos::new(HPos::Left, VPos::Top))
        .color(&BLACK);
    let area = chart.plotting_area();
    for m in markers {
        let p = (m.x, m.y);
        let c = m.color.color();
        match m.shape {
            MarkerShape::Star => {
                area.draw(&Circle::new(p, 11, WHITE.filled()))
                    .map_err(plot_err)?;
                area.draw(&Circle::new(p, 11, BLACK.stroke_width(2)))
                    .map_err(plot_err)?;
                area.draw(&Circle::new(p, 6, c.filled()))
                    .map_err(plot_err)?;
            }
            MarkerShape::Circle => {
                area.draw(&Circle::new(p, 8, WHITE.stroke_width(4)))
                    .map_err(plot_err)?;
                area.draw(&Circle::new(p, 8, c.stroke_width(2)))
                    .map_err(plot_err)?;
            }
        }
    }
    let centres: Vec<(i32, i32)> = markers
        .iter()
        .map(|m| chart.backend_coord(&(m.x, m.y)))
        .collect();
    let mut sizes = Vec::with_capacity(markers.len());
    for m in markers {
        let (w, h) = area.estimate_text_size(&m.label, &text).map_err(plot_err)?;
        sizes.push((w as i32 + 4, h as i32 + 2));
    }
    let offsets = place_labels(&centres, &sizes);
    let area = chart.plotting_area();
    for ((m, (dx, dy)), (w, h)) in markers.iter().zip(offsets).zip(&sizes) {
        if m.label.is_empty() {
            continue;
        }
        let label = EmptyElement::at((m.x, m.y))
            + Rectangle::new([(dx, dy), (dx + w, dy + h)], WHITE.mix(0.85).filled())
            + Text::new(m.label.clone(), (dx + 2, dy + 1), text.clone());
        area.draw(&label).map_err(plot_err)?;
    }
    Ok(())
}

/// Marker radius (with its outline) kept clear of labels, px.
const CLEAR_PX: i32 = 12;

/// The offset of each label's top-left corner from its marker's centre, px: the first of
/// upper right, lower right, upper left and lower left whose box (`sizes`, px) overlaps no
/// marker's disc and no box placed before it; upper right when none is free.
fn place_labels(centres: &[(i32, i32)], sizes: &[(i32, i32)]) -> Vec<(i32, i32)> {
    let overlaps = |a: (i32, i32, i32, i32), b: (i32, i32, i32, i32)| {
        a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
    };
    let mut placed: Vec<(i32, i32, i32, i32)> = Vec::new();
    let mut out = Vec::with_capacity(centres.len());
    for (&(x, y), &(w, h)) in centres.iter().zip(sizes) {
        let candidates = [
            (CLEAR_PX, -CLEAR_PX - h),
            (CLEAR_PX, CLEAR_PX),
            (-CLEAR_PX - w, -CLEAR_PX - h),
            (-CLEAR_PX - w, CLEAR_PX),
        ];
        let free = |&(dx, dy): &(i32, i32)| {
            let b = (x + dx, y + dy, x + dx + w, y + dy + h);
            !placed.iter().any(|p| overlaps(*p, b))
                && !centres.iter().any(|&(cx, cy)| {
                    overlaps(
                        (cx - CLEAR_PX, cy - CLEAR_PX, cx + CLEAR_PX, cy + CLEAR_PX),
                        b,
                    )
                })
        };
        let (dx, dy) = candidates
            .iter()
            .copied()
            .find(|c| free(c))
            .unwrap_or(candidates[0]);
        placed.push((x + dx, y + dy, x + dx + w, y + dy + h));
        out.push((dx, dy));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxes(centres: &[(i32, i32)], sizes: &[(i32, i32)]) -> Vec<(i32, i32, i32, i32)> {
        place_labels(centres, sizes)
            .iter()
            .zip(centres.iter().zip(sizes))
            .map(|(&(dx, dy), (&(x, y), &(w, h)))| (x + dx, y + dy, x + dx + w, y + dy + h))
            .collect()
    }

    /// `optimize --scenario frame1 --freq 30..60 --m-a 0..2000 --max-power-kw 8`: the next best
    /// points 4 and 2 sit within 15 px of the optimum, whose marker hid the label "4".
    #[test]
    fn labels_of_crowded_markers_cover_no_marker_and_no_other_label() {
        let centres = [(375, 109), (336, 235), (389, 80), (389, 95)];
        let sizes = [(12, 16), (12, 16), (12, 16), (70, 16)];
        let b = boxes(&centres, &sizes);
        for (i, a) in b.iter().enumerate() {
            for (j, c) in centres.iter().enumerate() {
                let disc = (
                    c.0 - CLEAR_PX,
                    c.1 - CLEAR_PX,
                    c.0 + CLEAR_PX,
                    c.1 + CLEAR_PX,
                );
                let apart = a.2 <= disc.0 || disc.2 <= a.0 || a.3 <= disc.1 || disc.3 <= a.1;
                assert!(apart, "label {i} {a:?} covers marker {j} {c:?}");
            }
            for (j, o) in b.iter().enumerate().skip(i + 1) {
                let apart = a.2 <= o.0 || o.2 <= a.0 || a.3 <= o.1 || o.3 <= a.1;
                assert!(apart, "labels {i} {a:?} and {j} {o:?} overlap");
            }
        }
    }

    #[test]
    fn a_lone_label_sits_to_the_upper_right() {
        assert_eq!(
            place_labels(&[(100, 100)], &[(20, 16)]),
            [(CLEAR_PX, -CLEAR_PX - 16)]
        );
    }
}
