//! The refinement of a solved sequence against the low level (`--refine N`): hill climbs over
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
//!
//! Climbs take turns: a climb by makespan first ends where no single move lowers the makespan
//! or, at that makespan, the sum of costs. One by sum of costs first, from the same plan, may
//! pass through plans of a higher makespan to one lower in both: random n31 of the published
//! set went from (38, 242) to (36, 208) that way. Whatever order a climb goes by, the plan
//! reported is the best in the objective's order of all those validated.

use crate::SolveOptions;
use crate::budget::low_level_time;
use crate::lowlevel::Effort;
use crate::pipeline::{Robots, action_graph, low_level};
use crate::report::{Refinement, RefinementStop};
use macc_adg::ActionGraph;
use macc_world::{Block, BlockAction, Plan, World, validate};
use std::collections::{HashMap, HashSet};
use std::time::{Duration, Instant};

/// A sequence with its graph and its low-level plan.
#[derive(Clone)]
pub(crate) struct Planned {
    pub(crate) actions: Vec<BlockAction>,
    pub(crate) graph: ActionGraph,
    pub(crate) plan: Plan,
    /// How the low level solved the plan's rounds (multi-robot low level only).
    pub(crate) methods: Option<macc_lowlevel::RoundMethods>,
}

/// What the refinement spent, by stage.
#[derive(Default)]
pub(crate) struct Spent {
    pub(crate) interface: Duration,
    pub(crate) low_level: Duration,
}

/// The plan's objective: (makespan, sum of costs), lexicographic.
type Key = (usize, u64);

fn key(plan: &Plan) -> Key {
    (plan.makespan(), plan.sum_of_costs())
}

/// Which figure of a plan a climb compares first. The reported plan is always the best in
/// the objective's order (makespan first) of all the validated plans seen; a climb in the other
/// order only explores, from the best so far, where the makespan-first climb ends too early.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Order {
    MakespanFirst,
    SumOfCostsFirst,
}

impl Order {
    fn rank(self, (makespan, soc): Key) -> (u64, u64) {
        match self {
            Order::MakespanFirst => (makespan as u64, soc),
            Order::SumOfCostsFirst => (soc, makespan as u64),
        }
    }
}

/// What is known of a graph's order of actions, from any climb.
#[derive(Default)]
struct Seen {
    /// The quick plan's key (`None` inside: the quick low level failed).
    quick: Option<Option<Key>>,
    /// The full low level's validated plan (`None` inside: it failed or did not validate).
    full: Option<Option<(Plan, Option<macc_lowlevel::RoundMethods>)>>,
}

/// Climbs from `first`, in turns: a climb in the objective's order (makespan, then sum of
/// costs), then one in the other order from the best plan so far, and so on while a climb
/// finds a better plan (in the objective's order) than the one it started from. Within a
/// climb, the moves of the current sequence are tried in their order, and the first whose plan
/// ranks lower in the climb's order and passes the validator becomes the current one. A moved
/// sequence that is not executable, or whose graph has an order of the actions seen already in
/// this climb (the interface reorders), costs only its graph; one whose quick plan does not
/// rank below the current sequence's costs only that quick run (with more than one robot; the
/// one-robot plan has no quicker version). Quick and full plans are remembered across climbs,
/// and a sequence planned in full before is judged by that plan, unscreened.
/// It stops after `options.refine` full low-level runs, when a climb gives nothing, or when
/// less than a twentieth of the time budget is left. Deterministic (time limits aside): the
/// moves come in a fixed order, and every stage is deterministic.
pub(crate) fn refine(
    start: &World,
    goal: &[Block],
    options: &SolveOptions,
    started: Instant,
    first: Planned,
) -> (Planned, Refinement, Spent) {
    let t0 = Instant::now();
    let first_key = key(&first.plan);
    let mut report = Refinement {
        evaluated: 0,
        screened_out: 0,
        not_executable: 0,
        same_order: 0,
        makespan_before: first_key.0,
        sum_of_costs_before: first_key.1,
        kept: Vec::new(),
        climbs: 0,
        stopped: RefinementStop::LocalOptimum,
        seconds: 0.0,
    };
    let mut spent = Spent::default();
    let reserve = options.time_limit / 20;
    let effort = Effort::from(options.low_level_effort);
    let screening = options.robots != Robots::ONE;
    let mut seen: HashMap<Vec<BlockAction>, Seen> = HashMap::new();
    let quick =
        |seen: &mut HashMap<Vec<BlockAction>, Seen>, graph: &ActionGraph, spent: &mut Spent| {
            let entry = seen.entry(graph.actions().to_vec()).or_default();
            *entry.quick.get_or_insert_with(|| {
                let t = Instant::now();
                let left = options.time_limit.saturating_sub(started.elapsed());
                let plan = low_level(
                    start,
                    graph,
                    options.robots,
                    low_level_time(left),
                    Effort::Quick,
                    &mut None,
                );
                spent.low_level += t.elapsed();
                plan.ok().map(|p| key(&p))
            })
        };
    // The best plan so far, in the objective's order, and the moves that led to it.
    let mut best = (first, Vec::new());
    let mut order = Order::MakespanFirst;
    let mut climbs = 0;
    'climbs: loop {
        climbs += 1;
        let climb_start = key(&best.0.plan);
        let mut current = best.clone();
        // The current sequence's quick plan, which a candidate's must rank below to be
        // planned in full (`None`: no screening).
        let mut screen = if screening {
            quick(&mut seen, &current.0.graph, &mut spent)
        } else {
            None
        };
        let mut tried: HashSet<Vec<BlockAction>> = HashSet::new();
        tried.insert(current.0.graph.actions().to_vec());
        'climb: loop {
            let moves = macc_highlevel::sequence_moves(start.dims(), goal, &current.0.actions);
            let mut better = None;
            for m in moves {
                if report.evaluated >= options.refine {
                    report.stopped = RefinementStop::Budget;
                    break 'climbs;
                }
                let left = options.time_limit.saturating_sub(started.elapsed());
                if left <= reserve {
                    report.stopped = RefinementStop::Time;
                    break 'climbs;
                }
                let actions = m.apply(goal, &current.0.actions);
                let t = Instant::now();
                let graph = action_graph(start, &actions, options.robots);
                spent.interface += t.elapsed();
                // Not executable in this order or place.
                let Ok(graph) = graph else {
                    report.not_executable += 1;
                    continue;
                };
                // The interface reorders: moves often end in an order tried already, and the
                // low level is a function of the graph, which is one of the order.
                let order_of = graph.actions().to_vec();
                if !tried.insert(order_of.clone()) {
                    report.same_order += 1;
                    continue;
                }
                // A sequence planned in full in an earlier climb is judged by that plan.
                let known = seen.get(&order_of).is_some_and(|e| e.full.is_some());
                if let (false, Some(bar)) = (known, screen) {
                    let quick_key = quick(&mut seen, &graph, &mut spent);
                    let beats = quick_key.is_some_and(|q| order.rank(q) < order.rank(bar));
                    if !beats {
                        report.screened_out += 1;
                        continue;
                    }
                }
                let entry = seen.entry(order_of).or_default();
                let full = entry.full.get_or_insert_with(|| {
                    report.evaluated += 1;
                    let t = Instant::now();
                    let mut methods = None;
                    let planned = low_level(
                        start,
                        &graph,
                        options.robots,
                        low_level_time(left),
                        effort,
                        &mut methods,
                    );
                    let valid = planned
                        .ok()
                        .filter(|plan: &Plan| validate(start, goal, plan).is_ok());
                    spent.low_level += t.elapsed();
                    if let Some(plan) = &valid {
                        tracing::debug!(
                            climb = climbs,
                            ?order,
                            makespan = plan.makespan(),
                            sum_of_costs = plan.sum_of_costs(),
                            "moved sequence planned in full"
                        );
                    }
                    valid.map(|plan| (plan, methods))
                });
                let Some((plan, methods)) = full.as_ref() else {
                    continue;
                };
                let k = key(plan);
                let better_than_best = k < key(&best.0.plan);
                let better_in_climb = order.rank(k) < order.rank(key(&current.0.plan));
                if !better_than_best && !better_in_climb {
                    continue;
                }
                let mut moves = current.1.clone();
                moves.push(m.kind());
                let candidate = (
                    Planned {
                        actions,
                        graph,
                        plan: plan.clone(),
                        methods: methods.clone(),
                    },
                    moves,
                );
                if better_than_best {
                    best = candidate.clone();
                }
                if better_in_climb {
                    if screening {
                        screen = quick(&mut seen, &candidate.0.graph, &mut spent);
                    }
                    better = Some(candidate);
                    break;
                }
            }
            match better {
                Some(next) => current = next,
                None => break 'climb,
            }
        }
        // The first climb is always followed by one in the other order; later ones only
        // while they find better plans.
        if climbs > 1 && key(&best.0.plan) >= climb_start {
            break;
        }
        order = match order {
            Order::MakespanFirst => Order::SumOfCostsFirst,
            Order::SumOfCostsFirst => Order::MakespanFirst,
        };
    }
    report.kept = best.1;
    report.climbs = climbs;
    report.seconds = t0.elapsed().as_secs_f64();
    (best.0, report, spent)
}
