//! The tree-based planner of `macc-tree` as a high level (`--high-level tree`, issue 8).
//!
//! The tree planner works on heightmaps under the TERMES rules: it adds a cube on top of a tower
//! or removes its top cube. Each operation at cell `(x, y, z)` becomes an abstract ADD or REMOVE of
//! a length-1 block centred there. Under RULES.md a cube also has a rotation, which decides from
//! which two sides it is handled. Both rotations fill the same cell, so the occupancy after every
//! operation — and with it whether a trip exists — does not depend on the rotations chosen for
//! other cubes; a cube's rotation only decides its own ADD and its later REMOVE. So the choice is
//! exact and local: each cube takes the first rotation (0, then 1) for which
//! [`macc_world::shortest_trip`] can do its ADD and, if the plan removes it again, its REMOVE.
//!
//! The plan's ramps may stand outside the goal's matrix (the paper's workspace): [`plan_enlarging`]
//! then enlarges the world around the structure and moves the goal ([`TreeWorld`]), so that any
//! heightmap gets a sequence; [`abstract_actions`] keeps the scenario's world and fails instead.

use macc_tree::{Heightmap, OpKind, Operation, SearchOptions, TreeMethod};
use macc_world::{
    Block, BlockAction, BlockLength, BlockSet, Cell, Dims, Occupancy, Rotation, Scenario,
    shortest_trip,
};
use std::collections::HashMap;
use std::time::Instant;

/// A world of cubes seen only through its occupancy: a cube of either rotation is "present" when
/// its cell is filled.
struct Cubes(Occupancy);

impl BlockSet for Cubes {
    fn occupancy(&self) -> &Occupancy {
        &self.0
    }
    fn contains_block(&self, block: &Block) -> bool {
        block.length == BlockLength::ONE && self.0.is_filled(block.centre)
    }
}

/// The heightmap of a goal made only of stacked cubes, or why it is not one.
pub fn heightmap_of(scenario: &Scenario) -> Result<Heightmap, String> {
    let dims = scenario.dims;
    let mut filled = vec![false; dims.cell_count()];
    for (i, b) in scenario.goal.iter().enumerate() {
        if b.length != BlockLength::ONE {
            return Err(format!(
                "the tree high level needs a heightmap goal, but block {i} ({b}) has length {}",
                b.length
            ));
        }
        if let Some(index) = dims.index(b.centre) {
            filled[index] = true;
        }
    }
    let mut rows = Vec::with_capacity(dims.x() as usize);
    for x in 0..dims.x() {
        let mut row = Vec::with_capacity(dims.y() as usize);
        for y in 0..dims.y() {
            let at = |z| dims.index(Cell::new(x, y, z)).is_some_and(|i| filled[i]);
            let h = (0..dims.z()).take_while(|&z| at(z)).count() as i32;
            if let Some(z) = (h..dims.z()).find(|&z| at(z)) {
                return Err(format!(
                    "the tree high level needs a heightmap goal, but column ({x}, {y}) has a gap below the cube at level {z}"
                ));
            }
            row.push(h as u32);
        }
        rows.push(row);
    }
    Heightmap::from_rows(&rows).map_err(|e| e.to_string())
}

/// The tree high level's answer: the world its actions are for and the actions.
///
/// The tree planner builds its ramps in the workspace of the paper's Algorithm 1, which reaches up
/// to `h − 1` cells past the goal around a tower of height `h`. When those ramps leave the
/// scenario's world, or need a ground cell outside them that the world does not have, the world is
/// enlarged: it becomes the bounding box of the original world and of every cell the plan touches
/// with a one-cell ground ring around them (the reservoir side of the paper's graph: robots enter
/// there and drive onto the workspace), and the goal moves by [`TreeWorld::shift`]. The height `Z`
/// never changes (ramps are lower than the tallest tower).
#[derive(Clone, Debug)]
pub struct TreeWorld {
    /// The scenario the actions are for: the input itself, or the enlarged world with the same goal
    /// blocks moved by `shift` (same name, description and fleet).
    pub scenario: Scenario,
    /// The input's world.
    pub original_dims: Dims,
    /// Where the input's cell `(x, y, z)` lies in `scenario`: `(x + shift[0], y + shift[1], z)`.
    pub shift: [i32; 2],
    /// The abstract ADD/REMOVE sequence in `scenario`'s coordinates, executable in order by one
    /// robot under RULES.md.
    pub actions: Vec<BlockAction>,
}

impl TreeWorld {
    /// Whether the world had to be enlarged.
    pub fn enlarged(&self) -> bool {
        self.scenario.dims != self.original_dims
    }

    /// The goal in `scenario`'s world as heightmap text (zero rows and columns added around the
    /// input's): with it, `macc validate` replays a plan made in the enlarged world
    /// (`Scenario::from_heightmap` gives back `scenario`'s goal, and its world when `Z` is the
    /// default, the tallest tower plus one).
    pub fn heightmap_text(&self) -> String {
        heightmap_of(&self.scenario)
            .map(|h| h.to_string())
            .expect("the input was a heightmap, and so is the moved goal")
    }

    /// One line for the output when the world was enlarged, `None` otherwise, e.g. `the tree
    /// plan's ramps need a 46x44x9 world: the 30x30x9 world was enlarged and the goal moved by
    /// (8, 7)`.
    pub fn note(&self) -> Option<String> {
        self.enlarged().then(|| {
            format!(
                "the tree plan's ramps need a {} world: the {} world was enlarged and the goal moved by ({}, {})",
                self.scenario.dims, self.original_dims, self.shift[0], self.shift[1]
            )
        })
    }
}

/// Plans the scenario with the tree planner and returns the abstract actions in the scenario's own
/// world, each executable in sequence by one robot under RULES.md, or a one-line reason (also when
/// the plan needs cells outside the world: [`plan_enlarging`] enlarges the world instead).
pub fn abstract_actions(
    scenario: &Scenario,
    method: TreeMethod,
) -> Result<Vec<BlockAction>, String> {
    let goal = heightmap_of(scenario)?;
    let plan = macc_tree::plan(&goal, method, &SearchOptions::default())
        .map_err(|e| format!("the tree planner failed: {e}"))?;
    let dims = scenario.dims;
    if let Some(op) = plan
        .operations
        .iter()
        .find(|op| !dims.contains(op_cell(op, [0, 0])))
    {
        let ws = plan.workspace;
        return Err(format!(
            "the tree plan uses cells outside the {dims} world (its workspace spans rows {}..{} and \
             columns {}..{}, first offending operation: {op}); pad the heightmap with zero rows and \
             columns, give a larger --world, or let the tree high level enlarge the world",
            ws.origin_x,
            ws.origin_x + ws.rows as i64,
            ws.origin_y,
            ws.origin_y + ws.cols as i64,
        ));
    }
    convert(&plan.operations, dims, [0, 0], far_future()).map_err(|f| f.to_string())
}

/// Why [`plan_enlarging`] gave no plan.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TreeFailure {
    /// The deadline passed before every operation's trip was checked.
    #[error(
        "the time limit passed while checking that one robot can do the tree plan's operations"
    )]
    TimeLimit,
    /// The goal is no heightmap, or the plan cannot be done in the world; why.
    #[error("{0}")]
    Failed(String),
}

/// A deadline that does not come (a day away).
fn far_future() -> Instant {
    Instant::now() + std::time::Duration::from_secs(86_400)
}

/// Plans the scenario with the tree planner; when the plan does not fit the scenario's world as it
/// is, enlarges the world (see [`TreeWorld`]) and converts the plan there. The plan is made once.
///
/// The check that one robot can do each operation in turn (a shortest trip per operation) is
/// most of the time on large heightmaps; it stops at `deadline` with [`TreeFailure::TimeLimit`].
pub fn plan_enlarging(
    scenario: &Scenario,
    method: TreeMethod,
    deadline: Instant,
) -> Result<TreeWorld, TreeFailure> {
    let goal = heightmap_of(scenario).map_err(TreeFailure::Failed)?;
    let plan = macc_tree::plan(&goal, method, &SearchOptions::default())
        .map_err(|e| TreeFailure::Failed(format!("the tree planner failed: {e}")))?;
    let dims = scenario.dims;
    let ops = &plan.operations;
    // The world as it is, when every operation is inside it and one robot can do them there.
    let inside = ops.iter().all(|op| dims.contains(op_cell(op, [0, 0])));
    let first_try = if inside {
        match convert(ops, dims, [0, 0], deadline) {
            Ok(actions) => {
                return Ok(TreeWorld {
                    scenario: scenario.clone(),
                    original_dims: dims,
                    shift: [0, 0],
                    actions,
                });
            }
            Err(TreeFailure::Failed(reason)) => Some(reason),
            Err(TreeFailure::TimeLimit) => return Err(TreeFailure::TimeLimit),
        }
    } else {
        None
    };
    // The bounding box of the world and of the touched cells with their one-cell ground ring.
    let (mut lo_x, mut hi_x, mut lo_y, mut hi_y) =
        (0i64, i64::from(dims.x()) - 1, 0i64, i64::from(dims.y()) - 1);
    for op in ops {
        let (x, y) = (i64::from(op.x), i64::from(op.y));
        lo_x = lo_x.min(x - 1);
        hi_x = hi_x.max(x + 1);
        lo_y = lo_y.min(y - 1);
        hi_y = hi_y.max(y + 1);
    }
    let too_large = |_| TreeFailure::Failed("the enlarged world is too large".to_string());
    let shift = [
        i32::try_from(-lo_x).map_err(too_large)?,
        i32::try_from(-lo_y).map_err(too_large)?,
    ];
    let enlarged = Dims::new(hi_x - lo_x + 1, hi_y - lo_y + 1, i64::from(dims.z()))
        .map_err(|e| TreeFailure::Failed(format!("the enlarged world is not a world: {e}")))?;
    if enlarged == dims {
        // Nothing to enlarge: the plan does not fit for another reason.
        return Err(TreeFailure::Failed(first_try.unwrap_or_else(|| {
            "the tree plan does not fit the world".to_string()
        })));
    }
    let actions = convert(ops, enlarged, shift, deadline).map_err(|f| match f {
        TreeFailure::Failed(reason) => TreeFailure::Failed(format!(
            "in the world enlarged to {enlarged} for the tree plan's ramps: {reason}"
        )),
        TreeFailure::TimeLimit => TreeFailure::TimeLimit,
    })?;
    let goal_blocks = scenario
        .goal
        .iter()
        .map(|b| Block::new(b.length, b.rotation, b.centre.offset(shift[0], shift[1], 0)))
        .collect();
    Ok(TreeWorld {
        scenario: Scenario {
            dims: enlarged,
            goal: goal_blocks,
            ..scenario.clone()
        },
        original_dims: dims,
        shift,
        actions,
    })
}

/// The cell of a tree operation in a world where the heightmap's origin lies at `shift`.
fn op_cell(op: &Operation, shift: [i32; 2]) -> Cell {
    Cell::new(
        op.x.saturating_add(shift[0]),
        op.y.saturating_add(shift[1]),
        i32::try_from(op.z).unwrap_or(i32::MAX),
    )
}

/// Turns tree operations (all inside `dims` once moved by `shift`) into abstract actions, choosing
/// each cube's rotation (module documentation).
fn convert(
    operations: &[Operation],
    dims: Dims,
    shift: [i32; 2],
    deadline: Instant,
) -> Result<Vec<BlockAction>, TreeFailure> {
    convert_checked(operations, dims, shift, deadline)?.map_err(TreeFailure::Failed)
}

/// [`convert`]: `Err` when the deadline passed, else the actions or why there are none.
fn convert_checked(
    operations: &[Operation],
    dims: Dims,
    shift: [i32; 2],
    deadline: Instant,
) -> Result<Result<Vec<BlockAction>, String>, TreeFailure> {
    let cell = |i: usize| op_cell(&operations[i], shift);
    if let Some(i) = (0..operations.len()).find(|&i| !dims.contains(cell(i))) {
        return Ok(Err(format!(
            "tree plan operation {i} ({}) lies outside the {dims} world",
            operations[i]
        )));
    }

    // Pair every REMOVE with the ADD of its cube (and check the sequence is consistent).
    let mut occ = Occupancy::empty(dims);
    let mut added_by: HashMap<Cell, usize> = HashMap::new();
    let mut removal_of: HashMap<usize, usize> = HashMap::new();
    for (i, op) in operations.iter().enumerate() {
        let c = cell(i);
        match op.kind {
            OpKind::Add => {
                if occ.is_filled(c) {
                    return Ok(Err(format!(
                        "tree plan operation {i} ({op}) adds to a filled cell"
                    )));
                }
                occ.set(c, true);
                added_by.insert(c, i);
            }
            OpKind::Remove => {
                let Some(add) = added_by.remove(&c) else {
                    return Ok(Err(format!(
                        "tree plan operation {i} ({op}) removes from an empty cell"
                    )));
                };
                occ.set(c, false);
                removal_of.insert(add, i);
            }
        }
    }
    // Whether one robot can do operation i with its cube in rotation r, given the occupancy before
    // it (which no rotation changes): rotation 0 for every operation, rotation 1 only for the
    // cubes whose ADD or REMOVE rotation 0 cannot do.
    let mut feasible = vec![[false; 2]; operations.len()];
    let all = vec![true; operations.len()];
    let with_0 = trips_exist(operations, dims, &cell, Rotation::BOTH[0], &all, deadline)?;
    let mut retry = vec![false; operations.len()];
    for (i, op) in operations.iter().enumerate() {
        feasible[i][0] = with_0[i];
        if op.kind == OpKind::Add {
            let removal = removal_of.get(&i).copied();
            if !with_0[i] || removal.is_some_and(|j| !with_0[j]) {
                retry[i] = true;
                if let Some(j) = removal {
                    retry[j] = true;
                }
            }
        }
    }
    if retry.contains(&true) {
        let with_1 = trips_exist(operations, dims, &cell, Rotation::BOTH[1], &retry, deadline)?;
        for (f, ok) in feasible.iter_mut().zip(with_1) {
            f[1] = ok;
        }
    }

    let mut actions = Vec::with_capacity(operations.len());
    let mut current: HashMap<Cell, Rotation> = HashMap::new();
    for (i, op) in operations.iter().enumerate() {
        let c = cell(i);
        match op.kind {
            OpKind::Add => {
                let removal = removal_of.get(&i).copied();
                let choice =
                    (0..2).find(|&r| feasible[i][r] && removal.is_none_or(|j| feasible[j][r]));
                let Some(r) = choice else {
                    let what = match removal {
                        Some(j) => format!("operations {i} ({op}) and {j} ({})", operations[j]),
                        None => format!("operation {i} ({op})"),
                    };
                    return Ok(Err(format!(
                        "no cube rotation lets one robot do tree plan {what} under RULES.md \
                         (access from the sides along the driving axis only)"
                    )));
                };
                let r = Rotation::BOTH[r];
                current.insert(c, r);
                actions.push(BlockAction::Add(Block::new(BlockLength::ONE, r, c)));
            }
            OpKind::Remove => {
                let r = current.remove(&c).expect("checked in the first pass");
                actions.push(BlockAction::Remove(Block::new(BlockLength::ONE, r, c)));
            }
        }
    }
    Ok(Ok(actions))
}

/// Replays the operations' occupancy and tells, for each operation `i` with `which[i]`, whether
/// [`shortest_trip`] finds a trip for it with its cube in `rotation` (`false` where not asked).
fn trips_exist(
    operations: &[Operation],
    dims: Dims,
    cell: &impl Fn(usize) -> Cell,
    rotation: Rotation,
    which: &[bool],
    deadline: Instant,
) -> Result<Vec<bool>, TreeFailure> {
    let mut world = Cubes(Occupancy::empty(dims));
    let mut ok = vec![false; operations.len()];
    for (i, op) in operations.iter().enumerate() {
        let c = cell(i);
        let b = Block::new(BlockLength::ONE, rotation, c);
        let action = match op.kind {
            OpKind::Add => BlockAction::Add(b),
            OpKind::Remove => BlockAction::Remove(b),
        };
        if which[i] {
            if Instant::now() >= deadline {
                return Err(TreeFailure::TimeLimit);
            }
            ok[i] = shortest_trip(&world, action).is_ok();
        }
        world.0.set(c, op.kind == OpKind::Add);
    }
    Ok(ok)
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::World;

    fn scenario(text: &str, world: Option<macc_world::Dims>) -> Scenario {
        Scenario::from_heightmap("t", text, world).unwrap()
    }

    #[test]
    fn heightmap_roundtrip() {
        let s = scenario("0 0 0 0\n0 1 2 0\n0 0 0 0\n", None);
        let h = heightmap_of(&s).unwrap();
        assert_eq!(h.get(1, 2), Some(2));
        assert_eq!(h.get(1, 1), Some(1));
        assert_eq!(h.total_blocks(), 3);
    }

    /// A deadline that has passed stops the trip checks with a time-limit failure, not an error
    /// or a plan; a far one gives the plan.
    #[test]
    fn trip_checks_stop_at_the_deadline() {
        let s = scenario("0 0 0 0\n0 1 2 0\n0 0 0 0\n", None);
        let past = Instant::now();
        let got = plan_enlarging(&s, TreeMethod::Rmst, past);
        assert_eq!(got.err(), Some(TreeFailure::TimeLimit));
        assert!(plan_enlarging(&s, TreeMethod::Rmst, far_future()).is_ok());
    }

    #[test]
    fn padded_heightmap_gives_executable_actions() {
        let s = scenario(
            "0 0 0 0 0\n0 0 0 0 0\n0 0 2 0 0\n0 0 0 0 0\n0 0 0 0 0\n",
            None,
        );
        let actions = abstract_actions(&s, TreeMethod::Rmst).unwrap();
        let mut world = World::empty(s.dims);
        for a in &actions {
            shortest_trip(&world, *a).unwrap();
            world.apply(a).unwrap();
        }
        assert!(world.same_structure(&s.goal));
        // A 2-high tower needs a ramp cube: added and removed again.
        assert!(actions.iter().any(|a| matches!(a, BlockAction::Remove(_))));
    }

    #[test]
    fn workspace_outside_the_world_is_a_clear_error() {
        // A 2-high tower on the edge: the ramp would stand outside the grid.
        let s = scenario("2 0\n0 0\n", Some(macc_world::Dims::new(2, 2, 3).unwrap()));
        let err = abstract_actions(&s, TreeMethod::Rmst).unwrap_err();
        assert!(err.contains("outside the 2x2x3 world"), "{err}");
    }

    /// Replays the actions one by one with single-robot trips and returns the final world.
    fn replay(dims: Dims, actions: &[BlockAction]) -> World {
        let mut world = World::empty(dims);
        for (i, a) in actions.iter().enumerate() {
            shortest_trip(&world, *a).unwrap_or_else(|e| panic!("action {i} ({a:?}): {e}"));
            world.apply(a).unwrap();
        }
        world
    }

    #[test]
    fn a_world_that_fits_is_kept() {
        let s = scenario(
            "0 0 0 0 0\n0 0 0 0 0\n0 0 2 0 0\n0 0 0 0 0\n0 0 0 0 0\n",
            None,
        );
        let fitted = plan_enlarging(&s, TreeMethod::Rmst, far_future()).unwrap();
        assert!(!fitted.enlarged());
        assert_eq!(fitted.shift, [0, 0]);
        assert_eq!(fitted.scenario, s);
        assert!(fitted.note().is_none());
        assert_eq!(
            fitted.actions,
            abstract_actions(&s, TreeMethod::Rmst).unwrap()
        );
    }

    #[test]
    fn ramps_outside_the_world_enlarge_it_and_the_plan_validates() {
        // Towers of height 3 in two corners of a 3x4 world: ramps on every side would leave it.
        let s = scenario("3 0 0 1\n0 0 0 0\n1 0 0 3\n", None);
        for method in TreeMethod::ALL {
            let fitted = plan_enlarging(&s, method, far_future()).unwrap();
            assert!(fitted.enlarged(), "{method}");
            let dims = fitted.scenario.dims;
            assert_eq!(dims.z(), s.dims.z(), "{method}");
            assert!(
                dims.x() > s.dims.x() && dims.y() > s.dims.y(),
                "{method}: {dims}"
            );
            // The goal moved with the shift, nothing else changed.
            assert_eq!(fitted.scenario.goal.len(), s.goal.len());
            for (moved, original) in fitted.scenario.goal.iter().zip(&s.goal) {
                assert_eq!(
                    moved.centre,
                    original.centre.offset(fitted.shift[0], fitted.shift[1], 0)
                );
            }
            assert!(fitted.note().unwrap().contains("enlarged"), "{method}");
            // Its heightmap text loads back as the enlarged scenario.
            let reloaded = scenario(&fitted.heightmap_text(), None);
            assert_eq!(reloaded.dims, dims, "{method}");
            let mut rebuilt = World::empty(dims);
            for b in &reloaded.goal {
                rebuilt.apply(&BlockAction::Add(*b)).unwrap();
            }
            assert!(rebuilt.same_structure(&fitted.scenario.goal), "{method}");
            // No block of the plan is on the enlarged world's boundary (the ground ring).
            for a in &fitted.actions {
                let c = a.block().centre;
                assert!(
                    c.x > 0 && c.y > 0 && c.x + 1 < dims.x() && c.y + 1 < dims.y(),
                    "{method}: {a:?} on the boundary of {dims}"
                );
            }
            // Cubes handled from a neighbour along x need rotation 1 (the retry pass); row by row
            // handles every cube from along y.
            assert_eq!(
                fitted
                    .actions
                    .iter()
                    .any(|a| a.block().rotation == Rotation::BOTH[1]),
                method != TreeMethod::Rbr,
                "{method}"
            );
            let world = replay(dims, &fitted.actions);
            assert!(world.same_structure(&fitted.scenario.goal), "{method}");
            // The same scenario is now solved in place (nothing left to enlarge).
            let again = plan_enlarging(&fitted.scenario, method, far_future()).unwrap();
            assert!(!again.enlarged(), "{method}");
            // The whole pipeline on the enlarged world gives a validated multi-robot plan.
            let report = crate::pipeline::solve(
                &fitted.scenario,
                &crate::pipeline::SolveOptions {
                    high_level: crate::pipeline::HighLevel::Tree(method),
                    ..Default::default()
                },
            );
            assert_eq!(report.valid, Some(true), "{method}: {:?}", report.reason);
            assert_eq!(report.status, crate::report::Status::Solved, "{method}");
        }
        // In the original world the same plan is refused with the reason.
        assert!(
            abstract_actions(&s, TreeMethod::Rmst)
                .unwrap_err()
                .contains("outside the 3x4x4 world")
        );
    }

    fn heightmap_file(name: &str) -> Scenario {
        let path = format!(
            "{}/../../scenarios/heightmaps/{name}.txt",
            env!("CARGO_MANIFEST_DIR")
        );
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        Scenario::from_heightmap(name, &text, None).unwrap()
    }

    #[test]
    fn a_30x30_height_8_heightmap_is_enlarged_and_validated() {
        // Buildings flush with two sides of the world: the RMST plan's ramps leave it there.
        let s = heightmap_file("blocks_30x30x8");
        assert_eq!(s.dims, Dims::new(30, 30, 9).unwrap());
        let fitted = plan_enlarging(&s, TreeMethod::Rmst, far_future()).unwrap();
        assert!(fitted.enlarged());
        assert_eq!(fitted.scenario.dims, Dims::new(32, 32, 9).unwrap());
        assert_eq!(fitted.shift, [2, 1]);
        // The independent validator accepts the one-robot plan of the whole pipeline.
        let report = crate::pipeline::solve(
            &fitted.scenario,
            &crate::pipeline::SolveOptions {
                high_level: crate::pipeline::HighLevel::Tree(TreeMethod::Rmst),
                robots: crate::pipeline::Robots::ONE,
                // The check is about the plan, not the time: a budget no loaded test machine
                // reaches.
                time_limit: std::time::Duration::from_secs(3600),
                ..Default::default()
            },
        );
        assert_eq!(report.valid, Some(true), "{:?}", report.reason);
        assert_eq!(report.abstract_actions, Some(fitted.actions.len()));
    }

    /// `TREE_MAP=blocks_30x30x8 TREE_ROBOTS=8 cargo test --release -p macc-driver --lib
    /// tree::tests::heightmap_end_to_end -- --ignored --nocapture`
    #[test]
    #[ignore = "measurement: a 30x30 height-8 heightmap end to end (release build, minutes)"]
    fn heightmap_end_to_end() {
        let name = std::env::var("TREE_MAP").unwrap_or_else(|_| "blocks_30x30x8".to_string());
        let s = heightmap_file(&name);
        let method: TreeMethod = std::env::var("TREE_METHOD")
            .ok()
            .and_then(|m| m.parse().ok())
            .unwrap_or(TreeMethod::Rmst);
        let t0 = std::time::Instant::now();
        let fitted = plan_enlarging(&s, method, far_future()).unwrap();
        println!(
            "{method}: {} actions, {:?}, conversion {:.2} s",
            fitted.actions.len(),
            fitted.note(),
            t0.elapsed().as_secs_f64()
        );
        let report = crate::pipeline::solve(
            &fitted.scenario,
            &crate::pipeline::SolveOptions {
                high_level: crate::pipeline::HighLevel::Tree(method),
                time_limit: std::time::Duration::from_secs(600),
                robots: std::env::var("TREE_ROBOTS")
                    .ok()
                    .and_then(|r| r.parse().ok())
                    .unwrap_or(crate::pipeline::Robots::Auto),
                ..Default::default()
            },
        );
        println!("{}", serde_json::to_string(&report.time_s).unwrap());
        println!(
            "rounds {:?} largest round {:?} critical path {:?}",
            report.rounds, report.largest_round, report.critical_path
        );
        println!(
            "status {:?} valid {:?} robots {:?} makespan {:?} soc {:?} reason {:?}",
            report.status,
            report.valid,
            report.robots_used,
            report.makespan,
            report.sum_of_costs,
            report.reason
        );
        assert_eq!(report.valid, Some(true));
    }

    #[test]
    fn non_heightmap_goal_is_refused() {
        let s = Scenario::from_ron(
            "Scenario(name: \"b\", world: (5, 5, 2), blocks: [(length: 3, rotation: 0, at: (2, 2, 0))])",
            None,
        )
        .unwrap();
        assert!(heightmap_of(&s).unwrap_err().contains("length 3"));
    }
}
