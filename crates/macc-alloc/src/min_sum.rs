//! The choice among bottleneck-optimal assignments: the cheap greedy pass of
//! [`min_max_assignment`], or the minimum total cost by the Hungarian method
//! (`pathfinding::kuhn_munkres`) on the edges within the bottleneck.

use crate::cost::CostMatrix;
use crate::minmax::{AllocError, Assignment, min_max_assignment};
use pathfinding::kuhn_munkres::kuhn_munkres;
use pathfinding::matrix::Matrix;

/// Which assignment [`min_max_assignment_with`] returns among those with the optimal
/// bottleneck.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TieBreak {
    /// [`min_max_assignment`]'s: the last bisection step's matching, then one greedy pass that
    /// moves each task to a cheaper free agent. `O(E')` on top of the bisection; a low total,
    /// not the lowest.
    #[default]
    GreedyPass,
    /// The lowest total cost among all assignments with the optimal bottleneck (ties: the
    /// Hungarian method's deterministic choice). `O(T²·A)` on top of the bisection, with `T`
    /// tasks and `A` agents; falls back to [`TieBreak::GreedyPass`] when the costs are too large
    /// to be summed exactly in `i64` (a bottleneck times the task count above about `2⁶²`).
    MinSum,
}

/// Min-max assignment of the tasks (rows) of `costs` to distinct agents (columns), choosing
/// among the bottleneck-optimal ones as `tie_break` says.
///
/// The bottleneck is [`min_max_assignment`]'s in every case; with [`TieBreak::MinSum`] the total
/// cost is the minimum over every complete assignment whose costs are all at most that
/// bottleneck.
///
/// # Errors
/// As [`min_max_assignment`].
pub fn min_max_assignment_with(
    costs: &CostMatrix,
    tie_break: TieBreak,
) -> Result<Assignment, AllocError> {
    let greedy = min_max_assignment(costs)?;
    match (tie_break, greedy.bottleneck()) {
        (TieBreak::GreedyPass, _) | (_, None) => Ok(greedy),
        (TieBreak::MinSum, Some(bottleneck)) => {
            Ok(min_sum_within(costs, bottleneck).unwrap_or(greedy))
        }
    }
}

/// The minimum-total assignment using only entries `<= bottleneck`, given that one exists;
/// `None` when the sums could overflow `i64`.
fn min_sum_within(costs: &CostMatrix, bottleneck: u64) -> Option<Assignment> {
    let (tasks, agents) = (costs.n_tasks(), costs.n_agents());
    // Every allowed total is at most `tasks · bottleneck`; an entry outside the bottleneck costs
    // more than that, so an optimum never uses one (a complete assignment within it exists).
    let allowed_total = i64::try_from(bottleneck)
        .ok()?
        .checked_mul(i64::try_from(tasks).ok()?)?;
    let forbidden = allowed_total.checked_add(1)?;
    // The Hungarian method sums up to `tasks` weights and their potentials: keep clear of the
    // edge of `i64`.
    forbidden.checked_mul(i64::try_from(2 * tasks + 2).ok()?)?;
    let weights = Matrix::from_fn(tasks, agents, |(t, a)| match costs.get(t, a) {
        Some(c) if c <= bottleneck => -(c as i64),
        _ => -forbidden,
    });
    let (_, agent_of_task) = kuhn_munkres(&weights);
    debug_assert!(
        agent_of_task
            .iter()
            .enumerate()
            .all(|(t, &a)| costs.get(t, a).is_some_and(|c| c <= bottleneck))
    );
    Some(Assignment::new(agent_of_task, Some(bottleneck)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every injective assignment, by recursion: the lexicographic optimum (bottleneck, total).
    fn brute_force(costs: &CostMatrix) -> Option<(u64, u128)> {
        fn go(
            costs: &CostMatrix,
            t: usize,
            used: &mut Vec<bool>,
            worst: u64,
            total: u128,
            best: &mut Option<(u64, u128)>,
        ) {
            if t == costs.n_tasks() {
                if best.is_none_or(|b| (worst, total) < b) {
                    *best = Some((worst, total));
                }
                return;
            }
            for a in 0..costs.n_agents() {
                if let (false, Some(c)) = (used[a], costs.get(t, a)) {
                    used[a] = true;
                    go(
                        costs,
                        t + 1,
                        used,
                        worst.max(c),
                        total + u128::from(c),
                        best,
                    );
                    used[a] = false;
                }
            }
        }
        let mut best = None;
        go(
            costs,
            0,
            &mut vec![false; costs.n_agents()],
            0,
            0,
            &mut best,
        );
        best
    }

    #[test]
    fn min_sum_is_the_lexicographic_optimum_on_random_matrices() {
        let mut rng = ChaCha8Rng::seed_from_u64(26);
        let mut greedy_above = 0;
        for _ in 0..600 {
            let tasks = rng.random_range(1..=5);
            let agents = rng.random_range(tasks..=6);
            let mut costs = CostMatrix::new(tasks, agents);
            for t in 0..tasks {
                for a in 0..agents {
                    if rng.random_bool(0.8) {
                        costs.set(t, a, Some(rng.random_range(0..12)));
                    }
                }
            }
            let expected = brute_force(&costs);
            match min_max_assignment_with(&costs, TieBreak::MinSum) {
                Ok(got) => {
                    let (bottleneck, total) = expected.expect("brute force finds one too");
                    assert_eq!(got.bottleneck(), Some(bottleneck));
                    assert_eq!(got.total_cost(&costs), total);
                    let mut seen = vec![false; agents];
                    for &a in got.agents() {
                        assert!(!std::mem::replace(&mut seen[a], true), "agent used twice");
                    }
                    let greedy = min_max_assignment(&costs).unwrap();
                    assert_eq!(greedy.bottleneck(), got.bottleneck());
                    assert!(greedy.total_cost(&costs) >= total);
                    greedy_above += usize::from(greedy.total_cost(&costs) > total);
                }
                Err(_) => assert!(expected.is_none()),
            }
        }
        // The comparison means something: the greedy pass is not always optimal.
        assert!(greedy_above > 0);
    }

    #[test]
    fn the_default_tie_break_is_min_max_assignment() {
        let costs = CostMatrix::from_rows(&[[Some(4), Some(7), None], [Some(3), Some(9), Some(8)]])
            .unwrap();
        assert_eq!(
            min_max_assignment_with(&costs, TieBreak::default()),
            min_max_assignment(&costs)
        );
    }

    #[test]
    fn huge_costs_fall_back_to_the_greedy_pass() {
        let big = u64::MAX / 2;
        let costs =
            CostMatrix::from_rows(&[[Some(big), Some(big - 1)], [Some(1), Some(big)]]).unwrap();
        let got = min_max_assignment_with(&costs, TieBreak::MinSum).unwrap();
        assert_eq!(got, min_max_assignment(&costs).unwrap());
    }

    #[test]
    fn no_tasks_and_impossible_matrices_behave_as_min_max_assignment() {
        let empty = CostMatrix::new(0, 3);
        assert_eq!(
            min_max_assignment_with(&empty, TieBreak::MinSum),
            min_max_assignment(&empty)
        );
        let impossible = CostMatrix::from_rows(&[[Some(1)], [Some(2)]]).unwrap();
        assert_eq!(
            min_max_assignment_with(&impossible, TieBreak::MinSum),
            min_max_assignment(&impossible)
        );
    }
}
