//! Around a fold by pseudo-arclength continuation.
//!
//! Natural continuation holds the frequency and solves for the orbit, which fails where the
//! branch turns back: there two orbits (the stable one followed and an unstable one) meet and
//! vanish. Pseudo-arclength continuation solves for the orbit and the frequency together, one
//! step `ds` along the branch's tangent at a time: Newton on
//!
//! ```text
//! (P^p(u; f) - u) / scale  = 0      (the orbit closes: d equations)
//! t · (z - z_last) - ds    = 0      (one step along the tangent t)
//! ```
//!
//! in `z = (u / scale, f / σ)` (σ = the natural step). Its Jacobian is `[DP^p - I, ∂P^p/∂f]`
//! bordered by `t`, by forward differences as in [`crate::orbits::shooting`]; the next tangent
//! solves the same bordered matrix with the old tangent as the last row, which keeps its
//! orientation through the turn. The section stays at one exciter angle for the whole stretch
//! (the coordinates of the tangent belong to it).
//!
//! The fold is where the tangent's frequency part changes sign; the stretch goes on until the
//! branch runs mostly along the frequency again, in the opposite direction, and natural
//! continuation takes over from there.

use nalgebra::{DMatrix, DVector};

use super::{finish, section_time, with_freq, ContinuationOptions, Solved};
use crate::model::{HybridModel, Phase, PlateModel};
use crate::ode::Tolerances;
use crate::orbits::shooting::{free_coords, multipliers, return_map, PeriodicOrbit, Reduced};
use crate::scenario::params::ModelParams;

/// Steps along the branch tried around a fold.
const MAX_STEPS: usize = 80;
/// Steps tried before the first fold: where none comes, natural continuation failed for
/// another reason (a grazing, the end of a basin).
const MAX_STEPS_TO_FOLD: usize = 40;
/// Newton iterations per step.
const MAX_ITERATIONS: usize = 8;
/// First, smallest and largest step along the branch, in the scaled coordinates.
const DS_START: f64 = 0.02;
const DS_MIN: f64 = 1e-4;
const DS_MAX: f64 = 0.2;

/// A fold passed on the stretch.
pub(super) struct Fold {
    /// Its frequency, Hz: the extremum of a parabola through the two points beside it with the
    /// frequency slopes of their tangents.
    pub freq_hz: f64,
    /// The frequencies of the two points beside it and the fold's own, lowest and highest, Hz.
    pub bracket_hz: [f64; 2],
    /// Index in [`Turn::points`] of the first point past it.
    pub past: usize,
}

/// The stretch of a branch around one or more folds.
pub(super) struct Turn {
    /// The solved points after the start, in the order continued (the last one is where natural
    /// continuation goes on, in direction `dir`).
    pub points: Vec<Solved>,
    /// The folds passed, in order (at least one).
    pub folds: Vec<Fold>,
    /// The direction the branch runs at the last point: +1 towards higher frequencies.
    pub dir: f64,
}

/// One point of the stretch: the orbit's free coordinates at the fixed section, its frequency,
/// and the unit tangent there (`d + 1` components, the last the frequency's).
#[derive(Clone)]
struct ArcPoint {
    u: Reduced,
    f_hz: f64,
    tangent: DVector<f64>,
}

/// The fixed parts of the stretch.
struct Stretch<'a> {
    base: &'a ModelParams,
    tol: Tolerances,
    angle_rad: f64,
    phase: Phase,
    period: u32,
    scale: Reduced,
    sigma_hz: f64,
    fd_step: f64,
}

impl Stretch<'_> {
    fn free(&self) -> &'static [usize] {
        free_coords(self.phase)
    }

    fn t0_s(&self, params: &ModelParams) -> f64 {
        section_time(
            self.angle_rad - crate::model::reduce_angle_rad(params.exciter.phase_rad),
            params,
        )
    }

    fn eval(&self, u: &Reduced, f_hz: f64) -> Option<Reduced> {
        let params = with_freq(self.base, f_hz);
        params.validate().ok()?;
        return_map(
            &params,
            self.tol,
            self.t0_s(&params),
            self.phase,
            self.period,
            u,
        )
        .ok()
    }

    /// The residual `(P(u) - u) / scale` and the `d x (d + 1)` matrix `[DP - I, ∂P/∂(f/σ)]` in
    /// scaled coordinates.
    fn linearise(&self, u: &Reduced, f_hz: f64) -> Option<(DVector<f64>, DMatrix<f64>)> {
        let free = self.free();
        let d = free.len();
        let pu = self.eval(u, f_hz)?;
        let g = DVector::from_iterator(d, free.iter().map(|&i| (pu[i] - u[i]) / self.scale[i]));
        let mut a = DMatrix::zeros(d, d + 1);
        let h = self.fd_step;
        for (col, &j) in free.iter().enumerate() {
            let mut up = *u;
            up[j] += h * self.scale[j];
            PlateModel::constrain(&mut up, self.phase);
            let pp = self.eval(&up, f_hz)?;
            for (row, &i) in free.iter().enumerate() {
                a[(row, col)] = (pp[i] - pu[i]) / self.scale[i] / h;
            }
            a[(col, col)] -= 1.0;
        }
        let pf = self.eval(u, f_hz + h * self.sigma_hz)?;
        for (row, &i) in free.iter().enumerate() {
            a[(row, d)] = (pf[i] - pu[i]) / self.scale[i] / h;
        }
        Some((g, a))
    }

    /// The unit tangent of `a`'s null space whose product with `orient` is positive.
    fn tangent(a: &DMatrix<f64>, orient: &DVector<f64>) -> Option<DVector<f64>> {
        let d = a.nrows();
        let m = bordered(a, orient);
        let mut rhs = DVector::zeros(d + 1);
        rhs[d] = 1.0;
        let t = m.lu().solve(&rhs)?;
        let n = t.norm();
        (n.is_finite() && n > 0.0).then(|| t / n)
    }

    /// One step `ds` along the tangent from `at`: the corrected point, or `None` where Newton
    /// fails.
    fn step(&self, at: &ArcPoint, ds: f64, accept_tol: f64) -> Option<(ArcPoint, DMatrix<f64>)> {
        let free = self.free();
        let d = free.len();
        let z_at = |u: &Reduced, f: f64| {
            DVector::from_iterator(
                d + 1,
                free.iter()
                    .map(|&i| u[i] / self.scale[i])
                    .chain(std::iter::once(f / self.sigma_hz)),
            )
        };
        let z0 = z_at(&at.u, at.f_hz);
        let mut z = &z0 + ds * &at.tangent;
        let unpack = |z: &DVector<f64>| {
            let mut u = at.u;
            for (k, &i) in free.iter().enumerate() {
                u[i] = z[k] * self.scale[i];
            }
            PlateModel::constrain(&mut u, self.phase);
            (u, z[d] * self.sigma_hz)
        };
        for _ in 0..MAX_ITERATIONS {
            let (u, f) = unpack(&z);
            let (g, a) = self.linearise(&u, f)?;
            let arc = at.tangent.dot(&(&z - &z0)) - ds;
            if g.amax() <= accept_tol && arc.abs() <= accept_tol {
                let tangent = Self::tangent(&a, &at.tangent)?;
                return Some((
                    ArcPoint {
                        u,
                        f_hz: f,
                        tangent,
                    },
                    a,
                ));
            }
            let m = bordered(&a, &at.tangent);
            let mut rhs = DVector::zeros(d + 1);
            rhs.rows_mut(0, d).copy_from(&(-&g));
            rhs[d] = -arc;
            z += m.lu().solve(&rhs)?;
            if !z.iter().all(|v| v.is_finite()) {
                return None;
            }
        }
        None
    }

    /// The solved orbit at `p` (its figures, and a section of its own for natural continuation),
    /// with the multipliers of `a`'s square part.
    fn solved(&self, p: &ArcPoint, a: &DMatrix<f64>) -> Option<Solved> {
        let d = a.nrows();
        let mut jac = a.view((0, 0), (d, d)).into_owned();
        for k in 0..d {
            jac[(k, k)] += 1.0;
        }
        let params = with_freq(self.base, p.f_hz);
        let orbit = PeriodicOrbit {
            period: self.period,
            t0_s: self.t0_s(&params),
            phase: self.phase,
            state: p.u,
            multipliers: multipliers(&jac),
            iterations: 0,
            residual: 0.0,
            periods_integrated: 0,
            jacobian: None,
        };
        finish(&params, self.tol, orbit).ok()
    }
}

/// The `d x (d + 1)` matrix `a` with `row` below it: square, the Newton matrix of the stretch.
fn bordered(a: &DMatrix<f64>, row: &DVector<f64>) -> DMatrix<f64> {
    let d = a.nrows();
    let mut m = DMatrix::zeros(d + 1, d + 1);
    m.view_mut((0, 0), (d, d + 1)).copy_from(a);
    m.row_mut(d).copy_from(&row.transpose());
    m
}

/// Follows the branch of `last` (continued in direction `dir`, where natural continuation
/// failed) around its fold, for at most `MAX_STEPS` steps; `lo_hz..hi_hz` bounds the frequency.
pub(super) fn turn(
    last: &Solved,
    dir: f64,
    lo_hz: f64,
    hi_hz: f64,
    tol: Tolerances,
    opts: &ContinuationOptions,
) -> Option<Turn> {
    let orbit = last.orbit();
    let stretch = Stretch {
        base: &last.params,
        tol,
        angle_rad: last.angle_rad,
        phase: orbit.phase,
        period: orbit.period,
        scale: last.scale,
        sigma_hz: opts.step_hz,
        fd_step: opts.shooting.fd_step,
    };
    let d = stretch.free().len();
    let f0 = last.point.freq_hz;
    let (_, a) = stretch.linearise(&orbit.state, f0)?;
    let mut forward = DVector::zeros(d + 1);
    forward[d] = dir;
    let mut at = ArcPoint {
        u: orbit.state,
        f_hz: f0,
        tangent: Stretch::tangent(&a, &forward)?,
    };
    let mut ds = DS_START;
    let mut points: Vec<Solved> = Vec::new();
    let mut folds: Vec<Fold> = Vec::new();
    // The direction the branch runs in now (the sign of the tangent's frequency part).
    let mut running = dir;
    let accept = opts.shooting.accept_tol;
    for _ in 0..MAX_STEPS {
        if folds.is_empty() && points.len() >= MAX_STEPS_TO_FOLD {
            // No fold where natural continuation failed: something else ended the branch.
            return None;
        }
        let Some((next, a)) = stretch.step(&at, ds, accept) else {
            ds *= 0.5;
            if ds < DS_MIN {
                return None;
            }
            continue;
        };
        if next.f_hz < lo_hz || next.f_hz > hi_hz {
            return None;
        }
        let (tf_old, tf_new) = (at.tangent[d], next.tangent[d]);
        points.push(stretch.solved(&next, &a)?);
        if tf_old * running > 0.0 && tf_new * running <= 0.0 {
            let freq_hz = extremum(at.f_hz, tf_old, next.f_hz, tf_new, running);
            let lo = at.f_hz.min(next.f_hz).min(freq_hz);
            let hi = at.f_hz.max(next.f_hz).max(freq_hz);
            folds.push(Fold {
                freq_hz,
                bracket_hz: [lo, hi],
                past: points.len() - 1,
            });
            running = -running;
        }
        at = next;
        if let Some(last_fold) = folds.last() {
            // Back to natural continuation once the branch runs mostly along the frequency
            // again, a few steps beyond the last fold.
            let beyond = points.len() - last_fold.past;
            if beyond >= 2 && (at.tangent[d] * running >= 0.3 || beyond >= 12) {
                return Some(Turn {
                    points,
                    folds,
                    dir: running,
                });
            }
        }
        ds = (ds * 1.3).min(DS_MAX);
    }
    None
}

/// The frequency extremum between two points `(f_a, tf_a)`, `(f_b, tf_b)` of a branch whose
/// tangents' frequency parts change sign between them (from the sign of `running` to the other):
/// with `df/ds` linear in `s` (a parabola `f(s)`), the fold lies at
/// `f_a + (f_b - f_a) tf_a² / (tf_a² - tf_b²)`, beyond both points. Where the two slopes are
/// nearly opposite (the parabola's vertex midway, `f_a ≈ f_b`) the farther point stands in.
fn extremum(f_a: f64, tf_a: f64, f_b: f64, tf_b: f64, running: f64) -> f64 {
    let den = tf_a * tf_a - tf_b * tf_b;
    let far = if running > 0.0 {
        f_a.max(f_b)
    } else {
        f_a.min(f_b)
    };
    if den.abs() <= 1e-9 * tf_a * tf_a {
        return far;
    }
    let f = f_a + (f_b - f_a) * tf_a * tf_a / den;
    // The vertex lies beyond the farther point (a max-fold when running up), never short of it;
    // a wild value (a corner, not a parabola) is kept to within a step of the points.
    let limit = (f_b - f_a).abs();
    if running > 0.0 {
        f.clamp(far, far + limit)
    } else {
        f.clamp(far - limit, far)
    }
}

#[cfg(test)]
mod tests {
    use super::extremum;

    #[test]
    fn the_extremum_of_a_parabola_is_found_from_two_points_and_their_slopes() {
        // f(s) = 30 - (s - 0.3)^2 at s = 0.1 and 0.4: slopes 0.4 and -0.2.
        let f = |s: f64| 30.0 - (s - 0.3) * (s - 0.3);
        let x = extremum(f(0.1), 0.4, f(0.4), -0.2, 1.0);
        assert!((x - 30.0).abs() < 1e-12, "{x}");
        // Turning at a minimum while running down.
        let g = |s: f64| 29.0 + 2.0 * (s - 0.5) * (s - 0.5);
        let y = extremum(g(0.2), -1.2, g(0.7), 0.8, -1.0);
        assert!((y - 29.0).abs() < 1e-12, "{y}");
    }
}
