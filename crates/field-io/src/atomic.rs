//! Files that appear whole or not at all: the workspace's one temp-file-and-rename writer.
//!
//! [`AtomicFile::create`] opens a temporary file beside the target (`.NAME.tmp-PID-N` in the
//! same directory, so the rename is not a copy); [`AtomicFile::commit`] flushes it, fsyncs it,
//! renames it over the target and syncs the directory. Dropping an uncommitted file removes
//! the temporary file, also when the writer fails or panics, so a reader never sees a half
//! written file and a previous file of that name stays as it was. [`write_atomic`] wraps the
//! three steps around a closure. The CLI's `OutputSet` (a set of files moved into place
//! together) and the synthesiser's writers build on it.
//!
//! What is at the target decides how it is written ([`destination`]): a symbolic link is
//! followed, so the temporary file goes beside the file it names, which is replaced and the link
//! stays a link; something that is not a regular file (`/dev/null`, `/dev/stdout`, a FIFO) is
//! written into directly, with no temporary file and no rename, and stays what it was; a
//! directory is an error.
//!
//! ```
//! use std::io::Write;
//! # let dir = std::env::temp_dir().join(format!("field-io-doc-atomic-{}", std::process::id()));
//! # std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("events.csv");
//! field_io::atomic::write_atomic(&path, |w| w.write_all(b"t_s,kind\n"))?;
//! assert_eq!(std::fs::read(&path).unwrap(), b"t_s,kind\n");
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok::<(), field_io::atomic::AtomicWriteError<std::io::Error>>(())
//! ```

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use thiserror::Error;

/// Why an atomic write failed; `E` is the error of the caller's writer (none for
/// [`AtomicFile::create`]).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum AtomicWriteError<E = std::convert::Infallible> {
    /// The target has no file name (`/`, `..`).
    #[error("`{}` is not a file name", path.display())]
    NotAFile {
        /// The target path.
        path: PathBuf,
    },
    /// The target is a directory (or a link to one).
    #[error("`{}` is a directory; expected a file", path.display())]
    Directory {
        /// The target path.
        path: PathBuf,
    },
    /// What the target is cannot be found out (a loop of symbolic links, no permission to
    /// look, a file where a directory should be).
    #[error("cannot tell what `{}` is (expected a file or a device)", path.display())]
    Resolve {
        /// The target path.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: io::Error,
    },
    /// The target is not a regular file (a device, a FIFO) and cannot be opened for writing.
    #[error("cannot open `{}` for writing", path.display())]
    Open {
        /// The target path.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: io::Error,
    },
    /// The temporary file cannot be created in the target's directory.
    #[error(
        "cannot create a file in `{}` (does the directory exist and is it writable?)",
        dir.display()
    )]
    Create {
        /// The target's directory.
        dir: PathBuf,
        /// What the operating system said.
        #[source]
        source: io::Error,
    },
    /// Flushing, syncing or renaming the temporary file failed.
    #[error(transparent)]
    Io(io::Error),
    /// The caller's writer failed.
    #[error(transparent)]
    Write(E),
}

impl AtomicWriteError {
    /// The same error as one of a write whose writer fails with `E`.
    fn widen<E>(self) -> AtomicWriteError<E> {
        match self {
            Self::NotAFile { path } => AtomicWriteError::NotAFile { path },
            Self::Directory { path } => AtomicWriteError::Directory { path },
            Self::Resolve { path, source } => AtomicWriteError::Resolve { path, source },
            Self::Open { path, source } => AtomicWriteError::Open { path, source },
            Self::Create { dir, source } => AtomicWriteError::Create { dir, source },
            Self::Io(e) => AtomicWriteError::Io(e),
            Self::Write(never) => match never {},
        }
    }
}

/// How a target is written, from what is there now ([`destination`]).
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Destination {
    /// A regular file, or nothing yet: a temporary file beside this path is renamed over it.
    /// The path is the target with its symbolic links followed, so a link stays a link.
    Replace(PathBuf),
    /// Not a regular file (a device such as `/dev/null`, a FIFO, a socket, the process's own
    /// stdout): the target is opened and written into, with nothing to make atomic.
    Stream(PathBuf),
}

/// Decides how writing `target` goes (what [`AtomicFile::create`] does), so that a command can
/// check its output paths before long work: a regular file or a name not yet taken is replaced
/// through a temporary file, a symbolic link is followed to the file it names (which may not
/// exist yet), anything else but a directory is written into. Errors for a directory, a
/// missing directory to put the file in, and a path that has no file name or cannot be
/// followed; every error names the path.
pub fn destination(target: impl AsRef<Path>) -> Result<Destination, AtomicWriteError> {
    let target = target.as_ref();
    let resolve = |source| AtomicWriteError::Resolve {
        path: target.to_path_buf(),
        source,
    };
    // `metadata` follows every link, the kernel's own in /proc included.
    match fs::metadata(target) {
        Ok(m) if m.is_dir() => {
            return Err(AtomicWriteError::Directory {
                path: target.to_path_buf(),
            })
        }
        Ok(m) if !m.is_file() => return Ok(Destination::Stream(target.to_path_buf())),
        Ok(_) => {}
        Err(e) if e.kind() == io::ErrorKind::NotFound => {}
        Err(e) => return Err(resolve(e)),
    }
    let Some(path) = follow_links(target).map_err(resolve)? else {
        // Through a link to one of the process's open files (`/dev/stdout` to a file): into
        // that file, as `-` would, not a new file in its place.
        return Ok(Destination::Stream(target.to_path_buf()));
    };
    if path.file_name().is_none() {
        return Err(AtomicWriteError::NotAFile {
            path: target.to_path_buf(),
        });
    }
    let dir = parent_dir(&path);
    match fs::metadata(dir) {
        Ok(m) if m.is_dir() => Ok(Destination::Replace(path)),
        Ok(_) => Err(AtomicWriteError::Create {
            dir: dir.to_path_buf(),
            source: io::Error::other("not a directory"),
        }),
        Err(source) => Err(AtomicWriteError::Create {
            dir: dir.to_path_buf(),
            source,
        }),
    }
}

/// `path` with its symbolic links followed to what is not a link (which need not exist);
/// `None` for a link into the process's open files (`/proc/self/fd/1`, `/dev/fd/1`).
fn follow_links(path: &Path) -> io::Result<Option<PathBuf>> {
    /// As many links as Linux follows before it says ELOOP.
    const MAX_LINKS: usize = 40;
    let mut path = path.to_path_buf();
    for _ in 0..=MAX_LINKS {
        match fs::symlink_metadata(&path) {
            Ok(m) if m.file_type().is_symlink() => {
                if is_open_file_link(&path) {
                    return Ok(None);
                }
                // Relative to the link's directory; an absolute link replaces the whole path.
                path = parent_dir(&path).join(fs::read_link(&path)?);
            }
            Ok(_) => return Ok(Some(path)),
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Some(path)),
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::other(format!(
        "more than {MAX_LINKS} symbolic links in a row"
    )))
}

/// Whether `link` is one of the kernel's links to a process's open files, whose text is not
/// always a path (`pipe:[1234]`).
fn is_open_file_link(link: &Path) -> bool {
    cfg!(unix) && (link.starts_with("/proc") || link.starts_with("/dev/fd"))
}

/// The directory of `path` (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// A temporary file beside its target that deletes itself unless [`commit`](Self::commit)ted;
/// or, for a target that is not a regular file ([`Destination::Stream`]), the target itself.
#[derive(Debug)]
pub struct AtomicFile {
    file: File,
    /// The temporary file and the file it replaces; `None` when writing into the target.
    replace: Option<(PathBuf, PathBuf)>,
    keep: bool,
    /// Bytes written through the [`Write`] impl.
    written: u64,
}

impl AtomicFile {
    /// Opens a new temporary file in the directory of `target` (the current directory for a
    /// bare file name), or of the file a symbolic link `target` names; opens `target` itself if
    /// it is not a regular file ([`destination`]).
    pub fn create(target: impl AsRef<Path>) -> Result<Self, AtomicWriteError> {
        let target = match destination(target)? {
            Destination::Replace(path) => path,
            Destination::Stream(path) => {
                // Append: into a file reached through `/dev/stdout` as the shell opened it
                // (after what was written before, also with `>>`); no matter for a device.
                let file = OpenOptions::new()
                    .append(true)
                    .open(&path)
                    .map_err(|source| AtomicWriteError::Open { path, source })?;
                return Ok(Self {
                    file,
                    replace: None,
                    keep: false,
                    written: 0,
                });
            }
        };
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let name = target
            .file_name()
            .ok_or_else(|| AtomicWriteError::NotAFile {
                path: target.to_path_buf(),
            })?
            .to_string_lossy();
        let dir = parent_dir(&target);
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let temp = dir.join(format!(".{name}.tmp-{}-{n}", std::process::id()));
            match OpenOptions::new().write(true).create_new(true).open(&temp) {
                Ok(file) => {
                    return Ok(Self {
                        file,
                        replace: Some((temp, target.clone())),
                        keep: false,
                        written: 0,
                    })
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(source) => {
                    return Err(AtomicWriteError::Create {
                        dir: dir.to_path_buf(),
                        source,
                    })
                }
            }
        }
    }

    /// The temporary file (or the target written into), to write into (wrap it in a
    /// [`BufWriter`] for small writes). Writing through the `AtomicFile` itself also counts the
    /// bytes, for [`commit`](Self::commit)'s size of a target written into.
    pub fn file_mut(&mut self) -> &mut File {
        &mut self.file
    }

    /// Whether the target is written into directly ([`Destination::Stream`]): no temporary
    /// file, no rename.
    pub fn is_stream(&self) -> bool {
        self.replace.is_none()
    }

    /// Fsyncs the temporary file, renames it over the target and syncs the directory (best
    /// effort); returns the file's size in bytes. For a target written into, returns the bytes
    /// written through the `AtomicFile`'s [`Write`] impl (nothing to sync or rename).
    pub fn commit(mut self) -> io::Result<u64> {
        let Some((temp, target)) = &self.replace else {
            self.file.flush()?;
            return Ok(self.written);
        };
        self.file.sync_all()?;
        let bytes = self.file.metadata()?.len();
        fs::rename(temp, target)?;
        self.keep = true;
        sync_parent(target);
        Ok(bytes)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.file.write(buf)?;
        self.written += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let (Some((temp, _)), false) = (&self.replace, self.keep) {
            let _ = fs::remove_file(temp);
        }
    }
}

/// Writes `path` atomically through `write` (buffered): temporary file, `write`, flush, fsync,
/// rename. Returns the file's size in bytes. On any error (or a panic in `write`) the
/// temporary file is removed and `path` is untouched. A `path` that is not a regular file is
/// written into instead, and a symbolic link is followed ([`destination`]).
pub fn write_atomic<E, F>(path: impl AsRef<Path>, write: F) -> Result<u64, AtomicWriteError<E>>
where
    F: FnOnce(&mut dyn Write) -> Result<(), E>,
{
    let mut file = AtomicFile::create(path).map_err(AtomicWriteError::widen)?;
    {
        let mut buf = BufWriter::with_capacity(1 << 16, &mut file);
        write(&mut buf).map_err(AtomicWriteError::Write)?;
        buf.flush().map_err(AtomicWriteError::Io)?;
    }
    file.commit().map_err(AtomicWriteError::Io)
}

/// Makes a rename of `target` durable by syncing its directory, where the platform allows it
/// (best effort: errors are ignored).
pub fn sync_parent(target: &Path) {
    #[cfg(unix)]
    if let Some(dir) = target.parent() {
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    #[cfg(not(unix))]
    let _ = target;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp_dir(tag: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("field-io-atomic-{tag}-{}", std::process::id()));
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
    fn a_failed_writer_leaves_the_old_file_and_no_temp() {
        let dir = tmp_dir("fail");
        let path = dir.join("a.csv");
        assert_eq!(
            write_atomic::<io::Error, _>(&path, |w| w.write_all(b"old")).unwrap(),
            3
        );
        let e = write_atomic(&path, |w| {
            w.write_all(&[b'x'; 100_000])?;
            Err(io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(matches!(e, AtomicWriteError::Write(_)), "{e:?}");
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert_eq!(names(&dir), ["a.csv"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_directory_is_named_and_keeps_its_source() {
        let dir = tmp_dir("missing");
        let e = write_atomic::<io::Error, _>(dir.join("no/such/f.csv"), |_| Ok(())).unwrap_err();
        assert!(e.to_string().contains("no/such"), "{e}");
        assert!(std::error::Error::source(&e).is_some());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_regular_file_is_replaced_by_a_rename_not_rewritten() {
        let dir = tmp_dir("regular");
        let path = dir.join("a.csv");
        write_atomic::<io::Error, _>(&path, |w| w.write_all(b"old")).unwrap();
        // A second name for the old file: a rename leaves it as it was, a rewrite would not.
        fs::hard_link(&path, dir.join("old.csv")).unwrap();
        write_atomic::<io::Error, _>(&path, |w| w.write_all(b"new")).unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"new");
        assert_eq!(fs::read(dir.join("old.csv")).unwrap(), b"old");
        assert_eq!(names(&dir), ["a.csv", "old.csv"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_directory_is_named_and_left_alone() {
        let dir = tmp_dir("dir");
        let target = dir.join("out");
        fs::create_dir(&target).unwrap();
        let e = write_atomic::<io::Error, _>(&target, |w| w.write_all(b"x")).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains(&*target.to_string_lossy()) && msg.contains("directory"),
            "{msg}"
        );
        assert!(target.is_dir());
        assert_eq!(names(&dir), ["out"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_stays_a_link_and_its_target_is_replaced() {
        use std::os::unix::fs::symlink;
        let dir = tmp_dir("link");
        fs::create_dir(dir.join("real")).unwrap();
        let real = dir.join("real/map.csv");
        fs::write(&real, b"old").unwrap();
        // A relative link, and a link to that link.
        symlink("real/map.csv", dir.join("link.csv")).unwrap();
        symlink(dir.join("link.csv"), dir.join("link2.csv")).unwrap();
        for (link, text) in [("link.csv", &b"new"[..]), ("link2.csv", b"newer")] {
            let link = dir.join(link);
            write_atomic::<io::Error, _>(&link, |w| w.write_all(text)).unwrap();
            let kind = link.symlink_metadata().unwrap().file_type();
            assert!(kind.is_symlink(), "{} is no longer a link", link.display());
            assert_eq!(fs::read(&real).unwrap(), text);
        }
        assert_eq!(
            fs::read_link(dir.join("link.csv")).unwrap(),
            Path::new("real/map.csv")
        );
        assert_eq!(names(&dir), ["link.csv", "link2.csv", "real"]);
        assert_eq!(names(&dir.join("real")), ["map.csv"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_dangling_symlink_into_a_directory_creates_its_target() {
        use std::os::unix::fs::symlink;
        let dir = tmp_dir("dangling");
        fs::create_dir(dir.join("real")).unwrap();
        symlink("real/new.csv", dir.join("link.csv")).unwrap();
        write_atomic::<io::Error, _>(dir.join("link.csv"), |w| w.write_all(b"t_s\n")).unwrap();
        let kind = dir.join("link.csv").symlink_metadata().unwrap().file_type();
        assert!(kind.is_symlink(), "the link was replaced");
        assert_eq!(fs::read(dir.join("real/new.csv")).unwrap(), b"t_s\n");
        assert_eq!(names(&dir.join("real")), ["new.csv"]);
        // Into a directory that does not exist: the error names it, nothing is made.
        symlink("gone/new.csv", dir.join("gone.csv")).unwrap();
        let e = write_atomic::<io::Error, _>(dir.join("gone.csv"), |_| Ok(())).unwrap_err();
        assert!(e.to_string().contains("gone"), "{e}");
        assert_eq!(names(&dir), ["gone.csv", "link.csv", "real"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_written_into_and_stays_a_fifo() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tmp_dir("fifo");
        let fifo = dir.join("pipe.csv");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if !made.is_ok_and(|s| s.success()) {
            eprintln!("skipped: mkfifo is not available");
            return;
        }
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || fs::read(fifo))
        };
        let n = write_atomic::<io::Error, _>(&fifo, |w| w.write_all(b"a,b\n1,2\n")).unwrap();
        // Checked before the join: a writer that replaced the FIFO leaves the reader blocked.
        let kind = fifo.symlink_metadata().unwrap().file_type();
        assert!(kind.is_fifo(), "the FIFO was replaced: {kind:?}");
        assert_eq!(reader.join().unwrap().unwrap(), b"a,b\n1,2\n");
        assert_eq!(n, 8);
        assert_eq!(names(&dir), ["pipe.csv"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn dev_null_is_written_into_and_stays_a_device() {
        use std::os::unix::fs::{symlink, FileTypeExt};
        // First through a link of this test's own: a writer that replaced what it is given
        // would replace the link here and fail, before it could replace `/dev/null` itself
        // (tests run as root in containers).
        let dir = tmp_dir("null");
        let link = dir.join("null.csv");
        symlink("/dev/null", &link).unwrap();
        write_atomic::<io::Error, _>(&link, |w| w.write_all(b"x")).unwrap();
        let kind = link.symlink_metadata().unwrap().file_type();
        assert!(kind.is_symlink(), "the link to /dev/null was replaced");
        assert_eq!(names(&dir), ["null.csv"]);

        let null = Path::new("/dev/null");
        let n = write_atomic::<io::Error, _>(null, |w| w.write_all(&[b'x'; 100_000])).unwrap();
        assert_eq!(n, 100_000);
        assert!(fs::metadata(null).unwrap().file_type().is_char_device());
        // A device that refuses the bytes is an error, and stays a device.
        let full = Path::new("/dev/full");
        if fs::metadata(full).is_ok_and(|m| m.file_type().is_char_device()) {
            let e = write_atomic::<io::Error, _>(full, |w| w.write_all(b"x")).unwrap_err();
            assert!(e.to_string().contains("space"), "{e}");
            assert!(fs::metadata(full).unwrap().file_type().is_char_device());
        }
        fs::remove_dir_all(&dir).unwrap();
    }

    /// `/dev/stdout` redirected to a file (`> out.csv`, `>> out.csv`) is the process's open
    /// file: written into after what it has, not replaced by a new file of that name.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_link_to_an_open_file_is_written_into() {
        use std::os::unix::io::AsRawFd;
        let dir = tmp_dir("proc");
        let path = dir.join("out.csv");
        fs::write(&path, b"before\n").unwrap();
        fs::hard_link(&path, dir.join("same.csv")).unwrap();
        let open = OpenOptions::new().append(true).open(&path).unwrap();
        let fd = PathBuf::from(format!("/proc/self/fd/{}", open.as_raw_fd()));
        assert_eq!(destination(&fd).unwrap(), Destination::Stream(fd.clone()));
        write_atomic::<io::Error, _>(&fd, |w| w.write_all(b"after\n")).unwrap();
        assert_eq!(fs::read(dir.join("same.csv")).unwrap(), b"before\nafter\n");
        assert_eq!(names(&dir), ["out.csv", "same.csv"]);
        fs::remove_dir_all(&dir).unwrap();
    }
}
