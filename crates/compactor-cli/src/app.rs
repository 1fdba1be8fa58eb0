//! Running a parsed command line: the [`Context`] handlers write through, exit codes, and the
//! mapping of a handler's result to an exit status ([`finish`]).

use std::fmt::Display;
use std::io::{self, Write};

use crate::cli::{Cli, GlobalArgs};
use crate::stdout::CheckedStdout;

/// Exit statuses of `compactor`.
pub mod exit {
    /// Success; also when stdout was closed before all output was written (`| head`).
    pub const SUCCESS: u8 = 0;
    /// An error, printed on stderr.
    pub const FAILURE: u8 = 1;
    /// A usage error: an unknown flag or a value that does not parse (clap's own code).
    pub const USAGE: u8 = 2;
    /// Finished and wrote its results, but with warnings (printed on stderr), such as map cells
    /// left unresolved or failed.
    pub const WARNINGS: u8 = 3;
}

/// What a handler gets: where results and diagnostics go, and the global options.
///
/// Results (tables, listings, `-` outputs) go to [`out`](Self::out); notes and warnings to
/// stderr through [`note`](Self::note) and [`warn`](Self::warn). A warning turns the exit
/// status into [`exit::WARNINGS`].
pub struct Context<'a> {
    /// Results: stdout in the binary, a buffer in tests.
    pub out: &'a mut dyn Write,
    err: &'a mut dyn Write,
    global: GlobalArgs,
    warnings: usize,
}

impl<'a> Context<'a> {
    /// A context writing results to `out` and diagnostics to `err`.
    pub fn new(out: &'a mut dyn Write, err: &'a mut dyn Write, global: GlobalArgs) -> Self {
        Self {
            out,
            err,
            global,
            warnings: 0,
        }
    }

    /// The global options.
    pub fn global(&self) -> &GlobalArgs {
        &self.global
    }

    /// A note on stderr (`note: ...`), suppressed by `--quiet`.
    pub fn note(&mut self, message: impl Display) {
        if !self.global.quiet {
            // A diagnostic that cannot be written is not worth failing the run for.
            let _ = writeln!(self.err, "note: {message}");
        }
    }

    /// A plain line on stderr (no prefix), such as `scenario: frame1 (bundled, ...)`;
    /// suppressed by `--quiet`.
    pub fn info(&mut self, message: impl Display) {
        if !self.global.quiet {
            let _ = writeln!(self.err, "{message}");
        }
    }

    /// A warning on stderr (`warning: ...`); the run then exits with [`exit::WARNINGS`].
    pub fn warn(&mut self, message: impl Display) {
        self.warnings += 1;
        if !self.global.quiet {
            let _ = writeln!(self.err, "warning: {message}");
        }
    }

    /// Number of warnings so far.
    pub fn warnings(&self) -> usize {
        self.warnings
    }
}

/// Runs `cli` with results to `out` and diagnostics to `err`; returns the exit status.
///
/// A reader that closed `out` early ends the run with success and no message, whatever the
/// command made of the failed write; any other write error on `out` is the run's error.
pub fn run<W: Write>(cli: Cli, out: &mut CheckedStdout<W>, err: &mut dyn Write) -> u8 {
    let mut ctx = Context::new(out, err, cli.global.clone());
    let result = crate::commands::dispatch(&cli.command, &mut ctx).and_then(|()| {
        ctx.out.flush()?;
        Ok(())
    });
    let warnings = ctx.warnings();
    if out.reader_closed() {
        return exit::SUCCESS;
    }
    finish(result, warnings, err)
}

/// What `--help`, `--version` and a usage error end with: clap's text printed (help on stdout,
/// errors on stderr) and its status, or, when stdout cannot take the help, an error naming
/// stdout and status 1 (0 when the reader closed the pipe).
pub fn parse_error(e: &clap::Error, err: &mut dyn Write) -> u8 {
    let printed = e.print().and_then(|()| {
        if e.use_stderr() {
            Ok(())
        } else {
            io::stdout().flush()
        }
    });
    match printed {
        Ok(()) => u8::try_from(e.exit_code()).unwrap_or(exit::FAILURE),
        Err(_) if e.use_stderr() => exit::USAGE,
        Err(io) if io.kind() == io::ErrorKind::BrokenPipe => exit::SUCCESS,
        Err(io) => {
            let what = match e.kind() {
                clap::error::ErrorKind::DisplayVersion => "the version",
                _ => "the help",
            };
            let _ = writeln!(err, "error: writing {what} to stdout: {io}");
            exit::FAILURE
        }
    }
}

/// A usage error found after parsing (two flags that contradict each other, say): printed as
/// any error, but the exit status is [`exit::USAGE`], as for clap's own usage errors.
///
/// ```
/// use compactor_cli::app::{finish, exit, UsageError};
/// let e = anyhow::Error::new(UsageError("--max-periods 50 is not above --transient 100".into()));
/// assert_eq!(finish(Err(e), 0, &mut Vec::new()), exit::USAGE);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UsageError(pub String);

impl Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// Returns early with a [`UsageError`] (exit status 2).
#[macro_export]
macro_rules! usage_bail {
    ($($arg:tt)*) => {
        return Err(anyhow::Error::new($crate::app::UsageError(format!($($arg)*))))
    };
}

/// Maps a handler's result to an exit status, printing an error as `error: ` and its chain of
/// causes ([`describe_error`]) on `err`.
///
/// A broken pipe on stdout is success: the reader has seen all it wanted. A [`UsageError`]
/// anywhere in the chain gives [`exit::USAGE`].
pub fn finish(result: anyhow::Result<()>, warnings: usize, err: &mut dyn Write) -> u8 {
    match result {
        Ok(()) if warnings > 0 => exit::WARNINGS,
        Ok(()) => exit::SUCCESS,
        Err(e) if is_broken_pipe(&e) => exit::SUCCESS,
        Err(e) => {
            let _ = writeln!(err, "error: {}", describe_error(&e));
            if e.chain().any(|c| c.downcast_ref::<UsageError>().is_some()) {
                exit::USAGE
            } else {
                exit::FAILURE
            }
        }
    }
}

/// The error and its causes joined by `: ` (as `{:#}` does), but without a cause whose text
/// the message so far already ends with or holds after a `: `: a library error whose
/// `Display` includes its `source` would otherwise be printed twice (`X = 0: expected > 0:
/// X = 0: expected > 0`, or `f.toml:3: X = 0: expected > 0 (the override ...): X = 0: ...`).
/// A cause that only happens to occur inside a word or a quotation is still printed.
pub fn describe_error(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if text.ends_with(&part) || text.contains(&format!(": {part}")) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}

/// True when `err` was caused by writing to a closed pipe.
pub fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        cause
            .downcast_ref::<io::Error>()
            .is_some_and(|e| e.kind() == io::ErrorKind::BrokenPipe)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context as _;

    #[test]
    fn broken_pipe_is_success_other_errors_are_failure() {
        let mut err = Vec::new();
        let pipe: anyhow::Result<()> = Err(io::Error::from(io::ErrorKind::BrokenPipe))
            .context("writing the listing to stdout");
        assert_eq!(finish(pipe, 0, &mut err), exit::SUCCESS);
        assert!(err.is_empty());

        let other: anyhow::Result<()> =
            Err(anyhow::anyhow!("inner cause")).context("reading `x.toml`");
        assert_eq!(finish(other, 0, &mut err), exit::FAILURE);
        let printed = String::from_utf8(err).unwrap();
        assert_eq!(printed, "error: reading `x.toml`: inner cause\n");
    }

    /// A library error whose message already includes its source, as the core's
    /// `ScenarioError::Invalid` does.
    #[derive(Debug)]
    struct Outer(io::Error);

    impl Display for Outer {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "frame1: {}", self.0)
        }
    }

    impl std::error::Error for Outer {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.0)
        }
    }

    #[test]
    fn issue_12_a_cause_already_in_the_message_is_printed_once() {
        // Before: "error: --scenario frame1: frame1: f = 0: expected > 0: f = 0: expected > 0".
        let inner = io::Error::other("exciter.freq_hz = 0: expected > 0");
        let e = anyhow::Error::new(Outer(inner)).context("--scenario frame1");
        assert_eq!(
            describe_error(&e),
            "--scenario frame1: frame1: exciter.freq_hz = 0: expected > 0"
        );
        let mut err = Vec::new();
        assert_eq!(finish(Err(e), 0, &mut err), exit::FAILURE);
        let printed = String::from_utf8(err).unwrap();
        assert_eq!(printed.matches("expected > 0").count(), 1, "{printed}");
    }

    #[test]
    fn usage_errors_exit_with_2_even_under_context() {
        let e = anyhow::Error::new(UsageError("--threads 0".into())).context("map");
        let mut err = Vec::new();
        assert_eq!(finish(Err(e), 0, &mut err), exit::USAGE);
        assert_eq!(String::from_utf8(err).unwrap(), "error: map: --threads 0\n");
    }

    #[test]
    fn warnings_give_their_own_exit_status_and_quiet_hides_them() {
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let mut ctx = Context::new(&mut out, &mut err, GlobalArgs { quiet: false });
        ctx.warn("2 cells unresolved");
        assert_eq!(ctx.warnings(), 1);
        assert_eq!(finish(Ok(()), 1, &mut Vec::new()), exit::WARNINGS);
        assert_eq!(
            String::from_utf8(err).unwrap(),
            "warning: 2 cells unresolved\n"
        );

        let (mut out, mut err) = (Vec::new(), Vec::new());
        let mut ctx = Context::new(&mut out, &mut err, GlobalArgs { quiet: true });
        ctx.warn("hidden");
        ctx.note("hidden");
        assert_eq!(ctx.warnings(), 1);
        assert!(err.is_empty());
    }
}
