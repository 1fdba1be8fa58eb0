//! The library's errors as Python exceptions, and library calls with the GIL released.
//!
//! Every error keeps the library's message (file, key, line, channel, time and what was
//! expected). A panic inside a call (a bug) comes back as a [`CompactorError`] that says so,
//! never as a crash of the interpreter.

use std::any::Any;
use std::error::Error;
use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyModule;

create_exception!(
    compactor,
    CompactorError,
    PyException,
    "Base class of compactor's errors; the message is the library's (file, key, line, what was expected)."
);
create_exception!(
    compactor,
    ScenarioError,
    CompactorError,
    "A scenario that cannot be used: an unknown bundled name, an unreadable or invalid file, a bad override."
);
create_exception!(
    compactor,
    RecordingError,
    CompactorError,
    "A field recording or sensor layout that cannot be read or processed."
);
create_exception!(
    compactor,
    SimulationError,
    CompactorError,
    "A simulation, comparison or fit that failed."
);

create_exception!(
    compactor,
    ClassifyError,
    SimulationError,
    "A steady state that could not be classified: the run failed (the message says where and why)."
);

/// Adds the exception types to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("CompactorError", py.get_type::<CompactorError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("RecordingError", py.get_type::<RecordingError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("ClassifyError", py.get_type::<ClassifyError>())?;
    Ok(())
}

/// `e` and its causes, each once: `a: b: c` (a cause already quoted by its parent is skipped).
pub fn message(e: &(dyn Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let s = c.to_string();
        if !text.contains(&s) {
            text.push_str(": ");
            text.push_str(&s);
        }
        cause = c.source();
    }
    text
}

/// A scenario error as [`ScenarioError`].
pub fn scenario(e: compactor_core::ScenarioError) -> PyErr {
    ScenarioError::new_err(message(&e))
}

/// A scenario that could not be loaded (no such name or file, or not a valid scenario) as
/// [`ScenarioError`].
pub fn load(e: field_io::scenario::LoadError) -> PyErr {
    ScenarioError::new_err(message(&e))
}

/// A field-io error as [`RecordingError`], after `context` (what was being done).
pub fn field(context: &str, e: field_io::Error) -> PyErr {
    RecordingError::new_err(format!("{context}: {}", message(&e)))
}

/// A simulation, comparison or fit error as [`SimulationError`], after `context`.
pub fn simulation(context: &str, e: &(dyn Error + 'static)) -> PyErr {
    SimulationError::new_err(format!("{context}: {}", message(e)))
}

/// Runs `f` with the GIL released (other Python threads run meanwhile); a panic in `f` comes
/// back as [`CompactorError`] naming it a bug, never as an unwinding across the FFI boundary.
pub fn without_gil<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|p| {
            CompactorError::new_err(format!(
                "internal error (a bug in compactor; please report it with the call that made it): {}",
                panic_text(&*p)
            ))
        })
}

fn panic_text(p: &(dyn Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".into()
    }
}
