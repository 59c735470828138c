//! Scenario files (RULES.md §5): the project's RON, the published `.npy` suites and heightmap
//! `.txt` files. Every loader validates completely — bounds, overlaps, support, lengths, the npy
//! shape and dtype — and names the file, the block (index and coordinates) and the rule broken.

use crate::geometry::{Block, BlockLength, Cell, Dims, Rotation};
use crate::occupancy::Occupancy;
use crate::rules::is_supported;
use serde::Deserialize;
use std::fmt;
use std::path::{Path, PathBuf};

/// A construction problem: a world size and a goal structure, built from the empty world.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Scenario {
    /// The file name without its extension, or the RON file's `name`.
    pub name: String,
    /// The size of the world.
    pub dims: Dims,
    /// The goal blocks, in file order (the order is only a tie-break for planners).
    pub goal: Vec<Block>,
    /// A free-form description, if the RON file gives one.
    pub description: Option<String>,
    /// A default fleet size, if the file gives one.
    pub robots: Option<u32>,
}

/// A scenario file that cannot be used, and where.
#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", path.display())]
pub struct ScenarioError {
    /// The scenario file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub kind: ScenarioErrorKind,
}

/// What is wrong with a scenario file.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioErrorKind {
    /// The file cannot be read.
    #[error("cannot read: {0}")]
    Io(#[from] std::io::Error),
    /// The file name ends in none of `.ron`, `.npy`, `.txt`.
    #[error("unknown scenario extension (expected .ron, .npy or .txt)")]
    Extension,
    /// A `.ron` file that does not parse as a scenario; the parser's message.
    #[error("not a valid RON scenario: {0}")]
    Ron(String),
    /// A `.npy` file whose header or data cannot be read; what is wrong.
    #[error("not a valid .npy file: {0}")]
    Npy(String),
    /// A `.npy` array whose shape is not `N × 6`; the shape it has.
    #[error("the .npy array has shape {0:?}; a structure is an N x 6 array")]
    NpyShape(Vec<u64>),
    /// A `.npy` array whose element type is not little-endian int64; the dtype it has.
    #[error("the .npy array has dtype {0}; a structure is int64 (<i8)")]
    NpyDtype(String),
    /// A `.npy` structure loaded without a world size.
    #[error("a .npy structure holds no world size: give one with --world XxYxZ")]
    WorldRequired,
    /// The world size is not acceptable.
    #[error("{0}")]
    Dims(#[from] crate::geometry::DimsError),
    /// The file's world size differs from the one the caller asks for.
    #[error("the file says world {file} but {given} was requested")]
    WorldMismatch {
        /// The size the file gives.
        file: Dims,
        /// The size the caller asks for.
        given: Dims,
    },
    /// A `.npy` row that does not describe a block.
    #[error("row {index} {row:?}: {reason}")]
    Row {
        /// The row's position in the array, from 0.
        index: usize,
        /// The row's six values.
        row: Vec<i64>,
        /// What is wrong with it.
        reason: String,
    },
    /// A heightmap `.txt` entry that is not a height, or a row of the wrong width.
    #[error("line {line}, column {column}: {reason}")]
    Heightmap {
        /// The line of the file, from 1.
        line: usize,
        /// The entry within the line, from 1.
        column: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A goal block that breaks a rule.
    #[error("block {index} (centre {centre}): {rule}")]
    Block {
        /// The block's position in file order, from 0.
        index: usize,
        /// The block's centre as the file gives it.
        centre: FileCell,
        /// The rule it breaks.
        rule: BlockRule,
    },
    /// The goal structure has no block.
    #[error("the structure has no blocks")]
    Empty,
    /// A RON file that gives a fleet of zero robots.
    #[error("`robots: Some(0)` is a fleet of no robots: give at least 1, or leave the field out")]
    NoRobots,
}

/// Coordinates as the file gives them. A block far outside the world is reported with its real
/// coordinates, which need not fit the `i32` of a [`Cell`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FileCell {
    /// Position along x.
    pub x: i64,
    /// Position along y.
    pub y: i64,
    /// Level.
    pub z: i64,
}

impl From<Cell> for FileCell {
    fn from(c: Cell) -> Self {
        FileCell {
            x: c.x.into(),
            y: c.y.into(),
            z: c.z.into(),
        }
    }
}

impl fmt::Display for FileCell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {}, {})", self.x, self.y, self.z)
    }
}

/// The rule a goal block breaks.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BlockRule {
    /// The length the file gives is not odd in `1..=`[`BlockLength::MAX`].
    Length(i64),
    /// The rotation code the file gives is not 0 or 1.
    Rotation(i64),
    /// A cell of the block lies outside the world.
    OutsideWorld {
        /// The first cell found outside (the centre, if it is outside).
        cell: FileCell,
        /// The size of the world.
        dims: Dims,
    },
    /// A cell of the block is also a cell of an earlier block.
    Overlap {
        /// The shared cell.
        cell: Cell,
        /// The earlier block's position in file order.
        other: usize,
    },
    /// The block is not supported in the goal structure (RULES.md §1): it is above the floor,
    /// the cell below its centre is empty, and no pair of cells at `±d` along its axis one
    /// level down is filled.
    Unsupported,
}

impl fmt::Display for BlockRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BlockRule::Length(l) => write!(
                f,
                "length {l} is not odd and between 1 and {}",
                BlockLength::MAX
            ),
            BlockRule::Rotation(r) => write!(f, "rotation {r} is not 0 or 1"),
            BlockRule::OutsideWorld { cell, dims } => {
                write!(f, "cell {cell} is outside the {dims} world")
            }
            BlockRule::Overlap { cell, other } => write!(f, "cell {cell} overlaps block {other}"),
            BlockRule::Unsupported => {
                write!(f, "not supported (floating, or supported on one side only)")
            }
        }
    }
}

/// One block as a file gives it, before validation.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBlock {
    length: i64,
    rotation: i64,
    at: (i64, i64, i64),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename = "Scenario")]
struct RonScenario {
    name: String,
    world: (i64, i64, i64),
    blocks: Vec<RawBlock>,
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    robots: Option<u32>,
}

impl Scenario {
    /// Loads a scenario by extension: `.ron`, `.npy` (needs `world`) or `.txt` (heightmap; world
    /// `Z` = max height + 1 unless `world` is given). For `.ron`, a given `world` must match.
    pub fn load(path: &Path, world: Option<Dims>) -> Result<Scenario, ScenarioError> {
        let err = |kind| ScenarioError {
            path: path.to_path_buf(),
            kind,
        };
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let result = match ext.as_deref() {
            Some("ron") => {
                let text = std::fs::read_to_string(path).map_err(|e| err(e.into()))?;
                Scenario::from_ron(&text, world)
            }
            Some("npy") => {
                let bytes = std::fs::read(path).map_err(|e| err(e.into()))?;
                let dims = world.ok_or(ScenarioErrorKind::WorldRequired).map_err(err)?;
                Scenario::from_npy(&name, &bytes, dims)
            }
            Some("txt") => {
                let text = std::fs::read_to_string(path).map_err(|e| err(e.into()))?;
                Scenario::from_heightmap(&name, &text, world)
            }
            _ => Err(ScenarioErrorKind::Extension),
        };
        result.map_err(err)
    }

    /// Parses the project's RON format.
    pub fn from_ron(text: &str, world: Option<Dims>) -> Result<Scenario, ScenarioErrorKind> {
        let raw: RonScenario =
            ron::from_str(text).map_err(|e| ScenarioErrorKind::Ron(e.to_string()))?;
        let (x, y, z) = raw.world;
        let dims = Dims::new(x, y, z)?;
        if let Some(given) = world.filter(|&g| g != dims) {
            return Err(ScenarioErrorKind::WorldMismatch { file: dims, given });
        }
        // RULES.md §5's default fleet: like `--robots`, it has at least one robot.
        if raw.robots == Some(0) {
            return Err(ScenarioErrorKind::NoRobots);
        }
        let goal = checked_structure(dims, &raw.blocks)?;
        Ok(Scenario {
            name: raw.name,
            dims,
            goal,
            description: raw.description,
            robots: raw.robots,
        })
    }

    /// Parses a published `.npy` structure: an `N × 6` int64 array of rows `(1, L, r, x, y, z)`.
    pub fn from_npy(name: &str, bytes: &[u8], dims: Dims) -> Result<Scenario, ScenarioErrorKind> {
        let rows = npy_rows(bytes)?;
        let mut blocks = Vec::with_capacity(rows.len());
        for (index, row) in rows.iter().enumerate() {
            if row[0] != 1 {
                return Err(ScenarioErrorKind::Row {
                    index,
                    row: row.to_vec(),
                    reason: format!(
                        "first column is {}; a structure file has 1 in every row",
                        row[0]
                    ),
                });
            }
            blocks.push(RawBlock {
                length: row[1],
                rotation: row[2],
                at: (row[3], row[4], row[5]),
            });
        }
        let goal = checked_structure(dims, &blocks)?;
        Ok(Scenario {
            name: name.to_string(),
            dims,
            goal,
            description: None,
            robots: None,
        })
    }

    /// Parses a heightmap: one row per x, one column per y, each a tower of length-1 blocks.
    pub fn from_heightmap(
        name: &str,
        text: &str,
        world: Option<Dims>,
    ) -> Result<Scenario, ScenarioErrorKind> {
        let mut heights: Vec<Vec<i64>> = Vec::new();
        for (l, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let mut row = Vec::new();
            for (c, word) in line.split_whitespace().enumerate() {
                let h: i64 = word.parse().map_err(|_| ScenarioErrorKind::Heightmap {
                    line: l + 1,
                    column: c + 1,
                    reason: format!("`{word}` is not a non-negative integer"),
                })?;
                if h < 0 {
                    return Err(ScenarioErrorKind::Heightmap {
                        line: l + 1,
                        column: c + 1,
                        reason: format!("height {h} is negative"),
                    });
                }
                row.push(h);
            }
            if let Some(first) = heights.first()
                && first.len() != row.len()
            {
                return Err(ScenarioErrorKind::Heightmap {
                    line: l + 1,
                    column: row.len().min(first.len()) + 1,
                    reason: format!(
                        "row has {} heights, the first row has {}",
                        row.len(),
                        first.len()
                    ),
                });
            }
            heights.push(row);
        }
        if heights.is_empty() {
            return Err(ScenarioErrorKind::Empty);
        }
        let max_h = heights.iter().flatten().copied().max().unwrap_or(0);
        let dims = match world {
            Some(d) => d,
            None => Dims::new(
                heights.len() as i64,
                heights[0].len() as i64,
                max_h.saturating_add(1),
            )?,
        };
        // A tower taller than the world fails the bounds check at its first cell above the top;
        // generating the rest of it (possibly ~2^63 cubes) would only exhaust memory.
        let cap = i64::from(dims.z()) + 1;
        let blocks: Vec<RawBlock> = heights
            .iter()
            .enumerate()
            .flat_map(|(x, row)| {
                row.iter().enumerate().flat_map(move |(y, &h)| {
                    (0..h.min(cap)).map(move |z| RawBlock {
                        length: 1,
                        rotation: 0,
                        at: (x as i64, y as i64, z),
                    })
                })
            })
            .collect();
        let goal = checked_structure(dims, &blocks)?;
        Ok(Scenario {
            name: name.to_string(),
            dims,
            goal,
            description: None,
            robots: None,
        })
    }

    /// The goal's occupancy.
    pub fn goal_occupancy(&self) -> Occupancy {
        let mut occ = Occupancy::empty(self.dims);
        for b in &self.goal {
            occ.set_block(b, true);
        }
        occ
    }

    /// The structure printed layer by layer, bottom first, one text row per y (y downwards),
    /// one character per x: `.` empty, `o` a cube; a longer block along x is drawn `<=>`
    /// (`<===>` for length 5) and one along y `^`, `|`…, `v` downwards, so that two blocks
    /// lying end to end stay distinguishable.
    pub fn render_layers(&self) -> String {
        let d = self.dims;
        let mut grid = vec!['.'; d.cell_count()];
        for b in &self.goal {
            let h = b.length.half();
            for (i, c) in b.cells().enumerate() {
                let end = i as i32 - h;
                let ch = match (b.length.get(), b.rotation) {
                    (1, _) => 'o',
                    (_, Rotation::AlongX) if end == -h => '<',
                    (_, Rotation::AlongX) if end == h => '>',
                    (_, Rotation::AlongX) => '=',
                    (_, Rotation::AlongY) if end == -h => '^',
                    (_, Rotation::AlongY) if end == h => 'v',
                    (_, Rotation::AlongY) => '|',
                };
                grid[d.index_unchecked(c)] = ch;
            }
        }
        let mut out = format!(
            "{}: world {}, {} blocks (x to the right, y downwards)\n",
            self.name,
            d,
            self.goal.len()
        );
        for z in 0..d.z() {
            out.push_str(&format!("z = {z}\n"));
            for y in 0..d.y() {
                let row: String = (0..d.x())
                    .map(|x| grid[d.index_unchecked(Cell::new(x, y, z))])
                    .collect();
                out.push_str(&row);
                out.push('\n');
            }
        }
        out
    }
}

/// Validates raw blocks: lengths, rotations, bounds, overlaps, and support in the full goal.
fn checked_structure(dims: Dims, raw: &[RawBlock]) -> Result<Vec<Block>, ScenarioErrorKind> {
    if raw.is_empty() {
        return Err(ScenarioErrorKind::Empty);
    }
    let mut owner: Vec<Option<usize>> = vec![None; dims.cell_count()];
    let mut blocks = Vec::with_capacity(raw.len());
    for (index, r) in raw.iter().enumerate() {
        let (x, y, z) = r.at;
        let fail = |rule| ScenarioErrorKind::Block {
            index,
            centre: FileCell { x, y, z },
            rule,
        };
        let length = BlockLength::new(r.length).ok_or_else(|| fail(BlockRule::Length(r.length)))?;
        let rotation = u8::try_from(r.rotation)
            .ok()
            .and_then(Rotation::from_code)
            .ok_or_else(|| fail(BlockRule::Rotation(r.rotation)))?;
        // The centre is checked in the file's i64 first: a centre inside the world fits a `Cell`
        // exactly (and its ends cannot overflow), one outside is reported with its real value.
        let outside = |cell: FileCell| fail(BlockRule::OutsideWorld { cell, dims });
        if !contains(dims, FileCell { x, y, z }) {
            return Err(outside(FileCell { x, y, z }));
        }
        let centre = Cell::new(x as i32, y as i32, z as i32);
        let block = Block::new(length, rotation, centre);
        for cell in block.cells() {
            let Some(i) = dims.index(cell) else {
                return Err(outside(cell.into()));
            };
            if let Some(other) = owner[i] {
                return Err(fail(BlockRule::Overlap { cell, other }));
            }
            owner[i] = Some(index);
        }
        blocks.push(block);
    }
    let mut occ = Occupancy::empty(dims);
    for b in &blocks {
        occ.set_block(b, true);
    }
    if let Some(index) = blocks.iter().position(|b| !is_supported(&occ, b)) {
        return Err(ScenarioErrorKind::Block {
            index,
            centre: blocks[index].centre.into(),
            rule: BlockRule::Unsupported,
        });
    }
    Ok(blocks)
}

/// Whether file coordinates name a cell of the world.
fn contains(dims: Dims, c: FileCell) -> bool {
    (0..i64::from(dims.x())).contains(&c.x)
        && (0..i64::from(dims.y())).contains(&c.y)
        && (0..i64::from(dims.z())).contains(&c.z)
}

/// The rows of an `N × 6` int64 `.npy` array (C or Fortran order).
fn npy_rows(bytes: &[u8]) -> Result<Vec<[i64; 6]>, ScenarioErrorKind> {
    npy_shape_is_sane(bytes)?;
    let npy = npyz::NpyFile::new(bytes).map_err(|e| ScenarioErrorKind::Npy(e.to_string()))?;
    let shape = npy.shape().to_vec();
    if shape.len() != 2 || shape[1] != 6 {
        return Err(ScenarioErrorKind::NpyShape(shape));
    }
    let descr = npy.dtype().descr();
    if descr != "'<i8'" {
        return Err(ScenarioErrorKind::NpyDtype(descr));
    }
    // The header's shape is untrusted: a huge row count must not overflow or allocate before
    // the data is read, so it is checked against the bytes actually present. More data than the
    // shape says is rejected too: the file is then not the N x 6 structure it claims to be
    // (a truncated header or a wrong shape), and its extra rows would be silently ignored.
    let n = usize::try_from(shape[0]).unwrap_or(usize::MAX);
    let have = npy_data_start(bytes).map_or(0, |start| bytes.len().saturating_sub(start));
    match n.checked_mul(6 * 8) {
        Some(need) if need == have => {}
        Some(need) if need < have => {
            let extra = have - need;
            let unit = if extra == 1 { "byte" } else { "bytes" };
            return Err(ScenarioErrorKind::Npy(format!(
                "the file has {extra} {unit} of data after the {n} x 6 array of its header's shape"
            )));
        }
        _ => {
            return Err(ScenarioErrorKind::Npy(format!(
                "shape {shape:?} needs more data than the {have} bytes after the header"
            )));
        }
    }
    let fortran = npy.order() == npyz::Order::Fortran;
    let data: Vec<i64> = npy
        .into_vec()
        .map_err(|e| ScenarioErrorKind::Npy(e.to_string()))?;
    if data.len() != n * 6 {
        return Err(ScenarioErrorKind::Npy(format!(
            "{} values for shape {shape:?}",
            data.len()
        )));
    }
    Ok((0..n)
        .map(|i| {
            std::array::from_fn(|j| {
                if fortran {
                    data[j * n + i]
                } else {
                    data[i * 6 + j]
                }
            })
        })
        .collect())
}

/// Where the header dict of a `.npy` file starts and how long it is (with its padding), from the
/// preamble: magic, version, then a u16 (version 1) or u32 (versions 2 and 3) little-endian
/// length. `None` when the file is too short to have a preamble or has no magic.
fn npy_header_span(bytes: &[u8]) -> Option<(usize, usize)> {
    if bytes.len() < 12 || !bytes.starts_with(b"\x93NUMPY") {
        return None;
    }
    Some(match bytes[6] {
        1 => (10, u16::from_le_bytes([bytes[8], bytes[9]]) as usize),
        _ => (
            12,
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
        ),
    })
}

/// Where the array data of a `.npy` file starts: right after the header.
fn npy_data_start(bytes: &[u8]) -> Option<usize> {
    npy_header_span(bytes).and_then(|(start, len)| start.checked_add(len))
}

/// Rejects a header whose shape's element count overflows before handing the file to `npyz`,
/// which multiplies the dimensions unchecked (a panic in debug builds). Headers this check cannot
/// find its way through are left for `npyz` to report.
fn npy_shape_is_sane(bytes: &[u8]) -> Result<(), ScenarioErrorKind> {
    let Some((start, len)) = npy_header_span(bytes) else {
        return Ok(());
    };
    let Some(header) = bytes.get(start..start.saturating_add(len)) else {
        return Ok(());
    };
    let header = String::from_utf8_lossy(header);
    let Some(after) = header.find("'shape'").map(|i| &header[i..]) else {
        return Ok(());
    };
    let (Some(open), Some(close)) = (after.find('('), after.find(')')) else {
        return Ok(());
    };
    if close < open {
        return Ok(());
    }
    let mut count: u64 = 1;
    for dim in after[open + 1..close].split(',').map(str::trim) {
        if dim.is_empty() {
            continue;
        }
        let fits = dim.parse::<u64>().ok().and_then(|d| count.checked_mul(d));
        match fits {
            Some(c) => count = c,
            None => {
                return Err(ScenarioErrorKind::Npy(format!(
                    "the header's shape ({}) is too large",
                    &after[open + 1..close]
                )));
            }
        }
    }
    Ok(())
}
