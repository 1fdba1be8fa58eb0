//! Writing results: an output directory whose files appear atomically, a set of files that
//! appear together or not at all ([`OutputSet`]), and `-` for stdout.
//!
//! Every file is written to a temporary file in the same directory (`.NAME.tmp-PID-N`), flushed,
//! fsynced and then renamed over `NAME`. If the writer fails (or panics) the temporary file is
//! removed, so a reader never sees a half-written file and a previous `NAME` stays intact.
//! A single file given on the command line ([`Target`]) may also be a symbolic link, which is
//! followed, or a device or FIFO such as `/dev/null`, which is written into (field-io's
//! [`destination`] decides).

use std::fmt;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use anyhow::{anyhow, bail, Context as _};
use field_io::atomic::{destination, sync_parent, AtomicFile};

use crate::export::Exported;
use crate::inputs::CheckedDir;

/// A directory that results are written into, each file atomically.
#[derive(Debug, Clone)]
pub(crate) struct OutputDir {
    path: PathBuf,
    /// Set for the stage of an [`OutputSet`]: what was written, and the injected failure.
    stage: Option<Arc<StageLog>>,
}

/// What an [`OutputSet`]'s stage has been given.
#[derive(Debug, Default)]
struct StageLog {
    /// The target directory, for messages (a user knows `DIR/map.csv`, not the stage).
    target: PathBuf,
    /// File names in writing order.
    written: Mutex<Vec<String>>,
    /// Writes that succeed before an injected failure ([`FAIL_AFTER_WRITES_ENV`]).
    fail_after: Option<usize>,
    /// Renames that succeed in [`OutputSet::commit`] before an injected failure (unit tests).
    fail_commit_after: Option<usize>,
    /// Files retired by [`OutputSet::commit_replacing`] before an injected failure (unit tests).
    fail_retire_after: Option<usize>,
}

/// Test hook: with `COMPACTOR_FAIL_AFTER_WRITES=N` in the environment, the file after the first
/// `N` written into any [`OutputSet`] fails with an injected error, as a full disk would. The
/// integration tests use it to show that a failed command leaves no partial set of files.
pub(crate) const FAIL_AFTER_WRITES_ENV: &str = "COMPACTOR_FAIL_AFTER_WRITES";

impl OutputDir {
    /// Creates `path` (and its parents) if needed; the error names the directory.
    pub(crate) fn create(path: impl Into<PathBuf>) -> anyhow::Result<Self> {
        let path = path.into();
        if let Ok(m) = fs::metadata(&path) {
            if !m.is_dir() {
                bail!(
                    "the output directory `{}` is {}, not a directory (choose another with --out)",
                    path.display(),
                    file_kind(m.file_type())
                );
            }
        }
        fs::create_dir_all(&path).with_context(|| {
            format!(
                "cannot create the output directory `{}` (choose another with --out, or check \
                 permissions)",
                path.display()
            )
        })?;
        Ok(Self { path, stage: None })
    }

    /// The directory.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// The path of file `name` in the directory.
    pub(crate) fn join(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }

    /// Writes `name` atomically from `bytes`; returns its path.
    pub(crate) fn write_bytes(&self, name: &str, bytes: &[u8]) -> anyhow::Result<PathBuf> {
        self.write_with(name, |w| Ok(w.write_all(bytes)?))
    }

    /// Writes each of `files` (an exporter's, [`crate::export`]) atomically, in order; returns
    /// their paths.
    pub(crate) fn write_files(&self, files: &[Exported]) -> anyhow::Result<Vec<PathBuf>> {
        files
            .iter()
            .map(|(name, bytes)| self.write_bytes(name, bytes))
            .collect()
    }

    /// Writes `name` atomically through `write`; returns its path.
    pub(crate) fn write_with<F>(&self, name: &str, write: F) -> anyhow::Result<PathBuf>
    where
        F: FnOnce(&mut dyn Write) -> anyhow::Result<()>,
    {
        let path = self.join(name);
        if let Some(stage) = &self.stage {
            let mut written = stage.written.lock().unwrap_or_else(|e| e.into_inner());
            if stage.fail_after.is_some_and(|n| written.len() >= n) {
                bail!(
                    "writing `{}`: injected failure after {} files ({FAIL_AFTER_WRITES_ENV})",
                    stage.target.join(name).display(),
                    written.len()
                );
            }
            write_atomic_as(&path, &stage.target.join(name), write)?;
            if !written.iter().any(|w| w == name) {
                written.push(name.to_string());
            }
            return Ok(path);
        }
        write_atomic(&path, write)?;
        Ok(path)
    }
}

/// A command's set of output files, written into a stage directory and moved into place only
/// when all are written: a failed command (a full disk, a drawing error, Ctrl-C) leaves none of
/// the set, and the previous set, if any, stays as it was.
///
/// The stage is a hidden directory inside the target (`DIR/.compactor-stage-HOST-PID-N`), so it is
/// on the same file system (a rename, not a copy) and needs no other permission than the
/// target itself (`--out .` works where the parent is not writable). [`commit`](Self::commit)
/// renames each file into place; a file it replaces is first moved into the stage, so a rename
/// that fails midway is undone and the old files are put back. Dropping an uncommitted set
/// removes the stage and everything in it. Files of the target that the set does not write
/// (a map's journal, say) are left alone. An entry of the target that the set writes is
/// replaced as a directory entry, also a symbolic link (the link goes, not the file it names):
/// the renames within the directory are what make the set all or nothing.
///
/// A command adopts it by writing through [`dir`](Self::dir) where it wrote through its
/// [`OutputDir`], and calling [`commit`](Self::commit) after the last file.
#[derive(Debug)]
pub(crate) struct OutputSet {
    target: OutputDir,
    stage: OutputDir,
    /// The command's inputs, which the commit does not replace ([`begin_checked`](Self::begin_checked)).
    checked: Option<CheckedDir>,
}

impl OutputSet {
    /// Creates the target directory (and its parents) if needed, and an empty stage in it.
    pub(crate) fn begin(target: impl Into<PathBuf>) -> anyhow::Result<Self> {
        let target = OutputDir::create(target)?;
        remove_stale_stages(target.path());
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let fail_after = std::env::var(FAIL_AFTER_WRITES_ENV)
            .ok()
            .and_then(|v| v.trim().parse().ok());
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let path = target.join(&stage_name(std::process::id(), n));
            match fs::create_dir(&path) {
                Ok(()) => {
                    let log = StageLog {
                        target: target.path().to_path_buf(),
                        fail_after,
                        ..StageLog::default()
                    };
                    let stage = OutputDir {
                        path,
                        stage: Some(Arc::new(log)),
                    };
                    return Ok(Self {
                        target,
                        stage,
                        checked: None,
                    });
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => {
                    return Err(e).with_context(|| {
                        format!(
                            "cannot create a directory in `{}` (is it writable?)",
                            target.path().display()
                        )
                    })
                }
            }
        }
    }

    /// As [`begin`](Self::begin) into a directory checked against the command's inputs
    /// ([`Inputs::check_dir`](crate::inputs::Inputs::check_dir)); the commit checks the files
    /// it writes and retires once more, and replaces none of the inputs.
    pub(crate) fn begin_checked(dir: &CheckedDir) -> anyhow::Result<Self> {
        let mut set = Self::begin(dir.path())?;
        set.checked = Some(dir.clone());
        Ok(set)
    }

    /// Where the files go until the commit: write every file of the set through it.
    pub(crate) fn dir(&self) -> &OutputDir {
        &self.stage
    }

    /// The target directory.
    pub(crate) fn path(&self) -> &Path {
        self.target.path()
    }

    /// Moves every staged file into the target, in writing order; returns their final paths.
    /// On error nothing of the set is in place and the files it would have replaced are back.
    pub(crate) fn commit(self) -> anyhow::Result<Vec<PathBuf>> {
        Ok(self.commit_replacing(&[])?.0)
    }

    /// As [`commit`](Self::commit), and the files named in `earlier` (what an earlier run of the
    /// same command wrote into the target, as it recorded) that this set does not write leave
    /// with the commit: a map made without `--boundaries` after one with them does not leave the
    /// old `boundaries.csv` beside its new `map.json`. They are moved aside first and deleted
    /// with the stage, or put back if the commit fails. Returns the written paths and the
    /// retired names (sorted). Only regular files directly in the target are retired.
    ///
    /// Should putting a file back fail after a failed commit (the disk gone read-only midway),
    /// the files that could not be put back are kept in `DIR/.compactor-recovered-PID-N`, which
    /// the error names, instead of being deleted with the stage.
    pub(crate) fn commit_replacing(
        self,
        earlier: &[String],
    ) -> anyhow::Result<(Vec<PathBuf>, Vec<String>)> {
        let log = self.stage.stage.clone().unwrap_or_default();
        let names = log
            .written
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone();
        let prev = self.stage.join(".previous");
        let mut stale: Vec<String> = earlier
            .iter()
            .filter(|n| !names.contains(n) && !n.contains('/') && !n.starts_with('.'))
            .filter(|n| {
                self.target
                    .join(n)
                    .symlink_metadata()
                    .is_ok_and(|m| m.file_type().is_file())
            })
            .cloned()
            .collect();
        stale.sort();
        stale.dedup();
        if let Some(checked) = &self.checked {
            debug_assert!(
                names.iter().all(|n| checked.declares(n)),
                "a file of {names:?} is not among those the command declared to its input check"
            );
            checked.check_names(&names)?;
            checked.check_names(&stale)?;
        }
        let mut retired: Vec<&str> = Vec::new();
        let mut result = Ok(());
        for name in &stale {
            if log.fail_retire_after.is_some_and(|n| retired.len() >= n) {
                result = Err(anyhow!("injected failure before moving `{name}` aside"));
                break;
            }
            let step = fs::create_dir_all(&prev)
                .and_then(|()| fs::rename(self.target.join(name), prev.join(name)));
            match step {
                Ok(()) => retired.push(name),
                Err(e) => {
                    result = Err(anyhow::Error::new(e).context(format!(
                        "moving the earlier `{}` aside",
                        self.target.join(name).display()
                    )));
                    break;
                }
            }
        }
        let mut moved: Vec<(&str, bool)> = Vec::new();
        let to_move = if result.is_ok() { &names[..] } else { &[] };
        for name in to_move {
            if log.fail_commit_after.is_some_and(|n| moved.len() >= n) {
                result = Err(anyhow!("injected failure before moving `{name}`"));
                break;
            }
            let (from, to) = (self.stage.join(name), self.target.join(name));
            let had = to.symlink_metadata().is_ok();
            let step = (|| {
                if had {
                    fs::create_dir_all(&prev)?;
                    fs::rename(&to, prev.join(name))?;
                }
                fs::rename(&from, &to)
            })();
            match step {
                Ok(()) => moved.push((name, had)),
                Err(e) => {
                    if had && !to.exists() {
                        let _ = fs::rename(prev.join(name), &to);
                    }
                    result = Err(anyhow::Error::new(e)
                        .context(format!("moving `{}` into place", to.display())));
                    break;
                }
            }
        }
        if let Err(e) = result {
            // Undo in reverse: the new file back into the stage, the old one back in place,
            // then the retired ones. Whatever cannot be put back is kept, not deleted.
            let mut lost = Vec::new();
            for (name, had) in moved.iter().rev() {
                let to = self.target.join(name);
                let _ = fs::rename(&to, self.stage.join(name));
                if *had && fs::rename(prev.join(name), &to).is_err() {
                    lost.push(*name);
                }
            }
            for name in retired.iter().rev() {
                if fs::rename(prev.join(name), self.target.join(name)).is_err() {
                    lost.push(*name);
                }
            }
            if !lost.is_empty() {
                // `.compactor-stage-HOST-PID-N` -> `.compactor-recovered-HOST-PID-N`
                let stage_name = self.stage.path().file_name().and_then(|n| n.to_str());
                let keep = self
                    .target
                    .join(&stage_name.unwrap_or(".compactor-stage").replacen(
                        "-stage",
                        "-recovered",
                        1,
                    ));
                let kept = fs::rename(&prev, &keep).is_ok();
                return Err(e.context(format!(
                    "writing the files into `{}`: the earlier {} could not be put back{}",
                    self.target.path().display(),
                    lost.join(", "),
                    if kept {
                        format!(
                            " and {} kept in `{}`",
                            if lost.len() == 1 { "is" } else { "are" },
                            keep.display()
                        )
                    } else {
                        String::new()
                    }
                )));
            }
            return Err(e.context(format!(
                "writing the files into `{}` (none of them was changed)",
                self.target.path().display()
            )));
        }
        sync_parent(&self.target.join("x"));
        Ok((names.iter().map(|n| self.target.join(n)).collect(), stale))
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(self.stage.path());
    }
}

/// `name` (a scenario's name, say) made safe as one component of a path: letters, digits, `-`,
/// `_` and single inner `.` are kept; anything else (`/`, `\\`, `:`, spaces, control
/// characters), `..` and leading dots become `_`, so `../../etc` cannot make a default output path
/// such as `runs/map-NAME` escape `runs/`. Empty names become `scenario`.
pub(crate) fn path_component(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    while s.contains("..") {
        s = s.replace("..", "__");
    }
    let dots = s.len() - s.trim_start_matches('.').len();
    s.replace_range(..dots, &"_".repeat(dots));
    if s.is_empty() {
        s.push_str("scenario");
    }
    s
}

/// What a file type is, for a message: "a regular file", "a character device".
fn file_kind(t: fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_file() {
        "a regular file"
    } else if t.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Where a single output goes: a file, or stdout for `-`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Target {
    /// Standard output (`-` on the command line).
    Stdout,
    /// A file, written atomically (through a symbolic link to the file it names); a device
    /// or a FIFO (`/dev/null`) is written into.
    File(PathBuf),
}

impl FromStr for Target {
    type Err = std::convert::Infallible;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(if s == "-" {
            Target::Stdout
        } else {
            Target::File(PathBuf::from(s))
        })
    }
}

impl fmt::Display for Target {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Target::Stdout => f.write_str("stdout"),
            Target::File(p) => write!(f, "{}", p.display()),
        }
    }
}

impl Target {
    /// Checks, before a command's work, that this target can take a file: not a directory, and
    /// in a directory that exists. The error names the path.
    pub(crate) fn check(&self) -> anyhow::Result<()> {
        match self {
            Target::Stdout => Ok(()),
            Target::File(path) => destination(path).map(drop).map_err(anyhow::Error::new),
        }
    }

    /// Writes through `write` to stdout (`stdout` is the command's result stream, normally
    /// [`Context::out`](crate::context::Context::out)) or atomically to the file.
    pub(crate) fn write_with<F>(&self, stdout: &mut dyn Write, write: F) -> anyhow::Result<()>
    where
        F: FnOnce(&mut dyn Write) -> anyhow::Result<()>,
    {
        match self {
            Target::Stdout => {
                write(stdout)?;
                // The results stream names stdout in its errors (crate::stdout).
                Ok(stdout.flush()?)
            }
            Target::File(path) => write_atomic(path, write),
        }
    }
}

/// Writes `path` atomically: temp file in the same directory, `write`, flush, fsync, rename.
///
/// On any error (or a panic in `write`) the temporary file is removed and `path` is untouched.
/// Errors name `path`. A symbolic link is followed, and a `path` that is not a regular file
/// (`/dev/null`) is written into ([`destination`]).
pub(crate) fn write_atomic<F>(path: &Path, write: F) -> anyhow::Result<()>
where
    F: FnOnce(&mut dyn Write) -> anyhow::Result<()>,
{
    write_atomic_as(path, path, write)
}

/// [`write_atomic`] to `path`, with errors naming `shown` (the final path of a staged file).
/// The temporary file and the rename are field-io's [`AtomicFile`], the workspace's one
/// atomic writer.
fn write_atomic_as<F>(path: &Path, shown: &Path, write: F) -> anyhow::Result<()>
where
    F: FnOnce(&mut dyn Write) -> anyhow::Result<()>,
{
    let what = || format!("writing `{}`", shown.display());
    let mut temp = AtomicFile::create(path).with_context(what)?;
    {
        let mut buf = BufWriter::new(temp.file_mut());
        write(&mut buf).with_context(what)?;
        buf.flush().with_context(what)?;
    }
    temp.commit().with_context(what)?;
    Ok(())
}

/// Checks `--csv` before the command's work ([`Target::check`]), so that a directory or a
/// missing directory is said at once, not after a long map.
pub(crate) fn check_table_target(target: Option<&Target>) -> anyhow::Result<()> {
    match target {
        Some(t) => t.check().with_context(|| format!("--csv {t}")),
        None => Ok(()),
    }
}

/// Writes a command's main table (`map.csv`, `forces.csv`, `timeseries.csv`) to `target`
/// (`--csv`): stdout for `-` (results only: the command's messages go to stderr), or a file,
/// atomically. Called after the command's other files are in place, so a failure here leaves
/// them whole; a reader that closes the pipe early ends the command with status 0.
pub(crate) fn write_table(
    target: &Target,
    ctx: &mut crate::context::Context,
    what: &str,
    bytes: &[u8],
) -> anyhow::Result<()> {
    target
        .write_with(ctx.out, |w| Ok(w.write_all(bytes)?))
        .with_context(|| format!("--csv {target}: writing {what}"))
}

/// This host's name as a stage's names it (one path component).
fn stage_host() -> String {
    path_component(&crate::lock::host_name())
}

/// The name of stage `n` of process `pid` on this host: `.compactor-stage-HOST-PID-N`.
fn stage_name(pid: u32, n: u64) -> String {
    format!(".compactor-stage-{}-{pid}-{n}", stage_host())
}

/// Removes the stages that killed runs on this host left in `dir`
/// (`.compactor-stage-HOST-PID-N` of a process that is no longer running: a Ctrl-C or a
/// `kill` ends a command without its clean-up), best effort. Only this host's: on a volume
/// that several machines write to, a process of another host cannot be looked up here, so
/// its stage stays (as does one named without a host, by an earlier version). Only where a
/// process can be looked up (`/proc`); a stage of a running process, this one's included,
/// and everything else in `dir` stay.
fn remove_stale_stages(dir: &Path) {
    let proc_dir = Path::new("/proc");
    if !proc_dir.join("self").exists() {
        return;
    }
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let host = stage_host();
    for entry in entries.flatten() {
        let name = entry.file_name();
        // HOST-PID-N from the right: a host name may hold `-` itself.
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.strip_prefix(".compactor-stage-"))
            .and_then(|rest| rest.rsplitn(3, '-').collect::<Vec<_>>().try_into().ok())
            .and_then(|[n, pid, on]: [&str; 3]| {
                let ours = on == host && n.parse::<u64>().is_ok();
                pid.parse::<u32>().ok().filter(|_| ours)
            })
        else {
            continue;
        };
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir && pid != std::process::id() && !proc_dir.join(pid.to_string()).exists() {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stage_left_by_a_killed_run_is_removed_by_the_next() {
        // No process has a PID above Linux's pid_max (4194304 at most).
        let dir = tmp_dir("stale");
        let dead = dir.join(stage_name(4_294_967_295, 0));
        fs::create_dir_all(&dead).unwrap();
        fs::write(dead.join("map.csv"), b"half").unwrap();
        let own = dir.join(stage_name(std::process::id(), 9999));
        fs::create_dir_all(&own).unwrap();
        let recovered = dir.join(".compactor-recovered-4294967295-0");
        fs::create_dir_all(&recovered).unwrap();
        let file = dir.join(stage_name(4_294_967_295, 1));
        fs::write(&file, b"a file, not a stage").unwrap();
        let set = OutputSet::begin(&dir).unwrap();
        let left = names(&dir);
        let host = stage_host();
        assert!(
            set.dir()
                .path()
                .to_string_lossy()
                .contains(&format!(".compactor-stage-{host}-{}-", std::process::id())),
            "{left:?}"
        );
        drop(set);
        if Path::new("/proc/self").exists() {
            assert!(!dead.exists(), "{left:?}");
        }
        assert!(own.is_dir() && recovered.is_dir(), "{left:?}");
        assert!(file.is_file(), "{left:?}");
        fs::remove_dir_all(&dir).unwrap();
    }

    /// Issue 23: on a volume shared by cluster nodes, a stage whose PID is not running *here*
    /// may be another node's live stage: only this host's stages are cleaned (and one of an
    /// earlier version, named without a host, is left alone).
    #[test]
    fn only_this_hosts_stages_are_cleaned() {
        let dir = tmp_dir("hosts");
        let host = stage_host();
        let other = dir.join(format!(".compactor-stage-other-{host}-node-4294967295-0"));
        let unnamed = dir.join(".compactor-stage-4294967295-0");
        let dashed = dir.join(format!(".compactor-stage-x-{host}-4294967295-0"));
        for d in [&other, &unnamed, &dashed] {
            fs::create_dir_all(d).unwrap();
        }
        drop(OutputSet::begin(&dir).unwrap());
        let left = names(&dir);
        assert!(other.is_dir() && unnamed.is_dir(), "{left:?}");
        assert!(
            dashed.is_dir(),
            "a host that ends in this one's name: {left:?}"
        );
        if Path::new("/proc/self").exists() {
            let dead = dir.join(stage_name(4_294_967_295, 3));
            fs::create_dir_all(&dead).unwrap();
            drop(OutputSet::begin(&dir).unwrap());
            assert!(!dead.exists(), "{:?}", names(&dir));
        }
        fs::remove_dir_all(&dir).unwrap();
    }

    /// A fresh, empty directory for one test.
    fn tmp_dir(tag: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("compactor-output-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn writes_and_replaces_files() {
        let dir = tmp_dir("replace");
        let out = OutputDir::create(dir.join("a/b")).unwrap();
        let p = out.write_bytes("x.txt", b"one").unwrap();
        out.write_bytes("x.txt", b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(names(out.path()), ["x.txt"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn error_mid_write_leaves_no_file_and_no_temp() {
        let dir = tmp_dir("midwrite");
        let out = OutputDir::create(&dir).unwrap();
        let err = out
            .write_with("half.csv", |w| {
                w.write_all(&[b'x'; 100_000])?; // past BufWriter's buffer: bytes hit the disk
                bail!("simulated failure after 100000 bytes")
            })
            .unwrap_err();
        let msg = format!("{err:#}");
        assert!(
            msg.contains("half.csv") && msg.contains("simulated"),
            "{msg}"
        );
        assert!(names(&dir).is_empty(), "left behind: {:?}", names(&dir));
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn failed_rewrite_keeps_the_previous_file() {
        let dir = tmp_dir("keep");
        let out = OutputDir::create(&dir).unwrap();
        out.write_bytes("map.csv", b"old").unwrap();
        let _ = out.write_with("map.csv", |w| {
            w.write_all(b"a,b\n")?;
            bail!("cell 7 failed to serialise")
        });
        assert_eq!(fs::read(dir.join("map.csv")).unwrap(), b"old");
        assert_eq!(names(&dir), ["map.csv"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn panic_mid_write_leaves_no_temp() {
        let dir = tmp_dir("panic");
        let out = OutputDir::create(&dir).unwrap();
        let result = std::panic::catch_unwind(|| {
            let _ = out.write_with("p.bin", |w| {
                w.write_all(b"partial")?;
                panic!("writer panicked");
            });
        });
        assert!(result.is_err());
        assert!(names(&dir).is_empty(), "left behind: {:?}", names(&dir));
        fs::remove_dir_all(&dir).unwrap();
    }

    /// A set whose `n`-th write (0-based) or `n`-th rename fails.
    fn failing_set(dir: &Path, writes: Option<usize>, renames: Option<usize>) -> OutputSet {
        let mut set = OutputSet::begin(dir).unwrap();
        set.stage.stage = Some(Arc::new(StageLog {
            target: dir.to_path_buf(),
            fail_after: writes,
            fail_commit_after: renames,
            ..StageLog::default()
        }));
        set
    }

    #[test]
    fn a_set_appears_whole_or_not_at_all() {
        let dir = tmp_dir("set");
        let out = OutputDir::create(&dir).unwrap();
        out.write_bytes("a.csv", b"old a").unwrap();
        out.write_bytes("journal.jsonl", b"kept").unwrap();

        // The third file fails to write (a full disk): nothing of the set is in place.
        let set = failing_set(&dir, Some(2), None);
        set.dir().write_bytes("a.csv", b"new a").unwrap();
        set.dir().write_bytes("b.csv", b"new b").unwrap();
        let e = set.dir().write_bytes("c.json", b"{}").unwrap_err();
        assert!(format!("{e:#}").contains("injected failure"), "{e:#}");
        drop(set);
        assert_eq!(names(&dir), ["a.csv", "journal.jsonl"]);
        assert_eq!(fs::read(dir.join("a.csv")).unwrap(), b"old a");

        // A rename fails midway through the commit: the moved files go back, the old come back.
        let set = failing_set(&dir, None, Some(1));
        set.dir().write_bytes("a.csv", b"new a").unwrap();
        set.dir().write_bytes("b.csv", b"new b").unwrap();
        let e = set.commit().unwrap_err();
        assert!(
            format!("{e:#}").contains("none of them was changed"),
            "{e:#}"
        );
        assert_eq!(names(&dir), ["a.csv", "journal.jsonl"]);
        assert_eq!(fs::read(dir.join("a.csv")).unwrap(), b"old a");

        // A good set replaces its files and leaves the others.
        let set = OutputSet::begin(&dir).unwrap();
        set.dir().write_bytes("b.csv", b"new b").unwrap();
        set.dir().write_bytes("a.csv", b"new a").unwrap();
        let files = set.commit().unwrap();
        assert_eq!(files, [dir.join("b.csv"), dir.join("a.csv")]);
        assert_eq!(names(&dir), ["a.csv", "b.csv", "journal.jsonl"]);
        assert_eq!(fs::read(dir.join("a.csv")).unwrap(), b"new a");
        assert_eq!(fs::read(dir.join("journal.jsonl")).unwrap(), b"kept");
        fs::remove_dir_all(&dir).unwrap();
    }

    /// A set that retires an earlier run's files: they go with a good commit, come back with a
    /// failed one (a failure while moving them aside, or while moving the new files in), and a
    /// file the earlier run did not record is never touched.
    #[test]
    fn an_earlier_runs_files_that_a_set_does_not_write_leave_with_its_commit() {
        let dir = tmp_dir("retire");
        let out = OutputDir::create(&dir).unwrap();
        for name in ["a.csv", "old.csv", "older.csv", "notes.txt"] {
            out.write_bytes(name, b"before").unwrap();
        }
        // What an earlier run recorded: notes.txt is not among it.
        let ours: Vec<String> = ["a.csv", "old.csv", "older.csv", "gone.csv"]
            .map(String::from)
            .to_vec();

        // The second retirement fails: the first is put back, nothing else moved.
        let mut set = OutputSet::begin(&dir).unwrap();
        set.stage.stage = Some(Arc::new(StageLog {
            target: dir.to_path_buf(),
            fail_retire_after: Some(1),
            ..StageLog::default()
        }));
        set.dir().write_bytes("a.csv", b"new a").unwrap();
        let e = set.commit_replacing(&ours).unwrap_err();
        assert!(
            format!("{e:#}").contains("none of them was changed"),
            "{e:#}"
        );
        assert_eq!(names(&dir), ["a.csv", "notes.txt", "old.csv", "older.csv"]);
        assert_eq!(fs::read(dir.join("a.csv")).unwrap(), b"before");

        // A rename fails midway: the retired files are back, the replaced one is the old one.
        let set = failing_set(&dir, None, Some(1));
        set.dir().write_bytes("a.csv", b"new a").unwrap();
        set.dir().write_bytes("b.csv", b"new b").unwrap();
        let e = set.commit_replacing(&ours).unwrap_err();
        assert!(
            format!("{e:#}").contains("none of them was changed"),
            "{e:#}"
        );
        assert_eq!(names(&dir), ["a.csv", "notes.txt", "old.csv", "older.csv"]);
        assert_eq!(fs::read(dir.join("old.csv")).unwrap(), b"before");

        let set = OutputSet::begin(&dir).unwrap();
        set.dir().write_bytes("a.csv", b"new a").unwrap();
        let (files, retired) = set.commit_replacing(&ours).unwrap();
        assert_eq!(files, [dir.join("a.csv")]);
        assert_eq!(retired, ["old.csv", "older.csv"]);
        assert_eq!(names(&dir), ["a.csv", "notes.txt"]);
        assert_eq!(fs::read(dir.join("a.csv")).unwrap(), b"new a");
        fs::remove_dir_all(&dir).unwrap();
    }

    /// The commit of a checked set replaces no input, also one that came under a name of the
    /// set after the check (a link made while the command ran).
    #[test]
    fn a_checked_set_does_not_commit_over_an_input() {
        let dir = tmp_dir("checked");
        let rec = dir.join("rec.csv");
        fs::write(&rec, b"recording").unwrap();
        let out = dir.join("out");
        let inputs = crate::inputs::Inputs::new().file("the recording", "rec.csv", &rec);
        let checked = inputs
            .check_dir("--out", &out, |n| n == "forces.csv")
            .unwrap();
        let set = OutputSet::begin_checked(&checked).unwrap();
        set.dir().write_bytes("forces.csv", b"forces").unwrap();
        fs::hard_link(&rec, out.join("forces.csv")).unwrap();
        let e = set.commit().unwrap_err();
        assert!(format!("{e:#}").contains("is the recording"), "{e:#}");
        assert_eq!(fs::read(&rec).unwrap(), b"recording");
        assert_eq!(names(&out), ["forces.csv"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn dash_means_stdout() {
        let target: Target = "-".parse().unwrap();
        assert_eq!(target, Target::Stdout);
        let mut stdout = Vec::new();
        target
            .write_with(&mut stdout, |w| Ok(w.write_all(b"a,b\n")?))
            .unwrap();
        assert_eq!(stdout, b"a,b\n");
        let dir = tmp_dir("target");
        let file: Target = dir.join("t.csv").to_str().unwrap().parse().unwrap();
        file.write_with(&mut stdout, |w| Ok(w.write_all(b"x\n")?))
            .unwrap();
        assert_eq!(stdout, b"a,b\n", "a file target leaves stdout alone");
        assert_eq!(fs::read_to_string(dir.join("t.csv")).unwrap(), "x\n");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn missing_directory_is_named() {
        let dir = tmp_dir("missing");
        let target = dir.join("no/such/dir/f.csv");
        let e = format!("{:#}", write_atomic(&target, |_| Ok(())).unwrap_err());
        assert!(e.contains("no/such/dir"), "{e}");
        fs::remove_dir_all(&dir).unwrap();
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_module_docs() {
        use crate::output::OutputDir;
        let dir = std::env::temp_dir().join(format!("compactor-doc-out-{}", std::process::id()));
        let out = OutputDir::create(&dir).unwrap();
        out.write_bytes("events.csv", b"t_s,kind\n0.0125,liftoff\n")
            .unwrap();
        assert!(dir.join("events.csv").is_file());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The example that was in the docs.
    #[test]
    fn example_of_outputset() {
        use crate::output::OutputSet;
        let dir = std::env::temp_dir().join(format!("compactor-doc-set-{}", std::process::id()));
        let set = OutputSet::begin(&dir).unwrap();
        set.dir().write_bytes("a.csv", b"x\n").unwrap();
        set.dir().write_bytes("a.json", b"[1, 2]\n").unwrap();
        assert!(
            !dir.join("a.csv").exists(),
            "nothing is in place before the commit"
        );
        let files = set.commit().unwrap();
        assert_eq!(files, [dir.join("a.csv"), dir.join("a.json")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The example that was in the docs.
    #[test]
    fn example_of_path_component() {
        use crate::output::path_component;
        assert_eq!(path_component("frame1"), "frame1");
        assert_eq!(path_component("../../etc/x"), "______etc_x");
        assert_eq!(path_component("v1.2 fit"), "v1.2_fit");
    }
}
