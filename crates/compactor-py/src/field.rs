//! Field recordings: `read_recording`, `forces`, and the model against a measured window,
//! `compare` and `fit` (field-io reads and reconstructs, compactor-core compares and fits).

use std::ffi::CString;
use std::path::PathBuf;

use compactor_core::compare::{
    compare as compare_window, model_params, CompareOptions, FieldWindow,
};
use compactor_core::fit::{fit as fit_window, FitOptions, FitParam};
use compactor_core::scenario::resolve_key;
use compactor_core::{ModelParams, Scenario};
use field_io::{ForceOptions, Forces, Layout, PulseEventKind, ReadOptions, Recording, Rotation};
use pyo3::exceptions::{PyImportError, PyTypeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{self, lists_to_arrays, to_python};
use crate::errors::{self, without_gil, RecordingError};
use crate::scenario::{scenario_arg_with_overrides, PyScenario};

/// A field recording on one uniform time axis, in SI units (``read_recording`` makes one).
///
/// Its attributes are read-only; ``forces`` reconstructs its exciter and soil forces.
#[pyclass(name = "Recording", module = "compactor", frozen)]
pub struct PyRecording {
    inner: Recording,
    /// The window it was read for, the default window of `compare` and `fit`.
    window: Option<(f64, f64)>,
}

#[pymethods]
impl PyRecording {
    /// The file it was read from.
    #[getter]
    fn origin(&self) -> &str {
        &self.inner.origin
    }

    /// The sample interval, s.
    #[getter]
    fn dt_s(&self) -> f64 {
        self.inner.dt_s
    }

    /// Unix time of ``t = 0``, s, when the file has one.
    #[getter]
    fn start_unix_s(&self) -> Option<f64> {
        self.inner.start_unix_s
    }

    /// The signals: ``t_s`` and one float64 array per signal (canonical names such as
    /// ``BP_VL.up``, SI units; NaN in gaps).
    #[getter]
    fn signals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        Ok(convert::series(py, &self.inner.series)?.0)
    }

    /// The window ``(from_s, to_s)`` it was read for, ``None`` for the whole file; ``compare``
    /// and ``fit`` use it when given no window.
    #[getter]
    fn window(&self) -> Option<(f64, f64)> {
        self.window
    }

    /// Signal name -> SI unit.
    #[getter]
    fn units<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        Ok(convert::series(py, &self.inner.series)?.1)
    }

    /// Columns or topics of the file that the layout does not use.
    #[getter]
    fn unmapped(&self) -> Vec<String> {
        self.inner.unmapped.clone()
    }

    /// Where the file stops before its end (a message), else ``None``.
    #[getter]
    fn truncated(&self) -> Option<String> {
        self.inner.truncated.as_ref().map(|t| t.to_string())
    }

    /// Signals with samples at their sensor's range: dicts with ``name``, ``source``,
    /// ``samples`` and ``range_m_s2``. The processing leaves such samples out.
    #[getter]
    fn clipped<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for c in self.inner.clipping() {
            let d = PyDict::new(py);
            d.set_item("name", c.name)?;
            d.set_item("source", c.source)?;
            d.set_item("samples", c.samples)?;
            d.set_item("range_m_s2", c.range_si)?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// The signals as a ``pandas.DataFrame`` indexed by ``t_s``.
    ///
    /// Returns
    /// -------
    /// pandas.DataFrame
    ///     One column per signal of ``signals`` (SI units, NaN in gaps).
    ///
    /// Raises
    /// ------
    /// ImportError
    ///     When pandas is not installed.
    fn to_dataframe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|e| {
            PyImportError::new_err(format!(
                "to_dataframe() needs pandas: pip install pandas (or pip install \
                 'compactor[pandas]'); the same data is in the recording's signals as NumPy \
                 arrays ({e})"
            ))
        })?;
        let signals = convert::series(py, &self.inner.series)?.0;
        pandas
            .call_method1("DataFrame", (signals,))?
            .call_method1("set_index", ("t_s",))
    }

    fn __repr__(&self) -> String {
        let t = self.inner.series.time_s();
        let span = match (t.first(), t.last()) {
            (Some(a), Some(b)) => format!("{a:.3}..{b:.3} s"),
            _ => "empty".into(),
        };
        format!(
            "<Recording {}: {} signals, {} samples at {} s, {span}>",
            self.inner.origin,
            self.inner.series.channels().len(),
            t.len(),
            self.inner.dt_s
        )
    }
}

fn window_arg(window: Option<(f64, f64)>) -> PyResult<Option<(f64, f64)>> {
    match window {
        Some((a, b)) if !(a.is_finite() && b.is_finite() && a < b) => {
            Err(PyValueError::new_err(format!(
                "window = ({a:?}, {b:?}): expected (from_s, to_s) with from_s < to_s, e.g. (5.0, 5.4)"
            )))
        }
        w => Ok(w),
    }
}

fn load_layout(path: &PathBuf) -> PyResult<Layout> {
    Layout::from_file(path).map_err(|e| {
        RecordingError::new_err(format!(
            "{} (not a usable sensor layout: see docs/field-io.md and layouts/*.toml)",
            errors::message(&e)
        ))
    })
}

fn read(py: Python<'_>, path: PathBuf, layout: PathBuf, opts: ReadOptions) -> PyResult<Recording> {
    let layout = load_layout(&layout)?;
    let what = format!("reading `{}`", path.display());
    without_gil(py, move || field_io::open_with(&path, &layout, &opts))?
        .map_err(|e| errors::field(&what, e))
}

/// Reads a field recording onto one uniform time axis in SI units.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     A DAQ CSV export or an MCAP log, as the layout says.
/// layout : str or os.PathLike
///     The sensor layout TOML (see docs/field-io.md and layouts/*.toml).
/// window : tuple of float, optional
///     ``(from_s, to_s)``: read only that stretch and 1 s either side (memory bounded by the
///     window), as ``compactor field forces --window``; ``compare`` and ``fit`` then use it.
///
/// Returns
/// -------
/// Recording
///     The signals, in SI units.
///
/// Raises
/// ------
/// RecordingError
///     Naming the file, line, column or topic and what was expected.
/// ValueError
///     For a window whose start is not before its end.
#[pyfunction]
#[pyo3(signature = (path, layout, *, window = None))]
pub fn read_recording(
    py: Python<'_>,
    path: PathBuf,
    layout: PathBuf,
    window: Option<(f64, f64)>,
) -> PyResult<PyRecording> {
    let window = window_arg(window)?;
    let opts = match window {
        Some((a, b)) => ReadOptions::window(a, b),
        None => ReadOptions::default(),
    };
    Ok(PyRecording {
        inner: read(py, path, layout, opts)?,
        window,
    })
}

fn force_options(
    offset_deg: Option<f64>,
    lowpass_hz: Option<f64>,
    remove_accel_bias: bool,
) -> PyResult<ForceOptions> {
    if let Some(v) = offset_deg.filter(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "offset_deg = {v}: expected a finite angle in degrees"
        )));
    }
    Ok(ForceOptions {
        offset_deg,
        lowpass_hz,
        remove_accel_bias,
    })
}

fn reconstruct(py: Python<'_>, rec: &Recording, opts: ForceOptions) -> PyResult<Forces> {
    let rec = rec.clone();
    let what = format!("reconstructing the forces of `{}`", rec.origin);
    without_gil(py, move || rec.forces(&opts))?.map_err(|e| errors::field(&what, e))
}

/// The native part of `compactor.forces` (documented there): the reconstructed signals with
/// field-io's channel names and the exciter's calibration.
#[pyfunction]
#[pyo3(signature = (recording, *, offset_deg = None, lowpass_hz = None, remove_accel_bias = true))]
pub fn forces<'py>(
    py: Python<'py>,
    recording: PyRef<'py, PyRecording>,
    offset_deg: Option<f64>,
    lowpass_hz: Option<f64>,
    remove_accel_bias: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = force_options(offset_deg, lowpass_hz, remove_accel_bias)?;
    let f = reconstruct(py, &recording.inner, opts)?;
    let out = PyDict::new(py);
    let (values, units) = convert::series(py, &f.series)?;
    out.set_item("series", values)?;
    out.set_item("units", units)?;
    let ex = PyDict::new(py);
    let r = &f.exciter;
    ex.set_item(
        "rotation",
        match r.rotation {
            Rotation::Increasing => "increasing",
            Rotation::Decreasing => "decreasing",
        },
    )?;
    ex.set_item("offset_deg", r.offset_deg)?;
    match &r.calibration {
        Some(c) => {
            let d = PyDict::new(py);
            d.set_item("offset_deg", c.offset_deg)?;
            d.set_item("flight_fraction", c.flight_fraction)?;
            d.set_item("amplitude_ratio", c.amplitude_ratio)?;
            d.set_item("residual_rms_n", c.residual_rms_n)?;
            ex.set_item("calibration", d)?;
        }
        None => ex.set_item("calibration", py.None())?,
    }
    ex.set_item("pulses", r.pulses)?;
    let events = PyList::empty(py);
    for e in &r.events {
        let d = PyDict::new(py);
        d.set_item("t_s", e.t_s)?;
        let (kind, sensor) = match &e.kind {
            PulseEventKind::Missing { sensor, .. } => ("missing", sensor),
            PulseEventKind::Doubled { sensor } => ("doubled", sensor),
            PulseEventKind::Irregular { sensor, .. } => ("irregular", sensor),
        };
        d.set_item("kind", kind)?;
        d.set_item("sensor", sensor)?;
        events.append(d)?;
    }
    ex.set_item("pulse_events", events)?;
    ex.set_item("thresholds_v", r.thresholds_v.clone())?;
    out.set_item("exciter", ex)?;
    Ok(out)
}

/// The measured window of `recording` (a Recording, or a path read with `layout` over the
/// window and 1 s either side, as `compactor compare`).
fn measured_window(
    py: Python<'_>,
    recording: &Bound<'_, PyAny>,
    layout: Option<PathBuf>,
    window: Option<(f64, f64)>,
    offset_deg: Option<f64>,
) -> PyResult<(FieldWindow, (f64, f64))> {
    let given = recording
        .cast::<PyRecording>()
        .ok()
        .and_then(|r| r.get().window);
    let window = window.or(given).ok_or_else(|| {
        PyTypeError::new_err(
            "window: missing; give window=(from_s, to_s), 10 or more exciter periods such as \
             (5.0, 5.4) (a Recording read with a window uses its own)",
        )
    })?;
    let (a, b) = window_arg(Some(window))?.unwrap_or(window);
    let opts = force_options(offset_deg, None, true)?;
    let forces = match recording.cast::<PyRecording>() {
        Ok(r) => {
            if layout.is_some() {
                return Err(PyTypeError::new_err(
                    "layout: give it with a recording's path, not with a Recording (it was read \
                     with its layout)",
                ));
            }
            reconstruct(py, &r.get().inner, opts)?
        }
        Err(_) => {
            let path: PathBuf = recording.extract().map_err(|_| {
                PyTypeError::new_err(
                    "recording: expected a Recording or the path of a recording (str or \
                     os.PathLike)",
                )
            })?;
            let layout = layout.ok_or_else(|| {
                PyTypeError::new_err(
                    "layout: missing; a recording given by its path needs the path of its layout \
                     TOML",
                )
            })?;
            let rec = read(py, path, layout, ReadOptions::window(a, b))?;
            reconstruct(py, &rec, opts)?
        }
    };
    let w = forces
        .field_window(a, b)
        .map_err(|e| errors::field(&format!("window {a}..{b}"), e))?;
    w.validate()
        .map_err(|e| errors::simulation(&format!("window {a}..{b}"), &e))?;
    Ok((w, (a, b)))
}

/// The comparison's dict, with the simulation's figures as `classify` gives them and the
/// measured window's signals.
fn comparison_dict<'py>(
    py: Python<'py>,
    c: &compactor_core::compare::Comparison,
    w: &FieldWindow,
) -> PyResult<Bound<'py, PyDict>> {
    let d = to_python(py, c)?.cast_into::<PyDict>()?;
    d.set_item("sim", convert::figures(py, &c.sim)?)?;
    d.set_item("window", to_python(py, w)?)?;
    lists_to_arrays(d.as_any())?;
    Ok(d)
}

/// A `UserWarning` per override of the scenario that `command` replaces with the window's
/// value, as `compactor compare` and `fit` warn: the exciter frequency always (the CLI refuses
/// its `--freq`; a `Scenario` made with one may serve other calls too), the load unless
/// `scenario_load`.
fn warn_replaced(
    py: Python<'_>,
    command: &str,
    overrides: &[String],
    params: &ModelParams,
    w: &FieldWindow,
    opts: &CompareOptions,
) -> PyResult<()> {
    let used = model_params(params, w, opts);
    // The last override of a key is the one that took effect: one warning per key.
    let mut seen = Vec::new();
    for text in overrides.iter().rev() {
        let Some((key, _)) = text.split_once('=') else {
            continue;
        };
        let key = resolve_key(key.trim());
        if seen.contains(&key) {
            continue;
        }
        seen.push(key);
        let message = match key {
            "exciter.freq_hz" if opts.measured_freq => format!(
                "{command}: the scenario's override `{text}` is not used: the model runs at the \
                 recording's exciter frequency, here {} Hz (the mean over the window)",
                (used.exciter.freq_hz * 100.0).round() / 100.0
            ),
            "load.added_mass_kg" if opts.measured_load && w.hold_down_n.is_some() => format!(
                "{command}: the scenario's override `{text}` is not used: the load is the \
                 recording's, m_a = {} kg; pass scenario_load=True to simulate with the value \
                 given",
                (used.load.added_mass_kg * 10.0).round() / 10.0
            ),
            _ => continue,
        };
        let message = CString::new(message).unwrap_or_default();
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &message, 1)?;
    }
    Ok(())
}

/// The native part of `compactor.compare` (documented there): the core's `Comparison` as a
/// dict with the measured window.
#[pyfunction]
#[pyo3(signature = (recording, layout = None, *, window = None, scenario = None, offset_deg = None, scenario_load = false))]
pub fn compare<'py>(
    py: Python<'py>,
    recording: &Bound<'py, PyAny>,
    layout: Option<PathBuf>,
    window: Option<(f64, f64)>,
    scenario: Option<&Bound<'py, PyAny>>,
    offset_deg: Option<f64>,
    scenario_load: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let (s, overrides) = scenario_arg_with_overrides(scenario)?;
    vertical_only(&s, "compare")?;
    let (w, _) = measured_window(py, recording, layout, window, offset_deg)?;
    let opts = CompareOptions {
        measured_load: !scenario_load,
        ..CompareOptions::default()
    };
    warn_replaced(py, "compare", &overrides, &s.params, &w, &opts)?;
    let params = s.params;
    let (c, w) = without_gil(py, move || {
        let c = compare_window(&params, &w, &opts);
        (c, w)
    })?;
    let c = c.map_err(|e| errors::simulation("comparing the model with the window", &e))?;
    comparison_dict(py, &c, &w)
}

/// Refuses a scenario on the rocking model: `what` compares and fits the vertical model only
/// here, and running it on a rocking scenario would answer for another model than asked.
fn vertical_only(s: &compactor_core::Scenario, what: &str) -> PyResult<()> {
    if s.model == compactor_core::scenario::rocking::ModelKind::Rocking {
        return Err(PyValueError::new_err(format!(
            "scenario `{}` runs the rocking model; {what} runs the vertical model only here: \
             run `compactor {what} --model rocking` for the pitch and the lever arms",
            s.name
        )));
    }
    Ok(())
}

/// The native part of `compactor.fit` (documented there): the core's `FitResult` as a dict,
/// with the comparison of the fitted model and a `Scenario` of it.
#[pyfunction]
#[pyo3(signature = (recording, layout = None, *, window = None, scenario = None, params = None, starts = 4, bound_factor = 5.0, reproduced_rms = 0.1, offset_deg = None, scenario_load = false))]
#[allow(clippy::too_many_arguments)]
pub fn fit<'py>(
    py: Python<'py>,
    recording: &Bound<'py, PyAny>,
    layout: Option<PathBuf>,
    window: Option<(f64, f64)>,
    scenario: Option<&Bound<'py, PyAny>>,
    params: Option<Vec<String>>,
    starts: usize,
    bound_factor: f64,
    reproduced_rms: f64,
    offset_deg: Option<f64>,
    scenario_load: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let params = params.unwrap_or_else(|| FitParam::SOIL.iter().map(|p| p.to_string()).collect());
    let mut fitted = Vec::with_capacity(params.len());
    for name in &params {
        let p = name.trim().parse::<FitParam>().map_err(|_| {
            PyValueError::new_err(format!(
                "params: unknown parameter `{name}`; expected some of k_e, c_e, k_p, m_a, phase"
            ))
        })?;
        fitted.push(p);
    }
    if fitted.is_empty() {
        return Err(PyValueError::new_err(
            "params: empty; expected e.g. [\"k_e\", \"c_e\", \"k_p\"]",
        ));
    }
    if starts == 0 || starts > 64 {
        return Err(PyValueError::new_err(format!(
            "starts = {starts}: expected 1 to 64"
        )));
    }
    if !(bound_factor > 1.0 && bound_factor.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "bound_factor = {bound_factor}: expected a factor above 1, e.g. 5"
        )));
    }
    if !(reproduced_rms > 0.0 && reproduced_rms < 1.0) {
        return Err(PyValueError::new_err(format!(
            "reproduced_rms = {reproduced_rms}: expected a share between 0 and 1, e.g. 0.1"
        )));
    }
    let (s, overrides) = scenario_arg_with_overrides(scenario)?;
    vertical_only(&s, "fit")?;
    let (w, window) = measured_window(py, recording, layout, window, offset_deg)?;
    let opts = FitOptions {
        params: fitted,
        starts,
        bound_factor,
        reproduced_rms_rel: reproduced_rms,
        compare: CompareOptions {
            measured_load: !scenario_load,
            ..CompareOptions::default()
        },
        ..FitOptions::default()
    };
    warn_replaced(py, "fit", &overrides, &s.params, &w, &opts.compare)?;
    let start = s.params;
    let (r, w) = without_gil(py, move || (fit_window(&start, &w, &opts, ()), w))?;
    let r = r.map_err(|e| errors::simulation("fitting the model to the window", &e))?;
    let d = to_python(py, &r)?.cast_into::<PyDict>()?;
    d.set_item("comparison", comparison_dict(py, &r.comparison, &w)?)?;
    lists_to_arrays(d.as_any())?;
    let mut fitted = Scenario::from_params(&format!("{}-fit", s.name), r.params);
    fitted.description = format!(
        "Fitted to a window {}..{} s: {}",
        window.0, window.1, r.verdict
    );
    fitted.source = format!("compactor.fit from {}", s.name);
    fitted.fit_reproduced = Some(r.reproduced);
    fitted.model = s.model;
    fitted.rocking = s.rocking;
    d.set_item(
        "scenario",
        PyScenario::from_params(fitted, format!("fit of {}", s.name)),
    )?;
    Ok(d)
}
