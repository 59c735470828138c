//! Property tests: every method's plan on random small heightmaps passes the independent checker
//! (paper rules and the strict return rule) and reaches the goal.

use macc_tree::{
    Heightmap, OpKind, SearchOptions, TreeMethod, check_plan, check_plan_strict, plan,
};
use proptest::prelude::*;

fn heightmaps() -> impl Strategy<Value = Heightmap> {
    (1usize..=6, 1usize..=6).prop_flat_map(|(rows, cols)| {
        proptest::collection::vec(0u32..=5, rows * cols).prop_map(move |heights| {
            let table: Vec<Vec<u32>> = heights.chunks(cols).map(<[u32]>::to_vec).collect();
            Heightmap::from_rows(&table).unwrap()
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn every_method_gives_a_valid_plan(goal in heightmaps(), seed in 0u64..1000) {
        let options = SearchOptions { iterations: 300, seed, ..SearchOptions::default() };
        let mut totals = Vec::new();
        for method in TreeMethod::ALL {
            let plan = plan(&goal, method, &options).unwrap();
            let report = check_plan(&goal, &plan)
                .map_err(|e| TestCaseError::fail(format!("{method}: {e}\n{goal}")))?;
            check_plan_strict(&goal, &plan)
                .map_err(|e| TestCaseError::fail(format!("{method} strict: {e}\n{goal}")))?;
            prop_assert_eq!(report.additions, plan.additions);
            prop_assert_eq!(report.removals, plan.removals);
            prop_assert_eq!(
                plan.additions - plan.removals,
                goal.total_blocks() as usize,
                "net blocks equal the goal's"
            );
            prop_assert_eq!(
                plan.operations.iter().filter(|o| o.kind == OpKind::Add).count(),
                plan.additions
            );
            // Nothing leaves the workspace of Algorithm 1.
            let ws = plan.workspace;
            for op in &plan.operations {
                let (x, y) = (i64::from(op.x), i64::from(op.y));
                prop_assert!(x >= ws.origin_x && x < ws.origin_x + ws.rows as i64);
                prop_assert!(y >= ws.origin_y && y < ws.origin_y + ws.cols as i64);
            }
            totals.push(plan.total());
        }
        // The search starts from RMST and keeps the best tree.
        prop_assert!(totals[4] <= totals[3], "search {} > rmst {}", totals[4], totals[3]);
        // Every plan needs at least one addition per goal block.
        prop_assert!(totals.iter().all(|&t| t as u64 >= goal.total_blocks()));
    }

    #[test]
    fn plans_are_deterministic(goal in heightmaps()) {
        let options = SearchOptions { iterations: 200, seed: 5, ..SearchOptions::default() };
        for method in TreeMethod::ALL {
            let a = plan(&goal, method, &options).unwrap();
            let b = plan(&goal, method, &options).unwrap();
            prop_assert_eq!(a, b);
        }
    }

    #[test]
    fn heightmap_text_round_trips(goal in heightmaps()) {
        prop_assert_eq!(Heightmap::parse(&goal.to_string()).unwrap(), goal);
    }
}
