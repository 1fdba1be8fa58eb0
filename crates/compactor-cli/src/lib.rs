//! # compactor-cli
//!
//! The `compactor` binary, as a library only so that `main.rs` is one call and the crate's
//! tests and the journal's fuzz target reach what they check: [`main`], the command line
//! ([`cli::Cli`], for `--help` and man-page tests), the map journal ([`journal`]) and the
//! writer's lock ([`lock`]). Everything else is `pub(crate)`; other tools depend on the
//! libraries (`compactor-core`, `field-io`), not on this crate.
//!
//! ## Brief overview
//!
//! - [`cli`]: the clap definition ([`cli::Cli`], `cli::Command`); one variant per command.
//! - `commands`: one handler per command, reached through `commands::dispatch`; handlers
//!   write results to `context::Context::out` and diagnostics through `context::Context::warn`.
//! - `context`: what a handler gets (`context::Context`) and returns (`context::UsageError`).
//! - `app`: exit codes (`app::exit`), a parsed command line run, broken-pipe handling.
//! - `scenario_arg`: `--scenario NAME|PATH`, `--set key=value`, `--freq`, `--m-a`
//!   (`scenario_arg::ScenarioArgs`, flatten it into a command's args).
//! - `recording_arg`: the measured side, `REC --layout L --window A..B --offset-deg D`
//!   (`recording_arg::MeasuredArgs`), and the reconstruction the field commands share.
//! - `series_csv`: the one time-series CSV writer (`timeseries.csv`, `forces.csv`, `orbit.csv`).
//! - `output`: atomic files in an output directory, `-` for stdout, CSV and JSON helpers.
//! - `inputs`: what a command reads, and the check that none of its outputs replaces it.
//! - `plot`: PNG/SVG figures from plain data (line plots, categorical and continuous heat
//!   maps, two-colour scatter), drawn with a bundled font.
//! - `numfmt`: numbers for listings and axis ticks; `ccc_text`: compaction values in one line.
//! - `progress`: a progress bar on stderr that hides itself when stderr is not a terminal.
//! - `range`: axis ranges (`30..60:0.5`, `log:2.5e7..1.5e8/5`, `35,51,54`).
//! - [`journal`]: a map's journal (resume, shards); `mapping`: the map domain `map`, `merge`,
//!   the dry run and the page share (plan, output directory, files, boundaries, summary, hints).
//! - `html`: `map.html`, the map as one self-contained page with every cell's figures.
//! - `limits`: bounded resources (cells per map run, `--threads`).
//! - [`lock`]: one writer per map (an `fcntl` lock).
//! - `dry_run`: `compactor map --dry-run`: cells, shards and a sampled cost estimate.
//! - `shard`: `--shard K/N` and `--shard auto` (Slurm, Kubernetes and AWS Batch array indices).
//! - `stdout`: the checked results stream: write errors name stdout, a closed pipe is told apart.

pub(crate) mod accuracy_arg;
pub(crate) mod app;
pub(crate) mod ccc_text;
pub mod cli;
pub(crate) mod commands;
pub(crate) mod context;
pub(crate) mod dry_run;
pub(crate) mod export;
pub(crate) mod html;
pub(crate) mod inputs;
pub mod journal;
pub(crate) mod limits;
pub mod lock;
pub(crate) mod mapping;
pub(crate) mod numfmt;
pub(crate) mod output;
pub(crate) mod plot;
pub(crate) mod progress;
pub(crate) mod range;
pub(crate) mod recording_arg;
pub(crate) mod scenario_arg;
pub(crate) mod series_csv;
pub(crate) mod shard;
pub(crate) mod stdout;

use std::io::{self, BufWriter};
use std::process::ExitCode;

use clap::Parser;

/// The `compactor` binary: parses the command line, runs one command, exits with its status.
pub fn main() -> ExitCode {
    // Not locked for the whole run: progress bars draw on stderr from their own and the
    // workers' threads, and a lock held here made them wait forever on a terminal.
    let mut err = io::stderr();
    // Usage errors exit with clap's status 2; `--help` and `--version` with 0.
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return ExitCode::from(app::parse_error(&e, &mut err)),
    };
    // Fonts first, so any command that draws finds them (a fresh machine has no system font).
    plot::register_fonts();
    let stdout = io::stdout();
    let mut out = stdout::CheckedStdout::new(BufWriter::new(stdout.lock()));
    ExitCode::from(app::run(cli, &mut out, &mut err))
}
