//! Files of a few GB are streamed with bounded memory: a windowed read holds the window, not
//! the file. Proven with a counting global allocator (the pattern of the workspace's
//! `tests/alloc.rs`): the peak of live heap bytes while reading a 128 000-row DAQ export (40 s at
//! 3200 Hz, 15 used columns) in full, and with a window of 1 % of it; and the peak of the forces
//! of a whole recording, against the file's size.
//!
//! A binary of its own (a `#[global_allocator]` replaces the allocator of the whole binary); the
//! allocations are counted per thread, so its tests may run side by side.

use std::alloc::{GlobalAlloc, Layout as AllocLayout, System};
use std::cell::Cell;
use std::io::Write;

use compactor_core::Scenario;
use field_io::synth::{synthesize, write_csv_to, write_mcap_to, SensorModel};
use field_io::{open, open_with, ReadOptions};

mod common;
use common::{csv_layout, mcap_layout};

struct Counting;

// Counted per thread, while switched on: the test harness's threads (and a test that runs
// beside the one measuring) do not disturb the figure.
thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn count(delta: isize) {
    // `try_with`: thread-locals may be gone while a thread shuts down.
    let _ = ON.try_with(|on| {
        if on.get() {
            let live = LIVE.get() + delta;
            LIVE.set(live);
            PEAK.set(PEAK.get().max(live));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: AllocLayout) -> *mut u8 {
        count(layout.size() as isize);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: AllocLayout) -> *mut u8 {
        count(layout.size() as isize);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: AllocLayout, new_size: usize) -> *mut u8 {
        // Counted as the new block allocated before the old one is freed (as realloc may do).
        count(new_size as isize);
        count(-(layout.size() as isize));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: AllocLayout) {
        count(-(layout.size() as isize));
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Peak live heap bytes this thread allocated while `f` ran, and its result (dropped after
/// measuring).
fn peak_bytes<R>(f: impl FnOnce() -> R) -> (usize, R) {
    LIVE.set(0);
    PEAK.set(0);
    ON.set(true);
    let r = f();
    ON.set(false);
    (PEAK.get().max(0) as usize, r)
}

const ROWS: u64 = 128_000;

/// A 2 s DAQ export from the synthesiser, tiled with a running time to `rows` rows, in a
/// directory of its own named after `name`; the file, its layout, its sample rate.
fn tiled_csv(
    name: &str,
    rows: u64,
) -> (tempfile::TempDir, std::path::PathBuf, field_io::Layout, f64) {
    let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()]).unwrap();
    let tile = synthesize(&s.params, 2.0, &SensorModel::daq(), ()).unwrap();
    let mut text = Vec::new();
    write_csv_to(&tile, &mut text).unwrap();
    let rate = tile.sample_rate_hz();
    let dir = tempfile::Builder::new()
        .prefix(&format!("field-io-memory-{name}-"))
        .tempdir()
        .unwrap();
    let path = dir.path().join("big.csv");
    {
        let mut lines = text.split(|&b| b == b'\n');
        let mut out = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        for _ in 0..2 {
            out.write_all(lines.next().unwrap()).unwrap();
            out.write_all(b"\n").unwrap();
        }
        let rests: Vec<&[u8]> = lines
            .filter(|l| !l.is_empty())
            .map(|l| &l[l.iter().position(|&b| b == b';').unwrap()..])
            .collect();
        for k in 0..rows {
            let t_units = (k as f64 * 1e7 / rate).round() as u64; // 0.1 us
            write!(out, "{},{:07}", t_units / 10_000_000, t_units % 10_000_000).unwrap();
            out.write_all(rests[k as usize % rests.len()]).unwrap();
            out.write_all(b"\n").unwrap();
        }
    }
    let layout = csv_layout(&tile, "big.csv", "big.toml");
    (dir, path, layout, rate)
}

#[test]
fn a_windowed_csv_read_holds_the_window_not_the_file() {
    // The counter counts: a guard against a test that passes because nothing is measured.
    let (n, v) = peak_bytes(|| vec![0u8; 1 << 20]);
    assert!(n >= 1 << 20, "{n}");
    drop(v);

    let (_dir, path, layout, rate) = tiled_csv("window", ROWS);
    let file_bytes = std::fs::metadata(&path).unwrap().len();
    let seconds = ROWS as f64 / rate;

    let (full, rec) = peak_bytes(|| open(&path, &layout).unwrap());
    assert_eq!(rec.series.len() as u64, ROWS);
    drop(rec);
    // 1 % of the recording, in its middle, without padding.
    let (a, b) = (0.5 * seconds, 0.51 * seconds);
    let opts = ReadOptions {
        window_s: Some((a, b)),
        pad_s: 0.0,
    };
    let (win, rec) = peak_bytes(|| open_with(&path, &layout, &opts).unwrap());
    let rows = rec.series.len();
    assert!(
        (rows as f64 - 0.01 * ROWS as f64).abs() < 3.0,
        "{rows} rows"
    );
    drop(rec);
    // The same window with the default 1 s padding (2.4 s of 40 s).
    let (padded, rec) =
        peak_bytes(|| open_with(&path, &layout, &ReadOptions::window(a, b)).unwrap());
    let padded_rows = rec.series.len();
    drop(rec);
    eprintln!(
        "{ROWS} rows, {:.1} MB file: peak heap {:.2} MB for the full read, {:.3} MB for 1 % \
         ({rows} rows), {:.3} MB for 1 % with 1 s padding ({padded_rows} rows)",
        file_bytes as f64 / 1e6,
        full as f64 / 1e6,
        win as f64 / 1e6,
        padded as f64 / 1e6
    );
    // Full: every used column of every row and their time, once (issue 23: the columns had
    // one copy of the time each, and were copied onto the common axis).
    let once = 8 * 16 * ROWS;
    assert!(
        full as u64 > once && (full as u64) < once * 6 / 5,
        "full read {full} B, rows x (time and 15 columns) {once} B, file {file_bytes} B"
    );
    // The window: its rows and the reader's fixed buffers, not the file.
    assert!(win * 20 < full, "window {win} B vs full {full} B");
    assert!(win < 2_000_000, "window {win} B");
    assert!(
        padded * 5 < full,
        "padded window {padded} B vs full {full} B"
    );
}

/// Whole-recording forces as `compactor field forces` without `--window` computes them (read,
/// forces, mode timeline), in memory proportional to the file by a small stated factor.
#[test]
fn the_forces_of_a_whole_recording_hold_less_than_twice_the_file() {
    // Before: `field forces` of a 1.45 GB export (1e7 rows) held 5 GB: the rows' times once
    // per column, each signal copied onto the common axis, the forces' intermediate signals.
    let rows = 64_000;
    let (_dir, path, layout, _) = tiled_csv("forces", rows);
    let file_bytes = std::fs::metadata(&path).unwrap().len();
    let (peak, n) = peak_bytes(|| {
        let rec = open(&path, &layout).unwrap();
        let f = rec.forces(&field_io::ForceOptions::default()).unwrap();
        let timeline = field_io::mode_timeline(&f, &field_io::TimelineOptions::default());
        assert!(!timeline.is_empty());
        f.series.len()
    });
    assert_eq!(n as u64, rows);
    let est = field_io::estimate::whole_read(&path, &layout).unwrap();
    eprintln!(
        "{rows} rows, {:.1} MB file: peak heap {:.2} MB for the forces of the whole recording \
         ({:.2} times the file), estimated {:.2} MB ({} rows)",
        file_bytes as f64 / 1e6,
        peak as f64 / 1e6,
        peak as f64 / file_bytes as f64,
        est.heap_bytes as f64 / 1e6,
        est.samples
    );
    assert!(
        (peak as u64) < 2 * file_bytes,
        "peak {peak} B, file {file_bytes} B"
    );
    // The estimate said before the read (from the first 256 kB) bounds it, and not loosely.
    assert!(est.extrapolated(), "{est:?}");
    assert!(est.samples.abs_diff(rows) < rows / 50, "{est:?}");
    assert!(
        peak as u64 <= est.heap_bytes && est.heap_bytes < peak as u64 * 3 / 2,
        "peak {peak} B, {est:?}"
    );

    // An MCAP log (its messages counted from the start of the file, all of it here).
    let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()]).unwrap();
    let rec = synthesize(&s.params, 3.0, &SensorModel::ros2_logger(), ()).unwrap();
    let dir = tempfile::Builder::new()
        .prefix("field-io-memory-mcap-")
        .tempdir()
        .unwrap();
    let path = dir.path().join("rec.mcap");
    let file = std::fs::File::create(&path).unwrap();
    write_mcap_to(&rec, std::io::BufWriter::new(file)).unwrap();
    let layout = mcap_layout(&rec, "rec.mcap", "rec.toml");
    let (peak, n) = peak_bytes(|| {
        let rec = open(&path, &layout).unwrap();
        let f = rec.forces(&field_io::ForceOptions::default()).unwrap();
        let timeline = field_io::mode_timeline(&f, &field_io::TimelineOptions::default());
        assert!(!timeline.is_empty());
        f.series.len()
    });
    let est = field_io::estimate::whole_read(&path, &layout).unwrap();
    eprintln!(
        "MCAP of 3 s ({n} samples): peak heap {:.2} MB, estimated {:.2} MB ({} samples)",
        peak as f64 / 1e6,
        est.heap_bytes as f64 / 1e6,
        est.samples
    );
    assert!(
        peak as u64 <= est.heap_bytes && est.heap_bytes < peak as u64 * 2,
        "peak {peak} B, {est:?}"
    );
}
