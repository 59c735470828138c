//! Conversions between the library's serde values and Python objects: anything the crates
//! serialise (reports, plans, violations, MAPF results) becomes plain `dict`/`list`/`int`/
//! `float`/`str`/`None` through its JSON text and Python's `json` module, so that a dict holds
//! exactly the object the CLI prints, keys in the same order; and Python's JSON-like objects
//! come back the same way.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use serde::Serialize;

/// Anything serialisable as a Python object, through its JSON text.
pub fn to_py<T: Serialize>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// A JSON-like Python object (dicts, lists, numbers, strings) as JSON text, by `json.dumps`.
pub fn py_to_json_text(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    let json = obj.py().import("json")?;
    json.call_method1("dumps", (obj,))?.extract()
}
