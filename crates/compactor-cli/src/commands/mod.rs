//! One handler per command, each in its own file; [`dispatch`] picks it.
//!
//! A handler is `fn run(args: &XArgs, ctx: &mut Context) -> anyhow::Result<()>`: results to
//! `ctx.out`, diagnostics through `ctx.note`/`ctx.warn` (a warning makes the exit status 3).

pub(crate) mod bifurcation;
pub(crate) mod calibrate;
pub(crate) mod compare;
pub(crate) mod field;
pub(crate) mod fit;
pub(crate) mod map;
pub(crate) mod merge;
pub(crate) mod optimize;
pub(crate) mod scenarios;
pub(crate) mod shell;
pub(crate) mod simulate;
mod simulate_files;
pub(crate) mod simulate_rocking;
mod simulate_summary;
pub(crate) mod synth;

use crate::cli::Command;
use crate::context::Context;

/// Runs the handler of `command`.
pub(crate) fn dispatch(command: &Command, ctx: &mut Context) -> anyhow::Result<()> {
    match command {
        Command::Scenarios(args) => scenarios::run(args, ctx),
        Command::Simulate(args) => simulate::run(args, ctx),
        Command::Synth(args) => synth::run(args, ctx),
        Command::Field(args) => field::run(args, ctx),
        Command::Map(args) => map::run(args, ctx),
        Command::Merge(args) => merge::run(args, ctx),
        Command::Bifurcation(args) => bifurcation::run(args, ctx),
        Command::Compare(args) => compare::run(args, ctx),
        Command::Fit(args) => fit::run(args, ctx),
        Command::Optimize(args) => optimize::run(args, ctx),
        Command::Calibrate(args) => calibrate::run(args, ctx),
        Command::Completions(args) => shell::completions(args, ctx),
        Command::Man(args) => shell::man(args, ctx),
    }
}
