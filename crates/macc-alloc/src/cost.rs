//! The task × agent cost matrix.

/// Error returned by [`CostMatrix::from_rows`] when the rows do not all have the same length.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cost matrix row {row} has {found} entries, expected {expected} (the length of row 0)")]
pub struct RaggedRowsError {
    /// Index of the first row whose length differs from row 0.
    pub row: usize,
    /// Length of row 0.
    pub expected: usize,
    /// Length of the offending row.
    pub found: usize,
}

/// A dense **tasks × agents** matrix of costs: `get(task, agent)` is `Some(cost)` when `agent` can
/// perform `task` at that cost, and `None` when it cannot ("impossible").
///
/// Stored row-major (one row per task). The shape is fixed at construction, so every
/// `(task, agent)` pair with `task < n_tasks` and `agent < n_agents` has exactly one entry.
/// Both dimensions are limited to `u32::MAX - 1` (checked at construction) so that the allocator
/// can use compact `u32` indices internally.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CostMatrix {
    n_tasks: usize,
    n_agents: usize,
    cells: Vec<Option<u64>>,
}

fn check_shape(n_tasks: usize, n_agents: usize) -> usize {
    assert!(
        n_tasks < u32::MAX as usize && n_agents < u32::MAX as usize,
        "CostMatrix: {n_tasks} x {n_agents} exceeds the u32 index range"
    );
    n_tasks
        .checked_mul(n_agents)
        .expect("CostMatrix: n_tasks * n_agents overflows usize")
}

impl CostMatrix {
    /// A matrix in which every entry is impossible (`None`).
    ///
    /// # Panics
    /// If a dimension is `>= u32::MAX` or the product overflows `usize`.
    #[must_use]
    pub fn new(n_tasks: usize, n_agents: usize) -> Self {
        let len = check_shape(n_tasks, n_agents);
        Self {
            n_tasks,
            n_agents,
            cells: vec![None; len],
        }
    }

    /// Builds the matrix from `cost(task, agent)`, called once per entry in row-major order.
    ///
    /// # Panics
    /// Same conditions as [`CostMatrix::new`].
    #[must_use]
    pub fn from_fn(
        n_tasks: usize,
        n_agents: usize,
        mut cost: impl FnMut(usize, usize) -> Option<u64>,
    ) -> Self {
        let len = check_shape(n_tasks, n_agents);
        let mut cells = Vec::with_capacity(len);
        for t in 0..n_tasks {
            for a in 0..n_agents {
                cells.push(cost(t, a));
            }
        }
        Self {
            n_tasks,
            n_agents,
            cells,
        }
    }

    /// Builds the matrix from one row per task. An empty slice gives a 0 × 0 matrix (use
    /// [`CostMatrix::new`] for 0 tasks and some agents).
    ///
    /// # Errors
    /// [`RaggedRowsError`] if the rows do not all have the length of row 0.
    ///
    /// # Panics
    /// Same conditions as [`CostMatrix::new`].
    pub fn from_rows<R: AsRef<[Option<u64>]>>(rows: &[R]) -> Result<Self, RaggedRowsError> {
        let n_agents = rows.first().map_or(0, |r| r.as_ref().len());
        if let Some((row, r)) = rows
            .iter()
            .enumerate()
            .find(|(_, r)| r.as_ref().len() != n_agents)
        {
            return Err(RaggedRowsError {
                row,
                expected: n_agents,
                found: r.as_ref().len(),
            });
        }
        let len = check_shape(rows.len(), n_agents);
        let mut cells = Vec::with_capacity(len);
        for r in rows {
            cells.extend_from_slice(r.as_ref());
        }
        Ok(Self {
            n_tasks: rows.len(),
            n_agents,
            cells,
        })
    }

    /// Number of tasks (rows).
    #[must_use]
    pub fn n_tasks(&self) -> usize {
        self.n_tasks
    }

    /// Number of agents (columns).
    #[must_use]
    pub fn n_agents(&self) -> usize {
        self.n_agents
    }

    /// Cost of `agent` doing `task`, or `None` if impossible.
    ///
    /// # Panics
    /// If `task >= n_tasks` or `agent >= n_agents`.
    #[must_use]
    pub fn get(&self, task: usize, agent: usize) -> Option<u64> {
        self.cells[self.index(task, agent)]
    }

    /// Sets the cost of `agent` doing `task` (`None` = impossible).
    ///
    /// # Panics
    /// If `task >= n_tasks` or `agent >= n_agents`.
    pub fn set(&mut self, task: usize, agent: usize, cost: Option<u64>) {
        let i = self.index(task, agent);
        self.cells[i] = cost;
    }

    /// The costs of every agent for `task`, indexed by agent.
    ///
    /// # Panics
    /// If `task >= n_tasks`.
    #[must_use]
    pub fn row(&self, task: usize) -> &[Option<u64>] {
        assert!(task < self.n_tasks, "task {task} out of range");
        &self.cells[task * self.n_agents..(task + 1) * self.n_agents]
    }

    fn index(&self, task: usize, agent: usize) -> usize {
        assert!(
            task < self.n_tasks && agent < self.n_agents,
            "entry ({task}, {agent}) outside a {} x {} cost matrix",
            self.n_tasks,
            self.n_agents
        );
        task * self.n_agents + agent
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn construction_and_access() {
        let m = CostMatrix::from_rows(&[vec![Some(1), None], vec![Some(3), Some(4)]]).unwrap();
        assert_eq!((m.n_tasks(), m.n_agents()), (2, 2));
        assert_eq!(m.get(0, 1), None);
        assert_eq!(m.get(1, 0), Some(3));
        assert_eq!(m.row(1), &[Some(3), Some(4)]);
        let f = CostMatrix::from_fn(2, 2, |t, a| m.get(t, a));
        assert_eq!(f, m);
        let mut n = CostMatrix::new(2, 2);
        n.set(0, 0, Some(1));
        n.set(1, 0, Some(3));
        n.set(1, 1, Some(4));
        assert_eq!(n, m);
    }

    #[test]
    fn ragged_rows_are_rejected() {
        let err = CostMatrix::from_rows(&[vec![Some(1), None], vec![Some(3)]]).unwrap_err();
        assert_eq!(
            err,
            RaggedRowsError {
                row: 1,
                expected: 2,
                found: 1
            }
        );
    }

    #[test]
    #[should_panic(expected = "outside")]
    fn out_of_range_access_panics() {
        let _ = CostMatrix::new(2, 3).get(0, 3);
    }
}
