//! `compactor calibrate` as a user runs it: a small curve writes its CSV with a row per point and
//! the picture, the report says where each value is usable; 1 and 2 threads write the same
//! bytes; bad ranges name the flag and write nothing. `optimize --require-meaningful` names its
//! flag when it cannot hold.

use std::path::Path;

use crate::common::{compactor, s, stderr, stdout};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("cal", tag)
}

/// The purely elastic soil in continuous contact, 4 points from 0.8 to 1.25 times its k_e.
fn linear(out: &Path, threads: &str) -> std::process::Output {
    compactor(&[
        "calibrate",
        "--scenario",
        "frame1",
        "--set",
        "k_p=inf",
        "--set",
        "e=0.004",
        "--m-a",
        "3000",
        "--k-e",
        "0.8..1.25",
        "--points",
        "4",
        "--threads",
        threads,
        "--out",
        s(out),
    ])
}

#[test]
fn a_small_curve_writes_its_rows_the_picture_and_where_each_value_is_usable() {
    let dir = tmp_dir("linear");
    let o = linear(&dir, "2");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.join("calibration.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "k_e_n_per_m",
        "mode",
        "period",
        "cmv",
        "cmv_flag",
        "k_b_n_per_m",
        "k_b_slope_sign",
        "omega_j",
        "omega_flag",
    ] {
        assert!(header.contains(&col), "{col} missing from {header:?}");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // Four log-spaced points and the scenario's own k_e between them.
    assert_eq!(rows.len(), 5, "{csv}");
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let k0 = 57e6;
    for r in &rows {
        assert_eq!(r[col("mode")], "continuous_contact");
        assert_eq!(r[col("cmv_flag")], "mode");
        assert_eq!(r[col("k_b_slope_sign")], "+");
        let k: f64 = r[col("k_e_n_per_m")].parse().unwrap();
        let k_b: f64 = r[col("k_b_n_per_m")].parse().unwrap();
        assert!(((k_b - k) / k).abs() < 1e-6, "k_B {k_b} at k_e {k}");
        assert_eq!(r[col("scenario")] == "true", k == k0, "{r:?}");
    }
    for f in ["calibration.png", "calibration.svg"] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 1000, "{f}");
    }
    let out = stdout(&o);
    assert!(out.contains("mode changes: none"), "{out}");
    assert!(out.contains("k_B   45.6 .. 71.25 MN/m"), "{out}");
    assert!(out.contains("CMV   nowhere"), "{out}");
}

#[test]
fn one_and_two_threads_write_the_same_curve() {
    let (a, b) = (tmp_dir("t1"), tmp_dir("t2"));
    assert_eq!(linear(&a, "1").status.code(), Some(0));
    assert_eq!(linear(&b, "2").status.code(), Some(0));
    let read = |d: &Path| std::fs::read(d.join("calibration.csv")).unwrap();
    assert_eq!(read(&a), read(&b));
}

#[test]
fn bad_ranges_name_the_flag_and_write_nothing() {
    for (args, flag, expected) in [
        (&["--k-e", "1.5..3"][..], "--k-e 1.5..3", "LO <= 1 <= HI"),
        (&["--k-e", "0.5"][..], "--k-e 0.5", "expected LO..HI"),
        (&["--k-e", "0..2"][..], "--k-e 0..2", "0 < LO"),
        (
            &["--k-e", "0.5..nan"][..],
            "--k-e 0.5..nan",
            "expected LO..HI",
        ),
        (&["--points", "2"][..], "--points 2", "expected 3 to"),
        (
            &["--width", "0"][..],
            "--width 0",
            "expected a relative width",
        ),
    ] {
        let dir = tmp_dir("bad");
        let mut all = vec!["calibrate", "--scenario", "frame1", "--out", s(&dir)];
        all.extend_from_slice(args);
        let o = compactor(&all);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(flag) && e.contains(expected), "{args:?}: {e}");
        assert!(!dir.join("calibration.csv").exists());
    }
}

#[test]
fn require_meaningful_names_its_flag() {
    let o = compactor(&[
        "optimize",
        "--freq",
        "40..44",
        "--m-a",
        "0..100",
        "--safe",
        "continuous",
        "--require-meaningful",
        "cmv",
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("--require-meaningful cmv")
            && e.contains("expected --safe to hold")
            && e.contains("plc"),
        "{e}"
    );
    let o = compactor(&[
        "optimize",
        "--freq",
        "40..44",
        "--m-a",
        "0..100",
        "--require-meaningful",
        "cvm",
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("--require-meaningful") && e.contains("expected cmv, rmv, k_b or omega"),
        "{e}"
    );
}

#[test]
fn calibrate_help_shows_the_flags_the_files_and_an_example() {
    let o = compactor(&["calibrate", "--help"]);
    let text = stdout(&o);
    assert_eq!(o.status.code(), Some(0));
    for flag in [
        "--k-e",
        "--points",
        "--width",
        "--threads",
        "--out",
        "--scenario",
        "--set",
    ] {
        assert!(
            text.contains(flag),
            "{flag} missing from calibrate --help:\n{text}"
        );
    }
    assert!(
        text.contains("calibration.csv") && text.contains("compactor calibrate --scenario frame1")
    );
}
