//! [`Scatter`]: point sets in distinct colours, e.g. a bifurcation diagram with an up-sweep and
//! a down-sweep (x = frequency, y = a stroboscopic value), with optional curves (solid or
//! dashed: the continued branches) and labelled markers (their special points) on top.

use plotters::coord::Shift;
use plotters::prelude::*;

use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{frame, padded_range, plot_err, xy_chart, DESC_PX, LABEL_PX};
use super::markers::{draw_markers, Marker};
use super::{Figure, Rgb, FONT, PALETTE};

/// Width of the legend column right of the plot: the legend never covers a point or a branch.
const LEGEND_PX: u32 = 250;

/// Dash and gap lengths of an unstable branch in pixels: long enough to read as dashes at a glance.
const DASH: (u32, u32) = (10, 7);

/// A line through its points in order (a `NaN` y breaks it), solid or dashed.
#[derive(Debug, Clone)]
pub(crate) struct BranchLine {
    /// Legend entry; curves with the same name share one legend line (only the first is listed).
    pub(crate) name: String,
    /// x values.
    pub(crate) x: Vec<f64>,
    /// y values, one per x.
    pub(crate) y: Vec<f64>,
    /// Colour.
    pub(crate) color: Rgb,
    /// Dashed (an unstable branch) rather than solid.
    pub(crate) dashed: bool,
}

/// One set of points with its legend name.
#[derive(Debug, Clone)]
pub(crate) struct PointSet<'a> {
    /// Legend entry, e.g. `sweep up`.
    pub(crate) name: String,
    /// x values.
    pub(crate) x: &'a [f64],
    /// y values, one per x; points with a non-finite coordinate are skipped.
    pub(crate) y: &'a [f64],
    /// Colour; `None` takes [`PALETTE`] by position (blue, then vermillion).
    pub(crate) color: Option<Rgb>,
}

impl<'a> PointSet<'a> {
    /// A point set in the palette's colour for its position.
    pub(crate) fn new(name: impl Into<String>, x: &'a [f64], y: &'a [f64]) -> Self {
        Self {
            name: name.into(),
            x,
            y,
            color: None,
        }
    }

    /// The same set in `color`.
    pub(crate) fn color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }
}

/// A scatter plot of one or more point sets, drawn in order (later sets on top).
#[derive(Debug, Clone)]
pub(crate) struct Scatter<'a> {
    /// Title on top, if any.
    pub(crate) title: Option<String>,
    /// x axis label with unit, e.g. `f [Hz]`.
    pub(crate) x_label: String,
    /// y axis label with unit, e.g. `peak F_b [kN]`.
    pub(crate) y_label: String,
    /// The point sets.
    pub(crate) sets: Vec<PointSet<'a>>,
    /// Lines, drawn over the point sets.
    pub(crate) lines: Vec<BranchLine>,
    /// Markers, drawn last.
    pub(crate) markers: Vec<Marker>,
    /// What the markers' labels mean, as (code, meaning) pairs, listed under the legend.
    pub(crate) key: Vec<(String, String)>,
    /// A horizontal reference line at this y (e.g. |μ| = 1), if any.
    pub(crate) reference_y: Option<f64>,
    /// Marker radius in pixels; default 2 (small, for thousands of points).
    pub(crate) point_radius: u32,
    /// Width and height in pixels; default 1100 × 700.
    pub(crate) size: Option<(u32, u32)>,
}

impl<'a> Scatter<'a> {
    /// An empty scatter plot with axis labels.
    pub(crate) fn new(x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: None,
            x_label: x_label.into(),
            y_label: y_label.into(),
            sets: Vec::new(),
            lines: Vec::new(),
            markers: Vec::new(),
            key: Vec::new(),
            reference_y: None,
            point_radius: 2,
            size: None,
        }
    }

    /// Sets the title.
    pub(crate) fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Adds a point set.
    pub(crate) fn set(mut self, s: PointSet<'a>) -> Self {
        self.sets.push(s);
        self
    }

    /// Adds a line.
    pub(crate) fn line(mut self, c: BranchLine) -> Self {
        self.lines.push(c);
        self
    }

    /// Adds markers.
    pub(crate) fn markers(mut self, m: Vec<Marker>) -> Self {
        self.markers.extend(m);
        self
    }

    /// Adds a key entry: what a marker label `code` means.
    pub(crate) fn key(mut self, code: impl Into<String>, meaning: impl Into<String>) -> Self {
        self.key.push((code.into(), meaning.into()));
        self
    }

    /// Draws a horizontal reference line at `y`.
    pub(crate) fn reference(mut self, y: f64) -> Self {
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
        let whole = frame(root, self.title.as_deref())?;
        let (w, _) = whole.dim_in_pixel();
        let (area, side) = whole.split_horizontally(w.saturating_sub(LEGEND_PX));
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
        let mut legend: Vec<Entry> = Vec::new();
        for (i, s) in self.sets.iter().enumerate() {
            let color = s.color.unwrap_or(PALETTE[i % PALETTE.len()]);
            let points =
                s.x.iter()
                    .zip(s.y)
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .map(|(&x, &y)| Circle::new((x, y), r, color.color().filled()));
            chart.draw_series(points).map_err(plot_err)?;
            legend.push(Entry::Point(color, s.name.clone()));
        }
        for c in &self.lines {
            let color = c.color.color();
            let style = ShapeStyle::from(&color).stroke_width(2);
            for run in super::common::finite_runs(&c.x, &c.y) {
                if c.dashed {
                    // A white stroke under the dashes: where two continuations trace the same
                    // unstable stretch, their dashes would otherwise fill each other's gaps.
                    let under = ShapeStyle::from(&WHITE).stroke_width(4);
                    chart
                        .draw_series(LineSeries::new(run.clone(), under))
                        .map_err(plot_err)?;
                    chart
                        .draw_series(DashedLineSeries::new(run, DASH.0, DASH.1, style))
                        .map_err(plot_err)?;
                } else {
                    chart
                        .draw_series(LineSeries::new(run, style))
                        .map_err(plot_err)?;
                }
            }
            let listed = legend
                .iter()
                .any(|e| matches!(e, Entry::Line(_, _, n) if *n == c.name));
            if !listed && !c.name.is_empty() {
                legend.push(Entry::Line(c.color, c.dashed, c.name.clone()));
            }
        }
        draw_markers(&mut chart, &self.markers)?;
        side_legend(&side, &legend, &self.key)
    }
}

/// One line of the side legend.
enum Entry {
    Point(Rgb, String),
    Line(Rgb, bool, String),
}

/// The legend in the column right of the plot: point sets, lines (dashed as dashed), then the
/// key to the markers' labels.
fn side_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    key: &[(String, String)],
) -> anyhow::Result<()> {
    let text = TextStyle::from((FONT, LABEL_PX)).pos(Pos::new(HPos::Left, VPos::Center));
    let (x0, mut y) = (8, 40);
    for e in entries {
        let name = match e {
            Entry::Point(c, name) => {
                area.draw(&Circle::new((x0 + 14, y), 4, c.color().filled()))
                    .map_err(plot_err)?;
                name
            }
            Entry::Line(c, dashed, name) => {
                let style = ShapeStyle::from(&c.color()).stroke_width(2);
                if *dashed {
                    for k in 0..2 {
                        let a = x0 + k * (DASH.0 + DASH.1) as i32;
                        area.draw(&PathElement::new(
                            vec![(a, y), (a + DASH.0 as i32, y)],
                            style,
                        ))
                        .map_err(plot_err)?;
                    }
                } else {
                    area.draw(&PathElement::new(vec![(x0, y), (x0 + 28, y)], style))
                        .map_err(plot_err)?;
                }
                name
            }
        };
        area.draw(&Text::new(name.clone(), (x0 + 38, y), text.clone()))
            .map_err(plot_err)?;
        y += 22;
    }
    if !key.is_empty() {
        y += 12;
        let head = TextStyle::from((FONT, DESC_PX)).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new("special points", (x0, y), head))
            .map_err(plot_err)?;
        y += 24;
        for (code, meaning) in key {
            area.draw(&Circle::new((x0 + 14, y), 7, BLACK.stroke_width(2)))
                .map_err(plot_err)?;
            area.draw(&Text::new(
                format!("{code}  {meaning}"),
                (x0 + 38, y),
                text.clone(),
            ))
            .map_err(plot_err)?;
            y += 22;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::test_util::{check_png, check_svg, decode};
    use super::super::{Format, MarkerShape};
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

    /// The x of the `<text>` element holding `label` in `svg`.
    fn text_x(svg: &str, label: &str) -> f64 {
        let at = svg
            .find(&format!(">\n{label}\n<"))
            .unwrap_or_else(|| panic!("no text {label}"));
        let open = svg[..at].rfind("<text").expect("a text element");
        let x = &svg[open..at];
        let x = &x[x.find(" x=\"").expect("an x") + 4..];
        x[..x.find('"').expect("a quote")]
            .parse()
            .expect("a number")
    }

    #[test]
    fn the_legend_and_the_key_stand_right_of_the_plot() {
        let f: Vec<f64> = (0..=40).map(|i| 26.0 + i as f64 * 0.2).collect();
        let up: Vec<f64> = f.iter().map(|f| f * 3.0).collect();
        let fig = Scatter::new("f [Hz]", "peak F_b [kN]")
            .set(PointSet::new("sweep up", &f, &up))
            .line(BranchLine {
                name: "period 1 unstable".into(),
                x: f.clone(),
                y: up.clone(),
                color: PALETTE[0],
                dashed: true,
            })
            .markers(vec![Marker::new(
                30.0,
                90.0,
                MarkerShape::Circle,
                PALETTE[0],
                "F",
            )])
            .key("F", "fold");
        let svg = String::from_utf8(fig.render(Format::Svg).unwrap()).unwrap();
        // "34" is the last x tick: the plot area ends there, the legend begins beyond it.
        let right = text_x(&svg, "34");
        for label in ["sweep up", "period 1 unstable", "F  fold"] {
            assert!(
                text_x(&svg, label) > right + 10.0,
                "{label} inside the plot"
            );
        }
    }

    #[test]
    fn continuations_over_one_unstable_stretch_still_read_dashed() {
        // One horizontal stretch traced three times from slightly different starts, as the up
        // and down continuations (and their steps) trace the middle of a hysteresis: along it,
        // pixels of the line still alternate with gaps.
        let line = |start: f64| {
            let x: Vec<f64> = (0..=90).map(|i| start + i as f64 * 0.37).collect();
            BranchLine {
                name: "period 1 unstable".into(),
                y: vec![1.0; x.len()],
                x,
                color: PALETTE[1],
                dashed: true,
            }
        };
        let fig = Scatter::new("f [Hz]", "y")
            .line(line(0.0))
            .line(line(0.29))
            .line(line(0.58));
        let (w, h, px) = decode(&fig.render(Format::Png).unwrap());
        let c = PALETTE[1];
        let is = |p: &[u8; 3]| {
            (p[0] as i32 - c.0 as i32).abs() < 40
                && (p[1] as i32 - c.1 as i32).abs() < 40
                && (p[2] as i32 - c.2 as i32).abs() < 40
        };
        // The row with most of the line's pixels is the line's.
        let row = (0..h as usize)
            .max_by_key(|&r| {
                px[r * w as usize..(r + 1) * w as usize]
                    .iter()
                    .filter(|p| is(p))
                    .count()
            })
            .unwrap();
        let line = &px[row * w as usize..(row + 1) * w as usize];
        let first = line.iter().position(is).unwrap();
        let last = line.iter().rposition(is).unwrap();
        let gaps = line[first..last].iter().filter(|p| !is(p)).count();
        assert!(
            gaps * 10 > 3 * (last - first),
            "{gaps} gap pixels over {} pixels: the dashes fill each other in",
            last - first
        );
    }
}
