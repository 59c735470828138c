//! Where a pass of the A* core offers scaffold ADDs in a state ([`crate::Focus`]): on the
//! staircases its estimate counts, in the unplaced blocks' cones, or everywhere.

use super::Search;
use crate::heuristics::pose_staircase;
use crate::options::Focus;
use crate::problem::mark_cone_below;
use macc_world::{Cell, Occupancy};

impl Search<'_> {
    /// In the focused pass, the cells where scaffold ADDs are offered: the cubes of the staircases
    /// the estimate counts, and their horizontal neighbours (another side of the same climb).
    pub(super) fn focus_cells(
        &mut self,
        id: u32,
        key: &[u64],
        occ: &Occupancy,
    ) -> Option<Occupancy> {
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
}
