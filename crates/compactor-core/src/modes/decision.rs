//! [`Decision`]: how a cell's label was decided, as data; its `Display` is the cell's note.

use std::fmt;

use super::orbit_search::OrbitSearch;
use super::LyapunovEstimate;
use crate::model::HybridModel;
use crate::orbits::shooting::PeriodicOrbit;

/// How the classifier decided a cell's label: the evidence, with the figures the note cites.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Decision {
    /// A stable orbit closed by Newton's method, and the run from rest goes to it (no note).
    OrbitReached,
    /// A period confirmed by long time stepping where no orbit was taken.
    PeriodConfirmed {
        /// The period, in exciter periods.
        period: u32,
        /// Why no orbit was taken.
        no_orbit: NoOrbit,
    },
    /// A period (possibly above `p_max`) in the time-stepping samples, closed by Newton.
    LongPeriodReached {
        /// The period, in exciter periods.
        period: u32,
        /// The longest period the fast search looks for.
        p_max: usize,
        /// Periods run (after the blind start) when it was found.
        periods: u64,
    },
    /// A period to which the run converged during the exponent's window, closed by Newton.
    LongPeriodInWindow {
        /// The period, in exciter periods.
        period: u32,
        /// The longest period the fast search looks for.
        p_max: usize,
        /// The exponent over that window.
        exponent: LyapunovEstimate,
    },
    /// At a bifurcation: a barely stable (or unstable) orbit the run creeps along.
    AtBifurcation {
        /// The orbit.
        orbit: OrbitFacts,
        /// How near the run is to it, relative to the scales (`loose_tol`).
        within: f64,
        /// The exponent, when one was computed.
        exponent: Option<LyapunovEstimate>,
        /// Why no orbit was taken before.
        no_orbit: NoOrbit,
    },
    /// No stable orbit and a positive largest Lyapunov exponent.
    ChaoticByExponent {
        /// The longest period looked for.
        p_max: usize,
        /// The exponent.
        exponent: LyapunovEstimate,
    },
    /// Chaotic (a positive exponent) for a transient, then a stable orbit before the horizon,
    /// closed by Newton.
    SettledAfterChaos {
        /// The orbit's period, in exciter periods.
        period: u32,
        /// Periods of the run before it followed the orbit.
        transient_periods: u32,
        /// The exponent over the chaotic stretch.
        exponent: LyapunovEstimate,
    },
    /// An unstable orbit with a complex leading pair and an exponent that is not positive.
    TorusAroundOrbit {
        /// The unstable orbit.
        orbit: OrbitFacts,
        /// The exponent.
        exponent: LyapunovEstimate,
    },
    /// The stroboscopic points lie on a thin closed curve.
    ClosedCurve {
        /// The longest period looked for.
        p_max: usize,
        /// The curve's thickness relative to its size.
        thickness: f64,
        /// Its largest angular gap, rad.
        gap_rad: f64,
        /// Stroboscopic points tested.
        points: usize,
        /// The exponent.
        exponent: LyapunovEstimate,
        /// `Some(sigmas)` when the exponent is positive beyond `sigmas` errors but not beyond
        /// the one more a closed curve asks for.
        positive_beyond: Option<f64>,
    },
    /// No orbit and no positive exponent.
    Unresolved {
        /// The longest period looked for.
        p_max: usize,
        /// Periods run.
        periods: u64,
        /// Why no orbit was taken.
        no_orbit: NoOrbit,
        /// The exponent, when one was computed.
        exponent: Option<LyapunovEstimate>,
    },
}

/// The figures of an orbit a note cites.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitFacts {
    /// Period, in exciter periods.
    pub period: u32,
    /// Modulus of the leading Floquet multiplier.
    pub modulus: f64,
    /// Its argument, degrees.
    pub arg_deg: f64,
}

impl OrbitFacts {
    pub(super) fn of<P, R, J>(o: &PeriodicOrbit<P, R, J>) -> Self {
        let mu = o.leading();
        Self {
            period: o.period,
            modulus: mu.modulus(),
            arg_deg: mu.arg_rad().to_degrees(),
        }
    }
}

/// Why no orbit was taken (the note's parenthesis).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum NoOrbit {
    /// Nothing was tried, or nothing failed.
    NotTried,
    /// A stable orbit exists but the run from rest does not go to it.
    Elsewhere(OrbitFacts),
    /// The orbit Newton closed is unstable.
    Unstable(OrbitFacts),
    /// Newton's method failed, with its message.
    NewtonFailed(String),
}

impl NoOrbit {
    pub(super) fn of<M: HybridModel<N>, const N: usize>(search: &OrbitSearch<M, N>) -> Self {
        if let Some(o) = &search.elsewhere {
            return NoOrbit::Elsewhere(OrbitFacts::of(o));
        }
        if let Some(o) = &search.unstable {
            return NoOrbit::Unstable(OrbitFacts::of(o));
        }
        match search.last_error() {
            Some(e) => NoOrbit::NewtonFailed(e.to_string()),
            None => NoOrbit::NotTried,
        }
    }
}

impl fmt::Display for NoOrbit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NoOrbit::NotTried => Ok(()),
            NoOrbit::Elsewhere(o) => write!(
                f,
                " (a stable period-{} orbit exists, |μ| = {:.4}, but the run from rest does not go to it)",
                o.period, o.modulus
            ),
            NoOrbit::Unstable(o) => {
                write!(f, " (period-{} orbit unstable, |μ| = {:.4})", o.period, o.modulus)
            }
            NoOrbit::NewtonFailed(e) => write!(f, " ({e})"),
        }
    }
}

/// " is above p_max = P" for a period above `p_max`.
struct Above(u32, usize);

impl fmt::Display for Above {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0 as usize > self.1 {
            write!(f, " is above p_max = {}", self.1)
        } else {
            Ok(())
        }
    }
}

/// The exponent and its error, NaN where none was computed.
fn exp(e: &Option<LyapunovEstimate>) -> (f64, f64) {
    e.map_or((f64::NAN, f64::NAN), |e| (e.per_s, e.error_per_s))
}

impl fmt::Display for Decision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Decision::OrbitReached => Ok(()),
            Decision::PeriodConfirmed { period, no_orbit } => write!(
                f,
                "period {period} confirmed by long time stepping; no Newton orbit{no_orbit}"
            ),
            Decision::LongPeriodReached { period, p_max, periods } => write!(
                f,
                "period {period}{}: the run converged to it by {periods} periods, closed by Newton",
                Above(*period, *p_max)
            ),
            Decision::LongPeriodInWindow { period, p_max, exponent: e } => write!(
                f,
                "period {period}{}: found where the run converged during the Lyapunov window (exponent {:.3} ± {:.3} 1/s), closed by Newton",
                Above(*period, *p_max),
                e.per_s,
                e.error_per_s
            ),
            Decision::AtBifurcation { orbit, within, exponent, no_orbit } => {
                let (per_s, err) = exp(exponent);
                write!(
                    f,
                    "at a bifurcation: the period-{} orbit's leading multiplier is |μ| = {:.5} (1 to within the Jacobian's accuracy) and the run from rest is within {within} of it but creeps (Lyapunov exponent {per_s:.3} ± {err:.3} 1/s){no_orbit}",
                    orbit.period, orbit.modulus
                )
            }
            Decision::ChaoticByExponent { p_max, exponent: e } => write!(
                f,
                "no stable orbit up to period {p_max}; Lyapunov exponent {:.3} ± {:.3} 1/s",
                e.per_s, e.error_per_s
            ),
            Decision::SettledAfterChaos { period, transient_periods, exponent: e } => write!(
                f,
                "period {period} after a chaotic transient of {transient_periods} periods (Lyapunov exponent {:.3} ± {:.3} 1/s over it), closed by Newton",
                e.per_s, e.error_per_s
            ),
            Decision::TorusAroundOrbit { orbit, exponent: e } => write!(
                f,
                "the period-{} orbit is unstable with a complex pair |μ| = {:.4} at {:.1}°, Lyapunov exponent {:.3} ± {:.3} 1/s, not positive: a torus (or a long period locked on it)",
                orbit.period, orbit.modulus, orbit.arg_deg, e.per_s, e.error_per_s
            ),
            Decision::ClosedCurve { p_max, thickness, gap_rad, points, exponent: e, positive_beyond } => {
                write!(
                    f,
                    "no orbit up to period {p_max}; the stroboscopic points lie on a closed curve (thickness {thickness:.1e} of its size, largest gap {gap_rad:.2} rad over {points} periods): a torus; Lyapunov exponent {:.3} ± {:.3} 1/s ",
                    e.per_s, e.error_per_s
                )?;
                match positive_beyond {
                    Some(s) => write!(
                        f,
                        "is positive beyond {s} errors, not beyond the {} that a closed curve asks for",
                        s + 1.0
                    ),
                    None => f.write_str("is not positive beyond its error"),
                }
            }
            Decision::Unresolved { p_max, periods, no_orbit, exponent } => {
                write!(f, "no orbit up to period {p_max} after {periods} periods{no_orbit}; ")?;
                match exponent {
                    Some(e) => write!(
                        f,
                        "Lyapunov exponent {:.3} ± {:.3} 1/s is not positive beyond its error",
                        e.per_s, e.error_per_s
                    ),
                    None => f.write_str("no Lyapunov exponent computed"),
                }
            }
        }
    }
}

impl Decision {
    /// The note of a cell: `None` where the orbit was reached, else the text.
    pub(crate) fn note(&self) -> Option<String> {
        match self {
            Decision::OrbitReached => None,
            d => Some(d.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(per_s: f64, error_per_s: f64) -> LyapunovEstimate {
        LyapunovEstimate {
            per_s,
            error_per_s,
            periods: 300,
        }
    }

    #[test]
    fn notes_read_as_the_cells_wrote_them() {
        let d = Decision::ChaoticByExponent {
            p_max: 24,
            exponent: e(1.23456, 0.1),
        };
        assert_eq!(
            d.to_string(),
            "no stable orbit up to period 24; Lyapunov exponent 1.235 ± 0.100 1/s"
        );
        let d = Decision::PeriodConfirmed {
            period: 3,
            no_orbit: NoOrbit::Unstable(OrbitFacts {
                period: 3,
                modulus: 1.23456,
                arg_deg: 180.0,
            }),
        };
        assert_eq!(
            d.to_string(),
            "period 3 confirmed by long time stepping; no Newton orbit (period-3 orbit unstable, |μ| = 1.2346)"
        );
        let d = Decision::LongPeriodReached {
            period: 40,
            p_max: 24,
            periods: 5000,
        };
        assert_eq!(
            d.to_string(),
            "period 40 is above p_max = 24: the run converged to it by 5000 periods, closed by Newton"
        );
        let d = Decision::ClosedCurve {
            p_max: 24,
            thickness: 0.00123,
            gap_rad: 0.1,
            points: 3000,
            exponent: e(0.5, 0.2),
            positive_beyond: Some(2.0),
        };
        assert!(d.to_string().ends_with(
            "1/s is positive beyond 2 errors, not beyond the 3 that a closed curve asks for"
        ));
        assert!(d.to_string().contains("thickness 1.2e-3 of its size"));
        let d = Decision::Unresolved {
            p_max: 24,
            periods: 12000,
            no_orbit: NoOrbit::NotTried,
            exponent: None,
        };
        assert_eq!(
            d.to_string(),
            "no orbit up to period 24 after 12000 periods; no Lyapunov exponent computed"
        );
        let d = Decision::SettledAfterChaos {
            period: 2,
            transient_periods: 1587,
            exponent: e(3.0, 0.5),
        };
        assert_eq!(
            d.to_string(),
            "period 2 after a chaotic transient of 1587 periods (Lyapunov exponent 3.000 ± 0.500 1/s over it), closed by Newton"
        );
        assert_eq!(Decision::OrbitReached.note(), None);
    }

    /// A decision stored on a steady state is written as its note, word for word, and read
    /// back as the note alone.
    #[test]
    fn a_stored_decision_is_serialised_as_its_note() {
        use crate::modes::{Mode, SteadyState, StopReason};
        let d = Decision::ChaoticByExponent {
            p_max: 24,
            exponent: e(1.23456, 0.1),
        };
        let mut c = SteadyState::empty(Mode::Chaotic, StopReason::MaxPeriods);
        c.set_decision(d.clone());
        assert_eq!(c.decision.as_ref(), Some(&d));
        assert_eq!(c.note.as_deref(), Some(d.to_string().as_str()));
        let json = serde_json::to_value(&c).unwrap();
        assert_eq!(json["note"], d.to_string());
        let back: SteadyState = serde_json::from_value(json).unwrap();
        assert_eq!((back.note, back.decision), (c.note, None));
    }
}
