//! The classic MAPF domain: successors, goal test, heuristic, horizon, conflict detection,
//! branching and the conflict avoidance table.

use std::sync::{Arc, Mutex};

use hashbrown::HashMap;

use super::instance::joint_reachable;
use super::symmetry::ArrivalCache;
use super::{Cell, MapfConflict, MapfConstraint, MapfInstance};
use crate::domain::{AgentId, ConflictDetection, Cost, Domain, NodeView, Path, Time, Unsupported};
use crate::search::config::{CorridorReasoning, RectangleReasoning, SymmetryReasoning};

/// Which agent occupies each cell at each time over the other agents' plans, after its last
/// arrival an agent staying at its goal forever: per cell, its visits (time, agent) and its
/// parked agent (from its arrival on), in a table of the visited cells only.
#[derive(Debug, Clone, Default)]
pub struct OccupancyTable {
    /// `first[c]..first[c + 1]` are the entries of cell index `c`.
    first: Vec<u32>,
    /// (time, agent, parked): the agent is in the cell at `time`, or from `time` on if parked.
    entries: Vec<(u32, u16, bool)>,
    width: usize,
}

impl OccupancyTable {
    /// The agent plus one in `c` at `t` (0 for none).
    fn at(&self, c: &Cell, t: Time) -> u16 {
        let i = c.y as usize * self.width + c.x as usize;
        let (lo, hi) = (self.first[i] as usize, self.first[i + 1] as usize);
        for &(time, agent, parked) in &self.entries[lo..hi] {
            let time = Time::from(time);
            if time == t || (parked && t >= time) {
                return agent + 1;
            }
        }
        0
    }
}

/// Whether a conflict with an agent that already stays at its goal is resolved by target
/// reasoning: a [`MapfConflict::Target`], split into "that agent arrives later" and "the other
/// keeps out of the goal from then on" ([`MapfConstraint::AvoidFrom`]). Off, it is an ordinary
/// vertex conflict. Both give the same optimal costs; target reasoning needs fewer splits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TargetReasoning {
    /// Target conflicts (the default).
    #[default]
    On,
    /// Vertex conflicts only.
    Off,
}

/// The classic MAPF [`Domain`] of a [`MapfInstance`]: unit-cost moves and waits, vertex and edge
/// conflicts, agents staying at their goals.
#[derive(Debug)]
pub struct MapfDomain {
    instance: MapfInstance,
    /// `goal_dist[a][cell index]`: distance from the cell to agent `a`'s goal.
    goal_dist: Vec<Vec<u32>>,
    /// `start_dist[a][cell index]`: distance from agent `a`'s start to the cell.
    pub(super) start_dist: Vec<Vec<u32>>,
    /// The same as times: agent `a`'s earliest arrivals without constraints.
    pub(super) start_arrivals: Vec<Arc<Vec<Time>>>,
    /// Earliest arrivals under constraints (rectangle and corridor reasoning).
    pub(super) arrival_cache: Mutex<ArrivalCache>,
    free_cells: Time,
    target_reasoning: TargetReasoning,
    /// Grid distances from an agent's start to a corridor end without the move into it from
    /// the corridor, by (agent, corridor cell, end): computed once per triple.
    pub(super) bypass_cache: Mutex<HashMap<(AgentId, Cell, Cell), u32>>,
}

/// Grid distances as arrival times (`Time::MAX` where unreachable).
fn arrivals_of(dist: &[Vec<u32>]) -> Vec<Arc<Vec<Time>>> {
    dist.iter()
        .map(|d| {
            Arc::new(
                d.iter()
                    .map(|&x| {
                        if x == u32::MAX {
                            Time::MAX
                        } else {
                            Time::from(x)
                        }
                    })
                    .collect(),
            )
        })
        .collect()
}

impl Clone for MapfDomain {
    /// A copy with empty caches.
    fn clone(&self) -> Self {
        MapfDomain {
            instance: self.instance.clone(),
            goal_dist: self.goal_dist.clone(),
            start_dist: self.start_dist.clone(),
            start_arrivals: self.start_arrivals.clone(),
            arrival_cache: Mutex::new(HashMap::new()),
            free_cells: self.free_cells,
            target_reasoning: self.target_reasoning,
            bypass_cache: Mutex::new(HashMap::new()),
        }
    }
}

impl MapfDomain {
    /// The domain of `instance` (computes one distance table per agent).
    pub fn new(instance: MapfInstance) -> Self {
        let goal_dist = instance
            .goals
            .iter()
            .map(|&g| instance.grid.distances_from(g))
            .collect();
        let start_dist: Vec<Vec<u32>> = instance
            .starts
            .iter()
            .map(|&s| instance.grid.distances_from(s))
            .collect();
        let free_cells = instance.grid.free_cells() as Time;
        let start_arrivals = arrivals_of(&start_dist);
        MapfDomain {
            instance,
            goal_dist,
            start_dist,
            start_arrivals,
            arrival_cache: Mutex::new(HashMap::new()),
            free_cells,
            target_reasoning: TargetReasoning::On,
            bypass_cache: Mutex::new(HashMap::new()),
        }
    }

    /// Sets target reasoning ([`TargetReasoning::On`] by default).
    pub fn with_target_reasoning(mut self, reasoning: TargetReasoning) -> Self {
        self.target_reasoning = reasoning;
        self
    }

    /// The instance.
    pub fn instance(&self) -> &MapfInstance {
        &self.instance
    }

    /// Whether the instance is certainly infeasible, by necessary conditions (two agents share a
    /// goal; a goal is unreachable from its start) and, when the joint configuration space has at
    /// most `joint_limit` configurations, by exhaustive reachability of the goal configuration.
    ///
    /// `false` means "not shown infeasible": CBS on an infeasible instance that this check does not
    /// catch runs until its limits.
    pub fn is_infeasible(&self, joint_limit: u64) -> bool {
        let inst = &self.instance;
        let grid = &inst.grid;
        for (a, &g) in inst.goals.iter().enumerate() {
            if inst.goals[..a].contains(&g) {
                return true;
            }
            if self.goal_dist[a][grid.index(inst.starts[a])] == u32::MAX {
                return true;
            }
        }
        let k = inst.num_agents() as u32;
        if k >= 2
            && self
                .free_cells
                .checked_pow(k)
                .is_some_and(|n| n <= joint_limit)
        {
            return !joint_reachable(inst);
        }
        false
    }

    /// The conflict of agents `a` and `b` both in `cell` at time `t`: a target conflict when one
    /// of them already stays at its goal there and target reasoning is on, else a vertex conflict.
    fn cell_conflict(
        &self,
        (a, pa): (AgentId, &Path<Cell>),
        (b, pb): (AgentId, &Path<Cell>),
        cell: Cell,
        t: Time,
    ) -> MapfConflict {
        let goals = &self.instance.goals;
        let finished = if t >= pb.end_time() && cell == goals[b] {
            Some((a, b))
        } else if t >= pa.end_time() && cell == goals[a] {
            Some((b, a))
        } else {
            None
        };
        match finished {
            Some((passer, finished)) if self.target_reasoning == TargetReasoning::On => {
                MapfConflict::Target {
                    passer,
                    finished,
                    cell,
                    time: t,
                }
            }
            _ => MapfConflict::Vertex {
                a,
                b,
                cell,
                time: t,
            },
        }
    }

    /// Appends the conflicts at time `t` (vertex conflicts at `t`, edge conflicts between `t` and
    /// `t + 1`) of every pair of agents, using `scratch` (all clear) as scratch space.
    fn conflicts_at(
        &self,
        paths: &[&Path<Cell>],
        t: Time,
        scratch: &mut ScanScratch,
        out: &mut Vec<MapfConflict>,
    ) {
        let grid = &self.instance.grid;
        let at = |p: &Path<Cell>, t: Time| *p.state_at(t).unwrap_or(&p.states[0]);
        let ScanScratch { head, next, found } = scratch;
        // `head[cell]` is the last agent (plus one) seen in the cell at `t`, `next[b]` the one
        // seen there before `b`: the occupants of a cell, latest first.
        for (b, pb) in paths.iter().enumerate() {
            let cell = at(pb, t);
            let slot = &mut head[grid.index(cell)];
            next[b] = *slot;
            *slot = b as u16 + 1;
            found.clear();
            let mut occ = next[b];
            while occ != 0 {
                found.push(usize::from(occ - 1));
                occ = next[usize::from(occ - 1)];
            }
            for &a in found.iter().rev() {
                out.push(self.cell_conflict((a, paths[a]), (b, pb), cell, t));
            }
        }
        // Edge conflicts: `b` moves into the cell `a` occupied at `t` while `a` moves into `b`'s.
        for (b, pb) in paths.iter().enumerate() {
            let (from, to) = (at(pb, t), at(pb, t + 1));
            if from == to {
                continue;
            }
            found.clear();
            let mut occ = head[grid.index(to)];
            while occ != 0 {
                let a = usize::from(occ - 1);
                if a < b && at(paths[a], t + 1) == from {
                    found.push(a);
                }
                occ = next[a];
            }
            for &a in found.iter().rev() {
                out.push(MapfConflict::Edge {
                    a,
                    b,
                    from: to,
                    to: from,
                    time: t,
                });
            }
        }
        for p in paths {
            head[grid.index(at(p, t))] = 0;
        }
    }
}

/// The scratch space of the conflict scan: one entry per cell, one per agent.
struct ScanScratch {
    head: Vec<u16>,
    next: Vec<u16>,
    found: Vec<usize>,
}

impl Domain for MapfDomain {
    type State = Cell;
    type Conflict = MapfConflict;
    type Constraint = MapfConstraint;
    type ConflictTable = OccupancyTable;

    fn num_agents(&self) -> usize {
        self.instance.num_agents()
    }

    fn start(&self, agent: AgentId) -> (Cell, Time) {
        (self.instance.starts[agent], 0)
    }

    fn successors(&self, _agent: AgentId, state: &Cell, _time: Time, out: &mut Vec<(Cell, Cost)>) {
        out.push((*state, 1));
        out.extend(self.instance.grid.neighbours(*state).map(|c| (c, 1)));
    }

    fn transition_allowed(
        &self,
        _agent: AgentId,
        from: &Cell,
        to: &Cell,
        time: Time,
        constraints: &[MapfConstraint],
    ) -> bool {
        constraints.iter().all(|c| match *c {
            MapfConstraint::Edge {
                from: cf,
                to: ctt,
                time: ct,
            } => !(cf == *from && ctt == *to && ct == time),
            _ => !c.forbids_vertex(*to, time + 1),
        })
    }

    fn is_goal(
        &self,
        agent: AgentId,
        state: &Cell,
        time: Time,
        constraints: &[MapfConstraint],
    ) -> bool {
        let goal = self.instance.goals[agent];
        *state == goal
            && constraints.iter().all(|c| match *c {
                MapfConstraint::Vertex { cell, time: ct } => !(cell == goal && ct > time),
                MapfConstraint::Edge { from, to, time: ct } => {
                    !(from == goal && to == goal && ct >= time)
                }
                // Staying at the goal forever would violate it sooner or later.
                MapfConstraint::AvoidFrom { cell, .. } => cell != goal,
                MapfConstraint::FinishBy { time: t } => time <= t,
                MapfConstraint::FinishAfter { time: t } => time > t,
                MapfConstraint::Barrier(b) => b.time_at(goal).is_none_or(|t| t <= time),
                MapfConstraint::AvoidUntil { cell, time: t } => !(cell == goal && t >= time),
            })
    }

    fn heuristic(&self, agent: AgentId, state: &Cell, _time: Time) -> Option<Cost> {
        let d = self.goal_dist[agent][self.instance.grid.index(*state)];
        (d != u32::MAX).then_some(Cost::from(d))
    }

    fn time_heuristic(&self, agent: AgentId, state: &Cell, time: Time) -> Time {
        self.heuristic(agent, state, time).unwrap_or(0)
    }

    /// The plan cannot end while a later constraint forbids staying at the goal, nor before a
    /// [`MapfConstraint::FinishAfter`]; every step costs 1, so the remaining cost is at least
    /// the time left until then.
    fn earliest_end(&self, agent: AgentId, constraints: &[MapfConstraint]) -> Option<Time> {
        let goal = self.instance.goals[agent];
        constraints
            .iter()
            .filter_map(|c| match *c {
                MapfConstraint::Vertex { cell, time } if cell == goal => Some(time + 1),
                MapfConstraint::Edge { from, to, time } if from == goal && to == goal => {
                    Some(time + 1)
                }
                MapfConstraint::FinishAfter { time } => Some(time + 1),
                MapfConstraint::Barrier(b) => b.time_at(goal).map(|t| t + 1),
                MapfConstraint::AvoidUntil { cell, time } if cell == goal => Some(time + 1),
                _ => None,
            })
            .max()
    }

    /// From the time `T` at which all constraints are settled, the agent reaches its goal within
    /// `free cells - 1` steps if at all (a shortest path among the cells still allowed), and no
    /// optimal path is longer than that, so `T + free cells` never cuts an optimal path. A
    /// [`MapfConstraint::FinishBy`] ends every allowed plan by its time.
    fn horizon(&self, _agent: AgentId, constraints: &[MapfConstraint]) -> Time {
        let settled = constraints
            .iter()
            .map(MapfConstraint::settled_time)
            .max()
            .unwrap_or(0);
        let finish_by = constraints
            .iter()
            .filter_map(|c| match *c {
                MapfConstraint::FinishBy { time } => Some(time),
                _ => None,
            })
            .min();
        (settled + self.free_cells).min(finish_by.unwrap_or(Time::MAX))
    }

    fn time_independent_after(
        &self,
        _agent: AgentId,
        constraints: &[MapfConstraint],
    ) -> Option<Time> {
        Some(
            constraints
                .iter()
                .map(MapfConstraint::settled_time)
                .max()
                .unwrap_or(0),
        )
    }

    fn conflicts(&self, paths: &[&Path<Cell>], out: &mut Vec<MapfConflict>) {
        let end = paths.iter().map(|p| p.end_time()).max().unwrap_or(0);
        let mut scratch = ScanScratch {
            head: vec![0; self.instance.grid.free.len()],
            next: vec![0; paths.len()],
            found: Vec::new(),
        };
        for t in 0..=end {
            self.conflicts_at(paths, t, &mut scratch, out);
        }
    }

    fn branches(&self, conflict: &MapfConflict) -> Vec<Vec<(AgentId, MapfConstraint)>> {
        match *conflict {
            MapfConflict::Vertex { a, b, cell, time } => {
                let c = MapfConstraint::Vertex { cell, time };
                vec![vec![(a, c)], vec![(b, c)]]
            }
            MapfConflict::Edge {
                a,
                b,
                from,
                to,
                time,
            } => vec![
                vec![(a, MapfConstraint::Edge { from, to, time })],
                vec![(
                    b,
                    MapfConstraint::Edge {
                        from: to,
                        to: from,
                        time,
                    },
                )],
            ],
            MapfConflict::Target {
                passer,
                finished,
                cell,
                time,
            } => vec![
                vec![(finished, MapfConstraint::FinishAfter { time })],
                vec![
                    (passer, MapfConstraint::AvoidFrom { cell, time }),
                    (finished, MapfConstraint::FinishBy { time }),
                ],
            ],
            MapfConflict::Rectangle {
                a,
                b,
                barrier_a,
                barrier_b,
            } => vec![
                vec![(a, MapfConstraint::Barrier(barrier_a))],
                vec![(b, MapfConstraint::Barrier(barrier_b))],
            ],
            MapfConflict::Corridor {
                a,
                b,
                exit_a,
                until_a,
                exit_b,
                until_b,
            } => vec![
                vec![(
                    a,
                    MapfConstraint::AvoidUntil {
                        cell: exit_a,
                        time: until_a,
                    },
                )],
                vec![(
                    b,
                    MapfConstraint::AvoidUntil {
                        cell: exit_b,
                        time: until_b,
                    },
                )],
            ],
        }
    }

    fn conflict_table(&self, agent: AgentId, paths: &[&Path<Cell>]) -> OccupancyTable {
        let grid = &self.instance.grid;
        let cells = grid.free.len();
        // Counting sort of the visits by cell: count, offsets, fill.
        let mut first = vec![0u32; cells + 1];
        for (b, p) in paths.iter().enumerate() {
            if b != agent {
                for c in &p.states {
                    first[grid.index(*c) + 1] += 1;
                }
            }
        }
        for i in 0..cells {
            first[i + 1] += first[i];
        }
        let mut fill: Vec<u32> = first[..cells].to_vec();
        let mut entries = vec![(0u32, 0u16, false); first[cells] as usize];
        for (b, p) in paths.iter().enumerate() {
            if b == agent {
                continue;
            }
            let last = p.states.len() - 1;
            for (i, c) in p.states.iter().enumerate() {
                let slot = &mut fill[grid.index(*c)];
                let t = p.start_time + i as Time;
                entries[*slot as usize] = (t.min(Time::from(u32::MAX)) as u32, b as u16, i == last);
                *slot += 1;
            }
        }
        OccupancyTable {
            first,
            entries,
            width: grid.width as usize,
        }
    }

    fn transition_conflicts(
        &self,
        table: &OccupancyTable,
        from: &Cell,
        to: &Cell,
        time: Time,
    ) -> u32 {
        if table.entries.is_empty() {
            return 0;
        }
        let at = |c: &Cell, t: Time| table.at(c, t);
        let mut n = u32::from(at(to, time + 1) != 0);
        if from != to {
            let b = at(to, time);
            if b != 0 && at(from, time + 1) == b {
                n += 1;
            }
        }
        n
    }

    /// Target conflicts first, then corridor, then rectangle conflicts, then vertex and edge
    /// conflicts: the symmetric kinds resolve in one split what the others need many for.
    fn conflict_rank(&self, conflict: &MapfConflict) -> u32 {
        match conflict {
            MapfConflict::Target { .. } => 3,
            MapfConflict::Corridor { .. } => 2,
            MapfConflict::Rectangle { .. } => 1,
            MapfConflict::Vertex { .. } | MapfConflict::Edge { .. } => 0,
        }
    }

    /// Corridor conflicts for vertex and edge conflicts on a corridor cell, else rectangle
    /// conflicts for vertex conflicts (see [`MapfConflict::Corridor`] and
    /// [`MapfConflict::Rectangle`]); target conflicts stay as they are.
    fn symmetry_conflict(
        &self,
        conflict: &MapfConflict,
        reasoning: SymmetryReasoning,
        node: &NodeView<'_, Cell, MapfConstraint>,
    ) -> Option<MapfConflict> {
        let corridor = reasoning.corridor == CorridorReasoning::On;
        let rectangle = reasoning.rectangle == RectangleReasoning::On;
        match *conflict {
            MapfConflict::Vertex { a, b, cell, time } => {
                let found = if corridor {
                    self.corridor_conflict((a, b), &[cell], time, node)
                } else {
                    None
                };
                found.or_else(|| {
                    rectangle
                        .then(|| self.rectangle_conflict((a, b), cell, time, node))
                        .flatten()
                })
            }
            MapfConflict::Edge {
                a,
                b,
                from,
                to,
                time,
            } if corridor => self.corridor_conflict((a, b), &[from, to], time, node),
            _ => None,
        }
    }

    /// [`conflicts`](Domain::conflicts) reports every pair's conflicts, as
    /// [`pair_conflicts`](Domain::pair_conflicts) does (when the goals are distinct; two agents
    /// parked on one goal conflict forever, which the joint scan reports up to the last
    /// arrival of all agents and the pairwise one up to the later of the two).
    fn conflict_detection(&self) -> ConflictDetection {
        ConflictDetection::Pairwise
    }

    fn pair_conflicts(
        &self,
        a: AgentId,
        path_a: &Path<Cell>,
        b: AgentId,
        path_b: &Path<Cell>,
        out: &mut Vec<MapfConflict>,
    ) -> Result<(), Unsupported> {
        // The order of `conflicts`: the lower agent first, vertex before edge conflicts.
        let ((a, pa), (b, pb)) = if a < b {
            ((a, path_a), (b, path_b))
        } else {
            ((b, path_b), (a, path_a))
        };
        let at = |p: &Path<Cell>, t: Time| *p.state_at(t).unwrap_or(&p.states[0]);
        let end = pa.end_time().max(pb.end_time());
        for t in 0..=end {
            let (ca, cb) = (at(pa, t), at(pb, t));
            if ca == cb {
                out.push(self.cell_conflict((a, pa), (b, pb), ca, t));
            }
            let (na, nb) = (at(pa, t + 1), at(pb, t + 1));
            if ca != na && na == cb && nb == ca {
                out.push(MapfConflict::Edge {
                    a,
                    b,
                    from: ca,
                    to: na,
                    time: t,
                });
            }
        }
        Ok(())
    }
}
