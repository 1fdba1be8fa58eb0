//! `compactor field forces REC --layout L --out DIR`: the exciter and soil forces of a
//! recording (forces.csv and its picture) and the mode timeline of the data read (modes.csv and
//! its strip), through [`reconstruct`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Args;
use compactor_core::series::finite_range;
use compactor_core::TimeSeries;
use field_io::signal::quantile;
use field_io::{ForceOptions, Forces, ReadOptions, DEFAULT_PAD_S};

use super::{pulse_events, span_of, window_of};
use crate::context::Context;
use crate::inputs::Inputs;
use crate::numfmt::{num, plural};
use crate::output::OutputSet;
use crate::plot::{mode_color, Figure, LinePlot, Panel, Rgb, Series, Strip, PALETTE};
use crate::recording_arg::{load_layout, parse_window, reading_notes, reconstruct};
use crate::scenario_arg::finite_f64;
use crate::series_csv::write_series_csv;

pub(super) const FORCES_HELP: &str = "\
Examples:
  compactor field forces lane2_pass1.csv --layout layouts/lane2_pass1.toml --out runs/p1
  compactor field forces lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.3 --out runs/p1

Writes forces.csv (t_s, freq_Hz, angle_rad, F_ex_N, F_ex_x_N, F_b_N, F_lc_N, z1_acc_m_s2,
z2_acc_m_s2, pitch_acc_rad_s2, roll_acc_rad_s2) over the window and forces.png/.svg (F_ex and
F_b in kN), the mode timeline (modes.csv, modes.png/.svg) of the whole recording, and its
compaction values CMV, RMV, k_B, Omega per timeline window and for --window, each with the reason
when it is not meaningful (ccc.csv, ccc.png/.svg; docs/ccc.md). On a file
above 512 MB (or with --read window) a --window reads only the window and 1 s on each side
(memory bounded by the window, not the file); the ring offset (unless the layout or --offset-deg
gives it), the accelerometer offsets and the mode timeline then come from that stretch. Without
a --window the whole file is read, in memory about twice its size (said before reading): above
512 MB only with --read all.
Clipped and implausible samples are left out of the plane fit; a truncated file is read up to
its last complete record. Each gives a warning and exit status 3. Formulas: docs/field-io.md.";

#[derive(Debug, Clone, Args)]
pub(crate) struct ForcesArgs {
    /// The recording (.csv or .mcap).
    #[arg(value_name = "REC")]
    pub(crate) recording: PathBuf,
    /// The sensor layout (TOML).
    #[arg(long, value_name = "L")]
    pub(crate) layout: PathBuf,
    /// Output directory (created if needed).
    #[arg(long, value_name = "DIR")]
    pub(crate) out: PathBuf,
    /// Time window FROM..TO in s, e.g. 12.0..12.3 (default: the whole recording).
    #[arg(long, value_name = "FROM..TO", value_parser = parse_window, allow_hyphen_values = true)]
    pub(crate) window: Option<(f64, f64)>,
    /// Ring offset in deg, overriding the layout and the calibration.
    #[arg(long = "offset-deg", value_name = "DEG", value_parser = finite_f64, allow_hyphen_values = true)]
    pub(crate) offset_deg: Option<f64>,
    /// Zero-phase low-pass of the forces and accelerations, Hz (default: full bandwidth); at
    /// least 10 Hz, twice the measured exciter frequency and below half the sample rate.
    #[arg(long, value_name = "HZ", value_parser = lowpass_hz, allow_hyphen_values = true)]
    pub(crate) lowpass: Option<f64>,
    /// Where forces.csv goes instead of --out: `-` for stdout (only the table goes there; the
    /// report moves to stderr), or a path.
    #[arg(long, value_name = "PATH|-")]
    pub(crate) csv: Option<crate::output::Target>,
    /// With --window, what to read: `all` (the timeline and the calibrations cover the whole
    /// recording), `window` (the window and 1 s either side: memory bounded by the window), or
    /// `auto` (all up to 512 MB, else window).
    #[arg(long, value_name = "WHAT", default_value = "auto", value_parser = ["auto", "all", "window"])]
    pub(crate) read: String,
}

/// Files above this size are read by window under `--read auto`, bytes; without a window, a
/// whole read of one is refused unless `--read all`.
const READ_ALL_UP_TO_BYTES: u64 = 512 << 20;

/// Replaces the 512 MB above which `--read auto` does not read a file whole (bytes): the tests
/// cannot write files that large.
pub(crate) const READ_ALL_UP_TO_ENV: &str = "COMPACTOR_READ_ALL_UP_TO_BYTES";

/// A whole read of a file above this size says first how much memory it will take, bytes
/// (`--read all` says it for any file).
const ANNOUNCE_ABOVE_BYTES: u64 = 64 << 20;

/// The size above which `--read auto` does not read a file whole, bytes.
fn read_all_up_to() -> u64 {
    std::env::var(READ_ALL_UP_TO_ENV)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(READ_ALL_UP_TO_BYTES)
}

/// Bytes as MB with one decimal.
fn mb(bytes: u64) -> String {
    format!("{:.1} MB", bytes as f64 / 1e6)
}

/// Before a whole read (no `--window`): what it will hold, from field-io's estimate, said on
/// stderr; a file above what `--read auto` reads whole is refused (exit 2) unless `--read all`.
fn check_whole_read(
    args: &ForcesArgs,
    layout: &field_io::Layout,
    size: u64,
    limit: u64,
    ctx: &mut Context,
) -> anyhow::Result<()> {
    let memory = match field_io::estimate::whole_read(&args.recording, layout) {
        Ok(e) => {
            let from = if e.extrapolated() {
                format!("; estimated from its first {} kB", e.looked_at_bytes >> 10)
            } else {
                String::new()
            };
            format!(
                "about {} of memory ({} times the file{from})",
                mb(e.heap_bytes),
                num((e.heap_bytes as f64 / size.max(1) as f64 * 10.0).round() / 10.0)
            )
        }
        // The read itself says what is wrong with the file.
        Err(_) => "memory in proportion to its size".to_string(),
    };
    let rec = args.recording.display();
    if args.read == "auto" && size > limit {
        crate::usage_bail!(
            "`{rec}` is {}, more than --read auto reads whole ({}): reading all of it needs \
             {memory}; give --window FROM..TO to read a stretch of it (memory for the window, \
             not the file), or --read all to read it whole",
            mb(size),
            mb(limit)
        );
    }
    if args.read == "all" || size > ANNOUNCE_ABOVE_BYTES {
        ctx.note(format!(
            "reading all of `{rec}` ({}): {memory}; --window FROM..TO reads a stretch",
            mb(size)
        ));
    }
    Ok(())
}

/// `--lowpass` below this is refused before anything is read, Hz (plate exciters run at 25 Hz
/// and more; the corner must also be twice the measured frequency, checked after reading).
pub(crate) const LOWPASS_FLOOR_HZ: f64 = 10.0;

/// Parses `--lowpass`: a corner frequency of at least [`LOWPASS_FLOOR_HZ`].
pub(crate) fn lowpass_hz(text: &str) -> Result<f64, String> {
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

/// The files `field forces` writes into `--out`.
fn writes(name: &str) -> bool {
    writes_besides_table(name) || name == "forces.csv"
}

/// The files `field forces --csv PATH` writes into `--out`.
fn writes_besides_table(name: &str) -> bool {
    matches!(
        name,
        "forces.png"
            | "forces.svg"
            | "modes.csv"
            | "modes.png"
            | "modes.svg"
            | "ccc.csv"
            | "ccc.png"
            | "ccc.svg"
    )
}

/// Runs `compactor field forces`.
pub(crate) fn run(args: &ForcesArgs, ctx: &mut Context) -> anyhow::Result<()> {
    // Before anything is read: no output may replace the recording or its layout.
    let inputs = Inputs::new().recording(&args.recording, &args.layout);
    inputs.check_target("--csv", args.csv.as_ref())?;
    let names = if args.csv.is_some() {
        writes_besides_table
    } else {
        writes
    };
    let out_dir = inputs.check_dir("--out", &args.out, names)?;
    let layout = load_layout(&args.layout)?;
    if args.read == "window" && args.window.is_none() {
        crate::usage_bail!(
            "--read window: expected a --window FROM..TO to read (without one `field forces` \
             reads the whole recording)"
        );
    }
    // With a window on a large file (or when asked) only the window and 1 s either side are read:
    // memory bounded by the window, not the file. Without one, the memory a whole read takes is
    // said before it starts.
    let size = std::fs::metadata(&args.recording).map_or(0, |m| m.len());
    let limit = read_all_up_to();
    if args.window.is_none() {
        check_whole_read(args, &layout, size, limit, ctx)?;
    }
    let out = OutputSet::begin_checked(&out_dir)?;
    crate::output::check_table_target(args.csv.as_ref())?;
    let by_window = match args.read.as_str() {
        "all" => false,
        "window" => true,
        _ => size > limit,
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
    for n in reading_notes(&rec) {
        stage.suspend(|| ctx.note(n));
    }
    for w in clipped {
        stage.suspend(|| ctx.warn(w));
    }
    let (w, clipped) = window_of(&f.series, args.window, "--window", !by_window)?;
    if let Some(c) = clipped {
        stage.suspend(|| ctx.warn(c));
    }
    stage.set_message("classifying the mode timeline");
    let timeline = field_io::mode_timeline(&f, &field_io::TimelineOptions::default());
    stage.set_message("computing the compaction values");
    let span = match (w.time_s().first(), w.time_s().last()) {
        (Some(a), Some(b)) if args.window.is_some() => Some((*a, *b)),
        _ => None,
    };
    let values = super::ccc::compaction_values(&rec, &f, &timeline, span);
    // The recording's samples are not needed past the forces and the compaction values: a
    // whole recording's are freed before the files are made.
    let origin = rec.origin.clone();
    drop(rec);
    // All files staged and moved into place together: a failure leaves none of them.
    stage.set_message("drawing and writing the files");
    let files = values.and_then(|(per, one)| {
        let mut files = render_forces(&origin, &w, args.window.is_some(), &timeline)?;
        files.extend(render_timeline(&timeline)?);
        files.extend(super::ccc::render_ccc(
            &file_name(&origin),
            &per,
            one.as_ref(),
            &timeline,
        )?);
        Ok((files, per, one))
    });
    stage.finish_and_clear();
    let (files, ccc_windows, ccc_window) = files?;
    // The timeline's line names the timeline's files that are written, and only those.
    let written = |prefix: &str| -> Vec<String> {
        files
            .iter()
            .map(|(n, _)| n.clone())
            .filter(|n| n.starts_with(prefix))
            .collect()
    };
    let timeline_files = written("modes.");
    let ccc_files = written("ccc.");
    // forces.csv is written row by row (a whole recording's table is never held as text); with
    // --csv it goes there, not into --out.
    if args.csv.is_none() {
        out.dir()
            .write_with("forces.csv", |o| write_series_csv(&w, o))?;
    }
    out.dir().write_files(&files)?;
    let report = forces_report(&f, &w, out.path());
    let dir = out.path().to_path_buf();
    out.commit()?;
    let to_stdout = args.csv.is_none();
    if let Some(target) = &args.csv {
        let report = report.replace(
            &format!("{}/forces.csv, ", dir.display()),
            &format!("{target} (forces.csv), {}/", dir.display()),
        );
        // The table alone on stdout; what would have gone with it, on stderr once the table is
        // written (not before a full disk's error, nor after `| head`).
        target
            .write_with(ctx.out, |o| write_series_csv(&w, o))
            .with_context(|| format!("--csv {target}: writing forces.csv"))?;
        ctx.info(report.trim_end());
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
    let window_s = num(field_io::TimelineOptions::default().window_s);
    let line = if timeline.is_empty() {
        let t = f.series.time_s();
        let read = t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0);
        format!(
            "mode timeline: no window: the data read spans {} s, shorter than one {window_s} s \
             window ({} with its header only)",
            num((read * 1e3).round() / 1e3),
            timeline_files.join(", ")
        )
    } else {
        format!(
            "mode timeline: {} of {window_s} s: {} ({})",
            plural(timeline.len(), "window"),
            summary.join(", "),
            timeline_files.join(", ")
        )
    };
    let ccc = super::ccc::ccc_report(&ccc_windows, ccc_window.as_ref(), &ccc_files);
    if to_stdout {
        writeln!(ctx.out, "{line}")?;
        ctx.out.write_all(ccc.as_bytes())?;
    } else {
        ctx.info(line);
        ctx.info(ccc.trim_end());
    }
    Ok(())
}

/// The recording's file name, for titles.
fn file_name(origin: &str) -> String {
    Path::new(origin)
        .file_name()
        .map_or(origin.to_string(), |n| n.to_string_lossy().into_owned())
}

/// modes.csv and the mode strip (modes.png, modes.svg) as bytes.
pub(crate) fn render_timeline(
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
        .title("mode of operation along the recording (windows of 0.5 s)")
        .legend_only_present();
    // A strip, as tall as its legend needs: one row of windows has no height to fill.
    let present = fig.legend_entries().len() as u32;
    let fig = fig.size(1150, (150 + 24 * present).max(200));
    files.push(("modes.png".into(), fig.render(Format::Png)?));
    files.push(("modes.svg".into(), fig.render(Format::Svg)?));
    Ok(files)
}

/// The mode timeline as a [`Strip`] under a time-series picture: one interval per window in
/// its mode's colour, and a legend of the modes that occur (unresolved windows are
/// "irregular", as in modes.png). With `until`, the stretch after the last window up to it
/// (shorter than a window, so not classified) is drawn too, so the strip spans the picture.
pub(crate) fn timeline_strip(timeline: &[field_io::ModeWindow], until: Option<f64>) -> Strip {
    use compactor_core::modes::Mode;
    let label = |m: Mode| {
        if m == Mode::Unresolved {
            "irregular".to_string()
        } else {
            m.label().to_string()
        }
    };
    let mut intervals: Vec<(f64, f64, Rgb)> = timeline
        .iter()
        .map(|w| (w.t_start_s, w.t_end_s, mode_color(w.mode)))
        .collect();
    let mut legend: Vec<(Rgb, String)> = Mode::ALL
        .iter()
        .filter(|m| timeline.iter().any(|w| w.mode == **m))
        .map(|&m| (mode_color(m), label(m)))
        .collect();
    let last = timeline
        .iter()
        .map(|w| w.t_end_s)
        .fold(f64::NEG_INFINITY, f64::max);
    if let Some(end) = until.filter(|&e| last.is_finite() && e > last) {
        intervals.push((last, end, TAIL));
        legend.push((TAIL, "shorter than a window: not classified".into()));
    }
    Strip {
        label: "mode".into(),
        intervals,
        legend,
    }
}

/// The strip's colour after the last whole window: lighter than "irregular"'s grey.
const TAIL: Rgb = Rgb::hex(0xEDEDED);

/// The exciter frequency in a title: one value when it holds still (the 2nd and 98th
/// percentiles within 0.5 Hz), else the range it runs over.
fn freq_in_title(freq: &[f64]) -> Option<String> {
    let (lo, hi) = (quantile(freq, 0.02)?, quantile(freq, 0.98)?);
    let r = |f: f64| num((f * 100.0).round() / 100.0);
    Some(if hi - lo <= 0.5 {
        format!("f = {} Hz", r(quantile(freq, 0.5)?))
    } else {
        format!("f from {} to {} Hz", r(lo), r(hi))
    })
}

/// forces.png and forces.svg as bytes (forces.csv is [`write_series_csv`] of `w`): the forces as
/// per-pixel envelopes over the window's samples, with the mode timeline under them; `origin`
/// is the recording's file, `windowed` says that `w` is a `--window` of it (the title gives
/// its span).
pub(crate) fn render_forces(
    origin: &str,
    w: &TimeSeries,
    windowed: bool,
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
    let freq = w.values("freq").and_then(freq_in_title);
    // The exciter's longest period: each envelope column of F_ex spans at least one swing.
    let period_s = w
        .values("freq")
        .and_then(|f| quantile(f, 0.02))
        .map_or(0.0, |f| 1.0 / f);
    let name = Path::new(origin)
        .file_name()
        .map_or(origin.to_string(), |n| n.to_string_lossy().into_owned());
    // The window used: clipped where it reached past the recording.
    let span = if windowed {
        let (a, b) = span_of(w);
        format!("t = {}..{} s", num(a), num(b))
    } else {
        "whole recording".into()
    };
    let title = match freq {
        Some(f) => format!("{name}: measured forces, {span}, {f}"),
        None => format!("{name}: measured forces, {span}"),
    };
    let mut fig = LinePlot::new("t [s]").title(title).panel(
        Panel::new("force [kN]")
            // The soil force last, on top: its spikes are what the picture is for.
            .series(
                Series::new("F_ex (exciter)", t, &fex)
                    .color(PALETTE[1])
                    .envelope_span(period_s),
            )
            .series(Series::new("F_b (soil)", t, &fb).color(PALETTE[0])),
    );
    if !timeline.is_empty() {
        fig = fig.strip(timeline_strip(timeline, t.last().copied()));
    }
    let mut files = Vec::new();
    files.extend(fig.rendered("forces")?);
    Ok(files)
}

/// Calibration, pulses and the window's figures, for stdout.
pub(crate) fn forces_report(f: &Forces, w: &TimeSeries, out: &Path) -> String {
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
        "exciter: {}, rotation {:?}, thresholds {} V",
        plural(e.pulses, "pulse"),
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
    let (_, peak) = finite_range(fb);
    let finite = || fb.iter().filter(|v| v.is_finite());
    let mean = finite().sum::<f64>() / finite().count().max(1) as f64;
    let freq = quantile(get("freq"), 0.5);
    let _ = writeln!(
        s,
        "window t = {} .. {} s ({}): f {} Hz (median), peak F_b {} kN, mean F_b {} kN",
        num(t.first().copied().unwrap_or(0.0)),
        num(t.last().copied().unwrap_or(0.0)),
        plural(w.len(), "sample"),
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

#[cfg(test)]
mod tests {
    use super::*;
    use compactor_core::modes::Mode;

    fn window(a: f64, mode: Mode) -> field_io::ModeWindow {
        field_io::ModeWindow {
            t_start_s: a,
            t_end_s: a + 0.5,
            freq_hz: 51.0,
            mode,
            period: None,
            touchdowns: None,
            peak_force_n: 1e5,
        }
    }

    #[test]
    fn the_strip_reaches_the_end_of_the_recording() {
        let tl: Vec<_> = (0..23)
            .map(|i| window(0.5 * i as f64, Mode::DoubleJump))
            .collect();
        let strip = timeline_strip(&tl, Some(12.0));
        let last = strip.intervals.last().unwrap();
        assert_eq!((last.0, last.1), (11.5, 12.0));
        assert!(strip
            .legend
            .iter()
            .any(|(_, n)| n.contains("not classified")));
        // A recording that ends with its last window has nothing to add.
        assert_eq!(timeline_strip(&tl, Some(11.5)).intervals.len(), 23);
    }

    #[test]
    fn a_title_gives_the_frequencys_range_when_it_changes() {
        let mut f = vec![51.0; 700];
        f.extend(vec![35.0; 500]);
        assert_eq!(freq_in_title(&f).unwrap(), "f from 35 to 51 Hz");
        assert_eq!(freq_in_title(&[50.99; 10]).unwrap(), "f = 50.99 Hz");
    }

    #[test]
    fn the_mode_timeline_is_a_strip() {
        let tl: Vec<_> = (0..8)
            .map(|i| window(0.5 * i as f64, Mode::DoubleJump))
            .collect();
        let files = render_timeline(&tl).unwrap();
        let png = &files.iter().find(|(n, _)| n == "modes.png").unwrap().1;
        let img = image::load_from_memory(png).unwrap();
        assert!(
            img.width() >= 1000 && img.height() <= 250,
            "{}x{}",
            img.width(),
            img.height()
        );
    }
}
