//! Issue 11 as a user meets it: `compactor bifurcation` continues the orbits and marks their
//! period doublings, and `compactor map --boundaries` puts the map's boundary at the same place.

use std::path::{Path, PathBuf};

use crate::common::compactor;

fn tmp_dir(tag: &str) -> PathBuf {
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

fn read(p: impl AsRef<Path>) -> Vec<u8> {
    std::fs::read(p.as_ref()).unwrap_or_else(|e| panic!("{}: {e}", p.as_ref().display()))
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
    let o = compactor(&[
        "map",
        "--scenario",
        "frame1",
        "--load",
        "350",
        "--freq",
        "44..50:0.5",
        "--boundaries",
        "--quiet",
        "--out",
        map.to_str().unwrap(),
    ]);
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
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--boundaries` refuses what it cannot do, with the reason.
#[test]
fn boundaries_refuse_shards_and_sweeps() {
    let dir = tmp_dir("refuse");
    for extra in [&["--shard", "0/2"][..], &["--sweep", "up"]] {
        let mut args = vec![
            "map",
            "--freq",
            "44..46",
            "--load",
            "0",
            "--boundaries",
            "--out",
        ];
        args.push(dir.to_str().unwrap());
        args.extend_from_slice(extra);
        let o = compactor(&args);
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("--boundaries needs the whole map"), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
