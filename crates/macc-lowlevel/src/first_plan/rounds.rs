//! The round-by-round plan: each (sub-)round's tasks get robots by a min-max assignment on
//! their estimated completion times, then the round is planned by its CBS tiers (`tiers`) on
//! the construction domain.

use super::{Robot, Run};
use crate::{Fleet, LowLevelPlan, RoundMethod, RoundReport, RoundStats};
use macc_cbs::Time;
use macc_world::Action;
use std::time::Instant;

impl Run<'_> {
    /// The plan round by round; `None` if the hard deadline passed first.
    pub(crate) fn solve(mut self) -> Option<LowLevelPlan> {
        for (index, round) in self.graph.rounds().into_iter().enumerate() {
            // One span per round (and its sub-rounds), so traces show where the time goes.
            let _span = tracing::info_span!("round", index, tasks = round.len()).entered();
            let mut remaining = round;
            while !remaining.is_empty() {
                if self.past_hard_deadline() {
                    return None;
                }
                remaining = self.sub_round(remaining);
            }
        }
        (!self.past_hard_deadline()).then(|| self.finish())
    }

    /// Plans one sub-round from `tasks` (as many as free robots allow); returns the rest.
    fn sub_round(&mut self, tasks: Vec<usize>) -> Vec<usize> {
        let began = Instant::now();
        // Candidate robots: the fleet, plus (Auto) one fresh robot per task after it.
        let existing = self.robots.len();
        let fresh = match self.fleet {
            Fleet::Auto => tasks.len(),
            Fleet::Limited(_) => 0,
        };
        let pool = existing + fresh;
        let avail = |r: usize| -> Time {
            if r < existing {
                self.robots[r].available()
            } else {
                0
            }
        };
        // With fewer robots than tasks: the tasks that could finish first (ties: index).
        let mut chosen = tasks.clone();
        let mut rest = Vec::new();
        if tasks.len() > pool {
            let best_avail = (0..pool).map(avail).min().unwrap_or(0);
            chosen.sort_by_key(|&k| (self.estimate(k, best_avail), k));
            rest = chosen.split_off(pool);
            chosen.sort_unstable();
            rest.sort_unstable();
        }
        let costs = macc_alloc::CostMatrix::from_fn(chosen.len(), pool, |t, r| {
            Some(self.estimate(chosen[t], avail(r)))
        });
        let assignment = match macc_alloc::min_max_assignment(&costs) {
            Ok(a) => a.agents().to_vec(),
            // Cannot happen (pool >= tasks, every entry possible); fall back to robot order.
            Err(_) => (0..chosen.len()).collect(),
        };
        let mut robot_of = Vec::with_capacity(chosen.len());
        for &r in &assignment {
            if r < existing {
                robot_of.push(r);
            } else {
                robot_of.push(self.robots.len());
                self.robots.push(Robot::default());
            }
        }
        let allocation_seconds = began.elapsed().as_secs_f64();
        let mut round_stats = RoundStats {
            allocation_seconds,
            ..RoundStats::default()
        };
        let searched = Instant::now();
        let solved = self.solve_group(&chosen, &robot_of, &mut round_stats);
        round_stats.cbs_seconds = searched.elapsed().as_secs_f64();
        self.stats.allocation_seconds += allocation_seconds;
        self.stats.cbs_seconds += round_stats.cbs_seconds;
        self.stats.cbs_nodes += round_stats.cbs_nodes;
        self.stats.low_level_expansions += round_stats.low_level_expansions;
        match solved.method {
            RoundMethod::OptimalCbs => self.stats.rounds_cbs += 1,
            RoundMethod::BoundedCbs => {
                self.stats.rounds_cbs += 1;
                self.stats.rounds_bounded_cbs += 1;
            }
            RoundMethod::Prioritized => self.stats.rounds_prioritized += 1,
            RoundMethod::Sequential => self.stats.rounds_sequential += 1,
        }
        let round_stats_nodes = round_stats.cbs_nodes;
        self.stats.per_round.push(round_stats);
        let start_time = robot_of
            .iter()
            .filter_map(|&r| {
                self.robots[r]
                    .actions
                    .iter()
                    .rposition(|a| matches!(a, Action::Enter { .. }))
                    .map(|i| i as u64)
            })
            .min()
            .unwrap_or(0);
        let end_time = robot_of
            .iter()
            .map(|&r| self.robots[r].available())
            .max()
            .unwrap_or(0);
        self.reports.push(RoundReport {
            tasks: chosen,
            robots: robot_of,
            start_time,
            end_time,
            cbs_nodes: round_stats_nodes as usize,
            seconds: began.elapsed().as_secs_f64(),
            method: solved.method,
            suboptimality: solved.suboptimality,
            cost: solved.cost,
            lower_bound: solved.lower_bound,
            fallback_reason: solved.fallback_reason,
        });
        rest
    }
}
