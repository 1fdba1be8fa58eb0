//! Running a parsed command line: exit codes, the [`Context`] a handler gets, and the mapping of
//! its result to an exit status ([`finish`]).

use std::io::{self, Write};

use crate::cli::Cli;
use crate::context::{describe_error, Context, UsageError};
use crate::stdout::CheckedStdout;

/// Exit statuses of `compactor`.
pub(crate) mod exit {
    /// Success; also when stdout was closed before all output was written (`| head`).
    pub(crate) const SUCCESS: u8 = 0;
    /// An error, printed on stderr.
    pub(crate) const FAILURE: u8 = 1;
    /// A usage error: an unknown flag or a value that does not parse (clap's own code).
    pub(crate) const USAGE: u8 = 2;
    /// Finished and wrote its results, but with warnings (printed on stderr), such as map cells
    /// left unresolved or failed.
    pub(crate) const WARNINGS: u8 = 3;
}

/// Runs `cli` with results to `out` and diagnostics to `err`; returns the exit status.
///
/// A reader that closed `out` early ends the run with success and no message, whatever the
/// command made of the failed write; any other write error on `out` is the run's error.
pub(crate) fn run<W: Write>(cli: Cli, out: &mut CheckedStdout<W>, err: &mut dyn Write) -> u8 {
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
pub(crate) fn parse_error(e: &clap::Error, err: &mut dyn Write) -> u8 {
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

/// Maps a handler's result to an exit status, printing an error as `error: ` and its chain of
/// causes ([`describe_error`]) on `err`.
///
/// A broken pipe on stdout is success: the reader has seen all it wanted. A [`UsageError`]
/// anywhere in the chain gives [`exit::USAGE`].
pub(crate) fn finish(result: anyhow::Result<()>, warnings: usize, err: &mut dyn Write) -> u8 {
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

/// True when `err` was caused by writing to a closed pipe.
pub(crate) fn is_broken_pipe(err: &anyhow::Error) -> bool {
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

    #[test]
    fn usage_errors_exit_with_2_even_under_context() {
        let e = anyhow::Error::new(UsageError("--threads 0".into())).context("map");
        let mut err = Vec::new();
        assert_eq!(finish(Err(e), 0, &mut err), exit::USAGE);
        assert_eq!(String::from_utf8(err).unwrap(), "error: map: --threads 0\n");
    }
}
