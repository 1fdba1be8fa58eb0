//! CSV exports (DAQ): streamed row by row with one reused [`csv::ByteRecord`], so memory holds only
//! the columns the layout uses, never the file. With a window ([`ReadOptions`]) only the rows
//! inside it are kept: rows before it are checked for their time alone (its format and that it
//! increases; their other cells are not parsed), and reading stops at the first row after it, so
//! a window near the start of a file of several GB costs little time, and any window little
//! memory. An error after the window (a bad cell, time going backwards) is then not seen.
//!
//! Semicolon or comma delimiters, decimal comma, CRLF or LF, a header row with the column names and
//! an optional units row (lines given 1-based in the layout; lines before the header are skipped).
//! An empty cell is a gap (`NaN`); the time cell may not be empty. Errors name the file, the line,
//! the column and what was expected. Lines are counted as records (a quoted field spanning lines or
//! a skipped blank line shifts the count).
//!
//! Beside this reader: [`CsvError`] (`error`) and the cells of a row to numbers (`rows`).

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use ::csv::{ByteRecord, ReaderBuilder, Terminator, Trim};

use crate::layout::{ChannelSpec, CsvTime, Layout};
use crate::recording::{
    fwd_name, prox_name, up_name, RawChannel, RawRecording, ReadOptions, Reader, LOAD_CELL,
};
use crate::units::{Quantity, Unit};

mod error;
mod rows;
pub use error::CsvError;
use rows::RowParser;

/// Largest time a CSV row may have, s (times are kept as i64 nanoseconds, ±9.22e9 s).
const MAX_TIME_S: f64 = 9.2e9;

/// Reads a CSV export from any byte source (a file, or bytes in memory for tests).
pub struct CsvReader<R: Read> {
    input: R,
    file: String,
    /// The file, when it is one: a whole read reserves room for its rows ([`crate::estimate`]).
    path: Option<std::path::PathBuf>,
}

impl CsvReader<BufReader<File>> {
    /// Opens a file.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, CsvError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let f = File::open(path).map_err(|e| CsvError::Io {
            file: file.clone(),
            source: e.into(),
        })?;
        Ok(Self {
            input: BufReader::with_capacity(1 << 16, f),
            file,
            path: Some(path.to_path_buf()),
        })
    }
}

impl<R: Read> CsvReader<R> {
    /// Reads from `input`; `file` names it in errors.
    pub fn new(input: R, file: impl Into<String>) -> Self {
        Self {
            input,
            file: file.into(),
            path: None,
        }
    }
}

/// One used column.
pub(crate) struct Col {
    /// The column's name in the header row.
    pub name: String,
    /// Its 0-based field index.
    pub index: usize,
    /// Raw value to SI, with the layout's scale and sign.
    pub factor: f64,
    /// Canonical signal name.
    pub canonical: String,
    /// SI unit symbol.
    pub unit: &'static str,
}

/// What the header rows said: the used columns in layout order and the unused ones.
pub(crate) struct CsvPlan {
    pub cols: Vec<Col>,
    pub unmapped: Vec<String>,
    /// Time of the first and the last row read, ns (`None` without data rows).
    pub seen_ns: Option<(i64, i64)>,
    /// A last row without its line end (the file was cut there): its line and its bytes.
    pub torn: Option<(u64, u64)>,
}

impl CsvPlan {
    /// The note for a torn last row.
    pub(crate) fn truncation(&self) -> Option<crate::Truncation> {
        self.torn.map(|(line, bytes)| crate::Truncation {
            kind: crate::TruncationKind::Cut,
            data_complete: false,
            bytes_unread: bytes,
            bytes_missing: None,
            at: format!("line {line} (a row without its line end)"),
            last_complete_s: self.seen_ns.map(|s| s.1 as f64 * 1e-9),
            lost_until_s: None,
        })
    }
}

/// The input with a count of its bytes and its last byte: a file that does not end with a line
/// end was cut in its last row.
struct Tail<R> {
    inner: R,
    bytes: u64,
    /// Bytes up to and with the last line end.
    line_end: u64,
    last: Option<u8>,
}

impl<R: Read> Tail<R> {
    fn new(inner: R) -> Self {
        Self {
            inner,
            bytes: 0,
            line_end: 0,
            last: None,
        }
    }

    /// True when what was read ends with a line end (or nothing was read).
    fn ends_a_line(&self) -> bool {
        matches!(self.last, None | Some(b'\n' | b'\r'))
    }
}

impl<R: Read> Read for Tail<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        if n > 0 {
            if let Some(i) = buf[..n].iter().rposition(|&b| b == b'\n' || b == b'\r') {
                self.line_end = self.bytes + i as u64 + 1;
            }
            self.bytes += n as u64;
            self.last = Some(buf[n - 1]);
        }
        Ok(n)
    }
}

impl<R: Read> Reader for CsvReader<R> {
    fn read(&mut self, layout: &Layout) -> Result<RawRecording, crate::Error> {
        self.read_with(layout, &ReadOptions::default())
    }

    fn read_with(
        &mut self,
        layout: &Layout,
        opts: &ReadOptions,
    ) -> Result<RawRecording, crate::Error> {
        let (raw, seen) = self.read_csv(layout, opts.kept_ns(0, false))?;
        crate::recording::check_window(&raw, opts, seen, &self.file)?;
        Ok(raw)
    }
}

impl<R: Read> CsvReader<R> {
    fn read_csv(
        &mut self,
        layout: &Layout,
        keep_ns: Option<(i64, i64)>,
    ) -> Result<(RawRecording, Option<(i64, i64)>), CsvError> {
        let mut time_ns: Vec<i64> = Vec::new();
        let mut values: Vec<Vec<f64>> = Vec::new();
        // A whole read reserves its rows once (a little above the estimate), where columns that
        // grow by doubling would hold up to twice themselves.
        let rows_hint = match (&self.path, keep_ns) {
            (Some(path), None) => crate::estimate::csv_rows(path).ok().map(|(rows, _)| rows),
            _ => None,
        };
        let reserve = rows_hint.map_or(0, |rows| {
            usize::try_from(rows + rows / 50 + 64).unwrap_or(0)
        });
        let plan = self.stream(layout, keep_ns, |t, row| {
            if values.len() != row.len() {
                values = (0..row.len())
                    .map(|_| Vec::with_capacity(reserve))
                    .collect();
                time_ns.reserve(reserve);
            }
            time_ns.push(t);
            for (c, v) in values.iter_mut().zip(row) {
                c.push(*v);
            }
        })?;
        values.resize(plan.cols.len(), Vec::new());
        let truncated = plan.truncation();
        // One time axis for every column.
        let time_ns: std::sync::Arc<[i64]> = time_ns.into();
        let raw = RawRecording {
            start_ns: 0,
            start_is_unix: false,
            channels: plan
                .cols
                .into_iter()
                .zip(values)
                .map(|(c, values)| RawChannel {
                    name: c.canonical,
                    unit: c.unit.to_string(),
                    source: format!("column `{}`", c.name),
                    time_ns: std::sync::Arc::clone(&time_ns),
                    values,
                })
                .collect(),
            unmapped: plan.unmapped,
            metadata: Vec::new(),
            truncated,
        };
        Ok((raw, plan.seen_ns))
    }

    /// Streams the data rows: `on_row(t_ns, values)` for every row with `keep_ns.0 <= t_ns <=
    /// keep_ns.1` (every row without `keep_ns`), the values in SI in the order of
    /// [`CsvPlan::cols`] (`NaN` for an empty cell). Rows before the window are checked for their
    /// time only; the read stops at the first row after it.
    pub(crate) fn stream(
        &mut self,
        layout: &Layout,
        keep_ns: Option<(i64, i64)>,
        mut on_row: impl FnMut(i64, &[f64]),
    ) -> Result<CsvPlan, CsvError> {
        let opts = &layout.csv;
        let file = self.file.clone();
        // The first bytes, looked at for UTF-16 before the parser sees them, then put back.
        let mut head = Vec::with_capacity(HEAD_BYTES);
        (&mut self.input)
            .take(HEAD_BYTES as u64)
            .read_to_end(&mut head)
            .map_err(|e| CsvError::Io {
                file: file.clone(),
                source: e.into(),
            })?;
        if let Some(evidence) = utf16_evidence(&head) {
            return Err(CsvError::Utf16 { file, evidence });
        }
        let mut rdr = ReaderBuilder::new()
            .delimiter(opts.delimiter)
            .has_headers(false)
            .flexible(true)
            .trim(Trim::All)
            .terminator(Terminator::CRLF)
            .from_reader(Tail::new(head.as_slice().chain(&mut self.input)));
        let mut rec = ByteRecord::new();
        let head = read_head(&mut rdr, &mut rec, layout, &file)?;
        let plan = plan_columns(&head, layout, &file)?;
        let rows = RowParser {
            file: &file,
            decimal_comma: opts.decimal_comma,
            sample_rate_hz: match opts.time {
                CsvTime::SampleIndex { rate_hz } => Some(rate_hz),
                CsvTime::Column { .. } => None,
            },
            expected_number: if opts.decimal_comma {
                "a number with a decimal comma, such as 1,25"
            } else {
                "a number with a decimal point, such as 1.25"
            },
        };

        // Data rows.
        let mut row_values = vec![0.0; plan.cols.len()];
        let mut seen_ns: Option<(i64, i64)> = None;
        let mut prev_s = f64::NEG_INFINITY;
        let mut buf = String::new();
        let mut k: u64 = 0;
        let mut line = head.last_line;
        let mut torn = None;
        // One record ahead: a last row without its line end is a torn one (a logger that lost
        // power mid-row), dropped with a note, not parsed (its cut number may still parse).
        let mut ahead = ByteRecord::new();
        let mut more = rdr
            .read_byte_record(&mut ahead)
            .map_err(|e| malformed(&file, e))?;
        while more {
            std::mem::swap(&mut rec, &mut ahead);
            more = rdr
                .read_byte_record(&mut ahead)
                .map_err(|e| malformed(&file, e))?;
            // Our own count: the csv crate's line of a record is one short after a CRLF.
            line += 1;
            if !more && !rdr.get_ref().ends_a_line() {
                let tail = rdr.get_ref();
                torn = Some((line, tail.bytes - tail.line_end));
                break;
            }
            if rec.len() == 1 && rec.get(0).is_some_and(|f| f.is_empty()) {
                continue; // blank line
            }
            let t_s = rows.time_s(&rec, line, plan.time.as_ref(), k, &mut buf)?;
            if t_s <= prev_s {
                return Err(CsvError::TimeBackwards {
                    file: file.clone(),
                    line,
                    t_s,
                    prev_s,
                });
            }
            prev_s = t_s;
            k += 1;
            let t_ns = (t_s * 1e9).round() as i64;
            seen_ns = Some((seen_ns.map_or(t_ns, |s| s.0), t_ns));
            if let Some((lo, hi)) = keep_ns {
                if t_ns > hi {
                    break;
                }
                if t_ns < lo {
                    continue;
                }
            }
            rows.values(&rec, line, &plan.cols, &mut row_values, &mut buf)?;
            on_row(t_ns, &row_values);
        }
        Ok(CsvPlan {
            cols: plan.cols,
            unmapped: plan.unmapped,
            seen_ns,
            torn,
        })
    }
}

/// Bytes at the start of a file looked at for the signs of UTF-16 ([`utf16_evidence`]).
pub(crate) const HEAD_BYTES: usize = 512;

/// Why `head` (a file's first bytes) looks UTF-16 encoded, or `None`: a UTF-16 byte-order mark,
/// or (text without one) a NUL byte after or before nearly every character, which is what ASCII
/// text in UTF-16 LE or BE is. A UTF-8 CSV has no NUL bytes.
pub(crate) fn utf16_evidence(head: &[u8]) -> Option<&'static str> {
    if head.starts_with(&[0xFF, 0xFE]) {
        return Some("a UTF-16 LE byte-order mark");
    }
    if head.starts_with(&[0xFE, 0xFF]) {
        return Some("a UTF-16 BE byte-order mark");
    }
    let pairs = head.len() / 2;
    if pairs < 4 {
        return None;
    }
    let count = |nul: usize| {
        head.chunks_exact(2)
            .filter(|p| p[nul] == 0 && p[1 - nul] != 0)
            .count()
    };
    if 10 * count(1) >= 9 * pairs {
        Some("a NUL byte after every character")
    } else if 10 * count(0) >= 9 * pairs {
        Some("a NUL byte before every character")
    } else {
        None
    }
}

/// A read error of the csv crate as ours: I/O keeps its source, the rest is malformed CSV.
fn malformed(file: &str, e: ::csv::Error) -> CsvError {
    let line = e.position().map(|p| p.line()).unwrap_or(0);
    match e.into_kind() {
        ::csv::ErrorKind::Io(io) => CsvError::Io {
            file: file.to_string(),
            source: io.into(),
        },
        other => CsvError::Malformed {
            file: file.to_string(),
            line,
            message: format!("{other:?}"),
        },
    }
}

/// The header rows: the column names and, if the layout has a units row, the units.
struct Head {
    /// Line of the header row.
    header_line: u64,
    /// Column names (a BOM stripped).
    names: Vec<String>,
    /// Line and texts of the units row.
    units: Option<(u64, Vec<String>)>,
    /// Line of the last header row read: the data rows follow.
    last_line: u64,
}

/// Reads the header and units rows (records are counted as lines; the header rows carry no
/// quotes spanning lines in practice, and the csv crate's own line count is used for errors).
fn read_head<R: Read>(
    rdr: &mut ::csv::Reader<R>,
    rec: &mut ByteRecord,
    layout: &Layout,
    file: &str,
) -> Result<Head, CsvError> {
    let opts = &layout.csv;
    let last_head = opts.header_row.max(opts.units_row.unwrap_or(0));
    let mut header: Option<(u64, Vec<String>)> = None;
    let mut units: Option<(u64, Vec<String>)> = None;
    let mut line = 0u64;
    let mut row = 0usize;
    while row < last_head {
        if !rdr.read_byte_record(rec).map_err(|e| malformed(file, e))? {
            return Err(CsvError::TooShort {
                file: file.to_string(),
                line,
                expected: format!("the header row (line {}) and units row", opts.header_row),
            });
        }
        row += 1;
        line = row as u64;
        if row == 1 && rec.get(0).is_some_and(|f| f.starts_with(b"\x89MCAP")) {
            return Err(CsvError::McapNotCsv {
                file: file.to_string(),
                layout: layout.origin.clone(),
            });
        }
        let texts = || {
            rec.iter()
                .map(|f| {
                    String::from_utf8_lossy(f)
                        .trim_start_matches('\u{feff}')
                        .to_string()
                })
                .collect::<Vec<_>>()
        };
        if row == opts.header_row {
            header = Some((line, texts()));
        } else if Some(row) == opts.units_row {
            units = Some((line, texts()));
        }
    }
    let (header_line, names) = header.ok_or_else(|| CsvError::TooShort {
        file: file.to_string(),
        line,
        expected: "the header row".to_string(),
    })?;
    Ok(Head {
        header_line,
        names,
        units,
        last_line: last_head as u64,
    })
}

/// Which fields of a row the layout reads.
struct ColumnPlan {
    /// The signals' columns, in layout order.
    cols: Vec<Col>,
    /// The time column: field index, name, unit.
    time: Option<(usize, String, Unit)>,
    /// Named columns the layout does not use.
    unmapped: Vec<String>,
}

impl Head {
    /// The field index of `column`; the error names the layout's `key`.
    fn find(&self, file: &str, column: &str, key: &str) -> Result<usize, CsvError> {
        self.names
            .iter()
            .position(|n| n == column)
            .ok_or_else(|| CsvError::MissingColumn {
                file: file.to_string(),
                line: self.header_line,
                column: column.to_string(),
                key: key.to_string(),
                available: self.names.join(", "),
            })
    }

    /// The unit of field `index`: the layout's, else the units row's (they must agree), else
    /// seconds for the time column.
    fn unit_of(
        &self,
        file: &str,
        index: usize,
        column: &str,
        spec_unit: Option<Unit>,
        q: Quantity,
    ) -> Result<Unit, CsvError> {
        let from_row = match &self.units {
            Some((uline, us)) => match us.get(index).map(|s| s.trim()).filter(|s| !s.is_empty()) {
                Some(text) => {
                    let u: Unit = text.parse().map_err(|_: String| CsvError::BadUnit {
                        file: file.to_string(),
                        line: *uline,
                        column: column.to_string(),
                        text: text.to_string(),
                        expected: format!("one of {}", crate::units::UNIT_SPELLINGS),
                    })?;
                    if u.quantity() != q {
                        return Err(CsvError::BadUnit {
                            file: file.to_string(),
                            line: *uline,
                            column: column.to_string(),
                            text: text.to_string(),
                            expected: format!("a unit of {q}"),
                        });
                    }
                    Some((u, *uline))
                }
                None => None,
            },
            None => None,
        };
        match (spec_unit, from_row) {
            (Some(l), Some((f, uline))) if l != f => Err(CsvError::UnitMismatch {
                file: file.to_string(),
                line: uline,
                column: column.to_string(),
                file_unit: f.to_string(),
                layout_unit: l.to_string(),
            }),
            (Some(l), _) => Ok(l),
            (None, Some((f, _))) => Ok(f),
            (None, None) if q == Quantity::Time => Ok(Unit::Second),
            (None, None) => Err(CsvError::NoUnit {
                file: file.to_string(),
                column: column.to_string(),
            }),
        }
    }
}

/// The header rows to a column plan: every signal of the layout found, with its unit.
fn plan_columns(head: &Head, layout: &Layout, file: &str) -> Result<ColumnPlan, CsvError> {
    let mut cols: Vec<Col> = Vec::new();
    let mut add =
        |spec: &ChannelSpec, key: String, canonical: String, q: Quantity| -> Result<(), CsvError> {
            let column = spec.column.clone().unwrap_or_default();
            let index = head.find(file, &column, &key)?;
            let unit = head.unit_of(file, index, &column, spec.unit, q)?;
            cols.push(Col {
                name: column,
                index,
                factor: unit.si_factor() * spec.scale * spec.sign,
                canonical,
                unit: q.si_symbol(),
            });
            Ok(())
        };
    for a in &layout.accelerometers {
        add(
            &a.vertical,
            format!("accelerometer {} vertical", a.name),
            up_name(&a.name),
            Quantity::Acceleration,
        )?;
        if let Some(l) = &a.longitudinal {
            add(
                l,
                format!("accelerometer {} longitudinal", a.name),
                fwd_name(&a.name),
                Quantity::Acceleration,
            )?;
        }
    }
    for s in &layout.proximity.sensors {
        add(
            &s.channel,
            format!("proximity sensor {}", s.name),
            prox_name(&s.name),
            Quantity::Voltage,
        )?;
    }
    if let Some(lc) = &layout.load_cell {
        add(
            lc,
            "load_cell".to_string(),
            LOAD_CELL.to_string(),
            Quantity::Force,
        )?;
    }
    let time = match &layout.csv.time {
        CsvTime::Column { name, unit } => {
            let index = head.find(file, name, "csv.time_column")?;
            let u = head.unit_of(file, index, name, *unit, Quantity::Time)?;
            Some((index, name.clone(), u))
        }
        CsvTime::SampleIndex { .. } => None,
    };
    let used: Vec<usize> = cols
        .iter()
        .map(|c| c.index)
        .chain(time.iter().map(|t| t.0))
        .collect();
    let unmapped: Vec<String> = head
        .names
        .iter()
        .enumerate()
        .filter(|(i, n)| !used.contains(i) && !n.is_empty())
        .map(|(_, n)| format!("column `{n}`"))
        .collect();
    Ok(ColumnPlan {
        cols,
        time,
        unmapped,
    })
}
