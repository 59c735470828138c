//! Plan-space shortening of a found sequence: scaffold ADD/REMOVE pairs that the rest of the
//! sequence does not need are dropped, as long as every remaining action stays executable.
//!
//! A weighted or greedy pass often builds a cube that a later ordering of the same actions makes
//! unnecessary; dropping its pair shortens the sequence by two without any search.

use macc_world::{
    Block, BlockAction, Carry, Dims, Occupancy, Pose, is_clear_above, is_legal, motions,
    placeability,
};
use std::time::Instant;

/// Scratch space of the reachability queries.
#[derive(Debug, Default)]
pub(crate) struct Replay {
    scratch: crate::reach::ReachScratch,
}

impl Replay {
    /// Whether a robot carrying `carry` can get from `pose` back to the depot in `occ` (and so,
    /// motions being reversible, from the depot to `pose`).
    fn reachable(&mut self, occ: &Occupancy, pose: Pose, carry: Carry) -> bool {
        let dims = occ.dims();
        if !is_legal(occ, pose, carry) {
            return false;
        }
        let s = &mut self.scratch;
        s.begin(2 * dims.cell_count());
        let start = pose.index(dims).expect("legal poses lie in the world");
        s.mark(start);
        s.queue.push(start as u32);
        let mut head = 0;
        while head < s.queue.len() {
            let p = Pose::from_index(dims, s.queue[head] as usize);
            head += 1;
            if dims.is_boundary(p.cell) {
                return true;
            }
            for (_, q) in motions(occ, p, carry) {
                let qi = q.index(dims).expect("legal poses lie in the world");
                if s.mark(qi) {
                    s.queue.push(qi as u32);
                }
            }
        }
        false
    }

    /// Whether `action` is executable in `occ` (paper Def. 14 under RULES.md); applies it if so.
    fn apply(&mut self, occ: &mut Occupancy, action: &BlockAction) -> bool {
        let (block, adding) = match action {
            BlockAction::Add(b) => (*b, true),
            BlockAction::Remove(b) => (*b, false),
        };
        let allowed = if adding {
            placeability(occ, &block).is_ok()
        } else {
            block.cells().all(|c| occ.is_filled(c)) && is_clear_above(occ, &block)
        };
        if !allowed {
            return false;
        }
        let mut after = occ.clone();
        after.set_block(&block, adding);
        let (before_carry, after_carry) = if adding {
            (Some(block.length), None)
        } else {
            (None, Some(block.length))
        };
        let ok = block.access_locations().iter().any(|&a| {
            self.reachable(occ, a, before_carry) && self.reachable(&after, a, after_carry)
        });
        if ok {
            *occ = after;
        }
        ok
    }

    /// Whether the whole sequence is executable from the empty world.
    fn sequence_ok(&mut self, dims: Dims, actions: &[BlockAction]) -> bool {
        let mut occ = Occupancy::empty(dims);
        actions.iter().all(|a| self.apply(&mut occ, a))
    }

    /// The index of the first action of the sequence that is not executable from the empty
    /// world, if any.
    fn first_failure(&mut self, dims: Dims, actions: &[BlockAction]) -> Option<usize> {
        let mut occ = Occupancy::empty(dims);
        actions.iter().position(|a| !self.apply(&mut occ, a))
    }

    /// The index of the first action of `actions[from..]` that is not executable from `occ`.
    fn suffix_failure(
        &mut self,
        occ: &Occupancy,
        actions: &[BlockAction],
        from: usize,
    ) -> Option<usize> {
        let mut occ = occ.clone();
        (from..actions.len()).find(|&k| !self.apply(&mut occ, &actions[k]))
    }

    /// Whether `actions[from..]` is executable from `occ`.
    fn suffix_ok(&mut self, occ: &Occupancy, actions: &[BlockAction], from: usize) -> bool {
        let mut occ = occ.clone();
        actions[from..].iter().all(|a| self.apply(&mut occ, a))
    }
}

/// The world before each action of a sequence (and after the last).
fn prefix_worlds(dims: Dims, actions: &[BlockAction]) -> Vec<Occupancy> {
    let mut occ = Occupancy::empty(dims);
    let mut out = vec![occ.clone()];
    for a in actions {
        match a {
            BlockAction::Add(b) => occ.set_block(b, true),
            BlockAction::Remove(b) => occ.set_block(b, false),
        }
        out.push(occ.clone());
    }
    out
}

/// [`drop_unneeded_scaffolds`], then, while `max_checks` sequence checks last and `deadline` has
/// not passed, a deeper move:
/// drop a scaffold pair and move one goal ADD to another position (a cube that only served
/// because a block came too early or too late). Every success starts over.
pub(crate) fn shorten(
    dims: Dims,
    goal: &[Block],
    actions: Vec<BlockAction>,
    max_checks: usize,
    deadline: Option<std::time::Instant>,
) -> Vec<BlockAction> {
    let raw = actions;
    let actions = drop_unneeded_scaffolds(dims, goal, raw.clone());
    // The moves are greedy, so their order decides which local optimum they reach: when one
    // round of the general move is affordable, also run it alone, and from the sequence with
    // only its unneeded pairs dropped (no re-ADD merges), and keep the shortest result.
    let pairs = scaffold_pairs(goal, &actions).len();
    let round = pairs * goal.len() * actions.len();
    let targeted = shorten_moves(
        dims,
        goal,
        actions.clone(),
        max_checks,
        deadline,
        Moves::Targeted,
    );
    if round > max_checks {
        return targeted;
    }
    let general = shorten_moves(dims, goal, actions, max_checks, deadline, Moves::General);
    let plain = drop_pairs(dims, goal, raw, false);
    let plain = shorten_moves(dims, goal, plain, max_checks, deadline, Moves::Plain);
    let plain = drop_unneeded_scaffolds(dims, goal, plain);
    [targeted, general, plain]
        .into_iter()
        .min_by_key(Vec::len)
        .expect("three candidates")
}

/// Which moves [`shorten_moves`] makes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Moves {
    /// The targeted move, then the general one.
    Targeted,
    /// The general move only.
    General,
    /// The general move only, dropping pairs without merging re-ADDs.
    Plain,
}

/// The moves of [`shorten`]: the targeted one first when `targeted`, then the general one.
fn shorten_moves(
    dims: Dims,
    goal: &[Block],
    actions: Vec<BlockAction>,
    max_checks: usize,
    deadline: Option<std::time::Instant>,
    moves: Moves,
) -> Vec<BlockAction> {
    let mut actions = actions;
    let readd = moves != Moves::Plain;
    let mut replay = Replay::default();
    let mut checks = 0usize;
    let out_of_budget = |checks: usize| {
        checks >= max_checks
            || (checks.is_multiple_of(64)
                && deadline.is_some_and(|d| std::time::Instant::now() > d))
    };
    // First the targeted move: drop a pair, and move the first goal ADD that fails without it
    // later (to where the rest of the sequence has built another way up), then drop whatever
    // pairs that frees.
    'targeted: loop {
        if moves != Moves::Targeted {
            break;
        }
        let pairs = scaffold_pairs(goal, &actions);
        for &(i, j) in pairs.iter().rev() {
            let rest: Vec<BlockAction> = (actions.iter().enumerate())
                .filter(|&(k, _)| k != i && k != j)
                .map(|(_, a)| *a)
                .collect();
            let worlds = prefix_worlds(dims, &rest);
            let Some(f) = replay.first_failure(dims, &rest) else {
                // Not needed at all (drop_unneeded_scaffolds missed nothing, but be safe).
                actions = drop_unneeded_scaffolds(dims, goal, rest);
                continue 'targeted;
            };
            if !matches!(rest[f], BlockAction::Add(b) if goal.iter().any(|g| g.same_goal_block(&b)))
            {
                continue;
            }
            for p in f + 1..rest.len() {
                if out_of_budget(checks) {
                    return actions;
                }
                checks += 1;
                let candidate = moved(&rest, f, p);
                if replay.suffix_ok(&worlds[f], &candidate, f) {
                    let shorter = drop_unneeded_scaffolds(dims, goal, candidate);
                    if shorter.len() < actions.len() {
                        actions = shorter;
                        continue 'targeted;
                    }
                }
            }
            // Two goal ADDs that must move together: the failing one right after a later
            // scaffold ADD, and the goal ADD that then fails, right after a scaffold ADD after it.
            let is_goal_add = |a: &BlockAction| matches!(a, BlockAction::Add(b) if goal.iter().any(|g| g.same_goal_block(b)));
            let after_scaffold = |seq: &[BlockAction], k: usize| {
                k > 0 && matches!(seq[k - 1], BlockAction::Add(_)) && !is_goal_add(&seq[k - 1])
            };
            for p in f + 1..rest.len() {
                let first = moved(&rest, f, p);
                if !after_scaffold(&first, p) {
                    continue;
                }
                if out_of_budget(checks) {
                    return actions;
                }
                checks += 1;
                let Some(f2) = replay.suffix_failure(&worlds[f], &first, f) else {
                    continue;
                };
                if f2 == p || !is_goal_add(&first[f2]) {
                    continue;
                }
                let worlds2 = prefix_worlds(dims, &first);
                for p2 in f2 + 1..first.len() {
                    let candidate = moved(&first, f2, p2);
                    if !after_scaffold(&candidate, p2) {
                        continue;
                    }
                    if out_of_budget(checks) {
                        return actions;
                    }
                    checks += 1;
                    if replay.suffix_ok(&worlds2[f2], &candidate, f2) {
                        let shorter = drop_unneeded_scaffolds(dims, goal, candidate);
                        if shorter.len() < actions.len() {
                            actions = shorter;
                            continue 'targeted;
                        }
                    }
                }
            }
        }
        break;
    }
    'again: loop {
        let pairs = scaffold_pairs(goal, &actions);
        let worlds = prefix_worlds(dims, &actions);
        for &(i, j) in pairs.iter().rev() {
            let rest: Vec<BlockAction> = (actions.iter().enumerate())
                .filter(|&(k, _)| k != i && k != j)
                .map(|(_, a)| *a)
                .collect();
            let goal_positions: Vec<usize> = (0..rest.len())
                .filter(|&k| matches!(rest[k], BlockAction::Add(b) if goal.iter().any(|g| g.same_goal_block(&b))))
                .collect();
            for &g in &goal_positions {
                for p in 0..rest.len() {
                    if p == g {
                        continue;
                    }
                    if checks >= max_checks
                        || (checks.is_multiple_of(64)
                            && deadline.is_some_and(|d| std::time::Instant::now() > d))
                    {
                        return actions;
                    }
                    checks += 1;
                    let candidate = moved(&rest, g, p);
                    // Everything before the first changed index is as in `actions`.
                    let first = i.min(g).min(p);
                    if replay.suffix_ok(&worlds[first], &candidate, first) {
                        actions = drop_pairs(dims, goal, candidate, readd);
                        continue 'again;
                    }
                }
            }
        }
        return actions;
    }
}

/// The sequence with every scaffold ADD/REMOVE pair dropped that the others can do without,
/// trying the latest pairs first and starting over after each success. The result is executable
/// whenever the input is, and never longer.
pub(crate) fn drop_unneeded_scaffolds(
    dims: Dims,
    goal: &[Block],
    actions: Vec<BlockAction>,
) -> Vec<BlockAction> {
    drop_pairs(dims, goal, actions, true)
}

/// [`drop_unneeded_scaffolds`] until `deadline`: past it, the sequence as far as it got (each
/// pair dropped so far was checked, so it is executable whenever the input is). Over a large
/// world each check replays the whole sequence, and a sequence planned block by block has many
/// pairs.
pub(crate) fn drop_unneeded_scaffolds_until(
    dims: Dims,
    goal: &[Block],
    actions: Vec<BlockAction>,
    deadline: Instant,
) -> Vec<BlockAction> {
    drop_pairs_until(dims, goal, actions, true, Some(deadline))
}

/// [`drop_unneeded_scaffolds`], merging re-ADDs only when `readd`.
fn drop_pairs(
    dims: Dims,
    goal: &[Block],
    actions: Vec<BlockAction>,
    readd: bool,
) -> Vec<BlockAction> {
    drop_pairs_until(dims, goal, actions, readd, None)
}

/// [`drop_pairs`], stopping at `deadline` when there is one.
fn drop_pairs_until(
    dims: Dims,
    goal: &[Block],
    mut actions: Vec<BlockAction>,
    readd: bool,
    deadline: Option<Instant>,
) -> Vec<BlockAction> {
    let mut replay = Replay::default();
    let late = || deadline.is_some_and(|d| Instant::now() >= d);
    'again: loop {
        let pairs = scaffold_pairs(goal, &actions);
        for &(i, j) in pairs.iter().rev() {
            if late() {
                return actions;
            }
            let candidate: Vec<BlockAction> = (actions.iter().enumerate())
                .filter(|&(k, _)| k != i && k != j)
                .map(|(_, a)| *a)
                .collect();
            if replay.sequence_ok(dims, &candidate) {
                actions = candidate;
                continue 'again;
            }
        }
        // A scaffold taken away and put back later: keep it in place instead (the first ADD and
        // the last REMOVE then handle it with one rotation, either one's).
        let merges = if readd {
            readd_pairs(goal, &actions)
        } else {
            Vec::new()
        };
        for (i, j) in merges.into_iter().rev() {
            if late() {
                return actions;
            }
            let (add, remove) = surrounding(&actions, i, j);
            let (Some(add), Some(remove)) = (add, remove) else {
                continue;
            };
            for variant in 0..2 {
                let mut candidate = actions.clone();
                let (BlockAction::Add(a), BlockAction::Remove(r)) = (actions[add], actions[remove])
                else {
                    continue;
                };
                if variant == 0 {
                    candidate[add] = BlockAction::Add(r);
                } else {
                    candidate[remove] = BlockAction::Remove(a);
                }
                let candidate: Vec<BlockAction> = (candidate.into_iter().enumerate())
                    .filter(|&(k, _)| k != i && k != j)
                    .map(|(_, a)| a)
                    .collect();
                if replay.sequence_ok(dims, &candidate) {
                    actions = candidate;
                    continue 'again;
                }
            }
        }
        return actions;
    }
}

/// `seq` with its action at `from` moved to index `to`.
fn moved(seq: &[BlockAction], from: usize, to: usize) -> Vec<BlockAction> {
    let mut out = seq.to_vec();
    let action = out.remove(from);
    out.insert(to, action);
    out
}

/// The (REMOVE, ADD) index pairs of scaffolds taken away and put back into the same cell later,
/// with nothing else done to that cell in between.
fn readd_pairs(goal: &[Block], actions: &[BlockAction]) -> Vec<(usize, usize)> {
    next_on_same_cell(goal, actions, Kind::Remove)
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Add,
    Remove,
}

/// The index pairs (`i`, `j`) where action `i` is a `first` of a scaffold block (not a goal
/// block) and `j` the next action on its cell, of the other kind. In a valid sequence the next
/// action on a scaffold's cell after its ADD is its REMOVE, so with `Kind::Add` these are the
/// scaffold pairs.
fn next_on_same_cell(goal: &[Block], actions: &[BlockAction], first: Kind) -> Vec<(usize, usize)> {
    let kind = |a: &BlockAction| match a {
        BlockAction::Add(_) => Kind::Add,
        BlockAction::Remove(_) => Kind::Remove,
    };
    let mut pairs = Vec::new();
    for (i, a) in actions.iter().enumerate() {
        let b = a.block();
        if kind(a) != first || goal.iter().any(|g| g.same_goal_block(&b)) {
            continue;
        }
        if let Some(j) = (i + 1..actions.len()).find(|&j| actions[j].block().centre == b.centre)
            && kind(&actions[j]) != first
        {
            pairs.push((i, j));
        }
    }
    pairs
}

/// For a (REMOVE at `i`, ADD at `j`) pair of one cell: the ADD before `i` and the REMOVE after
/// `j` of that cell.
fn surrounding(actions: &[BlockAction], i: usize, j: usize) -> (Option<usize>, Option<usize>) {
    let cell = actions[i].block().centre;
    let add = (0..i)
        .rev()
        .find(|&k| actions[k].block().centre == cell)
        .filter(|&k| matches!(actions[k], BlockAction::Add(_)));
    let remove = (j + 1..actions.len())
        .find(|&k| actions[k].block().centre == cell)
        .filter(|&k| matches!(actions[k], BlockAction::Remove(_)));
    (add, remove)
}

/// [`drop_unneeded_scaffolds`] on `done` followed by `actions`, returning the part after `done`
/// (which is kept as it is: only pairs inside `actions` are dropped).
pub(crate) fn drop_unneeded_suffix(
    dims: Dims,
    goal: &[Block],
    done: &[BlockAction],
    actions: Vec<BlockAction>,
) -> Vec<BlockAction> {
    if done.is_empty() {
        return drop_unneeded_scaffolds(dims, goal, actions);
    }
    let mut replay = Replay::default();
    let occ = prefix_worlds(dims, done).pop().expect("one world at least");
    let mut actions = actions;
    'again: loop {
        let pairs = scaffold_pairs(goal, &actions);
        for &(i, j) in pairs.iter().rev() {
            let candidate: Vec<BlockAction> = (actions.iter().enumerate())
                .filter(|&(k, _)| k != i && k != j)
                .map(|(_, a)| *a)
                .collect();
            if replay.suffix_ok(&occ, &candidate, 0) {
                actions = candidate;
                continue 'again;
            }
        }
        return actions;
    }
}

/// The world after `done` and then `actions`, from the empty world, when `actions` are all
/// executable there (`done` is taken as executable); `None` otherwise.
pub(crate) fn world_after(
    dims: Dims,
    done: &[BlockAction],
    actions: &[BlockAction],
) -> Option<Occupancy> {
    let mut occ = prefix_worlds(dims, done).pop().expect("one world at least");
    let mut replay = Replay::default();
    actions
        .iter()
        .all(|a| replay.apply(&mut occ, a))
        .then_some(occ)
}

/// The (ADD, REMOVE) index pairs of the scaffold blocks of a sequence, in ADD order (a scaffold
/// never taken away has none).
pub(crate) fn scaffold_pairs(goal: &[Block], actions: &[BlockAction]) -> Vec<(usize, usize)> {
    next_on_same_cell(goal, actions, Kind::Add)
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{BlockLength, Cell, Rotation};

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    #[test]
    fn an_unneeded_scaffold_pair_is_dropped_and_a_needed_one_kept() {
        let dims = Dims::new(5, 5, 3).unwrap();
        // Goal: a cube on the floor, and a cube at level 1 on top of a goal cube.
        let goal = [cube(2, 2, 0), cube(2, 2, 1)];
        let step = cube(2, 1, 0);
        let useless = cube(1, 3, 0);
        let actions = vec![
            BlockAction::Add(useless),
            BlockAction::Add(goal[0]),
            BlockAction::Add(step),
            BlockAction::Add(goal[1]),
            BlockAction::Remove(step),
            BlockAction::Remove(useless),
        ];
        let mut replay = Replay::default();
        assert!(replay.sequence_ok(dims, &actions));
        let short = drop_unneeded_scaffolds(dims, &goal, actions.clone());
        assert_eq!(
            short,
            vec![
                BlockAction::Add(goal[0]),
                BlockAction::Add(step),
                BlockAction::Add(goal[1]),
                BlockAction::Remove(step),
            ]
        );
        assert!(replay.sequence_ok(dims, &short));
        assert_eq!(shorten(dims, &goal, actions, 1000, None), short);
    }

    #[test]
    fn a_scaffold_taken_away_and_put_back_stays_instead() {
        let dims = Dims::new(5, 5, 3).unwrap();
        // Two goal cubes at level 1, each on a goal cube, both placed from the same step (the
        // second one handled from the x sides).
        let along_y = |x, y, z| Block::new(BlockLength::ONE, Rotation::AlongY, Cell::new(x, y, z));
        let goal = [
            cube(2, 2, 0),
            cube(2, 2, 1),
            along_y(1, 1, 0),
            along_y(1, 1, 1),
        ];
        let step = cube(2, 1, 0);
        let actions = vec![
            BlockAction::Add(goal[0]),
            BlockAction::Add(step),
            BlockAction::Add(goal[1]),
            BlockAction::Remove(step),
            BlockAction::Add(goal[2]),
            BlockAction::Add(step),
            BlockAction::Add(goal[3]),
            BlockAction::Remove(step),
        ];
        let mut replay = Replay::default();
        assert!(replay.sequence_ok(dims, &actions));
        let short = drop_unneeded_scaffolds(dims, &goal, actions);
        assert_eq!(short.len(), 6, "{short:?}");
        assert!(replay.sequence_ok(dims, &short));
        assert_eq!(
            short
                .iter()
                .filter(|a| a.block().centre == step.centre)
                .count(),
            2
        );
    }

    #[test]
    fn a_sequence_with_a_block_out_of_order_is_rejected() {
        let dims = Dims::new(5, 5, 3).unwrap();
        // The level-1 cube before the cube below it: unsupported.
        let actions = vec![
            BlockAction::Add(cube(2, 2, 1)),
            BlockAction::Add(cube(2, 2, 0)),
        ];
        assert!(!Replay::default().sequence_ok(dims, &actions));
    }
}
