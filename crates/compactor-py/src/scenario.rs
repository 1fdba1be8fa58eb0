//! `compactor.Scenario`: a bundled scenario or a scenario file, with overrides from a dict.
//!
//! A spec is resolved as `compactor --scenario` resolves it: a `str` that looks like a path
//! (it contains a path separator or ends in `.toml`) or any `os.PathLike` is read as a file;
//! any other `str` is a bundled name, and only when no bundled scenario has that name but a
//! file of that name exists is the file read.

use std::ffi::CString;
use std::path::{Path, PathBuf};

use compactor_core::scenario::{bundled_text, BUNDLED, DEFAULT_SCENARIO};
use compactor_core::Scenario;
use pyo3::exceptions::{PyTypeError, PyUserWarning};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyString};

use crate::convert::to_python;
use crate::errors::{self, ScenarioError};

/// A validated scenario: machine, soil, load and exciter.
///
/// Parameters
/// ----------
/// spec : str or os.PathLike, optional
///     A bundled name (``"frame1"``, ``"frame2"``, ``"frame3"``, ``"cone-example"``; see
///     ``bundled_scenarios()``) or the path of a scenario TOML file; default ``"frame1"``.
/// overrides : dict, optional
///     Scenario keys -> values, applied in order and checked like the file: dotted keys
///     (``"soil.cone.shear_modulus_pa"``) or paper symbols (``"m_a"``, ``"f"``, ``"k_e"``,
///     ``"c_e"``, ``"k_p"``, ``"m_f"``, ``"e"``, ...), values float, int, bool or str
///     (``{"k_p": float("inf")}`` is the elastic soil, ``{"load.mode": "force"}`` a pure
///     hold-down force).
///
/// Raises
/// ------
/// ScenarioError
///     For an unknown name, an unreadable or invalid file, or a bad override, naming the file,
///     line, key and the value expected.
///
/// Warns
/// -----
/// UserWarning
///     Once per value that looks a thousand times off (see ``suspect_units``), and for a
///     scenario from a fit that did not reproduce its recording.
#[pyclass(name = "Scenario", module = "compactor", frozen)]
pub struct PyScenario {
    /// The scenario, overrides applied.
    pub inner: Scenario,
    /// A bundled name or a path; for a fitted scenario, where it came from.
    origin: String,
    /// The TOML text the scenario was read from (`None` for a fitted one).
    text: Option<String>,
    /// The overrides applied to `text`, as `key=value`.
    overrides: Vec<String>,
}

impl PyScenario {
    /// A scenario made from parameters (a fit's result): it has no TOML text to override.
    pub fn from_params(inner: Scenario, origin: String) -> Self {
        Self {
            inner,
            origin,
            text: None,
            overrides: Vec::new(),
        }
    }
}

#[pymethods]
impl PyScenario {
    #[new]
    #[pyo3(signature = (spec = None, overrides = None))]
    fn new(
        py: Python<'_>,
        spec: Option<&Bound<'_, PyAny>>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let (origin, text) = match spec {
            Some(s) => resolve(s)?,
            None => (
                DEFAULT_SCENARIO.to_string(),
                bundled_text(DEFAULT_SCENARIO)
                    .unwrap_or_default()
                    .to_string(),
            ),
        };
        let overrides = override_strings(overrides)?;
        let inner = Scenario::from_toml_str_with_overrides(&text, &origin, &overrides)
            .map_err(errors::scenario)?;
        warn_of_scenario(py, &inner, &origin)?;
        Ok(Self {
            inner,
            origin,
            text: Some(text),
            overrides,
        })
    }

    /// Values that are valid but look a thousand times off, each with the likely unit slip
    /// (``"machine.eccentric_mass_kg = 20000: expected ... (is it in g?)"``); empty for the
    /// bundled scenarios. Making such a scenario also warns (``UserWarning``) once per value.
    #[getter]
    fn suspect_units(&self) -> Vec<String> {
        self.inner
            .suspect_units()
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    /// Short name, e.g. ``"frame1"``.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// One line on what it is.
    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }

    /// Where the numbers come from.
    #[getter]
    fn source(&self) -> &str {
        &self.inner.source
    }

    /// The bundled name or the path it was read from.
    #[getter]
    fn origin(&self) -> &str {
        &self.origin
    }

    /// The overrides applied, as ``"key=value"`` strings in order.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.overrides.clone()
    }

    /// The model parameters as a dict: ``machine``, ``soil``, ``load``, ``exciter``, every
    /// key with its unit in its name (``soil["stiffness_n_per_m"]``;
    /// ``plastic_stiffness_n_per_m`` is ``None`` for elastic soil).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.params)
    }

    /// The cone-model soil properties (``shear_modulus_pa``, ...) when the soil was given that
    /// way, else ``None``.
    #[getter]
    fn cone<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.cone)
    }

    /// A new scenario: this one's file or bundled text with this one's overrides, then more.
    ///
    /// Parameters
    /// ----------
    /// overrides : dict
    ///     Scenario keys -> values, as in ``Scenario``.
    ///
    /// Returns
    /// -------
    /// Scenario
    ///     The new scenario (this one is unchanged).
    ///
    /// Raises
    /// ------
    /// ScenarioError
    ///     For a bad override, or for a fitted scenario (it has no text to override).
    fn with_overrides(&self, py: Python<'_>, overrides: &Bound<'_, PyDict>) -> PyResult<Self> {
        let text = self.text.clone().ok_or_else(|| {
            ScenarioError::new_err(format!(
                "scenario `{}` was made from fitted parameters and has no TOML text to override; \
                 load a scenario file or a bundled name instead",
                self.inner.name
            ))
        })?;
        let mut all = self.overrides.clone();
        all.extend(override_strings(Some(overrides))?);
        let inner = Scenario::from_toml_str_with_overrides(&text, &self.origin, &all)
            .map_err(errors::scenario)?;
        warn_of_scenario(py, &inner, &self.origin)?;
        Ok(Self {
            inner,
            origin: self.origin.clone(),
            text: Some(text),
            overrides: all,
        })
    }

    fn __repr__(&self) -> String {
        let p = &self.inner.params;
        let overrides = if self.overrides.is_empty() {
            String::new()
        } else {
            format!(", overrides {:?}", self.overrides)
        };
        format!(
            "<Scenario {} from {}{overrides}: f = {} Hz, m_a = {} kg, k_e = {:e} N/m>",
            self.inner.name,
            self.origin,
            p.exciter.freq_hz,
            p.load.added_mass_kg,
            p.soil.stiffness_n_per_m
        )
    }
}

/// A `UserWarning` when `s` comes from a fit that did not reproduce its recording
/// (`fit_reproduced = false`), and one per value of `s` that looks like a unit slip, as the
/// command line warns.
fn warn_of_scenario(py: Python<'_>, s: &Scenario, origin: &str) -> PyResult<()> {
    let mut texts = Vec::new();
    if s.fit_reproduced == Some(false) {
        texts.push(format!(
            "scenario {origin}: its parameters come from a fit that did not reproduce its \
             recording (fit_reproduced = false); what is computed from them describes that \
             failed fit, not the soil"
        ));
    }
    for hint in s.suspect_units() {
        texts.push(format!("scenario {origin}: {hint}; it is used as given"));
    }
    for text in texts {
        // A message with an interior NUL cannot be a C string; the scenario's own keys and
        // numbers never hold one, an origin path might.
        let text = CString::new(text.replace('\0', "?")).unwrap_or_default();
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &text, 1)?;
    }
    Ok(())
}

/// The names of the bundled scenarios, in order.
///
/// Returns
/// -------
/// list of str
///     The names ``Scenario`` takes (``"frame1"``, ...).
#[pyfunction]
pub fn bundled_scenarios() -> Vec<&'static str> {
    BUNDLED.iter().map(|(n, _)| *n).collect()
}

/// The scenario a function argument names: a [`PyScenario`], a spec (`str`, `os.PathLike`), or
/// `None` for the default (`frame1`).
pub fn scenario_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Scenario> {
    scenario_arg_with_overrides(obj).map(|(s, _)| s)
}

/// As [`scenario_arg`], with the overrides (`key=value`) a [`PyScenario`] was made with (none
/// for a spec).
pub fn scenario_arg_with_overrides(
    obj: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Scenario, Vec<String>)> {
    match obj {
        None => Ok((
            Scenario::bundled(DEFAULT_SCENARIO).map_err(errors::scenario)?,
            Vec::new(),
        )),
        Some(o) => match o.cast::<PyScenario>() {
            Ok(s) => Ok((s.get().inner.clone(), s.get().overrides.clone())),
            Err(_) => PyScenario::new(o.py(), Some(o), None).map(|s| (s.inner, Vec::new())),
        },
    }
}

fn looks_like_path(spec: &str) -> bool {
    spec.contains('/') || spec.contains(std::path::MAIN_SEPARATOR) || spec.ends_with(".toml")
}

/// (origin, TOML text) of a spec.
fn resolve(spec: &Bound<'_, PyAny>) -> PyResult<(String, String)> {
    if let Ok(s) = spec.cast::<PyString>() {
        let s = &*s.to_cow()?;
        if !looks_like_path(s) {
            if let Some(t) = bundled_text(s) {
                return Ok((s.to_string(), t.to_string()));
            }
            if !Path::new(s).is_file() {
                return Err(ScenarioError::new_err(format!(
                    "no bundled scenario `{s}` and no file of that name (bundled: {}; for your own \
                     file give its path, e.g. `./{s}.toml`)",
                    bundled_scenarios().join(", ")
                )));
            }
        }
        return read_file(Path::new(s));
    }
    let path: PathBuf =
        spec.extract().map_err(|_| {
            PyTypeError::new_err(format!(
            "scenario: expected a Scenario, a bundled name (str) or the path of a scenario TOML \
             file (str or os.PathLike), not {}",
            spec.get_type().name().map(|n| n.to_string()).unwrap_or_default()
        ))
        })?;
    read_file(&path)
}

fn read_file(path: &Path) -> PyResult<(String, String)> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        ScenarioError::new_err(format!(
            "{origin}: cannot read the scenario file: {e} (give a bundled name: {}, or the path \
             of a readable TOML file)",
            bundled_scenarios().join(", ")
        ))
    })?;
    Ok((origin, text))
}

/// A dict of overrides as the core's `key=value` strings, values written as TOML.
pub fn override_strings(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let Some(d) = overrides else {
        return Ok(Vec::new());
    };
    let mut out = Vec::with_capacity(d.len());
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "overrides: key {k}: expected a str such as \"m_a\" or \"soil.cone.shear_modulus_pa\""
            ))
        })?;
        let value = if v.is_instance_of::<PyBool>() {
            toml::Value::Boolean(v.extract()?)
        } else if v.is_instance_of::<PyInt>() {
            match v.extract::<i64>() {
                Ok(i) => toml::Value::Integer(i),
                Err(_) => toml::Value::Float(v.extract()?),
            }
        } else if let Ok(s) = v.cast::<PyString>() {
            toml::Value::String(s.to_cow()?.into_owned())
        } else if let Ok(f) = v.extract::<f64>() {
            toml::Value::Float(f)
        } else {
            return Err(PyTypeError::new_err(format!(
                "overrides[{key:?}]: expected a float, int, bool or str, not {}",
                v.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            )));
        };
        out.push(format!("{key}={value}"));
    }
    Ok(out)
}
