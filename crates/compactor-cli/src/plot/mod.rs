//! Figures as PNG and SVG from plain data (slices and small structs, no core types), drawn with
//! plotters and a bundled font (DejaVu Sans, `assets/fonts/`), so no system font or fontconfig
//! is needed.
//!
//! - [`LinePlot`]: named time series on one or more stacked panels sharing the x axis.
//! - [`CategoryMap`]: a categorical heat map (operating modes over frequency × load), with a
//!   legend and optional text per cell; [`mode_categories`] is the fixed mode palette.
//! - [`ValueMap`]: a continuous heat map with a colour bar (peak force); cells can be masked in
//!   named flat colours and [`Marker`]s drawn on top (the optimum and the next best points).
//! - [`Scatter`]: point sets in distinct colours (bifurcation diagrams: up and down sweeps).
//! - [`XyPlot`]: curves of y over x with thin grey connectors (orbits of the plate).
//!
//! Every figure implements [`Figure`]: [`Figure::render`] gives the file's bytes (no I/O),
//! [`Figure::save`] picks PNG or SVG from the extension and writes atomically
//! ([`crate::output::write_atomic`]), [`Figure::save_in`] writes `STEM.png` and `STEM.svg`.

mod categorical;
mod common;
mod continuous;
mod lines;
mod markers;
pub(crate) mod optimize;
mod scatter;
mod xy;

#[cfg(test)]
use std::path::Path;
use std::path::PathBuf;
use std::sync::Once;

#[cfg(test)]
use anyhow::bail;
use anyhow::Context as _;
use plotters::coord::Shift;
use plotters::prelude::*;

pub(crate) use categorical::{
    mode_categories, mode_categories_of, mode_code, mode_color, Category, CategoryCell,
    CategoryMap, SegmentKind,
};
pub(crate) use common::GridAxes;
pub(crate) use continuous::ValueMap;
pub(crate) use lines::{LinePlot, Panel, Series, Strip};
pub(crate) use markers::{Marker, MarkerShape};
pub(crate) use scatter::{BranchLine, PointSet, Scatter};
pub(crate) use xy::{Curve, XyPlot};

#[cfg(test)]
use crate::output::write_atomic;
use crate::output::OutputDir;

/// The font family every figure draws with; registered by [`register_fonts`].
pub(crate) const FONT: &str = "sans-serif";

static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled font for the one face the figures use (family [`FONT`], normal style;
/// plotters falls back to it for other styles). Idempotent; [`Figure::render`] calls it too.
pub(crate) fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is compiled in and known good; a failure here is a build defect.
        if plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_err() {
            panic!("the bundled font assets/fonts/DejaVuSans.ttf is not a valid TrueType font");
        }
    });
}

/// A colour, 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// From `0xRRGGBB`.
    pub(crate) const fn hex(v: u32) -> Self {
        Rgb((v >> 16) as u8, (v >> 8) as u8, v as u8)
    }

    pub(crate) fn color(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }

    /// Black or white, whichever reads better on this colour.
    pub(crate) fn contrast(self) -> Rgb {
        let lum = 0.2126 * self.0 as f64 + 0.7152 * self.1 as f64 + 0.0722 * self.2 as f64;
        if lum > 128.0 {
            Rgb(0, 0, 0)
        } else {
            Rgb(255, 255, 255)
        }
    }
}

/// Okabe–Ito colours (distinguishable with the common colour-vision deficiencies), in the
/// order lines and point sets take them: blue, vermillion, bluish green, orange, reddish purple,
/// sky blue, black, yellow.
pub(crate) const PALETTE: [Rgb; 8] = [
    Rgb::hex(0x0072B2),
    Rgb::hex(0xD55E00),
    Rgb::hex(0x009E73),
    Rgb::hex(0xE69F00),
    Rgb::hex(0xCC79A7),
    Rgb::hex(0x56B4E9),
    Rgb::hex(0x000000),
    Rgb::hex(0xF0E442),
];

/// File format of a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    /// PNG raster.
    Png,
    /// SVG vector graphics (text stays text).
    Svg,
}

impl Format {
    /// The format named by `path`'s extension (`.png` or `.svg`).
    #[cfg(test)]
    pub(crate) fn from_path(path: &Path) -> anyhow::Result<Self> {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("png") => Ok(Format::Png),
            Some(e) if e.eq_ignore_ascii_case("svg") => Ok(Format::Svg),
            _ => bail!(
                "`{}`: cannot tell the picture format; end the name in .png or .svg",
                path.display()
            ),
        }
    }

    /// The file extension, without the dot.
    pub(crate) fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
        }
    }
}

/// A figure that can draw itself on any plotters backend.
pub(crate) trait Figure {
    /// Size in pixels (width, height).
    fn size(&self) -> (u32, u32);

    /// Draws the whole figure on `root` (the same code for PNG and SVG).
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()>;

    /// The bytes of the figure as a PNG or SVG file; no I/O.
    fn render(&self, format: Format) -> anyhow::Result<Vec<u8>> {
        register_fonts();
        let (w, h) = self.size();
        match format {
            Format::Png => {
                let mut rgb = vec![0u8; w as usize * h as usize * 3];
                {
                    let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
                    self.draw_on(&root)?;
                    root.present().map_err(common::plot_err)?;
                }
                encode_png(&rgb, w, h)
            }
            Format::Svg => {
                let mut svg = String::new();
                {
                    let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                    self.draw_on(&root)?;
                    root.present().map_err(common::plot_err)?;
                }
                Ok(svg.into_bytes())
            }
        }
    }

    /// Writes the figure to `path` (format from the extension), atomically.
    #[cfg(test)]
    fn save(&self, path: &Path) -> anyhow::Result<()> {
        let format = Format::from_path(path)?;
        let bytes = self
            .render(format)
            .with_context(|| format!("drawing `{}`", path.display()))?;
        write_atomic(path, |w| Ok(w.write_all(&bytes)?))
    }

    /// The bytes of `STEM.png` and `STEM.svg`, named, for an output set that writes them all
    /// or none.
    fn rendered(&self, stem: &str) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
        [Format::Png, Format::Svg]
            .into_iter()
            .map(|format| {
                let name = format!("{stem}.{}", format.extension());
                let bytes = self
                    .render(format)
                    .with_context(|| format!("drawing `{name}`"))?;
                Ok((name, bytes))
            })
            .collect()
    }

    /// Writes `STEM.png` and `STEM.svg` into `out`; returns their paths.
    fn save_in(&self, out: &OutputDir, stem: &str) -> anyhow::Result<Vec<PathBuf>> {
        self.rendered(stem)?
            .into_iter()
            .map(|(name, bytes)| out.write_bytes(&name, &bytes))
            .collect()
    }
}

pub(crate) fn encode_png(rgb: &[u8], w: u32, h: u32) -> anyhow::Result<Vec<u8>> {
    use image::ImageEncoder as _;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(rgb, w, h, image::ColorType::Rgb8)
        .context("encoding PNG")?;
    Ok(png)
}

#[cfg(test)]
pub(crate) mod test_util {
    use super::*;

    /// Decodes a PNG and returns (width, height, RGB pixels).
    pub(crate) fn decode(png: &[u8]) -> (u32, u32, Vec<[u8; 3]>) {
        let img = image::load_from_memory_with_format(png, image::ImageFormat::Png)
            .expect("a valid PNG")
            .to_rgb8();
        let (w, h) = img.dimensions();
        (w, h, img.pixels().map(|p| p.0).collect())
    }

    /// Checks a PNG rendering: right size, more than one colour, and these colours present.
    pub(crate) fn check_png<F: Figure>(fig: &F, must_contain: &[Rgb]) {
        let png = fig.render(Format::Png).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let (w, h, px) = decode(&png);
        assert_eq!((w, h), fig.size());
        let first = px[0];
        assert!(px.iter().any(|p| *p != first), "all pixels are {first:?}");
        for c in must_contain {
            assert!(
                px.contains(&[c.0, c.1, c.2]),
                "colour {c:?} does not appear in the PNG"
            );
        }
    }

    /// Checks an SVG rendering contains each text.
    pub(crate) fn check_svg<F: Figure>(fig: &F, texts: &[&str]) {
        let svg = String::from_utf8(fig.render(Format::Svg).unwrap()).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(80)]);
        for t in texts {
            assert!(svg.contains(t), "`{t}` missing from the SVG");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_font_is_registered_and_measures_text() {
        register_fonts();
        let font = FontDesc::new(FontFamily::SansSerif, 20.0, FontStyle::Normal);
        let (w, h) = font.box_size("force [kN]").unwrap();
        assert!(w > 50 && h > 5, "{w} x {h}");
    }

    #[test]
    fn format_from_extension() {
        assert_eq!(
            Format::from_path(Path::new("a/b.PNG")).unwrap(),
            Format::Png
        );
        assert_eq!(Format::from_path(Path::new("b.svg")).unwrap(), Format::Svg);
        let e = Format::from_path(Path::new("b.jpg"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("b.jpg") && e.contains(".png or .svg"), "{e}");
    }

    #[test]
    fn save_in_writes_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("compactor-plot-save-{}", std::process::id()));
        let out = OutputDir::create(&dir).unwrap();
        let x = [0.0, 1.0];
        let fig =
            LinePlot::new("t [s]").panel(Panel::new("z [mm]").series(Series::new("z", &x, &x)));
        let paths = fig.save_in(&out, "z").unwrap();
        assert_eq!(paths, [dir.join("z.png"), dir.join("z.svg")]);
        assert!(std::fs::metadata(&paths[0]).unwrap().len() > 1000);
        fig.save(&dir.join("again.svg")).unwrap();
        assert!(fig.save(&dir.join("bad.gif")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// `COMPACTOR_PLOT_GALLERY=DIR cargo test -p compactor-cli gallery -- --ignored` writes one of
/// each figure into DIR, to look at.
#[cfg(test)]
mod gallery {
    use super::*;

    #[test]
    #[ignore = "writes pictures for a person to look at"]
    fn gallery() {
        use compactor_core::modes::Mode;
        let dir = std::env::var("COMPACTOR_PLOT_GALLERY").unwrap_or_else(|_| "gallery".into());
        let out = OutputDir::create(dir).unwrap();
        let t: Vec<f64> = (0..800).map(|i| i as f64 * 1e-4).collect();
        let fb: Vec<f64> = t
            .iter()
            .map(|t| ((320.0 * t).sin() * 40.0).max(0.0))
            .collect();
        let fex: Vec<f64> = t.iter().map(|t| (320.0 * t).cos() * 65.0).collect();
        let z: Vec<f64> = t.iter().map(|t| (320.0 * t).sin() * 1.5).collect();
        LinePlot::new("t [s]")
            .title("frame1, m_a = 250 kg: last four periods")
            .panel(
                Panel::new("force [kN]")
                    .series(Series::new("F_b", &t, &fb))
                    .series(Series::new("F_ex", &t, &fex)),
            )
            .panel(Panel::new("z1 [mm]").series(Series::new("z1", &t, &z)))
            .save_in(&out, "lines")
            .unwrap();
        let x: Vec<f64> = (0..61).map(|i| 30.0 + 0.5 * i as f64).collect();
        let y: Vec<f64> = (0..16).map(|i| 200.0 * i as f64).collect();
        let cells = (0..x.len() * y.len())
            .map(|i| {
                let m = Mode::ALL[(i % 61 / 8 + i / 61 / 4) % Mode::ALL.len()];
                let c = CategoryCell::new(mode_code(m));
                if m == Mode::PeriodN {
                    c.text("3")
                } else {
                    c
                }
            })
            .collect();
        let axes = GridAxes::new(x.clone(), "f [Hz]", y.clone(), "m_a [kg]");
        CategoryMap::new(axes.clone(), crate::plot::mode_categories_of(true), cells)
            .title("frame1: operating modes, k_e = 4.08e7 N/m")
            .save_in(&out, "modes")
            .unwrap();
        let values = (0..axes.cell_count())
            .map(|i| ((i % 61) as f64 * 0.1).sin().abs() * 50.0 + (i / 61) as f64)
            .collect();
        ValueMap::new(axes, values, "peak F_b [kN]")
            .title("frame1: peak soil force")
            .save_in(&out, "peak_force")
            .unwrap();
        let f: Vec<f64> = (0..2000).map(|i| 20.0 + i as f64 * 0.025).collect();
        let up: Vec<f64> = f.iter().map(|f| (f * 0.3).sin() * 20.0 + 30.0).collect();
        let down: Vec<f64> = f.iter().map(|f| (f * 0.31).sin() * 20.0 + 30.0).collect();
        Scatter::new("f [Hz]", "peak F_b [kN]")
            .title("frame1, m_a = 250 kg: bifurcation diagram")
            .set(PointSet::new("sweep up", &f, &up))
            .set(PointSet::new("sweep down", &f, &down))
            .save_in(&out, "bifurcation")
            .unwrap();
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_module_docs() {
        use crate::plot::{Figure, LinePlot, Panel, Series};
        let t = [0.0, 0.01, 0.02, 0.03];
        let f_b = [0.0, 12.0, 30.0, 4.0];
        let f_ex = [10.0, -5.0, -10.0, 5.0];
        LinePlot::new("t [s]")
            .title("frame1, m_a = 250 kg")
            .panel(
                Panel::new("force [kN]")
                    .series(Series::new("F_b", &t, &f_b))
                    .series(Series::new("F_ex", &t, &f_ex)),
            )
            .render(crate::plot::Format::Png)
            .unwrap();
    }
}
