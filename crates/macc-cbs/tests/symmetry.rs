//! Rectangle and corridor reasoning: every combination of the two switches and bypassing finds
//! the optimal sum of costs of the joint-state oracle on random small grids (open areas and
//! corridors), bounded search with them keeps `SoC ≤ w × lower bound`, and on hand cases the
//! reasoning resolves a rectangle or a corridor with fewer high-level nodes.

mod common;

use common::{grid, oracle_soc, random_instances, validate};
use std::cell::Cell as Counter;

use macc_cbs::mapf::{Cell, MapfDomain, MapfInstance};
use macc_cbs::{
    Bound, Bypass, ConflictSelection, CorridorReasoning, HighLevelHeuristic, RectangleReasoning,
    SearchConfig, SearchLimits, SearchOutcome, Suboptimality, SymmetryReasoning, search,
};
use proptest::prelude::*;
use proptest::test_runner::{RngSeed, TestRunner};

const NODE_BUDGET: u64 = 20_000;

/// Grids of 4–8 × 3–7 cells, from mostly open to corridor-like, with 2–5 agents.
fn instance() -> impl Strategy<Value = MapfInstance> {
    random_instances((4u32..=8, 3u32..=7, 2usize..=5, 0.6f64..0.95))
}

fn symmetry(rectangle: RectangleReasoning, corridor: CorridorReasoning) -> SymmetryReasoning {
    SymmetryReasoning {
        rectangle,
        corridor,
    }
}

fn configs() -> Vec<SearchConfig> {
    let limits = SearchLimits {
        max_nodes: Some(NODE_BUDGET),
        ..SearchLimits::default()
    };
    let mut out = Vec::new();
    for rectangle in [RectangleReasoning::Off, RectangleReasoning::On] {
        for corridor in [CorridorReasoning::Off, CorridorReasoning::On] {
            for bypass in [Bypass::Off, Bypass::On] {
                out.push(SearchConfig {
                    symmetry: symmetry(rectangle, corridor),
                    bypass,
                    limits,
                    ..SearchConfig::default()
                });
            }
        }
    }
    // Symmetry conflicts without classification (the first conflict, refined).
    out.push(SearchConfig {
        conflict_selection: ConflictSelection::First,
        limits,
        ..SearchConfig::default()
    });
    out
}

/// The optimal sum of costs by the joint-state oracle where its state space is small, else by
/// CBS without symmetry reasoning (checked against the oracle by `configs.rs`); `None` if
/// infeasible or over the budget.
fn reference_soc(inst: &MapfInstance, domain: &MapfDomain) -> Option<u64> {
    if oracle_fits(inst) {
        return oracle_soc(inst);
    }
    if domain.is_infeasible(0) {
        return None;
    }
    let config = SearchConfig {
        symmetry: SymmetryReasoning::OFF,
        limits: SearchLimits {
            max_nodes: Some(NODE_BUDGET),
            ..SearchLimits::default()
        },
        ..SearchConfig::default()
    };
    match search(domain, &config).outcome {
        SearchOutcome::Solved(s) => Some(s.sum_of_costs),
        _ => None,
    }
}

/// The oracle's joint state space is small enough.
fn oracle_fits(inst: &MapfInstance) -> bool {
    let cells = inst.grid().free_cells() as u64;
    let k = inst.num_agents() as u32;
    cells.checked_pow(k).is_some_and(|n| n << k <= 400_000)
}

#[test]
fn every_switch_combination_finds_the_optimum() {
    let config = ProptestConfig {
        cases: 150,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x5e77_1c0d),
        ..ProptestConfig::default()
    };
    let (checked, rectangle_runs, corridor_runs) =
        (Counter::new(0), Counter::new(0), Counter::new(0));
    let mut runner = TestRunner::new(config);
    let result = runner.run(&instance(), |inst| {
        let domain = MapfDomain::new(inst.clone());
        let Some(want) = reference_soc(&inst, &domain) else {
            return Ok(());
        };
        checked.set(checked.get() + 1);
        for config in configs() {
            let result = search(&domain, &config);
            match result.outcome {
                SearchOutcome::Solved(s) => {
                    prop_assert_eq!(s.sum_of_costs, want, "{:?}", config);
                    let paths: Vec<Vec<Cell>> = s.paths.into_iter().map(|p| p.states).collect();
                    prop_assert_eq!(validate(&inst, &paths), want);
                }
                SearchOutcome::Infeasible => prop_assert!(false, "{:?}: infeasible", config),
                SearchOutcome::LimitReached { .. } => prop_assert!(result.lower_bound <= want),
            }
            if result.stats.symmetry_conflicts > 0 {
                match (config.symmetry.rectangle, config.symmetry.corridor) {
                    (RectangleReasoning::On, CorridorReasoning::Off) => {
                        rectangle_runs.set(rectangle_runs.get() + 1)
                    }
                    (RectangleReasoning::Off, CorridorReasoning::On) => {
                        corridor_runs.set(corridor_runs.get() + 1)
                    }
                    _ => {}
                }
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let (n, r, c) = (checked.get(), rectangle_runs.get(), corridor_runs.get());
    eprintln!(
        "{n} instances checked; runs with rectangle conflicts {r}, with corridor conflicts {c}"
    );
    assert!(n >= 40, "only {n} instances checked");
    assert!(
        r > 0 && c > 0,
        "the reasoning was never exercised ({r}, {c})"
    );
}

#[test]
fn bounded_search_with_symmetry_keeps_its_bound() {
    let config = ProptestConfig {
        cases: 60,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x0b0d_5e77),
        ..ProptestConfig::default()
    };
    let mut runner = TestRunner::new(config);
    let result = runner.run(&(instance(), 0usize..3), |(inst, wi)| {
        if !oracle_fits(&inst) {
            return Ok(());
        }
        let Some(want) = oracle_soc(&inst) else {
            return Ok(());
        };
        let w = Suboptimality::new([1.1, 1.2, 1.5][wi]).expect("w ≥ 1");
        for bound in [Bound::Ecbs(w), Bound::Eecbs(w)] {
            let config = SearchConfig {
                bound,
                limits: SearchLimits {
                    max_nodes: Some(NODE_BUDGET),
                    ..SearchLimits::default()
                },
                ..SearchConfig::default()
            };
            let result = search(&MapfDomain::new(inst.clone()), &config);
            prop_assert!(
                result.lower_bound <= want,
                "{:?}: bound above the optimum",
                bound
            );
            if let SearchOutcome::Solved(s) = result.outcome {
                prop_assert!(want <= s.sum_of_costs);
                prop_assert!(s.sum_of_costs <= w.bound(result.lower_bound), "{:?}", bound);
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// Solves with the given reasoning and no high-level heuristic (which would hide the splits
/// saved); returns (sum of costs, nodes generated, symmetry conflicts).
fn run(inst: &MapfInstance, reasoning: SymmetryReasoning) -> (u64, u64, u64) {
    let config = SearchConfig {
        symmetry: reasoning,
        heuristic: HighLevelHeuristic::Zero,
        limits: SearchLimits {
            max_nodes: Some(200_000),
            ..SearchLimits::default()
        },
        ..SearchConfig::default()
    };
    let result = search(&MapfDomain::new(inst.clone()), &config);
    let SearchOutcome::Solved(s) = result.outcome else {
        panic!("{reasoning:?}: {:?}", result.outcome);
    };
    let paths: Vec<Vec<Cell>> = s.paths.into_iter().map(|p| p.states).collect();
    assert_eq!(validate(inst, &paths), s.sum_of_costs);
    (
        s.sum_of_costs,
        result.stats.high_level_generated,
        result.stats.symmetry_conflicts,
    )
}

#[test]
fn a_rectangle_is_one_split() {
    // Agent 0 crosses the open 6 × 6 grid downwards, agent 1 rightwards; they meet on every
    // shortest path pair in the square (1, 1)–(3, 3).
    let rows = ["......"; 6];
    let agents = [
        (Cell::new(1, 0), Cell::new(3, 5)),
        (Cell::new(0, 1), Cell::new(5, 3)),
    ];
    let inst = MapfInstance::new(grid(&rows), &agents).expect("valid");
    let want = oracle_soc(&inst).expect("feasible");
    let off = run(&inst, SymmetryReasoning::OFF);
    let on = run(
        &inst,
        symmetry(RectangleReasoning::On, CorridorReasoning::Off),
    );
    assert_eq!((off.0, on.0), (want, want));
    assert!(on.2 > 0, "no rectangle conflict found");
    assert!(
        on.1 < off.1,
        "nodes with rectangles {} vs without {}",
        on.1,
        off.1
    );
}

#[test]
fn a_corridor_is_one_split() {
    // Two open bays joined by a corridor of five cells; the agents swap sides.
    let rows = ["..@@@@@..", ".........", "..@@@@@.."];
    let agents = [
        (Cell::new(0, 1), Cell::new(8, 1)),
        (Cell::new(8, 1), Cell::new(0, 1)),
    ];
    let inst = MapfInstance::new(grid(&rows), &agents).expect("valid");
    let want = oracle_soc(&inst).expect("feasible");
    let off = run(&inst, SymmetryReasoning::OFF);
    let on = run(
        &inst,
        symmetry(RectangleReasoning::Off, CorridorReasoning::On),
    );
    assert_eq!((off.0, on.0), (want, want));
    assert!(on.2 > 0, "no corridor conflict found");
    assert!(
        on.1 < off.1,
        "nodes with corridors {} vs without {}",
        on.1,
        off.1
    );
}
