//! `macc generate`: random test structures drawn like the paper's test set.
//!
//! Each block: length uniform in {1, 3, 5}, rotation uniform in {0, 1}, level `z` drawn from
//! `[0, 1, 1, 1, 2, 2, 2, 3, 3, 3]` and clipped to the top level of the world, `x` and `y` uniform
//! over the world. A draw is rejected unless the block is inside the world, overlaps no earlier
//! block and is supported by the earlier blocks (RULES.md §1); so every prefix of the structure
//! stands, and so does the whole. Each block gets at most [`MAX_ATTEMPTS`] draws.
//!
//! Structure `i` of seed `S` comes from a ChaCha8 generator seeded with `S` on stream `i`, so it
//! does not depend on how many structures are generated.

use macc_world::{Block, BlockLength, Cell, Dims, Occupancy, Rotation, Scenario, is_supported};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Draws per block before giving up.
pub const MAX_ATTEMPTS: usize = 100_000;

/// The level weights of the paper's generator.
const LEVELS: [i32; 10] = [0, 1, 1, 1, 2, 2, 2, 3, 3, 3];

/// Why no structure could be generated.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    #[error(
        "no place for block {block} of structure {index} after {MAX_ATTEMPTS} draws (the {dims} world is too small or too full for {blocks} blocks)"
    )]
    /// A block found no free place within the draws allowed.
    NoRoom {
        /// The structure's number in the suite.
        index: u64,
        /// The block that found no place.
        block: usize,
        /// The blocks asked for per structure.
        blocks: usize,
        /// The world size.
        dims: Dims,
    },
    #[error("a {from} structure does not fit in a {to} world")]
    /// The world to centre a structure in is smaller than the structure's own.
    WorldTooSmall {
        /// The structure's world.
        from: Dims,
        /// The world asked for.
        to: Dims,
    },
    #[error("the number of blocks must be at least 1")]
    /// Zero blocks were asked for.
    NoBlocks,
    #[error("{}: {source}", path.display())]
    /// The output folder or a file in it cannot be written.
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
}

/// The file name of structure `index`: `random_<X>x<Y>x<Z>_<B>block_s<S>_n<i>`.
pub fn structure_name(dims: Dims, blocks: usize, seed: u64, index: u64) -> String {
    format!("random_{dims}_{blocks}block_s{seed}_n{index}")
}

/// Structure `index` of `seed`: `blocks` blocks in `dims`.
pub fn structure(
    dims: Dims,
    blocks: usize,
    seed: u64,
    index: u64,
) -> Result<Scenario, GenerateError> {
    if blocks == 0 {
        return Err(GenerateError::NoBlocks);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    let mut occ = Occupancy::empty(dims);
    let mut goal = Vec::with_capacity(blocks);
    for block in 0..blocks {
        let placed = (0..MAX_ATTEMPTS).find_map(|_| {
            let length =
                [BlockLength::ONE, BlockLength::THREE, BlockLength::FIVE][rng.random_range(0..3)];
            let rotation = Rotation::BOTH[rng.random_range(0..2)];
            let z = LEVELS[rng.random_range(0..LEVELS.len())].min(dims.z() - 1);
            let x = rng.random_range(0..dims.x());
            let y = rng.random_range(0..dims.y());
            let b = Block::new(length, rotation, Cell::new(x, y, z));
            let fits = b.cells().all(|c| dims.contains(c) && !occ.is_filled(c));
            (fits && is_supported(&occ, &b)).then_some(b)
        });
        let Some(b) = placed else {
            return Err(GenerateError::NoRoom {
                index,
                block,
                blocks,
                dims,
            });
        };
        occ.set_block(&b, true);
        goal.push(b);
    }
    Ok(Scenario {
        name: structure_name(dims, blocks, seed, index),
        dims,
        goal,
        description: Some(format!(
            "random structure {index} of seed {seed}: {blocks} blocks drawn like the paper's test set (macc generate)"
        )),
        robots: None,
    })
}

/// `s` moved into the larger world `dims`, centred: every block shifted by
/// `((X − x) / 2, (Y − y) / 2, 0)` (integer division), named `<name>_in_<X>x<Y>x<Z>`. For the
/// cost of planning one structure in worlds of growing size (`macc generate --centre-in`).
pub fn centred_in(s: &Scenario, dims: Dims) -> Result<Scenario, GenerateError> {
    let small = s.dims;
    if dims.x() < small.x() || dims.y() < small.y() || dims.z() < small.z() {
        return Err(GenerateError::WorldTooSmall {
            from: small,
            to: dims,
        });
    }
    let (dx, dy) = ((dims.x() - small.x()) / 2, (dims.y() - small.y()) / 2);
    Ok(Scenario {
        name: format!("{}_in_{dims}", s.name),
        dims,
        goal: s
            .goal
            .iter()
            .map(|b| Block::new(b.length, b.rotation, b.centre.offset(dx, dy, 0)))
            .collect(),
        description: s
            .description
            .as_ref()
            .map(|d| format!("{d}, centred in a {dims} world")),
        robots: s.robots,
    })
}

/// The scenario in the project's RON format (RULES.md §5).
pub fn to_ron(s: &Scenario) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "Scenario(");
    let _ = writeln!(out, "    name: {:?},", s.name);
    let _ = writeln!(
        out,
        "    world: ({}, {}, {}),",
        s.dims.x(),
        s.dims.y(),
        s.dims.z()
    );
    if let Some(d) = &s.description {
        let _ = writeln!(out, "    description: Some({d:?}),");
    }
    let _ = writeln!(out, "    blocks: [");
    for b in &s.goal {
        let _ = writeln!(
            out,
            "        (length: {}, rotation: {}, at: ({}, {}, {})),",
            b.length,
            b.rotation.code(),
            b.centre.x,
            b.centre.y,
            b.centre.z
        );
    }
    let _ = writeln!(out, "    ],");
    let _ = writeln!(out, ")");
    out
}

/// Writes structures `0..count` of `seed` into `dir` (created if needed), each centred in the
/// world `centre_in` when it is given ([`centred_in`]); returns their paths.
pub fn write_suite(
    dir: &Path,
    dims: Dims,
    blocks: usize,
    seed: u64,
    count: u64,
    centre_in: Option<Dims>,
) -> Result<Vec<PathBuf>, GenerateError> {
    std::fs::create_dir_all(dir).map_err(|source| GenerateError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut paths = Vec::new();
    for index in 0..count {
        let mut s = structure(dims, blocks, seed, index)?;
        if let Some(big) = centre_in {
            s = centred_in(&s, big)?;
        }
        let path = dir.join(format!("{}.ron", s.name));
        std::fs::write(&path, to_ron(&s)).map_err(|source| GenerateError::Io {
            path: path.clone(),
            source,
        })?;
        paths.push(path);
    }
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_loadable() {
        let dims = Dims::new(8, 8, 4).unwrap();
        let a = structure(dims, 10, 7, 3).unwrap();
        let b = structure(dims, 10, 7, 3).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.goal, structure(dims, 10, 7, 4).unwrap().goal);
        assert_ne!(a.goal, structure(dims, 10, 8, 3).unwrap().goal);
        let back = Scenario::from_ron(&to_ron(&a), None).unwrap();
        assert_eq!(back, a);
        assert!(a.goal.iter().all(|b| [1, 3, 5].contains(&b.length.get())));
    }

    #[test]
    fn centred_in_a_larger_world() {
        let dims = Dims::new(10, 10, 5).unwrap();
        let s = structure(dims, 15, 1, 0).unwrap();
        let big = Dims::new(200, 200, 20).unwrap();
        let c = centred_in(&s, big).unwrap();
        assert_eq!(c.name, "random_10x10x5_15block_s1_n0_in_200x200x20");
        assert_eq!(c.dims, big);
        for (a, b) in s.goal.iter().zip(&c.goal) {
            assert_eq!(b.centre, a.centre.offset(95, 95, 0));
        }
        // It still loads: inside the world, disjoint, supported.
        assert_eq!(Scenario::from_ron(&to_ron(&c), None).unwrap(), c);
        let small = Dims::new(9, 40, 5).unwrap();
        let e = centred_in(&s, small).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a 10x10x5 structure does not fit in a 9x40x5 world"
        );
    }

    #[test]
    fn too_many_blocks_is_an_error() {
        let dims = Dims::new(2, 2, 1).unwrap();
        assert!(matches!(
            structure(dims, 5, 0, 0),
            Err(GenerateError::NoRoom { .. })
        ));
    }
}
