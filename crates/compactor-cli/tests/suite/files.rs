//! Files: nothing half-written, nothing overwritten, nothing outside. A command's files appear
//! together or not at all, an existing recording is not replaced without `--force`, and a
//! scenario's name cannot make a default path escape `runs/`.
//!
//! Failures are injected with `COMPACTOR_FAIL_AFTER_WRITES=N` (the file after the first N
//! fails, as on a full disk).

use std::path::Path;
use std::process::Output;

use crate::common::{compactor, map_cmd, names, run_in, s, stderr};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("files", tag)
}

fn failing_after(n: &str, args: &[&str]) -> Output {
    run_in(None, Some(("COMPACTOR_FAIL_AFTER_WRITES", n)), args)
}

/// Every entry of `dir` (hidden ones included) with its bytes.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let bytes = std::fs::read(e.path()).unwrap_or_default();
            (e.file_name().to_string_lossy().into_owned(), bytes)
        })
        .collect();
    v.sort();
    v
}

/// A failed `simulate` left part of its set of files; now the previous run's files stay as
/// they were, byte for byte, and nothing else (no stage, no temp file) is left.
#[test]
fn a_failed_simulate_leaves_the_previous_set_untouched() {
    let dir = tmp_dir("sim");
    let out = dir.join("f1");
    let sim = |periods: &str| {
        vec![
            "simulate",
            "--periods",
            periods,
            "--quiet",
            "--out",
            s(&out),
        ]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>()
    };
    let args = sim("5");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = compactor(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = snapshot(&out);
    assert_eq!(before.len(), 5, "{:?}", names(&out));

    let args = sim("7");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    for n in ["0", "2", "4"] {
        let o = failing_after(n, &args);
        assert_eq!(o.status.code(), Some(1), "after {n}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("injected failure"), "{e}");
        assert!(
            !e.contains("compactor-stage"),
            "the stage leaks into the message: {e}"
        );
        assert_eq!(
            snapshot(&out),
            before,
            "after {n} writes: {:?}",
            names(&out)
        );
    }
    let o = compactor(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        names(&out),
        before.iter().map(|b| b.0.clone()).collect::<Vec<_>>()
    );
    assert_ne!(snapshot(&out), before, "a good run replaces the set");
}

/// The same for a map's final files (the journal is written as cells finish and stays), and
/// the message that "the map's files are written" is not printed when they are not.
#[test]
fn a_failed_map_write_leaves_no_map_files() {
    let dir = tmp_dir("map");
    let out = dir.join("m");
    let args = map_cmd().freq("47,50").max_periods("150").out(s(&out));
    let o = failing_after("3", &args.to_args());
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("injected failure"), "{e}");
    assert!(
        !e.contains("files are written") && !e.contains("wrote "),
        "{e}"
    );
    assert_eq!(names(&out), ["journal.jsonl"]);
    // The journal holds every cell: --resume writes the files without computing.
    let o = args.clone().flag("--resume").run();
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 of 2 cells already done"),
        "{}",
        stderr(&o)
    );
    assert!(out.join("map.csv").is_file() && out.join("map.json").is_file());

    let bif = dir.join("b");
    let o = failing_after(
        "1",
        &[
            "bifurcation",
            "--freq",
            "45,50",
            "--transient",
            "20",
            "--samples",
            "2",
            "--out",
            s(&bif),
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(names(&bif).is_empty(), "{:?}", names(&bif));
}

/// `compactor synth --out rec.csv` silently replaced an existing recording and its layout.
#[test]
fn synth_does_not_replace_a_recording_without_force() {
    let dir = tmp_dir("synth");
    let rec = dir.join("rec.csv");
    let args = ["synth", "--seconds", "0.2", "--quiet", "--out", s(&rec)];
    let o = compactor(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = snapshot(&dir);
    let o = compactor(&["synth", "--seconds", "0.3", "--seed", "2", "--out", s(&rec)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("already exists") && e.contains("--force"), "{e}");
    assert_eq!(snapshot(&dir), before);
    let o = compactor(&[
        "synth",
        "--seconds",
        "0.3",
        "--seed",
        "2",
        "--force",
        "--out",
        s(&rec),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_ne!(snapshot(&dir), before);
}

/// A scenario `name` containing `../` made the default output path escape `runs/`.
#[test]
fn a_scenario_name_cannot_escape_runs() {
    let dir = tmp_dir("escape");
    let work = dir.join("work");
    std::fs::create_dir_all(&work).unwrap();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/frame1.toml"),
    )
    .unwrap()
    .replacen("name = \"frame1\"", "name = \"../../escape\"", 1);
    assert!(text.contains("../../escape"));
    std::fs::write(dir.join("evil.toml"), text).unwrap();
    let o = run_in(
        Some(&work),
        None,
        &[
            "bifurcation",
            "--scenario",
            "../evil.toml",
            "--freq",
            "50,51",
            "--transient",
            "10",
            "--samples",
            "1",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(names(&work.join("runs")), ["bifurcation-______escape"]);
    assert_eq!(
        names(&dir),
        ["evil.toml", "work"],
        "something was written outside runs/"
    );
}

/// `compare` and `fit` write several files too: a failure after the first leaves none.
#[test]
fn a_failed_compare_leaves_no_files() {
    let dir = tmp_dir("compare");
    let rec = dir.join("rec.csv");
    crate::common::synth_frame1(&rec, "csv", "1.5");
    let out = dir.join("cmp");
    let layout = dir.join("rec.toml");
    let args = [
        "compare",
        s(&rec),
        "--layout",
        s(&layout),
        "--window",
        "1.0..1.3",
        "--quiet",
        "--out",
        s(&out),
    ];
    let o = failing_after("1", &args);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("injected failure"), "{}", stderr(&o));
    assert!(names(&out).is_empty(), "{:?}", names(&out));
    let o = compactor(&args);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    assert!(
        names(&out).contains(&"compare.json".to_string()),
        "{:?}",
        names(&out)
    );
}

#[test]
fn a_failed_field_forces_leaves_no_files() {
    let dir = tmp_dir("forces");
    let rec = dir.join("rec.csv");
    let o = compactor(&[
        "synth",
        "--scenario",
        "frame1",
        "--seconds",
        "1.5",
        "--quiet",
        "--out",
        s(&rec),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = dir.join("forces");
    let layout = dir.join("rec.toml");
    let args = [
        "field",
        "forces",
        s(&rec),
        "--layout",
        s(&layout),
        "--out",
        s(&out),
    ];
    // forces.csv is written, the picture after it fails: nothing may be left.
    let o = failing_after("1", &args);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("injected failure"), "{}", stderr(&o));
    assert!(names(&out).is_empty(), "{:?}", names(&out));
    let o = compactor(&args);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    for f in ["forces.csv", "forces.png", "modes.csv", "modes.png"] {
        assert!(
            names(&out).contains(&f.to_string()),
            "{f}: {:?}",
            names(&out)
        );
    }
}
