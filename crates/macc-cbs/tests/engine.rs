//! The engine with a domain of its own, shaped like the construction domain: robots leave a depot
//! (waiting there is free), do their task in the world (every action costs 1, no waiting), and
//! return; robots may start late and in the world; the goal is "task done, back at the depot, not
//! before my earliest finishing time"; constraints are intervals ("keep out of cell x during
//! [from, to]") and moves.

use macc_cbs::{
    AgentId, CbsConfig, Cost, Domain, LowLevelOutcome, LowLevelQuery, Objective, Outcome, Path,
    Time, cbs, plan_agent,
};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum S {
    Depot { done: bool },
    Cell { x: i32, done: bool },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Constraint {
    KeepOut { x: i32, from: Time, to: Time },
    NoMove { from: S, to: S, time: Time },
}

#[derive(Debug, Clone, Copy)]
enum Conflict {
    Vertex {
        a: AgentId,
        b: AgentId,
        x: i32,
        time: Time,
    },
    Swap {
        a: AgentId,
        b: AgentId,
        from: S,
        to: S,
        time: Time,
    },
}

struct Robot {
    start: S,
    start_time: Time,
    target: i32,
    earliest: Time,
}

struct Line {
    len: i32,
    robots: Vec<Robot>,
    horizon_cap: Time,
}

impl Line {
    fn step(&self, a: AgentId, x: i32, done: bool) -> S {
        S::Cell {
            x,
            done: done || x == self.robots[a].target,
        }
    }
}

impl Domain for Line {
    type State = S;
    type Conflict = Conflict;
    type Constraint = Constraint;
    type ConflictTable = ();

    fn num_agents(&self) -> usize {
        self.robots.len()
    }

    fn start(&self, a: AgentId) -> (S, Time) {
        (self.robots[a].start, self.robots[a].start_time)
    }

    fn successors(&self, a: AgentId, s: &S, _t: Time, out: &mut Vec<(S, Cost)>) {
        match *s {
            S::Depot { done } => {
                out.push((*s, 0));
                out.push((self.step(a, 0, done), 1));
            }
            S::Cell { x, done } => {
                for nx in [x - 1, x + 1] {
                    if (0..self.len).contains(&nx) {
                        out.push((self.step(a, nx, done), 1));
                    }
                }
                if x == 0 {
                    out.push((S::Depot { done }, 1));
                }
            }
        }
    }

    fn transition_allowed(
        &self,
        _a: AgentId,
        from: &S,
        to: &S,
        t: Time,
        cs: &[Constraint],
    ) -> bool {
        cs.iter().all(|c| match *c {
            Constraint::KeepOut { x, from: f, to: l } => {
                !(matches!(*to, S::Cell { x: cx, .. } if cx == x) && (f..=l).contains(&(t + 1)))
            }
            Constraint::NoMove {
                from: f,
                to: d,
                time,
            } => !(f == *from && d == *to && time == t),
        })
    }

    fn is_goal(&self, a: AgentId, s: &S, t: Time, _cs: &[Constraint]) -> bool {
        *s == S::Depot { done: true } && t >= self.robots[a].earliest
    }

    fn heuristic(&self, a: AgentId, s: &S, _t: Time) -> Option<Cost> {
        let target = self.robots[a].target;
        let h = match *s {
            S::Depot { done: true } => 0,
            S::Depot { done: false } => 2 * target + 2,
            S::Cell { x, done: true } => x + 1,
            S::Cell { x, done: false } => (x - target).abs() + target + 1,
        };
        Some(h as Cost)
    }

    fn time_heuristic(&self, a: AgentId, s: &S, t: Time) -> Time {
        let h = self.heuristic(a, s, t).unwrap_or(0);
        h.max(self.robots[a].earliest.saturating_sub(t))
    }

    fn horizon(&self, a: AgentId, cs: &[Constraint]) -> Time {
        let last = cs
            .iter()
            .map(|c| match *c {
                Constraint::KeepOut { to, .. } => to,
                Constraint::NoMove { time, .. } => time + 1,
            })
            .max()
            .unwrap_or(0);
        let r = &self.robots[a];
        (last.max(r.earliest).max(r.start_time) + 4 * self.len as Time + 4).min(self.horizon_cap)
    }

    fn conflicts(&self, paths: &[&Path<S>], out: &mut Vec<Conflict>) {
        let end = paths.iter().map(|p| p.end_time()).max().unwrap_or(0);
        for t in 0..=end {
            for a in 0..paths.len() {
                for b in a + 1..paths.len() {
                    let (Some(&sa), Some(&sb)) = (paths[a].state_at(t), paths[b].state_at(t))
                    else {
                        continue;
                    };
                    if let (S::Cell { x, .. }, S::Cell { x: y, .. }) = (sa, sb)
                        && x == y
                    {
                        out.push(Conflict::Vertex { a, b, x, time: t });
                    }
                    let (Some(&na), Some(&nb)) =
                        (paths[a].state_at(t + 1), paths[b].state_at(t + 1))
                    else {
                        continue;
                    };
                    let place = |s: S| match s {
                        S::Depot { .. } => -1,
                        S::Cell { x, .. } => x,
                    };
                    if place(sa) != place(na) && place(sa) == place(nb) && place(na) == place(sb) {
                        out.push(Conflict::Swap {
                            a,
                            b,
                            from: sa,
                            to: na,
                            time: t,
                        });
                    }
                }
            }
        }
    }

    fn branches(&self, c: &Conflict) -> Vec<Vec<(AgentId, Constraint)>> {
        match *c {
            Conflict::Vertex { a, b, x, time } => vec![
                vec![(
                    a,
                    Constraint::KeepOut {
                        x,
                        from: time,
                        to: time,
                    },
                )],
                vec![(
                    b,
                    Constraint::KeepOut {
                        x,
                        from: time,
                        to: time,
                    },
                )],
            ],
            Conflict::Swap {
                a,
                b,
                from,
                to,
                time,
            } => {
                // b's move is the reverse of a's in place, whatever the `done` flags.
                let flip = |s: S, done: bool| match s {
                    S::Depot { .. } => S::Depot { done },
                    S::Cell { x, .. } => S::Cell { x, done },
                };
                let mut bs = Vec::new();
                for df in [false, true] {
                    for dt in [false, true] {
                        bs.push((
                            b,
                            Constraint::NoMove {
                                from: flip(to, df),
                                to: flip(from, dt),
                                time,
                            },
                        ));
                    }
                }
                vec![vec![(a, Constraint::NoMove { from, to, time })], bs]
            }
        }
    }
}

fn robot(start: S, start_time: Time, target: i32) -> Robot {
    Robot {
        start,
        start_time,
        target,
        earliest: 0,
    }
}

fn line(robots: Vec<Robot>) -> Line {
    Line {
        len: 5,
        robots,
        horizon_cap: Time::MAX,
    }
}

#[test]
fn low_level_honours_an_interval_constraint_by_waiting_at_the_depot() {
    let d = line(vec![robot(S::Depot { done: false }, 0, 3)]);
    let free = plan_agent(&d, 0, &[], &LowLevelQuery::new(Objective::SumOfCosts));
    let LowLevelOutcome::Found(p) = free.outcome else {
        panic!("{free:?}")
    };
    assert_eq!((p.cost, p.end_time()), (8, 8));
    let keep_out = [Constraint::KeepOut {
        x: 2,
        from: 2,
        to: 6,
    }];
    let r = plan_agent(&d, 0, &keep_out, &LowLevelQuery::new(Objective::SumOfCosts));
    let LowLevelOutcome::Found(p) = r.outcome else {
        panic!("{r:?}")
    };
    // Four free waits at the depot, then the same 8 actions: at cell 2 at times 7 and 9.
    assert_eq!((p.cost, p.end_time()), (8, 12));
    for (i, s) in p.states.iter().enumerate() {
        let t = p.start_time + i as Time;
        assert!(
            !(matches!(s, S::Cell { x: 2, .. }) && (2..=6).contains(&t)),
            "{s:?} at {t}"
        );
    }
}

#[test]
fn goal_test_enforces_the_earliest_finishing_time() {
    let mut r = robot(S::Depot { done: false }, 0, 3);
    r.earliest = 20;
    let res = cbs(&line(vec![r]), &CbsConfig::default());
    let Outcome::Solved(s) = res.outcome else {
        panic!("{:?}", res.outcome)
    };
    assert_eq!(s.sum_of_costs, 8);
    assert_eq!(s.paths[0].end_time(), 20);
}

#[test]
fn late_start_in_the_world_and_a_crossing() {
    // Robot 1 is retasked at time 3 at cell 4 with its block done and must walk home. Cheapest
    // (sum of costs 8 + 5): robot 0 waits at the depot until robot 1 is home, ending at 16.
    // Earliest (makespan 10): robot 0 waits one step, robot 1 steps back to cell 4 to let it
    // turn at cell 3, then follows it home (costs 8 + 7).
    let robots = vec![
        robot(S::Depot { done: false }, 0, 3),
        robot(S::Cell { x: 4, done: true }, 3, 4),
    ];
    let cases = [
        (Objective::SumOfCosts, 13, 16),
        (Objective::MakespanThenSumOfCosts, 15, 10),
    ];
    for (objective, soc, makespan) in cases {
        for bypass in [false, true] {
            let config = CbsConfig {
                objective,
                bypass,
                ..CbsConfig::default()
            };
            let res = cbs(&line(robots_clone(&robots)), &config);
            let Outcome::Solved(s) = res.outcome else {
                panic!("{:?}", res.outcome)
            };
            assert_eq!(
                (s.sum_of_costs, s.makespan),
                (soc, makespan),
                "{objective:?} {bypass}"
            );
            assert_eq!(s.paths[1].start_time, 3);
            assert_eq!(
                s.makespan,
                s.paths.iter().map(|p| p.end_time()).max().unwrap()
            );
            assert_eq!(s.sum_of_costs, s.paths.iter().map(|p| p.cost).sum::<Cost>());
            let mut conflicts = Vec::new();
            let d = line(robots_clone(&robots));
            d.conflicts(&s.paths.iter().collect::<Vec<_>>(), &mut conflicts);
            assert!(conflicts.is_empty(), "{conflicts:?}");
        }
    }
}

fn robots_clone(r: &[Robot]) -> Vec<Robot> {
    r.iter()
        .map(|r| Robot {
            start: r.start,
            start_time: r.start_time,
            target: r.target,
            earliest: r.earliest,
        })
        .collect()
}

#[test]
fn no_path_within_the_horizon_is_infeasible() {
    let mut r = robot(S::Depot { done: false }, 0, 3);
    r.earliest = 1_000;
    let mut d = line(vec![r]);
    d.horizon_cap = 100;
    let res = cbs(&d, &CbsConfig::default());
    assert_eq!(res.outcome, Outcome::Infeasible);
    // The low level itself reports it and stops at the horizon.
    let ll = plan_agent(&d, 0, &[], &LowLevelQuery::new(Objective::SumOfCosts));
    assert_eq!(ll.outcome, LowLevelOutcome::NoPath);
    assert!(ll.expansions < 10 * 101);
}

#[test]
fn makespan_objective_prefers_a_cheaper_later_path_up_to_the_bound() {
    // With makespan_lb = 30, arriving at 30 ties with arriving at 8: the cost is what counts.
    let d = line(vec![robot(S::Depot { done: false }, 0, 3)]);
    let mut q = LowLevelQuery::new(Objective::MakespanThenSumOfCosts);
    q.makespan_lb = 30;
    let keep_out = [Constraint::KeepOut {
        x: 2,
        from: 2,
        to: 6,
    }];
    let r = plan_agent(&d, 0, &keep_out, &q);
    let LowLevelOutcome::Found(p) = r.outcome else {
        panic!("{r:?}")
    };
    assert_eq!(p.cost, 8);
    assert!(p.end_time() <= 30);
}
