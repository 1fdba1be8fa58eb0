//! Mode maps: classify a grid of parameter cells, in parallel, in a fixed order.
//!
//! A map is a set of [`Axis`] (the first varies fastest) and a [`CellBuilder`] that turns a
//! cell's coordinates into [`ModelParams`]. A cell is a pure function of (builder, cell index), so
//! [`MapSpec::run`] gives the same results with 1 or N threads and any subset (a shard, the cells
//! left after an interruption) gives the same cells as a full run. Sweeps ([`MapSpec::run_sweep`])
//! continue each cell from its neighbour's end state along the first axis, which shows
//! coexisting attractors (hysteresis between up and down).

mod axis;
mod bifurcation;
pub mod boundaries;
mod outcome;
mod sweep;

pub use axis::{
    Axis, AxisError, AxisParam, CellBuilder, CellError, ScenarioBuilder, StandardBuilder,
};
pub use bifurcation::{BifurcationPoint, BifurcationSpec, BifurcationSpecError};
pub use outcome::{CellFailure, CellOutcome};
pub use sweep::{compare_sweeps, Sweep, SweepDifference, SWEEP_FIGURE_REL_TOL};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::ccc::CccValues;
use crate::modes::{ClassifyOptions, OptionsError};
use crate::ode::{SolverError, Tolerances};
#[cfg(doc)]
use crate::scenario::params::ModelParams;
use crate::Progress;

/// The result of one cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CellResult {
    /// Cell index (first axis fastest).
    pub index: usize,
    /// Coordinates, one per axis.
    pub coords: Vec<f64>,
    /// Verdict and figures, or why there are none.
    pub outcome: CellOutcome,
    /// The compaction values of the cell's steady state (`crate::ccc::map_values`, flagged
    /// `sampling_failed` when sampling it failed); `None` for a failed cell.
    pub compaction: Option<CccValues>,
}

/// Most cells one map run (or one shard of a map) computes: a cell's classification and its
/// journal entry take a few hundred bytes, so 10 million cells stay within a few GB; a larger
/// map is computed in shards ([`shard_cells`]).
pub const MAX_CELLS: usize = 10_000_000;

/// Most values one axis holds: a finer axis is a typo (`30..60:1e-6`) more often than a
/// wish, and its values alone would take megabytes in every journal header.
pub const MAX_AXIS_VALUES: usize = 100_000;

/// A map spec that cannot run ([`MapSpec::validate`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MapSpecError {
    /// No axis at all.
    #[error("a map needs at least one axis")]
    NoAxes,
    /// An axis without values, with too many, or with a value that is not finite.
    #[error(transparent)]
    Axis(#[from] AxisError),
    /// More cells than one run computes.
    #[error(
        "{cells:.0} cells: expected at most {MAX_CELLS} in one run (split the map into shards)"
    )]
    TooManyCells {
        /// The product of the axes' lengths (a float: it may overflow an integer).
        cells: f64,
    },
    /// An integrator setting out of range.
    #[error("tolerances: {0}")]
    Tolerances(SolverError),
    /// A classification setting out of range.
    #[error("classification options: {0}")]
    Options(#[from] OptionsError),
}

/// A map: axes, cell builder and run settings. It reads back from what it writes
/// (`serde`, the infinities and NaN of the settings included) where its builder does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
    /// Checks the axes (1 to [`MAX_AXIS_VALUES`] finite values each), the number of cells (at
    /// most [`MAX_CELLS`]) and the settings, before anything is allocated for the cells.
    pub fn validate(&self) -> Result<(), MapSpecError> {
        if self.axes.is_empty() {
            return Err(MapSpecError::NoAxes);
        }
        for a in &self.axes {
            a.validate()?;
        }
        let cells: f64 = self.axes.iter().map(|a| a.values.len() as f64).product();
        if cells > MAX_CELLS as f64 {
            return Err(MapSpecError::TooManyCells { cells });
        }
        self.tol.validate().map_err(MapSpecError::Tolerances)?;
        self.opts.validate()?;
        Ok(())
    }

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

    /// Classifies cell `index` from the default initial state, with its compaction values.
    pub fn run_cell(&self, index: usize) -> CellResult {
        let coords = self.coords(index);
        let (outcome, compaction) = match self.builder.cell(&coords) {
            Ok((p, geometry)) => {
                let (c, values) =
                    crate::ccc::map_values(&p, geometry.as_ref(), self.tol, &self.opts);
                (c.into(), values)
            }
            Err(e) => (CellOutcome::Failed(e.into()), None),
        };
        CellResult {
            index,
            coords,
            outcome,
            compaction,
        }
    }

    /// Classifies `cells` (any subset, any order), telling `progress` of each as it finishes
    /// (from any thread; `()` for nothing); returns the results in the order of `cells`.
    pub fn run(&self, cells: &[usize], progress: impl Progress<CellResult>) -> Vec<CellResult> {
        in_order(cells, |&i| {
            let r = self.run_cell(i);
            progress.tell(&r);
            r
        })
    }
}

/// `f` of every item, in the items' order: on rayon's pool with the feature `parallel`,
/// serially without it.
fn in_order<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        items.iter().map(f).collect()
    }
}

/// The cells of shard `k` of `n` (0-based): every `n`-th cell from `k`, which spreads cheap and
/// dear regions of the grid evenly.
pub fn shard_cells(num_cells: usize, k: usize, n: usize) -> Vec<usize> {
    (k..num_cells).step_by(n.max(1)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modes::{Mode, StopReason};
    use crate::simulate::SimError;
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
                .install(|| spec.run(&cells, ()))
        };
        let a = run(1);
        let b = run(2);
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
        // And a shard computes the same cells as the full map.
        let shard = shard_cells(spec.num_cells(), 1, 2);
        let s = spec.run(&shard, ());
        for r in s {
            assert_eq!(format!("{:?}", r), format!("{:?}", a[r.index]));
        }
    }

    #[test]
    fn bifurcation_sweeps_both_ways_with_samples() {
        let base = Scenario::bundled("frame3").unwrap().params;
        let spec = |freqs_hz: &[f64]| BifurcationSpec {
            freqs_hz: freqs_hz.to_vec(),
            transient_periods: 50,
            sample_periods: 8,
        };
        let sweep = |freqs: &[f64], dir| {
            let done = std::sync::atomic::AtomicUsize::new(0);
            let bump = || {
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            };
            let points = spec(freqs)
                .sweep(&base, dir, Tolerances::default(), &bump)
                .unwrap();
            assert_eq!(done.into_inner(), freqs.len(), "one call per frequency");
            points
        };
        let up = sweep(&[35.0, 30.0], Sweep::Up);
        assert_eq!(
            up.iter().map(|p| p.freq_hz).collect::<Vec<_>>(),
            vec![30.0, 35.0]
        );
        assert!(up
            .iter()
            .all(|p| p.peak_force_n.len() == 8 && p.v1_section_m_s.len() == 8));
        let down = sweep(&[35.0, 30.0], Sweep::Down);
        assert_eq!(down[0].freq_hz, 35.0);
        // The first frequency of each sweep starts from rest, the second continues.
        let rest = |f| sweep(&[f], Sweep::Up).remove(0);
        assert_eq!(up[0].peak_force_n, rest(30.0).peak_force_n);
        assert_eq!(down[0].peak_force_n, rest(35.0).peak_force_n);
        assert_ne!(up[1].peak_force_n, rest(35.0).peak_force_n);
    }

    /// `bifurcation --transient 1000000000` had no bound, nor had 1e5 frequencies.
    #[test]
    fn a_bifurcation_spec_beyond_its_bounds_is_refused_before_any_run() {
        let base = Scenario::bundled("frame3").unwrap().params;
        let ok = BifurcationSpec {
            freqs_hz: vec![30.0; BifurcationSpec::MAX_FREQUENCIES],
            transient_periods: 200,
            sample_periods: 32,
        };
        assert_eq!(ok.validate(), Ok(()));
        let cases = [
            (
                BifurcationSpec {
                    transient_periods: 1_000_000_000,
                    ..ok.clone()
                },
                "transient_periods = 1000000000: expected at most 100000 periods",
            ),
            (
                BifurcationSpec {
                    freqs_hz: vec![30.0; 100_000],
                    ..ok.clone()
                },
                "freqs_hz = 100000: expected at most 10000 frequencies",
            ),
            (
                BifurcationSpec {
                    sample_periods: 0,
                    ..ok.clone()
                },
                "sample_periods = 0: expected 1 to 10000",
            ),
            (
                BifurcationSpec {
                    sample_periods: 20_000,
                    ..ok.clone()
                },
                "sample_periods = 20000",
            ),
            (
                BifurcationSpec {
                    transient_periods: 100_000,
                    ..ok.clone()
                },
                "periods_per_sweep = 1000320000: expected at most 1e8 periods in one sweep \
                 (10000 frequencies x 100032 periods each)",
            ),
        ];
        for (spec, want) in cases {
            let e = spec
                .sweep(&base, Sweep::Up, Tolerances::default(), &|| {
                    panic!("ran a frequency")
                })
                .unwrap_err();
            assert!(e.to_string().starts_with(want), "{e}");
        }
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
        let up = spec.run_line(0, Sweep::Up, &());
        let down = spec.run_line(0, Sweep::Down, &());
        let d: Vec<SweepDifference> = up
            .iter()
            .zip(&down)
            .map(|(a, b)| compare_sweeps(&a.outcome.row(), &b.outcome.row()))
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
        let (a, b) = (up[1].outcome.row(), down[1].outcome.row());
        assert_eq!((a.mode, a.period), (b.mode, b.period));
        assert!(b.peak_force_n > 1.5 * a.peak_force_n, "{a:?} {b:?}");
    }

    /// A spec goes to JSON and comes back equal, its settings' infinities and NaN, every kind
    /// of axis and a key axis among them; a damaged one is refused by `validate`.
    #[test]
    fn a_map_spec_round_trips_through_json_and_validates() {
        let mut spec = small_map();
        spec.tol.h_max_s = f64::INFINITY;
        spec.opts.lyapunov_threshold_per_s = f64::NEG_INFINITY;
        spec.opts.lyapunov_zero_per_s = f64::NAN;
        spec.builder.params.push(AxisParam::Key {
            key: "soil.cone.shear_modulus_pa".into(),
            unit: "Pa".into(),
        });
        spec.axes.push(Axis {
            name: "soil.cone.shear_modulus_pa".into(),
            unit: "Pa".into(),
            values: vec![1e7, 4e7],
        });
        let json = serde_json::to_string(&spec).unwrap();
        let back: MapSpec<StandardBuilder> = serde_json::from_str(&json).unwrap();
        assert!(back.opts.lyapunov_zero_per_s.is_nan(), "{json}");
        let mut same = back.clone();
        same.opts.lyapunov_zero_per_s = f64::NAN;
        spec.opts.lyapunov_zero_per_s = 0.0;
        same.opts.lyapunov_zero_per_s = 0.0;
        assert_eq!(same, spec, "{json}");
        for p in [
            AxisParam::FreqHz,
            AxisParam::AddedMassKg,
            AxisParam::HoldDownForceN,
            AxisParam::SoilStiffness,
            AxisParam::SoilStiffnessOnly,
            AxisParam::EccentricityM,
        ] {
            let text = serde_json::to_string(&p).unwrap();
            assert_eq!(
                serde_json::from_str::<AxisParam>(&text).unwrap(),
                p,
                "{text}"
            );
        }
        assert_eq!(spec.validate(), Ok(()));
        let mut bad = spec.clone();
        bad.axes[1].values[1] = f64::NAN;
        assert_eq!(
            bad.validate().unwrap_err().to_string(),
            "axis `m_a_kg`: value NaN (number 2): expected a finite number"
        );
        bad.axes[1].values.clear();
        assert!(bad.validate().unwrap_err().to_string().contains("0 values"));
        let mut bad = spec.clone();
        bad.opts.max_periods = 10;
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("classification options: max_periods = 10"));
        let mut big = spec.clone();
        big.axes[0].values = vec![30.0; MAX_AXIS_VALUES];
        big.axes[1].values = vec![500.0; 200];
        assert!(matches!(
            big.validate(),
            Err(MapSpecError::TooManyCells { .. })
        ));
    }

    /// A key axis sets its key in the scenario per cell: the cell is the scenario with that key
    /// set, then the standard axes; a plain builder of parameters refuses one.
    #[test]
    fn a_key_axis_is_the_scenario_with_that_key() {
        let scenario = Scenario::bundled("cone-example").unwrap();
        let key = AxisParam::Key {
            key: "soil.cone.shear_modulus_pa".into(),
            unit: "Pa".into(),
        };
        let b = ScenarioBuilder {
            scenario: scenario.clone(),
            params: vec![AxisParam::FreqHz, key.clone()],
        };
        let p = b.params(&[40.0, 5.6e7]).unwrap();
        let mut want = scenario
            .with([("soil.cone.shear_modulus_pa", 5.6e7)])
            .unwrap()
            .params;
        assert_ne!(want.soil, scenario.params.soil);
        want.exciter.freq_hz = 40.0;
        assert_eq!(p, want);
        let e = b.params(&[40.0, -1.0]).unwrap_err().to_string();
        assert!(
            e.contains("shear_modulus_pa")
                && e.contains("(the override `soil.cone.shear_modulus_pa=-1.0`)"),
            "{e}"
        );
        let plain = StandardBuilder {
            base: scenario.params,
            params: vec![key],
        };
        assert!(matches!(
            plain.params(&[5.6e7]),
            Err(CellError::KeyWithoutScenario { .. })
        ));
    }

    /// A cell without parameters and a cell whose run fails are typed failures; their rows
    /// read as a failed cell always did: mode `failed`, the failure's message as `error`, the
    /// run's cost; the other cells are classified. The same in a sweep.
    #[test]
    fn a_failed_cell_is_a_typed_failure_and_its_row_keeps_the_message() {
        let mut spec = small_map();
        spec.builder.params = vec![AxisParam::FreqHz, AxisParam::SoilStiffness];
        spec.axes[1].values = vec![-1.0, 5e7];
        // Some frequencies on this soil need more step attempts a period than 85, some fewer.
        spec.tol.max_steps_per_period = 85;
        let cells: Vec<usize> = (0..spec.num_cells()).collect();
        for dir in [None, Some(Sweep::Up)] {
            let out = match dir {
                None => spec.run(&cells, ()),
                Some(d) => spec.run_sweep(&[0, 1], d, ()),
            };
            for r in &out[..3] {
                let f = r.outcome.failure();
                assert!(
                    matches!(f, Some(CellFailure::Params(CellError::Param(p))) if p.field == "soil.stiffness_n_per_m"),
                    "{r:?}"
                );
                let row = r.outcome.row();
                assert_eq!((row.mode, row.stop), (Mode::Failed, StopReason::Error));
                assert_eq!(row.error, f.map(|f| f.to_string()));
                assert_eq!((row.periods_run, row.steps), (0, 0));
            }
            let (mut failed, mut classified) = (0, 0);
            for r in &out[3..] {
                let Some(f) = r.outcome.failure() else {
                    classified += 1;
                    assert_eq!(r.outcome.mode(), r.outcome.row().mode);
                    continue;
                };
                let CellFailure::Run(e) = f else {
                    panic!("{r:?}");
                };
                failed += 1;
                assert!(
                    matches!(
                        e.error,
                        SimError::Solver(SolverError::TooManyStepsPerPeriod { .. })
                    ),
                    "{e:?}"
                );
                let row = r.outcome.row();
                assert_eq!(
                    (row.mode, row.error.clone()),
                    (Mode::Failed, Some(e.to_string()))
                );
                assert!(row.steps > 0 && row.steps == e.steps, "{row:?}");
            }
            assert!(failed > 0 && classified > 0, "{out:#?}");
        }
    }

    #[test]
    fn coordinates_enumerate_first_axis_fastest() {
        let spec = small_map();
        assert_eq!(spec.num_cells(), 6);
        assert_eq!(spec.coords(4), vec![40.0, 2000.0]);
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
