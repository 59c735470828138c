//! The exceptions of the package, one per kind of failure, all under `macc.MaccError`, and the
//! conversions of the library crates' typed errors into them (their messages unchanged).
//!
//! A bad argument (wrong type, unknown option, a value out of range) is Python's own
//! `TypeError` or `ValueError`; the library's failures are these.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    macc,
    MaccError,
    PyException,
    "Base class of every error of the macc library."
);
create_exception!(
    macc,
    ScenarioError,
    MaccError,
    "A structure cannot be used: unreadable or malformed file or array, a block outside the \
     world, overlapping or unsupported (the message names the file, the block and the rule)."
);
create_exception!(
    macc,
    PlanError,
    MaccError,
    "A plan cannot be used: unreadable or malformed plan file or text, no plan to write, or a \
     plan the validator rejects where a valid one is needed (the message says which rule)."
);
create_exception!(
    macc,
    PlanningError,
    MaccError,
    "A single stage (`macc.high_level`) did not produce its output: infeasible, timeout or out \
     of memory. `macc.solve` does not raise it: its result carries the status."
);
create_exception!(
    macc,
    GraphError,
    MaccError,
    "The action dependency graph cannot be built: an action is not executable in sequence."
);
create_exception!(
    macc,
    MapfError,
    MaccError,
    "A MAPF instance cannot be used: unreadable or malformed .map/.scen file, too few agents."
);
create_exception!(
    macc,
    ViewError,
    MaccError,
    "The viewer page cannot be written."
);
create_exception!(
    macc,
    BatchError,
    MaccError,
    "A batch cannot start: a missing path, no structures in the given paths."
);

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("MaccError", py.get_type::<MaccError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("PlanError", py.get_type::<PlanError>())?;
    m.add("PlanningError", py.get_type::<PlanningError>())?;
    m.add("GraphError", py.get_type::<GraphError>())?;
    m.add("MapfError", py.get_type::<MapfError>())?;
    m.add("ViewError", py.get_type::<ViewError>())?;
    m.add("BatchError", py.get_type::<BatchError>())?;
    Ok(())
}

/// A `macc.ScenarioError` with the library's message.
pub fn scenario_error(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// A `macc.PlanError` with the library's message.
pub fn plan_error(e: impl std::fmt::Display) -> PyErr {
    PlanError::new_err(e.to_string())
}
