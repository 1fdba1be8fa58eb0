//! Parse throughput of the CSV and MCAP readers on large synthetic recordings (issue 4, "Bench").
//!
//! `cargo run --release -p compactor-tools --bin parse_throughput -- [CSV_MB] [MCAP_SECONDS] [DIR] [--full]`
//! (defaults 1000 MB, 60 s, the system temp folder). The CSV is a 10 s DAQ export from
//! [`field_io::synth`] (semicolon, decimal comma, 21 columns, 15 used) tiled with a running time
//! column up to `CSV_MB`; the MCAP is a ROS 2 log of `MCAP_SECONDS` synthesised in one piece
//! (CDR Imu x 5, CDR Float64 load cell, JSON proximity), written twice: with uncompressed chunks
//! (the large file, about 6 MB per second of recording) and with the logger's zstd chunks of
//! 1 MiB. The files are written to `DIR`, read back (warm page cache: this measures the parser,
//! not the disk) and deleted. Reported: MB/s of file bytes for the reader alone (`Reader::read`),
//! for a windowed read (`Reader::read_with`, a 1 s window plus the default 1 s padding each
//! side), and with `--full` also `field_io::open` (read + assembly) and `forces()` after it.
//!
//! Not a criterion bench: one pass over a 1 GB file takes about 15 s, and criterion's sampling
//! (warm-up and at least 10 samples per case) would take minutes per case.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use compactor_core::Scenario;
use field_io::csv::CsvReader;
use field_io::mcap::McapReader;
use field_io::synth::{
    csv_layout_toml, mcap_layout_toml, synthesize, write_csv_to, write_mcap_to_with, McapOptions,
    SensorModel, SynthRecording,
};
use field_io::{open, ForceOptions, Layout, ReadOptions, Reader};

fn mb(bytes: u64) -> f64 {
    bytes as f64 / 1e6
}

fn report(what: &str, bytes: u64, seconds: f64) {
    println!(
        "  {what:<34} {:>8.2} s  {:>8.1} MB/s",
        seconds,
        mb(bytes) / seconds
    );
}

fn frame1(seconds: f64, model: &SensorModel) -> SynthRecording {
    let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()]).unwrap();
    synthesize(&s.params, seconds, model, ()).unwrap()
}

fn main() {
    let all: Vec<String> = std::env::args().collect();
    let full = all.iter().any(|a| a == "--full");
    let args: Vec<&String> = all.iter().filter(|a| *a != "--full").collect();
    let csv_mb: f64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1000.0);
    let mcap_s: f64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(60.0);
    let dir = args
        .get(3)
        .map(PathBuf::from)
        .unwrap_or_else(std::env::temp_dir);
    csv_part(csv_mb, &dir, full);
    mcap_part(mcap_s, &dir, full);
}

fn csv_part(csv_mb: f64, dir: &Path, full: bool) {
    let t = Instant::now();
    let tile = frame1(10.0, &SensorModel::daq());
    let mut text = Vec::new();
    write_csv_to(&tile, &mut text).unwrap();
    let rate = tile.sample_rate_hz();
    let rows_per_tile = tile.time_s.len();
    // Header and units rows, then each row without its time.
    let mut lines = text.split(|&b| b == b'\n');
    let head: Vec<u8> = [lines.next().unwrap(), b"\n", lines.next().unwrap(), b"\n"].concat();
    let rests: Vec<&[u8]> = lines
        .filter(|l| !l.is_empty())
        .map(|l| &l[l.iter().position(|&b| b == b';').unwrap()..])
        .collect();
    assert_eq!(rests.len(), rows_per_tile);
    let csv_path = dir.join("field-io-throughput.csv");
    let mut out =
        std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&csv_path).unwrap());
    out.write_all(&head).unwrap();
    let target = (csv_mb * 1e6) as u64;
    let mut written = head.len() as u64;
    let mut k = 0u64;
    while written < target {
        let row = &rests[k as usize % rows_per_tile];
        let t_units = (k as f64 * 1e7 / rate).round() as u64; // 0.1 us
        let time = format!("{},{:07}", t_units / 10_000_000, t_units % 10_000_000);
        out.write_all(time.as_bytes()).unwrap();
        out.write_all(row).unwrap();
        out.write_all(b"\n").unwrap();
        written += (time.len() + row.len() + 1) as u64;
        k += 1;
    }
    out.flush().unwrap();
    drop(out);
    let csv_bytes = std::fs::metadata(&csv_path).unwrap().len();
    let seconds = k as f64 / rate;
    println!(
        "CSV: {:.1} MB, {k} rows ({seconds:.0} s at {rate} Hz, 21 columns, 15 used), written in {:.1} s",
        mb(csv_bytes),
        t.elapsed().as_secs_f64()
    );
    let layout = Layout::from_toml_str(&csv_layout_toml(&tile, "t.csv"), "t.toml").unwrap();
    let t = Instant::now();
    let raw = CsvReader::open(&csv_path).unwrap().read(&layout).unwrap();
    report(
        "CsvReader::read (full)",
        csv_bytes,
        t.elapsed().as_secs_f64(),
    );
    assert_eq!(raw.channels[0].values.len() as u64, k);
    drop(raw);
    for (what, at) in [
        ("read_with, 1 s window at 5 %", 0.05),
        ("read_with, 1 s window at 50 %", 0.5),
    ] {
        let a = (at * seconds).floor();
        let t = Instant::now();
        let raw = CsvReader::open(&csv_path)
            .unwrap()
            .read_with(&layout, &ReadOptions::window(a, a + 1.0))
            .unwrap();
        let dt = t.elapsed().as_secs_f64();
        let rows = raw.channels[0].values.len();
        assert!(rows as f64 > 2.9 * rate, "{rows} rows");
        // The reader goes through the bytes up to the padded window's end, then stops.
        let scanned = csv_bytes as f64 * ((a + 2.0) / seconds).min(1.0);
        println!(
            "  {what:<34} {dt:>8.2} s  {:>8.1} MB/s over the {:.0} MB up to the window's end ({rows} rows kept)",
            scanned / 1e6 / dt,
            scanned / 1e6
        );
    }
    if full {
        let t = Instant::now();
        let rec = open(&csv_path, &layout).unwrap();
        report(
            "open (read + assemble)",
            csv_bytes,
            t.elapsed().as_secs_f64(),
        );
        let t = Instant::now();
        let f = rec.forces(&ForceOptions::default()).unwrap();
        report("forces()", csv_bytes, t.elapsed().as_secs_f64());
        drop((rec, f));
    }
    std::fs::remove_file(&csv_path).unwrap();
}

fn mcap_part(mcap_s: f64, dir: &Path, full: bool) {
    let t = Instant::now();
    let rec = frame1(mcap_s, &SensorModel::ros2_logger());
    let messages = rec.time_s.len() * 6 + rec.load_cell.as_ref().unwrap().force_n.len();
    println!(
        "MCAP: {mcap_s} s, {messages} messages (5 CDR Imu, CDR Float64, JSON), synthesised in {:.1} s",
        t.elapsed().as_secs_f64()
    );
    let layout = Layout::from_toml_str(&mcap_layout_toml(&rec, "t.mcap"), "t.toml").unwrap();
    for (name, zstd) in [("uncompressed chunks", false), ("zstd chunks", true)] {
        let path = dir.join("field-io-throughput.mcap");
        let t = Instant::now();
        let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        let opts = McapOptions {
            zstd,
            ..McapOptions::default()
        };
        let mut w = write_mcap_to_with(&rec, file, &opts).unwrap();
        w.flush().unwrap();
        drop(w);
        let bytes = std::fs::metadata(&path).unwrap().len();
        println!(
            "MCAP, {name}: {:.1} MB, written in {:.1} s",
            mb(bytes),
            t.elapsed().as_secs_f64()
        );
        let t = Instant::now();
        let raw = McapReader::open(&path).unwrap().read(&layout).unwrap();
        let dt = t.elapsed().as_secs_f64();
        report("McapReader::read (full)", bytes, dt);
        println!(
            "  {:<34} {:>8.2} s  {:>8.0} messages/s",
            "",
            dt,
            messages as f64 / dt
        );
        drop(raw);
        let a = (0.5 * mcap_s).floor();
        let t = Instant::now();
        let raw = McapReader::open(&path)
            .unwrap()
            .read_with(&layout, &ReadOptions::window(a, a + 1.0))
            .unwrap();
        report(
            "read_with, 1 s window at 50 %",
            bytes,
            t.elapsed().as_secs_f64(),
        );
        assert!(raw.channels[0].values.len() > 9000);
        drop(raw);
        if full {
            let t = Instant::now();
            let r = open(&path, &layout).unwrap();
            report("open (read + assemble)", bytes, t.elapsed().as_secs_f64());
            let t = Instant::now();
            let f = r.forces(&ForceOptions::default()).unwrap();
            report("forces()", bytes, t.elapsed().as_secs_f64());
            drop((r, f));
        }
        std::fs::remove_file(&path).unwrap();
    }
}
