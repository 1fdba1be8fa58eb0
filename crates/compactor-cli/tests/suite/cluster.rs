//! Cluster arrays and previews: `compactor map --shard auto` under the array variables of
//! Slurm, Kubernetes and AWS Batch, `compactor merge --partial`, `compactor map --dry-run`.
//!
//! The maps are small (8 cells, short runs) so the file runs in seconds.

use std::path::Path;
use std::process::Output;

use crate::common::{command, small_map, stderr, stdout};

/// The array variables of every engine, removed from each child so a test run inside a Slurm
/// job (or a pod) sees only what the test sets.
const ENGINE_VARS: [&str; 6] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_STEP",
    "JOB_COMPLETION_INDEX",
    "AWS_BATCH_JOB_ARRAY_INDEX",
];

fn compactor_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = command();
    for v in ENGINE_VARS {
        c.env_remove(v);
    }
    c.envs(env.iter().copied());
    c.args(args).output().expect("the compactor binary runs")
}

fn compactor(args: &[&str]) -> Output {
    compactor_env(args, &[])
}

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("cluster", tag)
}

/// The small frame-1 map (4 frequencies x 2 loads, short runs) into `dir`.
fn map_in(dir: &Path, extra: &[&str], env: &[(&str, &str)]) -> Output {
    let args = small_map().out(dir.to_str().unwrap()).args(extra);
    compactor_env(&args.to_args(), env)
}

fn ok_or_warn(o: &Output) {
    assert!(
        matches!(o.status.code(), Some(0) | Some(3)),
        "status {:?}: {}",
        o.status.code(),
        stderr(o)
    );
}

fn read(p: impl AsRef<Path>) -> Vec<u8> {
    std::fs::read(p.as_ref()).unwrap_or_else(|e| panic!("{}: {e}", p.as_ref().display()))
}

#[test]
fn shard_auto_under_each_engine_merges_into_the_single_run() {
    let dir = tmp_dir("auto");
    let single = dir.join("single");
    ok_or_warn(&map_in(&single, &["--quiet"], &[]));

    // Slurm, counted from 1 (--array=1-3): the shard is the position in the array.
    let slurm = dir.join("slurm");
    for id in ["1", "2", "3"] {
        let o = map_in(
            &slurm,
            &["--shard", "auto"],
            &[
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ],
        );
        ok_or_warn(&o);
        let k: usize = id.parse::<usize>().unwrap() - 1;
        assert!(
            stderr(&o).contains(&format!("shard: {k}/3 (SLURM_ARRAY_TASK_ID={id}")),
            "{}",
            stderr(&o)
        );
        assert!(slurm.join(format!("shard-{k}-of-3.jsonl")).is_file());
    }
    // Kubernetes Indexed Job and AWS Batch: the index with --shards N.
    let k8s = dir.join("k8s");
    let aws = dir.join("aws");
    for k in ["0", "1"] {
        let o = map_in(
            &k8s,
            &["--shard", "auto", "--shards", "2", "--quiet"],
            &[("JOB_COMPLETION_INDEX", k)],
        );
        ok_or_warn(&o);
        let o = map_in(
            &aws,
            &["--shard", "auto", "--shards", "2", "--quiet"],
            &[("AWS_BATCH_JOB_ARRAY_INDEX", k)],
        );
        ok_or_warn(&o);
    }
    for (sharded, n) in [(&slurm, 3), (&k8s, 2), (&aws, 2)] {
        let merged = sharded.join("merged");
        let o = compactor(&[
            "merge",
            sharded.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
            "--quiet",
        ]);
        ok_or_warn(&o);
        assert_eq!(
            read(single.join("map.csv")),
            read(merged.join("map.csv")),
            "{n} shards from {}",
            sharded.display()
        );
    }
}

#[test]
fn shard_auto_without_an_engine_names_the_variables_and_writes_nothing() {
    let dir = tmp_dir("noengine");
    let out = dir.join("m");
    let o = map_in(&out, &["--shard", "auto"], &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "JOB_COMPLETION_INDEX",
        "AWS_BATCH_JOB_ARRAY_INDEX",
    ] {
        assert!(e.contains(v), "{v} not named: {e}");
    }
    assert!(
        !out.exists(),
        "nothing is created before the shard is known"
    );
    // An index beyond the count is refused with the range.
    let o = map_in(
        &out,
        &["--shard", "auto", "--shards", "2"],
        &[("JOB_COMPLETION_INDEX", "2")],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("expected 0 to 1"), "{}", stderr(&o));
    // --shards without --shard is a usage error.
    let o = map_in(&out, &["--shards", "2"], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn dry_run_counts_cells_per_shard_times_a_sample_and_writes_nothing() {
    let dir = tmp_dir("dry");
    let out = dir.join("m");
    // Every cell sampled: the estimate is the measured total, without an error bar.
    let o = map_in(&out, &["--dry-run", "--sample", "8", "--shards", "3"], &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("map: 8 cells (4 x 2"), "{text}");
    assert!(text.contains("shards: 3, 2 or 3 cells each"), "{text}");
    assert!(text.contains("sample: 8 of 8 cells classified"), "{text}");
    assert!(text.contains("(every cell was sampled)"), "{text}");
    assert!(!out.exists(), "a dry run creates nothing");

    // A sample of 3: an error bar; the shard count from Slurm's variables.
    let o = map_in(
        &out,
        &["--dry-run", "--sample", "3", "--shard", "auto"],
        &[
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "16"),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("sample: 3 of 8 cells"), "{text}");
    assert!(text.contains("two standard errors"), "{text}");
    assert!(text.contains("shards: 16, 0 or 1 cells each"), "{text}");
    assert!(
        text.contains("8 of the 16 shards would have no cell"),
        "{text}"
    );
    assert!(!out.exists(), "a dry run creates nothing");

    // A sweep map: shards are whole frequency lines of 4 cells, both directions.
    let o = map_in(
        &out,
        &[
            "--dry-run",
            "--sample",
            "2",
            "--shards",
            "2",
            "--sweep",
            "both",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("map: 16 cells"), "{text}");
    assert!(
        text.contains("shards: 2, 8 cells each (whole lines of 4 frequencies)"),
        "{text}"
    );
}

#[test]
fn merge_partial_previews_an_unfinished_map_marked_as_partial() {
    let dir = tmp_dir("partial");
    let sh = dir.join("sh");
    ok_or_warn(&map_in(&sh, &["--shard", "0/3", "--quiet"], &[]));
    let s = sh.to_str().unwrap();
    // The normal merge refuses, as before.
    let o = compactor(&["merge", s, "--out", s]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("5 of 8 cells missing"),
        "{}",
        stderr(&o)
    );
    assert!(!sh.join("map.csv").exists());

    let o = compactor(&["merge", "--partial", s, "--out", s]);
    ok_or_warn(&o);
    assert!(
        stderr(&o).contains("partial: 3 of 8 cells computed, 5 not computed yet"),
        "{}",
        stderr(&o)
    );
    let csv = String::from_utf8(read(sh.join("map.csv"))).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 8, "{csv}");
    for (i, r) in rows.iter().enumerate() {
        // Shard 0 of 3 holds cells 0, 3 and 6.
        let computed = i % 3 == 0;
        assert_eq!(r[2] == "not_computed", !computed, "row {i}: {r:?}");
        assert_eq!(r.last().unwrap(), &i.to_string());
        if !computed {
            assert!(
                r[3..r.len() - 1].iter().all(|f| f.is_empty()),
                "row {i}: {r:?}"
            );
        }
    }
    let json: serde_json::Value = serde_json::from_slice(&read(sh.join("map.json"))).unwrap();
    assert_eq!(json["partial"], true);
    assert_eq!(json["cells"], 8);
    assert_eq!(json["cells_not_computed"], 5);
    let svg = String::from_utf8(read(sh.join("modes.svg"))).unwrap();
    assert!(svg.contains("PARTIAL (3 of 8 cells)") && svg.contains("not computed"));
    // The not-computed grey is in the picture: 5 cells of it.
    let png = image::open(sh.join("modes.png")).unwrap().to_rgb8();
    assert!(png.pixels().any(|p| p.0 == [0x70, 0x70, 0x70]));

    // The whole map computed into the same directory replaces the preview.
    let o = map_in(&sh, &[], &[]);
    ok_or_warn(&o);
    assert!(
        stderr(&o).contains("partial preview of this map"),
        "{}",
        stderr(&o)
    );
    let json: serde_json::Value = serde_json::from_slice(&read(sh.join("map.json"))).unwrap();
    assert_eq!(json["partial"], false);
    assert_eq!(json["cells_not_computed"], 0);
    let csv = String::from_utf8(read(sh.join("map.csv"))).unwrap();
    assert!(!csv.contains("not_computed"));

    // A single run in progress: its journal.jsonl, cut after 2 cells, previews too.
    let single = dir.join("single");
    ok_or_warn(&map_in(&single, &["--quiet"], &[]));
    let journal = String::from_utf8(read(single.join("journal.jsonl"))).unwrap();
    let cut = dir.join("cut");
    std::fs::create_dir_all(&cut).unwrap();
    let kept: Vec<&str> = journal.lines().take(3).collect();
    std::fs::write(cut.join("journal.jsonl"), kept.join("\n") + "\n").unwrap();
    let preview = dir.join("preview");
    let o = compactor(&[
        "merge",
        "--partial",
        cut.to_str().unwrap(),
        "--out",
        preview.to_str().unwrap(),
    ]);
    ok_or_warn(&o);
    let json: serde_json::Value = serde_json::from_slice(&read(preview.join("map.json"))).unwrap();
    assert_eq!(json["cells_not_computed"], 6);

    // --partial on a finished map writes the finished map (it once titled it PARTIAL, 8 of 8
    // cells, over the map's own files).
    let s = single.to_str().unwrap();
    let o = compactor(&["merge", "--partial", s, "--out", s]);
    ok_or_warn(&o);
    assert!(
        stderr(&o).contains("--partial: all 8 cells are computed, so this is the finished map"),
        "{}",
        stderr(&o)
    );
    let json: serde_json::Value = serde_json::from_slice(&read(single.join("map.json"))).unwrap();
    assert_eq!(json["partial"], false);
    let svg = String::from_utf8(read(single.join("modes.svg"))).unwrap();
    assert!(!svg.contains("PARTIAL"));
}
