//! Dense output: the quartic interpolant of the last accepted step and its rate.

use super::Dopri5;

impl<const N: usize> Dopri5<N> {
    /// `θ` and `1 - θ` of `t` in the last accepted step, `None` before any step.
    #[inline]
    fn dense_theta(&self, t: f64) -> Option<(f64, f64)> {
        if self.dense_h == 0.0 {
            return None;
        }
        let th = (t - self.dense_t_old) / self.dense_h;
        Some((th, 1.0 - th))
    }

    /// Evaluates the dense output of the last accepted step at `t` (inside that step).
    pub fn interpolate(&self, t: f64, out: &mut [f64; N]) {
        let Some((th, th1)) = self.dense_theta(t) else {
            *out = self.y;
            return;
        };
        let r = &self.rcont;
        for i in 0..N {
            out[i] = r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
        }
    }

    /// The time derivative of the dense output of the last accepted step at `t` (inside that
    /// step), per second. At the step's ends it is the right-hand side there (`k1` and the
    /// FSAL stage), so the interpolant is C¹ from one accepted step to the next; not across an
    /// event's reset or a [`set_state`](Self::set_state), and at an event inside a step it is
    /// the polynomial's rate there, not the right-hand side of the located state.
    pub(crate) fn interpolate_rate(&self, t: f64, out: &mut [f64; N]) {
        let Some((th, th1)) = self.dense_theta(t) else {
            *out = self.f;
            return;
        };
        let r = &self.rcont;
        for i in 0..N {
            // y = r0 + θ C, C = r1 + (1-θ) B, B = r2 + θ A, A = r3 + (1-θ) r4.
            let a = r[3][i] + th1 * r[4][i];
            let b = r[2][i] + th * a;
            let c = r[1][i] + th1 * b;
            let db = a - th * r[4][i];
            let dc = th1 * db - b;
            out[i] = (c + th * dc) / self.dense_h;
        }
    }
}
