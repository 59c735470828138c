//! `macc.Plan`: a multi-robot plan (RULES.md §6), its file format, and the plan arguments the
//! functions take (a `Plan`, JSON text, a dict in the file's layout, or a `.json`/`.ron` path).

use crate::errors::plan_error;
use crate::values::{py_to_json_text, to_py};
use macc_world::plan::PLAN_FORMAT;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use std::path::PathBuf;

/// A plan: one list of primitive actions per robot; action `k` of a robot happens in step `k`.
///
/// Actions are in the plan file's form: `"wait"`, `"turn"`, `"exit"`,
/// `{"enter": {"at": [x, y, z], "rotation": r, "carry": L or None}}`,
/// `{"move": {"to": [x, y, z]}}`, `{"place": {...block...}}`, `{"pickup": {...block...}}`.
#[pyclass(frozen, module = "macc")]
#[derive(Clone, Debug)]
pub struct Plan {
    /// The plan, as the validator reads it.
    pub plan: macc_world::Plan,
}

/// Parses plan JSON text as the CLI reads a `.json` plan file (format tag checked).
fn from_json_text(text: &str) -> PyResult<macc_world::Plan> {
    let plan: macc_world::Plan = serde_json::from_str(text)
        .map_err(|e| plan_error(format!("not a valid JSON plan: {e}")))?;
    if plan.format != PLAN_FORMAT {
        return Err(plan_error(format!(
            "format is `{}`, expected `{PLAN_FORMAT}`",
            plan.format
        )));
    }
    Ok(plan)
}

#[pymethods]
impl Plan {
    /// Reads a `.json` or `.ron` plan file (`macc solve --plan-out`, `macc validate`).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Plan> {
        macc_world::Plan::load(&path)
            .map(|plan| Plan { plan })
            .map_err(plan_error)
    }

    /// Parses the JSON text of a plan file.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Plan> {
        from_json_text(text).map(|plan| Plan { plan })
    }

    /// The plan as JSON, exactly the text `macc solve --plan-out FILE.json` writes (without
    /// its final newline).
    fn to_json(&self) -> String {
        self.plan.to_json()
    }

    /// The plan as RON, as `--plan-out FILE.ron` writes it (without its final newline).
    fn to_ron(&self) -> String {
        self.plan.to_ron()
    }

    /// Writes the plan file, JSON or RON by the extension, byte for byte as the CLI does.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.plan.save(&path).map_err(plan_error)
    }

    /// Per robot, its actions in the file's form.
    #[getter]
    fn robots(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let list = PyList::empty(py);
        for r in &self.plan.robots {
            list.append(to_py(py, &r.actions)?)?;
        }
        Ok(list.into_any().unbind())
    }

    /// The plan as the dict of its JSON file.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.plan)
    }

    /// The step after which the last robot is back at the depot (trailing waits aside).
    #[getter]
    fn makespan(&self) -> usize {
        self.plan.makespan()
    }

    /// Non-wait actions of all robots (RULES.md's convention).
    #[getter]
    fn sum_of_costs(&self) -> u64 {
        self.plan.sum_of_costs()
    }

    /// Robots that enter the world at least once.
    #[getter]
    fn robots_used(&self) -> usize {
        self.plan.robots_used()
    }

    /// The number of robots (action lists).
    fn __len__(&self) -> usize {
        self.plan.robots.len()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Plan>()
            .is_ok_and(|o| o.get().plan == self.plan)
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan(robots={}, makespan={}, sum_of_costs={})",
            self.plan.robots.len(),
            self.plan.makespan(),
            self.plan.sum_of_costs()
        )
    }
}

/// A plan argument: a `Plan`; a `str` holding JSON (it starts with `{`) or else a path; a
/// `pathlib.Path`; or a dict in the plan file's layout.
pub fn plan_arg(obj: &Bound<'_, PyAny>) -> PyResult<macc_world::Plan> {
    if let Ok(p) = obj.cast::<Plan>() {
        return Ok(p.get().plan.clone());
    }
    if let Ok(s) = obj.cast::<PyString>() {
        let text: String = s.extract()?;
        if text.trim_start().starts_with('{') {
            return from_json_text(&text);
        }
        return macc_world::Plan::load(&PathBuf::from(text)).map_err(plan_error);
    }
    if obj.cast::<PyDict>().is_ok() {
        return from_json_text(&py_to_json_text(obj)?);
    }
    match obj.extract::<PathBuf>() {
        Ok(path) => macc_world::Plan::load(&path).map_err(plan_error),
        Err(_) => Err(PyTypeError::new_err(
            "expected a macc.Plan, plan JSON text or dict, or the path of a plan file",
        )),
    }
}
