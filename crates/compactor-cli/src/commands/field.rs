//! `compactor field inspect|forces|orbit`: field recordings (DAQ CSV exports, ROS 2 MCAP logs)
//! through `field-io`: what is in a file, the exciter and soil forces (the paper's Figure 4a,
//! field side) and the plate's orbits (Figure 4b).
//!
//! All signal processing is field-io's ([`Recording::forces`], [`Recording::orbits`],
//! [`Recording::angle_track`]); this module only reads arguments, picks windows, formats tables
//! and draws. Outputs are rendered to bytes first and then written atomically, so a failure leaves
//! no half-written file.

use std::fmt::Write as _;
use std::io::{BufRead as _, BufReader, Read};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _};
use clap::{Args, Subcommand};
use compactor_core::{Machine, TimeSeries};
use field_io::layout::{CsvOptions, Proximity, RotationSetting};
use field_io::mcap::McapReader;
use field_io::signal::quantile;
use field_io::{
    ForceOptions, Forces, Layout, OrbitOptions, PulseEventKind, ReadOptions, Reader, Recording,
    SourceKind, DEFAULT_PAD_S,
};

use crate::app::Context;
use crate::numfmt::num;
use crate::output::OutputDir;
use crate::plot::{Curve, Figure, Format, LinePlot, Panel, Series, XyPlot, PALETTE};
use crate::scenario_arg::finite_f64;

/// Examples shown under `compactor field --help`.
pub const AFTER_HELP: &str = "\
Examples:
  compactor field inspect lane2_pass1.csv                       raw columns, no layout needed
  compactor field inspect lane2_pass1.csv --layout layouts/lane2_pass1.toml
  compactor field forces lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.3 --out runs/p1
  compactor field orbit lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.06 --inflate 5 --out runs/p1

The sensor layout (TOML) says which column or topic is which sensor: see docs/field-io.md and
layouts/*.toml.";

/// Plots draw at most about this many points per series (min/max per bucket beyond it).
const PLOT_POINTS: usize = 8000;

/// Arguments of `compactor field`.
#[derive(Debug, Clone, Args)]
pub struct FieldArgs {
    /// What to do with the recording.
    #[command(subcommand)]
    pub command: FieldCommand,
}

/// The `field` subcommands.
#[derive(Debug, Clone, Subcommand)]
pub enum FieldCommand {
    /// Channels or topics, rates, duration, gaps, clipping, and whether the layout fits.
    #[command(after_help = INSPECT_HELP)]
    Inspect(InspectArgs),
    /// Exciter frequency, angle and force, soil force and accelerations: forces.csv and a plot.
    #[command(after_help = FORCES_HELP)]
    Forces(ForcesArgs),
    /// Orbits of the plate's front, rear and centre (vertical over horizontal): orbit.csv and a plot.
    #[command(after_help = ORBIT_HELP)]
    Orbit(OrbitArgs),
}

const INSPECT_HELP: &str = "\
Examples:
  compactor field inspect lane2_pass1.csv
  compactor field inspect lane2_pass2.mcap --layout layouts/lane2_pass2.toml

Without --layout: the raw CSV columns (and units row) or the MCAP topics. With it: every signal
the layout names (source, samples, rate, gaps, largest value), the exciter's pulses, the columns
or topics the layout does not use, and the verdict. Exit status 3 when the layout does not fit.";

const FORCES_HELP: &str = "\
Examples:
  compactor field forces lane2_pass1.csv --layout layouts/lane2_pass1.toml --out runs/p1
  compactor field forces lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.3 --out runs/p1

Writes forces.csv (t_s, freq_Hz, angle_rad, F_ex_N, F_ex_x_N, F_b_N, F_lc_N, z1_acc_m_s2,
z2_acc_m_s2, pitch_acc_rad_s2, roll_acc_rad_s2) over the window and forces.png/.svg (F_ex and
F_b in kN), and the mode timeline (modes.csv, modes.png/.svg). With --window only the window
and 1 s on each side are read (memory bounded by the window, not the file); the ring offset (unless
the layout or --offset-deg gives it), the accelerometer offsets and the mode timeline then come
from that stretch, else from the whole recording. Formulas: docs/field-io.md.";

const ORBIT_HELP: &str = "\
Examples:
  compactor field orbit lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.06 --out runs/p1
  compactor field orbit lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.06 --inflate 5 --out runs/p1

Writes orbit.csv (t_s, front_fwd_m, front_up_m, rear_fwd_m, rear_up_m, centre_fwd_m, centre_up_m:
dynamic displacements, forward and up positive, never inflated) and orbit.png/.svg. The orbits
are computed over the window widened by --pad on each side (filter settling) and cut back; only
the window and max(--pad, 1 s) on each side are read from the file.";

/// Arguments of `compactor field inspect`.
#[derive(Debug, Clone, Args)]
pub struct InspectArgs {
    /// The recording (.csv or .mcap).
    #[arg(value_name = "REC")]
    pub recording: PathBuf,
    /// The sensor layout (TOML); without it only the raw columns or topics are listed.
    #[arg(long, value_name = "L")]
    pub layout: Option<PathBuf>,
}

/// Arguments of `compactor field forces`.
#[derive(Debug, Clone, Args)]
pub struct ForcesArgs {
    /// The recording (.csv or .mcap).
    #[arg(value_name = "REC")]
    pub recording: PathBuf,
    /// The sensor layout (TOML).
    #[arg(long, value_name = "L")]
    pub layout: PathBuf,
    /// Output directory (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Time window FROM..TO in s, e.g. 12.0..12.3 (default: the whole recording).
    #[arg(long, value_name = "FROM..TO", value_parser = parse_window, allow_hyphen_values = true)]
    pub window: Option<(f64, f64)>,
    /// Ring offset in deg, overriding the layout and the calibration.
    #[arg(long = "offset-deg", value_name = "DEG", value_parser = finite_f64, allow_hyphen_values = true)]
    pub offset_deg: Option<f64>,
    /// Zero-phase low-pass of the forces and accelerations, Hz (default: full bandwidth).
    #[arg(long, value_name = "HZ", value_parser = finite_f64, allow_hyphen_values = true)]
    pub lowpass: Option<f64>,
}

/// Arguments of `compactor field orbit`.
#[derive(Debug, Clone, Args)]
pub struct OrbitArgs {
    /// The recording (.csv or .mcap).
    #[arg(value_name = "REC")]
    pub recording: PathBuf,
    /// The sensor layout (TOML); the plate sensors need their `longitudinal` axis.
    #[arg(long, value_name = "L")]
    pub layout: PathBuf,
    /// Time window FROM..TO in s, e.g. 2.0..2.06 (a few exciter periods).
    #[arg(long, value_name = "FROM..TO", value_parser = parse_window, allow_hyphen_values = true)]
    pub window: (f64, f64),
    /// Output directory (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Exaggerate the rotation in the plot: front and rear are drawn at centre + K (point -
    /// centre). 1 draws them as measured.
    #[arg(long, value_name = "K", default_value_t = 1.0, value_parser = finite_f64, allow_hyphen_values = true)]
    pub inflate: f64,
    /// High-pass corner of the double integration, Hz (default: a quarter of the lowest exciter
    /// frequency in the window).
    #[arg(long, value_name = "HZ", value_parser = finite_f64, allow_hyphen_values = true)]
    pub highpass: Option<f64>,
    /// Seconds added on each side of the window for the filters to settle.
    #[arg(long, value_name = "S", default_value_t = 0.5, value_parser = finite_f64, allow_hyphen_values = true)]
    pub pad: f64,
    /// Number of grey lines joining rear, centre and front at one instant.
    #[arg(long, value_name = "N", default_value_t = 12)]
    pub connectors: usize,
}

/// Parses `FROM..TO` (seconds) into an increasing pair.
pub fn parse_window(text: &str) -> Result<(f64, f64), String> {
    let (a, b) = text
        .split_once("..")
        .ok_or_else(|| format!("`{text}`: expected FROM..TO in seconds, e.g. 12.0..12.3"))?;
    let num = |s: &str| -> Result<f64, String> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{text}`: `{s}` is not a time in seconds (e.g. 12.0..12.3)"))
    };
    let (a, b) = (num(a)?, num(b)?);
    if a >= b {
        return Err(format!(
            "`{text}`: FROM must come before TO (e.g. 12.0..12.3)"
        ));
    }
    Ok((a, b))
}

/// Runs `compactor field ...`.
pub fn run(args: &FieldArgs, ctx: &mut Context) -> anyhow::Result<()> {
    match &args.command {
        FieldCommand::Inspect(a) => inspect(a, ctx),
        FieldCommand::Forces(a) => forces(a, ctx),
        FieldCommand::Orbit(a) => orbit(a, ctx),
    }
}

fn load_layout(path: &Path) -> anyhow::Result<Layout> {
    Layout::from_file(path).with_context(|| {
        format!(
            "--layout {}: not a usable sensor layout (see docs/field-io.md and layouts/*.toml)",
            path.display()
        )
    })
}

/// Reads the recording, only `read`'s window (plus padding) when it has one.
fn open(
    rec: &Path,
    layout: &Layout,
    layout_path: &Path,
    read: &ReadOptions,
) -> anyhow::Result<Recording> {
    field_io::open_with(rec, layout, read).with_context(|| {
        let window = match read.window_s {
            Some((a, b)) => format!(" in --window {a}..{b}"),
            None => String::new(),
        };
        format!(
            "reading `{}`{window} with the layout `{}` (run `compactor field inspect {}` to see \
             its columns or topics and its span)",
            rec.display(),
            layout_path.display(),
            rec.display()
        )
    })
}

// ------------------------------------------------------------------------------- inspect

/// The kind of a recording, from its first bytes (MCAP magic) or else its extension.
fn sniff_kind(path: &Path) -> anyhow::Result<SourceKind> {
    let mut head = [0u8; 8];
    let n = std::fs::File::open(path)
        .and_then(|mut f| f.read(&mut head))
        .with_context(|| format!("cannot read `{}`", path.display()))?;
    if head[..n].starts_with(b"\x89MCAP") {
        return Ok(SourceKind::Mcap);
    }
    let is_mcap = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mcap"));
    Ok(if is_mcap {
        SourceKind::Mcap
    } else {
        SourceKind::Csv
    })
}

fn inspect(args: &InspectArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let rec_path = &args.recording;
    let Some(layout_path) = &args.layout else {
        let text = raw_listing(rec_path)?;
        ctx.out.write_all(text.as_bytes())?;
        return Ok(());
    };
    let layout = load_layout(layout_path)?;
    match field_io::open(rec_path, &layout) {
        Ok(rec) => {
            let text = inspect_report(&rec, layout_path);
            ctx.out.write_all(text.as_bytes())?;
            if let Err(e) = rec.angle_track() {
                ctx.warn(format!("{}: no exciter angle: {e}", rec_path.display()));
            }
            Ok(())
        }
        Err(e) => {
            let mut text = format!(
                "verdict: the layout `{}` does not fit `{}`:\n  {e}\n\n",
                layout_path.display(),
                rec_path.display()
            );
            text += &raw_listing(rec_path)?;
            ctx.out.write_all(text.as_bytes())?;
            ctx.warn(format!(
                "the layout `{}` does not fit `{}`",
                layout_path.display(),
                rec_path.display()
            ));
            Ok(())
        }
    }
}

/// What a file holds without a layout: CSV columns (and a units row) or MCAP topics.
pub fn raw_listing(path: &Path) -> anyhow::Result<String> {
    match sniff_kind(path)? {
        SourceKind::Csv => csv_listing(path),
        SourceKind::Mcap => mcap_listing(path),
    }
}

/// A layout that maps nothing: the MCAP reader then lists every topic as unmapped.
fn empty_layout(source: SourceKind) -> Layout {
    Layout {
        origin: "(no layout)".into(),
        description: String::new(),
        source,
        csv: CsvOptions::default(),
        machine: Machine::WBB_530,
        added_mass_kg: 0.0,
        accelerometers: Vec::new(),
        proximity: Proximity {
            sensors: Vec::new(),
            rotation: RotationSetting::Auto,
            threshold_v: None,
            offset_deg: None,
        },
        load_cell: None,
    }
}

fn mcap_listing(path: &Path) -> anyhow::Result<String> {
    let raw = McapReader::open(path)
        .map_err(field_io::Error::from)
        .and_then(|mut r| r.read(&empty_layout(SourceKind::Mcap)))
        .with_context(|| format!("reading `{}` as MCAP", path.display()))?;
    let mut s = format!(
        "{}: MCAP log, {} topics (no layout: names only; give --layout for rates, gaps and \
         values)\n",
        path.display(),
        raw.unmapped.len()
    );
    for t in &raw.unmapped {
        let _ = writeln!(s, "  {t}");
    }
    if !raw.metadata.is_empty() {
        s += "metadata:\n";
        for (k, v) in &raw.metadata {
            let _ = writeln!(s, "  {k} = {v}");
        }
    }
    Ok(s)
}

fn csv_listing(path: &Path) -> anyhow::Result<String> {
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot read `{}`", path.display()))?;
    // Lines as bytes, decoded leniently: DAQ exports are not always UTF-8 (Latin-1 umlauts).
    let mut lines = BufReader::new(file).split(b'\n');
    let mut next = || -> anyhow::Result<Option<String>> {
        let line = lines
            .next()
            .transpose()
            .with_context(|| format!("reading `{}`", path.display()))?;
        Ok(line.map(|l| String::from_utf8_lossy(&l).into_owned()))
    };
    let Some(header) = next()? else {
        bail!("`{}` is empty", path.display());
    };
    let header = header.trim_start_matches('\u{feff}').trim_end().to_string();
    let delim = [';', ',', '\t']
        .into_iter()
        .max_by_key(|d| header.matches(*d).count())
        .unwrap_or(',');
    let split = |l: &str| -> Vec<String> { l.split(delim).map(|f| f.trim().to_string()).collect() };
    let names = split(&header);
    let second = next()?.unwrap_or_default();
    let second_fields = split(second.trim_end());
    let numeric = |f: &str| f.replace(',', ".").parse::<f64>().is_ok();
    let units_row = !second_fields.is_empty()
        && second_fields.iter().filter(|f| !f.is_empty()).count() > 0
        && second_fields
            .iter()
            .filter(|f| !f.is_empty())
            .all(|f| !numeric(f));
    let mut rows = u64::from(!units_row && !second.trim().is_empty());
    let mut decimal_comma = false;
    let mut first_data: Option<String> = (!units_row).then(|| second.clone());
    while let Some(l) = next()? {
        if l.trim().is_empty() {
            continue;
        }
        if first_data.is_none() {
            first_data = Some(l.clone());
        }
        rows += 1;
    }
    if let Some(d) = &first_data {
        decimal_comma = delim != ',' && split(d).iter().any(|f| f.contains(',') && numeric(f));
    }
    let delim_name = match delim {
        ';' => "semicolon",
        '\t' => "tab",
        _ => "comma",
    };
    let mut s = format!(
        "{}: CSV export, {delim_name}-delimited{}, {} columns, {rows} data rows{} \
         (no layout: names only; give --layout for rates, gaps and values)\n",
        path.display(),
        if decimal_comma { ", decimal comma" } else { "" },
        names.len(),
        if units_row {
            ", a units row (line 2)"
        } else {
            ""
        },
    );
    for (i, n) in names.iter().enumerate() {
        let unit = if units_row {
            second_fields.get(i).map(String::as_str).unwrap_or("")
        } else {
            ""
        };
        if unit.is_empty() {
            let _ = writeln!(s, "  {:>3}  {n}", i + 1);
        } else {
            let _ = writeln!(s, "  {:>3}  {n} [{unit}]", i + 1);
        }
    }
    Ok(s)
}

/// Gap runs of a signal on the common axis: (number of runs, longest run in samples).
fn gap_runs(values: &[f64]) -> (usize, usize) {
    let (mut runs, mut longest, mut cur) = (0, 0, 0);
    for v in values {
        if v.is_nan() {
            if cur == 0 {
                runs += 1;
            }
            cur += 1;
            longest = longest.max(cur);
        } else {
            cur = 0;
        }
    }
    (runs, longest)
}

/// Largest |value| and the number of samples in flat runs (3 or more equal samples) at ±max:
/// a varying signal that sits at its extreme for several samples was probably clipped at the
/// sensor's range. A constant signal has no flat runs in this sense.
fn extreme(values: &[f64]) -> (f64, usize) {
    let finite = || values.iter().copied().filter(|v| v.is_finite());
    let max = finite().fold(0.0f64, |m, v| m.max(v.abs()));
    let (lo, hi) = finite_range(values);
    if max == 0.0 || lo == hi {
        return (max, 0);
    }
    let at_max = |v: f64| (v.abs() - max).abs() <= 1e-9 * max;
    let (mut flat, mut run) = (0, 0usize);
    for w in values.windows(2) {
        if at_max(w[0]) && w[0] == w[1] {
            run += 1;
        } else {
            if run >= 2 {
                flat += run + 1;
            }
            run = 0;
        }
    }
    if run >= 2 {
        flat += run + 1;
    }
    (max, flat)
}

/// The `inspect` report of a recording read with its layout.
pub fn inspect_report(rec: &Recording, layout_path: &Path) -> String {
    let t = rec.series.time_s();
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(0.0),
    );
    let kind = match rec.layout.source {
        SourceKind::Csv => "CSV export",
        SourceKind::Mcap => "MCAP log",
    };
    let mut s = format!("{}: {kind}, layout `{}`", rec.origin, layout_path.display());
    if !rec.layout.description.is_empty() {
        let _ = write!(s, " ({})", rec.layout.description);
    }
    s.push('\n');
    let _ = writeln!(
        s,
        "  duration {} s (t = {} .. {} s), {} samples on the common axis at {} Hz",
        num(t1 - t0),
        num(t0),
        num(t1),
        rec.series.len(),
        num(1.0 / rec.dt_s)
    );
    if let Some(u) = rec.start_unix_s {
        let _ = writeln!(s, "  t = 0 is Unix time {u:.6} s");
    }
    let _ = writeln!(s, "\nsignals ({}):", rec.channels.len());
    let name_w = rec
        .channels
        .iter()
        .map(|c| c.name.len())
        .max()
        .unwrap_or(4)
        .max(6);
    let src_w = rec
        .channels
        .iter()
        .map(|c| c.source.len())
        .max()
        .unwrap_or(6)
        .max(6);
    let _ = writeln!(
        s,
        "  {:name_w$}  {:src_w$}  {:>8}  {:>9}  {:>6}  {:>9}  {:>12}  {:>6}",
        "signal", "source", "samples", "rate [Hz]", "gaps", "longest", "max |value|", "flat"
    );
    let mut clipped = Vec::new();
    let mut empty = Vec::new();
    for c in &rec.channels {
        let ch = rec.series.channel(&c.name);
        let values = ch.map(|c| c.values.as_slice()).unwrap_or(&[]);
        let unit = ch.map(|c| c.unit.as_str()).unwrap_or("");
        let (_, longest) = gap_runs(values);
        let (max, flat) = extreme(values);
        // Proximity pulses are meant to saturate: no clipping check for them.
        let pulse = c.name.starts_with("prox.");
        let flat = if pulse { 0 } else { flat };
        if flat > 0 {
            clipped.push(format!(
                "{} ({flat} samples flat at {} {unit})",
                c.name,
                num(max)
            ));
        }
        if values.iter().all(|v| v.is_nan()) {
            empty.push(c.name.clone());
        }
        let _ = writeln!(
            s,
            "  {:name_w$}  {:src_w$}  {:>8}  {:>9}  {:>6}  {:>9}  {:>12}  {:>6}",
            c.name,
            c.source,
            c.samples,
            num(c.rate_hz),
            c.gaps,
            format!("{} ms", num(longest as f64 * rec.dt_s * 1e3)),
            format!("{} {unit}", num(max)),
            if pulse {
                "-".to_string()
            } else {
                flat.to_string()
            }
        );
    }
    s += "  (gaps: empty samples as read; longest: the longest gap on the common axis;\n   \
          flat: samples in runs of 3 or more at the largest |value|, a sign of clipping (not for\n   \
          proximity pulses). The layout gives no sensor ranges, so clipping is judged from the\n   \
          data alone.)\n";
    if clipped.is_empty() {
        s += "  clipping: none seen\n";
    } else {
        let _ = writeln!(s, "  clipping: possibly in {}", clipped.join(", "));
    }

    s += "\nexciter:\n";
    match rec.angle_track() {
        Ok(tr) => {
            let (_, freq) = tr.sample(t);
            let q = |p| quantile(&freq, p).map_or("-".into(), num);
            let _ = writeln!(
                s,
                "  {} pulses, rotation {:?}, thresholds {} V",
                tr.time_s.len(),
                tr.rotation,
                tr.thresholds_v
                    .iter()
                    .map(|v| num(*v))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let _ = writeln!(
                s,
                "  frequency {} Hz (5 %) / {} Hz (median) / {} Hz (95 %)",
                q(0.05),
                q(0.5),
                q(0.95)
            );
            s += &pulse_events(&tr.events);
        }
        Err(e) => {
            let _ = writeln!(s, "  no angle: {e}");
        }
    }

    let _ = writeln!(s, "\nunmapped ({}):", rec.unmapped.len());
    for u in &rec.unmapped {
        let _ = writeln!(s, "  {u}");
    }
    if !rec.metadata.is_empty() {
        s += "\nmetadata:\n";
        for (k, v) in &rec.metadata {
            let _ = writeln!(s, "  {k} = {v}");
        }
    }
    let l = &rec.layout;
    let plate = l
        .accelerometers
        .iter()
        .filter(|a| a.part == field_io::layout::Part::Plate)
        .count();
    let _ = write!(
        s,
        "\nverdict: every signal of the layout found ({} accelerometers, {plate} on the plate; \
         {} proximity sensors; {})",
        l.accelerometers.len(),
        l.proximity.sensors.len(),
        if l.load_cell.is_some() {
            "a load cell"
        } else {
            "no load cell"
        }
    );
    if empty.is_empty() {
        s += "\n";
    } else {
        let _ = writeln!(s, ", but without any value: {}", empty.join(", "));
    }
    s
}

/// Missing, doubled and irregular pulses, counted and the first few listed.
fn pulse_events(events: &[field_io::PulseEvent]) -> String {
    let mut s = String::new();
    let (mut missing, mut doubled, mut irregular) = (0, 0, 0);
    for e in events {
        match &e.kind {
            PulseEventKind::Missing { count, .. } => missing += count,
            PulseEventKind::Doubled { .. } => doubled += 1,
            PulseEventKind::Irregular { .. } => irregular += 1,
        }
    }
    let _ = writeln!(
        s,
        "  pulse irregularities: {missing} missing, {doubled} doubled, {irregular} irregular"
    );
    for e in events.iter().take(5) {
        let what = match &e.kind {
            PulseEventKind::Missing { sensor, count } => {
                format!("{count} missing from {sensor} (interpolated)")
            }
            PulseEventKind::Doubled { sensor } => format!("doubled at {sensor} (one dropped)"),
            PulseEventKind::Irregular {
                sensor,
                step_deg,
                expected_deg,
            } => format!(
                "irregular at {sensor}: step {} deg, expected {} deg",
                num(*step_deg),
                num(*expected_deg)
            ),
        };
        let _ = writeln!(s, "    t = {} s: {what}", num(e.t_s));
    }
    if events.len() > 5 {
        let _ = writeln!(s, "    ... and {} more", events.len() - 5);
    }
    s
}

// -------------------------------------------------------------------------------- forces

/// `name_unit` column headers: `F_b` in `N` -> `F_b_N`, `m/s^2` -> `m_s2`.
fn column_name(name: &str, unit: &str) -> String {
    let unit = unit.replace("/", "_").replace('^', "");
    if unit.is_empty() || unit == "-" {
        name.to_string()
    } else {
        format!("{name}_{unit}")
    }
}

/// A time series as CSV bytes: `t_s` and every channel as `name_unit`.
pub fn series_csv(series: &TimeSeries) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::with_capacity(series.len() * 160));
    let mut header = vec!["t_s".to_string()];
    header.extend(
        series
            .channels()
            .iter()
            .map(|c| column_name(&c.name, &c.unit)),
    );
    w.write_record(&header)?;
    let mut fields: Vec<String> = vec![String::new(); header.len()];
    for (i, t) in series.time_s().iter().enumerate() {
        fields[0].clear();
        let _ = write!(fields[0], "{t:?}");
        for (f, c) in fields[1..].iter_mut().zip(series.channels()) {
            f.clear();
            let v = c.values[i];
            if v.is_finite() {
                let _ = write!(f, "{v:?}");
            }
        }
        w.write_record(&fields)?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}

/// At most about `2 * buckets` points of `(t, y)`: the min and max of each bucket, in time order
/// (so peaks survive); short series are returned whole.
fn decimate(t: &[f64], y: &[f64], buckets: usize) -> (Vec<f64>, Vec<f64>) {
    if t.len() <= 2 * buckets {
        return (t.to_vec(), y.to_vec());
    }
    let size = t.len().div_ceil(buckets);
    let (mut tx, mut yx) = (Vec::new(), Vec::new());
    for (tc, yc) in t.chunks(size).zip(y.chunks(size)) {
        let finite = || yc.iter().enumerate().filter(|(_, v)| v.is_finite());
        let (Some(lo), Some(hi)) = (
            finite().min_by(|a, b| a.1.total_cmp(b.1)),
            finite().max_by(|a, b| a.1.total_cmp(b.1)),
        ) else {
            tx.push(tc[0]);
            yx.push(f64::NAN);
            continue;
        };
        let (a, b) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
        tx.extend([tc[a.0], tc[b.0]]);
        yx.extend([*a.1, *b.1]);
    }
    (tx, yx)
}

fn window_of(
    series: &TimeSeries,
    window: Option<(f64, f64)>,
    flag: &str,
) -> anyhow::Result<TimeSeries> {
    let t = series.time_s();
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(0.0),
    );
    let Some((a, b)) = window else {
        return Ok(series.clone());
    };
    let w = series.window(a, b);
    if w.len() < 2 {
        bail!(
            "{flag} {a}..{b}: {} samples in the window; the recording spans t = {} .. {} s \
             (choose a window inside it)",
            w.len(),
            num(t0),
            num(t1)
        );
    }
    Ok(w)
}

fn forces(args: &ForcesArgs, ctx: &mut Context) -> anyhow::Result<()> {
    if let Some(lp) = args.lowpass {
        if lp <= 0.0 {
            bail!("--lowpass {lp}: expected a positive corner frequency in Hz, e.g. --lowpass 500");
        }
    }
    let layout = load_layout(&args.layout)?;
    let out = OutputDir::create(&args.out)?;
    // Only the window (and 1 s either side) is read: memory bounded by the window, not the file.
    let read = ReadOptions {
        window_s: args.window,
        pad_s: DEFAULT_PAD_S,
    };
    let rec = open(&args.recording, &layout, &args.layout, &read)?;
    let opts = ForceOptions {
        lowpass_hz: args.lowpass,
        offset_deg: args.offset_deg,
        ..ForceOptions::default()
    };
    let f = rec.forces(&opts).with_context(|| {
        format!(
            "reconstructing the forces of `{}`",
            args.recording.display()
        )
    })?;
    let w = window_of(&f.series, args.window, "--window")?;
    let files = render_forces(&rec, &w, args.window)?;
    for (name, bytes) in &files {
        out.write_bytes(name, bytes)?;
    }
    let report = forces_report(&f, &w, out.path());
    ctx.out.write_all(report.as_bytes())?;
    let timeline = field_io::mode_timeline(&f, &field_io::TimelineOptions::default());
    for (name, bytes) in render_timeline(&timeline)? {
        out.write_bytes(&name, &bytes)?;
    }
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for w in &timeline {
        let label = field_io::timeline::timeline_label(w.mode);
        match counts.iter_mut().find(|(l, _)| *l == label) {
            Some(c) => c.1 += 1,
            None => counts.push((label, 1)),
        }
    }
    let summary: Vec<String> = counts.iter().map(|(l, n)| format!("{n} x {l}")).collect();
    writeln!(
        ctx.out,
        "mode timeline: {} windows of 0.5 s: {} (modes.csv, modes.png)",
        timeline.len(),
        summary.join(", ")
    )?;
    Ok(())
}

/// modes.csv and the mode strip (modes.png, modes.svg) as bytes.
pub fn render_timeline(
    timeline: &[field_io::ModeWindow],
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    use crate::plot::{
        mode_categories, CategoryCell, CategoryMap, Figure, Format, GridAxes, ModeCategory,
    };
    let mut csv = String::from("t_start_s,t_end_s,freq_hz,mode,period,touchdowns,peak_force_n\n");
    let opt = |v: Option<u32>| v.map(|x| x.to_string()).unwrap_or_default();
    for w in timeline {
        csv.push_str(&format!(
            "{},{},{:.4},{},{},{},{:.1}\n",
            w.t_start_s,
            w.t_end_s,
            w.freq_hz,
            field_io::timeline::timeline_label(w.mode).replace(' ', "_"),
            opt(w.period),
            opt(w.touchdowns),
            w.peak_force_n
        ));
    }
    let mut files = vec![("modes.csv".to_string(), csv.into_bytes())];
    if timeline.is_empty() {
        return Ok(files);
    }
    let x: Vec<f64> = timeline
        .iter()
        .map(|w| 0.5 * (w.t_start_s + w.t_end_s))
        .collect();
    let axes = GridAxes::new(x, "t [s]", vec![0.0], "");
    let cells = timeline
        .iter()
        .map(|w| {
            let c = match w.mode {
                compactor_core::modes::Mode::ContinuousContact => ModeCategory::ContinuousContact,
                compactor_core::modes::Mode::PeriodicLossOfContact => {
                    ModeCategory::PeriodicLossOfContact
                }
                compactor_core::modes::Mode::DoubleJump => ModeCategory::DoubleJump,
                compactor_core::modes::Mode::Period2Alternating => ModeCategory::Period2Alternating,
                compactor_core::modes::Mode::PeriodN => ModeCategory::PeriodN,
                compactor_core::modes::Mode::Chaotic => ModeCategory::Chaotic,
                compactor_core::modes::Mode::Unresolved => ModeCategory::Unresolved,
                compactor_core::modes::Mode::Failed => ModeCategory::Failed,
            };
            let cell = CategoryCell::new(c.code());
            match w.period {
                Some(p) if p > 2 => cell.text(p.to_string()),
                _ => cell,
            }
        })
        .collect();
    let mut cats = mode_categories();
    if let Some(u) = cats.get_mut(ModeCategory::Unresolved.code() as usize) {
        u.label = "irregular".into();
    }
    let fig = CategoryMap::new(axes, cats, cells)
        .title("mode of operation along the recording (windows of 0.5 s)");
    files.push(("modes.png".into(), fig.render(Format::Png)?));
    files.push(("modes.svg".into(), fig.render(Format::Svg)?));
    Ok(files)
}

/// forces.csv, forces.png and forces.svg as bytes.
pub fn render_forces(
    rec: &Recording,
    w: &TimeSeries,
    window: Option<(f64, f64)>,
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let t = w.time_s();
    let kn = |name: &str| -> anyhow::Result<Vec<f64>> {
        Ok(w.values(name)
            .with_context(|| format!("field-io gave no `{name}` channel"))?
            .iter()
            .map(|v| v / 1e3)
            .collect())
    };
    let (tb, fb) = decimate(t, &kn("F_b")?, PLOT_POINTS / 2);
    let (te, fex) = decimate(t, &kn("F_ex")?, PLOT_POINTS / 2);
    let freq = w.values("freq").map(|f| quantile(f, 0.5)).unwrap_or(None);
    let name = Path::new(&rec.origin)
        .file_name()
        .map_or(rec.origin.clone(), |n| n.to_string_lossy().into_owned());
    let span = match window {
        Some((a, b)) => format!("t = {}..{} s", num(a), num(b)),
        None => "whole recording".into(),
    };
    let title = match freq {
        Some(f) => format!(
            "{name}: measured forces, {span}, f = {} Hz",
            num((f * 100.0).round() / 100.0)
        ),
        None => format!("{name}: measured forces, {span}"),
    };
    let fig = LinePlot::new("t [s]").title(title).panel(
        Panel::new("force [kN]")
            .series(Series::new("F_b (soil)", &tb, &fb).color(PALETTE[0]))
            .series(Series::new("F_ex (exciter)", &te, &fex).color(PALETTE[1])),
    );
    let mut files = vec![("forces.csv".to_string(), series_csv(w)?)];
    for format in [Format::Png, Format::Svg] {
        let n = format!("forces.{}", format.extension());
        let bytes = fig
            .render(format)
            .with_context(|| format!("drawing `{n}`"))?;
        files.push((n, bytes));
    }
    Ok(files)
}

/// Calibration, pulses and the window's figures, for stdout.
pub fn forces_report(f: &Forces, w: &TimeSeries, out: &Path) -> String {
    let e = &f.exciter;
    let mut s = String::new();
    match &e.calibration {
        Some(c) => {
            let _ = writeln!(
                s,
                "ring offset {} deg (calibrated from flight phases over the data read, t = {} .. \
                 {} s: {} % of the samples, amplitude ratio {}, residual RMS {} kN)",
                num(c.offset_deg),
                num(f.series.time_s().first().copied().unwrap_or(0.0)),
                num(f.series.time_s().last().copied().unwrap_or(0.0)),
                num(c.flight_fraction * 100.0),
                num(c.amplitude_ratio),
                num(c.residual_rms_n / 1e3)
            );
        }
        None => {
            let _ = writeln!(
                s,
                "ring offset {} deg (given, not calibrated)",
                num(e.offset_deg)
            );
        }
    }
    let _ = writeln!(
        s,
        "exciter: {} pulses, rotation {:?}, thresholds {} V",
        e.pulses,
        e.rotation,
        e.thresholds_v
            .iter()
            .map(|v| num(*v))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s += &pulse_events(&e.events);
    let t = w.time_s();
    let get = |n: &str| w.values(n).unwrap_or(&[]);
    let fb = get("F_b");
    let peak = fb
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let finite: Vec<f64> = fb.iter().copied().filter(|v| v.is_finite()).collect();
    let mean = finite.iter().sum::<f64>() / finite.len().max(1) as f64;
    let freq = quantile(get("freq"), 0.5);
    let _ = writeln!(
        s,
        "window t = {} .. {} s ({} samples): f {} Hz (median), peak F_b {} kN, mean F_b {} kN",
        num(t.first().copied().unwrap_or(0.0)),
        num(t.last().copied().unwrap_or(0.0)),
        w.len(),
        freq.map_or("-".into(), num),
        num(peak / 1e3),
        num(mean / 1e3),
    );
    let _ = writeln!(
        s,
        "wrote {}/forces.csv, forces.png, forces.svg",
        out.display()
    );
    s
}

// --------------------------------------------------------------------------------- orbit

fn orbit(args: &OrbitArgs, ctx: &mut Context) -> anyhow::Result<()> {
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
    let layout = load_layout(&args.layout)?;
    let out = OutputDir::create(&args.out)?;
    let (a, b) = args.window;
    let read = ReadOptions {
        window_s: Some((a, b)),
        pad_s: args.pad.max(DEFAULT_PAD_S),
    };
    let rec = open(&args.recording, &layout, &args.layout, &read)?;
    let t = rec.series.time_s();
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(0.0),
    );
    if b <= t0 || a >= t1 {
        bail!(
            "--window {a}..{b}: outside the recording, which spans t = {} .. {} s",
            num(t0),
            num(t1)
        );
    }
    let opts = OrbitOptions {
        window_s: Some(((a - args.pad).max(t0), (b + args.pad).min(t1))),
        highpass_hz: args.highpass,
    };
    let orbits = rec
        .orbits(&opts)
        .with_context(|| format!("computing the orbits of `{}`", args.recording.display()))?;
    let w = window_of(&orbits, Some((a, b)), "--window")?;
    for needed in ["front_fwd", "rear_fwd", "centre_fwd"] {
        if w.values(needed).is_none() {
            bail!(
                "`{}`: no horizontal displacement `{needed}`: give the plate accelerometers a \
                 `longitudinal` axis in the layout (front and rear sensors)",
                args.layout.display()
            );
        }
    }
    let files = render_orbit(&rec, &w, args)?;
    for (name, bytes) in &files {
        out.write_bytes(name, bytes)?;
    }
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
        "window t = {}..{} s ({} samples); wrote {}/orbit.csv, orbit.png, orbit.svg",
        num(a),
        num(b),
        w.len(),
        out.path().display()
    );
    ctx.out.write_all(s.as_bytes())?;
    Ok(())
}

/// orbit.csv, orbit.png and orbit.svg as bytes.
pub fn render_orbit(
    rec: &Recording,
    w: &TimeSeries,
    args: &OrbitArgs,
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
    .title(orbit_title(rec, args))
    .curve(Curve::new("front", fx.clone(), fy.clone()).color(PALETTE[1]))
    .curve(Curve::new("centre", cx.clone(), cy.clone()).color(PALETTE[6]))
    .curve(Curve::new("rear", rx.clone(), ry.clone()).color(PALETTE[0]));
    if args.connectors > 0 && n > 1 {
        for j in 0..args.connectors {
            let i = j * (n - 1) / args.connectors.max(1);
            fig = fig.connector(vec![(rx[i], ry[i]), (cx[i], cy[i]), (fx[i], fy[i])]);
        }
    }
    let mut files = vec![("orbit.csv".to_string(), series_csv(w)?)];
    for format in [Format::Png, Format::Svg] {
        let name = format!("orbit.{}", format.extension());
        let bytes = fig
            .render(format)
            .with_context(|| format!("drawing `{name}`"))?;
        files.push((name, bytes));
    }
    Ok(files)
}

fn orbit_title(rec: &Recording, args: &OrbitArgs) -> String {
    let name = Path::new(&rec.origin)
        .file_name()
        .map_or(rec.origin.clone(), |n| n.to_string_lossy().into_owned());
    let (a, b) = args.window;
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

/// Smallest and largest finite value (`(inf, -inf)` when there is none).
fn finite_range(v: &[f64]) -> (f64, f64) {
    v.iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_parse_and_errors_say_the_form() {
        assert_eq!(parse_window("12.0..12.3").unwrap(), (12.0, 12.3));
        assert_eq!(parse_window(" 2 .. 2.5").unwrap(), (2.0, 2.5));
        assert!(parse_window("12.3..12.0")
            .unwrap_err()
            .contains("FROM must come before TO"));
        assert!(parse_window("12.0-12.3").unwrap_err().contains("FROM..TO"));
        assert!(parse_window("a..1").unwrap_err().contains("`a`"));
    }

    #[test]
    fn gaps_and_clipping_are_counted() {
        let v = [1.0, f64::NAN, f64::NAN, 2.0, f64::NAN, 3.0];
        assert_eq!(gap_runs(&v), (2, 2));
        let clipped = [0.0, 5.0, 5.0, 5.0, 1.0, -5.0, 2.0];
        assert_eq!(extreme(&clipped), (5.0, 3));
        assert_eq!(extreme(&[0.0, 1.0, -2.0, 1.5]), (2.0, 0));
        assert_eq!(extreme(&[9.81; 10]), (9.81, 0), "a constant is not clipped");
    }

    #[test]
    fn decimation_keeps_extremes_and_column_names_carry_units() {
        let t: Vec<f64> = (0..10_000).map(|i| i as f64).collect();
        let mut y = vec![0.0; 10_000];
        y[4321] = 7.0;
        let (tx, yx) = decimate(&t, &y, 100);
        assert!(tx.len() <= 200 && yx.contains(&7.0));
        assert!(tx.windows(2).all(|w| w[0] <= w[1]));
        assert_eq!(column_name("z1_acc", "m/s^2"), "z1_acc_m_s2");
        assert_eq!(column_name("F_b", "N"), "F_b_N");
        assert_eq!(nice_ceil(3.1), 5.0);
        assert_eq!(nice_ceil(0.15), 0.2);
    }
}
