//! A small golden mode map of frame 1 (`tests/golden/map_frame1_small.csv` at the workspace root).
//!
//! Mode, period and touchdowns must match exactly; forces and rates to a relative 1e-4 (they
//! are rounded to 6 significant digits in the file). Chaotic and unresolved cells amplify the
//! last bit, so only their label is compared. Regenerate only on purpose, with the
//! reason in the commit message: `UPDATE_GOLDEN=1 cargo test -p compactor-core --test suite golden_map::`.

use compactor_core::map::{Axis, AxisParam, MapSpec, StandardBuilder};
use compactor_core::modes::ClassifyOptions;
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

const PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/golden/map_frame1_small.csv"
);
const HEADER: &str = "freq_hz,m_a_kg,mode,period,touchdowns,peak_force_n,mean_peak_force_n,contact_fraction,settlement_rate_m_s";

fn rows() -> Vec<String> {
    let base = Scenario::bundled("frame1").unwrap().params;
    let spec = MapSpec {
        axes: vec![
            Axis {
                name: "freq_hz".into(),
                unit: "Hz".into(),
                values: vec![40.0, 45.0, 50.0, 55.0, 60.0],
            },
            Axis {
                name: "m_a_kg".into(),
                unit: "kg".into(),
                values: vec![0.0, 500.0, 1000.0, 2000.0],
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
    let opt = |v: Option<u32>| v.map(|x| x.to_string()).unwrap_or_default();
    spec.run(&cells, ())
        .iter()
        .map(|r| {
            let c = &r.outcome.row();
            format!(
                "{},{},{},{},{},{:.6e},{:.6e},{:.6e},{:.6e}",
                r.coords[0],
                r.coords[1],
                c.mode.name(),
                opt(c.period),
                opt(c.touchdowns),
                c.peak_force_n,
                c.mean_peak_force_n,
                c.contact_fraction,
                c.settlement_rate_m_s
            )
        })
        .collect()
}

#[test]
fn frame1_small_map_matches_golden() {
    let got = rows();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        let text = format!("{HEADER}\n{}\n", got.join("\n"));
        std::fs::write(PATH, text).expect("write golden");
        return;
    }
    let text = std::fs::read_to_string(PATH).expect("golden file (UPDATE_GOLDEN=1 makes it)");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(HEADER));
    let want: Vec<&str> = lines.collect();
    assert_eq!(want.len(), got.len(), "cell count");
    for (w, g) in want.iter().zip(&got) {
        let (w, g): (Vec<&str>, Vec<&str>) = (w.split(',').collect(), g.split(',').collect());
        // A cell without a period amplifies the last bit: only its label is pinned.
        if w[2] == "chaotic" || w[2] == "unresolved" {
            assert_eq!(w[..3], g[..3], "coordinates, mode");
            continue;
        }
        assert_eq!(w[..5], g[..5], "coordinates, mode, period, touchdowns");
        for i in 5..w.len() {
            let (a, b): (f64, f64) = (w[i].parse().unwrap(), g[i].parse().unwrap());
            assert!(
                (a - b).abs() <= 1e-4 * a.abs().max(1e-12),
                "column {i} of {:?}: {a} vs {b}",
                &w[..2]
            );
        }
    }
}
