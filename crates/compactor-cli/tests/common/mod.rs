//! Helpers shared by the CLI's integration tests: run the `compactor` binary, read its
//! output, make scratch directories. Each test file uses some of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `compactor synth` of frame 1 (51 Hz, 250 kg), `seconds` long, in `format` (`csv`, `mcap`) to
/// `rec`; asserts it succeeded and returns the layout written beside it (`rec` as `.toml`).
pub fn synth_frame1(rec: &Path, format: &str, seconds: &str) -> PathBuf {
    let o = compactor(&[
        "synth",
        "--scenario",
        "frame1",
        "--m-a",
        "250",
        "--seconds",
        seconds,
        "--format",
        format,
        "--out",
        s(rec),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    rec.with_extension("toml")
}

/// The `compactor` binary as a [`Command`], for a test that sets more than [`run_in`] does
/// (environment variables removed, stdin, a pseudo-terminal).
pub fn command() -> Command {
    Command::new(bin())
}

/// The path of the `compactor` binary cargo built for the tests.
pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_compactor")
}

/// Runs the `compactor` binary with `args`, optionally in `cwd` and with one environment
/// variable set.
pub fn run_in(cwd: Option<&Path>, env: Option<(&str, &str)>, args: &[&str]) -> Output {
    let mut c = command();
    c.args(args);
    if let Some(d) = cwd {
        c.current_dir(d);
    }
    if let Some((k, v)) = env {
        c.env(k, v);
    }
    c.output().expect("the compactor binary runs")
}

/// Runs the `compactor` binary with `args`.
pub fn compactor(args: &[&str]) -> Output {
    run_in(None, None, args)
}

/// Its standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Its standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Standard output followed by standard error.
pub fn text(o: &Output) -> String {
    format!("{}{}", stdout(o), stderr(o))
}

/// A fresh, empty directory `compactor-PREFIX-TAG-PID` in the temp folder (the prefix keeps
/// the test files' directories apart).
pub fn tmp_dir_in(prefix: &str, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("compactor-{prefix}-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The entries of `dir` (hidden ones included), sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A path as `&str` for an argument list.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
