//! Bounded nonlinear least squares: Levenberg–Marquardt with a compass poll.
//!
//! ```text
//! minimise  ½ |r(x)|²  over the box  lo <= x <= hi
//! ```
//!
//! Each iteration solves `(JᵀJ + λ diag(JᵀJ)) δ = −Jᵀr` (Marquardt's diagonal scaling) with a
//! forward-difference Jacobian `J` and projects the step onto the box. When the iteration ends,
//! a compass poll tries each variable ±0.2, then ±0.05: a point that lowers the cost restarts the
//! iteration from there (at most four times). The poll gets a run out of a region where the
//! residual is too rough for its Jacobian (a chaotic steady state, say, where a small change of
//! a parameter changes the motion at random), and otherwise confirms the minimum.
//!
//! [`super::fit`] is the user; the trait [`LeastSquares`] is the seam, so the method is tested
//! here on residuals whose minimum is known.

use nalgebra::{DMatrix, DVector};

/// Forward-difference step of the Jacobian, in the variables' own units.
const JACOBIAN_STEP: f64 = 1e-3;

/// The compass poll's steps, largest first, in the variables' own units.
const POLL_STEPS: [f64; 2] = [0.2, 0.05];

/// How often a successful poll may restart the iteration.
const MAX_RESTARTS: usize = 4;

/// A bounded least-squares problem: residuals of a point of a box.
pub(crate) trait LeastSquares {
    /// The residuals at `x` (a point of the box), or `None` where they cannot be evaluated.
    fn residuals(&self, x: &[f64]) -> Option<DVector<f64>>;

    /// The box: its lower and its upper corner.
    fn bounds(&self) -> (&[f64], &[f64]);

    /// Moves `x` into the box.
    fn clamp(&self, x: &mut [f64]) {
        let (lo, hi) = self.bounds();
        for (k, v) in x.iter_mut().enumerate() {
            *v = v.clamp(lo[k], hi[k]);
        }
    }

    /// The Jacobian at `x` (residuals `r`) by forward differences, stepping inwards at an upper
    /// bound; counts its evaluations into `evals`. `None` when an evaluation fails or returns a
    /// different number of residuals.
    fn jacobian(&self, x: &[f64], r: &DVector<f64>, evals: &mut usize) -> Option<DMatrix<f64>> {
        let hi = self.bounds().1;
        let mut j = DMatrix::zeros(r.len(), x.len());
        for k in 0..x.len() {
            let h = JACOBIAN_STEP
                * if x[k] + JACOBIAN_STEP > hi[k] {
                    -1.0
                } else {
                    1.0
                };
            let mut xh = x.to_vec();
            xh[k] += h;
            *evals += 1;
            let rh = self.residuals(&xh)?;
            if rh.len() != r.len() {
                return None;
            }
            j.set_column(k, &((rh - r) / h));
        }
        Some(j)
    }
}

/// Where a run of [`minimize`] ended.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LmRun {
    /// The best point found (in the box).
    pub x: Vec<f64>,
    /// `½ |r(x)|²`; infinite when the start could not be evaluated.
    pub cost: f64,
    /// Levenberg–Marquardt iterations (Jacobians), over all restarts.
    pub iterations: usize,
    /// Residual evaluations, the poll's included.
    pub evaluations: usize,
}

/// Levenberg–Marquardt from `x0` (moved into the box), at most `max_iter` iterations over all
/// restarts, then the compass poll (see the module's doc).
pub(crate) fn minimize<P: LeastSquares + ?Sized>(pb: &P, x0: &[f64], max_iter: usize) -> LmRun {
    let mut x = x0.to_vec();
    pb.clamp(&mut x);
    let (mut iterations, mut evals) = (0, 0);
    let mut cost = f64::INFINITY;
    for _restart in 0..MAX_RESTARTS {
        let run = lm_from(pb, &x, max_iter.saturating_sub(iterations));
        (x, cost, iterations, evals) = (
            run.x,
            run.cost,
            iterations + run.iterations,
            evals + run.evaluations,
        );
        if !cost.is_finite() {
            break;
        }
        let mut moved = false;
        'poll: for step in POLL_STEPS {
            for k in 0..x.len() {
                for sign in [-1.0, 1.0] {
                    let mut xp = x.clone();
                    xp[k] += sign * step;
                    pb.clamp(&mut xp);
                    if xp[k] == x[k] {
                        continue;
                    }
                    evals += 1;
                    if let Some(rp) = pb.residuals(&xp) {
                        let cp = 0.5 * rp.norm_squared();
                        if cp < cost * (1.0 - 1e-6) {
                            (x, cost, moved) = (xp, cp, true);
                            break 'poll;
                        }
                    }
                }
            }
        }
        if !moved {
            break;
        }
    }
    LmRun {
        x,
        cost,
        iterations,
        evaluations: evals,
    }
}

/// Solves `(A + λ diag(A)) δ = −g` (a tiny ridge keeps it regular).
fn lm_step(a: &DMatrix<f64>, g: &DVector<f64>, lambda: f64) -> Option<DVector<f64>> {
    let mut m = a.clone();
    let tr = (0..a.nrows()).map(|i| a[(i, i)]).sum::<f64>().max(1e-300);
    for i in 0..a.nrows() {
        m[(i, i)] += lambda * a[(i, i)] + 1e-12 * tr;
    }
    m.cholesky().map(|c| c.solve(&(-g)))
}

/// One Levenberg–Marquardt run from `x0`, without the poll.
fn lm_from<P: LeastSquares + ?Sized>(pb: &P, x0: &[f64], max_iter: usize) -> LmRun {
    let mut x = x0.to_vec();
    pb.clamp(&mut x);
    let mut evals = 1;
    let Some(mut r) = pb.residuals(&x) else {
        return LmRun {
            x,
            cost: f64::INFINITY,
            iterations: 0,
            evaluations: evals,
        };
    };
    let mut cost = 0.5 * r.norm_squared();
    let mut lambda = 1e-2;
    let mut iterations = 0;
    'outer: while iterations < max_iter {
        iterations += 1;
        let Some(j) = pb.jacobian(&x, &r, &mut evals) else {
            break;
        };
        let a = j.transpose() * &j;
        let g = j.transpose() * &r;
        for _ in 0..12 {
            let Some(d) = lm_step(&a, &g, lambda) else {
                lambda *= 4.0;
                continue;
            };
            let mut xn: Vec<f64> = x.iter().zip(d.iter()).map(|(a, b)| a + b).collect();
            pb.clamp(&mut xn);
            let moved = xn
                .iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            if moved < 1e-9 {
                break 'outer;
            }
            evals += 1;
            match pb.residuals(&xn) {
                Some(rn) if 0.5 * rn.norm_squared() < cost => {
                    let cn = 0.5 * rn.norm_squared();
                    let gain = cost - cn;
                    x = xn;
                    r = rn;
                    cost = cn;
                    lambda = (lambda / 3.0).max(1e-9);
                    if gain < 1e-10 * cost || moved < 1e-7 {
                        break 'outer;
                    }
                    continue 'outer;
                }
                _ => lambda *= 4.0,
            }
        }
        break;
    }
    LmRun {
        x,
        cost,
        iterations,
        evaluations: evals,
    }
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    use super::*;

    /// Residuals from a closure, in a box, counting their evaluations.
    struct Residuals<F> {
        f: F,
        lo: Vec<f64>,
        hi: Vec<f64>,
        calls: Cell<usize>,
    }

    impl<F: Fn(&[f64]) -> Option<Vec<f64>>> Residuals<F> {
        fn new(lo: &[f64], hi: &[f64], f: F) -> Self {
            Self {
                f,
                lo: lo.to_vec(),
                hi: hi.to_vec(),
                calls: Cell::new(0),
            }
        }
    }

    impl<F: Fn(&[f64]) -> Option<Vec<f64>>> LeastSquares for Residuals<F> {
        fn residuals(&self, x: &[f64]) -> Option<DVector<f64>> {
            self.calls.set(self.calls.get() + 1);
            (self.f)(x).map(DVector::from_vec)
        }

        fn bounds(&self) -> (&[f64], &[f64]) {
            (&self.lo, &self.hi)
        }
    }

    #[test]
    fn a_linear_problem_reaches_its_normal_equations_solution() {
        // r = A x - b with A = [[1, 2], [3, 4], [5, 7]], b = [1, 2, 4]: the minimiser solves
        // AᵀA x = Aᵀb with AᵀA = [[35, 49], [49, 69]] (det 14) and Aᵀb = [27, 38], by hand:
        // x = [69 27 - 49 38, 35 38 - 49 27] / 14 = [1/14, 1/2].
        let pb = Residuals::new(&[-10.0, -10.0], &[10.0, 10.0], |x: &[f64]| {
            Some(vec![
                x[0] + 2.0 * x[1] - 1.0,
                3.0 * x[0] + 4.0 * x[1] - 2.0,
                5.0 * x[0] + 7.0 * x[1] - 4.0,
            ])
        });
        let run = minimize(&pb, &[3.0, -2.0], 50);
        let expect = [1.0 / 14.0, 0.5];
        for k in 0..2 {
            assert!(
                (run.x[k] - expect[k]).abs() < 1e-7,
                "x = {:?}, expected {expect:?}",
                run.x
            );
        }
        assert_eq!(
            run.evaluations,
            pb.calls.get(),
            "every evaluation is counted"
        );
        assert!(run.iterations <= 10, "{} iterations", run.iterations);
    }

    #[test]
    fn the_rosenbrock_valley_is_followed_to_its_minimum() {
        // r = [10 (y - x²), 1 - x]: the minimum is (1, 1) with zero cost.
        let pb = Residuals::new(&[-5.0, -5.0], &[5.0, 5.0], |x: &[f64]| {
            Some(vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]])
        });
        let run = minimize(&pb, &[-1.2, 1.0], 200);
        assert!(
            (run.x[0] - 1.0).abs() < 1e-5 && (run.x[1] - 1.0).abs() < 1e-5,
            "{run:?}"
        );
        assert!(run.cost < 1e-10, "{run:?}");
    }

    #[test]
    fn a_minimum_outside_the_box_ends_on_its_bound() {
        // r = x - 5 on [0, 4]: the best point of the box is its upper corner, which the
        // Jacobian reaches by stepping inwards.
        let pb = Residuals::new(&[0.0], &[4.0], |x: &[f64]| Some(vec![x[0] - 5.0]));
        let run = minimize(&pb, &[1.0], 50);
        assert_eq!(run.x, vec![4.0]);
        assert_eq!(run.cost, 0.5);
    }

    #[test]
    fn the_poll_gets_a_start_off_a_flat_plateau() {
        // Below x = 1.1 the residual is a constant 2 (as rough as the Jacobian sees a chaotic
        // motion: no slope), above it is x - 3. Levenberg–Marquardt alone stays at its start;
        // the poll's +0.2 step lands on the slope, and the iteration from there finds x = 3.
        let f = |x: &[f64]| Some(vec![if x[0] < 1.1 { 2.0 } else { x[0] - 3.0 }]);
        let alone = lm_from(&Residuals::new(&[0.0], &[10.0], f), &[1.0], 50);
        assert_eq!(alone.x, vec![1.0], "without the poll the run stalls");
        let run = minimize(&Residuals::new(&[0.0], &[10.0], f), &[1.0], 50);
        assert!((run.x[0] - 3.0).abs() < 1e-9, "{run:?}");
        assert!(run.cost < 1e-18, "{run:?}");
    }

    #[test]
    fn the_poll_confirms_a_minimum_and_stops() {
        // At the minimum of r = x - 3 no poll point is better: the run ends after one poll of
        // both steps in both directions (four evaluations) on top of the iteration's own.
        let pb = Residuals::new(&[0.0], &[10.0], |x: &[f64]| Some(vec![x[0] - 3.0]));
        let iteration_only = lm_from(&pb, &[3.0], 50).evaluations;
        let run = minimize(&pb, &[3.0], 50);
        assert_eq!(run.x, vec![3.0]);
        assert_eq!(run.evaluations, iteration_only + 4);
    }

    #[test]
    fn an_unevaluable_start_has_an_infinite_cost() {
        let pb = Residuals::new(&[0.0], &[10.0], |_: &[f64]| None);
        let run = minimize(&pb, &[3.0], 50);
        assert_eq!(run.cost, f64::INFINITY);
        assert_eq!(run.evaluations, 1);
    }
}
