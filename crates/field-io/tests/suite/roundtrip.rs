//! Round trip (issue 4, "Tests and figures"): the simulator through the sensor model
//! (`field_io::synth`) into a DAQ CSV and a ROS 2 MCAP with their layouts, read back with
//! `field_io::open` and processed by `forces()`. The simulated `F_b` must come back to an RMS error
//! below 3 % of its peak, the frequency to 0.05 Hz and the exciter angle to 2°, with the README's
//! sensor noise, offsets, sensitivities, quantisation, the unknown ring offset (calibrated) and the
//! load cell's noise and bandwidth.

use compactor_core::Scenario;
use field_io::synth::{synthesize_scenario, write_csv, write_mcap, SensorModel, SynthRecording};
use field_io::{open, ForceOptions, Forces, Layout, Recording};

use crate::common::csv_layout;

/// A fresh folder under the system temp dir for this test, removed when it is dropped (also
/// when the test fails).
fn scratch(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("field-io-{name}-"))
        .tempdir()
        .unwrap()
}

fn frame1_recording(model: &SensorModel, seconds: f64) -> SynthRecording {
    let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()]).unwrap();
    synthesize_scenario(&s, seconds, model, ()).unwrap()
}

#[derive(Debug)]
struct Figures {
    fb_rms_pct_of_peak: f64,
    fb_peak_n: f64,
    max_freq_err_hz: f64,
    max_angle_err_deg: f64,
    offset_deg: f64,
    flight_fraction: f64,
}

/// Compares the reconstruction with the truth, one turn in from each end.
fn compare(rec: &Recording, forces: &Forces, synth: &SynthRecording) -> Figures {
    let rate = synth.sample_rate_hz();
    assert!(
        (rec.dt_s * rate - 1.0).abs() < 1e-6,
        "axis at {} s",
        rec.dt_s
    );
    // The recording's first sample is synth sample `shift` (MCAP: time 0 is the earliest sample
    // of any signal, the axis starts at the first of the fastest signal after it).
    let shift = match rec.start_unix_s {
        Some(u) => ((u + rec.series.time_s()[0] - synth.model.start_unix_ns as f64 * 1e-9) * rate)
            .round() as i64,
        None => (rec.series.time_s()[0] * rate).round() as i64,
    };
    let s = &forces.series;
    let (freq, angle, f_b) = (
        s.values("freq").unwrap(),
        s.values("angle").unwrap(),
        s.values("F_b").unwrap(),
    );
    let edge = (0.05 * rate) as i64;
    let n = synth.truth.len() as i64;
    let idx: Vec<(usize, usize)> = (0..s.len() as i64)
        .map(|i| (i, i + shift))
        .filter(|&(_, j)| j >= edge && j < n - edge)
        .map(|(i, j)| (i as usize, j as usize))
        .collect();
    assert!(idx.len() as f64 > 0.8 * n as f64, "{} of {n}", idx.len());
    let f = synth.params.exciter.freq_hz;
    let peak = idx
        .iter()
        .map(|&(_, j)| synth.truth.soil_force_n(j))
        .fold(0.0, f64::max);
    let mse = idx
        .iter()
        .map(|&(i, j)| (f_b[i] - synth.truth.soil_force_n(j)).powi(2))
        .sum::<f64>()
        / idx.len() as f64;
    let max_freq_err_hz = idx
        .iter()
        .map(|&(i, _)| (freq[i] - f).abs())
        .fold(0.0, f64::max);
    let max_angle_err_deg = idx
        .iter()
        .map(|&(i, j)| {
            let d = (angle[i] - synth.truth.exciter_angle_rad(j)).to_degrees();
            ((d + 180.0).rem_euclid(360.0) - 180.0).abs()
        })
        .fold(0.0, f64::max);
    let cal = forces.exciter.calibration.as_ref().expect("calibrated");
    Figures {
        fb_rms_pct_of_peak: 100.0 * mse.sqrt() / peak,
        fb_peak_n: peak,
        max_freq_err_hz,
        max_angle_err_deg,
        offset_deg: cal.offset_deg,
        flight_fraction: cal.flight_fraction,
    }
}

fn check(label: &str, fig: &Figures, synth: &SynthRecording) {
    println!(
        "{label}: F_b RMS error {:.2} % of peak {:.0} N, max |df| {:.4} Hz, max angle error {:.3} deg, ring offset {:.2} deg (true {}), flight {:.0} %",
        fig.fb_rms_pct_of_peak,
        fig.fb_peak_n,
        fig.max_freq_err_hz,
        fig.max_angle_err_deg,
        fig.offset_deg,
        synth.model.proximity.ring_offset_deg,
        100.0 * fig.flight_fraction
    );
    assert!(
        fig.fb_peak_n > 50e3,
        "{label}: a double jump has a large peak: {fig:?}"
    );
    assert!(fig.fb_rms_pct_of_peak < 3.0, "{label}: {fig:?}");
    assert!(fig.max_freq_err_hz < 0.05, "{label}: {fig:?}");
    assert!(fig.max_angle_err_deg < 2.0, "{label}: {fig:?}");
}

#[test]
fn csv_round_trip_recovers_soil_force_frequency_and_angle() {
    let synth = frame1_recording(&SensorModel::daq(), 1.5);
    assert_eq!(synth.clipped_samples, 0);
    let scratch = scratch("roundtrip-csv");
    let dir = scratch.path();
    let w = write_csv(&synth, dir.join("synth.csv")).unwrap();
    assert_eq!(w.layout, dir.join("synth.toml"));
    let layout = Layout::from_file(&w.layout).unwrap();
    let rec = open(&w.recording, &layout).unwrap();
    assert_eq!(rec.series.len(), synth.time_s.len());
    assert!(
        rec.unmapped.iter().all(|u| u.contains("_Y")),
        "{:?}",
        rec.unmapped
    );
    let forces = rec.forces(&ForceOptions::default()).unwrap();
    assert!(
        forces.exciter.events.is_empty(),
        "{:?}",
        forces.exciter.events
    );
    check("CSV", &compare(&rec, &forces, &synth), &synth);
    // Nothing but the two files is left behind (the temporary files were renamed).
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    assert_eq!(names, ["synth.csv", "synth.toml"]);
}

#[test]
fn mcap_round_trip_recovers_soil_force_frequency_and_angle() {
    let synth = frame1_recording(&SensorModel::ros2_logger(), 1.5);
    let scratch = scratch("roundtrip-mcap");
    let dir = scratch.path();
    let w = write_mcap(&synth, dir.join("synth.mcap")).unwrap();
    let layout = Layout::from_file(&w.layout).unwrap();
    let rec = open(&w.recording, &layout).unwrap();
    let lc = rec.channels.iter().find(|c| c.name == "load_cell").unwrap();
    assert!((lc.rate_hz - 1000.0).abs() < 1e-6, "{lc:?}");
    assert!(
        rec.metadata
            .iter()
            .any(|(k, v)| k == "recording.machine" && v.contains("WBB 530")),
        "{:?}",
        rec.metadata
    );
    let forces = rec.forces(&ForceOptions::default()).unwrap();
    check("MCAP", &compare(&rec, &forces, &synth), &synth);
}

#[test]
fn without_sensor_errors_the_chain_is_nearly_exact() {
    // Quantisation (49 mg) and the load cell's filter remain: well below the noisy figures.
    let mut model = SensorModel::daq().without_errors();
    model.offset_in_layout = true;
    let synth = frame1_recording(&model, 1.0);
    let mut csv = Vec::new();
    field_io::synth::write_csv_to(&synth, &mut csv).unwrap();
    let layout = csv_layout(&synth, "x.csv", "x.toml");
    assert_eq!(layout.proximity.offset_deg, Some(12.0));
    let raw = field_io::Reader::read(
        &mut field_io::csv::CsvReader::new(csv.as_slice(), "x.csv"),
        &layout,
    )
    .unwrap();
    let rec = Recording::assemble(raw, &layout, "x.csv").unwrap();
    let mut forces = rec.forces(&ForceOptions::default()).unwrap();
    // `compare` wants a calibration report; the offset was given, so fake the flight share.
    forces.exciter.calibration = Some(field_io::Calibration {
        offset_deg: forces.exciter.offset_deg,
        flight_fraction: f64::NAN,
        amplitude_ratio: 1.0,
        residual_rms_n: 0.0,
    });
    let fig = compare(&rec, &forces, &synth);
    println!("noise-free CSV: {fig:?}");
    assert!(fig.fb_rms_pct_of_peak < 1.0, "{fig:?}");
    assert!(fig.max_angle_err_deg < 0.5, "{fig:?}");
}
