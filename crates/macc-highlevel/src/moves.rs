//! Variations of a sequence that keep its length, for callers that judge sequences by more than
//! their length: the driver's refinement (`macc solve --refine N`) runs each through the
//! interface and the low level and keeps the one whose plan has the lowest (makespan, sum of
//! costs). The high level minimises actions only, and sequences of one length can give plans of
//! quite different makespan and sum of costs: where a staircase stands decides how far every
//! trip over it goes, and where an action sits in the sequence decides which others it waits
//! for.
//!
//! The moves are not checked: a moved sequence may not be executable (a scaffold moved under
//! nothing, an action moved before its support). The caller checks, e.g. by building its action
//! dependency graph, which names the first action that is not executable.

use crate::polish::scaffold_pairs;
use macc_world::{Block, BlockAction, Cell, Dims};

/// How far [`SequenceMove::Shift`] moves an action, either way. Six rather than three: with the
/// driver's screening of candidates by quick plans, the longer shifts cost little and gave
/// lower sums of makespans and of sums of costs on the 36 published-anchored structures.
pub const SHIFT_REACH: usize = 6;

/// A change to a sequence that keeps its length and its goal blocks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SequenceMove {
    /// The scaffold added at index `add` and taken away at index `remove` stands at `to`
    /// instead: a cell of its level at most [`RELOCATION_REACH`] steps away.
    Relocate {
        /// Index of the scaffold's ADD.
        add: usize,
        /// Index of its REMOVE.
        remove: usize,
        /// The cell it stands at instead.
        to: Cell,
    },
    /// Every scaffold of the sequence moved by `(dx, dy)`: the whole staircase one cell over.
    Translate {
        /// Cells along x.
        dx: i32,
        /// Cells along y.
        dy: i32,
    },
    /// The action at index `from` moved to index `to`, the others keeping their order.
    Shift {
        /// The action's index before the move.
        from: usize,
        /// Its index after.
        to: usize,
    },
}

/// The kinds of [`SequenceMove`], for counting which ones helped.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum MoveKind {
    /// [`SequenceMove::Relocate`].
    Relocate,
    /// [`SequenceMove::Translate`].
    Translate,
    /// [`SequenceMove::Shift`].
    Shift,
}

impl MoveKind {
    /// The name in reports (`relocate`, `translate`, `shift`).
    pub fn name(self) -> &'static str {
        match self {
            MoveKind::Relocate => "relocate",
            MoveKind::Translate => "translate",
            MoveKind::Shift => "shift",
        }
    }
}

impl SequenceMove {
    /// Which kind of move this is.
    pub fn kind(&self) -> MoveKind {
        match self {
            SequenceMove::Relocate { .. } => MoveKind::Relocate,
            SequenceMove::Translate { .. } => MoveKind::Translate,
            SequenceMove::Shift { .. } => MoveKind::Shift,
        }
    }

    /// The moved sequence. `seq` must be the one the move was made for ([`sequence_moves`]).
    pub fn apply(&self, goal: &[Block], seq: &[BlockAction]) -> Vec<BlockAction> {
        let mut out = seq.to_vec();
        match *self {
            SequenceMove::Relocate { add, remove, to } => {
                out[add] = moved_to(out[add], to);
                out[remove] = moved_to(out[remove], to);
            }
            SequenceMove::Translate { dx, dy } => {
                for (add, remove) in scaffold_pairs(goal, seq) {
                    let to = seq[add].block().centre.offset(dx, dy, 0);
                    out[add] = moved_to(out[add], to);
                    out[remove] = moved_to(out[remove], to);
                }
            }
            SequenceMove::Shift { from, to } => {
                let action = out.remove(from);
                out.insert(to, action);
            }
        }
        out
    }
}

/// How far [`SequenceMove::Relocate`] moves a scaffold: to every free cell of its level within
/// this many steps along x and y (Manhattan distance). Two rather than one: on the 36
/// published-anchored structures (`macc solve --refine 150 --thorough`) it made random n16's
/// plan (57, 239) -> (50, 198), and 31 of the 36 no worse than the published planner's on both
/// (30 with one); distance three added only sequences that were not executable.
pub const RELOCATION_REACH: i32 = 2;

/// The horizontal offsets `(dx, dy)` with `1 <= |dx| + |dy| <= reach`, nearest first; at
/// distance 1 in the order +x, −x, +y, −y, further out by `dx` ascending, `+dy` before `−dy`.
fn horizontal_offsets(reach: i32) -> Vec<(i32, i32)> {
    let mut offsets = vec![(1, 0), (-1, 0), (0, 1), (0, -1)];
    for d in 2..=reach {
        for dx in -d..=d {
            let dy = d - dx.abs();
            offsets.push((dx, dy));
            if dy != 0 {
                offsets.push((dx, -dy));
            }
        }
    }
    offsets
}

/// The moves of `seq` in a fixed order: shifts by one place (each pair of neighbours swapped
/// once), then by two, three, ... places up to [`SHIFT_REACH`] (by action, later first), then
/// each scaffold's relocations (scaffolds in sequence order, then the cells one step away in
/// the directions +x, −x, +y, −y, then those further out up to [`RELOCATION_REACH`]), then the
/// translations of all scaffolds by one step when there are two or more (the same
/// directions). Relocations and
/// translations leave out cells outside the world and goal cells, which no scaffold may fill.
///
/// Shifts come first because they are what helps: with `macc solve --refine 150 --thorough` on
/// ten random structures (the moves in the other order), 13 of the 14 moves kept were shifts.
pub fn sequence_moves(dims: Dims, goal: &[Block], seq: &[BlockAction]) -> Vec<SequenceMove> {
    let mut goal_cells = macc_world::Occupancy::empty(dims);
    for b in goal {
        goal_cells.set_block(b, true);
    }
    let free = |c: Cell| dims.contains(c) && !goal_cells.is_filled(c);
    let mut moves = Vec::new();
    for distance in 1..=SHIFT_REACH {
        for from in 0..seq.len() {
            if from + distance < seq.len() {
                moves.push(SequenceMove::Shift {
                    from,
                    to: from + distance,
                });
            }
            // Moving an action one place earlier swaps the same two as moving its neighbour
            // one place later.
            if distance > 1 && from >= distance {
                moves.push(SequenceMove::Shift {
                    from,
                    to: from - distance,
                });
            }
        }
    }
    let pairs = scaffold_pairs(goal, seq);
    for &(add, remove) in &pairs {
        let at = seq[add].block().centre;
        for (dx, dy) in horizontal_offsets(RELOCATION_REACH) {
            let to = at.offset(dx, dy, 0);
            if free(to) {
                moves.push(SequenceMove::Relocate { add, remove, to });
            }
        }
    }
    // With one scaffold, its relocations are the translations.
    if pairs.len() > 1 {
        for (dx, dy) in horizontal_offsets(1) {
            let fits =
                (pairs.iter()).all(|&(add, _)| free(seq[add].block().centre.offset(dx, dy, 0)));
            if fits {
                moves.push(SequenceMove::Translate { dx, dy });
            }
        }
    }
    moves
}

fn moved_to(action: BlockAction, to: Cell) -> BlockAction {
    match action {
        BlockAction::Add(b) => BlockAction::Add(Block { centre: to, ..b }),
        BlockAction::Remove(b) => BlockAction::Remove(Block { centre: to, ..b }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{BlockLength, Rotation};

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    /// A two-high goal column at (2, 2) built over a one-cube staircase at (1, 2).
    fn column() -> (Dims, Vec<Block>, Vec<BlockAction>) {
        let dims = Dims::new(5, 5, 3).unwrap();
        let goal = vec![cube(2, 2, 0), cube(2, 2, 1)];
        let seq = vec![
            BlockAction::Add(goal[0]),
            BlockAction::Add(cube(1, 2, 0)),
            BlockAction::Add(goal[1]),
            BlockAction::Remove(cube(1, 2, 0)),
        ];
        (dims, goal, seq)
    }

    #[test]
    fn moves_keep_the_length_and_the_actions_of_goal_blocks() {
        let (dims, goal, seq) = column();
        let moves = sequence_moves(dims, &goal, &seq);
        // Relocations: one step away, +x is the goal's cell, so three; two steps away, (-1, 2) is
        // outside the world, so seven of eight; no translations (one scaffold); shifts in a
        // 4-long sequence: 3 swaps of neighbours, 2 + 2 by two places, 1 + 1 by three.
        let count = |k| moves.iter().filter(|m| m.kind() == k).count();
        assert_eq!(count(MoveKind::Relocate), 3 + 7);
        assert_eq!(count(MoveKind::Translate), 0);
        assert_eq!(count(MoveKind::Shift), 9);
        for m in &moves {
            let moved = m.apply(&goal, &seq);
            assert_eq!(moved.len(), seq.len(), "{m:?}");
            for g in &goal {
                let adds = |s: &[BlockAction]| {
                    s.iter()
                        .filter(|a| matches!(a, BlockAction::Add(b) if b == g))
                        .count()
                };
                assert_eq!(adds(&moved), adds(&seq), "{m:?}");
            }
        }
    }

    #[test]
    fn no_two_moves_give_the_same_sequence() {
        let (dims, goal, seq) = column();
        let moved: Vec<_> = (sequence_moves(dims, &goal, &seq).iter())
            .map(|m| m.apply(&goal, &seq))
            .collect();
        for (i, a) in moved.iter().enumerate() {
            assert_ne!(a, &seq, "move {i} changes the sequence");
            for b in &moved[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }

    #[test]
    fn a_relocation_moves_the_add_and_its_remove() {
        let (dims, goal, seq) = column();
        let to = Cell::new(1, 1, 0);
        let m = SequenceMove::Relocate {
            add: 1,
            remove: 3,
            to,
        };
        assert!(sequence_moves(dims, &goal, &seq).contains(&m));
        let moved = m.apply(&goal, &seq);
        assert_eq!(moved[1], BlockAction::Add(cube(1, 1, 0)));
        assert_eq!(moved[3], BlockAction::Remove(cube(1, 1, 0)));
        assert_eq!(moved[0], seq[0]);
        assert_eq!(moved[2], seq[2]);
    }

    #[test]
    fn relocations_reach_every_free_cell_within_the_reach() {
        let offsets = horizontal_offsets(RELOCATION_REACH);
        let mut expected = Vec::new();
        for dx in -RELOCATION_REACH..=RELOCATION_REACH {
            for dy in -RELOCATION_REACH..=RELOCATION_REACH {
                let d = dx.abs() + dy.abs();
                if (1..=RELOCATION_REACH).contains(&d) {
                    expected.push((dx, dy));
                }
            }
        }
        let mut sorted = offsets.clone();
        sorted.sort();
        expected.sort();
        assert_eq!(sorted, expected, "each offset once");
        // Nearest first.
        let distance = |&(dx, dy): &(i32, i32)| dx.abs() + dy.abs();
        assert!(
            offsets
                .windows(2)
                .all(|w| distance(&w[0]) <= distance(&w[1]))
        );
        assert_eq!(offsets[..4], [(1, 0), (-1, 0), (0, 1), (0, -1)]);
    }

    #[test]
    fn a_translation_moves_every_scaffold() {
        let (dims, goal, mut seq) = column();
        // A second scaffold on top of the first, taken away first.
        seq.insert(2, BlockAction::Add(cube(1, 2, 1)));
        seq.insert(4, BlockAction::Remove(cube(1, 2, 1)));
        let moves = sequence_moves(dims, &goal, &seq);
        let m = SequenceMove::Translate { dx: 0, dy: -1 };
        assert!(moves.contains(&m));
        // +x would put both on the goal's column.
        assert!(!moves.contains(&SequenceMove::Translate { dx: 1, dy: 0 }));
        let moved = m.apply(&goal, &seq);
        assert_eq!(moved[1], BlockAction::Add(cube(1, 1, 0)));
        assert_eq!(moved[2], BlockAction::Add(cube(1, 1, 1)));
        assert_eq!(moved[4], BlockAction::Remove(cube(1, 1, 1)));
        assert_eq!(moved[5], BlockAction::Remove(cube(1, 1, 0)));
    }

    #[test]
    fn a_shift_moves_one_action_and_keeps_the_order_of_the_rest() {
        let (_, goal, seq) = column();
        let moved = SequenceMove::Shift { from: 3, to: 1 }.apply(&goal, &seq);
        assert_eq!(moved, vec![seq[0], seq[3], seq[1], seq[2]]);
        let back = SequenceMove::Shift { from: 1, to: 3 }.apply(&goal, &moved);
        assert_eq!(back, seq);
    }

    #[test]
    fn without_scaffolding_only_shifts() {
        let dims = Dims::new(5, 5, 3).unwrap();
        let goal = vec![cube(0, 0, 0), cube(4, 4, 0)];
        let seq: Vec<BlockAction> = goal.iter().map(|&b| BlockAction::Add(b)).collect();
        let moves = sequence_moves(dims, &goal, &seq);
        assert_eq!(moves, vec![SequenceMove::Shift { from: 0, to: 1 }]);
        assert!(sequence_moves(dims, &goal, &[]).is_empty());
    }
}
