//! The command line: clap derive types, parsed once in `main` and handed to
//! `commands::dispatch`.
//!
//! To add a command: a variant in `Command` holding its `Args` struct (defined next to its
//! handler in `commands/<name>.rs`), a match arm in `commands::dispatch`, an `after_help`
//! example, and a `--help` case in `tests/suite/cli.rs`.

use clap::{Parser, Subcommand};

use crate::commands::field::FieldArgs;
use crate::commands::scenarios::ScenariosArgs;
use crate::commands::simulate::SimulateArgs;
use crate::context::GlobalArgs;

const ABOUT: &str = "Simulate vibratory plate compactors on elastic-plastic soil.";

const AFTER_HELP: &str = "\
Examples:
  compactor scenarios                       list the bundled scenarios
  compactor scenarios --verbose --scenario frame1 --freq 54
  compactor simulate --scenario frame1 --m-a 250 --periods 200 --out runs/f1
  compactor field inspect lane2_pass1.csv --layout layouts/lane2_pass1.toml
  compactor optimize --scenario frame1 --freq 30..60 --m-a 0..2000 --out runs/opt-f1
  compactor field forces lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.3 --out runs/p1
  compactor compare rec.csv --layout rec.toml --window 5.0..5.3 --scenario frame1 --out runs/cmp
  compactor fit rec.csv --layout rec.toml --window 5.0..5.4 --scenario frame1 --out runs/fit

Exit status:
  0  success (also when stdout was closed early, e.g. piped into `head`)
  1  an error (printed on stderr)
  2  a usage error (bad flag or value)
  3  finished with warnings (printed on stderr), e.g. some map cells unresolved";

/// `compactor [GLOBAL OPTIONS] <COMMAND>`.
#[derive(Debug, Parser)]
#[command(name = "compactor", version, about = ABOUT, after_help = AFTER_HELP)]
#[command(propagate_version = true, arg_required_else_help = true)]
pub struct Cli {
    /// Options every command takes.
    #[command(flatten)]
    pub(crate) global: GlobalArgs,
    /// The command to run.
    #[command(subcommand)]
    pub(crate) command: Command,
}

/// The commands. One variant per command; its handler lives in `commands/<name>.rs`.
#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// List the bundled scenarios, or show one scenario's parameters in full.
    #[command(after_help = crate::commands::scenarios::AFTER_HELP)]
    Scenarios(ScenariosArgs),
    /// Simulate one scenario: time series, events, a JSON summary and the force plot.
    #[command(after_help = crate::commands::simulate::AFTER_HELP)]
    Simulate(SimulateArgs),
    /// Field recordings (CSV, MCAP): inspect them, reconstruct forces and orbits.
    #[command(after_help = crate::commands::field::AFTER_HELP)]
    Field(FieldArgs),
    /// Classify operating modes over frequency x load x soil stiffness: map.csv and pictures.
    #[command(after_help = crate::commands::map::after_help())]
    Map(crate::commands::map::MapArgs),
    /// Join the shards of `compactor map --shard K/N` into one map.
    #[command(after_help = crate::commands::merge::AFTER_HELP)]
    Merge(crate::commands::merge::MergeArgs),
    /// Bifurcation diagram: stroboscopic samples against frequency, swept up and down.
    #[command(after_help = crate::commands::bifurcation::AFTER_HELP)]
    Bifurcation(crate::commands::bifurcation::BifurcationArgs),
    /// The best safe operating point: frequency and static load that maximise settlement (or
    /// soil power) per second with a margin to the nearest mode change, within the machine's limits.
    #[command(after_help = crate::commands::optimize::AFTER_HELP)]
    Optimize(crate::commands::optimize::OptimizeArgs),
    /// Compaction values (CMV, RMV, k_B, Omega) against soil stiffness at the operating point,
    /// with the mode along the curve and where each value is usable.
    #[command(after_help = crate::commands::calibrate::AFTER_HELP)]
    Calibrate(crate::commands::calibrate::CalibrateArgs),
    /// A synthetic field recording (CSV or MCAP) from the simulator through a sensor model.
    #[command(after_help = crate::commands::synth::AFTER_HELP)]
    Synth(crate::commands::synth::SynthArgs),
    /// The model against a measured window: F_b and F_ex of both, modes, figures of agreement.
    #[command(after_help = crate::commands::compare::AFTER_HELP)]
    Compare(crate::commands::compare::CompareArgs),
    /// Soil parameters (k_e, c_e, k_p; optionally m_a and the angle offset) from a measured window.
    #[command(after_help = crate::commands::fit::AFTER_HELP)]
    Fit(crate::commands::fit::FitArgs),
    /// Shell completions (bash, zsh, fish, powershell) on stdout.
    #[command(after_help = crate::commands::shell::COMPLETIONS_HELP)]
    Completions(crate::commands::shell::CompletionsArgs),
    /// Man pages: compactor.1 and one per command, into a directory.
    #[command(after_help = crate::commands::shell::MAN_HELP)]
    Man(crate::commands::shell::ManArgs),
    // ---------------------------------------------------------------------------------------
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }
}
