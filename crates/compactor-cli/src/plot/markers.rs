//! [`Marker`]: a labelled point drawn on top of a heat map (an optimum, the next best points).

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{plot_err, LABEL_PX};
use super::{Rgb, FONT};

/// How a marker is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerShape {
    /// A filled star-like cross in a ring: the point that matters most.
    Star,
    /// An open circle.
    Circle,
}

/// A point in data coordinates with a shape, a colour and a short label beside it.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// x in data units (e.g. Hz).
    pub x: f64,
    /// y in data units (e.g. kg).
    pub y: f64,
    /// The shape.
    pub shape: MarkerShape,
    /// Its colour (drawn with a contrasting outline).
    pub color: Rgb,
    /// Text to the upper right, e.g. `1` or `optimum`.
    pub label: String,
}

impl Marker {
    /// A marker at (`x`, `y`).
    pub fn new(x: f64, y: f64, shape: MarkerShape, color: Rgb, label: impl Into<String>) -> Self {
        Self {
            x,
            y,
            shape,
            color,
            label: label.into(),
        }
    }
}

/// Draws `markers` on `chart`, in order (later ones on top).
pub(crate) fn draw_markers<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    markers: &[Marker],
) -> anyhow::Result<()> {
    let area = chart.plotting_area();
    let text = TextStyle::from((FONT, LABEL_PX + 2))
        .pos(Pos::new(HPos::Left, VPos::Bottom))
        .color(&BLACK);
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
        if !m.label.is_empty() {
            let label = EmptyElement::at(p) + Text::new(m.label.clone(), (12, -8), text.clone());
            area.draw(&label).map_err(plot_err)?;
        }
    }
    Ok(())
}
