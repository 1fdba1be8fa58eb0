//! Bifurcation diagrams: the stroboscopic samples of a frequency sweep.

use serde::Serialize;

use super::Sweep;
use crate::ode::Tolerances;
use crate::scenario::params::ModelParams;
use crate::simulate::Simulation;

/// Stroboscopic samples of one frequency of a bifurcation diagram.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BifurcationPoint {
    /// Exciter frequency, Hz.
    pub freq_hz: f64,
    /// Sweep direction that produced it.
    pub sweep: Sweep,
    /// Largest soil force of each sampled period, N.
    pub peak_force_n: Vec<f64>,
    /// Plate velocity at each sampled period boundary (the Poincaré section), m/s.
    pub v1_section_m_s: Vec<f64>,
    /// The run's error, if it failed (the sweep then restarts from rest).
    pub error: Option<String>,
}

/// A bifurcation diagram along `freqs_hz`: at each frequency (in sweep order) run
/// `transient_periods`, then record `sample_periods` periods; each frequency continues from the
/// previous one's end state. `base` gives every other parameter.
pub fn bifurcation(
    base: &ModelParams,
    freqs_hz: &[f64],
    dir: Sweep,
    tol: Tolerances,
    transient_periods: u64,
    sample_periods: u64,
) -> Vec<BifurcationPoint> {
    use crate::simulate::{PeriodStats, Stroboscope};
    let mut order: Vec<f64> = freqs_hz.to_vec();
    order.sort_by(f64::total_cmp);
    if dir == Sweep::Down {
        order.reverse();
    }
    let mut prev: Option<Simulation> = None;
    let mut out = Vec::with_capacity(order.len());
    for f in order {
        let mut p = *base;
        p.exciter.freq_hz = f;
        let sim = match prev.take() {
            Some(old) => {
                let (y, phase) = old.raw_state();
                Simulation::with_state(&p, tol, 0.0, y, phase)
            }
            None => Simulation::new(&p, tol),
        };
        let mut stats = PeriodStats::default();
        let mut strobe = Stroboscope::default();
        let run = sim.and_then(|mut sim| {
            sim.run_periods(transient_periods, &mut ())?;
            sim.run_periods(sample_periods, &mut (&mut stats, &mut strobe))?;
            Ok(sim)
        });
        let error = match run {
            Ok(sim) => {
                prev = Some(sim);
                None
            }
            Err(e) => Some(e.to_string()),
        };
        out.push(BifurcationPoint {
            freq_hz: f,
            sweep: dir,
            peak_force_n: stats.periods().iter().map(|x| x.peak_force_n).collect(),
            v1_section_m_s: strobe.samples.iter().map(|s| s.1[1]).collect(),
            error,
        });
    }
    out
}
