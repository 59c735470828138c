//! The A* core: one pass over world states whose edges are executable abstract ADD/REMOVE
//! actions ([`run_pass`]), with exact duplicate detection over the state key, lazy
//! evaluation of children, and node, time and memory budgets.

mod evaluate;
mod focus;
mod forests;
mod key;
mod stage;

pub(crate) use stage::Stage;

use crate::heuristics::{Heuristic, StaircaseEstimator, for_kind};
use crate::options::{Focus, Pass, SearchMode, SearchOptions};
use crate::problem::{Limit, Outcome, Problem, SearchStats};
use crate::reach::{ReachForest, ReachScratch};
use hashbrown::HashTable;
use key::{Layout, layout};
use macc_world::{
    Block, BlockAction, BlockLength, Cell, Occupancy, Rotation, is_clear_above, placeability,
};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, VecDeque};
use std::hash::{BuildHasher, Hasher};
use std::rc::Rc;
use std::time::Instant;

/// The estimate of an evaluated dead end (see `Search::evaluate`).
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
    /// The column estimate of the focus on the estimate's staircases, when the pass's own
    /// estimate does not record them.
    estimator: StaircaseEstimator,
    /// The staircase cells the estimate counted for node `stair_node` (its last evaluation),
    /// reused for the focus when that node is expanded.
    stair_cells: Vec<Cell>,
    stair_node: u32,
    /// Where scaffold ADDs are offered in this pass.
    focus: Focus,
    /// Only sequences shorter than this are of interest (the improvement pass).
    bound: Option<u32>,
    /// Where this search starts and what it must reach.
    stage: &'a Stage,
    mode: SearchMode,
    heuristic: Box<dyn Heuristic>,
    stats: SearchStats,
    seq: u32,
    /// Children enter the open list with the parent's estimate (greedy passes): the parent's
    /// children are then evaluated one at a time until one improves on it, instead of all.
    lazy: bool,
}

/// One pass of the A* core over `stage` of `problem`: its focus, estimate, mode and expansion
/// budget from `pass`, the node, time and memory budgets from `options` (the time counted
/// from `start`); with a `bound`, only sequences whose cost (actions and the scaffolds'
/// REMOVEs to come) is below it are of interest. Deterministic.
pub(crate) fn run_pass(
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
        heuristic: for_kind(pass.heuristic.unwrap_or(options.heuristic)),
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
        frontier_priority(self.mode, g, h)
    }

    /// Adds a new state to the frontier, or lowers the cost of a known one (reopening it when
    /// it was closed).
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
                        match self.evaluate(self.nodes.len() as u32, &key, &occ) {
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
                let node_h = self.evaluate(id, &key, &occ);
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

/// The frontier's order key of a state with cost `g` and estimate `h` under `mode`, in
/// thousandths (so that weighted passes order by their real-valued `f`); lower comes first.
fn frontier_priority(mode: SearchMode, g: u32, h: u32) -> u64 {
    match mode {
        SearchMode::AStar => (g + h) as u64 * 1000,
        SearchMode::Weighted(w) => ((g as f64 + w * h as f64) * 1000.0) as u64,
        SearchMode::Greedy => h as u64 * 1000,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::HeuristicKind;
    use macc_world::{Dims, World, shortest_trip};

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    fn pass(heuristic: HeuristicKind, mode: SearchMode) -> Pass {
        Pass {
            focus: Focus::Everywhere,
            heuristic: Some(heuristic),
            mode,
            max_expansions: usize::MAX,
        }
    }

    /// Runs one pass over the whole of `goal`.
    fn one_pass(dims: Dims, goal: &[Block], pass: &Pass) -> (Outcome, SearchStats) {
        let problem = Problem::new(dims, goal);
        let stage = Stage::whole(&problem);
        let options = SearchOptions::default();
        run_pass(&problem, &options, pass, Instant::now(), None, &stage)
    }

    /// Every action of `actions` has a trip in the world the ones before it leave.
    fn executable(dims: Dims, actions: &[BlockAction]) -> bool {
        let mut world = World::empty(dims);
        actions
            .iter()
            .all(|a| shortest_trip(&world, *a).is_ok() && world.apply(a).is_ok())
    }

    #[test]
    fn priorities_follow_the_mode() {
        assert_eq!(frontier_priority(SearchMode::AStar, 3, 4), 7000);
        assert_eq!(frontier_priority(SearchMode::Greedy, 3, 4), 4000);
        assert_eq!(frontier_priority(SearchMode::Weighted(1.5), 3, 4), 9000);
        // Weighted by 1 is A*.
        assert_eq!(
            frontier_priority(SearchMode::Weighted(1.0), 5, 2),
            frontier_priority(SearchMode::AStar, 5, 2)
        );
    }

    #[test]
    fn a_star_finds_the_shortest_sequence_with_every_admissible_estimate() {
        // A two-cube tower: its top needs a step, added and removed: 4 actions.
        let dims = Dims::new(6, 6, 3).unwrap();
        let goal = [cube(2, 2, 0), cube(2, 2, 1)];
        for heuristic in [
            HeuristicKind::Zero,
            HeuristicKind::Paper,
            HeuristicKind::Staircase,
        ] {
            let (outcome, stats) = one_pass(dims, &goal, &pass(heuristic, SearchMode::AStar));
            let Outcome::Solved(actions) = outcome else {
                panic!("{heuristic:?}: {outcome:?}");
            };
            assert_eq!(actions.len(), 4, "{heuristic:?}: {actions:?}");
            assert!(executable(dims, &actions), "{heuristic:?}: {actions:?}");
            assert!(stats.expanded > 0 && stats.generated >= stats.expanded);
        }
    }

    #[test]
    fn an_unbuildable_goal_is_infeasible_and_a_budget_ends_the_pass() {
        // A long block along y is handled from its x sides, which a world one cell wide does
        // not have: the start state is a dead end, and nothing is reachable.
        let dims = Dims::new(1, 5, 2).unwrap();
        let long = Block::new(BlockLength::THREE, Rotation::AlongY, Cell::new(0, 2, 0));
        let (outcome, stats) = one_pass(
            dims,
            &[long],
            &pass(HeuristicKind::Staircase, SearchMode::AStar),
        );
        assert_eq!(outcome, Outcome::Infeasible);
        assert_eq!(stats.expanded, 0);
        let goal = [cube(2, 2, 0), cube(2, 2, 1)];
        let capped = Pass {
            max_expansions: 1,
            ..pass(HeuristicKind::Zero, SearchMode::AStar)
        };
        let (outcome, stats) = one_pass(Dims::new(6, 6, 3).unwrap(), &goal, &capped);
        assert_eq!(outcome, Outcome::OutOfBudget(Limit::Expansions));
        assert_eq!(stats.expanded, 1);
    }

    #[test]
    fn a_bound_prunes_every_sequence_at_least_that_long() {
        let dims = Dims::new(6, 6, 3).unwrap();
        let goal = [cube(2, 2, 0), cube(2, 2, 1)];
        let problem = Problem::new(dims, &goal);
        let stage = Stage::whole(&problem);
        let options = SearchOptions::default();
        let pass = pass(HeuristicKind::Staircase, SearchMode::AStar);
        // Nothing shorter than the shortest (4 actions) exists: the bounded space is empty.
        let (outcome, _) = run_pass(&problem, &options, &pass, Instant::now(), Some(4), &stage);
        assert_eq!(outcome, Outcome::Infeasible);
        let (outcome, _) = run_pass(&problem, &options, &pass, Instant::now(), Some(5), &stage);
        assert!(matches!(outcome, Outcome::Solved(a) if a.len() == 4));
    }

    #[test]
    fn a_scaffold_add_takes_the_rotation_its_remove_chose() {
        let at = Cell::new(1, 1, 0);
        let x = Block::new(BlockLength::ONE, Rotation::AlongX, at);
        let y = Block::new(BlockLength::ONE, Rotation::AlongY, at);
        let goal = cube(3, 3, 0);
        let mut actions = vec![
            BlockAction::Add(x),
            BlockAction::Add(goal),
            BlockAction::Remove(y),
        ];
        resolve_scaffold_rotations(&mut actions);
        assert_eq!(
            actions,
            vec![
                BlockAction::Add(y),
                BlockAction::Add(goal),
                BlockAction::Remove(y)
            ]
        );
    }
}
