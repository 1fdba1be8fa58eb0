//! Step-size control: the initial step (Hairer's `hinit`) and
//! the loop of [`Dopri5::step`] that accepts or rejects a trial step and chooses the next one
//! (PI control).

use super::{Dopri5, SolverError, StepResult, LN_ERR_FLOOR};
use crate::ode::system::SpeedHooks;

impl<const N: usize> Dopri5<N> {
    /// One accepted step towards `t_stop` (never past it), with event location.
    pub fn step<S: SpeedHooks<N>>(
        &mut self,
        sys: &mut S,
        t_stop: f64,
    ) -> Result<StepResult, SolverError> {
        let remaining = t_stop - self.t;
        if remaining <= 4.0 * f64::EPSILON * self.t.abs().max(1e-300) {
            return Ok(StepResult::Done);
        }
        let mut h = self.h.min(self.tol.h_max_s);
        loop {
            // Land exactly on t_stop rather than leave a sliver (as Hairer's dopri5).
            let h_try = if 1.01 * h >= remaining { remaining } else { h };
            let h_min = 16.0 * f64::EPSILON * self.t.abs().max(1e-3);
            // A sliver to the stop (a few ulp, as between a section just before a period
            // boundary and the boundary) is taken as it is: only a step the controller shrank
            // below `h_min` is a collapse.
            let sliver = h_try == remaining && h_try < h_min;
            if h_try < h_min && !sliver {
                return Err(SolverError::StepSizeTooSmall {
                    time_s: self.t,
                    h_s: h_try,
                });
            }
            let t_end = if h_try == remaining {
                t_stop
            } else {
                self.t + h_try
            };
            // The squared norm: the step waits for the controller, so a square root less on
            // that path is a shorter step.
            let err_sq = self.attempt(sys, h_try);
            if err_sq.is_finite() && err_sq <= 1.0 {
                // Accepted. PI controller (Hairer's dopri5: beta = 0.04), in logarithms with
                // the previous error's log kept, so a step costs one ln and one exp, and the
                // new step is a product (the factor's reciprocal taken inside the exp).
                const BETA: f64 = 0.04;
                const EXPO1: f64 = 0.2 - BETA * 0.75;
                const SAFE: f64 = 0.9;
                // One ln serves both: ln is monotonic, so ln(max(err, 1e-4)) is
                // max(ln err, ln 1e-4) exactly.
                let ln_err = 0.5 * err_sq.max(1e-300).ln();
                // h_try / fac with fac = (err^EXPO1 / err_old^BETA / SAFE) in [0.1, 5].
                let growth =
                    (SAFE * (BETA * self.ln_err_old - EXPO1 * ln_err).exp()).clamp(0.2, 10.0);
                let mut h_new = h_try * growth;
                if self.last_rejected {
                    h_new = h_new.min(h_try);
                }
                self.ln_err_old = if err_sq >= 1e-8 { ln_err } else { LN_ERR_FLOOR };
                self.last_rejected = false;
                // A sliver says nothing of the step size: the proposal before it stands.
                self.h = if sliver {
                    h
                } else {
                    h_new.min(self.tol.h_max_s)
                };
                return self.accept(sys, h_try, t_end);
            }
            self.stats.rejected_steps += 1;
            self.last_rejected = true;
            h = if err_sq.is_finite() {
                const SAFE: f64 = 0.9;
                // err^0.2 = (err^2)^0.1
                h_try / (err_sq.powf(0.1) / SAFE).min(10.0)
            } else {
                h_try * 0.25
            };
        }
    }

    pub(super) fn initial_step<S: SpeedHooks<N>>(&mut self, sys: &S) -> f64 {
        let d0 = self.norm(&self.y, &self.y);
        let d1 = self.norm(&self.f, &self.y);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(self.tol.h_max_s);
        for i in 0..N {
            self.y_stage[i] = self.y[i] + h0 * self.f[i];
        }
        sys.rhs(self.t + h0, &self.y_stage, &mut self.f_new);
        self.stats.num_rhs += 1;
        let mut diff = [0.0; N];
        for i in 0..N {
            diff[i] = self.f_new[i] - self.f[i];
        }
        let d2 = self.norm(&diff, &self.y) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(0.2)
        };
        (100.0 * h0).min(h1).min(self.tol.h_max_s)
    }

    fn norm(&self, v: &[f64; N], y: &[f64; N]) -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            let sk = self.atol[i] + self.tol.rtol * y[i].abs();
            let r = v[i] / sk;
            s += r * r;
        }
        (s / N as f64).sqrt()
    }
}
