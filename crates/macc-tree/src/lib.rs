//! # macc-tree — the tree-based TERMES planner
//!
//! The algorithm of Kumar, Jung & Koenig, *A Tree-Based Algorithm for Construction Robots*
//! (ICAPS 2014) for heightmap goals, plus a local search over spanning trees (the paper's
//! future work) and an independent checker of the paper's rules. The crate depends on no other
//! macc crate.
//!
//! ## What it takes
//! A [`Heightmap`]: a matrix of non-negative tower heights, `x` the row index and `y` the column
//! index, read from the project's `.txt` format with [`Heightmap::parse`] or
//! [`Heightmap::from_file`] (typed [`HeightmapError`]s name the file, the line and the problem;
//! parsing never panics). The world starts empty; blocks come from an unlimited reservoir.
//!
//! ## What it returns
//! [`plan`]`(goal, method, options) -> Result<TreePlan, TreeError>` gives a single-robot sequence
//! of [`Operation`]s — add a block on top of tower `(x, y)` or remove its top block — from the
//! empty world to the goal, with the numbers of additions and removals. Each operation names the
//! affected cell `(x, y, z)`: `z` is the tower's height before an addition, or its height minus one
//! before a removal, so it converts directly to an abstract ADD/REMOVE of a length-1 block at
//! `(x, y, z)`. Coordinates are those of the goal matrix and may lie **outside** it: like the paper,
//! the planner builds its ramps in the workspace matrix of Algorithm 1, which extends up to
//! `h − 1` cells beyond the goal around a tower of height `h` ([`TreePlan::workspace`] gives that
//! frame; every such cell is ground again at the end).
//!
//! The [`TreeMethod`]s are the paper's four — tower by tower ([`TreeMethod::Tbt`]), row by row
//! ([`TreeMethod::Rbr`]), minimum spanning tree ([`TreeMethod::Mst`]) and reweighted minimum
//! spanning tree ([`TreeMethod::Rmst`], Algorithm 7) — and [`TreeMethod::Search`], a simulated-
//! annealing local search over spanning trees started from the RMST tree, bounded by
//! [`SearchOptions`] (iterations, optional time limit) and deterministic for a given seed when the
//! iteration budget ends it.
//!
//! [`summarize`] plans, checks and returns the [`TreeSummary`] the `macc tree` command prints as
//! JSON (`method`, `additions`, `removals`, `operations`, `valid`).
//!
//! ## What it guarantees
//! - Every plan is valid under the paper's rules (Theorem 1): [`check_plan`] replays it on its own
//!   grid, sharing no code with the planner, and reports the first [`RuleViolation`] (step,
//!   operation, rule) if any. The tests run it, and the stricter [`check_plan_strict`] (the robot
//!   can also drive home after each operation), on every plan they make.
//! - Plans are deterministic: the same goal, method and options give the same operations.
//! - `TreeMethod::Search` never returns more operations than `TreeMethod::Rmst`.
//! - Planning is polynomial: the workspace has at most `(A + 2H)(B + 2H)` cells; a workspace over
//!   2^24 cells is refused with [`TreeError::TooLarge`].
//!
//! The rules the checker encodes are in the [`check`] module's documentation and in
//! `docs/tree-planner.md`.

#![warn(missing_docs)]

pub mod check;
mod events;
pub mod experiment;
mod heightmap;
mod markers;
mod search;
mod trees;
mod workspace;

use std::fmt;
use std::str::FromStr;
use std::time::Duration;

use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use check::{
    CheckReport, CheckedRules, Rule, RuleViolation, check_operations, check_plan, check_plan_strict,
};
pub use heightmap::{Heightmap, HeightmapError, ParseProblem};
pub use search::SearchStats;

use markers::{Tree, build_all_lists, variation};
use workspace::{NONE, Workspace};

/// How the spanning tree of the inner loop is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TreeMethod {
    /// Tower by tower: each tower alone, with a straight ramp of heights `h − 1, …, 1` towards the
    /// top of the workspace, built and taken down again (rows from the last one up, so the ramp only
    /// crosses unbuilt cells). Each tower is the inner loop on a path tree.
    Tbt,
    /// Row by row: each workspace row is a path hanging from `S` by its first cell.
    Rbr,
    /// Minimum spanning tree for edge weights `|Δheight|`, edges to `S` weighing 0.
    Mst,
    /// Reweighted minimum spanning tree (Algorithm 7).
    Rmst,
    /// Local search over spanning trees from the RMST tree (beyond the paper).
    Search,
}

impl TreeMethod {
    /// Every method, in the order of the paper's tables then the search.
    pub const ALL: [TreeMethod; 5] = [
        TreeMethod::Tbt,
        TreeMethod::Rbr,
        TreeMethod::Mst,
        TreeMethod::Rmst,
        TreeMethod::Search,
    ];

    /// The command-line name: `tbt`, `rbr`, `mst`, `rmst` or `search`.
    pub fn name(self) -> &'static str {
        match self {
            TreeMethod::Tbt => "tbt",
            TreeMethod::Rbr => "rbr",
            TreeMethod::Mst => "mst",
            TreeMethod::Rmst => "rmst",
            TreeMethod::Search => "search",
        }
    }
}

impl fmt::Display for TreeMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown method name.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error("unknown tree method `{0}` (expected tbt, rbr, mst, rmst or search)")]
pub struct UnknownMethod(pub String);

impl FromStr for TreeMethod {
    type Err = UnknownMethod;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        TreeMethod::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| UnknownMethod(s.to_owned()))
    }
}

/// Add or remove one block.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OpKind {
    /// Put a block on top of the tower.
    Add,
    /// Take the top block off the tower.
    Remove,
}

/// One block operation of a plan: the block at cell `(x, y, z)` is added or removed.
///
/// For [`OpKind::Add`], `z` is the tower's height before the addition; for [`OpKind::Remove`],
/// its height minus one before the removal (the level of the top block).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Operation {
    /// Add or remove.
    pub kind: OpKind,
    /// Row of the tower (goal coordinates; may be outside the goal matrix).
    pub x: i32,
    /// Column of the tower (goal coordinates; may be outside the goal matrix).
    pub y: i32,
    /// Level of the block added or removed.
    pub z: u32,
}

impl Operation {
    /// The affected cell `(x, y, z)`.
    pub fn cell(&self) -> (i32, i32, u32) {
        (self.x, self.y, self.z)
    }
}

impl fmt::Display for Operation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.kind {
            OpKind::Add => "add",
            OpKind::Remove => "remove",
        };
        write!(f, "{kind} ({}, {}, {})", self.x, self.y, self.z)
    }
}

/// Budget and schedule of [`TreeMethod::Search`]; ignored by the other methods.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchOptions {
    /// Moves proposed (the temperature schedule is spread over them).
    pub iterations: u64,
    /// Optional wall-clock limit; when it ends the search the result depends on the machine.
    pub time_limit: Option<Duration>,
    /// Seed of the search's random generator.
    pub seed: u64,
    /// Annealing temperature at the start, in block operations.
    pub initial_temperature: f64,
    /// Annealing temperature at the end.
    pub final_temperature: f64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        Self {
            iterations: 20_000,
            time_limit: None,
            seed: 0,
            initial_temperature: 2.0,
            final_temperature: 0.05,
        }
    }
}

/// Where the planner's workspace (Algorithm 1) lies in goal coordinates: rows
/// `origin_x .. origin_x + rows`, columns `origin_y .. origin_y + cols`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct WorkspaceFrame {
    /// Goal row of the workspace's first row (≤ 0 when the goal has towers).
    pub origin_x: i64,
    /// Goal column of the workspace's first column.
    pub origin_y: i64,
    /// Workspace rows.
    pub rows: usize,
    /// Workspace columns.
    pub cols: usize,
}

/// A plan: the operations in order, from the empty world to the goal.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TreePlan {
    /// The method that made it.
    pub method: TreeMethod,
    /// The operations, in execution order.
    pub operations: Vec<Operation>,
    /// Number of additions.
    pub additions: usize,
    /// Number of removals.
    pub removals: usize,
    /// The workspace the operations lie in.
    pub workspace: WorkspaceFrame,
    /// What the local search did (only for [`TreeMethod::Search`]).
    pub search: Option<SearchStats>,
}

impl TreePlan {
    /// Additions plus removals.
    pub fn total(&self) -> usize {
        self.additions + self.removals
    }

    /// The summary printed by `macc tree`, valid when `check` (the checker's verdict on this
    /// plan) passed.
    pub fn summary(&self, check: &Result<CheckReport, RuleViolation>) -> TreeSummary {
        let valid = check.is_ok();
        TreeSummary {
            method: self.method,
            additions: self.additions,
            removals: self.removals,
            operations: self.total(),
            valid,
        }
    }
}

/// What `macc tree HEIGHTMAP --method M --json` prints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TreeSummary {
    /// The method.
    pub method: TreeMethod,
    /// Number of additions.
    pub additions: usize,
    /// Number of removals.
    pub removals: usize,
    /// Additions plus removals.
    pub operations: usize,
    /// Whether the independent checker accepted the plan.
    pub valid: bool,
}

/// Why no plan was made.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum TreeError {
    /// The workspace would be too large (heights far beyond the matrix size).
    #[error("the workspace would have {rows} x {cols} cells, more than the planner accepts")]
    TooLarge {
        /// Workspace rows.
        rows: u64,
        /// Workspace columns.
        cols: u64,
    },
    /// An invariant of the paper's construction failed (a bug, never expected).
    #[error("internal error of the tree planner: {0}")]
    Internal(String),
}

/// Plans the construction of `goal` with `method`; `options` only matter for
/// [`TreeMethod::Search`].
pub fn plan(
    goal: &Heightmap,
    method: TreeMethod,
    options: &SearchOptions,
) -> Result<TreePlan, TreeError> {
    let ws = Workspace::new(goal)?;
    let mut operations = Vec::new();
    let mut search_stats = None;
    match method {
        TreeMethod::Tbt => tower_by_tower(&ws, goal, &mut operations)?,
        TreeMethod::Rbr => emit_tree(&ws, &trees::row_by_row(&ws), &mut operations)?,
        TreeMethod::Mst => emit_tree(&ws, &trees::minimum_spanning_tree(&ws), &mut operations)?,
        TreeMethod::Rmst => emit_tree(
            &ws,
            &trees::reweighted_minimum_spanning_tree(&ws),
            &mut operations,
        )?,
        TreeMethod::Search => {
            let start = trees::reweighted_minimum_spanning_tree(&ws);
            let (best, stats) = search::local_search(&ws, &start, options);
            emit_tree(&ws, &best, &mut operations)?;
            if operations.len() as u64 != stats.best_operations {
                return Err(TreeError::Internal(format!(
                    "search expected {} operations, the plan has {}",
                    stats.best_operations,
                    operations.len()
                )));
            }
            search_stats = Some(stats);
        }
    }
    let additions = operations.iter().filter(|o| o.kind == OpKind::Add).count();
    Ok(TreePlan {
        method,
        removals: operations.len() - additions,
        additions,
        operations,
        workspace: WorkspaceFrame {
            origin_x: ws.origin_x,
            origin_y: ws.origin_y,
            rows: ws.rows,
            cols: ws.cols,
        },
        search: search_stats,
    })
}

/// Plans with `method`, checks the plan with [`check_plan`] and returns the CLI summary.
pub fn summarize(
    goal: &Heightmap,
    method: TreeMethod,
    options: &SearchOptions,
) -> Result<TreeSummary, TreeError> {
    let plan = plan(goal, method, options)?;
    let check = check_plan(goal, &plan);
    Ok(plan.summary(&check))
}

/// Runs the inner loop on `tree` and appends its operations in goal coordinates.
fn emit_tree(ws: &Workspace, tree: &Tree, out: &mut Vec<Operation>) -> Result<(), TreeError> {
    emit_tree_with(ws, tree, &ws.heights, out)
}

fn emit_tree_with(
    ws: &Workspace,
    tree: &Tree,
    heights: &[u32],
    out: &mut Vec<Operation>,
) -> Result<(), TreeError> {
    let lists = build_all_lists(tree, heights);
    let expected: u64 = lists.iter().map(|l| variation(l)).sum();
    let before = out.len();
    events::generate_plan(tree, &lists, |node, kind, z| {
        let (x, y) = ws.goal_xy(node);
        out.push(Operation {
            kind,
            // Workspaces are capped at 2^24 cells, so coordinates fit.
            x: x as i32,
            y: y as i32,
            z,
        });
    })?;
    let made = (out.len() - before) as u64;
    if made != expected {
        return Err(TreeError::Internal(format!(
            "the marker lists call for {expected} operations, the event trees made {made}"
        )));
    }
    Ok(())
}

/// Tower by tower: towers in decreasing row order (the last goal row first), left to right; each
/// is built by the inner loop on the path tree `S → (0, c) → (1, c) → … → (r, c)` of its workspace
/// column, where every other node has height 0 — a ramp `1, 2, …, h − 1` in the cells above the
/// tower, put up and taken down again, `h²` operations per tower. The cells above a tower are not
/// built yet when it is its turn, so each sub-plan starts from ground there.
fn tower_by_tower(
    ws: &Workspace,
    goal: &Heightmap,
    out: &mut Vec<Operation>,
) -> Result<(), TreeError> {
    let mut heights = vec![0; ws.nodes()];
    for x in (0..goal.rows()).rev() {
        for y in 0..goal.cols() {
            let h = goal.get(x, y).unwrap_or(0);
            if h == 0 {
                continue;
            }
            let r = (x as i64 - ws.origin_x) as usize;
            let c = (y as i64 - ws.origin_y) as usize;
            let mut parent = vec![NONE; ws.nodes()];
            parent[ws.node(0, c) as usize] = ws.reservoir();
            for row in 1..=r {
                parent[ws.node(row, c) as usize] = ws.node(row - 1, c);
            }
            let tree = Tree::from_parents(ws.reservoir(), parent);
            let tower = ws.node(r, c) as usize;
            heights[tower] = h;
            emit_tree_with(ws, &tree, &heights, out)?;
            heights[tower] = 0;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_plans(goal: &Heightmap) -> Vec<TreePlan> {
        let options = SearchOptions {
            iterations: 2_000,
            ..SearchOptions::default()
        };
        TreeMethod::ALL
            .iter()
            .map(|&m| plan(goal, m, &options).unwrap())
            .collect()
    }

    #[test]
    fn every_method_builds_the_castle() {
        let goal = Heightmap::parse(
            "0 0 0 0 0 0\n0 3 1 1 3 0\n0 1 0 0 1 0\n0 1 0 0 1 0\n0 3 1 1 3 0\n0 0 0 0 0 0\n",
        )
        .unwrap();
        for plan in all_plans(&goal) {
            let report =
                check_plan_strict(&goal, &plan).unwrap_or_else(|e| panic!("{}: {e}", plan.method));
            assert_eq!(report.additions, plan.additions);
            assert_eq!(plan.additions - plan.removals, 20, "{}", plan.method);
        }
    }

    #[test]
    fn tower_by_tower_costs_h_squared_per_tower() {
        let goal = Heightmap::parse("4 0 2\n0 3 0\n").unwrap();
        let plan = plan(&goal, TreeMethod::Tbt, &SearchOptions::default()).unwrap();
        assert_eq!(plan.total(), 16 + 4 + 9);
        check_plan_strict(&goal, &plan).unwrap();
    }

    #[test]
    fn single_tower_needs_a_ramp_outside_the_goal() {
        let goal = Heightmap::parse("3\n").unwrap();
        for plan in all_plans(&goal) {
            // Tower 3 plus a ramp 1, 2 built and removed: 3 + 2 * 3.
            assert_eq!(plan.total(), 9, "{}", plan.method);
            let report = check_plan(&goal, &plan).unwrap();
            assert!(!report.within_goal);
            assert_eq!(plan.workspace.origin_x, -2);
        }
    }

    #[test]
    fn empty_goal_gives_empty_plans() {
        for text in ["0\n", "0 0 0\n0 0 0\n0 0 0\n0 0 0\n"] {
            let goal = Heightmap::parse(text).unwrap();
            for plan in all_plans(&goal) {
                assert!(plan.operations.is_empty());
                check_plan_strict(&goal, &plan).unwrap();
            }
        }
    }

    #[test]
    fn summary_serializes_with_the_cli_keys() {
        let goal = Heightmap::parse("1 2\n0 1\n").unwrap();
        let summary = summarize(&goal, TreeMethod::Rmst, &SearchOptions::default()).unwrap();
        assert!(summary.valid);
        assert_eq!(summary.operations, summary.additions + summary.removals);
        let json = serde_json::to_value(summary).unwrap();
        let mut keys: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        keys.sort_unstable();
        assert_eq!(
            keys,
            ["additions", "method", "operations", "removals", "valid"]
        );
        assert_eq!(json["method"], "rmst");
    }

    #[test]
    fn method_names_round_trip() {
        for m in TreeMethod::ALL {
            assert_eq!(m.name().parse::<TreeMethod>().unwrap(), m);
            assert_eq!(serde_json::to_value(m).unwrap(), m.name());
        }
        assert!("RMST".parse::<TreeMethod>().is_ok());
        assert_eq!(
            "dfs".parse::<TreeMethod>().unwrap_err().to_string(),
            "unknown tree method `dfs` (expected tbt, rbr, mst, rmst or search)"
        );
    }

    #[test]
    fn search_respects_a_time_limit_and_refuses_huge_workspaces() {
        let goal = Heightmap::parse("3 0 2\n0 4 0\n").unwrap();
        let options = SearchOptions {
            time_limit: Some(Duration::ZERO),
            ..SearchOptions::default()
        };
        let searched = plan(&goal, TreeMethod::Search, &options).unwrap();
        let stats = searched.search.clone().unwrap();
        assert!(stats.timed_out);
        assert_eq!(stats.iterations, 0);
        let rmst = plan(&goal, TreeMethod::Rmst, &options).unwrap();
        assert_eq!(searched.operations, rmst.operations);
        let tall = Heightmap::parse("5000\n").unwrap();
        assert!(matches!(
            plan(&tall, TreeMethod::Mst, &options),
            Err(TreeError::TooLarge { .. })
        ));
    }

    #[test]
    fn operations_expose_their_cell() {
        let goal = Heightmap::parse("2\n").unwrap();
        let plan = plan(&goal, TreeMethod::Mst, &SearchOptions::default()).unwrap();
        // Replaying the (x, y, z) cells as a set of blocks ends in the goal's blocks.
        let mut blocks = std::collections::BTreeSet::new();
        for op in &plan.operations {
            match op.kind {
                OpKind::Add => assert!(blocks.insert(op.cell())),
                OpKind::Remove => assert!(blocks.remove(&op.cell())),
            }
        }
        assert_eq!(
            blocks.into_iter().collect::<Vec<_>>(),
            vec![(0, 0, 0), (0, 0, 1)]
        );
    }
}
