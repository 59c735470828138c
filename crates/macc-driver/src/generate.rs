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

/// Writes structures `0..count` of `seed` into `dir` (created if needed); returns their paths.
pub fn write_suite(
    dir: &Path,
    dims: Dims,
    blocks: usize,
    seed: u64,
    count: u64,
) -> Result<Vec<PathBuf>, GenerateError> {
    std::fs::create_dir_all(dir).map_err(|source| GenerateError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut paths = Vec::new();
    for index in 0..count {
        let s = structure(dims, blocks, seed, index)?;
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
    fn too_many_blocks_is_an_error() {
        let dims = Dims::new(2, 2, 1).unwrap();
        assert!(matches!(
            structure(dims, 5, 0, 0),
            Err(GenerateError::NoRoom { .. })
        ));
    }
}
