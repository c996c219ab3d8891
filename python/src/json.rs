//! JSON values handed to Python: through Python's own `json.loads`, so a float arrives
//! as the very double the core wrote (its shortest round-trip text).

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use serde::Serialize;

/// `json.loads(serde_json::to_string(value))`.
pub fn to_python<T: Serialize + ?Sized>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    static LOADS: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let loads = LOADS.get_or_try_init(py, || py.import("json")?.getattr("loads").map(Bound::unbind))?;
    let text = serde_json::to_string(value).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    loads.call1(py, (text,))
}
