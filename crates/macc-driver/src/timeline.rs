//! A plan replayed step by step into a [`macc_view::Timeline`] for the HTML viewer.

use macc_view::{BlockKind, BlockView, Frame, RobotView, Timeline};
use macc_world::{Action, Block, Plan, Profile, RobotState, Scenario, World, validate_in};

/// Why a plan cannot be drawn.
#[derive(Debug, thiserror::Error)]
pub enum TimelineError {
    /// The plan breaks a rule (the validator's first violation, the error's source).
    #[error("the plan is not valid")]
    Invalid(#[from] macc_world::Violation),
    /// The replay disagreed with the validator (a bug).
    #[error("replay failed at step {step}: {reason}")]
    Replay {
        /// The time step the replay failed at.
        step: usize,
        /// What the replay found.
        reason: String,
    },
}

/// Validates `plan` for `scenario` and replays it with [`macc_world::apply_action`]: one frame
/// per time step `0..=makespan`, blocks of the goal drawn as structure and all others as
/// scaffolding, each robot's action as its `Display` text (`wait` once its list has ended).
pub fn timeline(scenario: &Scenario, plan: &Plan) -> Result<Timeline, TimelineError> {
    timeline_with(scenario, plan, Profile::Cuboid)
}

/// [`timeline`] under a rules profile (validation and replay by the profile's rules).
pub fn timeline_with(
    scenario: &Scenario,
    plan: &Plan,
    profile: Profile,
) -> Result<Timeline, TimelineError> {
    let start = World::empty(scenario.dims);
    let report = validate_in(profile, &start, &scenario.goal, plan)?;
    let makespan = report.makespan;
    let is_goal = |b: &Block| scenario.goal.iter().any(|g| g.same_goal_block(b));
    let view = |b: &Block| BlockView {
        length: b.length.get(),
        rotation: b.rotation.code(),
        at: [b.centre.x, b.centre.y, b.centre.z],
        kind: if is_goal(b) {
            BlockKind::Structure
        } else {
            BlockKind::Scaffold
        },
    };
    let robot_view = |s: &RobotState| match *s {
        RobotState::Depot => RobotView {
            at: None,
            rotation: 0,
            carrying: None,
        },
        RobotState::InWorld { pose, carry } => RobotView {
            at: Some([pose.cell.x, pose.cell.y, pose.cell.z]),
            rotation: pose.rotation.code(),
            carrying: carry.map(|l| l.get()),
        },
    };
    let mut world = start;
    let mut states = vec![RobotState::Depot; plan.robots.len()];
    let mut frames = Vec::with_capacity(makespan + 1);
    for step in 0..=makespan {
        let mut blocks: Vec<BlockView> = world.blocks().map(view).collect();
        blocks.sort_by_key(|b| (b.at[2], b.at[0], b.at[1], b.length, b.rotation));
        let robots = states.iter().map(robot_view).collect();
        if step == makespan {
            frames.push(Frame {
                blocks,
                robots,
                actions: Vec::new(),
            });
            break;
        }
        let actions: Vec<Action> = plan
            .robots
            .iter()
            .map(|r| r.actions.get(step).copied().unwrap_or(Action::Wait))
            .collect();
        frames.push(Frame {
            blocks,
            robots,
            actions: actions.iter().map(|a| a.to_string()).collect(),
        });
        let mut changes = Vec::new();
        for (state, action) in states.iter_mut().zip(&actions) {
            let has = |b: &Block| world.contains(&profile.canonical(*b));
            *state = profile
                .apply_action(world.occupancy(), has, *state, action)
                .map_err(|rule| TimelineError::Replay {
                    step,
                    reason: rule.to_string(),
                })?;
            changes.extend(action.block_change());
        }
        for change in changes {
            let result = match change {
                macc_world::BlockChange::Added(b) => world.add(profile.canonical(b)),
                macc_world::BlockChange::Removed(b) => world.remove(&profile.canonical(b)),
            };
            result.map_err(|e| TimelineError::Replay {
                step,
                reason: e.to_string(),
            })?;
        }
    }
    Ok(Timeline {
        name: scenario.name.clone(),
        world: [
            scenario.dims.x() as u32,
            scenario.dims.y() as u32,
            scenario.dims.z() as u32,
        ],
        makespan: makespan as u32,
        sum_of_costs: report.sum_of_costs,
        goal: scenario.goal.iter().map(view).collect(),
        frames,
    })
}
