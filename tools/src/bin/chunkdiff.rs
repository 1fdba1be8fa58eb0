//! Cells whose verdict depends on the chunk size of the classification (a robustness check).
//!
//! `cargo run --release -p compactor-tools --bin chunkdiff`

use compactor_core::map::{Axis, AxisParam, MapSpec, StandardBuilder};
use compactor_core::modes::ClassifyOptions;
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

fn main() {
    let base = Scenario::bundled("frame1").expect("bundled").params;
    let mk = |chunk| MapSpec {
        axes: vec![
            Axis {
                name: "freq_hz".into(),
                unit: "Hz".into(),
                values: (0..11).map(|i| 20.0 + 5.0 * i as f64).collect(),
            },
            Axis {
                name: "m_a_kg".into(),
                unit: "kg".into(),
                values: (0..11).map(|i| 300.0 * i as f64).collect(),
            },
            Axis {
                name: "k_e".into(),
                unit: "N/m".into(),
                values: vec![2.5e7, 8.75e7, 1.5e8],
            },
        ],
        builder: StandardBuilder {
            base,
            params: vec![
                AxisParam::FreqHz,
                AxisParam::AddedMassKg,
                AxisParam::SoilStiffness,
            ],
        },
        tol: Tolerances::default(),
        opts: ClassifyOptions {
            chunk_periods: chunk,
            ..Default::default()
        },
    };
    let (a, b) = (mk(50), mk(25));
    let cells: Vec<usize> = (0..a.num_cells()).collect();
    let ra = a.run(&cells, ());
    let rb = b.run(&cells, ());
    for (rx, ry) in ra.iter().zip(&rb) {
        let (x, y) = (rx.outcome.row(), ry.outcome.row());
        if x.mode != y.mode || x.period != y.period {
            println!(
                "{:?}: chunk50 {} p={:?} td={:?} n={} | chunk25 {} p={:?} td={:?} n={}",
                rx.coords,
                x.mode.name(),
                x.period,
                x.touchdowns,
                x.periods_run,
                y.mode.name(),
                y.period,
                y.touchdowns,
                y.periods_run
            );
        }
    }
}
