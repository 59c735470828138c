//! Planning a structure that is small in a large world inside a **region** around it, so that
//! every stage's cost follows the structure and not the world's empty cells.
//!
//! **What it is.** The region ([`Region::around`]) is the goal's bounding box widened by
//! [`MARGIN`] cells on each side (clipped to the world) and cut [`HEADROOM`] levels above the
//! goal's top cell (clipped to the world's height). When the world has at least
//! [`WORLD_TO_REGION`] times the region's cells, [`crate::solve`] plans the scenario in the
//! region as if it were the world (the high level, the interface, the low level and the region's
//! own validation all see only the region), then the expansion (`expand.rs`) turns the region
//! plan into a plan of the real world, and the real validator replays that plan in the real
//! world. In a world that is barely larger than its structure (the published 10×10×5 suites)
//! there is no region and nothing changes.
//!
//! **The expansion.** The region plan's robots enter at the region's border cells and leave from
//! them. In the real world each such trip gets a *walk*: an in-walk from a real boundary cell to
//! the region border cell, arriving exactly when the region plan enters, and an out-walk from
//! the border cell it leaves from to a real boundary cell. The whole region plan is delayed by
//! one shift `S` (the least that lets every in-walk start at step 0 or later, plus a slack that
//! grows when the walks are not found), so its steps keep their relative timing. Each walk is found
//! by a space-time A* (`walks.rs`) that checks every step against the rules in the real world:
//! end states legal in the worlds before and after the step (the region plan's block changes,
//! replayed), turning squares clear, and the step's swept cells disjoint from a reservation table
//! that holds the swept cells of every region step (in real coordinates, carried cells that
//! stick out of the region included) and of every walk found before. A walk may cross region
//! cells where they are free, and join its trip up to 3 region steps late or leave it up to 3
//! early. In-walks are planned first (their last steps are forced), then out-walks; a walk not
//! found is planned first in the next attempt (prioritized planning with restarts). Then every trip
//! is given a real robot: a trip's real robot must be at the depot when the trip's in-walk enters,
//! so trips are assigned greedily in order of their entering step to the lowest-numbered robot that
//! is back (a new robot with `--robots auto`, none beyond `N` with `--robots N`).
//!
//! **Why the expanded plan is valid.** Each region step is valid in the region world, and the
//! real world holds exactly the region's blocks at the same (shifted) times; outside the region
//! every cell is empty, so a robot state legal in the region is legal in the real world and a
//! turn clear there is clear here. The region's validator ignores carried cells outside the
//! region; robot–robot conflicts of those cells with the walks are in the reservation table, and
//! between two region robots they cannot happen at the sides: a carried block that sticks out of
//! a side lies along the row of its robot and contains that row's border cell, so two of them
//! meet inside the region too, where the region's validator checks them. Above the region (the
//! headroom cut) nothing is argued: the real validator replays the whole expanded plan in the
//! real world before the plan is reported, and a plan it rejects, or a walk or a robot not found,
//! makes [`crate::solve`] try a region [`WIDER_MARGIN`] cells wider (`region.retried` says why),
//! and then the whole world (`region.fallback` says why). So a reported plan is always one the
//! validator accepted in the real world.
//!
//! **What it costs.** The stages run on the region's cells; the expansion's A* expands about as
//! many nodes as the walks are long (its estimate, the flat distance to the nearest side of the
//! world, is exact on empty floor), and the real validation replays the plan once.

mod expand;
mod run;
mod walks;

pub(crate) use expand::expand;
pub(crate) use run::solve_in_region;

use macc_world::{Block, Cell, Dims, Scenario};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Cells added on each side of the goal's bounding box: room for scaffolding, for turning with a
/// carried block of length 5 next to the structure, and the ring of floor the robots walk on.
pub const MARGIN: i32 = 2;

/// Levels kept above the goal's top cell: a robot placing the top block stands at its level and
/// carries it one level up; scaffolding and staircases stay below.
pub const HEADROOM: i32 = 4;

/// The margin of the second region tried when the first one's plan cannot be expanded (the
/// robots' ways differ in a wider region).
pub const WIDER_MARGIN: i32 = 6;

/// A region is used when the world has at least this many times its cells.
pub const WORLD_TO_REGION: usize = 4;

/// Whether [`crate::solve`] may plan in a region around the structure (`--region`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum RegionPolicy {
    /// A region when the world has at least [`WORLD_TO_REGION`] times its cells.
    #[default]
    Auto,
    /// Always the whole world.
    WholeWorld,
}

impl fmt::Display for RegionPolicy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            RegionPolicy::Auto => "auto",
            RegionPolicy::WholeWorld => "world",
        })
    }
}

impl FromStr for RegionPolicy {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(RegionPolicy::Auto),
            "world" => Ok(RegionPolicy::WholeWorld),
            _ => Err(format!("`{s}` is not a region policy (`auto` or `world`)")),
        }
    }
}

/// A box of the world the stages plan in: real cell = region cell + `origin`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    /// The real world.
    pub world: Dims,
    /// The region's own size.
    pub dims: Dims,
    /// Where the region's cell `(0, 0, 0)` lies in the world (`z` is always 0).
    pub origin: Cell,
}

impl Region {
    /// The region around `goal` in `world`, or `None` when the whole world is not at least
    /// [`WORLD_TO_REGION`] times larger (or the goal is empty).
    pub fn around(world: Dims, goal: &[Block]) -> Option<Region> {
        Self::with_margin(world, goal, MARGIN)
    }

    /// [`Region::around`] with `margin` cells on each side instead of [`MARGIN`].
    pub fn with_margin(world: Dims, goal: &[Block], margin: i32) -> Option<Region> {
        let cells: Vec<Cell> = goal.iter().flat_map(|b| b.cells()).collect();
        let lo = |f: fn(&Cell) -> i32| cells.iter().map(f).min();
        let hi = |f: fn(&Cell) -> i32| cells.iter().map(f).max();
        let (x0, x1) = (lo(|c| c.x)?, hi(|c| c.x)?);
        let (y0, y1) = (lo(|c| c.y)?, hi(|c| c.y)?);
        let top = hi(|c| c.z)?;
        let (x0, x1) = ((x0 - margin).max(0), (x1 + margin).min(world.x() - 1));
        let (y0, y1) = ((y0 - margin).max(0), (y1 + margin).min(world.y() - 1));
        let z = (top + 1 + HEADROOM).min(world.z());
        let dims = Dims::new(i64::from(x1 - x0 + 1), i64::from(y1 - y0 + 1), i64::from(z)).ok()?;
        (dims.cell_count().saturating_mul(WORLD_TO_REGION) <= world.cell_count()).then_some(
            Region {
                world,
                dims,
                origin: Cell::new(x0, y0, 0),
            },
        )
    }

    /// A region cell in the real world.
    pub fn to_world(&self, c: Cell) -> Cell {
        c.offset(self.origin.x, self.origin.y, 0)
    }

    /// A real cell in the region's coordinates (possibly outside the region).
    pub fn to_region(&self, c: Cell) -> Cell {
        c.offset(-self.origin.x, -self.origin.y, 0)
    }

    /// A region block in the real world.
    pub fn block_to_world(&self, b: Block) -> Block {
        Block::new(b.length, b.rotation, self.to_world(b.centre))
    }

    /// The scenario with its goal in the region's coordinates and the region as its world.
    pub fn scenario(&self, s: &Scenario) -> Scenario {
        Scenario {
            name: s.name.clone(),
            dims: self.dims,
            goal: s
                .goal
                .iter()
                .map(|b| Block::new(b.length, b.rotation, self.to_region(b.centre)))
                .collect(),
            description: s.description.clone(),
            robots: s.robots,
        }
    }

    /// The flat distance from a real floor cell to the nearest side of the world: the fewest
    /// moves from a boundary cell to it on empty floor.
    pub fn to_side(&self, c: Cell) -> u32 {
        let d =
            c.x.min(self.world.x() - 1 - c.x)
                .min(c.y)
                .min(self.world.y() - 1 - c.y);
        d.max(c.z).max(0).unsigned_abs()
    }
}

/// What the report says about a region plan (`region` in the JSON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegionReport {
    /// Where the region lies: `[x, y, z]` of its first cell ...
    pub origin: [i32; 3],
    /// ... and its size.
    pub dims: [i32; 3],
    /// Steps the region plan is delayed by in the real plan (its in-walks come first).
    pub shift: Option<usize>,
    /// Seconds spent on the walks and the robots' assignment (part of the low level's time).
    pub expansion_s: Option<f64>,
    /// Why the first region's plan was not used, when this region is the wider one tried next.
    pub retried: Option<String>,
    /// Why the region's plan was not used (the plan is then the whole world's), if it was not.
    pub fallback: Option<String>,
}

impl RegionReport {
    /// The region, before any expansion.
    pub fn new(region: &Region) -> Self {
        RegionReport {
            origin: [region.origin.x, region.origin.y, region.origin.z],
            dims: [region.dims.x(), region.dims.y(), region.dims.z()],
            shift: None,
            expansion_s: None,
            retried: None,
            fallback: None,
        }
    }
}

#[cfg(test)]
mod tests;
