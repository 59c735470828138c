//! The guarantee on many sequences: greedy sequences of the published structures (complete
//! where greedy places every block, else the prefix it placed before getting stuck — still an
//! executable sequence), the 74-action manual Brooklyn bridge sequence (with scaffolding), and
//! seeded random ADD/REMOVE sequences in random worlds. For each graph: many random topological orders (seeded) and the latest-first order replay
//! correctly; the edges are exactly the documented rule, recomputed independently; the
//! reduction is a full transitive reduction; rounds and critical paths match brute force.

mod support;

use macc_adg::{ActionGraph, AdgOptions, ClimbOptions, SequenceOrder, build, climb_sequences};
use macc_world::{
    Block, BlockAction, BlockLength, Cell, Dims, Profile, RobotState, Trip, World, apply_action,
    swept_cells,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeSet, HashSet};
use std::path::PathBuf;

/// The options of a reordered build under RULES.md's rules.
const REORDERED: AdgOptions = AdgOptions {
    profile: Profile::Cuboid,
    trips: macc_adg::TripChoice::FewerRounds,
    order: SequenceOrder::Reordered,
};

/// A climb over at most `max_candidates` candidates under RULES.md's rules.
fn climbing(max_candidates: usize, deadline: Option<std::time::Instant>) -> ClimbOptions {
    ClimbOptions {
        profile: Profile::Cuboid,
        max_candidates,
        deadline,
    }
}

/// `D_k` recomputed from the world crate's swept cells while replaying the trip with its rule
/// functions in the world before it: every step's swept cells (robot and carried cells of both
/// states, turning squares, the block and the cells above it), plus the cell below every
/// in-world robot state and the block's support cells; in-world cells only.
fn naive_dependency_cells(before: &World, trip: &Trip) -> HashSet<Cell> {
    let dims = before.dims();
    let mut world = before.clone();
    let mut cells = Vec::new();
    let mut state = RobotState::Depot;
    for prim in &trip.actions {
        let occ = world.occupancy().clone();
        let next = apply_action(&occ, |b| world.contains(b), state, prim)
            .unwrap_or_else(|r| panic!("{prim} from {state:?}: {r}"));
        if let Some(change) = prim.block_change() {
            let a = match change {
                macc_world::BlockChange::Added(b) => BlockAction::Add(b),
                macc_world::BlockChange::Removed(b) => BlockAction::Remove(b),
            };
            world.apply(&a).unwrap();
        }
        cells.extend(swept_cells(&state, prim, &next));
        for s in [state, next] {
            if let RobotState::InWorld { pose, .. } = s {
                cells.push(pose.cell.below());
            }
        }
        state = next;
    }
    let b = trip.action.block();
    if b.centre.z > 0 {
        let (ax, ay) = b.rotation.long_axis();
        cells.push(b.centre.below());
        for d in 1..=b.length.half() {
            cells.push(b.centre.offset(d * ax, d * ay, -1));
            cells.push(b.centre.offset(-d * ax, -d * ay, -1));
        }
    }
    cells.into_iter().filter(|&c| dims.contains(c)).collect()
}

fn check_edges_are_the_rule(g: &ActionGraph) {
    let mut world = g.start_world().clone();
    let mut d: Vec<HashSet<Cell>> = Vec::new();
    for (a, t) in g.actions().iter().zip(g.trips()) {
        d.push(naive_dependency_cells(&world, t));
        world.apply(a).unwrap();
    }
    let c: Vec<HashSet<Cell>> = g
        .actions()
        .iter()
        .map(|a| a.block().cells().collect())
        .collect();
    for j in 0..g.len() {
        assert_eq!(
            g.dependency_cells(j).into_iter().collect::<HashSet<_>>(),
            d[j],
            "D_{j}"
        );
        let expected: Vec<usize> = (0..j)
            .filter(|&i| {
                !c[i].is_disjoint(&d[j]) || !c[j].is_disjoint(&d[i]) || !c[i].is_disjoint(&c[j])
            })
            .collect();
        assert_eq!(g.conflict_predecessors(j), expected, "conflicts of {j}");
    }
}

/// Ancestor sets by DFS over a predecessor function.
fn ancestors(n: usize, preds: impl Fn(usize) -> Vec<usize>) -> Vec<BTreeSet<usize>> {
    (0..n)
        .map(|j| {
            let mut seen = BTreeSet::new();
            let mut stack = preds(j);
            while let Some(i) = stack.pop() {
                if seen.insert(i) {
                    stack.extend(preds(i));
                }
            }
            seen
        })
        .collect()
}

fn check_reduction_rounds_paths(g: &ActionGraph) {
    let n = g.len();
    for j in 0..n {
        for i in g.predecessors(j) {
            assert!(i < j);
            assert!(g.conflict_predecessors(j).contains(&i));
            assert!(g.successors(i).contains(&j));
        }
    }
    // Same reachability as the unreduced conflicts, and no edge is implied by the others.
    let reduced = ancestors(n, |j| g.predecessors(j));
    let full = ancestors(n, |j| g.conflict_predecessors(j).to_vec());
    assert_eq!(reduced, full, "the reduction changed reachability");
    for j in 0..n {
        for i in g.predecessors(j) {
            let via_others = g
                .predecessors(j)
                .into_iter()
                .filter(|&k| k != i)
                .any(|k| reduced[k].contains(&i));
            assert!(!via_others, "edge {i} -> {j} is transitive");
        }
    }
    // Rounds by literally peeling sources off a copy of the petgraph graph.
    let mut graph = g.graph().clone();
    let mut peeled = Vec::new();
    while graph.node_count() > 0 {
        let sources: Vec<_> = graph
            .node_indices()
            .filter(|&v| {
                graph
                    .neighbors_directed(v, petgraph::Direction::Incoming)
                    .next()
                    .is_none()
            })
            .collect();
        assert!(!sources.is_empty(), "cycle");
        let mut round: Vec<usize> = sources.iter().map(|&v| graph[v]).collect();
        round.sort_unstable();
        peeled.push(round);
        // Descending order: `remove_node` moves the last node into the freed index.
        for v in sources.iter().rev() {
            graph.remove_node(*v);
        }
    }
    assert_eq!(g.rounds(), peeled);
    assert_eq!(
        g.largest_round(),
        peeled.iter().map(Vec::len).max().unwrap_or(0)
    );
    // Longest paths by brute-force DFS over the reduced graph.
    fn longest(g: &ActionGraph, v: usize, memo: &mut [Option<(usize, u64)>]) -> (usize, u64) {
        if let Some(m) = memo[v] {
            return m;
        }
        let cost = g.trips()[v].cost();
        let (mut nodes, mut steps) = (1, cost);
        for s in g.successors(v) {
            let (a, b) = longest(g, s, memo);
            nodes = nodes.max(1 + a);
            steps = steps.max(cost + b);
        }
        memo[v] = Some((nodes, steps));
        (nodes, steps)
    }
    let mut memo = vec![None; n];
    let (nodes, steps) = (0..n)
        .map(|v| longest(g, v, &mut memo))
        .fold((0, 0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
    assert_eq!(g.critical_path_actions(), nodes);
    assert_eq!(g.critical_path_steps(), steps);
    let path = g.critical_path();
    assert!(path.windows(2).all(|w| g.successors(w[0]).contains(&w[1])));
    assert_eq!(
        path.iter().map(|&v| g.trips()[v].cost()).sum::<u64>(),
        steps
    );
}

/// Replays `samples` random topological orders and the latest-first order.
fn check_orders(g: &ActionGraph, samples: usize, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut orders: Vec<Vec<usize>> = (0..samples)
        .map(|_| support::random_topological_order(g, &mut rng))
        .collect();
    orders.push(support::latest_first_order(g));
    for order in orders {
        assert!(g.is_topological_order(&order));
        let end = support::replay(g, &order).unwrap_or_else(|e| panic!("order {order:?}: {e}"));
        assert_eq!(&end, g.final_world(), "final world differs for {order:?}");
    }
}

/// the reordered `build` of `seq`: a permutation of it (up to the rotations of length-1 blocks)
/// whose graph meets the same guarantees. Returns whether it has fewer rounds than `plain` (it
/// ranks orders by an estimated makespan first, so it may also have more).
fn check_reordered(dims: &Dims, seq: &[BlockAction], plain: &ActionGraph, seed: u64) -> bool {
    let g = build(&World::empty(*dims), seq, &REORDERED).unwrap();
    // A length-1 block's rotation is free: compare ADD/REMOVE, length and centre, and the
    // rotation of longer blocks.
    let key = |a: &BlockAction| {
        let b = a.block();
        let kind = matches!(a, BlockAction::Add(_));
        let r = (b.length != BlockLength::ONE).then_some(b.rotation.code());
        format!("{kind} {} {:?} {r:?}", b.length, b.centre)
    };
    let mut ours: Vec<String> = g.actions().iter().map(key).collect();
    let mut theirs: Vec<String> = seq.iter().map(key).collect();
    ours.sort();
    theirs.sort();
    assert_eq!(ours, theirs, "not a permutation");
    // A scaffold's ADD and REMOVE keep handling one block.
    for (i, a) in g.actions().iter().enumerate() {
        if let BlockAction::Remove(b) = a {
            let added = g.actions()[..i]
                .iter()
                .rev()
                .find(|x| x.block().centre == b.centre)
                .expect("a removed block was added before");
            assert_eq!(
                added,
                &BlockAction::Add(*b),
                "REMOVE {i} handles another block"
            );
        }
    }
    let plain_blocks: Vec<Block> = plain.final_world().blocks().copied().collect();
    assert!(g.final_world().same_structure(&plain_blocks));
    check_graph(&g, 4, seed);
    g.round_count() < plain.round_count()
}

fn check_graph(g: &ActionGraph, samples: usize, seed: u64) {
    check_edges_are_the_rule(g);
    check_reduction_rounds_paths(g);
    check_orders(g, samples, seed);
}

/// Checks the greedy sequence of every structure of a suite: complete ones, and for stuck ones
/// the prefix greedy placed. Returns (complete, stuck) names and on how many graphs reordering
/// cut the rounds.
fn greedy_suite(
    suite: &str,
    files: &[PathBuf],
    samples: usize,
) -> (Vec<String>, Vec<String>, usize) {
    let mut complete = Vec::new();
    let mut stuck = Vec::new();
    let mut parallel = 0;
    let mut fewer_rounds = 0;
    for (k, path) in files.iter().enumerate() {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if name.starts_with("manual-solution") {
            continue;
        }
        let scenario = support::load(path);
        let (seq, done) = support::greedy_prefix(&scenario);
        let g = build(&World::empty(scenario.dims), &seq, &AdgOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(
            g.final_world().same_structure(&scenario.goal),
            done,
            "{name}"
        );
        check_graph(&g, samples, k as u64);
        fewer_rounds += usize::from(check_reordered(&scenario.dims, &seq, &g, k as u64));
        parallel += usize::from(g.largest_round() > 1);
        if done {
            complete.push(name);
        } else {
            stuck.push(name);
        }
    }
    eprintln!(
        "{suite}: {} complete greedy sequences; greedy stuck on {} (their prefixes checked): {:?}; \
         {parallel} graphs have a round of 2 or more; reordering cut the rounds of {fewer_rounds}",
        complete.len(),
        stuck.len(),
        stuck
    );
    assert!(parallel > 0, "{suite}: every graph is a chain");
    (complete, stuck, fewer_rounds)
}

#[test]
fn project_greedy_sequences() {
    let files: Vec<PathBuf> = ["", "suites/random-8x8x4-10", "suites/random-10x10x5-15"]
        .into_iter()
        .flat_map(support::project_files)
        .collect();
    let (complete, stuck, fewer_rounds) = greedy_suite("scenarios", &files, 6);
    assert_eq!(complete.len() + stuck.len(), files.len());
    assert!(!complete.is_empty(), "greedy completes no structure");
    assert!(fewer_rounds > 0, "reordering never helped");
}

#[cfg(feature = "published-data")]
#[test]
fn random_200_greedy_sequences() {
    let files = support::suite_files("dars24-random-200");
    let (complete, stuck, fewer_rounds) = greedy_suite("dars24-random-200", &files, 6);
    assert_eq!(complete.len() + stuck.len(), 200);
    assert!(fewer_rounds > 0, "reordering never helped");
}

#[cfg(feature = "published-data")]
#[test]
fn custom_greedy_sequences() {
    let files = support::suite_files("dars24-custom");
    let (complete, stuck, _) = greedy_suite("dars24-custom", &files, 30);
    assert_eq!(complete.len() + stuck.len(), 5);
}

/// A random world (5 to `most.0` cells across, 2 to `most.1` high) and a random executable
/// sequence of 5 to `longest` actions in it.
fn random_case(
    rng: &mut ChaCha8Rng,
    most: (i64, i64),
    longest: usize,
    case: u64,
) -> (Dims, Vec<BlockAction>) {
    use rand::Rng;
    let dims = Dims::new(
        rng.random_range(5..=most.0),
        rng.random_range(5..=most.0),
        rng.random_range(2..=most.1),
    )
    .unwrap();
    let len = rng.random_range(5..=longest);
    let seq = support::random_sequence(dims, len, rng)
        .unwrap_or_else(|| panic!("case {case}: no random sequence in {dims}"));
    (dims, seq)
}

#[test]
fn random_add_remove_sequences() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let mut removes = 0;
    for case in 0..40 {
        let (dims, seq) = random_case(&mut rng, (10, 5), 60, case);
        removes += seq
            .iter()
            .filter(|a| matches!(a, BlockAction::Remove(_)))
            .count();
        let g = build(&World::empty(dims), &seq, &AdgOptions::default())
            .unwrap_or_else(|e| panic!("case {case}: {e}"));
        check_graph(&g, 10, case);
        check_reordered(&dims, &seq, &g, case);
    }
    assert!(removes > 0);
}

/// Moves of a sequence for the climb: every action one, two or three places later (most of
/// them not executable, which the climb must skip).
fn later_shifts(seq: &[BlockAction]) -> Vec<Vec<BlockAction>> {
    let mut out = Vec::new();
    for d in 1..=3 {
        for i in 0..seq.len().saturating_sub(d) {
            let mut s = seq.to_vec();
            let a = s.remove(i);
            s.insert(i + d, a);
            out.push(s);
        }
    }
    out
}

/// `climb`'s graph meets the same guarantees, builds the same structure, never has more rounds
/// than the reordered `build`'s, and with no budget is the reordered `build`'s.
#[test]
fn climbed_graphs_meet_the_guarantee() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let (mut kept, mut fewer) = (0, 0);
    for case in 0..30 {
        let (dims, seq) = random_case(&mut rng, (8, 4), 30, case);
        let start = World::empty(dims);
        let reordered = build(&start, &seq, &REORDERED).unwrap();
        let (none, stats) =
            climb_sequences(&start, &seq, &climbing(0, None), later_shifts).unwrap();
        assert_eq!(none.actions(), reordered.actions(), "case {case}");
        assert_eq!(stats.builds, 0);
        let (g, stats) = climb_sequences(&start, &seq, &climbing(200, None), later_shifts).unwrap();
        assert!(stats.builds <= 200 && stats.kept <= stats.builds);
        let blocks: Vec<Block> = reordered.final_world().blocks().copied().collect();
        assert!(g.final_world().same_structure(&blocks), "case {case}");
        assert!(g.round_count() <= reordered.round_count(), "case {case}");
        check_graph(&g, 4, case);
        // A deadline that has passed stops the climb before its first candidate.
        let past = Some(std::time::Instant::now());
        let (late, stats_late) =
            climb_sequences(&start, &seq, &climbing(200, past), later_shifts).unwrap();
        assert_eq!(late.actions(), reordered.actions(), "case {case}");
        assert_eq!(stats_late.builds, 0);
        kept += usize::from(stats.kept > 0);
        fewer += usize::from(g.round_count() < reordered.round_count());
    }
    eprintln!("climb: a move kept on {kept} of 30 sequences, fewer rounds on {fewer}");
    assert!(kept > 0, "the climb never kept a move");
}

#[cfg(feature = "published-data")]
#[test]
fn manual_brooklyn_bridge_sequence() {
    let (dims, seq) = support::manual_brooklyn();
    assert_eq!(seq.len(), 74);
    let removes = seq
        .iter()
        .filter(|a| matches!(a, BlockAction::Remove(_)))
        .count();
    assert_eq!(removes, 26);
    let g =
        build(&World::empty(dims), &seq, &AdgOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let goal =
        support::load(&support::shared().join("suites/dars24-custom/brooklyn_bridge_12x18x6.npy"));
    assert!(g.final_world().same_structure(&goal.goal));
    check_graph(&g, 80, 74);
    let s = g.summary();
    eprintln!("manual brooklyn: {s:?}");
    assert!(s.rounds < 74, "no parallelism found: {s:?}");
}
