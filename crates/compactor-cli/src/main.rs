//! The `compactor` binary: parse the command line, run one command, exit with its status.
//! All logic lives in the `compactor_cli` library (see its docs for the module map).

use std::io::{self, BufWriter};
use std::process::ExitCode;

use clap::Parser;
use compactor_cli::stdout::CheckedStdout;
use compactor_cli::{app, cli::Cli, plot};

fn main() -> ExitCode {
    // Not locked for the whole run: progress bars draw on stderr from their own and the
    // workers' threads, and a lock held here made them wait forever on a terminal.
    let mut err = io::stderr();
    // Usage errors exit with clap's status 2; `--help` and `--version` with 0.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return ExitCode::from(app::parse_error(&e, &mut err)),
    };
    // Fonts first, so any command that draws finds them (a fresh machine has no system font).
    plot::register_fonts();
    let stdout = io::stdout();
    let mut out = CheckedStdout::new(BufWriter::new(stdout.lock()));
    ExitCode::from(app::run(cli, &mut out, &mut err))
}
