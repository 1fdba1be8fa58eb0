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
/// white patch at the first place near its marker that stays inside the plot and covers no
/// marker and no label placed before it; the later (more important) markers' labels are placed
/// first. A label pushed away from its marker by a crowd gets a leader line to it.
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
    let (xs, ys) = area.get_pixel_range();
    let bounds = (xs.start, ys.start, xs.end, ys.end);
    // Placed from the last marker back: the optimum is drawn last and labelled first.
    let rev = |v: &[(i32, i32)]| v.iter().rev().copied().collect::<Vec<_>>();
    let mut offsets = place_labels(&rev(&centres), &rev(&sizes), bounds);
    offsets.reverse();
    let area = chart.plotting_area();
    for ((m, (dx, dy)), (w, h)) in markers.iter().zip(offsets).zip(&sizes) {
        if m.label.is_empty() {
            continue;
        }
        // The box's nearest point to the marker: a box pushed beyond the ring of first places
        // (corners at CLEAR_PX diagonally) is joined to its marker.
        let (nx, ny) = (0.clamp(dx, dx + w), 0.clamp(dy, dy + h));
        let d = f64::from(nx * nx + ny * ny).sqrt();
        if d > 1.5 * f64::from(CLEAR_PX) {
            let s = f64::from(CLEAR_PX) / d;
            let from = ((f64::from(nx) * s) as i32, (f64::from(ny) * s) as i32);
            let leader = EmptyElement::at((m.x, m.y))
                + PathElement::new(vec![from, (nx, ny)], BLACK.stroke_width(1));
            area.draw(&leader).map_err(plot_err)?;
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

/// How far out a label may be pushed from its marker's ring, px, in steps of [`STEP_PX`].
const REACH_PX: i32 = 120;
/// The step of the search outwards, px.
const STEP_PX: i32 = 10;

/// The offset of each label's top-left corner from its marker's centre, px: the first place
/// whose box (`sizes`, px) lies inside `bounds` (left, top, right, bottom, px) and overlaps no
/// marker's disc and no box placed before it. Tried in order: upper right, lower right, upper
/// left, lower left of the marker's ring, then right, left, above, below, then all eight a step
/// further out each time. When none is free, the first inside the bounds, else upper right.
fn place_labels(
    centres: &[(i32, i32)],
    sizes: &[(i32, i32)],
    bounds: (i32, i32, i32, i32),
) -> Vec<(i32, i32)> {
    let overlaps = |a: (i32, i32, i32, i32), b: (i32, i32, i32, i32)| {
        a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
    };
    let inside = |b: (i32, i32, i32, i32)| {
        bounds.0 <= b.0 && b.2 <= bounds.2 && bounds.1 <= b.1 && b.3 <= bounds.3
    };
    let mut placed: Vec<(i32, i32, i32, i32)> = Vec::new();
    let mut out = Vec::with_capacity(centres.len());
    for (&(x, y), &(w, h)) in centres.iter().zip(sizes) {
        let candidates: Vec<(i32, i32)> = (0..)
            .map(|k| CLEAR_PX + k * STEP_PX)
            .take_while(|&r| r <= CLEAR_PX + REACH_PX)
            .flat_map(|r| {
                [
                    (r, -r - h),
                    (r, r),
                    (-r - w, -r - h),
                    (-r - w, r),
                    (r, -h / 2),
                    (-r - w, -h / 2),
                    (-w / 2, -r - h),
                    (-w / 2, r),
                ]
            })
            .collect();
        let at = |(dx, dy): (i32, i32)| (x + dx, y + dy, x + dx + w, y + dy + h);
        let free = |&c: &(i32, i32)| {
            let b = at(c);
            inside(b)
                && !placed.iter().any(|p| overlaps(*p, b))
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
            .or_else(|| candidates.iter().copied().find(|&c| inside(at(c))))
            .unwrap_or(candidates[0]);
        placed.push(at((dx, dy)));
        out.push((dx, dy));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plot area far larger than the markers' neighbourhood.
    const WIDE: (i32, i32, i32, i32) = (0, 0, 2000, 2000);

    fn boxes(
        centres: &[(i32, i32)],
        sizes: &[(i32, i32)],
        bounds: (i32, i32, i32, i32),
    ) -> Vec<(i32, i32, i32, i32)> {
        place_labels(centres, sizes, bounds)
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
        assert_clear(&centres, &boxes(&centres, &sizes, WIDE), WIDE);
    }

    /// Each label box inside `bounds`, over no marker's disc and over no other label.
    fn assert_clear(
        centres: &[(i32, i32)],
        b: &[(i32, i32, i32, i32)],
        bounds: (i32, i32, i32, i32),
    ) {
        for (i, a) in b.iter().enumerate() {
            let inside = bounds.0 <= a.0 && a.2 <= bounds.2 && bounds.1 <= a.1 && a.3 <= bounds.3;
            assert!(inside, "label {i} {a:?} outside the plot {bounds:?}");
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

    /// `optimize --scenario frame1 --freq 30..60 --m-a 0..2000` (no power limit): the optimum
    /// and the next three sit in the plot's upper right corner, 13 px apart, where no label
    /// fits beside its own marker; the labels went over the markers and out of the plot.
    #[test]
    fn labels_of_markers_crowded_in_a_corner_stay_inside_the_plot_and_off_the_markers() {
        // The optimum, #2, #3, #4 (labelled in this order); the plot area of a 1150 px picture.
        let centres = [(920, 67), (907, 67), (920, 81), (893, 67)];
        let sizes = [(70, 16), (12, 16), (12, 16), (12, 16)];
        let plot = (97, 38, 946, 651);
        assert_clear(&centres, &boxes(&centres, &sizes, plot), plot);
    }

    #[test]
    fn a_lone_label_sits_to_the_upper_right() {
        assert_eq!(
            place_labels(&[(100, 100)], &[(20, 16)], WIDE),
            [(CLEAR_PX, -CLEAR_PX - 16)]
        );
    }
}
