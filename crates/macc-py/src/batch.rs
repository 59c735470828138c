//! `macc.batch`: many structures solved in parallel on a pool of worker threads, each
//! structure's result handed to Python as it finishes (`macc.Batch` is an iterator), with the
//! GIL released while Python waits. Ctrl-C (or `close()`, or leaving a `with` block) stops it:
//! no further structure starts, the ones being solved finish in the background within their
//! time limit and are dropped.
//!
//! Each structure is read and solved exactly as by `macc batch` (the driver's
//! `batch::load_structure`: `world`, else the world in a published `.npy` file's name), on its
//! own with the same options, so its result does not depend on `jobs`.

use crate::errors::{BatchError, MaccError};
use crate::options::{PlannerOptions, planner_options, world_arg};
use crate::solve::{SolveResult, solve_guarded};
use macc_driver::SolveReport;
use macc_driver::batch::{collect_inputs, load_structure, scenario_name};
use macc_world::{Dims, Profile, Scenario};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use rayon::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

/// How often a waiting `next()` looks for Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// One finished structure, sent from a worker.
struct Done {
    report: SolveReport,
    scenario: Option<Scenario>,
    path: PathBuf,
}

/// What `progress` asks for.
#[derive(Debug)]
enum Progress {
    Off,
    /// A counter line on `sys.stderr`.
    Stderr,
    /// `callback(done, total, result)` after each structure.
    Callback(Py<PyAny>),
}

/// An iterator over the results of a batch, in the order the structures finish. `len()` is
/// the number of structures; `done` how many were handed out so far.
#[pyclass(frozen, module = "macc")]
#[derive(Debug)]
pub struct Batch {
    receiver: Mutex<Option<Receiver<Done>>>,
    cancel: Arc<AtomicBool>,
    worker: Mutex<Option<JoinHandle<()>>>,
    total: usize,
    done: AtomicUsize,
    progress: Progress,
    rules: Profile,
}

/// Reads and solves one file, whatever happens: a file that cannot be read, or a panic, is an
/// `error` report at stage `load`, as in `macc batch`.
fn solve_one(path: &std::path::Path, world: Option<Dims>, planner: &PlannerOptions) -> Done {
    let name = scenario_name(path);
    let robots = planner.solve.robots.to_string();
    let high = planner.solve.high_level.name().to_string();
    let attempt = catch_unwind(AssertUnwindSafe(|| load_structure(path, world)));
    let (report, scenario) = match attempt {
        Ok(Ok(scenario)) => {
            let options = planner.for_fleet(scenario.robots);
            let report = solve_guarded(&scenario, &options).unwrap_or_else(|reason| {
                SolveReport::load_error(
                    &name,
                    robots,
                    high,
                    format!("internal error (panic): {reason}"),
                )
            });
            (report, Some(scenario))
        }
        Ok(Err(reason)) => (SolveReport::load_error(&name, robots, high, reason), None),
        Err(_) => (
            SolveReport::load_error(&name, robots, high, "internal error (panic)".to_string()),
            None,
        ),
    };
    Done {
        report,
        scenario,
        path: path.to_path_buf(),
    }
}

/// Runs the batch on `jobs` threads, sending each result; stops starting structures once
/// `cancel` is set.
fn run(
    paths: Vec<PathBuf>,
    world: Option<Dims>,
    planner: PlannerOptions,
    pool: rayon::ThreadPool,
    cancel: Arc<AtomicBool>,
    sender: Sender<Done>,
) {
    pool.install(|| {
        paths.par_iter().for_each_with(sender, |sender, path| {
            if cancel.load(Ordering::Relaxed) {
                return;
            }
            let done = solve_one(path, world, &planner);
            // The receiver is gone once the batch was stopped: the result is dropped.
            let _ = sender.send(done);
        });
    });
}

impl Batch {
    fn stop(&self) {
        self.cancel.store(true, Ordering::Relaxed);
        let mut receiver = self.receiver.lock().unwrap_or_else(|p| p.into_inner());
        *receiver = None;
    }

    fn report_progress(&self, py: Python<'_>, result: &Bound<'_, SolveResult>) -> PyResult<()> {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.progress {
            Progress::Off => Ok(()),
            Progress::Callback(f) => f.call1(py, (done, self.total, result)).map(drop),
            Progress::Stderr => {
                let r = result.get();
                let stderr = py.import("sys")?.getattr("stderr")?;
                let tty: bool = stderr
                    .call_method0("isatty")
                    .and_then(|v| v.extract())
                    .unwrap_or(false);
                let line = format!(
                    "{done}/{} {} {}",
                    self.total,
                    r.report.scenario,
                    r.report.status.name()
                );
                // On a terminal one line is rewritten; elsewhere each structure has its line.
                let text = match (tty, done == self.total) {
                    (true, false) => format!("\r\x1b[K{line}"),
                    (true, true) => format!("\r\x1b[K{line}\n"),
                    (false, _) => format!("{line}\n"),
                };
                stderr.call_method1("write", (text,))?;
                stderr.call_method0("flush").map(drop)
            }
        }
    }
}

#[pymethods]
impl Batch {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    /// The next result to finish; raises StopIteration when every structure is done (or the
    /// batch was stopped), and KeyboardInterrupt on Ctrl-C, which also stops the batch.
    fn __next__(slf: &Bound<'_, Self>) -> PyResult<Option<Py<SolveResult>>> {
        let py = slf.py();
        let this = slf.get();
        loop {
            let got = py.detach(|| {
                let receiver = this.receiver.lock().unwrap_or_else(|p| p.into_inner());
                match receiver.as_ref() {
                    Some(r) => r.recv_timeout(SIGNAL_POLL),
                    None => Err(RecvTimeoutError::Disconnected),
                }
            });
            match got {
                Ok(done) => {
                    let result = Bound::new(
                        py,
                        SolveResult::new(done.report, done.scenario, this.rules, Some(done.path)),
                    )?;
                    if let Err(e) = this.report_progress(py, &result) {
                        this.stop();
                        return Err(e);
                    }
                    return Ok(Some(result.unbind()));
                }
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals() {
                        this.stop();
                        return Err(e);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => return Ok(None),
            }
        }
    }

    /// Stops the batch: no further structure starts; waits (GIL released) for the ones being
    /// solved to finish. Their results are dropped.
    fn close(&self, py: Python<'_>) {
        self.stop();
        let handle = self.worker.lock().unwrap_or_else(|p| p.into_inner()).take();
        if let Some(h) = handle {
            py.detach(|| {
                let _ = h.join();
            });
        }
    }

    fn __enter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    #[pyo3(signature = (*_exc))]
    fn __exit__(&self, py: Python<'_>, _exc: &Bound<'_, pyo3::types::PyTuple>) -> bool {
        self.close(py);
        false
    }

    fn __len__(&self) -> usize {
        self.total
    }

    /// Results handed out so far.
    #[getter]
    fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }

    fn __repr__(&self) -> String {
        format!("Batch(structures={}, done={})", self.total, self.done())
    }
}

impl Drop for Batch {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

/// The `paths` argument: one path or a list of them.
fn paths_arg(paths: &Bound<'_, PyAny>) -> PyResult<Vec<PathBuf>> {
    let expected = || PyTypeError::new_err("paths must be a path or a list of paths");
    if paths.cast::<PyString>().is_ok() {
        return Ok(vec![paths.extract::<PathBuf>()?]);
    }
    if let Ok(p) = paths.extract::<PathBuf>() {
        return Ok(vec![p]);
    }
    paths
        .try_iter()
        .map_err(|_| expected())?
        .map(|p| p?.extract::<PathBuf>().map_err(|_| expected()))
        .collect()
}

/// `macc.batch(paths, world=None, jobs=None, progress=False, **options)`: solves every
/// structure of `paths` (files, and folders' `.ron`/`.npy`/`.txt` files, sorted, not
/// recursively) on `jobs` threads (default: the available cores), with `macc.solve`'s
/// options, and returns a `macc.Batch` iterator yielding each `SolveResult` as it finishes.
/// `progress=True` writes a counter to `sys.stderr`; a callable is called as
/// `progress(done, total, result)`. Raises `macc.BatchError` for a missing path or when there
/// is nothing to solve.
#[pyfunction]
#[pyo3(signature = (paths, world = None, jobs = None, progress = None, **options))]
pub fn batch(
    paths: &Bound<'_, PyAny>,
    world: Option<&Bound<'_, PyAny>>,
    jobs: Option<&Bound<'_, PyAny>>,
    progress: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Batch> {
    let paths = paths_arg(paths)?;
    let world = world_arg(world)?;
    let jobs = match jobs.filter(|j| !j.is_none()) {
        None => macc_driver::batch::default_jobs(),
        Some(j) => {
            let n: i64 = j
                .extract()
                .map_err(|_| PyTypeError::new_err("jobs must be a positive integer"))?;
            usize::try_from(n)
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| PyValueError::new_err(format!("jobs={n}: at least 1 thread")))?
        }
    };
    let progress = match progress.filter(|p| !p.is_none()) {
        None => Progress::Off,
        Some(p) if p.is_callable() => Progress::Callback(p.clone().unbind()),
        Some(p) => match p.extract::<bool>() {
            Ok(true) => Progress::Stderr,
            Ok(false) => Progress::Off,
            Err(_) => {
                return Err(PyTypeError::new_err(
                    "progress must be True, False or a callable(done, total, result)",
                ));
            }
        },
    };
    let planner = planner_options(options, &[])?;
    let inputs = collect_inputs(&paths).map_err(|e| BatchError::new_err(e.to_string()))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| MaccError::new_err(format!("cannot start {jobs} worker threads: {e}")))?;
    let cancel = Arc::new(AtomicBool::new(false));
    let (sender, receiver) = channel();
    let total = inputs.len();
    let rules = planner.solve.rules;
    let worker = {
        let cancel = Arc::clone(&cancel);
        std::thread::Builder::new()
            .name("macc-batch".to_string())
            .spawn(move || run(inputs, world, planner, pool, cancel, sender))
            .map_err(|e| MaccError::new_err(format!("cannot start the batch thread: {e}")))?
    };
    Ok(Batch {
        receiver: Mutex::new(Some(receiver)),
        cancel,
        worker: Mutex::new(Some(worker)),
        total,
        done: AtomicUsize::new(0),
        progress,
        rules,
    })
}
