//! Rust values into Python ones: signals and table columns as NumPy arrays, the result types
//! that persist themselves (serde) as dicts with their own field names.

use compactor_core::ccc::{CccValues, Quantity};
use compactor_core::map::{CellError, CellOutcome};
use compactor_core::modes::{EdgeFigures, SteadyState};
use compactor_core::TimeSeries;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString};
use serde::Serialize;

use crate::errors::CompactorError;

/// A float64 array owning `v` (no copy).
pub fn floats<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, v).into_any()
}

/// An object array of Python `str`.
pub fn texts<'py>(py: Python<'py>, v: Vec<String>) -> Bound<'py, PyAny> {
    let objs: Vec<Py<PyAny>> = v
        .into_iter()
        .map(|s| PyString::new(py, &s).into_any().unbind())
        .collect();
    PyArray1::from_vec(py, objs).into_any()
}

/// Counts that may be absent: int64 when every value is there, else float64 with NaN for the
/// missing ones, which the Python half masks (`_tables.count_column`).
pub fn counts<'py>(py: Python<'py>, v: Vec<Option<u64>>) -> Bound<'py, PyAny> {
    if v.iter().all(Option::is_some) {
        let ints: Vec<i64> = v
            .into_iter()
            .map(|x| i64::try_from(x.unwrap_or(0)).unwrap_or(i64::MAX))
            .collect();
        PyArray1::from_vec(py, ints).into_any()
    } else {
        floats(
            py,
            v.into_iter()
                .map(|x| x.map_or(f64::NAN, |n| n as f64))
                .collect(),
        )
    }
}

/// The signals of `s` as two dicts: name -> float64 array (`t_s` first, then the channels in
/// their order) and name -> unit.
pub fn series<'py>(
    py: Python<'py>,
    s: &TimeSeries,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let values = PyDict::new(py);
    let units = PyDict::new(py);
    values.set_item("t_s", floats(py, s.time_s().to_vec()))?;
    units.set_item("t_s", "s")?;
    for c in s.channels() {
        values.set_item(&c.name, floats(py, c.values.clone()))?;
        units.set_item(&c.name, &c.unit)?;
    }
    Ok((values, units))
}

/// One figure of a [`SteadyState`], as the columns of `map.csv` hold it.
#[derive(Clone, Copy)]
enum Figure<'a> {
    /// A number (NaN: no value).
    Float(f64),
    /// A number that may be absent.
    OptFloat(Option<f64>),
    /// A count that may be absent.
    Count(Option<u64>),
    /// A name or a message (empty: none).
    Text(&'a str),
}

/// The names of the figures, in the order of `map.csv`'s figure columns.
pub const FIGURES: [&str; 25] = [
    "mode",
    "period",
    "touchdowns",
    "peak_force_n",
    "mean_peak_force_n",
    "min_force_n",
    "contact_fraction",
    "plate_p2p_m",
    "frame_p2p_m",
    "settlement_rate_m_s",
    "soil_power_w",
    "soil_energy_per_period_j",
    "exciter_power_w",
    "lyapunov_per_s",
    "lyapunov_error_per_s",
    "multiplier_modulus",
    "multiplier_arg_deg",
    "chaotic_transient_periods",
    "newton_iterations",
    "periods_run",
    "steps",
    "events",
    "stop",
    "note",
    "error",
];

/// The figures of `c`, in the order of [`FIGURES`].
fn figure_list(c: &SteadyState) -> [Figure<'_>; 25] {
    use Figure::{Count, Float, OptFloat, Text};
    [
        Text(c.mode.name()),
        Count(c.period.map(u64::from)),
        Count(c.touchdowns.map(u64::from)),
        Float(c.peak_force_n),
        Float(c.mean_peak_force_n),
        Float(c.min_force_n),
        Float(c.contact_fraction),
        Float(c.plate_p2p_m),
        Float(c.frame_p2p_m),
        Float(c.settlement_rate_m_s),
        Float(c.soil_power_w),
        Float(c.soil_energy_per_period_j),
        Float(c.exciter_power_w),
        OptFloat(c.lyapunov_per_s),
        OptFloat(c.lyapunov_error_per_s),
        OptFloat(c.multiplier_modulus),
        OptFloat(c.multiplier_arg_deg),
        Count(c.chaotic_transient_periods.map(u64::from)),
        Count(Some(u64::from(c.newton_iterations))),
        Count(Some(c.periods_run)),
        Count(Some(c.steps)),
        Count(Some(c.events)),
        Text(c.stop.name()),
        Text(c.note.as_deref().unwrap_or("")),
        Text(c.error.as_deref().unwrap_or("")),
    ]
}

/// One figure as a Python scalar: a float (NaN: no value), `None` for an absent value, an int,
/// or a str (empty: none), as [`Figure`] says.
fn figure<'py>(py: Python<'py>, f: Figure<'_>) -> PyResult<Bound<'py, PyAny>> {
    Ok(match f {
        Figure::Float(v) => PyFloat::new(py, v).into_any(),
        Figure::OptFloat(v) => v.into_pyobject(py)?.into_any(),
        Figure::Count(v) => v.into_pyobject(py)?.into_any(),
        Figure::Text(s) => PyString::new(py, s).into_any(),
    })
}

/// Column name -> its kind (`text`, `count`, `float`, `optional_float`, `bool`): the figures'
/// from the [`Figure`] variants, the compaction values' and the rocking model's per-edge
/// columns' ([`EDGE_KINDS`]), so the Python half knows which columns are integers.
pub fn figure_kinds(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    // Any row has every figure: a failed cell's, which needs no run.
    let failure = CellError::KeyWithoutScenario { key: String::new() };
    let c = CellOutcome::Failed(failure.into()).into_row();
    for (name, f) in FIGURES.iter().zip(figure_list(&c)) {
        let kind = match f {
            Figure::Text(_) => "text",
            Figure::Count(_) => "count",
            Figure::Float(_) => "float",
            Figure::OptFloat(_) => "optional_float",
        };
        d.set_item(*name, kind)?;
    }
    for q in Quantity::ALL {
        d.set_item(q.field_name(), "float")?;
        d.set_item(q.flag_name(), "text")?;
    }
    for (name, kind) in EDGE_KINDS {
        d.set_item(name, kind)?;
    }
    Ok(d)
}

/// The rocking model's per-edge columns ([`EdgeFigures`]'s fields, as `map.csv` names them) and
/// their kinds.
const EDGE_KINDS: [(&str, &str); 9] = [
    ("front_touchdowns", "count"),
    ("rear_touchdowns", "count"),
    ("front_peak_force_n", "float"),
    ("rear_peak_force_n", "float"),
    ("plate_pitch_p2p_rad", "float"),
    ("frame_pitch_p2p_rad", "float"),
    ("both_contact_fraction", "float"),
    ("double_impact", "bool"),
    ("dip_ratio", "float"),
];

/// The per-edge columns of a map on the rocking model, after the compaction values, in
/// [`EDGE_KINDS`]' order: touchdowns as counts, the forces (N), pitches (rad) and shares as
/// float64 (NaN: none), `double_impact` as an object array of bool (`None` for a failed cell,
/// which has no figures per edge).
pub fn edge_columns<'py>(
    py: Python<'py>,
    edges: &[Option<&EdgeFigures>],
    out: &Bound<'py, PyDict>,
) -> PyResult<()> {
    let count = |f: fn(&EdgeFigures) -> u32| {
        counts(
            py,
            edges.iter().map(|e| e.map(|e| u64::from(f(e)))).collect(),
        )
    };
    let float = |f: fn(&EdgeFigures) -> Option<f64>| {
        floats(
            py,
            edges
                .iter()
                .map(|e| e.and_then(f).unwrap_or(f64::NAN))
                .collect(),
        )
    };
    let flags: Vec<Py<PyAny>> = edges
        .iter()
        .map(|e| match e {
            Some(e) => PyBool::new(py, e.double_impact)
                .to_owned()
                .into_any()
                .unbind(),
            None => py.None(),
        })
        .collect();
    let columns = [
        count(|e| e.front_touchdowns),
        count(|e| e.rear_touchdowns),
        float(|e| Some(e.front_peak_force_n)),
        float(|e| Some(e.rear_peak_force_n)),
        float(|e| Some(e.plate_pitch_p2p_rad)),
        float(|e| Some(e.frame_pitch_p2p_rad)),
        float(|e| Some(e.both_contact_fraction)),
        PyArray1::from_vec(py, flags).into_any(),
        float(|e| e.dip_ratio),
    ];
    for ((name, _), column) in EDGE_KINDS.iter().zip(columns) {
        out.set_item(*name, column)?;
    }
    Ok(())
}

/// The compaction-value columns after [`FIGURES`], as `map.csv` names them
/// ([`Quantity::field_name`], [`Quantity::flag_name`]), over many cells: each value (N/m, J per
/// period in the names) as float64 (NaN for a cell without values) and its flag as an object
/// array of str (empty: meaningful, or no values; else why not).
pub fn compaction_columns<'py>(
    py: Python<'py>,
    cells: &[Option<&CccValues>],
    out: &Bound<'py, PyDict>,
) -> PyResult<()> {
    for q in Quantity::ALL {
        let values = cells
            .iter()
            .map(|v| v.map_or(f64::NAN, |v| v.get(q).value))
            .collect();
        out.set_item(q.field_name(), floats(py, values))?;
        let flags = cells
            .iter()
            .map(|v| {
                v.and_then(|v| v.get(q).invalid)
                    .map_or(String::new(), |i| i.name().to_string())
            })
            .collect();
        out.set_item(q.flag_name(), texts(py, flags))?;
    }
    Ok(())
}

/// The figures of a classification as a dict, keys and order of
/// [`FIGURES`] (the columns of `map.csv`).
pub fn figures<'py>(py: Python<'py>, c: &SteadyState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, f) in FIGURES.iter().zip(figure_list(c)) {
        d.set_item(*name, figure(py, f)?)?;
    }
    Ok(d)
}

/// One column per figure over many classifications, in [`FIGURES`] order:
/// float64 arrays for numbers (NaN: none), [`counts`] for counts, object arrays of str for
/// texts.
pub fn figure_columns<'py>(
    py: Python<'py>,
    cells: &[&SteadyState],
    out: &Bound<'py, PyDict>,
) -> PyResult<()> {
    for (j, name) in FIGURES.iter().enumerate() {
        let column: Vec<Figure<'_>> = cells.iter().map(|c| figure_list(c)[j]).collect();
        let array = match column.first() {
            Some(Figure::Text(_)) => texts(
                py,
                column
                    .iter()
                    .map(|f| match f {
                        Figure::Text(s) => s.to_string(),
                        _ => String::new(),
                    })
                    .collect(),
            ),
            Some(Figure::Count(_)) => counts(
                py,
                column
                    .iter()
                    .map(|f| match f {
                        Figure::Count(v) => *v,
                        _ => None,
                    })
                    .collect(),
            ),
            _ => floats(
                py,
                column
                    .iter()
                    .map(|f| match f {
                        Figure::Float(v) => *v,
                        Figure::OptFloat(v) => v.unwrap_or(f64::NAN),
                        _ => f64::NAN,
                    })
                    .collect(),
            ),
        };
        out.set_item(*name, array)?;
    }
    Ok(())
}

/// A serde value as Python objects (structs become dicts with the same field names).
pub fn to_python<'py>(py: Python<'py>, value: &impl Serialize) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value)
        .map_err(|e| CompactorError::new_err(format!("converting a result to Python: {e}")))
}

/// Rows (serde structs) as columns: field name -> NumPy array (`numpy.asarray` of the values).
pub fn columns<'py, T: Serialize>(py: Python<'py>, rows: &[T]) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let lists = PyDict::new(py);
    for r in rows {
        let obj = to_python(py, r)?;
        let d = obj.cast::<PyDict>()?;
        for (k, v) in d.iter() {
            match lists.get_item(&k)? {
                Some(l) => l.cast::<PyList>()?.append(v)?,
                None => lists.set_item(&k, PyList::new(py, [v])?)?,
            }
        }
    }
    let asarray = py.import("numpy")?.getattr("asarray")?;
    for (k, l) in lists.iter() {
        out.set_item(k, asarray.call1((l,))?)?;
    }
    Ok(out)
}

/// In `obj` (dicts, lists of dicts), every non-empty list of floats becomes a float64 array.
pub fn lists_to_arrays(obj: &Bound<'_, PyAny>) -> PyResult<()> {
    let py = obj.py();
    if let Ok(d) = obj.cast::<PyDict>() {
        for (k, v) in d.iter() {
            if let Ok(l) = v.cast::<PyList>() {
                if !l.is_empty() && l.iter().all(|x| x.is_instance_of::<PyFloat>()) {
                    let values: Vec<f64> = l.extract()?;
                    d.set_item(k, floats(py, values))?;
                    continue;
                }
            }
            lists_to_arrays(&v)?;
        }
    } else if let Ok(l) = obj.cast::<PyList>() {
        for x in l.iter() {
            lists_to_arrays(&x)?;
        }
    }
    Ok(())
}

/// A float64 array from any array-like of numbers (`numpy.ascontiguousarray(x, dtype=float64)`), at
/// least 1-D; `what` names the argument in errors.
pub fn float_vec(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("ascontiguousarray", (obj, "float64"))
        .and_then(|a| np.call_method1("atleast_1d", (a,)))
        .map_err(|e| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "{what}: expected a number or a sequence of numbers (list, numpy array): {e}"
            ))
        })?;
    let arr = arr.cast_into::<PyArray1<f64>>().map_err(|_| {
        pyo3::exceptions::PyValueError::new_err(format!(
            "{what}: expected one value or a 1-D sequence of values, not a nested one"
        ))
    })?;
    Ok(arr.readonly().as_slice()?.to_vec())
}
