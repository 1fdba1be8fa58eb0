//! `simulate` and `classify`: one operating point.

use compactor_core::model::EventKind;
use compactor_core::modes::{classify as classify_params, classify_rocking};
use compactor_core::scenario::rocking::ModelKind;
use compactor_core::simulate::{EventLog, PeriodStats, Recorder, Simulation};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{self, floats, texts};
use crate::errors::{self, without_gil};
use crate::options::{classify_options, tolerances};
use crate::scenario::scenario_arg;

/// Periods recorded when `record_last` is not given and the run is longer (as `compactor
/// simulate`): 100 000 rows at the default `dt_s`.
const DEFAULT_RECORD_CAP_PERIODS: u64 = 1000;

/// Most interior samples per step for the per-period extremes.
const MAX_SAMPLES_PER_STEP: usize = 1000;

/// Most recorded rows (as `compactor simulate`'s `timeseries.csv`).
const MAX_ROWS: f64 = 5.0e6;

/// The native part of `compactor.simulate` (documented there): the run as dicts of arrays
/// with the core's channel names; `ValueError` for an argument out of range.
#[pyfunction]
#[pyo3(signature = (scenario = None, *, periods = 200, dt_s = None, record_last = None, rtol = None, max_steps = None, samples_per_step = 0))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    periods: u64,
    dt_s: Option<f64>,
    record_last: Option<u64>,
    rtol: Option<f64>,
    max_steps: Option<u64>,
    samples_per_step: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario_arg(scenario)?;
    if s.model == ModelKind::Rocking {
        // Its time series has the edges' channels, which this function's result has no
        // columns for: refused, never run as the vertical model.
        return Err(PyValueError::new_err(format!(
            "scenario `{}` runs the rocking model; simulate records the vertical model's time \
             series only: run `compactor simulate --model rocking` for the rocking plate's, \
             or classify and classify_map, which run either model",
            s.name
        )));
    }
    if samples_per_step > MAX_SAMPLES_PER_STEP {
        return Err(PyValueError::new_err(format!(
            "samples_per_step = {samples_per_step}: expected 0 to {MAX_SAMPLES_PER_STEP} (default 0)"
        )));
    }
    let period_s = s.params.exciter.period_s();
    if periods == 0 {
        return Err(PyValueError::new_err(
            "periods = 0: expected at least 1 exciter period",
        ));
    }
    let dt_s = dt_s.unwrap_or(period_s / 100.0);
    if !(dt_s > 0.0 && dt_s.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "dt_s = {dt_s}: expected a positive output interval in seconds (default T/100 = {} s)",
            period_s / 100.0
        )));
    }
    let recorded = match record_last {
        Some(0) => {
            return Err(PyValueError::new_err(
                "record_last = 0: expected at least 1 period (or None)",
            ))
        }
        Some(n) => n.min(periods),
        None => periods.min(DEFAULT_RECORD_CAP_PERIODS),
    };
    let rows = recorded as f64 * period_s / dt_s;
    if rows > MAX_ROWS {
        return Err(PyValueError::new_err(format!(
            "dt_s = {dt_s} over {recorded} periods gives {rows:.3e} rows (at most {MAX_ROWS:e}): \
             choose a larger dt_s or a smaller record_last"
        )));
    }
    let mut tol = tolerances(rtol, None)?;
    if let Some(m) = max_steps {
        if m == 0 {
            return Err(PyValueError::new_err(
                "max_steps = 0: expected at least 1 step (or None)",
            ));
        }
        tol.max_steps = m;
    }
    let skipped = periods - recorded;
    let params = s.params;
    let run = without_gil(py, move || {
        let mut sim = Simulation::new(&params, tol)?;
        let mut rec = Recorder::from_time(dt_s, skipped as f64 * period_s);
        let mut log = EventLog::default();
        let mut stats = PeriodStats::default();
        stats.samples_per_step = samples_per_step;
        sim.run_periods(skipped, &mut ())?;
        sim.run_periods(recorded, &mut (&mut rec, &mut log, &mut stats))?;
        Ok::<_, compactor_core::simulate::SimError>((
            rec.to_series(),
            log.events,
            stats.periods().to_vec(),
            sim.counts(),
        ))
    })?;
    let (series, events, figs, counts) =
        run.map_err(|e| errors::simulation(&format!("simulating `{}`", s.name), &e))?;

    let out = PyDict::new(py);
    let (values, units) = convert::series(py, &series)?;
    out.set_item("series", values)?;
    out.set_item("units", units)?;
    let ev = PyDict::new(py);
    ev.set_item("t_s", floats(py, events.iter().map(|e| e.t_s).collect()))?;
    let kind = |k: EventKind| k.to_string();
    ev.set_item(
        "kind",
        texts(py, events.iter().map(|e| kind(e.kind)).collect()),
    )?;
    ev.set_item(
        "from",
        texts(
            py,
            events.iter().map(|e| e.from.code().to_string()).collect(),
        ),
    )?;
    ev.set_item(
        "to",
        texts(py, events.iter().map(|e| e.to.code().to_string()).collect()),
    )?;
    ev.set_item(
        "force_before_n",
        floats(py, events.iter().map(|e| e.force_before_n).collect()),
    )?;
    ev.set_item(
        "force_after_n",
        floats(py, events.iter().map(|e| e.force_after_n).collect()),
    )?;
    out.set_item("events", ev)?;
    out.set_item("periods", convert::columns(py, &figs)?)?;
    out.set_item("counts", convert::to_python(py, &counts)?)?;
    out.set_item("scenario", &s.name)?;
    out.set_item("period_s", period_s)?;
    Ok(out)
}

/// The native part of `compactor.classify` (documented there): the figures as a dict, a
/// failed run as a `"failed"` cell with its `error`.
#[pyfunction]
#[pyo3(signature = (scenario = None, *, rtol = None, max_steps_per_period = None, max_periods = None, transient = None, p_max = None))]
pub fn classify<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    rtol: Option<f64>,
    max_steps_per_period: Option<u64>,
    max_periods: Option<u64>,
    transient: Option<u64>,
    p_max: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario_arg(scenario)?;
    let tol = tolerances(rtol, max_steps_per_period)?;
    let opts = classify_options(max_periods, transient, p_max)?;
    // The scenario's model: the rocking plate's with its geometry where it says so.
    let c = without_gil(py, move || match s.model {
        ModelKind::Rocking => classify_rocking(&s.params, &s.rocking.geometry, tol, &opts),
        ModelKind::Vertical => classify_params(&s.params, tol, &opts),
    })?
    .unwrap_or_else(compactor_core::modes::SteadyState::from);
    convert::figures(py, &c)
}
