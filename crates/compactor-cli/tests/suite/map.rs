//! `compactor map`, `merge` and `bifurcation` as a user runs them: byte-identical maps across
//! thread counts, resume and shards; failed cells recorded; flags named in errors.
//!
//! Grids are small and `--max-periods` low so the whole file runs in seconds.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::{compactor, map_cmd, small_map, stderr};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("map", tag)
}

/// The small frame-1 map (4 frequencies x 2 loads, short runs) into `dir`, quiet.
fn map_in(dir: &Path, extra: &[&str]) -> Output {
    small_map()
        .quiet()
        .out(dir.to_str().unwrap())
        .args(extra)
        .run()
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
fn one_and_two_threads_give_the_same_bytes_and_all_files() {
    let dir = tmp_dir("threads");
    let (a, b) = (dir.join("a"), dir.join("b"));
    ok_or_warn(&map_in(&a, &["--threads", "1"]));
    ok_or_warn(&map_in(&b, &["--threads", "2"]));
    assert_eq!(read(a.join("map.csv")), read(b.join("map.csv")));
    for f in [
        "map.json",
        "modes.png",
        "modes.svg",
        "peak_force.png",
        "peak_force.svg",
        "journal.jsonl",
    ] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
    let csv = String::from_utf8(read(a.join("map.csv"))).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 8, "{csv}");
    assert!(lines[0].starts_with("freq_hz,m_a_kg,mode,period,touchdowns,peak_force_n,"));
    assert!(lines[1].starts_with("44,0,") && lines[8].starts_with("53,500,"));
    let json: serde_json::Value = serde_json::from_slice(&read(a.join("map.json"))).unwrap();
    assert_eq!(json["cells"], 8);
    assert_eq!(json["run"]["threads"], 1);
    assert_eq!(json["scenario"]["name"], "frame1");
}

#[test]
fn resume_after_a_kill_gives_the_same_map() {
    let dir = tmp_dir("resume");
    let (full, cut) = (dir.join("full"), dir.join("cut"));
    ok_or_warn(&map_in(&full, &[]));
    // The interrupted run: the journal keeps its header and half of the cells, plus a torn line.
    let journal = String::from_utf8(read(full.join("journal.jsonl"))).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    assert_eq!(lines.len(), 1 + 8);
    std::fs::create_dir_all(&cut).unwrap();
    let mut kept = lines[..1 + 4].join("\n");
    kept.push_str("\n{\"cell\":3,\"mo");
    std::fs::write(cut.join("journal.jsonl"), kept).unwrap();

    // Without --resume the journal is not thrown away.
    let o = map_in(&cut, &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));

    let o = map_in(&cut, &["--resume"]);
    ok_or_warn(&o);
    assert_eq!(read(full.join("map.csv")), read(cut.join("map.csv")));
    let json: serde_json::Value = serde_json::from_slice(&read(cut.join("map.json"))).unwrap();
    assert_eq!(
        json["run"]["cells_computed"], 4,
        "only the missing cells ran"
    );
    let resumed = String::from_utf8(read(cut.join("journal.jsonl"))).unwrap();
    assert_eq!(resumed.lines().count(), 1 + 8, "torn line cut:\n{resumed}");

    // A different map refuses the journal and says what differs.
    let o = map_cmd()
        .scenario("frame1")
        .freq("44..53:3")
        .max_periods("300")
        .out(cut.to_str().unwrap())
        .flag("--resume")
        .run();
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("different map") && e.contains("axes"), "{e}");
}

#[test]
fn shards_merge_into_the_same_map() {
    let dir = tmp_dir("shards");
    let (single, sharded, merged) = (dir.join("single"), dir.join("sh"), dir.join("merged"));
    ok_or_warn(&map_in(&single, &[]));
    for k in ["0/3", "1/3", "2/3"] {
        let o = map_in(&sharded, &["--shard", k]);
        ok_or_warn(&o);
    }
    assert!(
        !sharded.join("map.csv").exists(),
        "a shard writes only its shard file"
    );
    let s = sharded.to_str().unwrap();
    let m = merged.to_str().unwrap();
    let o = compactor(&["merge", s, "--out", m, "--quiet"]);
    ok_or_warn(&o);
    assert_eq!(read(single.join("map.csv")), read(merged.join("map.csv")));
    assert!(merged.join("modes.png").is_file() && merged.join("map.json").is_file());

    // A missing shard is named.
    let only: Vec<String> = ["shard-0-of-3.jsonl", "shard-2-of-3.jsonl"]
        .iter()
        .map(|f| sharded.join(f).to_str().unwrap().to_string())
        .collect();
    let o = compactor(&["merge", &only[0], &only[1], "--out", m]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("missing") && e.contains("shard 1/3"), "{e}");

    // A shard of another map is refused.
    let other = dir.join("other");
    let o = map_cmd()
        .scenario("frame1")
        .freq("44..53:3")
        .load("0,500")
        .max_periods("250")
        .arg("--shard", "1/3")
        .quiet()
        .out(other.to_str().unwrap())
        .run();
    ok_or_warn(&o);
    let o = compactor(&[
        "merge",
        &only[0],
        other.join("shard-1-of-3.jsonl").to_str().unwrap(),
        &only[1],
        "--out",
        m,
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("different maps") && e.contains("--max-periods"),
        "{e}"
    );

    // The same shard twice: duplicate cells, named.
    let dup = dir.join("dup");
    std::fs::create_dir_all(&dup).unwrap();
    std::fs::copy(
        sharded.join("shard-1-of-3.jsonl"),
        dup.join("shard-1-of-3.jsonl"),
    )
    .unwrap();
    let o = compactor(&["merge", s, dup.to_str().unwrap(), "--out", m]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("duplicate cells") && stderr(&o).contains("cell 1"));
}

#[test]
fn a_failed_cell_is_recorded_and_the_map_goes_on() {
    // 30 Hz under 3000 kg needs about 120 step attempts a period (continuous contact): with a
    // budget of 100 those cells fail, the others do not. (A negative stiffness made cells fail
    // here once; it is now refused before any cell runs.)
    let dir = tmp_dir("failed");
    let o = map_cmd()
        .scenario("frame1")
        .freq("30,50")
        .load("250,3000")
        .arg("--soil-stiffness", "4e7,5.7e7")
        .arg("--max-steps-per-period", "100")
        .max_periods("200")
        .out(dir.to_str().unwrap())
        .run();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("2 cells failed") && e.contains("step budget of 100 steps per exciter period"),
        "{e}"
    );
    let csv = String::from_utf8(read(dir.join("map.csv"))).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 8);
    for r in &rows {
        let failed = r.starts_with("30,3000,");
        assert_eq!(r.contains(",failed,"), failed, "{r}");
        if failed {
            assert!(r.contains("max_steps_per_period"), "{r}");
        }
    }
    for f in ["modes-k0.png", "modes-k1.svg", "peak_force-k1.png"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn bad_ranges_and_flags_name_the_flag() {
    // An --out in the temporary directory, so a wrongly accepted command writes nothing here.
    let dir = tmp_dir("bad");
    let out = dir.to_str().unwrap();
    for (args, says) in [
        (vec!["--freq", "60..30"], "--freq"),
        (vec!["--freq", "30..60", "--load", "0..x"], "--load"),
        (vec!["--freq", "30..60", "--shard", "8/8"], "--shard"),
        (vec!["--freq", "30..60", "--axis", "m_f"], "--axis"),
        // Values that parse but make no model, and a step longer than its range: refused
        // before any cell runs (every cell failed, or one value was mapped, with exit 0 or 3).
        (
            vec!["--freq", "-10..10:5"],
            "--freq -10: exciter.freq_hz = -10",
        ),
        (vec!["--freq", "50", "--load", "-100"], "--load -100"),
        (
            vec!["--freq", "50", "--soil-stiffness", "0,1e7"],
            "--soil-stiffness 0",
        ),
        (vec!["--freq", "50", "--rtol", "2"], "--rtol"),
        (
            vec!["--freq", "30..60:100"],
            "the step is longer than the range",
        ),
        (
            vec!["--freq", "30..60", "--soil-stiffness", "log:0..1/3"],
            "--soil-stiffness",
        ),
    ] {
        let o = map_cmd().scenario("frame1").out(out).args(&args).run();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(says), "{args:?}: {e}");
    }
    // A step giving too many values is refused when the range is parsed: a usage error.
    let o = map_cmd()
        .scenario("frame1")
        .freq("30..60:1e-6")
        .out(out)
        .run();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--freq"), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("more than the 100000"),
        "{}",
        stderr(&o)
    );
    // Errors found after parsing: exit 1, still naming the flag.
    let o = map_cmd()
        .scenario("frame1")
        .freq("30")
        .arg("--axis", "machine.no_such_key=1,2")
        .out(out)
        .run();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--axis machine.no_such_key"),
        "{}",
        stderr(&o)
    );
    // A paper symbol after its section is the key a standard axis covers (these ran, with the
    // columns saying one mass, stiffness or frequency and every cell computed at another), and
    // a symbol after another section is no alias at all.
    for (axis, says) in [
        ("load.m_a=0,1000", "--axis load.m_a: use --load"),
        ("soil.k_e=1e7,2e7", "--axis soil.k_e: use --soil-stiffness"),
        ("exciter.f=30,40", "--axis exciter.f: use --freq"),
        ("soil.f=30,40", "unknown field `f`"),
    ] {
        let o = map_cmd()
            .scenario("frame1")
            .freq("50")
            .arg("--axis", axis)
            .out(out)
            .run();
        assert_eq!(o.status.code(), Some(1), "{axis}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{axis}: {}", stderr(&o));
    }
}

#[test]
fn scenario_value_axis_and_sweep_both() {
    let dir = tmp_dir("axis");
    let o = map_cmd()
        .scenario("frame1")
        .freq("44,47")
        .arg("--axis", "m_f=300,385")
        .max_periods("200")
        .arg("--sweep", "both")
        .quiet()
        .out(dir.to_str().unwrap())
        .run();
    ok_or_warn(&o);
    let csv = String::from_utf8(read(dir.join("map.csv"))).unwrap();
    let head = csv.lines().next().unwrap();
    assert!(head.starts_with("freq_hz,m_a_kg,m_f,sweep,mode,"), "{head}");
    assert_eq!(csv.lines().count(), 1 + 2 * 4);
    for f in [
        "modes-up-x0-1.png",
        "modes-down-x0-0.svg",
        "hysteresis-x0-1.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn bifurcation_writes_csv_and_picture() {
    let dir = tmp_dir("bif");
    let o = compactor(&[
        "bifurcation",
        "--scenario",
        "frame1",
        "--freq",
        "45..50:2.5",
        "--m-a",
        "250",
        "--transient",
        "30",
        "--samples",
        "4",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = String::from_utf8(read(dir.join("bifurcation.csv"))).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "freq_hz,sweep,sample,peak_force_n,v1_m_s,error,scenario,overrides"
    );
    assert_eq!(lines.len(), 1 + 3 * 2 * 4, "{csv}");
    assert!(lines[1].starts_with("45,up,0,") && lines[13].starts_with("50,down,0,"));
    let svg = String::from_utf8(read(dir.join("bifurcation.svg"))).unwrap();
    assert!(svg.contains("sweep up") && svg.contains("sweep down") && svg.contains("f [Hz]"));
    assert!(dir.join("bifurcation.png").is_file());
    // A second diagram into the same directory says that it replaces the first; a single
    // frequency is no diagram (it wrote an empty one with exit status 0).
    let again = |freq: &str| {
        compactor(&[
            "bifurcation",
            "--scenario",
            "frame1",
            "--freq",
            freq,
            "--samples",
            "2",
            "--no-continuation",
            "--out",
            dir.to_str().unwrap(),
        ])
    };
    let o = again("45,50");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("held an earlier bifurcation diagram: replaced"),
        "{}",
        stderr(&o)
    );
    let o = again("51");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--freq 51: a bifurcation diagram needs at least two frequencies"),
        "{}",
        stderr(&o)
    );
}

/// Bounded resources: a 1e9-cell map, a range like `30..60/1e12`, `--threads 100000` and
/// `--max-periods` not above `--transient` are each refused before any cell is allocated, with
/// the flag and the accepted range.
#[test]
fn huge_maps_absurd_counts_threads_and_periods_are_refused() {
    let dir = tmp_dir("bounds");
    let out = dir.join("m");
    let out = out.to_str().unwrap();
    let o = map_cmd()
        .freq("0..99999/100000")
        .load("0..99999/10000")
        .out(out)
        .run();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    for needle in [
        "1000000000 cells",
        "100000 x 10000",
        "10000000",
        "--shard K/N",
        "N >= 100",
    ] {
        assert!(e.contains(needle), "`{needle}` missing: {e}");
    }
    assert!(!e.contains("panicked") && !e.contains("backtrace"), "{e}");
    assert!(!Path::new(out).join("journal.jsonl").exists());
    // A shard of the same map that holds less than the limit is accepted (only parsed here:
    // --max-periods 1 is then refused, which shows the cell count passed).
    let o = map_cmd()
        .freq("0..99999/100000")
        .load("0..99999/10000")
        .arg("--shard", "0/1000")
        .max_periods("1")
        .out(out)
        .run();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--max-periods 1"), "{}", stderr(&o));

    for (args, says) in [
        (vec!["--freq", "30..60/1e12"], "more than the 100000"),
        (
            vec!["--freq", "30", "--threads", "100000"],
            "100000 threads is more than",
        ),
        (
            vec!["--freq", "30", "--max-periods", "50"],
            "--max-periods 50 is not above --transient 100 (the default)",
        ),
        (
            vec!["--freq", "30", "--max-periods", "200", "--transient", "200"],
            "--max-periods 200 is not above --transient 200",
        ),
    ] {
        let o = map_cmd().out(out).args(&args).run();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    }
    let o = compactor(&[
        "bifurcation",
        "--freq",
        "20..70:0.01",
        "--samples",
        "10000",
        "--out",
        out,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("5001 frequencies"), "{}", stderr(&o));
    let o = compactor(&[
        "optimize",
        "--freq",
        "30..31",
        "--m-a",
        "0..50",
        "--threads",
        "100000",
        "--out",
        out,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = compactor(&[
        "optimize",
        "--freq",
        "30..31",
        "--m-a",
        "0..50",
        "--max-periods",
        "100",
        "--out",
        out,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--max-periods 100 is not above"),
        "{}",
        stderr(&o)
    );
    assert!(!Path::new(out).exists() || std::fs::read_dir(out).unwrap().next().is_none());
}

/// A second run of a finished map says it computes it again and replaces its files; a map into
/// a directory that holds another map's finished files is refused naming what differs (the
/// classification options, the axes), not with "add --resume", and replaces nothing.
#[test]
fn a_map_into_a_finished_map_says_what_it_will_do() {
    let dir = tmp_dir("finished");
    ok_or_warn(&map_in(&dir, &[]));
    let before = read(dir.join("map.csv"));
    let d = dir.to_str().unwrap();
    let o = small_map().out(d).run();
    ok_or_warn(&o);
    assert!(
        stderr(&o).contains("holds this map, finished: computing it again and replacing its files"),
        "{}",
        stderr(&o)
    );
    assert_eq!(read(dir.join("map.csv")), before);

    let other = map_cmd()
        .freq("44..53:3")
        .load("0,500")
        .max_periods("250")
        .out(d);
    let o = other.run();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("holds a finished map of another map"), "{e}");
    assert!(e.contains("classification options"), "{e}");
    assert!(!e.contains("add --resume"), "{e}");
    assert_eq!(read(dir.join("map.csv")), before, "nothing replaced");
    // Another load axis of as many values: the message shows the values, not only the counts.
    let o = map_cmd()
        .scenario("frame1")
        .freq("44..53:3")
        .load("0,400")
        .max_periods("300")
        .out(d)
        .run();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("axes (m_a_kg 2 values: 0, 500 vs m_a_kg 2 values: 0, 400)"),
        "{}",
        stderr(&o)
    );
    // The same with --resume is refused too, naming what differs.
    let o = other.clone().flag("--resume").run();
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("different map"), "{}", stderr(&o));

    // The files of a merged map (no journal) are not replaced by another map either.
    std::fs::remove_file(dir.join("journal.jsonl")).unwrap();
    let o = other.run();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("holds the files of another map"),
        "{}",
        stderr(&o)
    );
    // ... naming the files to delete (it said "map.json and the map's files").
    let names = files_to_delete(&stderr(&o));
    for n in ["map.json", "map.csv", "map.html"] {
        assert!(names.iter().any(|x| x == n), "{n}: {}", stderr(&o));
    }
    assert!(!names.iter().any(|x| x == "journal.jsonl"), "{names:?}");
}

/// Resuming after editing the scenario file names the edited value as the difference (not two
/// identical descriptions of the file).
#[test]
fn resume_after_editing_the_scenario_file_says_the_file_changed() {
    let dir = tmp_dir("edited");
    let scenario = dir.join("s.toml");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/frame1.toml"),
    )
    .unwrap();
    std::fs::write(&scenario, &text).unwrap();
    let out = dir.join("m");
    let args = map_cmd()
        .scenario(scenario.to_str().unwrap())
        .freq("47,50")
        .max_periods("150")
        .quiet()
        .out(out.to_str().unwrap())
        .flag("--resume");
    ok_or_warn(&args.run());
    // A value, not a comment: a comment is no change of the map (issue 23).
    let edited = text.replacen("eccentricity_m = 0.032", "eccentricity_m = 0.033", 1);
    assert_ne!(edited, text);
    std::fs::write(&scenario, edited).unwrap();
    let o = args.run();
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("s.toml` changed since the journal was written")
            && e.contains("machine.eccentricity_m 0.032 vs 0.033"),
        "{e}"
    );
    assert!(!e.contains("with [] vs"), "{e}");
}

/// An edited or damaged shard record is reported, not merged, and `merge` checks the tool
/// version of every shard.
#[test]
fn merge_reports_edited_records_and_other_tool_versions() {
    use compactor_cli::journal::{CellRecord, MapHeader};
    let dir = tmp_dir("merge-check");
    let sharded = dir.join("sh");
    for k in ["0/2", "1/2"] {
        ok_or_warn(&map_in(&sharded, &["--shard", k]));
    }
    let m = dir.join("merged");
    let shard1 = sharded.join("shard-1-of-2.jsonl");
    let text = String::from_utf8(read(&shard1)).unwrap();
    let merge = || {
        compactor(&[
            "merge",
            sharded.to_str().unwrap(),
            "--out",
            m.to_str().unwrap(),
        ])
    };

    // One figure of one record changed by hand.
    let lines: Vec<&str> = text.lines().collect();
    let edited = lines[2].replacen("\"periods_run\":", "\"periods_run\":1", 1);
    std::fs::write(&shard1, text.replacen(lines[2], &edited, 1)).unwrap();
    let o = merge();
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("shard-1-of-2.jsonl`: line 3") && e.contains("edited or damaged"),
        "{e}"
    );
    assert!(!m.join("map.csv").exists());

    // A shard of another version, with a header that is otherwise intact (and cells tied to
    // it, as that version wrote them).
    let mut h: MapHeader = serde_json::from_str(lines[0]).unwrap();
    h.identity.tool_version = "0.0.1".into();
    h.fingerprint = h.identity.fingerprint();
    let mut other = h.to_line().unwrap() + "\n";
    for l in &lines[1..] {
        let r: CellRecord = serde_json::from_str(l).unwrap();
        other += &(r.to_line(&h.fingerprint).unwrap() + "\n");
    }
    std::fs::write(&shard1, other).unwrap();
    let o = merge();
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("different compactor versions") && e.contains("0.0.1"),
        "{e}"
    );
}

/// `--load 0,2e6` (grams, or a force in N, for kilograms) mapped 2000 t on a plate compactor
/// with exit status 0. The axis value is warned of with its flag, like a scenario value, and
/// the map is computed as asked.
#[test]
fn an_axis_value_that_looks_like_a_unit_slip_is_warned_of() {
    let dir = tmp_dir("axis-slip");
    let out = dir.join("m");
    let o = map_cmd()
        .freq("44,300")
        .load("0,2e6,3e6")
        .max_periods("300")
        .out(out.to_str().unwrap())
        .run();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{e}");
    for want in [
        "warning: --freq 300: exciter.freq_hz = 300: expected an exciter frequency up to 250 Hz",
        "warning: --load 2e6: load.added_mass_kg = 2000000: expected a hold-down mass up to \
         100 000 kg (is it in g, or the force in N? m_a = F/g) (and 1 more value of the axis)",
    ] {
        assert!(e.contains(want), "missing `{want}`:\n{e}");
    }
    assert!(out.join("map.csv").is_file());
    // An --axis of another scenario key is checked the same way.
    let o = map_cmd()
        .freq("44")
        .load("0")
        .arg("--axis", "m_e=20,20000")
        .max_periods("300")
        .out(dir.join("x").to_str().unwrap())
        .run();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{e}");
    assert!(
        e.contains("warning: --axis m_e=20000: machine.eccentric_mass_kg = 20000: expected"),
        "{e}"
    );
    // A force is named as a force.
    let o = map_cmd()
        .freq("44")
        .arg("--load-force", "0,2e6")
        .max_periods("300")
        .out(dir.join("f").to_str().unwrap())
        .run();
    let e = stderr(&o);
    assert!(
        e.contains(
            "warning: --load-force 2e6: a hold-down force of 2e6 N is m_a = 203874 kg: expected \
             a hold-down mass up to 100 000 kg; the map"
        ),
        "{e}"
    );
}

/// The backquoted file names of "delete its files (`a`, `b`) ..." in a refusal.
fn files_to_delete(e: &str) -> Vec<String> {
    let list = e
        .split_once("delete its files (")
        .unwrap_or_else(|| panic!("no list of files to delete in: {e}"))
        .1;
    let list = &list[..list.find(')').unwrap()];
    list.split(", ")
        .map(|n| n.trim_matches('`').to_string())
        .collect()
}

/// A map of `freqs` frequencies at one load, short runs.
fn tiny_map(dir: &Path, freqs: &str) -> Output {
    map_cmd()
        .freq(freqs)
        .load("0")
        .max_periods("300")
        .out(dir.to_str().unwrap())
        .run()
}

/// A finished map in --out, then a larger other map: the refusal called the finished map
/// "unfinished" (it counted the new map's cells) and its advice, delete the journal, led to a
/// second refusal over map.json. Now it says "finished" and names every file to delete, and
/// deleting them lets the new map in.
#[test]
fn a_finished_map_in_out_is_called_finished_and_the_advice_works() {
    let dir = tmp_dir("finished-other");
    ok_or_warn(&tiny_map(&dir, "44,47"));
    let o = tiny_map(&dir, "44,47,50");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("holds a finished map of another map"), "{e}");
    assert!(!e.contains("unfinished"), "{e}");
    let names = files_to_delete(&e);
    for n in ["journal.jsonl", "map.json", "map.csv", "map.html"] {
        assert!(names.iter().any(|x| x == n), "{n} not named: {e}");
    }
    for n in &names {
        std::fs::remove_file(dir.join(n)).unwrap_or_else(|err| panic!("{n}: {err}"));
    }
    assert!(
        crate::common::names(&dir).is_empty(),
        "left: {:?}",
        crate::common::names(&dir)
    );
    let o = tiny_map(&dir, "44,47,50");
    ok_or_warn(&o);
    let csv = String::from_utf8(read(dir.join("map.csv"))).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3);
}

/// An unfinished journal, then a smaller other map: the refusal called it "finished" (the new
/// map's cells were all in it). Now it says unfinished, with the journal's own cell count.
#[test]
fn an_unfinished_map_in_out_is_called_unfinished_and_the_advice_works() {
    let dir = tmp_dir("unfinished-other");
    ok_or_warn(&tiny_map(&dir, "44,47,50"));
    // Interrupted after two of its three cells: the journal alone, its last cell cut.
    let journal = String::from_utf8(read(dir.join("journal.jsonl"))).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    assert_eq!(lines.len(), 1 + 3);
    for n in crate::common::names(&dir) {
        std::fs::remove_file(dir.join(n)).unwrap();
    }
    std::fs::write(dir.join("journal.jsonl"), lines[..3].join("\n") + "\n").unwrap();

    let o = tiny_map(&dir, "44,47");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("holds 2 of the 3 cells of another map, unfinished"),
        "{e}"
    );
    assert_eq!(files_to_delete(&e), ["journal.jsonl"], "{e}");
    std::fs::remove_file(dir.join("journal.jsonl")).unwrap();
    ok_or_warn(&tiny_map(&dir, "44,47"));
}

/// Every `compactor map` example of `map --help` runs, as a --dry-run of one sampled cell (one
/// gave a cone key to frame3, which has no [soil.cone] table), and the help names every
/// bundled scenario (cone-example was left out).
#[test]
fn every_map_example_in_the_help_runs() {
    let o = map_cmd().flag("--help").run();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let help = crate::common::stdout(&o);
    assert!(
        help.contains("frame1, frame2, frame3, cone-example"),
        "{help}"
    );
    let examples: Vec<Vec<&str>> = help
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("compactor map --"))
        // The words before a gloss in two spaces, `(continue after Ctrl-C)`.
        .map(|l| {
            l.split("  ")
                .next()
                .unwrap()
                .split_whitespace()
                .skip(1)
                .collect()
        })
        .collect();
    assert!(examples.len() >= 5, "{help}");
    assert!(
        examples.iter().flatten().any(|a| a.contains("soil.cone")),
        "{examples:?}"
    );
    let dir = tmp_dir("help-examples");
    for ex in &examples {
        let mut args: Vec<&str> = Vec::new();
        let mut words = ex.iter();
        while let Some(&w) = words.next() {
            if w == "--out" {
                words.next();
            } else {
                args.push(w);
            }
        }
        args.extend(["--dry-run", "--sample", "1", "--out", dir.to_str().unwrap()]);
        let o = compactor(&args);
        assert_eq!(o.status.code(), Some(0), "{ex:?}: {}", stderr(&o));
    }
}

/// A cone key on a scenario without [soil.cone]: the error proposed the very key given
/// ("give a dotted scenario key such as soil.cone.shear_modulus_pa"). Now it names the missing
/// table and a scenario that has it.
#[test]
fn a_cone_axis_on_a_scenario_without_a_cone_says_which_scenarios_have_one() {
    let dir = tmp_dir("cone-axis");
    let o = map_cmd()
        .scenario("frame3")
        .freq("30..60")
        .arg("--axis", "soil.cone.shear_modulus_pa=1e7..4e7/4")
        .out(dir.to_str().unwrap())
        .run();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("--axis soil.cone.shear_modulus_pa: scenario `frame3` has no [soil.cone] table"),
        "{e}"
    );
    assert!(e.contains("--scenario cone-example"), "{e}");
    assert!(e.contains("--soil-stiffness"), "{e}");
    assert!(!e.contains("such as `soil.cone"), "{e}");
}

/// The README's hysteresis (frame 1, `c_e` 5e4 N s/m, 1000 kg) at 29, 30 and 31 Hz: at 30 Hz
/// the up sweep is on the low orbit and the down sweep on the high one, both periodic loss of
/// contact of period 1. The note said "0 cells differ" (it compared mode and period only).
#[test]
fn two_coexisting_orbits_of_one_mode_count_as_differing_sweeps() {
    let dir = tmp_dir("hysteresis-amplitude");
    let o = map_cmd()
        .freq("29,30,31")
        .arg("--set", "c_e=5e4")
        .arg("--set", "m_a=1000")
        .arg("--sweep", "both")
        .max_periods("300")
        .out(dir.to_str().unwrap())
        .run();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains(
            "1 cell differs between the up and down sweeps (0 in mode or period, 1 in amplitude \
             only: two coexisting orbits"
        ),
        "{e}"
    );
    // The files agree with the note: same mode and period at 30 Hz, peak forces far apart.
    let csv = String::from_utf8(read(dir.join("map.csv"))).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let at_30: Vec<Vec<&str>> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|r| r[col("freq_hz")] == "30")
        .collect();
    assert_eq!(at_30.len(), 2, "{csv}");
    let (up, down) = (&at_30[0], &at_30[1]);
    assert_eq!((up[col("sweep")], down[col("sweep")]), ("up", "down"));
    for c in ["mode", "period"] {
        assert_eq!(up[col(c)], down[col(c)], "{c}: {csv}");
    }
    let peak = |r: &Vec<&str>| r[col("peak_force_n")].parse::<f64>().unwrap();
    assert!(peak(down) > 1.5 * peak(up), "{csv}");
    let json: serde_json::Value = serde_json::from_slice(&read(dir.join("map.json"))).unwrap();
    assert_eq!(json["hysteresis_cells"], 1);
    assert_eq!(json["hysteresis_amplitude_cells"], 1);
}

/// A journal of format 3 (the settings as untyped JSON with `h_max_s: null`, the axes' `varies`
/// strings) is refused by `map --resume` with what it is and what to do, and nothing is
/// written: never read back with another meaning.
#[test]
fn a_journal_of_the_previous_format_is_refused_not_misread() {
    let dir = tmp_dir("v3-journal");
    let old = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/journal/v3-tiny.jsonl");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(&old, dir.join("journal.jsonl")).unwrap();
    let d = dir.to_str().unwrap();
    let o = map_cmd()
        .freq("51,52")
        .load("350")
        .flag("--resume")
        .out(d)
        .quiet()
        .run();
    let e = stderr(&o);
    assert!(!o.status.success(), "{e}");
    assert!(
        e.contains("journal format version 3, of an earlier compactor")
            && e.contains("this compactor reads version 7")
            && e.contains("start it over"),
        "{e}"
    );
    assert!(!dir.join("map.csv").exists());
    assert_eq!(
        read(dir.join("journal.jsonl")),
        read(&old),
        "the old journal is kept"
    );
    // The reader alone says the same.
    let e = format!(
        "{:#}",
        compactor_cli::journal::read(&dir.join("journal.jsonl")).unwrap_err()
    );
    assert!(e.contains("journal format version 3"), "{e}");
}

/// A map with `--axis` over scenario keys (the core's key axis, set in the scenario per cell)
/// gives the bytes of map.csv that the CLI's own re-parsing builder gave, failed cells' messages
/// included: `tests/data/map_axis_golden.csv` was written by that build (`compactor map
/// --scenario cone-example --freq 40,50 --axis soil.cone.shear_modulus_pa=1e7,4e7 --axis
/// m_f=-1,385 --max-periods 300`).
#[test]
fn a_key_axis_map_is_byte_identical_to_the_previous_builders() {
    let dir = tmp_dir("key-axis");
    let d = dir.to_str().unwrap();
    let o = map_cmd()
        .scenario("cone-example")
        .freq("40,50")
        .arg("--axis", "soil.cone.shear_modulus_pa=1e7,4e7")
        .arg("--axis", "m_f=-1,385")
        .max_periods("300")
        .quiet()
        .out(d)
        .run();
    ok_or_warn(&o);
    let golden = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/map_axis_golden.csv");
    assert_eq!(
        String::from_utf8(read(dir.join("map.csv"))).unwrap(),
        String::from_utf8(read(golden)).unwrap()
    );
}
