//! CBS against a joint-state Dijkstra oracle on random tiny grids.

mod common;

use common::{oracle_soc, validate};
use macc_cbs::mapf::{Cell, Grid, MapfInstance, MapfStatus, solve_mapf};
use macc_cbs::{CbsConfig, Limits};
use proptest::prelude::*;

fn instance() -> impl Strategy<Value = MapfInstance> {
    (2u32..=5, 1u32..=5, 2usize..=3)
        .prop_flat_map(|(w, h, k)| {
            let n = (w * h) as usize;
            (
                Just((w, h)),
                proptest::collection::vec(proptest::bool::weighted(0.75), n),
                proptest::sample::subsequence((0..n).collect::<Vec<_>>(), k.min(n)),
                proptest::sample::subsequence((0..n).collect::<Vec<_>>(), k.min(n)).prop_shuffle(),
            )
        })
        .prop_filter_map("agents need free distinct starts", |((w, h), mut free, starts, goals)| {
            let cell = |i: usize| Cell::new(i as u32 % w, i as u32 / w);
            for &i in starts.iter().chain(&goals) {
                free[i] = true;
            }
            let agents: Vec<(Cell, Cell)> =
                starts.iter().zip(&goals).map(|(&s, &g)| (cell(s), cell(g))).collect();
            if agents.len() < 2 {
                return None;
            }
            MapfInstance::new(Grid::new(w, h, free).ok()?, &agents).ok()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 160, ..ProptestConfig::default() })]

    #[test]
    fn cbs_matches_joint_oracle(inst in instance()) {
        let want = oracle_soc(&inst);
        let config = CbsConfig {
            limits: Limits { max_nodes: Some(200_000), ..Limits::default() },
            ..CbsConfig::default()
        };
        let report = solve_mapf(&inst, &config);
        match want {
            Some(soc) => {
                prop_assert_eq!(report.status, MapfStatus::Solved);
                prop_assert_eq!(report.sum_of_costs, Some(soc));
                prop_assert_eq!(validate(&inst, &report.paths), soc);
            }
            None => prop_assert_eq!(report.status, MapfStatus::Infeasible),
        }
        // The plain engine (no bypass, no prioritisation) agrees whenever it finishes within its
        // smaller node budget (it can blow up on crowded instances with high costs).
        let plain = CbsConfig {
            bypass: false,
            prioritize_conflicts: false,
            limits: Limits { max_nodes: Some(5_000), ..Limits::default() },
            ..config
        };
        let r2 = solve_mapf(&inst, &plain);
        if r2.status != MapfStatus::LimitReached {
            prop_assert_eq!(r2.status, report.status);
            prop_assert_eq!(r2.sum_of_costs, report.sum_of_costs);
        }
    }
}
