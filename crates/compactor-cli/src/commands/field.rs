//! `compactor field inspect|forces|orbit`: field recordings (DAQ CSV exports, ROS 2 MCAP logs)
//! through `field-io`: what is in a file, the exciter and soil forces (the paper's Figure 4a,
//! field side) and the plate's orbits (Figure 4b).
//!
//! All signal processing is field-io's ([`Recording::forces`], [`Recording::orbits`],
//! [`Recording::angle_track`]); this module only reads arguments, picks windows, formats tables
//! and draws. Outputs are rendered to bytes first and then written atomically, so a failure leaves
//! no half-written file.

use std::fmt::Write as _;
use std::io::Read;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _};
use clap::{Args, Subcommand};
use compactor_core::TimeSeries;
use field_io::signal::quantile;
use field_io::units::Unit;
use field_io::{
    ForceOptions, Forces, Layout, OrbitOptions, PulseEventKind, ReadOptions, Recording, SourceKind,
    DEFAULT_PAD_S,
};

use crate::app::Context;
use crate::numfmt::num;
use crate::output::OutputSet;
use crate::plot::{
    mode_color, Curve, Figure, Format, LinePlot, Panel, Series, Strip, XyPlot, PALETTE,
};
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

Without --layout: the CSV columns (delimiter, decimal comma, header and units rows guessed), their
values, gaps, rate and duration, or the MCAP topics with schemas, encodings, message counts,
rates and gaps. With it: every signal
the layout names (source, samples, rate, gaps, largest value, clipping against the layout's
range_g), the exciter's pulses (over the first 5 s), the columns or topics the layout does not
use, and the verdict. One streaming pass: memory does not grow with the file. Exit status 3 when
the layout does not fit, a sensor clips at its range, a sample is implausible (beyond range_g or
500 g, a single-sample spike) or the file is truncated (read up to its last complete record).";

const FORCES_HELP: &str = "\
Examples:
  compactor field forces lane2_pass1.csv --layout layouts/lane2_pass1.toml --out runs/p1
  compactor field forces lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.3 --out runs/p1

Writes forces.csv (t_s, freq_Hz, angle_rad, F_ex_N, F_ex_x_N, F_b_N, F_lc_N, z1_acc_m_s2,
z2_acc_m_s2, pitch_acc_rad_s2, roll_acc_rad_s2) over the window and forces.png/.svg (F_ex and
F_b in kN), and the mode timeline (modes.csv, modes.png/.svg) of the whole recording. On a file
above 512 MB (or with --read window) a --window reads only the window and 1 s on each side
(memory bounded by the window, not the file); the ring offset (unless the layout or --offset-deg
gives it), the accelerometer offsets and the mode timeline then come from that stretch.
Clipped and implausible samples are left out of the plane fit; a truncated file is read up to
its last complete record. Each gives a warning and exit status 3. Formulas: docs/field-io.md.";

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
    /// Zero-phase low-pass of the forces and accelerations, Hz (default: full bandwidth); at
    /// least 10 Hz, twice the measured exciter frequency and below half the sample rate.
    #[arg(long, value_name = "HZ", value_parser = lowpass_hz, allow_hyphen_values = true)]
    pub lowpass: Option<f64>,
    /// Where forces.csv goes instead of --out: `-` for stdout (only the table goes there; the
    /// report moves to stderr), or a path.
    #[arg(long, value_name = "PATH|-")]
    pub csv: Option<crate::output::Target>,
    /// With --window, what to read: `all` (the timeline and the calibrations cover the whole
    /// recording), `window` (the window and 1 s either side: memory bounded by the window), or
    /// `auto` (all up to 512 MB, else window).
    #[arg(long, value_name = "WHAT", default_value = "auto", value_parser = ["auto", "all", "window"])]
    pub read: String,
}

/// Files above this size are read by window under `--read auto`, bytes.
const READ_ALL_UP_TO_BYTES: u64 = 512 << 20;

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
    /// Number of grey lines joining rear, centre and front at one instant (0 to 1000: more
    /// than a picture can show is refused, it would only cost memory).
    #[arg(long, value_name = "N", default_value_t = 12, value_parser = clap::value_parser!(u64).range(0..=1000))]
    pub connectors: u64,
}

/// `--lowpass` below this is refused before anything is read, Hz (plate exciters run at 25 Hz
/// and more; the corner must also be twice the measured frequency, checked after reading).
pub const LOWPASS_FLOOR_HZ: f64 = 10.0;

/// Parses `--lowpass`: a corner frequency of at least [`LOWPASS_FLOOR_HZ`].
pub fn lowpass_hz(text: &str) -> Result<f64, String> {
    let v = finite_f64(text)?;
    if v < LOWPASS_FLOOR_HZ {
        return Err(format!(
            "{v} Hz would take the exciter's force out of the signal: expected a corner \
             frequency of at least {LOWPASS_FLOOR_HZ} Hz and at least twice the exciter \
             frequency (e.g. --lowpass 500 for a plate at 50 Hz), below half the sample rate"
        ));
    }
    Ok(v)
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

pub(crate) fn load_layout(path: &Path) -> anyhow::Result<Layout> {
    Layout::from_file(path).with_context(|| {
        format!(
            "--layout {}: not a usable sensor layout (see docs/field-io.md and layouts/*.toml)",
            path.display()
        )
    })
}

/// Reads the recording, only `read`'s window (plus padding) when it has one.
pub(crate) fn open_recording(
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

/// Seconds of the recording (from its start) read for the exciter check of `inspect`: the
/// rest of the report comes from one streaming pass, and this bounds the memory of the check.
const INSPECT_EXCITER_S: f64 = 5.0;

fn inspect(args: &InspectArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let rec_path = &args.recording;
    let Some(layout_path) = &args.layout else {
        let (text, warnings) = listing(rec_path)?;
        ctx.out.write_all(text.as_bytes())?;
        for w in warnings {
            ctx.warn(w);
        }
        return Ok(());
    };
    let layout = load_layout(layout_path)?;
    match field_io::survey(rec_path, &layout) {
        Ok(sv) => {
            let (t0, t1) = sv.span_s();
            let read = ReadOptions {
                window_s: Some((t0, t1.min(t0 + INSPECT_EXCITER_S))),
                pad_s: 0.0,
            };
            let exciter = field_io::open_with(rec_path, &layout, &read)
                .and_then(|r| r.angle_track().map(|tr| (r.series.time_s().to_vec(), tr)));
            let text = inspect_report(&sv, &layout, layout_path, &exciter);
            ctx.out.write_all(text.as_bytes())?;
            if let Err(e) = &exciter {
                ctx.warn(format!("{}: no exciter angle: {e}", rec_path.display()));
            }
            if let Some(t) = &sv.truncated {
                ctx.warn(truncation_warning(&rec_path.display().to_string(), t));
            }
            for c in sv.signals.iter().filter(|c| c.beyond_bound + c.spikes > 0) {
                ctx.warn(implausible_warning(
                    &rec_path.display().to_string(),
                    &c.name,
                    &c.source,
                    (c.beyond_bound as usize, c.spikes as usize),
                    c.first_implausible_s,
                    c.max_abs(),
                    c.plausible_bound.unwrap_or(f64::NAN),
                    c.range.is_some(),
                ));
            }
            for c in sv.signals.iter().filter(|c| c.at_range > 0) {
                ctx.warn(clip_warning(
                    &rec_path.display().to_string(),
                    &c.name,
                    &c.source,
                    c.at_range as usize,
                    c.range.unwrap_or(f64::NAN),
                ));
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

/// Reads `rec` (as `read` says) and reconstructs its forces; also the warnings to print (a
/// truncated file, clipped and implausible samples).
pub(crate) fn reconstruct(
    rec: &Path,
    layout: &Layout,
    layout_path: &Path,
    read: &ReadOptions,
    opts: &ForceOptions,
) -> anyhow::Result<(Recording, Forces, Vec<String>)> {
    let recording = open_recording(rec, layout, layout_path, read)?;
    let mut warnings: Vec<String> = recording
        .truncated
        .iter()
        .map(|t| truncation_warning(&recording.origin, t))
        .collect();
    warnings.extend(
        recording
            .clipping()
            .iter()
            .map(|c| clip_warning(&recording.origin, &c.name, &c.source, c.samples, c.range_si)),
    );
    warnings.extend(recording.implausible().iter().map(|p| {
        implausible_warning(
            &recording.origin,
            &p.name,
            &p.source,
            (p.beyond, p.spikes),
            p.first_t_s,
            p.largest_si,
            p.bound_si,
            p.from_range,
        )
    }));
    let forces = recording.forces(opts).map_err(|e| {
        let what = match (&e, opts.lowpass_hz) {
            (field_io::Error::Option { option, .. }, Some(lp)) if option == "lowpass_hz" => {
                format!("--lowpass {lp}: refused for `{}`", rec.display())
            }
            _ => format!("reconstructing the forces of `{}`", rec.display()),
        };
        anyhow::Error::new(e).context(what)
    })?;
    Ok((recording, forces, warnings))
}

/// The warning for a recording that stops before its end (read up to its last complete record).
pub(crate) fn truncation_warning(file: &str, t: &field_io::Truncation) -> String {
    format!("{file}: {t}; the results cover only what was read")
}

/// The warning for implausible samples (beyond the bound, single-sample spikes).
#[allow(clippy::too_many_arguments)]
pub(crate) fn implausible_warning(
    file: &str,
    name: &str,
    source: &str,
    (beyond, spikes): (usize, usize),
    first_t_s: f64,
    largest_si: f64,
    bound_si: f64,
    from_range: bool,
) -> String {
    let g = |v: f64| num((v / Unit::G.si_factor() * 10.0).round() / 10.0);
    let bound = if from_range {
        format!(
            "the sensor's range_g (±{} g)",
            g(bound_si / field_io::plausible::RANGE_MARGIN)
        )
    } else {
        format!("the {} g a plate can do", g(bound_si))
    };
    let mut what = Vec::new();
    if beyond > 0 {
        what.push(format!("{beyond} samples beyond {bound}"));
    }
    if spikes > 0 {
        what.push(format!("{spikes} single-sample spikes"));
    }
    format!(
        "{file}: `{name}` ({source}): {} (the first at t = {} s, the largest {} g): implausible, \
         left out of the plane fit and the offsets like gaps (see docs/field-io.md, \
         \"Implausible samples\")",
        what.join(" and "),
        num(first_t_s),
        g(largest_si)
    )
}

/// The warning for samples at a sensor's stated range.
pub(crate) fn clip_warning(
    file: &str,
    name: &str,
    source: &str,
    samples: usize,
    range_si: f64,
) -> String {
    format!(
        "{file}: {samples} samples of `{name}` ({source}) within 0.5 % of the sensor's ±{} g \
         range (the layout's range_g): clipped, left out of the plane fit there (the accelerations and \
         F_b are wrong where every sensor clips)",
        num(range_si / Unit::G.si_factor())
    )
}

/// What a file holds without a layout: CSV columns (and a units row) or MCAP topics, with their
/// rates, duration and gaps, from one streaming pass.
pub fn raw_listing(path: &Path) -> anyhow::Result<String> {
    listing(path).map(|(text, _)| text)
}

/// [`raw_listing`] and the warnings to print (a truncated file).
fn listing(path: &Path) -> anyhow::Result<(String, Vec<String>)> {
    match sniff_kind(path)? {
        SourceKind::Csv => csv_listing(path),
        SourceKind::Mcap => mcap_listing(path),
    }
}

/// `x ms` of a duration in s, `-` when unknown.
fn ms(seconds: f64) -> String {
    if seconds.is_finite() {
        format!("{} ms", num(seconds * 1e3))
    } else {
        "-".into()
    }
}

/// A rate in Hz, `-` when unknown.
fn hz(rate: f64) -> String {
    if rate.is_finite() {
        num(rate)
    } else {
        "-".into()
    }
}

fn mcap_listing(path: &Path) -> anyhow::Result<(String, Vec<String>)> {
    let sv = field_io::inspect::survey_mcap(path)
        .with_context(|| format!("reading `{}` as MCAP", path.display()))?;
    let warnings: Vec<String> = sv
        .truncated
        .iter()
        .map(|t| truncation_warning(&path.display().to_string(), t))
        .collect();
    let messages: u64 = sv.topics.iter().map(|t| t.stats.samples).sum();
    let (t0, t1) = sv
        .topics
        .iter()
        .filter(|t| t.stats.samples > 0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
            (a.min(t.stats.first_s), b.max(t.stats.last_s))
        });
    let mut s = format!(
        "{}: MCAP log, {} topics, {messages} messages",
        path.display(),
        sv.topics.len()
    );
    if t1 >= t0 {
        let _ = write!(s, ", duration {} s", num(t1 - t0));
    }
    if let Some(u) = sv.start_unix_s {
        let _ = write!(s, " (t = 0 is Unix time {u:.6} s)");
    }
    s += "\n";
    let w = |f: &dyn Fn(&field_io::inspect::TopicStats) -> usize, min: usize| {
        sv.topics.iter().map(f).max().unwrap_or(0).max(min)
    };
    let (tw, sw, ew) = (
        w(&|t| t.topic.len(), 5),
        w(&|t| t.schema.len(), 6),
        w(&|t| t.encoding.len(), 8),
    );
    let _ = writeln!(
        s,
        "  {:tw$}  {:sw$}  {:ew$}  {:>8}  {:>9}  {:>9}  {:>9}  {:>5}  {:>12}",
        "topic",
        "schema",
        "encoding",
        "messages",
        "from [s]",
        "to [s]",
        "rate [Hz]",
        "gaps",
        "longest gap"
    );
    for t in &sv.topics {
        let st = &t.stats;
        let _ = writeln!(
            s,
            "  {:tw$}  {:sw$}  {:ew$}  {:>8}  {:>9}  {:>9}  {:>9}  {:>5}  {:>12}",
            t.topic,
            if t.schema.is_empty() { "-" } else { &t.schema },
            t.encoding,
            st.samples,
            if st.samples > 0 {
                num(st.first_s)
            } else {
                "-".into()
            },
            if st.samples > 0 {
                num(st.last_s)
            } else {
                "-".into()
            },
            hz(st.rate_hz()),
            st.time_gaps,
            if st.time_gaps > 0 {
                ms(st.longest_interval_s)
            } else {
                "-".into()
            },
        );
    }
    s += "  (times: an Imu's header.stamp, else log_time; a gap is an interval over 2.5 times the\n   \
          median of the first 1024; give --layout for the values, clipping and the exciter)\n";
    if !sv.metadata.is_empty() {
        s += "metadata:\n";
        for (k, v) in &sv.metadata {
            let _ = writeln!(s, "  {k} = {v}");
        }
    }
    if let Some(t) = &sv.truncated {
        let _ = writeln!(s, "truncated: {t}");
    }
    Ok((s, warnings))
}

fn csv_listing(path: &Path) -> anyhow::Result<(String, Vec<String>)> {
    let sv = field_io::inspect::survey_csv(path)
        .with_context(|| format!("reading `{}` as a CSV export", path.display()))?;
    let warnings: Vec<String> = sv
        .truncated
        .iter()
        .map(|t| truncation_warning(&path.display().to_string(), t))
        .collect();
    let sh = &sv.shape;
    let delim_name = match sh.delimiter {
        b';' => "semicolon",
        b'\t' => "tab",
        _ => "comma",
    };
    let mut s = format!(
        "{}: CSV export, {delim_name}-delimited{}, {} columns, {} data rows",
        path.display(),
        if sh.decimal_comma {
            ", decimal comma"
        } else {
            ""
        },
        sh.columns.len(),
        sv.rows,
    );
    match sh.header_row {
        Some(h) => {
            let _ = write!(s, ", header row line {h}");
        }
        None => s += ", no header row",
    }
    if let Some(u) = sh.units_row {
        let _ = write!(s, ", a units row (line {u})");
    }
    let _ = writeln!(s, ", data from line {}", sh.first_data_row);
    let time = sh.time_column.and_then(|i| sv.columns.get(i));
    match time {
        Some(t) => {
            let _ = writeln!(
                s,
                "  time column `{}` ({}): duration {} s (t = {} .. {} s), {} Hz, {} time gaps{}",
                t.name,
                if sh.time_factor_s == 1e-3 { "ms" } else { "s" },
                num(t.last_s - t.first_s),
                num(t.first_s),
                num(t.last_s),
                hz(t.rate_hz()),
                t.time_gaps,
                if t.time_gaps > 0 {
                    format!(" (longest {})", ms(t.longest_interval_s))
                } else {
                    String::new()
                },
            );
            if t.out_of_order > 0 {
                let _ = writeln!(s, "  the time goes backwards {} times", t.out_of_order);
            }
        }
        None => {
            s += "  no time column recognised (named t, time, Zeit, ...): no rate or duration; a \
                  layout gives one with time_column or sample_rate_hz\n";
        }
    }
    let labels: Vec<String> = sv
        .columns
        .iter()
        .map(|c| {
            if c.unit.is_empty() {
                c.name.clone()
            } else {
                format!("{} [{}]", c.name, c.unit)
            }
        })
        .collect();
    let lw = labels.iter().map(String::len).max().unwrap_or(6).max(6);
    let _ = writeln!(
        s,
        "  {:>3}  {:lw$}  {:>9}  {:>7}  {:>11}  {:>12}  {:>12}",
        "", "column", "values", "empty", "longest", "min", "max"
    );
    for (i, (c, label)) in sv.columns.iter().zip(&labels).enumerate() {
        let values = c.samples - c.empty;
        let longest = if c.longest_empty == 0 {
            "-".to_string()
        } else if time.is_some() {
            ms(c.longest_empty as f64 * time.map_or(f64::NAN, |t| t.interval_s))
        } else {
            format!("{} rows", c.longest_empty)
        };
        let _ = writeln!(
            s,
            "  {:>3}  {label:lw$}  {values:>9}  {:>7}  {longest:>11}  {:>12}  {:>12}{}",
            i + 1,
            c.empty,
            if values > 0 { num(c.min) } else { "-".into() },
            if values > 0 { num(c.max) } else { "-".into() },
            if c.not_numbers > 0 {
                format!("  ({} cells not numbers)", c.not_numbers)
            } else {
                String::new()
            }
        );
    }
    s +=
        "  (shape guessed from the first lines; values as in the file, no units applied; give\n   \
          --layout for units, clipping, the exciter and the layout's verdict)\n";
    if let Some(t) = &sv.truncated {
        let _ = writeln!(s, "truncated: {t}");
    }
    Ok((s, warnings))
}

/// The `inspect` report of a recording surveyed with its layout; `exciter` is the angle track of
/// the first [`INSPECT_EXCITER_S`] s (with that stretch's time axis).
pub fn inspect_report(
    sv: &field_io::Survey,
    layout: &Layout,
    layout_path: &Path,
    exciter: &Result<(Vec<f64>, field_io::AngleTrack), field_io::Error>,
) -> String {
    let (t0, t1) = sv.span_s();
    let kind = match sv.source {
        SourceKind::Csv => "CSV export",
        SourceKind::Mcap => "MCAP log",
    };
    let mut s = format!("{}: {kind}, layout `{}`", sv.origin, layout_path.display());
    if !layout.description.is_empty() {
        let _ = write!(s, " ({})", layout.description);
    }
    s.push('\n');
    let fastest = sv
        .signals
        .iter()
        .filter(|c| c.interval_s.is_finite())
        .min_by(|a, b| a.interval_s.total_cmp(&b.interval_s));
    let _ = writeln!(
        s,
        "  duration {} s (t = {} .. {} s), fastest signal {} Hz ({} samples)",
        num(t1 - t0),
        num(t0),
        num(t1),
        fastest.map_or("-".into(), |c| hz(c.rate_hz())),
        fastest.map_or(0, |c| c.samples),
    );
    if let Some(u) = sv.start_unix_s {
        let _ = writeln!(s, "  t = 0 is Unix time {u:.6} s");
    }
    let _ = writeln!(s, "\nsignals ({}):", sv.signals.len());
    let name_w = sv
        .signals
        .iter()
        .map(|c| c.name.len())
        .max()
        .unwrap_or(4)
        .max(6);
    let src_w = sv
        .signals
        .iter()
        .map(|c| c.source.len())
        .max()
        .unwrap_or(6)
        .max(6);
    let _ = writeln!(
        s,
        "  {:name_w$}  {:src_w$}  {:>8}  {:>9}  {:>6}  {:>9}  {:>9}  {:>12}  {:>6}  {:>8}",
        "signal",
        "source",
        "samples",
        "rate [Hz]",
        "gaps",
        "longest",
        "time gaps",
        "max |value|",
        "flat",
        "at range"
    );
    let mut flat_list = Vec::new();
    let mut at_range = Vec::new();
    let mut empty = Vec::new();
    for c in &sv.signals {
        // Proximity pulses are meant to saturate: no clipping check for them.
        let pulse = c.name.starts_with("prox.");
        let flat = if pulse { 0 } else { c.flat_at_extreme };
        if flat > 0 && c.range.is_none() {
            flat_list.push(format!(
                "{} ({flat} samples flat at {} {})",
                c.name,
                num(c.max_abs()),
                c.unit
            ));
        }
        if c.at_range > 0 {
            at_range.push(format!(
                "{} ({} samples at the sensor's ±{} g)",
                c.name,
                c.at_range,
                num(c.range.unwrap_or(f64::NAN) / Unit::G.si_factor())
            ));
        }
        if c.samples == c.empty {
            empty.push(c.name.clone());
        }
        let _ = writeln!(
            s,
            "  {:name_w$}  {:src_w$}  {:>8}  {:>9}  {:>6}  {:>9}  {:>9}  {:>12}  {:>6}  {:>8}",
            c.name,
            c.source,
            c.samples,
            hz(c.rate_hz()),
            c.empty,
            if c.longest_empty > 0 {
                ms(c.longest_empty as f64 * c.interval_s)
            } else {
                "0 ms".to_string()
            },
            c.time_gaps,
            format!("{} {}", num(c.max_abs()), c.unit),
            if pulse {
                "-".to_string()
            } else {
                flat.to_string()
            },
            if c.range.is_some() {
                c.at_range.to_string()
            } else {
                "-".to_string()
            },
        );
    }
    let ranged = layout
        .accelerometers
        .iter()
        .filter(|a| a.range_g.is_some())
        .count();
    let _ = writeln!(
        s,
        "  (gaps: empty samples; longest: the longest run of them; time gaps: intervals over 2.5 \
         times the\n   nominal one; flat: samples in runs of 3 or more at the largest |value|, a \
         sign of clipping\n   (not for proximity pulses); at range: samples within 0.5 % of the \
         sensor's range_g. The layout\n   gives a range for {ranged} of {} accelerometers; \
         the others are judged from the data alone.)",
        layout.accelerometers.len()
    );
    if at_range.is_empty() && flat_list.is_empty() {
        s += "  clipping: none seen\n";
    }
    let implausible: Vec<String> = sv
        .signals
        .iter()
        .filter(|c| c.beyond_bound + c.spikes > 0)
        .map(|c| {
            format!(
                "{} ({} beyond ±{} g, {} spikes, the first at t = {} s)",
                c.name,
                c.beyond_bound,
                num((c.plausible_bound.unwrap_or(f64::NAN) / Unit::G.si_factor()).round()),
                c.spikes,
                num(c.first_implausible_s)
            )
        })
        .collect();
    if implausible.is_empty() {
        s += "  implausible samples (beyond range_g or 500 g, single-sample spikes): none seen\n";
    } else {
        let _ = writeln!(
            s,
            "  implausible samples (left out of forces and orbits): {}",
            implausible.join(", ")
        );
    }
    if !at_range.is_empty() {
        let _ = writeln!(
            s,
            "  clipping at the sensor's range: {}",
            at_range.join(", ")
        );
    }
    if !flat_list.is_empty() {
        let _ = writeln!(s, "  clipping: possibly in {}", flat_list.join(", "));
    }

    match exciter {
        Ok((time, tr)) => {
            let _ = writeln!(
                s,
                "\nexciter (the first {} s, t = {} .. {} s):",
                num(INSPECT_EXCITER_S),
                num(time.first().copied().unwrap_or(0.0)),
                num(time.last().copied().unwrap_or(0.0))
            );
            let (_, freq) = tr.sample(time);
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
            let _ = writeln!(s, "\nexciter:\n  no angle: {e}");
        }
    }

    let _ = writeln!(s, "\nunmapped ({}):", sv.unmapped.len());
    for u in &sv.unmapped {
        let _ = writeln!(s, "  {u}");
    }
    if !sv.metadata.is_empty() {
        s += "\nmetadata:\n";
        for (k, v) in &sv.metadata {
            let _ = writeln!(s, "  {k} = {v}");
        }
    }
    let plate = layout
        .accelerometers
        .iter()
        .filter(|a| a.part == field_io::layout::Part::Plate)
        .count();
    let _ = write!(
        s,
        "\nverdict: every signal of the layout found ({} accelerometers, {plate} on the plate; \
         {} proximity sensors; {})",
        layout.accelerometers.len(),
        layout.proximity.sensors.len(),
        if layout.load_cell.is_some() {
            "a load cell"
        } else {
            "no load cell"
        }
    );
    let mut buts = Vec::new();
    if let Some(t) = &sv.truncated {
        buts.push(format!("truncated: {t}"));
    }
    if !empty.is_empty() {
        buts.push(format!("without any value: {}", empty.join(", ")));
    }
    if !implausible.is_empty() {
        buts.push(format!("implausible samples in {}", implausible.join(", ")));
    }
    if !at_range.is_empty() {
        buts.push(format!(
            "clipped at the sensor's range: {}",
            at_range.join(", ")
        ));
    }
    if buts.is_empty() {
        s += "\n";
    } else {
        let _ = writeln!(s, ", but {}", buts.join("; "));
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
    let layout = load_layout(&args.layout)?;
    let out = OutputSet::begin(&args.out)?;
    // With a window on a large file (or when asked) only the window and 1 s either side are read:
    // memory bounded by the window, not the file.
    let size = std::fs::metadata(&args.recording).map_or(0, |m| m.len());
    let by_window = match args.read.as_str() {
        "all" => false,
        "window" => true,
        _ => size > READ_ALL_UP_TO_BYTES,
    };
    let read = ReadOptions {
        window_s: if by_window { args.window } else { None },
        pad_s: DEFAULT_PAD_S,
    };
    if by_window && args.window.is_some() {
        ctx.note(format!(
            "reading only the window and {DEFAULT_PAD_S} s either side of `{}` ({} MB): the mode \
             timeline and the calibrations cover that stretch (--read all for the whole file)",
            args.recording.display(),
            size >> 20
        ));
    }
    let opts = ForceOptions {
        lowpass_hz: args.lowpass,
        offset_deg: args.offset_deg,
        ..ForceOptions::default()
    };
    // Stages of unknown length (field-io reads and reconstructs without a callback): a spinner
    // with the elapsed time says which one is running.
    let stage = crate::progress::spinner(
        &format!(
            "reading {} ({} MB) and reconstructing the forces",
            args.recording.display(),
            size >> 20
        ),
        ctx.global().quiet,
    );
    // The spinner clears itself when dropped on an error path.
    let (rec, f, clipped) = reconstruct(&args.recording, &layout, &args.layout, &read, &opts)?;
    for w in clipped {
        stage.suspend(|| ctx.warn(w));
    }
    let w = window_of(&f.series, args.window, "--window")?;
    stage.set_message("classifying the mode timeline");
    let timeline = field_io::mode_timeline(&f, &field_io::TimelineOptions::default());
    // All files staged and moved into place together: a failure leaves none of them.
    stage.set_message("drawing and writing the files");
    let files = render_forces(&rec, &w, args.window, &timeline).and_then(|mut files| {
        files.extend(render_timeline(&timeline)?);
        Ok(files)
    });
    stage.finish_and_clear();
    let mut files = files?;
    // With --csv the table goes there, not into --out.
    let table = match &args.csv {
        Some(_) => files
            .iter()
            .position(|(n, _)| n == "forces.csv")
            .map(|i| files.remove(i).1),
        None => None,
    };
    for (name, bytes) in &files {
        out.dir().write_bytes(name, bytes)?;
    }
    let report = forces_report(&f, &w, out.path());
    let dir = out.path().to_path_buf();
    out.commit()?;
    let to_stdout = table.is_none();
    if let (Some(target), Some(table)) = (&args.csv, table) {
        let report = report.replace(
            &format!("{}/forces.csv, ", dir.display()),
            &format!("{target} (forces.csv), {}/", dir.display()),
        );
        // The table alone on stdout; what would have gone with it, on stderr.
        ctx.info(report.trim_end());
        crate::output::write_table(target, ctx, "forces.csv", &table)?;
    } else {
        ctx.out.write_all(report.as_bytes())?;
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
    let line = format!(
        "mode timeline: {} windows of 0.5 s: {} (modes.csv, modes.png)",
        timeline.len(),
        summary.join(", ")
    );
    if to_stdout {
        writeln!(ctx.out, "{line}")?;
    } else {
        ctx.info(line);
    }
    Ok(())
}

/// modes.csv and the mode strip (modes.png, modes.svg) as bytes.
pub fn render_timeline(
    timeline: &[field_io::ModeWindow],
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    use crate::plot::{
        mode_categories, mode_code, CategoryCell, CategoryMap, Figure, Format, GridAxes,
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
            let cell = CategoryCell::new(mode_code(w.mode));
            match w.period {
                Some(p) if p > 2 => cell.text(p.to_string()),
                _ => cell,
            }
        })
        .collect();
    let mut cats = mode_categories();
    if let Some(u) = cats.get_mut(usize::from(mode_code(
        compactor_core::modes::Mode::Unresolved,
    ))) {
        u.label = "irregular".into();
    }
    let fig = CategoryMap::new(axes, cats, cells)
        .title("mode of operation along the recording (windows of 0.5 s)");
    files.push(("modes.png".into(), fig.render(Format::Png)?));
    files.push(("modes.svg".into(), fig.render(Format::Svg)?));
    Ok(files)
}

/// The mode timeline as a [`Strip`] under a time-series picture: one interval per window in
/// its mode's colour, and a legend of the modes that occur (unresolved windows are
/// "irregular", as in modes.png).
pub fn timeline_strip(timeline: &[field_io::ModeWindow]) -> Strip {
    use compactor_core::modes::Mode;
    let label = |m: Mode| {
        if m == Mode::Unresolved {
            "irregular".to_string()
        } else {
            m.label().to_string()
        }
    };
    Strip {
        label: "mode".into(),
        intervals: timeline
            .iter()
            .map(|w| (w.t_start_s, w.t_end_s, mode_color(w.mode)))
            .collect(),
        legend: Mode::ALL
            .iter()
            .filter(|m| timeline.iter().any(|w| w.mode == **m))
            .map(|&m| (mode_color(m), label(m)))
            .collect(),
    }
}

/// forces.csv, forces.png and forces.svg as bytes; the pictures draw the forces as per-pixel
/// envelopes over the window's samples, with the mode timeline under them.
pub fn render_forces(
    rec: &Recording,
    w: &TimeSeries,
    window: Option<(f64, f64)>,
    timeline: &[field_io::ModeWindow],
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let t = w.time_s();
    let kn = |name: &str| -> anyhow::Result<Vec<f64>> {
        Ok(w.values(name)
            .with_context(|| format!("field-io gave no `{name}` channel"))?
            .iter()
            .map(|v| v / 1e3)
            .collect())
    };
    let (fb, fex) = (kn("F_b")?, kn("F_ex")?);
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
    let mut fig = LinePlot::new("t [s]").title(title).panel(
        Panel::new("force [kN]")
            // The soil force last, on top: its spikes are what the picture is for.
            .series(Series::new("F_ex (exciter)", t, &fex).color(PALETTE[1]))
            .series(Series::new("F_b (soil)", t, &fb).color(PALETTE[0])),
    );
    if !timeline.is_empty() {
        fig = fig.strip(timeline_strip(timeline));
    }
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
    let out = OutputSet::begin(&args.out)?;
    let (a, b) = args.window;
    let read = ReadOptions {
        window_s: Some((a, b)),
        pad_s: args.pad.max(DEFAULT_PAD_S),
    };
    let rec = open_recording(&args.recording, &layout, &args.layout, &read)?;
    if let Some(t) = &rec.truncated {
        ctx.warn(truncation_warning(&rec.origin, t));
    }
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
        out.dir().write_bytes(name, bytes)?;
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
    out.commit()?;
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
    let connectors = args.connectors as usize;
    if connectors > 0 && n > 1 {
        for j in 0..connectors {
            let i = j * (n - 1) / connectors;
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
    fn column_names_carry_units() {
        assert_eq!(column_name("z1_acc", "m/s^2"), "z1_acc_m_s2");
        assert_eq!(column_name("F_b", "N"), "F_b_N");
        assert_eq!(nice_ceil(3.1), 5.0);
        assert_eq!(nice_ceil(0.15), 0.2);
    }
}
