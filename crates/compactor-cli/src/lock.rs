//! One writer per map: an exclusive advisory lock, held for as long as a run writes a map's
//! journal (or a merge writes a map's files), so that a second run into the same files is
//! refused, naming the process that holds them, instead of interleaving its lines with the
//! first's.
//!
//! The lock is an `fcntl` record lock on the whole of a small file beside the journal,
//! `DIR/.NAME.lock`, in which the holder writes who it is (host, process, start, command) for
//! the refusal to name, across hosts too. `fcntl` locks are the ones NFS carries to the server
//! (NLM for NFSv3, part of the protocol in NFSv4), so runs on two nodes of a cluster exclude
//! each other on a shared volume. On Linux it is an open-file-description lock
//! (`F_OFD_SETLK`: owned by the open file, not the process, so no other open and close of the
//! file in the process can drop it), elsewhere, or on a kernel without those, the POSIX one
//! (`F_SETLK`). The kernel drops the lock with its process, and an NFS server when the client
//! node stops renewing it, so a killed run leaves nothing that blocks the next: a lock file
//! left behind is a name, not a lock. Its holder removes it at the end.

use std::fs::{self, File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use anyhow::{bail, Context as _};
use serde::{Deserialize, Serialize};

/// Who holds a lock: written into the lock file by its holder, read by a run it refuses.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Holder {
    /// The host name of the holder's machine.
    pub(crate) host: String,
    /// Its process ID (on that host).
    pub pid: u32,
    /// When it took the lock, seconds since 1970-01-01 UTC.
    pub(crate) since_unix_s: u64,
    /// Its command line.
    pub(crate) command: String,
}

impl Holder {
    /// This process.
    fn this_process() -> Self {
        let since_unix_s = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let mut command = std::env::args_os()
            .map(|a| a.to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join(" ");
        if command.chars().count() > 300 {
            command = command.chars().take(300).collect::<String>() + " ...";
        }
        Self {
            host: host_name(),
            pid: std::process::id(),
            since_unix_s,
            command,
        }
    }
}

impl std::fmt::Display for Holder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "process {} on host {}, since {} (`{}`)",
            self.pid,
            self.host,
            utc(self.since_unix_s),
            self.command
        )
    }
}

/// An exclusive lock on one map's journal (and, for a whole map, its files), held until it
/// is dropped.
#[derive(Debug)]
pub struct WriterLock {
    path: PathBuf,
    /// The locked file; `None` where the file system has no locks (see [`Self::unsupported`]).
    file: Option<File>,
    unsupported: Option<String>,
}

/// Attempts at taking a lock whose file another run removes meanwhile.
const ATTEMPTS: usize = 8;

impl WriterLock {
    /// Takes the lock of `name` (`journal.jsonl`, `shard-K-of-N.jsonl`) in `dir`, the file
    /// `dir/.NAME.lock`; `what` names what it guards in the refusal (`the map in `runs/x``).
    ///
    /// Held by another process: an error naming that process (host, PID, since when, command)
    /// with exit status 2. On a file system without locks the lock is not held and
    /// [`unsupported`](Self::unsupported) says so, for the caller to warn.
    pub fn acquire(dir: &Path, name: &str, what: &str) -> anyhow::Result<Self> {
        let path = dir.join(format!(".{name}.lock"));
        for _ in 0..ATTEMPTS {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .with_context(|| {
                    format!(
                        "cannot create the lock file `{}` (is the directory writable?)",
                        path.display()
                    )
                })?;
            match sys::try_lock(&file) {
                Ok(()) => {}
                Err(sys::Refused::Busy) => {
                    let who = read_holder(&path).map_or_else(
                        || "another process (it has not written who it is yet)".to_string(),
                        |h| h.to_string(),
                    );
                    crate::usage_bail!(
                        "{what} is being written by another run: {who}; it holds the lock `{}`. \
                         Wait for it to end, or stop it, then run this again (two writers \
                         would interleave their lines; the lock goes with its process, so a \
                         run that was killed leaves nothing to delete)",
                        path.display()
                    );
                }
                Err(sys::Refused::Unsupported(e)) => {
                    return Ok(Self {
                        unsupported: Some(format!(
                            "cannot lock `{}` ({e}): the file system has no locks, so a second \
                             run into the same files would not be stopped; run one at a time",
                            path.display()
                        )),
                        path,
                        file: None,
                    });
                }
                Err(sys::Refused::Other(e)) => {
                    return Err(e).with_context(|| format!("locking `{}`", path.display()))
                }
            }
            // The previous holder removes the file as it ends: a lock on a file that is no
            // longer at `path` guards nothing, so open it again.
            if !sys::same_file(&file, &path) {
                continue;
            }
            // Who holds it, for a refused run to name; without it the lock still holds.
            let me = serde_json::to_string(&Holder::this_process()).unwrap_or_default();
            let _ = file
                .set_len(0)
                .and_then(|()| file.seek(SeekFrom::Start(0)))
                .and_then(|_| file.write_all(format!("{me}\n").as_bytes()))
                .and_then(|()| file.sync_data());
            return Ok(Self {
                path,
                file: Some(file),
                unsupported: None,
            });
        }
        bail!(
            "cannot take the lock `{}`: it was removed and made again {ATTEMPTS} times while \
             this run took it",
            path.display()
        )
    }

    /// Why the lock is not held (the file system has no locks), for a warning; `None` when
    /// it is held.
    pub fn unsupported(&self) -> Option<&str> {
        self.unsupported.as_deref()
    }
}

impl Drop for WriterLock {
    fn drop(&mut self) {
        // Removed while still locked, so a run that opened it meanwhile sees it is gone.
        if let Some(file) = &self.file {
            if sys::same_file(file, &self.path) {
                let _ = fs::remove_file(&self.path);
            }
        }
    }
}

/// The holder written in the lock file at `path`, if it can be read.
fn read_holder(path: &Path) -> Option<Holder> {
    let mut text = String::new();
    File::open(path).ok()?.read_to_string(&mut text).ok()?;
    serde_json::from_str(text.trim()).ok()
}

/// This machine's host name (`localhost` when it has none).
pub fn host_name() -> String {
    sys::host_name()
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "localhost".into())
}

/// Seconds since 1970 as a UTC date and time, `2024-03-01 12:00:00 UTC`.
pub(crate) fn utc(secs: u64) -> String {
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    // Days to a civil date (H. Hinnant's algorithm, proleptic Gregorian calendar).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(unix)]
mod sys {
    use std::fs::File;
    use std::io;
    use std::os::fd::AsRawFd;
    use std::os::unix::fs::MetadataExt;
    use std::path::Path;

    /// Why a lock was not taken.
    pub(crate) enum Refused {
        /// Another holder has it.
        Busy,
        /// The file system has no locks (NFS without a lock manager, say).
        Unsupported(io::Error),
        /// Anything else.
        Other(io::Error),
    }

    /// A write lock of the whole file, however long it grows (`l_start = l_len = 0`).
    fn whole_file() -> libc::flock {
        // SAFETY: `flock` is plain data, for which all zeros is a valid value.
        let mut l: libc::flock = unsafe { std::mem::zeroed() };
        l.l_type = libc::F_WRLCK as _;
        l.l_whence = libc::SEEK_SET as _;
        l
    }

    /// Takes the lock on `file` without waiting.
    pub(crate) fn try_lock(file: &File) -> Result<(), Refused> {
        let (fd, l) = (file.as_raw_fd(), whole_file());
        #[cfg(target_os = "linux")]
        {
            // SAFETY: `fd` is open for as long as `file` lives, and `l` is a valid `flock`.
            if unsafe { libc::fcntl(fd, libc::F_OFD_SETLK, &l) } == 0 {
                return Ok(());
            }
            let e = io::Error::last_os_error();
            // EINVAL: a kernel before 3.15, without OFD locks; take the POSIX one.
            if e.raw_os_error() != Some(libc::EINVAL) {
                return Err(refused(e));
            }
        }
        // SAFETY: as above.
        if unsafe { libc::fcntl(fd, libc::F_SETLK, &l) } == 0 {
            Ok(())
        } else {
            Err(refused(io::Error::last_os_error()))
        }
    }

    fn refused(e: io::Error) -> Refused {
        match e.raw_os_error() {
            Some(c) if c == libc::EAGAIN || c == libc::EACCES => Refused::Busy,
            Some(c)
                if c == libc::ENOLCK
                    || c == libc::EOPNOTSUPP
                    || c == libc::ENOTSUP
                    || c == libc::ENOSYS =>
            {
                Refused::Unsupported(e)
            }
            _ => Refused::Other(e),
        }
    }

    /// Whether `file` is the file at `path` now.
    pub(crate) fn same_file(file: &File, path: &Path) -> bool {
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }

    /// The host name, from `gethostname`.
    pub(crate) fn host_name() -> Option<String> {
        let mut buf = [0u8; 256];
        // SAFETY: the buffer is valid for its whole length; the name is cut at its first NUL.
        if unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) } != 0 {
            return None;
        }
        let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
        Some(String::from_utf8_lossy(&buf[..end]).into_owned())
    }
}

#[cfg(not(unix))]
mod sys {
    use std::fs::{File, TryLockError};
    use std::io;
    use std::path::Path;

    /// Why a lock was not taken.
    pub(crate) enum Refused {
        /// Another holder has it.
        Busy,
        /// The file system has no locks.
        Unsupported(io::Error),
        /// Anything else.
        Other(io::Error),
    }

    /// Takes the lock on `file` without waiting (`LockFileEx` on Windows).
    pub(crate) fn try_lock(file: &File) -> Result<(), Refused> {
        match file.try_lock() {
            Ok(()) => Ok(()),
            Err(TryLockError::WouldBlock) => Err(Refused::Busy),
            Err(TryLockError::Error(e)) if e.kind() == io::ErrorKind::Unsupported => {
                Err(Refused::Unsupported(e))
            }
            Err(TryLockError::Error(e)) => Err(Refused::Other(e)),
        }
    }

    /// Whether `file` is the file at `path` now (a file in use cannot be removed here).
    pub(crate) fn same_file(_file: &File, path: &Path) -> bool {
        path.exists()
    }

    /// The host name, from the environment.
    pub(crate) fn host_name() -> Option<String> {
        std::env::var("COMPUTERNAME").ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_dates() {
        assert_eq!(utc(0), "1970-01-01 00:00:00 UTC");
        // A leap day, and the last second of a year.
        assert_eq!(utc(951_782_400), "2000-02-29 00:00:00 UTC");
        assert_eq!(utc(1_704_067_199), "2023-12-31 23:59:59 UTC");
    }

    /// Within one process too (an open-file-description lock on Linux): the second taker is
    /// refused, naming the holder; the lock file goes with the lock.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_second_taker_is_refused_naming_the_holder() {
        let dir = std::env::temp_dir().join(format!("compactor-lock-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let first = WriterLock::acquire(&dir, "journal.jsonl", "the map").unwrap();
        assert!(first.unsupported().is_none());
        let e = WriterLock::acquire(&dir, "journal.jsonl", "the map").unwrap_err();
        let text = format!("{e:#}");
        assert!(
            text.contains("the map is being written by another run")
                && text.contains(&format!("process {} on host", std::process::id()))
                && text.contains(".journal.jsonl.lock"),
            "{text}"
        );
        assert!(e
            .chain()
            .any(|c| c.downcast_ref::<crate::context::UsageError>().is_some()));
        // Another journal in the same directory is another lock.
        let shard = WriterLock::acquire(&dir, "shard-0-of-2.jsonl", "the shard").unwrap();
        drop((first, shard));
        assert!(!dir.join(".journal.jsonl.lock").exists());
        let again = WriterLock::acquire(&dir, "journal.jsonl", "the map").unwrap();
        drop(again);
        fs::remove_dir_all(&dir).unwrap();
    }
}
