//! CBS on the random-32-32-20 MovingAI instances of `../shared/mapf`, for k agents.
//!
//! `cargo bench -p macc-cbs --bench mapf`

use std::path::PathBuf;

use macc_cbs::CbsConfig;
use macc_cbs::mapf::{MapfInstance, MapfStatus, load_instance, solve_mapf};

/// The optimal sums of costs of the data README, by number of agents.
const OPTIMAL: [(usize, u64); 8] = [
    (1, 36),
    (2, 52),
    (5, 132),
    (10, 200),
    (15, 328),
    (20, 413),
    (25, 528),
    (30, 637),
];

fn instance(k: usize) -> MapfInstance {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/mapf"));
    assert!(
        dir.is_dir(),
        "../shared is absent: the MAPF data was expected at {}",
        dir.display()
    );
    load_instance(
        &dir.join("random-32-32-20.map"),
        &dir.join("random-32-32-20-random-1.scen"),
        k,
    )
    .expect("the shared MAPF data loads")
}

#[divan::bench(args = [1, 2, 5, 10, 15, 20, 25, 30], sample_count = 5, sample_size = 1)]
fn random_32_32_20(bencher: divan::Bencher, k: usize) {
    let inst = instance(k);
    let want = OPTIMAL.iter().find(|o| o.0 == k).map(|o| o.1);
    bencher.bench_local(|| {
        let report = solve_mapf(&inst, &CbsConfig::default());
        assert_eq!(report.status, MapfStatus::Solved);
        assert_eq!(report.sum_of_costs, want);
        report
    });
}

fn main() {
    divan::main();
}
