//! Mode maps: classify a grid of parameter cells, in parallel, in a fixed order.
//!
//! A map is a set of [`Axis`] (the first varies fastest) and a [`CellBuilder`] that turns a
//! cell's coordinates into [`ModelParams`]. A cell is a pure function of (builder, cell index), so
//! [`MapSpec::run`] gives the same results with 1 or N threads and any subset (a shard, the cells
//! left after an interruption) gives the same cells as a full run. Sweeps ([`MapSpec::run_sweep`])
//! continue each cell from its neighbour's end state along the first axis, which shows
//! coexisting attractors (hysteresis between up and down).

pub mod boundaries;

use serde::Serialize;
use thiserror::Error;

use crate::modes::{classify, classify_run, Classification, ClassifyOptions};
use crate::ode::Tolerances;
use crate::scenario::cone::scale_damping;
#[cfg(doc)]
use crate::scenario::params::HOLD_DOWN_BOUND;
use crate::scenario::params::{ModelParams, ParamError, GRAVITY_M_S2};
use crate::scenario::ScenarioError;
use crate::simulate::Simulation;

/// One axis of a map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    /// Machine name, e.g. `freq_hz`.
    pub name: String,
    /// Unit symbol.
    pub unit: String,
    /// The values, in map order.
    pub values: Vec<f64>,
}

/// Turns a cell's coordinates (one per axis) into model parameters.
pub trait CellBuilder: Sync {
    /// The parameters of the cell at `coords`, or why there are none.
    fn params(&self, coords: &[f64]) -> Result<ModelParams, CellError>;
}

/// Why a map cell has no parameters ([`CellBuilder::params`]). The map goes on: the message is
/// the failed cell's `error` ([`Classification::failed`]), word for word the inner error's.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CellError {
    /// A parameter of the cell is outside its range: the [`ParamError`] names the field (e.g.
    /// `soil.stiffness_n_per_m`), the cell's value and the range expected (e.g. `a finite
    /// value > 0`).
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The scenario with the cell's coordinates as overrides (an axis over a scenario key) does
    /// not read: the [`ScenarioError`] names the scenario, the key, the value and what was
    /// expected there.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// The quantities [`StandardBuilder`] can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AxisParam {
    /// Exciter frequency `f`, Hz.
    FreqHz,
    /// Static load `m_a`, kg.
    AddedMassKg,
    /// Static load as a hold-down force `m_a g`, N.
    HoldDownForceN,
    /// Soil stiffness `k_e`, N/m; `k_p` keeps its ratio to `k_e` and `c_e ∝ √k_e` (cone model).
    SoilStiffness,
    /// Soil stiffness `k_e`, N/m, alone (`k_p`, `c_e` as in the base).
    SoilStiffnessOnly,
    /// Eccentricity `e`, m.
    EccentricityM,
}

impl AxisParam {
    /// The scenario keys the axis sets in each cell, in the keys of
    /// [`ParamError::field`](crate::ParamError) (`exciter.freq_hz`, ...).
    ///
    /// ```
    /// use compactor_core::map::AxisParam;
    /// assert_eq!(AxisParam::HoldDownForceN.fields(), ["load.added_mass_kg"]);
    /// assert_eq!(AxisParam::SoilStiffness.fields().len(), 3);
    /// ```
    pub fn fields(self) -> &'static [&'static str] {
        match self {
            AxisParam::FreqHz => &["exciter.freq_hz"],
            AxisParam::AddedMassKg | AxisParam::HoldDownForceN => &["load.added_mass_kg"],
            AxisParam::SoilStiffness => &[
                "soil.stiffness_n_per_m",
                "soil.plastic_stiffness_n_per_m",
                "soil.damping_ns_per_m",
            ],
            AxisParam::SoilStiffnessOnly => &["soil.stiffness_n_per_m"],
            AxisParam::EccentricityM => &["machine.eccentricity_m"],
        }
    }

    /// Machine name and unit.
    pub fn name_unit(self) -> (&'static str, &'static str) {
        match self {
            AxisParam::FreqHz => ("freq_hz", "Hz"),
            AxisParam::AddedMassKg => ("m_a_kg", "kg"),
            AxisParam::HoldDownForceN => ("hold_down_n", "N"),
            AxisParam::SoilStiffness | AxisParam::SoilStiffnessOnly => ("k_e_n_per_m", "N/m"),
            AxisParam::EccentricityM => ("e_m", "m"),
        }
    }

    /// The unit-slip hint ([`ModelParams::suspect_units`]) that `value` on this axis raises on
    /// the fields the axis sets ([`fields`](Self::fields)), from the base `base`; `None` when the
    /// value looks right there (a hint on another field is the scenario's, not the axis's).
    /// For [`HoldDownForceN`](Self::HoldDownForceN) the hint is of the mass `value / g`; a
    /// front end that words it as a force has the bound in [`HOLD_DOWN_BOUND`].
    ///
    /// ```
    /// use compactor_core::map::AxisParam;
    /// use compactor_core::Scenario;
    /// let base = Scenario::bundled("frame1").unwrap().params;
    /// assert!(AxisParam::FreqHz.suspect_unit(&base, 45.0).is_none());
    /// let h = AxisParam::FreqHz.suspect_unit(&base, 300.0).unwrap();
    /// assert_eq!(h.field, "exciter.freq_hz");
    /// let h = AxisParam::HoldDownForceN.suspect_unit(&base, 2e6).unwrap();
    /// assert_eq!(h.field, "load.added_mass_kg");
    /// ```
    pub fn suspect_unit(self, base: &ModelParams, value: f64) -> Option<ParamError> {
        let mut p = *base;
        self.apply(base, &mut p, value);
        p.suspect_units()
            .into_iter()
            .find(|h| self.fields().contains(&h.field.as_str()))
    }

    /// Applies `value` to `p` (from the base `base`).
    pub fn apply(self, base: &ModelParams, p: &mut ModelParams, value: f64) {
        match self {
            AxisParam::FreqHz => p.exciter.freq_hz = value,
            AxisParam::AddedMassKg => p.load.added_mass_kg = value,
            AxisParam::HoldDownForceN => p.load.added_mass_kg = value / GRAVITY_M_S2,
            AxisParam::SoilStiffness => {
                let k0 = base.soil.stiffness_n_per_m;
                p.soil.stiffness_n_per_m = value;
                p.soil.damping_ns_per_m = scale_damping(base.soil.damping_ns_per_m, k0, value);
                p.soil.plastic_stiffness_n_per_m = base
                    .soil
                    .plastic_stiffness_n_per_m
                    .map(|kp| kp * value / k0);
            }
            AxisParam::SoilStiffnessOnly => p.soil.stiffness_n_per_m = value,
            AxisParam::EccentricityM => p.machine.eccentricity_m = value,
        }
    }
}

/// A base parameter set with one [`AxisParam`] per axis.
#[derive(Debug, Clone)]
pub struct StandardBuilder {
    /// The scenario's parameters.
    pub base: ModelParams,
    /// What each axis varies.
    pub params: Vec<AxisParam>,
}

impl CellBuilder for StandardBuilder {
    fn params(&self, coords: &[f64]) -> Result<ModelParams, CellError> {
        let mut p = self.base;
        for (a, &v) in self.params.iter().zip(coords) {
            a.apply(&self.base, &mut p, v);
        }
        p.validate()?;
        Ok(p)
    }
}

/// The result of one cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CellResult {
    /// Cell index (first axis fastest).
    pub index: usize,
    /// Coordinates, one per axis.
    pub coords: Vec<f64>,
    /// Verdict and figures.
    pub class: Classification,
}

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
/// use compactor_core::modes::{Classification, Mode};
/// let mut low = Classification::failed(String::new());
/// (low.mode, low.period, low.error) = (Mode::PeriodicLossOfContact, Some(1), None);
/// (low.peak_force_n, low.plate_p2p_m) = (65e3, 4e-3);
/// let mut high = low.clone();
/// high.peak_force_n *= 1.0 + 1e-5;
/// assert_eq!(compare_sweeps(&low, &high), SweepDifference::Same);
/// high.peak_force_n = 112e3;
/// assert_eq!(compare_sweeps(&low, &high), SweepDifference::Amplitude);
/// high.period = Some(2);
/// assert_eq!(compare_sweeps(&low, &high), SweepDifference::Period);
/// ```
pub fn compare_sweeps(up: &Classification, down: &Classification) -> SweepDifference {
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

/// A map: axes, cell builder and run settings.
pub struct MapSpec<B: CellBuilder> {
    /// The axes; the first varies fastest.
    pub axes: Vec<Axis>,
    /// Coordinates -> parameters.
    pub builder: B,
    /// Integration settings.
    pub tol: Tolerances,
    /// Classification settings.
    pub opts: ClassifyOptions,
}

impl<B: CellBuilder> MapSpec<B> {
    /// Number of cells.
    pub fn num_cells(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Coordinates of cell `index`.
    pub fn coords(&self, mut index: usize) -> Vec<f64> {
        self.axes
            .iter()
            .map(|a| {
                let n = a.values.len();
                let v = a.values[index % n];
                index /= n;
                v
            })
            .collect()
    }

    /// Classifies cell `index` from the default initial state.
    pub fn run_cell(&self, index: usize) -> CellResult {
        let coords = self.coords(index);
        let class = match self.builder.params(&coords) {
            Ok(p) => classify(&p, self.tol, &self.opts),
            Err(e) => Classification::failed(e.to_string()),
        };
        CellResult {
            index,
            coords,
            class,
        }
    }

    /// Classifies `cells` (any subset, any order), calling `done` as each finishes (from any
    /// thread); returns the results in the order of `cells`.
    pub fn run(&self, cells: &[usize], done: &(dyn Fn(&CellResult) + Sync)) -> Vec<CellResult> {
        let one = |&i: &usize| {
            let r = self.run_cell(i);
            done(&r);
            r
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            cells.par_iter().map(one).collect()
        }
        #[cfg(not(feature = "parallel"))]
        {
            cells.iter().map(one).collect()
        }
    }

    /// Number of lines along the first axis (one per combination of the other axes).
    pub fn num_lines(&self) -> usize {
        self.num_cells()
            / self
                .axes
                .first()
                .map(|a| a.values.len())
                .unwrap_or(1)
                .max(1)
    }

    /// Sweeps line `line` along the first axis in direction `dir`: the first cell starts from
    /// the default initial state, every next one from the end state of the one before.
    pub fn run_line(
        &self,
        line: usize,
        dir: Sweep,
        done: &(dyn Fn(&CellResult) + Sync),
    ) -> Vec<CellResult> {
        let n = self.axes[0].values.len();
        let mut order: Vec<usize> = (0..n).collect();
        let up = self.axes[0].values.windows(2).all(|w| w[0] <= w[1]);
        if (dir == Sweep::Down) == up {
            order.reverse();
        }
        let mut prev: Option<Simulation> = None;
        let mut out = Vec::with_capacity(n);
        for j in order {
            let index = line * n + j;
            let coords = self.coords(index);
            let class = match self.builder.params(&coords) {
                Err(e) => {
                    prev = None;
                    Classification::failed(e.to_string())
                }
                Ok(p) => {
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
                            if c.error.is_none() {
                                prev = Some(sim);
                            }
                            c
                        }
                        Err(e) => Classification::failed(e.to_string()),
                    }
                }
            };
            let r = CellResult {
                index,
                coords,
                class,
            };
            done(&r);
            out.push(r);
        }
        out.sort_by_key(|r| r.index);
        out
    }

    /// Sweeps the given lines (in parallel), results in cell order within each line and lines
    /// in the given order.
    pub fn run_sweep(
        &self,
        lines: &[usize],
        dir: Sweep,
        done: &(dyn Fn(&CellResult) + Sync),
    ) -> Vec<CellResult> {
        let one = |&l: &usize| self.run_line(l, dir, done);
        #[cfg(feature = "parallel")]
        let per_line: Vec<Vec<CellResult>> = {
            use rayon::prelude::*;
            lines.par_iter().map(one).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let per_line: Vec<Vec<CellResult>> = lines.iter().map(one).collect();
        per_line.into_iter().flatten().collect()
    }
}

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

/// The cells of shard `k` of `n` (0-based): every `n`-th cell from `k`, which spreads cheap and
/// dear regions of the grid evenly.
pub fn shard_cells(num_cells: usize, k: usize, n: usize) -> Vec<usize> {
    (k..num_cells).step_by(n.max(1)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    fn small_map() -> MapSpec<StandardBuilder> {
        let base = Scenario::bundled("frame3").unwrap().params;
        MapSpec {
            axes: vec![
                Axis {
                    name: "freq_hz".into(),
                    unit: "Hz".into(),
                    values: vec![30.0, 40.0, 50.0],
                },
                Axis {
                    name: "m_a_kg".into(),
                    unit: "kg".into(),
                    values: vec![500.0, 2000.0],
                },
            ],
            builder: StandardBuilder {
                base,
                params: vec![AxisParam::FreqHz, AxisParam::AddedMassKg],
            },
            tol: Tolerances::default(),
            opts: ClassifyOptions {
                max_periods: 400,
                lyapunov_periods: 20,
                ..Default::default()
            },
        }
    }

    #[cfg(feature = "parallel")]
    #[test]
    fn one_and_two_threads_give_identical_cells() {
        let spec = small_map();
        let cells: Vec<usize> = (0..spec.num_cells()).collect();
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| spec.run(&cells, &|_| {}))
        };
        let a = run(1);
        let b = run(2);
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
        // And a shard computes the same cells as the full map.
        let shard = shard_cells(spec.num_cells(), 1, 2);
        let s = spec.run(&shard, &|_| {});
        for r in s {
            assert_eq!(format!("{:?}", r), format!("{:?}", a[r.index]));
        }
    }

    #[test]
    fn bifurcation_sweeps_both_ways_with_samples() {
        let base = Scenario::bundled("frame3").unwrap().params;
        let up = bifurcation(
            &base,
            &[35.0, 30.0],
            Sweep::Up,
            Tolerances::default(),
            50,
            8,
        );
        assert_eq!(
            up.iter().map(|p| p.freq_hz).collect::<Vec<_>>(),
            vec![30.0, 35.0]
        );
        assert!(up
            .iter()
            .all(|p| p.peak_force_n.len() == 8 && p.v1_section_m_s.len() == 8));
        let down = bifurcation(
            &base,
            &[35.0, 30.0],
            Sweep::Down,
            Tolerances::default(),
            50,
            8,
        );
        assert_eq!(down[0].freq_hz, 35.0);
        // The first frequency of each sweep starts from rest, the second continues.
        let rest = |f| bifurcation(&base, &[f], Sweep::Up, Tolerances::default(), 50, 8).remove(0);
        assert_eq!(up[0].peak_force_n, rest(30.0).peak_force_n);
        assert_eq!(down[0].peak_force_n, rest(35.0).peak_force_n);
        assert_ne!(up[1].peak_force_n, rest(35.0).peak_force_n);
    }

    /// Frame 1 on a lightly damped soil under 1000 kg (the README's hysteresis): at 30 Hz, between
    /// the folds at 29.12 and 30.60 Hz, the up sweep stays on the low orbit and the down sweep
    /// on the high one, both periodic loss of contact of period 1; only the figures tell them
    /// apart. At 29 and 31 Hz there is one orbit, reached both ways.
    #[test]
    fn coexisting_orbits_of_one_mode_and_period_differ_in_amplitude() {
        let set = ["c_e=5e4", "m_a=1000"].map(String::from);
        let base = Scenario::bundled_with_overrides("frame1", &set)
            .unwrap()
            .params;
        let spec = MapSpec {
            axes: vec![Axis {
                name: "freq_hz".into(),
                unit: "Hz".into(),
                values: vec![29.0, 30.0, 31.0],
            }],
            builder: StandardBuilder {
                base,
                params: vec![AxisParam::FreqHz],
            },
            tol: Tolerances::default(),
            opts: ClassifyOptions {
                max_periods: 300,
                ..Default::default()
            },
        };
        let up = spec.run_line(0, Sweep::Up, &|_| {});
        let down = spec.run_line(0, Sweep::Down, &|_| {});
        let d: Vec<SweepDifference> = up
            .iter()
            .zip(&down)
            .map(|(a, b)| compare_sweeps(&a.class, &b.class))
            .collect();
        assert_eq!(
            d,
            [
                SweepDifference::Same,
                SweepDifference::Amplitude,
                SweepDifference::Same
            ],
            "up {up:#?}\ndown {down:#?}"
        );
        let (a, b) = (&up[1].class, &down[1].class);
        assert_eq!((a.mode, a.period), (b.mode, b.period));
        assert!(b.peak_force_n > 1.5 * a.peak_force_n, "{a:?} {b:?}");
    }

    #[test]
    fn coordinates_enumerate_first_axis_fastest() {
        let spec = small_map();
        assert_eq!(spec.num_cells(), 6);
        assert_eq!(spec.coords(4), vec![40.0, 2000.0]);
        assert_eq!(spec.num_lines(), 2);
    }

    #[test]
    fn soil_stiffness_axis_keeps_ratio_and_root_scaling() {
        let base = Scenario::bundled("frame1").unwrap().params;
        let b = StandardBuilder {
            base,
            params: vec![AxisParam::SoilStiffness],
        };
        let k0 = base.soil.stiffness_n_per_m;
        let p = b.params(&[4.0 * k0]).unwrap();
        assert!((p.soil.damping_ns_per_m / base.soil.damping_ns_per_m - 2.0).abs() < 1e-12);
        let r0 = base.soil.plastic_stiffness_n_per_m.unwrap() / k0;
        assert!(
            (p.soil.plastic_stiffness_n_per_m.unwrap() / p.soil.stiffness_n_per_m - r0).abs()
                < 1e-12
        );
        let e = b.params(&[-1.0]).unwrap_err();
        assert!(
            matches!(&e, CellError::Param(p) if p.field == "soil.stiffness_n_per_m"),
            "{e:?}"
        );
        assert!(e.to_string().contains("soil.stiffness_n_per_m"), "{e}");
    }
}
