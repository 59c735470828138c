//! The task-by-task plans: every task planned alone (prioritized) in a topological order that
//! takes first the task with the longest chain of dependent tasks, or the longest estimated
//! time from its block action to the end.

use super::{Robot, Run};
use crate::{Alternative, Fleet, LowLevelPlan, RoundMethod, RoundReport, RoundStats};
use macc_world::Action;
use std::time::Instant;

impl Run<'_> {
    /// Plans the tasks one at a time (prioritized), in a topological order that takes the task
    /// with the longest chain of descendants first (ties: lower ADG round, then index).
    /// `None` if the search deadline passed first (the plan would only be sequentialised).
    pub(crate) fn solve_ordered(mut self, order: Alternative) -> Option<LowLevelPlan> {
        let timed = order == Alternative::TimedOrder;
        let n = self.graph.len();
        let mut tail = vec![0u64; n];
        for k in (0..n).rev() {
            // Task indices are a topological order (the high level's sequence). Timed: the
            // steps from the block action to the end, if each child acts one step after it and
            // the last robot walks its ADG trip back; otherwise the number of tasks.
            let trip = &self.graph.trips()[k];
            let back = trip.cost() - trip.action_step() as u64;
            let own = if timed { back } else { 1 };
            tail[k] = self
                .graph
                .successors(k)
                .iter()
                .map(|&s| tail[s] + 1)
                .max()
                .unwrap_or(0)
                .max(own);
        }
        let mut missing: Vec<usize> = (0..n).map(|k| self.graph.predecessors(k).len()).collect();
        let mut ready: Vec<usize> = (0..n).filter(|&k| missing[k] == 0).collect();
        while !ready.is_empty() {
            let (pos, &k) = ready
                .iter()
                .enumerate()
                .min_by_key(|&(_, &k)| (std::cmp::Reverse(tail[k]), self.graph.round_of(k), k))
                .expect("non-empty");
            ready.swap_remove(pos);
            if Instant::now() >= self.deadlines.search {
                return None;
            }
            let began = Instant::now();
            let r = self.pick_robot(k);
            let mut stats = RoundStats::default();
            let method = self.prioritized(&[k], &[r], &[0], &mut stats);
            stats.cbs_seconds = began.elapsed().as_secs_f64();
            self.stats.low_level_expansions += stats.low_level_expansions;
            self.stats.cbs_seconds += stats.cbs_seconds;
            match method {
                RoundMethod::Sequential => self.stats.rounds_sequential += 1,
                _ => self.stats.rounds_prioritized += 1,
            }
            self.stats.per_round.push(stats);
            let actions = &self.robots[r].actions;
            self.reports.push(RoundReport {
                tasks: vec![k],
                robots: vec![r],
                start_time: actions
                    .iter()
                    .rposition(|a| matches!(a, Action::Enter { .. }))
                    .unwrap_or(0) as u64,
                end_time: self.robots[r].available(),
                cbs_nodes: 0,
                seconds: began.elapsed().as_secs_f64(),
                method,
                suboptimality: None,
                cost: None,
                lower_bound: None,
                fallback_reason: None,
            });
            for s in self.graph.successors(k) {
                missing[s] -= 1;
                if missing[s] == 0 {
                    ready.push(s);
                }
            }
        }
        Some(self.finish())
    }

    /// The robot for task `k` planned alone: the one with the earliest estimated completion
    /// (ties: an existing robot, lower index); with [`Fleet::Auto`] possibly a fresh one.
    fn pick_robot(&mut self, k: usize) -> usize {
        let existing = self.robots.len();
        let fresh = matches!(self.fleet, Fleet::Auto);
        let best = (0..existing)
            .map(|r| (self.estimate(k, self.robots[r].available()), r))
            .min();
        let fresh_estimate = self.estimate(k, 0);
        match best {
            Some((e, r)) if !fresh || e <= fresh_estimate => r,
            _ => {
                self.robots.push(Robot::default());
                existing
            }
        }
    }
}
