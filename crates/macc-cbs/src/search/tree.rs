//! The constraint tree: each node stores only what it adds to its parent (its constraints and
//! the paths it replanned), and the full joint plan and an agent's constraints are rebuilt by
//! walking up the parent chain. The memory the tree holds is accounted as nodes are added.

use std::rc::Rc;

use crate::domain::{AgentId, Cost, Domain, Path, Time};

/// No parent (the root).
pub(crate) const ROOT_PARENT: u32 = u32::MAX;

/// A path of one agent replanned at a node, with the low level's proven lower bound on its
/// cost under the node's constraints.
pub(crate) struct Replanned<S> {
    pub(crate) agent: AgentId,
    pub(crate) path: Rc<Path<S>>,
    pub(crate) lower_bound: Cost,
}

/// One node of the constraint tree.
pub(crate) struct Node<D: Domain> {
    pub(crate) parent: u32,
    /// The constraints this node adds to its parent's.
    pub(crate) added: Vec<(AgentId, D::Constraint)>,
    /// The paths that differ from the parent's.
    pub(crate) replanned: Vec<Replanned<D::State>>,
    /// The sum of costs.
    pub(crate) g: Cost,
    /// The sum of the agents' lower bounds (`g` in optimal search).
    pub(crate) lower_bound: Cost,
    /// The latest arrival.
    pub(crate) makespan: Time,
    /// The high-level heuristic (admissible).
    pub(crate) h: Cost,
    /// Whether `h` was computed for this node (else it is inherited from the parent).
    pub(crate) h_computed: bool,
    /// The number of conflicts of the joint plan.
    pub(crate) conflicts: u32,
}

/// The joint plan of a node, rebuilt from the tree.
pub(crate) struct JointPlan<S> {
    pub(crate) paths: Vec<Rc<Path<S>>>,
    pub(crate) lower_bounds: Vec<Cost>,
}

/// The constraint tree and its memory account.
pub(crate) struct Tree<D: Domain> {
    pub(crate) nodes: Vec<Node<D>>,
    /// Bytes held by the nodes, their constraints and the paths they own.
    pub(crate) bytes: u64,
}

impl<D: Domain> Tree<D> {
    pub(crate) fn new() -> Self {
        Tree {
            nodes: Vec::new(),
            bytes: 0,
        }
    }

    /// The bytes a path holds.
    pub(crate) fn path_bytes(path: &Path<D::State>) -> u64 {
        (size_of::<Path<D::State>>()
            + size_of::<Replanned<D::State>>()
            + 2 * size_of::<usize>()
            + path.states.len() * size_of::<D::State>()) as u64
    }

    fn node_bytes(node: &Node<D>) -> u64 {
        let own = size_of::<Node<D>>() + node.added.len() * size_of::<(AgentId, D::Constraint)>();
        own as u64
            + node
                .replanned
                .iter()
                .map(|r| Self::path_bytes(&r.path))
                .sum::<u64>()
    }

    /// Adds `node`; returns its id.
    pub(crate) fn push(&mut self, node: Node<D>) -> u32 {
        self.bytes += Self::node_bytes(&node);
        let id = self.nodes.len() as u32;
        self.nodes.push(node);
        id
    }

    /// Replaces or adds the replanned paths of node `id` (bypassing).
    pub(crate) fn adopt(&mut self, id: u32, replanned: Vec<Replanned<D::State>>) {
        for r in replanned {
            self.bytes += Self::path_bytes(&r.path);
            let node = &mut self.nodes[id as usize];
            if let Some(old) = node.replanned.iter_mut().find(|o| o.agent == r.agent) {
                *old = r;
            } else {
                node.replanned.push(r);
            }
        }
    }

    /// The joint plan of node `id` for `n` agents.
    pub(crate) fn joint_plan(&self, id: u32, n: usize) -> JointPlan<D::State> {
        let mut paths: Vec<Option<Rc<Path<D::State>>>> = vec![None; n];
        let mut lower_bounds = vec![0; n];
        let mut missing = n;
        let mut cur = id;
        while cur != ROOT_PARENT && missing > 0 {
            let node = &self.nodes[cur as usize];
            for r in &node.replanned {
                if paths[r.agent].is_none() {
                    paths[r.agent] = Some(Rc::clone(&r.path));
                    lower_bounds[r.agent] = r.lower_bound;
                    missing -= 1;
                }
            }
            cur = node.parent;
        }
        JointPlan {
            // The root plans every agent, so every slot is filled.
            paths: paths.into_iter().flatten().collect(),
            lower_bounds,
        }
    }

    /// The constraints of `agent` at node `id` (none for `None`), root first, followed by those
    /// of `extra`.
    pub(crate) fn constraints(
        &self,
        id: Option<u32>,
        agent: AgentId,
        extra: &[(AgentId, D::Constraint)],
    ) -> Vec<D::Constraint> {
        let mut chain = Vec::new();
        let mut cur = id.unwrap_or(ROOT_PARENT);
        while cur != ROOT_PARENT {
            let node = &self.nodes[cur as usize];
            if node.added.iter().any(|(a, _)| *a == agent) {
                chain.push(cur);
            }
            cur = node.parent;
        }
        let mut out = Vec::new();
        for &i in chain.iter().rev() {
            for (a, c) in &self.nodes[i as usize].added {
                if *a == agent {
                    out.push(c.clone());
                }
            }
        }
        for (a, c) in extra {
            if *a == agent {
                out.push(c.clone());
            }
        }
        out
    }

    /// The nearest node at or above `id` that adds constraints on `agent` (the root if none):
    /// two nodes with the same owner give `agent` the same constraints.
    pub(crate) fn owner(&self, id: u32, agent: AgentId) -> u32 {
        let mut cur = id;
        loop {
            let node = &self.nodes[cur as usize];
            if node.parent == ROOT_PARENT || node.added.iter().any(|(a, _)| *a == agent) {
                return cur;
            }
            cur = node.parent;
        }
    }
}
