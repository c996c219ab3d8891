//! Core errors as Python exceptions.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use ftc::ValidationError;

create_exception!(
    ftc,
    ScenarioError,
    PyValueError,
    "A rejected scenario or campaign: `pointer` is the JSON Pointer of the offending field \
     (\"\" for the whole document), `message` says why; str() is the CLI's message."
);

/// The [`ScenarioError`] of a core validation error: `str()` is what `ftc simulate`
/// prints after `invalid scenario: `.
pub fn scenario_error(e: &ValidationError) -> PyErr {
    Python::attach(|py| {
        let err = ScenarioError::new_err(e.to_string());
        let value = err.value(py);
        match value.setattr("pointer", &e.field).and_then(|()| value.setattr("message", &e.message)) {
            Ok(()) => err,
            Err(failed) => failed,
        }
    })
}

/// The JSON value of a document's text; malformed text is a [`ScenarioError`] at "".
pub fn document(text: &str) -> PyResult<serde_json::Value> {
    serde_json::from_str(text).map_err(|e| scenario_error(&ValidationError::new("", format!("malformed JSON: {e}"))))
}
