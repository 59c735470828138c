//! Cells, world dimensions, rotations, block lengths, blocks and robot poses (RULES.md §1–2).

use serde::{Deserialize, Serialize};
use std::fmt;

/// A cell `(x, y, z)` of the grid. Coordinates are signed so that neighbours of border cells
/// (outside the world) are representable; [`Dims::contains`] tells whether a cell is inside.
///
/// Files may only hold coordinates within ±[`Cell::MAX_COORD`]: the rules add small offsets to
/// cells (block ends, the cell above, moves), and this bound keeps that arithmetic from ever
/// overflowing, whatever a plan file says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "[i64; 3]", into = "[i32; 3]")]
pub struct Cell {
    /// Position along x (0 is the first column inside the world).
    pub x: i32,
    /// Position along y.
    pub y: i32,
    /// Level: 0 is the floor layer, `z + 1` the cell above `z`.
    pub z: i32,
}

impl Cell {
    /// The largest coordinate magnitude a file may give (far beyond any world's extent).
    pub const MAX_COORD: i64 = 1 << 24;

    /// The cell `(x, y, z)`.
    pub const fn new(x: i32, y: i32, z: i32) -> Self {
        Self { x, y, z }
    }

    /// The cell offset by `(dx, dy, dz)`.
    pub const fn offset(self, dx: i32, dy: i32, dz: i32) -> Self {
        Self::new(self.x + dx, self.y + dy, self.z + dz)
    }

    /// The cell one level lower (`z − 1`).
    pub const fn below(self) -> Self {
        self.offset(0, 0, -1)
    }

    /// The cell one level higher (`z + 1`).
    pub const fn above(self) -> Self {
        self.offset(0, 0, 1)
    }
}

impl From<[i32; 3]> for Cell {
    fn from([x, y, z]: [i32; 3]) -> Self {
        Self::new(x, y, z)
    }
}

impl TryFrom<[i64; 3]> for Cell {
    type Error = String;
    fn try_from(v: [i64; 3]) -> Result<Self, String> {
        if v.iter().any(|c| c.abs() > Cell::MAX_COORD) {
            return Err(format!(
                "cell {v:?}: coordinates must lie within ±{}",
                Cell::MAX_COORD
            ));
        }
        Ok(Cell::new(v[0] as i32, v[1] as i32, v[2] as i32))
    }
}

impl From<Cell> for [i32; 3] {
    fn from(c: Cell) -> Self {
        [c.x, c.y, c.z]
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {}, {})", self.x, self.y, self.z)
    }
}

/// The size `X × Y × Z` of a world. Every extent is at least 1 and the cell count fits in
/// [`Dims::MAX_CELLS`], so cell indices fit in `u32`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "[i64; 3]", into = "[i32; 3]")]
pub struct Dims {
    x: i32,
    y: i32,
    z: i32,
}

/// Why a world size is not acceptable.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DimsError {
    /// Some extent `(X, Y, Z)` is 0 or negative.
    #[error("world size {0}x{1}x{2}: every extent must be at least 1")]
    NonPositive(i64, i64, i64),
    /// The extents `(X, Y, Z)` give more than [`Dims::MAX_CELLS`] cells.
    #[error("world size {0}x{1}x{2} has more than {max} cells", max = Dims::MAX_CELLS)]
    TooLarge(i64, i64, i64),
    /// The text is not three integers joined by `x`.
    #[error("world size `{0}` is not of the form XxYxZ (for example 10x10x5)")]
    Syntax(String),
}

impl Dims {
    /// The largest supported number of cells (a 256 × 256 × 64 world).
    pub const MAX_CELLS: i64 = 1 << 22;

    /// The size `x × y × z`, if every extent is at least 1 and the world has at most
    /// [`Dims::MAX_CELLS`] cells.
    pub fn new(x: i64, y: i64, z: i64) -> Result<Self, DimsError> {
        if x < 1 || y < 1 || z < 1 {
            return Err(DimsError::NonPositive(x, y, z));
        }
        if x.saturating_mul(y).saturating_mul(z) > Self::MAX_CELLS {
            return Err(DimsError::TooLarge(x, y, z));
        }
        Ok(Self {
            x: x as i32,
            y: y as i32,
            z: z as i32,
        })
    }

    /// The extent `X` along x, in cells (at least 1).
    pub const fn x(self) -> i32 {
        self.x
    }
    /// The extent `Y` along y, in cells (at least 1).
    pub const fn y(self) -> i32 {
        self.y
    }
    /// The extent `Z` along z: the number of levels (at least 1).
    pub const fn z(self) -> i32 {
        self.z
    }

    /// Number of cells `X·Y·Z`.
    pub const fn cell_count(self) -> usize {
        (self.x as usize) * (self.y as usize) * (self.z as usize)
    }

    /// Whether `c` lies inside the world (`0 ≤ x < X`, `0 ≤ y < Y`, `0 ≤ z < Z`).
    pub const fn contains(self, c: Cell) -> bool {
        c.x >= 0 && c.y >= 0 && c.z >= 0 && c.x < self.x && c.y < self.y && c.z < self.z
    }

    /// The dense index of an in-world cell (x fastest, then y, then z), or `None` outside.
    pub const fn index(self, c: Cell) -> Option<usize> {
        if self.contains(c) {
            Some(self.index_unchecked(c))
        } else {
            None
        }
    }

    /// Index of a cell known to be inside the world.
    pub const fn index_unchecked(self, c: Cell) -> usize {
        ((c.z * self.y + c.y) * self.x + c.x) as usize
    }

    /// The cell of a dense index (inverse of [`Dims::index`]).
    pub const fn cell(self, index: usize) -> Cell {
        let i = index as i32;
        Cell::new(i % self.x, (i / self.x) % self.y, i / (self.x * self.y))
    }

    /// A boundary cell: `z = 0` on the outer ring of the floor, where robots enter and exit.
    pub const fn is_boundary(self, c: Cell) -> bool {
        self.contains(c)
            && c.z == 0
            && (c.x == 0 || c.y == 0 || c.x == self.x - 1 || c.y == self.y - 1)
    }

    /// Every boundary cell, in a fixed order (by index).
    pub fn boundary_cells(self) -> impl Iterator<Item = Cell> {
        (0..self.x)
            .flat_map(move |x| (0..self.y).map(move |y| Cell::new(x, y, 0)))
            .filter(move |&c| self.is_boundary(c))
    }

    /// Parses `XxYxZ`, e.g. `10x10x5`.
    pub fn parse(text: &str) -> Result<Self, DimsError> {
        let parts: Vec<&str> = text.trim().split(['x', 'X']).collect();
        let nums: Option<Vec<i64>> = (parts.len() == 3)
            .then(|| parts.iter().map(|p| p.trim().parse().ok()).collect())
            .flatten();
        match nums.as_deref() {
            Some(&[x, y, z]) => Self::new(x, y, z),
            _ => Err(DimsError::Syntax(text.to_string())),
        }
    }
}

impl TryFrom<[i64; 3]> for Dims {
    type Error = DimsError;
    fn try_from([x, y, z]: [i64; 3]) -> Result<Self, DimsError> {
        Self::new(x, y, z)
    }
}

impl From<Dims> for [i32; 3] {
    fn from(d: Dims) -> Self {
        [d.x, d.y, d.z]
    }
}

impl fmt::Display for Dims {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}x{}x{}", self.x, self.y, self.z)
    }
}

/// The rotation of a block or a robot (RULES.md §1–2).
///
/// A block with [`Rotation::AlongX`] has its long axis along x; a robot with that rotation
/// carries its block along x and therefore drives along y.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "u8", into = "u8")]
pub enum Rotation {
    /// Code 0: long axis along x; a robot drives along y.
    AlongX = 0,
    /// Code 1: long axis along y; a robot drives along x.
    AlongY = 1,
}

impl Rotation {
    /// Both rotations, in code order.
    pub const BOTH: [Rotation; 2] = [Rotation::AlongX, Rotation::AlongY];

    /// The file code of the rotation: 0 for [`Rotation::AlongX`], 1 for [`Rotation::AlongY`].
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The rotation of a file code, or `None` for a code other than 0 or 1.
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Rotation::AlongX),
            1 => Some(Rotation::AlongY),
            _ => None,
        }
    }

    /// The other rotation (a quarter turn).
    pub const fn flipped(self) -> Self {
        match self {
            Rotation::AlongX => Rotation::AlongY,
            Rotation::AlongY => Rotation::AlongX,
        }
    }

    /// Unit step `(dx, dy)` along the long axis.
    pub const fn long_axis(self) -> (i32, i32) {
        match self {
            Rotation::AlongX => (1, 0),
            Rotation::AlongY => (0, 1),
        }
    }

    /// Unit step `(dx, dy)` along the driving axis of a robot with this rotation (the axis
    /// perpendicular to the carried block).
    pub const fn drive_axis(self) -> (i32, i32) {
        match self {
            Rotation::AlongX => (0, 1),
            Rotation::AlongY => (1, 0),
        }
    }
}

impl TryFrom<u8> for Rotation {
    type Error = String;
    fn try_from(code: u8) -> Result<Self, String> {
        Rotation::from_code(code).ok_or_else(|| format!("rotation must be 0 or 1, not {code}"))
    }
}

impl From<Rotation> for u8 {
    fn from(r: Rotation) -> u8 {
        r.code()
    }
}

/// The length of a block: odd, from 1 to [`BlockLength::MAX`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "i64", into = "u8")]
pub struct BlockLength(u8);

impl BlockLength {
    /// Longest supported block.
    pub const MAX: u8 = 15;
    /// A cube: length 1.
    pub const ONE: BlockLength = BlockLength(1);
    /// Length 3.
    pub const THREE: BlockLength = BlockLength(3);
    /// Length 5.
    pub const FIVE: BlockLength = BlockLength(5);

    /// An odd length in `1..=MAX`, else `None`.
    pub const fn new(length: i64) -> Option<Self> {
        if length >= 1 && length <= Self::MAX as i64 && length % 2 == 1 {
            Some(Self(length as u8))
        } else {
            None
        }
    }

    /// The length `L` in cells: odd, in `1..=MAX`.
    pub const fn get(self) -> u8 {
        self.0
    }

    /// `h = L / 2`: the block reaches `h` cells either side of its centre.
    pub const fn half(self) -> i32 {
        (self.0 / 2) as i32
    }
}

impl TryFrom<i64> for BlockLength {
    type Error = String;
    fn try_from(v: i64) -> Result<Self, String> {
        BlockLength::new(v).ok_or_else(|| {
            format!(
                "block length must be odd and between 1 and {}, not {v}",
                BlockLength::MAX
            )
        })
    }
}

impl From<BlockLength> for u8 {
    fn from(l: BlockLength) -> u8 {
        l.0
    }
}

impl fmt::Display for BlockLength {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// What a robot holds: nothing, or a block of some length.
pub type Carry = Option<BlockLength>;

/// A cuboid block: length, rotation, centre cell. Written in files as
/// `{ "length": L, "rotation": r, "at": [x, y, z] }`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(from = "BlockWire", into = "BlockWire")]
pub struct Block {
    /// The number of cells the block fills along its long axis.
    pub length: BlockLength,
    /// The direction of the long axis.
    pub rotation: Rotation,
    /// The middle cell of the block (`at` in files).
    pub centre: Cell,
}

/// The file form of a [`Block`].
#[derive(Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BlockWire {
    length: BlockLength,
    rotation: Rotation,
    at: Cell,
}

impl From<BlockWire> for Block {
    fn from(w: BlockWire) -> Self {
        Block::new(w.length, w.rotation, w.at)
    }
}

impl From<Block> for BlockWire {
    fn from(b: Block) -> Self {
        BlockWire {
            length: b.length,
            rotation: b.rotation,
            at: b.centre,
        }
    }
}

impl Block {
    /// The block of `length` cells along `rotation`'s long axis, centred on `centre`.
    pub const fn new(length: BlockLength, rotation: Rotation, centre: Cell) -> Self {
        Self {
            length,
            rotation,
            centre,
        }
    }

    /// The cells the block fills, from one end to the other.
    pub fn cells(&self) -> impl Iterator<Item = Cell> + use<> {
        span_cells(self.length, self.rotation, self.centre)
    }

    /// The two access locations (RULES.md §3): the cells either side of the centre along the
    /// driving axis of a robot with the block's rotation, at the block's level, facing `rotation`.
    pub fn access_locations(&self) -> [Pose; 2] {
        let (dx, dy) = self.rotation.drive_axis();
        [-1, 1].map(|s| Pose::new(self.centre.offset(s * dx, s * dy, 0), self.rotation))
    }

    /// Equal as goal blocks: same length and centre, and the same rotation unless `L = 1`
    /// (RULES.md §4.4).
    pub fn same_goal_block(&self, other: &Block) -> bool {
        self.length == other.length
            && self.centre == other.centre
            && (self.rotation == other.rotation || self.length == BlockLength::ONE)
    }

    /// The blocks that are [`Block::same_goal_block`] as this one: itself, then for `L = 1` the
    /// block turned (the same cell, handled from the other two sides).
    pub fn goal_alternatives(self) -> impl Iterator<Item = Block> {
        let turned = (self.length == BlockLength::ONE).then(|| self.turned());
        std::iter::once(self).chain(turned)
    }

    /// The block with the other rotation (the same centre and length).
    pub fn turned(self) -> Block {
        Block {
            rotation: self.rotation.flipped(),
            ..self
        }
    }
}

impl fmt::Display for Block {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "length {} rotation {} at {}",
            self.length,
            self.rotation.code(),
            self.centre
        )
    }
}

/// The cells `cells(L, r, centre)`: `L` cells along the long axis of `r`, centred on `centre`.
pub fn span_cells(
    length: BlockLength,
    rotation: Rotation,
    centre: Cell,
) -> impl Iterator<Item = Cell> + use<> {
    let h = length.half();
    let (ax, ay) = rotation.long_axis();
    (-h..=h).map(move |d| centre.offset(d * ax, d * ay, 0))
}

/// Where a robot stands and which way it is rotated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Pose {
    /// The cell the robot stands in.
    pub cell: Cell,
    /// The robot's rotation: the long axis of a block it carries.
    pub rotation: Rotation,
}

impl Pose {
    /// The robot in `cell` with `rotation`.
    pub const fn new(cell: Cell, rotation: Rotation) -> Self {
        Self { cell, rotation }
    }

    /// The dense index of an in-world pose: `2 · cell index + rotation`.
    pub fn index(self, dims: Dims) -> Option<usize> {
        dims.index(self.cell)
            .map(|i| 2 * i + self.rotation.code() as usize)
    }

    /// Inverse of [`Pose::index`].
    pub fn from_index(dims: Dims, index: usize) -> Self {
        let rotation = if index & 1 == 0 {
            Rotation::AlongX
        } else {
            Rotation::AlongY
        };
        Pose::new(dims.cell(index / 2), rotation)
    }

    /// The cells one step forward and back along the driving axis (same level).
    pub fn drive_neighbours(self) -> [Cell; 2] {
        let (dx, dy) = self.rotation.drive_axis();
        [self.cell.offset(dx, dy, 0), self.cell.offset(-dx, -dy, 0)]
    }
}

impl fmt::Display for Pose {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} rotation {}", self.cell, self.rotation.code())
    }
}
