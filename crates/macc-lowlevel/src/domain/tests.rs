//! Unit tests of the construction domain: the distance fields and the world conflicts.

use super::conflicts::Kind;
use super::fields::{field_of, relaxed_bfs, relaxed_bfs_from};
use super::*;
use macc_world::{BlockLength, World};

/// The motion graph's fields are the searches' fields: from the boundary, from poses at
/// one distance, and from poses each at its own (by definition the least over the sources
/// of its distance plus the distance from it), in random relaxed worlds.
#[test]
fn motion_graph_fields_are_the_search_fields() {
    let dims = Dims::new(6, 5, 3).expect("dims");
    let mut next = crate::test_rng(0x9e37_79b9_7f4a_7c15);
    let boundary: Vec<Pose> = dims
        .boundary_cells()
        .flat_map(|c| Rotation::BOTH.map(|r| Pose::new(c, r)))
        .collect();
    for _ in 0..20 {
        let mut sure = Occupancy::empty(dims);
        let mut poss = Occupancy::empty(dims);
        for i in 0..dims.cell_count() {
            let c = dims.cell(i);
            match next(6) {
                0 => {
                    sure.set(c, true);
                    poss.set(c, true);
                }
                1 => {
                    poss.set(c, true);
                }
                _ => {}
            }
        }
        let view = View { sure, poss };
        for carry in [None, Some(BlockLength::ONE), Some(BlockLength::THREE)] {
            let graph_field = |from| field_of(dims, &view, carry, from, FieldUse::Shared);
            assert_eq!(
                graph_field(FieldFrom::Boundary(&boundary)),
                relaxed_bfs(dims, &view, carry, &boundary)
            );
            let sources: Vec<usize> = (0..3)
                .map(|_| next(2 * dims.cell_count() as u64) as usize)
                .collect();
            assert_eq!(
                graph_field(FieldFrom::Poses(&sources, 2)),
                relaxed_bfs_from(dims, &view, carry, &sources, 2)
            );
            let weighted: Vec<(usize, u32)> =
                sources.iter().map(|&i| (i, next(9) as u32)).collect();
            let expected: Vec<u32> = {
                let single: Vec<Vec<u32>> = weighted
                    .iter()
                    .map(|&(i, _)| relaxed_bfs_from(dims, &view, carry, &[i], 0))
                    .collect();
                (0..2 * dims.cell_count())
                    .map(|p| {
                        weighted
                            .iter()
                            .zip(&single)
                            .filter(|(_, d)| d[p] != INF)
                            .map(|(&(_, d0), d)| d0 + d[p])
                            .min()
                            .unwrap_or(INF)
                    })
                    .collect()
            };
            assert_eq!(graph_field(FieldFrom::Weighted(&weighted)), expected);
        }
    }
}

fn b1(x: i32, y: i32) -> Block {
    Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, 0))
}

fn dims() -> Dims {
    Dims::new(7, 7, 1).expect("dims")
}

fn at(x: i32, y: i32, done: bool) -> St {
    St::at(
        dims(),
        Pose::new(Cell::new(x, y, 0), Rotation::AlongX),
        done,
    )
}

fn spec(action: BlockAction) -> TaskSpec {
    TaskSpec {
        action,
        start: 0,
        earliest: 0,
        trip_len: 3,
    }
}

fn path(start_time: Time, states: Vec<St>) -> Path<St> {
    Path {
        start_time,
        cost: 0,
        states,
    }
}

/// Agent 0 places a block at (3, 1) in step 1; agent 1 walks over that cell at time 5.
#[test]
fn robot_world_conflict_too_early() {
    let committed = Committed::new(&World::empty(dims()));
    let tasks = [
        spec(BlockAction::Add(b1(3, 1))),
        spec(BlockAction::Add(b1(3, 3))),
    ];
    let domain = RoundDomain::new(&committed, &tasks);
    let d = St::depot(false);
    let p0 = path(0, vec![d, at(3, 0, false), at(3, 0, true), St::depot(true)]);
    let p1 = path(
        0,
        vec![
            d,
            d,
            d,
            d,
            at(3, 0, false),
            at(3, 1, false),
            at(3, 2, false),
        ],
    );
    let mut out = Vec::new();
    domain.conflicts(&[&p0, &p1], &mut out);
    let Some(Conflict::World {
        kind,
        victim,
        culprit,
        time,
        early,
        ..
    }) = out.first().cloned()
    else {
        panic!("expected a world conflict first, got {out:?}");
    };
    assert_eq!(
        (kind, victim, culprit, time, early),
        (Kind::RobotWorld, 1, 0, 5, true)
    );
    let branches = domain.branches(&out[0]);
    assert_eq!(
        branches,
        vec![
            vec![(
                1,
                Constraint::Occupy {
                    cell: Cell::new(3, 1, 0),
                    lo: 5,
                    hi: Time::MAX
                }
            )],
            vec![(0, Constraint::Action { lo: 0, hi: 4 })],
        ]
    );
    // Each branch forbids the current joint plan.
    let allowed = |a: usize, p: &Path<St>, c: &Constraint| {
        p.states.windows(2).enumerate().all(|(k, w)| {
            domain.transition_allowed(
                a,
                &w[0],
                &w[1],
                p.start_time + k as Time,
                std::slice::from_ref(c),
            )
        })
    };
    assert!(!allowed(1, &p1, &branches[0][0].1));
    assert!(!allowed(0, &p0, &branches[1][0].1));
}

/// Agent 0 removes a block at (3, 1) in step 4; agent 1 relies on the removal at time 2.
#[test]
fn robot_world_conflict_too_late() {
    let start = World::with_blocks(dims(), [b1(3, 1)]).expect("world");
    let committed = Committed::new(&start);
    let tasks = [
        spec(BlockAction::Remove(b1(3, 1))),
        spec(BlockAction::Add(b1(3, 3))),
    ];
    let domain = RoundDomain::new(&committed, &tasks);
    let d = St::depot(false);
    let p0 = path(
        0,
        vec![d, d, d, d, at(3, 0, false), at(3, 0, true), St::depot(true)],
    );
    let p1 = path(
        0,
        vec![d, at(3, 0, false), at(3, 1, false), at(3, 2, false)],
    );
    // The maybe-view lets agent 1 plan through the pending removal.
    let mut succ = Vec::new();
    domain.successors(1, &at(3, 0, false), 1, &mut succ);
    assert!(succ.iter().any(|(s, _)| *s == at(3, 1, false)));
    let mut out = Vec::new();
    domain.conflicts(&[&p0, &p1], &mut out);
    let Some(Conflict::World {
        kind,
        victim,
        culprit,
        time,
        early,
        first,
        ..
    }) = out.first().cloned()
    else {
        panic!("expected a world conflict first, got {out:?}");
    };
    assert_eq!(
        (kind, victim, culprit, time, early, first),
        (Kind::RobotWorld, 1, 0, 2, false, 1)
    );
    let branches = domain.branches(&out[0]);
    assert_eq!(
        branches[1],
        vec![(
            0,
            Constraint::Action {
                lo: 1,
                hi: Time::MAX
            }
        )]
    );
    assert_eq!(
        branches[0],
        vec![(
            1,
            Constraint::Occupy {
                cell: Cell::new(3, 1, 0),
                lo: 0,
                hi: 2
            }
        )]
    );
}

/// A block action may not fill a cell that a committed robot still passes later.
#[test]
fn block_action_respects_later_committed_use() {
    let mut committed = Committed::new(&World::empty(dims()));
    // A committed robot waits 4 steps, enters at (3, 0), is at (3, 1) at time 6 and leaves it
    // in step 6, so (3, 1) may be filled from step 7 on.
    let pose = |y| Pose::new(Cell::new(3, y, 0), Rotation::AlongX);
    let mut actions = vec![Action::Wait; 4];
    actions.push(Action::Enter {
        at: pose(0).cell,
        rotation: Rotation::AlongX,
        carry: None,
    });
    actions.push(Action::Move { to: pose(1).cell });
    actions.push(Action::Move { to: pose(0).cell });
    actions.push(Action::Exit);
    committed.commit(0, &actions);
    let tasks = [spec(BlockAction::Add(Block::new(
        BlockLength::ONE,
        Rotation::AlongY,
        Cell::new(3, 1, 0),
    )))];
    let domain = RoundDomain::new(&committed, &tasks);
    let from = St::at(
        dims(),
        Pose::new(Cell::new(2, 1, 0), Rotation::AlongY),
        false,
    );
    let done = St::at(
        dims(),
        Pose::new(Cell::new(2, 1, 0), Rotation::AlongY),
        true,
    );
    for (t, expect) in [(2, false), (6, false), (7, true), (9, true)] {
        let mut succ = Vec::new();
        domain.successors(0, &from, t, &mut succ);
        assert_eq!(
            succ.iter().any(|(s, _)| *s == done),
            expect,
            "block action in step {t}"
        );
    }
    // The committed robot's swept cells are reserved: no entering (3, 0) in step 4.
    let mut succ = Vec::new();
    domain.successors(0, &St::depot(false), 4, &mut succ);
    let entry = St::at(
        dims(),
        Pose::new(Cell::new(3, 0, 0), Rotation::AlongY),
        false,
    );
    assert!(!succ.iter().any(|(s, _)| *s == entry));
    succ.clear();
    domain.successors(0, &St::depot(false), 8, &mut succ);
    assert!(succ.iter().any(|(s, _)| *s == entry));
}
