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

use macc_tree::{Heightmap, OpKind, SearchOptions, TreeMethod};
use macc_world::{
    Block, BlockAction, BlockLength, BlockSet, Cell, Occupancy, Rotation, Scenario, shortest_trip,
};
use std::collections::HashMap;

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

/// Plans the scenario with the tree planner and returns the abstract actions, each executable in
/// sequence by one robot under RULES.md, or a one-line reason.
pub fn abstract_actions(
    scenario: &Scenario,
    method: TreeMethod,
) -> Result<Vec<BlockAction>, String> {
    let dims = scenario.dims;
    let goal = heightmap_of(scenario)?;
    let plan = macc_tree::plan(&goal, method, &SearchOptions::default())
        .map_err(|e| format!("the tree planner failed: {e}"))?;
    let ws = plan.workspace;
    // Every cell first, so the reason names the workspace rather than one odd cell.
    if let Some(op) = plan.operations.iter().find(|op| {
        !dims.contains(Cell::new(
            op.x,
            op.y,
            i32::try_from(op.z).unwrap_or(i32::MAX),
        ))
    }) {
        return Err(format!(
            "the tree plan uses cells outside the {dims} world (its workspace spans rows {}..{} and \
             columns {}..{}, first offending operation: {op}); pad the heightmap with zero rows and \
             columns or give a larger --world",
            ws.origin_x,
            ws.origin_x + ws.rows as i64,
            ws.origin_y,
            ws.origin_y + ws.cols as i64,
        ));
    }
    let cell = |i: usize| {
        let op = plan.operations[i];
        Cell::new(op.x, op.y, op.z as i32)
    };

    // Which rotations can do each operation, given the occupancy before it.
    let mut occ = Occupancy::empty(dims);
    let mut feasible: Vec<[bool; 2]> = Vec::with_capacity(plan.operations.len());
    // The ADD that put the cube now at a cell there, and the REMOVE matching each ADD.
    let mut added_by: HashMap<Cell, usize> = HashMap::new();
    let mut removal_of: HashMap<usize, usize> = HashMap::new();
    for (i, op) in plan.operations.iter().enumerate() {
        let c = cell(i);
        let world = Cubes(occ.clone());
        let ok = Rotation::BOTH.map(|r| {
            let b = Block::new(BlockLength::ONE, r, c);
            let action = match op.kind {
                OpKind::Add => BlockAction::Add(b),
                OpKind::Remove => BlockAction::Remove(b),
            };
            shortest_trip(&world, action).is_ok()
        });
        feasible.push(ok);
        match op.kind {
            OpKind::Add => {
                if occ.is_filled(c) {
                    return Err(format!(
                        "tree plan operation {i} ({op}) adds to a filled cell"
                    ));
                }
                occ.set(c, true);
                added_by.insert(c, i);
            }
            OpKind::Remove => {
                let Some(add) = added_by.remove(&c) else {
                    return Err(format!(
                        "tree plan operation {i} ({op}) removes from an empty cell"
                    ));
                };
                occ.set(c, false);
                removal_of.insert(add, i);
            }
        }
    }

    let mut rotation_of_add: HashMap<usize, Rotation> = HashMap::new();
    let mut actions = Vec::with_capacity(plan.operations.len());
    let mut current: HashMap<Cell, Rotation> = HashMap::new();
    for (i, op) in plan.operations.iter().enumerate() {
        let c = cell(i);
        match op.kind {
            OpKind::Add => {
                let removal = removal_of.get(&i).copied();
                let choice =
                    (0..2).find(|&r| feasible[i][r] && removal.is_none_or(|j| feasible[j][r]));
                let Some(r) = choice else {
                    let what = match removal {
                        Some(j) => {
                            format!("operations {i} ({op}) and {j} ({})", plan.operations[j])
                        }
                        None => format!("operation {i} ({op})"),
                    };
                    return Err(format!(
                        "no cube rotation lets one robot do tree plan {what} under RULES.md \
                         (access from the sides along the driving axis only)"
                    ));
                };
                let r = Rotation::BOTH[r];
                rotation_of_add.insert(i, r);
                current.insert(c, r);
                actions.push(BlockAction::Add(Block::new(BlockLength::ONE, r, c)));
            }
            OpKind::Remove => {
                let r = current.remove(&c).expect("checked in the first pass");
                actions.push(BlockAction::Remove(Block::new(BlockLength::ONE, r, c)));
            }
        }
    }
    Ok(actions)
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
