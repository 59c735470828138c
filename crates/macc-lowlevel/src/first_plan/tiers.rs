//! The CBS tiers of a (sub-)round: optimal CBS with the reasoning that is sound in the
//! construction domain, then bounded-suboptimal CBS (EECBS) if that hits a limit, then
//! prioritized planning (`fallback`).

use super::{FirstPlanMode, Run};
use crate::domain::{RoundDomain, TaskSpec};
use crate::{BoundedTier, CbsFallback, RoundMethod, RoundReasoning, RoundStats};
use macc_cbs::{
    Bound, Bypass, ConflictSelection, HighLevelHeuristic, Objective, SearchConfig, SearchLimits,
    SearchOutcome, Time,
};
use macc_world::Action;
use std::time::Instant;

/// How a (sub-)round was solved, for its [`crate::RoundReport`].
pub(super) struct Solved {
    pub(super) method: RoundMethod,
    pub(super) suboptimality: Option<f64>,
    pub(super) cost: Option<u64>,
    pub(super) lower_bound: Option<u64>,
    pub(super) fallback_reason: Option<CbsFallback>,
}

/// How one CBS tier ended.
enum TierEnd {
    /// Its joint plan is committed, of this weighted cost.
    Solved { cost: u64 },
    /// It did not solve the round.
    Failed(CbsFallback),
}

impl Run<'_> {
    /// The expansion cap of one search in a round's CBS (at most the general one).
    fn round_expansions(&self) -> usize {
        let cells = self.committed.dims().cell_count();
        self.limits
            .round_expansions_per_cell
            .saturating_mul(cells)
            .min(self.limits.expansions_per_search)
    }

    /// The configuration of one search with `bound` under the domain's weighted costs, with the
    /// round search's reasoning, at most `max_nodes` constraint-tree nodes and `max_expansions`
    /// per single-agent search; `None` once the search deadline has passed.
    // The `..default()` bases are there for fields the engine may grow.
    #[allow(clippy::needless_update)]
    pub(super) fn search_config(
        &self,
        bound: Bound,
        max_nodes: usize,
        max_expansions: usize,
    ) -> Option<SearchConfig> {
        let left = self
            .deadlines
            .search
            .checked_duration_since(Instant::now())?;
        let (conflict_selection, heuristic) = match self.round_search.reasoning {
            RoundReasoning::Plain => (ConflictSelection::First, HighLevelHeuristic::Zero),
            RoundReasoning::Classified => (
                ConflictSelection::CardinalFirst,
                HighLevelHeuristic::Cardinal,
            ),
        };
        Some(SearchConfig {
            // The domain's weighted costs: earliest block action, then earliest return.
            objective: Objective::SumOfCosts,
            bound,
            limits: SearchLimits {
                max_nodes: Some(max_nodes as u64),
                time: Some(left),
                memory_bytes: Some(self.limits.cbs_memory_bytes),
                low_level_expansions: Some(max_expansions as u64),
                ..SearchLimits::default()
            },
            bypass: Bypass::On,
            conflict_selection,
            heuristic,
            // Reasoning the engine offers beyond these keeps its default, which a domain
            // without the hooks it needs does without.
            ..SearchConfig::default()
        })
    }

    /// Solves and commits tasks `tasks` with robots `robots`: optimal CBS, then the bounded
    /// tier, then prioritized planning.
    pub(super) fn solve_group(
        &mut self,
        tasks: &[usize],
        robots: &[usize],
        stats: &mut RoundStats,
    ) -> Solved {
        let specs: Vec<TaskSpec> = tasks
            .iter()
            .zip(robots)
            .map(|(&k, &r)| self.spec(k, r))
            .collect();
        let mut lower_bound = None;
        let reason = if self.mode == FirstPlanMode::Sequential {
            CbsFallback::SequentialReplan
        } else {
            let optimal = self.tier(
                (tasks, robots, &specs),
                Bound::Optimal,
                self.limits.cbs_nodes_per_round,
                stats,
                &mut lower_bound,
            );
            match optimal {
                TierEnd::Solved { cost } => {
                    return Solved {
                        method: RoundMethod::OptimalCbs,
                        suboptimality: None,
                        cost: Some(cost),
                        lower_bound,
                        fallback_reason: None,
                    };
                }
                // No joint plan exists: a bounded search cannot find one either.
                TierEnd::Failed(reason @ CbsFallback::NoJointPlan) => reason,
                TierEnd::Failed(reason) => match self.round_search.bounded {
                    BoundedTier::Off => reason,
                    BoundedTier::Eecbs {
                        suboptimality,
                        max_nodes,
                    } => {
                        let bounded = self.tier(
                            (tasks, robots, &specs),
                            Bound::Eecbs(suboptimality),
                            max_nodes,
                            stats,
                            &mut lower_bound,
                        );
                        match bounded {
                            TierEnd::Solved { cost } => {
                                return Solved {
                                    method: RoundMethod::BoundedCbs,
                                    suboptimality: Some(suboptimality.factor()),
                                    cost: Some(cost),
                                    lower_bound,
                                    fallback_reason: None,
                                };
                            }
                            TierEnd::Failed(reason) => reason,
                        }
                    }
                },
            }
        };
        let method = self.fallback(tasks, robots, &specs, stats);
        Solved {
            method,
            suboptimality: None,
            cost: None,
            lower_bound,
            fallback_reason: Some(reason),
        }
    }

    /// One CBS tier over the round (`group`: its tasks, robots and agents) with `bound`;
    /// commits its plan if it solves the round. Raises `lower_bound` to what it proves.
    fn tier(
        &mut self,
        group: (&[usize], &[usize], &[TaskSpec]),
        bound: Bound,
        max_nodes: usize,
        stats: &mut RoundStats,
        lower_bound: &mut Option<u64>,
    ) -> TierEnd {
        let (tasks, robots, specs) = group;
        let Some(config) = self.search_config(bound, max_nodes, self.round_expansions()) else {
            self.stats.time_limit_reached = true;
            return TierEnd::Failed(CbsFallback::TimeLimit);
        };
        let mut domain = RoundDomain::new(&self.committed, specs);
        domain.weighted = true;
        domain.future = self.future_cells(tasks);
        let result = macc_cbs::search(&domain, &config);
        self.stats.conflicts.add(domain.splits());
        stats.cbs_nodes += result.stats.high_level_generated;
        stats.low_level_expansions += result.stats.low_level_expansions;
        match result.outcome {
            SearchOutcome::Solved(solution) => {
                *lower_bound = Some(lower_bound.unwrap_or(0).max(result.lower_bound));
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
                TierEnd::Solved {
                    cost: solution.sum_of_costs,
                }
            }
            SearchOutcome::Infeasible => TierEnd::Failed(CbsFallback::NoJointPlan),
            SearchOutcome::LimitReached { which } => {
                *lower_bound = Some(lower_bound.unwrap_or(0).max(result.lower_bound));
                TierEnd::Failed(CbsFallback::Limit(which))
            }
        }
    }
}
