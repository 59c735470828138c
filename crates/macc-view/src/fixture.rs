//! Hand-made timelines for tests, examples and screenshots.
//!
//! [`bridge`] is a length-3 bridge deck on two pillars, built by two robots with one
//! scaffold block. Its frames come from [`simulate`], a tiny scripted simulation that applies
//! per-robot action scripts step by step and rejects the obviously inconsistent (robots in
//! blocks or in each other, unsupported robots or blocks, entering away from the boundary,
//! picking up a block that is not there). It is deliberately *not* the world crate's full rule
//! check: it only has to make pictures that are consistent.

use std::collections::HashSet;

use crate::timeline::line_cells;
use crate::{BlockKind, BlockView, Frame, RobotView, Timeline, ViewError};

/// One scripted robot action (one time step).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Act {
    /// Stay at the depot.
    Wait,
    /// Leave the depot onto a boundary cell at `z = 0`, with the given rotation, carrying a
    /// block of the given length (or nothing).
    Enter {
        /// The boundary cell entered.
        at: [i32; 3],
        /// The rotation on entering.
        rotation: u8,
        /// Length of the block brought from the depot.
        carrying: Option<u8>,
    },
    /// Leave a boundary cell at `z = 0` for the depot.
    Exit,
    /// Drive one cell along the driving axis, up or down at most one level.
    Move {
        /// The cell driven to.
        to: [i32; 3],
    },
    /// Turn by 90°: swap the driving axis.
    Turn,
    /// Put the carried block down at the robot's level, in front (+axis) or behind (−axis).
    Place {
        /// `true` = towards +x / +y, `false` = towards −x / −y.
        front: bool,
    },
    /// Lift the block lying in front or behind at the robot's level.
    Pickup {
        /// `true` = towards +x / +y, `false` = towards −x / −y.
        front: bool,
    },
}

#[derive(Debug, Clone, Copy)]
struct Bot {
    at: Option<[i32; 3]>,
    rotation: u8,
    carrying: Option<u8>,
}

fn fmt_cell(c: [i32; 3]) -> String {
    format!("({},{},{})", c[0], c[1], c[2])
}

/// Centre of a block of `length` put down next to a robot at `at` facing along `rotation`.
fn beside(at: [i32; 3], rotation: u8, length: u8, front: bool) -> [i32; 3] {
    let off = (i32::from(length / 2) + 1) * if front { 1 } else { -1 };
    if rotation == 0 {
        [at[0] + off, at[1], at[2]]
    } else {
        [at[0], at[1] + off, at[2]]
    }
}

fn same_block(a: &BlockView, length: u8, rotation: u8, at: [i32; 3]) -> bool {
    a.length == length && a.at == at && (length == 1 || a.rotation == rotation)
}

/// Runs per-robot `scripts` (robot `i` does `scripts[i][t]` from `t` to `t + 1`; a shorter
/// script is padded with [`Act::Wait`]) from an empty world with every robot at the depot.
///
/// A placed block is a [`BlockKind::Structure`] block when it matches a block of `goal`,
/// otherwise [`BlockKind::Scaffold`]. The makespan is the longest script; a robot's cost is
/// the time step after its last action that is not a wait.
pub fn simulate(
    name: &str,
    world: [u32; 3],
    goal: Vec<BlockView>,
    scripts: &[Vec<Act>],
) -> Result<Timeline, ViewError> {
    let makespan = scripts.iter().map(Vec::len).max().unwrap_or(0);
    let mut tl = Timeline {
        name: name.to_owned(),
        world,
        makespan: u32::try_from(makespan)
            .map_err(|_| ViewError::InvalidTimeline("script too long".into()))?,
        sum_of_costs: scripts
            .iter()
            .map(|s| s.iter().rposition(|a| *a != Act::Wait).map_or(0, |i| i + 1) as u64)
            .sum(),
        goal,
        frames: Vec::with_capacity(makespan + 1),
    };
    let inside = |c: [i32; 3]| {
        c.iter()
            .zip(world)
            .all(|(&v, n)| v >= 0 && i64::from(v) < i64::from(n))
    };
    let on_boundary = |c: [i32; 3]| {
        c[2] == 0
            && (c[0] == 0
                || c[1] == 0
                || c[0] + 1 == world[0] as i32
                || c[1] + 1 == world[1] as i32)
    };
    let mut bots = vec![
        Bot {
            at: None,
            rotation: 0,
            carrying: None
        };
        scripts.len()
    ];
    let mut blocks: Vec<BlockView> = Vec::new();
    for t in 0..=makespan {
        let mut frame = Frame {
            blocks: blocks.clone(),
            robots: bots
                .iter()
                .map(|b| RobotView {
                    at: b.at,
                    rotation: b.rotation,
                    carrying: b.carrying,
                })
                .collect(),
            actions: Vec::new(),
        };
        if t == makespan {
            tl.frames.push(frame);
            break;
        }
        let err = |i: usize, m: String| ViewError::InvalidTimeline(format!("t={t} robot {i}: {m}"));
        let solid: HashSet<[i32; 3]> = blocks.iter().flat_map(BlockView::cells).collect();
        let mut next = bots.clone();
        let mut placed = Vec::new();
        let mut lifted = Vec::new();
        for (i, script) in scripts.iter().enumerate() {
            let act = script.get(t).copied().unwrap_or(Act::Wait);
            let b = bots[i];
            let n = &mut next[i];
            let text = match (act, b.at) {
                (Act::Wait, None) => "wait".to_owned(),
                (
                    Act::Enter {
                        at,
                        rotation,
                        carrying,
                    },
                    None,
                ) => {
                    if !on_boundary(at) || solid.contains(&at) || rotation > 1 {
                        return Err(err(i, format!("cannot enter at {at:?}")));
                    }
                    *n = Bot {
                        at: Some(at),
                        rotation,
                        carrying,
                    };
                    let load = carrying.map_or(String::new(), |l| format!(", carrying L{l}"));
                    format!("enter at {} r{rotation}{load}", fmt_cell(at))
                }
                (Act::Exit, Some(at)) => {
                    if !on_boundary(at) {
                        return Err(err(i, format!("cannot exit from {at:?}")));
                    }
                    n.at = None;
                    "exit to depot".to_owned()
                }
                (Act::Move { to }, Some(at)) => {
                    let axis = usize::from(b.rotation);
                    let straight = (to[axis] - at[axis]).abs() == 1 && to[1 - axis] == at[1 - axis];
                    let supported = to[2] == 0 || solid.contains(&[to[0], to[1], to[2] - 1]);
                    if !straight
                        || (to[2] - at[2]).abs() > 1
                        || !inside(to)
                        || solid.contains(&to)
                        || !supported
                    {
                        return Err(err(i, format!("cannot move {at:?} -> {to:?}")));
                    }
                    n.at = Some(to);
                    format!("move to {}", fmt_cell(to))
                }
                (Act::Turn, Some(_)) => {
                    n.rotation = 1 - b.rotation;
                    format!("turn to r{}", n.rotation)
                }
                (Act::Place { front }, Some(at)) => {
                    let Some(length) = b.carrying else {
                        return Err(err(i, "places without carrying".into()));
                    };
                    let centre = beside(at, b.rotation, length, front);
                    let cells = line_cells(length, b.rotation, centre);
                    let supported = centre[2] == 0
                        || cells
                            .iter()
                            .any(|c| solid.contains(&[c[0], c[1], c[2] - 1]));
                    if cells.iter().any(|c| !inside(*c) || solid.contains(c)) || !supported {
                        return Err(err(i, format!("cannot place L{length} at {centre:?}")));
                    }
                    // A goal block is recorded exactly as the goal spells it (a length-1
                    // block's rotation means nothing); anything else is scaffolding.
                    let block = tl
                        .goal
                        .iter()
                        .find(|g| same_block(g, length, b.rotation, centre))
                        .copied()
                        .unwrap_or(BlockView {
                            length,
                            rotation: if length == 1 { 0 } else { b.rotation },
                            at: centre,
                            kind: BlockKind::Scaffold,
                        });
                    placed.push(block);
                    n.carrying = None;
                    let side = if front { "front" } else { "behind" };
                    format!("place L{length} {side} at {}", fmt_cell(centre))
                }
                (Act::Pickup { front }, Some(at)) => {
                    if b.carrying.is_some() {
                        return Err(err(i, "picks up while carrying".into()));
                    }
                    let found = blocks.iter().position(|blk| {
                        same_block(
                            blk,
                            blk.length,
                            b.rotation,
                            beside(at, b.rotation, blk.length, front),
                        )
                    });
                    let Some(k) = found else {
                        return Err(err(i, format!("nothing to pick up beside {at:?}")));
                    };
                    lifted.push(k);
                    n.carrying = Some(blocks[k].length);
                    let side = if front { "front" } else { "behind" };
                    format!(
                        "pickup L{} {side} from {}",
                        blocks[k].length,
                        fmt_cell(blocks[k].at)
                    )
                }
                (act, at) => return Err(err(i, format!("{act:?} is impossible at {at:?}"))),
            };
            frame.actions.push(text);
        }
        lifted.sort_unstable();
        for k in lifted.into_iter().rev() {
            blocks.remove(k);
        }
        blocks.extend(placed);
        // The new state must be free of overlaps.
        let mut occupied: HashSet<[i32; 3]> = HashSet::new();
        for b in &blocks {
            for c in b.cells() {
                if !occupied.insert(c) {
                    return Err(ViewError::InvalidTimeline(format!(
                        "t={}: blocks overlap at {c:?}",
                        t + 1
                    )));
                }
            }
        }
        for (i, b) in next.iter().enumerate() {
            let Some(at) = b.at else { continue };
            let mut cells = vec![at];
            if let Some(l) = b.carrying {
                // Only the in-world part of a carried block can collide with anything.
                cells.extend(
                    line_cells(l, b.rotation, [at[0], at[1], at[2] + 1])
                        .into_iter()
                        .filter(|c| inside(*c)),
                );
            }
            for c in cells {
                if !occupied.insert(c) {
                    return Err(ViewError::InvalidTimeline(format!(
                        "t={}: robot {i} collides at {c:?}",
                        t + 1
                    )));
                }
            }
        }
        bots = next;
        tl.frames.push(frame);
    }
    tl.validate()?;
    Ok(tl)
}

/// A length-3 bridge deck on two pillars in a 7×5×3 world, built by two robots over 15 steps.
///
/// Robot 0 sets the left pillar, then climbs a scaffold with the deck and lays it across both
/// pillars; robot 1 places the scaffold and the right pillar, and finally takes the scaffold
/// away again. At the middle step (7) both robots are in the world, each carrying a block, with
/// one pillar and the scaffold standing.
pub fn bridge() -> Timeline {
    use Act::*;
    let block = |length, rotation, at| BlockView {
        length,
        rotation,
        at,
        kind: BlockKind::Structure,
    };
    let goal = vec![
        block(1, 0, [2, 2, 0]),
        block(1, 0, [4, 2, 0]),
        block(3, 0, [3, 2, 1]),
    ];
    let robot0 = vec![
        Enter {
            at: [2, 0, 0],
            rotation: 1,
            carrying: Some(1),
        },
        Move { to: [2, 1, 0] },
        Place { front: true }, // left pillar (2,2,0)
        Move { to: [2, 0, 0] },
        Exit,
        Wait,
        Enter {
            at: [0, 2, 0],
            rotation: 0,
            carrying: Some(3),
        },
        Move { to: [1, 2, 1] }, // onto the scaffold
        Place { front: true },  // deck (3,2,1) on both pillars
        Move { to: [0, 2, 0] },
        Exit,
    ];
    let robot1 = vec![
        Enter {
            at: [1, 0, 0],
            rotation: 1,
            carrying: Some(1),
        },
        Move { to: [1, 1, 0] },
        Place { front: true }, // scaffold (1,2,0)
        Move { to: [1, 0, 0] },
        Exit,
        Enter {
            at: [6, 2, 0],
            rotation: 0,
            carrying: Some(1),
        },
        Move { to: [5, 2, 0] },
        Place { front: false }, // right pillar (4,2,0)
        Move { to: [6, 2, 0] },
        Exit,
        Enter {
            at: [1, 0, 0],
            rotation: 1,
            carrying: None,
        },
        Move { to: [1, 1, 0] },
        Pickup { front: true }, // the scaffold goes back
        Move { to: [1, 0, 0] },
        Exit,
    ];
    simulate("bridge fixture", [7, 5, 3], goal, &[robot0, robot1])
        .expect("the bridge script is consistent")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bridge_is_consistent_and_ends_with_the_goal() {
        let t = bridge();
        t.validate().unwrap();
        assert_eq!(t.makespan, 15);
        assert_eq!(t.frames.len(), 16);
        assert_eq!(t.sum_of_costs, 11 + 15);
        let last = t.frames.last().unwrap();
        let mut got = last.blocks.clone();
        let mut want = t.goal.clone();
        got.sort_by_key(|b| b.at);
        want.sort_by_key(|b| b.at);
        assert_eq!(got, want);
        // Both robots end at the depot; robot 1 has brought the scaffold block home.
        assert!(last.robots.iter().all(|r| r.at.is_none()));
        assert_eq!(last.robots[0].carrying, None);
        assert_eq!(last.robots[1].carrying, Some(1));
        // The scaffold exists for a while and is purple.
        assert!(
            t.frames
                .iter()
                .any(|f| f.blocks.iter().any(|b| b.kind == BlockKind::Scaffold))
        );
        // Middle frame: both robots in the world, each carrying.
        let mid = &t.frames[7];
        assert!(
            mid.robots
                .iter()
                .all(|r| r.at.is_some() && r.carrying.is_some())
        );
        assert_eq!(mid.actions[0], "move to (1,2,1)");
    }

    #[test]
    fn simulate_rejects_inconsistent_scripts() {
        let goal = vec![];
        // Entering away from the boundary.
        let s = vec![vec![Act::Enter {
            at: [2, 2, 0],
            rotation: 0,
            carrying: None,
        }]];
        assert!(simulate("x", [5, 5, 2], goal.clone(), &s).is_err());
        // Moving sideways (across the driving axis).
        let s = vec![vec![
            Act::Enter {
                at: [0, 2, 0],
                rotation: 0,
                carrying: None,
            },
            Act::Move { to: [0, 3, 0] },
        ]];
        assert!(simulate("x", [5, 5, 2], goal.clone(), &s).is_err());
        // Two robots entering the same cell.
        let e = Act::Enter {
            at: [0, 0, 0],
            rotation: 0,
            carrying: None,
        };
        assert!(simulate("x", [5, 5, 2], goal.clone(), &[vec![e], vec![e]]).is_err());
        // Climbing onto nothing.
        let s = vec![vec![
            Act::Enter {
                at: [0, 2, 0],
                rotation: 0,
                carrying: None,
            },
            Act::Move { to: [1, 2, 1] },
        ]];
        assert!(simulate("x", [5, 5, 2], goal, &s).is_err());
    }
}
