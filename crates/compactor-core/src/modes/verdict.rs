//! The verdict stage: the label of a run without an orbit, from the exponent, the closed-curve
//! test and an unstable orbit with a complex pair.

use super::decision::{Decision, NoOrbit, OrbitFacts};
use super::lyapunov::LyapunovEstimate;
use super::{ClassifyOptions, Mode};

/// The evidence the verdict weighs.
pub(super) struct Weighed {
    /// The largest Lyapunov exponent, where computed.
    pub(super) exponent: Option<LyapunovEstimate>,
    /// The closed curve of the stroboscopic points (thickness, largest gap), where found.
    pub(super) curve: Option<(f64, f64)>,
    /// Stroboscopic points the curve test saw.
    pub(super) points: usize,
    /// An unstable orbit whose leading multipliers are a complex pair.
    pub(super) torus: Option<OrbitFacts>,
    /// Periods run.
    pub(super) periods: u64,
    /// Why no orbit was taken.
    pub(super) no_orbit: NoOrbit,
}

/// Chaotic for a positive exponent (beyond one more error where a closed curve argues against
/// it); quasi-periodic for a complex unstable orbit with an exponent not positive, or a closed
/// curve; unresolved otherwise.
pub(super) fn verdict(w: Weighed, opts: &ClassifyOptions) -> (Mode, Decision) {
    let p_max = opts.p_max;
    let positive = |e: &LyapunovEstimate| {
        e.is_positive(opts)
            && (w.curve.is_none() || e.per_s > (opts.lyapunov_sigmas + 1.0) * e.error_per_s)
    };
    match w.exponent {
        Some(e) if positive(&e) => (
            Mode::Chaotic,
            Decision::ChaoticByExponent { p_max, exponent: e },
        ),
        Some(e) if w.torus.is_some() && e.per_s <= opts.lyapunov_sigmas * e.error_per_s => (
            Mode::QuasiPeriodic,
            Decision::TorusAroundOrbit {
                orbit: w.torus.unwrap(),
                exponent: e,
            },
        ),
        Some(e) if w.curve.is_some() => {
            let (thickness, gap_rad) = w.curve.unwrap();
            (
                Mode::QuasiPeriodic,
                Decision::ClosedCurve {
                    p_max,
                    thickness,
                    gap_rad,
                    points: w.points,
                    exponent: e,
                    positive_beyond: e.is_positive(opts).then_some(opts.lyapunov_sigmas),
                },
            )
        }
        exponent => (
            Mode::Unresolved,
            Decision::Unresolved {
                p_max,
                periods: w.periods,
                no_orbit: w.no_orbit,
                exponent,
            },
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn weighed(exponent: Option<(f64, f64)>) -> Weighed {
        Weighed {
            exponent: exponent.map(|(per_s, error_per_s)| LyapunovEstimate {
                per_s,
                error_per_s,
                periods: 3000,
            }),
            curve: None,
            points: 3000,
            torus: None,
            periods: 12000,
            no_orbit: NoOrbit::NotTried,
        }
    }

    const TORUS: OrbitFacts = OrbitFacts {
        period: 1,
        modulus: 1.01,
        arg_deg: 60.0,
    };

    #[test]
    fn a_positive_exponent_is_chaos_unless_a_closed_curve_asks_for_one_more_error() {
        let opts = ClassifyOptions::default();
        let s = opts.lyapunov_sigmas;
        // Positive beyond `s` errors but not beyond `s + 1`.
        let between = Some((5.0, 5.0 / (s + 0.5)));
        assert_eq!(verdict(weighed(between), &opts).0, Mode::Chaotic);
        let on_curve = Weighed {
            curve: Some((1e-3, 0.1)),
            ..weighed(between)
        };
        let (mode, d) = verdict(on_curve, &opts);
        assert_eq!(mode, Mode::QuasiPeriodic);
        assert!(matches!(d, Decision::ClosedCurve { positive_beyond: Some(x), .. } if x == s));
        let clear = Weighed {
            curve: Some((1e-3, 0.1)),
            ..weighed(Some((5.0, 5.0 / (s + 2.0))))
        };
        assert_eq!(verdict(clear, &opts).0, Mode::Chaotic);
    }

    #[test]
    fn an_unstable_complex_orbit_with_a_zero_exponent_is_a_torus() {
        let opts = ClassifyOptions::default();
        let w = Weighed {
            torus: Some(TORUS),
            ..weighed(Some((0.01, 0.05)))
        };
        let (mode, d) = verdict(w, &opts);
        assert_eq!(mode, Mode::QuasiPeriodic);
        assert_eq!(
            d,
            Decision::TorusAroundOrbit {
                orbit: TORUS,
                exponent: LyapunovEstimate {
                    per_s: 0.01,
                    error_per_s: 0.05,
                    periods: 3000
                }
            }
        );
    }

    #[test]
    fn no_positive_exponent_and_no_torus_is_unresolved_and_says_so() {
        let opts = ClassifyOptions::default();
        let (mode, d) = verdict(weighed(Some((-0.5, 0.1))), &opts);
        assert_eq!(mode, Mode::Unresolved);
        assert_eq!(
            d.to_string(),
            format!(
                "no orbit up to period {} after 12000 periods; Lyapunov exponent -0.500 ± 0.100 1/s is not positive beyond its error",
                opts.p_max
            )
        );
        let (mode, d) = verdict(weighed(None), &opts);
        assert_eq!(mode, Mode::Unresolved);
        assert!(d.to_string().ends_with("no Lyapunov exponent computed"));
    }
}
