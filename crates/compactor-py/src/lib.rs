//! # compactor-py
//!
//! The Python module `compactor` (its extension `compactor._compactor`): the libraries
//! compactor-core and field-io, not the binary. Built by maturin as one abi3 wheel
//! (`pip install ./crates/compactor-py`).
//!
//! | Python | Rust |
//! |---|---|
//! | `Scenario`, `bundled_scenarios` ([`scenario`]) | `compactor_core::Scenario` with overrides |
//! | `simulate`, `classify` ([`run`]) | `Simulation` with `Recorder`, `EventLog`, `PeriodStats`; `modes::classify` |
//! | `map` ([`map`]) | `map::MapSpec::run` on a rayon pool |
//! | `read_recording`, `forces`, `compare`, `fit` ([`field`]) | `field_io::open_with`, `Recording::forces`, `compare::compare`, `fit::fit` |
//!
//! Arrays are NumPy arrays ([`convert`]); results that persist themselves (serde) become dicts
//! with their own field names, and a classification's figures are laid out in
//! `convert::FIGURES`, the columns of `map.csv`, as the CLI lays out its own. Every call
//! releases the GIL while it computes, and every error is a Python exception with the
//! library's message ([`errors`]).

mod convert;
mod errors;
mod field;
mod map;
mod options;
mod run;
mod scenario;

use pyo3::prelude::*;

/// The native part of the `compactor` package; import `compactor` instead.
#[pymodule]
fn _compactor(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<field::PyRecording>()?;
    m.add_function(wrap_pyfunction!(scenario::bundled_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(run::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(run::classify, m)?)?;
    m.add_function(wrap_pyfunction!(map::map, m)?)?;
    m.add_function(wrap_pyfunction!(field::read_recording, m)?)?;
    m.add_function(wrap_pyfunction!(field::forces, m)?)?;
    m.add_function(wrap_pyfunction!(field::compare, m)?)?;
    m.add_function(wrap_pyfunction!(field::fit, m)?)?;
    let modes: Vec<&str> = compactor_core::modes::Mode::ALL
        .iter()
        .map(|m| m.name())
        .collect();
    m.add("MODES", modes)?;
    let labels = pyo3::types::PyDict::new(m.py());
    for mode in compactor_core::modes::Mode::ALL {
        labels.set_item(mode.name(), mode.label())?;
    }
    m.add("MODE_LABELS", labels)?;
    m.add("FIGURES", convert::FIGURES.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
