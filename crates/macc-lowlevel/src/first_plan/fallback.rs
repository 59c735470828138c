//! When CBS does not solve a round: its agents planned one at a time (prioritized), in the
//! order of their estimated completion and in its reverse, the better kept; an agent whose
//! search fails runs its ADG trip once everything planned so far is finished (sequential).

use super::{FirstPlanMode, Run};
use crate::domain::{RoundDomain, TaskSpec};
use crate::{RoundMethod, RoundStats};
use macc_cbs::{Bound, SearchOutcome, Time};
use std::time::Instant;

impl Run<'_> {
    /// Plans `tasks` (with `robots`, as `specs`) prioritized, in the order of estimated
    /// completion and, with time left, in its reverse; keeps the better (latest action step,
    /// then latest return, then sum of action steps). Returns the method of the kept order.
    pub(super) fn fallback(
        &mut self,
        tasks: &[usize],
        robots: &[usize],
        specs: &[TaskSpec],
        stats: &mut RoundStats,
    ) -> RoundMethod {
        let mut order: Vec<usize> = (0..tasks.len()).collect();
        order.sort_by_key(|&i| (self.estimate(tasks[i], specs[i].start), tasks[i]));
        // Try the order and its reverse; keep the better (latest action step, then latest
        // return, then sum of action steps).
        // Past the search deadline the tasks are sequentialised: one order, no snapshot.
        let mut orders = vec![order.clone()];
        if order.len() > 1
            && self.mode == FirstPlanMode::Search
            && Instant::now() < self.deadlines.search
        {
            orders.push(order.iter().rev().copied().collect());
        }
        if orders.len() == 1 {
            return self.prioritized(tasks, robots, &orders[0], stats);
        }
        let snapshot = (
            self.committed.clone(),
            self.robots.clone(),
            self.action_step.clone(),
        );
        let mut best: Option<((Time, Time, Time), usize)> = None;
        let mut method_best = RoundMethod::Prioritized;
        // The state after the best order so far, if it is not the current one.
        let mut kept = None;
        for (oi, order) in orders.iter().enumerate() {
            if oi > 0 {
                let (c, r, a) = snapshot.clone();
                let done = (
                    std::mem::replace(&mut self.committed, c),
                    std::mem::replace(&mut self.robots, r),
                    std::mem::replace(&mut self.action_step, a),
                );
                if best.is_some_and(|(_, b)| b == oi - 1) {
                    kept = Some(done);
                }
            }
            let method = self.prioritized(tasks, robots, order, stats);
            let score = (
                tasks
                    .iter()
                    .filter_map(|&k| self.action_step[k])
                    .max()
                    .unwrap_or(0),
                robots
                    .iter()
                    .map(|&r| self.robots[r].available())
                    .max()
                    .unwrap_or(0),
                tasks.iter().filter_map(|&k| self.action_step[k]).sum(),
            );
            if best.is_none_or(|(b, _)| score < b) {
                best = Some((score, oi));
                method_best = method;
                kept = None;
            }
        }
        if let Some(state) = kept {
            // An earlier order was the best: back to its state.
            (self.committed, self.robots, self.action_step) = state;
        }
        method_best
    }

    /// Plans and commits `tasks` one at a time in `order` (indices into `tasks`).
    pub(super) fn prioritized(
        &mut self,
        tasks: &[usize],
        robots: &[usize],
        order: &[usize],
        stats: &mut RoundStats,
    ) -> RoundMethod {
        let mut method = RoundMethod::Prioritized;
        for &i in order {
            if self.past_hard_deadline() {
                // The caller abandons the plan.
                return RoundMethod::Sequential;
            }
            let spec = self.spec(tasks[i], robots[i]);
            let mut done = false;
            if self.mode == FirstPlanMode::Search
                && let Some(config) =
                    self.search_config(Bound::Optimal, 1, self.limits.expansions_per_search)
            {
                let mut domain = RoundDomain::new(&self.committed, &[spec]);
                domain.weighted = true;
                domain.future = self.future_cells(tasks);
                let result = macc_cbs::search(&domain, &config);
                stats.low_level_expansions += result.stats.low_level_expansions;
                if let SearchOutcome::Solved(solution) = result.outcome {
                    let p = &solution.paths[0];
                    let actions = domain.actions(0, p);
                    let start = p.start_time;
                    drop(domain);
                    self.commit(tasks[i], robots[i], start, actions);
                    done = true;
                }
            }
            if !done {
                method = RoundMethod::Sequential;
                let start = self.committed.end().max(spec.start);
                let actions = self.graph.trips()[tasks[i]].actions.clone();
                self.commit(tasks[i], robots[i], start, actions);
            }
        }
        method
    }
}
