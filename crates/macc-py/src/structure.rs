//! `macc.Structure`: a goal structure in its world (the library's `Scenario`), loaded from a
//! file (`macc.load`), a numpy array (published `.npy` rows or a heightmap) or RON text. Every
//! constructor goes through the loaders of `macc-world`, so an array is checked exactly as the
//! same data in a file, with the same messages.

use crate::errors::scenario_error;
use crate::options::world_arg;
use macc_world::{Dims, Scenario};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple};
use std::path::PathBuf;

/// A goal structure and its world.
///
/// Build one with `macc.load(path, world=None)`, `Structure.from_numpy(array, world=...)`,
/// `Structure.from_heightmap(heights)` or `Structure.from_ron(text)`.
#[pyclass(frozen, module = "macc")]
#[derive(Clone, Debug)]
pub struct Structure {
    /// The structure and its world.
    pub scenario: Scenario,
    /// The file it was read from, if any.
    pub path: Option<PathBuf>,
}

impl Structure {
    /// Reads a structure file as `macc solve` does: named after the file, `.npy` needs `world`.
    pub fn read(path: PathBuf, world: Option<Dims>) -> PyResult<Structure> {
        let mut scenario = Scenario::load(&path, world).map_err(scenario_error)?;
        scenario.name = macc_driver::batch::scenario_name(&path);
        Ok(Structure {
            scenario,
            path: Some(path),
        })
    }

    fn in_memory(scenario: Scenario) -> Structure {
        Structure {
            scenario,
            path: None,
        }
    }
}

/// The world size as a tuple.
pub fn dims_tuple(d: Dims) -> (i32, i32, i32) {
    (d.x(), d.y(), d.z())
}

/// One block as `{"length": L, "rotation": r, "at": (x, y, z)}`.
pub fn block_dict<'py>(py: Python<'py>, b: &macc_world::Block) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("length", b.length.get())?;
    d.set_item("rotation", b.rotation.code())?;
    d.set_item("at", (b.centre.x, b.centre.y, b.centre.z))?;
    Ok(d)
}

/// An `array`'s numpy dtype kind (`i`, `u`, `f`, `b`...), after `numpy.asarray`.
fn numpy_array<'py>(array: &Bound<'py, PyAny>) -> PyResult<(Bound<'py, PyAny>, String)> {
    let np = array.py().import("numpy").map_err(|_| {
        PyTypeError::new_err("Structure.from_numpy needs numpy (pip install numpy)")
    })?;
    let arr = np.call_method1("asarray", (array,))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    Ok((arr, kind))
}

#[pymethods]
impl Structure {
    /// Reads a structure file: `.ron`, `.npy` (needs `world`, as `macc solve --world`) or a
    /// heightmap `.txt`. The structure is named after the file. Raises `macc.ScenarioError`
    /// with the loader's message (file, block, rule) when the file cannot be used.
    #[staticmethod]
    #[pyo3(signature = (path, world = None))]
    fn load(path: PathBuf, world: Option<&Bound<'_, PyAny>>) -> PyResult<Structure> {
        Structure::read(path, world_arg(world)?)
    }

    /// A structure from a numpy array (or anything `numpy.asarray` takes).
    ///
    /// `layout="rows"`: the published `.npy` layout, an `N x 6` integer array of rows
    /// `[1, length, rotation, x, y, z]` (centre cells); `world` is required. The array (of any
    /// integer dtype, taken as int64) is checked by the `.npy` loader itself, so it is accepted
    /// or rejected exactly as the same int64 array saved with `numpy.save`; other dtypes are
    /// rejected as in a file.
    /// `layout="heightmap"`: a 2-D array of tower heights, one row per x, one column per y;
    /// world `Z` = max height + 1 unless `world` is given.
    #[staticmethod]
    #[pyo3(signature = (array, world = None, layout = "rows", name = "array"))]
    fn from_numpy(
        py: Python<'_>,
        array: &Bound<'_, PyAny>,
        world: Option<&Bound<'_, PyAny>>,
        layout: &str,
        name: &str,
    ) -> PyResult<Structure> {
        let world = world_arg(world)?;
        match layout {
            "rows" => {
                let (mut arr, kind) = numpy_array(array)?;
                // Any integer dtype converts to int64 without loss (or fails, for uint64 values
                // beyond it); other dtypes go to the loader as they are, which rejects them as
                // in a file.
                if matches!(kind.as_str(), "i" | "u") {
                    let kwargs = PyDict::new(py);
                    kwargs.set_item("casting", "safe")?;
                    arr = arr
                        .call_method("astype", ("<i8",), Some(&kwargs))
                        .map_err(|e| scenario_error(format!("{name}: {e}")))?;
                }
                let io = py.import("io")?.call_method0("BytesIO")?;
                py.import("numpy")?.call_method1("save", (&io, &arr))?;
                let bytes: Vec<u8> = io.call_method0("getvalue")?.extract()?;
                npy_structure(name, &bytes, world)
            }
            "heightmap" => {
                let (arr, kind) = numpy_array(array)?;
                if !matches!(kind.as_str(), "i" | "u") {
                    let dtype: String = arr.getattr("dtype")?.str()?.extract()?;
                    return Err(scenario_error(format!(
                        "{name}: a heightmap array holds integers, not dtype {dtype}"
                    )));
                }
                let ndim: usize = arr.getattr("ndim")?.extract()?;
                if ndim != 2 {
                    return Err(scenario_error(format!(
                        "{name}: a heightmap array is 2-D (one row per x), not {ndim}-D"
                    )));
                }
                let heights: Vec<Vec<i64>> =
                    arr.call_method0("tolist")?.extract().map_err(|_| {
                        scenario_error(format!("{name}: heights beyond 64-bit integers"))
                    })?;
                heightmap_structure(name, &heights, world)
            }
            other => Err(PyValueError::new_err(format!(
                "layout {other:?} is not \"rows\" or \"heightmap\""
            ))),
        }
    }

    /// A structure from the bytes of a published `.npy` file (`world` is required).
    #[staticmethod]
    #[pyo3(signature = (data, world, name = "array"))]
    fn from_npy_bytes(
        data: &Bound<'_, PyBytes>,
        world: &Bound<'_, PyAny>,
        name: &str,
    ) -> PyResult<Structure> {
        npy_structure(name, data.as_bytes(), world_arg(Some(world))?)
    }

    /// A heightmap structure from rows of tower heights (a list of lists of integers).
    #[staticmethod]
    #[pyo3(signature = (heights, world = None, name = "heightmap"))]
    fn from_heightmap(
        heights: Vec<Vec<i64>>,
        world: Option<&Bound<'_, PyAny>>,
        name: &str,
    ) -> PyResult<Structure> {
        heightmap_structure(name, &heights, world_arg(world)?)
    }

    /// A structure from the text of a RON scenario (RULES.md §5); `world`, if given, must match.
    #[staticmethod]
    #[pyo3(signature = (text, world = None))]
    fn from_ron(text: &str, world: Option<&Bound<'_, PyAny>>) -> PyResult<Structure> {
        Scenario::from_ron(text, world_arg(world)?)
            .map(Structure::in_memory)
            .map_err(|e| scenario_error(format!("RON text: {e}")))
    }

    /// The structure's name (its file name without the extension).
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.name
    }

    /// The world size `(x, y, z)`.
    #[getter]
    fn world(&self) -> (i32, i32, i32) {
        dims_tuple(self.scenario.dims)
    }

    /// The goal blocks, each `{"length": L, "rotation": r, "at": (x, y, z)}`, in file order.
    #[getter]
    fn blocks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for b in &self.scenario.goal {
            list.append(block_dict(py, b)?)?;
        }
        Ok(list)
    }

    /// The default fleet the file gives (`robots` of a RON scenario), or None.
    #[getter]
    fn robots(&self) -> Option<u32> {
        self.scenario.robots
    }

    /// The RON scenario's description, or None.
    #[getter]
    fn description(&self) -> Option<&str> {
        self.scenario.description.as_deref()
    }

    /// The file the structure was read from, or None.
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.clone()
    }

    /// The goal as rows `[1, length, rotation, x, y, z]` (the published `.npy` layout).
    fn to_rows(&self) -> Vec<[i64; 6]> {
        self.scenario
            .goal
            .iter()
            .map(|b| {
                [
                    1,
                    i64::from(b.length.get()),
                    i64::from(b.rotation.code()),
                    i64::from(b.centre.x),
                    i64::from(b.centre.y),
                    i64::from(b.centre.z),
                ]
            })
            .collect()
    }

    /// The goal as an `N x 6` int64 numpy array in the published `.npy` layout.
    fn to_numpy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let np = py.import("numpy")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtype", np.getattr("int64")?)?;
        let rows = self.to_rows();
        let arr = np.call_method("array", (rows,), Some(&kwargs))?;
        arr.call_method1(
            "reshape",
            (PyTuple::new(py, [self.scenario.goal.len(), 6])?,),
        )
    }

    /// The structure as a RON scenario (the format of `macc generate`).
    fn to_ron(&self) -> String {
        macc_driver::generate::to_ron(&self.scenario)
    }

    /// The structure drawn layer by layer, as `macc show` prints it.
    fn layers(&self) -> String {
        self.scenario.render_layers()
    }

    fn __len__(&self) -> usize {
        self.scenario.goal.len()
    }

    /// Two structures are equal when they have the same world and the same goal blocks in the
    /// same order (names, paths and descriptions aside).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<Structure>().is_ok_and(|o| {
            let o = o.get();
            o.scenario.dims == self.scenario.dims && o.scenario.goal == self.scenario.goal
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Structure(name={:?}, world={}, blocks={})",
            self.scenario.name,
            self.scenario.dims,
            self.scenario.goal.len()
        )
    }
}

/// The `.npy` loader on bytes, naming the structure in its messages.
fn npy_structure(name: &str, bytes: &[u8], world: Option<Dims>) -> PyResult<Structure> {
    let world = world.ok_or_else(|| {
        scenario_error(format!(
            "{name}: an .npy structure holds no world size: give one with world=(x, y, z)"
        ))
    })?;
    Scenario::from_npy(name, bytes, world)
        .map(Structure::in_memory)
        .map_err(|e| scenario_error(format!("{name}: {e}")))
}

/// The heightmap loader on rows of heights, through the text form of a `.txt` heightmap.
fn heightmap_structure(
    name: &str,
    heights: &[Vec<i64>],
    world: Option<Dims>,
) -> PyResult<Structure> {
    let text: String = heights
        .iter()
        .map(|row| {
            let words: Vec<String> = row.iter().map(i64::to_string).collect();
            // An empty row would be skipped as a blank line; "" keeps its place as an error.
            if words.is_empty() {
                "-\n".to_string()
            } else {
                words.join(" ") + "\n"
            }
        })
        .collect();
    Scenario::from_heightmap(name, &text, world)
        .map(Structure::in_memory)
        .map_err(|e| scenario_error(format!("{name}: {e}")))
}

/// `macc.load(path, world=None)`: see `Structure.load`.
#[pyfunction]
#[pyo3(signature = (path, world = None))]
pub fn load(path: PathBuf, world: Option<&Bound<'_, PyAny>>) -> PyResult<Structure> {
    Structure::read(path, world_arg(world)?)
}

/// A structure argument: a `Structure`, or a path to load (no `world`, as for a `.ron` file).
pub fn structure_arg(obj: &Bound<'_, PyAny>, world: Option<Dims>) -> PyResult<Structure> {
    if let Ok(s) = obj.cast::<Structure>() {
        return Ok(s.get().clone());
    }
    match obj.extract::<PathBuf>() {
        Ok(path) => Structure::read(path, world),
        Err(_) => Err(PyTypeError::new_err(
            "expected a macc.Structure or the path of a structure file",
        )),
    }
}
