//! A small version of the paper's Table 1: one 10×10 matrix per emptiness level (heights up to
//! 15), fixed seeds. Every plan passes the checker; the paper's ordering TBT ≥ RBR ≥ MST ≥ RMST
//! holds on the sums over the levels, and the local search improves on RMST.

use macc_tree::experiment::{TableSettings, run_table};
use macc_tree::{SearchOptions, TreeMethod};

#[test]
fn table1_ordering_on_fixed_seeds() {
    let settings = TableSettings {
        trials: 1,
        search: SearchOptions {
            iterations: 3_000,
            ..SearchOptions::default()
        },
        ..TableSettings::default()
    };
    assert_eq!(settings.methods, TreeMethod::ALL.to_vec());
    let rows = run_table(&settings).unwrap();
    assert_eq!(rows.len(), 9);
    let mut sums = [0u64; 5];
    for row in &rows {
        assert!(
            row.all_valid,
            "a plan failed the checker at {}% empty",
            row.empty_percent
        );
        let m = &row.medians;
        // Per level: the naive methods never beat the trees, search never loses to RMST.
        assert!(m[0] >= m[1], "TBT < RBR at {}%: {m:?}", row.empty_percent);
        assert!(m[1] >= m[2], "RBR < MST at {}%: {m:?}", row.empty_percent);
        assert!(
            m[4] <= m[3],
            "search > RMST at {}%: {m:?}",
            row.empty_percent
        );
        for (s, v) in sums.iter_mut().zip(m) {
            *s += v;
        }
    }
    assert!(
        sums[0] >= sums[1] && sums[1] >= sums[2] && sums[2] >= sums[3],
        "{sums:?}"
    );
    assert!(
        sums[4] < sums[3],
        "search must improve on RMST overall: {sums:?}"
    );
}

/// The paper's protocol exactly (10×10, heights 1..=15, 10%…90% empty, 5 trials, medians) on the
/// base seed the documented table uses: the ordering TBT ≥ RBR ≥ MST ≥ RMST holds in every row.
#[test]
fn table1_protocol_orders_every_level() {
    let settings = TableSettings {
        methods: TreeMethod::ALL[..4].to_vec(),
        ..TableSettings::default()
    };
    assert_eq!((settings.trials, settings.seed), (5, 2014));
    let rows = run_table(&settings).unwrap();
    assert_eq!(rows.len(), 9);
    for row in &rows {
        assert!(
            row.all_valid,
            "a plan failed the checker at {}%",
            row.empty_percent
        );
        let m = &row.medians;
        assert!(
            m[0] >= m[1] && m[1] >= m[2] && m[2] >= m[3],
            "TBT >= RBR >= MST >= RMST fails at {}% empty: {m:?}",
            row.empty_percent
        );
    }
    // The exact-count generator: every level has its emptiness (checked per matrix elsewhere) and
    // the TBT medians are sums of squared heights, near 82.7 per tower for heights 1..=15.
    for row in &rows {
        let towers = 100 - row.empty_percent as u64;
        let per_tower = row.medians[0] as f64 / towers as f64;
        assert!(
            (60.0..110.0).contains(&per_tower),
            "TBT per tower {per_tower} at {}%",
            row.empty_percent
        );
    }
}
