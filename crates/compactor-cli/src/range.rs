//! Axis ranges on the command line: `30..60`, `30..60:0.5`, `30..60/61`, `log:2.5e7..1.5e8/5`,
//! `250`, `35,51,54`.
//!
//! Parsing ([`RangeSpec::from_str`], usable as a clap value parser) checks the syntax; turning a
//! spec into values ([`RangeSpec::values`]) needs the flag's default resolution (a step for
//! `--freq`, a count for `--soil-stiffness`), so `30..60` means something sensible on every flag.

use std::fmt;
use std::str::FromStr;

/// The accepted forms, for error messages.
pub(crate) const FORMS: &str =
    "accepted forms: `30..60` (the flag's default resolution), `30..60:0.5` \
     (a step; the end is included when it lands on it), `30..60/61` (a count), \
     `log:2.5e7..1.5e8/5` (log spacing, a count), `250` (one value), `35,51,54` (a list)";

/// Most values one axis may have: the core's
/// [`MAX_AXIS_VALUES`](compactor_core::map::MAX_AXIS_VALUES) (a typo such as a step of
/// `0.0005` should not allocate a grid of billions of cells).
pub(crate) const MAX_VALUES: usize = compactor_core::map::MAX_AXIS_VALUES;

/// A flag's resolution when a range gives neither a step nor a count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Resolution {
    /// Values `step` apart.
    Step(f64),
    /// This many values.
    Count(usize),
}

/// A parsed range, before the flag's default resolution is applied.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum RangeSpec {
    /// Explicit values (one value, or a comma list), sorted, without repeats.
    List(Vec<f64>),
    /// `start..end`, with a step, a count or neither.
    Linear {
        /// First value.
        start: f64,
        /// Last value (included when a step lands on it).
        end: f64,
        /// `:STEP` or `/COUNT`; `None` takes the flag's default.
        res: Option<Resolution>,
    },
    /// `log:start..end/COUNT`: geometric spacing.
    Log {
        /// First value, > 0.
        start: f64,
        /// Last value, > start.
        end: f64,
        /// The count; `None` takes the flag's default count.
        count: Option<usize>,
    },
}

/// Why a range does not parse (without the flag: clap, or the caller, adds it).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RangeError(pub String);

impl fmt::Display for RangeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}; {FORMS}", self.0)
    }
}

impl std::error::Error for RangeError {}

fn number(text: &str, what: &str, whole: &str) -> Result<f64, RangeError> {
    let t = text.trim();
    let v: f64 = t
        .parse()
        .map_err(|_| RangeError(format!("`{whole}`: {what} `{t}` is not a number")))?;
    if !v.is_finite() {
        return Err(RangeError(format!(
            "`{whole}`: {what} `{t}` is not a finite number"
        )));
    }
    Ok(v)
}

/// The count after `/`: a whole number from 1 to [`MAX_VALUES`] (`1e3` is accepted as 1000).
/// An absurd count (`/1e12`) is refused here, at parse time, before anything is allocated.
fn count(text: &str, whole: &str) -> Result<usize, RangeError> {
    let t = text.trim();
    let n = t
        .parse::<f64>()
        .ok()
        .filter(|n| *n >= 1.0 && n.fract() == 0.0)
        .ok_or_else(|| {
            RangeError(format!(
                "`{whole}`: the count `{t}` after `/` must be a whole number of at least 1"
            ))
        })?;
    if n > MAX_VALUES as f64 {
        return Err(too_many(whole, n));
    }
    Ok(n as usize)
}

fn too_many(whole: &str, n: f64) -> RangeError {
    RangeError(format!(
        "`{whole}`: {n:.0} values is more than the {MAX_VALUES} one axis may have (a larger \
         step or a smaller count)"
    ))
}

impl FromStr for RangeSpec {
    type Err = RangeError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let whole = s.trim();
        if whole.is_empty() {
            return Err(RangeError("an empty range".into()));
        }
        if let Some(rest) = whole.strip_prefix("log:") {
            let (a, b) = rest.split_once("..").ok_or_else(|| {
                RangeError(format!(
                    "`{whole}`: log spacing needs `log:START..END/COUNT`"
                ))
            })?;
            if b.contains(':') {
                return Err(RangeError(format!(
                    "`{whole}`: log spacing takes a count (`/5`), not a step"
                )));
            }
            let (b, n) = match b.split_once('/') {
                Some((b, n)) => (b, Some(count(n, whole)?)),
                None => (b, None),
            };
            let (start, end) = (number(a, "the start", whole)?, number(b, "the end", whole)?);
            if start <= 0.0 {
                return Err(RangeError(format!(
                    "`{whole}`: log spacing needs a start above 0"
                )));
            }
            if end < start {
                return Err(RangeError(format!(
                    "`{whole}`: the end {end} is below the start {start}"
                )));
            }
            return Ok(RangeSpec::Log {
                start,
                end,
                count: n,
            });
        }
        if let Some((a, b)) = whole.split_once("..") {
            let (b, res) = if let Some((b, step)) = b.split_once(':') {
                let st = number(step, "the step", whole)?;
                if st <= 0.0 {
                    return Err(RangeError(format!(
                        "`{whole}`: the step after `:` must be above 0"
                    )));
                }
                if let (Ok(a), Ok(b)) = (a.trim().parse::<f64>(), b.trim().parse::<f64>()) {
                    let n = ((b - a) / st).floor() + 1.0;
                    if n > MAX_VALUES as f64 {
                        return Err(too_many(whole, n));
                    }
                }
                (b, Some(Resolution::Step(st)))
            } else if let Some((b, n)) = b.split_once('/') {
                (b, Some(Resolution::Count(count(n, whole)?)))
            } else {
                (b, None)
            };
            let (start, end) = (number(a, "the start", whole)?, number(b, "the end", whole)?);
            if end < start {
                return Err(RangeError(format!(
                    "`{whole}`: the end {end} is below the start {start} (give ranges from low \
                     to high; `--sweep down` runs a map downwards)"
                )));
            }
            return Ok(RangeSpec::Linear { start, end, res });
        }
        let mut values = whole
            .split(',')
            .map(|t| number(t, "the value", whole))
            .collect::<Result<Vec<f64>, _>>()?;
        values.sort_by(f64::total_cmp);
        values.dedup();
        Ok(RangeSpec::List(values))
    }
}

/// `v` rounded to 12 significant digits, so `20 + 3 * 0.1` reads `20.3` and not
/// `20.299999999999997`.
fn tidy(v: f64) -> f64 {
    format!("{v:.11e}").parse().unwrap_or(v)
}

impl RangeSpec {
    /// The values, increasing; `flag` names the option in errors, `default` is its resolution
    /// for a bare `start..end`.
    pub(crate) fn values(&self, flag: &str, default: Resolution) -> anyhow::Result<Vec<f64>> {
        // A usage error (exit status 2), as a range that does not parse is.
        let err = |m: String| {
            anyhow::Error::new(crate::context::UsageError(format!("{flag}: {m}; {FORMS}")))
        };
        let too_many = |n: f64| {
            err(format!(
                "{n:.0} values is more than the {MAX_VALUES} one axis may have"
            ))
        };
        let v = match self {
            RangeSpec::List(v) => v.clone(),
            RangeSpec::Linear { start, end, res } => {
                let (a, b) = (*start, *end);
                match res.unwrap_or(default) {
                    _ if a == b => vec![a],
                    Resolution::Step(step) => {
                        let n = ((b - a) / step + 1e-9).floor() + 1.0;
                        if n > MAX_VALUES as f64 {
                            return Err(too_many(n));
                        }
                        if n < 2.0 {
                            return Err(err(format!(
                                "`{a}..{b}:{step}`: the step is longer than the range, which \
                                 leaves one value (give `{a}` alone, or a step of at most {})",
                                b - a
                            )));
                        }
                        let mut v: Vec<f64> =
                            (0..n as usize).map(|i| tidy(a + i as f64 * step)).collect();
                        if let Some(last) = v.last_mut() {
                            if (*last - b).abs() <= 1e-9 * step {
                                *last = b;
                            }
                        }
                        v
                    }
                    Resolution::Count(n) => {
                        if n > MAX_VALUES {
                            return Err(too_many(n as f64));
                        }
                        if n == 1 {
                            return Err(err(format!(
                                "`{a}..{b}/1`: one value cannot span a range (give `{a}` alone, \
                                 or a count of at least 2)"
                            )));
                        }
                        let mut v: Vec<f64> = (0..n)
                            .map(|i| tidy(a + (b - a) * i as f64 / (n - 1) as f64))
                            .collect();
                        v[n - 1] = b;
                        v
                    }
                }
            }
            RangeSpec::Log { start, end, count } => {
                let n = count.unwrap_or(match default {
                    Resolution::Count(n) => n,
                    Resolution::Step(_) => 5,
                });
                if n > MAX_VALUES {
                    return Err(too_many(n as f64));
                }
                let (a, b) = (*start, *end);
                if a == b || n == 1 {
                    if a != b {
                        return Err(err(format!(
                            "`log:{a}..{b}/1`: one value cannot span a range"
                        )));
                    }
                    vec![a]
                } else {
                    let r = (b / a).ln();
                    let mut v: Vec<f64> = (0..n)
                        .map(|i| tidy(a * (r * i as f64 / (n - 1) as f64).exp()))
                        .collect();
                    v[0] = a;
                    v[n - 1] = b;
                    v
                }
            }
        };
        if v.is_empty() {
            return Err(err("no values".into()));
        }
        Ok(v)
    }
}

/// `KEY=RANGE` of `--axis`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct KeyRange {
    /// A scenario key (`soil.cone.shear_modulus_pa`) or paper symbol (`m_f`).
    pub(crate) key: String,
    /// Its values.
    pub(crate) range: RangeSpec,
}

impl FromStr for KeyRange {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (key, range) = s.split_once('=').ok_or_else(|| {
            format!(
                "`{s}`: expected KEY=RANGE, e.g. `soil.cone.shear_modulus_pa=1e7..4e7/4` or \
                 `m_f=300,385,450`"
            )
        })?;
        let key = key.trim();
        if key.is_empty() {
            return Err(format!("`{s}`: the KEY before `=` is empty"));
        }
        let range = range.parse().map_err(|e: RangeError| e.to_string())?;
        Ok(KeyRange {
            key: key.to_string(),
            range,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vals(text: &str, default: Resolution) -> Vec<f64> {
        text.parse::<RangeSpec>()
            .unwrap()
            .values("--x", default)
            .unwrap()
    }

    #[test]
    fn step_includes_the_end_when_it_lands() {
        let v = vals("30..60:0.5", Resolution::Count(3));
        assert_eq!(v.len(), 61);
        assert_eq!((v[0], v[1], v[60]), (30.0, 30.5, 60.0));
        let v = vals("20..20.35:0.1", Resolution::Count(3));
        assert_eq!(v, [20.0, 20.1, 20.2, 20.3]);
        let v = vals("0..0.3:0.1", Resolution::Count(3));
        assert_eq!(v, [0.0, 0.1, 0.2, 0.3], "the end lands within 1e-9");
        let v = vals("0..3000:100", Resolution::Count(3));
        assert_eq!((v.len(), v[30]), (31, 3000.0));
    }

    #[test]
    fn bare_range_takes_the_flag_default() {
        assert_eq!(vals("30..60", Resolution::Step(0.5)).len(), 61);
        assert_eq!(vals("1..2", Resolution::Count(3)), [1.0, 1.5, 2.0]);
        assert_eq!(vals("5..5", Resolution::Count(3)), [5.0]);
    }

    #[test]
    fn count_and_log_spacing() {
        let v = vals("30..60/61", Resolution::Step(7.0));
        assert_eq!((v.len(), v[1], v[60]), (61, 30.5, 60.0));
        let v = vals("log:2.5e7..1.5e8/5", Resolution::Step(1.0));
        assert_eq!(v.len(), 5);
        assert_eq!((v[0], v[4]), (2.5e7, 1.5e8));
        for w in v.windows(3) {
            assert!((w[1] / w[0] - w[2] / w[1]).abs() < 1e-9, "{v:?}");
        }
        assert_eq!(vals("log:1..100", Resolution::Count(3)), [1.0, 10.0, 100.0]);
    }

    #[test]
    fn single_values_and_lists() {
        assert_eq!(vals("250", Resolution::Step(1.0)), [250.0]);
        assert_eq!(
            vals("54, 35,51,35", Resolution::Step(1.0)),
            [35.0, 51.0, 54.0]
        );
        assert_eq!(vals("-1e7,4e7", Resolution::Step(1.0)), [-1e7, 4e7]);
        assert_eq!(
            vals("-10..10:10", Resolution::Step(1.0)),
            [-10.0, 0.0, 10.0]
        );
    }

    #[test]
    fn errors_say_what_and_show_the_forms() {
        for (text, says) in [
            ("30..", "the end `` is not a number"),
            ("abc", "`abc` is not a number"),
            ("60..30", "below the start"),
            ("30..60:0", "step after `:` must be above 0"),
            ("30..60/0", "at least 1"),
            ("log:0..10/3", "start above 0"),
            ("log:1..10:2", "not a step"),
            ("", "empty"),
            ("1,inf", "not a finite number"),
        ] {
            let e = text.parse::<RangeSpec>().unwrap_err().to_string();
            assert!(e.contains(says), "{text}: {e}");
            assert!(e.contains("30..60:0.5") && e.contains("log:"), "{e}");
        }
        // A step longer than its range left one value, silently (`--freq 30..60:100` mapped
        // 30 Hz alone).
        let e = "30..60:100"
            .parse::<RangeSpec>()
            .unwrap()
            .values("--freq", Resolution::Step(0.5))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("--freq: `30..60:100`: the step is longer than the range")
                && e.contains("a step of at most 30"),
            "{e}"
        );
        // A default resolution that gives too many values is only known with the flag.
        let spec: RangeSpec = "0..1".parse().unwrap();
        let e = spec
            .values("--freq", Resolution::Step(1e-9))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("--freq: ") && e.contains("100000"), "{e}");
        let spec: RangeSpec = "1..2/1".parse().unwrap();
        assert!(spec
            .values("--load", Resolution::Step(1.0))
            .unwrap_err()
            .to_string()
            .contains("--load"));
    }

    /// Issue 12: `30..60/1e12` must be refused when it is parsed, not after a grid of 1e12
    /// values has been asked for.
    #[test]
    fn absurd_counts_and_steps_are_refused_at_parse_time() {
        for text in [
            "30..60/1e12",
            "30..60/1000000000000",
            "log:1..2/1e9",
            "30..60:1e-9",
        ] {
            let e = text.parse::<RangeSpec>().unwrap_err().to_string();
            assert!(e.contains("more than the 100000"), "{text}: {e}");
        }
        assert_eq!(vals("0..1/1e1", Resolution::Step(1.0)).len(), 10);
        assert!("30..60/2.5".parse::<RangeSpec>().is_err());
    }

    #[test]
    fn key_ranges() {
        let k: KeyRange = "m_f=300,400".parse().unwrap();
        assert_eq!(k.key, "m_f");
        assert_eq!(k.range, RangeSpec::List(vec![300.0, 400.0]));
        assert!("m_f".parse::<KeyRange>().unwrap_err().contains("KEY=RANGE"));
        assert!("=1".parse::<KeyRange>().unwrap_err().contains("empty"));
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_module_docs() {
        use crate::range::{RangeSpec, Resolution};
        let spec: RangeSpec = "30..32:0.5".parse().unwrap();
        assert_eq!(
            spec.values("--freq", Resolution::Step(1.0)).unwrap(),
            [30.0, 30.5, 31.0, 31.5, 32.0]
        );
        let spec: RangeSpec = "log:1e7..1e9/3".parse().unwrap();
        assert_eq!(
            spec.values("--soil-stiffness", Resolution::Count(5))
                .unwrap(),
            [1e7, 1e8, 1e9]
        );
    }
}
