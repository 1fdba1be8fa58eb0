//! [`Tolerances`]: the integrator's settings, their defaults and the ranges it accepts.

use serde::{Deserialize, Serialize};

use super::dopri5::SolverError;
use super::system::MAX_EVENT_SAMPLES;

/// Integration settings. Every field has a documented default ([`Tolerances::default`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// Relative tolerance of the local error. Default `1e-8`; from [`MIN_TOL`](Self::MIN_TOL)
    /// to [`MAX_TOL`](Self::MAX_TOL).
    #[serde(with = "crate::serde_float")]
    pub rtol: f64,
    /// Absolute tolerance, multiplied by each component's [`System::scale`](super::System::scale). Default `1e-8`;
    /// from [`MIN_TOL`](Self::MIN_TOL) to [`MAX_TOL`](Self::MAX_TOL).
    #[serde(with = "crate::serde_float")]
    pub atol: f64,
    /// Events are located to this width of the bracketing interval, s. Default `1e-12`.
    #[serde(with = "crate::serde_float")]
    pub event_time_tol_s: f64,
    /// Interior points per step at which event functions are checked besides the step's end, so
    /// a double root inside one step (a grazing contact) is not missed. Default 3, at most 16.
    pub event_samples: usize,
    /// Largest step, s. Default `inf` (the driver may set a fraction of the period).
    #[serde(with = "crate::serde_float")]
    pub h_max_s: f64,
    /// Most accepted steps in one call of a driver before it gives up. Default 50 000 000.
    pub max_steps: u64,
    /// Most step attempts (accepted and rejected) in one exciter period before a driver with a
    /// period clock ([`Simulation`](crate::simulate::Simulation)) gives up with
    /// [`SolverError::TooManyStepsPerPeriod`]: a cell that cannot be integrated fails in well
    /// under a second instead of running minutes into `max_steps`. A smooth period takes about
    /// 50 to 100 steps. Default 100 000.
    pub max_steps_per_period: u64,
    /// Events closer together than this count as piling up (Zeno behaviour), s. Default `1e-9`.
    #[serde(with = "crate::serde_float")]
    pub zeno_window_s: f64,
    /// Most events in a row, each within `zeno_window_s` of the previous one, before the run
    /// is declared Zeno (chattering) and stops with an error. Default 100.
    pub max_zeno_events: u32,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: 1e-8,
            event_time_tol_s: 1e-12,
            event_samples: 3,
            h_max_s: f64::INFINITY,
            max_steps: 50_000_000,
            max_steps_per_period: 100_000,
            zeno_window_s: 1e-9,
            max_zeno_events: 100,
        }
    }
}

impl Tolerances {
    /// The smallest `rtol` and `atol` accepted. Below it a tighter tolerance buys nothing: the
    /// embedded error estimate of a step is then near the rounding of its stages (about
    /// `100 ε`, SciPy's floor for the same method), and the event times move by the event
    /// location's own width (`event_time_tol_s`) while the steps keep growing 1.6-fold per
    /// decade.
    pub const MIN_TOL: f64 = 1e-13;
    /// The largest `rtol` and `atol` accepted. Above it the answers change, not only their last
    /// digits: orbit continuation reports folds and period doublings that tighter tolerances do
    /// not find, and maps label cells of robust modes otherwise.
    pub const MAX_TOL: f64 = 1e-4;

    /// Checks every setting against its range; the error names the setting, its value and
    /// what it accepts.
    ///
    /// ```
    /// use compactor_core::ode::Tolerances;
    /// assert!(Tolerances::default().validate().is_ok());
    /// let loose = Tolerances { rtol: 0.5, ..Tolerances::default() };
    /// let e = loose.validate().unwrap_err().to_string();
    /// assert!(e.contains("rtol = 0.5") && e.contains("1e-13 to 1e-4"), "{e}");
    /// ```
    pub fn validate(&self) -> Result<(), SolverError> {
        let bad = |m: String| Err(SolverError::BadTolerances(m));
        for (name, v) in [("rtol", self.rtol), ("atol", self.atol)] {
            if !(Self::MIN_TOL..=Self::MAX_TOL).contains(&v) {
                return bad(format!(
                    "{name} = {v:?}: expected {:e} to {:e}, the range the integrator honours \
                     (default {:e})",
                    Self::MIN_TOL,
                    Self::MAX_TOL,
                    1e-8
                ));
            }
        }
        if !(self.event_time_tol_s > 0.0 && self.event_time_tol_s.is_finite()) {
            return bad(format!(
                "event_time_tol_s = {:?}: expected a finite value > 0",
                self.event_time_tol_s
            ));
        }
        if self.h_max_s.is_nan() || self.h_max_s <= 0.0 {
            return bad(format!("h_max_s = {:?}: expected > 0", self.h_max_s));
        }
        if self.max_steps_per_period == 0 {
            return bad("max_steps_per_period = 0: expected at least 1".into());
        }
        if self.event_samples > MAX_EVENT_SAMPLES {
            return bad(format!(
                "event_samples = {}: expected at most {MAX_EVENT_SAMPLES}",
                self.event_samples
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::Dopri5;

    fn with_rtol(rtol: f64) -> Tolerances {
        Tolerances {
            rtol,
            ..Tolerances::default()
        }
    }

    /// `--rtol 0.5` found folds where the default finds a period doubling, and `--rtol 1e-20`
    /// passed without a word (the absolute tolerance then did all the work).
    #[test]
    fn rtol_and_atol_outside_the_honoured_range_are_refused() {
        for ok in [Tolerances::MIN_TOL, 1e-8, Tolerances::MAX_TOL] {
            assert!(with_rtol(ok).validate().is_ok(), "{ok}");
            assert!(Dopri5::<1>::new(with_rtol(ok)).is_ok(), "{ok}");
        }
        for v in [
            0.5,
            1e-2,
            2e-4,
            1e-20,
            5e-14,
            0.0,
            -1e-8,
            f64::NAN,
            f64::INFINITY,
        ] {
            let e = Dopri5::<1>::new(with_rtol(v)).unwrap_err().to_string();
            assert!(
                e.contains("rtol = ") && e.contains("expected 1e-13 to 1e-4"),
                "{v}: {e}"
            );
            let t = Tolerances {
                atol: v,
                ..Tolerances::default()
            };
            let e = t.validate().unwrap_err().to_string();
            assert!(e.contains(&format!("atol = {v:?}")), "{v}: {e}");
        }
    }

    /// The default `h_max_s` is infinite, which plain JSON writes as `null` and cannot read
    /// back; every setting returns as it went in, and an unknown one is refused.
    #[test]
    fn tolerances_round_trip_through_json_with_non_finite_values() {
        let t = Tolerances {
            rtol: 1e-9,
            h_max_s: f64::INFINITY,
            zeno_window_s: f64::NAN,
            max_steps_per_period: 777,
            ..Tolerances::default()
        };
        let json = serde_json::to_string(&t).unwrap();
        assert!(json.contains(r#""h_max_s":"inf""#), "{json}");
        let back: Tolerances = serde_json::from_str(&json).unwrap();
        assert!(back.zeno_window_s.is_nan());
        assert_eq!(
            Tolerances {
                zeno_window_s: 0.0,
                ..back
            },
            Tolerances {
                zeno_window_s: 0.0,
                ..t
            }
        );
        let d = Tolerances::default();
        let back: Tolerances = serde_json::from_str(&serde_json::to_string(&d).unwrap()).unwrap();
        assert_eq!(back, d);
        let e = serde_json::from_str::<Tolerances>(r#"{"rtol":1e-8,"rtoll":1}"#).unwrap_err();
        assert!(e.to_string().contains("unknown field `rtoll`"), "{e}");
    }

    #[test]
    fn the_other_settings_name_themselves() {
        let cases = [
            (
                Tolerances {
                    event_time_tol_s: 0.0,
                    ..Tolerances::default()
                },
                "event_time_tol_s = 0",
            ),
            (
                Tolerances {
                    h_max_s: f64::NAN,
                    ..Tolerances::default()
                },
                "h_max_s = NaN",
            ),
            (
                Tolerances {
                    max_steps_per_period: 0,
                    ..Tolerances::default()
                },
                "max_steps_per_period = 0",
            ),
            (
                Tolerances {
                    event_samples: 17,
                    ..Tolerances::default()
                },
                "event_samples = 17: expected at most 16",
            ),
        ];
        for (t, want) in cases {
            let e = t.validate().unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        }
    }
}
