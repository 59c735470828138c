//! The independent checker of the paper's rules. It shares no code with the planner: it replays
//! the operations on its own unbounded height grid and recomputes reachability from scratch.
//!
//! The rules (Kumar, Jung & Koenig 2014, "Problem Formulation", with footnotes 3–5):
//! - The world is an unbounded grid of towers; every cell not yet built on is ground, a tower of
//!   height 0. It starts empty; blocks come from an unlimited reservoir outside the site.
//! - **Reachable top**: the robot starts on the ground far from the structure and drives forward
//!   onto a 4-neighbour (never diagonally) whose height differs by at most 1 from its own. The top
//!   of a tower is reachable iff some such route leads from the ground outside the structure to it.
//! - **Add** a block on the tower at `c` of height `h`: some 4-neighbour of `c` has height `h` and a
//!   reachable top (the robot stands there at level `h` and puts the block in front of it). Ground
//!   next to the structure counts, so a height-0 tower at the edge can always be started.
//! - **Remove** the top block of the tower at `c` of height `h ≥ 1`: some 4-neighbour of `c` has
//!   height `h − 1` and a reachable top.
//! - An operation names its block: an addition at `(x, y, z)` needs `z = h`, a removal `z = h − 1`.
//! - The final state equals the goal: the goal's heights inside its matrix, ground everywhere else
//!   (ramps built outside the matrix must be gone).
//!
//! [`check_plan_strict`] adds one rule the paper leaves implicit: the robot must be able to drive
//! home afterwards, i.e. the neighbour it stood on is still reachable after the operation.

use serde::Serialize;
use thiserror::Error;

use crate::{Heightmap, OpKind, Operation, TreePlan};

/// The rule an operation (or the final state) broke.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Error)]
#[serde(tag = "rule", rename_all = "snake_case")]
pub enum Rule {
    /// Addition with no 4-neighbour of equal height whose top is reachable.
    #[error("no 4-neighbour of height {height} has a reachable top (needed to add a block)")]
    AddNeedsLevelReachableNeighbour {
        /// Height of the tower before the addition.
        height: u32,
    },
    /// Removal with no 4-neighbour one lower whose top is reachable.
    #[error("no 4-neighbour of height {needed} has a reachable top (needed to remove a block)")]
    RemoveNeedsLowerReachableNeighbour {
        /// Height such a neighbour needs.
        needed: u32,
    },
    /// Removal from a tower of height 0.
    #[error("the tower is empty: nothing to remove")]
    RemoveFromGround,
    /// The operation's level does not match the tower.
    #[error("the operation's level z = {z} does not match the tower of height {height}")]
    WrongLevel {
        /// Level named by the operation.
        z: u32,
        /// Height of the tower before the operation.
        height: u32,
    },
    /// Strict rule: every neighbour the robot could have stood on is cut off after the operation.
    #[error("the robot cannot drive home after the operation")]
    StrandedAfterOperation,
    /// The final state differs from the goal.
    #[error("final height at ({x}, {y}) is {actual}, the goal is {expected}")]
    FinalMismatch {
        /// Row.
        x: i64,
        /// Column.
        y: i64,
        /// Goal height (0 outside the matrix).
        expected: u32,
        /// Height reached.
        actual: u32,
    },
    /// The plan's counts disagree with its operations.
    #[error(
        "the plan claims {claimed_additions} additions and {claimed_removals} removals, its operations have {additions} and {removals}"
    )]
    CountMismatch {
        /// Additions claimed.
        claimed_additions: usize,
        /// Removals claimed.
        claimed_removals: usize,
        /// Additions counted.
        additions: usize,
        /// Removals counted.
        removals: usize,
    },
}

/// The first rule violation of a plan.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Error)]
#[error("step {step}{}: {rule}", .operation.map(|o| format!(" ({o})")).unwrap_or_default())]
pub struct RuleViolation {
    /// Index of the offending operation, or the number of operations for a final-state problem.
    pub step: usize,
    /// The offending operation, `None` for a final-state or count problem.
    pub operation: Option<Operation>,
    /// The rule broken.
    pub rule: Rule,
}

/// What the checker measured on a valid plan.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct CheckReport {
    /// Operations replayed.
    pub operations: usize,
    /// Additions counted.
    pub additions: usize,
    /// Removals counted.
    pub removals: usize,
    /// Tallest tower at any time.
    pub max_height: u32,
    /// Bounding box `(min_x, min_y, max_x, max_y)` of the cells operated on, `None` for no
    /// operation.
    pub footprint: Option<(i64, i64, i64, i64)>,
    /// Whether every operation lies inside the goal's matrix.
    pub within_goal: bool,
    /// The rules the plan was checked against.
    pub rules: CheckedRules,
}

/// The rules a check applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CheckedRules {
    /// The paper's rules.
    Paper,
    /// The paper's rules and the return rule: after every operation the robot can drive home
    /// ([`check_plan_strict`]).
    PaperAndReturn,
}

/// Checks a plan against the paper's rules and the goal; returns the first violation.
pub fn check_plan(goal: &Heightmap, plan: &TreePlan) -> Result<CheckReport, RuleViolation> {
    check_claimed(goal, plan, CheckedRules::Paper)
}

/// As [`check_plan`], and the robot must also be able to drive home after every operation.
pub fn check_plan_strict(goal: &Heightmap, plan: &TreePlan) -> Result<CheckReport, RuleViolation> {
    check_claimed(goal, plan, CheckedRules::PaperAndReturn)
}

fn check_claimed(
    goal: &Heightmap,
    plan: &TreePlan,
    rules: CheckedRules,
) -> Result<CheckReport, RuleViolation> {
    let report = check_operations(goal, &plan.operations, rules)?;
    if report.additions != plan.additions || report.removals != plan.removals {
        return Err(RuleViolation {
            step: plan.operations.len(),
            operation: None,
            rule: Rule::CountMismatch {
                claimed_additions: plan.additions,
                claimed_removals: plan.removals,
                additions: report.additions,
                removals: report.removals,
            },
        });
    }
    Ok(report)
}

/// Checks a bare sequence of operations from the empty world to `goal`.
pub fn check_operations(
    goal: &Heightmap,
    operations: &[Operation],
    rules: CheckedRules,
) -> Result<CheckReport, RuleViolation> {
    let mut world = World::around(goal, operations);
    replay(&mut world, goal, operations, rules)
}

/// Replays `operations` on `world` (whose frame must be ground and untouched by them) and
/// compares the end state with `goal`.
fn replay(
    world: &mut World,
    goal: &Heightmap,
    operations: &[Operation],
    rules: CheckedRules,
) -> Result<CheckReport, RuleViolation> {
    let mut additions = 0;
    let mut removals = 0;
    let mut max_height = 0;
    let mut footprint: Option<(i64, i64, i64, i64)> = None;
    let mut within_goal = true;
    let mut reach = world.reachable();
    for (step, op) in operations.iter().enumerate() {
        let fail = |rule| RuleViolation {
            step,
            operation: Some(*op),
            rule,
        };
        let (x, y) = (i64::from(op.x), i64::from(op.y));
        let cell = world.index(x, y);
        let height = world.heights[cell];
        let stand_height = match op.kind {
            OpKind::Add => {
                if op.z != height {
                    return Err(fail(Rule::WrongLevel { z: op.z, height }));
                }
                height
            }
            OpKind::Remove => {
                if height == 0 {
                    return Err(fail(Rule::RemoveFromGround));
                }
                if op.z + 1 != height {
                    return Err(fail(Rule::WrongLevel { z: op.z, height }));
                }
                height - 1
            }
        };
        let stands: Vec<usize> = world
            .neighbours(cell)
            .into_iter()
            .filter(|&n| world.heights[n] == stand_height && reach[n])
            .collect();
        if stands.is_empty() {
            return Err(fail(match op.kind {
                OpKind::Add => Rule::AddNeedsLevelReachableNeighbour { height },
                OpKind::Remove => Rule::RemoveNeedsLowerReachableNeighbour {
                    needed: stand_height,
                },
            }));
        }
        match op.kind {
            OpKind::Add => {
                world.heights[cell] += 1;
                additions += 1;
            }
            OpKind::Remove => {
                world.heights[cell] -= 1;
                removals += 1;
            }
        }
        max_height = max_height.max(world.heights[cell]);
        footprint = Some(match footprint {
            None => (x, y, x, y),
            Some((a, b, c, d)) => (a.min(x), b.min(y), c.max(x), d.max(y)),
        });
        within_goal &= goal.get_signed(x, y).is_some();
        reach = world.reachable();
        if rules == CheckedRules::PaperAndReturn && !stands.iter().any(|&n| reach[n]) {
            return Err(fail(Rule::StrandedAfterOperation));
        }
    }
    for (cell, &actual) in world.heights.iter().enumerate() {
        let (x, y) = world.coordinates(cell);
        let expected = goal.height_or_ground(x, y);
        if actual != expected {
            return Err(RuleViolation {
                step: operations.len(),
                operation: None,
                rule: Rule::FinalMismatch {
                    x,
                    y,
                    expected,
                    actual,
                },
            });
        }
    }
    Ok(CheckReport {
        operations: operations.len(),
        additions,
        removals,
        max_height,
        footprint,
        within_goal,
        rules,
    })
}

/// A finite window of the unbounded world: the goal's matrix and every cell operated on, with a
/// frame of one ground cell around, which no operation touches and so stays ground: the robot's
/// entry from the outside ground.
struct World {
    x0: i64,
    y0: i64,
    rows: usize,
    cols: usize,
    heights: Vec<u32>,
}

impl World {
    fn around(goal: &Heightmap, operations: &[Operation]) -> Self {
        let (mut x_min, mut y_min) = (0i64, 0i64);
        let (mut x_max, mut y_max) = (goal.rows() as i64 - 1, goal.cols() as i64 - 1);
        for op in operations {
            x_min = x_min.min(i64::from(op.x));
            x_max = x_max.max(i64::from(op.x));
            y_min = y_min.min(i64::from(op.y));
            y_max = y_max.max(i64::from(op.y));
        }
        let (x0, y0) = (x_min - 1, y_min - 1);
        let rows = (x_max + 2 - x0) as usize;
        let cols = (y_max + 2 - y0) as usize;
        Self {
            x0,
            y0,
            rows,
            cols,
            heights: vec![0; rows * cols],
        }
    }

    fn index(&self, x: i64, y: i64) -> usize {
        (x - self.x0) as usize * self.cols + (y - self.y0) as usize
    }

    fn coordinates(&self, cell: usize) -> (i64, i64) {
        (
            (cell / self.cols) as i64 + self.x0,
            (cell % self.cols) as i64 + self.y0,
        )
    }

    fn neighbours(&self, cell: usize) -> Vec<usize> {
        let (r, c) = (cell / self.cols, cell % self.cols);
        let mut out = Vec::with_capacity(4);
        if r > 0 {
            out.push(cell - self.cols);
        }
        if r + 1 < self.rows {
            out.push(cell + self.cols);
        }
        if c > 0 {
            out.push(cell - 1);
        }
        if c + 1 < self.cols {
            out.push(cell + 1);
        }
        out
    }

    /// Cells whose top the robot reaches from the ground outside the window (flood fill from the
    /// window's frame, which is ground and touches the outside).
    fn reachable(&self) -> Vec<bool> {
        let mut seen = vec![false; self.heights.len()];
        let mut queue = Vec::new();
        for (cell, (mark, &height)) in seen.iter_mut().zip(&self.heights).enumerate() {
            let (r, c) = (cell / self.cols, cell % self.cols);
            if (r == 0 || c == 0 || r + 1 == self.rows || c + 1 == self.cols) && height == 0 {
                *mark = true;
                queue.push(cell);
            }
        }
        while let Some(cell) = queue.pop() {
            let h = self.heights[cell];
            for n in self.neighbours(cell) {
                if !seen[n] && self.heights[n].abs_diff(h) <= 1 {
                    seen[n] = true;
                    queue.push(n);
                }
            }
        }
        seen
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn add(x: i32, y: i32, z: u32) -> Operation {
        Operation {
            kind: OpKind::Add,
            x,
            y,
            z,
        }
    }

    fn remove(x: i32, y: i32, z: u32) -> Operation {
        Operation {
            kind: OpKind::Remove,
            x,
            y,
            z,
        }
    }

    #[test]
    fn a_ramp_plan_passes() {
        let goal = Heightmap::parse("0 2\n").unwrap();
        let ops = [add(0, 1, 0), add(0, 0, 0), add(0, 1, 1), remove(0, 0, 0)];
        let report = check_operations(&goal, &ops, CheckedRules::PaperAndReturn).unwrap();
        assert_eq!((report.additions, report.removals), (3, 1));
        assert_eq!(report.max_height, 2);
        assert!(report.within_goal);
        assert_eq!(report.footprint, Some((0, 0, 0, 1)));
    }

    #[test]
    fn adding_needs_a_level_reachable_neighbour() {
        // Height 1 to 2 with only ground around: no neighbour of height 1.
        let goal = Heightmap::parse("2\n").unwrap();
        let err = check_operations(&goal, &[add(0, 0, 0), add(0, 0, 1)], CheckedRules::Paper)
            .unwrap_err();
        assert_eq!(err.step, 1);
        assert_eq!(
            err.rule,
            Rule::AddNeedsLevelReachableNeighbour { height: 1 }
        );
        assert_eq!(
            err.to_string(),
            "step 1 (add (0, 0, 1)): no 4-neighbour of height 1 has a reachable top (needed to add a block)"
        );
    }

    #[test]
    fn enclosed_cells_are_not_reachable() {
        // A ring of height-2 towers around (1,1): the ground inside is cut off, so nothing can be
        // added at (1,1) from inside; ops outside the goal build the ring via a ramp at (-1, 0).
        let goal = Heightmap::parse("2 2 2\n2 1 2\n2 2 2\n").unwrap();
        let mut ops = Vec::new();
        // First layer everywhere but the centre, from outside.
        for (x, y) in [
            (0, 0),
            (0, 1),
            (0, 2),
            (1, 2),
            (2, 2),
            (2, 1),
            (2, 0),
            (1, 0),
        ] {
            ops.push(add(x, y, 0));
        }
        // The second layer needs neighbours of height 1: go round the ring, with ramp blocks
        // outside the goal at (-1, 0) and (3, 0) for the first and the last tower.
        ops.push(add(-1, 0, 0));
        ops.push(add(3, 0, 0));
        for (x, y) in [
            (0, 0),
            (0, 1),
            (0, 2),
            (1, 2),
            (2, 2),
            (2, 1),
            (1, 0),
            (2, 0),
        ] {
            ops.push(add(x, y, 1));
        }
        ops.push(remove(-1, 0, 0));
        ops.push(remove(3, 0, 0));
        // Centre now enclosed at ground level by height-2 walls: unreachable.
        ops.push(add(1, 1, 0));
        let err = check_operations(&goal, &ops, CheckedRules::Paper).unwrap_err();
        assert_eq!(err.step, ops.len() - 1);
        assert_eq!(
            err.rule,
            Rule::AddNeedsLevelReachableNeighbour { height: 0 }
        );
    }

    #[test]
    fn removals_need_a_lower_neighbour_and_final_state_must_match() {
        let goal = Heightmap::parse("1 0\n").unwrap();
        let err = check_operations(&goal, &[remove(0, 0, 0)], CheckedRules::Paper).unwrap_err();
        assert_eq!(err.rule, Rule::RemoveFromGround);
        let err = check_operations(&goal, &[add(0, 0, 1)], CheckedRules::Paper).unwrap_err();
        assert_eq!(err.rule, Rule::WrongLevel { z: 1, height: 0 });
        let err = check_operations(&goal, &[add(0, 0, 0), add(0, 5, 0)], CheckedRules::Paper)
            .unwrap_err();
        assert_eq!(
            err.rule,
            Rule::FinalMismatch {
                x: 0,
                y: 5,
                expected: 0,
                actual: 1
            }
        );
        // A removal from height 2 needs a neighbour of height 1.
        let goal = Heightmap::parse("1 0 0\n").unwrap();
        let ops = [add(0, 1, 0), add(0, 0, 0), add(0, 1, 1), remove(0, 1, 1)];
        let err = check_operations(&goal, &ops, CheckedRules::Paper).unwrap_err();
        assert_eq!(err.step, 4);
        // (0,0) has height 1: the removal from (0,1) at height 2 is fine; it then fails at the
        // end since (0,1) still holds one block.
        assert!(
            matches!(err.rule, Rule::FinalMismatch { x: 0, y: 1, .. }),
            "{err}"
        );
        let ops = [
            add(0, 1, 0),
            add(0, 0, 0),
            add(0, 1, 1),
            remove(0, 0, 0),
            remove(0, 1, 1),
        ];
        let err = check_operations(&goal, &ops, CheckedRules::Paper).unwrap_err();
        assert_eq!(err.step, 4);
        assert_eq!(
            err.rule,
            Rule::RemoveNeedsLowerReachableNeighbour { needed: 1 }
        );
    }

    #[test]
    fn strict_rule_catches_a_stranded_robot() {
        // The robot reaches n = (1,1) of height 1 only through c = (0,1) of height 1, next to the
        // ground; the 3-high towers are out of reach. Raising c while standing on n is allowed by
        // the paper's rule, but c then stands 2 above the ground and n is cut off.
        #[rustfmt::skip]
        let start = vec![
            0, 0, 0, 0, 0,
            0, 3, 1, 3, 0,
            0, 3, 1, 3, 0,
            0, 3, 3, 3, 0,
            0, 0, 0, 0, 0,
        ];
        let goal = Heightmap::parse("3 2 3\n3 1 3\n3 3 3\n").unwrap();
        let world = World {
            x0: -1,
            y0: -1,
            rows: 5,
            cols: 5,
            heights: start,
        };
        let ops = [add(0, 1, 1)];
        let report = replay(&mut world_clone(&world), &goal, &ops, CheckedRules::Paper).unwrap();
        assert_eq!(report.additions, 1);
        let err = replay(
            &mut world_clone(&world),
            &goal,
            &ops,
            CheckedRules::PaperAndReturn,
        )
        .unwrap_err();
        assert_eq!(err.step, 0);
        assert_eq!(err.rule, Rule::StrandedAfterOperation);
    }

    fn world_clone(world: &World) -> World {
        World {
            x0: world.x0,
            y0: world.y0,
            rows: world.rows,
            cols: world.cols,
            heights: world.heights.clone(),
        }
    }
}
