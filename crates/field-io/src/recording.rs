//! A [`Recording`]: the layout's signals in SI units on one uniform time axis.
//!
//! Readers ([`Reader`]) return each signal on its own time axis ([`RawRecording`]): CSV columns
//! share the rows' times, MCAP topics have their own rates (the sample load cell logs at 1000 Hz,
//! the accelerometers at 3200 Hz). [`Recording::assemble`] puts them on one axis:
//!
//! - the reference is the fastest signal (smallest median sample interval; the first such in
//!   layout order); the common axis is uniform with that interval and starts at the reference's
//!   first sample at or after the latest start of all signals, and ends at or before the earliest
//!   end, so every signal covers it;
//! - every other signal is **linearly interpolated** onto it (exact where the times coincide, as
//!   for IMUs stamped on one clock). Linear interpolation of a 1000 Hz load cell at 3200 Hz is a
//!   low-pass of its own: it attenuates 50 Hz by less than 0.1 % and shifts nothing;
//! - a sample whose neighbours are more than 2.5 of that signal's median intervals apart, or
//!   either of which is `NaN`, becomes `NaN` (a gap), never a bridge.
//!
//! Canonical channel names in [`Recording::series`]: `"<accelerometer>.up"` and
//! `"<accelerometer>.fwd"` (specific force along rig z up and x forward, m/s², gravity included:
//! +9.81 at rest), `"prox.<sensor>"` (V) and `"load_cell"` (N, compression positive).

use std::sync::Arc;

use compactor_core::TimeSeries;

use crate::layout::Layout;
pub use crate::truncation::{Truncation, TruncationKind};
use crate::Error;

/// One signal as read, in SI units, on its own time axis.
#[derive(Debug, Clone, PartialEq)]
pub struct RawChannel {
    /// Canonical name (see the module docs).
    pub name: String,
    /// SI unit symbol.
    pub unit: String,
    /// Where it came from, e.g. `column "BP_VL_Z"`.
    pub source: String,
    /// Sample times, ns from [`RawRecording::start_ns`], strictly increasing. Shared: the
    /// columns of a CSV export hold one axis, not one copy each.
    pub time_ns: Arc<[i64]>,
    /// Values; `NaN` marks a gap.
    pub values: Vec<f64>,
}

/// What a [`Reader`] returns: every signal the layout names, each on its own axis.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RawRecording {
    /// Time origin, ns (Unix time for MCAP; 0 for CSV, whose times are relative).
    pub start_ns: i64,
    /// True when `start_ns` is a Unix time.
    pub start_is_unix: bool,
    /// The signals, in layout order.
    pub channels: Vec<RawChannel>,
    /// Columns or topics in the file that the layout does not use.
    pub unmapped: Vec<String>,
    /// Key/value metadata from the file (MCAP metadata records).
    pub metadata: Vec<(String, String)>,
    /// The file stops before its end (a logger that lost power): what was read is everything
    /// up to the last complete record (MCAP) or row (CSV); `None` for a complete file.
    pub truncated: Option<Truncation>,
}

/// The seam between file formats and processing: anything that yields the layout's signals.
pub trait Reader {
    /// Reads every signal the layout names, converted to SI with the layout's scale and sign.
    fn read(&mut self, layout: &Layout) -> Result<RawRecording, Error>;

    /// Reads only what `opts` asks for. The default reads everything and then drops the samples
    /// outside the window; [`crate::csv::CsvReader`] and [`crate::mcap::McapReader`] never hold
    /// them (memory bounded by the window, not by the file).
    fn read_with(&mut self, layout: &Layout, opts: &ReadOptions) -> Result<RawRecording, Error> {
        let mut raw = self.read(layout)?;
        if let Some(keep) = opts.kept_ns(raw.start_ns, raw.start_is_unix) {
            for c in raw.channels.iter_mut() {
                let lo = c.time_ns.partition_point(|&t| t < keep.0);
                let hi = c.time_ns.partition_point(|&t| t <= keep.1);
                c.time_ns = c.time_ns[lo..hi].into();
                c.values = c.values[lo..hi].to_vec();
            }
        }
        Ok(raw)
    }
}

/// Padding added on each side of a read window by default, s: room for the zero-phase filters
/// (the orbits' high-pass at a quarter of the exciter frequency settles within a few tenths of a
/// second), for the ring-offset calibration and the accelerometer offsets, which are estimated
/// over what was read (1 s is 35 to 60 exciter periods), and for a pulse before the window so the
/// exciter angle is known from its first sample.
pub const DEFAULT_PAD_S: f64 = 1.0;

/// What part of a recording a [`Reader`] keeps: the memory a read needs is bounded by the window
/// asked for, not by the file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReadOptions {
    /// Keep only samples with `from - pad_s <= t <= to + pad_s`, in s on the recording's time
    /// axis: as in the file for CSV, from the earliest sample of the layout's signals for MCAP
    /// (the axis of [`Recording::series`] either way). `None` (the default) keeps everything.
    pub window_s: Option<(f64, f64)>,
    /// Padding on each side of the window, s, >= 0; default [`DEFAULT_PAD_S`].
    pub pad_s: f64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            window_s: None,
            pad_s: DEFAULT_PAD_S,
        }
    }
}

impl ReadOptions {
    /// The window `from_s..to_s` with the default padding.
    pub fn window(from_s: f64, to_s: f64) -> Self {
        Self {
            window_s: Some((from_s, to_s)),
            pad_s: DEFAULT_PAD_S,
        }
    }

    /// The kept span in s, padding included (`None`: everything).
    pub fn kept_s(&self) -> Option<(f64, f64)> {
        let pad = if self.pad_s.is_finite() {
            self.pad_s.max(0.0)
        } else {
            0.0
        };
        self.window_s.map(|(a, b)| (a - pad, b + pad))
    }

    /// The kept span as ns in a raw recording's time frame: relative to `start_ns` for Unix
    /// times (MCAP, whose axis starts at the earliest sample), absolute for CSV.
    pub(crate) fn kept_ns(&self, start_ns: i64, start_is_unix: bool) -> Option<(i64, i64)> {
        self.kept_s().map(|(a, b)| {
            let shift = if start_is_unix { 0 } else { start_ns };
            (
                ns_of(a).saturating_sub(shift),
                ns_of(b).saturating_sub(shift),
            )
        })
    }
}

/// With a window: every signal must have 2 samples in it, else an error that gives the span the
/// reader saw (`seen_ns`, in the raw frame: the whole recording for MCAP, up to where the read
/// stopped for CSV).
pub(crate) fn check_window(
    raw: &RawRecording,
    opts: &ReadOptions,
    seen_ns: Option<(i64, i64)>,
    file: &str,
) -> Result<(), Error> {
    let (Some((a, b)), Some((lo, hi))) = (opts.window_s, opts.kept_s()) else {
        return Ok(());
    };
    let Some(c) = raw.channels.iter().find(|c| c.time_ns.len() < 2) else {
        return Ok(());
    };
    let shift = if raw.start_is_unix { 0 } else { raw.start_ns };
    let span = match seen_ns {
        Some((f, l)) => format!(
            "the recording spans t = {} .. {} s",
            (f + shift) as f64 * 1e-9,
            (l + shift) as f64 * 1e-9
        ),
        None => "the recording has no data rows".to_string(),
    };
    Err(Error::NoData {
        origin: file.to_string(),
        why: format!(
            "{}: {} samples in the window {a}..{b} s (read as {lo}..{hi} s with the padding); {span}",
            c.source,
            c.time_ns.len()
        ),
    })
}

/// Seconds to ns, saturating (NaN to 0).
pub(crate) fn ns_of(t_s: f64) -> i64 {
    (t_s * 1e9).round() as i64
}

/// Facts about one signal of a recording, for `inspect`.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelInfo {
    /// Canonical name.
    pub name: String,
    /// Where it came from.
    pub source: String,
    /// Samples as read.
    pub samples: usize,
    /// Median sample rate as read, Hz.
    pub rate_hz: f64,
    /// `NaN` samples as read (gaps).
    pub gaps: usize,
}

/// A signal with samples at its sensor's range ([`Recording::clipping`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Clipped {
    /// Canonical name.
    pub name: String,
    /// Where it came from, e.g. ``column `BP_VL_Z` ``.
    pub source: String,
    /// Samples (on the common axis) within 0.5 % of the range.
    pub samples: usize,
    /// The range, in the signal's SI unit (m/s²).
    pub range_si: f64,
}

/// An accelerometer signal with implausible samples ([`Recording::implausible`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Implausible {
    /// Canonical name.
    pub name: String,
    /// Where it came from, e.g. ``column `BP_VL_Z` ``.
    pub source: String,
    /// Samples beyond [`Self::bound_si`].
    pub beyond: usize,
    /// Single-sample spikes (within the bound).
    pub spikes: usize,
    /// Time of the first flagged sample, s.
    pub first_t_s: f64,
    /// The largest |value| flagged, m/s².
    pub largest_si: f64,
    /// The bound on |value|, m/s².
    pub bound_si: f64,
    /// True when the bound comes from the layout's `range_g`, false for the plate bound.
    pub from_range: bool,
}

/// A stretch where a signal has no samples: an interval over 2.5 of its median intervals
/// ([`Recording::time_gaps`]). On the common axis the signal is `NaN` there, never bridged.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeGap {
    /// The last sample before the gap, s (the recording's time axis).
    pub from_s: f64,
    /// The first sample after it, s.
    pub to_s: f64,
    /// Samples missing at the signal's median interval.
    pub missing: usize,
    /// The signals with this gap (their `source`, e.g. ``column `BP_VL_Z` ``), in layout order.
    pub sources: Vec<String>,
    /// True when every signal of the layout has it (a CSV's time column: all of them).
    pub all_signals: bool,
}

/// Intervals over this many median intervals of a signal are gaps (as in the resampling).
pub const GAP_FACTOR: f64 = 2.5;

/// A recording on one uniform time axis, ready for processing.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The file it was read from.
    pub origin: String,
    /// The layout it was read with.
    pub layout: Layout,
    /// The signals (canonical names, SI units); time in s from `start_unix_s` (MCAP: the earliest
    /// sample of any signal, so the axis starts a little after 0 where the signals start at
    /// different times) or as in the file (CSV).
    pub series: TimeSeries,
    /// Unix time of `t = 0`, s, when the file has one.
    pub start_unix_s: Option<f64>,
    /// Per-signal facts as read, before resampling.
    pub channels: Vec<ChannelInfo>,
    /// Columns or topics not used by the layout.
    pub unmapped: Vec<String>,
    /// File metadata.
    pub metadata: Vec<(String, String)>,
    /// The sample interval of [`Self::series`], s.
    pub dt_s: f64,
    /// The file stops before its end: [`Self::series`] holds what was complete.
    pub truncated: Option<Truncation>,
    /// Gaps in the signals' times within [`Self::series`]'s span, in time order; one entry for
    /// a gap that several signals share (a CSV's time column: all of them).
    pub time_gaps: Vec<TimeGap>,
}

/// Median of positive differences, ns; `None` for fewer than 2 samples.
fn median_step_ns(t: &[i64]) -> Option<i64> {
    if t.len() < 2 {
        return None;
    }
    let mut d: Vec<i64> = t.windows(2).map(|w| w[1].saturating_sub(w[0])).collect();
    let mid = d.len() / 2;
    let (_, m, _) = d.select_nth_unstable(mid);
    Some(*m)
}

/// The intervals over [`GAP_FACTOR`] median intervals of each signal that overlap the common
/// axis `axis_ns` (raw frame), merged across the signals that share them.
fn time_gaps(raw: &RawRecording, steps: &[i64], axis_ns: (i64, i64)) -> Vec<TimeGap> {
    let shift = if raw.start_is_unix { 0 } else { raw.start_ns };
    let s = |t: i64| (t as i128 + shift as i128) as f64 * 1e-9;
    let mut gaps: Vec<(i64, i64, usize, Vec<String>)> = Vec::new();
    for (c, &step) in raw.channels.iter().zip(steps) {
        for w in c.time_ns.windows(2) {
            let d = w[1].saturating_sub(w[0]);
            if (d as f64) <= GAP_FACTOR * step as f64 || w[1] <= axis_ns.0 || w[0] >= axis_ns.1 {
                continue;
            }
            match gaps.iter_mut().find(|g| g.0 == w[0] && g.1 == w[1]) {
                Some(g) => g.3.push(c.source.clone()),
                None => gaps.push((
                    w[0],
                    w[1],
                    ((d + step / 2) / step.max(1)).saturating_sub(1) as usize,
                    vec![c.source.clone()],
                )),
            }
        }
    }
    gaps.sort_by_key(|g| (g.0, g.1));
    gaps.into_iter()
        .map(|(a, b, missing, sources)| TimeGap {
            from_s: s(a),
            to_s: s(b),
            missing,
            all_signals: sources.len() == raw.channels.len(),
            sources,
        })
        .collect()
}

/// Linear interpolation of `(t, v)` at the sorted times `grid`; `NaN` across gaps wider than
/// `max_gap` and outside the data.
pub(crate) fn interpolate_onto(t: &[f64], v: &[f64], grid: &[f64], max_gap: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(grid.len());
    let mut i = 0usize;
    for &g in grid {
        while i + 1 < t.len() && t[i + 1] < g {
            i += 1;
        }
        let val = if t.is_empty() {
            f64::NAN
        } else if i + 1 >= t.len() {
            if (g - t[i]).abs() <= 1e-12 * g.abs().max(1.0) {
                v[i]
            } else {
                f64::NAN
            }
        } else if g < t[i] {
            if (t[i] - g) <= 1e-12 * g.abs().max(1.0) {
                v[i]
            } else {
                f64::NAN
            }
        } else {
            let (t0, t1) = (t[i], t[i + 1]);
            if t1 - t0 > max_gap {
                f64::NAN
            } else {
                let w = (g - t0) / (t1 - t0);
                if w <= 0.0 {
                    v[i]
                } else if w >= 1.0 {
                    v[i + 1]
                } else {
                    v[i] + w * (v[i + 1] - v[i])
                }
            }
        };
        out.push(val);
    }
    out
}

impl Recording {
    /// Puts a reader's signals on one uniform axis (see the module docs for the method).
    pub fn assemble(raw: RawRecording, layout: &Layout, origin: &str) -> Result<Recording, Error> {
        let no_data = |why: String| Error::NoData {
            origin: origin.to_string(),
            why,
        };
        let mut infos = Vec::new();
        let mut steps = Vec::new();
        for c in &raw.channels {
            let step = median_step_ns(&c.time_ns)
                .filter(|&s| s > 0)
                .ok_or_else(|| {
                    no_data(format!(
                        "{} has {} samples (expected at least 2)",
                        c.source,
                        c.time_ns.len()
                    ))
                })?;
            steps.push(step);
            infos.push(ChannelInfo {
                name: c.name.clone(),
                source: c.source.clone(),
                samples: c.values.len(),
                rate_hz: 1e9 / step as f64,
                gaps: c.values.iter().filter(|v| v.is_nan()).count(),
            });
        }
        let Some((ref_idx, &ref_step)) = steps.iter().enumerate().min_by_key(|(_, s)| **s) else {
            return Err(no_data("the layout names no signal".to_string()));
        };
        let latest_start = raw.channels.iter().map(|c| c.time_ns[0]).max().unwrap_or(0);
        let earliest_end = raw
            .channels
            .iter()
            .map(|c| *c.time_ns.last().unwrap_or(&0))
            .min()
            .unwrap_or(0);
        let rt = &raw.channels[ref_idx].time_ns;
        let first = rt.partition_point(|&t| t < latest_start);
        let t0_ns = *rt
            .get(first)
            .ok_or_else(|| no_data("the signals do not overlap in time".to_string()))?;
        if earliest_end <= t0_ns {
            return Err(no_data("the signals do not overlap in time".to_string()));
        }
        let span = earliest_end
            .checked_sub(t0_ns)
            .ok_or_else(|| no_data("the signals span more than 292 years".to_string()))?;
        let n = (span / ref_step) as usize + 1;
        // A reference with gaps longer than the recording itself (a corrupt time column) would
        // ask for an axis far longer than the samples read: refuse it instead of allocating it.
        let most = raw
            .channels
            .iter()
            .map(|c| c.time_ns.len())
            .max()
            .unwrap_or(0);
        if n > 4 * most + 1024 {
            return Err(no_data(format!(
                "the common time axis would need {n} samples at the {} interval of {ref_step} ns, for at most {most} samples read: the times jump (check the time column or stamps)",
                raw.channels[ref_idx].source
            )));
        }
        let dt_s = ref_step as f64 * 1e-9;
        // Is the reference uniform already? Then its own times are the axis.
        let rt = Arc::clone(&raw.channels[ref_idx].time_ns);
        let uniform = rt.len() >= first + n
            && rt[first..first + n]
                .iter()
                .enumerate()
                .all(|(k, &t)| t.checked_sub(t0_ns) == Some(k as i64 * ref_step));
        let rel = |t: i64| (t as i128 - t0_ns as i128) as f64 * 1e-9;
        // MCAP: t = 0 at the earliest sample of any signal (raw.start_ns), so that a windowed
        // read (which sees the same earliest sample) gives the same times as a full one.
        let offset_s = if raw.start_is_unix {
            t0_ns as f64 * 1e-9
        } else {
            t0_ns as f64 * 1e-9 + raw.start_ns as f64 * 1e-9
        };
        let time_s: Vec<f64> = (0..n).map(|k| k as f64 * dt_s + offset_s).collect();
        let mut series = TimeSeries::new(time_s).map_err(|e| no_data(e.to_string()))?;
        let time_gaps = time_gaps(&raw, &steps, (t0_ns, earliest_end));
        let RawRecording {
            start_ns,
            start_is_unix,
            channels,
            unmapped,
            metadata,
            truncated,
        } = raw;
        // The axis relative to its first sample, for the signals that are interpolated.
        let mut grid: Option<Vec<f64>> = None;
        // Each signal is moved (or cut) onto the axis where it is sampled on it, else
        // interpolated, and its raw samples are freed before the next: memory for the series
        // and one raw signal more, not two copies of every signal.
        for (c, &step) in channels.into_iter().zip(&steps) {
            let RawChannel {
                name,
                unit,
                time_ns,
                mut values,
                ..
            } = c;
            let on_axis = uniform
                && time_ns.len() >= first + n
                && (Arc::ptr_eq(&time_ns, &rt)
                    || time_ns[first..first + n] == rt[first..first + n]);
            let values = if on_axis {
                values.truncate(first + n);
                values.drain(..first);
                values
            } else {
                let t: Vec<f64> = time_ns.iter().map(|&t| rel(t)).collect();
                let grid = grid.get_or_insert_with(|| (0..n).map(|k| k as f64 * dt_s).collect());
                interpolate_onto(&t, &values, grid, 2.5 * step as f64 * 1e-9)
            };
            series
                .add_channel(name, unit, values)
                .map_err(|e| no_data(e.to_string()))?;
        }
        Ok(Recording {
            origin: origin.to_string(),
            layout: layout.clone(),
            series,
            start_unix_s: start_is_unix.then_some(start_ns as f64 * 1e-9),
            channels: infos,
            unmapped,
            metadata,
            dt_s,
            truncated,
            time_gaps,
        })
    }

    /// Signals with samples at their sensor's range (within 0.5 %, [`crate::layout::CLIP_FRACTION`]),
    /// for the sensors whose range the layout gives (`range_g`); empty when none is clipped.
    pub fn clipping(&self) -> Vec<Clipped> {
        let mut names = Vec::new();
        for a in &self.layout.accelerometers {
            names.push(up_name(&a.name));
            if a.longitudinal.is_some() {
                names.push(fwd_name(&a.name));
            }
        }
        let mut out = Vec::new();
        for (name, range) in names.into_iter().zip(self.layout.signal_ranges()) {
            let (Some(range_si), Some(values)) = (range, self.series.values(&name)) else {
                continue;
            };
            let samples = values
                .iter()
                .filter(|v| v.abs() >= crate::layout::CLIP_FRACTION * range_si)
                .count();
            if samples > 0 {
                let source = self
                    .channels
                    .iter()
                    .find(|c| c.name == name)
                    .map_or_else(String::new, |c| c.source.clone());
                out.push(Clipped {
                    name,
                    source,
                    samples,
                    range_si,
                });
            }
        }
        out
    }

    /// The accelerometer signals with their sensor range (SI, `None` without `range_g`).
    pub(crate) fn accel_ranges(&self) -> Vec<(String, Option<f64>)> {
        let mut names = Vec::new();
        for a in &self.layout.accelerometers {
            names.push(up_name(&a.name));
            if a.longitudinal.is_some() {
                names.push(fwd_name(&a.name));
            }
        }
        names.into_iter().zip(self.layout.signal_ranges()).collect()
    }

    /// Accelerometer signals with implausible samples ([`crate::plausible`]: beyond the
    /// sensor's range or a plate's 500 g, single-sample spikes); empty when there is none.
    /// [`Recording::forces`] and [`Recording::orbits`] leave these samples out (as gaps).
    pub fn implausible(&self) -> Vec<Implausible> {
        let t = self.series.time_s();
        let mut out = Vec::new();
        for (name, range) in self.accel_ranges() {
            let Some(values) = self.series.values(&name) else {
                continue;
            };
            let flags = crate::plausible::screen(values, range);
            let Some(&(first, _)) = flags.first() else {
                continue;
            };
            let count = |f| flags.iter().filter(|x| x.1 == f).count();
            let source = self
                .channels
                .iter()
                .find(|c| c.name == name)
                .map_or_else(String::new, |c| c.source.clone());
            out.push(Implausible {
                beyond: count(crate::plausible::Flag::Beyond),
                spikes: count(crate::plausible::Flag::Spike),
                first_t_s: t[first],
                largest_si: flags
                    .iter()
                    .map(|&(i, _)| values[i].abs())
                    .fold(0.0, f64::max),
                bound_si: crate::plausible::bound_si(range),
                from_range: range.is_some(),
                name,
                source,
            });
        }
        out
    }

    /// The samples of an accelerometer signal left out of the processing: implausible ones and
    /// those clipped at the sensor's range (`range_g`). `None` when there is none.
    pub(crate) fn excluded(&self, name: &str) -> Option<Vec<bool>> {
        let (_, range) = self.accel_ranges().into_iter().find(|(n, _)| n == name)?;
        let values = self.series.values(name)?;
        let mut mask: Vec<bool> = match range {
            Some(r) => values
                .iter()
                .map(|v| v.abs() >= crate::layout::CLIP_FRACTION * r)
                .collect(),
            None => vec![false; values.len()],
        };
        for (i, _) in crate::plausible::screen(values, range) {
            mask[i] = true;
        }
        mask.contains(&true).then_some(mask)
    }

    /// The values of a canonical channel, or an error naming it.
    pub(crate) fn signal(&self, name: &str) -> Result<&[f64], Error> {
        self.series.values(name).ok_or_else(|| Error::NoData {
            origin: self.origin.clone(),
            why: format!("no signal `{name}` in the recording"),
        })
    }
}

/// Canonical name of an accelerometer's upward signal.
pub fn up_name(sensor: &str) -> String {
    format!("{sensor}.up")
}

/// Canonical name of an accelerometer's forward signal.
pub fn fwd_name(sensor: &str) -> String {
    format!("{sensor}.fwd")
}

/// Canonical name of a proximity sensor's signal.
pub fn prox_name(sensor: &str) -> String {
    format!("prox.{sensor}")
}

/// Canonical name of the load cell's signal.
pub const LOAD_CELL: &str = "load_cell";

#[cfg(test)]
mod tests {
    use super::*;

    /// Gaps in the time axis are the recording's (so every command reports them, not only
    /// `inspect`): once for the signals sharing one, and only where it overlaps the axis.
    #[test]
    fn time_gaps_are_found_once_for_signals_sharing_them_and_only_over_the_axis() {
        let ms = 1_000_000i64;
        let shared: Vec<i64> = (0..10)
            .chain(50..60)
            .chain(200..203)
            .map(|k| k * ms)
            .collect();
        let own: Vec<i64> = (0..=60).chain(70..203).map(|k| k * ms).collect();
        let ch = |name: &str, t: &[i64]| RawChannel {
            name: name.into(),
            unit: "m/s^2".into(),
            source: format!("column `{name}`"),
            time_ns: t.into(),
            values: vec![0.0; t.len()],
        };
        let raw = RawRecording {
            start_ns: 5_000 * ms,
            channels: vec![ch("A", &shared), ch("B", &shared), ch("C", &own)],
            ..RawRecording::default()
        };
        let gaps = time_gaps(&raw, &[ms, ms, ms], (0, 100 * ms));
        assert_eq!(gaps.len(), 3, "{gaps:?}");
        assert!((gaps[0].from_s - 5.009).abs() < 1e-12 && (gaps[0].to_s - 5.05).abs() < 1e-12);
        assert_eq!(gaps[0].missing, 40);
        assert_eq!(gaps[0].sources, ["column `A`", "column `B`"]);
        assert!(!gaps[0].all_signals);
        // 59 -> 200 ms ends after the axis (0..100 ms) but overlaps it: it counts.
        assert_eq!(gaps[1].missing, 140);
        assert_eq!(gaps[2].sources, ["column `C`"]);
        assert_eq!(gaps[2].missing, 9);
        let gaps = time_gaps(&raw, &[ms, ms, ms], (0, 40 * ms));
        assert_eq!(gaps.len(), 1, "{gaps:?}");
    }

    #[test]
    fn interpolation_is_exact_on_lines_and_leaves_gaps() {
        let t = [0.0, 1.0, 2.0, 5.0, 6.0];
        let v = [0.0, 2.0, 4.0, 10.0, 12.0];
        let g = [0.5, 1.5, 3.0, 5.5, 6.5];
        let out = interpolate_onto(&t, &v, &g, 2.5);
        assert_eq!(out[0], 1.0);
        assert_eq!(out[1], 3.0);
        assert!(out[2].is_nan(), "bridged a 3 s gap");
        assert_eq!(out[3], 11.0);
        assert!(out[4].is_nan(), "extrapolated");
    }
}
