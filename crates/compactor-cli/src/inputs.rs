//! What a command reads, and the one check that nothing it writes replaces it.
//!
//! A command lists its inputs ([`Inputs`]: the recording, the layout, the scenario file, a
//! map's journal, merged shards) before it starts its work, and checks every path it will write
//! against them: a single file (`--csv PATH`, [`Inputs::check_file`]) and the files of an output
//! directory ([`Inputs::check_dir`], whose [`CheckedDir`] the [`OutputSet`] is then made from, so
//! its commit checks the names it really writes once more). Files are compared by identity after
//! following links (device and inode on Unix, the canonical path elsewhere), so `./a`, `a`, an
//! absolute path, a symbolic link and a hard link are one file. A path where nothing is yet (a
//! journal the run is about to create) is compared by its absolute path.
//!
//! A match is a [`UsageError`] (exit status 2) naming the output's flag and the input's role.
//!
//! [`OutputSet`]: crate::output::OutputSet
//! [`UsageError`]: crate::context::UsageError

use std::fmt::Display;
use std::fs;
use std::path::{Component, Path, PathBuf};

use crate::context::UsageError;
use crate::output::Target;

/// The files a command reads, each with its role, for the check that no output replaces one.
#[derive(Debug, Clone, Default)]
pub(crate) struct Inputs {
    files: Vec<Input>,
}

#[derive(Debug, Clone)]
struct Input {
    /// What it is to the command: "the recording this command reads".
    role: String,
    /// How the command line named it: `--layout rec.toml`.
    given: String,
    key: FileKey,
}

/// One file's identity.
#[derive(Debug, Clone, PartialEq, Eq)]
enum FileKey {
    /// An existing file: device and inode after following links.
    #[cfg(unix)]
    Inode(u64, u64),
    /// An existing file: its canonical path (links followed).
    #[cfg(not(unix))]
    Canonical(PathBuf),
    /// A path where nothing is yet: absolute, its existing part canonical.
    Missing(PathBuf),
}

impl FileKey {
    /// The identity of the regular file at `path`; with `missing`, of the path where nothing is
    /// yet. `None` for what is not a regular file (a directory, a device or a FIFO: written into
    /// or refused elsewhere, never replaced) and, without `missing`, for a path where nothing is.
    fn of(path: &Path, missing: bool) -> Option<Self> {
        match fs::metadata(path) {
            Ok(m) if m.is_file() => Some(Self::existing(path, &m)),
            Ok(_) => None,
            Err(_) => missing.then(|| Self::Missing(absolute(path))),
        }
    }

    #[cfg(unix)]
    fn existing(_path: &Path, m: &fs::Metadata) -> Self {
        use std::os::unix::fs::MetadataExt;
        Self::Inode(m.dev(), m.ino())
    }

    #[cfg(not(unix))]
    fn existing(path: &Path, _m: &fs::Metadata) -> Self {
        Self::Canonical(fs::canonicalize(path).unwrap_or_else(|_| absolute(path)))
    }
}

/// `path` made absolute: its longest existing ancestor canonical (links followed), the rest
/// appended with `.` and `..` resolved by name.
fn absolute(path: &Path) -> PathBuf {
    let full = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    };
    let mut base = full.as_path();
    let mut rest: Vec<Component> = Vec::new();
    let mut out = loop {
        if let Ok(c) = fs::canonicalize(base) {
            break c;
        }
        match (base.parent(), base.components().next_back()) {
            (Some(parent), Some(last)) => {
                rest.push(last);
                base = parent;
            }
            _ => break base.to_path_buf(),
        }
    };
    for c in rest.into_iter().rev() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

impl Inputs {
    /// No inputs yet.
    pub(crate) fn new() -> Self {
        Self::default()
    }

    /// With the file at `path`, which the command line gave as `given` (`--layout rec.toml`,
    /// or the path alone for an argument without a flag) and which is `role` to the command
    /// ("the layout this command reads"). What is not a regular file (a directory, a device, a
    /// path where nothing is) is not recorded: nothing written can replace it, and reading it
    /// fails with its own error.
    pub(crate) fn file(mut self, role: &str, given: impl Display, path: &Path) -> Self {
        self.add(role, given, path, false);
        self
    }

    /// As [`file`](Self::file), also when nothing is at `path` yet: a file the run creates and
    /// then reads again, as a map's journal.
    pub(crate) fn kept(mut self, role: &str, given: impl Display, path: &Path) -> Self {
        self.add(role, given, path, true);
        self
    }

    /// [`file`](Self::file) in place.
    pub(crate) fn push(&mut self, role: &str, given: impl Display, path: &Path) {
        self.add(role, given, path, false);
    }

    fn add(&mut self, role: &str, given: impl Display, path: &Path, missing: bool) {
        if let Some(key) = FileKey::of(path, missing) {
            self.files.push(Input {
                role: role.to_string(),
                given: given.to_string(),
                key,
            });
        }
    }

    /// With a recording (`REC`) and its `--layout`.
    pub(crate) fn recording(self, recording: &Path, layout: &Path) -> Self {
        self.file(
            "the recording this command reads",
            recording.display(),
            recording,
        )
        .file(
            "the layout this command reads",
            format!("--layout {}", layout.display()),
            layout,
        )
    }

    /// With the scenario file `--scenario spec` reads; nothing for a bundled scenario.
    pub(crate) fn scenario(self, spec: &str) -> Self {
        match crate::scenario_arg::scenario_file(spec) {
            Some(path) => self.file(
                "the scenario this command reads",
                format!("--scenario {spec}"),
                path,
            ),
            None => self,
        }
    }

    fn find(&self, path: &Path) -> Option<&Input> {
        let key = FileKey::of(path, true)?;
        self.files.iter().find(|i| i.key == key)
    }

    /// Refuses `path` as the output `flag` (`--csv`) when it is one of the inputs.
    pub(crate) fn check_file(&self, flag: &str, path: &Path) -> anyhow::Result<()> {
        let what = format!("`{flag} {}`", path.display());
        self.check_written(&what, path, &format!("choose another {flag}"))
    }

    /// Refuses the file `path`, which the command writes and `what` names in the message
    /// (`` `--csv rec.csv` ``), when it is one of the inputs; `fix` says what to do instead.
    pub(crate) fn check_written(&self, what: &str, path: &Path, fix: &str) -> anyhow::Result<()> {
        match self.find(path) {
            Some(i) => Err(anyhow::Error::new(UsageError(format!(
                "{what} is {} (`{}`): writing there would replace it; {fix}",
                i.role, i.given
            )))),
            None => Ok(()),
        }
    }

    /// [`check_file`](Self::check_file) for an optional `--csv PATH|-` (stdout replaces nothing).
    pub(crate) fn check_target(&self, flag: &str, target: Option<&Target>) -> anyhow::Result<()> {
        match target {
            Some(Target::File(path)) => self.check_file(flag, path),
            _ => Ok(()),
        }
    }

    /// Refuses the output directory `dir` of `flag` (`--out`) when a file the command may write
    /// there (a name for which `writes` is true: the files of its set and those it replaces or
    /// removes) is one of the inputs, under that name or, through a link, under another.
    pub(crate) fn check_dir(
        &self,
        flag: &str,
        dir: &Path,
        writes: fn(&str) -> bool,
    ) -> anyhow::Result<CheckedDir> {
        let checked = CheckedDir {
            flag: flag.to_string(),
            path: dir.to_path_buf(),
            inputs: self.clone(),
            writes,
        };
        let mut names: Vec<String> = fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|e| e.file_name().into_string().ok())
            .filter(|n| writes(n))
            .collect();
        // An input that is not there yet (a journal a run is about to create) has no entry.
        let here = absolute(dir);
        for i in &self.files {
            if let FileKey::Missing(p) = &i.key {
                let name = p.file_name().and_then(|n| n.to_str());
                if let Some(n) = name.filter(|n| p.parent() == Some(&here) && writes(n)) {
                    names.push(n.to_string());
                }
            }
        }
        names.sort();
        checked.check_names(&names)?;
        Ok(checked)
    }

    /// True when no input was recorded.
    #[cfg(test)]
    pub(crate) fn is_empty(&self) -> bool {
        self.files.is_empty()
    }
}

/// An output directory whose files were checked against the command's inputs
/// ([`Inputs::check_dir`]); an [`OutputSet`](crate::output::OutputSet) made from it
/// ([`begin_checked`](crate::output::OutputSet::begin_checked)) checks again what it commits.
#[derive(Debug, Clone)]
pub(crate) struct CheckedDir {
    flag: String,
    path: PathBuf,
    inputs: Inputs,
    writes: fn(&str) -> bool,
}

impl CheckedDir {
    /// The directory.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// True for the names the command said it may write.
    pub(crate) fn declares(&self, name: &str) -> bool {
        (self.writes)(name)
    }

    /// Refuses when the file `name` of the directory is one of the inputs.
    pub(crate) fn check_names(&self, names: &[String]) -> anyhow::Result<()> {
        for name in names {
            let path = self.path.join(name);
            if let Some(i) = self.inputs.find(&path) {
                return Err(anyhow::Error::new(UsageError(format!(
                    "`{} {}`: this command writes `{name}` there, and `{}` is {} (`{}`): \
                     writing it would replace it; choose another {}",
                    self.flag,
                    self.path.display(),
                    path.display(),
                    i.role,
                    i.given,
                    self.flag
                ))));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp_dir(tag: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("compactor-inputs-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn one_file_under_every_spelling_is_one_input() {
        let dir = tmp_dir("spell");
        let rec = dir.join("rec.csv");
        fs::write(&rec, "x").unwrap();
        let inputs = Inputs::new().file("the recording this command reads", "rec.csv", &rec);
        let mut same = vec![dir.join("./rec.csv"), dir.join("sub/../rec.csv")];
        fs::create_dir_all(dir.join("sub")).unwrap();
        fs::hard_link(&rec, dir.join("hard.csv")).unwrap();
        same.push(dir.join("hard.csv"));
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(&rec, dir.join("link.csv")).unwrap();
            same.push(dir.join("link.csv"));
        }
        for p in &same {
            let e = inputs.check_file("--csv", p).unwrap_err();
            assert!(e.downcast_ref::<UsageError>().is_some(), "{e}");
            assert!(e.to_string().contains("the recording"), "{e}");
        }
        fs::write(dir.join("other.csv"), "x").unwrap();
        for p in [dir.join("other.csv"), dir.join("missing.csv")] {
            inputs.check_file("--csv", &p).unwrap();
        }
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_path_not_there_yet_is_compared_by_its_absolute_form() {
        let dir = tmp_dir("missing");
        let journal = dir.join("out/journal.jsonl");
        let inputs = Inputs::new().kept("the journal", "out/journal.jsonl", &journal);
        assert!(Inputs::new().file("x", "x", &journal).is_empty());
        let e = inputs
            .check_file("--csv", &dir.join("out/./x/../journal.jsonl"))
            .unwrap_err();
        assert!(e.to_string().contains("the journal"), "{e}");
        inputs
            .check_file("--csv", &dir.join("out/map.csv"))
            .unwrap();
        let e = inputs
            .check_dir("--out", &dir.join("out"), |n| n == "journal.jsonl")
            .unwrap_err();
        assert!(e.to_string().contains("writes `journal.jsonl`"), "{e}");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_directory_is_refused_only_for_the_names_the_command_writes() {
        let dir = tmp_dir("dir");
        let rec = dir.join("forces.csv");
        fs::write(&rec, "x").unwrap();
        let inputs = Inputs::new().file("the recording this command reads", "forces.csv", &rec);
        let e = inputs
            .check_dir("--out", &dir, |n| n == "forces.csv")
            .unwrap_err();
        assert!(
            e.to_string().contains("writes `forces.csv`") && e.to_string().contains("--out"),
            "{e}"
        );
        inputs
            .check_dir("--out", &dir, |n| n == "orbit.csv")
            .unwrap();
        inputs
            .check_dir("--out", &dir.join("new"), |_| true)
            .unwrap();
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn devices_and_directories_are_not_inputs_to_protect() {
        let dir = tmp_dir("dev");
        let inputs = Inputs::new().file("a directory", "d", &dir);
        assert!(inputs.is_empty());
        #[cfg(unix)]
        {
            let inputs = Inputs::new().file("a device", "/dev/null", Path::new("/dev/null"));
            assert!(inputs.is_empty());
            inputs.check_file("--csv", Path::new("/dev/null")).unwrap();
        }
        fs::remove_dir_all(&dir).unwrap();
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_module_docs() {
        use crate::inputs::Inputs;
        let dir = std::env::temp_dir().join(format!("compactor-doc-inputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rec = dir.join("rec.csv");
        std::fs::write(&rec, "t;a\n").unwrap();
        let inputs = Inputs::new().file("the recording this command reads", rec.display(), &rec);
        let e = inputs
            .check_file("--csv", &dir.join(".").join("rec.csv"))
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("is the recording this command reads"),
            "{e}"
        );
        assert!(inputs.check_file("--csv", &dir.join("forces.csv")).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
