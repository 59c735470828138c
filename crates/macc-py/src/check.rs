//! The independent validator (`macc.validate`, its verdict `macc.Verdict`) and the HTML viewer
//! (`macc.view`), on a structure and a plan.

use crate::errors::{PlanError, ViewError, plan_error};
use crate::options::{rules_arg, world_arg};
use crate::plan::plan_arg;
use crate::structure::structure_arg;
use crate::values::to_py;
use macc_driver::timeline::{TimelineError, timeline_with};
use macc_world::{ValidationReport, Violation, World, validate_in};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The validator's verdict on a plan: `valid`, and either the plan's figures (`makespan`,
/// `sum_of_costs`, `robots_used`) or the first `violation` (step, robot, action, rule) with its
/// `message`. True in a boolean context when valid.
#[pyclass(frozen, module = "macc")]
#[derive(Debug)]
pub struct Verdict {
    report: Option<ValidationReport>,
    violation: Option<Violation>,
}

#[pymethods]
impl Verdict {
    /// Whether the plan is valid.
    #[getter]
    fn valid(&self) -> bool {
        self.report.is_some()
    }
    #[getter]
    fn makespan(&self) -> Option<usize> {
        self.report.map(|r| r.makespan)
    }
    #[getter]
    fn sum_of_costs(&self) -> Option<u64> {
        self.report.map(|r| r.sum_of_costs)
    }
    #[getter]
    fn robots_used(&self) -> Option<usize> {
        self.report.map(|r| r.robots_used)
    }
    /// The first violation as a dict (`step`, `robot`, `action`, `other_robot`, `rule`,
    /// `detail`), or None.
    #[getter]
    fn violation(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        self.violation.as_ref().map(|v| to_py(py, v)).transpose()
    }
    /// The violation in words, as `macc validate` prints it, or None.
    #[getter]
    fn message(&self) -> Option<String> {
        self.violation.as_ref().map(Violation::to_string)
    }
    /// The object `macc validate --json` prints.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("valid", self.valid())?;
        if let Some(r) = self.report {
            d.set_item("makespan", r.makespan)?;
            d.set_item("sum_of_costs", r.sum_of_costs)?;
            d.set_item("robots_used", r.robots_used)?;
        }
        if let Some(v) = &self.violation {
            d.set_item("violation", to_py(py, v)?)?;
            d.set_item("message", v.to_string())?;
        }
        Ok(d)
    }
    fn __bool__(&self) -> bool {
        self.valid()
    }
    fn __repr__(&self) -> String {
        match (&self.report, &self.violation) {
            (Some(r), _) => format!(
                "Verdict(valid=True, makespan={}, sum_of_costs={}, robots_used={})",
                r.makespan, r.sum_of_costs, r.robots_used
            ),
            (None, Some(v)) => format!("Verdict(valid=False, message={:?})", v.to_string()),
            (None, None) => "Verdict(valid=False)".to_string(),
        }
    }
}

/// `macc.validate(structure, plan, rules="cuboid", world=None)`: replays the plan with the
/// independent validator from the empty world to the structure's goal, as `macc validate`.
/// `plan` is a `macc.Plan`, plan JSON text or dict, or a plan file's path. A plan that breaks a
/// rule is a verdict, not an exception; an unreadable plan raises `macc.PlanError`.
#[pyfunction]
#[pyo3(signature = (structure, plan, rules = "cuboid", world = None))]
pub fn validate(
    py: Python<'_>,
    structure: &Bound<'_, PyAny>,
    plan: &Bound<'_, PyAny>,
    rules: &str,
    world: Option<&Bound<'_, PyAny>>,
) -> PyResult<Verdict> {
    let profile = rules_arg(rules)?;
    let structure = structure_arg(structure, world_arg(world)?)?;
    crate::solve::check_rules(&structure.scenario, profile)?;
    let plan = plan_arg(plan)?;
    let scenario = structure.scenario;
    let verdict = py.detach(|| {
        let start = World::empty(scenario.dims);
        validate_in(profile, &start, &scenario.goal, &plan)
    });
    Ok(match verdict {
        Ok(report) => Verdict {
            report: Some(report),
            violation: None,
        },
        Err(v) => Verdict {
            report: None,
            violation: Some(v),
        },
    })
}

/// `macc.view(structure, plan, path, rules="cuboid")`: writes the self-contained HTML 3D
/// view of a valid plan, as `macc view`; returns the path. An invalid plan raises
/// `macc.PlanError` ("invalid: " and the first violation); a file that cannot be written
/// `macc.ViewError`.
#[pyfunction]
#[pyo3(signature = (structure, plan, path, rules = "cuboid"))]
pub fn view(
    py: Python<'_>,
    structure: &Bound<'_, PyAny>,
    plan: &Bound<'_, PyAny>,
    path: PathBuf,
    rules: &str,
) -> PyResult<PathBuf> {
    let profile = rules_arg(rules)?;
    let structure = structure_arg(structure, None)?;
    let plan = plan_arg(plan)?;
    let scenario = structure.scenario;
    let timeline = py.detach(|| timeline_with(&scenario, &plan, profile));
    let timeline = match timeline {
        Ok(t) => t,
        Err(TimelineError::Invalid(v)) => return Err(PlanError::new_err(format!("invalid: {v}"))),
        Err(e) => return Err(plan_error(e)),
    };
    py.detach(|| macc_view::write_html(&timeline, &path))
        .map_err(|e| ViewError::new_err(e.to_string()))?;
    Ok(path)
}
