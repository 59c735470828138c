//! Every configuration of the search (each heuristic, conflict selection, bypass on/off, target
//! reasoning on/off) finds the optimal sum of costs of the joint-state oracle on random tiny
//! grids; bounded searches (ECBS, EECBS) return `lower bound ≤ optimum ≤ SoC ≤ w × lower bound`.

mod common;

use common::{oracle_soc, random_instances, validate};
use std::cell::Cell as Counter;

use macc_cbs::mapf::{Cell, MapfDomain, MapfInstance, MapfStatus, TargetReasoning, solve_mapf};
use macc_cbs::{
    Bound, Bypass, ConflictSelection, HighLevelHeuristic, SearchConfig, SearchLimits,
    SearchOutcome, Suboptimality, search,
};
use proptest::prelude::*;
use proptest::test_runner::{RngSeed, TestRunner};

fn instance() -> impl Strategy<Value = MapfInstance> {
    random_instances((2u32..=5, 2u32..=4, 2usize..=4, Just(0.8)))
}

const NODE_BUDGET: u64 = 5_000;
const CASES: u32 = 60;

fn optimal_configs() -> Vec<SearchConfig> {
    let mut out = Vec::new();
    for heuristic in [
        HighLevelHeuristic::Zero,
        HighLevelHeuristic::Cardinal,
        HighLevelHeuristic::Dependency,
        HighLevelHeuristic::WeightedDependency,
    ] {
        for conflict_selection in [ConflictSelection::First, ConflictSelection::CardinalFirst] {
            for bypass in [Bypass::Off, Bypass::On] {
                out.push(SearchConfig {
                    heuristic,
                    conflict_selection,
                    bypass,
                    limits: SearchLimits {
                        max_nodes: Some(NODE_BUDGET),
                        ..SearchLimits::default()
                    },
                    ..SearchConfig::default()
                });
            }
        }
    }
    out
}

#[test]
fn every_configuration_finds_the_optimum() {
    let config = ProptestConfig {
        cases: CASES,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x05ee_dcb5),
        ..ProptestConfig::default()
    };
    let (solved, limited) = (Counter::new(0), Counter::new(0));
    let mut runner = TestRunner::new(config);
    let result = runner.run(&instance(), |inst| {
        let Some(want) = oracle_soc(&inst) else {
            return Ok(());
        };
        solved.set(solved.get() + 1);
        for config in optimal_configs() {
            for target in [TargetReasoning::On, TargetReasoning::Off] {
                let domain = MapfDomain::new(inst.clone()).with_target_reasoning(target);
                let result = search(&domain, &config);
                match result.outcome {
                    SearchOutcome::Solved(s) => {
                        prop_assert_eq!(s.sum_of_costs, want, "{:?} target {:?}", config, target);
                        prop_assert_eq!(result.lower_bound, want);
                        let paths: Vec<Vec<Cell>> = s.paths.into_iter().map(|p| p.states).collect();
                        prop_assert_eq!(validate(&inst, &paths), want);
                    }
                    SearchOutcome::Infeasible => prop_assert!(false, "{:?}: infeasible", config),
                    SearchOutcome::LimitReached { .. } => {
                        prop_assert!(result.lower_bound <= want);
                        limited.set(limited.get() + 1);
                    }
                }
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let (s, l) = (solved.get(), limited.get());
    eprintln!("{s} feasible instances, {l} runs over the node budget");
    assert!(s >= CASES / 2, "only {s} feasible instances");
    assert!(l <= s, "{l} runs hit the node budget");
}

#[test]
fn bounded_search_keeps_its_bound() {
    let config = ProptestConfig {
        cases: CASES,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x00b0_0bd5),
        ..ProptestConfig::default()
    };
    let solved = Counter::new(0);
    let mut runner = TestRunner::new(config);
    let result = runner.run(&(instance(), 0usize..4), |(inst, wi)| {
        let Some(want) = oracle_soc(&inst) else {
            return Ok(());
        };
        let w = Suboptimality::new([1.01, 1.1, 1.5, 3.0][wi]).expect("w >= 1");
        for bound in [Bound::Ecbs(w), Bound::Eecbs(w)] {
            let config = SearchConfig {
                bound,
                limits: SearchLimits {
                    max_nodes: Some(NODE_BUDGET),
                    ..SearchLimits::default()
                },
                ..SearchConfig::default()
            };
            let report = solve_mapf(&inst, config);
            prop_assert!(
                report.lower_bound <= want,
                "{bound:?}: bound above the optimum"
            );
            if report.status == MapfStatus::Solved {
                let soc = report.sum_of_costs.expect("solved");
                prop_assert_eq!(validate(&inst, &report.paths), soc);
                prop_assert!(soc >= want);
                prop_assert!(
                    soc <= w.bound(report.lower_bound),
                    "{bound:?}: {soc} > w × {}",
                    report.lower_bound
                );
                solved.set(solved.get() + 1);
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(solved.get() >= CASES / 2, "only {} solved", solved.get());
}
