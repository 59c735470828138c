//! [`PoseTable`]: the motion graph of RULES.md's rules as dense per-pose tables, independent of
//! what the world holds, for the searches that run many times over one world size (the
//! interface's trips, the low level's fields).

use crate::geometry::{Carry, Cell, Dims, Pose};
use crate::occupancy::Occupancy;
use crate::profile::Profile;
use crate::rules::{robot_cells, turn_square};

/// The index of no pose and no cell: outside the world.
pub const OUTSIDE: u32 = u32::MAX;

/// The poses the six moves from `pose` lead to: the drive neighbours in
/// [`Pose::drive_neighbours`] order, each at `dz = 0, +1, -1` (the order of [`crate::motions`]),
/// as pose indices, `OUTSIDE` where a move leaves the world. This is the adjacency of the motion
/// graph that [`PoseTable`] tabulates and the low level's per-view graphs read; whether a move
/// is legal depends on the occupancy.
#[inline]
pub fn move_targets(dims: Dims, pose: Pose) -> [u32; 6] {
    let mut moves = [OUTSIDE; 6];
    for (k, flat) in pose.drive_neighbours().into_iter().enumerate() {
        for (m, dz) in [0, 1, -1].into_iter().enumerate() {
            let to = Pose::new(flat.offset(0, 0, dz), pose.rotation);
            moves[3 * k + m] = to.index(dims).map_or(OUTSIDE, |i| i as u32);
        }
    }
    moves
}

/// For every pose of a world size and one carried length (RULES.md's rules,
/// [`Profile::Cuboid`]): the poses its moves reach, the cell below it, its robot cells and its
/// turning square, as dense indices ([`Pose::index`], [`Dims::index`]).
///
/// It holds the geometry only: whether a pose is legal, or a turn clear, in a given occupancy is
/// read from these cells by the caller ([`crate::is_legal`] and [`crate::turn_is_clear`] state
/// the rules; a search over the table must agree with [`crate::DistanceField`], which is the
/// untabulated reference).
#[derive(Clone, Debug)]
pub struct PoseTable {
    dims: Dims,
    carry: Carry,
    /// Per pose: the poses the moves reach, drive neighbours in [`Pose::drive_neighbours`]
    /// order, each at `dz = 0, +1, -1` (the order of [`crate::motions`]); `OUTSIDE` when out
    /// of the world.
    moves: Vec<[u32; 6]>,
    /// Per pose: the cell below, `OUTSIDE` on the floor.
    below: Vec<u32>,
    /// Per pose: its in-world robot cells ([`robot_cells`]), a range of `cells`.
    robot: Vec<(u32, u32)>,
    /// Per pose: its in-world turning square ([`turn_square`]), a range of `cells`.
    turn: Vec<(u32, u32)>,
    cells: Vec<u32>,
    /// Every boundary pose at the floor, in [`Profile::entry_poses`] order.
    entries: Vec<u32>,
}

impl PoseTable {
    /// The table of every pose of `dims` for a robot carrying `carry`.
    pub fn new(dims: Dims, carry: Carry) -> Self {
        let poses = 2 * dims.cell_count();
        let index = |c: Cell| dims.index(c).map_or(OUTSIDE, |i| i as u32);
        let pose_index = |p: Pose| p.index(dims).map_or(OUTSIDE, |i| i as u32);
        let mut table = PoseTable {
            dims,
            carry,
            moves: Vec::with_capacity(poses),
            below: Vec::with_capacity(poses),
            robot: Vec::with_capacity(poses),
            turn: Vec::with_capacity(poses),
            cells: Vec::new(),
            entries: Vec::new(),
        };
        for i in 0..poses {
            let p = Pose::from_index(dims, i);
            table.moves.push(move_targets(dims, p));
            table.below.push(if p.cell.z == 0 {
                OUTSIDE
            } else {
                index(p.cell.below())
            });
            let from = table.cells.len() as u32;
            table
                .cells
                .extend(robot_cells(p, carry).map(index).filter(|&c| c != OUTSIDE));
            let mid = table.cells.len() as u32;
            table
                .cells
                .extend(turn_square(p, carry).map(index).filter(|&c| c != OUTSIDE));
            table.robot.push((from, mid));
            table.turn.push((mid, table.cells.len() as u32));
        }
        // In an empty world every floor pose is legal, so these are all the boundary poses.
        table.entries = Profile::Cuboid
            .entry_poses(&Occupancy::empty(dims), carry)
            .into_iter()
            .map(pose_index)
            .collect();
        table
    }

    /// The world size.
    #[inline]
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// The carried length every pose of the table is for.
    #[inline]
    pub fn carry(&self) -> Carry {
        self.carry
    }

    /// The number of poses (two per cell).
    #[inline]
    pub fn len(&self) -> usize {
        self.moves.len()
    }

    /// Whether the world has no cell.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.moves.is_empty()
    }

    /// The poses the six moves from `pose` lead to, in [`crate::motions`]'s order, `OUTSIDE`
    /// where a move leaves the world. Whether a move is legal depends on the occupancy.
    #[inline]
    pub fn moves(&self, pose: usize) -> [u32; 6] {
        self.moves[pose]
    }

    /// The pose the turn from `pose` leads to: the same cell, the other rotation (rotation codes
    /// are 0 and 1, so it is the other index of the cell).
    #[inline]
    pub fn turned(pose: usize) -> usize {
        pose ^ 1
    }

    /// The cell below `pose`, `OUTSIDE` on the floor: it must be filled for a raised robot.
    #[inline]
    pub fn below(&self, pose: usize) -> u32 {
        self.below[pose]
    }

    /// The in-world cells `pose` occupies (the robot's and the carried block's): all must be
    /// empty for the pose to be legal.
    #[inline]
    pub fn robot_cells(&self, pose: usize) -> &[u32] {
        let (a, b) = self.robot[pose];
        &self.cells[a as usize..b as usize]
    }

    /// The in-world cells of the turning square of `pose`: all must be empty for a turn.
    #[inline]
    pub fn turn_square(&self, pose: usize) -> &[u32] {
        let (a, b) = self.turn[pose];
        &self.cells[a as usize..b as usize]
    }

    /// The boundary poses at the floor, where a robot may enter when they are legal, in
    /// [`Profile::entry_poses`] order.
    #[inline]
    pub fn entries(&self) -> &[u32] {
        &self.entries
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::BlockLength;
    use crate::rules::{is_legal, turn_is_clear};
    use crate::{DistanceField, motions};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn filled(bits: &[u64], c: u32) -> bool {
        bits[(c >> 6) as usize] >> (c & 63) & 1 == 1
    }

    /// A breadth-first search over the table, reading legality from its cells.
    fn distances(table: &PoseTable, occ: &Occupancy) -> Vec<u32> {
        let words = occ.words();
        let legal = |p: usize| {
            let below = table.below(p);
            (below == OUTSIDE || filled(words, below))
                && !table.robot_cells(p).iter().any(|&c| filled(words, c))
        };
        let mut dist = vec![u32::MAX; table.len()];
        let mut queue = std::collections::VecDeque::new();
        for &p in table.entries() {
            if legal(p as usize) && dist[p as usize] == u32::MAX {
                dist[p as usize] = 1;
                queue.push_back(p as usize);
            }
        }
        while let Some(p) = queue.pop_front() {
            let turn_clear = !table.turn_square(p).iter().any(|&c| filled(words, c));
            let turned = PoseTable::turned(p);
            let next = table
                .moves(p)
                .into_iter()
                .filter(|&q| q != OUTSIDE)
                .map(|q| q as usize)
                .chain(turn_clear.then_some(turned));
            for q in next {
                if dist[q] == u32::MAX && legal(q) {
                    dist[q] = dist[p] + 1;
                    queue.push_back(q);
                }
            }
        }
        dist
    }

    #[test]
    fn the_table_is_the_motion_rules() {
        let mut rng = ChaCha8Rng::seed_from_u64(26);
        for round in 0..60 {
            let dims = Dims::new(rng.random_range(3..8), rng.random_range(3..8), 4).unwrap();
            let mut occ = Occupancy::empty(dims);
            // Random towers, so that there are raised poses and blocked turns.
            for _ in 0..rng.random_range(0..12) {
                let (x, y) = (rng.random_range(0..dims.x()), rng.random_range(0..dims.y()));
                for z in 0..rng.random_range(1..3) {
                    occ.set(Cell::new(x, y, z), true);
                }
            }
            let carry = [None, Some(BlockLength::ONE), Some(BlockLength::THREE)][round % 3];
            let table = PoseTable::new(dims, carry);
            assert_eq!(table.len(), 2 * dims.cell_count());
            for i in 0..table.len() {
                let p = Pose::from_index(dims, i);
                let words = occ.words();
                let legal = (table.below(i) == OUTSIDE || filled(words, table.below(i)))
                    && !table.robot_cells(i).iter().any(|&c| filled(words, c));
                assert_eq!(legal, is_legal(&occ, p, carry), "{p:?}");
                if !legal {
                    continue;
                }
                let clear = !table.turn_square(i).iter().any(|&c| filled(words, c));
                assert_eq!(clear, turn_is_clear(&occ, p, carry), "{p:?}");
                let legal_moves: Vec<Pose> = table
                    .moves(i)
                    .into_iter()
                    .filter(|&q| {
                        q != OUTSIDE && is_legal(&occ, Pose::from_index(dims, q as usize), carry)
                    })
                    .map(|q| Pose::from_index(dims, q as usize))
                    .collect();
                let expected: Vec<Pose> = motions(&occ, p, carry)
                    .filter(|(_, q)| q.cell != p.cell)
                    .map(|(_, q)| q)
                    .collect();
                assert_eq!(legal_moves, expected, "{p:?}");
                assert_eq!(
                    Pose::from_index(dims, PoseTable::turned(i)),
                    Pose::new(p.cell, p.rotation.flipped())
                );
            }
            let field = DistanceField::from_depot(&occ, carry);
            let by_table = distances(&table, &occ);
            for (i, &d) in by_table.iter().enumerate() {
                let p = Pose::from_index(dims, i);
                assert_eq!((d != u32::MAX).then_some(d), field.distance(p), "{p:?}");
            }
        }
    }
}
