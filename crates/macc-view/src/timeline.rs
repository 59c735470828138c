//! The [`Timeline`]: everything the viewer draws, step by step.
//!
//! A timeline is a plain, serialisable description of a replayed plan. It does not know how
//! the plan was computed; whoever converts a plan into a timeline fills in one [`Frame`] per
//! time step. The JSON form (serde's default field names, `kind` as `"structure"` /
//! `"scaffold"`, a robot at the depot as `"at": null`) is embedded verbatim in the page.

use serde::{Deserialize, Serialize};

use crate::ViewError;

/// What the viewer draws: the world, the goal structure and the state at every time step.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Timeline {
    /// Human-readable name of the scenario or plan (shown as the page title).
    pub name: String,
    /// World size `[X, Y, Z]` in cells; `z = 0` is the floor.
    pub world: [u32; 3],
    /// The plan's makespan: the last time step. There are `makespan + 1` frames.
    pub makespan: u32,
    /// The plan's sum of costs, as computed by whoever made the timeline (shown, not checked).
    pub sum_of_costs: u64,
    /// The goal structure (drawn as a translucent ghost where a goal block is not yet placed).
    pub goal: Vec<BlockView>,
    /// `frames[t]` is the state at time `t`, for `t = 0..=makespan`.
    pub frames: Vec<Frame>,
}

/// One block: its length, rotation, centre cell and whether it belongs to the goal structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct BlockView {
    /// Length `L` ∈ {1, 3, 5}.
    pub length: u8,
    /// Rotation: `0` = long axis along x, `1` = long axis along y.
    pub rotation: u8,
    /// Centre cell `[x, y, z]`.
    pub at: [i32; 3],
    /// Structure (blue) or scaffolding (purple).
    pub kind: BlockKind,
}

/// Whether a placed block is part of the goal structure or temporary scaffolding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BlockKind {
    /// Part of the goal structure (drawn blue).
    Structure,
    /// Temporary scaffolding that is removed again (drawn purple).
    Scaffold,
}

/// The state of the world at one time step, plus the actions that lead to the next one.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Frame {
    /// Every block placed in the world at this time step.
    pub blocks: Vec<BlockView>,
    /// One entry per robot; the index is the robot id. Every frame has the same count.
    pub robots: Vec<RobotView>,
    /// Per robot, a human-readable description of the action taken from `t` to `t + 1`.
    /// Empty at the last frame (`t = makespan`), one entry per robot otherwise.
    pub actions: Vec<String>,
}

/// One robot's state at one time step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RobotView {
    /// The robot's cell, or `None` while it is at the depot.
    pub at: Option<[i32; 3]>,
    /// Rotation: `0` = drives along x, `1` = drives along y. Also the long axis of a carried block.
    pub rotation: u8,
    /// Length of the carried block, if any; it lies one level above the robot.
    pub carrying: Option<u8>,
}

impl BlockView {
    /// The cells this block fills: `(x + d, y, z)` for `|d| ≤ L/2` when `rotation = 0`,
    /// `(x, y + d, z)` when `rotation = 1`.
    pub fn cells(&self) -> Vec<[i32; 3]> {
        line_cells(self.length, self.rotation, self.at)
    }
}

/// The cells of a line of `length` cells centred on `at` along x (`rotation = 0`) or y.
pub(crate) fn line_cells(length: u8, rotation: u8, at: [i32; 3]) -> Vec<[i32; 3]> {
    let h = i32::from(length / 2);
    (-h..=h)
        .map(|d| {
            if rotation == 0 {
                [at[0] + d, at[1], at[2]]
            } else {
                [at[0], at[1] + d, at[2]]
            }
        })
        .collect()
}

impl Timeline {
    /// Number of robots (taken from the first frame; [`Timeline::validate`] checks that every
    /// frame agrees).
    pub fn robot_count(&self) -> usize {
        self.frames.first().map_or(0, |f| f.robots.len())
    }

    /// Checks that the timeline is well formed, so that the page can draw it:
    /// `makespan + 1` frames, the same robot count in every frame, one action per robot in
    /// every frame but the last (which has none), block lengths in {1, 3, 5}, rotations in
    /// {0, 1}, and every block cell and robot cell inside the world.
    ///
    /// It does not check the world's rules (support, collisions, reachability): that is the
    /// job of whoever replayed the plan.
    pub fn validate(&self) -> Result<(), ViewError> {
        let bad = |msg: String| Err(ViewError::InvalidTimeline(msg));
        if self.world.contains(&0) {
            return bad(format!("world {:?} has a zero dimension", self.world));
        }
        let expected = self.makespan as usize + 1;
        if self.frames.len() != expected {
            return bad(format!(
                "makespan {} needs {expected} frames, found {}",
                self.makespan,
                self.frames.len()
            ));
        }
        for (i, b) in self.goal.iter().enumerate() {
            self.check_block(b)
                .map_err(|m| ViewError::InvalidTimeline(format!("goal block {i}: {m}")))?;
        }
        let robots = self.robot_count();
        for (t, frame) in self.frames.iter().enumerate() {
            let ctx = |m: String| ViewError::InvalidTimeline(format!("frame {t}: {m}"));
            if frame.robots.len() != robots {
                return Err(ctx(format!(
                    "{} robots, frame 0 has {robots}",
                    frame.robots.len()
                )));
            }
            let want_actions = if t + 1 == expected { 0 } else { robots };
            if frame.actions.len() != want_actions {
                return Err(ctx(format!(
                    "{} actions, expected {want_actions}",
                    frame.actions.len()
                )));
            }
            for (i, b) in frame.blocks.iter().enumerate() {
                self.check_block(b)
                    .map_err(|m| ctx(format!("block {i}: {m}")))?;
            }
            for (i, r) in frame.robots.iter().enumerate() {
                if r.rotation > 1 {
                    return Err(ctx(format!("robot {i}: rotation {}", r.rotation)));
                }
                if let Some(l) = r.carrying
                    && !matches!(l, 1 | 3 | 5)
                {
                    return Err(ctx(format!("robot {i}: carries a block of length {l}")));
                }
                if let Some(at) = r.at
                    && !self.in_world(at)
                {
                    return Err(ctx(format!("robot {i}: cell {at:?} is outside the world")));
                }
            }
        }
        Ok(())
    }

    fn check_block(&self, b: &BlockView) -> Result<(), String> {
        if !matches!(b.length, 1 | 3 | 5) {
            return Err(format!("length {}", b.length));
        }
        if b.rotation > 1 {
            return Err(format!("rotation {}", b.rotation));
        }
        match b.cells().into_iter().find(|c| !self.in_world(*c)) {
            Some(c) => Err(format!("cell {c:?} is outside the world")),
            None => Ok(()),
        }
    }

    /// Whether a cell lies inside the world's `X×Y×Z` box.
    pub fn in_world(&self, c: [i32; 3]) -> bool {
        c.iter()
            .zip(self.world)
            .all(|(&v, n)| v >= 0 && i64::from(v) < i64::from(n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> Timeline {
        let robot = RobotView {
            at: None,
            rotation: 0,
            carrying: None,
        };
        Timeline {
            name: "tiny".into(),
            world: [3, 3, 2],
            makespan: 1,
            sum_of_costs: 0,
            goal: vec![BlockView {
                length: 3,
                rotation: 1,
                at: [1, 1, 0],
                kind: BlockKind::Structure,
            }],
            frames: vec![
                Frame {
                    blocks: vec![],
                    robots: vec![robot],
                    actions: vec!["wait".into()],
                },
                Frame {
                    blocks: vec![],
                    robots: vec![robot],
                    actions: vec![],
                },
            ],
        }
    }

    #[test]
    fn cells_follow_rotation() {
        let b = BlockView {
            length: 5,
            rotation: 1,
            at: [2, 3, 1],
            kind: BlockKind::Scaffold,
        };
        assert_eq!(
            b.cells(),
            vec![[2, 1, 1], [2, 2, 1], [2, 3, 1], [2, 4, 1], [2, 5, 1]]
        );
        let b = BlockView { rotation: 0, ..b };
        assert_eq!(b.cells()[0], [0, 3, 1]);
    }

    #[test]
    fn validate_accepts_well_formed_and_rejects_broken() {
        let t = tiny();
        t.validate().unwrap();

        let mut t2 = t.clone();
        t2.makespan = 2;
        assert!(t2.validate().is_err());

        let mut t3 = t.clone();
        t3.frames[1].actions.push("wait".into());
        assert!(t3.validate().is_err());

        let mut t4 = t.clone();
        t4.goal[0].at = [1, 2, 0]; // y = 1..3 leaves the 3-wide world
        let e = t4.validate().unwrap_err().to_string();
        assert!(e.contains("outside the world"), "{e}");

        let mut t5 = t.clone();
        t5.frames[0].robots[0].carrying = Some(2);
        assert!(t5.validate().is_err());

        let mut t6 = t;
        t6.frames[1].robots.clear();
        assert!(t6.validate().is_err());
    }

    #[test]
    fn json_shape_is_stable() {
        let v = serde_json::to_value(tiny()).unwrap();
        assert_eq!(v["goal"][0]["kind"], "structure");
        assert!(v["frames"][0]["robots"][0]["at"].is_null());
        assert_eq!(v["world"], serde_json::json!([3, 3, 2]));
        let back: Timeline = serde_json::from_value(v).unwrap();
        assert_eq!(back, tiny());
    }
}
