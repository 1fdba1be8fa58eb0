//! `compactor optimize` as a user runs it: a tiny optimisation writes its three files with the
//! figures the summary promises; an infeasible request still writes them and exits 1; bad
//! ranges name the flag.

use std::path::Path;
use std::process::Output;

use crate::common::{compactor, s};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("opt", tag)
}

/// Frame 3 from 40 to 46 Hz and 0 to 200 kg on a 1 Hz x 100 kg lattice (21 cells), coarse
/// every 2nd point, short runs.
fn tiny(out: &Path, extra: &[&str]) -> Output {
    tiny_at(out, "40..46", "0..200:100", extra)
}

fn tiny_at(out: &Path, freq: &str, m_a: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "optimize",
        "--scenario",
        "frame3",
        "--freq",
        freq,
        "--freq-step",
        "1",
        "--m-a",
        m_a,
        "--coarse",
        "2",
        "--max-periods",
        "400",
        "--threads",
        "2",
        "--out",
        s(out),
    ];
    args.extend_from_slice(extra);
    compactor(&args)
}

#[test]
fn tiny_optimisation_writes_the_point_the_evaluated_points_and_the_picture() {
    let dir = tmp_dir("tiny");
    let o = tiny(&dir, &[]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stdout}\n{stderr}");
    assert!(stdout.starts_with("optimum: f = "), "{stdout}");
    assert!(
        stdout.contains("drive power") && stdout.contains("classified"),
        "{stdout}"
    );

    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("optimum.json")).unwrap()).unwrap();
    let best = &doc["optimum"];
    let f = best["freq_hz"].as_f64().unwrap();
    let m = best["m_a_kg"].as_f64().unwrap();
    assert!(
        (40.0..=46.0).contains(&f) && (0.0..=200.0).contains(&m),
        "{best}"
    );
    assert!(["continuous_contact", "periodic_loss_of_contact"]
        .contains(&best["mode"].as_str().unwrap()));
    for key in [
        "settlement_rate_mm_s",
        "soil_power_kw",
        "drive_power_kw",
        "peak_force_kn",
    ] {
        assert!(best[key].as_f64().unwrap() > 0.0, "{key}: {best}");
    }
    assert!(best["mode_boundary_below"].is_object() && best["mode_boundary_above"].is_object());
    assert_eq!(doc["lattice_cells"], 21);
    let evaluations = doc["evaluations"].as_u64().unwrap();
    assert!(evaluations < 21 + 2 * 7, "{evaluations}");
    assert!(doc["next_best"].as_array().unwrap().len() <= 3);

    // One row per classification; the optimum is a feasible row of the CSV.
    let csv = std::fs::read_to_string(dir.join("evaluated.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..5],
        ["freq_hz", "m_a_kg", "coarse", "verdict", "criterion"]
    );
    assert!(header.contains(&"exciter_power_w"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len() as u64, evaluations);
    assert!(rows.iter().any(|r| r[0].parse::<f64>().unwrap() == f
        && r[1].parse::<f64>().unwrap() == m
        && r[3] == "feasible"));
    // Coarse cells: every 2nd of 7 frequencies (4) x every 2nd of 3 loads (2).
    assert_eq!(rows.iter().filter(|r| r[2] == "true").count(), 8);

    let png = std::fs::read(dir.join("optimize.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(dir.join("optimize.svg")).unwrap();
    assert!(svg.contains("optimum") && svg.contains("settlement rate [mm/s]"));
}

#[test]
fn no_feasible_point_writes_the_files_and_exits_1() {
    let dir = tmp_dir("none");
    // Only chaos is allowed: nothing on this small lattice is chaotic.
    let o = tiny_at(&dir, "40..42", "0", &["--safe", "chaotic"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("no feasible operating point") && stderr.contains("--safe"),
        "{stderr}"
    );
    for f in ["optimum.json", "evaluated.csv", "optimize.png"] {
        assert!(dir.join(f).exists(), "{f}");
    }
}

#[test]
fn bad_limits_name_the_flag() {
    let dir = tmp_dir("bad");
    for (freq, m_a, extra, says) in [
        ("40,45", "0", &[][..], "--freq: expected a range"),
        ("40..46", "0..200/3", &[], "--m-a: expected START..END"),
        (
            "40..46",
            "0",
            &["--max-power-kw", "0"],
            "--max-power-kw 0: expected a power above 0",
        ),
        ("40..46", "0", &["--safe", "sideways"], "`sideways`"),
    ] {
        let o = tiny_at(&dir, freq, m_a, extra);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_ne!(o.status.code(), Some(0), "{extra:?}");
        assert!(stderr.contains(says), "{extra:?}: {stderr}");
    }
}

#[test]
fn zero_margin_is_allowed_and_terminates() {
    let dir = tmp_dir("zero-margin");
    let o = tiny_at(&dir, "40..42", "0", &["--margin-hz", "0"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("optimum.json")).unwrap()).unwrap();
    // No margin probes: only the lattice points (3 frequencies) were classified.
    assert_eq!(doc["evaluations"], 3);
}

/// A lattice up to 2e6 kg (grams for kilograms) searched it with exit status 0; its end is
/// warned of as a map's axis value is, and the search goes on.
#[test]
fn a_lattice_end_that_looks_like_a_unit_slip_is_warned_of() {
    let dir = tmp_dir("slip");
    let o = tiny_at(&dir, "40..41", "0..2e6:1e6", &[]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains(
            "warning: --m-a 1e6: load.added_mass_kg = 1000000: expected a hold-down mass up to \
             100 000 kg (is it in g, or the force in N? m_a = F/g) (and 1 more value of the axis)"
        ),
        "{stderr}"
    );
    assert!(!stderr.contains("--freq"), "{stderr}");
    assert!(dir.join("optimum.json").exists());
}
