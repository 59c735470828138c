//! A MAPF instance (grid, starts, goals) and its joint-configuration feasibility check.

use std::collections::VecDeque;

use super::{Cell, Endpoint, Grid, InstanceError, MAX_AGENTS};

/// A MAPF instance: a grid and each agent's start and goal.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MapfInstance {
    pub(crate) grid: Grid,
    pub(crate) starts: Vec<Cell>,
    pub(crate) goals: Vec<Cell>,
}

impl MapfInstance {
    /// An instance; `agents[a]` is `(start, goal)` of agent `a`. Fails if a start or goal is
    /// outside the grid or blocked, or two agents share a start.
    pub fn new(grid: Grid, agents: &[(Cell, Cell)]) -> Result<Self, InstanceError> {
        if agents.len() > MAX_AGENTS {
            return Err(InstanceError::TooManyAgents {
                agents: agents.len(),
            });
        }
        for (agent, &(start, goal)) in agents.iter().enumerate() {
            for (endpoint, cell) in [(Endpoint::Start, start), (Endpoint::Goal, goal)] {
                if !grid.contains(cell) {
                    return Err(InstanceError::OutOfGrid {
                        agent,
                        endpoint,
                        cell,
                        width: grid.width,
                        height: grid.height,
                    });
                }
                if !grid.is_free(cell) {
                    return Err(InstanceError::OnObstacle {
                        agent,
                        endpoint,
                        cell,
                    });
                }
            }
            if let Some(first) = agents[..agent].iter().position(|&(s, _)| s == start) {
                return Err(InstanceError::SharedStart {
                    first,
                    second: agent,
                    cell: start,
                });
            }
        }
        Ok(MapfInstance {
            grid,
            starts: agents.iter().map(|a| a.0).collect(),
            goals: agents.iter().map(|a| a.1).collect(),
        })
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The number of agents.
    pub fn num_agents(&self) -> usize {
        self.starts.len()
    }

    /// The start cells, by agent.
    pub fn starts(&self) -> &[Cell] {
        &self.starts
    }

    /// The goal cells, by agent.
    pub fn goals(&self) -> &[Cell] {
        &self.goals
    }
}

/// Whether the goal configuration is reachable from the start configuration (breadth-first search
/// over joint configurations, ignoring time and cost).
pub(crate) fn joint_reachable(inst: &MapfInstance) -> bool {
    let grid = &inst.grid;
    let nbrs: Vec<Vec<u32>> = (0..grid.free.len())
        .map(|i| {
            let c = grid.cell(i);
            std::iter::once(c)
                .chain(grid.neighbours(c))
                .map(|n| grid.index(n) as u32)
                .collect()
        })
        .collect();
    let start: Vec<u32> = inst.starts.iter().map(|&c| grid.index(c) as u32).collect();
    let goal: Vec<u32> = inst.goals.iter().map(|&c| grid.index(c) as u32).collect();
    let mut seen = hashbrown::HashSet::new();
    let mut queue = VecDeque::new();
    seen.insert(start.clone());
    queue.push_back(start);
    let mut next = Vec::with_capacity(goal.len());
    while let Some(cur) = queue.pop_front() {
        if cur == goal {
            return true;
        }
        expand_joint(&cur, &nbrs, &mut next, &mut |n: &[u32]| {
            if !seen.contains(n) {
                seen.insert(n.to_vec());
                queue.push_back(n.to_vec());
            }
        });
    }
    false
}

/// Calls `visit` with every joint successor of `cur` without vertex or swap conflicts.
fn expand_joint(
    cur: &[u32],
    nbrs: &[Vec<u32>],
    next: &mut Vec<u32>,
    visit: &mut dyn FnMut(&[u32]),
) {
    let i = next.len();
    if i == cur.len() {
        visit(next);
        return;
    }
    for &n in &nbrs[cur[i] as usize] {
        let clash =
            (0..i).any(|j| next[j] == n || (n == cur[j] && next[j] == cur[i] && n != cur[i]));
        if !clash {
            next.push(n);
            expand_joint(cur, nbrs, next, visit);
            next.pop();
        }
    }
}
