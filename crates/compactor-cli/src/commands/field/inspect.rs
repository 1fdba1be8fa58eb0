//! `compactor field inspect REC [--layout L]`: what is in a recording and whether the layout
//! fits it. Without a layout, the raw listing (`listing`); with one, field-io's survey and the
//! exciter's first seconds as [`inspect_report`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use field_io::signal::quantile;
use field_io::units::Unit;
use field_io::{Layout, ReadOptions, SourceKind};

use super::listing::{hz, listing, ms, raw_listing};
use super::pulse_events;
use crate::context::Context;
use crate::numfmt::{num, plural};
use crate::recording_arg::{
    clip_warning, implausible_warning, load_layout, truncation_warning, CLIPS_IN_FORCES,
};

pub(super) const INSPECT_HELP: &str = "\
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

/// Arguments of `compactor field inspect`.
#[derive(Debug, Clone, Args)]
pub(crate) struct InspectArgs {
    /// The recording (.csv or .mcap).
    #[arg(value_name = "REC")]
    pub(crate) recording: PathBuf,
    /// The sensor layout (TOML); without it only the raw columns or topics are listed.
    #[arg(long, value_name = "L")]
    pub(crate) layout: Option<PathBuf>,
}

/// Seconds of the recording (from its start) read for the exciter check of `inspect`: the
/// rest of the report comes from one streaming pass, and this bounds the memory of the check.
pub(crate) const INSPECT_EXCITER_S: f64 = 5.0;

/// Runs `compactor field inspect`.
pub(crate) fn run(args: &InspectArgs, ctx: &mut Context) -> anyhow::Result<()> {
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
            if let Some(scale) = time_scale(&sv, &layout, &exciter) {
                ctx.warn(format!("{}: {scale}", rec_path.display()));
            }
            if let Some(n) = layout.hold_down_note() {
                ctx.note(n);
            }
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
                    (&c.name, &c.source),
                    c.at_range as usize,
                    c.range.unwrap_or(f64::NAN),
                    CLIPS_IN_FORCES,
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

/// The time axis checked by what it gives ([`field_io::plausible::time_scale`]): the fastest
/// signal's rate and the exciter's median frequency over the first seconds read.
fn time_scale(
    sv: &field_io::Survey,
    layout: &Layout,
    exciter: &Result<(Vec<f64>, field_io::AngleTrack), field_io::Error>,
) -> Option<field_io::plausible::TimeScale> {
    let rate = sv
        .signals
        .iter()
        .filter(|c| c.interval_s.is_finite() && c.interval_s > 0.0)
        .map(|c| c.rate_hz())
        .fold(f64::NAN, f64::max);
    let exciter_hz = exciter
        .as_ref()
        .ok()
        .and_then(|(time, tr)| quantile(&tr.sample(time).1, 0.5));
    field_io::plausible::time_scale(rate, exciter_hz, layout.source == SourceKind::Csv)
}

/// The `inspect` report of a recording surveyed with its layout; `exciter` is the angle track of
/// the first [`INSPECT_EXCITER_S`] s (with that stretch's time axis).
pub(crate) fn inspect_report(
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
        "  duration {} s (t = {} .. {} s), fastest signal {} Hz ({})",
        num(t1 - t0),
        num(t0),
        num(t1),
        fastest.map_or("-".into(), |c| hz(c.rate_hz())),
        plural(fastest.map_or(0, |c| c.samples as usize), "sample"),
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
                "{} ({} flat at {} {})",
                c.name,
                plural(flat as usize, "sample"),
                num(c.max_abs()),
                c.unit
            ));
        }
        if c.at_range > 0 {
            at_range.push(format!(
                "{} ({} at the sensor's ±{} g)",
                c.name,
                plural(c.at_range as usize, "sample"),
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
                "  {}, rotation {:?}, thresholds {} V",
                plural(tr.time_s.len(), "pulse"),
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
    if let Some(scale) = time_scale(sv, layout, exciter) {
        buts.push(scale.to_string());
    }
    if let Some(t) = &sv.truncated {
        buts.push(format!("{}: {t}", t.what()));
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
