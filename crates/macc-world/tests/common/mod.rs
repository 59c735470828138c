//! Small constructors shared by the integration tests.
#![allow(dead_code)]

use macc_world::{Action, Block, BlockLength, Carry, Cell, Dims, Occupancy, Pose, Rotation, World};

pub fn dims(x: i64, y: i64, z: i64) -> Dims {
    Dims::new(x, y, z).unwrap()
}

pub fn rot(r: u8) -> Rotation {
    Rotation::from_code(r).unwrap()
}

pub fn len(l: i64) -> BlockLength {
    BlockLength::new(l).unwrap()
}

pub fn carry(l: i64) -> Carry {
    Some(len(l))
}

pub fn block(l: i64, r: u8, x: i32, y: i32, z: i32) -> Block {
    Block::new(len(l), rot(r), Cell::new(x, y, z))
}

pub fn cube(x: i32, y: i32, z: i32) -> Block {
    block(1, 0, x, y, z)
}

pub fn pose(x: i32, y: i32, z: i32, r: u8) -> Pose {
    Pose::new(Cell::new(x, y, z), rot(r))
}

pub fn world(d: Dims, blocks: &[Block]) -> World {
    World::with_blocks(d, blocks.iter().copied()).unwrap()
}

pub fn occ(d: Dims, blocks: &[Block]) -> Occupancy {
    world(d, blocks).occupancy().clone()
}

pub fn enter(x: i32, y: i32, z: i32, r: u8, c: Carry) -> Action {
    Action::Enter {
        at: Cell::new(x, y, z),
        rotation: rot(r),
        carry: c,
    }
}

pub fn mv(x: i32, y: i32, z: i32) -> Action {
    Action::Move {
        to: Cell::new(x, y, z),
    }
}
