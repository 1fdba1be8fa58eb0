//! `-` as the output of a command's main table: `--csv -` puts map.csv, forces.csv or
//! timeseries.csv on stdout, byte for byte the file a normal run writes, with nothing else on
//! stdout (messages on stderr) and the table not also left in --out.

use std::process::Output;

use crate::common::{compactor, s, small_map};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("pipes", tag)
}

fn ok(o: &Output) {
    assert!(
        matches!(o.status.code(), Some(0) | Some(3)),
        "status {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn map_csv_to_stdout_is_the_file_and_nothing_else() {
    let dir = tmp_dir("map");
    let (a, b) = (dir.join("a"), dir.join("b"));
    ok(&small_map().out(s(&a)).run());
    let o = small_map().out(s(&b)).arg("--csv", "-").run();
    ok(&o);
    assert_eq!(o.stdout, std::fs::read(a.join("map.csv")).unwrap());
    assert!(
        !b.join("map.csv").exists(),
        "the table went to stdout instead"
    );
    assert!(b.join("map.json").is_file() && b.join("map.html").is_file());
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(b.join("map.json")).unwrap()).unwrap();
    let files: Vec<&str> = json["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert!(!files.contains(&"map.csv"), "{files:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("map.csv to stdout"), "{err}");
    // A path works as well; a shard has no table to give.
    let c = dir.join("c.csv");
    ok(&small_map()
        .args(&["--out", s(&b), "--csv", s(&c), "--quiet"])
        .run());
    assert_eq!(
        std::fs::read(&c).unwrap(),
        std::fs::read(a.join("map.csv")).unwrap()
    );
    let o = small_map()
        .args(&["--out", s(&b), "--csv", "-", "--shard", "0/2"])
        .run();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn forces_and_timeseries_to_stdout_are_the_files() {
    let dir = tmp_dir("forces");
    let rec = dir.join("rec.csv");
    let layout = crate::common::synth_frame1(&rec, "csv", "1.5");
    let (a, b) = (dir.join("fa"), dir.join("fb"));
    let forces = ["field", "forces", s(&rec), "--layout", s(&layout)];
    let mut args = forces.to_vec();
    args.extend(["--out", s(&a)]);
    let plain = compactor(&args);
    ok(&plain);
    let mut args = forces.to_vec();
    args.extend(["--out", s(&b), "--csv", "-"]);
    let o = compactor(&args);
    ok(&o);
    assert_eq!(o.stdout, std::fs::read(a.join("forces.csv")).unwrap());
    assert!(!b.join("forces.csv").exists() && b.join("forces.png").is_file());
    // The report that a plain run prints on stdout is on stderr now.
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("ring offset") && err.contains("mode timeline"),
        "{err}"
    );

    let (sa, sb) = (dir.join("sa"), dir.join("sb"));
    let sim = ["simulate", "--scenario", "frame1", "--periods", "20"];
    let mut args = sim.to_vec();
    args.extend(["--out", s(&sa)]);
    ok(&compactor(&args));
    let mut args = sim.to_vec();
    args.extend(["--out", s(&sb), "--csv", "-"]);
    let o = compactor(&args);
    ok(&o);
    assert_eq!(o.stdout, std::fs::read(sa.join("timeseries.csv")).unwrap());
    assert!(!sb.join("timeseries.csv").exists() && sb.join("summary.json").is_file());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("rows to stdout"), "{err}");
}
