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
pub struct Category {
    /// The code cells refer to (see [`CategoryCell::category`]).
    pub code: u8,
    /// Name in the legend.
    pub label: String,
    /// Fill colour.
    pub color: Rgb,
}

/// The colour of `mode` in a mode map: the Okabe–Ito palette (colour-blind friendly) plus
/// yellow, grey and black.
pub fn mode_color(mode: Mode) -> Rgb {
    match mode {
        Mode::ContinuousContact => Rgb::hex(0x56B4E9),
        Mode::PeriodicLossOfContact => Rgb::hex(0x009E73),
        Mode::DoubleJump => Rgb::hex(0xE69F00),
        Mode::Period2Alternating => Rgb::hex(0xCC79A7),
        Mode::PeriodN => Rgb::hex(0x0072B2),
        Mode::Chaotic => Rgb::hex(0xD55E00),
        Mode::QuasiPeriodic => Rgb::hex(0xF0E442),
        Mode::Unresolved => Rgb::hex(0xC8C8C8),
        _ => Rgb::hex(0x000000),
    }
}

/// The cell code of `mode` in a [`CategoryMap`] whose categories are [`mode_categories`]: its
/// position in the core's [`Mode::ALL`].
pub fn mode_code(mode: Mode) -> u8 {
    Mode::ALL
        .iter()
        .position(|m| *m == mode)
        .unwrap_or(Mode::ALL.len() - 1) as u8
}

/// The mode categories in code order, for [`CategoryMap::categories`].
pub fn mode_categories() -> Vec<Category> {
    Mode::ALL
        .iter()
        .map(|&m| Category {
            code: mode_code(m),
            label: m.label().to_string(),
            color: mode_color(m),
        })
        .collect()
}

/// One cell: its category code and an optional short text (e.g. `"3"` for period 3).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CategoryCell {
    /// A [`Category::code`] of the map.
    pub category: u8,
    /// Written in the cell when it fits.
    pub text: Option<String>,
}

impl CategoryCell {
    /// A cell of `category` with no text.
    pub fn new(category: u8) -> Self {
        Self {
            category,
            text: None,
        }
    }

    /// The same cell with a text.
    pub fn text(mut self, text: impl Into<String>) -> Self {
        self.text = Some(text.into());
        self
    }
}

/// A categorical heat map: x across, y up, one colour per category, legend on the right.
#[derive(Debug, Clone)]
pub struct CategoryMap {
    /// Title on top, if any.
    pub title: Option<String>,
    /// The grid: cell centres and axis labels.
    pub axes: GridAxes,
    /// The categories, in legend order.
    pub categories: Vec<Category>,
    /// One cell per grid point, row by row from the bottom ([`GridAxes::index`]).
    pub cells: Vec<CategoryCell>,
    /// Line segments in data coordinates drawn over the cells (refined mode boundaries).
    pub segments: Vec<[(f64, f64); 2]>,
    /// Legend shows only the categories that occur (default: all, so maps compare).
    pub legend_only_present: bool,
    /// Width and height in pixels; default 1150 × 720.
    pub size: Option<(u32, u32)>,
}

impl CategoryMap {
    /// A map with the given axes, categories and cells.
    pub fn new(axes: GridAxes, categories: Vec<Category>, cells: Vec<CategoryCell>) -> Self {
        Self {
            title: None,
            axes,
            categories,
            cells,
            segments: Vec::new(),
            legend_only_present: false,
            size: None,
        }
    }

    /// Sets the title.
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Draws `segments` (data coordinates) over the cells, black on a white halo.
    pub fn segments(mut self, segments: Vec<[(f64, f64); 2]>) -> Self {
        self.segments = segments;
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

    fn legend_entries(&self) -> Vec<(Rgb, String)> {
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
        for (i, cell) in self.cells.iter().enumerate() {
            if let (Some(text), Some(cat)) = (&cell.text, self.category(cell.category)) {
                let (ix, iy) = (i % nx, i / nx);
                let corners = ((xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1]));
                cell_text(&mut chart, corners, text, cat.color.contrast())?;
            }
        }
        for seg in &self.segments {
            chart
                .draw_series(LineSeries::new(seg.to_vec(), WHITE.stroke_width(5)))
                .map_err(plot_err)?;
            chart
                .draw_series(LineSeries::new(seg.to_vec(), BLACK.stroke_width(2)))
                .map_err(plot_err)?;
        }
        swatch_legend(&legend, "mode", &self.legend_entries())
    }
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
    chart
        .configure_mesh()
        .disable_mesh()
        .y_labels(if strip { 0 } else { 10 })
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_desc(axes.x_label.as_str())
        .y_desc(axes.y_label.as_str())
        .label_style((FONT, LABEL_PX))
        .axis_desc_style((FONT, DESC_PX))
        .draw()
        .map_err(plot_err)?;
    Ok(chart)
}

/// Writes `text` centred in the cell with corners `corners` when it fits.
fn cell_text<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    corners: ((f64, f64), (f64, f64)),
    text: &str,
    color: Rgb,
) -> anyhow::Result<()> {
    let (a, b) = (
        chart.backend_coord(&corners.0),
        chart.backend_coord(&corners.1),
    );
    let (w_px, h_px) = ((b.0 - a.0).abs() as f64, (b.1 - a.1).abs() as f64);
    let size = (0.7 * h_px).min(16.0);
    if size < 7.0 || text_width(text, size) > 0.9 * w_px {
        return Ok(());
    }
    let centre = (
        0.5 * (corners.0 .0 + corners.1 .0),
        0.5 * (corners.0 .1 + corners.1 .1),
    );
    let color = color.color();
    let style = TextStyle::from((FONT, size))
        .color(&color)
        .pos(Pos::new(HPos::Center, VPos::Center));
    chart
        .draw_series(std::iter::once(Text::new(text.to_string(), centre, style)))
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
            mode_categories(),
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
}
