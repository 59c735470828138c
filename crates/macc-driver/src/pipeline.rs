//! [`solve`]: high level → ADG → low level (or the one-robot planner) → independent validation.

use crate::bound::soc_lower_bound;
use crate::budget::{high_level_time, large_goal_improvement_time, low_level_time};
pub use crate::fleet::Robots;
use crate::lowlevel::{self, Effort, LowLevelResult};
use crate::refine::Planned;
use crate::region::RegionPolicy;
use crate::report::{Candidate, SolveReport, Stage, StageTimes, Status, one_line};
use macc_highlevel::{Budget, HeuristicKind, Limit, Outcome, SearchMode, SearchOptions, Strategy};
use macc_tree::TreeMethod;
use macc_world::{Block, BlockAction, Plan, Profile, Scenario, World, validate_in};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};
use tracing::{Span, info_span};

/// How hard the low level post-optimises its plans (`--thorough`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LowLevelEffort {
    /// [`macc_lowlevel::PostOptimisation::default`].
    #[default]
    Standard,
    /// [`macc_lowlevel::PostOptimisation::thorough`]: better plans, about 1.7 times the low
    /// level's time.
    Thorough,
}

/// Which high level produces the abstract ADD/REMOVE sequence.
#[derive(Clone, Debug, PartialEq)]
pub enum HighLevel {
    /// The A* of `macc-highlevel`.
    AStar {
        /// The estimate that guides the search.
        heuristic: HeuristicKind,
        /// `None`: the search's default portfolio of passes; `Some(mode)`: one pass in that mode
        /// over every scaffold cell.
        mode: Option<SearchMode>,
        /// Most states generated.
        max_nodes: usize,
    },
    /// The tree-based planner of `macc-tree`, for heightmap goals (all blocks of length 1).
    Tree(TreeMethod),
}

impl HighLevel {
    /// The name reported in the JSON (`astar`, `tree`).
    pub fn name(&self) -> &'static str {
        match self {
            HighLevel::AStar { .. } => "astar",
            HighLevel::Tree(_) => "tree",
        }
    }
}

impl Default for HighLevel {
    fn default() -> Self {
        let defaults = SearchOptions::default();
        HighLevel::AStar {
            heuristic: defaults.heuristic,
            mode: None,
            max_nodes: defaults.budget.max_nodes,
        }
    }
}

/// The options of one [`solve`].
#[derive(Clone, Debug, PartialEq)]
pub struct SolveOptions {
    /// The fleet: `auto` (as many robots as the allocation can use) or at most `n`.
    pub robots: Robots,
    /// The total time budget: the high level gets nine tenths of it at most, and a large goal's
    /// high level a quarter for improving its first sequence; the low level what remains but a
    /// twentieth, the validation the rest (see [`crate::budget`]).
    pub time_limit: Duration,
    /// The high level's memory budget.
    pub memory_limit_bytes: usize,
    /// Which high level plans the abstract sequence.
    pub high_level: HighLevel,
    /// The rules: RULES.md's, or `macc2020` (the cube planner of `macc-cube` then runs, and
    /// `high_level` is not used).
    pub rules: Profile,
    /// More A* heuristics to plan with after `high_level` (RULES.md's rules, A* only): each
    /// one's sequence goes through the interface, the low level and the validator too, and the
    /// best validated plan — lowest (makespan, sum of costs), the earlier candidate on ties —
    /// is reported ([`Candidate`]). Each candidate gets the time the ones before it left; a
    /// heuristic that ran already is not run again.
    /// Why: the high level minimises the number of actions, and sequences of about the same
    /// length can give plans of quite different makespan and sum of costs.
    pub also_heuristics: Vec<HeuristicKind>,
    /// How hard the low level post-optimises its plans.
    pub low_level_effort: LowLevelEffort,
    /// After the first plan, up to this many sequences of the same length (a scaffold or the
    /// staircase moved, an action moved a few places; [`macc_highlevel::sequence_moves`]) go
    /// through the interface and the low level too, in hill climbs that keep a move when its
    /// validated plan has a lower (makespan, sum of costs), or in every second climb a lower
    /// (sum of costs, makespan); the best in (makespan, sum of costs) is reported
    /// ([`crate::Refinement`]); this many
    /// full low-level runs at most (a moved sequence that is not executable, or whose graph has
    /// an order planned already, costs only its graph; one whose quick plan, without
    /// post-optimisation, does not beat the current sequence's costs only that). 0: off.
    pub refine: usize,
    /// With a fleet, the interface climbs from the high level's sequence to one of the same
    /// length whose graph promises more parallelism ([`interface_graph`]), building this many
    /// candidate graphs at most; 0: the high level's sequence, reordered.
    pub climb: usize,
    /// Under `macc2020`: what the cube planner minimises first (RULES.md's makespan, then sum of
    /// costs, by default; or the sum of costs). RULES.md's rules ignore it.
    pub objective: macc_cube::Objective,
    /// Whether a structure small in a large world is planned in a region around it.
    pub region: RegionPolicy,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            robots: Robots::Auto,
            time_limit: Duration::from_secs(60),
            memory_limit_bytes: 2048 << 20,
            high_level: HighLevel::default(),
            rules: Profile::Cuboid,
            also_heuristics: Vec::new(),
            low_level_effort: LowLevelEffort::Standard,
            refine: 0,
            climb: macc_adg::CLIMB_BUILDS,
            objective: macc_cube::Objective::default(),
            region: RegionPolicy::Auto,
        }
    }
}

/// Why a stage stopped the pipeline.
pub(crate) struct Failure {
    pub(crate) status: Status,
    pub(crate) reason: String,
}

impl Failure {
    pub(crate) fn error(reason: impl Into<String>) -> Self {
        Failure {
            status: Status::Error,
            reason: reason.into(),
        }
    }
}

/// Runs the whole pipeline on one scenario. Never panics on a stage's panic: it becomes status
/// `error` at that stage. `solved` only when [`macc_world::validate()`] accepted the plan.
pub fn solve(scenario: &Scenario, options: &SolveOptions) -> SolveReport {
    if let Some(report) = crate::region::solve_in_region(scenario, options) {
        return report;
    }
    let span = info_span!("solve", scenario = %scenario.name, robots = %options.robots);
    let _entered = span.enter();
    let started = Instant::now();
    let high_level = match options.rules {
        Profile::Cuboid => options.high_level.name(),
        Profile::Macc2020 => "cube",
    };
    // What every report of this scenario starts with (the stages fill in the rest).
    let mut blank = SolveReport::new(
        &scenario.name,
        options.robots.to_string(),
        high_level.to_string(),
    );
    blank.rules = options.rules.name().to_string();
    let dims = scenario.dims;
    blank.world = Some([dims.x(), dims.y(), dims.z()]);
    blank.goal_blocks = Some(scenario.goal.len());
    blank.soc_lower_bound = Some(soc_lower_bound(dims, &scenario.goal));
    let mut report = blank.clone();
    let result = match options.rules {
        Profile::Cuboid => run_stages(scenario, options, started, &mut report),
        Profile::Macc2020 => crate::cube::run_stages(scenario, options, started, &mut report),
    };
    let result = match (&options.high_level, options.rules) {
        (
            &HighLevel::AStar {
                heuristic,
                mode,
                max_nodes,
            },
            Profile::Cuboid,
        ) if !options.also_heuristics.is_empty() => {
            let first = Run {
                heuristic,
                mode,
                max_nodes,
            };
            run_candidates(
                scenario,
                options,
                first,
                &blank,
                started,
                &mut report,
                result,
            )
        }
        _ => result,
    };
    if let Err((stage, failure)) = result {
        report.status = failure.status;
        report.stage = Some(stage);
        report.reason = Some(one_line(&failure.reason));
        tracing::info!(stage = stage.name(), status = failure.status.name(), reason = %failure.reason, "not solved");
    } else {
        report.status = Status::Solved;
    }
    report.time_s.total = started.elapsed().as_secs_f64();
    report
}

/// The A* settings of the first candidate; the others differ in the heuristic only.
struct Run {
    heuristic: HeuristicKind,
    mode: Option<SearchMode>,
    max_nodes: usize,
}

/// Runs the pipeline once more per [`SolveOptions::also_heuristics`] and leaves the best solved
/// candidate in `report` (the first one's `result` came in). The stage times become the sums
/// over the candidates, so that they still add up to the total; each candidate's own are in
/// [`SolveReport::candidates`].
/// `blank` is the report before any stage ran.
fn run_candidates(
    scenario: &Scenario,
    options: &SolveOptions,
    first: Run,
    blank: &SolveReport,
    started: Instant,
    report: &mut SolveReport,
    result: Result<(), (Stage, Failure)>,
) -> Result<(), (Stage, Failure)> {
    report.time_s.total = started.elapsed().as_secs_f64();
    let mut best = (report.clone(), result);
    let mut candidates = vec![candidate(first.heuristic, &best.0, &best.1)];
    let mut ran = vec![first.heuristic];
    // Which candidate `best` is (the first one when none is solved: its failure is reported).
    let mut chosen = 0;
    for &heuristic in &options.also_heuristics {
        // A heuristic that ran already would give the same plan again (the search is
        // deterministic).
        if ran.contains(&heuristic) {
            continue;
        }
        ran.push(heuristic);
        let left = options.time_limit.saturating_sub(started.elapsed());
        let one = SolveOptions {
            time_limit: left,
            high_level: HighLevel::AStar {
                heuristic,
                mode: first.mode,
                max_nodes: first.max_nodes,
            },
            also_heuristics: Vec::new(),
            ..options.clone()
        };
        let span = info_span!("candidate", heuristic = heuristic.name());
        let _entered = span.enter();
        let mut next = blank.clone();
        let t0 = Instant::now();
        let outcome = if left.is_zero() {
            Err((
                Stage::HighLevel,
                Failure {
                    status: Status::Timeout,
                    reason: "no time left for this candidate".to_string(),
                },
            ))
        } else {
            run_stages(scenario, &one, t0, &mut next)
        };
        next.time_s.total = t0.elapsed().as_secs_f64();
        candidates.push(candidate(heuristic, &next, &outcome));
        let key = |r: &SolveReport, ok: bool| {
            ok.then(|| {
                (
                    r.makespan.unwrap_or(usize::MAX),
                    r.sum_of_costs.unwrap_or(u64::MAX),
                )
            })
        };
        let better = match (key(&best.0, best.1.is_ok()), key(&next, outcome.is_ok())) {
            (None, Some(_)) => true,
            (Some(b), Some(n)) => n < b,
            _ => false,
        };
        if better {
            best = (next, outcome);
            chosen = candidates.len() - 1;
        }
    }
    candidates[chosen].chosen = true;
    let (mut chosen_report, result) = best;
    let sum = |f: fn(&StageTimes) -> Option<f64>| {
        let v: Vec<f64> = candidates.iter().filter_map(|c| f(&c.time_s)).collect();
        (!v.is_empty()).then(|| v.iter().sum())
    };
    chosen_report.time_s = StageTimes {
        high_level: sum(|t| t.high_level),
        interface: sum(|t| t.interface),
        low_level: sum(|t| t.low_level),
        validation: sum(|t| t.validation),
        total: 0.0,
    };
    chosen_report.heuristic = Some(candidates[chosen].heuristic.clone());
    chosen_report.candidates = Some(candidates);
    *report = chosen_report;
    result
}

fn candidate(
    heuristic: HeuristicKind,
    report: &SolveReport,
    result: &Result<(), (Stage, Failure)>,
) -> Candidate {
    let (status, stage, reason) = match result {
        Ok(()) => (Status::Solved, None, None),
        Err((stage, f)) => (f.status, Some(*stage), Some(one_line(&f.reason))),
    };
    Candidate {
        heuristic: heuristic.name().to_string(),
        status,
        stage,
        reason,
        abstract_actions: report.abstract_actions,
        makespan: report.makespan,
        sum_of_costs: report.sum_of_costs,
        time_s: report.time_s,
        chosen: false,
    }
}

fn run_stages(
    scenario: &Scenario,
    options: &SolveOptions,
    started: Instant,
    report: &mut SolveReport,
) -> Result<(), (Stage, Failure)> {
    let mut expanded = None;
    // The tree high level may need a larger world for its ramps: then every later stage works
    // in that world, with the goal moved.
    let mut enlarged: Option<crate::tree::TreeWorld> = None;
    let (actions, secs) = timed(
        info_span!("high_level", seconds = tracing::field::Empty),
        || match &options.high_level {
            HighLevel::Tree(method) => {
                let deadline = started + high_level_time(options.time_limit);
                let tree_world = crate::tree::plan_enlarging(scenario, *method, deadline).map_err(
                    |f| match f {
                        crate::tree::TreeFailure::TimeLimit => Failure {
                            status: Status::Timeout,
                            reason: f.to_string(),
                        },
                        crate::tree::TreeFailure::Failed(reason) => Failure::error(reason),
                    },
                )?;
                let actions = tree_world.actions.clone();
                if tree_world.enlarged() {
                    enlarged = Some(tree_world);
                }
                Ok(actions)
            }
            HighLevel::AStar { .. } => {
                let (result, n) = abstract_plan(scenario, options);
                expanded = n;
                result.map_err(|(status, reason)| Failure { status, reason })
            }
        },
    );
    report.time_s.high_level = Some(secs);
    report.high_level_expanded = expanded;
    let actions = actions.map_err(|f| (Stage::HighLevel, f))?;
    if let Some(tree_world) = &enlarged {
        let dims = tree_world.scenario.dims;
        let from = tree_world.original_dims;
        report.world = Some([dims.x(), dims.y(), dims.z()]);
        report.world_enlarged_from = Some([from.x(), from.y(), from.z()]);
        report.goal_shift = Some(tree_world.shift);
        report.note = tree_world.note();
        report.soc_lower_bound = Some(soc_lower_bound(dims, &tree_world.scenario.goal));
        report.solved_scenario = Some(tree_world.scenario.clone());
    }
    let scenario = enlarged.as_ref().map_or(scenario, |t| &t.scenario);
    let start_world = World::empty(scenario.dims);
    report.abstract_actions = Some(actions.len());
    report.scaffold_blocks = Some(scaffold_adds(&actions, &scenario.goal));
    // The interface cannot be stopped half-way (it takes a fraction of a second even for
    // thousands of actions): it is not started once the time limit has passed.
    if started.elapsed() >= options.time_limit {
        return Err((
            Stage::Interface,
            Failure {
                status: Status::Timeout,
                reason: "the time limit passed before the interface".to_string(),
            },
        ));
    }

    let (graph, secs) = timed(
        info_span!(
            "interface",
            actions = actions.len(),
            seconds = tracing::field::Empty
        ),
        || {
            interface_graph(
                &start_world,
                &scenario.goal,
                &actions,
                options.robots,
                options.climb,
                // The climb only improves the graph: a tenth of the time left at most, so that
                // the low level keeps nearly all of it.
                Some(options.time_limit.saturating_sub(started.elapsed()) / 10),
            )
            .map_err(|e| Failure::error(e.to_string()))
        },
    );
    report.time_s.interface = Some(secs);
    let (graph, climb) = graph.map_err(|f| (Stage::Interface, f))?;
    report.climb = climb;
    record_graph(report, &graph);

    let remaining = low_level_time(options.time_limit.saturating_sub(started.elapsed()));
    let mut methods = None;
    let (plan, secs) = timed(
        info_span!("low_level", robots = %options.robots, seconds = tracing::field::Empty),
        || {
            low_level(
                &start_world,
                &graph,
                options.robots,
                remaining,
                Effort::from(options.low_level_effort),
                &mut methods,
            )
        },
    );
    report.time_s.low_level = Some(secs);
    let plan = plan.map_err(|f| (Stage::LowLevel, f))?;
    let mut planned = Planned {
        actions: graph.actions().to_vec(),
        graph,
        plan,
        methods,
    };
    if options.refine > 0 {
        let span = info_span!("refine", budget = options.refine);
        let _entered = span.enter();
        // A panic in a stage is an `error` at that stage, as in `timed`.
        let refined = catch_unwind(AssertUnwindSafe(|| {
            crate::refine::refine(&start_world, &scenario.goal, options, started, planned)
        }));
        let (refined, refinement, spent) = refined.map_err(|payload| {
            (
                Stage::LowLevel,
                Failure::error(format!(
                    "the refinement panicked: {}",
                    panic_message(payload.as_ref())
                )),
            )
        })?;
        tracing::info!(
            evaluated = refinement.evaluated,
            kept = refinement.kept.len(),
            stopped = refinement.stopped.words(),
            "refined"
        );
        planned = refined;
        let add = |t: &mut Option<f64>, d: Duration| *t = Some(t.unwrap_or(0.0) + d.as_secs_f64());
        add(&mut report.time_s.interface, spent.interface);
        add(&mut report.time_s.low_level, spent.low_level);
        record_graph(report, &planned.graph);
        report.refinement = Some(refinement);
    }
    if let Some(methods) = planned.methods {
        report.rounds_cbs = Some(methods.optimal_cbs + methods.bounded_cbs);
        report.rounds_prioritized = Some(methods.prioritized);
        report.rounds_sequential = Some(methods.sequential);
        report.low_level_rounds = Some(methods);
    }
    let plan = planned.plan;

    validation_stage(report, &start_world, &scenario.goal, plan, Profile::Cuboid)
}

/// Scaffold ADDs of a sequence: added blocks that are not goal blocks.
pub(crate) fn scaffold_adds(actions: &[BlockAction], goal: &[Block]) -> usize {
    actions
        .iter()
        .filter(|a| match a {
            BlockAction::Add(b) => !goal.iter().any(|g| g.same_goal_block(b)),
            BlockAction::Remove(_) => false,
        })
        .count()
}

/// The ADG's figures in the report.
pub(crate) fn record_graph(report: &mut SolveReport, graph: &macc_adg::ActionGraph) {
    let summary = graph.summary();
    report.rounds = Some(summary.rounds);
    report.largest_round = Some(summary.largest_round);
    report.critical_path = Some(summary.critical_path);
}

/// The last stage: the independent validator under `profile`; its verdict and figures go into
/// the report, which keeps the plan.
pub(crate) fn validation_stage(
    report: &mut SolveReport,
    start: &World,
    goal: &[Block],
    plan: Plan,
    profile: Profile,
) -> Result<(), (Stage, Failure)> {
    let (verdict, secs) = timed(
        info_span!("validation", seconds = tracing::field::Empty),
        || Ok(validate_in(profile, start, goal, &plan)),
    );
    report.time_s.validation = Some(secs);
    let verdict = verdict.map_err(|f| (Stage::LowLevel, f))?;
    report.plan = Some(plan);
    match verdict {
        Ok(v) => {
            report.valid = Some(true);
            report.robots_used = Some(v.robots_used);
            report.sum_of_costs = Some(v.sum_of_costs);
            report.makespan = Some(v.makespan);
            Ok(())
        }
        Err(violation) => {
            report.valid = Some(false);
            Err((
                Stage::LowLevel,
                Failure::error(format!("the validator rejected the plan: {violation}")),
            ))
        }
    }
}

/// Runs `f` inside `span`, catching a panic; returns its result and the seconds it took. The
/// span records the same duration (`seconds`), so traces and JSON agree.
pub(crate) fn timed<T>(
    span: Span,
    f: impl FnOnce() -> Result<T, Failure>,
) -> (Result<T, Failure>, f64) {
    let _entered = span.enter();
    let t0 = Instant::now();
    let result = match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(Failure::error(format!(
            "internal error (panic): {}",
            panic_message(payload.as_ref())
        ))),
    };
    let secs = t0.elapsed().as_secs_f64();
    span.record("seconds", secs);
    tracing::debug!(seconds = secs, "stage done");
    (result, secs)
}

/// The text of a panic payload.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// The abstract sequence, or the status and the reason of the high level's failure.
pub type HighLevelResult = Result<Vec<BlockAction>, (Status, String)>;

/// The interface stage of the cuboid pipeline: the action dependency graph the low level gets.
/// One robot does the sequence in order ([`macc_adg::build`]), each cube turned where that
/// shortens its trips ([`macc_adg::shorter_handling`]); a fleet gets the graph of a reordering
/// ([`macc_adg::SequenceOrder::Reordered`]), an order of the same actions (cubes turned where
/// that helps) with more parallelism.
pub fn action_graph(
    start: &World,
    actions: &[BlockAction],
    robots: Robots,
) -> Result<macc_adg::ActionGraph, macc_adg::AdgError> {
    if robots == Robots::ONE {
        // One robot does every trip: each shorter trip is a shorter plan.
        let actions = macc_adg::shorter_handling(Profile::Cuboid, start, actions);
        macc_adg::build(start, &actions, &macc_adg::AdgOptions::default())
    } else {
        let reordered = macc_adg::AdgOptions {
            order: macc_adg::SequenceOrder::Reordered,
            ..macc_adg::AdgOptions::default()
        };
        macc_adg::build(start, actions, &reordered)
    }
}

/// The interface stage of `macc solve`: [`action_graph`] for one robot; for a fleet, the graph
/// of [`macc_adg::climb_sequences`] from the high level's sequence over
/// [`macc_highlevel::sequence_moves`] (at most `climb` candidate graphs): a sequence of the
/// same length whose graph has fewer rounds, or as many and a lower estimated makespan, or a
/// lower sum of trip costs, climbing for at most `deadline` from now. With `climb = 0`,
/// [`action_graph`]'s.
///
/// Why: the high level's tie-breaking picks one of many sequences of its length, and the
/// low level's makespan follows the graph's rounds (docs/benchmarks.md).
pub fn interface_graph(
    start: &World,
    goal: &[Block],
    actions: &[BlockAction],
    robots: Robots,
    climb: usize,
    deadline: Option<Duration>,
) -> Result<(macc_adg::ActionGraph, Option<macc_adg::ClimbStats>), macc_adg::AdgError> {
    if robots == Robots::ONE || climb == 0 {
        return action_graph(start, actions, robots).map(|g| (g, None));
    }
    let dims = start.dims();
    // Moves are applied as the climb takes them: it usually stops long before the last.
    let moves = |seq: &[BlockAction]| {
        let from = seq.to_vec();
        macc_highlevel::sequence_moves(dims, goal, seq)
            .into_iter()
            .map(move |m| m.apply(goal, &from))
    };
    let options = macc_adg::ClimbOptions {
        profile: Profile::Cuboid,
        max_candidates: climb,
        deadline: deadline.map(|d| Instant::now() + d),
    };
    let (graph, stats) = macc_adg::climb_sequences(start, actions, &options, moves)?;
    Ok((graph, Some(stats)))
}

/// Runs the high level alone: the abstract ADD/REMOVE sequence, or the status and reason of its
/// failure; with the number of states the A* expanded (`None` for the tree planner).
pub fn abstract_plan(
    scenario: &Scenario,
    options: &SolveOptions,
) -> (HighLevelResult, Option<usize>) {
    match &options.high_level {
        HighLevel::AStar {
            heuristic,
            mode,
            max_nodes,
        } => {
            let defaults = SearchOptions::default();
            let search = SearchOptions {
                heuristic: *heuristic,
                strategy: match mode {
                    Some(mode) => Strategy::SinglePass(*mode),
                    None => defaults.strategy.clone(),
                },
                budget: Budget {
                    max_nodes: *max_nodes,
                    time_limit: high_level_time(options.time_limit),
                    max_memory_bytes: options.memory_limit_bytes,
                },
                large_goal_improvement: Some(large_goal_improvement_time(options.time_limit)),
                ..SearchOptions::default()
            };
            let (outcome, stats) = macc_highlevel::plan(scenario.dims, &scenario.goal, &search);
            tracing::debug!(
                expanded = stats.expanded,
                generated = stats.generated,
                "high level"
            );
            let result = match outcome {
                Outcome::Solved(actions) => Ok(actions),
                Outcome::Infeasible => Err((
                    Status::Infeasible,
                    format!(
                        "the high level expanded all {} reachable states without building the goal",
                        stats.expanded
                    ),
                )),
                Outcome::OutOfBudget(Limit::Time) => Err((
                    Status::Timeout,
                    format!(
                        "high-level time limit of {} s reached after {} states",
                        high_level_time(options.time_limit).as_secs_f64(),
                        stats.expanded
                    ),
                )),
                Outcome::OutOfBudget(Limit::Memory) => Err((
                    Status::OutOfMemory,
                    format!(
                        "high-level memory limit of {} MiB reached after {} states",
                        options.memory_limit_bytes >> 20,
                        stats.expanded
                    ),
                )),
                // The node budget (and any count budget of the search's own).
                Outcome::OutOfBudget(limit) => Err((
                    Status::Timeout,
                    format!(
                        "high-level {} budget reached after {} states (node limit {max_nodes})",
                        format!("{limit:?}").to_lowercase(),
                        stats.expanded
                    ),
                )),
            };
            (result, Some(stats.expanded))
        }
        HighLevel::Tree(method) => (
            crate::tree::abstract_actions(scenario, *method).map_err(|r| (Status::Error, r)),
            None,
        ),
    }
}

/// The plan of `graph`'s sequence (`graph.actions()`, which the interface may have reordered
/// or whose cubes it may have turned): one robot does its trips in order, a fleet gets the low
/// level.
pub(crate) fn low_level(
    start: &World,
    graph: &macc_adg::ActionGraph,
    robots: Robots,
    remaining: Duration,
    effort: Effort,
    methods: &mut Option<macc_lowlevel::RoundMethods>,
) -> Result<Plan, Failure> {
    if robots == Robots::ONE {
        return macc_highlevel::single_robot_plan(start, graph.actions()).map_err(|e| {
            Failure::error(format!(
                "the one-robot planner failed at action {}: {}",
                e.index, e.reason
            ))
        });
    }
    if remaining.is_zero() {
        return Err(Failure {
            status: Status::Timeout,
            reason: "no time left for the low level".to_string(),
        });
    }
    let fleet = match robots {
        Robots::Auto => None,
        Robots::Limited(n) => Some(n),
    };
    match lowlevel::run(start, graph, fleet, remaining, effort) {
        LowLevelResult::Solved(ll) => {
            *methods = Some(ll.round_methods());
            Ok(ll.plan)
        }
        LowLevelResult::Infeasible(reason) => Err(Failure {
            status: Status::Infeasible,
            reason,
        }),
        LowLevelResult::OutOfBudget(reason) => Err(Failure {
            status: Status::Timeout,
            reason,
        }),
    }
}
