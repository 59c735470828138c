//! Benchmarks: dense 1000 × 1000 min-max allocation (target: < 50 ms in release), Hopcroft–Karp
//! alone, the two tie-breaks among bottleneck-optimal assignments on a round-sized 100 × 100
//! matrix, and the greedy list scheduler.

use divan::{Bencher, black_box};
use macc_alloc::{
    CostMatrix, TieBreak, greedy_schedule_matrix, hopcroft_karp, min_max_assignment,
    min_max_assignment_with,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn main() {
    divan::main();
}

const N: usize = 1000;

/// Uniform random costs in `0..1_000_000`: about a million distinct values.
fn uniform_matrix() -> CostMatrix {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    CostMatrix::from_fn(N, N, |_, _| Some(rng.random_range(0..1_000_000)))
}

/// Construction-like costs: robot available time + Manhattan travel on a 64 × 64 grid, and a
/// third of the robots carry the wrong block for a given task (impossible).
fn robot_matrix() -> CostMatrix {
    robot_matrix_of(N)
}

/// [`robot_matrix`] with `n` robots and `n` tasks.
fn robot_matrix_of(n: usize) -> CostMatrix {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let robots: Vec<(u64, i64, i64, u8)> = (0..n)
        .map(|_| {
            (
                rng.random_range(0..200),
                rng.random_range(0..64),
                rng.random_range(0..64),
                rng.random_range(0..3),
            )
        })
        .collect();
    let tasks: Vec<(i64, i64, u8)> = (0..n)
        .map(|_| {
            (
                rng.random_range(0..64),
                rng.random_range(0..64),
                rng.random_range(0..3),
            )
        })
        .collect();
    CostMatrix::from_fn(n, n, |t, r| {
        let (avail, rx, ry, block) = robots[r];
        let (tx, ty, needed) = tasks[t];
        (block == needed || needed == 0).then(|| avail + rx.abs_diff(tx) + ry.abs_diff(ty))
    })
}

#[divan::bench]
fn min_max_dense_uniform_1000x1000(bencher: Bencher) {
    let m = uniform_matrix();
    bencher.bench(|| min_max_assignment(black_box(&m)).expect("feasible"));
}

#[divan::bench]
fn min_max_dense_robots_1000x1000(bencher: Bencher) {
    let m = robot_matrix();
    bencher.bench(|| min_max_assignment(black_box(&m)).expect("feasible"));
}

#[divan::bench(args = [TieBreak::GreedyPass, TieBreak::MinSum])]
fn min_max_robots_100x100(bencher: Bencher, tie_break: TieBreak) {
    let m = robot_matrix_of(100);
    bencher.bench(|| min_max_assignment_with(black_box(&m), tie_break).expect("feasible"));
}

#[divan::bench]
fn hopcroft_karp_1000x1000_p005(bencher: Bencher) {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let adj: Vec<Vec<usize>> = (0..N)
        .map(|_| (0..N).filter(|_| rng.random_bool(0.005)).collect())
        .collect();
    bencher.bench(|| hopcroft_karp(N, N, black_box(&adj)));
}

#[divan::bench]
fn greedy_schedule_1000_tasks_20_agents(bencher: Bencher) {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let preds: Vec<Vec<usize>> = (0..N)
        .map(|t| {
            (0..3)
                .filter(|_| t > 0)
                .map(|_| rng.random_range(0..t))
                .collect()
        })
        .collect();
    let d = CostMatrix::from_fn(N, 20, |_, _| Some(rng.random_range(1..50)));
    bencher.bench(|| greedy_schedule_matrix(black_box(&preds), black_box(&d)).expect("DAG"));
}

/// Adversarial: upper-triangular (task t may only use agents a >= t), so the only complete
/// assignment is the diagonal and the optimum is far above the row-minimum lower bound.
#[divan::bench]
fn min_max_triangular_1000x1000(bencher: Bencher) {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let m = CostMatrix::from_fn(N, N, |t, a| {
        (a >= t).then(|| rng.random_range(0..1_000_000))
    });
    bencher.bench(|| min_max_assignment(black_box(&m)).expect("feasible"));
}
