//! Cost per mode over a coarse version of the first map a user runs (frame 1, 20-70 Hz,
//! 0-3000 kg, k_e 2.5e7-1.5e8): counts, mean periods and time per cell, by mode.
//!
//! `cargo run --release -p compactor-tools --bin mapstat -- [freq_step] [load_step] [n_k]`

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::Instant;

use compactor_core::map::{Axis, AxisParam, MapSpec, StandardBuilder};
use compactor_core::modes::ClassifyOptions;
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

fn range(a: f64, b: f64, step: f64) -> Vec<f64> {
    let n = ((b - a) / step).round() as usize;
    (0..=n).map(|i| a + step * i as f64).collect()
}

fn main() {
    let mut args = std::env::args()
        .skip(1)
        .map(|a| a.parse::<f64>().expect("number"));
    let fs = args.next().unwrap_or(5.0);
    let ls = args.next().unwrap_or(300.0);
    let nk = args.next().unwrap_or(3.0) as usize;
    let base = Scenario::bundled("frame1").expect("bundled").params;
    let ks: Vec<f64> = (0..nk)
        .map(|i| 2.5e7 + (1.5e8 - 2.5e7) * i as f64 / (nk.max(2) - 1) as f64)
        .collect();
    let spec = MapSpec {
        axes: vec![
            Axis {
                name: "freq_hz".into(),
                unit: "Hz".into(),
                values: range(20.0, 70.0, fs),
            },
            Axis {
                name: "m_a_kg".into(),
                unit: "kg".into(),
                values: range(0.0, 3000.0, ls),
            },
            Axis {
                name: "k_e".into(),
                unit: "N/m".into(),
                values: ks,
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
        opts: ClassifyOptions::default(),
    };
    let times = Mutex::new(BTreeMap::<&'static str, (usize, u64, f64)>::new());
    let cells: Vec<usize> = (0..spec.num_cells()).collect();
    let t0 = Instant::now();
    let _ = spec.run(&cells, |r: &compactor_core::map::CellResult| {
        let mut m = times.lock().expect("lock");
        let e = m.entry(r.outcome.mode().name()).or_insert((0, 0, 0.0));
        e.0 += 1;
        e.1 += r.outcome.row().periods_run;
    });
    let wall = t0.elapsed().as_secs_f64();
    let total_periods: u64 = times.lock().expect("lock").values().map(|v| v.1).sum();
    println!(
        "{} cells in {wall:.2} s ({:.1} ms/cell wall, {:.0} cells/s); {total_periods} periods",
        spec.num_cells(),
        1e3 * wall / spec.num_cells() as f64,
        spec.num_cells() as f64 / wall
    );
    for (m, (n, p, _)) in times.lock().expect("lock").iter() {
        println!(
            "{m:<26} {n:>5} cells, mean {:>6.0} periods, {:>4.1}% of all periods",
            *p as f64 / *n as f64,
            100.0 * *p as f64 / total_periods as f64
        );
    }
}
