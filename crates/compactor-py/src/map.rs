//! `classify_map`: a mode map on the core's parallel, ordered map evaluation ([`MapSpec::run`]),
//! the cells those of the CLI's `map.csv` for the same axes.

use std::ffi::CString;
use std::time::Instant;

use compactor_core::map::{Axis, AxisParam, MapSpec, ScenarioBuilder};
use compactor_core::modes::Mode;
use compactor_core::params::HOLD_DOWN_BOUND;
use compactor_core::scenario::resolve_key;
use compactor_core::scenario::rocking::ModelKind;
use compactor_core::ModelParams;
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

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

/// An axis name: a quantity of the map by its column name (`freq_hz`, `m_a_kg`, `hold_down_n`,
/// `k_e_n_per_m` as `compactor map --soil-stiffness`, `e_m`), a scenario key that one of the
/// core's standard [`AxisParam`]s sets alone (named by its dotted key), or any other scenario
/// key (dotted or a paper symbol), set in the scenario for each cell (`AxisParam::Key`).
fn axis_param(name: &str) -> (AxisParam, String, String) {
    const NAMED: [AxisParam; 5] = [
        AxisParam::FreqHz,
        AxisParam::AddedMassKg,
        AxisParam::HoldDownForceN,
        AxisParam::SoilStiffness,
        AxisParam::EccentricityM,
    ];
    const KEYED: [AxisParam; 4] = [
        AxisParam::FreqHz,
        AxisParam::AddedMassKg,
        AxisParam::SoilStiffnessOnly,
        AxisParam::EccentricityM,
    ];
    if let Some(p) = NAMED.iter().find(|p| p.name_unit().0 == name) {
        return (p.clone(), name.to_string(), p.name_unit().1.to_string());
    }
    let key = resolve_key(name.trim());
    if let Some(p) = KEYED.iter().find(|p| p.fields() == [key]) {
        return (p.clone(), key.to_string(), p.name_unit().1.to_string());
    }
    let p = AxisParam::Key {
        key: key.to_string(),
        unit: String::new(),
    };
    (p, key.to_string(), String::new())
}

/// The native part of `compactor.classify_map` (documented there): `axes` in C order (the last
/// varies fastest), given to the core reversed, whose first axis varies fastest, so the core's
/// cell index is the C-order flat index.
#[pyfunction]
#[pyo3(signature = (scenario, axes, *, threads = None, rtol = None, max_steps_per_period = None, max_periods = None, transient = None, p_max = None))]
#[allow(clippy::too_many_arguments)]
pub fn classify_map<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    axes: Vec<(String, Bound<'py, PyAny>)>,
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
    if axes.is_empty() {
        return Err(PyValueError::new_err(
            "axes: empty; expected at least one axis, e.g. {\"freq_hz\": [40, 45, 50]}",
        ));
    }
    let mut core_axes: Vec<Axis> = Vec::with_capacity(axes.len());
    let mut params: Vec<AxisParam> = Vec::with_capacity(axes.len());
    for (name, values) in axes.iter().rev() {
        let (p, column, unit) = axis_param(name);
        let same = |q: &AxisParam| q.fields().iter().any(|f| p.fields().contains(f));
        if let Some(j) = params.iter().position(same) {
            return Err(PyValueError::new_err(format!(
                "axes: `{name}` and `{}` set the same scenario value ({}); give one of them",
                core_axes[j].name,
                p.fields().join(", ")
            )));
        }
        let values = axis_arg(values, &format!("axes[{name:?}]"))?;
        if let (AxisParam::Key { key, .. }, Some(v)) = (&p, values.first()) {
            // An unknown key or a value of the wrong kind is said now, not once per cell.
            s.with([(key.as_str(), *v)])
                .map_err(|e| PyValueError::new_err(format!("axes[{name:?}]: {e}")))?;
        }
        core_axes.push(Axis {
            name: column,
            unit,
            values,
        });
        params.push(p);
    }
    warn_axis_units(py, &base, &core_axes, &params)?;
    let cells_f: f64 = core_axes.iter().map(|a| a.values.len() as f64).product();
    if cells_f > MAX_CELLS as f64 {
        return Err(PyValueError::new_err(format!(
            "the map has {cells_f:.0} cells, more than the {MAX_CELLS} one map may hold; \
             choose coarser axes (or split it over several calls)"
        )));
    }
    let spec = MapSpec {
        axes: core_axes,
        builder: ScenarioBuilder {
            scenario: s,
            params,
        },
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
        let done = without_gil(py, || pool.install(|| spec.run(chunk, ())))?;
        results.extend(done);
        py.check_signals()?;
    }

    // Columns and axes in the caller's (C) order: the core's reversed.
    let columns = PyDict::new(py);
    for (j, a) in spec.axes.iter().enumerate().rev() {
        columns.set_item(
            &a.name,
            floats(py, results.iter().map(|r| r.coords[j]).collect()),
        )?;
    }
    let rows: Vec<_> = results.iter().map(|r| r.outcome.row()).collect();
    let classes: Vec<_> = rows.iter().collect();
    convert::figure_columns(py, &classes, &columns)?;
    let values: Vec<_> = results.iter().map(|r| r.compaction.as_ref()).collect();
    convert::compaction_columns(py, &values, &columns)?;
    if spec.builder.scenario.model == ModelKind::Rocking {
        let edges: Vec<_> = classes.iter().map(|c| c.edges.as_ref()).collect();
        convert::edge_columns(py, &edges, &columns)?;
    }
    columns.set_item(
        "cell",
        numpy::PyArray1::from_vec(py, results.iter().map(|r| r.index as i64).collect()),
    )?;
    let counts = PyDict::new(py);
    for m in Mode::ALL {
        counts.set_item(m.name(), classes.iter().filter(|c| c.mode == m).count())?;
    }
    let out_axes = PyList::empty(py);
    for a in spec.axes.iter().rev() {
        out_axes.append((&a.name, &a.unit, floats(py, a.values.clone())))?;
    }
    let out = PyDict::new(py);
    out.set_item("columns", columns)?;
    out.set_item("counts", counts)?;
    out.set_item("axes", out_axes)?;
    out.set_item("scenario", &spec.builder.scenario.name)?;
    out.set_item("wall_time_s", start.elapsed().as_secs_f64())?;
    out.set_item("threads", threads)?;
    Ok(out)
}
