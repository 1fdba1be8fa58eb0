//! `compactor simulate` and `compactor field ...` as a user runs them: the files they write, their
//! headers, their error messages; the field commands on a synthetic recording with a known
//! answer, and on the lane-2 sample where `../shared/field-samples` exists.

use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::common::{compactor, map_cmd, names, s, stderr, stdout};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("cmd", tag)
}

/// Column `name` of a CSV text as numbers (empty cells skipped).
fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    lines
        .filter_map(|l| l.split(',').nth(i).and_then(|v| v.parse().ok()))
        .collect()
}

// -------------------------------------------------------------------------------- simulate

/// `simulate --model rocking` with the exciter on the plate's mass centre (`x_e = h_e = 0`) is
/// the vertical model: the same rows, the pitch exactly zero, the heave of plate and frame equal
/// to the vertical run's to 1e-10 of each amplitude, the velocities and the exciter force to
/// 1e-9 and the soil force to 1e-8 of theirs (the command locates events to 1e-12 s and the
/// runs' steps differ in their last bits, so an event, and the row written at it, moves by up to
/// that tolerance; after a touchdown the soil force rises at up to 3e8 N/s); each edge carries
/// half the force, and every vertical event is a front and a rear row of events.csv.
#[test]
fn simulate_rocking_centred_is_the_vertical_model_through_the_cli() {
    let dir = tmp_dir("rocking-centred");
    let run = |out: &Path, extra: &[&str]| {
        let mut a = vec![
            "simulate",
            "--scenario",
            "frame1",
            "--periods",
            "30",
            "--out",
            s(out),
        ];
        a.extend_from_slice(extra);
        let o = compactor(&a);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        std::fs::read_to_string(out.join("timeseries.csv")).unwrap()
    };
    let vertical = run(&dir.join("v"), &[]);
    let rocking = run(
        &dir.join("r"),
        &[
            "--model",
            "rocking",
            "--set",
            "rocking.exciter_ahead_m=0",
            "--set",
            "rocking.exciter_above_m=0",
        ],
    );
    assert!(rocking.starts_with("t_s,z1_m,pitch1_rad,z2_m,pitch2_rad,"));
    let t = column(&vertical, "t_s");
    let tr = column(&rocking, "t_s");
    assert_eq!(t.len(), tr.len());
    for (a, b) in t.iter().zip(&tr) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    assert!(column(&rocking, "pitch1_rad").iter().all(|p| *p == 0.0));
    assert!(column(&rocking, "pitch2_rad").iter().all(|p| *p == 0.0));
    for (v, r, tol) in [
        ("z1_m", "z1_m", 1e-10),
        ("z2_m", "z2_m", 1e-10),
        ("v1_m_s", "v1_m_s", 1e-9),
        ("v2_m_s", "v2_m_s", 1e-9),
        ("F_ex_N", "F_ex_N", 1e-9),
        ("F_b_N", "F_b_N", 1e-8),
        ("F_b_N", "F_b_front_N", 1e-8),
    ] {
        let (a, b) = (column(&vertical, v), column(&rocking, r));
        let half = if r == "F_b_front_N" { 2.0 } else { 1.0 };
        let (lo, hi) = a
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                (l.min(*x), h.max(*x))
            });
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - half * y).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= tol * (hi - lo),
            "{r}: {worst:e} of amplitude {:e}",
            hi - lo
        );
    }
    let events = |d: &str| std::fs::read_to_string(dir.join(d).join("events.csv")).unwrap();
    let (ev, er) = (events("v"), events("r"));
    assert!(er.starts_with("t_s,edge,kind,from,to,force_before_N,force_after_N,located\n"));
    assert_eq!(2 * (ev.lines().count() - 1), er.lines().count() - 1);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("r/summary.json")).unwrap())
            .unwrap();
    assert_eq!(json["model"], "rocking");
    assert_eq!(json["geometry"][4]["source"], "scenario");
    assert_eq!(json["geometry"][0]["source"], "assumed");
    // The steady state from rest is classified on the rocking model, and the centred plate's is
    // the vertical one's: the same mode and period, the peak force to 1e-8, each edge half.
    let vjson: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("v/summary.json")).unwrap())
            .unwrap();
    let (sv, sr) = (&vjson["steady_state"], &json["steady_state"]);
    assert_eq!((&sr["mode"], &sr["period"]), (&sv["mode"], &sv["period"]));
    let peak = |j: &serde_json::Value| j["peak_force_n"].as_f64().unwrap();
    assert!(
        (peak(sr) - peak(sv)).abs() <= 1e-8 * peak(sv),
        "{sr} vs {sv}"
    );
    for edge in ["front_peak_force_n", "rear_peak_force_n"] {
        let half = sr["edges"][edge].as_f64().unwrap();
        assert!(
            (2.0 * half - peak(sv)).abs() <= 1e-8 * peak(sv),
            "{edge}: {sr}"
        );
    }
    let cmv = |j: &serde_json::Value| j["compaction_values"]["cmv"]["value"].as_f64();
    let (cv, cr) = (cmv(&vjson).unwrap(), cmv(&json).unwrap());
    assert!(
        (cv - cr).abs() <= 1e-6 * cv.abs().max(1.0),
        "CMV {cr} vs {cv}"
    );
}

/// The commands that do not run the rocking model yet refuse it, in words that say so and
/// what to do (`map --boundaries`, which continues vertical orbits, among them); `scenarios
/// --verbose` shows its geometry and where each value came from.
#[test]
fn other_commands_refuse_the_rocking_model_and_scenarios_shows_its_geometry() {
    let dir = tmp_dir("rocking-refused");
    let file = dir.join("rocking.toml");
    let text = format!(
        "model = \"rocking\"\n{}\n[rocking]\nexciter_ahead_m = 0.04\n",
        compactor_core::scenario::bundled_text("frame3").unwrap()
    );
    std::fs::write(&file, text).unwrap();
    let o = map_cmd()
        .scenario(s(&file))
        .freq("34,35")
        .flag("--boundaries")
        .out(s(&dir.join("m")))
        .run();
    assert_ne!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--boundaries: the boundaries are refined on the vertical model only"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("m").exists());
    let o = compactor(&["bifurcation", "--scenario", s(&file), "--freq", "34,35"]);
    assert!(
        stderr(&o).contains("model = \"rocking\": the rocking model runs in simulate, map, synth, compare and fit only"),
        "{}",
        stderr(&o)
    );
    // Chosen by --set, the refusal names the --set, not the scenario file.
    let o = compactor(&[
        "bifurcation",
        "--scenario",
        "frame3",
        "--set",
        "model=rocking",
        "--freq",
        "34,35",
    ]);
    assert_ne!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--set model=rocking: the rocking model runs in"),
        "{}",
        stderr(&o)
    );
    let o = compactor(&["scenarios", "--scenario", s(&file)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("model: rocking"), "{out}");
    assert!(
        out.contains("rocking.exciter_ahead_m") && out.contains("0.04 m  (from the scenario)"),
        "{out}"
    );
    assert!(
        out.contains("(assumed: MODEL.md's default, not in the paper)"),
        "{out}"
    );
}

#[test]
fn simulate_writes_every_file_with_headers_and_a_json_that_parses() {
    let dir = tmp_dir("sim");
    let out = dir.join("f1");
    let o = compactor(&[
        "simulate",
        "--scenario",
        "frame1",
        "--m-a",
        "250",
        "--periods",
        "40",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        names(&out),
        [
            "events.csv",
            "forces.png",
            "forces.svg",
            "summary.json",
            "timeseries.csv"
        ]
    );
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert_eq!(
        ts.lines().next().unwrap(),
        "t_s,z1_m,z2_m,v1_m_s,v2_m_s,gap_m,z_e_m,z_p_m,F_b_N,F_ex_N,F_r_N,angle_rad,phase"
    );
    // 40 periods at T/100, plus the event instants.
    let rows = ts.lines().count() - 1;
    assert!((4001..4400).contains(&rows), "{rows} rows");
    assert!(ts
        .lines()
        .skip(1)
        .all(|l| matches!(l.rsplit(',').next(), Some("L" | "U" | "F"))));
    let t = column(&ts, "t_s");
    assert!(t.windows(2).all(|w| w[0] < w[1]), "time must increase");
    let ev = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert_eq!(
        ev.lines().next().unwrap(),
        "t_s,kind,from,to,force_before_N,force_after_N"
    );
    let kinds: Vec<&str> = ev
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert!(
        kinds.contains(&"lift_off") && kinds.contains(&"touchdown"),
        "{kinds:?}"
    );

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["scenario"]["name"], "frame1");
    assert!(json["scenario"]["source"]
        .as_str()
        .unwrap()
        .contains("Table 1"));
    assert_eq!(json["scenario"]["params"]["load"]["added_mass_kg"], 250.0);
    assert_eq!(json["tolerances"]["rtol"], 1e-8);
    assert_eq!(json["run"]["periods"], 40);
    assert_eq!(json["run"]["timeseries_rows"], rows);
    let by_kind = &json["counts"]["events_by_kind"];
    let sum: u64 = ["force_peak", "force_valley", "lift_off", "touchdown"]
        .iter()
        .map(|k| by_kind[k].as_u64().unwrap())
        .sum();
    assert_eq!(sum, json["counts"]["events"].as_u64().unwrap());
    assert!(json["counts"]["steps"].as_u64().unwrap() > 1000);
    assert!(json["wall_time_s"].as_f64().unwrap() > 0.0);
    let last = json["last_periods"].as_array().unwrap();
    assert_eq!(last.len(), 10);
    assert_eq!(last[9]["index"], 39);
    assert!(last[9]["peak_force_n"].as_f64().unwrap() > 1e4);

    let svg = std::fs::read_to_string(out.join("forces.svg")).unwrap();
    for needle in [
        "force [kN]",
        "t [s]",
        "frame1",
        "51 Hz",
        "m_a = 250 kg",
        "F_b",
        "F_ex",
    ] {
        assert!(svg.contains(needle), "`{needle}` missing from forces.svg");
    }
    let png = std::fs::read(out.join("forces.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let text = stdout(&o);
    for needle in [
        "40 periods",
        "steps",
        "events",
        "peak F_b",
        "contact fraction",
        "wall time",
    ] {
        assert!(text.contains(needle), "`{needle}` missing from\n{text}");
    }
}

#[test]
fn simulate_seconds_and_record_last_shorten_the_series() {
    let dir = tmp_dir("sim-seconds");
    let out = dir.join("o");
    let o = compactor(&[
        "simulate",
        "--scenario",
        "frame2",
        "--seconds",
        "0.5",
        "--record-last",
        "5",
        "--dt",
        "1e-4",
        "--rtol",
        "1e-7",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let t = column(&ts, "t_s");
    let span = t.last().unwrap() - t[0];
    assert!(
        (t.last().unwrap() - 0.5).abs() < 2e-4,
        "ends at {}",
        t.last().unwrap()
    );
    // Five periods of frame2's excitation at 0.1 ms.
    let f: f64 = {
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(json["tolerances"]["rtol"], 1e-7);
        json["scenario"]["params"]["exciter"]["freq_hz"]
            .as_f64()
            .unwrap()
    };
    assert!((span - 5.0 / f).abs() < 2e-4, "recorded {span} s");
}

#[test]
fn simulate_bad_values_name_the_flag() {
    let dir = tmp_dir("sim-bad");
    let out = dir.join("o");
    for (args, needle) in [
        (&["--dt", "0"][..], "--dt 0"),
        (&["--rtol", "5"][..], "--rtol 5"),
        (&["--seconds", "-2"][..], "--seconds -2"),
        (&["--periods", "0"][..], "--periods 0"),
        // Less than one period had a summary of -inf and NaN, exit 0.
        (
            &["--seconds", "0.0001"][..],
            "--seconds 0.0001: shorter than one exciter period",
        ),
    ] {
        let mut all = vec!["simulate", "--scenario", "frame1", "--out", s(&out)];
        all.extend_from_slice(args);
        let o = compactor(&all);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
    // Values that do not parse are usage errors; clap names the flag.
    let o = compactor(&[
        "simulate",
        "--scenario",
        "frame1",
        "--periods",
        "many",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--periods"), "{}", stderr(&o));
    let o = compactor(&[
        "simulate",
        "--scenario",
        "frame1",
        "--periods",
        "3",
        "--seconds",
        "1",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--seconds"), "{}", stderr(&o));
    assert!(!out.exists() || names(&out).is_empty(), "{:?}", names(&out));
}

#[test]
fn simulate_failed_run_leaves_no_file() {
    let dir = tmp_dir("sim-fail");
    let out = dir.join("o");
    let o = compactor(&[
        "simulate",
        "--scenario",
        "frame1",
        "--periods",
        "50",
        "--max-steps",
        "30",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let e = stderr(&o);
    assert!(
        e.contains("step limit of 30") && e.contains("frame1"),
        "{e}"
    );
    assert!(names(&out).is_empty(), "left behind: {:?}", names(&out));
}

// ------------------------------------------------------------------ a synthetic recording

const RATE_HZ: f64 = 3200.0;
const FREQ_HZ: f64 = 50.0;
const SECONDS: f64 = 2.0;
/// Plate vertical and forward specific-force amplitudes, m/s².
const A_UP: f64 = 5.0;
const A_FWD: f64 = 3.0;
const G0: f64 = 9.80665;

/// Exciter angle ψ (deg) at time t: increasing, 0 at t = 0.
fn psi_deg(t: f64) -> f64 {
    360.0 * FREQ_HZ * t
}

/// A DAQ-like CSV (comma, units row, accelerations in g, proximity in V): plate sensors with
/// `g + A_UP sin ψ` up and `A_FWD cos ψ` forward, the frame at rest (1 g), four proximity
/// sensors at 0/90/180/270° that see a 20° wide pulse, and a spare column.
fn synthetic_csv() -> String {
    let mut s = String::from(
        "t,P1_Z,P1_X,P2_Z,P2_X,P3_Z,P3_X,P4_Z,P4_X,F_Z,I1,I2,I3,I4,spare\n\
         s,g,g,g,g,g,g,g,g,g,V,V,V,V,V\n",
    );
    let n = (SECONDS * RATE_HZ) as usize;
    for k in 0..n {
        let t = k as f64 / RATE_HZ;
        let psi = psi_deg(t);
        let up = (G0 + A_UP * psi.to_radians().sin()) / G0;
        let fwd = A_FWD * psi.to_radians().cos() / G0;
        let _ = write!(s, "{t}");
        for _ in 0..4 {
            let _ = write!(s, ",{up:.6},{fwd:.6}");
        }
        let _ = write!(s, ",1.0");
        for a in [0.0, 90.0, 180.0, 270.0] {
            let d = (psi - a + 180.0).rem_euclid(360.0) - 180.0;
            let v = if d.abs() < 10.0 { 20.0 } else { 0.5 };
            let _ = write!(s, ",{v}");
        }
        let _ = writeln!(s, ",0");
    }
    s
}

fn synthetic_layout(extra_column: Option<&str>) -> String {
    let mut l = String::from(
        r#"description = "synthetic: 50 Hz, plate sine, frame at rest"
source = "csv"
[csv]
delimiter = ","
units_row = 2
time_column = "t"
[machine]
scenario = "frame1"
[proximity]
rotation = "increasing"
offset_deg = 0.0
sensors = [
  { name = "I1", angle_deg = 0.0, column = "I1" },
  { name = "I2", angle_deg = 90.0, column = "I2" },
  { name = "I3", angle_deg = 180.0, column = "I3" },
  { name = "I4", angle_deg = 270.0, column = "I4" },
]
"#,
    );
    for (i, (x, y)) in [(0.3, 0.2), (0.3, -0.2), (-0.3, 0.2), (-0.3, -0.2)]
        .iter()
        .enumerate()
    {
        let _ = write!(
            l,
            "[[accelerometer]]\nname = \"P{n}\"\npart = \"plate\"\nx_m = {x}\ny_m = {y}\n\
             vertical = {{ column = \"P{n}_Z\" }}\nlongitudinal = {{ column = \"P{n}_X\" }}\n",
            n = i + 1
        );
    }
    let frame = extra_column.unwrap_or("F_Z");
    let _ = write!(
        l,
        "[[accelerometer]]\nname = \"F\"\npart = \"frame\"\nx_m = 0.0\n\
         vertical = {{ column = \"{frame}\" }}\n"
    );
    l
}

/// Writes the synthetic recording and its layout into `dir`.
fn synthetic(dir: &Path) -> (PathBuf, PathBuf) {
    let rec = dir.join("synth.csv");
    let layout = dir.join("synth.toml");
    std::fs::write(&rec, synthetic_csv()).unwrap();
    std::fs::write(&layout, synthetic_layout(None)).unwrap();
    (rec, layout)
}

#[test]
fn field_inspect_lists_columns_and_gives_the_layouts_verdict() {
    let dir = tmp_dir("inspect");
    let (rec, layout) = synthetic(&dir);

    let o = compactor(&["field", "inspect", s(&rec)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("comma-delimited") && text.contains("15 columns"),
        "{text}"
    );
    assert!(
        text.contains("6400 data rows") && text.contains("units row"),
        "{text}"
    );
    assert!(
        text.contains("P1_Z [g]") && text.contains("I4 [V]"),
        "{text}"
    );

    let o = compactor(&["field", "inspect", s(&rec), "--layout", s(&layout)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    for needle in [
        "duration 1.99969 s",
        "3200 Hz",
        "P1.up",
        "column `P1_Z`",
        "prox.I3",
        "399 pulses", // 4 sensors x 100 turns, less the pulse cut at t = 0
        "Increasing",
        "50 Hz (median)",
        "column `spare`",
        "clipping: none seen",
        "verdict: every signal of the layout found (5 accelerometers, 4 on the plate; 4 proximity sensors; no load cell)",
    ] {
        assert!(text.contains(needle), "`{needle}` missing from\n{text}");
    }

    // A layout naming a column the file lacks: the verdict says so, the columns are listed, and
    // the exit status says "finished with warnings".
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, synthetic_layout(Some("Frame_Z"))).unwrap();
    let o = compactor(&["field", "inspect", s(&rec), "--layout", s(&bad)]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("does not fit") && text.contains("Frame_Z"),
        "{text}"
    );
    assert!(text.contains("F_Z [g]"), "{text}");
}

/// Clipping is judged against the sensor's range in the layout (`range_g`), not only from flat
/// runs in the data: the synthetic plate sensor P1 reaches 1.51 g, so a ±1.5 g sensor has
/// clipped wherever it read 1.4925 g or more (sin ψ >= 0.966: 8.4 % of the samples), and
/// `field inspect` and `field forces` both warn of it.
#[test]
fn field_inspect_and_forces_warn_of_samples_at_the_sensor_range() {
    let dir = tmp_dir("range");
    let (rec, _) = synthetic(&dir);
    let layout = dir.join("range.toml");
    let text = synthetic_layout(None).replacen(
        "vertical = { column = \"P1_Z\" }",
        "vertical = { column = \"P1_Z\" }\nrange_g = 1.5",
        1,
    );
    std::fs::write(&layout, &text).unwrap();
    // The count: samples of P1_Z within 0.5 % of 1.5 g.
    let expected = (0..(SECONDS * RATE_HZ) as usize)
        .filter(|k| {
            let psi = psi_deg(*k as f64 / RATE_HZ).to_radians();
            let up: f64 = format!("{:.6}", (G0 + A_UP * psi.sin()) / G0)
                .parse()
                .unwrap();
            up * G0 >= 0.995 * 1.5 * G0
        })
        .count();
    assert!((400..700).contains(&expected), "{expected}");

    let o = compactor(&["field", "inspect", s(&rec), "--layout", s(&layout)]);
    assert_eq!(o.status.code(), Some(3), "a clipped sensor is a warning");
    let out = stdout(&o);
    let needle = format!("P1.up ({expected} samples at the sensor's ±1.5 g)");
    assert!(
        out.contains(&format!("clipping at the sensor's range: {needle}")),
        "{out}"
    );
    assert!(
        out.contains("gives a range for 1 of 5 accelerometers"),
        "{out}"
    );
    assert!(
        out.contains(&format!("but clipped at the sensor's range: {needle}")),
        "{out}"
    );
    let warn = format!(
        "{expected} samples of `P1.up` (column `P1_Z`) within 0.5 % of the sensor's ±1.5 g range"
    );
    assert!(stderr(&o).contains(&warn), "{}", stderr(&o));

    let out_dir = dir.join("out");
    let o = compactor(&[
        "field",
        "forces",
        s(&rec),
        "--layout",
        s(&layout),
        "--out",
        s(&out_dir),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains(&warn), "{}", stderr(&o));
    assert!(out_dir.join("forces.csv").exists(), "still written");

    // Without range_g the same recording is not flagged: P1 is a clean sine.
    let (_, plain) = synthetic(&dir);
    let o = compactor(&["field", "inspect", s(&rec), "--layout", s(&plain)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("clipping: none seen"));
}

/// `field inspect` without a layout guesses a DAQ export's shape (a title line, semicolons,
/// decimal comma, header and units rows) and reports rate, duration, time gaps and empty cells.
#[test]
fn field_inspect_without_a_layout_reads_the_shape_rates_and_gaps_of_a_csv() {
    let dir = tmp_dir("rawcsv");
    let rec = dir.join("daq.csv");
    let mut text = String::from("Messung 7: Spur 2;;\r\nZeit;BP_Z;Kraft\r\nms;g;kN\r\n");
    for k in 0..2000 {
        if (1000..1010).contains(&k) {
            continue; // 10 rows lost: a 11 ms time gap
        }
        let load = if (500..520).contains(&k) {
            String::new()
        } else {
            "2,5".into()
        };
        text += &format!("{},0;1,{};{load}\r\n", k, k % 10);
    }
    std::fs::write(&rec, text).unwrap();
    let o = compactor(&["field", "inspect", s(&rec)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    for needle in [
        "semicolon-delimited, decimal comma, 3 columns, 1990 data rows, header row line 2, a units row (line 3), data from line 4",
        "time column `Zeit` (ms): duration 1.999 s (t = 0 .. 1.999 s), 1000 Hz, 1 time gaps (longest 11 ms)",
        "Kraft [kN]",
        "20  ",
        "20 ms",
        "BP_Z [g]",
    ] {
        assert!(out.contains(needle), "`{needle}` missing from\n{out}");
    }
}

/// `field forces` writes the compaction values (issue 27): a row per timeline window and one for
/// `--window`, each value with its flag, the picture with the mode strip, and the report's count
/// of meaningful values. Frame 1 under 250 kg jumps: RMV large and meaningful, CMV and k_B not.
#[test]
fn field_forces_writes_the_compaction_values() {
    let dir = crate::common::tmp_dir_in("ccc", "forces");
    let rec = dir.join("rec.csv");
    let layout = crate::common::synth_frame1(&rec, "csv", "1.6");
    let out = dir.join("out");
    let o = compactor(&[
        "field",
        "forces",
        s(&rec),
        "--layout",
        s(&layout),
        "--window",
        "0.5..1.0",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("ccc.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 21, "{header:?}");
    assert!(
        header.contains(&"k_b_n_per_m"),
        "k_B in SI, as map.csv: {header:?}"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(
        rows.len(),
        4,
        "three timeline windows and the window:\n{csv}"
    );
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), header.len(), "{r:?}");
        assert_eq!(r[col("source")], if i < 3 { "timeline" } else { "window" });
        assert_eq!(r[col("mode")], "double_jump", "{r:?}");
        assert_eq!(r[col("cmv_flag")], "mode");
        assert_eq!(r[col("k_b_flag")], "mode");
        assert_eq!(r[col("rmv_flag")], "");
        let rmv: f64 = r[col("rmv")].parse().unwrap();
        assert!(rmv > 50.0, "RMV {rmv}");
        let omega: f64 = r[col("omega_j")].parse().unwrap();
        assert!(omega > 10.0, "Omega {omega}");
    }
    let window = &rows[3];
    assert_eq!(window[col("t_start_s")], "0.5");
    assert_eq!(window[col("periods")], "24");
    let text = stdout(&o);
    assert!(
        text.contains(
            "compaction values: 3 windows, meaningful in CMV 0, RMV 3, k_B 0, Omega 3 \
             (ccc.csv, ccc.png, ccc.svg)"
        ),
        "{text}"
    );
    assert!(
        text.contains("  window t = 0.5 .. 1 s (double jump, 24 periods at 51 Hz): CMV "),
        "{text}"
    );
    assert!(text.contains("(not meaningful in double jump)"), "{text}");
    let svg = std::fs::read_to_string(out.join("ccc.svg")).unwrap();
    for needle in [
        "CMV [-]",
        "RMV [-]",
        "k_B [MN/m]",
        "Omega [J per period]",
        "double jump",
        "not meaningful",
    ] {
        assert!(svg.contains(needle), "`{needle}` missing from ccc.svg");
    }
}

#[test]
fn field_forces_recovers_the_known_exciter_force() {
    let dir = tmp_dir("forces");
    let (rec, layout) = synthetic(&dir);
    let out = dir.join("out");
    let o = compactor(&[
        "field",
        "forces",
        s(&rec),
        "--layout",
        s(&layout),
        "--window",
        "0.5..1.5",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        names(&out),
        [
            "ccc.csv",
            "ccc.png",
            "ccc.svg",
            "forces.csv",
            "forces.png",
            "forces.svg",
            "modes.csv",
            "modes.png",
            "modes.svg"
        ]
    );
    let text = stdout(&o);
    assert!(text.contains("ring offset 0 deg (given"), "{text}");
    assert!(text.contains("0 missing, 0 doubled"), "{text}");
    assert!(text.contains("mode timeline: "), "{text}");
    let modes = std::fs::read_to_string(out.join("modes.csv")).unwrap();
    assert!(
        modes.starts_with("t_start_s,t_end_s,freq_hz,mode,period,touchdowns,peak_force_n\n"),
        "{modes}"
    );

    let csv = std::fs::read_to_string(out.join("forces.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for c in [
        "t_s",
        "freq_Hz",
        "angle_rad",
        "F_ex_N",
        "F_b_N",
        "z1_acc_m_s2",
        "z2_acc_m_s2",
    ] {
        assert!(header.split(',').any(|h| h == c), "no {c} in {header}");
    }
    let t = column(&csv, "t_s");
    assert!(
        t[0] >= 0.5 && *t.last().unwrap() <= 1.5 && t.len() > 3000,
        "{}",
        t.len()
    );
    let freq = column(&csv, "freq_Hz");
    assert!(
        freq.iter().all(|f| (f - FREQ_HZ).abs() < 0.05),
        "frequency off"
    );
    // F_ex = m_e e (2 pi f)^2 sin psi with frame1's m_e e = 0.64 kg m.
    let amp = 0.64 * (TAU * FREQ_HZ).powi(2);
    let f_ex = column(&csv, "F_ex_N");
    let peak = f_ex.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!((peak / amp - 1.0).abs() < 0.01, "F_ex peak {peak} vs {amp}");
    for (ti, fe) in t.iter().zip(&f_ex).step_by(97) {
        let want = amp * psi_deg(*ti).to_radians().sin();
        assert!(
            (fe - want).abs() < 0.02 * amp,
            "t {ti}: F_ex {fe} vs {want}"
        );
    }
    // F_b = (m_b + m_e) f1 + m_f f2 - F_ex, with f1 = g + A_UP sin psi, f2 = g (no load cell,
    // m_a = 0): frame1's masses 315 kg lower, 385 kg frame.
    let f_b = column(&csv, "F_b_N");
    for (i, ti) in t.iter().enumerate().step_by(101) {
        let s = psi_deg(*ti).to_radians().sin();
        let want = 315.0 * (9.81 + A_UP * s) + 385.0 * 9.81 - amp * s;
        assert!(
            (f_b[i] - want).abs() < 0.02 * amp,
            "t {ti}: F_b {} vs {want}",
            f_b[i]
        );
    }
    let svg = std::fs::read_to_string(out.join("forces.svg")).unwrap();
    assert!(
        svg.contains("force [kN]") && svg.contains("synth.csv"),
        "labels"
    );

    // A window outside the recording names the flag and the recording's span.
    let o = compactor(&[
        "field",
        "forces",
        s(&rec),
        "--layout",
        s(&layout),
        "--window",
        "5..6",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--window 5..6") && stderr(&o).contains("spans"),
        "{}",
        stderr(&o)
    );
    let o = compactor(&[
        "field",
        "forces",
        s(&rec),
        "--layout",
        s(&layout),
        "--window",
        "2-3",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--window") && stderr(&o).contains("FROM..TO"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn field_orbit_gives_the_known_displacement() {
    let dir = tmp_dir("orbit");
    let (rec, layout) = synthetic(&dir);
    let out = dir.join("out");
    let o = compactor(&[
        "field",
        "orbit",
        s(&rec),
        "--layout",
        s(&layout),
        "--window",
        "0.8..1.2",
        "--inflate",
        "3",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(names(&out), ["orbit.csv", "orbit.png", "orbit.svg"]);
    let csv = std::fs::read_to_string(out.join("orbit.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "t_s,front_fwd_m,front_up_m,rear_fwd_m,rear_up_m,centre_fwd_m,centre_up_m"
    );
    // Specific force A sin(wt) up is a displacement amplitude A / w^2; same for forward.
    let w2 = (TAU * FREQ_HZ).powi(2);
    for (name, a) in [("centre_up_m", A_UP), ("front_fwd_m", A_FWD)] {
        let v = column(&csv, name);
        let p2p = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(
            (p2p / (2.0 * a / w2) - 1.0).abs() < 0.05,
            "{name}: p2p {p2p}"
        );
    }
    let svg = std::fs::read_to_string(out.join("orbit.svg")).unwrap();
    for needle in [
        "front",
        "rear",
        "centre",
        "inflated x3",
        "vertical displacement [mm]",
    ] {
        assert!(svg.contains(needle), "`{needle}` missing from orbit.svg");
    }
    let o = compactor(&[
        "field",
        "orbit",
        s(&rec),
        "--layout",
        s(&layout),
        "--window",
        "0.8..1.2",
        "--inflate",
        "0",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--inflate 0"), "{}", stderr(&o));
}

// ---------------------------------------------------------------------- the lane-2 sample

/// The workspace root (two levels above this crate).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
#[ignore = "needs ../shared/field-samples (.ci/run runs it with --ignored)"]
fn field_commands_on_the_lane2_sample() {
    let sample = root().join("../shared/field-samples/lane2_pass1.csv");
    assert!(
        sample.is_file(),
        "{}: not found; this test needs the field samples",
        sample.display()
    );
    let layout = root().join("layouts/lane2_pass1.toml");
    let o = compactor(&["field", "inspect", s(&sample), "--layout", s(&layout)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    for needle in [
        "verdict: every signal",
        "column `Kraftmessdose`",
        "column `BP_VL_Y`",
        "3200 Hz",
    ] {
        assert!(text.contains(needle), "`{needle}` missing from\n{text}");
    }

    let dir = tmp_dir("lane2");
    let o = compactor(&[
        "field",
        "forces",
        s(&sample),
        "--layout",
        s(&layout),
        "--window",
        "2.0..2.3",
        "--out",
        s(&dir),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("ring offset") && text.contains("calibrated"),
        "{text}"
    );
    let csv = std::fs::read_to_string(dir.join("forces.csv")).unwrap();
    let t = column(&csv, "t_s");
    assert!((955..=962).contains(&t.len()), "{} rows", t.len());
    let f = column(&csv, "freq_Hz");
    assert!(f.iter().all(|f| (f - 51.0).abs() < 0.1), "51 Hz expected");
    let fb = column(&csv, "F_b_N");
    let peak = fb.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!((100e3..250e3).contains(&peak), "peak F_b {peak} N");
    assert!(names(&dir).contains(&"forces.png".to_string()));
}

/// `map --model rocking` runs the rocking model: `map.csv` gains the per-edge columns (a vertical
/// map's has none), 1 and 2 threads write the same bytes, and a journal resumes only the model
/// it was computed with, saying so.
#[test]
fn a_rocking_map_has_edge_columns_and_its_journal_resumes_only_its_model() {
    let dir = tmp_dir("rocking-map");
    let map = |model: &str, threads: &str, out: &str| {
        map_cmd()
            .scenario("frame3")
            .freq("35")
            .args(&["--model", model, "--threads", threads])
            .out(s(&dir.join(out)))
            .run()
    };
    let csv = |out: &str| std::fs::read_to_string(dir.join(out).join("map.csv")).unwrap();
    let o = map("rocking", "1", "r1");
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let o = map("rocking", "2", "r2");
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    assert_eq!(csv("r1"), csv("r2"));
    let o = map("vertical", "1", "v");
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let (rocking, vertical) = (csv("r1"), csv("v"));
    let head = |t: &str| t.lines().next().unwrap().to_string();
    let edges = ",front_touchdowns,rear_touchdowns,front_peak_force_n,rear_peak_force_n,\
                 plate_pitch_p2p_rad,frame_pitch_p2p_rad,both_contact_fraction,double_impact,dip_ratio,cell";
    assert!(head(&rocking).ends_with(edges), "{rocking}");
    assert!(!head(&vertical).contains("front_touchdowns"), "{vertical}");
    assert_eq!(
        head(&rocking).replace(edges, ",cell"),
        head(&vertical),
        "the same columns besides the edges'"
    );
    // The default geometry tilts the plate: its pitch is in the row.
    let row: Vec<String> = rocking
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(String::from)
        .collect();
    let col = |name: &str| head(&rocking).split(',').position(|c| c == name).unwrap();
    let pitch: f64 = row[col("plate_pitch_p2p_rad")].parse().unwrap();
    assert!(pitch > 0.0, "{rocking}");
    // The compaction values are computed on the rocking model too (a centre sensor's).
    let omega: f64 = row[col("omega_j")].parse().unwrap();
    assert!(
        omega > 0.0 && row[col("omega_flag")].is_empty(),
        "{rocking}"
    );
    for (journal, other) in [("r1", "vertical"), ("v", "rocking")] {
        let o = map_cmd()
            .scenario("frame3")
            .freq("35")
            .args(&["--model", other, "--resume"])
            .out(s(&dir.join(journal)))
            .run();
        assert_ne!(o.status.code(), Some(0), "{}", stderr(&o));
        let mine = if other == "vertical" {
            "rocking"
        } else {
            "vertical"
        };
        assert!(
            stderr(&o).contains(&format!("model {mine} vs {other}")),
            "{}",
            stderr(&o)
        );
    }
}

/// The qualifier double impact is shown where users read modes: the map's counts on stderr
/// and in map.json, and the label in map.html's cell panel; a vertical map says nothing of it.
/// Frame 3 at 35 Hz on the default geometry strikes front and rear with a deep dip between.
#[test]
fn a_rocking_map_shows_its_double_impacts_in_the_counts_and_the_page() {
    let dir = tmp_dir("rocking-double");
    let map = |model: &str, out: &str| {
        map_cmd()
            .scenario("frame3")
            .freq("35")
            .args(&["--model", model])
            .out(s(&dir.join(out)))
            .run()
    };
    let read = |out: &str, f: &str| std::fs::read_to_string(dir.join(out).join(f)).unwrap();
    let o = map("rocking", "r");
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("periodic loss of contact 1 (1 with double impact)"),
        "{}",
        stderr(&o)
    );
    let json: serde_json::Value = serde_json::from_str(&read("r", "map.json")).unwrap();
    assert_eq!(
        json["double_impact_counts"]["periodic_loss_of_contact"], 1,
        "{json}"
    );
    assert!(
        read("r", "map.html").contains("periodic loss of contact, double impact"),
        "the cell's label in the page"
    );
    let o = map("vertical", "v");
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    assert!(!stderr(&o).contains("double impact"), "{}", stderr(&o));
    assert!(!read("v", "map.json").contains("double_impact"));
    assert!(!read("v", "map.html").contains("double impact"));
}

/// An axis over the rocking geometry (`rocking.x_e`, `h_e`, the sense as its sign) works on a
/// bundled scenario without a `[rocking]` table once it runs the rocking model: the geometry's
/// defaults are the scenario's, and the axis sets one of them per cell. On the vertical model
/// it is refused, naming the flag and what it takes.
#[test]
fn a_map_axis_over_the_rocking_geometry_varies_the_rocking_model() {
    let dir = tmp_dir("rocking-axis");
    let o = map_cmd()
        .scenario("frame3")
        .freq("35")
        .args(&[
            "--model",
            "rocking",
            "--axis",
            "rocking.x_e=0,0.05",
            "--axis",
            "rocking.sense=-1,1",
        ])
        .out(s(&dir.join("m")))
        .run();
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.join("m").join("map.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|c| *c == name).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4, "{csv}");
    // Each geometry its own plate: the front's peak differs between every pair of cells.
    let front: Vec<&str> = rows.iter().map(|r| r[col("front_peak_force_n")]).collect();
    for i in 0..4 {
        for j in i + 1..4 {
            assert_ne!(front[i], front[j], "{csv}");
        }
    }
    let o = map_cmd()
        .scenario("frame3")
        .freq("35")
        .args(&["--axis", "rocking.x_e=0,0.05"])
        .out(s(&dir.join("v")))
        .run();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--axis rocking.x_e")
            && stderr(&o).contains("rocking model only")
            && stderr(&o).contains("--model rocking"),
        "{}",
        stderr(&o)
    );
}
