//! A* over world states whose edges are executable abstract ADD/REMOVE actions.

use crate::heuristic::{
    HeuristicKind, StaircaseEstimator, pose_staircase, pose_staircase_scaffolds,
};
use crate::reach::{ReachForest, ReachScratch};
use hashbrown::HashTable;
use macc_world::{
    Block, BlockAction, BlockLength, Carry, Cell, Dims, Occupancy, Rotation, is_clear_above,
    placeability,
};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, VecDeque};
use std::hash::{BuildHasher, Hasher};
use std::rc::Rc;
use std::time::{Duration, Instant};

/// How the search orders its frontier.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchMode {
    /// `f = g + h`.
    AStar,
    /// `f = g + w·h` (bounded-suboptimal for an admissible `h`).
    Weighted(f64),
    /// `f = h`.
    Greedy,
}

/// Limits of one search. Every search ends with an explicit [`Outcome`].
#[derive(Clone, Debug, PartialEq)]
pub struct Budget {
    /// Most states generated.
    pub max_nodes: usize,
    /// Wall-clock limit.
    pub time_limit: Duration,
    /// Limit on the memory the search's own tables take (estimated from their sizes).
    pub max_memory_bytes: usize,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_nodes: 20_000_000,
            time_limit: Duration::from_secs(60),
            max_memory_bytes: 2 << 30,
        }
    }
}

/// The options of a high-level search.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchOptions {
    pub heuristic: HeuristicKind,
    pub mode: SearchMode,
    pub budget: Budget,
    /// How many states' reachability forests to keep for incremental updates.
    pub forest_cache: usize,
    /// The portfolio of passes (see [`search`]); empty for a single pass in `mode`.
    pub passes: Vec<Pass>,
    /// Expansions of the improvement pass after a portfolio solution with scaffolding (0: none).
    pub improvement_expansions: usize,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            heuristic: HeuristicKind::Staircase,
            mode: SearchMode::AStar,
            budget: Budget::default(),
            forest_cache: 4096,
            passes: default_passes(),
            improvement_expansions: IMPROVEMENT_EXPANSIONS,
        }
    }
}

/// Which limit stopped a search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Limit {
    Nodes,
    /// A pass's own expansion budget (see [`Pass`]).
    Expansions,
    Time,
    Memory,
}

/// Counters of one search.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct SearchStats {
    pub expanded: usize,
    pub generated: usize,
    pub duplicates: usize,
    pub reopened: usize,
    pub forest_updates: usize,
    pub forests_from_scratch: usize,
    pub scaffold_candidates: usize,
    /// Children dropped because some goal block can no longer be placed.
    pub dead_ends: usize,
    pub peak_memory_bytes: usize,
    pub seconds: f64,
    /// Portfolio passes run (the last one found the answer).
    pub passes: usize,
    /// The improvement pass found a shorter sequence than the portfolio's.
    pub improved: bool,
    /// The estimate at the start state.
    pub root_estimate: u32,
    /// The answer was planned in stages (see `crate::staged`).
    pub staged: bool,
}

impl SearchStats {
    /// Adds a later pass's work; its candidates and root estimate replace the earlier ones.
    fn absorb(&mut self, pass: &SearchStats) {
        self.absorb_counts(pass);
        self.scaffold_candidates = pass.scaffold_candidates;
        self.root_estimate = pass.root_estimate;
    }

    /// Adds a pass's counts, peak memory and clock; keeps this search's candidates and root
    /// estimate (a stage's pass searches only part of the goal).
    pub(crate) fn absorb_counts(&mut self, pass: &SearchStats) {
        self.expanded += pass.expanded;
        self.generated += pass.generated;
        self.duplicates += pass.duplicates;
        self.reopened += pass.reopened;
        self.dead_ends += pass.dead_ends;
        self.forest_updates += pass.forest_updates;
        self.forests_from_scratch += pass.forests_from_scratch;
        self.peak_memory_bytes = self.peak_memory_bytes.max(pass.peak_memory_bytes);
        self.seconds = pass.seconds;
    }
}

/// How a search ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// A shortest (for an admissible heuristic in A* mode) action sequence from the start world.
    Solved(Vec<BlockAction>),
    /// Every reachable state was expanded without reaching the goal.
    Infeasible,
    /// A limit was reached first.
    OutOfBudget(Limit),
}

/// The search problem: a goal structure built from the empty world.
#[derive(Clone, Debug)]
pub struct Problem {
    dims: Dims,
    goal: Vec<Block>,
    goal_occ: Occupancy,
    /// Cells where length-1 scaffolding may go.
    scaffold_cells: Vec<Cell>,
    /// The carried lengths whose reachability matters, `None` (empty-handed) first.
    carries: Vec<Carry>,
}

impl Problem {
    /// Scaffold candidates: every empty cell of the cone below each goal cell, widening by one
    /// cell (Manhattan) per level down, without the goal's own cells.
    pub fn new(dims: Dims, goal: &[Block]) -> Self {
        let mut goal_occ = Occupancy::empty(dims);
        for b in goal {
            goal_occ.set_block(b, true);
        }
        let mut cone = Occupancy::empty(dims);
        for b in goal {
            mark_cone_below(&mut cone, b);
        }
        for c in goal_occ.filled_cells() {
            cone.set(c, false);
        }
        let scaffold_cells: Vec<Cell> = cone.filled_cells().collect();
        let mut carries: Vec<Carry> = vec![None, Some(BlockLength::ONE)];
        for b in goal {
            if !carries.contains(&Some(b.length)) {
                carries.push(Some(b.length));
            }
        }
        carries[1..].sort();
        Problem {
            dims,
            goal: goal.to_vec(),
            goal_occ,
            scaffold_cells,
            carries,
        }
    }

    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// The goal blocks.
    pub fn goal(&self) -> &[Block] {
        &self.goal
    }

    pub fn scaffold_cells(&self) -> &[Cell] {
        &self.scaffold_cells
    }

    fn carry_slot(&self, carry: Carry) -> usize {
        self.carries
            .iter()
            .position(|&c| c == carry)
            .expect("every needed carry has a slot")
    }
}

/// A state key: goal blocks present, then scaffolds whose ADD was executable with rotation 0,
/// then with rotation 1 (a scaffold is present iff either bit is set).
struct Layout {
    goal_words: usize,
    scaffold_words: usize,
}

impl Layout {
    fn words(&self) -> usize {
        self.goal_words + 2 * self.scaffold_words
    }
    fn get(key: &[u64], bit: usize) -> bool {
        key[bit / 64] >> (bit % 64) & 1 == 1
    }
    fn set(key: &mut [u64], bit: usize, on: bool) {
        if on {
            key[bit / 64] |= 1 << (bit % 64);
        } else {
            key[bit / 64] &= !(1 << (bit % 64));
        }
    }
    fn goal_bit(&self, g: usize) -> usize {
        g
    }
    fn rot_bit(&self, s: usize, r: Rotation) -> usize {
        64 * (self.goal_words + r.code() as usize * self.scaffold_words) + s
    }
    fn has_scaffold(&self, key: &[u64], s: usize) -> bool {
        Self::get(key, self.rot_bit(s, Rotation::AlongX))
            || Self::get(key, self.rot_bit(s, Rotation::AlongY))
    }
}

/// The estimate of an evaluated dead end (see `Search::heuristic`).
const DEAD: u32 = u32::MAX;

struct Node {
    parent: u32,
    g: u32,
    /// The heuristic value; until `evaluated`, the parent's value minus one (a lower bound for a
    /// consistent estimate), so that children that are never expanded are never evaluated; in
    /// greedy passes the parent's value itself (lazy evaluation).
    h: u32,
    evaluated: bool,
    action: Option<BlockAction>,
    closed: bool,
}

type Forests = Rc<Vec<ReachForest>>;

struct Search<'a> {
    problem: &'a Problem,
    options: &'a SearchOptions,
    layout: Layout,
    keys: Vec<u64>,
    nodes: Vec<Node>,
    table: HashTable<u32>,
    hasher: hashbrown::DefaultHashBuilder,
    open: BinaryHeap<Reverse<(u64, u32, u32, u32)>>,
    forest_cache: HashMap<u32, Forests>,
    forest_order: VecDeque<u32>,
    scratch: ReachScratch,
    estimator: StaircaseEstimator,
    /// The staircase cells the column estimate counted for node `stair_node` (its last
    /// evaluation), reused for the focus when that node is expanded.
    stair_cells: Vec<Cell>,
    stair_node: u32,
    /// Where scaffold ADDs are offered in this pass.
    focus: Focus,
    /// Only sequences shorter than this are of interest (the improvement pass).
    bound: Option<u32>,
    /// Where this search starts and what it must reach.
    stage: &'a Stage,
    mode: SearchMode,
    heuristic: HeuristicKind,
    stats: SearchStats,
    seq: u32,
    /// Children enter the open list with the parent's estimate (greedy passes): the parent's
    /// children are then evaluated one at a time until one improves on it, instead of all.
    lazy: bool,
}

/// Where a pass offers scaffold ADDs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Focus {
    /// On the staircases the estimate counts, and next to them.
    Staircase,
    /// In the cones below the unplaced goal blocks.
    UnplacedCones,
    /// Anywhere in the cone below the goal ([`Problem::scaffold_cells`]).
    Everywhere,
    /// On the neediest block's climb of the pose estimate ([`HeuristicKind::PoseStaircase`]),
    /// and next to it.
    PoseStaircase,
}

/// One pass of the portfolio [`search`] runs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Pass {
    pub focus: Focus,
    /// The estimate this pass uses; `None` takes [`SearchOptions::heuristic`].
    pub heuristic: Option<HeuristicKind>,
    pub mode: SearchMode,
    /// Expansions this pass may make (a count, not a time, so results do not depend on the
    /// machine's speed or load).
    pub max_expansions: usize,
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
        // The same and wider ones with large budgets. Measured with a 10 s budget: of the
        // structures not solved by the first round or the staged plan (`n117`, `n118`), only
        // `n117` is solved here, by the pose estimate over the cones (192 expansions), so that
        // pass comes second; under a staged incumbent the passes share a small budget that the
        // first one mostly uses.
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
/// With `options.passes` empty, one pass in `options.mode` over every scaffold cell. Otherwise the
/// passes run in order until one solves the problem; a pass that exhausts its space without a
/// solution only proves infeasibility when it offered every scaffold cell. A solution is first
/// shortened by dropping the scaffold ADD/REMOVE pairs the rest of it does not need; then, if it
/// is still longer than the start state's estimate and the portfolio needed at least
/// [`IMPROVEMENT_MIN_EXPANSIONS`] expansions, by the improvement step (`improve`). Node, time
/// and memory budgets hold for all passes together.
pub fn search(problem: &Problem, options: &SearchOptions) -> (Outcome, SearchStats) {
    let start = Instant::now();
    let passes = if options.passes.is_empty() {
        vec![Pass {
            focus: Focus::Everywhere,
            heuristic: None,
            mode: options.mode,
            max_expansions: usize::MAX,
        }]
    } else {
        options.passes.clone()
    };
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
    for (i, pass) in passes.iter().enumerate() {
        if i == STAGED_AFTER_PASSES && !options.passes.is_empty() {
            let mut tried = Vec::new();
            for split in crate::staged::split_order(&problem.goal, problem.dims) {
                let goals = crate::staged::stage_goals(&problem.goal, problem.dims, split);
                if goals.len() <= 1 || tried.contains(&goals) {
                    continue;
                }
                match crate::staged::plan_staged(problem, options, &goals, start, &mut stats) {
                    Ok(actions) => {
                        stats.staged = true;
                        let caps = BoundedCaps {
                            total: STAGED_IMPROVEMENT_EXPANSIONS,
                            cones: STAGED_CONES_EXPANSIONS,
                        };
                        incumbent = Some(finish(actions, &mut stats, Some(caps)));
                        break;
                    }
                    Err(Some(limit @ (Limit::Time | Limit::Memory))) => {
                        return (Outcome::OutOfBudget(limit), stats);
                    }
                    Err(_) => tried.push(goals),
                }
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

/// Most expansions of all the passes run under a staged incumbent together (each pass also
/// keeps its own budget), and of the improvement step of a sequence they find. Measured on the
/// ten random structures with a staged incumbent (`--time-limit 100`): those passes found a
/// shorter sequence once (`n65`, after 1,870 expansions, 35 actions, 33 once its unneeded pairs
/// were dropped) and spent 22,600 expansions, often past the half of a 10 s budget, finding
/// nothing on the nine others. A count, so the answer does not depend on the machine's load.
const INCUMBENT_EXPANSIONS: usize = 2_500;
/// Most expansions of the improvement step's bounded A* over the unplaced blocks' cones after a
/// staged plan: there it costs up to half a millisecond an expansion (`struct_10x10x4_n9`: 10,099
/// expansions, 5 s, nothing shorter); the one shorter sequence it found on the random structures
/// took 2,144 (`n150`, 23 to 21).
const STAGED_CONES_EXPANSIONS: usize = 3_000;

/// Most expansions of the improvement step's bounded A* after a staged plan (both of its
/// searches). Measured on the ten random structures with a staged incumbent: the one shorter
/// sequence it found took 13,991 (`n150`, whose own budget is 14,052); the others spent up to
/// 20,000 for nothing.
const STAGED_IMPROVEMENT_EXPANSIONS: usize = 15_000;

/// Expansion caps of the improvement step's bounded A* (see [`improve_bounded`]).
#[derive(Clone, Copy, Debug)]
struct BoundedCaps {
    /// Of both of its searches together.
    total: usize,
    /// Of the one over the unplaced blocks' cones.
    cones: usize,
}

/// The staged plan is tried after this many portfolio passes failed (its first round).
const STAGED_AFTER_PASSES: usize = 5;

/// Most expansions of the improvement pass that follows a solution with scaffolding.
// Measured: 20000 finds the cantilever's 19 actions (8000 left it at 21) and shortens two random
// structures, at no cost in solved count (improving only starts after a solution).
const IMPROVEMENT_EXPANSIONS: usize = 20_000;
/// Below this many portfolio expansions a solution is final: the structure was easy, and the
/// passes' solutions (shortened by [`crate::polish`]) are short already.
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
fn improve(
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
        || options.passes.is_empty()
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
    improve_bounded(
        problem,
        options,
        &stage,
        &[],
        found,
        root,
        caps.map_or(budget, |c| budget.min(c.total)),
        caps.map_or(budget, |c| budget.min(c.cones)),
        start,
        stats,
    )
}

/// The bounded A* of the improvement step in a stage that starts after `done`: on the
/// estimate's staircases first; if that space holds nothing shorter (exhausted under the bound),
/// the unplaced blocks' cones with the expansions left. Stops at `root`, the stage's lower bound.
#[allow(clippy::too_many_arguments)]
pub(crate) fn improve_bounded(
    problem: &Problem,
    options: &SearchOptions,
    stage: &Stage,
    done: &[BlockAction],
    found: Vec<BlockAction>,
    root: u32,
    budget: usize,
    cones_budget: usize,
    start: Instant,
    stats: &mut SearchStats,
) -> Vec<BlockAction> {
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
            search_stage(problem, options, &pass, start, Some(cost(&best) - 1), stage);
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
                best =
                    crate::polish::drop_unneeded_suffix(problem.dims, &problem.goal, done, better);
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

/// How many scaffolds `done` followed by `seq` leaves in the world (their REMOVEs are still to
/// come).
pub(crate) fn scaffolds_left(
    problem: &Problem,
    done: &[BlockAction],
    seq: &[BlockAction],
) -> usize {
    let mut left: Vec<Cell> = Vec::new();
    for a in done.iter().chain(seq) {
        match a {
            BlockAction::Add(b) if !problem.goal.iter().any(|g| g.same_goal_block(b)) => {
                left.push(b.centre);
            }
            BlockAction::Remove(b) => left.retain(|&c| c != b.centre),
            _ => {}
        }
    }
    left.len()
}

/// The column staircase estimate of the empty world (see [`HeuristicKind::Staircase`]).
fn root_estimate(problem: &Problem) -> u32 {
    let empty = Occupancy::empty(problem.dims);
    let s = StaircaseEstimator::default()
        .estimate(&empty, &problem.goal_occ, &problem.goal, None)
        .unwrap_or(0);
    problem.goal.len() as u32 + 2 * s
}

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
    search_stage(problem, options, pass, start, bound, &stage)
}

fn layout(problem: &Problem) -> Layout {
    Layout {
        goal_words: problem.goal.len().div_ceil(64).max(1),
        scaffold_words: problem.scaffold_cells.len().div_ceil(64).max(1),
    }
}

/// Where a search starts and what it must reach: the whole problem, or one stage of a staged
/// plan (see `crate::staged`).
#[derive(Clone, Debug)]
pub(crate) struct Stage {
    /// The start state's key.
    root: Vec<u64>,
    /// The goal blocks this search may add; the goal is all of them present.
    active: Vec<bool>,
    /// Whether the goal also needs every scaffold removed.
    clean: bool,
    /// The cells of the goal blocks this stage ends with (the estimates count them as present).
    goal_occ: Occupancy,
    /// Scaffolds this stage must end with (a climb built on purpose, see
    /// [`Stage::requiring`]): index in [`Problem::scaffold_cells`], and the cube the estimates
    /// treat as an unplaced goal block until one is there.
    required: Vec<(usize, Block)>,
    /// Prunes the states that bury a scaffold under a placed goal block, and never reopens a
    /// dead end. Both are sound everywhere, but they change the order of every search (and so
    /// the sequences found, which the measured figures rest on); they hold only in the stages
    /// around a climb built on purpose ([`Stage::requiring`]), where a kept climb makes burying
    /// a scaffold likely (`n118`: a cube put under the middle block's cell, whose clean-up then
    /// failed) and the other searches stay as they were.
    strict: bool,
}

impl Stage {
    /// The whole problem: from the empty world to the goal without scaffolding.
    pub(crate) fn whole(problem: &Problem) -> Stage {
        Stage {
            root: vec![0; layout(problem).words()],
            active: vec![true; problem.goal.len()],
            clean: true,
            goal_occ: problem.goal_occ.clone(),
            required: Vec::new(),
            strict: false,
        }
    }

    /// A stage from the world that `done` leaves (executable from the empty world, its scaffold
    /// ADDs in [`Problem::scaffold_cells`]) to a world with every `active` goal block, without
    /// scaffolding when `clean`.
    pub(crate) fn after(
        problem: &Problem,
        done: &[BlockAction],
        active: Vec<bool>,
        clean: bool,
    ) -> Stage {
        let layout = layout(problem);
        let mut root = vec![0; layout.words()];
        for a in done {
            let (block, on) = match a {
                BlockAction::Add(b) => (b, true),
                BlockAction::Remove(b) => (b, false),
            };
            if let Some(g) = problem.goal.iter().position(|g| g.same_goal_block(block)) {
                Layout::set(&mut root, layout.goal_bit(g), on);
            } else if let Some(s) = problem
                .scaffold_cells
                .iter()
                .position(|&c| c == block.centre)
            {
                // A kept scaffold may be removed with the rotation it was added with.
                for r in Rotation::BOTH {
                    Layout::set(&mut root, layout.rot_bit(s, r), on && r == block.rotation);
                }
            }
        }
        let mut goal_occ = Occupancy::empty(problem.dims);
        for (g, b) in problem.goal.iter().enumerate() {
            if active[g] || Layout::get(&root, layout.goal_bit(g)) {
                goal_occ.set_block(b, true);
            }
        }
        Stage {
            root,
            active,
            clean,
            goal_occ,
            required: Vec::new(),
            strict: false,
        }
    }

    /// This stage, ending with scaffolds in `cells` as well (it must not be clean): a staircase
    /// built on purpose before the blocks that need it (see `crate::staged`). The estimates
    /// treat each missing one as an unplaced cube and count its cell as present in the goal, so
    /// the usual passes plan it like goal blocks. `None` when a cell is no scaffold candidate.
    pub(crate) fn requiring(mut self, problem: &Problem, cells: &[Cell]) -> Option<Stage> {
        debug_assert!(!self.clean);
        for &c in cells {
            let s = problem.scaffold_cells.iter().position(|&x| x == c)?;
            // A scaffold may be handled from either side; for the estimates, the rotation
            // whose access locations goal cells leave free (a cube whose access locations
            // are all taken would read as a dead end).
            let free = |b: &Block| {
                (b.access_locations().iter())
                    .filter(|a| problem.dims.contains(a.cell) && !self.goal_occ.is_filled(a.cell))
                    .count()
            };
            let along_x = Block::new(BlockLength::ONE, Rotation::AlongX, c);
            let along_y = Block::new(BlockLength::ONE, Rotation::AlongY, c);
            let cube = if free(&along_y) > free(&along_x) {
                along_y
            } else {
                along_x
            };
            if !self.required.iter().any(|&(r, _)| r == s) {
                self.required.push((s, cube));
            }
        }
        for &c in cells {
            self.goal_occ.set(c, true);
        }
        self.strict = true;
        Some(self)
    }
}

pub(crate) fn search_stage(
    problem: &Problem,
    options: &SearchOptions,
    pass: &Pass,
    start: Instant,
    bound: Option<u32>,
    stage: &Stage,
) -> (Outcome, SearchStats) {
    let layout = layout(problem);
    let mut s = Search {
        problem,
        options,
        keys: Vec::new(),
        layout,
        nodes: Vec::new(),
        table: HashTable::new(),
        hasher: hashbrown::DefaultHashBuilder::default(),
        open: BinaryHeap::new(),
        forest_cache: HashMap::new(),
        forest_order: VecDeque::new(),
        scratch: ReachScratch::default(),
        estimator: StaircaseEstimator::default(),
        stair_cells: Vec::new(),
        stair_node: u32::MAX,
        focus: pass.focus,
        bound,
        stage,
        mode: pass.mode,
        heuristic: pass.heuristic.unwrap_or(options.heuristic),
        stats: SearchStats {
            scaffold_candidates: problem.scaffold_cells.len(),
            ..SearchStats::default()
        },
        seq: 0,
        lazy: pass.mode == SearchMode::Greedy,
    };
    let outcome = s.run(start, pass.max_expansions);
    s.stats.seconds = start.elapsed().as_secs_f64();
    (outcome, s.stats)
}

impl Search<'_> {
    fn key(&self, id: u32) -> &[u64] {
        let w = self.layout.words();
        &self.keys[id as usize * w..(id as usize + 1) * w]
    }

    fn hash_key(&self, key: &[u64]) -> u64 {
        let mut h = self.hasher.build_hasher();
        for &w in key {
            h.write_u64(w);
        }
        h.finish()
    }

    fn memory_bytes(&self) -> usize {
        let forest_bytes: usize = self
            .forest_cache
            .values()
            .map(|f| f.len() * 8 * self.problem.dims.cell_count())
            .sum();
        self.keys.capacity() * 8
            + self.nodes.capacity() * std::mem::size_of::<Node>()
            + self.table.capacity() * 8
            + self.open.capacity() * 20
            + forest_bytes
    }

    fn occupancy(&self, key: &[u64]) -> Occupancy {
        let mut occ = Occupancy::empty(self.problem.dims);
        for (g, b) in self.problem.goal.iter().enumerate() {
            if Layout::get(key, self.layout.goal_bit(g)) {
                occ.set_block(b, true);
            }
        }
        for (s, &c) in self.problem.scaffold_cells.iter().enumerate() {
            if self.layout.has_scaffold(key, s) {
                occ.set(c, true);
            }
        }
        occ
    }

    fn priority(&self, g: u32, h: u32) -> u64 {
        match self.mode {
            SearchMode::AStar => (g + h) as u64 * 1000,
            SearchMode::Weighted(w) => ((g as f64 + w * h as f64) * 1000.0) as u64,
            SearchMode::Greedy => h as u64 * 1000,
        }
    }

    /// Adds or improves a state; returns whether it was new or improved.
    fn offer(&mut self, key: Vec<u64>, parent: u32, g: u32, action: Option<BlockAction>) {
        let hash = self.hash_key(&key);
        let w = self.layout.words();
        let found = self
            .table
            .find(hash, |&id| {
                self.keys[id as usize * w..(id as usize + 1) * w] == key[..]
            })
            .copied();
        self.stats.generated += 1;
        match found {
            Some(id) => {
                self.stats.duplicates += 1;
                let node = &mut self.nodes[id as usize];
                // A dead end stays one whatever the path to it (it is a property of the state):
                // reopening it would expand it with its parent's estimate. Only in the stages
                // around a climb built on purpose (see `Stage::strict`).
                if g < node.g && !(self.stage.strict && node.evaluated && node.h == DEAD) {
                    node.g = g;
                    node.parent = parent;
                    node.action = action;
                    if node.closed {
                        node.closed = false;
                        self.stats.reopened += 1;
                    }
                    let h = node.h;
                    let f = self.priority(g, h);
                    self.seq += 1;
                    self.open.push(Reverse((f, h, u32::MAX - self.seq, id)));
                    self.forest_cache.remove(&id);
                }
            }
            None => {
                let (h, evaluated) = match self.nodes.get(parent as usize) {
                    Some(p) if self.lazy => (p.h, false),
                    Some(p) => (p.h.saturating_sub(1), false),
                    None => {
                        let occ = self.occupancy(&key);
                        match self.heuristic(self.nodes.len() as u32, &key, &occ) {
                            Some(h) => {
                                self.stats.root_estimate = h;
                                (h, true)
                            }
                            None => return,
                        }
                    }
                };
                let id = self.nodes.len() as u32;
                self.keys.extend_from_slice(&key);
                self.nodes.push(Node {
                    parent,
                    g,
                    h,
                    evaluated,
                    action,
                    closed: false,
                });
                let keys = &self.keys;
                let hasher = &self.hasher;
                self.table.insert_unique(hash, id, |&i| {
                    let mut h = hasher.build_hasher();
                    for &w_ in &keys[i as usize * w..(i as usize + 1) * w] {
                        h.write_u64(w_);
                    }
                    h.finish()
                });
                let f = self.priority(g, h);
                self.seq += 1;
                self.open.push(Reverse((f, h, u32::MAX - self.seq, id)));
            }
        }
    }

    /// The goal blocks of this stage a state still lacks, in goal order, then the stage's
    /// required scaffolds it lacks (as cubes).
    fn unplaced(&self, key: &[u64]) -> Vec<Block> {
        (self.problem.goal.iter().enumerate())
            .filter(|(g, _)| self.stage.active[*g] && !Layout::get(key, self.layout.goal_bit(*g)))
            .map(|(_, b)| *b)
            .chain(
                (self.stage.required.iter())
                    .filter(|&&(s, _)| !self.layout.has_scaffold(key, s))
                    .map(|&(_, b)| b),
            )
            .collect()
    }

    /// The estimate of the actions still needed, or `None` for a dead end: an unplaced goal block
    /// that placed goal blocks (never removed) make impossible to place.
    fn heuristic(&mut self, id: u32, key: &[u64], occ: &Occupancy) -> Option<u32> {
        let problem = self.problem;
        let unplaced = self.unplaced(key);
        let mut placed_goal = Occupancy::empty(problem.dims);
        for (g, b) in problem.goal.iter().enumerate() {
            if Layout::get(key, self.layout.goal_bit(g)) {
                placed_goal.set_block(b, true);
            }
        }
        // Every goal block, this stage's or a later one's, must stay placeable.
        let blocked = (problem.goal.iter().enumerate())
            .filter(|(g, _)| !Layout::get(key, self.layout.goal_bit(*g)))
            .any(|(_, b)| goal_blocks_forbid(&placed_goal, b));
        if blocked {
            return None;
        }
        // A scaffold under a placed goal block can never be removed (nothing may be directly
        // above a block taken away, and goal blocks stay): no clean goal is reachable. A stage
        // that may end with scaffolding would otherwise leave its clean-up impossible.
        let buried = self.stage.strict
            && (problem.scaffold_cells.iter().enumerate()).any(|(s, &c)| {
                self.layout.has_scaffold(key, s) && placed_goal.is_filled(c.above())
            });
        if buried {
            return None;
        }
        let n_g = unplaced.len() as u32;
        // Also in a stage that may end with scaffolding: each scaffold left costs its REMOVE
        // later, so a goal state is popped in the order of its actions plus those REMOVEs.
        let n_p = (0..problem.scaffold_cells.len())
            .filter(|&s| self.layout.has_scaffold(key, s))
            .count() as u32;
        Some(match self.heuristic {
            HeuristicKind::Zero => 0,
            HeuristicKind::Staircase => {
                self.stair_cells.clear();
                self.stair_node = u32::MAX;
                let s = self.estimator.estimate(
                    occ,
                    &self.stage.goal_occ,
                    &unplaced,
                    Some(&mut self.stair_cells),
                )?;
                self.stair_node = id;
                n_g + n_p + 2 * s
            }
            HeuristicKind::PoseStaircase if self.focus == Focus::PoseStaircase => {
                self.stair_cells.clear();
                let s = pose_staircase(
                    occ,
                    &self.stage.goal_occ,
                    &unplaced,
                    Some(&mut self.stair_cells),
                );
                self.stair_node = id;
                n_g + n_p + 2 * s
            }
            HeuristicKind::PoseStaircase => {
                n_g + n_p + 2 * pose_staircase_scaffolds(occ, &self.stage.goal_occ, &unplaced)
            }
            HeuristicKind::Paper => {
                // Reachability in this state, from scratch: this mode exists for comparison.
                let mut levels: Vec<i32> = Vec::new();
                for b in &unplaced {
                    if levels.contains(&b.centre.z) {
                        continue;
                    }
                    let carry = Some(b.length);
                    let forest = ReachForest::from_scratch(occ, carry);
                    let reachable = (b.goal_alternatives().flat_map(|b| b.access_locations()))
                        .any(|a| forest.contains(a));
                    if !reachable {
                        levels.push(b.centre.z);
                    }
                }
                let n = levels.len() as u32;
                n_g + n_p + n * (n + 1)
            }
        })
    }

    /// The forests of a state, from the cache, or updated from the nearest cached ancestor.
    fn forests(&mut self, id: u32) -> Forests {
        if let Some(f) = self.forest_cache.get(&id) {
            return f.clone();
        }
        let mut chain = vec![id];
        let mut base: Option<Forests> = None;
        let mut cur = id;
        while self.nodes[cur as usize].action.is_some() {
            cur = self.nodes[cur as usize].parent;
            if let Some(f) = self.forest_cache.get(&cur) {
                base = Some(f.clone());
                break;
            }
            chain.push(cur);
        }
        let mut forests = match base {
            Some(f) => f,
            None => {
                // `cur` is the root (no action): the empty world.
                let root = chain.pop().expect("chain ends at the root");
                let occ = self.occupancy(self.key(root));
                self.stats.forests_from_scratch += 1;
                let f: Forests = Rc::new(
                    self.problem
                        .carries
                        .iter()
                        .map(|&c| ReachForest::from_scratch(&occ, c))
                        .collect(),
                );
                self.remember(root, f.clone());
                f
            }
        };
        while let Some(next) = chain.pop() {
            let action = self.nodes[next as usize]
                .action
                .expect("non-root nodes have actions");
            let occ = self.occupancy(self.key(next));
            let changed: Vec<Cell> = action.block().cells().collect();
            self.stats.forest_updates += 1;
            let updated: Vec<ReachForest> = forests
                .iter()
                .map(|f| f.updated(&occ, &changed, &mut self.scratch))
                .collect();
            forests = Rc::new(updated);
            self.remember(next, forests.clone());
        }
        forests
    }

    /// In the focused pass, the cells where scaffold ADDs are offered: the cubes of the staircases
    /// the estimate counts, and their horizontal neighbours (another side of the same climb).
    fn focus_cells(&mut self, id: u32, key: &[u64], occ: &Occupancy) -> Option<Occupancy> {
        let problem = self.problem;
        if self.focus == Focus::Everywhere {
            return None;
        }
        let unplaced = self.unplaced(key);
        let mut focus = Occupancy::empty(problem.dims);
        // A required scaffold is always offered (the cones and staircases are those below it).
        for &(_, b) in &self.stage.required {
            focus.set(b.centre, true);
        }
        if self.focus == Focus::UnplacedCones {
            for b in &unplaced {
                mark_cone_below(&mut focus, b);
            }
            return Some(focus);
        }
        if self.stair_node != id && self.focus == Focus::PoseStaircase {
            self.stair_cells.clear();
            pose_staircase(
                occ,
                &self.stage.goal_occ,
                &unplaced,
                Some(&mut self.stair_cells),
            );
            self.stair_node = id;
        } else if self.stair_node != id {
            self.stair_cells.clear();
            self.estimator.estimate(
                occ,
                &self.stage.goal_occ,
                &unplaced,
                Some(&mut self.stair_cells),
            );
            self.stair_node = id;
        }
        for &c in &self.stair_cells {
            for (dx, dy) in [(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)] {
                focus.set(c.offset(dx, dy, 0), true);
            }
        }
        if self.focus == Focus::PoseStaircase && unplaced.is_empty() {
            // Only scaffolding left to remove: where a robot would stand to take a scaffold
            // away, the columns of its horizontal neighbours below its level, and the same
            // around those cells (to put them there).
            let mut ring: Vec<Cell> = (problem.scaffold_cells.iter().enumerate())
                .filter(|&(si, _)| self.layout.has_scaffold(key, si))
                .map(|(_, &c)| c)
                .collect();
            for _ in 0..2 {
                let mut next = Vec::new();
                for c in ring {
                    for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                        for z in 0..c.z {
                            let n = c.offset(dx, dy, z - c.z);
                            if problem.dims.contains(n) && !focus.is_filled(n) {
                                focus.set(n, true);
                                next.push(n);
                            }
                        }
                    }
                }
                ring = next;
            }
        }
        Some(focus)
    }

    fn remember(&mut self, id: u32, forests: Forests) {
        if self.options.forest_cache == 0 {
            return;
        }
        while self.forest_order.len() >= self.options.forest_cache {
            if let Some(old) = self.forest_order.pop_front() {
                self.forest_cache.remove(&old);
            }
        }
        self.forest_cache.insert(id, forests);
        self.forest_order.push_back(id);
    }

    fn run(&mut self, start: Instant, max_expansions: usize) -> Outcome {
        let root_key = self.stage.root.clone();
        self.offer(root_key, u32::MAX, 0, None);
        let budget = &self.options.budget;
        let mut check = 0u32;
        while let Some(Reverse((f, _, _, id))) = self.open.pop() {
            if self.nodes[id as usize].closed {
                continue;
            }
            // Every pop: one evaluation of the pose estimate can take milliseconds.
            if start.elapsed() > budget.time_limit {
                return Outcome::OutOfBudget(Limit::Time);
            }
            let key = self.key(id).to_vec();
            if !self.nodes[id as usize].evaluated {
                let occ = self.occupancy(&key);
                let node_h = self.heuristic(id, &key, &occ);
                let node = &mut self.nodes[id as usize];
                node.evaluated = true;
                let Some(h) = node_h else {
                    if self.stage.strict {
                        node.h = DEAD;
                    }
                    node.closed = true;
                    self.stats.dead_ends += 1;
                    continue;
                };
                node.h = h;
                let g = node.g;
                if self.bound.is_some_and(|b| g + h >= b) {
                    node.closed = true;
                    continue;
                }
                let real = self.priority(g, h);
                if real > f {
                    self.seq += 1;
                    self.open.push(Reverse((real, h, u32::MAX - self.seq, id)));
                    continue;
                }
            }
            self.nodes[id as usize].closed = true;
            if self.is_goal(&key) {
                return Outcome::Solved(self.path(id));
            }
            check += 1;
            if check.is_multiple_of(64) || self.nodes.len() > budget.max_nodes {
                let mem = self.memory_bytes();
                self.stats.peak_memory_bytes = self.stats.peak_memory_bytes.max(mem);
                if mem > budget.max_memory_bytes {
                    return Outcome::OutOfBudget(Limit::Memory);
                }
                if self.nodes.len() > budget.max_nodes {
                    return Outcome::OutOfBudget(Limit::Nodes);
                }
            }
            if self.stats.expanded >= max_expansions {
                return Outcome::OutOfBudget(Limit::Expansions);
            }
            self.stats.expanded += 1;
            self.expand(id, &key);
        }
        self.stats.peak_memory_bytes = self.stats.peak_memory_bytes.max(self.memory_bytes());
        Outcome::Infeasible
    }

    fn is_goal(&self, key: &[u64]) -> bool {
        let all_goal = (0..self.problem.goal.len())
            .all(|g| !self.stage.active[g] || Layout::get(key, self.layout.goal_bit(g)));
        let no_scaffold = !self.stage.clean
            || (0..self.problem.scaffold_cells.len()).all(|s| !self.layout.has_scaffold(key, s));
        let required = (self.stage.required.iter()).all(|&(s, _)| self.layout.has_scaffold(key, s));
        all_goal && no_scaffold && required
    }

    fn path(&self, mut id: u32) -> Vec<BlockAction> {
        let mut actions = Vec::new();
        while let Some(a) = self.nodes[id as usize].action {
            actions.push(a);
            id = self.nodes[id as usize].parent;
        }
        actions.reverse();
        resolve_scaffold_rotations(&mut actions);
        actions
    }

    fn expand(&mut self, id: u32, key: &[u64]) {
        let problem = self.problem;
        let occ = self.occupancy(key);
        let forests = self.forests(id);
        let g = self.nodes[id as usize].g + 1;
        let empty = &forests[problem.carry_slot(None)];
        let one = &forests[problem.carry_slot(Some(BlockLength::ONE))];
        let mut children: Vec<(Vec<u64>, BlockAction)> = Vec::new();

        // Goal ADDs, in goal order.
        for (gi, block) in problem.goal.iter().enumerate() {
            if !self.stage.active[gi]
                || Layout::get(key, self.layout.goal_bit(gi))
                || placeability(&occ, block).is_err()
            {
                continue;
            }
            let carried = &forests[problem.carry_slot(Some(block.length))];
            let mut after = occ.clone();
            after.set_block(block, true);
            let changed: Vec<Cell> = block.cells().collect();
            // A length-1 block may be placed with either rotation (the goal does not fix it).
            let handled = block.goal_alternatives().find(|b| {
                b.access_locations().iter().any(|&a| {
                    carried.contains(a)
                        && empty.reachable_after(&after, &changed, a, &mut self.scratch)
                })
            });
            if let Some(b) = handled {
                let mut child = key.to_vec();
                Layout::set(&mut child, self.layout.goal_bit(gi), true);
                children.push((child, BlockAction::Add(b)));
            }
        }

        // Scaffold REMOVEs, then ADDs.
        let focus = self.focus_cells(id, key, &occ);
        for (si, &cell) in problem.scaffold_cells.iter().enumerate() {
            let present = self.layout.has_scaffold(key, si);
            if !present && focus.as_ref().is_some_and(|f| !f.is_filled(cell)) {
                continue;
            }
            // The cheap rule checks first: only a candidate that passes them needs the world after.
            let probe = Block::new(BlockLength::ONE, Rotation::AlongX, cell);
            let allowed = if present {
                is_clear_above(&occ, &probe)
            } else {
                placeability(&occ, &probe).is_ok()
            };
            if !allowed {
                continue;
            }
            let mut feasible = [false; 2];
            let mut after = occ.clone();
            after.set(cell, !present);
            let changed = [cell];
            if present {
                for r in Rotation::BOTH {
                    if !Layout::get(key, self.layout.rot_bit(si, r)) {
                        continue;
                    }
                    let block = Block::new(BlockLength::ONE, r, cell);
                    feasible[r.code() as usize] = block.access_locations().iter().any(|&a| {
                        empty.contains(a)
                            && one.reachable_after(&after, &changed, a, &mut self.scratch)
                    });
                }
                if let Some(r) = Rotation::BOTH
                    .into_iter()
                    .find(|r| feasible[r.code() as usize])
                {
                    let mut child = key.to_vec();
                    Layout::set(&mut child, self.layout.rot_bit(si, Rotation::AlongX), false);
                    Layout::set(&mut child, self.layout.rot_bit(si, Rotation::AlongY), false);
                    children.push((
                        child,
                        BlockAction::Remove(Block::new(BlockLength::ONE, r, cell)),
                    ));
                }
            } else {
                for r in Rotation::BOTH {
                    let block = Block::new(BlockLength::ONE, r, cell);
                    feasible[r.code() as usize] = block.access_locations().iter().any(|&a| {
                        one.contains(a)
                            && empty.reachable_after(&after, &changed, a, &mut self.scratch)
                    });
                }
                if feasible.iter().any(|&f| f) {
                    let mut child = key.to_vec();
                    for r in Rotation::BOTH {
                        Layout::set(
                            &mut child,
                            self.layout.rot_bit(si, r),
                            feasible[r.code() as usize],
                        );
                    }
                    let r = if feasible[0] {
                        Rotation::AlongX
                    } else {
                        Rotation::AlongY
                    };
                    children.push((
                        child,
                        BlockAction::Add(Block::new(BlockLength::ONE, r, cell)),
                    ));
                }
            }
        }
        for (child, action) in children {
            self.offer(child, id, g, Some(action));
        }
    }
}

/// Marks the cone below a block's cells: at `dz` levels down, every in-world cell within Manhattan
/// distance `dz` of one of its cells (where a staircase to the block can stand).
fn mark_cone_below(cone: &mut Occupancy, block: &Block) {
    for c in block.cells() {
        for dz in 1..=c.z {
            for dx in -dz..=dz {
                let r = dz - dx.abs();
                for dy in -r..=r {
                    cone.set(c.offset(dx, dy, -dz), true);
                }
            }
        }
    }
}

/// Whether placed goal blocks (which stay forever) make `block` impossible to place: a goal cell
/// directly above it, or at each access location the robot's cell or its carried block's cells.
pub(crate) fn goal_blocks_forbid(placed_goal: &Occupancy, block: &Block) -> bool {
    if block.cells().any(|c| placed_goal.is_filled(c.above())) {
        return true;
    }
    let mut access = block.goal_alternatives().flat_map(|b| b.access_locations());
    access.all(|a| {
        !placed_goal.dims().contains(a.cell)
            || macc_world::robot_cells(a, Some(block.length)).any(|c| placed_goal.is_filled(c))
    })
}

/// A scaffold ADD records the first rotation its ADD allows; the matching REMOVE knows which
/// rotations both allow (the state keeps the ADD's options) and chose one. Give the ADD the
/// REMOVE's rotation, so both handle the same physical block.
fn resolve_scaffold_rotations(actions: &mut [BlockAction]) {
    for i in 0..actions.len() {
        if let BlockAction::Remove(removed) = actions[i]
            && let Some(j) = (0..i)
                .rev()
                .find(|&j| matches!(actions[j], BlockAction::Add(b) if b.centre == removed.centre))
        {
            actions[j] = BlockAction::Add(removed);
        }
    }
}
