//! MCAP logs (ROS 2 logger): memory-mapped, read in one pass record by record, chunk by chunk
//! (zstd and lz4 chunks decompressed by the `zstd` and `lz4` crates, which build their C
//! libraries themselves; no system library needed). Channels and metadata come from the data
//! section; the summary is not needed (a truncated log without one reads up to its cut).
//!
//! Message types: ROS 2 `sensor_msgs/msg/Imu` and `std_msgs/msg/Float64` in CDR (see [`crate::cdr`]),
//! and JSON messages (with or without a jsonschema) whose fields are picked by a path such as
//! `volts[0]` or `a.b[2].c`. Each layout signal names a topic and a field; the sample time is the
//! Imu's `header.stamp`, the record's `log_time` (default for other types), its `publish_time`, or
//! a JSON field in seconds. Topics in the file that the layout does not use are listed in
//! [`RawRecording::unmapped`], not an error. Within a topic the samples are sorted by time (MCAP
//! does not promise order across chunks); two samples at one time are an error.
//!
//! With a window ([`ReadOptions`]) every message is still decoded (MCAP does not promise time
//! order, so the read cannot stop early), but only the samples inside the window are kept: the
//! memory is the mapped file (page cache, not heap) and the window's samples. The window is
//! relative to the earliest sample of the layout's signals, which is known only at the end; the
//! samples are dropped against the earliest seen so far, 1 s early, and in the rare file where an
//! earlier sample turns up later than that the file is read a second time with the true origin.
//!
//! Beside this reader: the record walk (`walk`: checked lengths, chunks, CRCs, where a damaged
//! or cut file stops), the message decoders (`decode`) and [`McapReadError`] (`error`).

// The error type carries file, topic, schema and field names by value; error paths are cold.
#![allow(clippy::result_large_err)]

use std::collections::BTreeMap;
use std::fs::File;
use std::path::Path;

use crate::layout::{ChannelSpec, Layout, McapTime};
use crate::recording::{
    fwd_name, prox_name, up_name, RawChannel, RawRecording, ReadOptions, Reader, LOAD_CELL,
};
use crate::units::Quantity;

mod error;
pub use error::McapReadError;

/// How a topic's messages are decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Imu,
    Float64,
    Json,
}

/// Reads an MCAP log from memory (a mapped file or a byte vector).
pub struct McapReader<B: AsRef<[u8]>> {
    pub(crate) bytes: B,
    pub(crate) file: String,
}

impl McapReader<memmap2::Mmap> {
    /// Maps a file. The file must not change while it is read.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, McapReadError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let io = |e: std::io::Error| McapReadError::Io {
            file: file.clone(),
            source: e.into(),
        };
        let f = File::open(path).map_err(io)?;
        // SAFETY: the mapping is read-only; a file changed by another process while mapped is
        // undefined behaviour, which is the documented precondition of this function.
        let bytes = unsafe { memmap2::Mmap::map(&f) }.map_err(io)?;
        Ok(Self { bytes, file })
    }
}

impl<B: AsRef<[u8]>> McapReader<B> {
    /// Reads from bytes in memory; `file` names them in errors.
    pub fn from_bytes(bytes: B, file: impl Into<String>) -> Self {
        Self {
            bytes,
            file: file.into(),
        }
    }
}

fn map_mcap_error(file: &str, e: ::mcap::McapError) -> McapReadError {
    use ::mcap::McapError as E;
    match e {
        E::UnexpectedEof | E::UnexpectedEoc => McapReadError::Truncated {
            file: file.to_string(),
            message: e.to_string(),
        },
        E::Parse(ref inner)
            if format!("{inner}").contains("end of file")
                || format!("{inner:?}").contains("UnexpectedEof") =>
        {
            McapReadError::Truncated {
                file: file.to_string(),
                message: e.to_string(),
            }
        }
        other => McapReadError::Format {
            file: file.to_string(),
            message: other.to_string(),
        },
    }
}

mod decode;
mod walk;
use decode::{classify, decode_message, set_kind};
pub(crate) use walk::{walk_messages, Channels, Msg, Torn};
pub use walk::{MAX_CHUNK_BYTES, MAX_RECORD_BYTES};

/// One signal to fill from a topic.
struct Target {
    canonical: String,
    unit: &'static str,
    field: String,
    time: McapTime,
    /// The layout gave `time` (else the message type's default applies).
    explicit_time: bool,
    factor: f64,
    /// Its index in layout order (the order of [`RawRecording::channels`]).
    index: usize,
}

struct Topic {
    name: String,
    kind: Kind,
    targets: Vec<Target>,
    count: usize,
}

impl<B: AsRef<[u8]>> Reader for McapReader<B> {
    fn read(&mut self, layout: &Layout) -> Result<RawRecording, crate::Error> {
        self.read_with(layout, &ReadOptions::default())
    }

    fn read_with(
        &mut self,
        layout: &Layout,
        opts: &ReadOptions,
    ) -> Result<RawRecording, crate::Error> {
        let (raw, last_ns) = self.read_mcap(layout, opts.kept_ns(0, true))?;
        let seen = (raw.start_ns != i64::MAX).then(|| (0, last_ns.saturating_sub(raw.start_ns)));
        crate::recording::check_window(&raw, opts, seen, &self.file)?;
        Ok(raw)
    }
}

/// One layout signal of an MCAP file, as [`McapReader::stream`] found it.
pub(crate) struct McapSignal {
    pub canonical: String,
    pub unit: &'static str,
    pub source: String,
    pub topic: String,
}

/// What a pass found besides the samples.
pub(crate) struct McapPlan {
    pub signals: Vec<McapSignal>,
    pub unmapped: Vec<String>,
    pub metadata: Vec<(String, String)>,
    /// Where the file stops before its footer (truncated).
    pub torn: Option<Torn>,
}

/// Samples dropped before the window are dropped this much earlier than the earliest sample seen
/// so far would ask, in case an earlier sample comes later in the file.
const WINDOW_SLACK_NS: i64 = 1_000_000_000;

impl<B: AsRef<[u8]>> McapReader<B> {
    /// Reads the layout's signals; `keep_ns` relative to the earliest sample.
    fn read_mcap(
        &self,
        layout: &Layout,
        keep_ns: Option<(i64, i64)>,
    ) -> Result<(RawRecording, i64), McapReadError> {
        let file = self.file.as_str();
        let mut samples: Vec<Vec<(i64, f64)>> = Vec::new();
        let mut start_ns = i64::MAX;
        let mut last_ns = i64::MIN;
        // The latest time dropped for being before the window (against the running origin).
        let mut dropped_low = i64::MIN;
        let plan = self.stream(layout, |i, t, v| {
            if samples.len() <= i {
                samples.resize(i + 1, Vec::new());
            }
            start_ns = start_ns.min(t);
            last_ns = last_ns.max(t);
            if let Some((lo, hi)) = keep_ns {
                // The final origin is at or before `start_ns`: beyond this bound is beyond its.
                if t > start_ns.saturating_add(hi) {
                    return;
                }
                if t < start_ns.saturating_add(lo).saturating_sub(WINDOW_SLACK_NS) {
                    dropped_low = dropped_low.max(t);
                    return;
                }
            }
            samples[i].push((t, v));
        })?;
        samples.resize(plan.signals.len(), Vec::new());
        if let Some((lo, hi)) = keep_ns {
            let (lo, hi) = (start_ns.saturating_add(lo), start_ns.saturating_add(hi));
            if dropped_low >= lo {
                // An earlier sample came late: read again against the now known origin.
                for s in samples.iter_mut() {
                    s.clear();
                }
                self.stream(layout, |i, t, v| {
                    if (lo..=hi).contains(&t) {
                        samples[i].push((t, v));
                    }
                })?;
            } else {
                for s in samples.iter_mut() {
                    s.retain(|&(t, _)| (lo..=hi).contains(&t));
                }
            }
        }

        // Sorted, checked, relative to the earliest sample.
        let mut channels = Vec::with_capacity(plan.signals.len());
        for (sig, mut sm) in plan.signals.into_iter().zip(samples) {
            sm.sort_by_key(|s| s.0);
            if let Some(w) = sm.windows(2).find(|w| w[0].0 == w[1].0) {
                return Err(McapReadError::DuplicateTime {
                    file: file.to_string(),
                    topic: sig.topic.clone(),
                    t_ns: w[0].0,
                });
            }
            let mut time_ns = Vec::with_capacity(sm.len());
            for s in &sm {
                time_ns.push(
                    s.0.checked_sub(start_ns)
                        .ok_or_else(|| McapReadError::Format {
                            file: file.to_string(),
                            message: format!(
                                "topic `{}`: sample times span more than 292 years",
                                sig.topic
                            ),
                        })?,
                );
            }
            channels.push(RawChannel {
                name: sig.canonical,
                unit: sig.unit.to_string(),
                source: sig.source,
                time_ns: time_ns.into(),
                values: sm.iter().map(|s| s.1).collect(),
            });
        }
        let raw = RawRecording {
            start_ns,
            start_is_unix: true,
            channels,
            unmapped: plan.unmapped,
            metadata: plan.metadata,
            truncated: plan
                .torn
                .map(|t| t.note(start_ns, (last_ns != i64::MIN).then_some(last_ns))),
        };
        Ok((raw, last_ns))
    }

    /// One pass over the file: `on_sample(signal, t_ns, value)` for every sample of the layout's
    /// signals (`signal` in layout order, the value in SI), in file order (not time order).
    pub(crate) fn stream(
        &self,
        layout: &Layout,
        mut on_sample: impl FnMut(usize, i64, f64),
    ) -> Result<McapPlan, McapReadError> {
        let data = self.bytes.as_ref();
        let file = self.file.as_str();
        // One pass over the file: channels, metadata and messages all come from the data
        // section (not from the summary: mcap's Summary::read can panic on corrupt input, see
        // `walk_messages`). Each topic's decoder is chosen at its first message.
        if !data.starts_with(::mcap::MAGIC) {
            if let Some(head) = text_head(data) {
                return Err(McapReadError::TextNotMcap {
                    file: file.to_string(),
                    layout: layout.origin.clone(),
                    head,
                });
            }
            return Err(McapReadError::Format {
                file: file.to_string(),
                message: "does not start with the MCAP magic bytes".to_string(),
            });
        }

        let wanted = wanted_signals(layout);
        let mut topics = plan_topics(&wanted);
        let mut seen_kind: Vec<bool> = vec![false; topics.len()];
        let found = walk_messages(data, file, |msg| {
            let Some(ti) = topics.iter().position(|t| t.name == msg.topic) else {
                return Ok(());
            };
            if !seen_kind[ti] {
                let schema = msg.schema.to_string();
                for k in 0..topics[ti].targets.len() {
                    let field = topics[ti].targets[k].field.clone();
                    let kind = classify(file, &topics[ti].name, &schema, msg.encoding, &field)?;
                    set_kind(&mut topics[ti], kind);
                }
                seen_kind[ti] = true;
            }
            decode_message(&mut topics[ti], msg, file, &mut on_sample)
        })?;
        finish_plan(&wanted, &topics, found, file)
    }
}

/// Messages per signal of `layout` (layout order) in `data`, a whole log or its first bytes,
/// and how many bytes of it the count covers (up to the first record that `data` cuts): for
/// [`crate::estimate`]. Messages are counted, not decoded.
pub(crate) fn count_samples(
    data: &[u8],
    file: &str,
    layout: &Layout,
) -> Result<(Vec<u64>, u64), McapReadError> {
    let wanted = wanted_signals(layout);
    let topics = plan_topics(&wanted);
    let mut counts = vec![0u64; wanted.len()];
    let found = walk_messages(data, file, |msg| {
        if let Some(t) = topics.iter().find(|t| t.name == msg.topic) {
            for tg in &t.targets {
                counts[tg.index] += 1;
            }
        }
        Ok(())
    })?;
    let covered = found.torn.map_or(data.len() as u64, |t| t.offset);
    Ok((counts, covered))
}

/// The signals `layout` reads (its accelerometer axes, proximity sensors and load cell), as
/// either reader returns them.
pub(crate) fn signal_count(layout: &Layout) -> usize {
    wanted_signals(layout).len()
}

/// A signal the layout wants: its layout key, channel, canonical name and quantity.
struct Wanted<'a> {
    key: String,
    spec: &'a ChannelSpec,
    canonical: String,
    quantity: Quantity,
}

/// The layout's signals in layout order (the order of [`RawRecording::channels`]).
fn wanted_signals(layout: &Layout) -> Vec<Wanted<'_>> {
    let mut wanted = Vec::new();
    let mut push = |key: String, spec, canonical, quantity| {
        wanted.push(Wanted {
            key,
            spec,
            canonical,
            quantity,
        })
    };
    for a in &layout.accelerometers {
        push(
            format!("accelerometer {} vertical", a.name),
            &a.vertical,
            up_name(&a.name),
            Quantity::Acceleration,
        );
        if let Some(l) = &a.longitudinal {
            push(
                format!("accelerometer {} longitudinal", a.name),
                l,
                fwd_name(&a.name),
                Quantity::Acceleration,
            );
        }
    }
    for s in &layout.proximity.sensors {
        push(
            format!("proximity sensor {}", s.name),
            &s.channel,
            prox_name(&s.name),
            Quantity::Voltage,
        );
    }
    if let Some(lc) = &layout.load_cell {
        push(
            "load_cell".to_string(),
            lc,
            LOAD_CELL.to_string(),
            Quantity::Force,
        );
    }
    wanted
}

/// The wanted signals grouped by topic, in order of first use; each target keeps its index in
/// layout order. The decoder of a topic is chosen at its first message.
fn plan_topics(wanted: &[Wanted]) -> Vec<Topic> {
    let mut topics: Vec<Topic> = Vec::new();
    for (index, w) in wanted.iter().enumerate() {
        let spec = w.spec;
        let topic = spec.topic.clone().unwrap_or_default();
        let field = spec.field.clone().unwrap_or_default();
        let ti = match topics.iter().position(|t| t.name == topic) {
            Some(i) => i,
            None => {
                topics.push(Topic {
                    name: topic.clone(),
                    kind: Kind::Json,
                    targets: Vec::new(),
                    count: 0,
                });
                topics.len() - 1
            }
        };
        let unit = spec.unit.map(|u| u.si_factor()).unwrap_or(1.0);
        topics[ti].targets.push(Target {
            canonical: w.canonical.clone(),
            unit: w.quantity.si_symbol(),
            field,
            time: spec.time.clone().unwrap_or(McapTime::LogTime),
            explicit_time: spec.time.is_some(),
            factor: unit * spec.scale * spec.sign,
            index,
        });
    }
    topics
}

/// After the pass: every wanted topic present and not empty, the unused topics, the signals
/// in layout order.
fn finish_plan(
    wanted: &[Wanted],
    topics: &[Topic],
    found: Channels,
    file: &str,
) -> Result<McapPlan, McapReadError> {
    // A topic missing from a truncated file may be in its lost part: say so.
    let torn = found.torn.as_ref().map_or_else(String::new, |t| {
        let note = t.note(0, None);
        format!(
            "; the file is truncated at {} ({} bytes of an incomplete record at its end)",
            note.at, note.bytes_unread
        )
    });
    // Topics of the file: topic -> schema name.
    let known: BTreeMap<&str, &str> = found
        .channels
        .values()
        .map(|c| (c.topic.as_str(), c.schema.as_str()))
        .collect();
    for w in wanted {
        let (key, spec) = (&w.key, w.spec);
        let topic = spec.topic.as_deref().unwrap_or_default();
        if !known.contains_key(topic) {
            return Err(McapReadError::MissingTopic {
                file: file.to_string(),
                topic: topic.to_string(),
                key: key.clone(),
                available: known.keys().cloned().collect::<Vec<_>>().join(", "),
                torn: torn.clone(),
            });
        }
    }
    let unmapped: Vec<String> = known
        .iter()
        .filter(|(t, _)| !topics.iter().any(|w| w.name == **t))
        .map(|(t, s)| format!("topic `{t}` ({s})"))
        .collect();

    for t in topics {
        if t.count == 0 {
            return Err(McapReadError::Empty {
                file: file.to_string(),
                topic: t.name.clone(),
                torn: torn.clone(),
            });
        }
    }
    let mut signals: Vec<Option<McapSignal>> = (0..wanted.len()).map(|_| None).collect();
    for t in topics {
        for tg in &t.targets {
            signals[tg.index] = Some(McapSignal {
                canonical: tg.canonical.clone(),
                unit: tg.unit,
                source: format!("topic `{}` field `{}`", t.name, tg.field),
                topic: t.name.clone(),
            });
        }
    }
    Ok(McapPlan {
        signals: signals.into_iter().flatten().collect(),
        unmapped,
        metadata: found.metadata,
        torn: found.torn,
    })
}

/// The first line of `data` (at most 60 characters) when it reads as text: printable UTF-8 with
/// tabs, ending in a line end or within the first 256 bytes.
fn text_head(data: &[u8]) -> Option<String> {
    let end = data
        .iter()
        .take(256)
        .position(|&b| b == b'\n' || b == b'\r')
        .unwrap_or(data.len().min(256));
    let line = std::str::from_utf8(&data[..end]).ok()?;
    let line = line.trim_start_matches('\u{feff}');
    if line.trim().is_empty() || line.chars().any(|c| c.is_control() && c != '\t') {
        return None;
    }
    let mut head: String = line.chars().take(60).collect();
    if head.len() < line.len() {
        head.push_str("...");
    }
    Some(head)
}

/// Largest time in seconds a JSON time field may hold (i64 nanoseconds reach ±9.22e9 s).
const MAX_TIME_S: f64 = 9.2e9;

/// A record's u64 nanoseconds as i64, saturating after the year 2262.
fn ns_i64(v: u64) -> i64 {
    i64::try_from(v).unwrap_or(i64::MAX)
}

fn truncate(s: &str) -> String {
    if s.len() > 80 {
        let mut end = 80;
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        format!("{}...", &s[..end])
    } else {
        s.to_string()
    }
}
