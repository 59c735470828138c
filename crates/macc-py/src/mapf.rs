//! Plain MAPF with the CBS engine of `macc-cbs`: `macc.mapf` on MovingAI `.map`/`.scen` files
//! (as `macc mapf`), `macc.mapf_grid` on a grid and agents given in code, and their result
//! `macc.MapfResult`.

use crate::errors::MapfError;
use crate::values::to_py;
use macc_cbs::mapf::{Cell, Grid, MapfInstance, MapfReport, solve_mapf, solve_mapf_files};
use macc_cbs::{Bound as SearchBound, Objective, SearchConfig, SearchLimits, Suboptimality};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::time::Duration;

/// A MAPF run's outcome: `status` (`"solved"`, `"infeasible"`, `"limit_reached"`), the `limit`
/// that stopped it, `sum_of_costs` (sum of arrival times) and `makespan` when solved, the
/// search's counters, and `paths[a][t]`, agent `a`'s `(x, y)` at time `t`.
#[pyclass(frozen, module = "macc")]
#[derive(Debug)]
pub struct MapfResult {
    report: MapfReport,
}

#[pymethods]
impl MapfResult {
    #[getter]
    fn status(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.report.status)
    }
    /// Whether optimal paths were found.
    #[getter]
    fn solved(&self) -> bool {
        self.report.status == macc_cbs::mapf::MapfStatus::Solved
    }
    /// The limit that stopped the search (`"time"`, `"high_level_nodes"`,
    /// `"low_level_expansions"`), or None.
    #[getter]
    fn limit(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.report.limit)
    }
    #[getter]
    fn agents(&self) -> usize {
        self.report.agents
    }
    #[getter]
    fn sum_of_costs(&self) -> Option<u64> {
        self.report.sum_of_costs
    }
    /// A proven lower bound on the optimal sum of costs (the sum of costs itself when solved
    /// optimally).
    #[getter]
    fn lower_bound(&self) -> u64 {
        self.report.lower_bound
    }
    #[getter]
    fn makespan(&self) -> Option<u64> {
        self.report.makespan
    }
    /// Constraint-tree nodes generated.
    #[getter]
    fn high_level_generated(&self) -> u64 {
        self.report.high_level_generated
    }
    #[getter]
    fn high_level_expanded(&self) -> u64 {
        self.report.high_level_expanded
    }
    #[getter]
    fn low_level_calls(&self) -> u64 {
        self.report.low_level_calls
    }
    #[getter]
    fn low_level_expansions(&self) -> u64 {
        self.report.low_level_expansions
    }
    #[getter]
    fn time_ms(&self) -> f64 {
        self.report.time_ms
    }
    /// Per agent, its cell `(x, y)` at each time step up to its last arrival (empty unless
    /// solved).
    #[getter]
    fn paths(&self) -> Vec<Vec<(u32, u32)>> {
        self.report
            .paths
            .iter()
            .map(|p| p.iter().map(|c| (c.x, c.y)).collect())
            .collect()
    }
    /// The object `macc mapf --json` prints.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.report)
    }
    fn __repr__(&self) -> String {
        format!(
            "MapfResult(status={:?}, agents={}, sum_of_costs={:?}, makespan={:?})",
            self.report.status, self.report.agents, self.report.sum_of_costs, self.report.makespan
        )
    }
}

/// The MAPF keywords of `mapf` and `mapf_grid`, as `macc mapf` takes them.
struct MapfKeywords<'a> {
    time_limit: f64,
    objective: &'a str,
    suboptimality: f64,
    memory_limit_mib: Option<u64>,
}

impl<'a> MapfKeywords<'a> {
    /// The keyword-only `suboptimality` (default 1) and `memory_limit_mib` (default none) of
    /// `bounds`; any other keyword is a `TypeError` naming it.
    fn read(
        time_limit: f64,
        objective: &'a str,
        bounds: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut keywords = MapfKeywords {
            time_limit,
            objective,
            suboptimality: 1.0,
            memory_limit_mib: None,
        };
        for (key, value) in bounds.into_iter().flat_map(|d| d.iter()) {
            let key: String = key.extract()?;
            match key.as_str() {
                "suboptimality" => {
                    keywords.suboptimality = value
                        .extract()
                        .map_err(|_| PyTypeError::new_err("suboptimality must be a number"))?;
                }
                "memory_limit_mib" if value.is_none() => {}
                "memory_limit_mib" => {
                    keywords.memory_limit_mib = Some(value.extract().map_err(|_| {
                        PyTypeError::new_err("memory_limit_mib must be a whole number of MiB")
                    })?);
                }
                other => {
                    return Err(PyTypeError::new_err(format!(
                        "unexpected keyword argument {other:?} (the MAPF keywords are: time_limit, objective, suboptimality, memory_limit_mib)"
                    )));
                }
            }
        }
        Ok(keywords)
    }
}

fn config(k: &MapfKeywords<'_>) -> PyResult<SearchConfig> {
    if !(0.0..1e9).contains(&k.time_limit) {
        return Err(PyValueError::new_err(format!(
            "time_limit={} is not a number of seconds between 0 and 1e9",
            k.time_limit
        )));
    }
    let objective = match k.objective {
        "soc" => Objective::SumOfCosts,
        "makespan" => Objective::MakespanThenSumOfCosts,
        other => {
            return Err(PyValueError::new_err(format!(
                "objective {other:?} is not \"soc\" or \"makespan\""
            )));
        }
    };
    let w = Suboptimality::new(k.suboptimality).ok_or_else(|| {
        PyValueError::new_err(format!(
            "suboptimality={} must be a number of at least 1",
            k.suboptimality
        ))
    })?;
    let bound = if w.factor() > 1.0 {
        if objective != Objective::SumOfCosts {
            return Err(PyValueError::new_err(
                "suboptimality applies to the sum of costs only (objective=\"soc\")",
            ));
        }
        SearchBound::Eecbs(w)
    } else {
        SearchBound::Optimal
    };
    if k.memory_limit_mib == Some(0) {
        return Err(PyValueError::new_err(
            "memory_limit_mib: the memory budget must be at least 1 MiB",
        ));
    }
    Ok(SearchConfig {
        objective,
        bound,
        limits: SearchLimits {
            time: Some(Duration::from_secs_f64(k.time_limit)),
            memory_bytes: k.memory_limit_mib.map(|m| m.saturating_mul(1 << 20)),
            ..SearchLimits::default()
        },
        ..SearchConfig::default()
    })
}

/// `macc.mapf(map_path, scen_path, agents, time_limit=60.0, objective="soc",
/// suboptimality=1.0, memory_limit_mib=None)`: the first `agents` agents of a MovingAI
/// scenario on its map, solved by CBS (4-connected moves and waits, vertex and swap conflicts,
/// agents stay at their goals), as `macc mapf`: optimally, or with `suboptimality` W above 1
/// by EECBS with `sum_of_costs <= W * lower_bound`. Raises `macc.MapfError` for unreadable or
/// malformed files and too few agents.
#[pyfunction]
#[pyo3(signature = (map_path, scen_path, agents, time_limit = 60.0, objective = "soc", **bounds))]
pub fn mapf(
    py: Python<'_>,
    map_path: PathBuf,
    scen_path: PathBuf,
    agents: usize,
    time_limit: f64,
    objective: &str,
    bounds: Option<&Bound<'_, PyDict>>,
) -> PyResult<MapfResult> {
    if agents == 0 {
        return Err(PyValueError::new_err("agents must be at least 1"));
    }
    let config = config(&MapfKeywords::read(time_limit, objective, bounds)?)?;
    py.detach(|| solve_mapf_files(&map_path, &scen_path, agents, &config))
        .map(|report| MapfResult { report })
        .map_err(|e| MapfError::new_err(e.to_string()))
}

/// `macc.mapf_grid(rows, agents, time_limit=60.0, objective="soc", suboptimality=1.0,
/// memory_limit_mib=None)`: MAPF (as [`mapf`]) on a grid given as
/// text rows (`.` free, anything else blocked; `(x, y)` = (column, row), `(0, 0)` top left) and
/// agents as `((start_x, start_y), (goal_x, goal_y))` pairs. Raises `macc.MapfError` for a
/// start or goal off the grid or on an obstacle, or two agents sharing a start.
#[pyfunction]
#[pyo3(signature = (rows, agents, time_limit = 60.0, objective = "soc", **bounds))]
pub fn mapf_grid(
    py: Python<'_>,
    rows: Vec<String>,
    agents: Vec<((u32, u32), (u32, u32))>,
    time_limit: f64,
    objective: &str,
    bounds: Option<&Bound<'_, PyDict>>,
) -> PyResult<MapfResult> {
    if agents.is_empty() {
        return Err(PyValueError::new_err("agents must hold at least one agent"));
    }
    let config = config(&MapfKeywords::read(time_limit, objective, bounds)?)?;
    let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
    let grid = Grid::from_rows(&rows);
    let agents: Vec<(Cell, Cell)> = agents
        .into_iter()
        .map(|((sx, sy), (gx, gy))| (Cell::new(sx, sy), Cell::new(gx, gy)))
        .collect();
    let instance =
        MapfInstance::new(grid, &agents).map_err(|e| MapfError::new_err(e.to_string()))?;
    let report = py.detach(|| solve_mapf(&instance, config));
    Ok(MapfResult { report })
}
