//! Bifurcations and boundaries as a user meets them: `compactor bifurcation` continues the
//! orbits and marks their period doublings, and `compactor map --boundaries` puts the map's
//! boundary at the same place.

use std::path::{Path, PathBuf};

use crate::common::{compactor, map_cmd, s, stderr, MapCmd};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("bnd", tag)
}

/// Rows of a CSV file as (header -> value) maps.
fn rows(path: PathBuf) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            h.iter()
                .cloned()
                .zip(rec.iter().map(String::from))
                .collect()
        })
        .collect()
}

fn f(row: &std::collections::HashMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key}: {}", row[key]))
}

/// Frame 1 at 350 kg: the map's cells change from period 1 to period 2 between 47 and 47.5 Hz.
/// The period doubling that `bifurcation` finds lies between them, and the boundary that
/// `map --boundaries` writes there agrees with it to 0.01 Hz.
#[test]
fn the_period_doubling_of_the_diagram_is_the_boundary_of_the_map() {
    let dir = tmp_dir("pd");
    let (bif, map) = (dir.join("bif"), dir.join("map"));
    let o = compactor(&[
        "bifurcation",
        "--scenario",
        "frame1",
        "--m-a",
        "350",
        "--freq",
        "44..50:0.5",
        "--sweep",
        "up",
        "--quiet",
        "--out",
        bif.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = map_cmd()
        .scenario("frame1")
        .load("350")
        .freq("44..50:0.5")
        .flag("--boundaries")
        .quiet()
        .out(map.to_str().unwrap())
        .run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The cells on either side of the change.
    let cells = rows(map.join("map.csv"));
    let period_at = |hz: f64| {
        cells
            .iter()
            .find(|r| (f(r, "freq_hz") - hz).abs() < 1e-9)
            .map(|r| r["period"].clone())
            .unwrap()
    };
    assert_eq!(period_at(47.0), "1");
    assert_eq!(period_at(47.5), "2");
    let pd: Vec<f64> = rows(bif.join("special_points.csv"))
        .iter()
        .filter(|r| r["kind"] == "period_doubling" && r["period"] == "1")
        .map(|r| f(r, "freq_hz"))
        .collect();
    assert_eq!(pd.len(), 1, "{pd:?}");
    assert!(pd[0] > 47.0 && pd[0] < 47.5, "{}", pd[0]);
    let b: Vec<_> = rows(map.join("boundaries.csv"))
        .into_iter()
        .filter(|r| f(r, "freq_hz_below") == 47.0)
        .collect();
    assert_eq!(b.len(), 1);
    assert_eq!(b[0]["kind"], "period_doubling");
    let at = f(&b[0], "boundary_freq_hz");
    assert!((at - pd[0]).abs() <= 0.01, "{at} vs {}", pd[0]);
    assert!(f(&b[0], "bracket_hi_freq_hz") - f(&b[0], "bracket_lo_freq_hz") <= 0.01 + 1e-12);
    // The branches file has the stable period-1 orbit below and the period-2 one above.
    let br = rows(bif.join("branches.csv"));
    assert!(br
        .iter()
        .any(|r| r["period"] == "1" && r["stable"] == "true" && f(r, "freq_hz") < pd[0]));
    assert!(br
        .iter()
        .any(|r| r["period"] == "2" && r["stable"] == "true" && f(r, "freq_hz") > pd[0]));
    assert!(map.join("modes-boundaries.png").is_file());
    // map.json lists the boundary files with the others.
    let listed = listed_files(&map);
    for f in BOUNDARY_FILES {
        assert!(listed.iter().any(|l| l == f), "{f} not in {listed:?}");
    }
}

/// `--boundaries` refuses what it cannot do, with the reason (and for a shard, what to run
/// instead).
#[test]
fn boundaries_refuse_shards_and_sweeps() {
    let dir = tmp_dir("refuse");
    for extra in [&["--shard", "0/2"][..], &["--sweep", "up"]] {
        let o = map_cmd()
            .freq("44..46")
            .load("0")
            .flag("--boundaries")
            .out(dir.to_str().unwrap())
            .args(extra)
            .run();
        assert!(!o.status.success());
        assert_eq!(o.status.code(), Some(2));
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("--boundaries needs the whole map"), "{e}");
        // A sharded map gets its boundaries from the merge, and the message says how.
        if extra[0] == "--shard" {
            assert!(
                e.contains("`compactor merge --boundaries DIR --out DIR`"),
                "{e}"
            );
        }
    }
}

/// The map of [`a_merged_map_gets_the_boundaries_of_the_single_run`]: frame 1 from 45 to 50 Hz
/// at 300 and 400 kg, with its period doubling near 47 Hz.
fn small() -> MapCmd {
    map_cmd()
        .scenario("frame1")
        .freq("45..50:0.5")
        .load("300..400:100")
}

fn read(p: impl AsRef<Path>) -> Vec<u8> {
    std::fs::read(p.as_ref()).unwrap_or_else(|e| panic!("{}: {e}", p.as_ref().display()))
}

/// Exit status 0, or 3 (some cells unresolved): a finished run.
fn ok_or_warn(o: &std::process::Output) {
    assert!(
        matches!(o.status.code(), Some(0) | Some(3)),
        "status {:?}: {}",
        o.status.code(),
        stderr(o)
    );
}

/// The names in `map.json`'s `files`.
fn listed_files(dir: &Path) -> Vec<String> {
    let doc: serde_json::Value = serde_json::from_slice(&read(dir.join("map.json"))).unwrap();
    doc["files"]
        .as_array()
        .unwrap_or_else(|| panic!("map.json of {}: no files list", dir.display()))
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect()
}

const BOUNDARY_FILES: [&str; 3] = [
    "boundaries.csv",
    "modes-boundaries.png",
    "modes-boundaries.svg",
];

/// `compactor merge --boundaries` refines the boundaries of a map computed in shards (which
/// `map --boundaries` refuses: a shard holds only every N-th cell) through the code of `map
/// --boundaries`: the same `boundaries.csv`, byte for byte, and `map.json` lists the boundary
/// files from both commands. `--partial` is refused (a boundary needs both its cells), writing
/// nothing.
#[test]
fn a_merged_map_gets_the_boundaries_of_the_single_run() {
    let dir = tmp_dir("merge");
    let (single, sharded) = (dir.join("single"), dir.join("sharded"));
    ok_or_warn(
        &small()
            .args(&["--boundaries", "--quiet", "--out", s(&single)])
            .run(),
    );
    for k in ["0/2", "1/2"] {
        ok_or_warn(
            &small()
                .args(&["--shard", k, "--quiet", "--out", s(&sharded)])
                .run(),
        );
    }
    let merged = sharded.join("merged");
    let o = compactor(&["merge", "--boundaries", s(&sharded), "--out", s(&merged)]);
    ok_or_warn(&o);
    assert!(
        stderr(&o).contains("boundaries refined to 0.01 Hz"),
        "{}",
        stderr(&o)
    );

    assert_eq!(read(single.join("map.csv")), read(merged.join("map.csv")));
    let csv = read(single.join("boundaries.csv"));
    assert_eq!(csv, read(merged.join("boundaries.csv")));
    // The map has boundaries to compare (the period doubling near 47 Hz at least).
    let rows = rows(single.join("boundaries.csv"));
    assert!(
        rows.iter().any(|r| r["kind"] == "period_doubling"),
        "{}",
        String::from_utf8_lossy(&csv)
    );
    for d in [&single, &merged] {
        let listed = listed_files(d);
        for f in BOUNDARY_FILES {
            assert!(listed.iter().any(|l| l == f), "{}: {listed:?}", d.display());
            assert!(d.join(f).is_file(), "{}/{f}", d.display());
        }
    }

    // A preview has cells missing: refused before anything is read or written.
    let preview = dir.join("preview");
    let shard0 = sharded.join("shard-0-of-2.jsonl");
    let o = compactor(&[
        "merge",
        "--partial",
        "--boundaries",
        s(&shard0),
        "--out",
        s(&preview),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("--boundaries with --partial") && e.contains("needs every cell"),
        "{e}"
    );
    assert!(!preview.exists());
    // Without --partial, the missing cells are named as before.
    let o = compactor(&["merge", "--boundaries", s(&shard0), "--out", s(&preview)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("cells missing"), "{}", stderr(&o));
    assert!(!preview.exists());
    // A plain merge lists no boundary files (none were written).
    let plain = dir.join("plain");
    ok_or_warn(&compactor(&[
        "merge",
        s(&sharded),
        "--out",
        s(&plain),
        "--quiet",
    ]));
    let listed = listed_files(&plain);
    assert!(
        BOUNDARY_FILES
            .iter()
            .all(|f| !listed.iter().any(|l| l == f)),
        "{listed:?}"
    );
}

/// `merge --boundaries` reads the map's scenario again: a scenario file that is gone or whose
/// values were edited since the shards ran, and shards of a sweep, are refused with the file or
/// flag named, and no file is written.
#[test]
fn merge_boundaries_refuses_a_changed_scenario_and_sweeps() {
    let dir = tmp_dir("merge-bad");
    let toml = dir.join("plate.toml");
    let text = read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/frame1.toml"
    ));
    std::fs::write(&toml, &text).unwrap();
    let map = |out: &Path, extra: &[&str]| {
        ok_or_warn(
            &map_cmd()
                .scenario(s(&toml))
                .freq("44,47")
                .load("0")
                .max_periods("300")
                .quiet()
                .out(s(out))
                .args(extra)
                .run(),
        );
    };
    let (plain, swept) = (dir.join("plain"), dir.join("swept"));
    map(&plain, &["--shard", "0/1"]);
    map(&swept, &["--shard", "0/1", "--sweep", "up"]);
    let out = dir.join("out");
    let merge = |from: &Path| compactor(&["merge", "--boundaries", s(from), "--out", s(&out)]);

    let o = merge(&swept);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--boundaries needs a map without sweeps"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());

    // A value edited since (a comment is no change of the map).
    let edited = String::from_utf8(text.clone()).unwrap().replacen(
        "eccentricity_m = 0.032",
        "eccentricity_m = 0.033",
        1,
    );
    assert!(edited.contains("0.033"));
    std::fs::write(&toml, &edited).unwrap();
    let o = merge(&plain);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("--boundaries") && e.contains(s(&toml)) && e.contains("changed since"),
        "{e}"
    );
    assert!(!out.exists());

    // Gone.
    std::fs::remove_file(&toml).unwrap();
    let o = merge(&plain);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains(s(&toml)) && e.contains("cannot read"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(!out.exists());

    // Back as it was: the merge refines (two cells, one boundary at most).
    std::fs::write(&toml, &text).unwrap();
    let o = merge(&plain);
    ok_or_warn(&o);
    assert!(out.join("boundaries.csv").is_file());
}

/// A map made again without `--boundaries` in the directory of one made with them takes the old
/// boundary files away (they would describe the earlier run beside the new `map.json`), says so,
/// and leaves what the earlier map did not write (the journal, a user's notes, their copies of
/// its pictures). In a directory without a map, a file of the same name as one of ours is the
/// user's: it stays.
#[test]
fn a_map_without_boundaries_removes_the_boundary_files_of_an_earlier_one() {
    let dir = tmp_dir("stale");
    let fresh = dir.join("fresh");
    std::fs::create_dir_all(&fresh).unwrap();
    std::fs::write(fresh.join("boundaries.csv"), b"my own").unwrap();
    ok_or_warn(&small().args(&["--quiet", "--out", s(&fresh)]).run());
    assert_eq!(read(fresh.join("boundaries.csv")), b"my own");

    let dir = dir.join("again");
    ok_or_warn(
        &small()
            .args(&["--boundaries", "--quiet", "--out", s(&dir)])
            .run(),
    );
    for f in BOUNDARY_FILES {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let before = read(dir.join("map.csv"));
    for own in ["notes.txt", "modes-mine.png", "modes-1.png"] {
        std::fs::write(dir.join(own), b"mine").unwrap();
    }
    let o = small().args(&["--out", s(&dir)]).run();
    ok_or_warn(&o);
    let e = stderr(&o);
    assert!(
        e.contains("removed 3 files of an earlier map")
            && e.contains("boundaries.csv, modes-boundaries.png, modes-boundaries.svg"),
        "{e}"
    );
    for f in BOUNDARY_FILES {
        assert!(!dir.join(f).exists(), "{f} left behind");
    }
    assert!(listed_files(&dir)
        .iter()
        .all(|l| !BOUNDARY_FILES.contains(&l.as_str())));
    for keep in [
        "notes.txt",
        "modes-mine.png",
        "modes-1.png",
        "journal.jsonl",
        "map.json",
        "modes.png",
    ] {
        assert!(dir.join(keep).is_file(), "{keep} is gone");
    }
    assert_eq!(read(dir.join("map.csv")), before);
    // With the table sent elsewhere (`--csv FILE`, or `--csv -` redirected into DIR/map.csv),
    // the directory's map.csv is not taken away.
    let elsewhere = dir.parent().unwrap().join("elsewhere.csv");
    ok_or_warn(
        &small()
            .args(&["--quiet", "--out", s(&dir), "--csv", s(&elsewhere)])
            .run(),
    );
    assert_eq!(read(dir.join("map.csv")), before);
    assert_eq!(read(&elsewhere), before);
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

/// A change between two classified points: where, and the labels (mode, period) on its sides.
#[derive(Debug, Clone, PartialEq)]
struct Change {
    bracket: [f64; 2],
    below: (String, String),
    above: (String, String),
}

/// The label changes of a map along frequency (one load): neighbouring cells that differ.
fn scan_changes(map_csv: PathBuf) -> Vec<Change> {
    let cells = rows(map_csv);
    cells
        .windows(2)
        .filter(|w| (&w[0]["mode"], &w[0]["period"]) != (&w[1]["mode"], &w[1]["period"]))
        .map(|w| Change {
            bracket: [f(&w[0], "freq_hz"), f(&w[1], "freq_hz")],
            below: (w[0]["mode"].clone(), w[0]["period"].clone()),
            above: (w[1]["mode"].clone(), w[1]["period"].clone()),
        })
        .collect()
}

/// The same change seen by two searches of spacing `h`: the same labels, and brackets no more
/// than one spacing apart (each search places it between its own two points).
fn near(a: &Change, b: &Change, h: f64) -> bool {
    a.below == b.below
        && a.above == b.above
        && a.bracket[0] <= b.bracket[1] + h + 1e-9
        && b.bracket[0] <= a.bracket[1] + h + 1e-9
}

/// Every mode change inside a bracket of neighbouring cells is listed, not one per pair. Frame 1
/// at 0 kg, cells 0.5 Hz apart: from 51.5 Hz (double jump) to 52 Hz (period 10) the motion
/// passes through chaos and a torus, from 65 to 65.5 Hz chaos gives way to the double jump
/// twice, from 65.5 to 66 Hz a period doubling is followed by chaos, and from 57.25 to 57.75 Hz
/// period 5 doubles twice before chaos. Every bracket lists more than one change, chained from
/// the lower cell's label to the upper one's, and each change's two sides, classified again,
/// are the labels it names. A bracket said to be resolved lists exactly the changes an
/// independent scan of the classifier at 0.01 Hz shows (the same labels, brackets within one
/// spacing); one that is not says why, in the file and on stderr.
#[test]
fn every_change_inside_a_bracket_is_listed_as_a_fine_scan_shows_it() {
    let dir = tmp_dir("inside");
    let map = |freq: &str, out: &Path, extra: &[&str]| {
        let o = map_cmd()
            .scenario("frame1")
            .load("0")
            .freq(freq)
            .args(extra)
            .out(s(out))
            .run();
        ok_or_warn(&o);
        o
    };
    let label =
        |r: &std::collections::HashMap<String, String>| (r["mode"].clone(), r["period"].clone());
    let (mut listed, mut matched, mut flagged) = (Vec::new(), 0, 0);
    for cells in ["51.5,52", "65..66:0.5", "57.25,57.75"] {
        let out = dir.join(format!("map-{cells}"));
        let o = map(cells, &out, &["--boundaries"]);
        let found = rows(out.join("boundaries.csv"));
        let cells = rows(out.join("map.csv"));
        let mut flagged_here = false;
        for pair in cells.windows(2) {
            let (lo, hi) = (f(&pair[0], "freq_hz"), f(&pair[1], "freq_hz"));
            let here: Vec<_> = found
                .iter()
                .filter(|r| f(r, "freq_hz_below") == lo)
                .collect();
            let mine: Vec<Change> = here
                .iter()
                .map(|r| Change {
                    bracket: [f(r, "bracket_lo_freq_hz"), f(r, "bracket_hi_freq_hz")],
                    below: (r["mode_below"].clone(), r["period_below"].clone()),
                    above: (r["mode_above"].clone(), r["period_above"].clone()),
                })
                .collect();
            assert!(mine.len() > 1, "{lo}..{hi} Hz: {mine:?}");
            assert_eq!(mine[0].below, label(&pair[0]));
            assert_eq!(mine.last().unwrap().above, label(&pair[1]));
            for w in mine.windows(2) {
                assert_eq!(w[0].above, w[1].below, "{w:?}");
                assert!(w[0].bracket[1] <= w[1].bracket[0], "{w:?}");
            }
            for r in &here {
                let at = f(r, "boundary_freq_hz");
                assert!(f(r, "bracket_lo_freq_hz") <= at && at <= f(r, "bracket_hi_freq_hz"));
                assert_eq!(r["changes_in_bracket"], here.len().to_string());
                assert_eq!(r["resolved"], here[0]["resolved"]);
                assert_eq!(r["note"], here[0]["note"]);
            }
            if here[0]["resolved"] == "true" {
                assert_eq!(here[0]["note"], "");
                let fine = dir.join(format!("scan-{lo}"));
                map(&format!("{lo}..{hi}:0.01"), &fine, &["--quiet"]);
                let theirs = scan_changes(fine.join("map.csv"));
                assert_eq!(theirs.len(), mine.len(), "{theirs:#?}\n{mine:#?}");
                for (m, t) in mine.iter().zip(&theirs) {
                    assert!(near(m, t, 0.01), "{lo}..{hi} Hz: {m:?} vs the scan's {t:?}");
                    assert!(m.bracket[1] - m.bracket[0] <= 0.01 + 1e-9, "{m:?}");
                }
                matched += 1;
            } else {
                assert!(!here[0]["note"].is_empty(), "{lo}..{hi} Hz: no note");
                // Stderr names the first such pair of each map, with its note.
                let e = stderr(&o);
                assert!(
                    e.contains("may hold more changes than boundaries.csv lists"),
                    "{e}"
                );
                if !flagged_here {
                    let first = format!("the first, {lo} to {hi} Hz at m_a_kg = 0");
                    assert!(e.contains(&first) && e.contains(&here[0]["note"]), "{e}");
                }
                flagged_here = true;
                flagged += 1;
            }
            listed.extend(mine);
        }
    }
    assert!(
        matched >= 2 && flagged >= 1,
        "{matched} matched, {flagged} flagged"
    );
    // Both sides of every change, classified again in a map of their own.
    let points: Vec<String> = listed
        .iter()
        .flat_map(|c| c.bracket)
        .map(|x| format!("{x}"))
        .collect();
    let again = dir.join("again");
    map(&points.join(","), &again, &["--quiet"]);
    let by_freq: std::collections::HashMap<String, (String, String)> = rows(again.join("map.csv"))
        .iter()
        .map(|r| (format!("{}", f(r, "freq_hz")), label(r)))
        .collect();
    for c in &listed {
        assert_eq!(by_freq[&format!("{}", c.bracket[0])], c.below, "{c:?}");
        assert_eq!(by_freq[&format!("{}", c.bracket[1])], c.above, "{c:?}");
    }
}
