//! [`Scatter`]: point sets in distinct colours, e.g. a bifurcation diagram with an up-sweep and
//! a down-sweep (x = frequency, y = a stroboscopic value), with optional curves (solid or
//! dashed: the continued branches) and labelled markers (their special points) on top.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{draw_legend, frame, padded_range, plot_err, xy_chart};
use super::markers::{draw_markers, Marker};
use super::{Figure, Rgb, PALETTE};

/// A line through its points in order (a `NaN` y breaks it), solid or dashed.
#[derive(Debug, Clone)]
pub struct BranchLine {
    /// Legend entry; curves with the same name share one legend line (only the first is listed).
    pub name: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values, one per x.
    pub y: Vec<f64>,
    /// Colour.
    pub color: Rgb,
    /// Dashed (an unstable branch) rather than solid.
    pub dashed: bool,
}

/// One set of points with its legend name.
#[derive(Debug, Clone)]
pub struct PointSet<'a> {
    /// Legend entry, e.g. `sweep up`.
    pub name: String,
    /// x values.
    pub x: &'a [f64],
    /// y values, one per x; points with a non-finite coordinate are skipped.
    pub y: &'a [f64],
    /// Colour; `None` takes [`PALETTE`] by position (blue, then vermillion).
    pub color: Option<Rgb>,
}

impl<'a> PointSet<'a> {
    /// A point set in the palette's colour for its position.
    pub fn new(name: impl Into<String>, x: &'a [f64], y: &'a [f64]) -> Self {
        Self {
            name: name.into(),
            x,
            y,
            color: None,
        }
    }

    /// The same set in `color`.
    pub fn color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }
}

/// A scatter plot of one or more point sets, drawn in order (later sets on top).
#[derive(Debug, Clone)]
pub struct Scatter<'a> {
    /// Title on top, if any.
    pub title: Option<String>,
    /// x axis label with unit, e.g. `f [Hz]`.
    pub x_label: String,
    /// y axis label with unit, e.g. `peak F_b [kN]`.
    pub y_label: String,
    /// The point sets.
    pub sets: Vec<PointSet<'a>>,
    /// Lines, drawn over the point sets.
    pub lines: Vec<BranchLine>,
    /// Markers, drawn last.
    pub markers: Vec<Marker>,
    /// A horizontal reference line at this y (e.g. |μ| = 1), if any.
    pub reference_y: Option<f64>,
    /// Marker radius in pixels; default 2 (small, for thousands of points).
    pub point_radius: u32,
    /// Width and height in pixels; default 1100 × 700.
    pub size: Option<(u32, u32)>,
}

impl<'a> Scatter<'a> {
    /// An empty scatter plot with axis labels.
    pub fn new(x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: None,
            x_label: x_label.into(),
            y_label: y_label.into(),
            sets: Vec::new(),
            lines: Vec::new(),
            markers: Vec::new(),
            reference_y: None,
            point_radius: 2,
            size: None,
        }
    }

    /// Sets the title.
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Adds a point set.
    pub fn set(mut self, s: PointSet<'a>) -> Self {
        self.sets.push(s);
        self
    }

    /// Adds a line.
    pub fn line(mut self, c: BranchLine) -> Self {
        self.lines.push(c);
        self
    }

    /// Adds markers.
    pub fn markers(mut self, m: Vec<Marker>) -> Self {
        self.markers.extend(m);
        self
    }

    /// Draws a horizontal reference line at `y`.
    pub fn reference(mut self, y: f64) -> Self {
        self.reference_y = Some(y);
        self
    }

    fn check(&self) -> anyhow::Result<()> {
        for c in &self.lines {
            if c.x.len() != c.y.len() {
                anyhow::bail!(
                    "line `{}`: {} x values but {} y values",
                    c.name,
                    c.x.len(),
                    c.y.len()
                );
            }
        }
        for s in &self.sets {
            if s.x.len() != s.y.len() {
                anyhow::bail!(
                    "point set `{}`: {} x values but {} y values",
                    s.name,
                    s.x.len(),
                    s.y.len()
                );
            }
        }
        Ok(())
    }
}

impl Figure for Scatter<'_> {
    fn size(&self) -> (u32, u32) {
        self.size.unwrap_or((1100, 700))
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        self.check()?;
        let area = frame(root, self.title.as_deref())?;
        let x = padded_range(
            self.sets
                .iter()
                .flat_map(|s| s.x.iter())
                .chain(self.lines.iter().flat_map(|c| c.x.iter())),
            0.02,
        );
        let y = padded_range(
            self.sets
                .iter()
                .flat_map(|s| s.y.iter())
                .chain(self.lines.iter().flat_map(|c| c.y.iter()))
                .chain(self.reference_y.iter()),
            0.05,
        );
        let mut chart = xy_chart(&area, x, y, &self.x_label, &self.y_label)?;
        if let Some(r) = self.reference_y {
            chart
                .draw_series(LineSeries::new([(x.0, r), (x.1, r)], BLACK.mix(0.5)))
                .map_err(plot_err)?;
        }
        let r = self.point_radius as i32;
        for (i, s) in self.sets.iter().enumerate() {
            let color = s.color.unwrap_or(PALETTE[i % PALETTE.len()]).color();
            let points =
                s.x.iter()
                    .zip(s.y)
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .map(|(&x, &y)| Circle::new((x, y), r, color.filled()));
            chart
                .draw_series(points)
                .map_err(plot_err)?
                .label(s.name.as_str())
                .legend(move |(lx, ly)| Circle::new((lx + 10, ly), 4, color.filled()));
        }
        let mut listed: Vec<&str> = Vec::new();
        for c in &self.lines {
            let color = c.color.color();
            let style = ShapeStyle::from(&color).stroke_width(2);
            // Runs of finite points, each drawn on its own.
            let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for (&x, &y) in c.x.iter().zip(&c.y) {
                if x.is_finite() && y.is_finite() {
                    runs.last_mut().expect("one run").push((x, y));
                } else if !runs.last().expect("one run").is_empty() {
                    runs.push(Vec::new());
                }
            }
            let first = !listed.contains(&c.name.as_str());
            for (k, run) in runs.into_iter().filter(|r| !r.is_empty()).enumerate() {
                let drawn = if c.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(run, 6, 4, style))
                        .map_err(plot_err)?
                } else {
                    chart
                        .draw_series(LineSeries::new(run, style))
                        .map_err(plot_err)?
                };
                if first && k == 0 && !c.name.is_empty() {
                    let dashed = c.dashed;
                    drawn.label(c.name.as_str()).legend(move |(lx, ly)| {
                        if dashed {
                            PathElement::new(vec![(lx, ly), (lx + 8, ly)], style)
                        } else {
                            PathElement::new(vec![(lx, ly), (lx + 20, ly)], style)
                        }
                    });
                }
            }
            if first {
                listed.push(c.name.as_str());
            }
        }
        draw_markers(&mut chart, &self.markers)?;
        draw_legend(&mut chart)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::{check_png, check_svg};
    use super::*;

    #[test]
    fn two_sweeps_in_two_colours() {
        let f: Vec<f64> = (0..400).map(|i| 20.0 + i as f64 * 0.125).collect();
        let up: Vec<f64> = f.iter().map(|f| (f * 0.3).sin() * 20.0 + 30.0).collect();
        let down: Vec<f64> = f.iter().map(|f| (f * 0.3).cos() * 20.0 + 30.0).collect();
        let fig = Scatter::new("f [Hz]", "peak F_b [kN]")
            .title("bifurcation")
            .set(PointSet::new("sweep up", &f, &up))
            .set(PointSet::new("sweep down", &f, &down));
        check_png(&fig, &[PALETTE[0], PALETTE[1]]);
        check_svg(&fig, &["f [Hz]", "peak F_b [kN]", "sweep up", "sweep down"]);
    }
}
