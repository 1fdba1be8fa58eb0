//! What a recording holds, in one streaming pass whose memory does not grow with the file: per
//! signal a few counters ([`SignalStats`]), never the samples. For `compactor field inspect`.
//!
//! - [`survey`]: the layout's signals, through the CSV or MCAP reader (so a layout that does not
//!   fit fails here with the reader's error): samples, nominal rate, empty samples, time gaps,
//!   range of values, flat runs at the extreme (the clipping heuristic) and samples at the
//!   sensor's stated range (`range_g`).
//! - [`survey_csv`]: a CSV export without a layout: delimiter, decimal comma, header and units
//!   rows and the time column guessed from its first lines, then every column counted.
//! - [`survey_mcap`]: an MCAP log without a layout: every topic with its schema, encoding,
//!   message count, rate (from the Imu's `header.stamp`, else `log_time`) and gaps.
//! - [`sniff_kind`]: which of the two a file is, without a layout (MCAP magic bytes, else the
//!   extension), so a caller knows which survey to run.
//!
//! The nominal sample interval is the median of a signal's first 1024 intervals (a median over
//! the whole file would need every interval); an interval longer than 2.5 times it is a time gap.

use std::io::Read;
use std::path::Path;

use crate::csv::CsvReader;
use crate::layout::{Layout, SourceKind, CLIP_FRACTION};
use crate::mcap::McapReader;
use crate::plausible::{Flag, Screen};
use crate::{Error, Truncation};

/// The first bytes of every MCAP file (the start of its magic, `\x89MCAP0\r\n`; the version
/// digit after it is not checked).
pub const MCAP_MAGIC_PREFIX: &[u8] = b"\x89MCAP";

/// The kind of the recording at `path` without a layout: an MCAP log when its first bytes are
/// the MCAP magic ([`MCAP_MAGIC_PREFIX`]) or, failing that, when its extension is `.mcap` (any
/// case); a CSV export otherwise. Reads at most 8 bytes; the error is the file's I/O error
/// (it cannot be opened or read).
///
/// ```no_run
/// use field_io::{inspect::sniff_kind, SourceKind};
/// match sniff_kind("lane2_pass2.mcap")? {
///     SourceKind::Mcap => println!("an MCAP log"),
///     SourceKind::Csv => println!("a CSV export"),
/// }
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn sniff_kind(path: impl AsRef<Path>) -> std::io::Result<SourceKind> {
    let path = path.as_ref();
    let mut head = [0u8; 8];
    let n = std::fs::File::open(path).and_then(|mut f| f.read(&mut head))?;
    if head[..n].starts_with(MCAP_MAGIC_PREFIX) {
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

/// Intervals whose median is the nominal interval.
const NOMINAL_INTERVALS: usize = 1024;

/// An interval longer than this many nominal intervals is a time gap.
pub const GAP_FACTOR: f64 = 2.5;

/// Facts about one signal (or column, or topic), gathered sample by sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalStats {
    /// Canonical name (with a layout), column name or topic.
    pub name: String,
    /// Where it came from, e.g. ``column `BP_VL_Z` ``.
    pub source: String,
    /// SI unit symbol of the values (with a layout) or the units row's text.
    pub unit: String,
    /// Samples (rows, messages).
    pub samples: u64,
    /// Samples without a value (empty cells, `NaN`).
    pub empty: u64,
    /// Cells that are not numbers (survey without a layout only; counted as empty too).
    pub not_numbers: u64,
    /// The longest run of empty samples.
    pub longest_empty: u64,
    /// Smallest and largest value (`NaN` when there is none).
    pub min: f64,
    /// See `min`.
    pub max: f64,
    /// Time of the first and the last sample, s (MCAP: from the earliest sample of the file's
    /// signals; CSV: as in the file).
    pub first_s: f64,
    /// See `first_s`.
    pub last_s: f64,
    /// Nominal sample interval, s: median of the first 1024 intervals (`NaN` below 2 samples).
    pub interval_s: f64,
    /// Intervals longer than [`GAP_FACTOR`] nominal intervals.
    pub time_gaps: u64,
    /// The longest interval, s.
    pub longest_interval_s: f64,
    /// Samples not after the one before (MCAP chunks out of order; a CSV reader would refuse).
    pub out_of_order: u64,
    /// Samples in runs of 3 or more equal values at the largest |value| (0 for a constant
    /// signal): the clipping heuristic when the sensor's range is not known.
    pub flat_at_extreme: u64,
    /// The sensor's range in the values' unit, when the layout gives it.
    pub range: Option<f64>,
    /// Samples within 0.5 % of `range` ([`CLIP_FRACTION`]): clipped.
    pub at_range: u64,
    /// Accelerometers: the bound on |value| of a plausible sample ([`crate::plausible`]:
    /// 1.02 `range_g`, else 500 g), in the values' unit; `None` for other signals.
    pub plausible_bound: Option<f64>,
    /// Samples beyond `plausible_bound`.
    pub beyond_bound: u64,
    /// Single-sample spikes ([`crate::plausible`]).
    pub spikes: u64,
    /// Time of the first implausible sample, s (as `first_s`; `NaN` without one).
    pub first_implausible_s: f64,
}

impl SignalStats {
    /// Nominal sample rate, Hz (`NaN` when unknown).
    pub fn rate_hz(&self) -> f64 {
        1.0 / self.interval_s
    }

    /// Largest |value| (0 when there is none).
    pub fn max_abs(&self) -> f64 {
        let m = self.min.abs().max(self.max.abs());
        if m.is_nan() {
            0.0
        } else {
            m
        }
    }
}

/// The streaming state behind a [`SignalStats`].
#[derive(Debug, Clone)]
pub(crate) struct Acc {
    stats: SignalStats,
    first_ns: i64,
    last_ns: i64,
    prev_ns: Option<i64>,
    intervals: Vec<i64>,
    nominal_ns: Option<i64>,
    longest_interval_ns: i64,
    run_empty: u64,
    prev_v: f64,
    run_equal: u64,
    extreme: f64,
    screen: Option<Screen>,
    first_bad_ns: i64,
}

impl Acc {
    pub(crate) fn new(range: Option<f64>) -> Self {
        Self {
            stats: SignalStats {
                name: String::new(),
                source: String::new(),
                unit: String::new(),
                samples: 0,
                empty: 0,
                not_numbers: 0,
                longest_empty: 0,
                min: f64::NAN,
                max: f64::NAN,
                first_s: f64::NAN,
                last_s: f64::NAN,
                interval_s: f64::NAN,
                time_gaps: 0,
                longest_interval_s: 0.0,
                out_of_order: 0,
                flat_at_extreme: 0,
                range,
                at_range: 0,
                plausible_bound: None,
                beyond_bound: 0,
                spikes: 0,
                first_implausible_s: f64::NAN,
            },
            first_ns: i64::MAX,
            last_ns: i64::MIN,
            prev_ns: None,
            intervals: Vec::with_capacity(NOMINAL_INTERVALS),
            nominal_ns: None,
            longest_interval_ns: 0,
            run_empty: 0,
            prev_v: f64::NAN,
            run_equal: 0,
            extreme: 0.0,
            screen: None,
            first_bad_ns: i64::MAX,
        }
    }

    /// An accelerometer's: also screened for implausible samples ([`crate::plausible`]).
    pub(crate) fn accelerometer(range: Option<f64>) -> Self {
        let mut a = Self::new(range);
        let screen = Screen::new(range);
        a.stats.plausible_bound = Some(screen.bound());
        a.screen = Some(screen);
        a
    }

    /// Counts a flag of the screen.
    fn flagged(stats: &mut SignalStats, first: &mut i64, t: i64, f: Flag) {
        match f {
            Flag::Beyond => stats.beyond_bound += 1,
            Flag::Spike => stats.spikes += 1,
        }
        *first = (*first).min(t);
    }

    fn is_gap(d: i64, nominal: i64) -> bool {
        d as f64 > GAP_FACTOR * nominal as f64
    }

    fn settle(&mut self) {
        if self.intervals.is_empty() {
            return;
        }
        let mid = self.intervals.len() / 2;
        let n = *self.intervals.select_nth_unstable(mid).1;
        self.stats.time_gaps += self
            .intervals
            .iter()
            .filter(|&&d| Self::is_gap(d, n))
            .count() as u64;
        self.nominal_ns = Some(n);
        self.intervals = Vec::new();
    }

    /// A time without a value (a message counted, no value looked at).
    pub(crate) fn push_time(&mut self, t_ns: i64) {
        let s = &mut self.stats;
        s.samples += 1;
        if let Some(p) = self.prev_ns {
            let d = t_ns.saturating_sub(p);
            if d <= 0 {
                s.out_of_order += 1;
            } else {
                self.longest_interval_ns = self.longest_interval_ns.max(d);
                match self.nominal_ns {
                    Some(n) => s.time_gaps += u64::from(Self::is_gap(d, n)),
                    None => {
                        self.intervals.push(d);
                        if self.intervals.len() == NOMINAL_INTERVALS {
                            self.settle();
                        }
                    }
                }
            }
        }
        self.prev_ns = Some(t_ns);
        self.first_ns = self.first_ns.min(t_ns);
        self.last_ns = self.last_ns.max(t_ns);
    }

    fn close_run(&mut self) {
        if self.run_equal >= 3 && self.prev_v.abs() == self.extreme {
            self.stats.flat_at_extreme += self.run_equal;
        }
    }

    /// A sample; `NaN` (or another non-finite value) is an empty one.
    pub(crate) fn push(&mut self, t_ns: i64, v: f64) {
        self.push_time(t_ns);
        if let Some(screen) = &mut self.screen {
            let (stats, first) = (&mut self.stats, &mut self.first_bad_ns);
            screen.push(t_ns, v, &mut |t, _, f| Self::flagged(stats, first, t, f));
        }
        let s = &mut self.stats;
        if !v.is_finite() {
            s.empty += 1;
            self.run_empty += 1;
            s.longest_empty = s.longest_empty.max(self.run_empty);
            self.close_run();
            self.prev_v = f64::NAN;
            self.run_equal = 0;
            return;
        }
        self.run_empty = 0;
        s.min = s.min.min(v);
        s.max = s.max.max(v);
        if s.range.is_some_and(|r| v.abs() >= CLIP_FRACTION * r) {
            s.at_range += 1;
        }
        if v == self.prev_v {
            self.run_equal += 1;
        } else {
            self.close_run();
            if v.abs() > self.extreme {
                self.extreme = v.abs();
                self.stats.flat_at_extreme = 0;
            }
            self.prev_v = v;
            self.run_equal = 1;
        }
    }

    /// The figures, times relative to `origin_ns`.
    pub(crate) fn finish(mut self, origin_ns: i64) -> SignalStats {
        self.close_run();
        if let Some(screen) = self.screen.take() {
            let (stats, first) = (&mut self.stats, &mut self.first_bad_ns);
            screen.finish(&mut |t, _, f| Self::flagged(stats, first, t, f));
        }
        if self.first_bad_ns != i64::MAX {
            self.stats.first_implausible_s =
                (self.first_bad_ns as i128 - origin_ns as i128) as f64 / 1e9;
        }
        if self.nominal_ns.is_none() {
            self.settle();
        }
        let mut s = self.stats;
        if s.min == s.max {
            s.flat_at_extreme = 0;
        }
        if s.samples > 0 {
            s.first_s = (self.first_ns as i128 - origin_ns as i128) as f64 / 1e9;
            s.last_s = (self.last_ns as i128 - origin_ns as i128) as f64 / 1e9;
        }
        if let Some(n) = self.nominal_ns {
            s.interval_s = n as f64 / 1e9;
        }
        s.longest_interval_s = self.longest_interval_ns as f64 / 1e9;
        s
    }

    pub(crate) fn first_ns(&self) -> i64 {
        self.first_ns
    }
}

/// What a recording holds, read with a layout ([`survey`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Survey {
    /// The file.
    pub origin: String,
    /// CSV or MCAP.
    pub source: SourceKind,
    /// Unix time of `t = 0`, s (MCAP).
    pub start_unix_s: Option<f64>,
    /// The layout's signals, in layout order.
    pub signals: Vec<SignalStats>,
    /// Columns or topics the layout does not use.
    pub unmapped: Vec<String>,
    /// File metadata (MCAP metadata records).
    pub metadata: Vec<(String, String)>,
    /// The file stops before its end: the figures are of what was complete.
    pub truncated: Option<Truncation>,
}

impl Survey {
    /// First and last sample time over all signals, s.
    pub fn span_s(&self) -> (f64, f64) {
        self.signals
            .iter()
            .filter(|s| s.samples > 0)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
                (a.min(s.first_s), b.max(s.last_s))
            })
    }
}

/// One pass over the file with `layout`: per-signal figures, memory O(signals). Fails as
/// [`crate::open`] would on a layout that does not fit (a missing column, a bad number).
pub fn survey(path: impl AsRef<Path>, layout: &Layout) -> Result<Survey, Error> {
    let path = path.as_ref();
    let origin = path.display().to_string();
    let accels = layout
        .accelerometers
        .iter()
        .map(|a| 1 + usize::from(a.longitudinal.is_some()))
        .sum::<usize>();
    let mut accs: Vec<Acc> = layout
        .signal_ranges()
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            if i < accels {
                Acc::accelerometer(r)
            } else {
                Acc::new(r)
            }
        })
        .collect();
    let named: Vec<(String, String, String)>;
    let mut torn_mcap = None;
    let mut truncated = None;
    let (unmapped, metadata, is_unix) = match layout.source {
        SourceKind::Csv => {
            let plan = CsvReader::open(path)?.stream(layout, None, |t, row| {
                for (a, v) in accs.iter_mut().zip(row) {
                    a.push(t, *v);
                }
            })?;
            named = plan
                .cols
                .iter()
                .map(|c| {
                    (
                        c.canonical.clone(),
                        format!("column `{}`", c.name),
                        c.unit.to_string(),
                    )
                })
                .collect();
            truncated = plan.truncation();
            (plan.unmapped, Vec::new(), false)
        }
        SourceKind::Mcap => {
            let plan = McapReader::open(path)?.stream(layout, |i, t, v| {
                if let Some(a) = accs.get_mut(i) {
                    a.push(t, v);
                }
            })?;
            named = plan
                .signals
                .iter()
                .map(|s| (s.canonical.clone(), s.source.clone(), s.unit.to_string()))
                .collect();
            torn_mcap = plan.torn;
            (plan.unmapped, plan.metadata, true)
        }
    };
    let origin_ns = if is_unix {
        accs.iter().map(Acc::first_ns).min().unwrap_or(0)
    } else {
        0
    };
    if let Some(t) = torn_mcap {
        let last = accs
            .iter()
            .map(|a| a.last_ns)
            .max()
            .filter(|&t| t != i64::MIN);
        truncated = Some(t.note(origin_ns, last));
    }
    let signals = accs
        .into_iter()
        .zip(named)
        .map(|(a, (name, source, unit))| {
            let mut s = a.finish(origin_ns);
            (s.name, s.source, s.unit) = (name, source, unit);
            s
        })
        .collect();
    Ok(Survey {
        origin,
        source: layout.source,
        start_unix_s: (is_unix && origin_ns != i64::MAX).then_some(origin_ns as f64 * 1e-9),
        signals,
        unmapped,
        metadata,
        truncated,
    })
}

mod raw;
pub use raw::{
    guess_csv_shape, survey_csv, survey_mcap, CsvShape, CsvSurvey, McapSurvey, TopicStats,
};

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(values: &[f64], range: Option<f64>) -> SignalStats {
        let mut a = Acc::new(range);
        for (i, v) in values.iter().enumerate() {
            a.push(i as i64 * 1000, *v);
        }
        a.finish(0)
    }

    #[test]
    fn sniff_kind_reads_the_mcap_magic_before_the_extension() {
        let dir = std::env::temp_dir().join(format!("field-io-sniff-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let write = |name: &str, bytes: &[u8]| {
            let p = dir.join(name);
            std::fs::write(&p, bytes).unwrap();
            p
        };
        // The magic wins over a misleading extension, both ways.
        let mcap_as_csv = write("log.csv", b"\x89MCAP0\r\n rest of the file");
        assert_eq!(sniff_kind(&mcap_as_csv).unwrap(), SourceKind::Mcap);
        // No magic: the extension decides (any case), else CSV; short and empty files too.
        assert_eq!(
            sniff_kind(write("a.MCAP", b"t,x\n")).unwrap(),
            SourceKind::Mcap
        );
        assert_eq!(
            sniff_kind(write("a.csv", b"t,x\n0,1\n")).unwrap(),
            SourceKind::Csv
        );
        assert_eq!(sniff_kind(write("a.txt", b"")).unwrap(), SourceKind::Csv);
        assert_eq!(
            sniff_kind(write("b.txt", b"\x89MC")).unwrap(),
            SourceKind::Csv
        );
        // A file that is not there is the I/O error.
        let missing = sniff_kind(dir.join("missing.csv")).unwrap_err();
        assert_eq!(missing.kind(), std::io::ErrorKind::NotFound);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn empty_runs_flat_runs_and_range_are_counted() {
        let s = stats(&[1.0, f64::NAN, f64::NAN, 2.0, f64::NAN, 3.0], None);
        assert_eq!((s.empty, s.longest_empty), (3, 2));
        assert_eq!((s.min, s.max), (1.0, 3.0));
        let s = stats(&[0.0, 5.0, 5.0, 5.0, 1.0, -5.0, 2.0], Some(5.01));
        assert_eq!(s.flat_at_extreme, 3);
        assert_eq!(s.at_range, 4, "within 0.5 % of ±5.01");
        // A larger extreme later resets the count: only runs at the final extreme count.
        let s = stats(&[5.0, 5.0, 5.0, 7.0, 1.0], None);
        assert_eq!(s.flat_at_extreme, 0);
        assert_eq!(stats(&[9.81; 10], None).flat_at_extreme, 0, "a constant");
        assert_eq!(stats(&[1.0, 2.0, 1.0], None).at_range, 0, "no range given");
    }

    #[test]
    fn nominal_interval_and_time_gaps() {
        let mut a = Acc::new(None);
        let mut t = 0i64;
        for i in 0..5000 {
            t += if i == 3000 { 10_000 } else { 1_000 };
            a.push(t, 0.0);
        }
        let s = a.finish(0);
        assert_eq!(s.interval_s, 1e-6);
        assert_eq!(s.time_gaps, 1);
        assert_eq!(s.longest_interval_s, 1e-5);
        assert_eq!(s.samples, 5000);
    }

    fn lines(text: &str) -> Vec<String> {
        text.lines().map(str::to_string).collect()
    }

    #[test]
    fn csv_shape_is_guessed_from_the_first_lines() {
        let s = guess_csv_shape(&lines(
            "Messung 12;;\nZeit;BP_Z;LC\ns;g;kN\n0,000;1,5;2,0\n0,001;1,6;\n",
        ))
        .unwrap();
        assert_eq!(s.delimiter, b';');
        assert!(s.decimal_comma);
        assert_eq!(
            (s.header_row, s.units_row, s.first_data_row),
            (Some(2), Some(3), 4)
        );
        assert_eq!(s.columns, ["Zeit", "BP_Z", "LC"]);
        assert_eq!(s.time_column, Some(0));
        let s = guess_csv_shape(&lines("t_ms,a,b\n0,1.5,2\n1,1.6,3\n")).unwrap();
        assert_eq!(s.delimiter, b',');
        assert!(!s.decimal_comma);
        assert_eq!((s.header_row, s.units_row), (Some(1), None));
        assert_eq!(s.time_factor_s, 1e-3);
        let s = guess_csv_shape(&lines("1\t2\n3\t4\n")).unwrap();
        assert_eq!(
            (s.delimiter, s.header_row, s.time_column),
            (b'\t', None, None)
        );
        assert!(guess_csv_shape(&lines("a;b\nc;d\n")).is_none());
    }
}
