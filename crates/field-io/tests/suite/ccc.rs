//! Compaction values from recordings: a synthetic recording (the simulator through the DAQ's
//! sensor model, written and read back) gives the model's own values of the same operating
//! point within the sensor model's error; the lane-2 samples, window by window, where
//! `../shared/field-samples` exists.

use compactor_core::ccc::{classify_with_values, CccOptions, CccValues, Invalid, SteadyOptions};
use compactor_core::modes::{ClassifyOptions, Mode};
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;
use field_io::csv::CsvReader;
use field_io::synth::{synthesize, write_csv_to, SensorModel};
use field_io::{
    ccc_timeline, ccc_window, mode_timeline, open, ForceOptions, Layout, Reader, Recording,
    TimelineOptions,
};

use crate::common::{csv_layout, repo_root};

fn model_values(name: &str, overrides: &[&str]) -> (Mode, CccValues) {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let p = Scenario::bundled_with_overrides(name, &o).unwrap().params;
    let (c, v) = classify_with_values(
        &p,
        Tolerances::default(),
        &ClassifyOptions::default(),
        &SteadyOptions::default(),
        &CccOptions::default(),
    )
    .unwrap();
    (c.mode, v.unwrap())
}

/// `seconds` of a synthetic DAQ recording of `name` with `overrides`, settled for 3 s, read back.
fn synthetic(name: &str, overrides: &[&str], seconds: f64) -> Recording {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let p = Scenario::bundled_with_overrides(name, &o).unwrap().params;
    let model = SensorModel {
        settle_s: 3.0,
        ..SensorModel::daq()
    };
    let syn = synthesize(&p, seconds, &model, ()).unwrap();
    let mut bytes = Vec::new();
    write_csv_to(&syn, &mut bytes).unwrap();
    let layout = csv_layout(&syn, "syn.csv", "syn.toml");
    let raw = CsvReader::new(bytes.as_slice(), "syn.csv")
        .read(&layout)
        .unwrap();
    Recording::assemble(raw, &layout, "syn.csv").unwrap()
}

fn rel(got: f64, want: f64) -> f64 {
    ((got - want) / want).abs()
}

/// Frame 3 at 35 Hz under 1000 kg (periodic loss of contact, where every value is meaningful)
/// and frame 1 at 51 Hz under 250 kg (double jump): the values of the recording's windows, the
/// first and the last included, are the model's within the sensors' errors (noise 0.15 g,
/// sensitivities ±1 %, offsets, 49 mg steps, a 12° ring offset calibrated from the data): the
/// ratios CMV and RMV to 1 % (a sensor's sensitivity cancels in them), `k_B` and Omega to 3 % (a
/// force times or over a displacement, each up to 1 % off).
#[test]
fn a_synthetic_recording_gives_the_models_values() {
    for (name, overrides, mode) in [
        ("frame3", &["m_a=1000"][..], Mode::PeriodicLossOfContact),
        ("frame1", &["m_a=250"][..], Mode::DoubleJump),
    ] {
        let (model_mode, want) = model_values(name, overrides);
        assert_eq!(model_mode, mode, "{name}");
        let rec = synthetic(name, overrides, 2.1);
        let forces = rec.forces(&ForceOptions::default()).unwrap();
        let timeline = mode_timeline(&forces, &TimelineOptions::default());
        let windows = ccc_timeline(&rec, &forces, &timeline, &CccOptions::default()).unwrap();
        assert_eq!(windows.len(), 4, "{name}");
        println!(
            "{name}: model CMV {:.3}, RMV {:.3}, k_B {:.4e} N/m, Omega {:.3} J",
            want.cmv.value, want.rmv.value, want.k_b_n_per_m.value, want.omega_j.value
        );
        for w in &windows {
            let v = &w.values;
            println!(
                "  {:.1}..{:.1} s {:?}: CMV {:.3}, RMV {:.3}, k_B {:.4e} N/m, Omega {:.3} J",
                w.t_start_s,
                w.t_end_s,
                w.mode,
                v.cmv.value,
                v.rmv.value,
                v.k_b_n_per_m.value,
                v.omega_j.value
            );
            assert_eq!(w.mode, mode, "{name} at {} s", w.t_start_s);
            assert_eq!(w.clipped_samples, 0);
            for (q, got, want, tol) in [
                ("CMV", v.cmv, want.cmv, 0.01),
                ("RMV", v.rmv, want.rmv, 0.01),
                ("k_B", v.k_b_n_per_m, want.k_b_n_per_m, 0.03),
                ("Omega", v.omega_j, want.omega_j, 0.03),
            ] {
                assert_eq!(got.invalid, want.invalid, "{name} {q}");
                if !want.is_meaningful() {
                    // k_B of a double jump is the small in-phase part of a force 90° ahead of
                    // the displacement: not a stiffness, and not comparable to 3 %.
                    continue;
                }
                // A value at the model's floor (RMV without a jump) meets the noise's: 0.15 g
                // per sensor puts about 0.03 m/s² into a 0.5 s window's f/2 component, 0.1 to 0.3
                // on RMV's scale against a fundamental of 80 m/s².
                let ok = if want.value.abs() < 1.0 {
                    (got.value - want.value).abs() < 0.5
                } else {
                    rel(got.value, want.value) < tol
                };
                assert!(
                    ok,
                    "{name} {q}: {} vs the model's {}",
                    got.value, want.value
                );
            }
            assert!(rel(v.freq_hz, want.freq_hz) < 1e-3);
        }
    }
}

/// A window given: its mode is found as the timeline's are, and a window too short or at a
/// changing frequency says so.
#[test]
fn a_window_given_is_classified_and_checked() {
    let rec = synthetic("frame3", &["m_a=1000"], 1.0);
    let forces = rec.forces(&ForceOptions::default()).unwrap();
    let w = ccc_window(&rec, &forces, (0.2, 0.7), &CccOptions::default()).unwrap();
    assert_eq!(w.mode, Mode::PeriodicLossOfContact);
    assert!(w.values.cmv.is_meaningful(), "{:?}", w.values.cmv);
    assert_eq!(
        w.values.periods, 16,
        "0.5 s at 35 Hz: 17.5 periods, 16 used"
    );
    let short = ccc_window(&rec, &forces, (0.2, 0.4), &CccOptions::default()).unwrap();
    assert_eq!(
        short.values.k_b_n_per_m.invalid,
        Some(Invalid::TooFewPeriods {
            periods: 6,
            needed: 8
        })
    );
    let e = ccc_window(&rec, &forces, (5.0, 6.0), &CccOptions::default()).unwrap_err();
    assert!(e.to_string().contains("window 5..6 s"), "{e}");
}

/// The lane-2 samples window by window (the note of issue 27 reports these): pass 1 at 51 Hz
/// jumps (a large RMV, CMV not meaningful), at 35 Hz it loses contact once a period (every value
/// meaningful after the set-point change has settled); pass 2 at 54 Hz.
#[test]
#[ignore = "needs ../shared/field-samples (.ci/run runs it with --ignored)"]
fn lane2_samples_window_by_window() {
    let dir = crate::samples::samples();
    for (file, layout) in [
        ("lane2_pass1.csv", "lane2_pass1.toml"),
        ("lane2_pass2.mcap", "lane2_pass2.toml"),
    ] {
        let layout = Layout::from_file(repo_root().join("layouts").join(layout)).unwrap();
        let rec = open(dir.join(file), &layout).unwrap();
        let forces = rec.forces(&ForceOptions::default()).unwrap();
        let timeline = mode_timeline(&forces, &TimelineOptions::default());
        let windows = ccc_timeline(&rec, &forces, &timeline, &CccOptions::default()).unwrap();
        println!("{file}:");
        for w in &windows {
            let v = &w.values;
            let show = |x: &compactor_core::ccc::Value, scale: f64| {
                let flag = x
                    .invalid
                    .map(|i| format!(" ({})", i.name()))
                    .unwrap_or_default();
                format!("{:.2}{flag}", x.value / scale)
            };
            println!(
                "  {:5.2}..{:5.2} s {:6.2} Hz {:26} CMV {}, RMV {}, k_B {} MN/m, Omega {} J",
                w.t_start_s,
                w.t_end_s,
                w.freq_hz,
                w.mode.label(),
                show(&v.cmv, 1.0),
                show(&v.rmv, 1.0),
                show(&v.k_b_n_per_m, 1e6),
                show(&v.omega_j, 1.0)
            );
            match w.mode {
                Mode::DoubleJump => assert!(v.rmv.value > 50.0, "{file} at {} s", w.t_start_s),
                Mode::PeriodicLossOfContact => {
                    assert!(v.rmv.value < 20.0, "{file} at {} s", w.t_start_s)
                }
                _ => {}
            }
        }
    }
}
