//! A recording without a layout: a CSV export's shape guessed from its first lines and every
//! column counted ([`survey_csv`]), an MCAP log's topics counted ([`survey_mcap`]).

// walk_messages' callback returns the MCAP error type, which carries names by value (cold path).
#![allow(clippy::result_large_err)]

use std::collections::HashMap;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use super::{Acc, SignalStats};
use crate::cdr::Imu;
use crate::mcap::{walk_messages, McapReader};
use crate::units::{Quantity, Unit};
use crate::{Error, Truncation};

/// How a CSV export looks, guessed from its first lines ([`survey_csv`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CsvShape {
    /// Field delimiter: `;`, `,` or tab.
    pub delimiter: u8,
    /// Numbers with a decimal comma (`2,5`).
    pub decimal_comma: bool,
    /// Line of the column names, 1-based (`None`: no header row; columns are numbered).
    pub header_row: Option<usize>,
    /// Line of the units, 1-based.
    pub units_row: Option<usize>,
    /// First data line, 1-based.
    pub first_data_row: usize,
    /// Column names (or `1`, `2`, ... without a header row).
    pub columns: Vec<String>,
    /// Units row entries (empty without one).
    pub units: Vec<String>,
    /// The time column (0-based), when one is recognised by its name (`t`, `time`, `Zeit`, ...).
    pub time_column: Option<usize>,
    /// Its unit to s (1 or 1e-3 for ms, from the units row or the name).
    pub time_factor_s: f64,
}

/// A CSV export without a layout: its shape and every column counted.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvSurvey {
    /// The file.
    pub origin: String,
    /// Delimiter, decimal, header, units and time column.
    pub shape: CsvShape,
    /// Data rows (blank lines not counted).
    pub rows: u64,
    /// Every column, in file order (times from the time column; without one, the row index
    /// as if in s, and the rates mean nothing).
    pub columns: Vec<SignalStats>,
    /// The last row has no line end (the file was cut in it): it is not counted.
    pub truncated: Option<Truncation>,
}

/// Lines examined to guess the shape.
const SNIFF_LINES: usize = 64;

fn split_fields(line: &str, delimiter: u8) -> Vec<&str> {
    line.split(delimiter as char)
        .map(|f| f.trim().trim_matches('"').trim())
        .collect()
}

fn number(field: &str, decimal_comma: bool) -> Option<f64> {
    if decimal_comma {
        if field.contains('.') {
            return None;
        }
        field.replace(',', ".").parse().ok()
    } else {
        field.parse().ok()
    }
}

/// Guesses delimiter, decimal, header and units rows and the time column from the first lines.
pub fn guess_csv_shape(lines: &[String]) -> Option<CsvShape> {
    let texts: Vec<&str> = lines
        .iter()
        .map(|l| {
            l.trim_start_matches('\u{feff}')
                .trim_end_matches(['\r', '\n'])
        })
        .collect();
    let nonblank: Vec<&str> = texts
        .iter()
        .copied()
        .filter(|l| !l.trim().is_empty())
        .collect();
    if nonblank.is_empty() {
        return None;
    }
    // The first delimiter whose count is the same (and > 0) on the last lines, the data rows;
    // `;` and tab before `,`, which may be a decimal comma.
    let tail = &nonblank[nonblank.len().saturating_sub(8)..];
    let delimiter = [b';', b'\t', b',']
        .into_iter()
        .map(|d| {
            let counts: Vec<usize> = tail
                .iter()
                .map(|l| l.bytes().filter(|&b| b == d).count())
                .collect();
            let steady = counts.iter().all(|&c| c == counts[0]);
            (d, if steady { counts[0] } else { 0 })
        })
        .find(|&(_, c)| c > 0)
        .map_or_else(
            || {
                [b';', b'\t', b',']
                    .into_iter()
                    .max_by_key(|&d| nonblank[0].bytes().filter(|&b| b == d).count())
                    .unwrap_or(b',')
            },
            |(d, _)| d,
        );
    let width = split_fields(tail[tail.len() - 1], delimiter).len();
    let decimal_comma = delimiter != b','
        && tail.iter().any(|l| {
            split_fields(l, delimiter)
                .iter()
                .any(|f| f.contains(',') && number(f, true).is_some())
        });
    let is_data = |l: &str| {
        let f = split_fields(l, delimiter);
        f.len() == width
            && f.iter().any(|x| !x.is_empty())
            && f.iter()
                .filter(|x| !x.is_empty())
                .all(|x| number(x, decimal_comma).is_some())
    };
    let first = texts.iter().position(|l| is_data(l))?;
    let wide = |i: usize| split_fields(texts[i], delimiter).len() == width;
    let unit_like = |i: usize| {
        let f: Vec<&str> = split_fields(texts[i], delimiter)
            .into_iter()
            .filter(|x| !x.is_empty())
            .collect();
        !f.is_empty()
            && 2 * f
                .iter()
                .filter(|x| **x == "-" || x.parse::<Unit>().is_ok())
                .count()
                >= f.len()
    };
    let (header_row, units_row) =
        if first >= 2 && wide(first - 1) && wide(first - 2) && unit_like(first - 1) {
            (Some(first - 2), Some(first - 1))
        } else if first >= 1 && wide(first - 1) {
            (Some(first - 1), None)
        } else {
            (None, None)
        };
    let columns: Vec<String> = match header_row {
        Some(h) => split_fields(texts[h], delimiter)
            .into_iter()
            .map(str::to_string)
            .collect(),
        None => (1..=width).map(|i| i.to_string()).collect(),
    };
    let units: Vec<String> = units_row
        .map(|u| {
            split_fields(texts[u], delimiter)
                .into_iter()
                .map(str::to_string)
                .collect()
        })
        .unwrap_or_default();
    let time_column = columns.iter().position(|c| {
        let c = c.to_lowercase();
        let stem = c
            .split(['[', '(', ' '])
            .next()
            .unwrap_or("")
            .trim_end_matches("_ms")
            .trim_end_matches("_s");
        matches!(
            stem,
            "t" | "time" | "zeit" | "timestamp" | "zeitstempel" | "sec"
        )
    });
    let time_factor_s = time_column
        .map(|i| {
            let unit = units.get(i).and_then(|u| u.parse::<Unit>().ok());
            let name = columns[i].to_lowercase();
            match unit {
                Some(u) if u.quantity() == Quantity::Time => u.si_factor(),
                _ if name.contains("[ms]") || name.ends_with("_ms") || name.contains("(ms)") => {
                    1e-3
                }
                _ => 1.0,
            }
        })
        .unwrap_or(1.0);
    Some(CsvShape {
        delimiter,
        decimal_comma,
        header_row: header_row.map(|h| h + 1),
        units_row: units_row.map(|u| u + 1),
        first_data_row: first + 1,
        columns,
        units,
        time_column,
        time_factor_s,
    })
}

/// A CSV export without a layout: the shape guessed from its first lines, then one pass that
/// counts every column (memory O(columns)).
pub fn survey_csv(path: impl AsRef<Path>) -> Result<CsvSurvey, Error> {
    let path = path.as_ref();
    let origin = path.display().to_string();
    let io = |e: std::io::Error| crate::csv::CsvError::Io {
        file: origin.clone(),
        source: e.into(),
    };
    let open = || -> Result<BufReader<std::fs::File>, crate::csv::CsvError> {
        Ok(BufReader::with_capacity(
            1 << 16,
            std::fs::File::open(path).map_err(io)?,
        ))
    };
    // Lines as bytes, decoded leniently: DAQ exports are not always UTF-8 (Latin-1 umlauts).
    let mut first = Vec::with_capacity(crate::csv::HEAD_BYTES);
    open()?
        .take(crate::csv::HEAD_BYTES as u64)
        .read_to_end(&mut first)
        .map_err(io)?;
    if let Some(evidence) = crate::csv::utf16_evidence(&first) {
        return Err(crate::csv::CsvError::Utf16 {
            file: origin,
            evidence,
        }
        .into());
    }
    let mut head = Vec::new();
    for line in open()?.split(b'\n').take(SNIFF_LINES) {
        head.push(String::from_utf8_lossy(&line.map_err(io)?).into_owned());
    }
    let shape = guess_csv_shape(&head).ok_or_else(|| Error::NoData {
        origin: origin.clone(),
        why: format!(
            "no data row in the first {SNIFF_LINES} lines (expected rows of numbers separated by `;`, `,` or tabs)"
        ),
    })?;
    let mut accs: Vec<Acc> = shape.columns.iter().map(|_| Acc::new(None)).collect();
    let mut rows = 0u64;
    let mut text = String::new();
    let mut input = open()?;
    let mut line = Vec::new();
    let mut truncated = None;
    let mut last_t = None;
    for i in 0.. {
        line.clear();
        if input.read_until(b'\n', &mut line).map_err(io)? == 0 {
            break;
        }
        if i + 1 < shape.first_data_row {
            continue;
        }
        if line.last() != Some(&b'\n') && !line.iter().all(u8::is_ascii_whitespace) {
            // The last line without its line end: the file was cut in it (not counted).
            truncated = Some(Truncation {
                kind: crate::TruncationKind::Cut,
                data_complete: false,
                bytes_unread: line.len() as u64,
                bytes_missing: None,
                at: format!("line {} (a row without its line end)", i + 1),
                last_complete_s: last_t,
                lost_until_s: None,
            });
            break;
        }
        if line.last() == Some(&b'\n') {
            line.pop();
        }
        text.clear();
        text.push_str(&String::from_utf8_lossy(&line));
        let l = text.trim_end_matches('\r');
        if l.trim().is_empty() {
            continue;
        }
        let fields = split_fields(l, shape.delimiter);
        let t_ns = match shape.time_column {
            Some(c) => fields
                .get(c)
                .and_then(|f| number(f, shape.decimal_comma))
                .map_or(i64::MIN, |t| (t * shape.time_factor_s * 1e9).round() as i64),
            None => rows as i64 * 1_000_000_000,
        };
        for (k, a) in accs.iter_mut().enumerate() {
            let f = fields.get(k).copied().unwrap_or("");
            let v = if f.is_empty() {
                f64::NAN
            } else {
                match number(f, shape.decimal_comma) {
                    Some(v) => v,
                    None => {
                        a.stats.not_numbers += 1;
                        f64::NAN
                    }
                }
            };
            a.push(t_ns, v);
        }
        if t_ns != i64::MIN && shape.time_column.is_some() {
            last_t = Some(t_ns as f64 * 1e-9);
        }
        rows += 1;
    }
    let columns = accs
        .into_iter()
        .enumerate()
        .map(|(k, a)| {
            let mut s = a.finish(0);
            s.name = shape.columns[k].clone();
            s.source = format!("column {}", k + 1);
            s.unit = shape.units.get(k).cloned().unwrap_or_default();
            s
        })
        .collect();
    Ok(CsvSurvey {
        origin,
        shape,
        rows,
        columns,
        truncated,
    })
}

/// One topic of an MCAP log ([`survey_mcap`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TopicStats {
    /// The topic.
    pub topic: String,
    /// Its schema name (empty without one).
    pub schema: String,
    /// Its message encoding (`cdr`, `json`, ...).
    pub encoding: String,
    /// Messages, their rate and gaps (from `header.stamp` for an Imu, else `log_time`; values
    /// are not decoded: `min`/`max` are NaN).
    pub stats: SignalStats,
}

/// An MCAP log without a layout.
#[derive(Debug, Clone, PartialEq)]
pub struct McapSurvey {
    /// The file.
    pub origin: String,
    /// The file stops before its footer: the figures are of what was complete.
    pub truncated: Option<Truncation>,
    /// Unix time of `t = 0` (the earliest message time), s.
    pub start_unix_s: Option<f64>,
    /// Every channel's topic, sorted by name.
    pub topics: Vec<TopicStats>,
    /// Metadata records.
    pub metadata: Vec<(String, String)>,
}

/// An MCAP log without a layout: one pass over its records, counting messages per topic.
// walk_messages' callback returns the MCAP error type, which carries names by value (cold path).
#[allow(clippy::result_large_err)]
pub fn survey_mcap(path: impl AsRef<Path>) -> Result<McapSurvey, Error> {
    let path = path.as_ref();
    let reader = McapReader::open(path)?;
    let file = reader.file.as_str();
    let data: &[u8] = reader.bytes.as_ref();
    if !data.starts_with(::mcap::MAGIC) {
        return Err(crate::mcap::McapReadError::Format {
            file: file.to_string(),
            message: "does not start with the MCAP magic bytes".to_string(),
        }
        .into());
    }
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut topics: Vec<(String, String, String, Acc)> = Vec::new();
    let found = walk_messages(data, file, |m| {
        let i = match index.get(m.topic) {
            Some(&i) => i,
            None => {
                topics.push((
                    m.topic.to_string(),
                    m.schema.to_string(),
                    m.encoding.to_string(),
                    Acc::new(None),
                ));
                index.insert(m.topic.to_string(), topics.len() - 1);
                topics.len() - 1
            }
        };
        // The sample time the reader would use by default: the Imu's header.stamp, else log_time
        // (a logger's log_time jitters by up to a millisecond: no rate to read from it).
        let imu =
            m.encoding == "cdr" && matches!(m.schema, "sensor_msgs/msg/Imu" | "sensor_msgs/Imu");
        let t = match imu.then(|| Imu::decode(m.data).ok()).flatten() {
            Some(imu) => imu.stamp_ns(),
            None => i64::try_from(m.log_time).unwrap_or(i64::MAX),
        };
        topics[i].3.push_time(t);
        Ok(())
    })?;
    for c in found.channels.values() {
        if !index.contains_key(&c.topic) {
            index.insert(c.topic.clone(), topics.len());
            topics.push((
                c.topic.clone(),
                c.schema.clone(),
                c.encoding.clone(),
                Acc::new(None),
            ));
        }
    }
    let origin_ns = topics
        .iter()
        .map(|t| t.3.first_ns())
        .min()
        .filter(|&t| t != i64::MAX);
    let mut topics: Vec<TopicStats> = topics
        .into_iter()
        .map(|(topic, schema, encoding, a)| {
            let mut stats = a.finish(origin_ns.unwrap_or(0));
            stats.name = topic.clone();
            stats.source = format!("topic `{topic}`");
            TopicStats {
                topic,
                schema,
                encoding,
                stats,
            }
        })
        .collect();
    topics.sort_by(|a, b| a.topic.cmp(&b.topic));
    let truncated = found.torn.map(|t| {
        let last = topics
            .iter()
            .filter(|t| t.stats.samples > 0)
            .map(|t| t.stats.last_s)
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
        let mut note = t.note(origin_ns.unwrap_or(0), None);
        note.last_complete_s = last;
        note
    });
    Ok(McapSurvey {
        origin: file.to_string(),
        truncated,
        start_unix_s: origin_ns.map(|t| t as f64 * 1e-9),
        topics,
        metadata: found.metadata,
    })
}
