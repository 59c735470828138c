//! The rules of RULES.md §1–3 as plain functions over an [`Occupancy`]: support, can-stand,
//! legality, turning squares, access locations, swept cells, and what each primitive action
//! needs and does.
//!
//! Planners and the validator share these functions, so there is one statement of each rule.

use crate::geometry::{Block, Carry, Cell, Pose, Rotation, span_cells};
use crate::occupancy::Occupancy;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Where a robot is: at the depot, or in the world at a pose, carrying something or nothing.
///
/// What a robot at the depot holds does not matter: it hands back what it carried when it exits
/// and takes any block (or none) when it enters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RobotState {
    /// Outside the world, at the depot.
    Depot,
    /// In the world.
    InWorld {
        /// Where the robot stands and how it is rotated.
        pose: Pose,
        /// The block the robot carries, if any.
        carry: Carry,
    },
}

impl RobotState {
    /// The robot in the world at `pose`, carrying `carry`.
    pub const fn at(pose: Pose, carry: Carry) -> Self {
        RobotState::InWorld { pose, carry }
    }

    /// `occ(state)`: the robot's cell and its carried block's cells (none at the depot).
    /// Cells may lie outside the world; those never collide.
    pub fn cells(&self) -> Vec<Cell> {
        match *self {
            RobotState::Depot => Vec::new(),
            RobotState::InWorld { pose, carry } => robot_cells(pose, carry).collect(),
        }
    }
}

/// A primitive action of one robot for one time step (RULES.md §3), as written in plan files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Action {
    /// Stay at the depot (cost 0).
    Wait,
    /// Leave the depot for a boundary cell, taking a block of some length or nothing.
    Enter {
        /// The boundary cell the robot arrives in.
        at: Cell,
        /// The robot's rotation on arrival.
        rotation: Rotation,
        /// The length of the block it takes from the depot, or `None` for nothing.
        carry: Carry,
    },
    /// One step along the driving axis, possibly one level up or down.
    Move {
        /// The cell the robot ends in.
        to: Cell,
    },
    /// Rotate in place by 90°.
    Turn,
    /// Leave the world from a boundary cell for the depot.
    Exit,
    /// Put down the carried block.
    Place(Block),
    /// Lift a block.
    Pickup(Block),
}

impl Action {
    /// The action's cost: 1, except a wait, which costs 0.
    pub const fn cost(&self) -> u64 {
        match self {
            Action::Wait => 0,
            _ => 1,
        }
    }

    /// The block this action changes, if it is a place or a pick-up.
    pub fn block_change(&self) -> Option<BlockChange> {
        match *self {
            Action::Place(b) => Some(BlockChange::Added(b)),
            Action::Pickup(b) => Some(BlockChange::Removed(b)),
            _ => None,
        }
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Action::Wait => write!(f, "wait"),
            Action::Enter {
                at,
                rotation,
                carry,
            } => {
                write!(f, "enter at {at} rotation {}", rotation.code())?;
                match carry {
                    Some(l) => write!(f, " carrying {l}"),
                    None => write!(f, " empty-handed"),
                }
            }
            Action::Move { to } => write!(f, "move to {to}"),
            Action::Turn => write!(f, "turn"),
            Action::Exit => write!(f, "exit"),
            Action::Place(b) => write!(f, "place {b}"),
            Action::Pickup(b) => write!(f, "pickup {b}"),
        }
    }
}

/// A block that appeared or disappeared in a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum BlockChange {
    /// The block is placed and now fills its cells.
    Added(Block),
    /// The block is picked up and its cells are empty.
    Removed(Block),
}

impl BlockChange {
    /// The block that appeared or disappeared.
    pub const fn block(&self) -> Block {
        match *self {
            BlockChange::Added(b) | BlockChange::Removed(b) => b,
        }
    }
}

/// The rule an action or a plan breaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Rule {
    /// `wait` is only allowed at the depot.
    WaitInsideWorld,
    /// `enter` needs the robot at the depot.
    EnterFromWorld,
    /// `enter` leads to a boundary cell at `z = 0`.
    EnterNotBoundary,
    /// A motion (`move`, `turn`, `exit`) or block action needs the robot in the world.
    ActionAtDepot,
    /// `exit` only from a boundary cell at `z = 0`.
    ExitNotBoundary,
    /// `move` goes one cell forward or back along the driving axis, `z` changing by at most 1.
    MoveNotAlongDrivingAxis,
    /// The end state cannot stand: outside the world, or nothing below.
    CannotStand,
    /// The end state's robot or carried cells are filled.
    EndStateBlocked,
    /// The turning square above the robot has a filled cell.
    TurnSquareBlocked,
    /// `place` needs a carried block of the placed length.
    PlaceWrongCarry,
    /// `pickup` needs empty hands.
    PickupNotEmptyHanded,
    /// The robot is not at an access location of the block (position, level or rotation).
    NotAtAccessLocation,
    /// A placed block's cells must be inside the world.
    BlockOutsideWorld,
    /// A placed block's cells must be empty.
    TargetOccupied,
    /// A block at `z > 0` needs a filled cell below its centre, or two symmetric ones.
    Unsupported,
    /// Nothing may be directly above a block that is placed or picked up.
    BlockedAbove,
    /// `pickup` needs exactly that block (length, centre, rotation) present.
    NoSuchBlock,
    /// Two robots place blocks into the same cells in one step, or pick up the same block.
    SimultaneousBlockConflict,
    /// Two robots occupy a common cell at the same time.
    RobotCollision,
    /// Two robots' swept cells of the same step share a cell.
    SweptCollision,
    /// After a step some block has lost its support.
    UnsupportedAfterStep,
    /// At the end every robot must be back at the depot.
    NotBackAtDepot,
    /// At the end the world must equal the goal structure (no scaffolding left).
    GoalMismatch,
    /// `macc2020`: a move goes to one of the four neighbours, `z` changing by at most 1.
    MoveNotToNeighbour,
    /// `macc2020`: robots do not turn.
    TurnNotInProfile,
    /// `macc2020`: every block is a cube.
    NotACube,
    /// `macc2020`: the outer ring of cells stays free of blocks.
    OuterRingBlock,
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = match self {
            Rule::WaitInsideWorld => "wait is only allowed at the depot",
            Rule::EnterFromWorld => "enter needs the robot at the depot",
            Rule::EnterNotBoundary => "enter must go to a boundary cell at z = 0",
            Rule::ActionAtDepot => "this action needs the robot inside the world",
            Rule::ExitNotBoundary => "exit only from a boundary cell at z = 0",
            Rule::MoveNotAlongDrivingAxis => {
                "move goes one cell along the driving axis, z changing by at most 1"
            }
            Rule::CannotStand => {
                "the robot cannot stand there (outside the world or nothing below)"
            }
            Rule::EndStateBlocked => "the robot's or its carried block's cells are filled",
            Rule::TurnSquareBlocked => "the turning square above the robot has a filled cell",
            Rule::PlaceWrongCarry => "place needs a carried block of that length",
            Rule::PickupNotEmptyHanded => "pickup needs empty hands",
            Rule::NotAtAccessLocation => "the robot is not at an access location of the block",
            Rule::BlockOutsideWorld => "the block's cells must be inside the world",
            Rule::TargetOccupied => "the block's cells must be empty",
            Rule::Unsupported => "the block is not supported",
            Rule::BlockedAbove => "a cell directly above the block is filled",
            Rule::NoSuchBlock => "that block is not present",
            Rule::SimultaneousBlockConflict => "two robots act on the same cells in one step",
            Rule::RobotCollision => "two robots occupy the same cell",
            Rule::SweptCollision => "two robots' swept cells of one step overlap",
            Rule::UnsupportedAfterStep => "a block is unsupported after the step",
            Rule::NotBackAtDepot => "a robot is not back at the depot at the end",
            Rule::GoalMismatch => "the final world is not the goal structure",
            Rule::MoveNotToNeighbour => {
                "move goes to one of the four neighbours, z changing by at most 1 (macc2020)"
            }
            Rule::TurnNotInProfile => "robots do not turn under the macc2020 rules",
            Rule::NotACube => "the macc2020 rules handle only cubes (length 1)",
            Rule::OuterRingBlock => "the macc2020 rules keep the outer ring free of blocks",
        };
        f.write_str(text)
    }
}

/// `occ(pose, carry)`: the robot's cell, then the carried block's cells one level up.
pub fn robot_cells(pose: Pose, carry: Carry) -> impl Iterator<Item = Cell> {
    let carried = carry.map(|l| span_cells(l, pose.rotation, pose.cell.above()));
    std::iter::once(pose.cell).chain(carried.into_iter().flatten())
}

/// Can stand: inside the world, and on the floor or on a filled cell.
pub fn can_stand(occ: &Occupancy, cell: Cell) -> bool {
    occ.dims().contains(cell) && (cell.z == 0 || occ.is_filled(cell.below()))
}

/// Why a robot state is not legal, if it is not.
pub fn legality(occ: &Occupancy, pose: Pose, carry: Carry) -> Result<(), Rule> {
    if !can_stand(occ, pose.cell) {
        return Err(Rule::CannotStand);
    }
    if !robot_cells_clear(occ, pose, carry) {
        return Err(Rule::EndStateBlocked);
    }
    Ok(())
}

/// No cell of [`robot_cells`] is filled in `occ` (cells outside the world are never filled).
pub fn robot_cells_clear(occ: &Occupancy, pose: Pose, carry: Carry) -> bool {
    // Plain tests instead of `robot_cells`' chained iterator: this is the inner test of every
    // search, and the iterator costs several times the bit tests.
    if occ.is_filled(pose.cell) {
        return false;
    }
    let Some(length) = carry else {
        return true;
    };
    let h = length.half();
    let (ax, ay) = pose.rotation.long_axis();
    let above = pose.cell.above();
    (-h..=h).all(|d| !occ.is_filled(above.offset(d * ax, d * ay, 0)))
}

/// Legal: can stand, and no in-world cell of `occ(state)` is filled.
pub fn is_legal(occ: &Occupancy, pose: Pose, carry: Carry) -> bool {
    legality(occ, pose, carry).is_ok()
}

/// The `Lc × Lc` square at level `z + 1` that a turn sweeps (empty when empty-handed).
pub fn turn_square(pose: Pose, carry: Carry) -> impl Iterator<Item = Cell> {
    let h = carry.map_or(-1, |l| l.half());
    let above = pose.cell.above();
    (-h..=h).flat_map(move |dx| (-h..=h).map(move |dy| above.offset(dx, dy, 0)))
}

/// A turn is possible iff its square has no filled in-world cell.
pub fn turn_is_clear(occ: &Occupancy, pose: Pose, carry: Carry) -> bool {
    // `turn_square` as nested loops (see `legality`).
    let Some(length) = carry else {
        return true;
    };
    let h = length.half();
    let above = pose.cell.above();
    (-h..=h).all(|dx| (-h..=h).all(|dy| !occ.is_filled(above.offset(dx, dy, 0))))
}

/// Supported (RULES.md §1): `z = 0`, or the cell below the centre filled, or for some
/// `d ∈ 1..=h` both cells at `±d` along the axis one level down filled.
pub fn is_supported(occ: &Occupancy, block: &Block) -> bool {
    let c = block.centre;
    if c.z == 0 || occ.is_filled(c.below()) {
        return true;
    }
    let (ax, ay) = block.rotation.long_axis();
    (1..=block.length.half()).any(|d| {
        occ.is_filled(c.offset(d * ax, d * ay, -1)) && occ.is_filled(c.offset(-d * ax, -d * ay, -1))
    })
}

/// No in-world cell directly above any cell of the block is filled.
pub fn is_clear_above(occ: &Occupancy, block: &Block) -> bool {
    block.cells().all(|c| !occ.is_filled(c.above()))
}

/// The robot's pose is one of the block's access locations.
pub fn is_access_location(pose: Pose, block: &Block) -> bool {
    block.access_locations().contains(&pose)
}

/// The cells of the block are inside the world and empty, it is supported and nothing is
/// directly above it: what a place needs of the world (besides the robot's position).
pub fn placeability(occ: &Occupancy, block: &Block) -> Result<(), Rule> {
    let dims = occ.dims();
    if !block.cells().all(|c| dims.contains(c)) {
        return Err(Rule::BlockOutsideWorld);
    }
    if block.cells().any(|c| occ.is_filled(c)) {
        return Err(Rule::TargetOccupied);
    }
    if !is_supported(occ, block) {
        return Err(Rule::Unsupported);
    }
    if !is_clear_above(occ, block) {
        return Err(Rule::BlockedAbove);
    }
    Ok(())
}

/// The cells one step sweeps (RULES.md §3), used for robot-robot collisions: `occ(start) ∪
/// occ(end)`, plus the turning square for a turn, plus the block's cells and the cells directly
/// above them for a place or pick-up. May contain duplicates and out-of-world cells.
pub fn swept_cells(start: &RobotState, action: &Action, end: &RobotState) -> Vec<Cell> {
    // One allocation: 40 cells cover every step with blocks of length up to 5 (a turn carrying
    // one: 6 + 6 + a square of 25); longer blocks grow the vector.
    let mut cells = Vec::with_capacity(40);
    cells.extend(swept_cell_iter(start, action, end));
    cells
}

/// The cells of [`swept_cells`], in the same order, without collecting them: for the searches
/// that only ask whether one of them is taken, once per step they check.
pub fn swept_cell_iter(
    start: &RobotState,
    action: &Action,
    end: &RobotState,
) -> impl Iterator<Item = Cell> {
    let body = |s: &RobotState| match *s {
        RobotState::InWorld { pose, carry } => Some(robot_cells(pose, carry)),
        RobotState::Depot => None,
    };
    let turn = match (action, start) {
        (Action::Turn, RobotState::InWorld { pose, carry }) => Some(turn_square(*pose, *carry)),
        _ => None,
    };
    let block = match action {
        Action::Place(b) | Action::Pickup(b) => Some(b.cells().flat_map(|c| [c, c.above()])),
        _ => None,
    };
    body(start)
        .into_iter()
        .flatten()
        .chain(body(end).into_iter().flatten())
        .chain(turn.into_iter().flatten())
        .chain(block.into_iter().flatten())
}

/// Applies one action of one robot to its state, checking every rule that concerns the world
/// `occ` before the step (RULES.md §3). For a pick-up, `has_block` answers whether exactly that
/// block (length, centre, rotation) is present.
///
/// Returns the end state. Checking the end state against the world *after* the step is the
/// caller's business (see [`legality`]).
pub fn apply_action(
    occ: &Occupancy,
    has_block: impl Fn(&Block) -> bool,
    state: RobotState,
    action: &Action,
) -> Result<RobotState, Rule> {
    apply_action_with(occ, has_block, state, action, |pose, carry| {
        legality(occ, pose, carry)
    })
}

/// [`apply_action`] with the legality of a motion's end state (enter, move, turn) asked of
/// `legal` instead of [`legality`] in `occ`: for searches that remember it per pose, or that
/// need it in the world after the step as well. Every other rule is checked as there.
pub fn apply_action_with(
    occ: &Occupancy,
    has_block: impl Fn(&Block) -> bool,
    state: RobotState,
    action: &Action,
    mut legal: impl FnMut(Pose, Carry) -> Result<(), Rule>,
) -> Result<RobotState, Rule> {
    let dims = occ.dims();
    match (state, *action) {
        (RobotState::Depot, Action::Wait) => Ok(RobotState::Depot),
        (RobotState::InWorld { .. }, Action::Wait) => Err(Rule::WaitInsideWorld),
        (
            RobotState::Depot,
            Action::Enter {
                at,
                rotation,
                carry,
            },
        ) => {
            if !dims.is_boundary(at) {
                return Err(Rule::EnterNotBoundary);
            }
            let pose = Pose::new(at, rotation);
            legal(pose, carry)?;
            Ok(RobotState::at(pose, carry))
        }
        (RobotState::InWorld { .. }, Action::Enter { .. }) => Err(Rule::EnterFromWorld),
        (RobotState::Depot, _) => Err(Rule::ActionAtDepot),
        (RobotState::InWorld { pose, .. }, Action::Exit) => {
            if dims.is_boundary(pose.cell) {
                Ok(RobotState::Depot)
            } else {
                Err(Rule::ExitNotBoundary)
            }
        }
        (RobotState::InWorld { pose, carry }, Action::Move { to }) => {
            let (dx, dy) = pose.rotation.drive_axis();
            let (mx, my, mz) = (to.x - pose.cell.x, to.y - pose.cell.y, to.z - pose.cell.z);
            let along = (mx == dx && my == dy) || (mx == -dx && my == -dy);
            if !along || mz.abs() > 1 {
                return Err(Rule::MoveNotAlongDrivingAxis);
            }
            let end = Pose::new(to, pose.rotation);
            legal(end, carry)?;
            Ok(RobotState::at(end, carry))
        }
        (RobotState::InWorld { pose, carry }, Action::Turn) => {
            if !turn_is_clear(occ, pose, carry) {
                return Err(Rule::TurnSquareBlocked);
            }
            let end = Pose::new(pose.cell, pose.rotation.flipped());
            legal(end, carry)?;
            Ok(RobotState::at(end, carry))
        }
        (RobotState::InWorld { pose, carry }, Action::Place(block)) => {
            if carry != Some(block.length) {
                return Err(Rule::PlaceWrongCarry);
            }
            if !is_access_location(pose, &block) {
                return Err(Rule::NotAtAccessLocation);
            }
            placeability(occ, &block)?;
            Ok(RobotState::at(pose, None))
        }
        (RobotState::InWorld { pose, carry }, Action::Pickup(block)) => {
            if carry.is_some() {
                return Err(Rule::PickupNotEmptyHanded);
            }
            if !is_access_location(pose, &block) {
                return Err(Rule::NotAtAccessLocation);
            }
            if !has_block(&block) {
                return Err(Rule::NoSuchBlock);
            }
            if !is_clear_above(occ, &block) {
                return Err(Rule::BlockedAbove);
            }
            Ok(RobotState::at(pose, Some(block.length)))
        }
    }
}

/// An abstract block action of the high level: add or remove one block.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum BlockAction {
    /// Place the block (a robot brings it from the depot).
    Add(Block),
    /// Pick up the block (a robot takes it back to the depot).
    Remove(Block),
}

impl BlockAction {
    /// The block placed or picked up.
    pub const fn block(&self) -> Block {
        match *self {
            BlockAction::Add(b) | BlockAction::Remove(b) => b,
        }
    }

    /// What the robot carries when it arrives to do the action.
    pub const fn carry_before(&self) -> Carry {
        match *self {
            BlockAction::Add(b) => Some(b.length),
            BlockAction::Remove(_) => None,
        }
    }

    /// What the robot carries after the action.
    pub const fn carry_after(&self) -> Carry {
        match *self {
            BlockAction::Add(_) => None,
            BlockAction::Remove(b) => Some(b.length),
        }
    }

    /// The primitive action that performs it.
    pub const fn primitive(&self) -> Action {
        match *self {
            BlockAction::Add(b) => Action::Place(b),
            BlockAction::Remove(b) => Action::Pickup(b),
        }
    }

    /// Applies the action to an occupancy grid (no checks).
    pub fn apply_to(&self, occ: &mut Occupancy) {
        match self {
            BlockAction::Add(b) => occ.set_block(b, true),
            BlockAction::Remove(b) => occ.set_block(b, false),
        }
    }
}

impl fmt::Display for BlockAction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BlockAction::Add(b) => write!(f, "ADD {b}"),
            BlockAction::Remove(b) => write!(f, "REMOVE {b}"),
        }
    }
}
