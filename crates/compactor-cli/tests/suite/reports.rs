//! The text reports of `field inspect`, `field forces` and `compare` as insta snapshots
//! (`tests/suite/snapshots/`): a change to a report shows up in review as a diff of the snapshot.
//! The recording is synthetic and seeded, and the commands run inside its directory with
//! relative paths, so the reports hold no machine-specific text. After an intended change:
//! `INSTA_UPDATE=always cargo test -p compactor-cli --test suite reports::`, then review the diff.

use std::path::Path;

use crate::common::{run_in, stderr, stdout};

/// A 2 s synthetic DAQ recording of frame 1 at 51 Hz with 250 kg (double jump) and its
/// layout, in a fresh directory.
fn recording(tag: &str) -> crate::common::Scratch {
    let dir = crate::common::tmp_dir_in("reports", tag);
    let o = run(
        &dir,
        &[
            "synth",
            "--scenario",
            "frame1",
            "--m-a",
            "250",
            "--seconds",
            "2",
            "--format",
            "csv",
            "--out",
            "rec.csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    dir
}

fn run(dir: &Path, args: &[&str]) -> std::process::Output {
    run_in(Some(dir), None, args)
}

#[test]
fn field_inspect_report() {
    let dir = recording("inspect");
    let o = run(
        &dir,
        &["field", "inspect", "rec.csv", "--layout", "rec.toml"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    insta::assert_snapshot!("field_inspect", stdout(&o));
}

#[test]
fn field_forces_report() {
    let dir = recording("forces");
    let o = run(
        &dir,
        &[
            "field", "forces", "rec.csv", "--layout", "rec.toml", "--window", "1.0..1.3", "--out",
            "forces",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    insta::assert_snapshot!("field_forces", stdout(&o));
}

#[test]
fn compare_report() {
    let dir = recording("compare");
    let o = run(
        &dir,
        &[
            "compare",
            "rec.csv",
            "--layout",
            "rec.toml",
            "--window",
            "1.0..1.3",
            "--scenario",
            "frame1",
            "--set",
            "k_e=8.5e7",
            "--out",
            "cmp",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    insta::assert_snapshot!("compare", stdout(&o));
}
