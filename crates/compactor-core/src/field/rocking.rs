//! The model against a measurement on the rocking plate (MODEL.md's second model): besides the
//! soil force, the plate's measured pitch and the vertical motion of its front and rear sensors
//! beside the model's, as the paper's orbit figures put front and rear side by side.
//!
//! The measured side is a [`FieldWindow`] with a [`PitchWindow`] on the same samples: the pitch
//! acceleration the plate's four sensors give (front up positive, as field-io reconstructs it)
//! and the downward acceleration at the front and at the rear sensors' row. The model side is
//! the rocking run, aligned to the measured exciter angle as [`compare`](super::compare::compare)
//! aligns the vertical one (the alignment kept is still the one with the smallest soil-force
//! error), sampled there: pitch `−φ1''`, and `z1'' + (x_e + x) φ1''` at each row's `x` from the
//! exciter axis (the axis is `x_e` ahead of the plate's mass centre).

use serde::Serialize;

use super::compare::{
    agreement, best_shift, field_mode, model_params, same_motion, Aligned, CompareError,
    CompareOptions, Comparison, FieldWindow, WindowError, MIN_CLASSIFIED_PERIODS,
};
use crate::field::fit::{fit_model, FitOptions, FitProgress, FitResult};
use crate::model::rocking::{RockingGeometry, RockingRun, RockingState};
use crate::model::HybridModel;
use crate::modes::classify_run;
use crate::scenario::params::ModelParams;
use crate::simulate::{Instants, Observer, SimError, StepView};
use crate::Progress;

/// The measured pitch and the front and rear sensors' vertical motion over the samples of a
/// [`FieldWindow`] (one value per sample; `NaN` in gaps).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PitchWindow {
    /// The plate's pitch acceleration, rad/s², front up positive (MODEL.md's `−φ1''`).
    pub pitch_acc_rad_s2: Vec<f64>,
    /// Downward acceleration of the plate at the front sensors' row, m/s².
    pub front_acc_m_s2: Vec<f64>,
    /// Downward acceleration of the plate at the rear sensors' row, m/s².
    pub rear_acc_m_s2: Vec<f64>,
    /// The front row's position ahead of the exciter axis, m.
    pub front_x_m: f64,
    /// The rear row's position ahead of the exciter axis, m (negative: behind it).
    pub rear_x_m: f64,
}

impl PitchWindow {
    /// Checks lengths (one value per sample of a window of `samples`) and the rows' positions.
    pub fn validate(&self, samples: usize) -> Result<(), CompareError> {
        for (channel, len) in [
            ("pitch_acc_rad_s2", self.pitch_acc_rad_s2.len()),
            ("front_acc_m_s2", self.front_acc_m_s2.len()),
            ("rear_acc_m_s2", self.rear_acc_m_s2.len()),
        ] {
            if len != samples {
                return Err(WindowError::Length {
                    channel,
                    samples: len,
                    expected: samples,
                }
                .into());
            }
        }
        if !(self.front_x_m.is_finite() && self.rear_x_m.is_finite()) {
            return Err(WindowError::Rows {
                front_x_m: self.front_x_m,
                rear_x_m: self.rear_x_m,
            }
            .into());
        }
        let finite = self
            .pitch_acc_rad_s2
            .iter()
            .filter(|v| v.is_finite())
            .count();
        if finite < samples / 2 {
            return Err(WindowError::PitchMissing { finite, samples }.into());
        }
        Ok(())
    }

    /// Every `stride`-th sample, as [`FieldWindow`]'s decimation.
    pub(crate) fn decimated(&self, stride: usize) -> PitchWindow {
        let s = stride.max(1);
        let pick = |v: &[f64]| v.iter().step_by(s).copied().collect::<Vec<_>>();
        PitchWindow {
            pitch_acc_rad_s2: pick(&self.pitch_acc_rad_s2),
            front_acc_m_s2: pick(&self.front_acc_m_s2),
            rear_acc_m_s2: pick(&self.rear_acc_m_s2),
            ..*self
        }
    }
}

/// The rocking model's pitch and its front and rear rows' motion at the aligned instants, in
/// [`PitchWindow`]'s conventions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlignedPitch {
    /// Pitch acceleration, rad/s², front up positive.
    pub pitch_acc_rad_s2: Vec<f64>,
    /// Downward acceleration at the front row, m/s².
    pub front_acc_m_s2: Vec<f64>,
    /// Downward acceleration at the rear row, m/s².
    pub rear_acc_m_s2: Vec<f64>,
}

impl AlignedPitch {
    /// From the model's states at the aligned instants, for the rows of `pw` (their `x` from the
    /// exciter axis, which sits `x_e` of `g` ahead of the plate's mass centre).
    fn of(states: &[RockingState], pw: &PitchWindow, g: &RockingGeometry) -> Self {
        let at = |x: f64| {
            let x = g.exciter_ahead_m + x;
            states
                .iter()
                .map(|r| r.a1_m_s2 + x * r.pitch_acc1_rad_s2)
                .collect()
        };
        Self {
            pitch_acc_rad_s2: states.iter().map(|r| -r.pitch_acc1_rad_s2).collect(),
            front_acc_m_s2: at(pw.front_x_m),
            rear_acc_m_s2: at(pw.rear_x_m),
        }
    }
}

/// How one measured signal and the model's agree over the window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SignalAgreement {
    /// RMS of model − measurement, the signal's unit.
    pub rms_error: f64,
    /// RMS of the measurement (about zero: these signals have no mean).
    pub field_rms: f64,
    /// RMS of the model.
    pub sim_rms: f64,
    /// `rms_error / field_rms`.
    pub rms_error_rel: f64,
    /// Pearson correlation.
    pub correlation: f64,
}

impl SignalAgreement {
    /// Over the samples where both are finite.
    pub(crate) fn of(sim: &[f64], field: &[f64]) -> Self {
        let pairs: Vec<(f64, f64)> = sim
            .iter()
            .zip(field)
            .filter(|(s, f)| s.is_finite() && f.is_finite())
            .map(|(s, f)| (*s, *f))
            .collect();
        let n = pairs.len().max(1) as f64;
        let rms = |f: &dyn Fn(&(f64, f64)) -> f64| {
            (pairs.iter().map(|p| f(p).powi(2)).sum::<f64>() / n).sqrt()
        };
        let (ms, mf) = (
            pairs.iter().map(|p| p.0).sum::<f64>() / n,
            pairs.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
        for (s, f) in &pairs {
            sxy += (s - ms) * (f - mf);
            sxx += (s - ms) * (s - ms);
            syy += (f - mf) * (f - mf);
        }
        let rms_error = rms(&|p| p.0 - p.1);
        let field_rms = rms(&|p| p.1);
        Self {
            rms_error,
            field_rms,
            sim_rms: rms(&|p| p.0),
            rms_error_rel: rms_error / field_rms,
            correlation: sxy / (sxx * syy).sqrt(),
        }
    }
}

/// The agreement of pitch and rows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PitchAgreement {
    /// The pitch acceleration.
    pub pitch: SignalAgreement,
    /// The front row's vertical acceleration.
    pub front: SignalAgreement,
    /// The rear row's vertical acceleration.
    pub rear: SignalAgreement,
}

impl PitchAgreement {
    pub(crate) fn of(a: &AlignedPitch, pw: &PitchWindow) -> Self {
        Self {
            pitch: SignalAgreement::of(&a.pitch_acc_rad_s2, &pw.pitch_acc_rad_s2),
            front: SignalAgreement::of(&a.front_acc_m_s2, &pw.front_acc_m_s2),
            rear: SignalAgreement::of(&a.rear_acc_m_s2, &pw.rear_acc_m_s2),
        }
    }
}

/// The result of [`compare_rocking`]: the soil-force comparison as [`compare`]'s, and the pitch
/// and the rows beside it.
///
/// [`compare`]: super::compare::compare
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RockingComparison {
    /// The soil force, the modes and the alignment (on the rocking model).
    pub comparison: Comparison,
    /// The geometry simulated.
    pub geometry: RockingGeometry,
    /// The model's pitch and rows at the aligned instants.
    pub aligned: AlignedPitch,
    /// Their agreement with the measurement.
    pub agreement: PitchAgreement,
}

/// Samples a run's full state at given instants from the dense output (any order; an instant
/// the run never reaches stays `None`).
struct StateSampler<O> {
    at: Instants,
    rows: Vec<Option<O>>,
}

impl<O: Copy> StateSampler<O> {
    fn new(times_s: Vec<f64>) -> Self {
        let n = times_s.len();
        Self {
            at: Instants::new(times_s),
            rows: vec![None; n],
        }
    }
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for StateSampler<M::Observed> {
    fn on_step(&mut self, step: &StepView<'_, M, N>) {
        let rows = &mut self.rows;
        self.at.visit(step.t_start_s, step.t_end_s, |i, t| {
            rows[i] = Some(step.state_at(t))
        });
    }
}

/// [`Aligned`] of a rocking run standing on a period boundary, with the model's states at the
/// aligned instants (`None` where the run did not reach).
fn sample_aligned_rocking(
    sim: &mut RockingRun,
    w: &FieldWindow,
    opts: &CompareOptions,
) -> Result<(Aligned, Vec<Option<RockingState>>), CompareError> {
    let p = *sim.model().params();
    let (times, n) = super::compare::aligned_times(sim.t_s(), &p, w, opts);
    let t_end = times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut sampler = StateSampler::<RockingState>::new(times);
    sim.run_until(t_end, &mut sampler)?;
    let force: Vec<f64> = sampler
        .rows
        .iter()
        .map(|r| r.map_or(f64::NAN, |r| r.soil_force_n))
        .collect();
    let aligned = best_shift(&p, w, sampler.at.times_s(), &force, n, opts);
    let k = aligned.shift_periods;
    Ok((aligned, sampler.rows[k * n..(k + 1) * n].to_vec()))
}

/// The states, `NaN` where the run did not reach (a state of `NaN`s).
fn filled(states: Vec<Option<RockingState>>, like: &RockingState) -> Vec<RockingState> {
    states
        .into_iter()
        .map(|r| {
            r.unwrap_or(RockingState {
                a1_m_s2: f64::NAN,
                pitch_acc1_rad_s2: f64::NAN,
                soil_force_n: f64::NAN,
                ..*like
            })
        })
        .collect()
}

/// The rocking model's soil force, pitch and rows aligned to `w`, after
/// [`CompareOptions::transient_periods`] periods from the static equilibrium (frequency and load
/// as given): the residual of a fit on the rocking model.
pub(crate) fn aligned_rocking(
    params: &ModelParams,
    geometry: &RockingGeometry,
    w: &FieldWindow,
    pw: &PitchWindow,
    opts: &CompareOptions,
) -> Result<(Aligned, AlignedPitch), CompareError> {
    let mut p = *params;
    p.exciter.phase_rad = 0.0;
    let mut sim = RockingRun::rocking(&p, geometry, opts.tol)?;
    sim.run_periods(opts.transient_periods, &mut ())?;
    let like = sim.state();
    let (aligned, states) = sample_aligned_rocking(&mut sim, w, opts)?;
    let pitch = AlignedPitch::of(&filled(states, &like), pw, geometry);
    Ok((aligned, pitch))
}

/// [`compare`](super::compare::compare) on the rocking model with `geometry`: the measured
/// frequency and load applied, the steady state classified, aligned to the measured exciter
/// angle, and the pitch and rows of `pw` compared besides the soil force.
pub fn compare_rocking(
    base: &ModelParams,
    geometry: &RockingGeometry,
    w: &FieldWindow,
    pw: &PitchWindow,
    opts: &CompareOptions,
) -> Result<RockingComparison, CompareError> {
    w.validate()?;
    let params = model_params(base, w, opts);
    params.validate().map_err(SimError::from)?;
    compare_rocking_params(&params, geometry, w, pw, opts)
}

/// [`compare_rocking`] with the parameters as given (no measured inputs applied): the final
/// comparison of a fit.
pub(crate) fn compare_rocking_params(
    params: &ModelParams,
    geometry: &RockingGeometry,
    w: &FieldWindow,
    pw: &PitchWindow,
    opts: &CompareOptions,
) -> Result<RockingComparison, CompareError> {
    w.validate()?;
    pw.validate(w.time_s.len())?;
    let mut params = *params;
    params.exciter.phase_rad = 0.0;
    let mut sim = RockingRun::rocking(&params, geometry, opts.tol)?;
    let class = classify_run(&mut sim, &opts.classify).map_err(WindowError::Classify)?;
    let like = sim.state();
    let (aligned, states) = sample_aligned_rocking(&mut sim, w, opts)?;
    let pitch = AlignedPitch::of(&filled(states, &like), pw, geometry);
    let agreement_fb = agreement(
        w,
        &aligned,
        params.exciter.period_s(),
        params.exciter_amplitude_n(),
    );
    let field = field_mode(w, params.exciter.freq_hz, opts);
    let window_periods = w.periods();
    Ok(RockingComparison {
        comparison: Comparison {
            params,
            modes_equal: (window_periods >= MIN_CLASSIFIED_PERIODS)
                .then(|| same_motion(&class, &field)),
            window_periods,
            sim: class,
            field,
            aligned,
            agreement: agreement_fb,
        },
        geometry: *geometry,
        agreement: PitchAgreement::of(&pitch, pw),
        aligned: pitch,
    })
}

/// The result of [`fit_rocking`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RockingFitResult {
    /// The fit: estimates, errors, starts, the soil force's comparison and the verdict.
    pub fit: FitResult,
    /// The fitted geometry (the start's, with the fitted lever arms).
    pub geometry: RockingGeometry,
    /// The fitted model against the full window, pitch and rows included.
    pub comparison: RockingComparison,
}

/// [`fit`](crate::fit::fit) on the rocking model from `geometry`: `opts.params` may include the
/// exciter's lever arms ([`FitParam::LEVER_ARMS`](crate::fit::FitParam::LEVER_ARMS)), fitted
/// from the measured pitch of `pw`, whose residuals (over its largest size) join the soil
/// force's (over its peak).
pub fn fit_rocking(
    start: &ModelParams,
    geometry: &RockingGeometry,
    w: &FieldWindow,
    pw: &PitchWindow,
    opts: &FitOptions,
    progress: impl Progress<FitProgress>,
) -> Result<RockingFitResult, CompareError> {
    let (fit, rc) = fit_model(start, Some((geometry, pw)), w, opts, &progress)?;
    let comparison = rc.expect("a fit on the rocking model compares on it");
    Ok(RockingFitResult {
        fit,
        geometry: comparison.geometry,
        comparison,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::FitParam;
    use crate::ode::Tolerances;
    use crate::scenario::params::GRAVITY_M_S2;
    use crate::simulate::GridSampler;
    use crate::Scenario;

    /// The rows of the WBB 530's plate sensors ahead of and behind the exciter axis, m.
    const ROWS: (f64, f64) = (0.3, -0.27);

    /// The rocking model's own window at 3200 Hz over `[t0, t0 + seconds]`, its pitch with a
    /// deterministic disturbance of RMS `noise` rad/s² (uniform in ±√3 noise).
    fn window_of(
        p: &ModelParams,
        g: &RockingGeometry,
        t0_s: f64,
        seconds: f64,
        noise: f64,
    ) -> (FieldWindow, PitchWindow) {
        let rate = 3200.0;
        let mut sim = RockingRun::rocking(p, g, Tolerances::default()).unwrap();
        let mut grid = GridSampler::<RockingState>::new(
            rate,
            (t0_s * rate).ceil() as u64,
            ((t0_s + seconds) * rate).floor() as u64,
        );
        sim.run_until(grid.end_s(), &mut grid).unwrap();
        let rows = grid.into_rows();
        let w = FieldWindow {
            time_s: rows.iter().map(|r| r.t_s).collect(),
            angle_rad: rows.iter().map(|r| r.exciter_angle_rad).collect(),
            freq_hz: vec![p.exciter.freq_hz; rows.len()],
            exciter_force_n: rows.iter().map(|r| r.exciter_force_n).collect(),
            soil_force_n: rows.iter().map(|r| r.soil_force_n).collect(),
            hold_down_n: Some(p.load.added_mass_kg * GRAVITY_M_S2),
        };
        let disturbance = |i: usize| {
            noise
                * 3f64.sqrt()
                * (2.0 * ((i as f64 * 12.9898).sin() * 43_758.545).fract().abs() - 1.0)
        };
        let at = |x: f64| {
            rows.iter()
                .map(|r| r.a1_m_s2 + (g.exciter_ahead_m + x) * r.pitch_acc1_rad_s2)
                .collect()
        };
        let pw = PitchWindow {
            pitch_acc_rad_s2: rows
                .iter()
                .enumerate()
                .map(|(i, r)| -r.pitch_acc1_rad_s2 + disturbance(i))
                .collect(),
            front_acc_m_s2: at(ROWS.0),
            rear_acc_m_s2: at(ROWS.1),
            front_x_m: ROWS.0,
            rear_x_m: ROWS.1,
        };
        (w, pw)
    }

    fn frame3() -> ModelParams {
        Scenario::bundled_with_overrides("frame3", &["m_a=1000".into()])
            .unwrap()
            .params
    }

    #[test]
    fn the_model_compared_with_its_own_pitch_agrees_and_a_centred_one_does_not() {
        let (p, g) = (frame3(), RockingGeometry::default());
        let (w, pw) = window_of(&p, &g, 6.0, 0.3, 0.0);
        let c = compare_rocking(&p, &g, &w, &pw, &CompareOptions::default()).unwrap();
        for (what, a) in [
            ("pitch", c.agreement.pitch),
            ("front", c.agreement.front),
            ("rear", c.agreement.rear),
        ] {
            assert!(
                a.rms_error_rel < 1e-3 && a.correlation > 0.999_99,
                "{what}: {a:?}"
            );
        }
        assert!(
            c.comparison.agreement.rms_error_rel < 1e-3,
            "{:?}",
            c.comparison.agreement
        );
        // With nothing exciting pitch the model has none (to the 1e-8 that the orbit search's
        // edge-by-edge Newton leaves): the error is the measured pitch.
        let c = compare_rocking(&p, &g.centred(), &w, &pw, &CompareOptions::default()).unwrap();
        let a = c.agreement.pitch;
        assert!(a.sim_rms < 1e-6 * a.field_rms, "{a:?}");
        assert!(
            (c.agreement.pitch.rms_error_rel - 1.0).abs() < 1e-6,
            "{:?}",
            c.agreement
        );
    }

    /// The lever arms come back from the pitch. The tolerance is the fit's own standard error
    /// (from the residual's noise, 5 rad/s² RMS here: above the sensor chain's 3.3), four of
    /// them, and that error must itself be small (under 2 mm).
    #[test]
    fn the_lever_arms_come_back_from_the_pitch_from_near_and_far() {
        let (p, truth) = (frame3(), RockingGeometry::default());
        let (w, pw) = window_of(&p, &truth, 6.0, 0.3, 5.0);
        let opts = FitOptions {
            params: FitParam::LEVER_ARMS.to_vec(),
            starts: 2,
            max_samples: 600,
            ..FitOptions::default()
        };
        for (label, x_e, h_e) in [("near", 0.02, 0.01), ("far", 0.08, -0.05)] {
            let start = RockingGeometry {
                exciter_ahead_m: x_e,
                exciter_above_m: h_e,
                ..truth
            };
            let r = fit_rocking(&p, &start, &w, &pw, &opts, ()).unwrap();
            let [a, b] = [&r.fit.estimates[0], &r.fit.estimates[1]];
            println!(
                "{label}: x_e {:.5} ± {:.5} m (true {}), h_e {:.5} ± {:.5} m (true {}), {}",
                a.value,
                a.std_error,
                truth.exciter_ahead_m,
                b.value,
                b.std_error,
                truth.exciter_above_m,
                r.fit.verdict
            );
            for (e, want) in [(a, truth.exciter_ahead_m), (b, truth.exciter_above_m)] {
                assert!(e.std_error < 2e-3, "{label}: {e:?}");
                assert!(
                    (e.value - want).abs() < 4.0 * e.std_error.max(1e-5),
                    "{label}: {e:?}"
                );
            }
            assert_eq!(r.geometry.exciter_ahead_m, a.value);
            assert!(
                r.comparison.agreement.pitch.rms_error_rel < 0.05,
                "{:?}",
                r.comparison.agreement
            );
        }
    }

    #[test]
    fn a_lever_arm_on_the_vertical_model_or_a_window_without_pitch_is_refused() {
        let (p, g) = (frame3(), RockingGeometry::default());
        let (w, mut pw) = window_of(&p, &g, 6.0, 0.1, 0.0);
        let opts = FitOptions {
            params: vec![FitParam::ExciterAhead],
            ..FitOptions::default()
        };
        let e = crate::fit::fit(&p, &w, &opts, ()).unwrap_err().to_string();
        assert!(e.contains("x_e is a lever arm of the rocking model"), "{e}");
        pw.pitch_acc_rad_s2.iter_mut().for_each(|v| *v = 0.0);
        let e = fit_rocking(&p, &g, &w, &pw, &opts, ())
            .unwrap_err()
            .to_string();
        assert!(e.contains("pitch acceleration is zero throughout"), "{e}");
        pw.front_acc_m_s2.pop();
        let e = fit_rocking(&p, &g, &w, &pw, &opts, ())
            .unwrap_err()
            .to_string();
        assert!(e.contains("front_acc_m_s2 has"), "{e}");
    }
}
