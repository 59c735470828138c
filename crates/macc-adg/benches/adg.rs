//! Building the action dependency graph of fixed sequences: the 74-action manual Brooklyn
//! bridge sequence (12x18x6, with scaffolding) and a seeded random executable sequence of 100
//! ADD/REMOVE actions in 10x10x5.

#[path = "../tests/support/mod.rs"]
mod support;

use macc_world::{Dims, World};
use rand::SeedableRng;

fn main() {
    divan::main();
}

#[divan::bench]
fn brooklyn_manual_74(bencher: divan::Bencher) {
    let (dims, seq) = support::manual_brooklyn();
    let start = World::empty(dims);
    bencher.bench(|| {
        macc_adg::build(
            &start,
            divan::black_box(&seq),
            &macc_adg::AdgOptions::default(),
        )
        .expect("executable")
    });
}

#[divan::bench]
fn random_100_in_10x10x5(bencher: divan::Bencher) {
    let dims = Dims::new(10, 10, 5).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(100);
    let seq = support::random_sequence(dims, 100, &mut rng).expect("a random sequence");
    let start = World::empty(dims);
    bencher.bench(|| {
        macc_adg::build(
            &start,
            divan::black_box(&seq),
            &macc_adg::AdgOptions::default(),
        )
        .expect("executable")
    });
}
