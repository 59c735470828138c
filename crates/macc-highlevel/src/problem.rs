//! The search problem and what a search reports: the goal and its scaffold candidates
//! ([`Problem`]), how a search ended ([`Outcome`], [`Limit`]) and its counters
//! ([`SearchStats`]), with the goal-geometry helpers every part of the search shares.

use macc_world::{Block, BlockAction, BlockLength, Carry, Cell, Dims, Occupancy};

/// The limit that ended a search ([`Outcome::OutOfBudget`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Limit {
    /// The most states generated ([`crate::Budget::max_nodes`]).
    Nodes,
    /// A pass's own expansion budget (see [`crate::Pass`]).
    Expansions,
    /// The wall-clock limit ([`crate::Budget::time_limit`]).
    Time,
    /// The limit on the search's own tables ([`crate::Budget::max_memory_bytes`]).
    Memory,
}

/// Counters of one search.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct SearchStats {
    /// States expanded.
    pub expanded: usize,
    /// States generated (children offered to the frontier, duplicates included).
    pub generated: usize,
    /// Generated states already known.
    pub duplicates: usize,
    /// Closed states reopened at a lower cost.
    pub reopened: usize,
    /// Reachability forests updated incrementally from a parent's.
    pub forest_updates: usize,
    /// Reachability forests computed from scratch.
    pub forests_from_scratch: usize,
    /// Scaffold candidate cells of the problem ([`crate::Problem::scaffold_cells`]).
    pub scaffold_candidates: usize,
    /// Children dropped because some goal block can no longer be placed.
    pub dead_ends: usize,
    /// The largest estimated size of the search's own tables.
    pub peak_memory_bytes: usize,
    /// Wall-clock seconds from the start of the search to the end of its last pass.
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
    pub(crate) fn absorb(&mut self, pass: &SearchStats) {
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
    pub(crate) dims: Dims,
    pub(crate) goal: Vec<Block>,
    pub(crate) goal_occ: Occupancy,
    /// Cells where length-1 scaffolding may go.
    pub(crate) scaffold_cells: Vec<Cell>,
    /// The carried lengths whose reachability matters, `None` (empty-handed) first.
    pub(crate) carries: Vec<Carry>,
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

    /// The world's size.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// The goal blocks.
    pub fn goal(&self) -> &[Block] {
        &self.goal
    }

    /// The cells where a scaffold may stand: the cone of cells below the goal blocks.
    pub fn scaffold_cells(&self) -> &[Cell] {
        &self.scaffold_cells
    }

    pub(crate) fn carry_slot(&self, carry: Carry) -> usize {
        self.carries
            .iter()
            .position(|&c| c == carry)
            .expect("every needed carry has a slot")
    }
}

/// Marks the cone below a block's cells: at `dz` levels down, every in-world cell within Manhattan
/// distance `dz` of one of its cells (where a staircase to the block can stand).
pub(crate) fn mark_cone_below(cone: &mut Occupancy, block: &Block) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::Rotation;

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    #[test]
    fn scaffold_candidates_are_the_cone_below_the_goal_without_its_cells() {
        let dims = Dims::new(7, 7, 3).unwrap();
        let goal = [cube(3, 3, 0), cube(3, 3, 1), cube(3, 3, 2)];
        let problem = Problem::new(dims, &goal);
        // Level 1: the four neighbours of the column; level 0: the diamond of radius 2
        // around it, less the column's own cell.
        let level = |z| problem.scaffold_cells().iter().filter(|c| c.z == z).count();
        assert_eq!(level(2), 0);
        assert_eq!(level(1), 4);
        assert_eq!(level(0), 12);
        assert!(!problem.scaffold_cells().contains(&Cell::new(3, 3, 0)));
        // Empty-handed first, then cubes (scaffolds and the goal's own length).
        assert_eq!(problem.carries, vec![None, Some(BlockLength::ONE)]);
        assert_eq!(problem.carry_slot(Some(BlockLength::ONE)), 1);
    }

    #[test]
    fn placed_goal_blocks_forbid_a_block_under_them_or_walled_in() {
        let dims = Dims::new(5, 5, 2).unwrap();
        let mut placed = Occupancy::empty(dims);
        let target = cube(2, 2, 0);
        assert!(!goal_blocks_forbid(&placed, &target));
        placed.set(Cell::new(2, 2, 1), true);
        assert!(
            goal_blocks_forbid(&placed, &target),
            "a goal cell directly above"
        );
        let mut ring = Occupancy::empty(dims);
        for (x, y) in [(2, 1), (2, 3), (1, 2), (3, 2)] {
            ring.set(Cell::new(x, y, 0), true);
        }
        assert!(
            goal_blocks_forbid(&ring, &target),
            "every access location taken"
        );
    }

    #[test]
    fn scaffolds_left_counts_the_adds_without_their_removes() {
        let dims = Dims::new(6, 6, 3).unwrap();
        let goal = [cube(2, 2, 0), cube(2, 2, 1)];
        let problem = Problem::new(dims, &goal);
        let step = cube(2, 1, 0);
        let other = cube(1, 2, 0);
        let done = [BlockAction::Add(goal[0]), BlockAction::Add(step)];
        let seq = [
            BlockAction::Add(other),
            BlockAction::Add(goal[1]),
            BlockAction::Remove(step),
        ];
        assert_eq!(scaffolds_left(&problem, &done, &[]), 1);
        assert_eq!(scaffolds_left(&problem, &done, &seq), 1);
        assert_eq!(scaffolds_left(&problem, &[], &done), 1);
    }
}
