//! The MovingAI instances of `../shared/mapf` with the optimal costs of its README. Only with the
//! `published-data` feature; the tests fail loudly when the data are absent.
#![cfg(feature = "published-data")]

mod common;

use common::{shared_mapf, validate};
use macc_cbs::CbsConfig;
use macc_cbs::mapf::{MapfStatus, load_instance, solve_mapf};

fn check(k: usize, want: u64) {
    let dir = shared_mapf();
    let inst = load_instance(
        &dir.join("random-32-32-20.map"),
        &dir.join("random-32-32-20-random-1.scen"),
        k,
    )
    .unwrap();
    let report = solve_mapf(&inst, &CbsConfig::default());
    assert_eq!(report.status, MapfStatus::Solved, "k = {k}");
    assert_eq!(report.sum_of_costs, Some(want), "k = {k}");
    assert_eq!(validate(&inst, &report.paths), want);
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
