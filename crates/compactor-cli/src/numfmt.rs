//! Numbers for people: in listings and on plot axes.

/// A number for people: up to 6 significant digits, scientific outside [1e-3, 1e6).
pub(crate) fn num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.5e}");
        let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        format!("{mantissa}e{exp}")
    }
}

/// `n` and `noun`, the noun plural unless `n` is 1: "1 sample", "2 samples", "3 branches",
/// "0 frequencies". For messages, so a count of one never reads "1 samples".
pub(crate) fn plural(n: usize, noun: &str) -> String {
    if n == 1 {
        return format!("1 {noun}");
    }
    let (stem, last) = noun.split_at(noun.len() - noun.chars().last().map_or(0, char::len_utf8));
    let before_y = stem.chars().last().unwrap_or('a');
    let plural = if ["s", "x", "z"].contains(&last) || noun.ends_with("ch") || noun.ends_with("sh")
    {
        format!("{noun}es")
    } else if last == "y" && !"aeiou".contains(before_y) {
        format!("{stem}ies")
    } else {
        format!("{noun}s")
    };
    format!("{n} {plural}")
}

/// An axis tick label: [`num`], with values within `1e-9` of the axis span of zero shown as `0`
/// (so float noise such as `5.55e-17` never reaches a label).
pub(crate) fn tick(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() {
        "0".into()
    } else {
        num(v)
    }
}

/// `100 m` % for a multiplier modulus `m < 1`, with the decimals that keep it below 100 (a
/// multiplier of 0.9996 once read "shrinks to 100 % of itself"): `0.92` is `92`, `0.9996` is
/// `99.96`; `99.9999` above that.
pub(crate) fn percent_below_100(m: f64) -> String {
    let pct = 100.0 * m;
    (0..4)
        .map(|d| format!("{pct:.d$}"))
        .find(|s| s.parse::<f64>().is_ok_and(|p| p < 100.0))
        .unwrap_or_else(|| "99.9999".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_well() {
        assert_eq!(num(385.0), "385");
        assert_eq!(num(0.032), "0.032");
        assert_eq!(num(0.64), "0.64");
        assert_eq!(num(2.0e6), "2e6");
        assert_eq!(num(1.2e8), "1.2e8");
        assert_eq!(num(15000.0), "15000");
        assert_eq!(num(65.7123456), "65.7123");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(-2.5e-7), "-2.5e-7");
    }

    #[test]
    fn ticks_snap_noise_to_zero() {
        assert_eq!(tick(5.55e-17, 1.0), "0");
        assert_eq!(tick(500.0, 3000.0), "500");
        assert_eq!(tick(1.5e8, 1e8), "1.5e8");
        assert_eq!(tick(0.01, 0.08), "0.01");
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_plural() {
        use crate::numfmt::plural;
        assert_eq!(plural(1, "shard file"), "1 shard file");
        assert_eq!(plural(2, "sweep"), "2 sweeps");
        assert_eq!(plural(3, "branch"), "3 branches");
        assert_eq!(plural(0, "frequency"), "0 frequencies");
    }
}
