//! Helpers shared by the integration tests: the shared data folder, an independent plan
//! validator, a joint-state optimal oracle and random small instances.
#![allow(dead_code)]

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::path::PathBuf;

use macc_cbs::mapf::{Cell, Grid, MapfInstance};
use proptest::prelude::*;

/// Random instances from `shape` = (width, height, agents, p): a `width × height` grid whose
/// cells are free with probability `p`, and up to `agents` agents (at least two) with distinct
/// starts and distinct goals, their cells freed.
pub fn random_instances(
    shape: impl Strategy<Value = (u32, u32, usize, f64)>,
) -> impl Strategy<Value = MapfInstance> {
    shape
        .prop_flat_map(|(w, h, k, p)| {
            let n = (w * h) as usize;
            (
                Just((w, h)),
                proptest::collection::vec(proptest::bool::weighted(p), n),
                proptest::sample::subsequence((0..n).collect::<Vec<_>>(), k.min(n)),
                proptest::sample::subsequence((0..n).collect::<Vec<_>>(), k.min(n)).prop_shuffle(),
            )
        })
        .prop_filter_map(
            "agents need free distinct starts",
            |((w, h), mut free, starts, goals)| {
                let cell = |i: usize| Cell::new(i as u32 % w, i as u32 / w);
                for &i in starts.iter().chain(&goals) {
                    free[i] = true;
                }
                let agents: Vec<(Cell, Cell)> = starts
                    .iter()
                    .zip(&goals)
                    .map(|(&s, &g)| (cell(s), cell(g)))
                    .collect();
                if agents.len() < 2 {
                    return None;
                }
                MapfInstance::new(Grid::new(w, h, free).ok()?, &agents).ok()
            },
        )
}

/// The published MAPF data: `shared/mapf` in the nearest ancestor of the crate that has one
/// (`../shared/mapf` beside the repository), or a panic saying it is absent.
pub fn shared_mapf() -> PathBuf {
    let crate_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let found = crate_dir
        .ancestors()
        .map(|d| d.join("shared/mapf"))
        .find(|d| d.is_dir());
    found.unwrap_or_else(|| {
        panic!(
            "../shared is absent: the MAPF data was expected in shared/mapf beside the repository (searched the ancestors of {})",
            crate_dir.display()
        )
    })
}

/// Checks `paths` against the MAPF rules independently of the solver and returns the sum of
/// costs (Σ of last arrival times).
pub fn validate(inst: &MapfInstance, paths: &[Vec<Cell>]) -> u64 {
    let grid = inst.grid();
    assert_eq!(paths.len(), inst.num_agents());
    let end = paths.iter().map(|p| p.len()).max().unwrap_or(1);
    let at = |a: usize, t: usize| paths[a][t.min(paths[a].len() - 1)];
    let mut soc = 0;
    for (a, p) in paths.iter().enumerate() {
        assert_eq!(p[0], inst.starts()[a], "agent {a} start");
        assert_eq!(*p.last().unwrap(), inst.goals()[a], "agent {a} goal");
        for w in p.windows(2) {
            assert!(grid.is_free(w[1]));
            assert!(
                w[0].x.abs_diff(w[1].x) + w[0].y.abs_diff(w[1].y) <= 1,
                "agent {a} jumps"
            );
        }
        // The cost is the last arrival: the path must not end with a redundant wait at the goal.
        let last_arrival = p
            .iter()
            .rposition(|&c| c != inst.goals()[a])
            .map_or(0, |i| i + 1);
        assert_eq!(
            last_arrival,
            p.len() - 1,
            "agent {a} path has trailing waits"
        );
        soc += last_arrival as u64;
    }
    for t in 0..end {
        for a in 0..paths.len() {
            for b in a + 1..paths.len() {
                assert_ne!(at(a, t), at(b, t), "vertex conflict of {a} and {b} at {t}");
                if t + 1 < end {
                    let swap = at(a, t) == at(b, t + 1)
                        && at(a, t + 1) == at(b, t)
                        && at(a, t) != at(a, t + 1);
                    assert!(!swap, "swap of {a} and {b} at {t}");
                }
            }
        }
    }
    soc
}

/// The optimal sum of costs by Dijkstra over joint states (positions, finished flags), or `None`
/// if the goal configuration is unreachable. A finished agent stays at its goal forever at no cost;
/// every other agent pays 1 per step; an agent at its goal may finish after any step.
pub fn oracle_soc(inst: &MapfInstance) -> Option<u64> {
    let grid = inst.grid();
    let k = inst.num_agents();
    let starts: Vec<Cell> = inst.starts().to_vec();
    let goals: Vec<Cell> = inst.goals().to_vec();
    let moves = |c: Cell| -> Vec<Cell> {
        let mut v = vec![c];
        for (dx, dy) in [(0i64, -1i64), (-1, 0), (1, 0), (0, 1)] {
            let (x, y) = (c.x as i64 + dx, c.y as i64 + dy);
            if x >= 0 && y >= 0 && grid.is_free(Cell::new(x as u32, y as u32)) {
                v.push(Cell::new(x as u32, y as u32));
            }
        }
        v
    };
    type S = (Vec<Cell>, u32);
    let mut dist: HashMap<S, u64> = HashMap::new();
    let mut heap = BinaryHeap::new();
    // Agents already at their goal may finish at time 0.
    let push_finishing =
        |pos: Vec<Cell>,
         mask: u32,
         d: u64,
         dist: &mut HashMap<S, u64>,
         heap: &mut BinaryHeap<Reverse<(u64, Vec<Cell>, u32)>>| {
            let can: Vec<usize> = (0..k)
                .filter(|&a| mask & (1 << a) == 0 && pos[a] == goals[a])
                .collect();
            for sub in 0..(1u32 << can.len()) {
                let mut m = mask;
                for (i, &a) in can.iter().enumerate() {
                    if sub & (1 << i) != 0 {
                        m |= 1 << a;
                    }
                }
                let key = (pos.clone(), m);
                if dist.get(&key).is_none_or(|&old| d < old) {
                    dist.insert(key, d);
                    heap.push(Reverse((d, pos.clone(), m)));
                }
            }
        };
    push_finishing(starts, 0, 0, &mut dist, &mut heap);
    let all = (1u32 << k) - 1;
    while let Some(Reverse((d, pos, mask))) = heap.pop() {
        if dist.get(&(pos.clone(), mask)) != Some(&d) {
            continue;
        }
        if mask == all {
            return Some(d);
        }
        let step_cost = (0..k).filter(|&a| mask & (1 << a) == 0).count() as u64;
        // Enumerate joint moves.
        let options: Vec<Vec<Cell>> = (0..k)
            .map(|a| {
                if mask & (1 << a) != 0 {
                    vec![pos[a]]
                } else {
                    moves(pos[a])
                }
            })
            .collect();
        let mut idx = vec![0usize; k];
        loop {
            let next: Vec<Cell> = (0..k).map(|a| options[a][idx[a]]).collect();
            let ok = (0..k).all(|a| {
                (a + 1..k).all(|b| {
                    next[a] != next[b]
                        && !(next[a] == pos[b] && next[b] == pos[a] && pos[a] != next[a])
                })
            });
            if ok {
                push_finishing(next, mask, d + step_cost, &mut dist, &mut heap);
            }
            let mut i = 0;
            while i < k {
                idx[i] += 1;
                if idx[i] < options[i].len() {
                    break;
                }
                idx[i] = 0;
                i += 1;
            }
            if i == k {
                break;
            }
        }
    }
    None
}

/// A grid from rows of `.` (free) and anything else (blocked).
pub fn grid(rows: &[&str]) -> Grid {
    Grid::from_rows(rows)
}

/// The optimal makespan: breadth-first search over joint configurations (every agent waits or
/// moves each step, no vertex or swap conflicts) from the starts to the goals.
pub fn oracle_makespan(inst: &MapfInstance) -> Option<u64> {
    let grid = inst.grid();
    let k = inst.num_agents();
    let moves = |c: Cell| -> Vec<Cell> {
        let mut v = vec![c];
        v.extend(grid.neighbours(c));
        v
    };
    let start: Vec<Cell> = inst.starts().to_vec();
    let goal: Vec<Cell> = inst.goals().to_vec();
    let mut dist: HashMap<Vec<Cell>, u64> = HashMap::new();
    let mut queue = std::collections::VecDeque::new();
    dist.insert(start.clone(), 0);
    queue.push_back(start);
    while let Some(pos) = queue.pop_front() {
        let d = dist[&pos];
        if pos == goal {
            return Some(d);
        }
        let options: Vec<Vec<Cell>> = pos.iter().map(|&c| moves(c)).collect();
        let mut idx = vec![0usize; k];
        loop {
            let next: Vec<Cell> = (0..k).map(|a| options[a][idx[a]]).collect();
            let ok = (0..k).all(|a| {
                (a + 1..k).all(|b| {
                    next[a] != next[b]
                        && !(next[a] == pos[b] && next[b] == pos[a] && pos[a] != next[a])
                })
            });
            if ok && !dist.contains_key(&next) {
                dist.insert(next.clone(), d + 1);
                queue.push_back(next);
            }
            let mut i = 0;
            while i < k {
                idx[i] += 1;
                if idx[i] < options[i].len() {
                    break;
                }
                idx[i] = 0;
                i += 1;
            }
            if i == k {
                break;
            }
        }
    }
    None
}
