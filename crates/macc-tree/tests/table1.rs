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
