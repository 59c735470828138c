//! The improvement step after a solution with scaffolding: the plan-space moves of
//! `crate::polish`, then a bounded A* that prunes every state whose estimate reaches the
//! incumbent's cost, on the estimate's staircases first and then over the unplaced blocks'
//! cones ([`BoundedImprovement`]).

use crate::astar::{Stage, run_pass};
use crate::heuristics::StaircaseEstimator;
use crate::options::{Focus, HeuristicKind, Pass, SearchMode, SearchOptions, Strategy};
use crate::problem::{Outcome, Problem, SearchStats, scaffolds_left};
use macc_world::{BlockAction, Occupancy};
use std::time::Instant;

/// Most expansions of the improvement step's bounded A* over the unplaced blocks' cones after a
/// staged plan: there an expansion can cost half a millisecond, and the shorter sequences it
/// finds there take a few thousand expansions at most.
pub(crate) const STAGED_CONES_EXPANSIONS: usize = 3_000;

/// Most expansions of the improvement step's bounded A* after a staged plan (both of its
/// searches): enough for the shorter sequences it finds after a staged plan, below what it
/// spends for nothing on the others.
pub(crate) const STAGED_IMPROVEMENT_EXPANSIONS: usize = 15_000;

/// Expansion caps of the improvement step's bounded A* (see [`BoundedImprovement`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct BoundedCaps {
    /// Of both of its searches together.
    pub(crate) total: usize,
    /// Of the one over the unplaced blocks' cones.
    pub(crate) cones: usize,
}

/// Most expansions of the improvement pass that follows a solution with scaffolding: enough to
/// find the cantilever's shortest sequence, at no cost in solved count (improving only starts
/// after a solution).
pub(crate) const IMPROVEMENT_EXPANSIONS: usize = 20_000;
/// Below this many portfolio expansions a solution is final: the structure was easy, and the
/// passes' solutions (shortened by `crate::polish`) are short already.
pub const IMPROVEMENT_MIN_EXPANSIONS: usize = 500;
/// A solution at least this much longer than the start state's estimate is improved however
/// cheaply it was found, with at least [`EXPANSIONS_PER_GAP`] expansions per action of the gap:
/// there is much to gain.
const LARGE_GAP: u32 = 4;
const EXPANSIONS_PER_GAP: usize = 1000;

/// After a pass found `found` (already shortened by dropping unneeded scaffold pairs), which uses
/// scaffolding and is longer than the start state's estimate (so may not be shortest): first the
/// deeper plan-space moves of [`crate::polish::shorten`], then one A* pass offering scaffolds on
/// the estimate's staircases that prunes every state whose estimate reaches the incumbent's
/// length, again under the new bound after each shorter sequence, and when that space holds
/// nothing shorter, the same over the unplaced blocks' cones with the expansions left. The budget of both (sequence checks, expansions) is three
/// times the portfolio's expansions, at least [`EXPANSIONS_PER_GAP`] per action of the gap to the
/// estimate when that gap is [`LARGE_GAP`] or more, at most `options.improvement_expansions`; a
/// solution with a smaller gap that took fewer than [`IMPROVEMENT_MIN_EXPANSIONS`] expansions is
/// final. So the time spent improving follows the time spent solving and what there is to gain.
/// Improving stops at half the time budget (counted from the start of the search), leaving the
/// rest to the stages after the high level. A sequence without scaffolding has one action
/// per goal block and is shortest already.
pub(crate) fn improve(
    problem: &Problem,
    options: &SearchOptions,
    found: Vec<BlockAction>,
    raw: Vec<BlockAction>,
    start: Instant,
    stats: &mut SearchStats,
    caps: Option<BoundedCaps>,
) -> Vec<BlockAction> {
    let found_len = raw.len();
    // The budget follows the gap of the search's own answer (before dropping pairs): how far the
    // search was from the estimate says how hard the structure is.
    let gap = (found_len.max(found.len()) as u32).saturating_sub(stats.root_estimate);
    // Whether a cheap solution is worth improving at all follows the gap that is left.
    let left_gap = (found.len() as u32).saturating_sub(stats.root_estimate);
    let budget = if gap >= LARGE_GAP {
        (3 * stats.expanded).max(EXPANSIONS_PER_GAP * gap as usize)
    } else {
        3 * stats.expanded
    }
    .min(options.improvement_expansions);
    if found.len() <= problem.goal.len()
        || matches!(options.strategy, Strategy::SinglePass(_))
        || (left_gap < LARGE_GAP && stats.expanded < IMPROVEMENT_MIN_EXPANSIONS)
        || budget == 0
        || found.len() as u32 <= stats.root_estimate
    {
        return found;
    }
    let before = found.len();
    // Improving may use at most half of the time budget: the stages after the high level share
    // the same budget.
    let mut options = options.clone();
    options.budget.time_limit /= 2;
    let options = &options;
    let deadline = start.checked_add(options.budget.time_limit);
    let found = crate::polish::shorten(problem.dims, &problem.goal, raw, budget, deadline);
    if found.len() < before {
        stats.improved = true;
    }
    if found.len() as u32 <= stats.root_estimate {
        return found;
    }
    let stage = Stage::whole(problem);
    let root = stats.root_estimate;
    let bounded = BoundedImprovement {
        stage: &stage,
        done: &[],
        root,
        caps: BoundedCaps {
            total: caps.map_or(budget, |c| budget.min(c.total)),
            cones: caps.map_or(budget, |c| budget.min(c.cones)),
        },
    };
    bounded.run(problem, options, found, start, stats)
}

/// The bounded A* of the improvement step in a stage that starts after `done`: on the
/// estimate's staircases first; if that space holds nothing shorter (exhausted under the bound),
/// the unplaced blocks' cones with the expansions left. Stops at `root`, the stage's lower bound.
pub(crate) struct BoundedImprovement<'a> {
    /// Where the searches start and what they must reach.
    pub(crate) stage: &'a Stage,
    /// The actions before the stage.
    pub(crate) done: &'a [BlockAction],
    /// The stage's lower bound.
    pub(crate) root: u32,
    /// The expansions of its searches.
    pub(crate) caps: BoundedCaps,
}

impl BoundedImprovement<'_> {
    /// The shortest sequence found from `found` (itself when nothing shorter is), with the
    /// searches' counts added to `stats` (and `stats.improved` set when one is shorter).
    pub(crate) fn run(
        &self,
        problem: &Problem,
        options: &SearchOptions,
        found: Vec<BlockAction>,
        start: Instant,
        stats: &mut SearchStats,
    ) -> Vec<BlockAction> {
        let BoundedImprovement {
            stage,
            done,
            root,
            caps,
        } = *self;
        let (budget, cones_budget) = (caps.total, caps.cones);
        let mut left = budget;
        let mut best = found;
        // A sequence's cost: its actions plus the REMOVEs of the scaffolds it leaves. Every cost
        // has the parity of the goal's block count (each scaffold costs its ADD and its REMOVE), so
        // a shorter sequence costs two less at least: the bound prunes every state that cannot
        // reach `cost - 2`.
        let cost = |seq: &[BlockAction]| (seq.len() + scaffolds_left(problem, done, seq)) as u32;
        let mut focuses = [Focus::Staircase, Focus::UnplacedCones]
            .into_iter()
            .peekable();
        let mut cones_left = cones_budget;
        while let Some(&focus) = focuses.peek() {
            let cap = if focus == Focus::UnplacedCones {
                left.min(cones_left)
            } else {
                left
            };
            if cap == 0 || cost(&best) <= root {
                break;
            }
            let pass = Pass {
                focus,
                heuristic: Some(HeuristicKind::Staircase),
                mode: SearchMode::AStar,
                max_expansions: cap,
            };
            let (outcome, pass_stats) =
                run_pass(problem, options, &pass, start, Some(cost(&best) - 1), stage);
            left = left.saturating_sub(pass_stats.expanded);
            if focus == Focus::UnplacedCones {
                cones_left = cones_left.saturating_sub(pass_stats.expanded);
            }
            let root_before = stats.root_estimate;
            stats.absorb(&pass_stats);
            stats.root_estimate = root_before;
            match outcome {
                // Shorter: look again under the new bound, in the same space.
                Outcome::Solved(better) if cost(&better) < cost(&best) => {
                    stats.improved = true;
                    best = crate::polish::drop_unneeded_suffix(
                        problem.dims,
                        &problem.goal,
                        done,
                        better,
                    );
                }
                // Nothing shorter in this space: the next one.
                Outcome::Infeasible => {
                    focuses.next();
                }
                _ => break,
            }
        }
        best
    }
}

/// The column staircase estimate of the empty world (see [`HeuristicKind::Staircase`]).
pub(crate) fn root_estimate(problem: &Problem) -> u32 {
    let empty = Occupancy::empty(problem.dims);
    let s = StaircaseEstimator::default()
        .estimate(&empty, &problem.goal_occ, &problem.goal, None)
        .unwrap_or(0);
    problem.goal.len() as u32 + 2 * s
}
