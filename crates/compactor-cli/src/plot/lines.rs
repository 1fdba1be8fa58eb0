//! [`LinePlot`]: named series over a shared x axis (time), on one or more stacked panels.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{
    draw_legend, finite_runs, frame, padded_range, plot_err, tick_fn, DESC_PX, LABEL_PX,
};
use super::{Figure, Rgb, FONT, PALETTE};

/// One named line: `y` over `x` (same length; `NaN` in `y` leaves a gap).
#[derive(Debug, Clone)]
pub struct Series<'a> {
    /// Legend entry, e.g. `F_b`.
    pub name: String,
    /// x values (time in s), increasing.
    pub x: &'a [f64],
    /// y values, one per x.
    pub y: &'a [f64],
    /// Line colour; `None` takes the next colour of [`PALETTE`].
    pub color: Option<Rgb>,
}

impl<'a> Series<'a> {
    /// A series with the palette's colour for its position.
    pub fn new(name: impl Into<String>, x: &'a [f64], y: &'a [f64]) -> Self {
        Self {
            name: name.into(),
            x,
            y,
            color: None,
        }
    }

    /// The same series in `color`.
    pub fn color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }
}

/// One panel: a y axis (label with unit) and its series.
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// y axis label with unit, e.g. `force [kN]`.
    pub y_label: String,
    /// The lines, drawn in order, listed in the legend.
    pub series: Vec<Series<'a>>,
}

impl<'a> Panel<'a> {
    /// An empty panel with a y label.
    pub fn new(y_label: impl Into<String>) -> Self {
        Self {
            y_label: y_label.into(),
            series: Vec::new(),
        }
    }

    /// Adds a series.
    pub fn series(mut self, s: Series<'a>) -> Self {
        self.series.push(s);
        self
    }
}

/// Panels stacked top to bottom over one x range; the x label under the bottom panel.
#[derive(Debug, Clone)]
pub struct LinePlot<'a> {
    /// Title on top, if any.
    pub title: Option<String>,
    /// x axis label with unit, e.g. `t [s]`.
    pub x_label: String,
    /// The panels, top first.
    pub panels: Vec<Panel<'a>>,
    /// Width and height in pixels; default 1000 × (110 + 300 per panel).
    pub size: Option<(u32, u32)>,
}

impl<'a> LinePlot<'a> {
    /// An empty plot with an x label.
    pub fn new(x_label: impl Into<String>) -> Self {
        Self {
            title: None,
            x_label: x_label.into(),
            panels: Vec::new(),
            size: None,
        }
    }

    /// Sets the title.
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Adds a panel below the others.
    pub fn panel(mut self, p: Panel<'a>) -> Self {
        self.panels.push(p);
        self
    }

    /// Sets the size in pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = Some((width, height));
        self
    }

    fn check(&self) -> anyhow::Result<()> {
        if self.panels.is_empty() {
            anyhow::bail!("line plot `{}` has no panels", self.x_label);
        }
        for p in &self.panels {
            for s in &p.series {
                if s.x.len() != s.y.len() {
                    anyhow::bail!(
                        "series `{}`: {} x values but {} y values",
                        s.name,
                        s.x.len(),
                        s.y.len()
                    );
                }
            }
        }
        Ok(())
    }

    fn x_range(&self) -> (f64, f64) {
        let xs = self
            .panels
            .iter()
            .flat_map(|p| p.series.iter().flat_map(|s| s.x.iter()));
        padded_range(xs, 0.0)
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: &Panel,
        x: (f64, f64),
        bottom: bool,
    ) -> anyhow::Result<()> {
        let y = padded_range(panel.series.iter().flat_map(|s| s.y.iter()), 0.05);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(if bottom { 50 } else { 28 })
            .y_label_area_size(80)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(plot_err)?;
        let (fx, fy) = (tick_fn(x.1 - x.0), tick_fn(y.1 - y.0));
        let mut mesh = chart.configure_mesh();
        mesh.x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .y_desc(panel.y_label.as_str())
            .label_style((FONT, LABEL_PX))
            .axis_desc_style((FONT, DESC_PX))
            .light_line_style(RGBColor(235, 235, 235));
        if bottom {
            mesh.x_desc(self.x_label.as_str());
        }
        mesh.draw().map_err(plot_err)?;
        for (i, s) in panel.series.iter().enumerate() {
            let color = s.color.unwrap_or(PALETTE[i % PALETTE.len()]).color();
            let style = color.stroke_width(2);
            let mut runs = finite_runs(s.x, s.y).into_iter();
            let first = runs.next().unwrap_or_default();
            chart
                .draw_series(LineSeries::new(first, style))
                .map_err(plot_err)?
                .label(s.name.as_str())
                .legend(move |(lx, ly)| PathElement::new(vec![(lx, ly), (lx + 24, ly)], style));
            for run in runs {
                chart
                    .draw_series(LineSeries::new(run, style))
                    .map_err(plot_err)?;
            }
        }
        if panel.series.iter().any(|s| !s.name.is_empty()) {
            draw_legend(&mut chart)?;
        }
        Ok(())
    }
}

impl Figure for LinePlot<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
            .unwrap_or((1000, 110 + 300 * self.panels.len().max(1) as u32))
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        self.check()?;
        let area = frame(root, self.title.as_deref())?;
        let x = self.x_range();
        let n = self.panels.len();
        for (i, (panel, sub)) in self
            .panels
            .iter()
            .zip(area.split_evenly((n, 1)))
            .enumerate()
        {
            self.draw_panel(&sub, panel, x, i + 1 == n)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::{check_png, check_svg};
    use super::*;

    fn wave(n: usize, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let y = t.iter().map(|&t| f(t)).collect();
        (t, y)
    }

    #[test]
    fn two_panels_png_and_svg() {
        let (t, fb) = wave(200, |t| (60.0 * t).sin().max(0.0) * 30.0);
        let (_, fex) = wave(200, |t| (60.0 * t).cos() * 10.0);
        let (_, mut z) = wave(200, |t| (60.0 * t).sin());
        z[50] = f64::NAN;
        let fig = LinePlot::new("t [s]")
            .title("frame1")
            .panel(
                Panel::new("force [kN]")
                    .series(Series::new("F_b", &t, &fb))
                    .series(Series::new("F_ex", &t, &fex)),
            )
            .panel(Panel::new("z1 [mm]").series(Series::new("z1", &t, &z).color(Rgb(0, 0, 0))));
        check_png(&fig, &[PALETTE[0], PALETTE[1]]);
        check_svg(&fig, &["t [s]", "force [kN]", "z1 [mm]", "F_ex", "frame1"]);
    }

    #[test]
    fn mismatched_lengths_are_an_error_naming_the_series() {
        let x = [0.0, 1.0];
        let fig =
            LinePlot::new("t [s]").panel(Panel::new("y").series(Series::new("F_b", &x, &x[..1])));
        let e = fig
            .render(super::super::Format::Png)
            .unwrap_err()
            .to_string();
        assert!(e.contains("F_b") && e.contains("2 x values"), "{e}");
    }

    #[test]
    fn gaps_split_runs() {
        let runs = finite_runs(&[0.0, 1.0, 2.0, 3.0], &[1.0, f64::NAN, 2.0, 3.0]);
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }
}
