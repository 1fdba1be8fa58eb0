//! `compactor field orbit REC --layout L --window A..B --out DIR`: the orbits of the plate's
//! front, rear and centre over a window (orbit.csv and its picture), by field-io's filtered
//! double integration.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _};
use clap::Args;
use compactor_core::series::finite_range;
use compactor_core::TimeSeries;
use field_io::{OrbitOptions, ReadOptions, Recording, DEFAULT_PAD_S};

use super::{span_of, window_of};
use crate::context::Context;
use crate::inputs::Inputs;
use crate::numfmt::{num, plural};
use crate::output::OutputSet;
use crate::plot::{Curve, Figure, XyPlot, PALETTE};
use crate::recording_arg::{
    gap_note, load_layout, open_recording, parse_window, reading_warnings, GAPS_IN_ORBITS,
};
use crate::scenario_arg::finite_f64;
use crate::series_csv::series_csv;

pub(super) const ORBIT_HELP: &str = "\
Examples:
  compactor field orbit lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.06 --out runs/p1
  compactor field orbit lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.06 --inflate 5 --out runs/p1

Writes orbit.csv (t_s, front_fwd_m, front_up_m, rear_fwd_m, rear_up_m, centre_fwd_m, centre_up_m:
dynamic displacements, forward and up positive, never inflated) and orbit.png/.svg. The orbits
are computed over the window widened by --pad on each side (filter settling) and cut back; only
the window and max(--pad, 1 s) on each side are read from the file.";

/// Arguments of `compactor field orbit`.
#[derive(Debug, Clone, Args)]
pub(crate) struct OrbitArgs {
    /// The recording (.csv or .mcap).
    #[arg(value_name = "REC")]
    pub(crate) recording: PathBuf,
    /// The sensor layout (TOML); the plate sensors need their `longitudinal` axis.
    #[arg(long, value_name = "L")]
    pub(crate) layout: PathBuf,
    /// Time window FROM..TO in s, e.g. 2.0..2.06 (a few exciter periods).
    #[arg(long, value_name = "FROM..TO", value_parser = parse_window, allow_hyphen_values = true)]
    pub(crate) window: (f64, f64),
    /// Output directory (created if needed).
    #[arg(long, value_name = "DIR")]
    pub(crate) out: PathBuf,
    /// Exaggerate the rotation in the plot: front and rear are drawn at centre + K (point -
    /// centre). 1 draws them as measured.
    #[arg(long, value_name = "K", default_value_t = 1.0, value_parser = finite_f64, allow_hyphen_values = true)]
    pub(crate) inflate: f64,
    /// High-pass corner of the double integration, Hz (default: a quarter of the lowest exciter
    /// frequency in the window).
    #[arg(long, value_name = "HZ", value_parser = finite_f64, allow_hyphen_values = true)]
    pub(crate) highpass: Option<f64>,
    /// Seconds added on each side of the window for the filters to settle.
    #[arg(long, value_name = "S", default_value_t = 0.5, value_parser = finite_f64, allow_hyphen_values = true)]
    pub(crate) pad: f64,
    /// Number of grey lines joining rear, centre and front at one instant (0 to 1000: more
    /// than a picture can show is refused, it would only cost memory).
    #[arg(long, value_name = "N", default_value_t = 12, value_parser = clap::value_parser!(u64).range(0..=1000))]
    pub(crate) connectors: u64,
}

/// Runs `compactor field orbit`.
pub(crate) fn run(args: &OrbitArgs, ctx: &mut Context) -> anyhow::Result<()> {
    if args.inflate.is_nan() || args.inflate <= 0.0 {
        bail!(
            "--inflate {}: expected a factor > 0 (1 draws the orbits as measured)",
            args.inflate
        );
    }
    if args.pad < 0.0 {
        bail!("--pad {}: expected seconds >= 0", args.pad);
    }
    if let Some(h) = args.highpass {
        if h <= 0.0 {
            bail!("--highpass {h}: expected a positive corner frequency in Hz, e.g. --highpass 10");
        }
    }
    // Before anything is read: no output may replace the recording or its layout.
    let out_dir = Inputs::new()
        .recording(&args.recording, &args.layout)
        .check_dir("--out", &args.out, |n| {
            matches!(n, "orbit.csv" | "orbit.png" | "orbit.svg")
        })?;
    let layout = load_layout(&args.layout)?;
    let out = OutputSet::begin_checked(&out_dir)?;
    let (a, b) = args.window;
    let read = ReadOptions {
        window_s: Some((a, b)),
        pad_s: args.pad.max(DEFAULT_PAD_S),
    };
    let rec = open_recording(&args.recording, &layout, &args.layout, &read)?;
    // A clipped or spiking acceleration of a plate sensor integrates to a wrong displacement,
    // a time axis in the wrong unit scales every displacement, and a gap in the time column is
    // bridged by the integration: all are said, as `field forces` says them.
    for w in reading_warnings(
        &rec,
        true,
        "the displacements are wrong where every plate sensor clips",
    ) {
        ctx.warn(w);
    }
    let exciter_hz = rec
        .angle_track()
        .ok()
        .and_then(|tr| field_io::signal::quantile(&tr.sample(rec.series.time_s()).1, 0.5));
    let csv = layout.source == field_io::SourceKind::Csv;
    if let Some(scale) = field_io::plausible::time_scale(1.0 / rec.dt_s, exciter_hz, csv) {
        ctx.warn(format!("{}: {scale}", rec.origin));
    }
    if let Some(n) = gap_note(&rec, GAPS_IN_ORBITS) {
        ctx.note(n);
    }
    let t = rec.series.time_s();
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(0.0),
    );
    // Only the window and its padding were read: an end of that stretch is the recording's
    // only where the window reaches past it, and only that end is named.
    if a >= t1 {
        bail!(
            "--window {a}..{b}: after the recording's last sample, at t = {} s (choose a window \
             that ends by it)",
            num(t1)
        );
    }
    if b <= t0 {
        bail!(
            "--window {a}..{b}: before the recording's first sample, at t = {} s (choose a \
             window that starts at or after it)",
            num(t0)
        );
    }
    let opts = OrbitOptions {
        window_s: Some(((a - args.pad).max(t0), (b + args.pad).min(t1))),
        highpass_hz: args.highpass,
    };
    let orbits = rec
        .orbits(&opts)
        .with_context(|| format!("computing the orbits of `{}`", args.recording.display()))?;
    let (w, clipped) = window_of(&orbits, Some((a, b)), "--window", false)?;
    if let Some(c) = clipped {
        ctx.warn(c);
    }
    for needed in ["front_fwd", "rear_fwd", "centre_fwd"] {
        if w.values(needed).is_none() {
            bail!(
                "`{}`: no horizontal displacement `{needed}`: give the plate accelerometers a \
                 `longitudinal` axis in the layout (front and rear sensors)",
                args.layout.display()
            );
        }
    }
    // The window used (clipped where it reached past the recording) is what the report and
    // the picture's title name.
    let used = span_of(&w);
    let files = render_orbit(&rec, &w, args, used)?;
    out.dir().write_files(&files)?;
    let mut s = String::new();
    for p in ["front", "centre", "rear"] {
        let p2p = |c: &str| {
            let (lo, hi) = finite_range(w.values(&format!("{p}_{c}")).unwrap_or(&[]));
            (hi - lo) * 1e3
        };
        let _ = writeln!(
            s,
            "{p:>6}: peak-to-peak {} mm vertical, {} mm horizontal",
            num(p2p("up")),
            num(p2p("fwd"))
        );
    }
    let _ = writeln!(
        s,
        "window t = {}..{} s ({}); wrote {}/orbit.csv, orbit.png, orbit.svg",
        num(used.0),
        num(used.1),
        plural(w.len(), "sample"),
        out.path().display()
    );
    out.commit()?;
    ctx.out.write_all(s.as_bytes())?;
    Ok(())
}

/// orbit.csv, orbit.png and orbit.svg as bytes; `window` is the window used, for the title.
pub(crate) fn render_orbit(
    rec: &Recording,
    w: &TimeSeries,
    args: &OrbitArgs,
    window: (f64, f64),
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let mm = |name: &str| -> Vec<f64> {
        w.values(name)
            .map(|v| v.iter().map(|x| x * 1e3).collect())
            .unwrap_or_default()
    };
    let (cx, cy) = (mm("centre_fwd"), mm("centre_up"));
    let k = args.inflate;
    let inflate = |p: &[f64], c: &[f64]| -> Vec<f64> {
        p.iter().zip(c).map(|(p, c)| c + k * (p - c)).collect()
    };
    let (fx, fy) = (
        inflate(&mm("front_fwd"), &cx),
        inflate(&mm("front_up"), &cy),
    );
    let (rx, ry) = (inflate(&mm("rear_fwd"), &cx), inflate(&mm("rear_up"), &cy));
    // Draw the three orbits side by side (rear left, front right), apart by a spacing that keeps
    // them from overlapping, so the grey lines show the plate's attitude at one instant.
    let extent = |v: &[f64]| {
        let (lo, hi) = finite_range(v);
        if hi > lo {
            hi - lo
        } else {
            0.0
        }
    };
    let widest = extent(&fx).max(extent(&rx)).max(extent(&cx)).max(1e-3);
    let spacing = nice_ceil(1.5 * widest);
    let shift = |v: &[f64], d: f64| -> Vec<f64> { v.iter().map(|x| x + d).collect() };
    let (fx, rx) = (shift(&fx, spacing), shift(&rx, -spacing));
    let n = w.len();
    let mut fig = XyPlot::new(
        format!(
            "horizontal displacement [mm], forward +; rear, centre, front drawn {} mm apart",
            num(spacing)
        ),
        "vertical displacement [mm], up +",
    )
    .title(orbit_title(rec, args, window))
    .curve(Curve::new("front", fx.clone(), fy.clone()).color(PALETTE[1]))
    .curve(Curve::new("centre", cx.clone(), cy.clone()).color(PALETTE[6]))
    .curve(Curve::new("rear", rx.clone(), ry.clone()).color(PALETTE[0]));
    let connectors = args.connectors as usize;
    if connectors > 0 && n > 1 {
        for j in 0..connectors {
            let i = j * (n - 1) / connectors;
            fig = fig.connector(vec![(rx[i], ry[i]), (cx[i], cy[i]), (fx[i], fy[i])]);
        }
    }
    let mut files = vec![("orbit.csv".to_string(), series_csv(w)?)];
    files.extend(fig.rendered("orbit")?);
    Ok(files)
}

fn orbit_title(rec: &Recording, args: &OrbitArgs, (a, b): (f64, f64)) -> String {
    let name = Path::new(&rec.origin)
        .file_name()
        .map_or(rec.origin.clone(), |n| n.to_string_lossy().into_owned());
    let mut t = format!("{name}: plate orbits, t = {}..{} s", num(a), num(b));
    if args.inflate != 1.0 {
        let _ = write!(t, ", rotation inflated x{}", num(args.inflate));
    }
    t
}

/// The smallest of 1, 2, 5 × 10^k at or above `v` (> 0).
fn nice_ceil(v: f64) -> f64 {
    let p = 10f64.powf(v.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|x| *x >= v * (1.0 - 1e-12))
        .unwrap_or(10.0 * p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ceil_rounds_up_to_1_2_5() {
        assert_eq!(nice_ceil(3.1), 5.0);
        assert_eq!(nice_ceil(0.15), 0.2);
    }
}
