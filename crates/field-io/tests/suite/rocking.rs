//! Recordings of the rocking model (`synthesize_scenario` on `model = "rocking"`), written by
//! field-io's CSV and MCAP writers and read back by its readers: the pitch acceleration the
//! reader reconstructs from the four plate sensors is the model's, to within what the sensor
//! model's stated errors allow, and it is zero to that floor when nothing excites pitch.
//!
//! The bounds are derived, not tuned. The reader's pitch is the slope `b = Σ_k w_k f_k` of the
//! least-squares plane through the plate sensors (`w_k` the plane fit's weights), so a sensor
//! error `e_k` shows as `Σ_k w_k e_k`:
//! - quantisation: `|e_k| ≤ LSB / 2` at every sample;
//! - bias removal (each sensor's mean set to g): the true mean of its dynamic acceleration over
//!   the window, `|mean z''_k|`, plus the mean of its other errors;
//! - white noise `σ` per sensor: RMS `σ √(Σ w_k²)`;
//! - sensitivity (±s) and cross-axis coupling (±c of the other axes): at most
//!   `Σ |w_k| (s rms(z''_k) + c rms(x''_k))`.

use compactor_core::scenario::rocking::ModelKind;
use compactor_core::Scenario;
use field_io::forces::PlaneFit;
use field_io::synth::{synthesize_scenario, write_csv, write_mcap, SensorModel, SynthRecording};
use field_io::{open, ForceOptions, Layout, Recording};

const G0: f64 = 9.80665;

fn rocking_recording(model: &SensorModel, seconds: f64, centred: bool) -> SynthRecording {
    let mut set = vec!["m_a=250".to_string()];
    if centred {
        set.push("rocking.exciter_ahead_m=0".into());
        set.push("rocking.exciter_above_m=0".into());
    }
    let mut s = Scenario::bundled_with_overrides("frame1", &set).unwrap();
    s.model = ModelKind::Rocking;
    synthesize_scenario(&s, seconds, model, ()).unwrap()
}

/// Writes `synth` with field-io's writer for `ext` and reads it back with its reader.
fn written_and_read(synth: &SynthRecording, ext: &str) -> Recording {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("rock.{ext}"));
    let w = match ext {
        "csv" => write_csv(synth, &path).unwrap(),
        _ => write_mcap(synth, &path).unwrap(),
    };
    let layout = Layout::from_file(&w.layout).unwrap();
    open(&w.recording, &layout).unwrap()
}

/// Measured and true pitch acceleration (front up, rad/s²) on the samples one turn in from the
/// ends, paired by time.
fn pitch_pairs(rec: &Recording, synth: &SynthRecording) -> Vec<(f64, f64)> {
    let forces = rec.forces(&ForceOptions::default()).unwrap();
    let rate = synth.sample_rate_hz();
    // The reader's first sample is synth sample `shift` (MCAP: time 0 is the earliest message).
    let shift = match rec.start_unix_s {
        Some(u) => ((u + rec.series.time_s()[0] - synth.model.start_unix_ns as f64 * 1e-9) * rate)
            .round() as i64,
        None => (rec.series.time_s()[0] * rate).round() as i64,
    };
    let pitch = forces.series.values("pitch_acc").unwrap();
    let edge = (rate / synth.params.exciter.freq_hz).ceil() as i64;
    let n = synth.truth.len() as i64;
    (0..pitch.len() as i64)
        .filter(|i| i + shift >= edge && i + shift < n - edge && pitch[*i as usize].is_finite())
        .map(|i| {
            let j = (i + shift) as usize;
            (pitch[i as usize], synth.truth.pitch_acc_front_up_rad_s2(j))
        })
        .collect()
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (s / n.max(1) as f64).sqrt()
}

/// The sensor model's floor for the pitch (see the module docs), rad/s²: `(max, rms)`, the
/// first bounding every sample's error from quantisation and bias removal, the second adding
/// noise, sensitivity and cross-axis coupling to it as an RMS.
fn pitch_floor(synth: &SynthRecording) -> (f64, f64) {
    let m = &synth.model;
    let points: Vec<(f64, f64)> = m.plate_sensors.iter().map(|p| (p.x_m, p.y_m)).collect();
    let w: Vec<f64> = PlaneFit::new(&points)
        .unwrap()
        .weights
        .iter()
        .map(|w| w[1])
        .collect();
    let truth = synth.truth_series();
    let z1 = truth.values("z1_acc").unwrap();
    let pitch = truth.values("pitch_acc").unwrap();
    let x_acc: Vec<f64> = truth
        .values("F_ex_x")
        .unwrap()
        .iter()
        .map(|f| f / synth.params.machine.lower_mass_kg())
        .collect();
    let lsb = m.accel.lsb_g * G0;
    let (mut hard, mut systematic, mut w2) = (0.0, 0.0, 0.0);
    for (k, p) in m.plate_sensors.iter().enumerate() {
        // The sensor's downward acceleration: the axis's, and the pitch (front up) at its x.
        let a_k: Vec<f64> = z1.iter().zip(pitch).map(|(a, q)| a - p.x_m * q).collect();
        let mean = a_k.iter().sum::<f64>() / a_k.len() as f64;
        // Offsets are constant: the bias removal takes them out with the mean.
        hard += w[k].abs() * (lsb + mean.abs());
        systematic += w[k].abs()
            * (m.accel.sensitivity_max * rms(a_k.iter().copied())
                + m.accel.cross_axis_max * rms(x_acc.iter().copied()));
        w2 += w[k] * w[k];
    }
    let noise = m.accel.noise_g_rms * G0 * w2.sqrt();
    // 1.1: the sample RMS of a few thousand normal draws stays within 10 % of sigma.
    (hard, hard + systematic + 1.1 * noise)
}

fn check_pitch(label: &str, synth: &SynthRecording, ext: &str) {
    let rec = written_and_read(synth, ext);
    let pairs = pitch_pairs(&rec, synth);
    assert!(
        pairs.len() > synth.time_s.len() / 2,
        "{label}: {}",
        pairs.len()
    );
    let (max_floor, rms_floor) = pitch_floor(synth);
    let err = rms(pairs.iter().map(|(m, t)| m - t));
    let truth = rms(pairs.iter().map(|p| p.1));
    println!(
        "{label}: pitch RMS {truth:.2} rad/s^2, reconstruction error RMS {err:.3} (floor {rms_floor:.3}, max floor {max_floor:.3})"
    );
    assert!(err <= rms_floor, "{label}: error {err} above {rms_floor}");
    // The model's pitch stands well above the floor, or the check would show nothing.
    assert!(
        truth > 5.0 * rms_floor,
        "{label}: pitch {truth} vs {rms_floor}"
    );
}

#[test]
fn the_pitch_read_back_from_a_rocking_csv_recording_is_the_models() {
    let synth = rocking_recording(&SensorModel::daq(), 1.0, false);
    check_pitch("rocking CSV", &synth, "csv");
}

#[test]
fn the_pitch_read_back_from_a_rocking_mcap_recording_is_the_models() {
    let synth = rocking_recording(&SensorModel::ros2_logger(), 1.0, false);
    check_pitch("rocking MCAP", &synth, "mcap");
}

#[test]
fn with_error_free_sensors_the_pitch_is_the_models_to_the_quantisation() {
    let synth = rocking_recording(&SensorModel::daq().without_errors(), 0.5, false);
    let pairs = pitch_pairs(&written_and_read(&synth, "csv"), &synth);
    let (max_floor, _) = pitch_floor(&synth);
    let worst = pairs.iter().map(|(m, t)| (m - t).abs()).fold(0.0, f64::max);
    println!("error-free sensors: worst pitch error {worst:.3} rad/s^2 (bound {max_floor:.3})");
    assert!(worst <= max_floor, "{worst} above {max_floor}");
}

#[test]
fn with_the_exciter_on_the_mass_centre_the_pitch_is_zero_to_the_floor() {
    for (label, model) in [
        ("default sensors", SensorModel::daq()),
        ("error-free sensors", SensorModel::daq().without_errors()),
    ] {
        let synth = rocking_recording(&model, 0.5, true);
        let pairs = pitch_pairs(&written_and_read(&synth, "csv"), &synth);
        assert!(
            pairs.iter().all(|p| p.1 == 0.0),
            "{label}: the model's pitch"
        );
        let (max_floor, rms_floor) = pitch_floor(&synth);
        let worst = pairs.iter().map(|p| p.0.abs()).fold(0.0, f64::max);
        let spread = rms(pairs.iter().map(|p| p.0));
        println!("{label}, centred: pitch RMS {spread:.3}, worst {worst:.3} rad/s^2 (floors {rms_floor:.3}, {max_floor:.3})");
        assert!(spread <= rms_floor, "{label}: {spread} above {rms_floor}");
        if model.accel.noise_g_rms == 0.0 {
            assert!(worst <= max_floor, "{label}: {worst} above {max_floor}");
        }
    }
}
