//! Field work on the rocking model: `synth --model rocking` makes a recording whose sensors see
//! the model's pitch, and `compare --model rocking` puts the measured pitch and the front and
//! rear rows' vertical motion beside the model's; the vertical model's comparison is unchanged.

use std::path::Path;

use crate::common::{compactor, text};

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// `synth --scenario SCENARIO --m-a M_A --model rocking --seconds 3 --out REC`: what it said.
fn synth_rocking(scenario: &str, m_a: &str, rec: &Path) -> String {
    let o = compactor(&[
        "synth",
        "--scenario",
        scenario,
        "--m-a",
        m_a,
        "--model",
        "rocking",
        "--seconds",
        "3",
        "--out",
        rec.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    t
}

/// `compare REC --layout L --window 2.0..2.3 --scenario frame1 --out OUT EXTRA...`, its JSON.
fn compared(rec: &Path, out: &Path, extra: &[&str]) -> serde_json::Value {
    let layout = rec.with_extension("toml");
    let mut args = vec![
        "compare",
        rec.to_str().unwrap(),
        "--layout",
        layout.to_str().unwrap(),
        "--window",
        "2.0..2.3",
        "--scenario",
        "frame1",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = compactor(&args);
    assert!(o.status.success(), "{args:?}: {}", text(&o));
    json(&out.join("compare.json"))
}

#[test]
fn compare_on_the_rocking_model_puts_the_pitch_and_the_rows_beside_the_models() {
    let scratch = crate::common::tmp_dir_in("rockcmp", "");
    let rec = scratch.join("rock.csv");
    let t = synth_rocking("frame1", "250", &rec);
    assert!(t.contains("rocking geometry assumed"), "{t}");

    // The model that made the recording: pitch and rows agree to the sensors' floor (the
    // pitch's reconstruction error is about 1 % of its RMS, field-io's rocking tests; the ring
    // calibration's angle error of up to 2 degrees adds up to 3.5 %).
    let out = scratch.join("same");
    let j = compared(&rec, &out, &["--model", "rocking"]);
    let p = &j["rocking"]["pitch"];
    for (signal, limit) in [("pitch", 0.08), ("front", 0.08), ("rear", 0.08)] {
        let e = p[signal]["rms_error_rel"].as_f64().unwrap();
        let r = p[signal]["correlation"].as_f64().unwrap();
        assert!(e < limit && r > 0.99, "{signal}: {e} {r} in {p}");
    }
    assert!(p["pitch"]["field_rms"].as_f64().unwrap() > 100.0, "{p}");
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    assert!(
        csv.lines().next().unwrap().ends_with(
            "F_b_delta_N,pitch_acc_field_rad_s2,pitch_acc_sim_rad_s2,front_acc_field_m_s2,\
             front_acc_sim_m_s2,rear_acc_field_m_s2,rear_acc_sim_m_s2"
        ),
        "{}",
        csv.lines().next().unwrap()
    );

    // A model whose exciter sits on the mass centre has no pitch: the comparison says so.
    let out = scratch.join("centred");
    let j = compared(
        &rec,
        &out,
        &[
            "--model",
            "rocking",
            "--set",
            "rocking.exciter_ahead_m=0",
            "--set",
            "rocking.exciter_above_m=0",
        ],
    );
    let e = j["rocking"]["pitch"]["pitch"]["rms_error_rel"]
        .as_f64()
        .unwrap();
    assert!(e > 0.9, "{e}");

    // The vertical model's comparison has no pitch, and its CSV its nine columns.
    let out = scratch.join("vertical");
    let j = compared(&rec, &out, &[]);
    assert!(j.get("rocking").is_none(), "{j}");
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",F_b_delta_N"));
}

#[test]
fn fit_on_the_rocking_model_finds_the_lever_arms_from_the_pitch() {
    let scratch = crate::common::tmp_dir_in("rockfit", "");
    let rec = scratch.join("rock.csv");
    synth_rocking("frame3", "1000", &rec);
    let layout = rec.with_extension("toml");
    let out = scratch.join("fit");
    let args = [
        "fit",
        rec.to_str().unwrap(),
        "--layout",
        layout.to_str().unwrap(),
        "--window",
        "2.0..2.3",
        "--scenario",
        "frame3",
        "--model",
        "rocking",
        "--params",
        "x_e,h_e,phase",
        "--starts",
        "2",
        "--set",
        "rocking.exciter_ahead_m=0.05",
        "--set",
        "rocking.exciter_above_m=-0.02",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = compactor(&args);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let j = json(&out.join("fit.json"));
    // The recording was made with MODEL.md's x_e = 0.01 m and h_e = 0.02 m. The tolerance is
    // four of the fit's standard errors (from its residual: the sensors' noise). The angle offset
    // is fitted too: the ring calibration leaves about half a degree, and without it the lever
    // arms, strongly correlated (-0.96), come back 4 and 6 mm off.
    for (k, want) in [(0, 0.01), (1, 0.02)] {
        let e = &j["result"]["estimates"][k];
        let (v, se) = (
            e["value"].as_f64().unwrap(),
            e["std_error"].as_f64().unwrap(),
        );
        println!("{}: {v:.5} ± {se:.5} m (true {want})", e["name"]);
        assert!((v - want).abs() < 4.0 * se, "{e} in {t}");
    }
    let fitted = std::fs::read_to_string(out.join("fitted.toml")).unwrap();
    assert!(fitted.starts_with("model = \"rocking\"\n"), "{fitted}");
    assert!(
        fitted.contains("\n[rocking]\nexciter_ahead_m = "),
        "{fitted}"
    );
    // It reads back as a scenario of the rocking model.
    let o = compactor(&[
        "scenarios",
        "--scenario",
        out.join("fitted.toml").to_str().unwrap(),
    ]);
    assert!(
        o.status.success() && text(&o).contains("model: rocking"),
        "{}",
        text(&o)
    );
    assert!(
        j["rocking"]["pitch"]["pitch"]["rms_error_rel"]
            .as_f64()
            .unwrap()
            < 0.08
    );
    assert!(t.contains("pitch acceleration: RMS model"), "{t}");

    // On the vertical model a lever arm is refused, naming the flag.
    let mut vertical: Vec<&str> = args.to_vec();
    vertical.retain(|a| *a != "--model" && *a != "rocking");
    let o = compactor(&vertical);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("--params x_e: a lever arm of the rocking model"),
        "{}",
        text(&o)
    );
}
