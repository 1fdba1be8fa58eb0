//! Entry points of the fuzz targets in `fuzz/` (a cargo-fuzz project outside the workspace), here
//! so the crash reproducers kept in `tests/suite/fuzz_regressions.rs` run exactly the same code.
//!
//! Each takes arbitrary bytes and returns what the reader said; none may panic, whatever the
//! input. The layouts are the committed ones of the lane-2 samples (`layouts/`), built once.

use std::sync::OnceLock;

use crate::csv::CsvReader;
use crate::mcap::McapReader;
use crate::{Error, ForceOptions, Layout, LayoutError, OrbitOptions, Reader, Recording};

/// The DAQ layout (`layouts/lane2_pass1.toml`).
pub const DAQ_LAYOUT: &str = include_str!("../layouts/lane2_pass1.toml");
/// The ROS 2 layout (`layouts/lane2_pass2.toml`).
pub const ROS_LAYOUT: &str = include_str!("../layouts/lane2_pass2.toml");

/// Recordings longer than this are read but not processed (the fuzzer looks for panics, not
/// for slow filters).
pub const MAX_PROCESSED_SAMPLES: usize = 20_000;

/// The layout parser on `data` (lossy UTF-8).
pub fn layout_toml(data: &[u8]) -> Result<Layout, LayoutError> {
    Layout::from_toml_str(&String::from_utf8_lossy(data), "fuzz.toml")
}

/// The variants of the DAQ layout the CSV target picks from with the first byte.
pub fn csv_layouts() -> &'static [Layout] {
    static LAYOUTS: OnceLock<Vec<Layout>> = OnceLock::new();
    LAYOUTS.get_or_init(|| {
        let variants = [
            // 0: the DAQ export: semicolon, decimal comma, units row, time column in s.
            DAQ_LAYOUT.to_string(),
            // 1: comma and decimal point.
            DAQ_LAYOUT
                .replace("delimiter = \";\"", "delimiter = \",\"")
                .replace("decimal = \",\"", "decimal = \".\""),
            // 2: no time column: t = row / 3200 Hz.
            DAQ_LAYOUT.replace(
                "time_column = \"Zeit\"\ntime_unit = \"s\"",
                "sample_rate_hz = 3200.0",
            ),
            // 3: no units row (units from the layout only).
            DAQ_LAYOUT.replace("units_row = 2\n", ""),
            // 4: ring offset given (no calibration), fixed pulse threshold.
            DAQ_LAYOUT
                .replace("offset_deg = \"auto\"", "offset_deg = 13.6")
                .replace("threshold_v = \"auto\"", "threshold_v = 11.0"),
        ];
        variants
            .iter()
            .enumerate()
            .map(|(i, t)| {
                Layout::from_toml_str(t, &format!("csv layout variant {i}"))
                    .expect("the CSV layout variants parse")
            })
            .collect()
    })
}

/// The ROS 2 layout of the MCAP target.
pub fn mcap_layout() -> &'static Layout {
    static LAYOUT: OnceLock<Layout> = OnceLock::new();
    LAYOUT.get_or_init(|| Layout::from_toml_str(ROS_LAYOUT, "fuzz.toml").expect("ROS layout"))
}

fn process(rec: &Recording, orbits: bool) {
    if rec.series.len() <= MAX_PROCESSED_SAMPLES {
        let _ = rec.forces(&ForceOptions::default());
        if orbits {
            let _ = rec.orbits(&OrbitOptions::default());
        }
    }
}

/// The CSV reader: byte 0 picks the layout variant ([`csv_layouts`]), the rest is the file; a
/// recording that reads is assembled and processed (forces, orbits).
pub fn csv(data: &[u8]) -> Result<Recording, Error> {
    let Some((&select, file)) = data.split_first() else {
        return Err(Error::NoData {
            origin: "fuzz.csv".to_string(),
            why: "empty input".to_string(),
        });
    };
    let layouts = csv_layouts();
    let layout = &layouts[select as usize % layouts.len()];
    let raw = CsvReader::new(file, "fuzz.csv").read(layout)?;
    let rec = Recording::assemble(raw, layout, "fuzz.csv")?;
    process(&rec, true);
    Ok(rec)
}

/// The MCAP reader with the ROS 2 layout; a recording that reads is assembled and processed.
pub fn mcap(data: &[u8]) -> Result<Recording, Error> {
    let layout = mcap_layout();
    let raw = McapReader::from_bytes(data, "fuzz.mcap").read(layout)?;
    let rec = Recording::assemble(raw, layout, "fuzz.mcap")?;
    process(&rec, false);
    Ok(rec)
}
