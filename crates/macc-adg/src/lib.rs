//! # macc-adg — the action dependency graph (the interface stage)
//!
//! The high level of the cuboid-MACC planner produces a sequence `S` of abstract block actions
//! ([`BlockAction`]: ADD or REMOVE one block) that one robot can execute in order. This crate
//! finds which of them must stay ordered, so that the low level can run the others in parallel
//! (paper §4.2).
//!
//! **What it takes.** A start world (normally empty), the sequence and [`AdgOptions`]:
//! [`build`]`(start: &World, actions: &[BlockAction], &AdgOptions) -> Result<ActionGraph,
//! AdgError>`. The options name the rules profile ([`AdgOptions::profile`]; under `macc2020`
//! the trips use that profile's motions, and everything below holds alike), how each action's
//! trip is picked ([`TripChoice`]) and whether the actions keep their order or are reordered
//! for parallelism ([`SequenceOrder`]). A separate operation, [`climb_sequences`], climbs over
//! variations of the sequence that a caller proposes and returns the best graph it met.
//!
//! **What it returns.** An [`ActionGraph`]:
//! - [`ActionGraph::trips`]: for each `S[i]` a single-robot trip (depot → do `S[i]` → depot) in
//!   the world after `S[0..i]`: the shortest one ([`macc_world::shortest_trip`]), unless a trip at
//!   most a few actions longer puts `S[i]` in an earlier round or keeps it off the cells later
//!   actions change (see "Choosing the trips" below);
//! - [`ActionGraph::graph`]: a petgraph [`DiGraph`] whose node `i` (weight `i`) is `S[i]`, with
//!   an edge `i → j` (`i < j`) wherever `S[j]` must come after `S[i]`, transitively reduced
//!   (no edge is implied by a longer path; [`ActionGraph::conflict_predecessors`] keeps the
//!   unreduced conflicts);
//! - [`ActionGraph::predecessors`], [`ActionGraph::successors`], [`ActionGraph::rounds`] (source
//!   layers: round 0 = the nodes without parents; remove them and repeat),
//!   [`ActionGraph::critical_path_actions`] (longest path counted in nodes),
//!   [`ActionGraph::critical_path_steps`] (longest path weighted by trip cost),
//!   [`ActionGraph::to_dot`] (Graphviz) and [`ActionGraph::summary`] (serde-serialisable).
//!
//! On failure, [`AdgError`] names the first action that is not executable in sequence (its
//! index, the action, and why).
//!
//! **What it guarantees.** For every topological order of the graph, each action is executable
//! (RULES.md §3, paper Def. 14: `shortest_trip` succeeds — in fact its original trip
//! `trips()[i]` is still valid step by step) in the world made by the actions before it in
//! that order, and the final world is the same as after `S` in sequence. Deterministic: the
//! same input gives the same graph.
//!
//! ## The edge rule
//!
//! For action `k` let `C_k` be the cells it changes (its block's cells) and `D_k` every
//! in-world cell whose state its trip or its block action reads:
//! - for each in-world state of the trip (including the ones after the block action): the
//!   robot's cell, the cell below it when `z > 0` (can stand), the carried block's cells;
//! - for each turn: its `Lc × Lc` turning square at level `z + 1`;
//! - for the block action: the block's cells, its support cells (below the centre, and below
//!   the cells at `±d` along its axis), and the cells directly above its cells.
//!
//! Then `i → j` (`i < j`) iff `C_i ∩ D_j ≠ ∅` or `C_j ∩ D_i ≠ ∅` or `C_i ∩ C_j ≠ ∅`.
//!
//! ## Choosing the trips
//!
//! The edges come from the trips, and the shortest trip is often not the one that depends on
//! the fewest actions: it climbs over the scaffold of the previous round when the floor would
//! do, or walks over the cells where later blocks go, so that those must wait. Since any valid
//! trip keeps the graph sound, each action's trip is chosen greedily in sequence order:
//! (1) among the trips at most 4 actions longer than the shortest, one in the earliest round
//! possible (a shortest trip that reads no cell changed in round `r` or later, for `r` from
//! the round its block alone forces); (2) if that trip reads a cell a later action changes, a
//! trip at most 2 actions longer that also avoids all such cells (for sequences of up to 300
//! actions; longer ones keep the shortest trips). Being greedy, this can also
//! cost rounds (the pyramid of `macc-six` under `macc2020`), so by default
//! ([`TripChoice::FewerRounds`]) the graph of the plain shortest trips is built too and kept
//! when it has fewer rounds ([`TripChoice::Shortest`] and [`TripChoice::Parallel`] give
//! either).
//!
//! ## Rotations of length-1 blocks
//!
//! A cube fills one cell whatever its rotation, and the goal does not fix it (RULES.md §4.4),
//! but the rotation decides from which two sides it is placed or picked up. A reordering
//! ([`SequenceOrder::Reordered`]) first tries, for each cube's ADD (with the REMOVE that takes it away, which must handle the
//! same block), the other rotation where its shortest trips add up to less, and keeps it when
//! the graph's estimate (below) is no worse and its trips' sum lower; [`shorter_handling`]
//! makes the trips-only choice for one robot. Occupancy is unchanged, so every other action and
//! the soundness argument below are untouched.
//!
//! ## Reordering
//!
//! A reordering then tries other orders of the same actions: for each edge `i → j` of a
//! longest chain, `S[i]` moved to just after `S[j]`; an order that is executable and has a lower
//! (estimated makespan, rounds, actions on longest chains) replaces the sequence — the estimate
//! puts every action as early as its trip's approach and its predecessors allow — at most 24
//! graphs in all (sequences of up to 300 actions; the trips of the unchanged prefix are reused).
//! The high level orders independent actions arbitrarily, and an early action next to a later
//! one's path ties the later one, and its chain, to it. The driver uses it for fleets.
//! The trip searches of all those builds are remembered, keyed by what a search reads (the
//! occupancy, the action, whether its block is present, the cells to avoid): the world before
//! an action depends on which actions came before it, not on their order, so a candidate order
//! repeats most searches of the earlier ones.
//!
//! ## Climbing over sequences
//!
//! [`climb_sequences`] goes further than reordering: from a sequence, it builds the graphs of
//! the sequences a caller's closure proposes (the driver passes the high level's
//! `sequence_moves`: actions shifted a few places, a scaffold or the staircase moved), each as
//! a reordering does but with at most [`CLIMB_DESCENT_BUILDS`] reorderings, and takes the
//! first with fewer rounds, or as many and a lower estimated makespan, or both the same and a
//! lower sum of trip costs, until none is better or its budget of builds is spent. All builds
//! share their remembered trip searches, and a candidate reuses the trips of the prefix it
//! shares with the current sequence. The climbed graph never has more rounds than the
//! reordered one, and meets the same guarantee (the tests check both).
//!
//! Under RULES.md's profile the searches themselves are the crate's own (`search.rs`): the
//! library's breadth-first search, state for state in the same order (a test compares every
//! distance and path with [`macc_world::DistanceField`]'s), but reading each pose's legality,
//! turn and neighbours from tables — per carried length the geometry, per occupancy which poses
//! are legal — that the up to six searches of one action in one world share, instead of
//! re-deriving them from the occupancy at every step. `macc2020` keeps the library's searches.
//!
//! For the climb's thousands of builds the searches do less still, with the same trips: a
//! search stops once the action's access locations are reached (a pose's distance and parent
//! are final when first reached; the way back only at those the way there reached), legality
//! is computed only for the poses a search meets, search buffers are reused, and a remembered
//! search keeps its trip's footprint and is looked up without copying its query. The trip sets
//! of candidates share their trips and footprints (reference-counted): most of a climb's cost
//! is allocation and memory traffic.
//!
//! ## Why it is sound
//!
//! Describe a world cell-wise: each cell is empty or occupied by one particular block. An
//! action changes only the cells of `C_k` (an ADD sets them to its block, a REMOVE empties
//! them), so the occupant of a cell `c` in any world reached from the start is decided by the
//! *last* action before that point that has `c ∈ C_k` (or by the start world if there is none).
//!
//! Take a topological order `π` and an action `j`; let `W_j` be the world after `S[0..j]` and
//! `W'_j` the world after the actions before `j` in `π`. For `c ∈ D_j ∪ C_j`, every action `i`
//! with `c ∈ C_i` shares an edge with `j` (it meets `D_j` or `C_j`), so it is before `j` in `π`
//! iff `i < j`; any two such actions share `c ∈ C`, so they are joined by an edge and keep their
//! relative order. So the same set of changers precedes `j`, with the same last one, and
//! `W'_j` agrees with `W_j` on `D_j ∪ C_j` — including *which* block occupies a cell, so a
//! REMOVE finds exactly its block. Applying `S[j]` changes only `C_j` identically in both, so
//! the worlds after `j` also agree on `D_j ∪ C_j`.
//!
//! Every check that makes `trips()[j]` valid (RULES.md §2–3) reads only those cells, or none:
//! legality of a state reads the robot cell, the cell below (can stand: `z = 0` or that cell
//! filled; being inside the world is geometric) and the in-world carried cells — carried
//! cells outside the world never collide, so leaving them out of `D_j` loses nothing; a
//! move or enter needs only its end state legal (enter and exit test the boundary, which is
//! geometric); a turn reads its square (in-world part) and its end state; a place reads the
//! block's cells (inside and empty), its support cells and the cells above; a pick-up reads
//! the block's cells (exactly that block present) and the cells above. States before the block
//! action are read in the world before it, the others in the world after it; both agree.
//! Hence the trip is valid in `W'_j` and `shortest_trip` succeeds there (perhaps finding a
//! shorter trip). Finally, any two actions changing a common cell are ordered alike in every
//! topological order, so every cell's last changer, and with it the final world, is the same.
//!
//! Transitive reduction keeps reachability, so "before in every topological order" is the
//! same for the reduced and the unreduced graph.

#![warn(missing_docs)]

mod action_graph;
mod build;
mod climb;
mod error;
mod footprint;
mod options;
mod reorder;
mod rotations;
mod search;
mod trips;

pub use action_graph::{ActionGraph, AdgSummary};
pub use build::build;
pub use climb::{CLIMB_BUILDS, CLIMB_DESCENT_BUILDS, ClimbStats, climb_sequences};
pub use error::AdgError;
pub use options::{AdgOptions, ClimbOptions, SequenceOrder, TripChoice};
pub use reorder::{REORDER_BUILDS, REORDER_MAX_ACTIONS, ROTATION_TRIES};
pub use rotations::shorter_handling;
pub use trips::PARALLEL_TRIPS_MAX_ACTIONS;

#[doc(no_inline)]
pub use macc_world::{BlockAction, Trip, World};
#[doc(no_inline)]
pub use petgraph::graph::DiGraph;
