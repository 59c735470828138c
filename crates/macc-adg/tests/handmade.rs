//! Hand-made sequences on small worlds: independence, stacking, a scaffold, errors, and every
//! topological order of each graph checked exhaustively.

mod support;

use macc_adg::{ActionGraph, AdgError, AdgOptions};
use macc_world::{Block, BlockAction, BlockLength, Cell, Dims, Rotation, Rule, TripError, World};

/// The graph of `seq` in the given order, with the default options.
fn build_given(start: &World, seq: &[BlockAction]) -> Result<ActionGraph, AdgError> {
    macc_adg::build(start, seq, &AdgOptions::default())
}

fn block(l: u8, r: u8, x: i32, y: i32, z: i32) -> Block {
    Block::new(
        BlockLength::new(l as i64).unwrap(),
        Rotation::from_code(r).unwrap(),
        Cell::new(x, y, z),
    )
}

fn add(l: u8, r: u8, x: i32, y: i32, z: i32) -> BlockAction {
    BlockAction::Add(block(l, r, x, y, z))
}

fn remove(l: u8, r: u8, x: i32, y: i32, z: i32) -> BlockAction {
    BlockAction::Remove(block(l, r, x, y, z))
}

fn edges(g: &ActionGraph) -> Vec<(usize, usize)> {
    let mut e: Vec<(usize, usize)> = (0..g.len())
        .flat_map(|j| g.predecessors(j).into_iter().map(move |i| (i, j)))
        .collect();
    e.sort_unstable();
    e
}

/// Every topological order of a small graph.
fn all_topological_orders(g: &ActionGraph) -> Vec<Vec<usize>> {
    fn rec(
        g: &ActionGraph,
        indegree: &mut Vec<usize>,
        done: &mut Vec<bool>,
        order: &mut Vec<usize>,
        out: &mut Vec<Vec<usize>>,
    ) {
        if order.len() == g.len() {
            out.push(order.clone());
            return;
        }
        for a in 0..g.len() {
            if !done[a] && indegree[a] == 0 {
                done[a] = true;
                order.push(a);
                for s in g.successors(a) {
                    indegree[s] -= 1;
                }
                rec(g, indegree, done, order, out);
                for s in g.successors(a) {
                    indegree[s] += 1;
                }
                order.pop();
                done[a] = false;
            }
        }
    }
    let mut indegree: Vec<usize> = (0..g.len()).map(|i| g.predecessors(i).len()).collect();
    let mut out = Vec::new();
    rec(
        g,
        &mut indegree,
        &mut vec![false; g.len()],
        &mut Vec::new(),
        &mut out,
    );
    out
}

/// Checks every topological order; returns how many there are.
fn check_every_order(g: &ActionGraph) -> usize {
    let orders = all_topological_orders(g);
    for order in &orders {
        assert!(g.is_topological_order(order));
        let end = support::replay(g, order).unwrap_or_else(|e| panic!("order {order:?}: {e}"));
        assert_eq!(&end, g.final_world(), "order {order:?}");
    }
    orders.len()
}

#[test]
fn empty_sequence() {
    let g = build_given(&World::empty(Dims::new(4, 4, 2).unwrap()), &[]).unwrap();
    assert!(g.is_empty());
    assert_eq!(g.round_count(), 0);
    assert!(g.rounds().is_empty());
    let s = g.summary();
    assert_eq!(
        (
            s.actions,
            s.edges,
            s.rounds,
            s.largest_round,
            s.critical_path
        ),
        (0, 0, 0, 0, 0)
    );
    assert_eq!(s.critical_path_steps, 0);
    assert!(g.critical_path().is_empty());
    assert_eq!(
        g.to_dot(),
        "digraph adg {\n  rankdir=TB;\n  node [shape=box];\n}\n"
    );
}

#[test]
fn far_apart_blocks_are_independent() {
    let dims = Dims::new(10, 10, 2).unwrap();
    let seq = [add(1, 0, 1, 1, 0), add(3, 0, 7, 8, 0), add(1, 1, 1, 8, 0)];
    let g = build_given(&World::empty(dims), &seq).unwrap();
    assert_eq!(g.edge_count(), 0);
    assert_eq!(g.rounds(), vec![vec![0, 1, 2]]);
    assert_eq!(g.largest_round(), 3);
    assert_eq!(g.critical_path_actions(), 1);
    let longest = g.trips().iter().map(|t| t.cost()).max().unwrap();
    assert_eq!(g.critical_path_steps(), longest);
    assert_eq!(check_every_order(&g), 6);
}

#[test]
fn a_block_on_another_depends_on_it_and_the_reverse_order_fails() {
    // B stands on A; the robot places B standing on the step S.
    let dims = Dims::new(7, 7, 3).unwrap();
    let seq = [add(1, 0, 3, 2, 0), add(1, 0, 3, 1, 0), add(1, 0, 3, 2, 1)];
    let g = build_given(&World::empty(dims), &seq).unwrap();
    assert_eq!(g.trips()[2].access.cell, Cell::new(3, 1, 1));
    // A's trip is placed from (3, 1, 0), where S goes: S after A; B after S (standing) and
    // after A (support), the latter implied.
    assert_eq!(edges(&g), vec![(0, 1), (1, 2)]);
    assert_eq!(g.conflict_predecessors(2), &[0, 1]);
    assert_eq!(g.rounds(), vec![vec![0], vec![1], vec![2]]);
    // The replay checker rejects the orders the edges forbid.
    let err = support::replay(&g, &[0, 2, 1]).unwrap_err();
    assert!(err.contains("action 2 not executable"), "{err}");
    // With S first, A is still executable from its other side, but not by its own trip.
    let err = support::replay(&g, &[1, 0, 2]).unwrap_err();
    assert!(err.contains("action 0's original trip breaks"), "{err}");
    assert_eq!(check_every_order(&g), 1);
}

#[test]
fn a_robot_path_through_a_cell_orders_the_block_that_fills_it() {
    // A 1-wide corridor at x = 2 between walls at x = 1 and x = 3 is the only way to the
    // block at (2, 3, 0); a later block placed in the corridor must come after it.
    let dims = Dims::new(5, 5, 1).unwrap();
    let mut seq: Vec<BlockAction> = (0..4)
        .flat_map(|y| [add(1, 0, 1, y, 0), add(1, 0, 3, y, 0)])
        .collect();
    seq.push(add(5, 0, 2, 4, 0)); // 8: closes the far side
    seq.push(add(1, 0, 2, 3, 0)); // 9: placed from (2, 2, 0), through (2, 1, 0)
    seq.push(add(1, 0, 2, 1, 0)); // 10: fills the corridor
    let g = build_given(&World::empty(dims), &seq).unwrap();
    assert_eq!(g.trips()[9].access.cell, Cell::new(2, 2, 0));
    assert!(g.dependency_cells(9).contains(&Cell::new(2, 1, 0)));
    assert_eq!(g.changed_cells(10), vec![Cell::new(2, 1, 0)]);
    assert!(g.conflict_predecessors(10).contains(&9));
    let late = support::replay(&g, &[0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 9]).unwrap_err();
    assert!(late.contains("action 9 not executable"), "{late}");
    check_every_order(&g);
}

#[test]
fn scaffold_bridge() {
    // Two pillars carry a length-3 block at z = 1; the robot must stand on a scaffold at
    // (2, 1, 0) to place it, and takes the scaffold away afterwards.
    let dims = Dims::new(5, 5, 3).unwrap();
    let seq = [
        add(1, 0, 1, 2, 0),    // 0 pillar
        add(1, 0, 3, 2, 0),    // 1 pillar
        add(1, 0, 2, 1, 0),    // 2 scaffold
        add(3, 0, 2, 2, 1),    // 3 the goal block, placed from (2, 1, 1)
        remove(1, 0, 2, 1, 0), // 4 scaffold out
    ];
    let g = build_given(&World::empty(dims), &seq).unwrap();
    assert_eq!(g.trips()[3].access.cell, Cell::new(2, 1, 1));
    let e = edges(&g);
    for needed in [(0, 3), (1, 3), (2, 3), (3, 4)] {
        assert!(e.contains(&needed), "edge {needed:?} missing from {e:?}");
    }
    // 2 → 4 is implied by 2 → 3 → 4 and removed by the reduction, but it is a conflict.
    assert!(!e.contains(&(2, 4)));
    assert!(g.conflict_predecessors(4).contains(&2));
    // Removing the scaffold before the bridge is placed strands the bridge's trip.
    let err = support::replay(&g, &[0, 1, 2, 4, 3]).unwrap_err();
    assert!(err.contains("action 3"), "{err}");
    let goal = [
        block(1, 0, 1, 2, 0),
        block(1, 0, 3, 2, 0),
        block(3, 0, 2, 2, 1),
    ];
    assert!(g.final_world().same_structure(&goal));
    assert!(check_every_order(&g) >= 1);
}

#[test]
fn a_start_world_is_respected() {
    let dims = Dims::new(6, 6, 3).unwrap();
    let start = World::with_blocks(dims, [block(1, 0, 2, 2, 0)]).unwrap();
    let seq = [
        remove(1, 0, 2, 2, 0),
        add(1, 1, 4, 1, 0),
        add(3, 0, 2, 2, 0),
    ];
    let g = build_given(&start, &seq).unwrap();
    assert_eq!(g.start_world(), &start);
    assert_eq!(edges(&g), vec![(0, 2)]);
    assert_eq!(g.final_world().blocks().count(), 2);
    check_every_order(&g);
}

#[test]
fn the_first_non_executable_action_is_named() {
    let dims = Dims::new(5, 5, 3).unwrap();
    let missing = remove(1, 0, 2, 2, 0);
    match build_given(&World::empty(dims), &[add(1, 0, 1, 1, 0), missing]) {
        Err(AdgError::NotExecutable {
            index: 1,
            action,
            reason: TripError::Rule { rule, .. },
        }) => {
            assert_eq!(action, missing);
            assert_eq!(rule, Rule::NoSuchBlock);
        }
        other => panic!("{other:?}"),
    }
    let floating = add(1, 0, 2, 2, 1);
    let err = build_given(
        &World::empty(dims),
        &[add(1, 0, 1, 1, 0), floating, missing],
    )
    .unwrap_err();
    assert_eq!(
        err,
        AdgError::NotExecutable {
            index: 1,
            action: floating,
            reason: TripError::Rule {
                action: floating,
                rule: Rule::Unsupported
            }
        }
    );
    assert!(err.to_string().contains("action 1"), "{err}");
    // Walled in: an interior cell whose access locations cannot be reached.
    let walls: Vec<BlockAction> = [
        (1, 1),
        (1, 2),
        (1, 3),
        (2, 1),
        (2, 3),
        (3, 1),
        (3, 2),
        (3, 3),
    ]
    .iter()
    .map(|&(x, y)| add(1, 0, x, y, 0))
    .chain([add(1, 0, 2, 2, 0)])
    .collect();
    match build_given(&World::empty(Dims::new(5, 5, 1).unwrap()), &walls) {
        Err(AdgError::NotExecutable {
            index: 8,
            reason: TripError::Unreachable { .. },
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn dot_and_summary() {
    let dims = Dims::new(5, 5, 3).unwrap();
    let seq = [
        add(1, 0, 1, 2, 0),
        add(1, 0, 3, 2, 0),
        add(1, 0, 2, 1, 0),
        add(3, 0, 2, 2, 1),
        remove(1, 0, 2, 1, 0),
    ];
    let g = build_given(&World::empty(dims), &seq).unwrap();
    let dot = g.to_dot();
    assert!(dot.starts_with("digraph adg {"));
    assert!(dot.contains("a3 [label=\"3: ADD L3 r0 (2, 2, 1)\\ntrip "));
    assert!(dot.contains("a4 [label=\"4: REMOVE L1 r0 (2, 1, 0)"));
    assert_eq!(dot.matches("rank=same").count(), g.round_count());
    assert_eq!(dot.matches(" -> ").count(), g.edge_count());
    for (i, j) in edges(&g) {
        assert!(dot.contains(&format!("a{i} -> a{j};")));
    }
    let json = serde_json::to_value(g.summary()).unwrap();
    assert_eq!(json["rounds"], g.round_count());
    assert_eq!(json["largest_round"], g.largest_round());
    assert_eq!(json["critical_path"], g.critical_path_actions());
    assert_eq!(json["critical_path_steps"], g.critical_path_steps());
    let path = g.critical_path();
    let steps: u64 = path.iter().map(|&i| g.trips()[i].cost()).sum();
    assert_eq!(steps, g.critical_path_steps());
    assert!(
        path.windows(2)
            .all(|w| g.predecessors(w[1]).contains(&w[0]))
    );
}

#[test]
fn a_trip_keeps_off_the_cell_of_a_later_block_when_it_can() {
    // The cube at (2, 2, 0) can be placed from either side along its axis, at the same cost.
    // A later cube fills one of the two sides: the first trip takes the other one, so the two
    // actions do not depend on each other and form one round.
    let dims = Dims::new(5, 5, 2).unwrap();
    let first = add(1, 0, 2, 2, 0);
    let access = macc_world::shortest_trip(&World::empty(dims), first)
        .unwrap()
        .access
        .cell;
    let seq = [first, add(1, 0, access.x, access.y, 0)];
    let g = build_given(&World::empty(dims), &seq).unwrap();
    assert_ne!(g.trips()[0].access.cell, access);
    assert!(!g.dependency_cells(0).contains(&access));
    assert_eq!(edges(&g), vec![]);
    assert_eq!(g.rounds().len(), 1);
    assert_eq!(check_every_order(&g), 2);
}

#[test]
fn a_trip_that_would_wait_for_a_removed_scaffold_goes_around_it() {
    // A scaffold cube is put at the shortest access location of a later cube and taken away
    // again. The later cube's shortest trip stands where the scaffold was, which would put it
    // after the removal (round 2); from the other side it needs no earlier action (round 0).
    let dims = Dims::new(5, 5, 2).unwrap();
    let target = add(1, 0, 2, 2, 0);
    let access = macc_world::shortest_trip(&World::empty(dims), target)
        .unwrap()
        .access
        .cell;
    let seq = [
        add(1, 0, access.x, access.y, 0),
        remove(1, 0, access.x, access.y, 0),
        target,
    ];
    let g = build_given(&World::empty(dims), &seq).unwrap();
    assert_ne!(g.trips()[2].access.cell, access);
    assert!(g.predecessors(2).is_empty(), "{:?}", edges(&g));
    assert_eq!(g.round_of(2), 0);
    check_every_order(&g);
}
