//! CBS against a joint-state Dijkstra oracle on random tiny grids.

mod common;

use common::{oracle_makespan, oracle_soc, random_instances, validate};
use std::cell::Cell as Counter;

use macc_cbs::mapf::{MapfDomain, MapfInstance, MapfStatus, solve_mapf};
use macc_cbs::{CbsConfig, Limits, Objective, Outcome, cbs};
use proptest::prelude::*;
use proptest::test_runner::{RngSeed, TestRunner};

fn instance() -> impl Strategy<Value = MapfInstance> {
    random_instances((2u32..=5, 1u32..=5, 2usize..=3, Just(0.75)))
}

/// The node budget of one CBS run. CBS is exponential in the worst case: a few random "puzzle"
/// instances (agents reordering along a dead-end chain with one side pocket) need hundreds of
/// thousands of nodes. Those runs end with `LimitReached`, which the test counts and bounds
/// instead of waiting for them; every run that finishes must agree with the oracle exactly.
const NODE_BUDGET: u64 = 20_000;
/// The number of random instances.
const CASES: u32 = 600;

#[test]
fn cbs_matches_joint_oracle() {
    let config = ProptestConfig {
        cases: CASES,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x00c0_ffee),
        ..ProptestConfig::default()
    };
    let (solved, infeasible, limited) = (Counter::new(0), Counter::new(0), Counter::new(0));
    let mut runner = TestRunner::new(config);
    let result = runner.run(&instance(), |inst| {
        let want = oracle_soc(&inst);
        let config = CbsConfig {
            limits: Limits {
                max_nodes: Some(NODE_BUDGET),
                ..Limits::default()
            },
            ..CbsConfig::default()
        };
        let report = solve_mapf(&inst, &config);
        if report.status == MapfStatus::LimitReached {
            prop_assert!(
                want.is_some(),
                "an infeasible instance must be caught up front"
            );
            limited.set(limited.get() + 1);
            return Ok(());
        }
        match want {
            Some(soc) => {
                prop_assert_eq!(report.status, MapfStatus::Solved);
                prop_assert_eq!(report.sum_of_costs, Some(soc));
                prop_assert_eq!(validate(&inst, &report.paths), soc);
                solved.set(solved.get() + 1);
            }
            None => {
                prop_assert_eq!(report.status, MapfStatus::Infeasible);
                infeasible.set(infeasible.get() + 1);
            }
        }
        // The makespan objective finds the optimal makespan (joint breadth-first search) and,
        // for it, a sum of costs no better than the unconstrained optimum.
        let by_time = CbsConfig {
            objective: Objective::MakespanThenSumOfCosts,
            ..config
        };
        let r = solve_mapf(&inst, &by_time);
        if r.status != MapfStatus::LimitReached {
            prop_assert_eq!(r.status, report.status);
            prop_assert_eq!(r.makespan, oracle_makespan(&inst));
            if let (Some(soc), Some(ms)) = (r.sum_of_costs, report.makespan) {
                prop_assert_eq!(validate(&inst, &r.paths), soc);
                prop_assert!(soc >= report.sum_of_costs.unwrap_or(0));
                prop_assert!(r.makespan <= Some(ms));
            }
        }
        // The plain engine (no bypass, no prioritisation, no target reasoning) agrees whenever
        // it finishes within its budget.
        let plain = CbsConfig {
            bypass: false,
            prioritize_conflicts: false,
            ..config
        };
        let domain = MapfDomain::new(inst.clone())
            .with_target_reasoning(macc_cbs::mapf::TargetReasoning::Off);
        if !domain.is_infeasible(100_000) {
            match cbs(&domain, &plain).outcome {
                Outcome::Solved(s) => prop_assert_eq!(Some(s.sum_of_costs), report.sum_of_costs),
                Outcome::Infeasible => prop_assert!(false, "plain CBS says infeasible"),
                Outcome::LimitReached { .. } => {}
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let (s, i, l) = (solved.get(), infeasible.get(), limited.get());
    eprintln!("{s} solved, {i} infeasible, {l} over the node budget");
    assert!(l <= CASES / 50, "{l} of {CASES} runs hit the node budget");
    assert!(
        s >= CASES / 2 && i >= CASES / 20,
        "the generator must produce both kinds: {s} solved, {i} infeasible"
    );
}
