//! The portfolio of passes [`search`] runs over the whole goal: cheap greedy and weighted
//! passes with small budgets first, the staged plan (see `crate::staged`) after the first
//! round, then wider passes; a solution goes through the improvement step
//! (`crate::improvement`). The default options are the portfolio's ([`default_passes`]).

use crate::astar::{Stage, run_pass};
use crate::improvement::{
    BoundedCaps, IMPROVEMENT_EXPANSIONS, STAGED_CONES_EXPANSIONS, STAGED_IMPROVEMENT_EXPANSIONS,
    improve, root_estimate,
};
use crate::options::{Budget, Focus, HeuristicKind, Pass, SearchMode, SearchOptions, Strategy};
use crate::problem::{Limit, Outcome, Problem, SearchStats};
use crate::staged::{
    Scale, StagedFailure, build_order, plan_block_by_block, plan_staged, split_order, stage_goals,
    stages_in_order,
};
use macc_world::BlockAction;
use std::time::Instant;

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            heuristic: HeuristicKind::Staircase,
            strategy: Strategy::Portfolio(default_passes()),
            budget: Budget::default(),
            forest_cache: 4096,
            improvement_expansions: IMPROVEMENT_EXPANSIONS,
            large_goal_improvement: None,
        }
    }
}

/// The default portfolio: a cheap greedy pass on the estimate's staircases first, then a round
/// of weighted and greedy passes with small budgets, then the same and wider ones with large
/// budgets, the last unbounded (it always finds something or proves infeasibility). Shortness
/// comes from the plan-space moves and the bounded A* of the improvement step after the first
/// solution (see [`search`]).
pub fn default_passes() -> Vec<Pass> {
    let pass = |focus, mode, max_expansions| Pass {
        focus,
        heuristic: None,
        mode,
        max_expansions,
    };
    // The pose estimate is ten times dearer per state but sees driving axes and carried blocks,
    // which the column estimate misses on the structures where the cheap passes wander.
    let pose = |focus, mode, max_expansions| Pass {
        focus,
        heuristic: Some(HeuristicKind::PoseStaircase),
        mode,
        max_expansions,
    };
    vec![
        // Cheap first: most structures are solved here in a few milliseconds, and dropping the
        // scaffold pairs the sequence does not need makes the answer short (see `crate::polish`).
        pass(Focus::Staircase, SearchMode::Greedy, 1_000),
        // A first round with small budgets: each of these solves structures the others miss.
        pass(Focus::UnplacedCones, SearchMode::Weighted(1.5), 1_500),
        pass(Focus::Staircase, SearchMode::Weighted(1.5), 1_000),
        pose(Focus::Staircase, SearchMode::Greedy, 300),
        pass(Focus::UnplacedCones, SearchMode::Greedy, 500),
        // The same and wider ones with large budgets. The pose estimate over the cones solves
        // structures the first round and the staged plan miss within a few hundred expansions,
        // so that pass comes second; under a staged incumbent the passes share a small budget
        // that the first one mostly uses.
        pass(Focus::UnplacedCones, SearchMode::Weighted(1.5), 5_000),
        pose(Focus::UnplacedCones, SearchMode::Weighted(3.0), 1_000),
        pass(Focus::Staircase, SearchMode::Weighted(1.5), 4_000),
        pass(Focus::Staircase, SearchMode::Weighted(3.0), 4_000),
        pose(Focus::Staircase, SearchMode::Greedy, 2_600),
        pass(Focus::Everywhere, SearchMode::Weighted(3.0), 6_000),
        pass(Focus::Everywhere, SearchMode::Weighted(3.0), usize::MAX),
    ]
}

/// Runs the search. Deterministic: the same problem and options give the same outcome.
///
/// With [`Strategy::SinglePass`], one pass in its mode over every scaffold cell. With
/// [`Strategy::Portfolio`], the passes run in order until one solves the problem; a pass that exhausts its space without a
/// solution only proves infeasibility when it offered every scaffold cell. A solution is first
/// shortened by dropping the scaffold ADD/REMOVE pairs the rest of it does not need; then, if it
/// is still longer than the start state's estimate and the portfolio needed at least
/// [`crate::IMPROVEMENT_MIN_EXPANSIONS`] expansions, by the improvement step (`improve`). Node, time
/// and memory budgets hold for all passes together.
pub fn search(problem: &Problem, options: &SearchOptions) -> (Outcome, SearchStats) {
    let start = Instant::now();
    let passes = match &options.strategy {
        Strategy::SinglePass(mode) => vec![Pass {
            focus: Focus::Everywhere,
            heuristic: None,
            mode: *mode,
            max_expansions: usize::MAX,
        }],
        Strategy::Portfolio(passes) => passes.clone(),
    };
    let portfolio = matches!(options.strategy, Strategy::Portfolio(_));
    let mut stats = SearchStats::default();
    let mut last = Outcome::Infeasible;
    // The staged plan, once found: the later passes then only look for shorter sequences, within
    // half the time budget, and their bounded budgets.
    let mut incumbent: Option<Vec<BlockAction>> = None;
    let mut half = options.clone();
    half.budget.time_limit /= 2;
    let finish = |raw: Vec<BlockAction>, stats: &mut SearchStats, caps: Option<BoundedCaps>| {
        let actions =
            crate::polish::drop_unneeded_scaffolds(problem.dims, &problem.goal, raw.clone());
        stats.root_estimate = root_estimate(problem);
        improve(problem, options, actions, raw, start, stats, caps)
    };
    // What the passes under a staged incumbent may still expand, together, and the
    // improvement steps of what they find.
    let mut incumbent_left = INCUMBENT_EXPANSIONS;
    let scale = Scale::of(problem);
    // A large goal is planned in stages first: over the whole goal one expansion evaluates
    // children for every block, and the first passes would use up the time budget.
    let staged_after = match scale {
        Scale::Small => STAGED_AFTER_PASSES,
        Scale::Large => 0,
    };
    for (i, pass) in passes.iter().enumerate() {
        if i == staged_after && portfolio {
            match staged(problem, options, start, &mut stats) {
                Ok(Some(actions)) => {
                    stats.staged = true;
                    incumbent = Some(match scale {
                        Scale::Small => {
                            let caps = BoundedCaps {
                                total: STAGED_IMPROVEMENT_EXPANSIONS,
                                cones: STAGED_CONES_EXPANSIONS,
                            };
                            finish(actions, &mut stats, Some(caps))
                        }
                        // Each stage had its own improvement step; over the whole of a large
                        // goal an expansion costs too much to find a shorter sequence in time.
                        // Its unneeded scaffold pairs are dropped already (`large_staged`).
                        Scale::Large => {
                            stats.root_estimate = root_estimate(problem);
                            return (Outcome::Solved(actions), stats);
                        }
                    });
                }
                Ok(None) => {}
                Err(limit) => return (Outcome::OutOfBudget(limit), stats),
            }
        }
        let (outcome, pass_stats) = match &incumbent {
            None => search_pass(problem, options, pass, start),
            Some(best) => {
                if pass.max_expansions == usize::MAX
                    || incumbent_left == 0
                    || start.elapsed() >= half.budget.time_limit
                    || best.len() as u32 <= stats.root_estimate
                {
                    break;
                }
                let bound = Some(best.len() as u32 - 1);
                let capped = Pass {
                    max_expansions: pass.max_expansions.min(incumbent_left),
                    ..*pass
                };
                let found = search_bounded(problem, &half, &capped, start, bound);
                incumbent_left = incumbent_left.saturating_sub(found.1.expanded);
                found
            }
        };
        let root = stats.root_estimate;
        stats.absorb(&pass_stats);
        if incumbent.is_some() {
            stats.root_estimate = root;
        }
        stats.passes = i + 1;
        match outcome {
            Outcome::Solved(actions) => {
                let caps = incumbent.is_some().then_some(BoundedCaps {
                    total: incumbent_left,
                    cones: incumbent_left.min(STAGED_CONES_EXPANSIONS),
                });
                let actions = finish(actions, &mut stats, caps);
                if let Some(best) = incumbent
                    && best.len() <= actions.len()
                {
                    return (Outcome::Solved(best), stats);
                }
                stats.staged = false;
                return (Outcome::Solved(actions), stats);
            }
            _ if incumbent.is_some() => {
                // Under the incumbent's bound: an exhausted space holds nothing shorter, and a
                // limit ends the search with the incumbent.
                if matches!(outcome, Outcome::OutOfBudget(Limit::Expansions))
                    || (outcome == Outcome::Infeasible && pass.focus != Focus::Everywhere)
                {
                    continue;
                }
                break;
            }
            Outcome::Infeasible if pass.focus == Focus::Everywhere => return (outcome, stats),
            Outcome::OutOfBudget(Limit::Time | Limit::Memory | Limit::Nodes)
                if pass.max_expansions == usize::MAX =>
            {
                return (outcome, stats);
            }
            Outcome::OutOfBudget(Limit::Time | Limit::Memory) => return (outcome, stats),
            other => last = other,
        }
    }
    match incumbent {
        Some(best) => (Outcome::Solved(best), stats),
        None => (last, stats),
    }
}

/// The staged plan: by parts ([`by_parts`]) for a small goal, [`large_staged`] for a large one.
fn staged(
    problem: &Problem,
    options: &SearchOptions,
    start: Instant,
    stats: &mut SearchStats,
) -> Result<Option<Vec<BlockAction>>, Limit> {
    if Scale::of(problem) == Scale::Large {
        return large_staged(problem, options, start, stats);
    }
    by_parts(problem, options, start, stats)
}

/// The staged plan of a large goal, anytime: the block-by-block plan first (one block per
/// stage, each stage cleaning up after itself: seldom the shortest, but found in a few seconds
/// where the plan by parts can fail after most of the time budget), then the plan by parts
/// ([`by_parts`]) until [`SearchOptions::large_goal_improvement`], the shorter of the two once
/// their unneeded scaffold pairs are dropped. When the block-by-block plan fails, the plan by
/// parts has the whole time budget.
fn large_staged(
    problem: &Problem,
    options: &SearchOptions,
    start: Instant,
    stats: &mut SearchStats,
) -> Result<Option<Vec<BlockAction>>, Limit> {
    let improvement = (options.large_goal_improvement)
        .unwrap_or(options.budget.time_limit / 2)
        .min(options.budget.time_limit);
    // Dropping pairs replays the whole sequence for each: within a deadline, for the first
    // sequence (long: every stage rebuilt its scaffolds) at least half the time limit.
    let drop = |actions, within: std::time::Duration| {
        let deadline = start + within;
        crate::polish::drop_unneeded_scaffolds_until(problem.dims, &problem.goal, actions, deadline)
    };
    let first = match plan_block_by_block(problem, options, start, stats) {
        Ok(actions) => drop(actions, improvement.max(options.budget.time_limit / 2)),
        Err(StagedFailure::Stopped(limit @ (Limit::Time | Limit::Memory))) => return Err(limit),
        Err(_) => {
            let parts = by_parts(problem, options, start, stats)?;
            return Ok(parts.map(|a| drop(a, options.budget.time_limit)));
        }
    };
    tracing::debug!(
        actions = first.len(),
        seconds = start.elapsed().as_secs_f64(),
        "block-by-block plan"
    );
    let mut improving = options.clone();
    improving.budget.time_limit = improvement;
    if start.elapsed() >= improvement {
        return Ok(Some(first));
    }
    // Any limit of the plan by parts (its own time limit above all) leaves the first plan.
    let parts =
        (by_parts(problem, &improving, start, stats).ok().flatten()).map(|a| drop(a, improvement));
    tracing::debug!(
        actions = parts.as_ref().map(Vec::len),
        seconds = start.elapsed().as_secs_f64(),
        "plan by parts"
    );
    Ok(Some(match parts {
        Some(parts) if parts.len() < first.len() => parts,
        _ => first,
    }))
}

/// The staged plan by parts (see `crate::staged`) under the splits of [`split_order`], the
/// first that succeeds; `Err` when the time or memory budget stops it. At [`Scale::Large`], a
/// part that fails is moved to the front of the build order and the plan is made again, up to
/// [`LARGE_REORDERS`] times per split: a part that others wall in is built before them.
fn by_parts(
    problem: &Problem,
    options: &SearchOptions,
    start: Instant,
    stats: &mut SearchStats,
) -> Result<Option<Vec<BlockAction>>, Limit> {
    let mut tried = Vec::new();
    for split in split_order(&problem.goal, problem.dims) {
        let mut order = build_order(&problem.goal, problem.dims, split);
        let reorders = match Scale::of(problem) {
            Scale::Small => 0,
            Scale::Large => LARGE_REORDERS,
        };
        for _ in 0..=reorders {
            let goals = match Scale::of(problem) {
                Scale::Small => stage_goals(&problem.goal, problem.dims, split),
                Scale::Large => stages_in_order(&problem.goal, &order),
            };
            if goals.len() <= 1 || tried.contains(&goals) {
                break;
            }
            match plan_staged(problem, options, &goals, start, stats) {
                Ok(actions) => return Ok(Some(actions)),
                Err(StagedFailure::Stopped(limit @ (Limit::Time | Limit::Memory))) => {
                    return Err(limit);
                }
                Err(StagedFailure::Unsolved { part }) if part > 0 => {
                    tried.push(goals);
                    let failed = order.remove(part);
                    order.insert(0, failed);
                }
                Err(_) => {
                    tried.push(goals);
                    break;
                }
            }
        }
    }
    Ok(None)
}

/// Most rebuilds of a large goal's staged plan per split, each with the part that failed moved
/// to the front of the build order.
const LARGE_REORDERS: usize = 8;

/// Most expansions of all the passes run under a staged incumbent together (each pass also
/// keeps its own budget), and of the improvement step of a sequence they find. Under a staged
/// incumbent those passes rarely find a shorter sequence, and without a cap they spend many
/// times this, often past half the time budget, for nothing. A count, so the answer does not
/// depend on the machine's load.
const INCUMBENT_EXPANSIONS: usize = 2_500;

/// The staged plan is tried after this many portfolio passes failed (its first round).
const STAGED_AFTER_PASSES: usize = 5;

fn search_pass(
    problem: &Problem,
    options: &SearchOptions,
    pass: &Pass,
    start: Instant,
) -> (Outcome, SearchStats) {
    search_bounded(problem, options, pass, start, None)
}

fn search_bounded(
    problem: &Problem,
    options: &SearchOptions,
    pass: &Pass,
    start: Instant,
    bound: Option<u32>,
) -> (Outcome, SearchStats) {
    let stage = Stage::whole(problem);
    run_pass(problem, options, pass, start, bound, &stage)
}
