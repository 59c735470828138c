//! The options of a build ([`AdgOptions`]: rules profile, trip choice, order of the actions)
//! and of a climb over sequences ([`ClimbOptions`]).

use macc_world::Profile;
use std::time::Instant;

/// How a build makes the graph of a sequence.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AdgOptions {
    /// The rules the trips follow (for `macc2020`: four-neighbour moves, cubes handled from any
    /// side). The edge rule and its soundness argument are the same under every profile,
    /// because the footprint of a trip reads the same cells.
    pub profile: Profile,
    /// How each action's trip is picked.
    pub trips: TripChoice,
    /// Whether the graph is of the given order or of a reordering with more parallelism.
    pub order: SequenceOrder,
}

/// How each action's trip is picked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TripChoice {
    /// The shortest trip ([`macc_world::shortest_trip_in`]; ties to the first access location).
    Shortest,
    /// A trip a few actions longer when that puts the action in an earlier round or keeps it
    /// off the cells later actions change (crate documentation, "Choosing the trips").
    Parallel,
    /// Of the two sets above, the one whose graph has fewer rounds (the parallel one on ties):
    /// the parallel choice is greedy, and can cost rounds.
    #[default]
    FewerRounds,
}

/// Which order of the actions the graph is built over.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SequenceOrder {
    /// The given order.
    #[default]
    AsGiven,
    /// The given actions with the cubes turned where their trips get shorter, then moved along
    /// the critical chains while that promises more parallelism (crate documentation,
    /// "Rotations of length-1 blocks" and "Reordering"); sequences longer than
    /// [`crate::REORDER_MAX_ACTIONS`] keep their order.
    Reordered,
}

/// The options of [`crate::climb_sequences`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ClimbOptions {
    /// The rules the trips follow.
    pub profile: Profile,
    /// Most candidate sequences taken from the moves.
    pub max_candidates: usize,
    /// No candidate is taken once this has passed (`None`: no deadline).
    pub deadline: Option<Instant>,
}

impl Default for ClimbOptions {
    fn default() -> Self {
        ClimbOptions {
            profile: Profile::Cuboid,
            max_candidates: crate::CLIMB_BUILDS,
            deadline: None,
        }
    }
}
