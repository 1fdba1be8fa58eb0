//! Issue 4, "files of a few GB streamed with bounded memory": a windowed read holds the window,
//! not the file. Proven with a counting global allocator (the pattern of the workspace's
//! `tests/alloc.rs`): the peak of live heap bytes while reading a 128 000-row DAQ export (40 s at
//! 3200 Hz, 15 used columns) in full, and with a window of 1 % of it.
//!
//! One test in this binary, so no other test thread allocates while it measures.

use std::alloc::{GlobalAlloc, Layout as AllocLayout, System};
use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};

use compactor_core::Scenario;
use field_io::synth::{synthesize, write_csv_to, SensorModel};
use field_io::{open, open_with, ReadOptions};

mod common;
use common::csv_layout;

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grow(n: usize) {
    let live = LIVE.fetch_add(n, Ordering::Relaxed) + n;
    PEAK.fetch_max(live, Ordering::Relaxed);
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: AllocLayout) -> *mut u8 {
        grow(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: AllocLayout) -> *mut u8 {
        grow(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: AllocLayout, new_size: usize) -> *mut u8 {
        // Counted as the new block allocated before the old one is freed (as realloc may do).
        grow(new_size);
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: AllocLayout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Peak live heap bytes above the level before `f`, and its result (dropped after measuring).
fn peak_bytes<R>(f: impl FnOnce() -> R) -> (usize, R) {
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let r = f();
    (PEAK.load(Ordering::Relaxed) - base, r)
}

const ROWS: u64 = 128_000;

#[test]
fn a_windowed_csv_read_holds_the_window_not_the_file() {
    // The counter counts: a guard against a test that passes because nothing is measured.
    let (n, v) = peak_bytes(|| vec![0u8; 1 << 20]);
    assert!(n >= 1 << 20, "{n}");
    drop(v);

    // A 2 s DAQ export from the synthesiser, tiled with a running time to ROWS rows.
    let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()]).unwrap();
    let tile = synthesize(&s.params, 2.0, &SensorModel::daq()).unwrap();
    let mut text = Vec::new();
    write_csv_to(&tile, &mut text).unwrap();
    let rate = tile.sample_rate_hz();
    let dir = std::env::temp_dir().join(format!("field-io-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("big.csv");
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
        for k in 0..ROWS {
            let t_units = (k as f64 * 1e7 / rate).round() as u64; // 0.1 us
            write!(out, "{},{:07}", t_units / 10_000_000, t_units % 10_000_000).unwrap();
            out.write_all(rests[k as usize % rests.len()]).unwrap();
            out.write_all(b"\n").unwrap();
        }
    }
    drop(text);
    let file_bytes = std::fs::metadata(&path).unwrap().len();
    let layout = csv_layout(&tile, "big.csv", "big.toml");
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
    // Full: every used column of every row, several times over (raw channels, the series).
    assert!(
        full as u64 > file_bytes,
        "full read {full} B, file {file_bytes} B"
    );
    // The window: its rows and the reader's fixed buffers, not the file.
    assert!(win * 20 < full, "window {win} B vs full {full} B");
    assert!(win < 2_000_000, "window {win} B");
    assert!(
        padded * 5 < full,
        "padded window {padded} B vs full {full} B"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
