//! Compaction values for people: one line of CMV, RMV, `k_B` and Omega, each with the reason
//! when it is not meaningful (`field forces` and `simulate` print it).

use compactor_core::ccc::{CccValues, Invalid, Quantity, Value};

use crate::numfmt::num;

/// The compaction-value columns of every table (`map.csv`, `ccc.csv`): each value by its name
/// with unit and its flag after it, in [`Quantity::ALL`]'s order.
pub(crate) const COMPACTION_COLUMNS: [&str; 8] = {
    let q = Quantity::ALL;
    [
        q[0].field_name(),
        q[0].flag_name(),
        q[1].field_name(),
        q[1].flag_name(),
        q[2].field_name(),
        q[2].flag_name(),
        q[3].field_name(),
        q[3].flag_name(),
    ]
};

/// One value: `CMV 70.4`, `CMV 70.4 (not meaningful in double jump)`, or with another reason
/// `k_B 1.4 MN/m (not meaningful: 6 whole periods (expected at least 8))`.
pub(crate) fn value_text(label: &str, v: &Value, scale: f64, unit: &str) -> String {
    let number = if v.value.is_finite() {
        num((v.value / scale * 1e3).round() / 1e3)
    } else {
        "-".into()
    };
    match v.invalid {
        None => format!("{label} {number}{unit}"),
        Some(i @ Invalid::Mode { .. }) => format!("{label} {number}{unit} ({i})"),
        Some(i) => format!("{label} {number}{unit} (not meaningful: {i})"),
    }
}

/// The four values of `v`, comma-separated, `k_B` in MN/m and Omega in J per period.
pub(crate) fn values_line(v: &CccValues) -> String {
    [
        value_text("CMV", &v.cmv, 1.0, ""),
        value_text("RMV", &v.rmv, 1.0, ""),
        value_text("k_B", &v.k_b_n_per_m, 1e6, " MN/m"),
        value_text("Omega", &v.omega_j, 1.0, " J"),
    ]
    .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use compactor_core::modes::Mode;

    #[test]
    fn a_value_says_why_it_is_not_meaningful() {
        let ok = Value {
            value: 70.4321,
            invalid: None,
        };
        assert_eq!(value_text("CMV", &ok, 1.0, ""), "CMV 70.432");
        let mode = Value {
            invalid: Some(Invalid::Mode {
                mode: Mode::DoubleJump,
            }),
            ..ok
        };
        assert_eq!(
            value_text("CMV", &mode, 1.0, ""),
            "CMV 70.432 (not meaningful in double jump)"
        );
        let short = Value {
            value: 1.4e6,
            invalid: Some(Invalid::TooFewPeriods {
                periods: 6,
                needed: 8,
            }),
        };
        assert_eq!(
            value_text("k_B", &short, 1e6, " MN/m"),
            "k_B 1.4 MN/m (not meaningful: 6 whole periods (expected at least 8))"
        );
        let none = Value {
            value: f64::NAN,
            invalid: Some(Invalid::NoFundamental),
        };
        assert_eq!(
            value_text("RMV", &none, 1.0, ""),
            "RMV - (not meaningful: no fundamental to divide by)"
        );
    }
}
