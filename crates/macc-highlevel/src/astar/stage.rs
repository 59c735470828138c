//! Where a search starts and what it must reach ([`Stage`]): the whole problem, or one stage
//! of a staged plan (see `crate::staged`).

use super::key::{Layout, layout};
use crate::problem::Problem;
use macc_world::{Block, BlockAction, BlockLength, Cell, Occupancy, Rotation};

/// Where a search starts and what it must reach: the whole problem, or one stage of a staged
/// plan (see `crate::staged`).
#[derive(Clone, Debug)]
pub(crate) struct Stage {
    /// The start state's key.
    pub(crate) root: Vec<u64>,
    /// The goal blocks this search may add; the goal is all of them present.
    pub(crate) active: Vec<bool>,
    /// Whether the goal also needs every scaffold removed.
    pub(crate) clean: bool,
    /// The cells of the goal blocks this stage ends with (the estimates count them as present).
    pub(crate) goal_occ: Occupancy,
    /// Scaffolds this stage must end with (a climb built on purpose, see
    /// [`Stage::requiring`]): index in [`Problem::scaffold_cells`], and the cube the estimates
    /// treat as an unplaced goal block until one is there.
    pub(crate) required: Vec<(usize, Block)>,
    /// Prunes the states that bury a scaffold under a placed goal block, and never reopens a
    /// dead end. Both are sound everywhere, but they change the order of every search (and so
    /// the sequences found); they hold only in the stages around a climb built on purpose
    /// ([`Stage::requiring`]), where a kept climb makes burying a scaffold likely (a cube put
    /// under a block's cell leaves the clean-up impossible), and the other searches stay as
    /// they are.
    pub(crate) strict: bool,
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

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::Dims;

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    #[test]
    fn a_stage_after_some_actions_starts_from_their_world() {
        let dims = Dims::new(6, 6, 3).unwrap();
        let goal = [cube(2, 2, 0), cube(2, 2, 1), cube(4, 4, 0)];
        let problem = Problem::new(dims, &goal);
        let layout = layout(&problem);
        let step = Block::new(BlockLength::ONE, Rotation::AlongY, Cell::new(2, 1, 0));
        let done = [BlockAction::Add(goal[0]), BlockAction::Add(step)];
        let stage = Stage::after(&problem, &done, vec![true, true, false], false);
        assert!(Layout::get(&stage.root, layout.goal_bit(0)));
        assert!(!Layout::get(&stage.root, layout.goal_bit(1)));
        let s = (problem.scaffold_cells.iter())
            .position(|&c| c == step.centre)
            .expect("the step is a scaffold candidate");
        // The kept scaffold may be removed with the rotation it was added with only.
        assert!(Layout::get(
            &stage.root,
            layout.rot_bit(s, Rotation::AlongY)
        ));
        assert!(!Layout::get(
            &stage.root,
            layout.rot_bit(s, Rotation::AlongX)
        ));
        // The estimates see the stage's own blocks and those already placed, not later ones.
        assert!(stage.goal_occ.is_filled(goal[1].centre));
        assert!(!stage.goal_occ.is_filled(goal[2].centre));
        assert!(!stage.strict && stage.required.is_empty());
        // The whole problem starts from the empty key.
        let whole = Stage::whole(&problem);
        assert!(whole.root.iter().all(|&w| w == 0) && whole.clean);
    }

    #[test]
    fn a_required_climb_counts_as_goal_cells_and_makes_the_stage_strict() {
        let dims = Dims::new(6, 6, 3).unwrap();
        let goal = [cube(2, 2, 0), cube(2, 2, 1)];
        let problem = Problem::new(dims, &goal);
        let climb = [Cell::new(2, 1, 0)];
        let stage = Stage::after(&problem, &[], vec![true, false], false)
            .requiring(&problem, &climb)
            .expect("a scaffold candidate");
        assert!(stage.strict);
        assert_eq!(stage.required.len(), 1);
        assert_eq!(stage.required[0].1.centre, climb[0]);
        assert!(stage.goal_occ.is_filled(climb[0]));
        // A cell outside the cone below the goal is no scaffold candidate.
        let far = [Cell::new(5, 5, 0)];
        assert!(
            Stage::after(&problem, &[], vec![true, false], false)
                .requiring(&problem, &far)
                .is_none()
        );
    }
}
