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
//! | `classify_map` ([`map`]) | `map::MapSpec::run` on a rayon pool |
//! | `synthesize_recording` ([`synth`]) | `field_io::synth` |
//! | `read_recording`, `forces`, `compare`, `fit` ([`field`]) | `field_io::open_with`, `Recording::forces`, `compare::compare`, `fit::fit` |
//!
//! This native module is the package's private half: it returns dicts of NumPy arrays
//! ([`convert`]; results that persist themselves (serde) with their own field names, a
//! classification's figures laid out in `convert::FIGURES`, the columns of `map.csv`), which the Python half
//! (`python/compactor/`) turns into the documented result classes with SI names. Every call
//! releases the GIL while it computes, and every error is a Python exception with the
//! library's message ([`errors`]).

mod convert;
mod errors;
mod field;
mod map;
mod options;
mod run;
mod scenario;
mod synth;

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
    m.add_function(wrap_pyfunction!(map::classify_map, m)?)?;
    m.add_function(wrap_pyfunction!(synth::synthesize_recording, m)?)?;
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
    m.add("FIGURE_KINDS", convert::figure_kinds(m.py())?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
