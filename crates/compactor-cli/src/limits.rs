//! Bounded resources: how many cells one map run may hold, how many worker threads a command
//! may start. Every limit is checked before anything is allocated, and its message gives the
//! count, the limit and the way round it.

use std::num::NonZeroUsize;

use compactor_core::ode::Tolerances;

/// Most cells (over all sweep directions) one `compactor map` run or shard computes, and one
/// `compactor merge` joins: the core's [`MAX_CELLS`](compactor_core::map::MAX_CELLS) (larger
/// maps are split with `--shard`).
pub(crate) const MAX_MAP_CELLS: usize = compactor_core::map::MAX_CELLS;

/// `--threads` may ask for at most this many threads per core.
pub(crate) const THREADS_PER_CORE: usize = 4;

/// The cores this process may use (1 when the platform cannot say).
pub(crate) fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, NonZeroUsize::get)
}

/// The largest `--threads`: [`THREADS_PER_CORE`] per core.
pub(crate) fn max_threads() -> usize {
    THREADS_PER_CORE * cores()
}

/// A clap value parser for `--threads N`: at least 1, at most [`max_threads`].
///
/// More threads than cores compute nothing faster, and each costs a stack; a count far above
/// the cores is a typo (`--threads 100000` started 925 threads in 14 s and computed nothing), so
/// it is refused with the machine's count rather than clamped silently.
pub(crate) fn parse_threads(text: &str) -> Result<usize, String> {
    let n: usize = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}`: expected a whole number of threads, e.g. 2"))?;
    let (cores, max) = (cores(), max_threads());
    if n == 0 {
        return Err(format!(
            "`{text}`: expected at least 1 thread (leave --threads out for one per core, \
             {cores} here)"
        ));
    }
    if n > max {
        return Err(format!(
            "{n} threads is more than this machine's {cores} cores can use (at most \
             {THREADS_PER_CORE} per core, {max}); give --threads {cores}, or leave it out for \
             one per core"
        ));
    }
    Ok(n)
}

/// What a command with `--max-steps-per-period` adds to an error (`error`, as printed) whose
/// run exhausted the integrator's step budget per exciter period: the flag that raises it.
/// `None` for any other error.
pub(crate) fn step_budget_advice(error: &str) -> Option<String> {
    // The core's message names the setting so (SolverError::TooManyStepsPerPeriod).
    error.contains("(max_steps_per_period)").then(|| {
        format!(
            "--max-steps-per-period N raises the budget (default {})",
            Tolerances::default().max_steps_per_period
        )
    })
}

/// A rayon pool of `threads` workers (`None`: one per core).
pub(crate) fn worker_pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    use anyhow::Context as _;
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("cannot start the worker threads (try a smaller --threads)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_are_bounded_by_the_cores() {
        assert_eq!(parse_threads(" 1 "), Ok(1));
        assert_eq!(parse_threads(&max_threads().to_string()), Ok(max_threads()));
        let e = parse_threads("100000").unwrap_err();
        assert!(e.contains("100000 threads") && e.contains("cores"), "{e}");
        assert!(parse_threads("0").unwrap_err().contains("at least 1"));
        assert!(parse_threads("x").unwrap_err().contains("whole number"));
    }

    #[test]
    fn the_step_budget_advice_knows_the_cores_message() {
        let e = compactor_core::ode::SolverError::TooManyStepsPerPeriod {
            time_s: 406.2,
            period_index: 0,
            max_steps_per_period: 100_000,
        };
        let advice = step_budget_advice(&e.to_string()).unwrap();
        assert!(advice.starts_with("--max-steps-per-period N"), "{advice}");
        assert_eq!(
            step_budget_advice("step limit of 50 reached at t = 1 s"),
            None
        );
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_module_docs() {
        use crate::limits::{max_threads, parse_threads};
        assert_eq!(parse_threads("1"), Ok(1));
        assert!(parse_threads(&(max_threads() + 1).to_string())
            .unwrap_err()
            .contains("at most"));
    }
}
