//! Building the action dependency graph of fixed sequences: the 74-action manual Brooklyn
//! bridge sequence (12x18x6, with scaffolding) and a greedy sequence of a published random
//! structure (10x10x5).

#[path = "../tests/support/mod.rs"]
mod support;

use macc_world::World;

fn main() {
    divan::main();
}

#[divan::bench]
fn brooklyn_manual_74(bencher: divan::Bencher) {
    let (dims, seq) = support::manual_brooklyn();
    let start = World::empty(dims);
    bencher.bench(|| macc_adg::build(&start, divan::black_box(&seq)).expect("executable"));
}

#[divan::bench]
fn random_struct_greedy(bencher: divan::Bencher) {
    let path = support::shared().join("suites/dars24-random-200/random_10x10x4_15block_n0.npy");
    let scenario = support::load(&path);
    let seq = support::greedy_sequence(&scenario).expect("greedy builds n0");
    let start = World::empty(scenario.dims);
    bencher.bench(|| macc_adg::build(&start, divan::black_box(&seq)).expect("executable"));
}
