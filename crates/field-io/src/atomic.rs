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

/// A temporary file beside its target that deletes itself unless [`commit`](Self::commit)ted.
#[derive(Debug)]
pub struct AtomicFile {
    temp: PathBuf,
    target: PathBuf,
    file: File,
    keep: bool,
}

impl AtomicFile {
    /// Opens a new temporary file in `target`'s directory (the current directory for a bare
    /// file name).
    pub fn create(target: impl AsRef<Path>) -> Result<Self, AtomicWriteError> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let target = target.as_ref();
        let name = target
            .file_name()
            .ok_or_else(|| AtomicWriteError::NotAFile {
                path: target.to_path_buf(),
            })?
            .to_string_lossy();
        let dir = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let temp = dir.join(format!(".{name}.tmp-{}-{n}", std::process::id()));
            match OpenOptions::new().write(true).create_new(true).open(&temp) {
                Ok(file) => {
                    return Ok(Self {
                        temp,
                        target: target.to_path_buf(),
                        file,
                        keep: false,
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

    /// The temporary file, to write into (wrap it in a [`BufWriter`] for small writes).
    pub fn file_mut(&mut self) -> &mut File {
        &mut self.file
    }

    /// Fsyncs the temporary file, renames it over the target and syncs the directory (best
    /// effort); returns the file's size in bytes.
    pub fn commit(mut self) -> io::Result<u64> {
        self.file.sync_all()?;
        let bytes = self.file.metadata()?.len();
        fs::rename(&self.temp, &self.target)?;
        self.keep = true;
        sync_parent(&self.target);
        Ok(bytes)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.keep {
            let _ = fs::remove_file(&self.temp);
        }
    }
}

/// Writes `path` atomically through `write` (buffered): temporary file, `write`, flush, fsync,
/// rename. Returns the file's size in bytes. On any error (or a panic in `write`) the
/// temporary file is removed and `path` is untouched.
pub fn write_atomic<E, F>(path: impl AsRef<Path>, write: F) -> Result<u64, AtomicWriteError<E>>
where
    F: FnOnce(&mut dyn Write) -> Result<(), E>,
{
    let mut file = AtomicFile::create(path).map_err(|e| match e {
        AtomicWriteError::NotAFile { path } => AtomicWriteError::NotAFile { path },
        AtomicWriteError::Create { dir, source } => AtomicWriteError::Create { dir, source },
        AtomicWriteError::Io(e) => AtomicWriteError::Io(e),
        AtomicWriteError::Write(never) => match never {},
    })?;
    {
        let mut buf = BufWriter::with_capacity(1 << 16, file.file_mut());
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
}
