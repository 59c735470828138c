//! The round-by-round plan: each (sub-)round's tasks get robots by a min-max assignment on
//! their estimated completion times, then CBS plans the round on the construction domain.

use super::{FirstPlanMode, Robot, Run};
use crate::domain::{RoundDomain, TaskSpec};
use crate::{CbsFallback, Fleet, LowLevelPlan, RoundMethod, RoundReport, RoundStats};
use macc_cbs::{CbsConfig, Limits, Objective, Outcome, Time};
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
        let (method, cbs_nodes, fallback_reason) =
            self.solve_group(&chosen, &robot_of, &mut round_stats);
        round_stats.cbs_seconds = searched.elapsed().as_secs_f64();
        self.stats.allocation_seconds += allocation_seconds;
        self.stats.cbs_seconds += round_stats.cbs_seconds;
        self.stats.cbs_nodes += round_stats.cbs_nodes;
        self.stats.low_level_expansions += round_stats.low_level_expansions;
        match method {
            RoundMethod::Cbs => self.stats.rounds_cbs += 1,
            RoundMethod::Prioritized => self.stats.rounds_prioritized += 1,
            RoundMethod::Sequential => self.stats.rounds_sequential += 1,
        }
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
            cbs_nodes: cbs_nodes as usize,
            seconds: began.elapsed().as_secs_f64(),
            method,
            fallback_reason,
        });
        rest
    }

    /// The expansion cap of one search in a round's CBS (at most the general one).
    fn round_expansions(&self) -> usize {
        let cells = self.committed.dims().cell_count();
        self.limits
            .round_expansions_per_cell
            .saturating_mul(cells)
            .min(self.limits.expansions_per_search)
    }

    pub(super) fn cbs_config(&self, max_nodes: usize, max_expansions: usize) -> Option<CbsConfig> {
        let left = self
            .deadlines
            .search
            .checked_duration_since(Instant::now())?;
        Some(CbsConfig {
            // The domain's weighted costs: earliest block action, then earliest return.
            objective: Objective::SumOfCosts,
            limits: Limits {
                max_nodes: Some(max_nodes as u64),
                time: Some(left),
                low_level_expansions: Some(max_expansions as u64),
            },
            bypass: true,
            prioritize_conflicts: false,
        })
    }

    /// Solves and commits tasks `tasks` with robots `robots`; returns the method, the CBS nodes
    /// and why CBS did not do it.
    fn solve_group(
        &mut self,
        tasks: &[usize],
        robots: &[usize],
        stats: &mut RoundStats,
    ) -> (RoundMethod, u64, Option<CbsFallback>) {
        let specs: Vec<TaskSpec> = tasks
            .iter()
            .zip(robots)
            .map(|(&k, &r)| self.spec(k, r))
            .collect();
        let reason;
        if self.mode == FirstPlanMode::Sequential {
            reason = Some(CbsFallback::SequentialReplan);
        } else if let Some(config) =
            self.cbs_config(self.limits.cbs_nodes_per_round, self.round_expansions())
        {
            let mut domain = RoundDomain::new(&self.committed, &specs);
            domain.weighted = true;
            domain.future = self.future_cells(tasks);
            let result = macc_cbs::cbs(&domain, &config);
            self.stats.conflicts.add(domain.splits());
            stats.cbs_nodes += result.stats.high_level_generated;
            stats.low_level_expansions += result.stats.low_level_expansions;
            match result.outcome {
                Outcome::Solved(solution) => {
                    let planned: Vec<(Time, Vec<Action>)> = solution
                        .paths
                        .iter()
                        .enumerate()
                        .map(|(a, p)| (p.start_time, domain.actions(a, p)))
                        .collect();
                    drop(domain);
                    for (i, (start, actions)) in planned.into_iter().enumerate() {
                        self.commit(tasks[i], robots[i], start, actions);
                    }
                    return (RoundMethod::Cbs, stats.cbs_nodes, None);
                }
                Outcome::Infeasible => reason = Some(CbsFallback::NoJointPlan),
                Outcome::LimitReached { which } => reason = Some(CbsFallback::Limit(which)),
            }
        } else {
            self.stats.time_limit_reached = true;
            reason = Some(CbsFallback::TimeLimit);
        }
        let method = self.fallback(tasks, robots, &specs, stats);
        (method, stats.cbs_nodes, reason)
    }
}
