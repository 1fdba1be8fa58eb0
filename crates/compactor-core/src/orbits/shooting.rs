//! Periodic orbits by shooting: Newton's method on the stroboscopic map, and their Floquet
//! multipliers.
//!
//! The motion is periodic only in relative quantities (settlement makes `z1`, `z2`, `z_p` drift),
//! and the model is invariant under a common shift of `z1`, `z2` and `z_p`. So an orbit is sought
//! in **reduced coordinates** ([`Reduced`]): `[z1 - z_p, z1', z2 - z_p, z2', z_e, F_L]`, at a
//! section `t0 + k T` that the caller chooses away from events, in a fixed soil phase. Not every
//! coordinate is free in every phase (in contact `z_e = z1 - z_p`; `F_L` is a state only in
//! loading), so Newton works on the phase's free coordinates ([`free_coords`]): 4 in
//! unloading, 5 in loading and in flight.
//!
//! The map `P^p` (integrate `p` periods from the section) is evaluated with the same integrator,
//! event location and resets as every other run, and its Jacobian by forward differences through
//! that event logic. We chose finite differences over variational equations with saltation
//! matrices: the saltation matrices would be a second, hand-derived copy of the four events and
//! their resets that must be kept in step with the model, while differences reuse the code that
//! is already trusted; they cost `d + 1` runs of `p` periods per Jacobian (d ≤ 5), and their
//! accuracy (about 1e-6 of a multiplier at the default step, checked against the closed form of
//! the linear case) is far finer than any stability decision needs. The eigenvalues of the
//! Jacobian `DP^p` at the orbit are its **Floquet multipliers**: all inside the unit circle means
//! the orbit attracts, and the leading one (largest modulus) says how fast: a deviation shrinks by
//! `|μ|` per `p` periods.
//!
//! [`shoot`] finds one orbit from a start near it; deciding which orbit the machine reaches is
//! [`crate::modes::classify`]'s job.

//!
//! The shooting is written once for any [`HybridModel`] ([`shoot_model`], `minimal_period_of`):
//! the model says what its section's coordinates are and which of them Newton may vary. The
//! functions without `_model` are the vertical model's.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use thiserror::Error;

use crate::model::{HybridModel, Phase, PlateModel, State, STATE_LEN};
use crate::ode::Tolerances;
use crate::scenario::params::ModelParams;
use crate::simulate::{SimError, Simulation};

pub(crate) use crate::model::vertical::{expand, REDUCED_LEN};
pub use crate::model::vertical::{free_coords, reduce, Reduced};

/// Settings of [`shoot`]. See [`Default`] for the values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct ShootingOptions {
    /// Most Newton iterations. Default 8.
    pub max_iterations: u32,
    /// Converged when the orbit closes to this fraction of each coordinate's scale. Default 1e-9.
    pub tol: f64,
    /// Accepted as converged, if `tol` is not reached within `max_iterations` because the
    /// integration's own noise stops the iteration, when it closes to this. Default 1e-7.
    pub accept_tol: f64,
    /// Forward-difference step, as a fraction of each coordinate's scale. Default 1e-6.
    pub fd_step: f64,
    /// A period-`p` orbit that closes after a divisor `d` of `p` to this fraction of the scale
    /// is a period-`d` orbit. Default 1e-5 (the time-stepping classifier's tolerance).
    pub divisor_tol: f64,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        Self {
            max_iterations: 8,
            tol: 1e-9,
            accept_tol: 1e-7,
            fd_step: 1e-6,
            divisor_tol: 1e-5,
        }
    }
}

/// Why no orbit was found.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ShootError {
    /// A run from a trial state failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The trial returned in another soil phase than it started in (the section is too close to
    /// an event, or the trial left the orbit's neighbourhood).
    #[error("period {period}: started in phase {from} at the section, returned in {to}")]
    PhaseChanged {
        /// The period tried.
        period: u32,
        /// Phase at the start (the model's phase, as `Debug` writes it).
        from: String,
        /// Phase on return.
        to: String,
    },
    /// Newton did not close the orbit.
    #[error("period {period}: Newton did not converge in {iterations} iterations (closes to {residual:.1e} of the scale)")]
    NotConverged {
        /// The period tried.
        period: u32,
        /// Iterations made.
        iterations: u32,
        /// Scaled residual reached.
        residual: f64,
    },
    /// The Jacobian was singular (a multiplier of exactly 1).
    #[error("period {period}: singular Newton matrix")]
    Singular {
        /// The period tried.
        period: u32,
    },
}

/// A complex Floquet multiplier.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Multiplier {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Multiplier {
    /// `|μ|`.
    pub fn modulus(&self) -> f64 {
        self.re.hypot(self.im)
    }

    /// `arg μ` in `(-π, π]`, rad: 0 for a real positive multiplier (a fold approaches at +1), π
    /// for a real negative one (a period doubling approaches at -1).
    pub fn arg_rad(&self) -> f64 {
        self.im.atan2(self.re)
    }
}

/// A periodic orbit of the stroboscopic map and its stability: in the vertical model's phase
/// `P` and coordinates `R` (with their square matrix `J`) unless given others
/// (`OrbitOf` names a model's).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeriodicOrbit<P = Phase, R = Reduced, J = [Reduced; REDUCED_LEN]> {
    /// Period in exciter periods.
    pub period: u32,
    /// Time of the section, s (any `t0_s + k T` is the same point of the orbit).
    pub t0_s: f64,
    /// Soil phase at the section.
    pub phase: P,
    /// The orbit's reduced coordinates at the section.
    pub state: R,
    /// Floquet multipliers (eigenvalues of `DP^p`), largest modulus first.
    pub multipliers: Vec<Multiplier>,
    /// Newton iterations made.
    pub iterations: u32,
    /// How well the orbit closes, relative to the coordinate scales.
    pub residual: f64,
    /// Exciter periods integrated to find it (trials and Jacobians).
    pub periods_integrated: u64,
    /// `DP^p` at the orbit, in the reduced coordinates' own units: entry `[i][j]` is
    /// `∂P_i/∂u_j` for free coordinates `i`, `j` of `phase` ([`free_coords`]), zero elsewhere.
    /// `None` where the orbit was not closed by [`shoot`] at this section: continuation moves
    /// its orbits' sections after Newton, and its pseudo-arclength points keep their own matrix
    /// (the multipliers do not depend on the section, the matrix does). Not serialised, but
    /// compared by `PartialEq`.
    #[serde(skip)]
    pub jacobian: Option<J>,
}

/// The periodic orbit type of model `M`.
pub(crate) type OrbitOf<M, const N: usize> = PeriodicOrbit<
    <M as HybridModel<N>>::Phase,
    <M as HybridModel<N>>::Reduced,
    <M as HybridModel<N>>::Jacobian,
>;

impl<P, R, J> PeriodicOrbit<P, R, J> {
    /// The multiplier of largest modulus.
    pub fn leading(&self) -> Multiplier {
        self.multipliers[0]
    }

    /// True when every multiplier lies inside the unit circle.
    pub fn is_stable(&self) -> bool {
        self.leading().modulus() < 1.0
    }
}

impl PeriodicOrbit {
    /// The raw state of the orbit at the section, with plastic displacement `z_p_m` and soil
    /// work `soil_work_j`.
    pub(crate) fn raw_state(&self, z_p_m: f64, soil_work_j: f64) -> State {
        expand(&self.state, self.phase, z_p_m, soil_work_j)
    }
}

/// One evaluation of `P^p`: integrates `p` periods from `(t0_s, u, phase)`.
struct Map<'a, M: HybridModel<N>, const N: usize> {
    model: &'a M,
    tol: Tolerances,
    t0_s: f64,
    phase: M::Phase,
    period: u32,
    periods_integrated: u64,
}

impl<'a, M: HybridModel<N>, const N: usize> Map<'a, M, N> {
    fn new(model: &'a M, tol: Tolerances, t0_s: f64, phase: M::Phase, period: u32) -> Self {
        Self {
            model,
            tol,
            t0_s,
            phase,
            period,
            periods_integrated: 0,
        }
    }

    fn eval(&mut self, u: &M::Reduced) -> Result<M::Reduced, ShootError> {
        let y = self.model.expand(u, self.phase);
        let mut sim = Simulation::of_model(self.model.clone(), self.tol, self.t0_s, y, self.phase)?;
        let t_end = self.t0_s + self.period as f64 * sim.period_s();
        sim.run_until(t_end, &mut ())?;
        self.periods_integrated += self.period as u64;
        let (y, to) = sim.raw_state();
        if to != self.phase {
            return Err(ShootError::PhaseChanged {
                period: self.period,
                from: format!("{:?}", self.phase),
                to: format!("{to:?}"),
            });
        }
        Ok(self.model.reduce(&y))
    }
}

/// A point of a run at a section: time, raw state and soil phase (the vertical model's
/// unless given another phase type and state length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section<P = Phase, const N: usize = STATE_LEN> {
    /// Time, s.
    pub t0_s: f64,
    /// Raw state.
    pub y: [f64; N],
    /// Soil phase.
    pub phase: P,
}

impl<P: Copy, const N: usize> Section<P, N> {
    /// Where `sim` stands now.
    pub fn of<M: HybridModel<N, Phase = P>>(sim: &Simulation<M, N>) -> Self {
        let (y, phase) = sim.raw_state();
        Self {
            t0_s: sim.t_s(),
            y,
            phase,
        }
    }
}

/// A shooting's answer and its cost: the exciter periods integrated count whether or not an
/// orbit was found (the classifier charges them to the cell).
#[derive(Debug, Clone)]
#[must_use]
pub struct Shot<T> {
    /// The orbit, or why there is none.
    pub orbit: Result<T, ShootError>,
    /// Exciter periods integrated.
    pub periods_integrated: u64,
}

impl<T> Shot<T> {
    /// The orbit, its cost added to `periods_integrated`.
    pub(crate) fn counted(self, periods_integrated: &mut u64) -> Result<T, ShootError> {
        *periods_integrated += self.periods_integrated;
        self.orbit
    }

    /// `then` of the orbit found (nothing more where there is none), the costs of both added.
    pub(crate) fn and_then<U>(self, then: impl FnOnce(T) -> Shot<U>) -> Shot<U> {
        match self.orbit {
            Ok(o) => {
                let next = then(o);
                Shot {
                    orbit: next.orbit,
                    periods_integrated: self.periods_integrated + next.periods_integrated,
                }
            }
            Err(e) => Shot {
                orbit: Err(e),
                periods_integrated: self.periods_integrated,
            },
        }
    }

    fn failed(e: impl Into<ShootError>) -> Self {
        Shot {
            orbit: Err(e.into()),
            periods_integrated: 0,
        }
    }
}

/// Finds the period-`p` orbit near `start`, by Newton's method on `P^p(u) = u` in the free
/// coordinates of the start's phase, scaled by `scale` (each reduced coordinate's amplitude).
/// Damped: a step that does not reduce the residual is halved, at most three times.
pub fn shoot(
    params: &ModelParams,
    tol: Tolerances,
    start: &Section,
    period: u32,
    scale: &Reduced,
    opts: &ShootingOptions,
) -> Shot<PeriodicOrbit> {
    if let Err(e) = params.validate() {
        return Shot::failed(SimError::from(e));
    }
    let model = PlateModel::new(params);
    shoot_model(&model, tol, start, period, scale, opts)
}

/// [`shoot`] for any model: `model` (its phase is set from the start) gives the
/// dynamics and the section's coordinates.
pub fn shoot_model<M: HybridModel<N>, const N: usize>(
    model: &M,
    tol: Tolerances,
    start: &Section<M::Phase, N>,
    period: u32,
    scale: &M::Reduced,
    opts: &ShootingOptions,
) -> Shot<OrbitOf<M, N>> {
    let mut map = Map::new(model, tol, start.t0_s, start.phase, period);
    let orbit = newton(&mut map, &start.y, scale, opts);
    Shot {
        orbit,
        periods_integrated: map.periods_integrated,
    }
}

fn newton<M: HybridModel<N>, const N: usize>(
    map: &mut Map<'_, M, N>,
    y0: &[f64; N],
    scale: &M::Reduced,
    opts: &ShootingOptions,
) -> Result<OrbitOf<M, N>, ShootError> {
    let (t0_s, phase, period) = (map.t0_s, map.phase, map.period);
    let free = M::free_coords(phase);
    let free = &free[..];
    let d = free.len();
    let sc = scale.as_ref();
    let mut u = map.model.reduce(y0);
    M::constrain(&mut u, phase);
    let residual_of = |u: &M::Reduced, pu: &M::Reduced| -> DVector<f64> {
        let (u, pu) = (u.as_ref(), pu.as_ref());
        DVector::from_iterator(d, free.iter().map(|&i| (pu[i] - u[i]) / sc[i]))
    };
    let mut pu = map.eval(&u)?;
    let mut g = residual_of(&u, &pu);
    let mut jac = DMatrix::<f64>::zeros(d, d);
    let mut iterations = 0;
    let mut fresh_jacobian_at = None;
    let mut slow = 0;
    loop {
        let r = g.amax();
        let converged = r <= opts.tol;
        let out_of_iterations = iterations >= opts.max_iterations;
        if converged || out_of_iterations {
            if !converged && r > opts.accept_tol {
                return Err(ShootError::NotConverged {
                    period,
                    iterations,
                    residual: r,
                });
            }
            // The multipliers from a Jacobian at the orbit itself.
            if fresh_jacobian_at != Some(iterations) {
                jacobian(map, &u, &pu, free, scale, opts.fd_step, &mut jac)?;
            }
            return Ok(PeriodicOrbit {
                period,
                t0_s,
                phase,
                state: u,
                multipliers: multipliers(&jac),
                iterations,
                residual: r,
                periods_integrated: map.periods_integrated,
                jacobian: Some(unscaled_of::<M, N>(&jac, free, scale)),
            });
        }
        jacobian(map, &u, &pu, free, scale, opts.fd_step, &mut jac)?;
        fresh_jacobian_at = Some(iterations);
        // Newton: (DP - I) δ = -(P(u) - u), in scaled coordinates.
        let mut a = jac.clone();
        for i in 0..d {
            a[(i, i)] -= 1.0;
        }
        let delta = a
            .lu()
            .solve(&(-&g))
            .ok_or(ShootError::Singular { period })?;
        let mut lambda = 1.0;
        let mut accepted = None;
        for _ in 0..4 {
            let mut trial = u;
            for (k, &i) in free.iter().enumerate() {
                trial.as_mut()[i] += lambda * delta[k] * sc[i];
            }
            M::constrain(&mut trial, phase);
            match map.eval(&trial) {
                Ok(pt) => {
                    let gt = residual_of(&trial, &pt);
                    if gt.amax() < r || lambda < 0.2 {
                        accepted = Some((trial, pt, gt));
                        break;
                    }
                }
                Err(ShootError::PhaseChanged { .. }) if lambda > 0.2 => {}
                Err(e) => return Err(e),
            }
            lambda *= 0.5;
        }
        let (trial, pt, gt) = accepted.ok_or(ShootError::NotConverged {
            period,
            iterations: iterations + 1,
            residual: r,
        })?;
        // Newton converges fast or not at all: two iterations in a row that do not halve the
        // residual mean the start is outside the basin (or the map is not smooth there).
        let ratio = gt.amax() / r;
        slow = if ratio > 0.5 { slow + 1 } else { 0 };
        u = trial;
        pu = pt;
        g = gt;
        iterations += 1;
        if slow >= 2 && g.amax() > opts.accept_tol {
            return Err(ShootError::NotConverged {
                period,
                iterations,
                residual: g.amax(),
            });
        }
    }
}

/// The same orbit with its smallest period: a fixed point of `P^p` may be one of `P^d` for a
/// divisor `d` of `p` (a period-1 orbit is also a period-2 one). Each divisor, smallest first,
/// is tried by running the orbit `d` periods; where it closes to `opts.divisor_tol` (not finer:
/// the `p`-period map and `p/d` applications of the `d`-period one differ by the integration
/// error), Newton is rerun for period `d` from there (for the multipliers of `P^d`).
pub(crate) fn minimal_period(
    params: &ModelParams,
    tol: Tolerances,
    orbit: PeriodicOrbit,
    scale: &Reduced,
    opts: &ShootingOptions,
) -> Shot<PeriodicOrbit> {
    if let Err(e) = params.validate() {
        return Shot::failed(SimError::from(e));
    }
    let model = PlateModel::new(params);
    minimal_period_of(&model, tol, orbit, scale, opts)
}

/// [`minimal_period`] for any model.
pub(crate) fn minimal_period_of<M: HybridModel<N>, const N: usize>(
    model: &M,
    tol: Tolerances,
    orbit: OrbitOf<M, N>,
    scale: &M::Reduced,
    opts: &ShootingOptions,
) -> Shot<OrbitOf<M, N>> {
    let mut periods_integrated = 0;
    let p = orbit.period;
    let free = M::free_coords(orbit.phase);
    let (sc, at) = (scale.as_ref(), orbit.state.as_ref());
    for d in (1..p).filter(|d| p.is_multiple_of(*d)) {
        let mut map = Map::new(model, tol, orbit.t0_s, orbit.phase, d);
        let back = map.eval(&orbit.state);
        periods_integrated += map.periods_integrated;
        let Ok(back) = back else { continue };
        let r = free
            .iter()
            .map(|&i| ((back.as_ref()[i] - at[i]) / sc[i]).abs())
            .fold(0.0, f64::max);
        if r <= opts.divisor_tol {
            let start = Section {
                t0_s: orbit.t0_s,
                y: model.expand(&orbit.state, orbit.phase),
                phase: orbit.phase,
            };
            let iterations = orbit.iterations;
            let shorter = shoot_model(model, tol, &start, d, scale, opts);
            return Shot {
                orbit: shorter.orbit.map(|mut o| {
                    o.iterations += iterations;
                    o
                }),
                periods_integrated: periods_integrated + shorter.periods_integrated,
            };
        }
    }
    Shot {
        orbit: Ok(orbit),
        periods_integrated,
    }
}

/// `DP^p` in scaled free coordinates, by forward differences around `u` (where `P^p(u) = pu`).
fn jacobian<M: HybridModel<N>, const N: usize>(
    map: &mut Map<'_, M, N>,
    u: &M::Reduced,
    pu: &M::Reduced,
    free: &[usize],
    scale: &M::Reduced,
    step: f64,
    jac: &mut DMatrix<f64>,
) -> Result<(), ShootError> {
    let sc = scale.as_ref();
    for (col, &j) in free.iter().enumerate() {
        let mut up = *u;
        up.as_mut()[j] += step * sc[j];
        M::constrain(&mut up, map.phase);
        let pp = map.eval(&up)?;
        for (row, &i) in free.iter().enumerate() {
            jac[(row, col)] = (pp.as_ref()[i] - pu.as_ref()[i]) / sc[i] / step;
        }
    }
    Ok(())
}

/// The scaled Jacobian `jac` on `free` in the coordinates' own units.
fn unscaled_of<M: HybridModel<N>, const N: usize>(
    jac: &DMatrix<f64>,
    free: &[usize],
    scale: &M::Reduced,
) -> M::Jacobian {
    let sc = scale.as_ref();
    let mut out = M::Jacobian::default();
    for (row, &i) in free.iter().enumerate() {
        for (col, &j) in free.iter().enumerate() {
            out.as_mut()[i].as_mut()[j] = jac[(row, col)] * sc[i] / sc[j];
        }
    }
    out
}

/// `P^p(u)` for a start `u` at `(t0_s, phase)`: the reduced state `period` periods on (an error
/// where the run fails or returns in another phase).
pub(crate) fn return_map(
    params: &ModelParams,
    tol: Tolerances,
    t0_s: f64,
    phase: Phase,
    period: u32,
    u: &Reduced,
) -> Result<Reduced, ShootError> {
    params.validate().map_err(SimError::from)?;
    let model = PlateModel::new(params);
    Map::new(&model, tol, t0_s, phase, period).eval(u)
}

/// Eigenvalues of `m`, largest modulus first.
pub(crate) fn multipliers(m: &DMatrix<f64>) -> Vec<Multiplier> {
    let mut mu: Vec<Multiplier> = m
        .clone()
        .complex_eigenvalues()
        .iter()
        .map(|c| Multiplier { re: c.re, im: c.im })
        .collect();
    mu.sort_by(|a, b| b.modulus().total_cmp(&a.modulus()));
    mu
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    /// A period-1 orbit of frame 3 (periodic loss of contact): Newton from a rough start closes
    /// it, and running the orbit one period returns to it.
    #[test]
    fn frame3_orbit_closes_and_attracts() {
        let s = Scenario::bundled("frame3").unwrap();
        let tol = Tolerances::default();
        let mut sim = Simulation::new(&s.params, tol).unwrap();
        sim.run_periods(30, &mut ()).unwrap();
        // A section a quarter period in: the plate is in flight or unloading there.
        let t0 = sim.t_s() + 0.25 * sim.period_s();
        sim.run_until(t0, &mut ()).unwrap();
        let start = Section::of(&sim);
        let phase = start.phase;
        let scale = [1e-3, 0.1, 1e-3, 0.1, 1e-3, 1e5];
        let orbit = shoot(
            &s.params,
            tol,
            &start,
            1,
            &scale,
            &ShootingOptions::default(),
        )
        .orbit
        .unwrap();
        assert!(orbit.residual <= 1e-7, "{orbit:?}");
        assert!(orbit.is_stable(), "{orbit:?}");
        let mut again =
            Simulation::with_state(&s.params, tol, t0, orbit.raw_state(0.0, 0.0), phase).unwrap();
        again.run_until(t0 + again.period_s(), &mut ()).unwrap();
        let back = reduce(&again.raw_state().0);
        for &i in free_coords(phase) {
            assert!(
                ((back[i] - orbit.state[i]) / scale[i]).abs() < 1e-7,
                "{i}: {} vs {}",
                back[i],
                orbit.state[i]
            );
        }
    }
}
