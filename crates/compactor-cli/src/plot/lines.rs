//! [`LinePlot`]: named series over a shared x axis (time), on one or more stacked panels, and
//! optionally a [`Strip`] of coloured intervals under them (the mode timeline of a recording).
//!
//! A series with more samples than its panel has pixel columns is drawn as a per-column
//! envelope: in each pixel column a vertical segment from the smallest to the largest sample
//! falling in it (joined to the neighbouring column's last sample), clipped to the plot area.
//! Nothing is lost between pixels and no stroke overshoots a spike, so the picture of a
//! ten-minute recording shows every peak at its true height. Shorter series are polylines.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{
    draw_legend, finite_runs, frame, padded_range, plot_err, tick_fn, DESC_PX, LABEL_PX,
};
use super::{Figure, Rgb, FONT, PALETTE};

/// One named line: `y` over `x` (same length; `NaN` in `y` leaves a gap).
#[derive(Debug, Clone)]
pub(crate) struct Series<'a> {
    /// Legend entry, e.g. `F_b`.
    pub(crate) name: String,
    /// x values (time in s), increasing.
    pub(crate) x: &'a [f64],
    /// y values, one per x.
    pub(crate) y: &'a [f64],
    /// Line colour; `None` takes the next colour of [`PALETTE`].
    pub(crate) color: Option<Rgb>,
    /// Drawn as an envelope, each column's extremes are taken over at least this x span (e.g.
    /// one period of an oscillation), so a column narrower than the period still spans its
    /// whole swing and the band is uniform instead of a moire; `None` for the column alone.
    pub(crate) envelope_span: Option<f64>,
}

impl<'a> Series<'a> {
    /// A series with the palette's colour for its position.
    pub(crate) fn new(name: impl Into<String>, x: &'a [f64], y: &'a [f64]) -> Self {
        Self {
            name: name.into(),
            x,
            y,
            color: None,
            envelope_span: None,
        }
    }

    /// The same series in `color`.
    pub(crate) fn color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }

    /// The same series with each envelope column taken over at least `span` in x units.
    pub(crate) fn envelope_span(mut self, span: f64) -> Self {
        self.envelope_span = Some(span).filter(|s| s.is_finite() && *s > 0.0);
        self
    }
}

/// One panel: a y axis (label with unit) and its series.
#[derive(Debug, Clone)]
pub(crate) struct Panel<'a> {
    /// y axis label with unit, e.g. `force [kN]`.
    pub(crate) y_label: String,
    /// The lines, drawn in order, listed in the legend.
    pub(crate) series: Vec<Series<'a>>,
}

impl<'a> Panel<'a> {
    /// An empty panel with a y label.
    pub(crate) fn new(y_label: impl Into<String>) -> Self {
        Self {
            y_label: y_label.into(),
            series: Vec::new(),
        }
    }

    /// Adds a series.
    pub(crate) fn series(mut self, s: Series<'a>) -> Self {
        self.series.push(s);
        self
    }
}

/// Coloured intervals along the x axis under the panels, e.g. the mode of each 0.5 s window of
/// a recording, with a legend of the colours that occur.
#[derive(Debug, Clone, Default)]
pub(crate) struct Strip {
    /// Name written left of the strip, e.g. `mode`.
    pub(crate) label: String,
    /// Intervals `(from, to, colour)` in x units, drawn in order (clipped to the x range).
    pub(crate) intervals: Vec<(f64, f64, Rgb)>,
    /// Legend entries `(colour, name)`, written under the strip.
    pub(crate) legend: Vec<(Rgb, String)>,
}

/// Where a panel's plot area lies in the picture and what it maps, for checks of a rendering.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PanelGeometry {
    /// Pixel columns of the plot area, `[left, right)`.
    pub(crate) x_px: std::ops::Range<i32>,
    /// Pixel rows of the plot area, `[top, bottom)`.
    pub(crate) y_px: std::ops::Range<i32>,
    /// x range drawn, `(min, max)` at the left and right edge.
    pub(crate) x: (f64, f64),
    /// y range drawn, `(min, max)` at the bottom and top edge.
    pub(crate) y: (f64, f64),
}

/// Height of the [`Strip`] area in pixels (the strip, its label and its legend).
const STRIP_PX: u32 = 74;

/// Panels stacked top to bottom over one x range; the x label under the bottom panel.
#[derive(Debug, Clone)]
pub(crate) struct LinePlot<'a> {
    /// Title on top, if any.
    pub(crate) title: Option<String>,
    /// x axis label with unit, e.g. `t [s]`.
    pub(crate) x_label: String,
    /// The panels, top first.
    pub(crate) panels: Vec<Panel<'a>>,
    /// Coloured intervals under the panels, if any.
    pub(crate) strip: Option<Strip>,
    /// Width and height in pixels; default 1000 × (110 + 300 per panel), plus the strip.
    pub(crate) size: Option<(u32, u32)>,
}

impl<'a> LinePlot<'a> {
    /// An empty plot with an x label.
    pub(crate) fn new(x_label: impl Into<String>) -> Self {
        Self {
            title: None,
            x_label: x_label.into(),
            panels: Vec::new(),
            strip: None,
            size: None,
        }
    }

    /// Adds a strip of coloured intervals under the panels.
    pub(crate) fn strip(mut self, strip: Strip) -> Self {
        self.strip = Some(strip);
        self
    }

    /// Sets the title.
    pub(crate) fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Adds a panel below the others.
    pub(crate) fn panel(mut self, p: Panel<'a>) -> Self {
        self.panels.push(p);
        self
    }

    /// Sets the size in pixels.
    pub(crate) fn size(mut self, width: u32, height: u32) -> Self {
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
        // A little room at both ends, so a 2-pixel stroke at the first or last sample stays
        // inside the plot area.
        padded_range(xs, 0.004)
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: &Panel,
        x: (f64, f64),
        bottom: bool,
    ) -> anyhow::Result<PanelGeometry> {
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
        let (x_px, y_px) = chart.plotting_area().get_pixel_range();
        let columns = x_px.len();
        for (i, s) in panel.series.iter().enumerate() {
            let color = s.color.unwrap_or(PALETTE[i % PALETTE.len()]).color();
            let style = color.stroke_width(2);
            let finite =
                s.x.iter()
                    .zip(s.y)
                    .filter(|(a, b)| a.is_finite() && b.is_finite())
                    .count();
            if finite > columns {
                let plot = chart.plotting_area();
                let to_px = |xv: f64, yv: f64| plot.map_coordinate(&(xv, yv));
                let (x0, y0) = (x_px.start, y_px.start);
                let height = y_px.len() as i32;
                let local = plot.strip_coord_spec();
                let mut env = envelope(s.x, s.y, &to_px, x_px.clone());
                if let Some(span) = s.envelope_span {
                    let px_per_x = f64::from(x_px.len() as u32) / (x.1 - x.0);
                    widen(&mut env, (0.5 * span * px_per_x).ceil() as i32);
                }
                for (col, lo, hi) in env {
                    let (a, b) = (
                        (lo - y0).clamp(0, height - 1),
                        (hi - y0).clamp(0, height - 1),
                    );
                    let cx = col - x0;
                    local
                        .draw(&Rectangle::new([(cx, a), (cx + 1, b + 1)], color.filled()))
                        .map_err(plot_err)?;
                }
                // The legend entry (an empty series carries it).
                chart
                    .draw_series(LineSeries::new(std::iter::empty::<(f64, f64)>(), style))
                    .map_err(plot_err)?
                    .label(s.name.as_str())
                    .legend(move |(lx, ly)| PathElement::new(vec![(lx, ly), (lx + 24, ly)], style));
                continue;
            }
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
        Ok(PanelGeometry { x_px, y_px, x, y })
    }

    fn draw_strip<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        strip: &Strip,
        x: (f64, f64),
    ) -> anyhow::Result<()> {
        // The same left label area and margins as the panels, so the strip's x lines up.
        let mut chart = ChartBuilder::on(area)
            .margin_left(12)
            .margin_right(12)
            .margin_top(4)
            .margin_bottom(40)
            .y_label_area_size(80)
            .build_cartesian_2d(x.0..x.1, 0.0..1.0)
            .map_err(plot_err)?;
        chart
            .draw_series(strip.intervals.iter().filter_map(|&(a, b, c)| {
                let (a, b) = (a.max(x.0), b.min(x.1));
                (a < b).then(|| Rectangle::new([(a, 0.0), (b, 1.0)], c.color().filled()))
            }))
            .map_err(plot_err)?;
        let plot = chart.plotting_area();
        let (xr, yr) = plot.get_pixel_range();
        let label = TextStyle::from((FONT, LABEL_PX))
            .pos(Pos::new(HPos::Right, VPos::Center))
            .color(&BLACK);
        area.draw(&Text::new(
            strip.label.clone(),
            (
                xr.start - 8 - area.get_base_pixel().0,
                (yr.start + yr.end) / 2 - area.get_base_pixel().1,
            ),
            label,
        ))
        .map_err(plot_err)?;
        area.draw(&Rectangle::new(
            [
                (
                    xr.start - area.get_base_pixel().0,
                    yr.start - area.get_base_pixel().1,
                ),
                (
                    xr.end - 1 - area.get_base_pixel().0,
                    yr.end - 1 - area.get_base_pixel().1,
                ),
            ],
            RGBColor(120, 120, 120).stroke_width(1),
        ))
        .map_err(plot_err)?;
        let mut lx = xr.start - area.get_base_pixel().0;
        let ly = yr.end - area.get_base_pixel().1 + 20;
        let text = TextStyle::from((FONT, LABEL_PX)).pos(Pos::new(HPos::Left, VPos::Center));
        for (c, name) in &strip.legend {
            area.draw(&Rectangle::new(
                [(lx, ly - 7), (lx + 14, ly + 7)],
                c.color().filled(),
            ))
            .map_err(plot_err)?;
            area.draw(&Text::new(name.clone(), (lx + 20, ly), text.clone()))
                .map_err(plot_err)?;
            lx += 20 + super::common::text_width(name, LABEL_PX as f64) as i32 + 24;
        }
        Ok(())
    }

    /// Draws the figure on `root`; returns the geometry of each panel's plot area.
    pub(crate) fn draw_with_geometry<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> anyhow::Result<Vec<PanelGeometry>> {
        self.check()?;
        let area = frame(root, self.title.as_deref())?;
        let x = self.x_range();
        let (panels_area, strip_area) = match &self.strip {
            Some(_) => {
                let h = area.dim_in_pixel().1;
                let (a, b) = area.split_vertically(h.saturating_sub(STRIP_PX));
                (a, Some(b))
            }
            None => (area, None),
        };
        let n = self.panels.len();
        let mut geometry = Vec::with_capacity(n);
        for (i, (panel, sub)) in self
            .panels
            .iter()
            .zip(panels_area.split_evenly((n, 1)))
            .enumerate()
        {
            geometry.push(self.draw_panel(&sub, panel, x, i + 1 == n)?);
        }
        if let (Some(strip), Some(a)) = (&self.strip, strip_area) {
            self.draw_strip(&a, strip, x)?;
        }
        Ok(geometry)
    }

    /// The PNG of the figure and the geometry of its panels (for checks of what was drawn).
    #[cfg(test)]
    pub(crate) fn render_png_with_geometry(&self) -> anyhow::Result<(Vec<u8>, Vec<PanelGeometry>)> {
        super::register_fonts();
        let (w, h) = self.size();
        let mut rgb = vec![0u8; w as usize * h as usize * 3];
        let geometry = {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            let g = self.draw_with_geometry(&root)?;
            root.present().map_err(plot_err)?;
            g
        };
        Ok((super::encode_png(&rgb, w, h)?, geometry))
    }
}

/// Each column of `env` spans every column within `half` columns of it (on either side, among
/// those present), so the envelope holds a whole swing of an oscillation slower than a column.
pub(crate) fn widen(env: &mut [(i32, i32, i32)], half: i32) {
    if half <= 0 {
        return;
    }
    let orig = env.to_vec();
    let mut a = 0;
    for (i, e) in env.iter_mut().enumerate() {
        while orig[a].0 < e.0 - half {
            a += 1;
        }
        let mut j = a;
        let (mut lo, mut hi) = (e.1, e.2);
        while j < orig.len() && orig[j].0 <= orig[i].0 + half {
            lo = lo.min(orig[j].1);
            hi = hi.max(orig[j].2);
            j += 1;
        }
        *e = (e.0, lo, hi);
    }
}

/// The per-pixel-column envelope of `(x, y)`: for each column (in `columns`) that a sample maps
/// to, `(column, top row, bottom row)` spanning every sample in it and the last sample of the
/// column before (unless a gap, a non-finite value, lies between), so consecutive columns
/// join. `to_px` maps a point to its pixel.
pub(crate) fn envelope(
    x: &[f64],
    y: &[f64],
    to_px: &dyn Fn(f64, f64) -> (i32, i32),
    columns: std::ops::Range<i32>,
) -> Vec<(i32, i32, i32)> {
    let mut out: Vec<(i32, i32, i32)> = Vec::with_capacity(columns.len());
    // The current column, its rows, and the row of its last sample.
    let mut cur: Option<(i32, i32, i32, i32)> = None;
    let mut joined_row: Option<i32> = None;
    for (&xv, &yv) in x.iter().zip(y) {
        if !(xv.is_finite() && yv.is_finite()) {
            if let Some((c, lo, hi, _)) = cur.take() {
                out.push((c, lo, hi));
            }
            joined_row = None;
            continue;
        }
        let (px, py) = to_px(xv, yv);
        let col = px.clamp(columns.start, columns.end - 1);
        match &mut cur {
            Some((c, lo, hi, last)) if *c == col => {
                *lo = (*lo).min(py);
                *hi = (*hi).max(py);
                *last = py;
            }
            _ => {
                if let Some((c, lo, hi, last)) = cur.take() {
                    out.push((c, lo, hi));
                    joined_row = Some(last);
                }
                let (lo, hi) = match joined_row {
                    Some(r) => (r.min(py), r.max(py)),
                    None => (py, py),
                };
                cur = Some((col, lo, hi, py));
            }
        }
    }
    if let Some((c, lo, hi, _)) = cur {
        out.push((c, lo, hi));
    }
    out
}

impl Figure for LinePlot<'_> {
    fn size(&self) -> (u32, u32) {
        let strip = if self.strip.is_some() { STRIP_PX } else { 0 };
        self.size
            .unwrap_or((1000, 110 + 300 * self.panels.len().max(1) as u32 + strip))
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        self.draw_with_geometry(root).map(|_| ())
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

    /// The pixel of `(x, y)` in a panel, by plotters' linear mapping (the first to the last
    /// pixel of the area span the range; `floor` from the left, rows from the bottom up),
    /// clamped into the area.
    fn pixel(g: &PanelGeometry, x: f64, y: f64) -> (i32, i32) {
        let w = g.x_px.len() as f64 - 1.0;
        let h = g.y_px.len() as f64 - 1.0;
        let col = g.x_px.start + (w * (x - g.x.0) / (g.x.1 - g.x.0) + 1e-3).floor() as i32;
        let row = g.y_px.end - 1 + (-h * (y - g.y.0) / (g.y.1 - g.y.0) - 1e-3).ceil() as i32;
        (
            col.clamp(g.x_px.start, g.x_px.end - 1),
            row.clamp(g.y_px.start, g.y_px.end - 1),
        )
    }

    /// The pixels of `color` in `png`, as (column, row).
    fn pixels_of(png: &[u8], color: Rgb) -> Vec<(i32, i32)> {
        let (w, _, px) = super::super::test_util::decode(png);
        px.iter()
            .enumerate()
            .filter(|(_, p)| **p == [color.0, color.1, color.2])
            .map(|(i, _)| ((i % w as usize) as i32, (i / w as usize) as i32))
            .collect()
    }

    #[test]
    fn a_long_series_is_a_clipped_envelope_holding_every_columns_extremes() {
        // Before: a 6 s recording's strokes vanished between pixels and its spikes were drawn
        // above the frame, beyond any value in the data. Here 300 000 samples over 6 s of a
        // 45 Hz force with a narrow spike every 4001 samples and one single-sample spike.
        let n = 300_000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 2e-5).collect();
        let y: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let base = (2.0 * std::f64::consts::PI * 45.0 * t).sin().max(0.0) * 100.0;
                match i {
                    150_000 => 250.0,
                    _ if i % 4001 < 3 => 190.0,
                    _ => base,
                }
            })
            .collect();
        let color = Rgb(200, 0, 0);
        let fig = LinePlot::new("t [s]")
            .panel(Panel::new("F_b [kN]").series(Series::new("", &t, &y).color(color)));
        let (png, geometry) = fig.render_png_with_geometry().unwrap();
        let g = &geometry[0];
        let drawn = pixels_of(&png, color);
        assert!(drawn.len() > g.x_px.len(), "{} pixels drawn", drawn.len());
        for &(c, r) in &drawn {
            assert!(
                g.x_px.contains(&c) && g.y_px.contains(&r),
                "pixel ({c}, {r}) outside the plot area {:?} x {:?}",
                g.x_px,
                g.y_px
            );
        }
        // Per column: the rows the data's min and max map to.
        let mut want: std::collections::BTreeMap<i32, (i32, i32)> = Default::default();
        for (&x, &v) in t.iter().zip(&y) {
            let (c, r) = pixel(g, x, v);
            let e = want.entry(c).or_insert((r, r));
            e.0 = e.0.min(r);
            e.1 = e.1.max(r);
        }
        let mut have: std::collections::BTreeMap<i32, (i32, i32)> = Default::default();
        for &(c, r) in &drawn {
            let e = have.entry(c).or_insert((r, r));
            e.0 = e.0.min(r);
            e.1 = e.1.max(r);
        }
        // Every column but the few of the padding at both ends holds samples.
        assert!(
            want.len() + 10 >= g.x_px.len(),
            "{} of {} columns",
            want.len(),
            g.x_px.len()
        );
        for (c, (top, bottom)) in &want {
            let (dt, db) = have
                .get(c)
                .unwrap_or_else(|| panic!("column {c} holds samples but nothing is drawn"));
            assert!(
                dt <= top && db >= bottom,
                "column {c}: drawn rows {dt}..={db} do not hold the data's {top}..={bottom}"
            );
        }
        // The single-sample spike reaches its own height, not the frame's top and not beyond.
        let (spike_col, spike_row) = pixel(g, t[150_000], 250.0);
        assert_eq!(have[&spike_col].0, spike_row);
    }

    #[test]
    fn a_short_series_and_a_strip_stay_in_their_areas() {
        let (t, mut fb) = wave(300, |t| (60.0 * t).sin().max(0.0) * 30.0);
        fb[150] = 90.0;
        let color = Rgb(200, 0, 0);
        let strip = Strip {
            label: "mode".into(),
            intervals: vec![(-1.0, 0.1, Rgb(0, 200, 0)), (0.1, 5.0, Rgb(0, 0, 200))],
            legend: vec![(Rgb(0, 200, 0), "a".into()), (Rgb(0, 0, 200), "b".into())],
        };
        let fig = LinePlot::new("t [s]")
            .panel(Panel::new("F [kN]").series(Series::new("", &t, &fb).color(color)))
            .strip(strip);
        let (png, geometry) = fig.render_png_with_geometry().unwrap();
        let g = &geometry[0];
        let drawn = pixels_of(&png, color);
        assert!(!drawn.is_empty());
        for &(c, r) in &drawn {
            assert!(g.x_px.contains(&c) && g.y_px.contains(&r), "({c}, {r})");
        }
        // The strip lies under the panel, within the panel's columns (clipped to the x range).
        for col in [Rgb(0, 200, 0), Rgb(0, 0, 200)] {
            let px = pixels_of(&png, col);
            let strip_px: Vec<_> = px.iter().filter(|(_, r)| *r > g.y_px.end + 40).collect();
            assert!(!strip_px.is_empty(), "{col:?} not in the strip");
        }
        let blue: Vec<(i32, i32)> = pixels_of(&png, Rgb(0, 0, 200));
        let bar: Vec<&(i32, i32)> = blue
            .iter()
            .filter(|(c, _)| *c > g.x_px.start + 200)
            .collect();
        assert!(
            bar.iter().all(|(c, _)| *c < g.x_px.end + 1),
            "the strip overruns the x range"
        );
    }

    #[test]
    fn gaps_split_runs() {
        let runs = finite_runs(&[0.0, 1.0, 2.0, 3.0], &[1.0, f64::NAN, 2.0, 3.0]);
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }

    #[test]
    fn a_widened_envelope_spans_the_whole_swing_in_every_column() {
        // A sine at 51 Hz over 1 s in 200 columns: a column (5 ms) is a quarter of a period, so
        // alone it holds part of the swing; widened to a period, every column holds all of it.
        let x: Vec<f64> = (0..20_000).map(|i| i as f64 * 5e-5).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|t| (2.0 * std::f64::consts::PI * 51.0 * t).sin())
            .collect();
        let to_px = |xv: f64, yv: f64| ((xv * 200.0) as i32, (100.0 - 50.0 * yv) as i32);
        let mut env = envelope(&x, &y, &to_px, 0..200);
        let full = |e: &(i32, i32, i32)| e.1 <= 51 && e.2 >= 149;
        assert!(
            env.iter().filter(|e| full(e)).count() < 100,
            "the column alone spans the swing"
        );
        widen(&mut env, (0.5 * 200.0 / 51.0f64).ceil() as i32);
        let inner = &env[5..195];
        assert!(
            inner.iter().all(full),
            "{:?}",
            inner.iter().find(|e| !full(e))
        );
    }
}
