//! Why a comparison or a fit could not be made: what was wrong, where, and what was expected.

use thiserror::Error;

use super::fit::FitParam;
use crate::modes::ClassifyError;
use crate::scenario::params::ParamError;
use crate::simulate::SimError;

/// Why a comparison could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CompareError {
    /// The window is unusable.
    #[error("field window: {0}")]
    Window(#[from] WindowError),
    /// The simulation failed.
    #[error("simulation: {0}")]
    Sim(#[from] SimError),
    /// A fit could not start, or found nothing.
    #[error("fit: {0}")]
    Fit(#[from] FitError),
}

/// What is wrong with a [`FieldWindow`](super::compare::FieldWindow).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum WindowError {
    /// A channel's length is not the time axis's.
    #[error("{channel} has {samples} samples, expected {expected} (one per time sample)")]
    Length {
        /// The channel (`angle_rad`, `freq_hz`, `exciter_force_n`, `soil_force_n`).
        channel: &'static str,
        /// Its samples.
        samples: usize,
        /// Samples of the time axis.
        expected: usize,
    },
    /// Fewer than 16 samples.
    #[error("{samples} samples; expected at least 16 (a window of several exciter periods)")]
    TooFewSamples {
        /// The samples given.
        samples: usize,
    },
    /// A time that is not finite or does not increase.
    #[error(
        "time {time_s} s at sample {index} does not increase; expected strictly increasing times"
    )]
    TimeNotIncreasing {
        /// The sample.
        index: usize,
        /// Its time, s.
        time_s: f64,
    },
    /// A sample without an exciter angle.
    #[error(
        "no exciter angle at t = {time_s} s; expected the angle at every sample (a gap in the \
         proximity pulses?)"
    )]
    NoAngle {
        /// The sample's time, s.
        time_s: f64,
    },
    /// The mean exciter frequency is not positive.
    #[error("mean exciter frequency {freq_hz} Hz; expected a positive frequency")]
    Frequency {
        /// The mean frequency, Hz.
        freq_hz: f64,
    },
    /// Shorter than two exciter periods.
    #[error("{periods:.2} exciter periods long; expected at least 2 (better 10 or more)")]
    TooShort {
        /// Its length in exciter periods.
        periods: f64,
    },
    /// More than half of the soil-force samples are missing.
    #[error("more than half of the soil-force samples are missing; expected a measured F_b")]
    SoilForceMissing {
        /// The finite soil-force samples.
        finite: usize,
        /// All samples.
        samples: usize,
    },
    /// A hold-down force that is negative or not finite.
    #[error("hold-down force {hold_down_n} N; expected a finite force >= 0 N")]
    HoldDown {
        /// The force given, N.
        hold_down_n: f64,
    },
    /// The sensor rows' positions of a [`PitchWindow`](super::compare::PitchWindow) are not
    /// finite.
    #[error(
        "front row at x = {front_x_m} m, rear row at x = {rear_x_m} m; expected the finite \
         positions of the plate's front and rear sensors from the exciter axis"
    )]
    Rows {
        /// The front row's position, m.
        front_x_m: f64,
        /// The rear row's position, m.
        rear_x_m: f64,
    },
    /// More than half of the pitch samples are missing.
    #[error(
        "more than half of the pitch samples are missing ({finite} of {samples}); expected the \
         plate's pitch from at least three plate sensors"
    )]
    PitchMissing {
        /// The finite pitch samples.
        finite: usize,
        /// All samples.
        samples: usize,
    },
    /// The steady state of the window's parameters could not be classified.
    #[error("the simulation of the window's parameters failed: {0}")]
    Classify(ClassifyError),
}

/// Why a fit could not start or found nothing.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FitError {
    /// No parameter to fit.
    #[error("no parameters to fit; expected some of k_e, c_e, k_p, m_a, phase_offset, x_e, h_e")]
    NoParameters,
    /// A parameter listed twice.
    #[error("{0} is listed twice")]
    ListedTwice(FitParam),
    /// A bound factor that is not above 1.
    #[error("bound factor {0}; expected a number above 1")]
    BoundFactor(f64),
    /// The start parameters (the scenario's, with the window's frequency and load) are invalid.
    #[error("start: {0}")]
    Start(ParamError),
    /// `k_p` is to be fitted but infinite in the start.
    #[error(
        "k_p is infinite (elastic soil) in the start; expected a finite k_p to start from, e.g. \
         2e8 N/m"
    )]
    ElasticStart,
    /// A lever arm is to be fitted on the vertical model, which has none.
    #[error(
        "{0} is a lever arm of the rocking model; expected a fit on the rocking model \
         (`fit_rocking`, the CLI's --model rocking) to fit it: the vertical model has no pitch"
    )]
    NeedsRocking(FitParam),
    /// The measured pitch is zero throughout (a fit on the rocking model needs it).
    #[error(
        "the measured pitch acceleration is zero throughout the window; expected the plate's \
         pitch from its front and rear sensors to fit the rocking model"
    )]
    NoPitch,
    /// The measured soil force never rises above 0 N.
    #[error("the measured soil force never rises above 0 N in the window; expected contact")]
    NoContact,
    /// No start gave a simulation to compare.
    #[error(
        "the simulation failed from every start; check the start parameters (first failure: {})",
        first_failure(.first)
    )]
    EveryStartFailed {
        /// The first failure of a trial point, if one failed with an error.
        first: Option<Box<TrialFailure>>,
    },
}

/// Why one trial point of a fit could not be compared.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TrialFailure {
    /// Its parameters are out of range.
    #[error(transparent)]
    Params(ParamError),
    /// Its simulation or alignment failed.
    #[error(transparent)]
    Compare(CompareError),
}

fn first_failure(first: &Option<Box<TrialFailure>>) -> String {
    match first {
        Some(e) => e.to_string(),
        None => "the simulated force was not finite at the window's samples".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::compare::{compare, CompareOptions, FieldWindow};
    use crate::field::fit::{fit, FitOptions};
    use crate::ode::Tolerances;
    use crate::scenario::params::ModelParams;
    use crate::Scenario;

    fn frame3() -> (ModelParams, FieldWindow) {
        let p = Scenario::bundled("frame3").unwrap().params;
        let w = FieldWindow::from_model(&p, 2.0, 0.2, 3200.0, Tolerances::default()).unwrap();
        (p, w)
    }

    fn window_error(edit: impl FnOnce(&mut FieldWindow)) -> WindowError {
        let (p, mut w) = frame3();
        edit(&mut w);
        match compare(&p, &w, &CompareOptions::default()) {
            Err(CompareError::Window(e)) => e,
            other => panic!("expected a window error, got {other:?}"),
        }
    }

    fn fit_error(
        edit: impl FnOnce(&mut ModelParams, &mut FieldWindow, &mut FitOptions),
    ) -> FitError {
        let (mut p, mut w) = frame3();
        let mut opts = FitOptions::default();
        edit(&mut p, &mut w, &mut opts);
        match fit(&p, &w, &opts, ()) {
            Err(CompareError::Fit(e)) => e,
            other => panic!("expected a fit error, got {other:?}"),
        }
    }

    /// Each thing wrong with a window is its own variant, with the sample, time or value.
    #[test]
    fn a_bad_window_says_which_sample_and_value() {
        let e = window_error(|w| _ = w.freq_hz.pop());
        assert!(
            matches!(e, WindowError::Length { channel: "freq_hz", samples, expected } if samples + 1 == expected),
            "{e:?}"
        );
        let e = window_error(|w| {
            for c in [&mut w.time_s, &mut w.angle_rad, &mut w.freq_hz] {
                c.truncate(10);
            }
            w.exciter_force_n.truncate(10);
            w.soil_force_n.truncate(10);
        });
        assert_eq!(e, WindowError::TooFewSamples { samples: 10 });
        let e = window_error(|w| w.time_s[3] = w.time_s[2]);
        assert!(
            matches!(e, WindowError::TimeNotIncreasing { index: 3, .. }),
            "{e:?}"
        );
        let e = window_error(|w| w.angle_rad[5] = f64::NAN);
        assert!(
            matches!(e, WindowError::NoAngle { time_s } if time_s > 0.0),
            "{e:?}"
        );
        let e = window_error(|w| w.freq_hz.iter_mut().for_each(|f| *f = 0.0));
        assert_eq!(e, WindowError::Frequency { freq_hz: 0.0 });
        let e = window_error(|w| {
            let n = 64;
            for c in [&mut w.time_s, &mut w.angle_rad, &mut w.freq_hz] {
                c.truncate(n);
            }
            w.exciter_force_n.truncate(n);
            w.soil_force_n.truncate(n);
        });
        assert!(
            matches!(e, WindowError::TooShort { periods } if periods < 2.0),
            "{e:?}"
        );
        let e = window_error(|w| {
            let n = w.soil_force_n.len();
            w.soil_force_n[..3 * n / 4]
                .iter_mut()
                .for_each(|f| *f = f64::NAN);
        });
        assert!(
            matches!(e, WindowError::SoilForceMissing { finite, samples } if finite < samples / 2),
            "{e:?}"
        );
        let e = window_error(|w| w.hold_down_n = Some(-1.0));
        assert_eq!(e, WindowError::HoldDown { hold_down_n: -1.0 });
        // A window that is fine, whose simulation exceeds its step budget.
        let (p, w) = frame3();
        let mut opts = CompareOptions::default();
        opts.tol.max_steps_per_period = 1;
        let e = compare(&p, &w, &opts).unwrap_err();
        assert!(
            matches!(e, CompareError::Window(WindowError::Classify(_))),
            "{e:?}"
        );
        assert!(
            e.to_string()
                .starts_with("field window: the simulation of the window's parameters failed: "),
            "{e}"
        );
    }

    /// Each reason a fit cannot start, or ends with nothing, is its own variant.
    #[test]
    fn a_fit_that_cannot_start_says_which_parameter_or_value() {
        use crate::field::fit::FitParam;
        let e = fit_error(|_, _, o| o.params.clear());
        assert_eq!(e, FitError::NoParameters);
        let e = fit_error(|_, _, o| o.params = vec![FitParam::SoilDamping, FitParam::SoilDamping]);
        assert_eq!(e, FitError::ListedTwice(FitParam::SoilDamping));
        assert_eq!(e.to_string(), "c_e is listed twice");
        let e = fit_error(|_, _, o| o.bound_factor = 1.0);
        assert_eq!(e, FitError::BoundFactor(1.0));
        let e = fit_error(|p, _, _| p.soil.stiffness_n_per_m = -1.0);
        assert!(matches!(e, FitError::Start(_)), "{e:?}");
        let e = fit_error(|p, _, _| p.soil.plastic_stiffness_n_per_m = None);
        assert_eq!(e, FitError::ElasticStart);
        let e = fit_error(|_, w, _| w.soil_force_n.iter_mut().for_each(|f| *f = 0.0));
        assert_eq!(e, FitError::NoContact);
        let e = fit_error(|_, _, o| o.compare.tol.max_steps_per_period = 1);
        match &e {
            FitError::EveryStartFailed { first: Some(f) } => {
                assert!(
                    matches!(**f, TrialFailure::Compare(CompareError::Sim(_))),
                    "{f:?}"
                )
            }
            other => panic!("expected every start to fail with a simulation error: {other:?}"),
        }
        assert!(e.to_string().contains("(first failure: "), "{e}");
    }
}
