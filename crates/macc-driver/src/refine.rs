//! The refinement of a solved sequence against the low level (`--refine N`): a hill climb over
//! [`macc_highlevel::sequence_moves`], each moved sequence judged by the plan the interface and
//! the low level make of it.
//!
//! Why: the high level minimises the number of actions, and the makespan and sum of costs of
//! the plan depend on more than that — where the staircases stand, and which actions the ADG
//! ties together. Estimates of those (the ADG's chain, the sum of single-robot trips) did not
//! predict the low level's plans well enough to choose by (see docs/benchmarks.md), so every
//! candidate is planned.

use crate::SolveOptions;
use crate::pipeline::{action_graph, low_level, low_level_time};
use crate::report::{Refinement, RefinementStop};
use macc_adg::ActionGraph;
use macc_world::{Block, BlockAction, Plan, World, validate};
use std::collections::HashSet;
use std::time::{Duration, Instant};

/// A sequence with its graph and its low-level plan.
pub(crate) struct Planned {
    pub(crate) actions: Vec<BlockAction>,
    pub(crate) graph: ActionGraph,
    pub(crate) plan: Plan,
    /// Rounds solved by CBS, prioritized planning and sequentially.
    pub(crate) methods: Option<[usize; 3]>,
}

/// What the refinement spent, by stage.
#[derive(Default)]
pub(crate) struct Spent {
    pub(crate) interface: Duration,
    pub(crate) low_level: Duration,
}

/// The plan's objective: (makespan, sum of costs), lexicographic.
fn key(plan: &Plan) -> (usize, u64) {
    (plan.makespan(), plan.sum_of_costs())
}

/// Climbs from `first`: the moves of the current sequence are tried in their order, and the
/// first whose plan has a lower (makespan, sum of costs) and passes the validator becomes the
/// current one. A moved sequence that is not executable, or whose graph has an order of the
/// actions planned already (the interface reorders), costs only its graph. It stops after
/// `options.refine` low-level runs, when no move of the current sequence helps, or when less
/// than a twentieth of the time budget is left. Deterministic
/// (time limits aside): the moves come in a fixed order, and every stage is deterministic.
pub(crate) fn refine(
    start: &World,
    goal: &[Block],
    options: &SolveOptions,
    started: Instant,
    first: Planned,
) -> (Planned, Refinement, Spent) {
    let t0 = Instant::now();
    let mut current = first;
    let mut best = key(&current.plan);
    let mut report = Refinement {
        evaluated: 0,
        not_executable: 0,
        same_order: 0,
        makespan_before: best.0,
        sum_of_costs_before: best.1,
        kept: Vec::new(),
        stopped: RefinementStop::LocalOptimum,
        seconds: 0.0,
    };
    let mut spent = Spent::default();
    let reserve = options.time_limit / 20;
    let mut planned_orders: HashSet<Vec<BlockAction>> = HashSet::new();
    planned_orders.insert(current.graph.actions().to_vec());
    'climb: loop {
        let moves = macc_highlevel::sequence_moves(start.dims(), goal, &current.actions);
        let mut better = None;
        for m in moves {
            if report.evaluated >= options.refine {
                report.stopped = RefinementStop::Budget;
                break 'climb;
            }
            let left = options.time_limit.saturating_sub(started.elapsed());
            if left <= reserve {
                report.stopped = RefinementStop::Time;
                break 'climb;
            }
            let actions = m.apply(goal, &current.actions);
            let t = Instant::now();
            let graph = action_graph(start, &actions, options.robots);
            spent.interface += t.elapsed();
            // Not executable in this order or place.
            let Ok(graph) = graph else {
                report.not_executable += 1;
                continue;
            };
            // The interface reorders: moves often end in an order planned already, and the
            // low level is a function of the graph, which is one of the order.
            if !planned_orders.insert(graph.actions().to_vec()) {
                report.same_order += 1;
                continue;
            }
            report.evaluated += 1;
            let t = Instant::now();
            let mut methods = None;
            let planned = low_level(
                start,
                &actions,
                &graph,
                options.robots,
                low_level_time(left),
                options.thorough_low_level,
                &mut methods,
            );
            let kept = planned
                .ok()
                .filter(|plan: &Plan| key(plan) < best && validate(start, goal, plan).is_ok());
            spent.low_level += t.elapsed();
            if let Some(plan) = kept {
                best = key(&plan);
                report.kept.push(m.kind());
                better = Some(Planned {
                    actions,
                    graph,
                    plan,
                    methods,
                });
                break;
            }
        }
        match better {
            Some(next) => current = next,
            None => break,
        }
    }
    report.seconds = t0.elapsed().as_secs_f64();
    (current, report, spent)
}
