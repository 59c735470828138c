//! The keyword options of `solve`, `batch` and `high_level`, parsed into the driver's
//! [`SolveOptions`] with the command line's defaults and checks (`macc solve --help`), and the
//! small argument types shared by every function: world sizes and rules profiles.
//!
//! Options arrive as `**kwargs` so that an unknown or misspelt keyword is a `TypeError` naming
//! it, and a bad value a `ValueError` saying what was expected.

use macc_cube::Objective;
use macc_driver::region::RegionPolicy;
use macc_driver::{HighLevel, LowLevelEffort, Robots, SolveOptions};
use macc_highlevel::{HeuristicKind, SearchMode};
use macc_tree::TreeMethod;
use macc_world::{Dims, Profile};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::num::NonZeroUsize;
use std::time::Duration;

/// The keywords [`planner_options`] knows, in the order the stubs list them.
pub const SOLVE_KEYWORDS: [&str; 16] = [
    "robots",
    "time_limit",
    "rules",
    "objective",
    "heuristic",
    "also_heuristics",
    "high_level",
    "tree_method",
    "search",
    "weight",
    "max_nodes",
    "memory_limit_mib",
    "refine",
    "climb",
    "thorough",
    "region",
];

/// What the planner keywords ask for: the driver's options, and whether the fleet was given
/// (when it is not, a structure's own default fleet is used, as on the command line).
#[derive(Clone, Debug)]
pub struct PlannerOptions {
    /// The options `macc_driver::solve` takes.
    pub solve: SolveOptions,
    /// Whether the keywords named the fleet (`robots=`).
    pub robots_given: bool,
}

impl PlannerOptions {
    /// The options for one structure: its own fleet (RULES.md §5) unless `robots` was given.
    pub fn for_fleet(&self, scenario_fleet: Option<u32>) -> SolveOptions {
        let mut options = self.solve.clone();
        if !self.robots_given
            && let Some(n) = scenario_fleet
                .and_then(|n| usize::try_from(n).ok())
                .and_then(NonZeroUsize::new)
        {
            options.robots = Robots::Limited(n);
        }
        options
    }
}

/// A world size: a `(x, y, z)` sequence of integers or a `"XxYxZ"` string.
pub fn world_arg(world: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Dims>> {
    let Some(world) = world.filter(|w| !w.is_none()) else {
        return Ok(None);
    };
    if let Ok(text) = world.extract::<String>() {
        return Dims::parse(&text)
            .map(Some)
            .map_err(|e| PyValueError::new_err(format!("world {text:?}: {e}")));
    }
    let (x, y, z): (i64, i64, i64) = world.extract().map_err(|_| {
        PyTypeError::new_err("world must be a (x, y, z) tuple of integers or a \"XxYxZ\" string")
    })?;
    Dims::new(x, y, z)
        .map(Some)
        .map_err(|e| PyValueError::new_err(format!("world ({x}, {y}, {z}): {e}")))
}

/// A rules profile by name: `"cuboid"` (RULES.md) or `"macc2020"`.
pub fn rules_arg(rules: &str) -> PyResult<Profile> {
    rules.parse::<Profile>().map_err(|e| {
        PyValueError::new_err(format!("rules: {e} (expected \"cuboid\" or \"macc2020\")"))
    })
}

fn heuristic(name: &str) -> PyResult<HeuristicKind> {
    [
        HeuristicKind::Staircase,
        HeuristicKind::Paper,
        HeuristicKind::Zero,
        HeuristicKind::PoseStaircase,
    ]
    .into_iter()
    .find(|h| h.name() == name)
    .ok_or_else(|| {
        PyValueError::new_err(format!(
            "heuristic {name:?} is not one of \"staircase\", \"paper\", \"zero\", \"pose-staircase\""
        ))
    })
}

fn robots(value: &Bound<'_, PyAny>) -> PyResult<Robots> {
    if let Ok(text) = value.extract::<String>() {
        return text.parse::<Robots>().map_err(PyValueError::new_err);
    }
    // `True` is an int to Python; a fleet of `True` robots is never meant.
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(
            "robots must be \"auto\" or a positive integer",
        ));
    }
    let n: i64 = value
        .extract()
        .map_err(|_| PyTypeError::new_err("robots must be \"auto\" or a positive integer"))?;
    usize::try_from(n)
        .ok()
        .and_then(NonZeroUsize::new)
        .map(Robots::Limited)
        .ok_or_else(|| PyValueError::new_err(format!("robots={n}: a fleet has at least 1 robot")))
}

fn seconds(name: &str, value: &Bound<'_, PyAny>) -> PyResult<Duration> {
    let s: f64 = value
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("{name} must be a number of seconds")))?;
    if !(0.0..1e9).contains(&s) {
        return Err(PyValueError::new_err(format!(
            "{name}={s} is not a number of seconds between 0 and 1e9"
        )));
    }
    Ok(Duration::from_secs_f64(s))
}

fn count(name: &str, value: &Bound<'_, PyAny>) -> PyResult<usize> {
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!("{name} must be an integer")));
    }
    let n: i64 = value
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("{name} must be an integer")))?;
    usize::try_from(n).map_err(|_| PyValueError::new_err(format!("{name}={n} is negative")))
}

fn text(name: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    value
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("{name} must be a string")))
}

fn flag(name: &str, value: &Bound<'_, PyAny>) -> PyResult<bool> {
    if !value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be True or False"
        )));
    }
    value.extract()
}

/// The raw keyword values, before they are combined.
#[derive(Default)]
struct Given {
    robots: Option<Robots>,
    time_limit: Option<Duration>,
    rules: Option<Profile>,
    objective: Option<Objective>,
    heuristic: Option<HeuristicKind>,
    also: Vec<HeuristicKind>,
    tree: Option<bool>,
    tree_method: Option<TreeMethod>,
    search: Option<String>,
    weight: Option<f64>,
    max_nodes: Option<usize>,
    memory_mib: Option<usize>,
    refine: Option<usize>,
    climb: Option<usize>,
    thorough: Option<bool>,
    region: Option<RegionPolicy>,
}

/// Reads the planner keywords of `kwargs`, leaving out `except` (the caller's own keywords).
pub fn planner_options(
    kwargs: Option<&Bound<'_, PyDict>>,
    except: &[&str],
) -> PyResult<PlannerOptions> {
    let mut g = Given::default();
    if let Some(kwargs) = kwargs {
        for (key, value) in kwargs.iter() {
            let key: String = key.extract()?;
            if except.contains(&key.as_str()) || value.is_none() {
                continue;
            }
            read_keyword(&mut g, &key, &value)?;
        }
    }
    combine(g)
}

fn read_keyword(g: &mut Given, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
    match key {
        "robots" => g.robots = Some(robots(value)?),
        "time_limit" => g.time_limit = Some(seconds(key, value)?),
        "rules" => g.rules = Some(rules_arg(&text(key, value)?)?),
        "objective" => {
            let name = text(key, value)?;
            g.objective = Some(name.parse::<Objective>().map_err(|_| {
                PyValueError::new_err(format!("objective {name:?} is not \"makespan\" or \"soc\""))
            })?);
        }
        "heuristic" => g.heuristic = Some(heuristic(&text(key, value)?)?),
        "also_heuristics" => {
            if value.extract::<String>().is_ok() {
                return Err(PyTypeError::new_err(
                    "also_heuristics must be a list of heuristic names",
                ));
            }
            let names: Vec<String> = value.extract().map_err(|_| {
                PyTypeError::new_err("also_heuristics must be a list of heuristic names")
            })?;
            g.also = names
                .iter()
                .map(|n| heuristic(n))
                .collect::<PyResult<_>>()?;
        }
        "high_level" => {
            g.tree = Some(match text(key, value)?.as_str() {
                "astar" => false,
                "tree" => true,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "high_level {other:?} is not \"astar\" or \"tree\""
                    )));
                }
            });
        }
        "tree_method" => {
            let name = text(key, value)?;
            g.tree_method = Some(
                name.parse::<TreeMethod>()
                    .map_err(|e| PyValueError::new_err(format!("tree_method: {e}")))?,
            );
        }
        "search" => {
            let mode = text(key, value)?;
            if !["portfolio", "astar", "greedy"].contains(&mode.as_str()) {
                return Err(PyValueError::new_err(format!(
                    "search {mode:?} is not \"portfolio\", \"astar\" or \"greedy\""
                )));
            }
            g.search = Some(mode);
        }
        "weight" => {
            let w: f64 = value
                .extract()
                .map_err(|_| PyTypeError::new_err("weight must be a number"))?;
            if !(w.is_finite() && w >= 1.0) {
                return Err(PyValueError::new_err(format!(
                    "weight={w} is not a weight >= 1"
                )));
            }
            g.weight = Some(w);
        }
        "max_nodes" => g.max_nodes = Some(count(key, value)?),
        "memory_limit_mib" => {
            let mib = count(key, value)?;
            if mib == 0 {
                return Err(PyValueError::new_err(
                    "memory_limit_mib: the memory budget must be at least 1 MiB",
                ));
            }
            g.memory_mib = Some(mib);
        }
        "refine" => g.refine = Some(count(key, value)?),
        "climb" => g.climb = Some(count(key, value)?),
        "thorough" => g.thorough = Some(flag(key, value)?),
        "region" => {
            let name = text(key, value)?;
            g.region = Some(name.parse::<RegionPolicy>().map_err(|_| {
                PyValueError::new_err(format!("region {name:?} is not \"auto\" or \"world\""))
            })?);
        }
        other => {
            return Err(PyTypeError::new_err(format!(
                "unexpected keyword argument {other:?} (the planner options are: {})",
                SOLVE_KEYWORDS.join(", ")
            )));
        }
    }
    Ok(())
}

/// The options of `macc solve` with the same keywords: the CLI's defaults, mapping and checks.
fn combine(g: Given) -> PyResult<PlannerOptions> {
    let defaults = SolveOptions::default();
    let rules = g.rules.unwrap_or(Profile::Cuboid);
    let tree = g.tree.unwrap_or(false);
    if !g.also.is_empty() && (rules == Profile::Macc2020 || tree) {
        return Err(PyValueError::new_err(
            "also_heuristics needs the A* high level under rules=\"cuboid\"",
        ));
    }
    if rules == Profile::Macc2020 && (g.refine.unwrap_or(0) > 0 || g.thorough == Some(true)) {
        return Err(PyValueError::new_err(
            "refine and thorough are for the cuboid low level, not rules=\"macc2020\"",
        ));
    }
    if rules == Profile::Cuboid && g.objective.is_some_and(|o| o != Objective::default()) {
        return Err(PyValueError::new_err(
            "objective=\"soc\" is for rules=\"macc2020\" (RULES.md's rules rank by makespan, then sum of costs)",
        ));
    }
    if rules == Profile::Macc2020 && tree {
        return Err(PyValueError::new_err(
            "high_level=\"tree\" is not available with rules=\"macc2020\" (the cube planner has its own high level)",
        ));
    }
    if g.search.as_deref() == Some("greedy") && g.weight.is_some() {
        return Err(PyValueError::new_err(
            "search=\"greedy\" and weight exclude each other",
        ));
    }
    let high_level = if tree {
        HighLevel::Tree(g.tree_method.unwrap_or(TreeMethod::Rmst))
    } else {
        let mode = match (g.search.as_deref(), g.weight) {
            (Some("greedy"), _) => Some(SearchMode::Greedy),
            (_, Some(w)) if w > 1.0 => Some(SearchMode::Weighted(w)),
            (_, Some(_)) | (Some("astar"), None) => Some(SearchMode::AStar),
            _ => None,
        };
        let max_nodes = match (g.max_nodes, &defaults.high_level) {
            (Some(n), _) => n,
            (None, HighLevel::AStar { max_nodes, .. }) => *max_nodes,
            (None, HighLevel::Tree(_)) => usize::MAX,
        };
        HighLevel::AStar {
            heuristic: g.heuristic.unwrap_or(HeuristicKind::Staircase),
            mode,
            max_nodes,
        }
    };
    let solve = SolveOptions {
        robots: g.robots.unwrap_or(Robots::Auto),
        time_limit: g.time_limit.unwrap_or(defaults.time_limit),
        memory_limit_bytes: g
            .memory_mib
            .map_or(defaults.memory_limit_bytes, |m| m.saturating_mul(1 << 20)),
        high_level,
        rules,
        also_heuristics: g.also,
        low_level_effort: if g.thorough.unwrap_or(false) {
            LowLevelEffort::Thorough
        } else {
            LowLevelEffort::Standard
        },
        refine: g.refine.unwrap_or(0),
        climb: g.climb.unwrap_or(defaults.climb),
        objective: g.objective.unwrap_or(defaults.objective),
        region: g.region.unwrap_or(defaults.region),
    };
    Ok(PlannerOptions {
        solve,
        robots_given: g.robots.is_some(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_keywords_are_the_command_lines_defaults() {
        let p = combine(Given::default()).expect("the defaults combine");
        assert_eq!(p.solve, SolveOptions::default());
        assert!(!p.robots_given);
    }

    #[test]
    fn keywords_map_as_the_command_line_flags() {
        let p = combine(Given {
            weight: Some(2.0),
            robots: Some(Robots::ONE),
            memory_mib: Some(3),
            ..Given::default()
        })
        .expect("these combine");
        assert!(matches!(
            p.solve.high_level,
            HighLevel::AStar {
                mode: Some(SearchMode::Weighted(w)),
                ..
            } if w == 2.0
        ));
        assert_eq!(p.solve.memory_limit_bytes, 3 << 20);
        assert!(p.robots_given);
        // The file's fleet does not override a given one.
        assert_eq!(p.for_fleet(Some(4)).robots, Robots::ONE);
        let auto = combine(Given::default()).expect("the defaults combine");
        assert_eq!(
            auto.for_fleet(Some(4)).robots,
            Robots::Limited(NonZeroUsize::new(4).expect("4 is not 0"))
        );
    }

    #[test]
    fn options_the_command_line_refuses_are_refused() {
        let cube_refine = Given {
            rules: Some(Profile::Macc2020),
            refine: Some(2),
            ..Given::default()
        };
        assert!(combine(cube_refine).is_err());
        let tree_also = Given {
            tree: Some(true),
            also: vec![HeuristicKind::Paper],
            ..Given::default()
        };
        assert!(combine(tree_also).is_err());
        let cuboid_soc = Given {
            objective: Some(Objective::SumOfCosts),
            ..Given::default()
        };
        assert!(combine(cuboid_soc).is_err());
        let cube_soc = Given {
            rules: Some(Profile::Macc2020),
            objective: Some(Objective::SumOfCosts),
            ..Given::default()
        };
        assert_eq!(
            combine(cube_soc)
                .expect("the cube rules take soc")
                .solve
                .objective,
            Objective::SumOfCosts
        );
    }
}
