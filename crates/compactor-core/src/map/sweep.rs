//! Sweeps: each cell of a line along the first axis continued from its neighbour's end state
//! ([`MapSpec::run_sweep`]), and how the up and down sweeps of a cell differ
//! ([`compare_sweeps`]).

use serde::Serialize;

use super::{in_order, CellBuilder, CellOutcome, CellResult, MapSpec};
use crate::model::rocking::RockingRun;
#[cfg(doc)]
use crate::modes::ClassifyOptions;
use crate::modes::{classify_run, ClassifyError, SteadyState};
use crate::simulate::Simulation;
use crate::Progress;

/// Direction of a continuation sweep along the first axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sweep {
    /// Increasing first-axis values.
    Up,
    /// Decreasing first-axis values.
    Down,
}

/// How the up and down sweeps of one cell differ ([`compare_sweeps`]), from least to most.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepDifference {
    /// The same attractor: same mode, same period and, for a periodic orbit, the same peak
    /// soil force and plate amplitude (to [`SWEEP_FIGURE_REL_TOL`]).
    Same,
    /// The same mode and period, but two coexisting orbits: the peak soil force or the plate's
    /// peak-to-peak differs by more than [`SWEEP_FIGURE_REL_TOL`] (the low and the high branch
    /// between two folds, both periodic loss of contact).
    Amplitude,
    /// The same mode, another period.
    Period,
    /// Another mode.
    Mode,
}

/// Relative difference, 1 %, above which the peak soil force `peak_force_n` or the plate's
/// peak-to-peak `plate_p2p_m` of two periodic cells make them two orbits
/// ([`SweepDifference::Amplitude`]).
///
/// Why 1 %: a periodic cell's figures are those of its orbit, which the classification
/// confirms to [`ClassifyOptions::rel_tol`] (default 1e-5 of each component's cycle) with the
/// integration at `rtol` 1e-8, so the up and down sweeps landing on one orbit agree to 1e-5 or
/// better, a thousand times below this; two coexisting orbits differ by far more. Measured on
/// frame 1 on a soil with `c_e` = 5e4 N s/m under 1000 kg, 26-34 Hz in 0.25 Hz steps: the 27
/// cells on one orbit agree to 5.2e-7 (peak force and plate peak-to-peak), the 6 cells between
/// the folds (29.25-30.5 Hz, 61-70 kN going up, 111-113 kN going down) differ by 75 % and
/// more. Tolerances looser than the defaults by more than a hundredfold may need more.
pub const SWEEP_FIGURE_REL_TOL: f64 = 0.01;

/// How the cell's result of the up sweep `up` differs from that of the down sweep `down`.
///
/// Mode and period first; for two cells with the same period (an orbit each) also the peak
/// soil force and the plate's peak-to-peak, relative to the larger of the two, against
/// [`SWEEP_FIGURE_REL_TOL`]. Cells without a period (chaotic, quasi-periodic, unresolved,
/// failed) are compared by mode only: their figures are statistics of a finite window, which
/// differ between two runs on the same attractor. A figure that is not finite on either side
/// is not compared.
///
/// ```
/// use compactor_core::map::{compare_sweeps, SweepDifference};
/// use compactor_core::modes::{classify, ClassifyOptions, Mode};
/// use compactor_core::{ode::Tolerances, Scenario};
/// let s = Scenario::bundled("frame3")?.with([("m_a", 1000.0)])?;
/// let low = classify(&s.params, Tolerances::default(), &ClassifyOptions::default())?;
/// assert_eq!((low.mode, low.period), (Mode::PeriodicLossOfContact, Some(1)));
/// let mut high = low.clone();
/// high.peak_force_n *= 1.0 + 1e-5;
/// assert_eq!(compare_sweeps(&low, &high), SweepDifference::Same);
/// high.peak_force_n = 2.0 * low.peak_force_n;
/// assert_eq!(compare_sweeps(&low, &high), SweepDifference::Amplitude);
/// high.period = Some(2);
/// assert_eq!(compare_sweeps(&low, &high), SweepDifference::Period);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn compare_sweeps(up: &SteadyState, down: &SteadyState) -> SweepDifference {
    if up.mode != down.mode {
        return SweepDifference::Mode;
    }
    if up.period != down.period {
        return SweepDifference::Period;
    }
    if up.period.is_none() {
        return SweepDifference::Same;
    }
    let apart = |a: f64, b: f64| {
        let scale = a.abs().max(b.abs());
        a.is_finite()
            && b.is_finite()
            && scale > 0.0
            && (a - b).abs() > SWEEP_FIGURE_REL_TOL * scale
    };
    if apart(up.peak_force_n, down.peak_force_n) || apart(up.plate_p2p_m, down.plate_p2p_m) {
        SweepDifference::Amplitude
    } else {
        SweepDifference::Same
    }
}

impl<B: CellBuilder> MapSpec<B> {
    /// Sweeps line `line` along the first axis in direction `dir`: the first cell starts from
    /// the default initial state, every next one from the end state of the one before.
    pub(crate) fn run_line(
        &self,
        line: usize,
        dir: Sweep,
        progress: &impl Progress<CellResult>,
    ) -> Vec<CellResult> {
        let n = self.axes[0].values.len();
        let mut order: Vec<usize> = (0..n).collect();
        let up = self.axes[0].values.windows(2).all(|w| w[0] <= w[1]);
        if (dir == Sweep::Down) == up {
            order.reverse();
        }
        let mut prev: Option<Simulation> = None;
        let mut prev_rocking: Option<RockingRun> = None;
        let mut out = Vec::with_capacity(n);
        for j in order {
            let index = line * n + j;
            let coords = self.coords(index);
            let mut compaction = None;
            let outcome = match self.builder.cell(&coords) {
                Err(e) => {
                    (prev, prev_rocking) = (None, None);
                    CellOutcome::Failed(e.into())
                }
                Ok((p, Some(g))) => {
                    let sim = match prev_rocking.take() {
                        Some(old) => {
                            let (y, phases) = old.raw_state();
                            Simulation::rocking_with_state(&p, &g, self.tol, 0.0, y, phases)
                        }
                        None => Simulation::rocking(&p, &g, self.tol),
                    };
                    match sim {
                        Ok(mut sim) => {
                            let c = classify_run(&mut sim, &self.opts);
                            if let Ok(c) = &c {
                                compaction = Some(crate::ccc::sweep_values(&sim, c));
                                prev_rocking = Some(sim);
                            }
                            c.into()
                        }
                        Err(e) => CellOutcome::Failed(ClassifyError::before_run(e).into()),
                    }
                }
                Ok((p, None)) => {
                    let sim = match prev.take() {
                        Some(old) => {
                            let (y, phase) = old.raw_state();
                            Simulation::with_state(&p, self.tol, 0.0, y, phase)
                        }
                        None => Simulation::new(&p, self.tol),
                    };
                    match sim {
                        Ok(mut sim) => {
                            let c = classify_run(&mut sim, &self.opts);
                            if let Ok(c) = &c {
                                compaction = Some(crate::ccc::sweep_values(&sim, c));
                                prev = Some(sim);
                            }
                            c.into()
                        }
                        Err(e) => CellOutcome::Failed(ClassifyError::before_run(e).into()),
                    }
                }
            };
            let r = CellResult {
                index,
                coords,
                outcome,
                compaction,
            };
            progress.tell(&r);
            out.push(r);
        }
        out.sort_by_key(|r| r.index);
        out
    }

    /// Sweeps the given lines (in parallel), telling `progress` of each cell as it finishes
    /// (`()` for nothing); results in cell order within each line and lines in the given order.
    pub fn run_sweep(
        &self,
        lines: &[usize],
        dir: Sweep,
        progress: impl Progress<CellResult>,
    ) -> Vec<CellResult> {
        in_order(lines, |&l| self.run_line(l, dir, &progress))
            .into_iter()
            .flatten()
            .collect()
    }
}
