//! What a file holds without a layout (`compactor field inspect REC`): the CSV columns or the
//! MCAP topics from field-io's surveys, as a listing. Which of the two a file is comes from
//! [`field_io::sniff_kind`].

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context as _;
use field_io::SourceKind;

use crate::numfmt::{num, plural};
use crate::recording_arg::truncation_warning;

/// What a file holds without a layout: CSV columns (and a units row) or MCAP topics, with their
/// rates, duration and gaps, from one streaming pass.
pub(crate) fn raw_listing(path: &Path) -> anyhow::Result<String> {
    listing(path).map(|(text, _)| text)
}

/// [`raw_listing`] and the warnings to print (a truncated file).
pub(super) fn listing(path: &Path) -> anyhow::Result<(String, Vec<String>)> {
    let kind =
        field_io::sniff_kind(path).with_context(|| format!("cannot read `{}`", path.display()))?;
    match kind {
        SourceKind::Csv => csv_listing(path),
        SourceKind::Mcap => mcap_listing(path),
    }
}

/// `x ms` of a duration in s, `-` when unknown.
pub(super) fn ms(seconds: f64) -> String {
    if seconds.is_finite() {
        format!("{} ms", num(seconds * 1e3))
    } else {
        "-".into()
    }
}

/// A rate in Hz, `-` when unknown.
pub(super) fn hz(rate: f64) -> String {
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
        "{}: MCAP log, {}, {}",
        path.display(),
        plural(sv.topics.len(), "topic"),
        plural(messages as usize, "message")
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
        let _ = writeln!(s, "{}: {t}", t.what());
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
        "{}: CSV export, {delim_name}-delimited{}, {}, {}",
        path.display(),
        if sh.decimal_comma {
            ", decimal comma"
        } else {
            ""
        },
        plural(sh.columns.len(), "column"),
        plural(sv.rows as usize, "data row"),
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
            plural(c.longest_empty as usize, "row")
        };
        let _ = writeln!(
            s,
            "  {:>3}  {label:lw$}  {values:>9}  {:>7}  {longest:>11}  {:>12}  {:>12}{}",
            i + 1,
            c.empty,
            if values > 0 { num(c.min) } else { "-".into() },
            if values > 0 { num(c.max) } else { "-".into() },
            if c.not_numbers > 0 {
                format!("  ({} not numbers)", plural(c.not_numbers as usize, "cell"))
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
