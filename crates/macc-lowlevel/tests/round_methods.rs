//! The per-round method report on the project's own random structures (`scenarios/suites`):
//! the methods add up to the kept plan's rounds and to the counters, each method carries what
//! its tier claims (optimal: cost = lower bound; bounded: cost within `w` of it), and the
//! bounded tier is used and keeps its guarantee when optimal CBS gets a single node.

mod common;
use common::*;
use macc_cbs::Suboptimality;
use macc_lowlevel::{
    Alternative, BoundedTier, Fleet, KeptPlan, LowLevelOptions, LowLevelPlan, RoundMethod,
    RoundSearch,
};
use macc_world::{BlockAction, Dims, Scenario};
use std::path::PathBuf;
use std::time::Duration;

/// The first structures of the 10-block suite, by file name.
const STRUCTURES: &[&str] = &[
    "random_8x8x4_10block_s2_n0",
    "random_8x8x4_10block_s2_n1",
    "random_8x8x4_10block_s2_n2",
];

/// The high level's sequence for a structure of the suite (a node budget, not a time budget,
/// decides when it gives up).
fn sequence(name: &str) -> (Dims, Vec<BlockAction>) {
    let path = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/suites/random-8x8x4-10"
    ))
    .join(format!("{name}.ron"));
    let scenario = Scenario::load(&path, None)
        .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
    let mut hl = macc_highlevel::SearchOptions::default();
    hl.budget.max_nodes = 2_000_000;
    hl.budget.time_limit = Duration::from_secs(600);
    match macc_highlevel::plan(scenario.dims, &scenario.goal, &hl).0 {
        macc_highlevel::Outcome::Solved(actions) => (scenario.dims, actions),
        other => panic!("{name}: the high level did not solve it: {other:?}"),
    }
}

/// Checks the report of `p`, a plan of a graph of `tasks` tasks made with `options`; returns
/// the number of bounded rounds.
fn check(name: &str, p: &LowLevelPlan, tasks: usize, options: &LowLevelOptions) -> usize {
    let m = p.round_methods();
    assert_eq!(m.per_round.len(), p.rounds.len(), "{name}");
    assert_eq!(
        m.optimal_cbs + m.bounded_cbs + m.prioritized + m.sequential,
        p.rounds.len(),
        "{name}: the methods do not add up to the rounds"
    );
    let planned: usize = m.per_round.iter().map(|r| r.tasks).sum();
    assert_eq!(planned, tasks, "{name}: every task is in one round");
    let s = &p.stats;
    assert_eq!(s.rounds_cbs, m.optimal_cbs + m.bounded_cbs, "{name}");
    assert_eq!(s.rounds_bounded_cbs, m.bounded_cbs, "{name}");
    assert_eq!(s.rounds_prioritized, m.prioritized, "{name}");
    assert_eq!(s.rounds_sequential, m.sequential, "{name}");
    match m.kept_plan {
        KeptPlan::RoundByRound => assert_eq!(s.alternative, None, "{name}"),
        KeptPlan::PlainRoundByRound => {
            assert_eq!(
                s.alternative,
                Some(Alternative::PlainRoundByRound),
                "{name}"
            );
            assert_eq!(
                m.bounded_cbs, 0,
                "{name}: the plain plan has no bounded tier"
            );
        }
        KeptPlan::CriticalOrder | KeptPlan::TimedOrder => {
            assert!(s.alternative.is_some(), "{name}");
            for r in &m.per_round {
                assert_eq!(
                    r.tasks, 1,
                    "{name}: a task-by-task plan has one task per round"
                );
                assert!(
                    matches!(r.method, RoundMethod::Prioritized | RoundMethod::Sequential),
                    "{name}: {r:?}"
                );
            }
        }
    }
    let w = match options.round_search.bounded {
        BoundedTier::Eecbs { suboptimality, .. } => Some(suboptimality),
        BoundedTier::Off => None,
    };
    let mut bounded = 0;
    for (i, r) in m.per_round.iter().enumerate() {
        let report = &p.rounds[i];
        match r.method {
            RoundMethod::OptimalCbs => {
                assert_eq!(r.suboptimality, None, "{name} round {i}");
                assert!(r.cost.is_some(), "{name} round {i}");
                assert_eq!(
                    r.cost, r.lower_bound,
                    "{name} round {i}: optimal cost is proven"
                );
                assert_eq!(report.fallback_reason, None, "{name} round {i}");
            }
            RoundMethod::BoundedCbs => {
                bounded += 1;
                let w = w.expect("a bounded round only with the bounded tier on");
                assert_eq!(r.suboptimality, Some(w.factor()), "{name} round {i}");
                let (cost, lb) = (r.cost.expect("cost"), r.lower_bound.expect("bound"));
                assert!(lb <= cost, "{name} round {i}: bound {lb} above cost {cost}");
                assert!(
                    cost <= w.bound(lb),
                    "{name} round {i}: cost {cost} above {} × {lb}",
                    w.factor()
                );
                assert_eq!(report.fallback_reason, None, "{name} round {i}");
            }
            RoundMethod::Prioritized | RoundMethod::Sequential => {
                assert_eq!(r.suboptimality, None, "{name} round {i}");
                assert_eq!(r.cost, None, "{name} round {i}");
                if matches!(
                    m.kept_plan,
                    KeptPlan::RoundByRound | KeptPlan::PlainRoundByRound
                ) {
                    assert!(report.fallback_reason.is_some(), "{name} round {i}");
                }
            }
        }
    }
    bounded
}

#[test]
fn the_method_report_adds_up_and_matches_the_bound() {
    for name in STRUCTURES {
        let (dims, actions) = sequence(name);
        for fleet in [Fleet::Auto, limited(3)] {
            let opts = options(fleet);
            let (graph, p) = plan_and_validate(dims, &actions, &opts);
            check(name, &p, graph.len(), &opts);
        }
    }
}

#[test]
fn the_bounded_tier_takes_over_from_a_one_node_optimal_cbs_within_its_factor() {
    let w = Suboptimality::new(1.5).expect("w >= 1");
    let mut opts = options(Fleet::Auto);
    // Only the round-by-round plan, whose every round is a CBS round unless both tiers fail.
    opts.post = None;
    opts.limits.cbs_nodes_per_round = 1;
    opts.round_search = RoundSearch {
        bounded: BoundedTier::Eecbs {
            suboptimality: w,
            max_nodes: 10_000,
        },
        ..RoundSearch::default()
    };
    let mut bounded = 0;
    for name in STRUCTURES {
        let (dims, actions) = sequence(name);
        let (graph, p) = plan_and_validate(dims, &actions, &opts);
        assert_eq!(
            p.round_methods().kept_plan,
            KeptPlan::RoundByRound,
            "{name}"
        );
        bounded += check(name, &p, graph.len(), &opts);
    }
    assert!(
        bounded > 0,
        "no round needed more than the root of optimal CBS"
    );
}

#[test]
fn without_the_bounded_tier_no_round_claims_it() {
    let mut opts = options(Fleet::Auto);
    opts.post = None;
    opts.limits.cbs_nodes_per_round = 1;
    opts.round_search = RoundSearch::plain();
    for name in STRUCTURES {
        let (dims, actions) = sequence(name);
        let (graph, p) = plan_and_validate(dims, &actions, &opts);
        assert_eq!(check(name, &p, graph.len(), &opts), 0, "{name}");
    }
}
