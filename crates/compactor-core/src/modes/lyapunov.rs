//! The largest Lyapunov exponent with its statistical error (Benettin's method on the
//! stroboscopic section).

use serde::Serialize;

use super::orbit_search::{recurring_periods, LONG_PERIOD_FACTOR};
use super::torus::torus_curve;
use super::ClassifyOptions;
use crate::model::HybridModel;
use crate::simulate::{SimError, Simulation};

/// A largest Lyapunov exponent with its statistical error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LyapunovEstimate {
    /// The exponent, 1/s.
    pub per_s: f64,
    /// Its standard error from the spread of block means over the averaging window, 1/s.
    pub error_per_s: f64,
    /// Periods averaged over.
    pub periods: u64,
}

impl LyapunovEstimate {
    fn of(per_s: f64, blocks: &[f64], periods: u64) -> Self {
        let n = blocks.len() as f64;
        let mean = blocks.iter().sum::<f64>() / n;
        let var = blocks.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        Self {
            per_s,
            error_per_s: (var / n).sqrt(),
            periods,
        }
    }

    /// Positive beyond `lyapunov_sigmas` standard errors and above the threshold.
    pub(crate) fn is_positive(&self, opts: &ClassifyOptions) -> bool {
        self.per_s > opts.lyapunov_threshold_per_s
            && self.per_s > opts.lyapunov_sigmas * self.error_per_s
    }

    /// Zero within `lyapunov_sigmas` errors, the error itself within `lyapunov_zero_per_s`.
    pub(crate) fn is_zero(&self, opts: &ClassifyOptions) -> bool {
        self.per_s.abs() <= opts.lyapunov_sigmas * self.error_per_s
            && self.error_per_s <= opts.lyapunov_zero_per_s
    }

    /// Negative beyond `lyapunov_sigmas` errors (the run converges: a period above `p_max`, or
    /// a transient longer than the run).
    pub(crate) fn is_negative(&self, opts: &ClassifyOptions) -> bool {
        self.per_s < -opts.lyapunov_sigmas * self.error_per_s
    }

    /// Positive, zero or negative beyond the error.
    pub fn is_conclusive(&self, opts: &ClassifyOptions) -> bool {
        self.is_positive(opts) || self.is_zero(opts) || self.is_negative(opts)
    }
}

/// Largest Lyapunov exponent, 1/s, by Benettin's method: a partner run displaced by `d0` (in
/// the scaled section norm) through the same event logic, renormalised at every period boundary
/// where both stand in the same soil phase; `sim` advances by `lyapunov_periods` or more.
///
/// The exponent comes with its standard error: the window is cut into blocks of
/// `lyapunov_periods / LYAPUNOV_BLOCKS` periods, and the error is the standard deviation of the
/// block exponents over the square root of their number. While the answer is not clear (neither
/// positive nor zero beyond the error, see `LyapunovEstimate::is_conclusive`) the window grows
/// by `lyapunov_periods` at a time, up to `lyapunov_max_periods`. (Inside the classifier, a
/// closed curve of the stroboscopic points also keeps it growing while the exponent is positive
/// beyond `lyapunov_sigmas` errors but not one more, and ends it once the exponent is not
/// positive beyond them.)
pub fn lyapunov<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    scale: &M::Section,
    opts: &ClassifyOptions,
) -> Result<LyapunovEstimate, SimError> {
    lyapunov_sampled(sim, scale, opts, &mut Vec::new())
}

/// As [`lyapunov`], keeping the reference run's stroboscopic samples in `samples`.
pub(super) fn lyapunov_sampled<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    scale: &M::Section,
    opts: &ClassifyOptions,
    samples: &mut Vec<M::Section>,
) -> Result<LyapunovEstimate, SimError> {
    window(sim, scale, opts, samples, false).map(|(e, _)| e)
}

/// As [`lyapunov_sampled`], but the window also ends where the exponent is not positive and
/// the run has converged onto a periodic orbit (its last samples recur to a hundredth of
/// `loose_tol`, with a period up to `LONG_PERIOD_FACTOR p_max`): more periods would only
/// sharpen an exponent near zero (a multiplier near 1), while the orbit decides the label.
/// Says whether it ended so.
pub(super) fn lyapunov_to_convergence<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    scale: &M::Section,
    opts: &ClassifyOptions,
    samples: &mut Vec<M::Section>,
) -> Result<(LyapunovEstimate, bool), SimError> {
    window(sim, scale, opts, samples, true)
}

/// Benettin's window, ending where [`lyapunov_sampled`] ends it or, with `at_convergence`,
/// where [`lyapunov_to_convergence`] does (then `true` beside the estimate).
fn window<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    scale: &M::Section,
    opts: &ClassifyOptions,
    samples: &mut Vec<M::Section>,
    at_convergence: bool,
) -> Result<(LyapunovEstimate, bool), SimError> {
    let d0 = opts.lyapunov_d0;
    let mut partner = sim.clone();
    let (mut y, phase) = partner.raw_state();
    // Displace the plate velocity by d0 of its scale.
    M::kick(&mut y, d0, scale);
    partner.set_state(y, phase)?;
    let round = opts.lyapunov_periods.max(LYAPUNOV_BLOCKS as u64);
    let per_block = round / LYAPUNOV_BLOCKS as u64;
    let most = opts.lyapunov_max_periods.max(round);
    let mut blocks: Vec<f64> = Vec::new();
    let mut block = 0.0;
    let mut sum_log = 0.0;
    let mut counted = 0u64;
    let mut run = 0u64;
    let period_s = sim.period_s();
    loop {
        sim.run_periods(1, &mut ())?;
        partner.run_periods(1, &mut ())?;
        run += 1;
        let a = M::observed_section(&sim.state()).0;
        samples.push(a);
        let b = M::observed_section(&partner.state()).0;
        let d = scaled_distance(&a, &b, scale);
        let (ya, pa) = sim.raw_state();
        let (yb, pb) = partner.raw_state();
        if pa == pb && d > 0.0 && d.is_finite() {
            let growth = (d / d0).ln();
            sum_log += growth;
            block += growth;
            counted += 1;
            let s = d0 / d;
            let mut y = [0.0; N];
            for i in 0..N {
                y[i] = ya[i] + s * (yb[i] - ya[i]);
            }
            partner.set_state(y, pa)?;
        } else if d == 0.0 {
            // The partner fell onto the reference: restart it.
            let mut y = ya;
            M::kick(&mut y, d0, scale);
            partner.set_state(y, pa)?;
        }
        if run.is_multiple_of(per_block) {
            blocks.push(block / (period_s * per_block as f64));
            block = 0.0;
        }
        if run.is_multiple_of(round) {
            let est = LyapunovEstimate::of(sum_log / (period_s * run as f64), &blocks, run);
            // A torus is decided by its closed curve once the exponent is not positive beyond
            // its error: no need to wait for a small error. A curve is evidence against chaos
            // of its own, so an exponent positive beyond `lyapunov_sigmas` errors but not
            // beyond one more (what the label then asks) is no answer yet: the window grows
            // until it is one or the other (frame 1 at 57 Hz, 250 kg: 1.17 ± 0.55 1/s over 300
            // periods on a thick curve, 1.18 ± 0.13 over 3,000: chaos).
            let curve = || torus_curve(samples, scale).is_some();
            let decided = if est.is_positive(opts) {
                est.per_s > (opts.lyapunov_sigmas + 1.0) * est.error_per_s || !curve()
            } else {
                est.is_conclusive(opts) || curve()
            };
            let converged = at_convergence
                && !decided
                && !est.is_positive(opts)
                && converged(samples, scale, opts);
            let decided = decided || converged;
            if counted == 0 || decided || run + round > most {
                let est = if counted == 0 {
                    LyapunovEstimate {
                        per_s: f64::NAN,
                        error_per_s: f64::NAN,
                        periods: run,
                    }
                } else {
                    est
                };
                return Ok((est, converged && counted > 0));
            }
        }
    }
}

/// The last samples recur to a hundredth of `loose_tol` with a period up to
/// `LONG_PERIOD_FACTOR p_max`: what the long-period orbit search takes for a settled orbit.
fn converged<S: AsRef<[f64]>>(samples: &[S], scale: &S, opts: &ClassifyOptions) -> bool {
    let max_p = LONG_PERIOD_FACTOR * opts.p_max;
    !recurring_periods(samples, scale, opts.loose_tol / 100.0, max_p).is_empty()
}

/// Blocks of each `lyapunov_periods` of the averaging window, for the error estimate.
pub(crate) const LYAPUNOV_BLOCKS: usize = 10;

fn scaled_distance<S: AsRef<[f64]>>(a: &S, b: &S, scale: &S) -> f64 {
    let (a, b, scale) = (a.as_ref(), b.as_ref(), scale.as_ref());
    let mut s = 0.0;
    for i in 0..scale.len() {
        let r = (a[i] - b[i]) / scale[i];
        s += r * r;
    }
    s.sqrt()
}
