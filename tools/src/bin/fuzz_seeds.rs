//! Writes seed inputs for the fuzz targets in `fuzz/` (`fuzz/run.sh` calls it):
//! `DIR/layout_toml/*`, `DIR/csv/*` and `DIR/mcap/*`, small synthetic recordings and their
//! layouts that the targets' fixed layouts read without error, so the fuzzer starts deep inside
//! the readers.
//!
//! `cargo run --release -p compactor-tools --bin fuzz_seeds -- fuzz/seeds`
//!
//! A CSV seed's first byte picks the layout variant of the `csv` target (see
//! `fuzz/fuzz_targets/csv.rs`); 0 is the DAQ layout of `layouts/lane2_pass1.toml`.

use std::io::Cursor;
use std::path::PathBuf;

use compactor_core::Scenario;
use field_io::synth::{
    csv_layout_toml, mcap_layout_toml, synthesize, write_csv_to, write_mcap_to_with, McapOptions,
    SensorModel,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .ok_or("usage: fuzz_seeds DIR (e.g. fuzz/seeds)")?,
    );
    for sub in ["layout_toml", "csv", "mcap"] {
        std::fs::create_dir_all(dir.join(sub))?;
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    for l in ["lane2_pass1.toml", "lane2_pass2.toml"] {
        std::fs::copy(
            root.join("layouts").join(l),
            dir.join("layout_toml").join(l),
        )?;
    }
    let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()])?;
    let model = SensorModel {
        settle_s: 0.3,
        ..SensorModel::daq()
    };
    // 0.05 s: 160 rows, about three turns of the exciter (enough for an angle track).
    let rec = synthesize(&s.params, 0.05, &model, ())?;
    std::fs::write(
        dir.join("layout_toml/synth_csv.toml"),
        csv_layout_toml(&rec, "seed.csv"),
    )?;
    std::fs::write(
        dir.join("layout_toml/synth_mcap.toml"),
        mcap_layout_toml(&rec, "seed.mcap"),
    )?;
    let mut csv = vec![0u8];
    write_csv_to(&rec, &mut csv)?;
    std::fs::write(dir.join("csv/synth_160_rows.csv"), &csv)?;
    // A few rows only: short inputs mutate faster.
    let text = String::from_utf8(csv[1..].to_vec())?;
    let head: Vec<&str> = text.split("\r\n").take(6).collect();
    let mut small = vec![0u8];
    small.extend_from_slice((head.join("\r\n") + "\r\n").as_bytes());
    std::fs::write(dir.join("csv/synth_4_rows.csv"), &small)?;

    let ros = SensorModel {
        settle_s: 0.3,
        ..SensorModel::ros2_logger()
    };
    let rec = synthesize(&s.params, 0.02, &ros, ())?;
    for (name, zstd, chunk) in [
        ("synth_plain.mcap", false, 16 * 1024),
        ("synth_zstd.mcap", true, 64 * 1024),
    ] {
        let bytes = write_mcap_to_with(
            &rec,
            Cursor::new(Vec::new()),
            &McapOptions {
                zstd,
                chunk_bytes: chunk,
            },
        )?
        .into_inner();
        std::fs::write(dir.join("mcap").join(name), &bytes)?;
        if !zstd {
            // A log cut in its second half (a logger without power): the truncated-file path.
            let cut = name.replace(".mcap", "_cut.mcap");
            std::fs::write(dir.join("mcap").join(cut), &bytes[..bytes.len() * 2 / 3])?;
        }
    }
    // A CSV cut mid-row.
    std::fs::write(
        dir.join("csv/synth_4_rows_cut.csv"),
        &small[..small.len() - 9],
    )?;
    println!("fuzz seeds written to {}", dir.display());
    Ok(())
}
