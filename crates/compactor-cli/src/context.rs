//! What a command handler sees: the [`Context`] it writes results and diagnostics through, the
//! options every command takes ([`GlobalArgs`]), and the errors it returns ([`UsageError`],
//! [`describe_error`]). It imports no command and not the command line, so handlers and the
//! modules they share depend on it without a circle through `cli` and `app`.

use std::fmt::Display;
use std::io::Write;

use clap::Args;

/// Options that apply to every command.
#[derive(Debug, Clone, Default, Args)]
pub(crate) struct GlobalArgs {
    /// Print no notes or warnings on stderr (errors are still printed; the exit status still
    /// says whether there were warnings).
    #[arg(long, short, global = true)]
    pub(crate) quiet: bool,
}

/// What a handler gets: where results and diagnostics go, and the global options.
///
/// Results (tables, listings, `-` outputs) go to [`out`](Self::out); notes and warnings to
/// stderr through [`note`](Self::note) and [`warn`](Self::warn). A warning turns the exit
/// status into [`exit::WARNINGS`](crate::app::exit::WARNINGS).
pub(crate) struct Context<'a> {
    /// Results: stdout in the binary, a buffer in tests.
    pub(crate) out: &'a mut dyn Write,
    err: &'a mut dyn Write,
    global: GlobalArgs,
    warnings: usize,
}

impl<'a> Context<'a> {
    /// A context writing results to `out` and diagnostics to `err`.
    pub(crate) fn new(out: &'a mut dyn Write, err: &'a mut dyn Write, global: GlobalArgs) -> Self {
        Self {
            out,
            err,
            global,
            warnings: 0,
        }
    }

    /// The global options.
    pub(crate) fn global(&self) -> &GlobalArgs {
        &self.global
    }

    /// A note on stderr (`note: ...`), suppressed by `--quiet`.
    pub(crate) fn note(&mut self, message: impl Display) {
        if !self.global.quiet {
            // A diagnostic that cannot be written is not worth failing the run for.
            let _ = writeln!(self.err, "note: {message}");
        }
    }

    /// A plain line on stderr (no prefix), such as `scenario: frame1 (bundled, ...)`;
    /// suppressed by `--quiet`.
    pub(crate) fn info(&mut self, message: impl Display) {
        if !self.global.quiet {
            let _ = writeln!(self.err, "{message}");
        }
    }

    /// A warning on stderr (`warning: ...`); the run then exits with
    /// [`exit::WARNINGS`](crate::app::exit::WARNINGS).
    pub(crate) fn warn(&mut self, message: impl Display) {
        self.warnings += 1;
        if !self.global.quiet {
            let _ = writeln!(self.err, "warning: {message}");
        }
    }

    /// Number of warnings so far.
    pub(crate) fn warnings(&self) -> usize {
        self.warnings
    }
}

/// A usage error found after parsing (two flags that contradict each other, say): printed as
/// any error, but the exit status is [`exit::USAGE`](crate::app::exit::USAGE), as for clap's own
/// usage errors.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct UsageError(pub String);

impl Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// Returns early with a `UsageError` (exit status 2).
#[macro_export]
macro_rules! usage_bail {
    ($($arg:tt)*) => {
        return Err(anyhow::Error::new($crate::context::UsageError(format!($($arg)*))))
    };
}

/// The error and its causes joined by `: ` (as `{:#}` does), but without a cause whose text
/// the message so far already ends with or holds after a `: `: a library error whose
/// `Display` includes its `source` would otherwise be printed twice (`X = 0: expected > 0:
/// X = 0: expected > 0`, or `f.toml:3: X = 0: expected > 0 (the override ...): X = 0: ...`).
/// A cause that only happens to occur inside a word or a quotation is still printed.
pub(crate) fn describe_error(e: &anyhow::Error) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::{exit, finish};
    use std::io;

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
    fn a_cause_already_in_the_message_is_printed_once() {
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

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_usageerror() {
        use crate::app::{exit, finish};
        use crate::context::UsageError;
        let e = anyhow::Error::new(UsageError(
            "--max-periods 50 is not above --transient 100".into(),
        ));
        assert_eq!(finish(Err(e), 0, &mut Vec::new()), exit::USAGE);
    }
}
