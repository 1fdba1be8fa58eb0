//! Keyword arguments shared by `classify` and `map` into the core's settings, each checked with
//! a message that names the argument and what it expects (`ValueError`).

use compactor_core::modes::ClassifyOptions;
use compactor_core::ode::Tolerances;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Integration settings: `rtol` from `Tolerances::MIN_TOL` to `MAX_TOL` (1e-13 to 1e-4, the
/// range the integrator honours; default 1e-8) and `max_steps_per_period` at least 100
/// (default 100000), as `compactor map --rtol --max-steps-per-period`.
pub fn tolerances(rtol: Option<f64>, max_steps_per_period: Option<u64>) -> PyResult<Tolerances> {
    let mut t = Tolerances::default();
    if let Some(r) = rtol {
        t.rtol = r;
        if t.validate().is_err() {
            return Err(PyValueError::new_err(format!(
                "rtol = {r}: expected a relative tolerance from {:e} to {:e} (the range the \
                 integrator honours), e.g. 1e-8",
                Tolerances::MIN_TOL,
                Tolerances::MAX_TOL
            )));
        }
    }
    if let Some(m) = max_steps_per_period {
        if m < 100 {
            return Err(PyValueError::new_err(format!(
                "max_steps_per_period = {m}: expected at least 100 (default 100000)"
            )));
        }
        t.max_steps_per_period = m;
    }
    Ok(t)
}

/// Classification settings as `compactor map --max-periods --transient --p-max` (defaults 2000,
/// 100, 32); `max_periods` must lie above `transient`, or no period is left to classify.
pub fn classify_options(
    max_periods: Option<u64>,
    transient: Option<u64>,
    p_max: Option<usize>,
) -> PyResult<ClassifyOptions> {
    let d = ClassifyOptions::default();
    let o = ClassifyOptions {
        max_periods: max_periods.unwrap_or(d.max_periods),
        transient_periods: transient.unwrap_or(d.transient_periods),
        p_max: p_max.unwrap_or(d.p_max),
        ..d
    };
    if o.p_max == 0 || o.p_max > 1000 {
        return Err(PyValueError::new_err(format!(
            "p_max = {}: expected a largest period from 1 to 1000 (default 32)",
            o.p_max
        )));
    }
    if o.max_periods <= o.transient_periods {
        return Err(PyValueError::new_err(format!(
            "max_periods = {} is not above transient = {}: a cell needs periods after its \
             transient to be classified (defaults 2000 and 100)",
            o.max_periods, o.transient_periods
        )));
    }
    Ok(o)
}
