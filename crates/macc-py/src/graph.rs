//! The stages before the low level, one by one: `macc.high_level` (the abstract ADD/REMOVE
//! sequence of `macc-highlevel`, through the driver) and `macc.action_graph` (the interface's
//! action dependency graph, `macc.ActionGraph`), and the conversions of abstract block actions
//! to and from `{"action": "add" | "remove", "length", "rotation", "at"}` dicts.

use crate::errors::{GraphError, PlanningError};
use crate::options::planner_options;
use crate::structure::{Structure, block_dict, structure_arg};
use macc_world::{Block, BlockAction, BlockLength, Cell, Profile, Rotation, World};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// An abstract block action as a dict: `{"action": "add", "length": 3, "rotation": 0,
/// "at": (x, y, z)}`.
pub fn action_dict<'py>(py: Python<'py>, a: &BlockAction) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let kind = match a {
        BlockAction::Add(_) => "add",
        BlockAction::Remove(_) => "remove",
    };
    d.set_item("action", kind)?;
    for (k, v) in block_dict(py, &a.block())?.iter() {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// A list of abstract block actions as dicts.
pub fn action_list<'py>(py: Python<'py>, actions: &[BlockAction]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for a in actions {
        list.append(action_dict(py, a)?)?;
    }
    Ok(list)
}

/// One action dict back into a [`BlockAction`]; a malformed one is a `ValueError` naming it.
fn action_from(i: usize, obj: &Bound<'_, PyAny>) -> PyResult<BlockAction> {
    let bad = |why: &str| PyValueError::new_err(format!("action {i}: {why}"));
    let d = obj
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err(format!("action {i} is not a dict")))?;
    let get = |key: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(key)?
            .ok_or_else(|| bad(&format!("no {key:?} key")))
    };
    let kind: String = get("action")?
        .extract()
        .map_err(|_| bad("\"action\" is not a string"))?;
    let length: i64 = get("length")?
        .extract()
        .map_err(|_| bad("\"length\" is not an integer"))?;
    let rotation: i64 = get("rotation")?
        .extract()
        .map_err(|_| bad("\"rotation\" is not an integer"))?;
    let (x, y, z): (i32, i32, i32) = get("at")?
        .extract()
        .map_err(|_| bad("\"at\" is not three integers"))?;
    let length = BlockLength::new(length)
        .ok_or_else(|| bad(&format!("length {length} is not an odd length")))?;
    let rotation = u8::try_from(rotation)
        .ok()
        .and_then(Rotation::from_code)
        .ok_or_else(|| bad(&format!("rotation {rotation} is not 0 or 1")))?;
    let block = Block::new(length, rotation, Cell::new(x, y, z));
    match kind.as_str() {
        "add" => Ok(BlockAction::Add(block)),
        "remove" => Ok(BlockAction::Remove(block)),
        other => Err(bad(&format!(
            "\"action\" {other:?} is not \"add\" or \"remove\""
        ))),
    }
}

/// A sequence argument: any iterable of action dicts.
fn actions_arg(obj: &Bound<'_, PyAny>) -> PyResult<Vec<BlockAction>> {
    obj.try_iter()
        .map_err(|_| PyTypeError::new_err("actions must be an iterable of action dicts"))?
        .enumerate()
        .map(|(i, item)| action_from(i, &item?))
        .collect()
}

/// The action dependency graph of a sequence: node `i` is `actions[i]`; an edge `i -> j`
/// (`i < j`) says action `j` must wait for action `i` (transitively reduced).
#[pyclass(frozen, module = "macc")]
#[derive(Debug)]
pub struct ActionGraph {
    /// The graph, as `macc_adg::build` returned it.
    pub graph: macc_adg::ActionGraph,
}

#[pymethods]
impl ActionGraph {
    /// The actions, node `i` first (the order the graph was built in).
    #[getter]
    fn actions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        action_list(py, self.graph.actions())
    }

    /// The edges `(i, j)`, sorted.
    #[getter]
    fn edges(&self) -> Vec<(usize, usize)> {
        (0..self.graph.len())
            .flat_map(|i| {
                let mut next = self.graph.successors(i);
                next.sort_unstable();
                next.into_iter().map(move |j| (i, j))
            })
            .collect()
    }

    /// The rounds (source layers): round 0 holds the actions without predecessors, and so on.
    #[getter]
    fn rounds(&self) -> Vec<Vec<usize>> {
        self.graph.rounds()
    }

    /// A longest path weighted by trip costs, first action first.
    #[getter]
    fn critical_path(&self) -> Vec<usize> {
        self.graph.critical_path()
    }

    /// Each action's single-robot trip cost (primitive actions from `enter` to `exit`).
    #[getter]
    fn trip_costs(&self) -> Vec<u64> {
        self.graph.trips().iter().map(|t| t.cost()).collect()
    }

    /// The actions `i` must wait for.
    fn predecessors(&self, i: usize) -> PyResult<Vec<usize>> {
        self.check(i)?;
        let mut p = self.graph.predecessors(i);
        p.sort_unstable();
        Ok(p)
    }

    /// The actions that wait for `i`.
    fn successors(&self, i: usize) -> PyResult<Vec<usize>> {
        self.check(i)?;
        let mut s = self.graph.successors(i);
        s.sort_unstable();
        Ok(s)
    }

    /// The figures the reports give: actions, edges, conflict_edges, rounds, largest_round,
    /// critical_path, critical_path_steps.
    fn summary(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        crate::values::to_py(py, &self.graph.summary())
    }

    /// The graph in Graphviz DOT, as `macc adg --dot` prints it.
    fn to_dot(&self) -> String {
        self.graph.to_dot()
    }

    /// A `networkx.DiGraph` of the same nodes and edges; each node carries its action's keys
    /// (`action`, `length`, `rotation`, `at`), its `round` and its `trip_cost`.
    fn to_networkx<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let nx = py
            .import("networkx")
            .map_err(|_| PyTypeError::new_err("ActionGraph.to_networkx needs networkx"))?;
        let g = nx.call_method0("DiGraph")?;
        for (i, (a, trip)) in self
            .graph
            .actions()
            .iter()
            .zip(self.graph.trips())
            .enumerate()
        {
            let attrs = action_dict(py, a)?;
            attrs.set_item("round", self.graph.round_of(i))?;
            attrs.set_item("trip_cost", trip.cost())?;
            g.call_method("add_node", (i,), Some(&attrs))?;
        }
        g.call_method1("add_edges_from", (self.edges(),))?;
        Ok(g)
    }

    fn __len__(&self) -> usize {
        self.graph.len()
    }

    fn __repr__(&self) -> String {
        let s = self.graph.summary();
        format!(
            "ActionGraph(actions={}, edges={}, rounds={})",
            s.actions, s.edges, s.rounds
        )
    }
}

impl ActionGraph {
    fn check(&self, i: usize) -> PyResult<()> {
        if i < self.graph.len() {
            Ok(())
        } else {
            Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "action {i} is not in a graph of {} actions",
                self.graph.len()
            )))
        }
    }
}

/// `macc.high_level(structure, **options)`: the high level alone (the A*, or the tree planner
/// with `high_level="tree"`), with `macc.solve`'s planner options. Returns the abstract
/// sequence as action dicts; raises `macc.PlanningError` ("status: reason") when it fails.
#[pyfunction]
#[pyo3(signature = (structure, **options))]
pub fn high_level<'py>(
    py: Python<'py>,
    structure: &Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyList>> {
    let structure: Structure = structure_arg(structure, None)?;
    let planner = planner_options(options, &[])?;
    let solve = planner.for_fleet(structure.scenario.robots);
    let (result, _) = py.detach(|| macc_driver::abstract_plan(&structure.scenario, &solve));
    match result {
        Ok(actions) => action_list(py, &actions),
        Err((status, reason)) => Err(PlanningError::new_err(format!(
            "{}: {reason}",
            status.name()
        ))),
    }
}

/// `macc.action_graph(structure, actions, robots="auto")`: the interface stage on a sequence
/// (from `macc.high_level`, or any list of action dicts), from the empty world: for one robot
/// the graph of the sequence as it is (cubes turned where that shortens trips), for a fleet a
/// reordering with more parallelism. Raises `macc.GraphError` when an action is not
/// executable after the ones before it.
#[pyfunction]
#[pyo3(signature = (structure, actions, robots = None))]
pub fn action_graph(
    py: Python<'_>,
    structure: &Bound<'_, PyAny>,
    actions: &Bound<'_, PyAny>,
    robots: Option<&Bound<'_, PyAny>>,
) -> PyResult<ActionGraph> {
    let structure: Structure = structure_arg(structure, None)?;
    let actions = actions_arg(actions)?;
    let kwargs = PyDict::new(py);
    if let Some(r) = robots {
        kwargs.set_item("robots", r)?;
    }
    let fleet = planner_options(Some(&kwargs), &[])?.solve.robots;
    let start = World::empty(structure.scenario.dims);
    py.detach(|| macc_driver::action_graph(&start, &actions, fleet))
        .map(|graph| ActionGraph { graph })
        .map_err(|e| GraphError::new_err(e.to_string()))
}

/// The ADG of the block actions a plan does, in the order it does them, built as the
/// interface builds one robot's graph ([`macc_adg::build`] in the given order).
pub fn graph_of_sequence(
    start: &World,
    actions: &[BlockAction],
    profile: Profile,
) -> PyResult<ActionGraph> {
    let options = macc_adg::AdgOptions {
        profile,
        ..macc_adg::AdgOptions::default()
    };
    macc_adg::build(start, actions, &options)
        .map(|graph| ActionGraph { graph })
        .map_err(|e| GraphError::new_err(e.to_string()))
}
