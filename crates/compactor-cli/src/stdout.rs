//! The results stream: stdout as every command writes it, through one checked writer.
//!
//! [`CheckedStdout`] names stdout in its errors (a full disk says `writing to stdout: No space
//! left on device`, not a bare OS error), and remembers the first failure: every later write and
//! flush fails the same way, so a command that dropped an error still ends with it, and
//! [`app::run`](crate::app::run) can tell a reader that closed the pipe (success, quietly) from
//! a failed write (an error) whatever the command's error chain kept of it.

use std::io::{self, Write};

/// A writer for a command's results whose errors name stdout and stay (see the module docs).
#[derive(Debug)]
pub(crate) struct CheckedStdout<W: Write> {
    inner: W,
    /// The first failure: its kind and its message (naming stdout).
    failed: Option<(io::ErrorKind, String)>,
}

impl<W: Write> CheckedStdout<W> {
    /// Results written into `inner` (stdout behind a buffer, in the binary).
    pub(crate) fn new(inner: W) -> Self {
        Self {
            inner,
            failed: None,
        }
    }

    /// The kind of the first write error, if there was one.
    pub(crate) fn failure(&self) -> Option<io::ErrorKind> {
        self.failed.as_ref().map(|(kind, _)| *kind)
    }

    /// True when the reader closed the pipe before all results were written (`| head`).
    pub(crate) fn reader_closed(&self) -> bool {
        self.failure() == Some(io::ErrorKind::BrokenPipe)
    }

    /// The writer inside.
    #[cfg(test)]
    pub(crate) fn into_inner(self) -> W {
        self.inner
    }

    /// `result` of a write to `inner`, or the first failure again once there was one.
    fn checked<T>(&mut self, result: impl FnOnce(&mut W) -> io::Result<T>) -> io::Result<T> {
        if let Some((kind, message)) = &self.failed {
            return Err(io::Error::new(*kind, message.clone()));
        }
        result(&mut self.inner).map_err(|e| {
            if e.kind() == io::ErrorKind::Interrupted {
                // Retried by `write_all`; not a failure of the stream.
                return e;
            }
            let message = format!("writing to stdout: {e}");
            self.failed = Some((e.kind(), message.clone()));
            io::Error::new(e.kind(), message)
        })
    }
}

impl<W: Write> Write for CheckedStdout<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.checked(|w| w.write(buf))
    }

    fn flush(&mut self) -> io::Result<()> {
        self.checked(|w| w.flush())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A writer that takes `room` bytes and then fails with `kind`.
    struct Full {
        room: usize,
        kind: io::ErrorKind,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.room == 0 {
                return Err(io::Error::from(self.kind));
            }
            let n = buf.len().min(self.room);
            self.room -= n;
            Ok(n)
        }

        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_write_error_names_stdout_keeps_its_kind_and_stays() {
        let mut out = CheckedStdout::new(Full {
            room: 4,
            kind: io::ErrorKind::StorageFull,
        });
        let e = out.write_all(b"frame1\n").unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::StorageFull);
        assert!(e.to_string().starts_with("writing to stdout: "), "{e}");
        assert_eq!(out.failure(), Some(io::ErrorKind::StorageFull));
        assert!(!out.reader_closed());
        // Later writes and the final flush fail alike, though the inner writer would take them.
        out.inner.room = 100;
        assert_eq!(out.write(b"x").unwrap_err().to_string(), e.to_string());
        assert_eq!(out.flush().unwrap_err().kind(), io::ErrorKind::StorageFull);
    }

    #[test]
    fn a_closed_pipe_is_told_apart() {
        let mut out = CheckedStdout::new(Full {
            room: 0,
            kind: io::ErrorKind::BrokenPipe,
        });
        assert!(out.write_all(b"x").is_err());
        assert!(out.reader_closed());
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_module_docs() {
        use crate::stdout::CheckedStdout;
        use std::io::Write;
        let mut out = CheckedStdout::new(Vec::new());
        writeln!(out, "frame1").unwrap();
        assert!(out.failure().is_none());
        assert_eq!(out.into_inner(), b"frame1\n");
    }
}
