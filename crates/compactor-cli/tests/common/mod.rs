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

/// A fresh, empty scratch directory, removed when it goes out of scope, also when the test
/// fails (the panic unwinds through it). It reads as the [`Path`] it is.
pub struct Scratch(tempfile::TempDir);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        self.0.path()
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        self.0.path()
    }
}

/// A [`Scratch`] directory `compactor-PREFIX-TAG-*` in the temp folder (the names say which
/// test left it, should a killed run leave one).
pub fn tmp_dir_in(prefix: &str, tag: &str) -> Scratch {
    Scratch(
        tempfile::Builder::new()
            .prefix(&format!("compactor-{prefix}-{tag}-"))
            .tempdir()
            .expect("a scratch directory in the temp folder"),
    )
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

/// `compactor map` and its arguments, in the order they are given: the one place the tests
/// spell out a map's command line (`map_cmd().scenario("frame1").freq("44..53:3").out(p).run()`).
#[derive(Clone, Debug, Default)]
pub struct MapCmd {
    args: Vec<String>,
}

/// A [`MapCmd`] with no arguments yet.
pub fn map_cmd() -> MapCmd {
    MapCmd {
        args: vec!["map".to_string()],
    }
}

/// The small frame-1 map most map tests run: 4 frequencies x 2 loads, 300 periods.
pub fn small_map() -> MapCmd {
    map_cmd()
        .scenario("frame1")
        .freq("44..53:3")
        .load("0,500")
        .max_periods("300")
}

impl MapCmd {
    /// `FLAG VALUE`.
    pub fn arg(mut self, flag: &str, value: &str) -> Self {
        self.args.extend([flag.to_string(), value.to_string()]);
        self
    }

    /// A flag without a value (`--resume`, `--boundaries`).
    pub fn flag(mut self, flag: &str) -> Self {
        self.args.push(flag.to_string());
        self
    }

    /// More arguments as they are (a test's extra flags).
    pub fn args(mut self, more: &[&str]) -> Self {
        self.args.extend(more.iter().map(|a| a.to_string()));
        self
    }

    pub fn scenario(self, spec: &str) -> Self {
        self.arg("--scenario", spec)
    }

    pub fn freq(self, values: &str) -> Self {
        self.arg("--freq", values)
    }

    pub fn load(self, values: &str) -> Self {
        self.arg("--load", values)
    }

    pub fn max_periods(self, n: &str) -> Self {
        self.arg("--max-periods", n)
    }

    pub fn out(self, dir: &str) -> Self {
        self.arg("--out", dir)
    }

    pub fn quiet(self) -> Self {
        self.flag("--quiet")
    }

    /// The argument list (`map` first), for [`run_in`] or a [`Command`].
    pub fn to_args(&self) -> Vec<&str> {
        self.args.iter().map(String::as_str).collect()
    }

    /// Runs it.
    pub fn run(&self) -> Output {
        compactor(&self.to_args())
    }
}
