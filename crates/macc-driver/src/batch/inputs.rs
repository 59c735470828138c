//! The structures of a batch: which files a list of paths names, the world of each `.npy` file,
//! and one file loaded and solved whatever happens (see the `batch` module's documentation).

use super::{BatchError, io_err};
use crate::pipeline::{SolveOptions, panic_message, solve};
use crate::report::SolveReport;
use macc_world::{Dims, Scenario};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

const EXTENSIONS: [&str; 3] = ["ron", "npy", "txt"];

/// The structure files of `paths`: files as given, folders expanded (non-recursively, sorted).
pub fn collect_inputs(paths: &[PathBuf]) -> Result<Vec<PathBuf>, BatchError> {
    let mut out = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut files = Vec::new();
            for entry in std::fs::read_dir(path).map_err(io_err(path))? {
                let p = entry.map_err(io_err(path))?.path();
                let ext = p
                    .extension()
                    .map(|e| e.to_string_lossy().to_ascii_lowercase());
                if p.is_file() && ext.is_some_and(|e| EXTENSIONS.contains(&e.as_str())) {
                    files.push(p);
                }
            }
            files.sort();
            out.extend(files);
        } else if path.exists() {
            out.push(path.clone());
        } else {
            return Err(BatchError::Missing(path.clone()));
        }
    }
    if out.is_empty() {
        return Err(BatchError::Empty);
    }
    Ok(out)
}

/// The scenario name of a file: its name without the extension.
pub fn scenario_name(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The world of a `.npy` structure from its file name (see the module documentation).
pub fn npy_world(name: &str) -> Option<Dims> {
    let sizes: Vec<Dims> = name
        .split('_')
        .filter_map(|part| {
            let nums: Vec<i64> = part
                .split('x')
                .map(|n| n.parse::<i64>().ok())
                .collect::<Option<_>>()?;
            match nums[..] {
                [x, y, z] => Dims::new(x, y, z).ok(),
                _ => None,
            }
        })
        .collect();
    if (name.starts_with("random_") || name.starts_with("struct_"))
        && let Some(first) = sizes.first()
    {
        return Dims::new(
            i64::from(first.x()),
            i64::from(first.y()),
            i64::from(first.z()) + 1,
        )
        .ok();
    }
    sizes.last().copied()
}

/// Loads one structure for a batch: `--world`, else the file-name rule for `.npy`; the scenario
/// is named after the file.
pub fn load_structure(path: &Path, world: Option<Dims>) -> Result<Scenario, String> {
    let name = scenario_name(path);
    let is_npy = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    let world = world.or_else(|| if is_npy { npy_world(&name) } else { None });
    let mut scenario = Scenario::load(path, world).map_err(|e| e.to_string())?;
    scenario.name = name;
    Ok(scenario)
}

/// Solves one file, whatever happens: load errors and panics become error reports.
pub fn solve_file(path: &Path, world: Option<Dims>, options: &SolveOptions) -> SolveReport {
    let name = scenario_name(path);
    let robots = options.robots.to_string();
    let high = options.high_level.name().to_string();
    let attempt = catch_unwind(AssertUnwindSafe(|| {
        load_structure(path, world).map(|s| solve(&s, options))
    }));
    match attempt {
        Ok(Ok(report)) => report,
        Ok(Err(reason)) => SolveReport::load_error(&name, robots, high, reason),
        Err(payload) => SolveReport::load_error(
            &name,
            robots,
            high,
            format!(
                "internal error (panic): {}",
                panic_message(payload.as_ref())
            ),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_world_rule() {
        let d = |s: &str| npy_world(s).map(|d| d.to_string());
        assert_eq!(d("random_10x10x4_15block_n3").as_deref(), Some("10x10x5"));
        assert_eq!(d("struct_10x10x4_n0").as_deref(), Some("10x10x5"));
        assert_eq!(d("struct_7x7x3_n2").as_deref(), Some("7x7x4"));
        assert_eq!(d("bridge_7x7x4").as_deref(), Some("7x7x4"));
        assert_eq!(
            d("manual-solution_length74_brooklyn_bridge_12x18x6").as_deref(),
            Some("12x18x6")
        );
        assert_eq!(d("something"), None);
        assert_eq!(d("odd_3x4"), None);
    }
}
