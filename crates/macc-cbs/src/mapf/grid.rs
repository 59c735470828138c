//! Grid cells and the grid of free and blocked cells.

use std::collections::VecDeque;
use std::fmt;

use super::InstanceError;

/// A grid cell: `x` is the column, `y` the row, `(0, 0)` the top left.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct Cell {
    /// Column.
    pub x: u32,
    /// Row.
    pub y: u32,
}

impl Cell {
    /// The cell at column `x`, row `y`.
    pub const fn new(x: u32, y: u32) -> Self {
        Cell { x, y }
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// A rectangular grid of free and blocked cells.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Grid {
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) free: Vec<bool>,
}

impl Grid {
    /// A grid from its size and the free flag of every cell, row by row.
    pub fn new(width: u32, height: u32, free: Vec<bool>) -> Result<Self, InstanceError> {
        if free.len() as u64 != u64::from(width) * u64::from(height) {
            return Err(InstanceError::GridSize {
                width,
                height,
                cells: free.len(),
            });
        }
        Ok(Grid {
            width,
            height,
            free,
        })
    }

    /// A grid from text rows: `.` is free, anything else blocked. Rows shorter than the longest
    /// are padded with blocked cells.
    pub fn from_rows(rows: &[&str]) -> Self {
        let width = rows.iter().map(|r| r.chars().count()).max().unwrap_or(0);
        let mut free = Vec::with_capacity(width * rows.len());
        for row in rows {
            let mut n = 0;
            for c in row.chars() {
                free.push(c == '.');
                n += 1;
            }
            free.extend(std::iter::repeat_n(false, width - n));
        }
        Grid {
            width: width as u32,
            height: rows.len() as u32,
            free,
        }
    }

    /// The width (number of columns).
    pub fn width(&self) -> u32 {
        self.width
    }

    /// The height (number of rows).
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Whether `cell` is inside the grid.
    pub fn contains(&self, cell: Cell) -> bool {
        cell.x < self.width && cell.y < self.height
    }

    /// Whether `cell` is inside the grid and free.
    pub fn is_free(&self, cell: Cell) -> bool {
        self.contains(cell) && self.free[self.index(cell)]
    }

    /// The number of free cells.
    pub fn free_cells(&self) -> usize {
        self.free.iter().filter(|&&f| f).count()
    }

    pub(crate) fn index(&self, cell: Cell) -> usize {
        cell.y as usize * self.width as usize + cell.x as usize
    }

    pub(crate) fn cell(&self, index: usize) -> Cell {
        Cell::new(
            (index % self.width as usize) as u32,
            (index / self.width as usize) as u32,
        )
    }

    /// The free 4-neighbours of `cell`, in the order up, left, right, down.
    pub fn neighbours(&self, cell: Cell) -> impl Iterator<Item = Cell> + '_ {
        let Cell { x, y } = cell;
        [
            (y > 0).then(|| Cell::new(x, y - 1)),
            (x > 0).then(|| Cell::new(x - 1, y)),
            Some(Cell::new(x + 1, y)),
            Some(Cell::new(x, y + 1)),
        ]
        .into_iter()
        .flatten()
        .filter(|&c| self.is_free(c))
    }

    /// Breadth-first distances from `from` to every cell (`u32::MAX` where unreachable).
    pub fn distances_from(&self, from: Cell) -> Vec<u32> {
        let mut dist = vec![u32::MAX; self.free.len()];
        if !self.is_free(from) {
            return dist;
        }
        let mut queue = VecDeque::new();
        dist[self.index(from)] = 0;
        queue.push_back(from);
        while let Some(c) = queue.pop_front() {
            let d = dist[self.index(c)];
            for n in self.neighbours(c) {
                let i = self.index(n);
                if dist[i] == u32::MAX {
                    dist[i] = d + 1;
                    queue.push_back(n);
                }
            }
        }
        dist
    }
}
