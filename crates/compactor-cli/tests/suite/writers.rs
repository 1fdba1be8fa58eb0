//! One writer per map (a second run into a running map's journal is refused, naming the
//! first), journal lines bound to their map, `merge` bounded and refusing another map's files as
//! `map` does, `--resume` by what the map means, and the words of map, merge and the dry run.
//!
//! The maps are one or two cells of short runs; the one long map, the first writer of the lock
//! tests, is killed as soon as the second run has been refused.

use std::path::Path;
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

use compactor_cli::journal;
use compactor_cli::lock::{Holder, WriterLock};

use crate::common::{command, compactor, map_cmd, run_in, s, stderr, MapCmd};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("writers", tag)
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

/// A map of 31 000 cells on one thread: still running long after the tests below are done
/// with it (they kill it).
fn long() -> MapCmd {
    map_cmd()
        .freq("20..70:0.05")
        .load("0..3000:100")
        .arg("--threads", "1")
        .quiet()
        .flag("--resume")
}

/// Starts the long map with `extra` into `dir` and waits until it holds the lock of its journal
/// `name` (its holder written in the lock file) and has written the journal's header, at most
/// two minutes.
fn start_long(dir: &Path, extra: &[&str], name: &str) -> Child {
    let mut child = command()
        .args(long().to_args())
        .args(extra)
        .args(["--out", s(dir)])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the compactor binary starts");
    let started = Instant::now();
    let lock = format!(".{name}.lock");
    loop {
        let holder = std::fs::read_to_string(dir.join(&lock))
            .ok()
            .and_then(|t| serde_json::from_str::<Holder>(t.trim()).ok());
        let header = std::fs::read(dir.join(name)).is_ok_and(|b| b.contains(&b'\n'));
        if holder.is_some_and(|h| h.pid == child.id()) && header {
            return child;
        }
        if let Ok(Some(status)) = child.try_wait() {
            panic!("the first run ended ({status}) before it was seen holding {lock}");
        }
        if started.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("the first run did not take the lock {lock} in two minutes");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Stops `child` and waits for it.
fn stop(mut child: Child) {
    let _ = child.kill();
    let _ = child.wait();
}

/// A second run of one map into one --out is refused with exit status 2, naming the first (its
/// PID and host), and the journal stays the first's; a merge into that directory is refused
/// too; killed, the first leaves no lock behind.
#[test]
fn a_second_writer_of_a_map_is_refused_naming_the_first() {
    let dir = tmp_dir("second");
    let first = start_long(&dir, &[], "journal.jsonl");
    let pid = first.id();
    let second = long().out(s(&dir)).run();
    let merge = compactor(&["merge", "--partial", s(&dir), "--out", s(&dir)]);
    // The journal as the first run wrote it: every complete line reads.
    let journal = journal::read(&dir.join("journal.jsonl"));
    let in_process = WriterLock::acquire(&dir, "journal.jsonl", "the map").map(drop);
    stop(first);

    assert_eq!(second.status.code(), Some(2), "{}", stderr(&second));
    let e = stderr(&second);
    let host = compactor_cli::lock::host_name();
    assert!(
        e.contains("is being written by another run")
            && e.contains(&format!("process {pid} on host {host}"))
            && e.contains(".journal.jsonl.lock"),
        "{e}"
    );
    assert_eq!(merge.status.code(), Some(2), "{}", stderr(&merge));
    assert!(
        stderr(&merge).contains(&format!("process {pid} on host")),
        "{}",
        stderr(&merge)
    );
    let journal = journal.unwrap_or_else(|e| panic!("{e:#}"));
    assert_eq!(journal.header.shard, None);
    let e = format!("{:#}", in_process.unwrap_err());
    assert!(e.contains(&format!("process {pid}")), "{e}");

    // Killed: its lock file is left, but no lock; the next writer takes it.
    assert!(dir.join(".journal.jsonl.lock").is_file());
    let next = WriterLock::acquire(&dir, "journal.jsonl", "the map").unwrap();
    assert!(next.unsupported().is_none());
    drop(next);
}

/// One shard resumed twice (a requeued task beside its orphan) is refused as a second writer;
/// the other shards of the directory are other locks.
#[test]
fn one_shard_resumed_twice_is_refused() {
    let dir = tmp_dir("shard");
    let first = start_long(&dir, &["--shard", "0/2"], "shard-0-of-2.jsonl");
    let pid = first.id();
    let second = long().arg("--shard", "0/2").out(s(&dir)).run();
    let other = WriterLock::acquire(&dir, "shard-1-of-2.jsonl", "shard 1").map(drop);
    stop(first);
    assert_eq!(second.status.code(), Some(2), "{}", stderr(&second));
    let e = stderr(&second);
    assert!(
        e.contains("shard-0-of-2.jsonl` is being written by another run")
            && e.contains(&format!("process {pid} on host")),
        "{e}"
    );
    other.unwrap();
}

/// A map of `freqs` at one load, short runs, of `scenario`.
fn tiny(scenario: &str, freqs: &str, dir: &Path, extra: &[&str]) -> Output {
    map_cmd()
        .scenario(scenario)
        .freq(freqs)
        .load("0")
        .max_periods("150")
        .quiet()
        .out(s(dir))
        .args(extra)
        .run()
}

/// A valid line copied from another map's journal (frame 2's cell into frame 1's) is refused
/// on resume, so frame 1's map.csv never shows frame 2's figures.
#[test]
fn a_line_of_another_maps_journal_is_refused_on_resume() {
    let dir = tmp_dir("copied");
    let (one, two) = (dir.join("one"), dir.join("two"));
    ok_or_warn(&tiny("frame1", "47,50", &one, &[]));
    ok_or_warn(&tiny("frame2", "47,50", &two, &[]));
    let ours = String::from_utf8(read(one.join("journal.jsonl"))).unwrap();
    let theirs = String::from_utf8(read(two.join("journal.jsonl"))).unwrap();
    let (mine, copied) = (ours.lines().nth(1).unwrap(), theirs.lines().nth(1).unwrap());
    std::fs::write(one.join("journal.jsonl"), ours.replacen(mine, copied, 1)).unwrap();
    let before = read(one.join("map.csv"));
    let o = tiny("frame1", "47,50", &one, &["--resume"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("journal.jsonl`: line 2")
            && e.contains("copied from the journal of another map"),
        "{e}"
    );
    assert_eq!(read(one.join("map.csv")), before, "nothing replaced");
}

/// `--resume` accepts `./sc/x.toml` (and the absolute path) for a journal made with
/// `sc/x.toml`, and a scenario file whose comment alone was edited; an edited value is refused,
/// named.
#[test]
fn resume_compares_what_the_scenario_means_not_how_it_is_spelled() {
    let dir = tmp_dir("spelling");
    std::fs::create_dir_all(dir.join("sc")).unwrap();
    let frame1 = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/frame1.toml");
    let text = std::fs::read_to_string(frame1).unwrap();
    let file = dir.join("sc/x.toml");
    std::fs::write(&file, &text).unwrap();
    let map = |spec: &str| {
        let args = map_cmd()
            .scenario(spec)
            .freq("47,50")
            .max_periods("150")
            .quiet()
            .out("m")
            .flag("--resume");
        run_in(Some(&dir), None, &args.to_args())
    };
    ok_or_warn(&map("sc/x.toml"));
    let csv = read(dir.join("m/map.csv"));
    for spec in ["./sc/x.toml", s(&file)] {
        let o = map(spec);
        ok_or_warn(&o);
        assert_eq!(read(dir.join("m/map.csv")), csv, "{spec}");
    }
    std::fs::write(&file, format!("# a comment\n{text}\n# another\n")).unwrap();
    ok_or_warn(&map("sc/x.toml"));

    let edited = text.replacen("frame_mass_kg = 385.0", "frame_mass_kg = 400.0", 1);
    assert_ne!(edited, text);
    std::fs::write(&file, edited).unwrap();
    let o = map("sc/x.toml");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("`sc/x.toml` changed since the journal was written")
            && e.contains("machine.frame_mass_kg 385.0 vs 400.0"),
        "{e}"
    );
}

/// `merge --out` over another finished map is refused as `map` refuses it, so no directory
/// holds one map's journal beside another's map.csv.
#[test]
fn merge_refuses_another_maps_files_as_map_does() {
    let dir = tmp_dir("merge-over");
    let (finished, sh) = (dir.join("finished"), dir.join("sh"));
    ok_or_warn(&tiny("frame1", "47,50", &finished, &[]));
    for k in ["0/2", "1/2"] {
        ok_or_warn(&tiny("frame1", "47,53", &sh, &["--shard", k]));
    }
    let before = read(finished.join("map.csv"));
    let o = compactor(&["merge", s(&sh), "--out", s(&finished)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("holds a finished map of another map (axes (freq_hz 2 values: 47, 50 vs"),
        "{e}"
    );
    assert_eq!(read(finished.join("map.csv")), before, "nothing replaced");
    // The same words as `map` of that other map into the directory.
    let m = tiny("frame1", "47,53", &finished, &[]);
    assert_eq!(m.status.code(), Some(1), "{}", stderr(&m));
    let words = |e: &str| e.split_once("error: ").map(|x| x.1.to_string());
    assert_eq!(words(&e), words(&stderr(&m)));

    // Without the journal: the map.json of another map is refused too.
    std::fs::remove_file(finished.join("journal.jsonl")).unwrap();
    let o = compactor(&["merge", s(&sh), "--out", s(&finished)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("holds the files of another map"),
        "{}",
        stderr(&o)
    );
    assert_eq!(read(finished.join("map.csv")), before, "nothing replaced");
    // The same map merged again over its own files: replaced, with a note.
    let merged = dir.join("merged");
    ok_or_warn(&compactor(&["merge", s(&sh), "--out", s(&merged)]));
    let o = compactor(&["merge", s(&sh), "--out", s(&merged)]);
    ok_or_warn(&o);
    assert!(
        stderr(&o).contains("holds the files of this map, finished: replacing them"),
        "{}",
        stderr(&o)
    );
}

/// Shard counts are bounded: `--shard K/N` with N above the cell count is refused at `map`,
/// and a merge that misses shards names the first few and counts the others (not one line per
/// missing shard of `N = 10^7`).
#[test]
fn shard_counts_are_bounded_at_map_and_merge() {
    let dir = tmp_dir("bounded");
    let o = tiny("frame1", "47,50", &dir, &["--shard", "0/10000000"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--shard 0/10000000: the map has 2 cells, so N may be at most 2"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("shard-0-of-10000000.jsonl").exists());

    // A shard file of such a split, as an earlier compactor wrote it.
    ok_or_warn(&tiny("frame1", "47,50", &dir, &["--shard", "0/2"]));
    let half = dir.join("shard-0-of-2.jsonl");
    let text = String::from_utf8(read(&half)).unwrap();
    let mut header = journal::read(&half).unwrap().header;
    header.shard = Some((0, 10_000_000));
    let first = text.lines().next().unwrap();
    let forged = text.replacen(first, &header.to_line().unwrap(), 1);
    let huge = dir.join("huge");
    std::fs::create_dir_all(&huge).unwrap();
    std::fs::write(huge.join("shard-0-of-10000000.jsonl"), forged).unwrap();
    let o = compactor(&["merge", s(&huge), "--out", s(&dir.join("m"))]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("1 of 2 cells missing")
            && e.contains(
                "no file for shards 1/10000000, 2/10000000, 3/10000000, 4/10000000, \
                 5/10000000 and 9999994 more"
            ),
        "{e}"
    );
    assert!(e.len() < 2000, "{} bytes", e.len());
}

/// `--sample 0` is refused in words about the sample, not about shards, and counts are said
/// with their plural ("merged 1 shard file").
#[test]
fn sample_and_counts_are_said_in_their_own_words() {
    let o = map_cmd()
        .freq("47")
        .flag("--dry-run")
        .arg("--sample", "0")
        .run();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("--sample is how many of the map's cells the dry run classifies"),
        "{e}"
    );
    assert!(!e.contains("shards"), "{e}");

    let o = map_cmd()
        .freq("47")
        .load("0")
        .max_periods("150")
        .flag("--dry-run")
        .arg("--sample", "1")
        .run();
    ok_or_warn(&o);
    let out = crate::common::stdout(&o);
    assert!(
        out.contains("map: 1 cell (1 x 1 of freq_hz x m_a_kg)")
            && out.contains("sample: 1 of 1 cell classified"),
        "{out}"
    );

    let dir = tmp_dir("words");
    let o = tiny("frame1", "47", &dir, &["--shard", "0/1"]);
    ok_or_warn(&o);
    let o = compactor(&["merge", s(&dir), "--out", s(&dir)]);
    ok_or_warn(&o);
    let e = stderr(&o);
    assert!(e.contains("merged 1 shard file into"), "{e}");
    let o = tiny("frame1", "47", &dir.join("one"), &[]);
    let o2 = map_cmd()
        .freq("47")
        .load("0")
        .max_periods("150")
        .flag("--resume")
        .out(s(&dir.join("one")))
        .run();
    ok_or_warn(&o);
    ok_or_warn(&o2);
    assert!(
        stderr(&o2).contains("--resume: 1 of 1 cell already done"),
        "{}",
        stderr(&o2)
    );
}
