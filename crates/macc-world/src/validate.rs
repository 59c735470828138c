//! The independent plan validator (RULES.md §4).
//!
//! It replays a multi-robot plan step by step. Every action is checked against the world before
//! the step (`W_t`); the step's block actions are applied to make `W_{t+1}`; every end state and
//! turning square is checked against both worlds; support, robot-robot occupancy and swept cells
//! are checked after each step; at the end every robot must be at the depot and the world must
//! be the goal. It uses only the rule functions of this crate, never planner code.

use crate::geometry::{Block, Cell};
use crate::plan::Plan;
use crate::profile::Profile;
use crate::rules::{Action, RobotState, Rule, legality, swept_cells, turn_is_clear};
use crate::world::World;
use serde::Serialize;
use std::fmt;

/// A valid plan's figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct ValidationReport {
    /// The step after which the last robot is back at the depot.
    pub makespan: usize,
    /// The sum of costs in the profile's convention (RULES.md: non-wait actions of all robots;
    /// see [`Profile::sum_of_costs`]).
    pub sum_of_costs: u64,
    /// Robots that enter the world at least once.
    pub robots_used: usize,
}

/// The first rule a plan breaks.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Violation {
    /// The step `t` (from `W_t` to `W_{t+1}`); for end-of-plan rules, the plan's length.
    pub step: usize,
    /// The robot at fault (the first of two, for collisions), if one is.
    pub robot: Option<usize>,
    /// The robot's action in that step, if any.
    pub action: Option<Action>,
    /// The other robot of a collision.
    pub other_robot: Option<usize>,
    /// The rule broken.
    pub rule: Rule,
    /// More about the violation: the cell or block concerned.
    pub detail: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "step {}", self.step)?;
        if let Some(r) = self.robot {
            write!(f, ", robot {r}")?;
        }
        if let Some(o) = self.other_robot {
            write!(f, " and robot {o}")?;
        }
        if let Some(a) = &self.action {
            write!(f, ", action `{a}`")?;
        }
        write!(f, ": {}", self.rule)?;
        if !self.detail.is_empty() {
            write!(f, " ({})", self.detail)?;
        }
        Ok(())
    }
}

impl std::error::Error for Violation {}

/// Replays `plan` from `start` (normally the empty world of the goal's size) and checks that it
/// ends in `goal`, under RULES.md's rules. Returns the plan's figures, or the first violation.
pub fn validate(start: &World, goal: &[Block], plan: &Plan) -> Result<ValidationReport, Violation> {
    validate_in(Profile::Cuboid, start, goal, plan)
}

/// [`validate`] under a rules profile. Under [`Profile::Macc2020`] the start and goal must be
/// allowed by the profile (cubes off the outer ring; otherwise the violation is reported at step
/// 0), cubes are compared without their rotation, and the sum of costs is the profile's.
pub fn validate_in(
    profile: Profile,
    start: &World,
    goal: &[Block],
    plan: &Plan,
) -> Result<ValidationReport, Violation> {
    let dims = start.dims();
    let start_blocks: Vec<Block> = start.blocks().map(|b| profile.canonical(*b)).collect();
    for (what, blocks) in [("start", start_blocks.as_slice()), ("goal", goal)] {
        if let Err((i, rule)) = profile.check_structure(dims, blocks) {
            return Err(Violation {
                step: 0,
                robot: None,
                action: None,
                other_robot: None,
                rule,
                detail: format!("{what} block {i} {}", blocks[i]),
            });
        }
    }
    let start = &World::with_blocks(dims, start_blocks).map_err(|e| Violation {
        step: 0,
        robot: None,
        action: None,
        other_robot: None,
        rule: Rule::TargetOccupied,
        detail: e.to_string(),
    })?;
    let robots = plan.robots.len();
    let steps = plan
        .robots
        .iter()
        .map(|r| r.actions.len())
        .max()
        .unwrap_or(0);
    let mut world = start.clone();
    let mut states = vec![RobotState::Depot; robots];
    let violation = |step, robot, action, rule, detail: String| Violation {
        step,
        robot,
        action,
        other_robot: None,
        rule,
        detail,
    };

    // Per in-world cell, the robot whose cells (of one set of step 5) hold it.
    let mut owner: Vec<Option<usize>> = vec![None; start.dims().cell_count()];
    let dims = start.dims();
    // Buffers reused from step to step: long plans have many steps and robots.
    let mut actions: Vec<Action> = Vec::with_capacity(robots);
    let mut ends: Vec<RobotState> = Vec::with_capacity(robots);
    let mut cells: Vec<Cell> = Vec::new();
    let mut touched: Vec<usize> = Vec::new();
    for t in 0..steps {
        actions.clear();
        actions.extend(
            plan.robots
                .iter()
                .map(|r| r.actions.get(t).copied().unwrap_or(Action::Wait)),
        );

        // 1. Each action against W_t.
        ends.clear();
        for (i, action) in actions.iter().enumerate() {
            let has = |b: &Block| world.contains(&profile.canonical(*b));
            let end = profile
                .apply_action(world.occupancy(), has, states[i], action)
                .map_err(|rule| violation(t, Some(i), Some(*action), rule, String::new()))?;
            ends.push(end);
        }

        // 2. W_{t+1}: every block action of the step, in robot order. A step without one
        // leaves the world as it is (most steps of a long plan): then W_{t+1} = W_t, and
        // support, unchanged, needs no new check.
        let changes = actions
            .iter()
            .any(|a| matches!(a, Action::Place(_) | Action::Pickup(_)));
        let next = if changes {
            let mut next = world.clone();
            for (i, action) in actions.iter().enumerate() {
                let result = match action {
                    Action::Place(b) => next.add(profile.canonical(*b)),
                    Action::Pickup(b) => next.remove(&profile.canonical(*b)),
                    _ => Ok(()),
                };
                if let Err(e) = result {
                    return Err(violation(
                        t,
                        Some(i),
                        Some(*action),
                        Rule::SimultaneousBlockConflict,
                        e.to_string(),
                    ));
                }
            }
            Some(next)
        } else {
            None
        };
        let worlds: &[&World] = match &next {
            Some(next) => &[&world, next],
            None => &[&world],
        };

        // 3. End states and turning squares against W_t and W_{t+1}.
        for (i, action) in actions.iter().enumerate() {
            for w in worlds {
                if let RobotState::InWorld { pose, carry } = ends[i] {
                    legality(w.occupancy(), pose, carry).map_err(|rule| {
                        violation(
                            t,
                            Some(i),
                            Some(*action),
                            rule,
                            format!("end state at {pose}"),
                        )
                    })?;
                }
                if let (Action::Turn, RobotState::InWorld { pose, carry }) = (action, states[i])
                    && !turn_is_clear(w.occupancy(), pose, carry)
                {
                    return Err(violation(
                        t,
                        Some(i),
                        Some(*action),
                        Rule::TurnSquareBlocked,
                        format!("at {pose}"),
                    ));
                }
            }
        }

        // 4. Support after the step.
        if let Some(b) = next.as_ref().and_then(|n| n.unsupported_blocks().next()) {
            let robot = actions
                .iter()
                .position(|a| matches!(a, Action::Pickup(_) | Action::Place(_)));
            return Err(violation(
                t,
                robot,
                robot.map(|r| actions[r]),
                Rule::UnsupportedAfterStep,
                format!("block {b}"),
            ));
        }

        // 5. Robot-robot: occupancy at t+1, then the swept cells of step t. A robot that stays
        // at the depot has neither.
        for rule in [Rule::RobotCollision, Rule::SweptCollision] {
            for i in 0..robots {
                if states[i] == RobotState::Depot && ends[i] == RobotState::Depot {
                    continue;
                }
                cells.clear();
                match rule {
                    Rule::RobotCollision => cells.extend(ends[i].cells()),
                    _ => cells.extend(swept_cells(&states[i], &actions[i], &ends[i])),
                }
                cells.retain(|&c| dims.contains(c));
                cells.sort_unstable();
                cells.dedup();
                for &c in &cells {
                    let k = dims.index_unchecked(c);
                    if let Some(j) = owner[k] {
                        return Err(Violation {
                            step: t,
                            robot: Some(j),
                            action: Some(actions[j]),
                            other_robot: Some(i),
                            rule,
                            detail: format!("cell {c}"),
                        });
                    }
                    owner[k] = Some(i);
                    touched.push(k);
                }
            }
            // Back to all-`None` for the next set, touching only what was set.
            for &k in &touched {
                owner[k] = None;
            }
            touched.clear();
        }

        if let Some(next) = next {
            world = next;
        }
        std::mem::swap(&mut states, &mut ends);
    }

    if let Some(i) = states.iter().position(|s| *s != RobotState::Depot) {
        return Err(violation(
            steps,
            Some(i),
            None,
            Rule::NotBackAtDepot,
            String::new(),
        ));
    }
    if !world.same_structure(goal) {
        let missing = goal
            .iter()
            .find(|g| !world.blocks().any(|b| b.same_goal_block(g)));
        let extra = world
            .blocks()
            .find(|b| !goal.iter().any(|g| g.same_goal_block(b)));
        let detail = match (missing, extra) {
            (Some(m), _) => format!("goal block {m} is missing"),
            (None, Some(e)) => format!("block {e} is not part of the goal"),
            (None, None) => String::new(),
        };
        return Err(violation(steps, None, None, Rule::GoalMismatch, detail));
    }
    Ok(ValidationReport {
        makespan: plan.makespan(),
        sum_of_costs: profile.sum_of_costs(plan),
        robots_used: plan.robots_used(),
    })
}
