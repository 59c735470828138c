//! The workspace matrix (Algorithm 1) and its graph `G` with the reservoir node `S`.

use crate::{Heightmap, TreeError};

/// Node id meaning "no node" (the parent of the root, or a node outside a partial tree).
pub(crate) const NONE: u32 = u32::MAX;

/// Largest workspace the planner accepts (cells), to refuse absurd heights instead of exhausting
/// memory.
pub(crate) const MAX_CELLS: u64 = 1 << 24;

/// The workspace matrix `W` of Algorithm 1 and the graph `G` over its cells plus the reservoir `S`.
///
/// Workspace cell `(r, c)` is node `r * cols + c`; the reservoir `S` is node `rows * cols` and has
/// weight 0. Cell `(r, c)` lies at goal coordinates `(r + origin_x, c + origin_y)`.
#[derive(Clone, Debug)]
pub(crate) struct Workspace {
    pub rows: usize,
    pub cols: usize,
    pub origin_x: i64,
    pub origin_y: i64,
    /// Node weights, one per node including `S` (last, 0).
    pub heights: Vec<u32>,
}

impl Workspace {
    /// Algorithm 1, with 0-based indices: the borders are the extreme values of `i ∓ (R[i][j] − 1)`
    /// and `j ∓ (R[i][j] − 1)` over **all** cells (a height-0 cell contributes `i + 1` and `i − 1`,
    /// exactly as in the paper), and the workspace is the rectangle between them.
    pub fn new(goal: &Heightmap) -> Result<Self, TreeError> {
        let (mut top, mut bottom, mut left, mut right) = (i64::MAX, i64::MIN, i64::MAX, i64::MIN);
        for x in 0..goal.rows() {
            for y in 0..goal.cols() {
                let h = i64::from(goal.get(x, y).unwrap_or(0));
                let (i, j) = (x as i64, y as i64);
                top = top.min(i - h + 1);
                bottom = bottom.max(i + h - 1);
                left = left.min(j - h + 1);
                right = right.max(j + h - 1);
            }
        }
        let rows = (bottom - top + 1).max(0);
        let cols = (right - left + 1).max(0);
        let cells = (rows as u64).saturating_mul(cols as u64);
        if cells > MAX_CELLS {
            return Err(TreeError::TooLarge {
                rows: rows as u64,
                cols: cols as u64,
            });
        }
        let (rows, cols) = (rows as usize, cols as usize);
        let mut heights = vec![0; rows * cols + 1];
        for x in 0..goal.rows() {
            for y in 0..goal.cols() {
                let h = goal.get(x, y).unwrap_or(0);
                if h == 0 {
                    continue;
                }
                // A tower of height >= 1 always lies inside the borders.
                let r = (x as i64 - top) as usize;
                let c = (y as i64 - left) as usize;
                heights[r * cols + c] = h;
            }
        }
        Ok(Self {
            rows,
            cols,
            origin_x: top,
            origin_y: left,
            heights,
        })
    }

    /// Number of workspace cells (nodes other than `S`).
    pub fn cells(&self) -> usize {
        self.rows * self.cols
    }

    /// The reservoir node `S`.
    pub fn reservoir(&self) -> u32 {
        self.cells() as u32
    }

    /// Total number of nodes of `G`, `S` included.
    pub fn nodes(&self) -> usize {
        self.cells() + 1
    }

    pub fn row_col(&self, node: u32) -> (usize, usize) {
        let n = node as usize;
        (n / self.cols, n % self.cols)
    }

    pub fn node(&self, r: usize, c: usize) -> u32 {
        (r * self.cols + c) as u32
    }

    /// Goal coordinates of a workspace cell.
    pub fn goal_xy(&self, node: u32) -> (i64, i64) {
        let (r, c) = self.row_col(node);
        (r as i64 + self.origin_x, c as i64 + self.origin_y)
    }

    pub fn is_boundary(&self, node: u32) -> bool {
        let (r, c) = self.row_col(node);
        r == 0 || c == 0 || r + 1 == self.rows || c + 1 == self.cols
    }

    /// Neighbours of a node in `G`: the 4-neighbour cells, plus `S` for a boundary cell; for `S`,
    /// every boundary cell.
    pub fn neighbors(&self, node: u32, out: &mut Vec<u32>) {
        out.clear();
        if node == self.reservoir() {
            out.extend((0..self.cells() as u32).filter(|&n| self.is_boundary(n)));
            return;
        }
        let (r, c) = self.row_col(node);
        if r > 0 {
            out.push(self.node(r - 1, c));
        }
        if r + 1 < self.rows {
            out.push(self.node(r + 1, c));
        }
        if c > 0 {
            out.push(self.node(r, c - 1));
        }
        if c + 1 < self.cols {
            out.push(self.node(r, c + 1));
        }
        if self.is_boundary(node) {
            out.push(self.reservoir());
        }
    }

    /// Every edge of `G` once: first the edges to `S` (boundary cells in row-major order), then for
    /// each cell in row-major order its edge to the right and its edge downwards.
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let s = self.reservoir();
        let mut edges: Vec<(u32, u32)> = (0..self.cells() as u32)
            .filter(|&n| self.is_boundary(n))
            .map(|n| (s, n))
            .collect();
        for r in 0..self.rows {
            for c in 0..self.cols {
                let n = self.node(r, c);
                if c + 1 < self.cols {
                    edges.push((n, self.node(r, c + 1)));
                }
                if r + 1 < self.rows {
                    edges.push((n, self.node(r + 1, c)));
                }
            }
        }
        edges
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn algorithm_1_pads_by_height_minus_one() {
        // One tower of height 3 in the corner of a 2x2 matrix: padding 2 above and to the left,
        // and on the far sides the tower reaches one cell past the matrix.
        let goal = Heightmap::from_rows(&[vec![3, 0], vec![0, 0]]).unwrap();
        let ws = Workspace::new(&goal).unwrap();
        assert_eq!((ws.origin_x, ws.origin_y), (-2, -2));
        assert_eq!((ws.rows, ws.cols), (5, 5));
        assert_eq!(ws.heights[ws.node(2, 2) as usize], 3);
        assert_eq!(ws.heights.iter().sum::<u32>(), 3);
        assert_eq!(ws.goal_xy(ws.node(2, 2)), (0, 0));
    }

    #[test]
    fn zero_cells_count_as_in_the_paper() {
        // Height-0 cells contribute i + 1 / i - 1: a tower of height 1 in the middle of a 3x3
        // matrix of zeros gives the 1x1 workspace of that tower alone.
        let goal = Heightmap::from_rows(&[vec![0, 0, 0], vec![0, 1, 0], vec![0, 0, 0]]).unwrap();
        let ws = Workspace::new(&goal).unwrap();
        assert_eq!((ws.rows, ws.cols, ws.origin_x, ws.origin_y), (1, 1, 1, 1));
        let mut out = Vec::new();
        ws.neighbors(0, &mut out);
        assert_eq!(out, vec![ws.reservoir()]);
    }

    #[test]
    fn graph_has_grid_edges_and_reservoir_edges() {
        let goal = Heightmap::from_rows(&[vec![1, 1, 1], vec![1, 1, 1], vec![1, 1, 1]]).unwrap();
        let ws = Workspace::new(&goal).unwrap();
        assert_eq!((ws.rows, ws.cols), (3, 3));
        let edges = ws.edges();
        // 8 boundary cells to S, 12 grid edges.
        assert_eq!(edges.len(), 8 + 12);
        let mut out = Vec::new();
        ws.neighbors(ws.node(1, 1), &mut out);
        assert_eq!(out.len(), 4);
        ws.neighbors(ws.node(0, 0), &mut out);
        assert_eq!(out.len(), 3);
        ws.neighbors(ws.reservoir(), &mut out);
        assert_eq!(out.len(), 8);
    }
}
