//! [`CategoryMap`]: a grid of cells, each one category (an operating mode), one colour per
//! category, a legend with the names, and an optional short text per cell (the period `p`).

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{
    edges, frame, plot_err, swatch_legend, text_width, tick_fn, DESC_PX, LABEL_PX,
};
use super::{Figure, GridAxes, Rgb, FONT};
use compactor_core::modes::Mode;

/// One category of a [`CategoryMap`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Category {
    /// The code cells refer to (see [`CategoryCell::category`]).
    pub(crate) code: u8,
    /// Name in the legend.
    pub(crate) label: String,
    /// Fill colour.
    pub(crate) color: Rgb,
}

/// The colour of `mode` in a mode map: the Okabe–Ito palette (colour-blind friendly) plus
/// yellow, grey and black.
pub(crate) fn mode_color(mode: Mode) -> Rgb {
    match mode {
        Mode::ContinuousContact => Rgb::hex(0x56B4E9),
        Mode::PeriodicLossOfContact => Rgb::hex(0x009E73),
        Mode::DoubleJump => Rgb::hex(0xE69F00),
        Mode::Period2Alternating => Rgb::hex(0xCC79A7),
        Mode::PeriodN => Rgb::hex(0x0072B2),
        Mode::Chaotic => Rgb::hex(0xD55E00),
        Mode::QuasiPeriodic => Rgb::hex(0xF0E442),
        Mode::Unresolved => Rgb::hex(0xC8C8C8),
        Mode::Rocking => Rgb::hex(0x8C564B),
        _ => Rgb::hex(0x000000),
    }
}

/// The cell code of `mode` in a [`CategoryMap`] whose categories are [`mode_categories`]: its
/// position in the core's [`Mode::ALL`].
pub(crate) fn mode_code(mode: Mode) -> u8 {
    Mode::ALL
        .iter()
        .position(|m| *m == mode)
        .unwrap_or(Mode::ALL.len() - 1) as u8
}

/// The mode categories of the vertical model in code order, for [`CategoryMap::categories`].
pub(crate) fn mode_categories() -> Vec<Category> {
    mode_categories_of(false)
}

/// The mode categories of a map on the vertical or (`rocking`) the rocking model.
pub(crate) fn mode_categories_of(rocking: bool) -> Vec<Category> {
    Mode::of_model(rocking)
        .map(|m| Category {
            code: mode_code(m),
            label: m.label().to_string(),
            color: mode_color(m),
        })
        .collect()
}

/// One cell: its category code and an optional short text (e.g. `"3"` for period 3).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub(crate) struct CategoryCell {
    /// A [`Category::code`] of the map.
    pub(crate) category: u8,
    /// Written in the cell when it fits.
    pub(crate) text: Option<String>,
}

impl CategoryCell {
    /// A cell of `category` with no text.
    pub(crate) fn new(category: u8) -> Self {
        Self {
            category,
            text: None,
        }
    }

    /// The same cell with a text.
    pub(crate) fn text(mut self, text: impl Into<String>) -> Self {
        self.text = Some(text.into());
        self
    }
}

/// How one kind of segment is drawn: a line in `color` on a halo of its contrast colour,
/// solid or dashed (dash and gap in pixels).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SegmentKind {
    /// Name in the legend, e.g. `period doubling`.
    pub(crate) label: String,
    /// The line's colour.
    pub(crate) color: Rgb,
    /// Dash and gap lengths in pixels; `None` for a solid line.
    pub(crate) dash: Option<(u32, u32)>,
}

/// A categorical heat map: x across, y up, one colour per category, legend on the right.
#[derive(Debug, Clone)]
pub(crate) struct CategoryMap {
    /// Title on top, if any.
    pub(crate) title: Option<String>,
    /// The grid: cell centres and axis labels.
    pub(crate) axes: GridAxes,
    /// The categories, in legend order.
    pub(crate) categories: Vec<Category>,
    /// One cell per grid point, row by row from the bottom ([`GridAxes::index`]).
    pub(crate) cells: Vec<CategoryCell>,
    /// Line segments in data coordinates drawn over the cells (refined mode boundaries), each
    /// with its position in [`CategoryMap::segment_kinds`].
    pub(crate) segments: Vec<([(f64, f64); 2], usize)>,
    /// How each kind of segment is drawn and named in the legend.
    pub(crate) segment_kinds: Vec<SegmentKind>,
    /// Legend shows only the categories that occur (default: all, so maps compare).
    pub(crate) legend_only_present: bool,
    /// Width and height in pixels; default 1150 × 720.
    pub(crate) size: Option<(u32, u32)>,
}

impl CategoryMap {
    /// A map with the given axes, categories and cells.
    pub(crate) fn new(axes: GridAxes, categories: Vec<Category>, cells: Vec<CategoryCell>) -> Self {
        Self {
            title: None,
            axes,
            categories,
            cells,
            segments: Vec::new(),
            segment_kinds: Vec::new(),
            legend_only_present: false,
            size: None,
        }
    }

    /// Sets the title.
    pub(crate) fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Draws `segments` (data coordinates) over the cells, each in the style of its kind (a
    /// position in `kinds`), and lists the kinds that occur under the legend.
    pub(crate) fn segments(
        mut self,
        segments: Vec<([(f64, f64); 2], usize)>,
        kinds: Vec<SegmentKind>,
    ) -> Self {
        self.segments = segments;
        self.segment_kinds = kinds;
        self
    }

    /// Lists only the categories that occur in the legend.
    pub(crate) fn legend_only_present(mut self) -> Self {
        self.legend_only_present = true;
        self
    }

    /// Sets the size in pixels.
    pub(crate) fn size(mut self, width: u32, height: u32) -> Self {
        self.size = Some((width, height));
        self
    }

    fn check(&self) -> anyhow::Result<()> {
        self.axes.check(self.cells.len())?;
        if let Some((i, c)) = self
            .cells
            .iter()
            .enumerate()
            .find(|(_, c)| self.category(c.category).is_none())
        {
            anyhow::bail!(
                "cell {i} has category {} but the map defines only codes {:?}",
                c.category,
                self.categories.iter().map(|c| c.code).collect::<Vec<_>>()
            );
        }
        Ok(())
    }

    fn category(&self, code: u8) -> Option<&Category> {
        self.categories.iter().find(|c| c.code == code)
    }

    /// The legend's entries: every category, or those that occur.
    pub(crate) fn legend_entries(&self) -> Vec<(Rgb, String)> {
        self.categories
            .iter()
            .filter(|c| {
                !self.legend_only_present || self.cells.iter().any(|x| x.category == c.code)
            })
            .map(|c| (c.color, c.label.clone()))
            .collect()
    }
}

impl Figure for CategoryMap {
    fn size(&self) -> (u32, u32) {
        self.size.unwrap_or((1150, 720))
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        self.check()?;
        let area = frame(root, self.title.as_deref())?;
        let (w, _) = area.dim_in_pixel();
        let (main, legend) = area.split_horizontally(w.saturating_sub(250));
        let (xe, ye) = (edges(&self.axes.x), edges(&self.axes.y));
        let mut chart = grid_chart(&main, &self.axes, &xe, &ye)?;
        let nx = self.axes.x.len();
        let rects = self.cells.iter().enumerate().filter_map(|(i, cell)| {
            let (ix, iy) = (i % nx, i / nx);
            let color = self.category(cell.category)?.color.color();
            Some(Rectangle::new(
                [(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])],
                color.filled(),
            ))
        });
        chart.draw_series(rects).map_err(plot_err)?;
        for (seg, kind) in &self.segments {
            let Some(k) = self.segment_kinds.get(*kind) else {
                continue;
            };
            let (c, halo) = (k.color.color(), k.color.contrast().color());
            chart
                .draw_series(LineSeries::new(seg.to_vec(), halo.stroke_width(5)))
                .map_err(plot_err)?;
            let style = c.stroke_width(2);
            match k.dash {
                Some((on, off)) => chart
                    .draw_series(DashedLineSeries::new(seg.to_vec(), on, off, style))
                    .map_err(plot_err)?,
                None => chart
                    .draw_series(LineSeries::new(seg.to_vec(), style))
                    .map_err(plot_err)?,
            };
        }
        // The texts after the segments, each on a patch of its cell's colour: a boundary
        // through a cell never hides its number.
        let texts: Vec<CellText> = self
            .cells
            .iter()
            .enumerate()
            .filter_map(|(i, cell)| {
                let (text, cat) = (cell.text.as_deref()?, self.category(cell.category)?);
                let (ix, iy) = (i % nx, i / nx);
                Some((
                    ((xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])),
                    text,
                    cat.color,
                ))
            })
            .collect();
        if let Some(size) = text_size(&chart, &texts) {
            for (corners, text, fill) in texts {
                cell_text(&mut chart, corners, text, fill, size)?;
            }
        }
        let (_, lh) = legend.dim_in_pixel();
        let rows = self.legend_entries().len() as u32;
        let (swatches, lines) = legend.split_vertically((68 + 24 * rows).min(lh));
        swatch_legend(&swatches, "mode", &self.legend_entries())?;
        let present: Vec<&SegmentKind> = self
            .segment_kinds
            .iter()
            .enumerate()
            .filter(|(i, _)| self.segments.iter().any(|(_, k)| k == i))
            .map(|(_, k)| k)
            .collect();
        segment_legend(&lines, &present)
    }
}

/// The key to the segments' styles under the mode legend.
fn segment_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    kinds: &[&SegmentKind],
) -> anyhow::Result<()> {
    if kinds.is_empty() {
        return Ok(());
    }
    let (x0, mut y) = (12, 12);
    let head = TextStyle::from((FONT, DESC_PX)).pos(Pos::new(HPos::Left, VPos::Center));
    area.draw(&Text::new("boundary", (x0, y), head))
        .map_err(plot_err)?;
    y += 28;
    let style = TextStyle::from((FONT, LABEL_PX)).pos(Pos::new(HPos::Left, VPos::Center));
    for k in kinds {
        let ends = vec![(x0, y), (x0 + 28, y)];
        area.draw(&Rectangle::new(
            [(x0 - 2, y - 6), (x0 + 30, y + 6)],
            k.color.contrast().color().filled(),
        ))
        .map_err(plot_err)?;
        let line = k.color.color().stroke_width(2);
        match k.dash {
            Some((on, off)) => {
                let mut a = x0;
                while a < x0 + 28 {
                    let b = (a + on as i32).min(x0 + 28);
                    area.draw(&PathElement::new(vec![(a, y), (b, y)], line))
                        .map_err(plot_err)?;
                    a = b + off as i32;
                }
            }
            None => area.draw(&PathElement::new(ends, line)).map_err(plot_err)?,
        }
        area.draw(&Text::new(k.label.clone(), (x0 + 38, y), style.clone()))
            .map_err(plot_err)?;
        y += 24;
    }
    Ok(())
}

/// A chart over the cell edges with labelled axes and no grid lines.
pub(crate) fn grid_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    axes: &GridAxes,
    xe: &[f64],
    ye: &[f64],
) -> anyhow::Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>> {
    let (x0, x1) = (xe[0], xe[xe.len() - 1]);
    let (y0, y1) = (ye[0], ye[ye.len() - 1]);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_err)?;
    let (fx, fy) = (tick_fn(x1 - x0), tick_fn(y1 - y0));
    // A strip (one row, no y label, e.g. a mode timeline) has no y scale to show.
    let strip = axes.y.len() == 1 && axes.y_label.is_empty();
    // One row is one band: its value at its middle, not a scale around it.
    let one_row = axes.y.len() == 1;
    chart
        .configure_mesh()
        .disable_mesh()
        .y_labels(if one_row { 0 } else { 10 })
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_desc(axes.x_label.as_str())
        .y_desc(axes.y_label.as_str())
        .label_style((FONT, LABEL_PX))
        .axis_desc_style((FONT, DESC_PX))
        .draw()
        .map_err(plot_err)?;
    if one_row && !strip {
        let (px, py) = chart.backend_coord(&(x0, axes.y[0]));
        let (ox, oy) = area.get_base_pixel();
        let style = TextStyle::from((FONT, LABEL_PX)).pos(Pos::new(HPos::Right, VPos::Center));
        let (px, py) = (px - ox, py - oy);
        area.draw(&PathElement::new(vec![(px - 6, py), (px, py)], BLACK))
            .map_err(plot_err)?;
        area.draw(&Text::new(
            crate::numfmt::num(axes.y[0]),
            (px - 10, py),
            style,
        ))
        .map_err(plot_err)?;
    }
    Ok(chart)
}

/// A cell's corners (data coordinates), its text and its fill colour.
type CellText<'a> = (((f64, f64), (f64, f64)), &'a str, Rgb);

/// One font size for every cell text: the largest (up to 16 px) at which each text fits its
/// cell (90 % of its width, 70 % of its height), so a period-180 cell has its number when a
/// period-8 cell has; `None` when they do not all fit at 7 px, and none is written.
fn text_size<DB: DrawingBackend>(
    chart: &ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    texts: &[CellText],
) -> Option<f64> {
    let mut size: f64 = 16.0;
    for (corners, text, _) in texts {
        let (a, b) = (
            chart.backend_coord(&corners.0),
            chart.backend_coord(&corners.1),
        );
        let (w_px, h_px) = ((b.0 - a.0).abs() as f64, (b.1 - a.1).abs() as f64);
        let width_at_16 = text_width(text, 16.0).max(1.0);
        size = size.min(0.7 * h_px).min(16.0 * 0.9 * w_px / width_at_16);
    }
    (!texts.is_empty() && size >= 7.0).then_some(size.floor())
}

/// Writes `text` centred in the cell with corners `corners`, on a patch of `fill` (the cell's
/// colour) in its contrast colour.
fn cell_text<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    corners: ((f64, f64), (f64, f64)),
    text: &str,
    fill: Rgb,
    size: f64,
) -> anyhow::Result<()> {
    let centre = (
        0.5 * (corners.0 .0 + corners.1 .0),
        0.5 * (corners.0 .1 + corners.1 .1),
    );
    let (cx, cy) = chart.backend_coord(&centre);
    let half_w = (0.5 * text_width(text, size)).ceil() as i32 + 1;
    let half_h = (0.5 * size).ceil() as i32;
    let area = chart.plotting_area().strip_coord_spec();
    let (ox, oy) = chart.plotting_area().get_base_pixel();
    let (px, py) = (cx - ox, cy - oy);
    area.draw(&Rectangle::new(
        [(px - half_w, py - half_h), (px + half_w, py + half_h)],
        fill.color().filled(),
    ))
    .map_err(plot_err)?;
    let color = fill.contrast().color();
    let style = TextStyle::from((FONT, size))
        .color(&color)
        .pos(Pos::new(HPos::Center, VPos::Center));
    area.draw(&Text::new(text.to_string(), (px, py), style))
        .map_err(plot_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::test_util::{check_png, check_svg};
    use super::*;

    fn demo(nx: usize, ny: usize) -> CategoryMap {
        let x: Vec<f64> = (0..nx).map(|i| 30.0 + i as f64).collect();
        let y: Vec<f64> = (0..ny).map(|i| 100.0 * i as f64).collect();
        let cells = (0..nx * ny)
            .map(|i| {
                let m = Mode::ALL[(i / 3) % Mode::ALL.len()];
                let cell = CategoryCell::new(mode_code(m));
                if m == Mode::PeriodN {
                    cell.text("3")
                } else {
                    cell
                }
            })
            .collect();
        CategoryMap::new(
            GridAxes::new(x, "f [Hz]", y, "m_a [kg]"),
            mode_categories_of(true),
            cells,
        )
        .title("frame1: operating modes")
    }

    #[test]
    fn mode_map_png_has_every_mode_colour_and_svg_has_labels() {
        let map = demo(31, 12);
        let colours: Vec<Rgb> = Mode::ALL.iter().map(|&m| mode_color(m)).collect();
        check_png(&map, &colours);
        check_svg(
            &map,
            &[
                "f [Hz]",
                "m_a [kg]",
                "double jump",
                "period-2 alternating",
                "chaotic",
                ">\n3\n<",
            ],
        );
    }

    #[test]
    fn text_is_left_out_where_it_does_not_fit() {
        let mut map = demo(200, 150);
        for c in &mut map.cells {
            c.text = Some("12".into());
        }
        let svg = String::from_utf8(map.render(super::super::Format::Svg).unwrap()).unwrap();
        assert!(
            !svg.contains(">\n12\n<"),
            "text drawn into cells a few pixels wide"
        );
    }

    #[test]
    fn unknown_category_and_wrong_cell_count_are_errors() {
        let mut map = demo(4, 2);
        map.cells[5].category = 42;
        let e = map
            .render(super::super::Format::Png)
            .unwrap_err()
            .to_string();
        assert!(e.contains("cell 5") && e.contains("42"), "{e}");
        map.cells.pop();
        let e = map
            .render(super::super::Format::Png)
            .unwrap_err()
            .to_string();
        assert!(e.contains("7 cells") && e.contains("4 x 2"), "{e}");
    }

    #[test]
    fn codes_are_positions_in_the_core_list() {
        assert_eq!(mode_code(Mode::Chaotic), 5);
        let failed = usize::from(mode_code(Mode::Failed));
        assert_eq!(mode_categories()[failed].label, "failed");
        let mut colours: Vec<u32> = Mode::ALL
            .iter()
            .map(|&m| {
                let c = mode_color(m);
                (u32::from(c.0) << 16) | (u32::from(c.1) << 8) | u32::from(c.2)
            })
            .collect();
        colours.sort_unstable();
        colours.dedup();
        assert_eq!(colours.len(), Mode::ALL.len(), "one colour per mode");
    }

    fn svg(map: &CategoryMap) -> String {
        String::from_utf8(map.render(super::super::Format::Svg).unwrap()).unwrap()
    }

    #[test]
    fn every_period_gets_its_number_in_one_size_or_none_does() {
        let mut map = demo(31, 9);
        let n = map.cells.len();
        map.cells[n - 1] = CategoryCell::new(mode_code(Mode::PeriodN)).text("180");
        map.cells[n - 2] = CategoryCell::new(mode_code(Mode::PeriodN)).text("8");
        let svg = svg(&map);
        assert!(
            svg.contains(">\n180\n<") && svg.contains(">\n8\n<"),
            "a number left out"
        );
        let sizes: std::collections::BTreeSet<&str> = svg
            .split("<text")
            .filter(|t| t.contains(">\n180\n<") || t.contains(">\n8\n<") || t.contains(">\n3\n<"))
            .filter_map(|t| t.split("font-size=\"").nth(1)?.split('"').next())
            .collect();
        assert_eq!(sizes.len(), 1, "{sizes:?}");
    }

    #[test]
    fn numbers_stand_on_top_of_the_boundaries_and_each_kind_has_a_key() {
        let kinds = vec![
            SegmentKind {
                label: "period doubling".into(),
                color: Rgb(0, 0, 0),
                dash: None,
            },
            SegmentKind {
                label: "fold (a jump)".into(),
                color: Rgb(0, 0, 0),
                dash: Some((9, 5)),
            },
        ];
        let map = demo(31, 9).segments(
            vec![
                ([(36.0, -50.0), (36.0, 50.0)], 0),
                ([(37.0, -50.0), (37.0, 50.0)], 1),
            ],
            kinds,
        );
        let svg = svg(&map);
        // The segments' halos are the picture's only 5 px strokes.
        let last_line = svg.rfind("stroke-width=\"5\"").expect("a segment's halo");
        let first_number = svg.find(">\n3\n<").unwrap();
        assert!(first_number > last_line, "a boundary drawn over a number");
        assert!(svg.contains("period doubling") && svg.contains("fold (a jump)"));
    }

    #[test]
    fn one_row_is_one_band_labelled_with_its_value() {
        let cells = (0..5).map(|_| CategoryCell::new(0)).collect();
        let axes = GridAxes::new(
            vec![40.0, 41.0, 42.0, 43.0, 44.0],
            "f [Hz]",
            vec![350.0],
            "m_a [kg]",
        );
        let svg = svg(&CategoryMap::new(axes, mode_categories(), cells));
        assert!(svg.contains(">\n350\n<"), "no 350 on the axis");
        for scale in ["335", "340", "345", "355", "360", "365"] {
            assert!(
                !svg.contains(&format!(">\n{scale}\n<")),
                "a {scale} kg tick for one row"
            );
        }
    }
}
