//! [`ValueMap`]: a continuous heat map (e.g. peak soil force over frequency × load) with a
//! colour bar, in the perceptually uniform, colour-blind friendly viridis colour map. Cells can
//! be masked (drawn in a named flat colour instead of their value, e.g. infeasible operating
//! points) and [`Marker`]s drawn on top.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::categorical::grid_chart;
use super::common::{
    edges, frame, padded_range, plot_err, swatch_legend, tick_fn, DESC_PX, LABEL_PX,
};
use super::markers::{draw_markers, Marker};
use super::{Figure, GridAxes, Rgb, FONT};

/// Colour of cells without a value (`NaN`).
pub(crate) const NO_VALUE: Rgb = Rgb::hex(0xE0E0E0);

/// Viridis at `s` in [0, 1] (clamped), interpolated from nine samples of matplotlib's table.
pub(crate) fn viridis(s: f64) -> Rgb {
    const ANCHORS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let pos = s * (ANCHORS.len() - 1) as f64;
    let i = (pos.floor() as usize).min(ANCHORS.len() - 2);
    let f = pos - i as f64;
    let lerp = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    Rgb(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// A continuous heat map: x across, y up, colour by value, colour bar on the right.
#[derive(Debug, Clone)]
pub(crate) struct ValueMap {
    /// Title on top, if any.
    pub(crate) title: Option<String>,
    /// The grid: cell centres and axis labels.
    pub(crate) axes: GridAxes,
    /// One value per cell, row by row from the bottom ([`GridAxes::index`]); `NaN` = no value.
    pub(crate) values: Vec<f64>,
    /// Colour bar label with unit, e.g. `peak F_b [kN]`.
    pub(crate) value_label: String,
    /// Colour range; default: the finite values' min and max. Values outside are clamped.
    pub(crate) range: Option<(f64, f64)>,
    /// Width and height in pixels; default 1150 × 720.
    pub(crate) size: Option<(u32, u32)>,
    /// Named flat colours for masked cells (legend entries under the colour bar).
    pub(crate) masks: Vec<(Rgb, String)>,
    /// Per cell: the index into [`masks`](Self::masks) to draw it with instead of its value;
    /// empty = no cell masked.
    pub(crate) mask_of: Vec<Option<usize>>,
    /// Points drawn on top of the cells.
    pub(crate) markers: Vec<Marker>,
}

impl ValueMap {
    /// A map with the given axes, values and value label.
    pub(crate) fn new(axes: GridAxes, values: Vec<f64>, value_label: impl Into<String>) -> Self {
        Self {
            title: None,
            axes,
            values,
            value_label: value_label.into(),
            range: None,
            size: None,
            masks: Vec::new(),
            mask_of: Vec::new(),
            markers: Vec::new(),
        }
    }

    /// Draws cell `i` in `masks[mask_of[i]]` instead of its value where `mask_of[i]` is set.
    pub(crate) fn masked(mut self, masks: Vec<(Rgb, String)>, mask_of: Vec<Option<usize>>) -> Self {
        self.masks = masks;
        self.mask_of = mask_of;
        self
    }

    /// Draws `markers` on top.
    pub(crate) fn markers(mut self, markers: Vec<Marker>) -> Self {
        self.markers = markers;
        self
    }

    fn mask(&self, i: usize) -> Option<Rgb> {
        let m = (*self.mask_of.get(i)?)?;
        self.masks.get(m).map(|(c, _)| *c)
    }

    /// Sets the title.
    pub(crate) fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Fixes the colour range (to compare several maps).
    pub(crate) fn range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }

    fn value_range(&self) -> (f64, f64) {
        match self.range {
            Some((lo, hi)) if lo.is_finite() && hi.is_finite() && hi > lo => (lo, hi),
            _ => padded_range(&self.values, 0.0),
        }
    }

    fn color_of(&self, v: f64, (lo, hi): (f64, f64)) -> Rgb {
        if v.is_finite() {
            viridis((v - lo) / (hi - lo))
        } else {
            NO_VALUE
        }
    }

    fn draw_color_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        (lo, hi): (f64, f64),
    ) -> anyhow::Result<()> {
        let legend_px = 110 + 24 * self.masks.len() as u32;
        let (bar, rest) = area.split_vertically(area.dim_in_pixel().1.saturating_sub(legend_px));
        let mut chart = ChartBuilder::on(&bar)
            .margin_top(30)
            .margin_bottom(10)
            .margin_left(10)
            .margin_right(20)
            .set_label_area_size(LabelAreaPosition::Right, 95)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(plot_err)?;
        let fy = tick_fn(hi - lo);
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_label_formatter(&fy)
            .y_desc(self.value_label.as_str())
            .label_style((FONT, LABEL_PX))
            .axis_desc_style((FONT, DESC_PX))
            .draw()
            .map_err(plot_err)?;
        const STEPS: usize = 200;
        let step = (hi - lo) / STEPS as f64;
        let strips = (0..STEPS).map(|i| {
            let v0 = lo + i as f64 * step;
            let c = viridis((i as f64 + 0.5) / STEPS as f64).color();
            Rectangle::new([(0.0, v0), (1.0, v0 + step)], c.filled())
        });
        chart.draw_series(strips).map_err(plot_err)?;
        let mut entries = self.masks.clone();
        let unmasked_nan =
            (0..self.values.len()).any(|i| !self.values[i].is_finite() && self.mask(i).is_none());
        if unmasked_nan {
            entries.push((NO_VALUE, "no value".to_string()));
        }
        if !entries.is_empty() {
            swatch_legend(&rest, "", &entries)?;
        }
        Ok(())
    }
}

impl Figure for ValueMap {
    fn size(&self) -> (u32, u32) {
        self.size.unwrap_or((1150, 720))
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        self.axes.check(self.values.len())?;
        if !self.mask_of.is_empty() && self.mask_of.len() != self.values.len() {
            anyhow::bail!(
                "{} cell masks for {} cells (expected one per cell, or none)",
                self.mask_of.len(),
                self.values.len()
            );
        }
        let area = frame(root, self.title.as_deref())?;
        let (w, _) = area.dim_in_pixel();
        let (main, legend) = area.split_horizontally(w.saturating_sub(190));
        let (xe, ye) = (edges(&self.axes.x), edges(&self.axes.y));
        let range = self.value_range();
        let mut chart = grid_chart(&main, &self.axes, &xe, &ye)?;
        let nx = self.axes.x.len();
        let rects = self.values.iter().enumerate().map(|(i, &v)| {
            let (ix, iy) = (i % nx, i / nx);
            let c = self
                .mask(i)
                .unwrap_or_else(|| self.color_of(v, range))
                .color();
            Rectangle::new([(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])], c.filled())
        });
        chart.draw_series(rects).map_err(plot_err)?;
        draw_markers(&mut chart, &self.markers)?;
        self.draw_color_bar(&legend, range)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::{check_png, check_svg};
    use super::*;

    #[test]
    fn viridis_ends_and_clamps() {
        assert_eq!(viridis(0.0), Rgb(68, 1, 84));
        assert_eq!(viridis(1.0), Rgb(253, 231, 37));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
    }

    #[test]
    fn peak_force_map_with_colour_bar() {
        let x: Vec<f64> = (0..51).map(|i| 20.0 + i as f64).collect();
        let y: Vec<f64> = (0..16).map(|i| 200.0 * i as f64).collect();
        let mut values: Vec<f64> = (0..x.len() * y.len())
            .map(|i| ((i % 51) as f64 * 0.2).sin().abs() * 50.0 + (i / 51) as f64)
            .collect();
        values[3] = f64::NAN;
        let map = ValueMap::new(
            GridAxes::new(x, "f [Hz]", y, "m_a [kg]"),
            values,
            "peak F_b [kN]",
        )
        .title("frame1: peak soil force");
        check_png(&map, &[NO_VALUE, viridis(0.0), viridis(1.0)]);
        check_svg(&map, &["f [Hz]", "m_a [kg]", "peak F_b [kN]", "no value"]);
    }

    #[test]
    fn masked_cells_take_their_colour_and_markers_their_label() {
        use super::super::markers::MarkerShape;
        let x: Vec<f64> = (0..8).map(|i| 30.0 + 2.0 * i as f64).collect();
        let y: Vec<f64> = (0..5).map(|i| 250.0 * i as f64).collect();
        let n = x.len() * y.len();
        let values: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let grey = Rgb::hex(0x999999);
        let mask_of = (0..n).map(|i| (i % 3 == 0).then_some(0)).collect();
        let map = ValueMap::new(
            GridAxes::new(x, "f [Hz]", y, "m_a [kg]"),
            values,
            "s [mm/s]",
        )
        .masked(vec![(grey, "unsafe mode".into())], mask_of)
        .markers(vec![Marker::new(
            36.0,
            500.0,
            MarkerShape::Star,
            Rgb::hex(0xD55E00),
            "optimum",
        )]);
        check_png(&map, &[grey, Rgb::hex(0xD55E00)]);
        check_svg(&map, &["unsafe mode", "optimum"]);
        let bad = ValueMap::new(
            GridAxes::new(vec![1.0], "f [Hz]", vec![1.0], "m_a [kg]"),
            vec![1.0],
            "s",
        )
        .masked(Vec::new(), vec![None, None]);
        let e = bad
            .render(super::super::Format::Png)
            .unwrap_err()
            .to_string();
        assert!(e.contains("2 cell masks for 1 cells"), "{e}");
    }
}
