//! The report of one structure: the JSON object of RULES.md §7.

use macc_highlevel::MoveKind;
use macc_world::{Plan, Scenario};
use serde::{Deserialize, Serialize};

/// How a structure ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A plan was found and the independent validator accepted it.
    Solved,
    /// A stage proved that it cannot succeed (e.g. the high level exhausted its state space).
    Infeasible,
    /// The time (or node) budget ran out.
    Timeout,
    /// The high level's memory budget ran out.
    OutOfMemory,
    /// Anything else: bad input, a stage that failed, a plan the validator rejected.
    Error,
}

impl Status {
    /// Every status, in report order.
    pub const ALL: [Status; 5] = [
        Status::Solved,
        Status::Infeasible,
        Status::Timeout,
        Status::OutOfMemory,
        Status::Error,
    ];

    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Status::Solved => "solved",
            Status::Infeasible => "infeasible",
            Status::Timeout => "timeout",
            Status::OutOfMemory => "out_of_memory",
            Status::Error => "error",
        }
    }
}

/// A stage of the pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Reading the structure (only in batch reports; `macc solve` exits 2 instead).
    Load,
    /// The abstract ADD/REMOVE sequence.
    HighLevel,
    /// The action dependency graph.
    Interface,
    /// Robots, paths and timing (or the one-robot planner), and the validation of their plan.
    LowLevel,
}

impl Stage {
    /// Every stage, in pipeline order.
    pub const ALL: [Stage; 4] = [
        Stage::Load,
        Stage::HighLevel,
        Stage::Interface,
        Stage::LowLevel,
    ];

    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Load => "load",
            Stage::HighLevel => "high_level",
            Stage::Interface => "interface",
            Stage::LowLevel => "low_level",
        }
    }
}

/// Seconds spent per stage; `None` for a stage that did not run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimes {
    /// The high level's search.
    pub high_level: Option<f64>,
    /// The interface (the action dependency graph and its climb).
    pub interface: Option<f64>,
    /// The allocation and the low level.
    pub low_level: Option<f64>,
    /// The independent validation of the emitted plan.
    pub validation: Option<f64>,
    /// Everything, loading excluded.
    pub total: f64,
}

/// One run of the pipeline with one A* heuristic, when several were asked for
/// ([`crate::SolveOptions::also_heuristics`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// The heuristic's name (`staircase`, `paper`, `zero`).
    pub heuristic: String,
    /// Solved, or which limit or failure ended the run.
    pub status: Status,
    /// The stage that failed, and why (`None` when solved).
    pub stage: Option<Stage>,
    /// Why it failed, one line (`None` when solved).
    pub reason: Option<String>,
    /// ADD + REMOVE actions of its high-level sequence.
    pub abstract_actions: Option<usize>,
    /// The validator's makespan of its plan.
    pub makespan: Option<usize>,
    /// The validator's sum of costs of its plan.
    pub sum_of_costs: Option<u64>,
    /// This candidate's stages.
    pub time_s: StageTimes,
    /// Whether this is the reported plan.
    pub chosen: bool,
}

/// What the refinement of the sequence did ([`crate::SolveOptions::refine`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Refinement {
    /// Moved sequences run through the interface and the full low level.
    pub evaluated: usize,
    /// Moved sequences whose quick low-level plan (no post-optimisation) did not rank below
    /// the current sequence's in the climb's order, so the full low level did not run.
    /// Read as 0 from a JSON line without the field (so `--resume` reads every line).
    #[serde(default)]
    pub screened_out: usize,
    /// Moved sequences that were not executable (the interface said so) ...
    pub not_executable: usize,
    /// ... and those whose graph had an order of the actions planned already (the interface
    /// reorders), so the low level did not run again.
    pub same_order: usize,
    /// The first plan's makespan and sum of costs, before any move.
    pub makespan_before: usize,
    /// The first plan's sum of costs, before any move.
    pub sum_of_costs_before: u64,
    /// The moves from the first sequence to the reported one, in order (`relocate`,
    /// `translate`, `shift`). Each gave a validated plan that ranked lower in its climb's
    /// order; the last gave the reported plan, the best in (makespan, sum of costs) of all.
    pub kept: Vec<MoveKind>,
    /// Hill climbs run: the first compares plans by makespan first, the next by sum of costs
    /// first (from the best plan so far), and so on while a climb finds a better plan.
    /// Read as 1 (a single climb) from a JSON line without the field.
    #[serde(default = "one_climb")]
    pub climbs: usize,
    /// Why the refinement stopped.
    pub stopped: RefinementStop,
    /// Seconds spent, in the interface and the low level of the moved sequences and their
    /// validation; part of the report's stage times.
    pub seconds: f64,
}

fn one_climb() -> usize {
    1
}

/// Why the refinement stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RefinementStop {
    /// Its low-level runs were all used.
    Budget,
    /// No move of the last sequence gave a better plan.
    LocalOptimum,
    /// A twentieth of the time budget was left.
    Time,
}

impl RefinementStop {
    /// The JSON name, with spaces.
    pub fn words(self) -> &'static str {
        match self {
            RefinementStop::Budget => "budget",
            RefinementStop::LocalOptimum => "local optimum",
            RefinementStop::Time => "time",
        }
    }
}

/// The outcome of one structure, serialised as the object of RULES.md §7 (field order as there).
///
/// Fields a failed stage could not fill are `None` (JSON `null`). The plan is kept for
/// `--plan-out` and the viewer but not serialised.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolveReport {
    /// The file name without its extension.
    pub scenario: String,
    /// Solved, or which limit or failure ended the run.
    pub status: Status,
    /// The stage that failed (`None` when solved).
    pub stage: Option<Stage>,
    /// Why it failed, one line (`None` when solved).
    pub reason: Option<String>,
    /// The world size `[X, Y, Z]`.
    pub world: Option<[i32; 3]>,
    /// Blocks of the goal structure.
    pub goal_blocks: Option<usize>,
    /// Robots that entered the world (the validator's count).
    pub robots_used: Option<usize>,
    /// ADD + REMOVE actions of the high-level sequence.
    pub abstract_actions: Option<usize>,
    /// Scaffold ADDs of the high-level sequence.
    pub scaffold_blocks: Option<usize>,
    /// The validator's sum of costs.
    pub sum_of_costs: Option<u64>,
    /// The validator's makespan.
    pub makespan: Option<usize>,
    /// See [`crate::soc_lower_bound`] (under `macc2020`: `macc_cube::CubeProblem::soc_lower_bound`).
    pub soc_lower_bound: Option<u64>,
    /// Under `macc2020`: a lower bound of the makespan
    /// (`macc_cube::CubeProblem::makespan_lower_bound`); not computed under RULES.md's rules.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub makespan_lower_bound: Option<u64>,
    /// The validator's verdict on the emitted plan (`None` when no plan was emitted).
    pub valid: Option<bool>,
    /// Seconds per stage.
    pub time_s: StageTimes,
    /// Rounds (source layers) of the ADG.
    pub rounds: Option<usize>,
    /// Actions in the largest round.
    pub largest_round: Option<usize>,
    /// Actions on the longest path of the ADG.
    pub critical_path: Option<usize>,
    /// The fleet asked for: `"1"`, `"N"` or `"auto"`.
    pub robots: String,
    /// Which high level ran (`astar`, `tree`, or `cube` under `macc2020`).
    pub high_level: String,
    /// The rules profile (`cuboid`, `macc2020`); `sum_of_costs` and `soc_lower_bound` are in
    /// its convention.
    #[serde(default = "default_rules")]
    pub rules: String,
    /// Under `macc2020`: the objective the cube planner ran with (`makespan`: makespan, then
    /// sum of costs; `soc`: sum of costs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<String>,
    /// Under `macc2020` with the makespan objective: the sequence and low-level order of the
    /// chosen plan, and how many candidates competed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cube_plan: Option<String>,
    /// High-level states expanded (A* only).
    pub high_level_expanded: Option<usize>,
    /// Low-level (sub-)rounds of the returned plan solved by CBS (optimal or bounded) ...
    pub rounds_cbs: Option<usize>,
    /// ... by prioritized planning ...
    pub rounds_prioritized: Option<usize>,
    /// ... and sequentially (multi-robot low level only; a task-by-task plan has one
    /// prioritized (sub-)round per task).
    pub rounds_sequential: Option<usize>,
    /// Multi-robot low level: which of its first plans the returned plan was made from, and
    /// how each of that plan's (sub-)rounds was solved (optimal CBS, bounded CBS with its
    /// factor, prioritized, sequential).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low_level_rounds: Option<macc_lowlevel::RoundMethods>,
    /// When the tree high level had to enlarge the world for its ramps: the input's world (the
    /// plan and `world` are in the enlarged one) ...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world_enlarged_from: Option<[i32; 3]>,
    /// ... and where the input's `(x, y)` lies in it: `(x + dx, y + dy)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_shift: Option<[i32; 2]>,
    /// A remark for the human output (an enlarged world).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// With more than one A* heuristic ([`crate::SolveOptions::also_heuristics`]): the one
    /// whose plan is reported ...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heuristic: Option<String>,
    /// ... and every candidate's outcome, in the order they ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub candidates: Option<Vec<Candidate>>,
    /// With a fleet and `--climb N > 0` (the default): what the interface's climb did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub climb: Option<macc_adg::ClimbStats>,
    /// With `--refine N`: what the refinement of the sequence did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refinement: Option<Refinement>,
    /// In `macc batch --out` lines: the build, options, threads, machine and start of the run
    /// that wrote the line.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<crate::batch::Provenance>,
    /// When the structure was planned in a region of a large world: the region, the shift of
    /// its plan and the expansion's time, or why the whole world was planned instead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<crate::region::RegionReport>,
    #[serde(skip)]
    /// The validated plan (for `--plan-out` and the viewer; not serialised).
    pub plan: Option<Plan>,
    /// The scenario the plan is for when it is not the input (an enlarged world).
    #[serde(skip)]
    pub solved_scenario: Option<Scenario>,
}

impl SolveReport {
    /// An empty report for a scenario: status `error` until a stage says otherwise.
    pub(crate) fn new(scenario: &str, robots: String, high_level: String) -> Self {
        SolveReport {
            scenario: scenario.to_string(),
            status: Status::Error,
            stage: None,
            reason: None,
            world: None,
            goal_blocks: None,
            robots_used: None,
            abstract_actions: None,
            scaffold_blocks: None,
            sum_of_costs: None,
            makespan: None,
            soc_lower_bound: None,
            makespan_lower_bound: None,
            valid: None,
            time_s: StageTimes::default(),
            rounds: None,
            largest_round: None,
            critical_path: None,
            robots,
            high_level,
            rules: default_rules(),
            objective: None,
            cube_plan: None,
            high_level_expanded: None,
            rounds_cbs: None,
            rounds_prioritized: None,
            rounds_sequential: None,
            low_level_rounds: None,
            world_enlarged_from: None,
            goal_shift: None,
            note: None,
            heuristic: None,
            candidates: None,
            climb: None,
            refinement: None,
            provenance: None,
            region: None,
            plan: None,
            solved_scenario: None,
        }
    }

    /// The report of a structure that could not be read.
    pub fn load_error(scenario: &str, robots: String, high_level: String, reason: String) -> Self {
        let mut r = SolveReport::new(scenario, robots, high_level);
        r.stage = Some(Stage::Load);
        r.reason = Some(one_line(&reason));
        r
    }

    /// The report as one JSON line (no trailing newline).
    pub fn to_json_line(&self) -> String {
        serde_json::to_string(self).expect("reports always serialise")
    }

    /// Whether the structure was solved.
    pub fn is_solved(&self) -> bool {
        self.status == Status::Solved
    }
}

fn default_rules() -> String {
    "cuboid".to_string()
}

/// Collapses whitespace runs (line breaks included) into single spaces.
pub(crate) fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}
