//! The synthetic recordings look like the field samples: the same layout (columns, topics,
//! positions, units) as the committed lane-2 layouts, signal levels as the samples' README
//! describes them, reproducible from the seed, and written atomically.

use std::io::Cursor;

use compactor_core::Scenario;
use field_io::layout::Part;
use field_io::synth::{
    csv_layout_toml, layout_path_for, mcap_layout_toml, synthesize, write_csv, write_csv_to,
    write_mcap_to, SensorModel, SynthRecording, Truth,
};
use field_io::Layout;

use crate::common::repo_root;

fn short(model: &SensorModel) -> SynthRecording {
    let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()]).unwrap();
    let model = SensorModel {
        settle_s: 0.5,
        ..model.clone()
    };
    synthesize(&s.params, 0.5, &model, ()).unwrap()
}

#[test]
fn layouts_match_the_committed_lane2_layouts() {
    let rec = short(&SensorModel::daq());
    for (text, committed) in [
        (csv_layout_toml(&rec, "s.csv"), "lane2_pass1.toml"),
        (mcap_layout_toml(&rec, "s.mcap"), "lane2_pass2.toml"),
    ] {
        let ours = Layout::from_toml_str(&text, "synth.toml").unwrap();
        let real = Layout::from_file(repo_root().join("layouts").join(committed)).unwrap();
        assert_eq!(ours.source, real.source);
        assert_eq!(ours.csv, real.csv, "{committed}");
        assert_eq!(ours.machine, real.machine, "{committed}");
        assert_eq!(ours.accelerometers, real.accelerometers, "{committed}");
        assert_eq!(ours.proximity, real.proximity, "{committed}");
        assert_eq!(ours.load_cell, real.load_cell, "{committed}");
        assert_eq!(ours.added_mass_kg, 250.0);
    }
}

#[test]
fn signals_have_the_levels_the_samples_readme_describes() {
    let rec = short(&SensorModel::daq());
    let n = rec.time_s.len();
    assert_eq!(n, 1600);
    assert_eq!(rec.accelerometers.len(), 5);
    for a in &rec.accelerometers {
        assert!(
            a.offset_g.iter().all(|o| o.abs() <= 0.030),
            "{:?}",
            a.offset_g
        );
        assert!(a.sensitivity.iter().all(|s| s.abs() <= 0.01));
        let mean = |axis: usize| (0..n).map(|i| a.g(axis, i)).sum::<f64>() / n as f64;
        // Z about +1 g (gravity included, z up); X and Y about 0.
        // Over a window that is not a whole number of periods the plate's mean acceleration is
        // not 0 (Δv / T): compare with the truth's mean.
        let tilt = match a.part {
            Part::Plate => 0.3 * a.placement.x_m + 0.05 * a.placement.y_m,
            Part::Frame => 0.0,
        };
        let Truth::Vertical(states) = &rec.truth else {
            panic!("a vertical recording")
        };
        let a_mean = states
            .iter()
            .map(|r| match a.part {
                Part::Plate => r.a1_m_s2,
                Part::Frame => r.a2_m_s2,
            })
            .sum::<f64>()
            / n as f64;
        let z_true = (9.81 - a_mean * (1.0 + tilt)) / 9.80665;
        assert!(
            (mean(2) - z_true).abs() < 0.045,
            "{} Z mean {} vs {z_true}",
            a.placement.name,
            mean(2)
        );
        assert!(mean(0).abs() < 0.3 && mean(1).abs() < 0.05);
        let y_rms = ((0..n).map(|i| a.g(1, i).powi(2)).sum::<f64>() / n as f64).sqrt();
        match a.part {
            // Y is noise (0.15 g) plus offset and a little cross-axis coupling from X.
            Part::Plate => assert!((0.1..0.3).contains(&y_rms), "{y_rms}"),
            Part::Frame => assert!((0.1..0.2).contains(&y_rms), "{y_rms}"),
        }
        if a.part == Part::Plate {
            // The unbalance shakes the plate forward and back: m_e e θ² / (m_b + m_e) = 21 g.
            let x_max = (0..n).map(|i| a.g(0, i)).fold(f64::MIN, f64::max);
            assert!((20.0..23.0).contains(&x_max), "{x_max}");
        }
    }
    // Front sensors swing more than the rear ones (pitch).
    let p2p = |k: usize| {
        let a = &rec.accelerometers[k];
        let v: Vec<f64> = (0..n).map(|i| a.g(2, i)).collect();
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(p2p(0) > 1.1 * p2p(2), "front {} rear {}", p2p(0), p2p(2));
    for p in &rec.proximity {
        let lo = p.volts.iter().cloned().fold(f64::MAX, f64::min);
        let hi = p.volts.iter().cloned().fold(f64::MIN, f64::max);
        assert!(
            (0.25..0.7).contains(&lo) && (20.8..23.2).contains(&hi),
            "{lo} {hi}"
        );
        // About 1/12 of the turn is the pulse (30 deg of 360).
        let high = p.volts.iter().filter(|&&v| v > 11.0).count() as f64 / n as f64;
        assert!((0.03..0.06).contains(&high), "{high}");
    }
    // The load cell's mean is the hold-down m_a g (+ 30 N tare); it swings with the frame.
    let lc = rec.load_cell.as_ref().unwrap();
    let mean = lc.force_n.iter().sum::<f64>() / lc.force_n.len() as f64;
    assert!((mean - 250.0 * 9.81 - 30.0).abs() < 100.0, "{mean}");
    let max = lc.force_n.iter().cloned().fold(f64::MIN, f64::max);
    assert!(max > mean + 500.0, "{max}");
    // Truth: a double jump has flight phases.
    let truth = rec.truth_series();
    assert!(truth.values("F_b").unwrap().contains(&0.0));
    assert!((rec.t0_sim_s - 0.5).abs() < 1e-12);
}

#[test]
fn the_seed_makes_it_reproducible() {
    let a = short(&SensorModel::daq());
    let b = short(&SensorModel::daq());
    let c = short(&SensorModel {
        seed: 7,
        ..SensorModel::daq()
    });
    let bytes = |r: &SynthRecording| {
        let mut v = Vec::new();
        write_csv_to(r, &mut v).unwrap();
        v
    };
    assert_eq!(bytes(&a), bytes(&b));
    assert_ne!(bytes(&a), bytes(&c));
    let m1 = write_mcap_to(&a, Cursor::new(Vec::new()))
        .unwrap()
        .into_inner();
    let m2 = write_mcap_to(&b, Cursor::new(Vec::new()))
        .unwrap()
        .into_inner();
    assert_eq!(m1, m2);
}

#[test]
fn the_csv_looks_like_the_daq_export() {
    let rec = short(&SensorModel::daq());
    let mut v = Vec::new();
    write_csv_to(&rec, &mut v).unwrap();
    let text = String::from_utf8(v).unwrap();
    let mut lines = text.split("\r\n");
    assert_eq!(
        lines.next().unwrap(),
        "Zeit;BP_VL_X;BP_VL_Y;BP_VL_Z;BP_VR_X;BP_VR_Y;BP_VR_Z;BP_HL_X;BP_HL_Y;BP_HL_Z;BP_HR_X;BP_HR_Y;BP_HR_Z;Rahmen_X;Rahmen_Y;Rahmen_Z;Ini_1;Ini_2;Ini_3;Ini_4;Kraftmessdose"
    );
    assert_eq!(
        lines.next().unwrap(),
        "s;g;g;g;g;g;g;g;g;g;g;g;g;g;g;g;V;V;V;V;kN"
    );
    let row: Vec<&str> = lines.nth(1).unwrap().split(';').collect();
    assert_eq!(row[0], "0,0003125");
    assert_eq!(row.len(), 21);
    // Accelerations are multiples of 49 mg with three decimals, the load cell in kN.
    let g: f64 = row[3].replace(',', ".").parse().unwrap();
    assert!(((g / 0.049) - (g / 0.049).round()).abs() < 1e-9, "{g}");
    assert_eq!(row[3].split(',').nth(1).unwrap().len(), 3);
    assert_eq!(row[20].split(',').nth(1).unwrap().len(), 4);
    assert!(!text.contains('.'));
}

#[test]
fn mcap_is_a_ros2_log_with_zstd_chunks_a_summary_and_late_imu_log_times() {
    let rec = short(&SensorModel::ros2_logger());
    let bytes = write_mcap_to(&rec, Cursor::new(Vec::new()))
        .unwrap()
        .into_inner();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let stats = summary.stats.as_ref().unwrap();
    // 5 IMUs and the proximity at 3200 Hz, the load cell at 1000 Hz, for 0.5 s.
    assert_eq!(stats.message_count, 6 * 1600 + 500);
    // About 1 MiB chunks, each with its message indexes (zstd shrinks them about 7 times).
    assert!(summary.chunk_indexes.len() >= 3);
    assert!(summary.chunk_indexes.iter().all(|c| c.compression == "zstd"
        && c.uncompressed_size > 900_000
        && c.message_index_offsets.len() == 7
        || c.message_end_time == summary.stats.as_ref().unwrap().message_end_time));
    let mut delays = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/compactor/plate/front_left/imu" {
            let imu = field_io::cdr::Imu::decode(&m.data).unwrap();
            assert_eq!(imu.frame_id, "plate_front_left_imu");
            assert!((imu.linear_acceleration_covariance[4] - 2.16).abs() < 0.01);
            delays.push(m.log_time as i64 - imu.stamp_ns());
        }
    }
    assert_eq!(delays.len(), 1600);
    assert!(delays.iter().all(|d| (300_000..=1_100_000).contains(d)));
    let meta = &summary.metadata_indexes;
    assert_eq!(meta.len(), 1);
    assert_eq!(meta[0].name, "recording");
}

#[test]
fn writers_refuse_what_they_cannot_write_and_leave_nothing_behind() {
    let rec = short(&SensorModel::ros2_logger());
    let e = write_csv_to(&rec, Vec::new()).unwrap_err().to_string();
    assert!(
        e.contains("`load_cell.rate_hz` = 1000: expected the sample rate of the other channels"),
        "{e}"
    );
    let e = layout_path_for("x.toml".as_ref()).unwrap_err().to_string();
    assert!(e.contains("a recording path not ending in .toml"), "{e}");
    let scratch = tempfile::Builder::new()
        .prefix("field-io-synth-")
        .tempdir()
        .unwrap();
    let dir = scratch.path();
    let e = write_csv(&rec, dir.join("x.csv")).unwrap_err().to_string();
    assert!(e.contains("load_cell.rate_hz"), "{e}");
    let missing = dir.join("no/such/dir/x.csv");
    let daq = short(&SensorModel::daq());
    let e = write_csv(&daq, &missing).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}: cannot write:", missing.display())),
        "{e}"
    );
    assert_eq!(
        std::fs::read_dir(dir).unwrap().count(),
        0,
        "nothing left behind"
    );
    drop(scratch);
    let e = synthesize(
        &Scenario::bundled("frame1").unwrap().params,
        0.0,
        &SensorModel::daq(),
        (),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("`seconds` = 0: expected a duration of at least two samples"),
        "{e}"
    );
}
