//! What a command reads is never replaced by what it writes (issue 23): every command compares
//! its outputs with its inputs by file identity and refuses a match with exit status 2 before
//! any work, naming both roles; `synth` replaces no file it did not write without `--force`.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::{compactor, map_cmd, names, run_in, s, stderr, synth_frame1, text, tmp_dir_in};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    tmp_dir_in("inputs", tag)
}

/// A 1 s synthetic recording `rec.csv` with its layout `rec.toml` in `dir`.
fn recording(dir: &Path) -> (PathBuf, PathBuf) {
    let rec = dir.join("rec.csv");
    let layout = synth_frame1(&rec, "csv", "1");
    (rec, layout)
}

/// Asserts that `o` was refused as a usage error whose message holds every one of `needles`,
/// and that `file` still holds `before`.
fn refused(o: &Output, needles: &[&str], file: &Path, before: &[u8]) {
    assert_eq!(o.status.code(), Some(2), "{}", text(o));
    let err = stderr(o);
    for n in needles {
        assert!(err.contains(n), "`{n}` missing from\n{err}");
    }
    assert!(
        fs::read(file).unwrap() == before,
        "`{}` was changed:\n{err}",
        file.display()
    );
}

#[test]
fn field_forces_csv_never_replaces_the_recording_or_its_layout() {
    // Before: `--csv rec.csv` replaced the recording just read with forces.csv, `--csv
    // rec.toml` the layout, both with exit status 0.
    let dir = tmp_dir("forces-csv");
    let (rec, layout) = recording(&dir);
    let (rec_bytes, layout_bytes) = (fs::read(&rec).unwrap(), fs::read(&layout).unwrap());
    let out = dir.join("out");
    for (target, bytes, role) in [
        (&rec, &rec_bytes, "is the recording this command reads"),
        (&layout, &layout_bytes, "is the layout this command reads"),
    ] {
        let o = compactor(&[
            "field",
            "forces",
            s(&rec),
            "--layout",
            s(&layout),
            "--out",
            s(&out),
            "--csv",
            s(target),
        ]);
        refused(
            &o,
            &[&format!("`--csv {}` {role}", s(target))],
            target,
            bytes,
        );
        assert!(!out.exists(), "nothing is written before the refusal");
    }
}

#[test]
fn one_file_is_one_input_however_it_is_spelled() {
    // `./rec.csv`, `rec.csv`, the absolute path, a symbolic link and a hard link name one file.
    let dir = tmp_dir("spelling");
    let (rec, _) = recording(&dir);
    let before = fs::read(&rec).unwrap();
    let mut spellings = vec![
        ("rec.csv", "./rec.csv".to_string()),
        ("./rec.csv", "rec.csv".to_string()),
        ("rec.csv", s(&rec).to_string()),
        (s(&rec), "./rec.csv".to_string()),
    ];
    fs::hard_link(&rec, dir.join("hard.csv")).unwrap();
    spellings.push(("rec.csv", "hard.csv".into()));
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("rec.csv", dir.join("link.csv")).unwrap();
        spellings.push(("rec.csv", "link.csv".into()));
        spellings.push(("link.csv", "rec.csv".into()));
    }
    for (read, write) in &spellings {
        let o = run_in(
            Some(&dir),
            None,
            &[
                "field", "forces", read, "--layout", "rec.toml", "--out", "out", "--csv", write,
            ],
        );
        let said = format!("`--csv {write}` is the recording this command reads (`{read}`)");
        refused(&o, &[&said], &rec, &before);
    }
    assert!(!dir.join("out").exists());
}

#[test]
fn field_forces_out_never_replaces_a_recording_named_forces_csv() {
    // Before: `field forces d/forces.csv --out d` replaced the recording with its forces.
    let dir = tmp_dir("forces-name");
    let (rec, layout) = recording(&dir);
    let d = dir.join("d");
    fs::create_dir_all(&d).unwrap();
    let named = d.join("forces.csv");
    fs::rename(&rec, &named).unwrap();
    let before = fs::read(&named).unwrap();
    let o = compactor(&[
        "field",
        "forces",
        s(&named),
        "--layout",
        s(&layout),
        "--out",
        s(&d),
    ]);
    let said = format!(
        "`--out {}`: this command writes `forces.csv` there, and `{}` is the recording this \
         command reads",
        s(&d),
        s(&named)
    );
    refused(&o, &[&said], &named, &before);
    assert_eq!(names(&d), ["forces.csv"]);
    // With the table elsewhere, forces.csv is not written into --out, and the run goes on.
    let o = compactor(&[
        "field",
        "forces",
        s(&named),
        "--layout",
        s(&layout),
        "--out",
        s(&d),
        "--csv",
        s(&dir.join("table.csv")),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(fs::read(&named).unwrap(), before);
}

#[test]
fn compare_out_never_replaces_a_recording_named_compare_csv() {
    let dir = tmp_dir("compare-name");
    let (rec, layout) = recording(&dir);
    let named = dir.join("compare.csv");
    fs::rename(&rec, &named).unwrap();
    let before = fs::read(&named).unwrap();
    let o = compactor(&[
        "compare",
        s(&named),
        "--layout",
        s(&layout),
        "--window",
        "0.3..0.6",
        "--scenario",
        "frame1",
        "--out",
        s(&dir),
    ]);
    let said = format!("and `{}` is the recording this command reads", s(&named));
    refused(&o, &[&said, "choose another --out"], &named, &before);
}

#[test]
fn field_orbit_out_never_replaces_a_recording_named_orbit_csv() {
    let dir = tmp_dir("orbit-name");
    let (rec, layout) = recording(&dir);
    let named = dir.join("orbit.csv");
    fs::rename(&rec, &named).unwrap();
    let before = fs::read(&named).unwrap();
    let o = compactor(&[
        "field",
        "orbit",
        s(&named),
        "--layout",
        s(&layout),
        "--window",
        "0.3..0.4",
        "--out",
        s(&dir),
    ]);
    let said = format!("and `{}` is the recording this command reads", s(&named));
    refused(&o, &[&said], &named, &before);
}

#[test]
fn fit_out_never_replaces_a_layout_named_fitted_toml() {
    let dir = tmp_dir("fit-name");
    let (rec, layout) = recording(&dir);
    let named = dir.join("fitted.toml");
    fs::rename(&layout, &named).unwrap();
    let before = fs::read(&named).unwrap();
    let o = compactor(&[
        "fit",
        s(&rec),
        "--layout",
        s(&named),
        "--window",
        "0.3..0.6",
        "--starts",
        "1",
        "--out",
        s(&dir),
    ]);
    let said = format!(
        "and `{0}` is the layout this command reads (`--layout {0}`)",
        s(&named)
    );
    refused(&o, &[&said], &named, &before);
}

/// The bundled frame-1 scenario's text, for a scenario file of a test's own.
fn frame1_toml() -> Vec<u8> {
    fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/frame1.toml")).unwrap()
}

#[test]
fn map_csv_never_replaces_the_scenario() {
    // Before: `map --scenario sc/x.toml --csv sc/x.toml` wrote map.csv over the scenario.
    let dir = tmp_dir("map-scenario");
    let sc = dir.join("sc/x.toml");
    fs::create_dir_all(sc.parent().unwrap()).unwrap();
    let before = frame1_toml();
    fs::write(&sc, &before).unwrap();
    let o = map_cmd()
        .scenario(s(&sc))
        .freq("50")
        .arg("--m-a", "250")
        .out(s(&dir.join("m")))
        .arg("--csv", s(&sc))
        .run();
    let said = format!(
        "`--csv {0}` is the scenario this command reads (`--scenario {0}`)",
        s(&sc)
    );
    refused(&o, &[&said], &sc, &before);
    assert!(!dir.join("m").exists());
}

#[test]
fn map_csv_never_replaces_the_maps_own_journal() {
    // Before: `map --csv DIR/journal.jsonl --out DIR` wrote map.csv over the journal, and the
    // next `--resume` failed on it.
    let dir = tmp_dir("map-journal");
    let out = dir.join("m");
    let journal = out.join("journal.jsonl");
    let map = |extra: &[&str]| {
        map_cmd()
            .freq("50,51")
            .arg("--m-a", "250")
            .out(s(&out))
            .quiet()
            .args(extra)
            .run()
    };
    // Into a fresh directory the journal is not there yet, and is refused all the same.
    let o = map(&["--csv", s(&journal)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        stderr(&o).contains("is the journal this map keeps for --resume"),
        "{}",
        text(&o)
    );
    assert!(!out.exists());
    let o = map(&[]);
    assert!(o.status.success(), "{}", text(&o));
    let before = fs::read(&journal).unwrap();
    let o = map(&["--csv", s(&journal)]);
    refused(
        &o,
        &[&format!(
            "`--csv {}` is the journal this map keeps for --resume",
            s(&journal)
        )],
        &journal,
        &before,
    );
    let o = map(&["--resume"]);
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn simulate_bifurcation_optimize_and_merge_never_replace_what_they_read() {
    let dir = tmp_dir("others");
    let scenario = frame1_toml();
    // The scenario under a name the command writes into --out, or given to --csv.
    let cases: [(&str, &[&str]); 4] = [
        ("summary.json", &["simulate", "--periods", "20"]),
        ("sim.toml", &["simulate", "--periods", "20", "--csv", "SC"]),
        (
            "bifurcation.csv",
            &[
                "bifurcation",
                "--freq",
                "45,50",
                "--transient",
                "20",
                "--samples",
                "2",
                "--no-continuation",
            ],
        ),
        (
            "optimum.json",
            &[
                "optimize",
                "--freq",
                "50..51",
                "--freq-step",
                "1",
                "--m-a",
                "250..300",
                "--m-a-step",
                "50",
                "--max-periods",
                "200",
            ],
        ),
    ];
    for (name, words) in cases {
        let out = dir.join(format!("out-{name}"));
        fs::create_dir_all(&out).unwrap();
        let sc = out.join(name);
        fs::write(&sc, &scenario).unwrap();
        let mut args: Vec<&str> = words
            .iter()
            .map(|w| if *w == "SC" { s(&sc) } else { w })
            .collect();
        args.extend(["--scenario", s(&sc), "--out", s(&out), "--quiet"]);
        let o = compactor(&args);
        refused(&o, &["is the scenario this command reads"], &sc, &scenario);
        assert_eq!(names(&out), [name], "{}", words[0]);
    }
    // A shard file given to merge under a name the merged map writes.
    let m = dir.join("m");
    let o = map_cmd()
        .freq("50,51")
        .arg("--m-a", "250")
        .arg("--shard", "0/1")
        .out(s(&m))
        .quiet()
        .run();
    assert!(o.status.success(), "{}", text(&o));
    let shard = m.join("map.json");
    fs::rename(m.join("shard-0-of-1.jsonl"), &shard).unwrap();
    let before = fs::read(&shard).unwrap();
    let o = compactor(&["merge", s(&shard), "--out", s(&m)]);
    refused(
        &o,
        &["writes `map.json`", "is a file this command merges"],
        &shard,
        &before,
    );
}

#[test]
fn synth_replaces_no_layout_it_did_not_write_without_force() {
    // Before: `synth --format csv --out d/lane.csv` replaced d/lane.toml, the hand-written
    // layout of d/lane.mcap, with a note only.
    let dir = tmp_dir("synth");
    let layout = dir.join("lane.toml");
    let hand = b"# the layout of lane.mcap, by hand\nsource = \"mcap\"\n".to_vec();
    fs::write(dir.join("lane.mcap"), b"not looked at").unwrap();
    fs::write(&layout, &hand).unwrap();
    let rec = dir.join("lane.csv");
    let synth = |extra: &[&str]| {
        let mut args = vec![
            "synth",
            "--scenario",
            "frame1",
            "--seconds",
            "0.2",
            "--format",
            "csv",
            "--out",
            s(&rec),
            "--quiet",
        ];
        args.extend_from_slice(extra);
        compactor(&args)
    };
    let o = synth(&[]);
    assert!(!o.status.success(), "{}", text(&o));
    let err = stderr(&o);
    assert!(
        err.contains(&format!(
            "`{}` is there and synth did not write it",
            s(&layout)
        )) && err.contains("--force"),
        "{err}"
    );
    assert_eq!(fs::read(&layout).unwrap(), hand);
    assert!(!rec.exists());
    // A layout synth wrote for this recording is its own to replace; with --force, any.
    let o = synth(&["--force"]);
    assert!(o.status.success(), "{}", text(&o));
    let own = fs::read(&layout).unwrap();
    assert_ne!(own, hand);
    fs::remove_file(&rec).unwrap();
    let o = synth(&["--seed", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    // The scenario it reads is never replaced, not even with --force.
    let sc = dir.join("sc.toml");
    let before = frame1_toml();
    fs::write(&sc, &before).unwrap();
    let o = compactor(&[
        "synth",
        "--scenario",
        s(&sc),
        "--seconds",
        "0.2",
        "--out",
        s(&dir.join("sc.csv")),
        "--force",
    ]);
    let said = format!(
        "the layout written beside --out, `{0}`, is the scenario this command reads \
         (`--scenario {0}`)",
        s(&sc)
    );
    refused(&o, &[&said], &sc, &before);
    assert!(!dir.join("sc.csv").exists());
}
