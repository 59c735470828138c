//! The one model of the paper's Table 2 whose shape its name fixes: the Giza pyramid, 15×15 with
//! maximum height 8 (a step pyramid, each level one cell in from the one below). The paper reports
//! TBT 2752 and RBR = MST = RMST = 680 (= the pyramid's blocks: no scaffolding at all).

use macc_tree::{Heightmap, SearchOptions, TreeMethod, check_plan_strict, plan};

fn giza() -> Heightmap {
    let rows: Vec<Vec<u32>> = (0..15i32)
        .map(|x| {
            (0..15i32)
                .map(|y| (8 - (x - 7).abs().max((y - 7).abs())) as u32)
                .collect()
        })
        .collect();
    Heightmap::from_rows(&rows).unwrap()
}

#[test]
fn giza_pyramid_matches_the_paper() {
    let goal = giza();
    assert_eq!(goal.total_blocks(), 680);
    assert_eq!(goal.max_height(), 8);
    let options = SearchOptions {
        iterations: 2_000,
        ..SearchOptions::default()
    };
    for (method, paper) in [
        (TreeMethod::Tbt, 2752),
        (TreeMethod::Rbr, 680),
        (TreeMethod::Mst, 680),
        (TreeMethod::Rmst, 680),
        (TreeMethod::Search, 680),
    ] {
        let plan = plan(&goal, method, &options).unwrap();
        check_plan_strict(&goal, &plan).unwrap_or_else(|e| panic!("{method}: {e}"));
        assert_eq!(plan.total(), paper, "{method}");
    }
}
