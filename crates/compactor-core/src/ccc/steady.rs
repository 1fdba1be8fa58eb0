//! The compaction values of a model's steady state: the classifier brings the run onto its
//! attractor, then whole periods of it are sampled on a grid aligned with the period boundaries.

use serde::{Deserialize, Serialize};

use super::{compute_with, CccOptions, CccValues, Invalid, Window};
use crate::model::rocking::RockingGeometry;
use crate::model::HybridModel;
use crate::modes::{classify_run, ClassifyError, ClassifyOptions, SteadyState};
use crate::ode::Tolerances;
use crate::scenario::params::ModelParams;
use crate::simulate::{Grid, Observer, SimError, Simulation, StepView};

/// How the steady state is sampled. See [`Default`] for the values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyOptions {
    /// Exciter periods sampled (rounded up to a multiple of 2 and of the motion's period).
    /// Default 16.
    pub periods: u32,
    /// Samples per exciter period. Default 256: the trapezoid rule of Omega is then within
    /// `(2π/256)²/6 = 1e-4` of the loop integral, and harmonics up to 8 f are far below the
    /// grid's Nyquist frequency.
    pub samples_per_period: u32,
    /// A periodic steady state (the classification has a period `p`) is sampled over one cycle
    /// only, `p` periods rounded up to a multiple of 2 (for `f/2`): the orbit repeats, so more
    /// periods give the same components, and [`CccOptions::min_periods`] (a guard against a
    /// recording's noise) does not apply to the cycle. Default false; [`SteadyOptions::map`].
    pub one_cycle: bool,
}

impl Default for SteadyOptions {
    fn default() -> Self {
        Self {
            periods: 16,
            samples_per_period: 256,
            one_cycle: false,
        }
    }
}

impl SteadyOptions {
    /// A map cell's: one cycle of a periodic cell, [`Default`]'s 16 periods of any other, at
    /// [`Default`]'s 256 samples per period (`docs/ccc.md`, "On a map": fewer samples cost
    /// Omega more than the trapezoid rule's estimate, the contact force having corners).
    pub fn map() -> Self {
        Self {
            one_cycle: true,
            ..Self::default()
        }
    }
}

/// The values of the steady state `sim` stands in (on a period boundary, as
/// [`classify_run`] leaves it), classified as `c`; `sim` is run on by the periods sampled (and
/// one more, or with [`SteadyOptions::one_cycle`] half a sample, to reach the last grid point).
/// The signals are those of a sensor on the plate's centre ([`HybridModel::centre_signals`]:
/// on the rocking model its heave and the force of both edges).
pub fn steady_state_values<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    c: &SteadyState,
    steady: &SteadyOptions,
    opts: &CccOptions,
) -> Result<CccValues, SimError> {
    let freq = sim.model().params().exciter.freq_hz;
    let unit = super::cycle_unit(c.period);
    // One cycle only where the unit is whole periods of the orbit: a period the unit does not
    // cover (above 64) is sampled as a cell without a period is.
    let one_cycle = steady.one_cycle && c.period.is_some_and(|p| unit.is_multiple_of(p));
    let periods = if one_cycle {
        unit
    } else {
        steady.periods.max(1).div_ceil(unit) * unit
    };
    let opts = &CccOptions {
        min_periods: if one_cycle {
            opts.min_periods.min(periods)
        } else {
            opts.min_periods
        },
        ..*opts
    };
    let per = u64::from(steady.samples_per_period.max(4));
    let rate = per as f64 * freq;
    let first = (sim.t_s() * rate).round() as u64;
    let mut grid = CentreGrid::new(rate, first, first + u64::from(periods) * per);
    if one_cycle {
        // Half a sample past the cycle's end: its last grid point, on a period boundary.
        sim.run_until(grid.end_s(), &mut grid)?;
    } else {
        // One period more than sampled, so that the grid point on the last boundary is reached.
        sim.run_periods(u64::from(periods) + 1, &mut grid)?;
    }
    let CentreGrid { t, a, z, fb, .. } = grid;
    let (z, fit_trend) = if one_cycle {
        (cycle_detrended(&t, &z), false)
    } else {
        (z, true)
    };
    let window = Window::model(&t, &a, &z, &fb, freq, c.mode, c.period);
    // The grid's rate is far above 2f and its times increase: compute cannot refuse them.
    Ok(compute_with(&window, opts, fit_trend).expect("a simulated grid is a valid window"))
}

/// The centre sensor's signals ([`HybridModel::centre_signals`]) on the grid `k / rate_hz`,
/// `k = first ..= last`, from the dense output: only the three channels the values read, so
/// the sampling keeps no whole observations.
struct CentreGrid {
    grid: Grid,
    t: Vec<f64>,
    a: Vec<f64>,
    z: Vec<f64>,
    fb: Vec<f64>,
}

impl CentreGrid {
    fn new(rate_hz: f64, first: u64, last: u64) -> Self {
        let grid = Grid::new(rate_hz, first, last);
        let n = grid.len_hint();
        Self {
            grid,
            t: Vec::with_capacity(n),
            a: Vec::with_capacity(n),
            z: Vec::with_capacity(n),
            fb: Vec::with_capacity(n),
        }
    }

    /// Where the run must end to reach the last grid point, s (half a sample past it).
    fn end_s(&self) -> f64 {
        self.grid.end_s()
    }
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for CentreGrid {
    fn on_step(&mut self, step: &StepView<'_, M, N>) {
        let Self { grid, t, a, z, fb } = self;
        grid.visit(step.t_start_s, step.t_end_s, |ti| {
            let [ai, zi, fi] = M::centre_signals(&step.state_at(ti));
            t.push(ti);
            a.push(ai);
            z.push(zi);
            fb.push(fi);
        });
    }
}

/// The displacement of one whole cycle of a periodic orbit without its settlement: the orbit
/// repeats but for the plastic settlement, so the settlement is exactly the difference of the
/// cycle's ends, spread linearly (the grid's first and last samples lie on the cycle's ends).
fn cycle_detrended(t: &[f64], z: &[f64]) -> Vec<f64> {
    let (Some(&t0), Some(&t1), Some(&z0), Some(&z1)) = (t.first(), t.last(), z.first(), z.last())
    else {
        return z.to_vec();
    };
    let rate = if t1 > t0 { (z1 - z0) / (t1 - t0) } else { 0.0 };
    t.iter()
        .zip(z)
        .map(|(&t, &z)| z - rate * (t - t0))
        .collect()
}

/// Classifies the steady state of `params` as [`crate::modes::classify`] does, and computes its
/// compaction values: the classification's failure typed, as `classify`'s; the values' own
/// error beside a classification that stands (sampling the steady state failed). A map cell is
/// this with [`SteadyOptions::map`] ([`crate::map::MapSpec::run_cell`]).
pub fn classify_with_values(
    params: &ModelParams,
    tol: Tolerances,
    classify: &ClassifyOptions,
    steady: &SteadyOptions,
    opts: &CccOptions,
) -> Result<(SteadyState, Result<CccValues, SimError>), ClassifyError> {
    let mut sim = Simulation::new(params, tol).map_err(ClassifyError::before_run)?;
    let c = classify_run(&mut sim, classify)?;
    let values = steady_state_values(&mut sim, &c, steady, opts);
    Ok((c, values))
}

/// A map cell: its classification ([`crate::modes::classify`]'s result, the failure typed) and
/// its values ([`cell_values`]), or none for a failed cell; `geometry` for the rocking model.
pub(crate) fn map_values(
    params: &ModelParams,
    geometry: Option<&RockingGeometry>,
    tol: Tolerances,
    classify: &ClassifyOptions,
) -> (Result<SteadyState, ClassifyError>, Option<CccValues>) {
    match geometry {
        None => classified_values(Simulation::new(params, tol), classify),
        Some(g) => classified_values(Simulation::rocking(params, g, tol), classify),
    }
}

fn classified_values<M: HybridModel<N>, const N: usize>(
    sim: Result<Simulation<M, N>, SimError>,
    classify: &ClassifyOptions,
) -> (Result<SteadyState, ClassifyError>, Option<CccValues>) {
    let mut sim = match sim {
        Ok(s) => s,
        Err(e) => return (Err(ClassifyError::before_run(e)), None),
    };
    match classify_run(&mut sim, classify) {
        Ok(c) => {
            let values = cell_values(&mut sim, &c);
            (Ok(c), Some(values))
        }
        Err(e) => (Err(e), None),
    }
}

/// A classified map cell's values, with [`SteadyOptions::map`] and the default [`CccOptions`];
/// when sampling its steady state fails, every value is flagged [`Invalid::SamplingFailed`]
/// (the classification stands), so a map never holds values that are empty without a reason.
pub(crate) fn cell_values<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    c: &SteadyState,
) -> CccValues {
    let freq = sim.model().params().exciter.freq_hz;
    let sampled = steady_state_values(sim, c, &SteadyOptions::map(), &CccOptions::default());
    sampled_or_flagged(freq, sampled)
}

/// The values sampled, or values flagged [`Invalid::SamplingFailed`] when the sampling failed.
fn sampled_or_flagged(freq_hz: f64, sampled: Result<CccValues, SimError>) -> CccValues {
    sampled.unwrap_or_else(|_| CccValues::empty(freq_hz, 0, Invalid::SamplingFailed))
}

/// A swept map cell's values ([`cell_values`]), sampled on a copy of `sim`, so the next cell
/// starts where the classification ended (the values never move a sweep).
pub(crate) fn sweep_values<M: HybridModel<N>, const N: usize>(
    sim: &Simulation<M, N>,
    c: &SteadyState,
) -> CccValues {
    cell_values(&mut sim.clone(), c)
}
