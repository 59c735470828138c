//! The search's budgets end it with their own outcome: nodes, time, memory.

use std::time::Duration;

use macc_cbs::mapf::{Cell, Grid, MapfDomain, MapfInstance};
use macc_cbs::{
    Bound, Exhausted, SearchConfig, SearchLimits, SearchOutcome, Suboptimality, search,
};

/// Twelve agents crossing an open 6x6 grid in opposite directions: many conflicts, far more
/// nodes than the budgets below allow.
fn crowded() -> MapfDomain {
    let grid = Grid::new(6, 6, vec![true; 36]).expect("6x6");
    let agents: Vec<(Cell, Cell)> = (0..6)
        .map(|i| (Cell::new(0, i), Cell::new(5, 5 - i)))
        .chain((0..6).map(|i| (Cell::new(5, i), Cell::new(0, i))))
        .collect();
    MapfDomain::new(MapfInstance::new(grid, &agents).expect("valid"))
}

fn with(limits: SearchLimits, bound: Bound) -> SearchConfig {
    SearchConfig {
        limits,
        bound,
        ..SearchConfig::default()
    }
}

#[test]
fn memory_budget_is_its_own_outcome() {
    let limits = SearchLimits {
        memory_bytes: Some(2_000),
        ..SearchLimits::default()
    };
    let r = search(&crowded(), &with(limits, Bound::Optimal));
    assert_eq!(
        r.outcome,
        SearchOutcome::LimitReached {
            which: Exhausted::Memory
        }
    );
    assert!(r.stats.peak_memory_bytes > 2_000);
}

#[test]
fn zero_time_is_a_time_outcome() {
    for bound in [
        Bound::Optimal,
        Bound::Eecbs(Suboptimality::new(1.2).expect("w")),
    ] {
        let limits = SearchLimits {
            time: Some(Duration::ZERO),
            ..SearchLimits::default()
        };
        let r = search(&crowded(), &with(limits, bound));
        assert_eq!(
            r.outcome,
            SearchOutcome::LimitReached {
                which: Exhausted::Time
            },
            "{bound:?}"
        );
    }
}

#[test]
fn node_budget_is_a_node_outcome() {
    for bound in [
        Bound::Optimal,
        Bound::Ecbs(Suboptimality::new(1.01).expect("w")),
    ] {
        let limits = SearchLimits {
            max_nodes: Some(3),
            ..SearchLimits::default()
        };
        let r = search(&crowded(), &with(limits, bound));
        assert_eq!(
            r.outcome,
            SearchOutcome::LimitReached {
                which: Exhausted::HighLevelNodes
            },
            "{bound:?}"
        );
        assert!(r.stats.high_level_generated <= 3);
        // The bound proven so far is at least the sum of the agents' distances.
        assert!(r.lower_bound >= 12 * 5);
    }
}

#[test]
fn unlimited_bounded_search_solves_the_crowd_within_its_bound() {
    let w = Suboptimality::new(1.5).expect("w");
    let r = search(&crowded(), &with(SearchLimits::default(), Bound::Eecbs(w)));
    let SearchOutcome::Solved(s) = r.outcome else {
        panic!("{:?}", r.outcome)
    };
    assert!(s.sum_of_costs <= w.bound(r.lower_bound));
}
