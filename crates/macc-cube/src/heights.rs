//! The cube world as a heightmap: one stack of cubes per column, the outer ring always empty.

use macc_world::profile::{NEIGHBOURS, is_outer_ring};
use macc_world::{Block, BlockLength, Cell, Dims, Rotation};
use std::collections::VecDeque;

/// Distance value of a column no robot can reach.
pub const UNREACHABLE: u16 = u16::MAX;

/// The columns of a world and their neighbourhoods, fixed for a whole search.
#[derive(Clone, Debug)]
pub struct Columns {
    dims: Dims,
    /// Four-neighbours of every column (in [`NEIGHBOURS`] order, those inside the world).
    neighbours: Vec<Vec<usize>>,
    /// Whether a column is in the outer ring (where robots enter and leave).
    ring: Vec<bool>,
    /// Manhattan distance of each column to the nearest ring column.
    ring_distance: Vec<u16>,
}

impl Columns {
    /// The columns of a world of size `dims`: column `(x, y)` has index `x · dims.y + y`.
    pub fn new(dims: Dims) -> Self {
        let (nx, ny) = (dims.x(), dims.y());
        let n = (nx * ny) as usize;
        let mut neighbours = vec![Vec::new(); n];
        let mut ring = vec![false; n];
        let mut ring_distance = vec![0u16; n];
        for x in 0..nx {
            for y in 0..ny {
                let i = (x * ny + y) as usize;
                ring[i] = is_outer_ring(dims, Cell::new(x, y, 0));
                let d = x.min(y).min(nx - 1 - x).min(ny - 1 - y);
                ring_distance[i] = d as u16;
                for (dx, dy) in NEIGHBOURS {
                    let (a, b) = (x + dx, y + dy);
                    if (0..nx).contains(&a) && (0..ny).contains(&b) {
                        neighbours[i].push((a * ny + b) as usize);
                    }
                }
            }
        }
        Self {
            dims,
            neighbours,
            ring,
            ring_distance,
        }
    }

    /// The size of the world.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// The number of columns (`dims.x · dims.y`).
    pub fn len(&self) -> usize {
        self.ring.len()
    }

    /// Whether the world has no column at all.
    pub fn is_empty(&self) -> bool {
        self.ring.is_empty()
    }

    /// The four-neighbours of column `c` that lie inside the world, in [`NEIGHBOURS`] order.
    pub fn neighbours(&self, c: usize) -> &[usize] {
        &self.neighbours[c]
    }

    /// Whether column `c` is in the outer ring, where robots enter and leave the world.
    pub fn is_ring(&self, c: usize) -> bool {
        self.ring[c]
    }

    /// The Manhattan distance of column `c` to the nearest ring column (0 on the ring).
    pub fn ring_distance(&self, c: usize) -> u16 {
        self.ring_distance[c]
    }

    /// The index of column `(x, y)`; `(x, y)` must lie inside the world.
    pub fn index(&self, x: i32, y: i32) -> usize {
        (x * self.dims.y() + y) as usize
    }

    /// The `(x, y)` position of column `c`, the inverse of [`Columns::index`].
    pub fn xy(&self, c: usize) -> (i32, i32) {
        let ny = self.dims.y() as usize;
        ((c / ny) as i32, (c % ny) as i32)
    }

    /// The cell a robot standing on column `c` of height `h` occupies.
    pub fn standing_cell(&self, c: usize, h: u8) -> Cell {
        let (x, y) = self.xy(c);
        Cell::new(x, y, i32::from(h))
    }

    /// The cube at level `z` of column `c` (rotation 0: cube rotations mean nothing here).
    pub fn cube(&self, c: usize, z: u8) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, self.standing_cell(c, z))
    }

    /// The Manhattan distance between columns `a` and `b`, in moves.
    pub fn manhattan(&self, a: usize, b: usize) -> u16 {
        let (ax, ay) = self.xy(a);
        let (bx, by) = self.xy(b);
        ((ax - bx).abs() + (ay - by).abs()) as u16
    }

    /// Move distances of every column from the ring (entering is free, so a ring column is at
    /// 0), for robots that step to a four-neighbour whose height differs by at most one and
    /// stand on top of each column. A robot may not stand at the top layer's ceiling.
    pub fn distances(&self, heights: &[u8]) -> Vec<u16> {
        let top = self.dims.z();
        let mut dist = vec![UNREACHABLE; heights.len()];
        let mut queue = VecDeque::new();
        for c in 0..heights.len() {
            if self.ring[c] && heights[c] == 0 {
                dist[c] = 0;
                queue.push_back(c);
            }
        }
        while let Some(c) = queue.pop_front() {
            for &m in &self.neighbours[c] {
                if dist[m] == UNREACHABLE
                    && heights[m].abs_diff(heights[c]) <= 1
                    && i32::from(heights[m]) < top
                {
                    dist[m] = dist[c] + 1;
                    queue.push_back(m);
                }
            }
        }
        dist
    }

    /// Whether one robot alone can add (`deliver`) or remove the top cube of column `c` in the
    /// world of `heights`: a neighbour at the block's level that a robot reaches from the ring
    /// before the action and gets back from after it. `false` for a pick-up from an empty
    /// column or a delivery onto a full one.
    pub fn is_executable(&self, heights: &[u8], c: usize, deliver: bool) -> bool {
        let top = u8::try_from(self.dims.z()).unwrap_or(u8::MAX);
        if self.ring[c] || (deliver && heights[c] >= top) || (!deliver && heights[c] == 0) {
            return false;
        }
        let z = if deliver { heights[c] } else { heights[c] - 1 };
        let before = self.distances(heights);
        let mut after_heights = heights.to_vec();
        after_heights[c] = if deliver { z + 1 } else { z };
        let after = self.distances(&after_heights);
        self.neighbours[c]
            .iter()
            .any(|&n| heights[n] == z && before[n] != UNREACHABLE && after[n] != UNREACHABLE)
    }
}
