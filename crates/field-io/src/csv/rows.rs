//! One data row's cells to numbers ([`RowParser`]): the time from its column (or the row's index
//! at the layout's rate), the values in SI, errors that name the line, the column and what was
//! expected.

use ::csv::ByteRecord;

use super::{Col, CsvError, MAX_TIME_S};
use crate::units::Unit;

/// Parses a number; with `decimal_comma` one `,` is the decimal separator (a `.` is an error).
fn parse_number(bytes: &[u8], decimal_comma: bool, buf: &mut String) -> Option<f64> {
    let s = std::str::from_utf8(bytes).ok()?.trim();
    if decimal_comma {
        // Byte-wise: ',' and '.' are ASCII, so swapping them keeps the text valid UTF-8.
        if s.contains('.') {
            return None;
        }
        let mut swapped = std::mem::take(buf).into_bytes();
        swapped.clear();
        swapped.extend(s.bytes().map(|b| if b == b',' { b'.' } else { b }));
        let text = String::from_utf8(swapped).ok()?;
        let v = text.parse().ok();
        *buf = text;
        v
    } else {
        s.parse().ok()
    }
}

/// Turns one data row's fields into numbers, with errors that name the line and column.
pub(super) struct RowParser<'a> {
    pub(super) file: &'a str,
    pub(super) decimal_comma: bool,
    /// Without a time column: the sample rate, Hz (`t = k / rate`).
    pub(super) sample_rate_hz: Option<f64>,
    pub(super) expected_number: &'static str,
}

impl RowParser<'_> {
    /// Field `index` of `rec`, or a short-row error.
    fn cell<'r>(
        &self,
        rec: &'r ByteRecord,
        line: u64,
        index: usize,
        column: &str,
    ) -> Result<&'r [u8], CsvError> {
        rec.get(index).ok_or_else(|| CsvError::ShortRow {
            file: self.file.to_string(),
            line,
            got: rec.len(),
            column: column.to_string(),
            field: index + 1,
        })
    }

    /// The row's time, s: from the time column, or `k / rate` for the `k`-th row.
    pub(super) fn time_s(
        &self,
        rec: &ByteRecord,
        line: u64,
        time: Option<&(usize, String, Unit)>,
        k: u64,
        buf: &mut String,
    ) -> Result<f64, CsvError> {
        let Some((index, name, unit)) = time else {
            return Ok(self
                .sample_rate_hz
                .map_or(0.0, |rate_hz| k as f64 / rate_hz));
        };
        let text = self.cell(rec, line, *index, name)?;
        if text.is_empty() {
            return Err(CsvError::MissingTime {
                file: self.file.to_string(),
                line,
                column: name.clone(),
                unit: unit.to_string(),
            });
        }
        let bad = |expected: String| CsvError::BadNumber {
            file: self.file.to_string(),
            line,
            column: name.clone(),
            field: index + 1,
            text: String::from_utf8_lossy(text).to_string(),
            expected,
        };
        let v = parse_number(text, self.decimal_comma, buf)
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(format!("a time in {unit}: {}", self.expected_number)))?;
        let t = unit.to_si(v);
        if t.abs() > MAX_TIME_S {
            return Err(bad(format!("a time within ±{MAX_TIME_S:e} s")));
        }
        Ok(t)
    }

    /// The signals' values in SI into `out` (in the order of `cols`; `NaN` for an empty cell).
    pub(super) fn values(
        &self,
        rec: &ByteRecord,
        line: u64,
        cols: &[Col],
        out: &mut [f64],
        buf: &mut String,
    ) -> Result<(), CsvError> {
        for (c, slot) in cols.iter().zip(out.iter_mut()) {
            let text = self.cell(rec, line, c.index, &c.name)?;
            *slot = if text.is_empty() {
                f64::NAN
            } else {
                parse_number(text, self.decimal_comma, buf).ok_or_else(|| CsvError::BadNumber {
                    file: self.file.to_string(),
                    line,
                    column: c.name.clone(),
                    field: c.index + 1,
                    text: String::from_utf8_lossy(text).to_string(),
                    expected: self.expected_number.to_string(),
                })? * c.factor
            };
        }
        Ok(())
    }
}
