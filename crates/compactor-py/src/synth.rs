//! `synthesize_recording`: a synthetic field recording and its layout, from the simulator
//! through field-io's sensor model (as `compactor synth`), so a recording can be tried without
//! field data.

use std::path::PathBuf;

use field_io::synth::{layout_path_for, synthesize_scenario, write_csv, write_mcap, SensorModel};
use pyo3::exceptions::{PyFileExistsError, PyValueError};
use pyo3::prelude::*;

use crate::errors::{self, without_gil, RecordingError};
use crate::scenario::scenario_arg;

/// Longest recording, s (as `compactor synth --seconds`).
const MAX_SECONDS: f64 = 3600.0;

/// The native part of `compactor.synthesize_recording` (documented there): the recording's and
/// the layout's paths.
#[pyfunction]
#[pyo3(signature = (path, scenario = None, *, seconds = 10.0, format = "csv", seed = 1, ideal = false, overwrite = false))]
#[allow(clippy::too_many_arguments)]
pub fn synthesize_recording(
    py: Python<'_>,
    path: PathBuf,
    scenario: Option<&Bound<'_, PyAny>>,
    seconds: f64,
    format: &str,
    seed: u64,
    ideal: bool,
    overwrite: bool,
) -> PyResult<(PathBuf, PathBuf)> {
    if !(seconds > 0.0 && seconds <= MAX_SECONDS) {
        return Err(PyValueError::new_err(format!(
            "seconds = {seconds}: expected a length in (0, {MAX_SECONDS}] s, e.g. 10"
        )));
    }
    let mut model = match format {
        "csv" => SensorModel::daq(),
        "mcap" => SensorModel::ros2_logger(),
        other => {
            return Err(PyValueError::new_err(format!(
                "format = {other:?}: expected \"csv\" (a DAQ export) or \"mcap\" (a ROS 2 log)"
            )))
        }
    };
    model.seed = seed;
    if ideal {
        model = model.without_errors();
    }
    let layout = layout_path_for(&path)
        .map_err(|e| PyValueError::new_err(format!("path: {}", errors::message(&e))))?;
    if !overwrite {
        if let Some(there) = [&path, &layout].into_iter().find(|p| p.exists()) {
            return Err(PyFileExistsError::new_err(format!(
                "{}: already exists; pass overwrite=True to replace the recording and its layout",
                there.display()
            )));
        }
    }
    let s = scenario_arg(scenario)?;
    let what = format!("synthesizing a recording of `{}`", s.name);
    let csv = format == "csv";
    let written = without_gil(py, move || {
        let rec = synthesize_scenario(&s, seconds, &model, ())?;
        if csv {
            write_csv(&rec, &path)
        } else {
            write_mcap(&rec, &path)
        }
    })?
    .map_err(|e| RecordingError::new_err(format!("{what}: {}", errors::message(&e))))?;
    Ok((written.recording, written.layout))
}
