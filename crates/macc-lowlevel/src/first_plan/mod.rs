//! The first plans: the round-by-round plan (CBS per round of the action dependency graph, with
//! prioritized and sequential fallbacks) and the task-by-task plans in critical orders. A [`Run`]
//! holds the fleet, the committed timeline and the reports while one plan is made.
//!
//! The parts: [`rounds`] (allocation per (sub-)round), [`tiers`] (its optimal and bounded
//! CBS), [`fallback`] (prioritized planning in an order and its reverse, and the sequential
//! trip when a search fails), [`ordered`] (the task-by-task plans).

mod fallback;
mod ordered;
mod rounds;
mod tiers;

use crate::domain::TaskSpec;
use crate::timeline::Committed;
use crate::{
    Fleet, LowLevelLimits, LowLevelOptions, LowLevelPlan, LowLevelStats, RoundReport, RoundSearch,
};
use macc_adg::ActionGraph;
use macc_cbs::Time;
use macc_world::{Action, Plan, World};
use std::time::Instant;

/// A robot of the fleet: its actions so far; it is at the depot from `actions.len()` on.
#[derive(Clone, Debug, Default)]
struct Robot {
    actions: Vec<Action>,
}

impl Robot {
    /// The step from which the robot is back at the depot.
    fn available(&self) -> Time {
        self.actions.len() as Time
    }
}

/// How a [`Run`] plans its tasks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FirstPlanMode {
    /// By CBS and single-agent searches, sequentially only when they fail.
    Search,
    /// Every task sequentially (the safety net after a plan that failed the validator).
    Sequential,
}

/// The state of one plan being made.
pub(crate) struct Run<'g> {
    graph: &'g ActionGraph,
    fleet: Fleet,
    limits: LowLevelLimits,
    round_search: RoundSearch,
    deadlines: Deadlines,
    committed: Committed,
    robots: Vec<Robot>,
    /// The step of each task's block action, once planned.
    action_step: Vec<Option<Time>>,
    reports: Vec<RoundReport>,
    stats: LowLevelStats,
    mode: FirstPlanMode,
}

/// Share of the time limit after which the first plan's remaining tasks are sequentialised
/// (the rest of the limit is for that, the validation, and nothing else).
pub(crate) const SEARCH_SHARE: f64 = 0.8;

/// The two deadlines of a run: after `search` no more searches start (tasks are
/// sequentialised, no alternative plan is begun); at `hard` an unfinished plan is abandoned
/// and the post-optimisation stops.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Deadlines {
    pub(crate) search: Instant,
    pub(crate) hard: Instant,
}

impl<'g> Run<'g> {
    pub(crate) fn new(
        start: &World,
        graph: &'g ActionGraph,
        options: &LowLevelOptions,
        deadlines: Deadlines,
        mode: FirstPlanMode,
    ) -> Self {
        let robots = match options.fleet {
            Fleet::Auto => Vec::new(),
            // More robots than tasks are never all used: at any round, the robots not used
            // yet outnumber the tasks left, and unused robots are all alike (at the depot from
            // t = 0). So the fleet is cut to the number of tasks, which keeps a fleet of
            // billions from being allocated and walked through in every round.
            Fleet::Limited(n) => vec![Robot::default(); n.get().min(graph.len().max(1))],
        };
        Run {
            graph,
            fleet: options.fleet,
            limits: options.limits,
            round_search: options.round_search,
            deadlines,
            committed: Committed::new(start),
            robots,
            action_step: vec![None; graph.len()],
            reports: Vec::new(),
            stats: LowLevelStats::default(),
            mode,
        }
    }

    /// Whether the hard deadline has passed (the plan is then abandoned).
    fn past_hard_deadline(&self) -> bool {
        Instant::now() >= self.deadlines.hard
    }

    /// The plan made, with its reports and counters.
    fn finish(self) -> LowLevelPlan {
        let plan = Plan::new(self.robots.iter().map(|r| r.actions.clone()).collect());
        let robots_used = plan.robots_used();
        LowLevelPlan {
            makespan: plan.makespan(),
            sum_of_costs: plan.sum_of_costs(),
            robots_used,
            plan,
            rounds: self.reports,
            stats: self.stats,
        }
    }

    /// The earliest step of task `k`'s block action (its ADG parents' steps + 1).
    fn earliest(&self, k: usize) -> Time {
        self.graph
            .predecessors(k)
            .iter()
            .map(|&p| self.action_step[p].expect("parents are planned in earlier rounds") + 1)
            .max()
            .unwrap_or(0)
    }

    /// Estimated completion time of task `k` by a robot available at `avail`.
    fn estimate(&self, k: usize, avail: Time) -> Time {
        let trip = &self.graph.trips()[k];
        let to = trip.action_step() as Time;
        let back = trip.cost() - to - 1;
        (avail + to).max(self.earliest(k)) + 1 + back
    }

    /// Task `k` for robot `robot`, as an agent of the construction domain.
    fn spec(&self, k: usize, robot: usize) -> TaskSpec {
        TaskSpec {
            action: self.graph.actions()[k],
            start: self.robots[robot].available(),
            earliest: self.earliest(k),
            trip_len: self.graph.trips()[k].cost(),
        }
    }

    /// The cells of the blocks of the tasks not planned yet, outside `tasks`.
    fn future_cells(&self, tasks: &[usize]) -> Option<macc_world::Occupancy> {
        let mut occ = macc_world::Occupancy::empty(self.committed.dims());
        for (k, a) in self.graph.actions().iter().enumerate() {
            if self.action_step[k].is_none() && !tasks.contains(&k) {
                occ.set_block(&a.block(), true);
            }
        }
        Some(occ)
    }

    /// Appends `actions` (first in step `start`) to robot `robot`'s plan as task `k`.
    fn commit(&mut self, k: usize, robot: usize, start: Time, actions: Vec<Action>) {
        let r = &mut self.robots[robot];
        debug_assert!(r.available() <= start);
        while r.available() < start {
            r.actions.push(Action::Wait);
        }
        let step = actions
            .iter()
            .position(|a| matches!(a, Action::Place(_) | Action::Pickup(_)))
            .expect("a task's path contains its block action");
        self.action_step[k] = Some(start + step as Time);
        self.committed.commit(start, &actions);
        // Leading waits cost nothing; drop trailing waits so availability is the return time.
        let mut actions = actions;
        while actions.last() == Some(&Action::Wait) {
            actions.pop();
        }
        r.actions.extend(actions);
    }
}
