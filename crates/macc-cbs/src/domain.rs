//! The contract between the CBS engine and a planning domain.

use std::fmt::Debug;
use std::hash::Hash;

use crate::search::config::SymmetryReasoning;

/// A discrete time step. Every transition of every agent takes exactly one time step.
pub type Time = u64;
/// The cost of a transition or of a path.
pub type Cost = u64;
/// The index of an agent, `0..Domain::num_agents()`.
pub type AgentId = usize;

/// The plan of one agent: its state at every time step from `start_time` to its arrival.
///
/// `states[i]` is the state at time `start_time + i`; the last state is the accepted goal.
/// What the agent does before `start_time` and after its arrival is for the domain to say
/// (the classic MAPF domain keeps it at its last state forever).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Path<S> {
    /// The time of `states[0]`.
    pub start_time: Time,
    /// One state per time step; never empty.
    pub states: Vec<S>,
    /// The sum of the transition costs along the path.
    pub cost: Cost,
}

impl<S> Path<S> {
    /// The time of the last state (the arrival time at the goal).
    pub fn end_time(&self) -> Time {
        self.start_time + self.states.len() as Time - 1
    }

    /// The state at `time`: `None` before `start_time`, the last state after the arrival.
    pub fn state_at(&self, time: Time) -> Option<&S> {
        if time < self.start_time {
            return None;
        }
        let i = (time - self.start_time) as usize;
        self.states.get(i).or_else(|| self.states.last())
    }
}

/// A domain's answer to a hook it does not provide: the engine then does without the reasoning
/// that needs it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unsupported;

/// What the engine shows a domain about the node being expanded when it asks for a symmetry
/// conflict ([`Domain::symmetry_conflict`]): the joint plan and each agent's constraints.
pub struct NodeView<'a, S, C> {
    paths: &'a [&'a Path<S>],
    constraints: &'a dyn Fn(AgentId) -> Vec<C>,
}

impl<S, C> Debug for NodeView<'_, S, C> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NodeView")
            .field("agents", &self.paths.len())
            .finish_non_exhaustive()
    }
}

impl<'a, S, C> NodeView<'a, S, C> {
    /// A view of the joint plan `paths` whose agents' constraints `constraints` lists.
    pub fn new(paths: &'a [&'a Path<S>], constraints: &'a dyn Fn(AgentId) -> Vec<C>) -> Self {
        NodeView { paths, constraints }
    }

    /// The path of `agent` in the node's joint plan.
    pub fn path(&self, agent: AgentId) -> &'a Path<S> {
        self.paths[agent]
    }

    /// The joint plan (`paths()[a]` is agent `a`'s path).
    pub fn paths(&self) -> &'a [&'a Path<S>] {
        self.paths
    }

    /// The constraints of `agent` at the node, root first.
    pub fn constraints(&self, agent: AgentId) -> Vec<C> {
        (self.constraints)(agent)
    }
}

/// How the conflicts of a joint plan relate to the conflicts of its pairs of agents
/// ([`Domain::conflict_detection`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ConflictDetection {
    /// The conflicts of a joint plan are the domain's own business: the engine rescans the
    /// whole joint plan of every node (the default).
    #[default]
    Joint,
    /// [`Domain::conflicts`] reports exactly the conflicts that [`Domain::pair_conflicts`]
    /// reports over all pairs of agents, and each conflict involves just the two agents of its
    /// pair: the engine then keeps a node's conflicts as its parent's that do not involve the
    /// replanned agents, plus the pairwise conflicts of the replanned agents.
    Pairwise,
}

/// A planning domain: what the engine needs to know about the agents, their moves and their
/// conflicts.
///
/// # Contract
///
/// * **Time.** Agent `a` is at `start(a).0` at time `start(a).1` (different agents may start at
///   different times and states). Every transition goes from time `t` to `t + 1`. The start is
///   given, never checked against constraints: a domain must not produce constraints that forbid
///   an agent's own start.
/// * **Moves.** [`successors`](Domain::successors) lists the transitions physically possible from
///   `(state, time)` with their costs (waiting is just a successor equal to the state; it may cost
///   0). The engine drops those for which [`transition_allowed`](Domain::transition_allowed)
///   returns `false` under the agent's accumulated constraints.
/// * **Constraints** are the domain's own type: point, edge, interval or anything else. The engine
///   never looks inside one; it collects the constraints of an agent along the constraint tree
///   branch and hands them over as a slice, in the order they were added (root first). The slice is
///   a conjunction.
/// * **Goal.** [`is_goal`](Domain::is_goal) decides over `(state, time)` and the agent's constraints
///   whether the agent may end its plan there (e.g. "at my goal and no later constraint forbids
///   staying", or "back at the depot, my action done, and `time >= earliest_goal_time`").
/// * **Heuristic.** [`heuristic`](Domain::heuristic) is a lower bound on the remaining cost to an
///   accepted goal (`None` = no goal reachable from here, the node is pruned);
///   [`time_heuristic`](Domain::time_heuristic) a lower bound on the remaining time steps (only used
///   by [`Objective::MakespanThenSumOfCosts`](crate::Objective)). Both must be admissible for the
///   results to be optimal; consistency makes the low level faster (it reopens nodes otherwise).
/// * **Horizon.** [`horizon`](Domain::horizon) bounds the time of any state of the agent's path, so
///   that the low level terminates on an infinite (state, time) space. If no accepted goal is
///   reachable by then, the low level reports "no path" and the engine drops the branch (at the
///   root: the instance is infeasible). For the results to be optimal the horizon must be late
///   enough that some optimal path, if any path exists, arrives by it.
/// * **Conflicts.** [`conflicts`](Domain::conflicts) lists the conflicts of a joint plan, most
///   urgent first (the engine takes the first one unless it prioritises cardinal conflicts);
///   [`branches`](Domain::branches) lists, for one conflict, the constraints of each child of the
///   constraint tree. Each branch's constraints must forbid the current joint plan, and every
///   conflict-free joint plan must satisfy all constraints of at least one branch (otherwise
///   optimality is lost).
pub trait Domain {
    /// The state of one agent (without time).
    type State: Clone + Eq + Hash + Debug;
    /// A conflict between agents, as found by [`Domain::conflicts`].
    type Conflict: Clone + Debug;
    /// A constraint on one agent, as produced by [`Domain::branches`].
    type Constraint: Clone + Debug;
    /// A conflict avoidance table for low-level tie-breaking ([`Domain::conflict_table`]); `()`
    /// if the domain does not break ties by conflicts.
    type ConflictTable: Default;

    /// The number of agents.
    fn num_agents(&self) -> usize;

    /// The start state and the start time of `agent`.
    fn start(&self, agent: AgentId) -> (Self::State, Time);

    /// Appends to `out` the transitions from `state` at `time` to time `time + 1`, with their costs,
    /// in a fixed order (it is part of the deterministic tie-breaking).
    fn successors(
        &self,
        agent: AgentId,
        state: &Self::State,
        time: Time,
        out: &mut Vec<(Self::State, Cost)>,
    );

    /// Whether the transition `from` (at `time`) → `to` (at `time + 1`) is allowed under the
    /// agent's accumulated `constraints`.
    fn transition_allowed(
        &self,
        agent: AgentId,
        from: &Self::State,
        to: &Self::State,
        time: Time,
        constraints: &[Self::Constraint],
    ) -> bool;

    /// Whether `agent` may end its plan in `state` at `time` under its `constraints`.
    fn is_goal(
        &self,
        agent: AgentId,
        state: &Self::State,
        time: Time,
        constraints: &[Self::Constraint],
    ) -> bool;

    /// An admissible lower bound on the remaining cost from `(state, time)` to an accepted goal;
    /// `None` if no accepted goal is reachable.
    fn heuristic(&self, agent: AgentId, state: &Self::State, time: Time) -> Option<Cost>;

    /// An admissible lower bound on the number of time steps from `(state, time)` to an accepted
    /// goal. Used only under [`Objective::MakespanThenSumOfCosts`](crate::Objective).
    fn time_heuristic(&self, agent: AgentId, state: &Self::State, time: Time) -> Time {
        let _ = (agent, state, time);
        0
    }

    /// A time before which `agent` cannot end its plan under `constraints` (say, a later
    /// constraint on its goal), or `None` (the default). Giving it promises that from any
    /// `(state, time)` the remaining cost to an accepted goal is at least `end - time` (as when
    /// every step costs at least 1). The low level and the MDDs then raise the heuristic to it,
    /// which keeps it admissible and spares the plateau of states an agent would otherwise
    /// wander through before it may finish.
    fn earliest_end(&self, agent: AgentId, constraints: &[Self::Constraint]) -> Option<Time> {
        let _ = (agent, constraints);
        None
    }

    /// The latest time any state of `agent`'s path may have, given its `constraints`.
    fn horizon(&self, agent: AgentId, constraints: &[Self::Constraint]) -> Time;

    /// A time `T` from which on successors, costs, goal test, heuristic and the checks of these
    /// `constraints` no longer depend on time (only on state), or `None` (the default) if there is
    /// no such time.
    ///
    /// When given, the low level under [`Objective::SumOfCosts`](crate::Objective) detects
    /// duplicates on the state alone from `T` on (keeping the cheapest, then earliest, visit).
    /// This is exact as long as the horizon is not what stops an optimal path that waits less.
    fn time_independent_after(
        &self,
        agent: AgentId,
        constraints: &[Self::Constraint],
    ) -> Option<Time> {
        let _ = (agent, constraints);
        None
    }

    /// Appends to `out` the conflicts of the joint plan `paths` (`paths[a]` is agent `a`'s plan),
    /// most urgent first. An empty result means the joint plan is a solution.
    fn conflicts(&self, paths: &[&Path<Self::State>], out: &mut Vec<Self::Conflict>);

    /// The constraints of each child of the constraint tree that resolves `conflict`: one inner
    /// vector per child, each a list of `(agent, constraint)` to add (usually one).
    fn branches(&self, conflict: &Self::Conflict) -> Vec<Vec<(AgentId, Self::Constraint)>>;

    /// Builds, once per low-level search of `agent`, a conflict avoidance table over the other
    /// agents' current plans (`paths[b]` for `b != agent`; `paths` may be shorter than the number
    /// of agents while the root is being planned). The default builds nothing.
    fn conflict_table(&self, agent: AgentId, paths: &[&Path<Self::State>]) -> Self::ConflictTable {
        let _ = (agent, paths);
        Self::ConflictTable::default()
    }

    /// The number of conflicts the transition `from` (at `time`) → `to` has with the plans of
    /// `table`. Used only to break ties in the low level, so that it prefers paths that conflict
    /// less. The default counts nothing.
    fn transition_conflicts(
        &self,
        table: &Self::ConflictTable,
        from: &Self::State,
        to: &Self::State,
        time: Time,
    ) -> u32 {
        let _ = (table, from, to, time);
        0
    }

    /// The rank of `conflict` among conflicts of the same class (cardinal, semi-cardinal,
    /// non-cardinal): of two conflicts of one class, the engine splits the one of higher rank
    /// first, then the one the domain lists first. The default ranks all conflicts alike.
    fn conflict_rank(&self, conflict: &Self::Conflict) -> u32 {
        let _ = conflict;
        0
    }

    /// A symmetry conflict that resolves `conflict` of the node `node` in one split where the
    /// conflict itself would need many (a rectangle or a corridor conflict, per `reasoning`),
    /// or `None` (the default: no symmetry reasoning).
    ///
    /// The returned conflict's [`branches`](Domain::branches) must keep the contract of every
    /// conflict: each branch forbids the node's current joint plan, and every conflict-free
    /// joint plan that satisfies the node's constraints satisfies one branch. The engine
    /// classifies it with MDDs like any conflict and prefers it to `conflict`.
    fn symmetry_conflict(
        &self,
        conflict: &Self::Conflict,
        reasoning: SymmetryReasoning,
        node: &NodeView<'_, Self::State, Self::Constraint>,
    ) -> Option<Self::Conflict> {
        let _ = (conflict, reasoning, node);
        None
    }

    /// Whether the conflicts of a joint plan are those of its pairs of agents
    /// ([`ConflictDetection::Pairwise`], which needs [`pair_conflicts`](Domain::pair_conflicts)),
    /// so that the engine can update them incrementally. The default is
    /// [`ConflictDetection::Joint`].
    fn conflict_detection(&self) -> ConflictDetection {
        ConflictDetection::Joint
    }

    /// Appends to `out` the conflicts between agent `a` following `path_a` and agent `b`
    /// following `path_b`, as [`conflicts`](Domain::conflicts) would report them in a joint plan
    /// of just these two agents, or returns [`Unsupported`] (the default).
    ///
    /// The pairwise sub-problems of the dependency heuristics (DG and WDG,
    /// [`HighLevelHeuristic`](crate::HighLevelHeuristic)) need it; without it they fall back
    /// to the cardinal-conflict heuristic (CG).
    fn pair_conflicts(
        &self,
        a: AgentId,
        path_a: &Path<Self::State>,
        b: AgentId,
        path_b: &Path<Self::State>,
        out: &mut Vec<Self::Conflict>,
    ) -> Result<(), Unsupported> {
        let _ = (a, path_a, b, path_b, out);
        Err(Unsupported)
    }
}
