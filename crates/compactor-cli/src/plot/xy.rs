//! [`XyPlot`]: curves of y over x (not time), plus thin connector segments; for orbits (vertical
//! over horizontal displacement) with grey lines joining time-equivalent points.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{draw_legend, finite_runs, frame, padded_range, plot_err, xy_chart};
use super::{Figure, Rgb, PALETTE};

/// One named curve through the points `(x[i], y[i])` in order (`NaN` leaves a gap).
#[derive(Debug, Clone)]
pub(crate) struct Curve {
    /// Legend entry.
    pub(crate) name: String,
    /// x values.
    pub(crate) x: Vec<f64>,
    /// y values, one per x.
    pub(crate) y: Vec<f64>,
    /// Colour; `None` takes [`PALETTE`] by position.
    pub(crate) color: Option<Rgb>,
}

impl Curve {
    /// A curve in the palette's colour for its position.
    pub(crate) fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            x,
            y,
            color: None,
        }
    }

    /// The same curve in `color`.
    pub(crate) fn color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }
}

/// Curves over one pair of axes, with connector polylines drawn thin and grey underneath.
#[derive(Debug, Clone)]
pub(crate) struct XyPlot {
    /// Title on top, if any.
    pub(crate) title: Option<String>,
    /// x axis label with unit.
    pub(crate) x_label: String,
    /// y axis label with unit.
    pub(crate) y_label: String,
    /// The curves, drawn in order, listed in the legend.
    pub(crate) curves: Vec<Curve>,
    /// Thin grey polylines (each a list of points), e.g. joining the front, centre and rear
    /// positions at one instant.
    pub(crate) connectors: Vec<Vec<(f64, f64)>>,
    /// Width and height in pixels; default 1000 × 750.
    pub(crate) size: Option<(u32, u32)>,
}

impl XyPlot {
    /// An empty plot with axis labels.
    pub(crate) fn new(x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: None,
            x_label: x_label.into(),
            y_label: y_label.into(),
            curves: Vec::new(),
            connectors: Vec::new(),
            size: None,
        }
    }

    /// Sets the title.
    pub(crate) fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Adds a curve.
    pub(crate) fn curve(mut self, c: Curve) -> Self {
        self.curves.push(c);
        self
    }

    /// Adds a connector polyline.
    pub(crate) fn connector(mut self, points: Vec<(f64, f64)>) -> Self {
        self.connectors.push(points);
        self
    }

    fn check(&self) -> anyhow::Result<()> {
        for c in &self.curves {
            if c.x.len() != c.y.len() {
                anyhow::bail!(
                    "curve `{}`: {} x values but {} y values",
                    c.name,
                    c.x.len(),
                    c.y.len()
                );
            }
        }
        Ok(())
    }
}

impl Figure for XyPlot {
    fn size(&self) -> (u32, u32) {
        self.size.unwrap_or((1000, 750))
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        self.check()?;
        let area = frame(root, self.title.as_deref())?;
        let xs = self.curves.iter().flat_map(|c| c.x.iter());
        let ys = self.curves.iter().flat_map(|c| c.y.iter());
        let x = padded_range(xs, 0.05);
        let y = padded_range(ys, 0.08);
        let mut chart = xy_chart(&area, x, y, &self.x_label, &self.y_label)?;
        let grey = RGBColor(150, 150, 150).stroke_width(1);
        for c in &self.connectors {
            let pts: Vec<(f64, f64)> = c
                .iter()
                .copied()
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .collect();
            if pts.len() >= 2 {
                chart
                    .draw_series(std::iter::once(PathElement::new(pts, grey)))
                    .map_err(plot_err)?;
            }
        }
        for (i, c) in self.curves.iter().enumerate() {
            let color = c.color.unwrap_or(PALETTE[i % PALETTE.len()]).color();
            let style = color.stroke_width(2);
            let mut runs = finite_runs(&c.x, &c.y).into_iter();
            let first = runs.next().unwrap_or_default();
            chart
                .draw_series(LineSeries::new(first, style))
                .map_err(plot_err)?
                .label(c.name.as_str())
                .legend(move |(lx, ly)| PathElement::new(vec![(lx, ly), (lx + 24, ly)], style));
            for run in runs {
                chart
                    .draw_series(LineSeries::new(run, style))
                    .map_err(plot_err)?;
            }
        }
        if !self.curves.is_empty() {
            draw_legend(&mut chart)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::{check_png, check_svg};
    use super::*;

    #[test]
    fn orbit_like_plot_png_and_svg() {
        let n = 200;
        let ang: Vec<f64> = (0..n).map(|i| i as f64 * 0.05).collect();
        let x: Vec<f64> = ang.iter().map(|a| a.cos()).collect();
        let y: Vec<f64> = ang.iter().map(|a| 0.5 * a.sin()).collect();
        let x2: Vec<f64> = x.iter().map(|v| v + 3.0).collect();
        let fig = XyPlot::new("horizontal [mm]", "vertical [mm]")
            .title("orbit")
            .curve(Curve::new("front", x2.clone(), y.clone()))
            .curve(Curve::new("centre", x.clone(), y.clone()))
            .connector(vec![(x[0], y[0]), (x2[0], y[0])]);
        check_png(&fig, &[PALETTE[0], PALETTE[1], Rgb(150, 150, 150)]);
        check_svg(
            &fig,
            &["horizontal [mm]", "vertical [mm]", "front", "orbit"],
        );
    }
}
