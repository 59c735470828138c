//! Input helpers shared by the subcommands: the `--world` option and scenario/plan loading.

use crate::error::CliError;
use clap::Args;
use macc_cube::Objective;
use macc_driver::{HighLevel, LowLevelEffort, Robots, SolveOptions};
use macc_highlevel::{HeuristicKind, SearchMode, SearchOptions};
use macc_tree::TreeMethod;
use macc_world::plan::Plan;
use macc_world::{Dims, Profile, Scenario};
use std::num::NonZeroUsize;
use std::path::Path;
use std::time::Duration;

/// The `--world XxYxZ` option, for every subcommand that reads a scenario. `.npy` structures
/// need it; for `.ron` files it must match the file; for heightmaps it overrides the default.
#[derive(Args, Debug, Clone, Copy)]
pub struct WorldArg {
    /// World size XxYxZ (required for .npy structures, e.g. 10x10x5).
    #[arg(long, value_name = "XxYxZ", value_parser = parse_world)]
    pub world: Option<Dims>,
}

/// clap value parser: a bad size is a usage error (exit 2) with the reason from [`Dims::parse`].
fn parse_world(text: &str) -> Result<Dims, String> {
    Dims::parse(text).map_err(|e| e.to_string())
}

/// Loads a scenario by extension; every failure is bad input and names the file.
pub fn scenario(path: &Path, world: WorldArg) -> Result<Scenario, CliError> {
    Ok(Scenario::load(path, world.world)?)
}

/// Loads a plan file (`.json` or `.ron`); every failure is bad input and names the file.
pub fn plan(path: &Path) -> Result<Plan, CliError> {
    Ok(Plan::load(path)?)
}

/// The planner options shared by `solve`, `batch` and `adg`.
#[derive(Args, Debug, Clone)]
pub struct PlannerArgs {
    /// Fleet: a number of robots, or `auto` (one robot per task if useful). 1 runs the one-robot
    /// planner. Default: the scenario's own fleet (the `robots` field of a .ron file), else auto.
    #[arg(long, value_name = "N|auto")]
    pub robots: Option<Robots>,
    /// Total time budget in seconds: the high level gets nine tenths of it, the low level what
    /// remains but a twentieth, kept for the final validation.
    #[arg(long, value_name = "S", default_value_t = 60.0, value_parser = parse_seconds)]
    pub time_limit: f64,
    /// Memory budget of the high level, in MiB.
    #[arg(long, value_name = "MiB", default_value_t = 2048, value_parser = parse_mib)]
    pub memory_limit: usize,
    /// Which high level makes the abstract ADD/REMOVE sequence.
    #[arg(long, value_enum, default_value_t = HighLevelArg::Astar)]
    pub high_level: HighLevelArg,
    /// A* heuristic.
    #[arg(long, value_enum, default_value_t = HeuristicArg(SearchOptions::default().heuristic))]
    pub heuristic: HeuristicArg,
    /// Also plan with this A* heuristic (repeatable): its sequence goes through the whole
    /// pipeline too, and the better validated plan (makespan, then sum of costs) is reported.
    /// Takes about as long again per heuristic.
    #[arg(long, value_enum, value_name = "HEURISTIC")]
    pub also_heuristic: Vec<HeuristicArg>,
    /// After the first plan, run up to N sequences of the same length through the interface and
    /// the low level (a scaffold up to two cells over, the staircase one, an action a few places
    /// earlier or later), in hill climbs that take turns: one keeps each move whose validated
    /// plan has a lower (makespan, sum of costs), the next one a lower (sum of costs, makespan),
    /// from the best plan so far, and so on while a climb finds a better plan. The best
    /// validated plan in (makespan, sum of costs) is reported.
    /// Each is screened first by the low level's quick plan (no post-optimisation) and planned in
    /// full only if that beats the current sequence's. N is the most full low-level runs it may
    /// add; moved sequences that are not executable, or that the interface reorders into an
    /// order planned already, cost no run. 0 is off.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub refine: usize,
    /// With a fleet, the interface climbs from the high level's sequence to one of the same
    /// length whose action dependency graph has fewer rounds (or as many and a lower estimated
    /// makespan, or a lower sum of trip costs), over the same moves as --refine, judged by the
    /// graph alone; N is the most candidate graphs it builds. 0 is off.
    #[arg(long, value_name = "N", default_value_t = macc_adg::CLIMB_BUILDS)]
    pub climb: usize,
    /// `auto`: a structure small in a large world (at least 4 times the cells of its bounding
    /// box widened by 2 and cut 4 levels above its top) is planned in that region and its plan
    /// walked in from and out to the world's boundary, then validated in the whole world;
    /// `world`: every stage works on the whole world.
    #[arg(long, value_name = "auto|world", default_value_t = macc_driver::region::RegionPolicy::Auto)]
    pub region: macc_driver::region::RegionPolicy,
    /// The low level's post-optimisation at its most thorough (trip boosts on every plan, up to
    /// five rounds, three plans): better plans for about 1.7 times the low level's time.
    #[arg(long)]
    pub thorough: bool,
    /// Under --rules macc2020, what the cube planner minimises first: `makespan` (then the sum
    /// of costs, RULES.md's order) or `soc` (the sum of costs, the 2023 planner's measure).
    #[arg(long, value_name = "OBJECTIVE", default_value = "makespan", value_parser = parse_objective)]
    pub objective: Objective,
    /// One plain A* pass over every scaffold cell instead of the default portfolio of passes.
    #[arg(long)]
    pub single_pass: bool,
    /// One weighted A* pass: f = g + W·h (W = 1 is plain A*), instead of the portfolio.
    #[arg(long, value_name = "W", value_parser = parse_weight)]
    pub weight: Option<f64>,
    /// One greedy best-first pass (f = h) instead of the portfolio.
    #[arg(long, conflicts_with = "weight")]
    pub greedy: bool,
    /// Most states the A* may generate.
    #[arg(long, value_name = "N")]
    pub max_nodes: Option<usize>,
    /// Tree method for `--high-level tree`.
    #[arg(long, value_name = "METHOD", default_value = "rmst")]
    pub tree_method: TreeMethod,
    #[command(flatten)]
    pub rules: RulesArg,
}

/// `--rules cuboid|macc2020` (RULES.md §7).
#[derive(Args, Debug, Clone, Copy)]
pub struct RulesArg {
    /// Rules profile: RULES.md's (`cuboid`), or the cube-only rules of the earlier MACC work
    /// (`macc2020`: four-neighbour moves, waits in the world, outer ring free; the sum of costs
    /// counts grid steps, entering is free).
    #[arg(long, value_name = "PROFILE", default_value = "cuboid", value_parser = parse_profile)]
    pub rules: Profile,
}

fn parse_objective(text: &str) -> Result<Objective, String> {
    text.parse::<Objective>().map_err(|e| e.to_string())
}

fn parse_profile(text: &str) -> Result<Profile, String> {
    text.parse::<Profile>().map_err(|e| e.to_string())
}

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum HighLevelArg {
    /// A* over ADD/REMOVE actions (macc-highlevel).
    Astar,
    /// The tree-based planner (macc-tree), for heightmap goals.
    Tree,
}

/// A heuristic of the A* high level on the command line: the values are the library's
/// [`HeuristicKind::ALL`], by [`HeuristicKind::name`], so every heuristic it has is selectable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HeuristicArg(pub HeuristicKind);

/// Every [`HeuristicArg`], in [`HeuristicKind::ALL`]'s order.
static HEURISTICS: [HeuristicArg; HeuristicKind::ALL.len()] = {
    let mut out = [HeuristicArg(HeuristicKind::ALL[0]); HeuristicKind::ALL.len()];
    let mut i = 0;
    while i < out.len() {
        out[i] = HeuristicArg(HeuristicKind::ALL[i]);
        i += 1;
    }
    out
};

impl clap::ValueEnum for HeuristicArg {
    fn value_variants<'a>() -> &'a [Self] {
        &HEURISTICS
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.0.name()).help(self.0.description()))
    }
}

impl std::fmt::Display for HeuristicArg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0.name())
    }
}

impl HeuristicArg {
    fn kind(self) -> HeuristicKind {
        self.0
    }
}

fn parse_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if (0.0..1e9).contains(&s) => Ok(s),
        _ => Err(format!("`{text}` is not a number of seconds")),
    }
}

/// A budget of 0 MiB cannot be meant (a search stops at its first memory check, and a small
/// one ends before it checks at all): it is a usage error.
fn parse_mib(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(0) => Err("the memory budget must be at least 1 MiB".to_string()),
        Ok(m) => Ok(m),
        Err(_) => Err(format!("`{text}` is not a number of MiB")),
    }
}

fn parse_weight(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(w) if w.is_finite() && w >= 1.0 => Ok(w),
        _ => Err(format!("`{text}` is not a weight >= 1")),
    }
}

impl PlannerArgs {
    /// Usage errors between options: the cube planner of `--rules macc2020` has its own high
    /// level, so `--high-level tree` cannot go with it.
    pub fn check(&self) -> Result<(), CliError> {
        if !self.also_heuristic.is_empty()
            && (self.rules.rules == Profile::Macc2020 || self.high_level == HighLevelArg::Tree)
        {
            return Err(CliError::BadInput(anyhow::anyhow!(
                "--also-heuristic needs the A* high level under --rules cuboid"
            )));
        }
        if self.rules.rules == Profile::Macc2020 && (self.refine > 0 || self.thorough) {
            return Err(CliError::BadInput(anyhow::anyhow!(
                "--refine and --thorough are for the cuboid low level, not --rules macc2020"
            )));
        }
        if self.rules.rules == Profile::Cuboid && self.objective != Objective::default() {
            return Err(CliError::BadInput(anyhow::anyhow!(
                "--objective {} is for --rules macc2020 (RULES.md's rules rank by makespan, then sum of costs)",
                self.objective
            )));
        }
        if self.rules.rules == Profile::Macc2020 && self.high_level == HighLevelArg::Tree {
            return Err(CliError::BadInput(anyhow::anyhow!(
                "--high-level tree is not available with --rules macc2020 (the cube planner has its own high level)"
            )));
        }
        Ok(())
    }

    /// The fleet: `--robots` when given, else the scenario's default fleet (RULES.md §5), else
    /// auto.
    pub fn fleet(&self, scenario_fleet: Option<u32>) -> Robots {
        let from_file = scenario_fleet
            .and_then(|n| usize::try_from(n).ok())
            .and_then(NonZeroUsize::new)
            .map(Robots::Limited);
        self.robots.or(from_file).unwrap_or(Robots::Auto)
    }

    /// The planner options for one scenario, with its fleet (see [`PlannerArgs::fleet`]).
    pub fn options_for(&self, scenario: &Scenario) -> SolveOptions {
        SolveOptions {
            robots: self.fleet(scenario.robots),
            ..self.options()
        }
    }

    /// The planner options, with the fleet of `--robots` (auto when it is not given).
    pub fn options(&self) -> SolveOptions {
        let defaults = SolveOptions::default();
        let high_level = match self.high_level {
            HighLevelArg::Tree => HighLevel::Tree(self.tree_method),
            HighLevelArg::Astar => {
                let heuristic = self.heuristic.kind();
                let mode = match (self.greedy, self.weight, self.single_pass) {
                    (true, _, _) => Some(SearchMode::Greedy),
                    (false, Some(w), _) if w > 1.0 => Some(SearchMode::Weighted(w)),
                    (false, Some(_), _) | (false, None, true) => Some(SearchMode::AStar),
                    (false, None, false) => None,
                };
                let max_nodes = match (self.max_nodes, &defaults.high_level) {
                    (Some(n), _) => n,
                    (None, HighLevel::AStar { max_nodes, .. }) => *max_nodes,
                    (None, HighLevel::Tree(_)) => usize::MAX,
                };
                HighLevel::AStar {
                    heuristic,
                    mode,
                    max_nodes,
                }
            }
        };
        SolveOptions {
            robots: self.fleet(None),
            time_limit: Duration::from_secs_f64(self.time_limit),
            memory_limit_bytes: self.memory_limit.saturating_mul(1 << 20),
            high_level,
            rules: self.rules.rules,
            also_heuristics: self.also_heuristic.iter().map(|h| h.kind()).collect(),
            low_level_effort: if self.thorough {
                LowLevelEffort::Thorough
            } else {
                LowLevelEffort::Standard
            },
            refine: self.refine,
            climb: self.climb,
            objective: self.objective,
            region: self.region,
        }
    }
}

/// Bad input unless the scenario's goal is allowed by the rules profile (under `macc2020`:
/// cubes only, none in the outer ring).
pub fn check_profile(path: &Path, scenario: &Scenario, rules: Profile) -> Result<(), CliError> {
    rules
        .check_structure(scenario.dims, &scenario.goal)
        .map_err(|(i, rule)| {
            CliError::BadInput(anyhow::anyhow!(
                "{}: goal block {i} {} is not allowed under --rules {rules}: {rule}",
                path.display(),
                scenario.goal[i]
            ))
        })
}

/// Bad input unless the goal suits the chosen high level: the tree planner takes only heightmap
/// goals (stacked cubes, no gaps). The driver would find out too, but report it as a failed plan
/// (exit 1); it is a property of the input, known before planning.
pub fn check_high_level(
    path: &Path,
    scenario: &Scenario,
    planner: &PlannerArgs,
) -> Result<(), CliError> {
    if planner.high_level == HighLevelArg::Tree {
        macc_driver::tree::heightmap_of(scenario).map_err(|reason| {
            CliError::BadInput(anyhow::anyhow!("{}: {reason}", path.display()))
        })?;
    }
    Ok(())
}

/// Loads a scenario for planning: named after its file (RULES.md §7 `scenario`).
pub fn named_scenario(path: &Path, world: WorldArg) -> Result<Scenario, CliError> {
    let mut s = scenario(path, world)?;
    s.name = macc_driver::batch::scenario_name(path);
    Ok(s)
}
