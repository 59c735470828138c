//! The MovingAI instances of `../shared/mapf` with the optimal costs of its README. Only with the
//! `published-data` feature; the tests fail loudly when the data are absent.
#![cfg(feature = "published-data")]

mod common;

use common::{shared_mapf, validate};
use macc_cbs::mapf::{MapfStatus, load_instance, solve_mapf};
use macc_cbs::{Bound, SearchConfig, Suboptimality};

fn check_map(map: &str, k: usize, want: u64) {
    let dir = shared_mapf();
    let inst = load_instance(
        &dir.join(format!("{map}.map")),
        &dir.join(format!("{map}-random-1.scen")),
        k,
    )
    .unwrap();
    let report = solve_mapf(&inst, SearchConfig::default());
    assert_eq!(report.status, MapfStatus::Solved, "{map} k = {k}");
    assert_eq!(report.sum_of_costs, Some(want), "{map} k = {k}");
    assert_eq!(report.lower_bound, want, "{map} k = {k}");
    assert_eq!(validate(&inst, &report.paths), want);
    // Bounded search: within 1.2 of its lower bound, which is at most the optimum.
    let w = Suboptimality::new(1.2).expect("w");
    for bound in [Bound::Ecbs(w), Bound::Eecbs(w)] {
        let config = SearchConfig {
            bound,
            ..SearchConfig::default()
        };
        let r = solve_mapf(&inst, config);
        assert_eq!(r.status, MapfStatus::Solved, "{map} k = {k} {bound:?}");
        let soc = r.sum_of_costs.expect("solved");
        assert_eq!(validate(&inst, &r.paths), soc);
        assert!(r.lower_bound <= want && want <= soc && soc <= w.bound(r.lower_bound));
    }
}

fn check(k: usize, want: u64) {
    check_map("random-32-32-20", k, want);
}

#[test]
fn room_32_32_4_gives_the_table() {
    for (k, want) in [(5, 163), (10, 305), (15, 446), (20, 569), (25, 682)] {
        check_map("room-32-32-4", k, want);
    }
}

#[test]
fn warehouse_10_20_10_2_1_gives_the_table() {
    for (k, want) in [(10, 611), (20, 1505), (30, 2311), (40, 3196), (50, 4114)] {
        check_map("warehouse-10-20-10-2-1", k, want);
    }
}

#[test]
fn k1_costs_36() {
    check(1, 36);
}

#[test]
fn k2_costs_52() {
    check(2, 52);
}

#[test]
fn k5_costs_132() {
    check(5, 132);
}

#[test]
fn k10_costs_200() {
    check(10, 200);
}

/// The larger k of the README table (about half a second in the test profile).
#[test]
fn k15_to_k30_give_the_table() {
    for (k, want) in [(15, 328), (20, 413), (25, 528), (30, 637)] {
        check(k, want);
    }
}
