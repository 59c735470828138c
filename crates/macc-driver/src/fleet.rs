//! The fleet a plan may use (`--robots`).

use std::fmt;
use std::num::NonZeroUsize;
use std::str::FromStr;

/// The fleet: `--robots N` or `--robots auto` (RULES.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Robots {
    /// Every task may have its own robot, as in the published planner.
    Auto,
    /// At most this many robots; one robot runs the one-robot planner of the high level.
    Limited(NonZeroUsize),
}

impl Robots {
    /// One robot.
    pub const ONE: Robots = Robots::Limited(NonZeroUsize::MIN);
}

impl fmt::Display for Robots {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Robots::Auto => f.write_str("auto"),
            Robots::Limited(n) => write!(f, "{n}"),
        }
    }
}

impl FromStr for Robots {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.eq_ignore_ascii_case("auto") {
            return Ok(Robots::Auto);
        }
        s.parse::<NonZeroUsize>()
            .map(Robots::Limited)
            .map_err(|_| format!("`{s}` is not a positive number of robots or `auto`"))
    }
}
