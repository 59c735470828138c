//! Randomised checks against independent references: petgraph's maximum matching, brute-force
//! min-max over all injective assignments, and schedule invariants on random DAGs.

use macc_alloc::{
    AllocError, CostMatrix, ScheduleError, greedy_schedule, greedy_schedule_matrix, hopcroft_karp,
    min_max_assignment,
};
use petgraph::graph::UnGraph;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn petgraph_matching_size(n_left: usize, n_right: usize, adjacency: &[Vec<usize>]) -> usize {
    let mut g = UnGraph::<(), ()>::with_capacity(n_left + n_right, 0);
    let nodes: Vec<_> = (0..n_left + n_right).map(|_| g.add_node(())).collect();
    for (u, list) in adjacency.iter().enumerate() {
        for &v in list {
            g.add_edge(nodes[u], nodes[n_left + v], ());
        }
    }
    petgraph::algo::maximum_matching(&g).len()
}

fn random_bipartite(rng: &mut ChaCha8Rng, max_side: usize) -> (usize, usize, Vec<Vec<usize>>) {
    let n_left = rng.random_range(0..=max_side);
    let n_right = rng.random_range(0..=max_side);
    let density: f64 = rng.random_range(0.0..0.5);
    let adjacency = (0..n_left)
        .map(|_| {
            let mut list: Vec<usize> = (0..n_right).filter(|_| rng.random_bool(density)).collect();
            // Random order, and occasionally a duplicate edge.
            for i in (1..list.len()).rev() {
                list.swap(i, rng.random_range(0..=i));
            }
            if !list.is_empty() && rng.random_bool(0.1) {
                list.push(list[0]);
            }
            list
        })
        .collect();
    (n_left, n_right, adjacency)
}

#[test]
fn hopcroft_karp_is_maximum_and_valid() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x4b41_5250);
    let mut nontrivial = 0;
    for case in 0..3000 {
        let max_side = if case % 10 == 0 { 60 } else { 20 };
        let (n_left, n_right, adj) = random_bipartite(&mut rng, max_side);
        let m = hopcroft_karp(n_left, n_right, &adj);
        let expected = petgraph_matching_size(n_left, n_right, &adj);
        assert_eq!(
            m.size(),
            expected,
            "case {case}: {n_left}x{n_right} {adj:?}"
        );
        // Validity: listed edges only, each vertex at most once, both directions consistent.
        let mut right_used = vec![false; n_right];
        let mut count = 0;
        for (u, v) in m.pairs() {
            assert!(
                adj[u].contains(&v),
                "case {case}: ({u}, {v}) is not an edge"
            );
            assert!(!right_used[v], "case {case}: right {v} matched twice");
            right_used[v] = true;
            assert_eq!(m.right(v), Some(u));
            count += 1;
        }
        assert_eq!(count, m.size());
        assert_eq!(
            m.right_pairs().iter().filter(|p| p.is_some()).count(),
            m.size()
        );
        if expected > 1 {
            nontrivial += 1;
        }
    }
    assert!(nontrivial > 1000, "generator too sparse: {nontrivial}");
}

/// Smallest max-cost over all injective assignments, or `None` if there is none.
fn brute_force_min_max(c: &CostMatrix) -> Option<u64> {
    fn go(c: &CostMatrix, task: usize, used: &mut [bool], worst: u64, best: &mut Option<u64>) {
        if best.is_some_and(|b| worst >= b) {
            return;
        }
        if task == c.n_tasks() {
            *best = Some(worst);
            return;
        }
        for a in 0..c.n_agents() {
            if let (false, Some(cost)) = (used[a], c.get(task, a)) {
                used[a] = true;
                go(c, task + 1, used, worst.max(cost), best);
                used[a] = false;
            }
        }
    }
    let mut best = None;
    go(c, 0, &mut vec![false; c.n_agents()], 0, &mut best);
    best
}

fn random_matrix(rng: &mut ChaCha8Rng, max_tasks: usize, max_agents: usize) -> CostMatrix {
    let n_tasks = rng.random_range(0..=max_tasks);
    let n_agents = rng.random_range(0..=max_agents);
    let p_impossible: f64 = rng.random_range(0.0..0.8);
    // Small ranges give many ties, large ones mostly distinct costs.
    let max_cost: u64 = if rng.random_bool(0.5) { 5 } else { 1_000_000 };
    CostMatrix::from_fn(n_tasks, n_agents, |_, _| {
        (!rng.random_bool(p_impossible)).then(|| rng.random_range(0..=max_cost))
    })
}

#[test]
fn bisection_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut feasible, mut without_agent, mut no_matching) = (0, 0, 0);
    for case in 0..4000 {
        let c = random_matrix(&mut rng, 6, 7);
        let result = min_max_assignment(&c);
        assert_eq!(
            result,
            min_max_assignment(&c),
            "case {case}: not deterministic"
        );
        match (brute_force_min_max(&c), result) {
            (Some(best), Ok(a)) => {
                feasible += 1;
                assert_eq!(
                    a.bottleneck(),
                    (c.n_tasks() > 0).then_some(best),
                    "case {case}"
                );
                assert_eq!(a.agents().len(), c.n_tasks());
                let mut used = vec![false; c.n_agents()];
                let mut worst = None;
                for (t, &agent) in a.agents().iter().enumerate() {
                    assert!(!used[agent], "case {case}: agent {agent} used twice");
                    used[agent] = true;
                    let cost = c.get(t, agent).expect("assigned an impossible entry");
                    worst = worst.max(Some(cost));
                }
                assert_eq!(worst, a.bottleneck(), "case {case}");
            }
            (None, Err(AllocError::TaskWithoutAgent { task })) => {
                without_agent += 1;
                let first_empty = (0..c.n_tasks()).find(|&t| c.row(t).iter().all(Option::is_none));
                assert_eq!(Some(task), first_empty, "case {case}");
            }
            (
                None,
                Err(AllocError::NoFullMatching {
                    tasks,
                    agents,
                    matched,
                    unmatched_task,
                }),
            ) => {
                no_matching += 1;
                assert!((0..c.n_tasks()).all(|t| c.row(t).iter().any(Option::is_some)));
                assert_eq!((tasks, agents), (c.n_tasks(), c.n_agents()));
                let adj: Vec<Vec<usize>> = (0..c.n_tasks())
                    .map(|t| {
                        (0..c.n_agents())
                            .filter(|&a| c.get(t, a).is_some())
                            .collect()
                    })
                    .collect();
                assert_eq!(matched, petgraph_matching_size(tasks, agents, &adj));
                assert!(matched < tasks && unmatched_task < tasks, "case {case}");
            }
            (brute, result) => panic!("case {case}: brute force {brute:?} vs {result:?}\n{c:?}"),
        }
    }
    assert!(
        feasible > 500 && without_agent > 200 && no_matching > 200,
        "poor coverage: {feasible} feasible, {without_agent} without agent, {no_matching} no matching"
    );
}

#[test]
fn larger_random_instances_are_valid_and_tight() {
    // Too big for brute force: check validity, and optimality via the certificate that no full
    // matching exists using only edges strictly cheaper than the bottleneck.
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    for case in 0..40 {
        let n_tasks = rng.random_range(1..=80);
        let n_agents = rng.random_range(n_tasks..=100);
        let c = CostMatrix::from_fn(n_tasks, n_agents, |_, _| {
            (!rng.random_bool(0.3)).then(|| rng.random_range(0..500))
        });
        let Ok(a) = min_max_assignment(&c) else {
            continue;
        };
        let b = a.bottleneck().expect("at least one task");
        let adj: Vec<Vec<usize>> = (0..n_tasks)
            .map(|t| {
                (0..n_agents)
                    .filter(|&ag| c.get(t, ag).is_some_and(|x| x < b))
                    .collect()
            })
            .collect();
        assert!(
            petgraph_matching_size(n_tasks, n_agents, &adj) < n_tasks,
            "case {case}: a cheaper bottleneck than {b} exists"
        );
        let mut used = vec![false; n_agents];
        for (t, &ag) in a.agents().iter().enumerate() {
            assert!(!std::mem::replace(&mut used[ag], true));
            assert!(c.get(t, ag).is_some_and(|x| x <= b));
        }
    }
}

/// Random DAG whose index order is not a topological order.
fn random_dag(rng: &mut ChaCha8Rng, n: usize) -> Vec<Vec<usize>> {
    let mut label: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        label.swap(i, rng.random_range(0..=i));
    }
    // Edges go from lower to higher rank; task label[rank] has predecessors among lower ranks.
    let p: f64 = rng.random_range(0.0..0.3);
    let mut preds = vec![Vec::new(); n];
    for hi in 0..n {
        for lo in 0..hi {
            if rng.random_bool(p) {
                preds[label[hi]].push(label[lo]);
            }
        }
    }
    preds
}

#[test]
fn greedy_schedule_invariants_on_random_dags() {
    let mut rng = ChaCha8Rng::seed_from_u64(2023);
    let mut delayed = 0;
    for case in 0..1500 {
        let n = rng.random_range(0..40);
        let n_agents = rng.random_range(1..6);
        let preds = random_dag(&mut rng, n);
        // Positive durations; each task has at least one capable agent.
        let d = CostMatrix::from_fn(n, n_agents, |_, a| {
            (a == 0 || rng.random_bool(0.7)).then(|| rng.random_range(1..20))
        });
        let s = greedy_schedule_matrix(&preds, &d).expect("schedulable");
        assert_eq!(
            s,
            greedy_schedule_matrix(&preds, &d).unwrap(),
            "case {case}"
        );
        let slots = s.tasks();
        assert_eq!(slots.len(), n);

        // The priority order is a topological permutation.
        let mut position = vec![usize::MAX; n];
        for (i, &t) in s.priority_order().iter().enumerate() {
            assert_eq!(position[t], usize::MAX);
            position[t] = i;
        }
        for t in 0..n {
            for &p in &preds[t] {
                assert!(position[p] < position[t]);
                // Dependencies respected.
                assert!(slots[p].finish <= slots[t].start, "case {case}: {p} -> {t}");
            }
            let dur = d.get(t, slots[t].agent).expect("capable agent");
            assert_eq!(slots[t].finish, slots[t].start + dur);
        }
        // Agent exclusivity.
        for tasks in s.tasks_per_agent(n_agents) {
            for w in tasks.windows(2) {
                assert!(
                    slots[w[0]].finish <= slots[w[1]].start,
                    "case {case}: overlap"
                );
            }
        }
        assert_eq!(
            s.makespan(),
            slots.iter().map(|x| x.finish).max().unwrap_or(0)
        );

        // `busy_before(b, time, x)`: agent b is occupied at `time` by a task started earlier, or
        // started at `time` by a task of higher priority than x.
        let busy = |b: usize, time: u64, x: Option<usize>| {
            (0..n).any(|j| {
                slots[j].agent == b
                    && slots[j].start <= time
                    && time < slots[j].finish
                    && (slots[j].start < time || x.is_none_or(|x| position[j] < position[x]))
            })
        };
        let mut events: Vec<u64> = slots.iter().map(|x| x.finish).collect();
        events.push(0);
        for x in 0..n {
            let here = slots[x];
            // Greedy agent choice: every agent preferred to the chosen one was busy.
            for b in 0..n_agents {
                if let Some(db) = d.get(x, b)
                    && (db, b) < (here.finish - here.start, here.agent)
                {
                    assert!(
                        busy(b, here.start, Some(x)),
                        "case {case}: task {x} agent {b}"
                    );
                }
            }
            // Work conservation: from the moment x is ready until it starts, at every event time
            // every agent able to do x is busy.
            let ready = preds[x].iter().map(|&p| slots[p].finish).max().unwrap_or(0);
            assert!(ready <= here.start);
            if ready < here.start {
                delayed += 1;
            }
            for &tau in events.iter().filter(|&&e| ready <= e && e < here.start) {
                for b in (0..n_agents).filter(|&b| d.get(x, b).is_some()) {
                    assert!(
                        busy(b, tau, None),
                        "case {case}: task {x} idle agent {b} at {tau}"
                    );
                }
            }
        }
    }
    assert!(delayed > 1000, "too few contended cases: {delayed}");
}

#[test]
fn greedy_schedule_detects_cycles() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..200 {
        let n = rng.random_range(2..20);
        let mut preds = random_dag(&mut rng, n);
        // Close a cycle: a -> b -> a.
        let a = rng.random_range(0..n);
        let b = (a + 1 + rng.random_range(0..n - 1)) % n;
        preds[a].push(b);
        preds[b].push(a);
        match greedy_schedule(2, &preds, |_| Some(1)) {
            Err(ScheduleError::Cycle { task }) => {
                // `task` must reach itself through predecessor edges.
                let mut seen = vec![false; n];
                let mut stack = preds[task].clone();
                while let Some(t) = stack.pop() {
                    if !std::mem::replace(&mut seen[t], true) {
                        stack.extend(&preds[t]);
                    }
                }
                assert!(seen[task], "task {task} is not on a cycle");
            }
            other => panic!("expected a cycle, got {other:?}"),
        }
    }
}
