//! Bifurcation diagrams: the stroboscopic samples of a frequency sweep.

use serde::Serialize;
use thiserror::Error;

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

/// The sweeps of a bifurcation diagram: the frequencies, and at each (in sweep order) the
/// periods run before sampling and the periods sampled; each frequency continues from the
/// previous one's end state. [`sweep`](Self::sweep) checks it against the bounds below first.
///
/// The bounds keep a diagram within hours on one core, at about 30 µs an exciter period, and
/// each is far above what a diagram needs (the defaults of `compactor bifurcation`: a 0.25 Hz
/// grid, 200 periods before 32 samples).
///
/// ```
/// use compactor_core::map::{BifurcationSpec, Sweep};
/// use compactor_core::{ode::Tolerances, Scenario};
/// let base = Scenario::bundled("frame3").unwrap().params;
/// let spec = BifurcationSpec { freqs_hz: vec![30.0, 35.0], transient_periods: 50, sample_periods: 4 };
/// let up = spec.sweep(&base, Sweep::Up, Tolerances::default(), &|| {}).unwrap();
/// assert_eq!(up[1].peak_force_n.len(), 4);
/// let endless = BifurcationSpec { transient_periods: 1_000_000_000, ..spec };
/// let e = endless.validate().unwrap_err();
/// assert_eq!(e.setting, "transient_periods");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BifurcationSpec {
    /// The frequencies, Hz, in any order (a sweep sorts them).
    pub freqs_hz: Vec<f64>,
    /// Periods run at each frequency before sampling.
    pub transient_periods: u64,
    /// Periods sampled at each frequency.
    pub sample_periods: u64,
}

/// A [`BifurcationSpec`] setting out of its range: the setting, its value and what is accepted.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{setting} = {value}: expected {expected}")]
pub struct BifurcationSpecError {
    /// The setting: `freqs_hz` (their count), `transient_periods`, `sample_periods`, or
    /// `periods_per_sweep` (the frequencies times the periods at each).
    pub setting: &'static str,
    /// Its value.
    pub value: u64,
    /// What is accepted, with the bound.
    pub expected: String,
}

impl BifurcationSpec {
    /// Most frequencies: a 0.005 Hz grid over 50 Hz, finer than a map's boundaries are
    /// refined (0.01 Hz). Each costs its sweeps' periods and the continuation's Newton solves.
    pub(crate) const MAX_FREQUENCIES: usize = 10_000;
    /// Most periods before sampling at one frequency: 50 times the classifier's run from rest
    /// (2000 periods), about 3 s a frequency.
    pub(crate) const MAX_TRANSIENT_PERIODS: u64 = 100_000;
    /// Most periods sampled at one frequency: a period-n orbit shows with n samples, chaos with
    /// a few hundred.
    pub(crate) const MAX_SAMPLE_PERIODS: u64 = 10_000;
    /// Most periods of one sweep (frequencies times the periods at each): about an hour.
    pub(crate) const MAX_PERIODS_PER_SWEEP: u64 = 100_000_000;

    /// Checks the settings against the bounds above.
    pub fn validate(&self) -> Result<(), BifurcationSpecError> {
        let too_large = |setting, value, expected: String| {
            Err(BifurcationSpecError {
                setting,
                value,
                expected,
            })
        };
        let n = self.freqs_hz.len() as u64;
        if n > Self::MAX_FREQUENCIES as u64 {
            return too_large(
                "freqs_hz",
                n,
                format!("at most {} frequencies", Self::MAX_FREQUENCIES),
            );
        }
        if self.transient_periods > Self::MAX_TRANSIENT_PERIODS {
            return too_large(
                "transient_periods",
                self.transient_periods,
                format!(
                    "at most {} periods before sampling",
                    Self::MAX_TRANSIENT_PERIODS
                ),
            );
        }
        if self.sample_periods == 0 || self.sample_periods > Self::MAX_SAMPLE_PERIODS {
            return too_large(
                "sample_periods",
                self.sample_periods,
                format!(
                    "1 to {} periods sampled at each frequency",
                    Self::MAX_SAMPLE_PERIODS
                ),
            );
        }
        let periods = n * (self.transient_periods + self.sample_periods);
        if periods > Self::MAX_PERIODS_PER_SWEEP {
            return too_large(
                "periods_per_sweep",
                periods,
                format!(
                    "at most {:e} periods in one sweep ({n} frequencies x {} periods each)",
                    Self::MAX_PERIODS_PER_SWEEP as f64,
                    self.transient_periods + self.sample_periods
                ),
            );
        }
        Ok(())
    }

    /// One sweep in direction `dir` from `base` (every parameter but the frequency), after
    /// [`validate`](Self::validate); `done` is called after each frequency.
    pub fn sweep(
        &self,
        base: &ModelParams,
        dir: Sweep,
        tol: Tolerances,
        done: &(dyn Fn() + Sync),
    ) -> Result<Vec<BifurcationPoint>, BifurcationSpecError> {
        use crate::simulate::{PeriodStats, Stroboscope};
        self.validate()?;
        let mut order: Vec<f64> = self.freqs_hz.clone();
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
                sim.run_periods(self.transient_periods, &mut ())?;
                sim.run_periods(self.sample_periods, &mut (&mut stats, &mut strobe))?;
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
            done();
        }
        Ok(out)
    }
}
