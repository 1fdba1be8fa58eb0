//! [`ClassifyOptions`]: the classifier's settings, each with its default.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::orbits::shooting::ShootingOptions;

/// Settings of the steady-state classification. See [`Default`] for the values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClassifyOptions {
    /// Periods dropped before the long-time-stepping classification takes any sample (the
    /// recurrence test, the Lyapunov exponent, the figures of a cell without an orbit).
    /// Default 100.
    pub transient_periods: u64,
    /// Periods run before the first look for a periodic orbit (at most `transient_periods`).
    /// It can start before the transient is over: an orbit is taken only when the run follows
    /// its linearisation and its figures are the orbit's own, so a transient that has not died
    /// yet cannot enter them. Default 30.
    pub search_after_periods: u64,
    /// Periods per chunk between period checks. Default 25.
    pub chunk_periods: u64,
    /// Most periods of the run from rest (transient included) before a cell without an orbit is
    /// decided by its Lyapunov exponent. Default 2000. Not the cell's whole budget: the
    /// exponent's own window (`lyapunov_periods`, growing up to `lyapunov_max_periods` while
    /// inconclusive, for the run and again for its partner) and Newton's attempts
    /// (`max_shooting_periods`)
    /// come on top; [`SteadyState::periods_run`](super::SteadyState::periods_run) says
    /// what a cell took.
    pub max_periods: u64,
    /// Largest period looked for. Default 32.
    pub p_max: usize,
    /// Samples must repeat to this fraction of each component's cycle amplitude. Default 1e-5.
    #[serde(with = "crate::serde_float")]
    pub rel_tol: f64,
    /// The window spans at least this many repetitions of the period. Default 3.
    pub repeats: usize,
    /// ... and at least this many samples. Default 24.
    pub min_window: usize,
    /// Periods of Lyapunov estimation for cells without a period (0 = none). Default 300.
    pub lyapunov_periods: u64,
    /// Initial separation of the Lyapunov partner, relative to the component scales. Default 1e-7.
    #[serde(with = "crate::serde_float")]
    pub lyapunov_d0: f64,
    /// An exponent must lie above this, 1/s, to count as positive. Default 0.
    #[serde(with = "crate::serde_float")]
    pub lyapunov_threshold_per_s: f64,
    /// ... and above this many of its standard errors. Default 2.
    #[serde(with = "crate::serde_float")]
    pub lyapunov_sigmas: f64,
    /// An exponent within `lyapunov_sigmas` errors of 0 counts as zero (a torus) when its error
    /// is at most this, 1/s (and the window stops growing). Default 0.1.
    #[serde(with = "crate::serde_float")]
    pub lyapunov_zero_per_s: f64,
    /// While the exponent is neither positive, zero nor negative beyond its error (and, where the
    /// stroboscopic points lie on a closed curve, while it is positive beyond `lyapunov_sigmas`
    /// errors but not one more), its window grows by `lyapunov_periods` up to this many periods.
    /// Default 20000.
    pub lyapunov_max_periods: u64,
    /// After this many periods without a near recurrence, a clearly positive exponent (beyond
    /// `lyapunov_sigmas + 1` errors over `lyapunov_periods`) labels the cell chaotic without
    /// waiting for `max_periods` (0: never early); the run is then watched up to
    /// `chaos_horizon_periods`, so a chaotic transient that ends later is still seen. Default 500.
    pub early_chaos_periods: u64,
    /// The horizon of chaos, in periods of the run: a run the exponent finds chaotic is watched
    /// up to here (its stroboscopic samples, for the recurrence of a settled orbit), and one that
    /// settles onto a stable orbit before it is labelled by the orbit, with the length of its
    /// chaotic transient. Default 2000, as `max_periods`: every label without a period is
    /// decided over the same stretch of the run from rest (docs/model.md says what it misses).
    pub chaos_horizon_periods: u64,
    /// Periods run after the transient before the first look for an orbit. Default 8.
    pub probe_periods: u64,
    /// Samples `p` periods apart that agree to this fraction of the scale make `p` a candidate
    /// for Newton's method. Default 0.05.
    #[serde(with = "crate::serde_float")]
    pub loose_tol: f64,
    /// Most Newton attempts per cell (0: long time stepping only). Default 6.
    pub max_shooting_attempts: u32,
    /// No new Newton attempt once the attempts of a cell have integrated this many periods.
    /// Default 600.
    pub max_shooting_periods: u64,
    /// Newton's settings.
    pub shooting: ShootingOptions,
}

impl Default for ClassifyOptions {
    fn default() -> Self {
        Self {
            transient_periods: 100,
            search_after_periods: 30,
            chunk_periods: 25,
            max_periods: 2000,
            p_max: 32,
            rel_tol: 1e-5,
            repeats: 3,
            min_window: 24,
            lyapunov_periods: 300,
            lyapunov_d0: 1e-7,
            lyapunov_threshold_per_s: 0.0,
            lyapunov_sigmas: 2.0,
            lyapunov_zero_per_s: 0.1,
            lyapunov_max_periods: 20000,
            early_chaos_periods: 500,
            chaos_horizon_periods: 2000,
            probe_periods: 8,
            loose_tol: 0.05,
            max_shooting_attempts: 6,
            max_shooting_periods: 600,
            shooting: ShootingOptions::default(),
        }
    }
}

/// A classification setting out of its range ([`ClassifyOptions::validate`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field} = {value}: expected {expected}")]
pub struct OptionsError {
    /// The setting, e.g. `max_periods`.
    pub field: &'static str,
    /// Its value, as written in the error.
    pub value: String,
    /// What it accepts.
    pub expected: String,
}

impl ClassifyOptions {
    /// The largest period [`p_max`](Self::p_max) may ask for: the period test keeps a window of
    /// `repeats * p_max` samples per cell.
    pub(crate) const MAX_P: usize = 1000;

    /// Checks the settings a front end or a file can set wrongly: the error names the setting,
    /// its value and what it accepts.
    ///
    /// ```
    /// use compactor_core::modes::ClassifyOptions;
    /// assert!(ClassifyOptions::default().validate().is_ok());
    /// let short = ClassifyOptions { max_periods: 50, ..Default::default() };
    /// let e = short.validate().unwrap_err().to_string();
    /// assert_eq!(e, "max_periods = 50: expected more than transient_periods (100)");
    /// ```
    pub fn validate(&self) -> Result<(), OptionsError> {
        let bad = |field, value: String, expected: String| {
            Err(OptionsError {
                field,
                value,
                expected,
            })
        };
        if self.max_periods <= self.transient_periods {
            return bad(
                "max_periods",
                self.max_periods.to_string(),
                format!("more than transient_periods ({})", self.transient_periods),
            );
        }
        if !(1..=Self::MAX_P).contains(&self.p_max) {
            return bad(
                "p_max",
                self.p_max.to_string(),
                format!("1 to {}", Self::MAX_P),
            );
        }
        for (field, v) in [("chunk_periods", self.chunk_periods)] {
            if v == 0 {
                return bad(field, "0".into(), "at least 1".into());
            }
        }
        for (field, v) in [
            ("rel_tol", self.rel_tol),
            ("lyapunov_d0", self.lyapunov_d0),
            ("loose_tol", self.loose_tol),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return bad(field, format!("{v:?}"), "a finite value > 0".into());
            }
        }
        for (field, v) in [
            ("lyapunov_threshold_per_s", self.lyapunov_threshold_per_s),
            ("lyapunov_sigmas", self.lyapunov_sigmas),
            ("lyapunov_zero_per_s", self.lyapunov_zero_per_s),
        ] {
            if v.is_nan() {
                return bad(field, "NaN".into(), "a number".into());
            }
        }
        Ok(())
    }

    /// Samples needed to test period `p`.
    pub(crate) fn window(&self, p: usize) -> usize {
        (self.repeats * p).max(self.min_window)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every field, the infinities and NaN among them, comes back from JSON as it went in
    /// (NaN compared as NaN), and an unknown setting is refused rather than dropped.
    #[test]
    fn options_round_trip_through_json_with_non_finite_values() {
        let opts = ClassifyOptions {
            max_periods: 1234,
            lyapunov_threshold_per_s: f64::NEG_INFINITY,
            lyapunov_zero_per_s: f64::INFINITY,
            lyapunov_sigmas: f64::NAN,
            p_max: 7,
            ..ClassifyOptions::default()
        };
        let json = serde_json::to_string(&opts).unwrap();
        let back: ClassifyOptions = serde_json::from_str(&json).unwrap();
        assert!(back.lyapunov_sigmas.is_nan(), "{json}");
        let same = |o: ClassifyOptions| ClassifyOptions {
            lyapunov_sigmas: 0.0,
            ..o
        };
        assert_eq!(same(back), same(opts), "{json}");
        let d = ClassifyOptions::default();
        let back: ClassifyOptions =
            serde_json::from_str(&serde_json::to_string(&d).unwrap()).unwrap();
        assert_eq!(back, d);
        let extra = json.replacen('{', "{\"search_after\":3,", 1);
        let e = serde_json::from_str::<ClassifyOptions>(&extra).unwrap_err();
        assert!(
            e.to_string().contains("unknown field `search_after`"),
            "{e}"
        );
    }

    #[test]
    fn a_setting_out_of_range_names_itself() {
        let cases = [
            (
                ClassifyOptions {
                    p_max: 0,
                    ..Default::default()
                },
                "p_max = 0: expected 1 to 1000",
            ),
            (
                ClassifyOptions {
                    rel_tol: f64::INFINITY,
                    ..Default::default()
                },
                "rel_tol = inf: expected a finite value > 0",
            ),
            (
                ClassifyOptions {
                    lyapunov_sigmas: f64::NAN,
                    ..Default::default()
                },
                "lyapunov_sigmas = NaN: expected a number",
            ),
        ];
        for (o, want) in cases {
            assert_eq!(o.validate().unwrap_err().to_string(), want);
        }
    }
}
