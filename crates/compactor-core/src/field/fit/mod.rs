//! Soil parameters from a measured window: bounded least squares on the soil force.
//!
//! [`fit`] finds the parameters ([`FitParam`]: `k_e`, `c_e`, `k_p`, optionally `m_a` and the
//! exciter-angle offset) whose simulated steady state, aligned to the measured exciter angle
//! ([`crate::field::compare::aligned_force`]), best matches the measured `F_b`:
//!
//! ```text
//! minimise  ½ Σ_i r_i(x)²,   r_i = (F_b,sim(τ_i; x) − F_b,field(t_i)) / max F_b,field
//! ```
//!
//! by a Levenberg–Marquardt iteration (Marquardt's diagonal scaling, forward-difference
//! Jacobian, steps projected onto the bounds) with a compass poll where it stops (a point ±0.2,
//! then ±0.05 away in one variable that lowers the cost restarts it: the way out of a stretch
//! where the residual is too rough for a Jacobian), from several starts. Stiffness and damping are
//! fitted as logarithms (so a step is relative and they stay positive), `m_a` in units of 100 kg,
//! the offset in rad. Bounds: a factor [`FitOptions::bound_factor`] either side of the start for
//! the positive parameters, `[0, max(2 m_a, m_a + 500 kg)]` for `m_a`, ±[`FitOptions::phase_bound_rad`]
//! for the offset.
//!
//! Uncertainties come from the Jacobian at the optimum: `cov = s² (JᵀJ)⁻¹`, `s² = Σr²/(n − p)`,
//! inflated by `(1 + ρ₁)/(1 − ρ₁)` for the lag-one autocorrelation `ρ₁` of the residuals
//! (measured forces are filtered, so neighbouring residuals are not independent, and the plain
//! formula would be far too confident). They are standard errors of the fit for this window,
//! not of the soil: a model error does not show in them. That is what [`FitResult::reproduced`]
//! is for: the fitted model must also reach the measured mode, and its RMS error must stay below
//! [`FitOptions::reproduced_rms_rel`]; otherwise the fit says the window is not reproduced
//! rather than pass off the closest wrong motion as an identification.

mod param;

pub use param::FitParam;

pub use crate::field::rocking::{fit_rocking, RockingFitResult};

use nalgebra::DVector;
use serde::Serialize;

use crate::field::compare::{
    aligned_force, compare_params, model_params, CompareError, CompareOptions, Comparison,
    FieldWindow, FitError, TrialFailure,
};
use crate::field::lsq::{minimize, LeastSquares, LmRun};
use crate::field::rocking::{
    aligned_rocking, compare_rocking_params, PitchWindow, RockingComparison,
};
use crate::model::rocking::RockingGeometry;
use crate::scenario::params::ModelParams;
use crate::series::finite_range;
use crate::Progress;
use param::Scale;

/// Settings of [`fit`]. See [`Default`] for the values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitOptions {
    /// What to fit. Default `k_e`, `c_e`, `k_p`.
    pub params: Vec<FitParam>,
    /// Positive parameters stay within this factor of their start, either side. Default 5.
    pub bound_factor: f64,
    /// The angle offset stays within ± this, rad. Default 0.5 (29°).
    pub phase_bound_rad: f64,
    /// Starts: the given one and `starts − 1` spread around it. Default 4.
    pub starts: usize,
    /// Spread of the extra starts: factors up to this either side. Default 1.5.
    pub start_spread: f64,
    /// Levenberg–Marquardt iterations per start. Default 40.
    pub max_iterations: usize,
    /// The residual uses at most this many samples (the window is decimated). Default 1500.
    pub max_samples: usize,
    /// A fit reproduces the window when the modes agree and the RMS error is below this
    /// fraction of the measured peak. Default 0.10.
    pub reproduced_rms_rel: f64,
    /// Simulation, alignment and comparison settings (measured frequency and load are applied
    /// to the start as [`compare`](crate::field::compare::compare) does).
    pub compare: CompareOptions,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            params: FitParam::SOIL.to_vec(),
            bound_factor: 5.0,
            phase_bound_rad: 0.5,
            starts: 4,
            start_spread: 1.5,
            max_iterations: 40,
            max_samples: 1500,
            reproduced_rms_rel: 0.10,
            compare: CompareOptions::default(),
        }
    }
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// Which.
    pub param: FitParam,
    /// Short name.
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Value at the given start.
    pub start: f64,
    /// Fitted value.
    pub value: f64,
    /// Standard error (see the module docs), same unit.
    pub std_error: f64,
    /// True when the value sits on a bound (then the error is not meaningful: widen the bounds
    /// or doubt the model).
    pub at_bound: bool,
}

/// How one start went.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StartOutcome {
    /// Start values, one per parameter.
    pub start: Vec<f64>,
    /// End values.
    pub end: Vec<f64>,
    /// RMS residual at the end, fraction of the measured peak.
    pub rms_rel: f64,
    /// Iterations taken.
    pub iterations: usize,
    /// Residual evaluations (simulations).
    pub evaluations: usize,
}

/// The result of [`fit`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitResult {
    /// The fitted parameters (measured frequency and load applied).
    pub params: ModelParams,
    /// The fitted (or given) angle offset, rad.
    pub phase_offset_rad: f64,
    /// One per fitted parameter.
    pub estimates: Vec<Estimate>,
    /// Correlation matrix of the estimates (rows and columns in `estimates` order).
    pub correlation: Vec<Vec<f64>>,
    /// Factor applied to the covariance for correlated residuals.
    pub noise_inflation: f64,
    /// Every start, the best first.
    pub starts: Vec<StartOutcome>,
    /// Simulations run in all.
    pub evaluations: usize,
    /// Samples in the residual.
    pub samples: usize,
    /// The fitted model against the full window, from a classified steady state.
    pub comparison: Comparison,
    /// True when the modes agree and the RMS error is small (see [`FitOptions`]).
    pub reproduced: bool,
    /// One sentence on the outcome.
    pub verdict: String,
}

/// The problem: residuals of a parameter vector, with bounds.
struct Problem<'a> {
    base: ModelParams,
    /// The rocking model's geometry (unused on the vertical model).
    geometry: RockingGeometry,
    /// On the rocking model: the measured pitch (decimated as `w`) and its largest size, which
    /// scales its residuals as the peak scales the soil force's.
    pitch: Option<(&'a PitchWindow, f64)>,
    base_offset: f64,
    w: &'a FieldWindow,
    which: &'a [FitParam],
    lo: Vec<f64>,
    hi: Vec<f64>,
    peak_n: f64,
    opts: &'a CompareOptions,
    /// The first failure of a residual evaluation, for the error when every start fails.
    first_error: std::sync::Mutex<Option<TrialFailure>>,
    /// Told of every simulation and every finished start ([`fit`]'s `progress`).
    progress: &'a dyn Progress<FitProgress>,
    /// Simulations so far and starts finished, over all threads.
    evaluations: std::sync::atomic::AtomicUsize,
    starts_done: std::sync::atomic::AtomicUsize,
    starts: usize,
}

/// Where a fit is, for a progress bar ([`fit`]'s `progress`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FitProgress {
    /// Simulations (residual evaluations) so far, over all starts.
    pub evaluations: usize,
    /// Starts whose iteration has ended.
    pub starts_done: usize,
    /// Starts in all ([`FitOptions::starts`]).
    pub starts: usize,
}

impl Problem<'_> {
    fn tell(&self, evaluated: usize, finished: usize) {
        use std::sync::atomic::Ordering::Relaxed;
        let evaluations = self.evaluations.fetch_add(evaluated, Relaxed) + evaluated;
        let starts_done = self.starts_done.fetch_add(finished, Relaxed) + finished;
        self.progress.tell(&FitProgress {
            evaluations,
            starts_done,
            starts: self.starts,
        });
    }
}

impl Problem<'_> {
    fn apply(&self, x: &[f64]) -> (ModelParams, RockingGeometry, f64) {
        let mut p = self.base;
        let mut g = self.geometry;
        let mut off = self.base_offset;
        for (k, &fp) in self.which.iter().enumerate() {
            fp.set(&mut p, &mut g, &mut off, fp.value_of(x[k]));
        }
        (p, g, off)
    }
}

impl LeastSquares for Problem<'_> {
    /// Residuals (`None` when the simulation fails).
    fn residuals(&self, x: &[f64]) -> Option<DVector<f64>> {
        self.tell(1, 0);
        let (p, g, off) = self.apply(x);
        let opts = CompareOptions {
            phase_offset_rad: off,
            ..*self.opts
        };
        let run = p.validate().map_err(TrialFailure::Params).and_then(|()| {
            match self.pitch {
                None => aligned_force(&p, self.w, &opts).map(|a| (a, None)),
                Some((pw, _)) => {
                    aligned_rocking(&p, &g, self.w, pw, &opts).map(|(a, q)| (a, Some(q)))
                }
            }
            .map_err(TrialFailure::Compare)
        });
        let (a, pitch) = match run {
            Ok(a) => a,
            Err(e) => {
                if let Ok(mut first) = self.first_error.lock() {
                    first.get_or_insert(e);
                }
                return None;
            }
        };
        let mut r: Vec<f64> = a
            .soil_force_n
            .iter()
            .zip(&self.w.soil_force_n)
            .filter(|(_, f)| f.is_finite())
            .map(|(s, f)| (s - f) / self.peak_n)
            .collect();
        // On the rocking model the pitch's residuals follow, scaled by its largest size.
        if let (Some(q), Some((pw, scale))) = (pitch, self.pitch) {
            r.extend(
                q.pitch_acc_rad_s2
                    .iter()
                    .zip(&pw.pitch_acc_rad_s2)
                    .filter(|(_, f)| f.is_finite())
                    .map(|(s, f)| (s - f) / scale),
            );
        }
        r.iter()
            .all(|v| v.is_finite())
            .then(|| DVector::from_vec(r))
    }

    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }
}

/// A deterministic spread of start factors in `[1/spread, spread]`: start `s`, parameter `k`.
fn start_factor(s: usize, k: usize, spread: f64) -> f64 {
    if s == 0 {
        return 1.0;
    }
    // Additive recurrence with irrational steps per parameter (a Kronecker sequence).
    let alpha = [
        0.618_033_988_7,
        0.414_213_562_4,
        0.732_050_807_6,
        0.236_067_977_5,
        0.645_751_311,
    ];
    let u = (0.5 + s as f64 * alpha[k % alpha.len()]).fract();
    spread.powf(2.0 * u - 1.0)
}

/// Fits `opts.params` of `start` to the window (see the module docs), telling `progress` (from
/// any worker thread) after every simulation and every finished start: the seam a progress bar
/// hangs on (`()` for nothing; the result is the same either way).
pub fn fit(
    start: &ModelParams,
    w: &FieldWindow,
    opts: &FitOptions,
    progress: impl Progress<FitProgress>,
) -> Result<FitResult, CompareError> {
    if let Some(p) = opts.params.iter().find(|p| p.is_geometry()) {
        return Err(FitError::NeedsRocking(*p).into());
    }
    fit_model(start, None, w, opts, &progress).map(|(r, _)| r)
}

/// [`fit`] on the vertical model (`rocking` `None`), or on the rocking model with its start
/// geometry and the measured pitch: then the pitch's residuals join the soil force's, and the
/// final comparison is [`compare_rocking`](crate::compare::compare_rocking)'s.
pub(crate) fn fit_model(
    start: &ModelParams,
    rocking: Option<(&RockingGeometry, &PitchWindow)>,
    w: &FieldWindow,
    opts: &FitOptions,
    progress: &dyn Progress<FitProgress>,
) -> Result<(FitResult, Option<RockingComparison>), CompareError> {
    w.validate()?;
    if let Some((_, pw)) = rocking {
        pw.validate(w.time_s.len())?;
    }
    check_options(opts)?;
    let base = model_params(start, w, &opts.compare);
    base.validate().map_err(FitError::Start)?;
    let base_offset = opts.compare.phase_offset_rad;
    let which = &opts.params;
    let geometry = rocking.map_or_else(RockingGeometry::default, |(g, _)| *g);
    let bounds = Bounds::around(&base, &geometry, base_offset, opts)?;
    let stride = w.time_s.len().div_ceil(opts.max_samples.max(16));
    let wd = w.decimated(stride);
    let pd = rocking.map(|(_, pw)| pw.decimated(stride));
    let pitch = match &pd {
        Some(pd) => {
            let size = pd
                .pitch_acc_rad_s2
                .iter()
                .filter(|v| v.is_finite())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            if size == 0.0 {
                return Err(FitError::NoPitch.into());
            }
            Some((pd, size))
        }
        None => None,
    };
    let peak_n = finite_range(&wd.soil_force_n).1;
    if peak_n.is_nan() || peak_n <= 0.0 {
        return Err(FitError::NoContact.into());
    }
    let pb = Problem {
        base,
        geometry,
        pitch,
        base_offset,
        w: &wd,
        which,
        lo: bounds.lo,
        hi: bounds.hi,
        peak_n,
        opts: &opts.compare,
        first_error: std::sync::Mutex::new(None),
        progress,
        evaluations: std::sync::atomic::AtomicUsize::new(0),
        starts_done: std::sync::atomic::AtomicUsize::new(0),
        starts: opts.starts.max(1),
    };
    let starts = start_points(&pb, &bounds.x0, opts);
    let run = |x: &Vec<f64>| {
        let r = minimize(&pb, x, opts.max_iterations);
        pb.tell(0, 1);
        r
    };
    #[cfg(feature = "parallel")]
    let runs: Vec<_> = {
        use rayon::prelude::*;
        starts.par_iter().map(run).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let runs: Vec<_> = starts.iter().map(run).collect();
    let n = pb.w.soil_force_n.iter().filter(|v| v.is_finite()).count()
        + pitch.map_or(0, |(pd, _)| {
            pd.pitch_acc_rad_s2.iter().filter(|v| v.is_finite()).count()
        });
    let outcomes = start_outcomes(which, &runs, &starts, n);
    let mut evaluations: usize = runs.iter().map(|r| r.evaluations).sum();
    let best = (0..runs.len())
        .min_by(|&a, &b| runs[a].cost.total_cmp(&runs[b].cost))
        .expect("at least one start");
    let LmRun {
        x: xb,
        cost: cost_b,
        ..
    } = &runs[best];
    if !cost_b.is_finite() {
        let first = pb.first_error.lock().ok().and_then(|e| e.clone());
        return Err(FitError::EveryStartFailed {
            first: first.map(Box::new),
        }
        .into());
    }
    let spread = uncertainties(&pb, xb, n, &mut evaluations);
    let (fitted, fitted_geometry, offset) = pb.apply(xb);
    let copts = CompareOptions {
        phase_offset_rad: offset,
        ..opts.compare
    };
    let (comparison, rocking) = match rocking {
        None => (compare_params(&fitted, w, &copts)?, None),
        Some((_, pw)) => {
            let rc = compare_rocking_params(&fitted, &fitted_geometry, w, pw, &copts)?;
            (rc.comparison.clone(), Some(rc))
        }
    };
    let (reproduced, verdict) = verdict(&comparison, &spread.estimates, opts);
    let result = FitResult {
        params: fitted,
        phase_offset_rad: offset,
        estimates: spread.estimates,
        correlation: spread.correlation,
        noise_inflation: spread.inflation,
        starts: outcomes,
        evaluations,
        samples: n,
        comparison,
        reproduced,
        verdict,
    };
    Ok((result, rocking))
}

/// How far a lever arm may move from its start, m, either side.
pub const LEVER_BOUND_M: f64 = 0.1;

/// Step 1: the options make a fit (parameters named once, a bound factor above 1).
fn check_options(opts: &FitOptions) -> Result<(), CompareError> {
    if opts.params.is_empty() {
        return Err(FitError::NoParameters.into());
    }
    for (i, p) in opts.params.iter().enumerate() {
        if opts.params[..i].contains(p) {
            return Err(FitError::ListedTwice(*p).into());
        }
    }
    if !(opts.bound_factor.is_finite() && opts.bound_factor > 1.0) {
        return Err(FitError::BoundFactor(opts.bound_factor).into());
    }
    Ok(())
}

/// The start and the box of the search, in the parameters' internal coordinates.
struct Bounds {
    x0: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Bounds {
    /// Step 2: the start point and its bounds: a factor either side for the soil, 0 to twice
    /// (at least +500 kg) for `m_a`, `phase_bound_rad` either side for the offset.
    fn around(
        base: &ModelParams,
        geometry: &RockingGeometry,
        base_offset: f64,
        opts: &FitOptions,
    ) -> Result<Self, CompareError> {
        let mut b = Bounds {
            x0: Vec::new(),
            lo: Vec::new(),
            hi: Vec::new(),
        };
        for &fp in &opts.params {
            let v = fp.get(base, geometry, base_offset);
            match fp {
                // A lever arm within LEVER_BOUND_M of its start, inside the geometry's range.
                FitParam::ExciterAhead | FitParam::ExciterAbove => {
                    b.lo.push(fp.to_x((v - LEVER_BOUND_M).max(-0.99)));
                    b.hi.push(fp.to_x((v + LEVER_BOUND_M).min(0.99)));
                }
                FitParam::PlasticStiffness if !v.is_finite() => {
                    return Err(FitError::ElasticStart.into())
                }
                FitParam::AddedMass => {
                    b.lo.push(0.0);
                    b.hi.push(fp.to_x((2.0 * v).max(v + 500.0)));
                }
                FitParam::PhaseOffset => {
                    b.lo.push(v - opts.phase_bound_rad);
                    b.hi.push(v + opts.phase_bound_rad);
                }
                _ => {
                    b.lo.push(fp.to_x(v / opts.bound_factor));
                    b.hi.push(fp.to_x(v * opts.bound_factor));
                }
            }
            b.x0.push(fp.to_x(v));
        }
        Ok(b)
    }
}

/// Step 3: the starts of the multi-start search, spread around `x0` and clamped to the box.
fn start_points(pb: &Problem<'_>, x0: &[f64], opts: &FitOptions) -> Vec<Vec<f64>> {
    (0..opts.starts.max(1))
        .map(|s| {
            let mut x: Vec<f64> = pb
                .which
                .iter()
                .enumerate()
                .map(|(k, &fp)| {
                    let f = start_factor(s, k, opts.start_spread);
                    match fp.scale() {
                        Scale::Log => x0[k] + f.ln(),
                        // m_a and the offset: the same spread as a share of the bound range.
                        Scale::Linear(_) => {
                            x0[k]
                                + (f.ln() / opts.start_spread.ln().max(1e-12))
                                    * 0.25
                                    * (pb.hi[k] - pb.lo[k])
                        }
                    }
                })
                .collect();
            pb.clamp(&mut x);
            x
        })
        .collect()
}

/// Step 4: every start's outcome, best first (`runs` as [`minimize`] returns them, `n` the
/// residual's samples).
fn start_outcomes(
    which: &[FitParam],
    runs: &[LmRun],
    starts: &[Vec<f64>],
    n: usize,
) -> Vec<StartOutcome> {
    let vals = |x: &[f64]| {
        which
            .iter()
            .zip(x)
            .map(|(fp, v)| fp.value_of(*v))
            .collect::<Vec<_>>()
    };
    let mut outcomes: Vec<(f64, StartOutcome)> = runs
        .iter()
        .zip(starts)
        .map(|(run, s0)| {
            (
                run.cost,
                StartOutcome {
                    start: vals(s0),
                    end: vals(&run.x),
                    rms_rel: (2.0 * run.cost / n as f64).sqrt(),
                    iterations: run.iterations,
                    evaluations: run.evaluations,
                },
            )
        })
        .collect();
    outcomes.sort_by(|a, b| a.0.total_cmp(&b.0));
    outcomes.into_iter().map(|o| o.1).collect()
}

/// The estimates with their standard errors and correlations.
struct Spread {
    estimates: Vec<Estimate>,
    correlation: Vec<Vec<f64>>,
    inflation: f64,
}

/// Step 5: uncertainties from the Jacobian at the optimum `xb`, inflated for the residual's
/// lag-1 autocorrelation; counts its evaluations into `evaluations`.
fn uncertainties(pb: &Problem<'_>, xb: &[f64], n: usize, evaluations: &mut usize) -> Spread {
    let which = pb.which;
    let rb = pb.residuals(xb).expect("the optimum evaluated before");
    *evaluations += 1;
    let jac = pb.jacobian(xb, &rb, evaluations);
    let m = which.len();
    let dof = (n as f64 - m as f64).max(1.0);
    let s2 = rb.norm_squared() / dof;
    let rho1 = {
        let num: f64 = (1..rb.len()).map(|i| rb[i] * rb[i - 1]).sum();
        (num / rb.norm_squared().max(1e-300)).clamp(-0.99, 0.99)
    };
    let inflation = ((1.0 + rho1) / (1.0 - rho1)).max(1.0);
    let cov = jac
        .map(|j| j.transpose() * j)
        .and_then(|a| a.try_inverse())
        .map(|inv| inv * (s2 * inflation));
    let estimates: Vec<Estimate> = which
        .iter()
        .enumerate()
        .map(|(k, &fp)| {
            let value = fp.value_of(xb[k]);
            let sd_x = cov
                .as_ref()
                .map(|c| c[(k, k)].max(0.0).sqrt())
                .unwrap_or(f64::NAN);
            let std_error = match fp.scale() {
                Scale::Log => value * sd_x,
                Scale::Linear(s) => s * sd_x,
            };
            let span = pb.hi[k] - pb.lo[k];
            Estimate {
                param: fp,
                name: fp.name(),
                unit: fp.unit(),
                start: fp.get(&pb.base, &pb.geometry, pb.base_offset),
                value,
                std_error,
                at_bound: (xb[k] - pb.lo[k]).abs() < 1e-6 * span
                    || (pb.hi[k] - xb[k]).abs() < 1e-6 * span,
            }
        })
        .collect();
    let correlation = (0..m)
        .map(|a| {
            (0..m)
                .map(|b| match &cov {
                    Some(c) => c[(a, b)] / (c[(a, a)] * c[(b, b)]).sqrt(),
                    None => f64::NAN,
                })
                .collect()
        })
        .collect();
    Spread {
        estimates,
        correlation,
        inflation,
    }
}

/// Step 6: reproduced or not (same mode and RMS error within the limit), and the sentence
/// that says so.
fn verdict(comparison: &Comparison, estimates: &[Estimate], opts: &FitOptions) -> (bool, String) {
    let rms = comparison.agreement.rms_error_rel;
    let reproduced = comparison.modes_equal == Some(true) && rms <= opts.reproduced_rms_rel;
    let at_bound: Vec<&str> = estimates
        .iter()
        .filter(|e| e.at_bound)
        .map(|e| e.name)
        .collect();
    let verdict = if reproduced {
        let caveat = if at_bound.is_empty() {
            String::new()
        } else {
            format!(
                ", but {} sit{} on a bound: widen the bounds before trusting the values",
                at_bound.join(", "),
                if at_bound.len() == 1 { "s" } else { "" }
            )
        };
        format!(
            "reproduced: {} in model and measurement, RMS error {:.1} % of the peak{caveat}",
            comparison.sim.mode.label(),
            100.0 * rms
        )
    } else if comparison.modes_equal.is_none() {
        format!(
            "NOT judged: the window is {:.1} exciter periods long, too short to classify the measured mode ({} or more are needed), so the fit cannot show that it reproduces it (RMS error {:.1} % of the peak)",
            comparison.window_periods,
            crate::compare::MIN_CLASSIFIED_PERIODS,
            100.0 * rms
        )
    } else if comparison.modes_equal == Some(false) {
        format!(
            "NOT reproduced: the best fit settles in {} where the measurement shows {} (RMS error {:.1} % of the peak); the fitted values do not describe this window",
            comparison.sim.mode.label(),
            comparison.field.mode.label(),
            100.0 * rms
        )
    } else {
        format!(
            "NOT reproduced: {} in both, but the RMS error stays at {:.1} % of the peak (limit {:.0} %); the model misses the force's shape",
            comparison.sim.mode.label(),
            100.0 * rms,
            100.0 * opts.reproduced_rms_rel
        )
    };
    (reproduced, verdict)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modes::Mode;
    use crate::ode::Tolerances;
    use crate::Scenario;

    /// The model's own window at 3200 Hz, with a deterministic ±`noise_n` disturbance;
    /// `scale_odd` scales the force in every other exciter period.
    fn window(
        p: &ModelParams,
        t0_s: f64,
        seconds: f64,
        noise_n: f64,
        scale_odd: f64,
    ) -> FieldWindow {
        let mut w =
            FieldWindow::from_model(p, t0_s, seconds, 3200.0, Tolerances::default()).unwrap();
        let period = p.exciter.period_s();
        for (i, (t, f)) in w.time_s.iter().zip(&mut w.soil_force_n).enumerate() {
            if ((t / period).floor() as i64) % 2 == 1 {
                *f *= scale_odd;
            }
            *f += noise_n * ((i as f64 * 12.9898).sin() * 43_758.545).fract();
        }
        w
    }

    /// Issue 23: on a window too short to classify the measured mode the verdict said "NOT
    /// reproduced: ... where the measurement shows unresolved", as if the soil were wrong.
    #[test]
    fn a_window_too_short_to_classify_is_not_judged() {
        let p = Scenario::bundled_with_overrides("frame3", &["m_a=1000".into()])
            .unwrap()
            .params;
        let w = window(&p, 7.3, 0.075, 0.0, 1.0);
        let c = crate::compare::compare(&p, &w, &CompareOptions::default()).unwrap();
        assert_eq!(c.modes_equal, None);
        let (reproduced, text) = verdict(&c, &[], &FitOptions::default());
        assert!(!reproduced);
        assert!(
            text.starts_with("NOT judged: the window is 2.6 exciter periods long, too short to classify the measured mode (10 or more are needed)"),
            "{text}"
        );
    }

    fn frame3(m_a: f64) -> ModelParams {
        Scenario::bundled_with_overrides("frame3", &[format!("m_a={m_a}")])
            .unwrap()
            .params
    }

    #[test]
    fn soil_parameters_come_back_from_forty_per_cent_off() {
        let truth = frame3(1000.0);
        let w = window(&truth, 4.0, 0.3, 500.0, 1.0);
        let mut start = truth;
        start.soil.stiffness_n_per_m *= 1.4;
        start.soil.damping_ns_per_m *= 0.6;
        start.soil.plastic_stiffness_n_per_m =
            Some(truth.soil.plastic_stiffness_n_per_m.unwrap() * 1.4);
        // One start, the given one: the recovery is from 40 % off, not from a lucky extra start.
        let opts = FitOptions {
            starts: 1,
            ..Default::default()
        };
        let r = fit(&start, &w, &opts, ()).unwrap();
        assert_eq!(r.starts.len(), 1);
        let s0 = r.starts[0].start[0] / start.soil.stiffness_n_per_m;
        assert!(
            (s0 - 1.0).abs() < 1e-12,
            "the given start (log round trip): {s0}"
        );
        let want = [
            truth.soil.stiffness_n_per_m,
            truth.soil.damping_ns_per_m,
            truth.soil.plastic_stiffness_n_per_m.unwrap(),
        ];
        for (e, w) in r.estimates.iter().zip(want) {
            let err = (e.value - w) / w;
            assert!(
                err.abs() < 0.01,
                "{}: {} vs {w} ({err:+.4})",
                e.name,
                e.value
            );
            assert!(e.std_error > 0.0 && e.std_error < 0.05 * w, "{e:?}");
            assert!(!e.at_bound);
        }
        assert!(r.reproduced, "{}", r.verdict);
        assert_eq!(r.comparison.sim.mode, Mode::PeriodicLossOfContact);
        assert!(r.comparison.agreement.rms_error_rel < 0.01);
    }

    #[test]
    fn progress_counts_every_simulation_and_start_and_changes_nothing() {
        let truth = frame3(1000.0);
        let w = window(&truth, 4.0, 0.3, 500.0, 1.0);
        let mut start = truth;
        start.soil.stiffness_n_per_m *= 1.2;
        let opts = FitOptions {
            starts: 2,
            max_iterations: 4,
            ..Default::default()
        };
        let seen = std::sync::Mutex::new(Vec::new());
        let r = fit(&start, &w, &opts, |p: &FitProgress| {
            seen.lock().unwrap().push(*p)
        })
        .unwrap();
        let seen = seen.into_inner().unwrap();
        let last = seen.iter().max_by_key(|p| p.evaluations).unwrap();
        assert_eq!(
            last.evaluations, r.evaluations,
            "the bar counts what the fit counts"
        );
        assert_eq!(seen.iter().map(|p| p.starts_done).max(), Some(2));
        assert!(seen.iter().all(|p| p.starts == 2));
        let plain = fit(&start, &w, &opts, ()).unwrap();
        assert_eq!(plain.params, r.params);
        assert_eq!(plain.evaluations, r.evaluations);
    }

    #[test]
    fn a_motion_the_model_cannot_make_is_reported_not_fitted() {
        // Every other impact at half the force: a period-2 alternation at 35 Hz that no soil
        // within the bounds gives this machine (cf. the paper's frame 3).
        let truth = frame3(1000.0);
        let w = window(&truth, 4.0, 0.4, 0.0, 0.5);
        let opts = FitOptions {
            starts: 2,
            ..Default::default()
        };
        let r = fit(&truth, &w, &opts, ()).unwrap();
        assert!(!r.reproduced, "{}", r.verdict);
        assert!(r.verdict.starts_with("NOT reproduced"), "{}", r.verdict);
        assert_eq!(r.comparison.field.mode, Mode::Period2Alternating);
        assert!(r.comparison.agreement.rms_error_rel > 0.05);
    }

    #[test]
    fn bad_requests_say_what_was_expected() {
        let truth = frame3(1000.0);
        let w = window(&truth, 2.0, 0.2, 0.0, 1.0);
        let mut elastic = truth;
        elastic.soil.plastic_stiffness_n_per_m = None;
        let e = fit(&elastic, &w, &FitOptions::default(), ())
            .unwrap_err()
            .to_string();
        assert!(e.contains("k_p is infinite"), "{e}");
        let opts = FitOptions {
            params: vec![FitParam::SoilStiffness, FitParam::SoilStiffness],
            ..Default::default()
        };
        let e = fit(&truth, &w, &opts, ()).unwrap_err().to_string();
        assert!(e.contains("k_e is listed twice"), "{e}");
        assert_eq!("phase".parse(), Ok(FitParam::PhaseOffset));
        assert!("G".parse::<FitParam>().is_err());
    }
}
