//! The compaction values of a model's steady state: the classifier brings the run onto its
//! attractor, then whole periods of it are sampled on a grid aligned with the period boundaries.

use serde::{Deserialize, Serialize};

use super::{compute, CccOptions, CccValues, Window};
use crate::modes::{classify_run, ClassifyOptions, SteadyState};
use crate::ode::Tolerances;
use crate::scenario::params::ModelParams;
use crate::simulate::{GridSampler, SimError, Simulation};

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
}

impl Default for SteadyOptions {
    fn default() -> Self {
        Self {
            periods: 16,
            samples_per_period: 256,
        }
    }
}

/// The values of the steady state `sim` stands in (on a period boundary, as
/// [`classify_run`] leaves it), classified as `c`; `sim` is run on by the periods sampled.
pub fn steady_state_values(
    sim: &mut Simulation,
    c: &SteadyState,
    steady: &SteadyOptions,
    opts: &CccOptions,
) -> Result<CccValues, SimError> {
    let freq = sim.model().params().exciter.freq_hz;
    let unit = super::cycle_unit(c.period);
    let periods = steady.periods.max(1).div_ceil(unit) * unit;
    let per = u64::from(steady.samples_per_period.max(4));
    let rate = per as f64 * freq;
    let first = (sim.t_s() * rate).round() as u64;
    // One period more than sampled, so that the grid point on the last boundary is reached.
    let mut grid = GridSampler::new(rate, first, first + u64::from(periods) * per);
    sim.run_periods(u64::from(periods) + 1, &mut grid)?;
    let rows = grid.into_rows();
    let col = |f: fn(&crate::model::PlateState) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    let (t, a, z, fb) = (
        col(|r| r.t_s),
        col(|r| r.a1_m_s2),
        col(|r| r.z1_m),
        col(|r| r.soil_force_n),
    );
    let window = Window::model(&t, &a, &z, &fb, freq, c.mode, c.period);
    // The grid's rate is far above 2f and its times increase: compute cannot refuse them.
    Ok(compute(&window, opts).expect("a simulated grid is a valid window"))
}

/// Classifies the steady state of `params` as [`crate::modes::classify`] does, and computes its
/// compaction values; `None` for a failed run, or when sampling the steady state fails (the
/// classification, or the error, says why).
pub fn classify_with_values(
    params: &ModelParams,
    tol: Tolerances,
    classify: &ClassifyOptions,
    steady: &SteadyOptions,
    opts: &CccOptions,
) -> (SteadyState, Result<Option<CccValues>, SimError>) {
    let mut sim = match Simulation::new(params, tol) {
        Ok(s) => s,
        Err(e) => return (SteadyState::failed(e.to_string()), Err(e)),
    };
    let c = match classify_run(&mut sim, classify) {
        Ok(c) => c,
        Err(e) => return (e.into(), Ok(None)),
    };
    let values = steady_state_values(&mut sim, &c, steady, opts).map(Some);
    (c, values)
}
