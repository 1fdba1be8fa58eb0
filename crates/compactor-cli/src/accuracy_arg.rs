//! The accuracy flags of the commands that classify or follow orbits, each defined once and
//! flattened where a command needs it: [`ToleranceArgs`] (the integrator: `--rtol`,
//! `--max-steps-per-period`) and [`ClassifyArgs`] (the classifier: `--max-periods`,
//! `--transient`, `--p-max`), both in [`AccuracyArgs`]. The defaults in their help are the
//! core's `Default`s, so the help cannot drift from what a run uses.

use clap::Args;
use compactor_core::modes::ClassifyOptions;
use compactor_core::ode::Tolerances;

use crate::scenario_arg::relative_tolerance;

fn rtol_help() -> String {
    format!(
        "Relative tolerance of the integrator (default {:e})",
        Tolerances::default().rtol
    )
}

fn max_steps_help() -> String {
    format!(
        "Most step attempts of the integrator in one exciter period (default {}): a run that \
         needs more fails at once with a message, instead of running for minutes",
        Tolerances::default().max_steps_per_period
    )
}

fn max_periods_help() -> String {
    let d = ClassifyOptions::default();
    format!(
        "Most exciter periods of the run from rest, transient included (default {}), before a \
         cell without a periodic orbit is decided by its Lyapunov exponent. The exponent's \
         window ({} periods, growing to at most {} while inconclusive) and the orbit solver's \
         attempts (about {}) come on top: `periods_run` in map.csv says what a cell took",
        d.max_periods, d.lyapunov_periods, d.lyapunov_max_periods, d.max_shooting_periods
    )
}

fn transient_help() -> String {
    format!(
        "Periods dropped before classification starts (default {})",
        ClassifyOptions::default().transient_periods
    )
}

fn p_max_help() -> String {
    format!(
        "Largest period looked for (default {})",
        ClassifyOptions::default().p_max
    )
}

/// `--rtol` and `--max-steps-per-period`: the integrator's [`Tolerances`].
#[derive(Debug, Clone, Default, PartialEq, Args)]
pub(crate) struct ToleranceArgs {
    #[arg(long, value_name = "TOL", value_parser = relative_tolerance, help_heading = "Accuracy", help = rtol_help())]
    pub(crate) rtol: Option<f64>,
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(100..), help_heading = "Accuracy", help = max_steps_help())]
    pub(crate) max_steps_per_period: Option<u64>,
}

impl ToleranceArgs {
    /// The tolerances the flags give, the others the core's defaults.
    pub(crate) fn tolerances(&self) -> Tolerances {
        let d = Tolerances::default();
        Tolerances {
            rtol: self.rtol.unwrap_or(d.rtol),
            max_steps_per_period: self.max_steps_per_period.unwrap_or(d.max_steps_per_period),
            ..d
        }
    }
}

/// `--max-periods`, `--transient` and `--p-max`: the classifier's [`ClassifyOptions`].
#[derive(Debug, Clone, Default, PartialEq, Args)]
pub(crate) struct ClassifyArgs {
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..), help_heading = "Accuracy", help = max_periods_help())]
    pub(crate) max_periods: Option<u64>,
    #[arg(long, value_name = "N", help_heading = "Accuracy", help = transient_help())]
    pub(crate) transient: Option<u64>,
    #[arg(long, value_name = "P", value_parser = clap::value_parser!(u32).range(1..=1000), help_heading = "Accuracy", help = p_max_help())]
    pub(crate) p_max: Option<u32>,
}

impl ClassifyArgs {
    /// The options the flags give, the others the core's defaults; refuses a `--max-periods`
    /// not above `--transient`: a cell would have no period left to be classified in (every
    /// cell came out `chaotic` with infinite forces, exit status 0).
    pub(crate) fn options(&self) -> anyhow::Result<ClassifyOptions> {
        let d = ClassifyOptions::default();
        let opts = ClassifyOptions {
            max_periods: self.max_periods.unwrap_or(d.max_periods),
            transient_periods: self.transient.unwrap_or(d.transient_periods),
            p_max: self.p_max.map(|p| p as usize).unwrap_or(d.p_max),
            ..d
        };
        if opts.max_periods > opts.transient_periods {
            return Ok(opts);
        }
        let given = |yes: bool| if yes { "" } else { " (the default)" };
        crate::usage_bail!(
            "--max-periods {}{} is not above --transient {}{}: a cell needs periods after its \
             transient to be classified; give a --max-periods above {} or a smaller --transient",
            opts.max_periods,
            given(self.max_periods.is_some()),
            opts.transient_periods,
            given(self.transient.is_some()),
            opts.transient_periods
        )
    }
}

/// The integrator's and the classifier's flags together, for the commands that classify cells.
#[derive(Debug, Clone, Default, PartialEq, Args)]
pub(crate) struct AccuracyArgs {
    #[command(flatten)]
    pub(crate) tol: ToleranceArgs,
    #[command(flatten)]
    pub(crate) classify: ClassifyArgs,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The help's defaults are the core's: a changed default shows in `--help` at once.
    #[test]
    fn the_helps_defaults_are_the_types_defaults() {
        assert!(rtol_help().contains("(default 1e-8)"), "{}", rtol_help());
        let d = ClassifyOptions::default();
        assert!(p_max_help().ends_with(&format!("(default {})", d.p_max)));
        assert!(max_periods_help().contains(&format!("(default {})", d.max_periods)));
    }

    #[test]
    fn no_flags_give_the_defaults_and_too_few_periods_are_refused() {
        let a = AccuracyArgs::default();
        assert_eq!(a.tol.tolerances(), Tolerances::default());
        assert_eq!(a.classify.options().unwrap(), ClassifyOptions::default());
        let few = ClassifyArgs {
            max_periods: Some(50),
            ..ClassifyArgs::default()
        };
        let e = format!("{:#}", few.options().unwrap_err());
        assert!(
            e.starts_with("--max-periods 50 is not above --transient 100 (the default)"),
            "{e}"
        );
    }
}
