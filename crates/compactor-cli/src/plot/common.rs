//! Helpers shared by the figures: error conversion, axis ranges, grid cell edges, legends.

use anyhow::{anyhow, bail};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{Rgb, FONT};

/// Font sizes in pixels.
pub(crate) const TITLE_PX: u32 = 22;
pub(crate) const DESC_PX: u32 = 17;
pub(crate) const LABEL_PX: u32 = 14;

/// plotters' errors are generic over the backend; turn them into anyhow errors.
pub(crate) fn plot_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e}")
}

/// White background, and the title (if any) on top; returns the area below the title.
pub(crate) fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: Option<&str>,
) -> anyhow::Result<DrawingArea<DB, Shift>> {
    root.fill(&WHITE).map_err(plot_err)?;
    match title {
        Some(t) => root.titled(t, (FONT, TITLE_PX)).map_err(plot_err),
        None => Ok(root.clone()),
    }
}

/// The range `[min, max]` of the finite values, padded by `pad` of its width; a single value
/// gets a width of its own; no finite value gives `[0, 1]`.
pub(crate) fn padded_range<'a>(values: impl IntoIterator<Item = &'a f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = compactor_core::series::finite_range(values);
    if lo > hi {
        return (0.0, 1.0);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()) {
        let w = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - w, hi + w);
    }
    let w = (hi - lo) * pad;
    (lo - w, hi + w)
}

/// The axes of a grid of cells: cell centres along x (across) and y (up), and their labels.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct GridAxes {
    /// Cell centres along x, strictly increasing (e.g. frequency in Hz).
    pub(crate) x: Vec<f64>,
    /// Cell centres along y, strictly increasing (e.g. load in kg).
    pub(crate) y: Vec<f64>,
    /// x axis label with unit, e.g. `f [Hz]`.
    pub(crate) x_label: String,
    /// y axis label with unit, e.g. `m_a [kg]`.
    pub(crate) y_label: String,
}

impl GridAxes {
    /// Axes from cell centres and labels.
    pub(crate) fn new(
        x: Vec<f64>,
        x_label: impl Into<String>,
        y: Vec<f64>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            x,
            y,
            x_label: x_label.into(),
            y_label: y_label.into(),
        }
    }

    /// Number of cells, `x.len() * y.len()`.
    pub(crate) fn cell_count(&self) -> usize {
        self.x.len() * self.y.len()
    }

    /// Index of cell (`ix`, `iy`) in a cell vector: row by row from the bottom,
    /// `iy * x.len() + ix`.
    #[cfg(test)]
    pub(crate) fn index(&self, ix: usize, iy: usize) -> usize {
        iy * self.x.len() + ix
    }

    /// Checks the centres and that `cells` has one entry per cell.
    pub(crate) fn check(&self, cells: usize) -> anyhow::Result<()> {
        check_centres("x", &self.x_label, &self.x)?;
        check_centres("y", &self.y_label, &self.y)?;
        if cells != self.cell_count() {
            bail!(
                "{cells} cells for a {} x {} grid (expected {})",
                self.x.len(),
                self.y.len(),
                self.cell_count()
            );
        }
        Ok(())
    }
}

fn check_centres(axis: &str, label: &str, c: &[f64]) -> anyhow::Result<()> {
    if c.is_empty() {
        bail!("{axis} axis `{label}` has no cells");
    }
    if let Some(i) = c.iter().position(|v| !v.is_finite()) {
        bail!("{axis} axis `{label}`: cell centre {i} is {}", c[i]);
    }
    if let Some(i) = (1..c.len()).find(|&i| c[i] <= c[i - 1]) {
        bail!(
            "{axis} axis `{label}`: cell centres must increase, but {} follows {}",
            c[i],
            c[i - 1]
        );
    }
    Ok(())
}

/// Cell edges from centres: midpoints between neighbours, the outer cells mirrored.
pub(crate) fn edges(c: &[f64]) -> Vec<f64> {
    match c {
        [] => vec![0.0, 1.0],
        [only] => {
            let h = if *only == 0.0 { 0.5 } else { 0.05 * only.abs() };
            vec![only - h, only + h]
        }
        _ => {
            let n = c.len();
            let mut e = Vec::with_capacity(n + 1);
            e.push(c[0] - 0.5 * (c[1] - c[0]));
            e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
            e
        }
    }
}

/// Draws a legend of colour swatches with names in `area`, from the top; returns nothing.
pub(crate) fn swatch_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    heading: &str,
    entries: &[(Rgb, String)],
) -> anyhow::Result<()> {
    let x0 = 12;
    let mut y = 40;
    let style = TextStyle::from((FONT, LABEL_PX)).pos(Pos::new(HPos::Left, VPos::Center));
    if !heading.is_empty() {
        let head = TextStyle::from((FONT, DESC_PX)).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(heading.to_string(), (x0, y), head))
            .map_err(plot_err)?;
        y += 28;
    }
    for (color, name) in entries {
        let (x1, y1) = (x0 + 22, y + 8);
        area.draw(&Rectangle::new(
            [(x0, y - 8), (x1, y1)],
            color.color().filled(),
        ))
        .map_err(plot_err)?;
        area.draw(&Rectangle::new(
            [(x0, y - 8), (x1, y1)],
            BLACK.stroke_width(1),
        ))
        .map_err(plot_err)?;
        area.draw(&Text::new(name.clone(), (x1 + 8, y), style.clone()))
            .map_err(plot_err)?;
        y += 24;
    }
    Ok(())
}

/// A tick label formatter for an axis spanning `span`.
pub(crate) fn tick_fn(span: f64) -> impl Fn(&f64) -> String {
    move |v| crate::numfmt::tick(*v, span)
}

/// Width in pixels of `text` at `size_px` in the bundled font (an estimate when measuring fails).
pub(crate) fn text_width(text: &str, size_px: f64) -> f64 {
    FontDesc::new(FontFamily::SansSerif, size_px, FontStyle::Normal)
        .box_size(text)
        .map(|(w, _)| w as f64)
        .unwrap_or(0.62 * size_px * text.chars().count() as f64)
}

/// An x-y chart on `area` with the house style: ranges, tick formatting, labelled axes, light grid.
pub(crate) fn xy_chart<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    x: (f64, f64),
    y: (f64, f64),
    x_label: &str,
    y_label: &str,
) -> anyhow::Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>> {
    let mut chart = ChartBuilder::on(area)
        .margin(14)
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(plot_err)?;
    let (fx, fy) = (tick_fn(x.1 - x.0), tick_fn(y.1 - y.0));
    chart
        .configure_mesh()
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, LABEL_PX))
        .axis_desc_style((FONT, DESC_PX))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(plot_err)?;
    Ok(chart)
}

/// The series legend in the house style, at the upper right.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
) -> anyhow::Result<()> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(120, 120, 120))
        .label_font((FONT, LABEL_PX))
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

/// The stretches of `(x, y)` with finite values, so gaps (`NaN`) are not bridged.
pub(crate) fn finite_runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for (&xi, &yi) in x.iter().zip(y) {
        if xi.is_finite() && yi.is_finite() {
            if let Some(r) = runs.last_mut() {
                r.push((xi, yi));
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_are_midpoints() {
        assert_eq!(edges(&[1.0, 2.0, 4.0]), [0.5, 1.5, 3.0, 5.0]);
        assert_eq!(edges(&[10.0]), [9.5, 10.5]);
    }

    #[test]
    fn ranges_ignore_nan_and_pad() {
        assert_eq!(padded_range(&[f64::NAN, 0.0, 10.0], 0.1), (-1.0, 11.0));
        assert_eq!(padded_range(&[5.0, 5.0], 0.1), (4.5, 5.5));
        assert_eq!(padded_range(&[f64::NAN], 0.1), (0.0, 1.0));
    }

    #[test]
    fn grid_checks_name_the_problem() {
        let g = GridAxes::new(vec![1.0, 2.0], "f [Hz]", vec![0.0, 5.0, 4.0], "m_a [kg]");
        let e = g.check(6).unwrap_err().to_string();
        assert!(e.contains("m_a [kg]") && e.contains("increase"), "{e}");
        let g = GridAxes::new(vec![1.0, 2.0], "f [Hz]", vec![0.0], "m_a [kg]");
        let e = g.check(3).unwrap_err().to_string();
        assert!(e.contains("3 cells") && e.contains("2 x 1"), "{e}");
        assert_eq!(g.index(1, 0), 1);
    }
}
