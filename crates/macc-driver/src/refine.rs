//! The refinement of a solved sequence against the low level (`--refine N`): a hill climb over
//! [`macc_highlevel::sequence_moves`], each moved sequence judged by the plan the interface and
//! the low level make of it.
//!
//! Why: the high level minimises the number of actions, and the makespan and sum of costs of
//! the plan depend on more than that — where the staircases stand, and which actions the ADG
//! ties together. Estimates of those (the ADG's chain, the sum of single-robot trips) did not
//! predict the low level's plans well enough to choose by (see docs/benchmarks.md), so every
//! candidate is planned.
//!
//! Each candidate is planned twice at most: first *screened* by the low level's quick plan (the
//! first plan, without post-optimisation, about a fifth of a thorough run), and only if that
//! plan beats the current sequence's quick plan, by the full low level. Most moves give
//! nothing, and most of those already show it in the quick plan. On the 36 published-anchored
//! structures (`--refine 150 --thorough`), with shifts of up to three places, one candidate in
//! twenty passed the screen and the median total time fell from 6.5 to 1.7 s, for as many
//! structures with plans no worse than the published planner's (30) and slightly higher sums
//! of makespans and of sums of costs (1 115 and 6 273 instead of 1 102 and 6 233). That made
//! shifts of up to six places and relocations of up to two cells affordable: 3.8 s, 31 of 36,
//! sums 1 095 and 6 186 (docs/benchmarks.md).

use crate::SolveOptions;
use crate::lowlevel::Effort;
use crate::pipeline::{Robots, action_graph, low_level, low_level_time};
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
/// actions planned already (the interface reorders), costs only its graph; one whose quick plan
/// is not better than the current sequence's costs only that quick run (with more than one
/// robot; the one-robot plan has no quicker version). It stops after `options.refine` full
/// low-level runs, when no move of the current sequence helps, or when less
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
        screened_out: 0,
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
    let effort = Effort::chosen(options.thorough_low_level);
    let quick = |actions: &[BlockAction], graph: &ActionGraph, left: Duration| {
        if options.robots == Robots::ONE {
            return None;
        }
        let plan = low_level(
            start,
            actions,
            graph,
            options.robots,
            low_level_time(left),
            Effort::Quick,
            &mut None,
        );
        plan.ok().map(|p| key(&p))
    };
    // The current sequence's quick plan, which a candidate's must beat to be planned in full
    // (`None`: no screening).
    let t = Instant::now();
    let left = options.time_limit.saturating_sub(started.elapsed());
    let mut screen = quick(&current.actions, &current.graph, left);
    spent.low_level += t.elapsed();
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
            let t = Instant::now();
            let mut quick_key = None;
            if let Some(bar) = screen {
                quick_key = quick(&actions, &graph, left);
                spent.low_level += t.elapsed();
                let beats = quick_key.is_some_and(|q| q < bar);
                if !beats {
                    report.screened_out += 1;
                    continue;
                }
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
                effort,
                &mut methods,
            );
            let kept = planned
                .ok()
                .filter(|plan: &Plan| key(plan) < best && validate(start, goal, plan).is_ok());
            spent.low_level += t.elapsed();
            if let Some(plan) = kept {
                best = key(&plan);
                if quick_key.is_some() {
                    screen = quick_key;
                }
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
