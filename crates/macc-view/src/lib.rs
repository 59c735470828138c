//! `macc-view`: a self-contained HTML 3D viewer of a construction plan.
//!
//! # Public API
//!
//! - [`Timeline`] (with [`BlockView`], [`BlockKind`], [`Frame`], [`RobotView`]): a serde type
//!   that fully describes what to draw, step by step — the world size, the goal structure,
//!   makespan and sum of costs, and one [`Frame`] per time step `t = 0..=makespan` with the
//!   placed blocks, every robot's state and the per-robot action taken from `t` to `t + 1`.
//!   It is independent of how the plan was computed; [`Timeline::validate`] checks that it is
//!   well formed.
//! - [`render_html`] turns a timeline into **one HTML page** with three.js (vendored from the
//!   npm package `three@0.170.0`, MIT, see `assets/three/`), the viewer script and the
//!   timeline's JSON inlined: nothing is fetched when it opens. [`write_html`] validates and
//!   writes it to a file.
//! - [`fixture`]: hand-made timelines — [`fixture::bridge`], a length-3 bridge deck on two
//!   pillars built by two robots with one scaffold block, computed by the tiny scripted
//!   simulation [`fixture::simulate`].
//! - [`screenshot`]: runs headless Chromium on a rendered page to take a PNG screenshot at a
//!   given step and read the page's self-reported [`screenshot::PageStatus`]. The browser test
//!   (`tests/browser.rs`) and the example `bridge_screenshot` both use it.
//!
//! # The page
//!
//! World `x` maps to three.js `x`, world `z` to `y` (up) and world `y` to `-z`; cells are unit
//! cubes centred at integer + 0.5. It shows the floor grid, the world's bounds (wireframe),
//! structure blocks blue, scaffolding purple, robots yellow (with a dark bar along the
//! driving axis), carried blocks green, goal blocks not yet placed as a pale ghost, and the
//! depot as a sand-coloured pad outside the grid on the world's `y < 0` side where robots
//! that are at the depot park. Drag orbits around the structure, right-drag pans, the wheel
//! zooms; a side panel has a step slider, play/pause, step forward/back, a speed control, the
//! current step's actions per robot, makespan and sum of costs. Under the 3D view a per-robot
//! timeline (Gantt) has one row per robot and a bar per run of steps in which the robot enters or
//! exits, moves, carries, places, picks up or waits in the world; the rounds (spans between two
//! instants at which every robot is at the depot) are marked, a cursor follows the step slider,
//! and a click on the chart shows that step.
//!
//! Test hooks: `window.__maccErrors` collects `error`/`unhandledrejection` events and
//! `console.error` calls; `window.maccView = { setStep(t), step, frames, timeline, play(),
//! pause(), resetView() }`; the page starts at step `N` when opened with `#step=N`; after the
//! first frame is drawn `<body data-ready="1">` is set and `<pre id="status">` holds JSON
//! `{ready, rendered, step, makespan, errors, renderer, meshCount, blockMeshes, …, gantt}`
//! (`gantt`: `{rows, bars, rounds, cursor}`), updated at
//! every render. Without WebGL 2 the page shows a clear message instead and reports
//! `rendered: false` with an error.

#![warn(missing_docs)]

pub mod fixture;
mod html;
pub mod screenshot;
mod timeline;

use std::path::PathBuf;
use std::time::Duration;

pub use html::{THREE_LICENSE, THREE_VERSION, render_html, write_html};
pub use timeline::{BlockKind, BlockView, Frame, RobotView, Timeline};

/// Everything that can go wrong in this crate.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// The timeline is not well formed (see [`Timeline::validate`]).
    #[error("invalid timeline: {0}")]
    InvalidTimeline(String),
    /// Reading or writing a file, or starting a process, failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file, directory or executable involved.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// No Chromium binary was found.
    #[error(
        "headless Chromium not found (tried {}); install Debian's `chromium` package \
         (apt-get install -y chromium) or set MACC_CHROMIUM to the browser binary",
        tried.join(", ")
    )]
    BrowserNotFound {
        /// What was looked for.
        tried: Vec<String>,
    },
    /// Chromium exited unsuccessfully.
    #[error("chromium exited with {status}; last lines of its stderr:\n{stderr_tail}")]
    BrowserFailed {
        /// The exit status.
        status: String,
        /// The end of Chromium's stderr.
        stderr_tail: String,
    },
    /// Chromium did not finish in time and was killed.
    #[error("chromium did not finish within {0:?}")]
    BrowserTimeout(Duration),
    /// Chromium exited without writing the screenshot.
    #[error("chromium wrote no screenshot at {0}")]
    NoScreenshot(PathBuf),
    /// The dumped DOM had no readable `<pre id="status">`.
    #[error("the page reported no readable status: {0}")]
    NoStatus(String),
}
