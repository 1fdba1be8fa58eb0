//! The CLI's time-series CSV: `t_s` and one column per channel named `name_unit`, the values as
//! the shortest text that reads back to the same `f64`, an empty field where a value is not
//! finite. `field forces` and `field orbit` write their tables with it.

use std::fmt::Write as _;

use compactor_core::TimeSeries;

/// `name_unit` column headers: `F_b` in `N` -> `F_b_N`, `m/s^2` -> `m_s2`.
pub fn column_name(name: &str, unit: &str) -> String {
    let unit = unit.replace("/", "_").replace('^', "");
    if unit.is_empty() || unit == "-" {
        name.to_string()
    } else {
        format!("{name}_{unit}")
    }
}

/// A time series as CSV bytes: `t_s` and every channel as `name_unit`.
pub fn series_csv(series: &TimeSeries) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::with_capacity(series.len() * 160));
    let mut header = vec!["t_s".to_string()];
    header.extend(
        series
            .channels()
            .iter()
            .map(|c| column_name(&c.name, &c.unit)),
    );
    w.write_record(&header)?;
    let mut fields: Vec<String> = vec![String::new(); header.len()];
    for (i, t) in series.time_s().iter().enumerate() {
        fields[0].clear();
        let _ = write!(fields[0], "{t:?}");
        for (f, c) in fields[1..].iter_mut().zip(series.channels()) {
            f.clear();
            let v = c.values[i];
            if v.is_finite() {
                let _ = write!(f, "{v:?}");
            }
        }
        w.write_record(&fields)?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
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
