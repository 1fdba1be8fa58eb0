//! A small mode map: frame 1 over frequency and hold-down load, each cell classified in
//! parallel (the `parallel` feature), printed as a table of mode codes.
//!
//! `cargo run --release -p compactor-core --example small_map`

use compactor_core::map::{Axis, AxisParam, MapSpec, StandardBuilder};
use compactor_core::modes::{ClassifyOptions, Mode};
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let base = Scenario::bundled("frame1")?.params;
    let freq_hz: Vec<f64> = (0..7).map(|i| 30.0 + 5.0 * i as f64).collect();
    let load_kg: Vec<f64> = (0..5).map(|i| 500.0 * i as f64).collect();
    let spec = MapSpec {
        // The first axis varies fastest.
        axes: vec![
            Axis {
                name: "freq_hz".into(),
                unit: "Hz".into(),
                values: freq_hz.clone(),
            },
            Axis {
                name: "m_a_kg".into(),
                unit: "kg".into(),
                values: load_kg.clone(),
            },
        ],
        builder: StandardBuilder {
            base,
            params: vec![AxisParam::FreqHz, AxisParam::AddedMassKg],
        },
        tol: Tolerances::default(),
        opts: ClassifyOptions::default(),
    };
    let cells: Vec<usize> = (0..spec.num_cells()).collect();
    // The callback sees every cell as it finishes (a progress bar, a journal); the result
    // keeps the cells' order whatever the number of threads.
    let results = spec.run(&cells, ());
    // One digit per mode: its place in the legend order.
    let code = |m: Mode| Mode::ALL.iter().position(|&a| a == m).unwrap_or(0);
    println!(
        "m_a [kg] \\ f [Hz]  {}",
        join(&freq_hz, |f| format!("{f:>5}"))
    );
    for (row, m_a) in load_kg.iter().enumerate().rev() {
        let line = &results[row * freq_hz.len()..(row + 1) * freq_hz.len()];
        println!(
            "{m_a:>17}  {}",
            join(line, |c| format!("{:>5}", code(c.outcome.mode())))
        );
    }
    let mut seen: Vec<Mode> = results.iter().map(|c| c.outcome.mode()).collect();
    seen.sort_by_key(|&m| code(m));
    seen.dedup();
    let legend: Vec<String> = seen
        .iter()
        .map(|&m| format!("{} = {}", code(m), m.label()))
        .collect();
    println!("modes: {}", legend.join(", "));
    Ok(())
}

fn join<T>(items: &[T], f: impl Fn(&T) -> String) -> String {
    items.iter().map(f).collect::<Vec<_>>().join(" ")
}
