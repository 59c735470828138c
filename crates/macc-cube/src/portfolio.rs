//! The makespan-first planner: a deterministic portfolio of sequences and low-level orders,
//! the best validated plan by (makespan, sum of costs) kept.
//!
//! Sequences: the layered ones of [`crate::plan_layers`] for each asked number of roots, and
//! the heightmap search's ([`crate::plan_sequence`], the sum-of-costs high level). Each goes
//! through the action dependency graph (`macc_adg::build` under `Profile::Macc2020`) and the
//! makespan-first low level ([`crate::schedule`]) with each asked lookahead; each plan is
//! checked by `macc_world::validate_in(Profile::Macc2020, …)`, and only valid plans compete
//! (ties: the earlier candidate).

use crate::{
    CubeProblem, LayerOptions, LayerOutcome, Objective, ScheduleOptions, SequenceOptions,
    SequenceOutcome, plan_layers, plan_sequence, schedule,
};
use macc_adg::ActionGraph;
use macc_world::{Block, BlockAction, Plan, Profile, World, validate_in};
use std::time::{Duration, Instant};

/// Which sequences and orders [`plan_makespan_first`] tries.
#[derive(Clone, Debug)]
pub struct PortfolioOptions {
    /// Roots per connected part of a layer, one layered sequence each (in order).
    pub layer_roots: Vec<usize>,
    /// The heightmap search, run after the layered sequences (`None`: not run).
    pub search: Option<SequenceOptions>,
    /// The low level's lookaheads, one plan per sequence each (in order).
    pub lookaheads: Vec<usize>,
    /// `None`: every trip its own robot; `Some(n)`: at most `n` robots.
    pub robots: Option<usize>,
}

impl Default for PortfolioOptions {
    fn default() -> Self {
        Self {
            layer_roots: vec![1, 2, 4],
            search: Some(SequenceOptions {
                time_limit: Duration::from_secs(3),
                ..SequenceOptions::default()
            }),
            lookaheads: vec![1, 24],
            robots: None,
        }
    }
}

/// Where a candidate's sequence comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SequenceSource {
    /// [`crate::plan_layers`] with this many roots per part.
    Layers {
        /// Roots asked for per connected part of a layer.
        roots: usize,
    },
    /// [`crate::plan_sequence`].
    Search,
}

impl std::fmt::Display for SequenceSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SequenceSource::Layers { roots } => write!(f, "layers ({roots} roots)"),
            SequenceSource::Search => f.write_str("search"),
        }
    }
}

/// One candidate's outcome.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CandidateOutcome {
    /// The sequence's source.
    pub source: SequenceSource,
    /// The low level's lookahead (`None` when no sequence reached the low level).
    pub lookahead: Option<usize>,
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
    /// Its lookahead.
    pub lookahead: usize,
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
    let start = World::empty(cols.dims());
    let goal: Vec<Block> = (0..cols.len())
        .flat_map(|c| (0..problem.goal[c]).map(move |z| cols.cube(c, z)))
        .collect();
    let mut seconds = StageSeconds::default();
    let mut candidates = Vec::new();
    let mut best: Option<Chosen> = None;
    let mut expansions = None;
    let mut sources: Vec<SequenceSource> = options
        .layer_roots
        .iter()
        .map(|&roots| SequenceSource::Layers { roots })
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
            SequenceSource::Layers { roots } => {
                match plan_layers(cols, &problem.goal, LayerOptions { roots }) {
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
            Ok(a) => a,
            Err(reason) => {
                candidates.push(CandidateOutcome {
                    source,
                    lookahead: None,
                    result: Err(reason),
                });
                continue;
            }
        };
        let t1 = Instant::now();
        let graph = macc_adg::build(
            &start,
            &actions,
            &macc_adg::AdgOptions {
                profile: Profile::Macc2020,
                ..macc_adg::AdgOptions::default()
            },
        );
        seconds.interface += t1.elapsed().as_secs_f64();
        let graph = match graph {
            Ok(g) => g,
            Err(e) => {
                candidates.push(CandidateOutcome {
                    source,
                    lookahead: None,
                    result: Err(e.to_string()),
                });
                continue;
            }
        };
        for &lookahead in &options.lookaheads {
            let t2 = Instant::now();
            let given = ScheduleOptions {
                robots: options.robots,
                objective: Objective::MakespanThenSumOfCosts,
                lookahead,
            };
            let result = schedule(cols, &graph, &given, deadline)
                .map_err(|e| e.to_string())
                .and_then(|plan| {
                    validate_in(Profile::Macc2020, &start, &goal, &plan)
                        .map(|r| (plan, r.makespan, r.sum_of_costs))
                        .map_err(|v| format!("invalid plan: {v}"))
                });
            seconds.low_level += t2.elapsed().as_secs_f64();
            let outcome = CandidateOutcome {
                source,
                lookahead: Some(lookahead),
                result: result
                    .as_ref()
                    .map(|(_, m, s)| (*m, *s))
                    .map_err(Clone::clone),
            };
            candidates.push(outcome);
            if let Ok((plan, makespan, soc)) = result {
                let better = best.as_ref().is_none_or(|b| {
                    let bm = b.plan.makespan();
                    let bs = Profile::Macc2020.sum_of_costs(&b.plan);
                    (makespan, soc) < (bm, bs)
                });
                if better {
                    best = Some(Chosen {
                        actions: actions.clone(),
                        graph: graph.clone(),
                        plan,
                        source,
                        lookahead,
                        expansions: None,
                        candidates: Vec::new(),
                        seconds,
                    });
                }
            }
            if Instant::now() >= deadline {
                break;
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
