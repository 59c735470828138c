//! The makespan-first planner: a deterministic portfolio of sequences and low-level orders,
//! the best validated plan by (makespan, sum of costs) kept.
//!
//! Sequences: the layered ones of [`crate::plan_layers`] for each asked number of roots (with
//! the staircases per layer, then first), and
//! the heightmap search's ([`crate::plan_sequence`], the sum-of-costs high level). Each goes
//! through the action dependency graph (`macc_adg::build` under `Profile::Macc2020`) and the
//! makespan-first low level ([`crate::schedule`]), then, a few times, in the order its plan
//! does the block actions (when one robot could do them in that order); each plan is
//! checked by `macc_world::validate_in(Profile::Macc2020, …)`, and only valid plans compete
//! (ties: the earlier candidate). A sequence equal to an earlier candidate's is not planned
//! again.
//!
//! Then the best three distinct sequences that planned, each also in its critical-first order
//! ([`PlanningOrder::CriticalFirst`]), are planned under every other combination of visit
//! penalty and parked robots ([`PortfolioOptions::visit_penalties`],
//! [`PortfolioOptions::parked_robots`]), and a seeded local search moves single actions of
//! the best sequence ([`PolishOptions`]). Both stop at the portfolio's time limit, so on a
//! loaded machine fewer of them run: the plan is deterministic for a given amount of work,
//! and the work done within the budget depends on the machine.

use crate::Columns;
use crate::{
    CubeProblem, LayerOptions, LayerOutcome, Objective, ScheduleOptions, SequenceOptions,
    SequenceOutcome, StairTiming, plan_layers, plan_sequence, schedule,
};
use macc_adg::ActionGraph;
use macc_world::{Action, Block, BlockAction, Plan, Profile, World, validate_in};
use std::time::{Duration, Instant};

/// Which sequences and orders [`plan_makespan_first`] tries.
#[derive(Clone, Debug)]
pub struct PortfolioOptions {
    /// Roots per connected part of a layer, one layered sequence each (in order).
    pub layer_roots: Vec<usize>,
    /// The orders each sequence is planned in (each then reordered by its plans' times).
    pub orders: Vec<PlanningOrder>,
    /// The heightmap search, run after the layered sequences (`None`: not run).
    pub search: Option<SequenceOptions>,
    /// After a sequence's plan, how many times the sequence is put in the order of the plan's
    /// block actions and planned again (each plan competes; the planning order of the
    /// prioritized low level then follows the times the plan found).
    pub reorders: usize,
    /// `None`: every trip its own robot; `Some(n)`: at most `n` robots.
    pub robots: Option<usize>,
    /// The visit penalties of the low level ([`ScheduleOptions::visit_penalty`]): the first
    /// for every candidate, the others for the best few candidates afterwards
    /// ([`PolishOptions::rivals`]).
    pub visit_penalties: Vec<u32>,
    /// The parked robots of the low level ([`ScheduleOptions::parked_robots`]) for the best few
    /// candidates afterwards, with each visit penalty (every candidate is planned with 0).
    pub parked_robots: Vec<usize>,
    /// The low level's chained pick-ups ([`ScheduleOptions::chained_pickups`]) of every plan
    /// without parked robots.
    pub chained_pickups: usize,
    /// The local search over the best candidate's order, after the candidates.
    pub polish: PolishOptions,
    /// Wall-clock budget of the whole portfolio (the caller's deadline may cut it shorter):
    /// no candidate starts after it, and the one running stops at it.
    pub time_limit: Duration,
}

impl Default for PortfolioOptions {
    fn default() -> Self {
        Self {
            layer_roots: vec![1, 2, 4, 6],
            orders: vec![PlanningOrder::AsGiven],
            search: Some(SequenceOptions {
                time_limit: Duration::from_secs(3),
                ..SequenceOptions::default()
            }),
            reorders: 3,
            robots: None,
            visit_penalties: vec![crate::VISIT_PENALTY, 0, 1],
            parked_robots: vec![0, 4],
            chained_pickups: 3,
            polish: PolishOptions::default(),
            time_limit: Duration::from_secs(8),
        }
    }
}

/// What follows the candidates: the best few candidate sequences planned with the other visit
/// penalties and parked robots, then a local search over orders: moves of one action of the best
/// sequence to another place (within `window` places, drawn by a seeded generator), each
/// kept when the sequence stays executable by one robot in order and its plan is valid and no
/// worse by (makespan, sum of costs). The order decides the priorities of the low level and the
/// edges of the graph, so a move can let a robot go earlier or a scaffold cube come off sooner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PolishOptions {
    /// How many of the best distinct candidate sequences are planned again with the other
    /// visit penalties of [`PortfolioOptions::visit_penalties`], before the moves.
    pub rivals: usize,
    /// How many moves are tried (at most one evaluation each); 0: no local search.
    pub moves: usize,
    /// How many places one move may shift an action.
    pub window: usize,
    /// The seed of the move generator.
    pub seed: u64,
}

impl Default for PolishOptions {
    fn default() -> Self {
        Self {
            rivals: 3,
            moves: 150,
            window: 12,
            seed: 0x9e37_79b9_7f4a_7c15,
        }
    }
}

/// The order in which a sequence's actions go to the low level (its priorities).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlanningOrder {
    /// The sequence's own order.
    AsGiven,
    /// A topological order of its graph, the longest remaining chain of dependants first,
    /// kept executable by one robot (the module `order`).
    CriticalFirst,
}

impl std::fmt::Display for PlanningOrder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PlanningOrder::AsGiven => "as given",
            PlanningOrder::CriticalFirst => "critical first",
        })
    }
}

/// Where a candidate's sequence comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SequenceSource {
    /// [`crate::plan_layers`] with these options.
    Layers {
        /// Roots asked for per connected part of a layer.
        roots: usize,
        /// Where the staircases go.
        stairs: StairTiming,
    },
    /// [`crate::plan_sequence`].
    Search,
}

impl std::fmt::Display for SequenceSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SequenceSource::Layers { roots, stairs } => {
                let when = match stairs {
                    StairTiming::PerLayer => "per layer",
                    StairTiming::First => "first",
                };
                write!(f, "layers ({roots} roots, staircases {when})")
            }
            SequenceSource::Search => f.write_str("search"),
        }
    }
}

/// One candidate's outcome.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CandidateOutcome {
    /// The sequence's source.
    pub source: SequenceSource,
    /// The order it was first planned in.
    pub order: PlanningOrder,
    /// How many times the sequence was put in its plan's time order.
    pub reorders: usize,
    /// `(makespan, sum of costs)` of a valid plan, or why there is none.
    pub result: Result<(usize, u64), String>,
}

/// Seconds spent per stage over all candidates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageSeconds {
    /// Making sequences.
    pub high_level: f64,
    /// Building their graphs.
    pub interface: f64,
    /// Scheduling them, and validating the plans.
    pub low_level: f64,
}

/// The chosen candidate.
#[derive(Clone, Debug)]
pub struct Chosen {
    /// Its sequence.
    pub actions: Vec<BlockAction>,
    /// Its graph.
    pub graph: ActionGraph,
    /// Its plan (valid under `macc2020`).
    pub plan: Plan,
    /// Where its sequence comes from.
    pub source: SequenceSource,
    /// The order its sequence was first planned in.
    pub order: PlanningOrder,
    /// Its makespan.
    pub makespan: usize,
    /// Its sum of costs (`macc2020` convention).
    pub sum_of_costs: u64,
    /// How many times its sequence was put in a plan's time order.
    pub reorders: usize,
    /// How many moves of the local search ([`PolishOptions`]) improved it.
    pub polished: usize,
    /// The low level's visit penalty of its plan ([`ScheduleOptions::visit_penalty`]).
    pub visit_penalty: u32,
    /// The low level's parked robots of its plan ([`ScheduleOptions::parked_robots`]).
    pub parked_robots: usize,
    /// Expansions of the heightmap search, when it ran.
    pub expansions: Option<usize>,
    /// Every candidate, in the order they ran.
    pub candidates: Vec<CandidateOutcome>,
    /// Time per stage.
    pub seconds: StageSeconds,
}

/// Why no candidate gave a plan.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PortfolioError {
    /// The goal is infeasible (the heightmap search proves it).
    #[error("{reason}")]
    Infeasible {
        /// Why, in words.
        reason: String,
    },
    /// The deadline passed before any valid plan.
    #[error("time limit reached before any valid plan ({0})")]
    TimeLimit(String),
    /// Every candidate failed.
    #[error("no candidate gave a valid plan ({0})")]
    NoPlan(String),
}

/// Plans `problem` makespan first (module docs), by `deadline`.
pub fn plan_makespan_first(
    problem: &CubeProblem,
    options: &PortfolioOptions,
    deadline: Instant,
) -> Result<Chosen, PortfolioError> {
    let cols = &problem.columns;
    let deadline = deadline.min(Instant::now() + options.time_limit);
    let mut seconds = StageSeconds::default();
    let mut candidates = Vec::new();
    let mut best: Option<Chosen> = None;
    // Sequences planned already (a layered sequence whose staircases cannot go first is the
    // same as the one with staircases per layer).
    let mut seen: Vec<Vec<BlockAction>> = Vec::new();
    let mut expansions = None;
    let penalty = options
        .visit_penalties
        .first()
        .copied()
        .unwrap_or(crate::VISIT_PENALTY);
    // Every sequence that planned.
    let mut planned: Vec<Planned> = Vec::new();
    let mut sources: Vec<SequenceSource> = options
        .layer_roots
        .iter()
        .flat_map(|&roots| {
            [StairTiming::PerLayer, StairTiming::First]
                .map(|stairs| SequenceSource::Layers { roots, stairs })
        })
        .collect();
    if options.search.is_some() {
        sources.push(SequenceSource::Search);
    }
    for source in sources {
        if Instant::now() >= deadline {
            break;
        }
        let t0 = Instant::now();
        let sequence = match source {
            SequenceSource::Layers { roots, stairs } => {
                match plan_layers(cols, &problem.goal, LayerOptions { roots, stairs }) {
                    LayerOutcome::Solved(actions) => Ok(actions),
                    LayerOutcome::Stuck { column, level } => {
                        let (x, y) = cols.xy(column);
                        Err(format!(
                            "no robot can handle the cube at ({x}, {y}, {level})"
                        ))
                    }
                }
            }
            SequenceSource::Search => {
                let mut search = options.search.clone().unwrap_or_default();
                let left = deadline.saturating_duration_since(Instant::now());
                search.time_limit = search.time_limit.min(left);
                match plan_sequence(cols, &problem.goal, &search) {
                    SequenceOutcome::Solved(s) => {
                        expansions = Some(s.expansions);
                        Ok(s.actions)
                    }
                    SequenceOutcome::Infeasible { reason } => {
                        return Err(PortfolioError::Infeasible { reason });
                    }
                    SequenceOutcome::OutOfBudget { expansions, reason } => Err(format!(
                        "no sequence after {expansions} expansions ({reason})"
                    )),
                }
            }
        };
        seconds.high_level += t0.elapsed().as_secs_f64();
        let actions = match sequence {
            Ok(a) if seen.contains(&a) => {
                candidates.push(CandidateOutcome {
                    source,
                    order: PlanningOrder::AsGiven,
                    reorders: 0,
                    result: Err("the same sequence as an earlier candidate".to_string()),
                });
                continue;
            }
            Ok(a) => a,
            Err(reason) => {
                candidates.push(CandidateOutcome {
                    source,
                    order: PlanningOrder::AsGiven,
                    reorders: 0,
                    result: Err(reason),
                });
                continue;
            }
        };
        seen.push(actions.clone());
        let mut variants: Vec<(PlanningOrder, Vec<BlockAction>)> = Vec::new();
        for &order in &options.orders {
            let variant = match order {
                PlanningOrder::AsGiven => Ok(actions.clone()),
                PlanningOrder::CriticalFirst => {
                    let t1 = Instant::now();
                    let graph = crate::action_graph(&World::empty(cols.dims()), &actions);
                    seconds.interface += t1.elapsed().as_secs_f64();
                    match graph {
                        Ok(graph) => crate::order::critical_first(cols, &graph)
                            .ok_or_else(|| "no critical-first order".to_string()),
                        Err(e) => Err(e.to_string()),
                    }
                }
            };
            match variant {
                Ok(v) if variants.iter().any(|(_, w)| *w == v) => {
                    candidates.push(CandidateOutcome {
                        source,
                        order,
                        reorders: 0,
                        result: Err("the same order as an earlier candidate".to_string()),
                    })
                }
                Ok(v) => variants.push((order, v)),
                Err(reason) => candidates.push(CandidateOutcome {
                    source,
                    order,
                    reorders: 0,
                    result: Err(reason),
                }),
            }
        }
        for (order, mut actions) in variants {
            for reorders in 0..=options.reorders {
                let evaluated = evaluate(
                    problem,
                    &actions,
                    &makespan_first(options, penalty, 0),
                    deadline,
                    &mut seconds,
                );
                candidates.push(CandidateOutcome {
                    source,
                    order,
                    reorders,
                    result: evaluated
                        .as_ref()
                        .map(|(_, _, m, s)| (*m, *s))
                        .map_err(Clone::clone),
                });
                let Ok((graph, plan, makespan, soc)) = evaluated else {
                    break;
                };
                planned.push(((makespan, soc), (source, order, reorders), actions.clone()));
                let next = time_order(cols, &plan);
                let better = best
                    .as_ref()
                    .is_none_or(|b| (makespan, soc) < (b.makespan, b.sum_of_costs));
                if better {
                    best = Some(Chosen {
                        actions: actions.clone(),
                        graph,
                        plan,
                        makespan,
                        sum_of_costs: soc,
                        source,
                        order,
                        reorders,
                        polished: 0,
                        visit_penalty: penalty,
                        parked_robots: 0,
                        expansions: None,
                        candidates: Vec::new(),
                        seconds,
                    });
                }
                if Instant::now() >= deadline
                    || next == actions
                    || !crate::layers::is_executable_in_order(cols, &next)
                {
                    break;
                }
                actions = next;
            }
        }
    }
    let reasons = || {
        candidates
            .iter()
            .filter_map(|c| {
                c.result
                    .as_ref()
                    .err()
                    .map(|e| format!("{}: {e}", c.source))
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    if let Some(chosen) = best.as_mut() {
        rivals(problem, options, deadline, planned, chosen, &mut seconds);
        polish(problem, options, deadline, chosen, &mut seconds);
    }
    match best {
        Some(mut chosen) => {
            chosen.expansions = expansions;
            chosen.seconds = seconds;
            chosen.candidates = candidates;
            Ok(chosen)
        }
        None if Instant::now() >= deadline => Err(PortfolioError::TimeLimit(reasons())),
        None => Err(PortfolioError::NoPlan(reasons())),
    }
}

/// A sequence that planned: its `(makespan, sum of costs)`, source, order and reorders, and
/// actions.
type Planned = (
    (usize, u64),
    (SequenceSource, PlanningOrder, usize),
    Vec<BlockAction>,
);

/// The best [`PolishOptions::rivals`] distinct sequences of `planned` under the other visit
/// penalties; `chosen` becomes any better plan.
fn rivals(
    problem: &CubeProblem,
    options: &PortfolioOptions,
    deadline: Instant,
    mut planned: Vec<Planned>,
    chosen: &mut Chosen,
    seconds: &mut StageSeconds,
) {
    // Stable: ties keep the candidates' order.
    planned.sort_by_key(|(figures, _, _)| *figures);
    let mut distinct: Vec<((SequenceSource, PlanningOrder, usize), Vec<BlockAction>)> = Vec::new();
    for (_, source, actions) in planned {
        if distinct.len() < options.polish.rivals && !distinct.iter().any(|(_, a)| *a == actions) {
            distinct.push((source, actions));
        }
    }
    // Each with its critical-first order too (when it differs), as a rival of its own.
    let firsts: Vec<((SequenceSource, PlanningOrder, usize), Vec<BlockAction>)> = distinct
        .iter()
        .filter(|((_, order, _), _)| *order != PlanningOrder::CriticalFirst)
        .filter_map(|((source, _, _), actions)| {
            let graph = crate::action_graph(&World::empty(problem.columns.dims()), actions).ok()?;
            let first = crate::order::critical_first(&problem.columns, &graph)?;
            Some(((*source, PlanningOrder::CriticalFirst, 0), first))
        })
        .collect();
    let mut tried: Vec<Vec<BlockAction>> = Vec::new();
    for (key, actions) in firsts {
        if !distinct.iter().any(|(_, a)| *a == actions) && !tried.contains(&actions) {
            tried.push(actions.clone());
            distinct.push((key, actions));
        }
    }
    let first_penalty = options.visit_penalties.first().copied();
    // Every penalty without parking first, then with each parking.
    let settings = options.parked_robots.iter().flat_map(|&parked| {
        options
            .visit_penalties
            .iter()
            .map(move |&penalty| (penalty, parked))
    });
    for (penalty, parked) in settings {
        for ((source, order, reorders), actions) in &distinct {
            let planned_already = *order != PlanningOrder::CriticalFirst || *reorders > 0;
            if Some(penalty) == first_penalty && parked == 0 && planned_already {
                continue;
            }
            if Instant::now() >= deadline {
                return;
            }
            let Ok((graph, plan, makespan, soc)) = evaluate(
                problem,
                actions,
                &makespan_first(options, penalty, parked),
                deadline,
                seconds,
            ) else {
                continue;
            };
            if (makespan, soc) < (chosen.makespan, chosen.sum_of_costs) {
                chosen.actions = actions.clone();
                chosen.source = *source;
                chosen.order = *order;
                chosen.reorders = *reorders;
                chosen.graph = graph;
                chosen.plan = plan;
                chosen.makespan = makespan;
                chosen.sum_of_costs = soc;
                chosen.visit_penalty = penalty;
                chosen.parked_robots = parked;
            }
        }
    }
}

/// The local search of [`PolishOptions`] from `chosen`, which it replaces by every accepted
/// sequence (counted in `polished`).
fn polish(
    problem: &CubeProblem,
    options: &PortfolioOptions,
    deadline: Instant,
    chosen: &mut Chosen,
    seconds: &mut StageSeconds,
) {
    let cols = &problem.columns;
    let n = chosen.actions.len();
    let window = options.polish.window.max(1);
    if n < 2 {
        return;
    }
    let mut state = options.polish.seed | 1;
    let mut draw = |bound: usize| -> usize {
        // xorshift64*
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 33) as usize % bound
    };
    for _ in 0..options.polish.moves {
        if Instant::now() >= deadline {
            break;
        }
        let from = draw(n);
        let lo = from.saturating_sub(window);
        let hi = (from + window).min(n - 1);
        let to = lo + draw(hi - lo + 1);
        if to == from {
            continue;
        }
        let mut actions = chosen.actions.clone();
        let a = actions.remove(from);
        actions.insert(to, a);
        if !crate::layers::is_executable_in_order(cols, &actions) {
            continue;
        }
        let Ok((graph, plan, makespan, soc)) = evaluate(
            problem,
            &actions,
            &makespan_first(options, chosen.visit_penalty, chosen.parked_robots),
            deadline,
            seconds,
        ) else {
            continue;
        };
        if (makespan, soc) <= (chosen.makespan, chosen.sum_of_costs) {
            if (makespan, soc) < (chosen.makespan, chosen.sum_of_costs) {
                chosen.polished += 1;
            }
            chosen.actions = actions;
            chosen.graph = graph;
            chosen.plan = plan;
            chosen.makespan = makespan;
            chosen.sum_of_costs = soc;
        }
    }
}

/// The makespan-first low level's options for the portfolio's fleet and chained pick-ups,
/// with `visit_penalty` and `parked_robots` (chained pick-ups are off when robots park).
fn makespan_first(
    options: &PortfolioOptions,
    visit_penalty: u32,
    parked_robots: usize,
) -> ScheduleOptions {
    ScheduleOptions {
        robots: options.robots,
        objective: Objective::MakespanThenSumOfCosts,
        lookahead: 1,
        visit_penalty,
        parked_robots,
        chained_pickups: if parked_robots == 0 {
            options.chained_pickups
        } else {
            0
        },
    }
}

/// The graph, plan, makespan and sum of costs of one sequence scheduled with `given` (the plan
/// validated), or why there is none; the time spent goes to `seconds`.
fn evaluate(
    problem: &CubeProblem,
    actions: &[BlockAction],
    given: &ScheduleOptions,
    deadline: Instant,
    seconds: &mut StageSeconds,
) -> Result<(ActionGraph, Plan, usize, u64), String> {
    let cols = &problem.columns;
    let start = World::empty(cols.dims());
    let goal: Vec<Block> = (0..cols.len())
        .flat_map(|c| (0..problem.goal[c]).map(move |z| cols.cube(c, z)))
        .collect();
    let t1 = Instant::now();
    let graph = crate::action_graph(&start, actions);
    seconds.interface += t1.elapsed().as_secs_f64();
    let graph = graph.map_err(|e| e.to_string())?;
    let t2 = Instant::now();
    let result = schedule(cols, &graph, given, deadline)
        .map_err(|e| e.to_string())
        .and_then(|plan| {
            validate_in(Profile::Macc2020, &start, &goal, &plan)
                .map(|r| (plan, r.makespan, r.sum_of_costs))
                .map_err(|v| format!("invalid plan: {v}"))
        });
    seconds.low_level += t2.elapsed().as_secs_f64();
    let (plan, makespan, soc) = result?;
    Ok((graph, plan, makespan, soc))
}

/// The block actions of `plan` in the order they happen (same step: robot order), as abstract
/// actions of a sequence.
fn time_order(cols: &Columns, plan: &Plan) -> Vec<BlockAction> {
    let mut timed: Vec<(usize, usize, BlockAction)> = Vec::new();
    for (r, robot) in plan.robots.iter().enumerate() {
        for (step, action) in robot.actions.iter().enumerate() {
            let block = match action {
                Action::Place(b) => BlockAction::Add(*b),
                Action::Pickup(b) => BlockAction::Remove(*b),
                _ => continue,
            };
            let c = block.block().centre;
            let cube = cols.cube(cols.index(c.x, c.y), c.z as u8);
            let block = match block {
                BlockAction::Add(_) => BlockAction::Add(cube),
                BlockAction::Remove(_) => BlockAction::Remove(cube),
            };
            timed.push((step, r, block));
        }
    }
    timed.sort_by_key(|&(step, r, _)| (step, r));
    timed.into_iter().map(|(_, _, a)| a).collect()
}
