//! Compaction values on map cells: the map's values are `classify_with_values`' with the map's
//! sampling (one cycle of a periodic cell), which agrees with the 16 periods `simulate` samples;
//! across frame 1's period doubling into double jump, RMV jumps from its floor and CMV leaves
//! the falling trend of periodic loss of contact.

use compactor_core::ccc::{
    classify_with_values, steady_state_values, CccOptions, Quantity, SteadyOptions,
};
use compactor_core::map::{Axis, AxisParam, CellBuilder, MapSpec, StandardBuilder, Sweep};
use compactor_core::modes::{classify_run, ClassifyOptions, Mode};
use compactor_core::ode::Tolerances;
use compactor_core::simulate::Simulation;
use compactor_core::Scenario;

fn frame1_line(freqs: &[f64]) -> MapSpec<StandardBuilder> {
    MapSpec {
        axes: vec![Axis {
            name: "freq_hz".into(),
            unit: "Hz".into(),
            values: freqs.to_vec(),
        }],
        builder: StandardBuilder {
            base: Scenario::bundled("frame1").unwrap().params,
            params: vec![AxisParam::FreqHz],
        },
        tol: Tolerances::default(),
        opts: ClassifyOptions::default(),
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// Periodic loss of contact (46, 47 Hz), period-2 alternating (48) and double jump (51): each
/// cell's values are `classify_with_values`' with [`SteadyOptions::map`] to 1e-9, and the one
/// cycle the map samples gives Omega within 1e-5 of the 16 periods of the default sampling.
#[test]
fn a_map_cells_values_are_classify_with_values_of_that_cell() {
    let spec = frame1_line(&[46.0, 47.0, 48.0, 51.0]);
    let cells: Vec<usize> = (0..spec.num_cells()).collect();
    let rs = spec.run(&cells, ());
    let modes: Vec<Mode> = rs.iter().map(|r| r.outcome.mode()).collect();
    use Mode::*;
    assert_eq!(
        modes,
        [
            PeriodicLossOfContact,
            PeriodicLossOfContact,
            Period2Alternating,
            DoubleJump
        ]
    );
    for r in &rs {
        let v = r.compaction.expect("a periodic cell has values");
        let p = spec.builder.params(&r.coords).unwrap();
        let ccc = CccOptions::default();
        let (c, w) =
            classify_with_values(&p, spec.tol, &spec.opts, &SteadyOptions::map(), &ccc).unwrap();
        let w = w.unwrap();
        assert_eq!(c, r.outcome.row());
        assert_eq!(v.periods, 2, "one cycle of period 1 or 2, a multiple of 2");
        for q in Quantity::ALL {
            let (a, b) = (v.get(q), w.get(q));
            assert!(rel(a.value, b.value) < 1e-9, "{q:?} at {:?}", r.coords);
            assert_eq!(a.invalid, b.invalid, "{q:?} at {:?}", r.coords);
        }
        let (_, long) =
            classify_with_values(&p, spec.tol, &spec.opts, &SteadyOptions::default(), &ccc)
                .unwrap();
        let long = long.unwrap();
        assert_eq!(long.periods, 16);
        assert!(
            rel(v.omega_j.value, long.omega_j.value) < 1e-5,
            "Omega {} over one cycle, {} over 16 periods at {:?}",
            v.omega_j.value,
            long.omega_j.value,
            r.coords
        );
    }
    // A sweep's cells carry values too.
    let up = spec.run_sweep(&[0], Sweep::Up, ());
    assert!(up.iter().all(|r| r.compaction.is_some()), "{up:?}");
}

/// Frame 1 from 44 to 53 Hz: periodic loss of contact up to 47 Hz, then period doubling (48 to
/// 50 Hz) and double jump (51 Hz on). In loss of contact the plate's motion repeats every
/// period, so the acceleration has no `f/2` component: RMV stays at its floor (below 1). With
/// the period doubled every other blow differs, and RMV, the `f/2` share, is large (above 40,
/// and above 90 in double jump, where the plate lands every second period). CMV falls
/// steadily with frequency in loss of contact (steps of at most 5 per Hz: the blows weaken as
/// the plate lifts off for less of the period); at the period doubling it drops by several
/// such steps, and in the period-2 modes it rises again with frequency, so a CMV read there
/// as in loss of contact would tell the opposite of the trend.
#[test]
fn across_the_double_jump_boundary_rmv_jumps_and_cmv_leaves_its_trend() {
    let freqs: Vec<f64> = (44..=53).map(f64::from).collect();
    let spec = frame1_line(&freqs);
    let cells: Vec<usize> = (0..spec.num_cells()).collect();
    let rs = spec.run(&cells, ());
    let rows: Vec<(f64, Mode, f64, f64)> = rs
        .iter()
        .map(|r| {
            let v = r.compaction.unwrap();
            (r.coords[0], r.outcome.mode(), v.cmv.value, v.rmv.value)
        })
        .collect();
    for r in &rows {
        println!("{r:?}");
    }
    let plc: Vec<_> = rows
        .iter()
        .filter(|r| r.1 == Mode::PeriodicLossOfContact)
        .collect();
    let doubled: Vec<_> = rows
        .iter()
        .filter(|r| matches!(r.1, Mode::Period2Alternating | Mode::DoubleJump))
        .collect();
    assert_eq!(plc.len() + doubled.len(), rows.len(), "{rows:?}");
    assert!(plc.len() >= 3 && doubled.len() >= 4, "{rows:?}");
    assert!(plc.iter().all(|r| r.3 < 1.0), "RMV at its floor: {plc:?}");
    assert!(doubled.iter().all(|r| r.3 > 40.0), "RMV large: {doubled:?}");
    assert!(
        doubled
            .iter()
            .filter(|r| r.1 == Mode::DoubleJump)
            .all(|r| r.3 > 90.0),
        "{doubled:?}"
    );
    let steps: Vec<f64> = plc.windows(2).map(|w| w[1].2 - w[0].2).collect();
    assert!(steps.iter().all(|&d| d < 0.0 && d > -5.0), "{steps:?}");
    let largest = steps.iter().fold(0.0f64, |m, d| m.max(-d));
    let drop = plc.last().unwrap().2 - doubled[0].2;
    assert!(
        drop > 3.0 * largest,
        "drop {drop} at the doubling, steps {steps:?}"
    );
    assert!(
        doubled.windows(2).any(|w| w[1].2 > w[0].2 + 1.0),
        "CMV rises somewhere with frequency once doubled: {doubled:?}"
    );
}

/// A period the one-cycle rule does not cover (above 64, as the orbit search allows up to 256)
/// is not sampled over two periods as if they were its cycle: it gets the 16 periods of any
/// cell without a cycle, with its settlement fitted and its `min_periods` guard kept.
#[test]
fn a_period_longer_than_the_one_cycle_rule_covers_is_sampled_over_16_periods() {
    let p = Scenario::bundled("frame1").unwrap().params;
    let p = compactor_core::params::ModelParams {
        exciter: compactor_core::params::Exciter {
            freq_hz: 46.0,
            ..p.exciter
        },
        ..p
    };
    let mut sim = Simulation::new(&p, Tolerances::default()).unwrap();
    let mut c = classify_run(&mut sim, &ClassifyOptions::default()).unwrap();
    assert_eq!(c.period, Some(1));
    let ccc = CccOptions::default();
    let short = steady_state_values(&mut sim.clone(), &c, &SteadyOptions::map(), &ccc).unwrap();
    assert_eq!(
        short.periods, 2,
        "period 1: one cycle, rounded up to 2 periods"
    );
    c.period = Some(180);
    let long = steady_state_values(&mut sim, &c, &SteadyOptions::map(), &ccc).unwrap();
    assert_eq!(long.periods, SteadyOptions::default().periods);
}

/// On the rocking model the values are those of a sensor on the plate's centre (its heave and
/// the force of both edges): with the exciter on the plate's mass centre (`x_e = h_e = 0`) the
/// plate does not pitch, and every cell's values and flags are the vertical model's, to 1e-8
/// (what Newton leaves open, `rocking_modes.rs`; CMV and RMV on the scale of their constant).
#[test]
fn centred_rocking_values_are_the_vertical_values() {
    use compactor_core::map::ScenarioBuilder;
    use compactor_core::scenario::rocking::ModelKind;

    let map = |scenario: Scenario| {
        let spec = MapSpec {
            axes: vec![
                Axis {
                    name: "freq_hz".into(),
                    unit: "Hz".into(),
                    values: vec![40.0, 51.0],
                },
                Axis {
                    name: "m_a_kg".into(),
                    unit: "kg".into(),
                    values: vec![0.0, 1000.0],
                },
            ],
            builder: ScenarioBuilder {
                scenario,
                params: vec![AxisParam::FreqHz, AxisParam::AddedMassKg],
            },
            tol: Tolerances::default(),
            opts: ClassifyOptions::default(),
        };
        let cells: Vec<usize> = (0..spec.num_cells()).collect();
        spec.run(&cells, ())
    };
    let vertical = map(Scenario::bundled("frame1").unwrap());
    let mut centred = Scenario::bundled("frame1").unwrap();
    centred.model = ModelKind::Rocking;
    centred.rocking.geometry.exciter_ahead_m = 0.0;
    centred.rocking.geometry.exciter_above_m = 0.0;
    let rocking = map(centred);
    let mut worst: f64 = 0.0;
    let mut meaningful = 0;
    for (v, r) in vertical.iter().zip(&rocking) {
        let at = format!("{:?} {:?}", v.coords, v.outcome.mode());
        let (a, b) = (
            v.compaction.expect("vertical values"),
            r.compaction.expect("rocking values"),
        );
        assert_eq!(a.periods, b.periods, "{at}");
        for q in Quantity::ALL {
            let (x, y) = (a.get(q), b.get(q));
            assert_eq!(x.invalid, y.invalid, "{q:?} at {at}");
            assert!(x.value.is_finite(), "{q:?} at {at}: {x:?}");
            // CMV and RMV are ratios to the fundamental, times 300: one at their floor (RMV of a
            // period-1 orbit) is rounding, so they are compared on the scale of that constant.
            let floor = match q {
                Quantity::Cmv | Quantity::Rmv => CccOptions::default().constant,
                _ => 0.0,
            };
            let d = (y.value - x.value).abs() / x.value.abs().max(y.value.abs()).max(floor);
            worst = worst.max(d);
            assert!(d < 1e-8, "{q:?} at {at}: {x:?} vs {y:?}");
            meaningful += usize::from(x.is_meaningful());
        }
    }
    eprintln!("centred rocking values within {worst:.1e} of the vertical ones");
    assert!(meaningful >= 8, "{meaningful} meaningful values");
}
