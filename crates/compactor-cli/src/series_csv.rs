//! The CLI's time-series CSV: `t_s` and one column per channel named `name_unit`, the values as
//! the shortest text that reads back to the same `f64`, an empty field where a value is not
//! finite: [`SeriesCsvWriter`]. `simulate` writes `timeseries.csv` with it (its columns and a
//! phase column), `field forces` and `field orbit` their tables ([`series_csv`]).

use std::fmt::Write as _;
use std::io::Write;

use compactor_core::TimeSeries;

/// `name_unit` column headers: `F_b` in `N` -> `F_b_N`, `m/s^2` -> `m_s2`.
pub(crate) fn column_name(name: &str, unit: &str) -> String {
    let unit = unit.replace("/", "_").replace('^', "");
    if unit.is_empty() || unit == "-" {
        name.to_string()
    } else {
        format!("{name}_{unit}")
    }
}

/// The one writer of the CLI's time-series tables: a header, then one row per sample with the
/// time first, then the values, then any text columns. A float is written as `{:?}` writes it
/// (the shortest text that reads back to the same bits); a value that is NaN or infinite is an
/// empty field. The field strings are reused from row to row. Into bytes ([`Self::new`]) or
/// straight into a file or stdout ([`Self::to_writer`]), so a long table is never held as text.
pub(crate) struct SeriesCsvWriter<W: Write = Vec<u8>> {
    csv: csv::Writer<W>,
    fields: Vec<String>,
}

impl SeriesCsvWriter<Vec<u8>> {
    /// A table in memory with `header` (its time column first), `capacity` bytes reserved.
    pub(crate) fn new<I>(header: I, capacity: usize) -> anyhow::Result<Self>
    where
        I: IntoIterator,
        I::Item: AsRef<[u8]>,
    {
        Self::to_writer(header, Vec::with_capacity(capacity))
    }

    /// The bytes of the table.
    pub(crate) fn finish(self) -> anyhow::Result<Vec<u8>> {
        self.csv.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
    }
}

impl<W: Write> SeriesCsvWriter<W> {
    /// A table written into `out` as its rows come, with `header` (its time column first).
    pub(crate) fn to_writer<I>(header: I, out: W) -> anyhow::Result<Self>
    where
        I: IntoIterator,
        I::Item: AsRef<[u8]>,
    {
        let mut csv = csv::Writer::from_writer(out);
        csv.write_record(header)?;
        Ok(Self {
            csv,
            fields: Vec::new(),
        })
    }

    /// The `n`-th field of the row, emptied.
    fn field(&mut self, n: usize) -> &mut String {
        if self.fields.len() <= n {
            self.fields.resize_with(n + 1, String::new);
        }
        let f = &mut self.fields[n];
        f.clear();
        f
    }

    /// One row: the time `t_s`, the `values` (empty fields where not finite), then `text`.
    pub(crate) fn row(
        &mut self,
        t_s: f64,
        values: impl IntoIterator<Item = f64>,
        text: &[&str],
    ) -> anyhow::Result<()> {
        let _ = write!(self.field(0), "{t_s:?}");
        let mut n = 1;
        for v in values {
            let f = self.field(n);
            if v.is_finite() {
                let _ = write!(f, "{v:?}");
            }
            n += 1;
        }
        let fields = self.fields[..n].iter().map(String::as_str);
        self.csv.write_record(fields.chain(text.iter().copied()))?;
        Ok(())
    }

    /// Writes out what is buffered: the end of a table written into a file or stdout.
    pub(crate) fn flush(mut self) -> anyhow::Result<()> {
        self.csv.flush()?;
        Ok(())
    }
}

/// A time series as CSV bytes: `t_s` and every channel as `name_unit` ([`column_name`]).
pub(crate) fn series_csv(series: &TimeSeries) -> anyhow::Result<Vec<u8>> {
    let mut bytes = Vec::with_capacity(series.len() * 160);
    write_series_csv(series, &mut bytes)?;
    Ok(bytes)
}

/// [`series_csv`] written into `out` row by row (a whole recording's `forces.csv` is not held
/// as text).
pub(crate) fn write_series_csv(series: &TimeSeries, out: &mut dyn Write) -> anyhow::Result<()> {
    let header = std::iter::once("t_s".to_string()).chain(
        series
            .channels()
            .iter()
            .map(|c| column_name(&c.name, &c.unit)),
    );
    let mut w = SeriesCsvWriter::to_writer(header, out)?;
    for (i, &t) in series.time_s().iter().enumerate() {
        w.row(t, series.channels().iter().map(|c| c.values[i]), &[])?;
    }
    w.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn column_names_carry_units() {
        assert_eq!(column_name("z1_acc", "m/s^2"), "z1_acc_m_s2");
        assert_eq!(column_name("F_b", "N"), "F_b_N");
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_seriescsvwriter() {
        use crate::series_csv::SeriesCsvWriter;
        let mut w = SeriesCsvWriter::new(["t_s", "F_b_N", "phase"], 64).unwrap();
        w.row(0.0, [1.5], &["L"]).unwrap();
        w.row(0.25, [f64::NAN], &["F"]).unwrap();
        assert_eq!(
            w.finish().unwrap(),
            b"t_s,F_b_N,phase\n0.0,1.5,L\n0.25,,F\n"
        );
    }
}
