//! The plan file format of RULES.md §6 (`macc-plan/1`), in JSON or RON.
//!
//! Primitive actions are written as in RULES.md: `"wait"`, `"turn"`, `"exit"`,
//! `{ "enter": { "at": [x, y, z], "rotation": r, "carry": L | null } }`,
//! `{ "move": { "to": [x, y, z] } }`, `{ "place": { "length": L, "rotation": r, "at": [x, y, z] } }`
//! and `{ "pickup": { ... } }`.

use crate::geometry::{Block, BlockLength, Cell, Rotation};
use crate::rules::Action;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The format tag every plan file carries.
pub const PLAN_FORMAT: &str = "macc-plan/1";

/// A multi-robot plan: one action list per robot; action `k` happens in step `k`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// The format tag, [`PLAN_FORMAT`] in every valid plan.
    pub format: String,
    /// The robots' action lists; robot `i` is the `i`-th entry.
    pub robots: Vec<RobotPlan>,
    /// Free-form statistics (ignored by the validator).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stats: Option<serde_json::Value>,
}

/// The actions of one robot, from `t = 0`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotPlan {
    /// Action `k` happens in step `k`; the list ends when the robot is done.
    pub actions: Vec<Action>,
}

/// The file form of an [`Action`].
#[derive(Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
enum ActionWire {
    Wait,
    Enter {
        at: Cell,
        rotation: Rotation,
        #[serde(default)]
        carry: Option<BlockLength>,
    },
    Move {
        to: Cell,
    },
    Turn,
    Exit,
    Place(Block),
    Pickup(Block),
}

impl Serialize for Action {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let wire = match *self {
            Action::Wait => ActionWire::Wait,
            Action::Enter {
                at,
                rotation,
                carry,
            } => ActionWire::Enter {
                at,
                rotation,
                carry,
            },
            Action::Move { to } => ActionWire::Move { to },
            Action::Turn => ActionWire::Turn,
            Action::Exit => ActionWire::Exit,
            Action::Place(b) => ActionWire::Place(b),
            Action::Pickup(b) => ActionWire::Pickup(b),
        };
        wire.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Action {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(match ActionWire::deserialize(d)? {
            ActionWire::Wait => Action::Wait,
            ActionWire::Enter {
                at,
                rotation,
                carry,
            } => Action::Enter {
                at,
                rotation,
                carry,
            },
            ActionWire::Move { to } => Action::Move { to },
            ActionWire::Turn => Action::Turn,
            ActionWire::Exit => Action::Exit,
            ActionWire::Place(b) => Action::Place(b),
            ActionWire::Pickup(b) => Action::Pickup(b),
        })
    }
}

/// A plan file that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The plan file.
        path: PathBuf,
        /// The reading error.
        source: std::io::Error,
    },
    /// A `.json` file that does not parse as a plan.
    #[error("{path}: not a valid JSON plan: {message}")]
    Json {
        /// The plan file.
        path: PathBuf,
        /// The parser's message, with its position.
        message: String,
    },
    /// A `.ron` file that does not parse as a plan.
    #[error("{path}: not a valid RON plan: {message}")]
    Ron {
        /// The plan file.
        path: PathBuf,
        /// The parser's message, with its position.
        message: String,
    },
    /// The file parses but its format tag is not [`PLAN_FORMAT`].
    #[error("{path}: format is `{found}`, expected `{PLAN_FORMAT}`")]
    Format {
        /// The plan file.
        path: PathBuf,
        /// The format tag the file gives.
        found: String,
    },
    /// The file name ends in neither `.json` nor `.ron`.
    #[error("{path}: plan files end in .json or .ron")]
    Extension {
        /// The plan file.
        path: PathBuf,
    },
}

impl Plan {
    /// A plan of the given action lists, one per robot, tagged [`PLAN_FORMAT`], without stats.
    pub fn new(robots: Vec<Vec<Action>>) -> Self {
        Plan {
            format: PLAN_FORMAT.to_string(),
            robots: robots
                .into_iter()
                .map(|actions| RobotPlan { actions })
                .collect(),
            stats: None,
        }
    }

    /// Reads a `.json` or `.ron` plan file and checks its format tag.
    pub fn load(path: &Path) -> Result<Plan, PlanError> {
        let text = std::fs::read_to_string(path).map_err(|source| PlanError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let plan: Plan = match extension(path).as_deref() {
            Some("json") => serde_json::from_str(&text).map_err(|e| PlanError::Json {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?,
            Some("ron") => ron::from_str(&text).map_err(|e| PlanError::Ron {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?,
            _ => {
                return Err(PlanError::Extension {
                    path: path.to_path_buf(),
                });
            }
        };
        if plan.format != PLAN_FORMAT {
            return Err(PlanError::Format {
                path: path.to_path_buf(),
                found: plan.format,
            });
        }
        Ok(plan)
    }

    /// The plan as pretty JSON, one action per line.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("plans always serialise")
    }

    /// The plan as RON.
    pub fn to_ron(&self) -> String {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())
            .expect("plans always serialise")
    }

    /// Writes the plan as JSON or RON, chosen by the file extension.
    pub fn save(&self, path: &Path) -> Result<(), PlanError> {
        let text = match extension(path).as_deref() {
            Some("json") => self.to_json(),
            Some("ron") => self.to_ron(),
            _ => {
                return Err(PlanError::Extension {
                    path: path.to_path_buf(),
                });
            }
        };
        std::fs::write(path, text + "\n").map_err(|source| PlanError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Number of steps until the last robot is back at the depot (trailing waits do not count).
    pub fn makespan(&self) -> usize {
        self.robots
            .iter()
            .map(|r| {
                r.actions
                    .iter()
                    .rposition(|a| *a != Action::Wait)
                    .map_or(0, |i| i + 1)
            })
            .max()
            .unwrap_or(0)
    }

    /// Number of robots that enter the world at least once.
    pub fn robots_used(&self) -> usize {
        self.robots
            .iter()
            .filter(|r| r.actions.iter().any(|a| matches!(a, Action::Enter { .. })))
            .count()
    }

    /// Number of non-wait actions over all robots.
    pub fn sum_of_costs(&self) -> u64 {
        self.robots
            .iter()
            .flat_map(|r| &r.actions)
            .map(Action::cost)
            .sum()
    }
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
}
