//! # compactor-cli
//!
//! The plumbing behind the `compactor` binary, as a library so every command and test can reuse it.
//!
//! ## Brief overview
//!
//! - [`cli`]: the clap definition ([`cli::Cli`], [`cli::Command`]); one variant per command.
//! - [`commands`]: one handler per command, reached through [`commands::dispatch`]; handlers
//!   write results to [`context::Context::out`] and diagnostics through [`context::Context::warn`].
//! - [`context`]: what a handler gets ([`context::Context`]) and returns ([`context::UsageError`]).
//! - [`app`]: exit codes ([`app::exit`]), a parsed command line run, broken-pipe handling.
//! - [`scenario_arg`]: `--scenario NAME|PATH`, `--set key=value`, `--freq`, `--m-a`
//!   ([`scenario_arg::ScenarioArgs`], flatten it into a command's args).
//! - [`recording_arg`]: the measured side, `REC --layout L --window A..B --offset-deg D`
//!   ([`recording_arg::MeasuredArgs`]), and the reconstruction the field commands share.
//! - [`series_csv`]: the one time-series CSV writer (`timeseries.csv`, `forces.csv`, `orbit.csv`).
//! - [`output`]: atomic files in an output directory, `-` for stdout, CSV and JSON helpers.
//! - [`inputs`]: what a command reads, and the check that none of its outputs replaces it.
//! - [`plot`]: PNG/SVG figures from plain data (line plots, categorical and continuous heat
//!   maps, two-colour scatter), drawn with a bundled font.
//! - [`numfmt`]: numbers for listings and axis ticks; [`ccc_text`]: compaction values in one line.
//! - [`progress`]: a progress bar on stderr that hides itself when stderr is not a terminal.
//! - [`range`]: axis ranges (`30..60:0.5`, `log:2.5e7..1.5e8/5`, `35,51,54`).
//! - [`journal`]: a map's journal (resume, shards); [`mapping`]: the map domain `map`, `merge`,
//!   the dry run and the page share (plan, output directory, files, boundaries, summary, hints).
//! - [`html`]: `map.html`, the map as one self-contained page with every cell's figures.
//! - [`limits`]: bounded resources (cells per map run, `--threads`).
//! - [`lock`]: one writer per map (an `fcntl` lock).
//! - [`dry_run`]: `compactor map --dry-run`: cells, shards and a sampled cost estimate.
//! - [`shard`]: `--shard K/N` and `--shard auto` (Slurm, Kubernetes and AWS Batch array indices).
//! - [`stdout`]: the checked results stream: write errors name stdout, a closed pipe is told apart.
//!
//! ```no_run
//! use compactor_cli::plot::{Figure, LinePlot, Panel, Series};
//! let t = [0.0, 0.01, 0.02];
//! let f = [1.0, 3.0, 2.0];
//! let fig = LinePlot::new("t [s]").panel(Panel::new("force [kN]").series(Series::new("F_b", &t, &f)));
//! fig.save(std::path::Path::new("fb.png")).unwrap();
//! ```

pub mod app;
pub mod ccc_text;
pub mod cli;
pub mod commands;
pub mod context;
pub mod dry_run;
pub mod html;
pub mod inputs;
pub mod journal;
pub mod limits;
pub mod lock;
pub mod mapping;
pub mod numfmt;
pub mod output;
pub mod plot;
pub mod progress;
pub mod range;
pub mod recording_arg;
pub mod scenario_arg;
pub mod series_csv;
pub mod shard;
pub mod stdout;
