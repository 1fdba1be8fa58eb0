//! Windowed reads (`ReadOptions`): the samples kept are exactly those of a full read in the
//! window, through CSV and MCAP; rows after the window are never read; errors before it are.

use std::io::Cursor;

use compactor_core::Scenario;
use field_io::csv::CsvReader;
use field_io::mcap::McapReader;
use field_io::synth::{synthesize, write_csv_to, write_mcap_to, SensorModel, SynthRecording};
use field_io::{Layout, ReadOptions, Reader, Recording};

use crate::common::{csv_layout, mcap_layout};

fn synth(seconds: f64, model: &SensorModel) -> SynthRecording {
    let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()]).unwrap();
    synthesize(&s.params, seconds, model, ()).unwrap()
}

/// The windowed recording is a slice of the full one: same times, same values (NaN included).
/// Within `edge_s` of the kept span's ends samples may be missing: the common axis covers only
/// where every signal has samples (a 1000 Hz load cell ends up to 1 ms before the span does).
fn assert_slice_of(full: &Recording, win: &Recording, lo: f64, hi: f64, edge_s: f64) {
    let t = win.series.time_s();
    assert!(t.len() > 100, "{} samples", t.len());
    assert!(
        t[0] >= lo - 1e-9 && *t.last().unwrap() <= hi + 1e-9,
        "{t:?}"
    );
    let t_full = full.series.time_s();
    let i0 = t_full.partition_point(|&x| x < t[0] - 1e-9);
    assert!(
        (t_full[i0] - t[0]).abs() < 1e-9,
        "{} vs {}",
        t_full[i0],
        t[0]
    );
    // Every full sample inside the kept span is there (none lost at the edges).
    let inside = t_full
        .iter()
        .filter(|&&x| x >= lo + edge_s && x <= hi - edge_s)
        .count();
    let all = t_full.iter().filter(|&&x| x >= lo && x <= hi).count();
    assert!(
        t.len() >= inside && t.len() <= all,
        "{} vs {inside}..{all}",
        t.len()
    );
    for (k, &x) in t.iter().enumerate() {
        assert!((t_full[i0 + k] - x).abs() < 1e-9, "time {k}");
    }
    for c in win.series.channels() {
        let f = full.series.values(&c.name).unwrap();
        for (k, v) in c.values.iter().enumerate() {
            let w = f[i0 + k];
            assert!(
                v == &w || (v.is_nan() && w.is_nan()) || (v - w).abs() < 1e-9 * w.abs().max(1.0),
                "{} at {}: {v} vs {w}",
                c.name,
                t[k]
            );
        }
    }
}

#[test]
fn csv_window_keeps_the_samples_of_a_full_read() {
    let rec = synth(3.0, &SensorModel::daq());
    let mut text = Vec::new();
    write_csv_to(&rec, &mut text).unwrap();
    let layout = csv_layout(&rec, "w.csv", "w.toml");
    let full = CsvReader::new(&text[..], "w.csv").read(&layout).unwrap();
    let full = Recording::assemble(full, &layout, "w.csv").unwrap();
    let opts = ReadOptions {
        window_s: Some((1.0, 1.5)),
        pad_s: 0.25,
    };
    let raw = CsvReader::new(&text[..], "w.csv")
        .read_with(&layout, &opts)
        .unwrap();
    let win = Recording::assemble(raw, &layout, "w.csv").unwrap();
    assert_slice_of(&full, &win, 0.75, 1.75, 1e-6);
    let n = win.series.len() as f64;
    assert!(
        (n - 0.5 * rec.sample_rate_hz() * 2.0).abs() < 3.0,
        "{n} samples"
    );
}

#[test]
fn mcap_window_keeps_the_samples_of_a_full_read() {
    let rec = synth(3.0, &SensorModel::ros2_logger());
    let bytes = write_mcap_to(&rec, Cursor::new(Vec::new()))
        .unwrap()
        .into_inner();
    let layout = mcap_layout(&rec, "w.mcap", "w.toml");
    let full = McapReader::from_bytes(&bytes[..], "w.mcap")
        .read(&layout)
        .unwrap();
    let full = Recording::assemble(full, &layout, "w.mcap").unwrap();
    let opts = ReadOptions {
        window_s: Some((1.0, 1.5)),
        pad_s: 0.25,
    };
    let raw = McapReader::from_bytes(&bytes[..], "w.mcap")
        .read_with(&layout, &opts)
        .unwrap();
    let win = Recording::assemble(raw, &layout, "w.mcap").unwrap();
    assert_eq!(win.start_unix_s, full.start_unix_s, "one origin");
    assert_slice_of(&full, &win, 0.75, 1.75, 1.5e-3);
}

const LAYOUT: &str = r#"
source = "csv"
[csv]
time_column = "t"
[machine]
scenario = "frame1"
[[accelerometer]]
name = "A"
part = "plate"
x_m = 0.3
vertical = { column = "A", unit = "g" }
[[accelerometer]]
name = "B"
part = "plate"
x_m = -0.3
y_m = 0.2
vertical = { column = "B", unit = "g" }
[[accelerometer]]
name = "C"
part = "plate"
x_m = -0.3
y_m = -0.2
vertical = { column = "C", unit = "g" }
[[accelerometer]]
name = "F"
part = "frame"
x_m = 0.0
vertical = { column = "F", unit = "g" }
[proximity]
offset_deg = 0.0
sensors = [{ name = "P", angle_deg = 90.0, column = "P", unit = "V" }]
"#;

/// Rows at t = 0, 0.1, .. 9.9 s, then `tail`.
fn small_csv(tail: &str) -> String {
    let mut s = String::from("t,A,B,C,F,P\n");
    for i in 0..100 {
        s += &format!("{},1,1,1,1,0\n", i as f64 / 10.0);
    }
    s + tail
}

fn read(text: &str, window: (f64, f64)) -> Result<field_io::RawRecording, field_io::Error> {
    let layout = Layout::from_toml_str(LAYOUT, "l.toml").unwrap();
    let opts = ReadOptions {
        window_s: Some(window),
        pad_s: 0.0,
    };
    CsvReader::new(text.as_bytes(), "r.csv").read_with(&layout, &opts)
}

#[test]
fn csv_rows_after_the_window_are_not_read() {
    // A broken row and a time going backwards after the window: never reached.
    let text = small_csv("10,1,not a number,1,1,0\n5,1,1,1,1,0\n");
    let raw = read(&text, (2.0, 3.0)).unwrap();
    assert_eq!(raw.channels[0].time_ns.len(), 11, "2.0 ..= 3.0 s");
    assert_eq!(raw.channels[0].time_ns[0], 2_000_000_000);
    // The full read does reach them.
    let e = read(&text, (0.0, 20.0)).unwrap_err().to_string();
    assert!(e.contains("r.csv:102: column `B`"), "{e}");
}

#[test]
fn csv_rows_before_the_window_still_have_their_time_checked() {
    let text = small_csv("")
        .replace("\n0.5,", "\n0.05,")
        .replace("\n0.6,", "\n0.05,");
    let e = read(&text, (5.0, 6.0)).unwrap_err().to_string();
    assert!(e.contains("does not come after"), "{e}");
    // Their other cells are not parsed (only the time is): a bad cell before the window passes.
    let text = small_csv("").replace("\n0.5,1,1", "\n0.5,1,x");
    assert!(read(&text, (5.0, 6.0)).is_ok());
}

#[test]
fn a_window_outside_the_recording_says_where_the_recording_is() {
    let e = read(&small_csv(""), (20.0, 21.0)).unwrap_err().to_string();
    assert!(
        e.contains("0 samples in the window 20..21 s") && e.contains("spans t = 0 .. 9.9 s"),
        "{e}"
    );
}
