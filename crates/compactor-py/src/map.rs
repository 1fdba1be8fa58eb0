//! `map`: a mode map on the core's parallel, ordered map evaluation ([`MapSpec::run`]), with the
//! axes of `compactor map` in its order, so the cells are those of the CLI's `map.csv`.

use std::ffi::CString;
use std::time::Instant;

use compactor_core::map::{Axis, AxisParam, MapSpec, StandardBuilder};
use compactor_core::modes::Mode;
use compactor_core::params::HOLD_DOWN_BOUND;
use compactor_core::ModelParams;
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{self, float_vec, floats};
use crate::errors::without_gil;
use crate::options::{classify_options, tolerances};
use crate::scenario::scenario_arg;

/// Most values of one axis (as `compactor map`'s ranges).
const MAX_AXIS_VALUES: usize = 100_000;

/// Most cells of one map (as one `compactor map` run holds; larger maps need its shards).
const MAX_CELLS: usize = 10_000_000;

/// Cells computed between two checks for Ctrl-C (KeyboardInterrupt): a map stops within one
/// such chunk. Results do not depend on it (a cell is a pure function of its index).
const CHUNK_CELLS: usize = 256;

/// Most worker threads per core (more is taken for a typo, as `compactor map --threads`).
const MAX_THREADS_PER_CORE: usize = 4;

fn axis_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let v = float_vec(obj, name)?;
    if v.is_empty() {
        return Err(PyValueError::new_err(format!(
            "{name}: empty; expected at least one value"
        )));
    }
    if v.len() > MAX_AXIS_VALUES {
        return Err(PyValueError::new_err(format!(
            "{name}: {} values; expected at most {MAX_AXIS_VALUES}",
            v.len()
        )));
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{name}[{i}] = {x}: expected a finite number"
        )));
    }
    Ok(v)
}

/// A `UserWarning` per axis whose values look like a unit slip on the fields it sets
/// ([`AxisParam::suspect_unit`]), at its first such value with the count of the others, as
/// `compactor map` warns; the map is computed with the values as given.
fn warn_axis_units(
    py: Python<'_>,
    base: &ModelParams,
    axes: &[Axis],
    params: &[AxisParam],
) -> PyResult<()> {
    for (axis, p) in axes.iter().zip(params) {
        let mut hints = axis
            .values
            .iter()
            .filter_map(|&v| p.suspect_unit(base, v).map(|h| (v, h)));
        let Some((v, h)) = hints.next() else {
            continue;
        };
        let more = match hints.count() {
            0 => String::new(),
            1 => " (and 1 more value of the axis)".to_string(),
            n => format!(" (and {n} more values of the axis)"),
        };
        let what = if *p == AxisParam::HoldDownForceN {
            // A force: the mass's advice (grams, newtons as kilograms) does not fit.
            format!(
                "a hold-down force of {v} N is m_a = {:.0} kg: expected {HOLD_DOWN_BOUND}",
                h.value
            )
        } else {
            h.to_string()
        };
        let text = format!(
            "map: {} = {v}: {what}{more}; the map is computed with the values as given",
            axis.name
        );
        let text = CString::new(text).unwrap_or_default();
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &text, 1)?;
    }
    Ok(())
}

/// Classifies every cell of a grid and returns its columns.
///
/// Axes, in ``compactor map``'s order (the first varies fastest): ``freq_hz`` (exciter
/// frequency, Hz; required); the load, either ``m_a_kg`` (static load, kg; default the
/// scenario's ``m_a``) or ``hold_down_n`` (the load as a force ``m_a g``, N); optionally
/// ``k_e_n_per_m`` (soil stiffness, N/m: ``k_p`` keeps the scenario's ``k_p/k_e`` and
/// ``c_e`` goes as ``sqrt(k_e)``, or with ``soil_stiffness_only=True`` ``k_e`` alone). Each
/// axis is a number or a 1-D sequence (list, ``numpy.arange``, ...). Settings as in
/// ``classify``; ``threads`` is the number of worker threads (default one per core).
///
/// Returns a dict:
///
/// - ``columns``: the columns of ``compactor map``'s ``map.csv``, one value per cell in cell
///   order: the coordinates (``freq_hz``, ``m_a_kg`` or ``hold_down_n``, ``k_e_n_per_m``),
///   the figures (``mode``, ``period``, ``touchdowns``, ``peak_force_n``, ...; texts as
///   object arrays, counts as int64, or float64 with NaN where some cell has none), ``cell``;
///   ``pandas.DataFrame(result["columns"])`` is the table, ``compactor.to_dataframe`` too;
/// - ``counts``: cells per mode, every mode in legend order (``compactor.MODES``);
/// - ``axes``: axis name -> its values; ``shape``: values per axis (first axis first);
/// - ``wall_time_s``, ``threads``.
///
/// The cells are the CLI's for the same scenario, axes and settings, on any number of
/// threads. A failed cell is a ``"failed"`` row with its ``error``, not an exception. The GIL
/// is released while cells compute; Ctrl-C stops the map within 256 cells. Raises
/// ``ValueError`` for an axis or setting out of range. An axis value that looks like a unit slip
/// (``freq_hz=300``, an angular frequency?) gives a ``UserWarning`` before any cell, as
/// ``compactor map`` warns, and is computed as given.
#[pyfunction]
#[pyo3(signature = (scenario = None, *, freq_hz, m_a_kg = None, hold_down_n = None, k_e_n_per_m = None, soil_stiffness_only = false, threads = None, rtol = None, max_steps_per_period = None, max_periods = None, transient = None, p_max = None))]
#[allow(clippy::too_many_arguments)]
pub fn map<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    freq_hz: &Bound<'py, PyAny>,
    m_a_kg: Option<&Bound<'py, PyAny>>,
    hold_down_n: Option<&Bound<'py, PyAny>>,
    k_e_n_per_m: Option<&Bound<'py, PyAny>>,
    soil_stiffness_only: bool,
    threads: Option<usize>,
    rtol: Option<f64>,
    max_steps_per_period: Option<u64>,
    max_periods: Option<u64>,
    transient: Option<u64>,
    p_max: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let start = Instant::now();
    let s = scenario_arg(scenario)?;
    let base = s.params;
    let axis = |name: &str, unit: &str, values: Vec<f64>| Axis {
        name: name.into(),
        unit: unit.into(),
        values,
    };
    let mut axes = vec![axis("freq_hz", "Hz", axis_arg(freq_hz, "freq_hz")?)];
    let mut params = vec![AxisParam::FreqHz];
    match (m_a_kg, hold_down_n) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "give m_a_kg or hold_down_n (the same load as a force), not both",
            ))
        }
        (_, Some(h)) => {
            axes.push(axis("hold_down_n", "N", axis_arg(h, "hold_down_n")?));
            params.push(AxisParam::HoldDownForceN);
        }
        (Some(m), None) => {
            axes.push(axis("m_a_kg", "kg", axis_arg(m, "m_a_kg")?));
            params.push(AxisParam::AddedMassKg);
        }
        (None, None) => {
            axes.push(axis("m_a_kg", "kg", vec![base.load.added_mass_kg]));
            params.push(AxisParam::AddedMassKg);
        }
    }
    match k_e_n_per_m {
        Some(k) => {
            axes.push(axis("k_e_n_per_m", "N/m", axis_arg(k, "k_e_n_per_m")?));
            params.push(if soil_stiffness_only {
                AxisParam::SoilStiffnessOnly
            } else {
                AxisParam::SoilStiffness
            });
        }
        None if soil_stiffness_only => {
            return Err(PyValueError::new_err(
                "soil_stiffness_only=True needs a k_e_n_per_m axis",
            ))
        }
        None => {}
    }
    warn_axis_units(py, &base, &axes, &params)?;
    let cells_f: f64 = axes.iter().map(|a| a.values.len() as f64).product();
    if cells_f > MAX_CELLS as f64 {
        return Err(PyValueError::new_err(format!(
            "the map has {cells_f:.0} cells, more than the {MAX_CELLS} one map may hold; \
             choose coarser axes (or split it over several calls)"
        )));
    }
    let spec = MapSpec {
        axes,
        builder: StandardBuilder { base, params },
        tol: tolerances(rtol, max_steps_per_period)?,
        opts: classify_options(max_periods, transient, p_max)?,
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads.unwrap_or(cores);
    if threads == 0 || threads > MAX_THREADS_PER_CORE * cores {
        return Err(PyValueError::new_err(format!(
            "threads = {threads}: expected 1 to {} ({MAX_THREADS_PER_CORE} per core on {cores} \
             cores), or None for one per core",
            MAX_THREADS_PER_CORE * cores
        )));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyValueError::new_err(format!("threads = {threads}: {e}")))?;

    let all: Vec<usize> = (0..spec.num_cells()).collect();
    let mut results = Vec::with_capacity(all.len());
    for chunk in all.chunks(CHUNK_CELLS) {
        let done = without_gil(py, || pool.install(|| spec.run(chunk, &|_| {})))?;
        results.extend(done);
        py.check_signals()?;
    }

    let columns = PyDict::new(py);
    for (j, a) in spec.axes.iter().enumerate() {
        columns.set_item(
            &a.name,
            floats(py, results.iter().map(|r| r.coords[j]).collect()),
        )?;
    }
    let classes: Vec<_> = results.iter().map(|r| &r.class).collect();
    convert::figure_columns(py, &classes, &columns)?;
    columns.set_item(
        "cell",
        numpy::PyArray1::from_vec(py, results.iter().map(|r| r.index as i64).collect()),
    )?;
    let counts = PyDict::new(py);
    for m in Mode::ALL {
        counts.set_item(m.name(), classes.iter().filter(|c| c.mode == m).count())?;
    }
    let axes = PyDict::new(py);
    for a in &spec.axes {
        axes.set_item(&a.name, floats(py, a.values.clone()))?;
    }
    let out = PyDict::new(py);
    out.set_item("columns", columns)?;
    out.set_item("counts", counts)?;
    out.set_item("axes", axes)?;
    out.set_item(
        "shape",
        PyTuple::new(py, spec.axes.iter().map(|a| a.values.len()))?,
    )?;
    out.set_item("wall_time_s", start.elapsed().as_secs_f64())?;
    out.set_item("threads", threads)?;
    Ok(out)
}
