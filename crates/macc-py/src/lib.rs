//! # macc-py — the Python package `macc`
//!
//! The extension module `macc._macc`, re-exported by the package `macc` (`python/macc`): every
//! stage of the planner callable from Python and numpy, over the library crates rather than
//! the command line. Built into one abi3 wheel per platform (Python ≥ 3.9) by maturin
//! (`pyproject.toml` at the repository root).
//!
//! **What it takes.** Structures ([`structure`]: files as `macc solve` reads them, numpy
//! arrays in the published `.npy` layout or as heightmaps, RON text), the planner options of
//! `macc solve` as keywords ([`options`]), plans ([`plan`]: objects, JSON text or dicts, plan
//! files), MovingAI MAPF files or grids ([`mapf`]).
//!
//! **What it returns.** `solve` → `SolveResult` ([`solve`]: the RULES.md §7 report, the plan,
//! its abstract sequence and action dependency graph, the plan file's JSON); `batch` → an
//! iterator of results as they finish ([`batch`]); `high_level` and `action_graph`, the first
//! stages alone ([`graph`]); `validate` → `Verdict` and `view` → an HTML page ([`check`]);
//! `mapf`/`mapf_grid` → `MapfResult`.
//!
//! **What it guarantees.** The figures are the driver's: a structure gives the same report
//! as `macc solve`/`macc batch` with the same options. The GIL is released while Rust plans.
//! Failures are exceptions under `macc.MaccError` with the library's messages ([`errors`]);
//! a bad argument is a `TypeError`/`ValueError`; a panic never reaches the interpreter as a
//! crash.
//!
//! The adaptation to the driver's API lives in [`options`] (keywords → `SolveOptions`),
//! [`solve`] (the report) and [`batch`] (the batch loop); the rest wraps `macc-world`,
//! `macc-adg`, `macc-cbs` and `macc-view` directly.

#![warn(missing_docs)]

pub mod batch;
pub mod check;
pub mod errors;
pub mod graph;
pub mod mapf;
pub mod options;
pub mod plan;
pub mod solve;
pub mod structure;
pub mod values;

use pyo3::prelude::*;

/// The extension module `macc._macc`.
#[pymodule]
fn _macc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<structure::Structure>()?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<solve::SolveResult>()?;
    m.add_class::<graph::ActionGraph>()?;
    m.add_class::<check::Verdict>()?;
    m.add_class::<batch::Batch>()?;
    m.add_class::<mapf::MapfResult>()?;
    m.add_function(wrap_pyfunction!(structure::load, m)?)?;
    m.add_function(wrap_pyfunction!(solve::solve, m)?)?;
    m.add_function(wrap_pyfunction!(batch::batch, m)?)?;
    m.add_function(wrap_pyfunction!(graph::high_level, m)?)?;
    m.add_function(wrap_pyfunction!(graph::action_graph, m)?)?;
    m.add_function(wrap_pyfunction!(check::validate, m)?)?;
    m.add_function(wrap_pyfunction!(check::view, m)?)?;
    m.add_function(wrap_pyfunction!(mapf::mapf, m)?)?;
    m.add_function(wrap_pyfunction!(mapf::mapf_grid, m)?)?;
    Ok(())
}
