//! Write errors on stdout: every command that writes results to stdout reports a full disk
//! (`/dev/full`) as an error naming stdout, exit 1, and ends quietly with status 0 when the
//! reader has closed the pipe; none panics, and none says it wrote what it did not.

use std::fs::OpenOptions;
use std::path::Path;
use std::process::{Output, Stdio};

use crate::common::{command, map_cmd, s, stderr};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("stdout-sinks", tag)
}

/// Where the child's stdout goes.
#[derive(Debug, Clone, Copy)]
enum Sink {
    /// `/dev/full`: every write fails with "No space left on device".
    Full,
    /// A pipe whose read end is closed before the child starts: the first write fails.
    Closed,
    /// A pipe the reader reads one line of and then closes (`| head -1`).
    OneLine,
}

fn run_into(sink: Sink, args: &[&str]) -> Output {
    let mut c = command();
    c.args(args).stderr(Stdio::piped());
    match sink {
        Sink::Full => {
            let full = OpenOptions::new().write(true).open("/dev/full").unwrap();
            c.stdout(full);
            c.output().unwrap()
        }
        Sink::Closed => {
            let (reader, writer) = std::io::pipe().unwrap();
            drop(reader);
            c.stdout(writer);
            c.output().unwrap()
        }
        Sink::OneLine => {
            use std::io::BufRead;
            let (reader, writer) = std::io::pipe().unwrap();
            c.stdout(writer);
            let child = c.spawn().unwrap();
            // Only the child may hold the write end, or the read below never sees its end.
            drop(c);
            let mut line = String::new();
            std::io::BufReader::new(reader)
                .read_line(&mut line)
                .unwrap();
            child.wait_with_output().unwrap()
        }
    }
}

/// `args` with stdout full and with stdout a closed pipe: an error naming stdout and the cause
/// (exit 1), then success with nothing said about the pipe (exit 0); no panic in either.
fn write_errors_are_handled(args: &[&str]) {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let o = run_into(Sink::Full, args);
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{args:?} > /dev/full: {err}");
    assert_eq!(o.status.code(), Some(1), "{args:?} > /dev/full: {err}");
    assert!(
        err.contains("stdout") && err.contains("No space left on device"),
        "{args:?} > /dev/full: {err}"
    );
    let o = run_into(Sink::Closed, args);
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{args:?} | closed: {err}");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{args:?} | closed: {:?}: {err}",
        o.status
    );
    assert!(
        !err.contains("error:") && !err.contains("Broken pipe"),
        "{args:?} | closed: {err}"
    );
}

#[test]
fn listings_help_and_completions_report_a_full_or_closed_stdout() {
    for shell in ["bash", "zsh", "fish", "powershell", "elvish"] {
        write_errors_are_handled(&["completions", shell]);
    }
    write_errors_are_handled(&["scenarios"]);
    write_errors_are_handled(&["scenarios", "--json"]);
    write_errors_are_handled(&["scenarios", "--verbose", "--scenario", "frame1"]);
    write_errors_are_handled(&["--help"]);
    write_errors_are_handled(&["map", "--help"]);
    write_errors_are_handled(&["--version"]);
}

#[test]
fn simulate_map_and_optimize_report_a_full_or_closed_stdout() {
    let dir = tmp_dir("sim");
    let out = dir.join("out");
    let sim = ["simulate", "--scenario", "frame1", "--periods", "20"];
    let mut args = sim.to_vec();
    args.extend(["--out", s(&out)]);
    write_errors_are_handled(&args);
    args.extend(["--csv", "-"]);
    write_errors_are_handled(&args);

    let map = map_cmd()
        .scenario("frame1")
        .freq("44,50")
        .max_periods("300")
        .out(s(&out));
    let mut args = map.to_args();
    args.extend(["--csv", "-"]);
    write_errors_are_handled(&args);
    let mut args = map.to_args();
    args.extend(["--dry-run", "--sample", "1"]);
    write_errors_are_handled(&args);

    write_errors_are_handled(&[
        "optimize",
        "--scenario",
        "frame3",
        "--freq",
        "40..42",
        "--freq-step",
        "1",
        "--m-a",
        "0..100:100",
        "--max-periods",
        "300",
        "--out",
        s(&dir.join("opt")),
    ]);
}

#[test]
fn field_commands_compare_fit_and_synth_report_a_full_or_closed_stdout() {
    let dir = tmp_dir("field");
    let rec = dir.join("rec.csv");
    let layout = crate::common::synth_frame1(&rec, "csv", "1.5");
    let (rec, layout) = (s(&rec), s(&layout));
    let out = dir.join("out");
    let out = s(&out);
    write_errors_are_handled(&["field", "inspect", rec]);
    write_errors_are_handled(&["field", "inspect", rec, "--layout", layout]);
    let forces = ["field", "forces", rec, "--layout", layout, "--out", out];
    write_errors_are_handled(&forces);
    let mut args = forces.to_vec();
    args.extend(["--csv", "-"]);
    write_errors_are_handled(&args);
    write_errors_are_handled(&[
        "field", "orbit", rec, "--layout", layout, "--window", "0.8..1.2", "--out", out,
    ]);
    let measured = [
        rec,
        "--layout",
        layout,
        "--window",
        "0.8..1.2",
        "--scenario",
        "frame1",
        "--out",
        out,
    ];
    let mut args = vec!["compare"];
    args.extend(measured);
    write_errors_are_handled(&args);
    let mut args = vec!["fit"];
    args.extend(measured);
    args.extend(["--starts", "1"]);
    write_errors_are_handled(&args);
    let synth = dir.join("again.csv");
    write_errors_are_handled(&[
        "synth",
        "--scenario",
        "frame1",
        "--seconds",
        "0.2",
        "--format",
        "csv",
        "--out",
        s(&synth),
        "--force",
    ]);
}

/// "wrote 20313 rows to stdout" came before the `/dev/full` error and after `| head -1`: what
/// a command says it wrote to stdout, it says once the write succeeded.
#[test]
fn wrote_is_said_only_after_the_table_is_written() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let dir = tmp_dir("wrote");
    let out = dir.join("out");
    let rec = dir.join("rec.csv");
    let layout = crate::common::synth_frame1(&rec, "csv", "1.5");
    let runs: [(Vec<&str>, &str); 3] = [
        (
            vec!["simulate", "--scenario", "frame1", "--periods", "20"],
            "rows to stdout",
        ),
        (
            vec!["map", "--scenario", "frame1", "--freq", "44,50"],
            "map.csv to stdout",
        ),
        (
            vec!["field", "forces", s(&rec), "--layout", s(&layout)],
            "stdout (forces.csv)",
        ),
    ];
    for (cmd, said) in runs {
        let mut args = cmd.clone();
        args.extend(["--out", s(&out), "--csv", "-"]);
        let plain = crate::common::compactor(&args);
        assert!(
            stderr(&plain).contains(said),
            "{args:?}: {}",
            stderr(&plain)
        );
        for sink in [Sink::Full, Sink::Closed] {
            let o = run_into(sink, &args);
            let err = stderr(&o);
            assert!(matches!(o.status.code(), Some(0 | 1)), "{args:?}: {err}");
            assert!(!err.contains(said), "{args:?} into {sink:?}: {err}");
        }
    }
    // `| head -1` on a table far larger than a pipe's buffer: the write fails after a line.
    let mut args = vec!["simulate", "--scenario", "frame1", "--periods", "300"];
    args.extend(["--out", s(&out), "--csv", "-"]);
    assert!(crate::common::compactor(&args).stdout.len() > 1 << 20);
    let o = run_into(Sink::OneLine, &args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("rows to stdout"), "{}", stderr(&o));
}
