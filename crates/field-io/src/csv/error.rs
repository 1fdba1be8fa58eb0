//! [`CsvError`]: what is wrong with a CSV export, with the file, the line (1-based as an editor
//! shows it), the column and what was expected.

use crate::IoError;

/// What is wrong with a CSV export. Lines are 1-based as an editor shows them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CsvError {
    /// The file cannot be opened or read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: String,
        /// What the operating system said.
        #[source]
        source: IoError,
    },
    /// An MCAP log given with a CSV layout.
    #[error("{file}: an MCAP file (it starts with the MCAP magic bytes), not a CSV export, but the layout `{layout}` has source = \"csv\": for an MCAP log use a layout with source = \"mcap\" and its topics and fields")]
    McapNotCsv {
        /// The file, as given.
        file: String,
        /// The layout file, which says source = "csv".
        layout: String,
    },
    /// A text file in UTF-16 (a spreadsheet's "Unicode text"), which the reader does not decode.
    #[error("{file}: the file looks UTF-16 encoded ({evidence}), not UTF-8 text: save it as UTF-8 (a spreadsheet's \"CSV UTF-8\" format, or `iconv -f UTF-16 -t UTF-8 {file} > utf8.csv`)")]
    Utf16 {
        /// The file, as given.
        file: String,
        /// What gives it away: a byte-order mark, or NUL bytes between the characters.
        evidence: &'static str,
    },
    /// Broken CSV structure (quotes, field counts).
    #[error("{file}:{line}: {message}")]
    Malformed {
        /// The file, as given.
        file: String,
        /// The line, 1-based as an editor shows it.
        line: u64,
        /// What the CSV parser said.
        message: String,
    },
    /// The file ends before its header, units row or first data row.
    #[error("{file}: ends at line {line}, before {expected}")]
    TooShort {
        /// The file, as given.
        file: String,
        /// The line, 1-based as an editor shows it.
        line: u64,
        /// What was expected.
        expected: String,
    },
    /// A column the layout names is not in the header row.
    #[error("{file}:{line}: no column `{column}` in the header row (the layout's {key}; columns: {available})")]
    MissingColumn {
        /// The file, as given.
        file: String,
        /// The line, 1-based as an editor shows it.
        line: u64,
        /// The column name (from the header row).
        column: String,
        /// The layout key that names the column.
        key: String,
        /// The columns of the header row, comma-separated.
        available: String,
    },
    /// A cell that is not a number.
    #[error("{file}:{line}: column `{column}` (field {field}): `{text}` is not a number (expected {expected})")]
    BadNumber {
        /// The file, as given.
        file: String,
        /// The line, 1-based as an editor shows it.
        line: u64,
        /// The column name (from the header row).
        column: String,
        /// The column's field number in the row, 1-based.
        field: usize,
        /// The cell's text.
        text: String,
        /// What was expected.
        expected: String,
    },
    /// A row with fewer fields than a used column needs.
    #[error("{file}:{line}: {got} fields, but column `{column}` is field {field}")]
    ShortRow {
        /// The file, as given.
        file: String,
        /// The line, 1-based as an editor shows it.
        line: u64,
        /// Fields in the row.
        got: usize,
        /// The column name (from the header row).
        column: String,
        /// The column's field number in the row, 1-based.
        field: usize,
    },
    /// A units-row entry that is not a known unit, or of the wrong quantity.
    #[error("{file}:{line}: column `{column}`: unit `{text}`: expected {expected}")]
    BadUnit {
        /// The file, as given.
        file: String,
        /// The line, 1-based as an editor shows it.
        line: u64,
        /// The column name (from the header row).
        column: String,
        /// The cell's text.
        text: String,
        /// What was expected.
        expected: String,
    },
    /// The layout's unit contradicts the units row.
    #[error("{file}:{line}: column `{column}`: the units row says `{file_unit}` but the layout says `{layout_unit}`")]
    UnitMismatch {
        /// The file, as given.
        file: String,
        /// The line, 1-based as an editor shows it.
        line: u64,
        /// The column name (from the header row).
        column: String,
        /// The unit in the units row.
        file_unit: String,
        /// The unit in the layout.
        layout_unit: String,
    },
    /// Neither the layout nor a units row gives a unit.
    #[error("{file}: column `{column}`: no unit (give `unit` in the layout or a units row)")]
    NoUnit {
        /// The file, as given.
        file: String,
        /// The column name (from the header row).
        column: String,
    },
    /// The time does not increase.
    #[error("{file}:{line}: time {t_s} s does not come after {prev_s} s on the line before (time must increase strictly)")]
    TimeBackwards {
        /// The file, as given.
        file: String,
        /// The line, 1-based as an editor shows it.
        line: u64,
        /// The row's time, s.
        t_s: f64,
        /// The time of the row before, s.
        prev_s: f64,
    },
    /// An empty or non-finite time cell.
    #[error("{file}:{line}: column `{column}`: empty time (expected a time in {unit})")]
    MissingTime {
        /// The file, as given.
        file: String,
        /// The line, 1-based as an editor shows it.
        line: u64,
        /// The column name (from the header row).
        column: String,
        /// The time column's unit.
        unit: String,
    },
}
