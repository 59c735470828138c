//! `macc.solve` and its result, `macc.SolveResult`: the driver's whole pipeline on one
//! structure, run with the GIL released, and the report of RULES.md §7 with the plan, its
//! abstract sequence and its action dependency graph.

use crate::errors::{MaccError, plan_error, scenario_error};
use crate::graph::{ActionGraph, action_list, graph_of_sequence};
use crate::options::{planner_options, world_arg};
use crate::plan::Plan;
use crate::structure::{Structure, structure_arg};
use crate::values::to_py;
use macc_driver::{HighLevel, SolveOptions, SolveReport};
use macc_world::{Action, BlockAction, Profile, Scenario, World};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

/// The outcome of one structure: the fields of RULES.md §7 as attributes (None where a failed
/// stage could not fill them), the plan, and `to_json()` for the plan file.
#[pyclass(frozen, module = "macc")]
#[derive(Debug)]
pub struct SolveResult {
    /// The driver's report.
    pub report: SolveReport,
    /// The scenario the plan is for: the input, or the enlarged world of the tree high level.
    pub scenario: Scenario,
    /// The rules the plan was made and validated under.
    pub rules: Profile,
    /// The file the structure came from, if any.
    pub path: Option<PathBuf>,
}

impl SolveResult {
    /// The result of `report`; `scenario` is the input when the report carries no enlarged world.
    pub fn new(
        report: SolveReport,
        scenario: Option<Scenario>,
        rules: Profile,
        path: Option<PathBuf>,
    ) -> SolveResult {
        let scenario = report
            .solved_scenario
            .clone()
            .or(scenario)
            .unwrap_or_else(|| Scenario {
                name: report.scenario.clone(),
                dims: macc_world::Dims::new(1, 1, 1).expect("1x1x1 is a world"),
                goal: Vec::new(),
                description: None,
                robots: None,
            });
        SolveResult {
            report,
            scenario,
            rules,
            path,
        }
    }

    fn plan_or_error(&self) -> PyResult<&macc_world::Plan> {
        self.report.plan.as_ref().ok_or_else(|| {
            plan_error(format!(
                "{}: no plan ({} in {}: {})",
                self.report.scenario,
                self.report.status.name(),
                self.report.stage.map_or("?", |s| s.name()),
                self.report.reason.as_deref().unwrap_or("no reason given")
            ))
        })
    }

    /// The block actions of the plan in the order they happen (by step, then by robot).
    fn executed_sequence(&self) -> Vec<BlockAction> {
        let Some(plan) = &self.report.plan else {
            return Vec::new();
        };
        let steps = plan
            .robots
            .iter()
            .map(|r| r.actions.len())
            .max()
            .unwrap_or(0);
        let mut out = Vec::new();
        for t in 0..steps {
            for r in &plan.robots {
                match r.actions.get(t) {
                    Some(Action::Place(b)) => out.push(BlockAction::Add(*b)),
                    Some(Action::Pickup(b)) => out.push(BlockAction::Remove(*b)),
                    _ => {}
                }
            }
        }
        out
    }
}

#[pymethods]
impl SolveResult {
    /// The structure's name (file name without its extension).
    #[getter]
    fn scenario(&self) -> &str {
        &self.report.scenario
    }
    /// `"solved"`, `"infeasible"`, `"timeout"`, `"out_of_memory"` or `"error"`.
    #[getter]
    fn status(&self) -> &'static str {
        self.report.status.name()
    }
    /// Whether the status is `"solved"` (the validator accepted the plan).
    #[getter]
    fn solved(&self) -> bool {
        self.report.is_solved()
    }
    /// The stage that failed (`"load"`, `"high_level"`, `"interface"`, `"low_level"`) or None.
    #[getter]
    fn stage(&self) -> Option<&'static str> {
        self.report.stage.map(|s| s.name())
    }
    /// Why it failed, one line, or None.
    #[getter]
    fn reason(&self) -> Option<&str> {
        self.report.reason.as_deref()
    }
    /// The world `(x, y, z)` the plan is in.
    #[getter]
    fn world(&self) -> Option<(i32, i32, i32)> {
        self.report.world.map(|[x, y, z]| (x, y, z))
    }
    #[getter]
    fn goal_blocks(&self) -> Option<usize> {
        self.report.goal_blocks
    }
    /// Robots that entered the world (the validator's count).
    #[getter]
    fn robots_used(&self) -> Option<usize> {
        self.report.robots_used
    }
    /// ADD + REMOVE actions of the high level's sequence.
    #[getter]
    fn abstract_actions(&self) -> Option<usize> {
        self.report.abstract_actions
    }
    /// Scaffold ADDs of the high level's sequence.
    #[getter]
    fn scaffold_blocks(&self) -> Option<usize> {
        self.report.scaffold_blocks
    }
    /// The validator's sum of costs.
    #[getter]
    fn sum_of_costs(&self) -> Option<u64> {
        self.report.sum_of_costs
    }
    /// The validator's makespan.
    #[getter]
    fn makespan(&self) -> Option<usize> {
        self.report.makespan
    }
    #[getter]
    fn soc_lower_bound(&self) -> Option<u64> {
        self.report.soc_lower_bound
    }
    /// The independent validator's verdict on the emitted plan (None when none was emitted).
    #[getter]
    fn valid(&self) -> Option<bool> {
        self.report.valid
    }
    /// Rounds (source layers) of the ADG the low level got.
    #[getter]
    fn rounds(&self) -> Option<usize> {
        self.report.rounds
    }
    #[getter]
    fn largest_round(&self) -> Option<usize> {
        self.report.largest_round
    }
    #[getter]
    fn critical_path(&self) -> Option<usize> {
        self.report.critical_path
    }
    /// Seconds per stage: `high_level`, `interface`, `low_level`, `validation` (None for a stage
    /// that did not run) and `total`.
    #[getter]
    fn time_s(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.report.time_s)
    }
    /// The fleet asked for: `"1"`, `"N"` or `"auto"`.
    #[getter]
    fn robots(&self) -> &str {
        &self.report.robots
    }
    /// The rules profile: `"cuboid"` or `"macc2020"`.
    #[getter]
    fn rules(&self) -> &str {
        &self.report.rules
    }
    /// The file the structure came from, or None.
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.clone()
    }
    /// The structure the plan builds (for the tree high level, possibly in an enlarged world).
    #[getter]
    fn structure(&self) -> Structure {
        Structure {
            scenario: self.scenario.clone(),
            path: self.path.clone(),
        }
    }

    /// The plan (per robot, per step), or None when no plan was emitted.
    #[getter]
    fn plan(&self) -> Option<Plan> {
        self.report.plan.clone().map(|plan| Plan { plan })
    }

    /// The plan file's JSON, exactly what `macc solve --plan-out FILE.json` writes (without its
    /// final newline). Raises `macc.PlanError` when there is no plan.
    fn to_json(&self) -> PyResult<String> {
        self.plan_or_error().map(macc_world::Plan::to_json)
    }

    /// Writes the plan file (`.json` or `.ron`) as `macc solve --plan-out` does.
    fn save_plan(&self, path: PathBuf) -> PyResult<()> {
        self.plan_or_error()?.save(&path).map_err(plan_error)
    }

    /// The report as a dict: the object `macc solve --json` prints, every key included.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.report)
    }

    /// The report as the one JSON line of `macc solve --json` and `macc batch --out`.
    fn report_json(&self) -> String {
        self.report.to_json_line()
    }

    /// The abstract sequence the plan carries out: its ADD (place) and REMOVE (pickup) block
    /// actions in the order they happen (by step, then by robot), as action dicts. It holds the
    /// actions of the graph the low level got, in one of that graph's topological orders.
    #[getter]
    fn abstract_sequence<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyList>> {
        action_list(py, &self.executed_sequence())
    }

    /// The action dependency graph of `abstract_sequence`, built by the interface's edge rule
    /// (`macc.ActionGraph`; edges as `(i, j)` pairs, `to_networkx()`). Its rounds can differ
    /// from the `rounds` figure, which is the graph of the interface's own order of the same
    /// actions. Raises `macc.PlanError` when there is no plan.
    #[getter]
    fn adg(&self, py: Python<'_>) -> PyResult<ActionGraph> {
        self.plan_or_error()?;
        let sequence = self.executed_sequence();
        let start = World::empty(self.scenario.dims);
        let rules = self.rules;
        py.detach(|| graph_of_sequence(&start, &sequence, rules))
    }

    fn __repr__(&self) -> String {
        let r = &self.report;
        match (r.is_solved(), r.makespan, r.sum_of_costs) {
            (true, Some(m), Some(s)) => format!(
                "SolveResult(scenario={:?}, status=\"solved\", makespan={m}, sum_of_costs={s}, robots_used={})",
                r.scenario,
                r.robots_used.unwrap_or(0)
            ),
            _ => format!(
                "SolveResult(scenario={:?}, status={:?}, stage={:?}, reason={:?})",
                r.scenario,
                r.status.name(),
                r.stage.map_or("", |s| s.name()),
                r.reason.as_deref().unwrap_or("")
            ),
        }
    }
}

/// The checks `macc solve` makes before planning: the goal must suit the rules profile and the
/// high level (bad input, raised as `macc.ScenarioError`).
pub fn check_structure(scenario: &Scenario, options: &SolveOptions) -> PyResult<()> {
    check_rules(scenario, options.rules)?;
    if matches!(options.high_level, HighLevel::Tree(_)) {
        macc_driver::tree::heightmap_of(scenario)
            .map_err(|reason| scenario_error(format!("{}: {reason}", scenario.name)))?;
    }
    Ok(())
}

/// Bad input (`macc.ScenarioError`) unless the goal is allowed by the rules profile (under
/// `macc2020`: cubes only, none in the outer ring).
pub fn check_rules(scenario: &Scenario, rules: Profile) -> PyResult<()> {
    rules
        .check_structure(scenario.dims, &scenario.goal)
        .map_err(|(i, rule)| {
            scenario_error(format!(
                "{}: goal block {i} {} is not allowed under rules={rules}: {rule}",
                scenario.name, scenario.goal[i]
            ))
        })
}

/// The driver's `solve`, with a panic outside its stages (which it catches itself) turned into
/// `macc.MaccError` rather than reaching the interpreter.
pub fn solve_guarded(scenario: &Scenario, options: &SolveOptions) -> Result<SolveReport, String> {
    catch_unwind(AssertUnwindSafe(|| macc_driver::solve(scenario, options))).map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_string())
    })
}

/// `macc.solve(structure, world=None, **options)`: the whole pipeline on one structure (a
/// `Structure` or a file path; `world` for an `.npy` path). Options as `macc solve`'s flags:
/// `robots` ("auto" or N; default the structure's own fleet, else "auto"), `time_limit`
/// (seconds, 60), `rules` ("cuboid" | "macc2020"), `objective` ("makespan" | "soc", the
/// latter for "macc2020" only), `heuristic`, `also_heuristics`,
/// `high_level` ("astar" | "tree"), `tree_method`, `search` ("portfolio" | "astar" |
/// "greedy"), `weight`, `max_nodes`, `memory_limit_mib`, `refine`, `climb`, `thorough`,
/// `region` ("auto" | "world": whether a small structure in a large world is planned in a
/// region around it).
/// The GIL is released while it plans, on the calling thread (handing the work to another
/// thread costs a wake-up per call, milliseconds on a loaded machine); a Ctrl-C meanwhile
/// raises `KeyboardInterrupt` as soon as it returns, within `time_limit`.
/// Not solving is not an exception: see `status`.
#[pyfunction]
#[pyo3(signature = (structure, world = None, **options))]
pub fn solve(
    py: Python<'_>,
    structure: &Bound<'_, PyAny>,
    world: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<SolveResult> {
    let structure = structure_arg(structure, world_arg(world)?)?;
    let planner = planner_options(options, &[])?;
    let options = planner.for_fleet(structure.scenario.robots);
    check_structure(&structure.scenario, &options)?;
    let scenario = structure.scenario;
    let report = py
        .detach(|| solve_guarded(&scenario, &options))
        .map_err(|reason| MaccError::new_err(format!("internal error (panic): {reason}")))?;
    Ok(SolveResult::new(
        report,
        Some(scenario),
        options.rules,
        structure.path,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn scenario(name: &str) -> Scenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios")
            .join(name);
        Scenario::load(&path, None).expect("the repository's scenarios load")
    }

    #[test]
    fn the_executed_sequence_holds_every_abstract_action_and_has_a_graph() {
        let s = scenario("bridge_7x5x3.ron");
        let options = SolveOptions::default();
        let report = macc_driver::solve(&s, &options);
        assert!(report.is_solved(), "{:?}", report.reason);
        let result = SolveResult::new(report, Some(s.clone()), Profile::Cuboid, None);
        let sequence = result.executed_sequence();
        assert_eq!(Some(sequence.len()), result.report.abstract_actions);
        let adds = sequence
            .iter()
            .filter(|a| matches!(a, BlockAction::Add(_)))
            .count();
        assert_eq!(Some(adds - s.goal.len()), result.report.scaffold_blocks);
        let graph = graph_of_sequence(&World::empty(s.dims), &sequence, Profile::Cuboid)
            .expect("a plan's own order is executable in sequence");
        assert_eq!(graph.graph.actions(), &sequence[..]);
    }

    #[test]
    fn a_report_without_a_plan_has_an_empty_sequence() {
        let s = scenario("tower_5x5x4.ron");
        let report = SolveReport::load_error("x", "auto".into(), "astar".into(), "bad".into());
        let result = SolveResult::new(report, Some(s), Profile::Cuboid, None);
        assert!(result.executed_sequence().is_empty());
        assert_eq!(result.scenario.name, "tower_5x5x4");
    }
}
