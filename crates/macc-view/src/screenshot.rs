//! Taking a screenshot of a rendered page with headless Chromium, and reading the page's
//! self-reported status.
//!
//! [`capture`] writes the page to a temporary file and runs Chromium twice on
//! `file://…/page.html#step=N`, each time with a fresh profile directory and no network use:
//! once with `--screenshot` (a PNG of the window) and once with `--dump-dom`, from which it
//! reads the JSON that the page keeps in `<pre id="status">` ([`PageStatus`]). Chromium's
//! `--virtual-time-budget` lets the page finish loading and drawing before either is taken.
//! With `--disable-gpu`, WebGL runs on SwiftShader (software rendering).
//!
//! The browser binary is `$MACC_CHROMIUM` if set, else the first of `chromium`,
//! `chromium-browser`, `google-chrome` found on `PATH` (Debian's `chromium` package installs
//! `/usr/bin/chromium`).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use serde::Deserialize;

use crate::{Timeline, ViewError};

/// Names looked up on `PATH` when `$MACC_CHROMIUM` is not set.
pub const BROWSER_NAMES: [&str; 3] = ["chromium", "chromium-browser", "google-chrome"];

/// Flags passed to every Chromium run: headless, no sandbox (CI runs as root), software GPU,
/// and no background network traffic of its own.
pub const CHROMIUM_FLAGS: [&str; 13] = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--hide-scrollbars",
    "--force-device-scale-factor=1",
];

/// A located Chromium binary.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Browser {
    /// Path of the executable.
    pub binary: PathBuf,
}

impl Browser {
    /// Finds the browser: `$MACC_CHROMIUM`, else [`BROWSER_NAMES`] on `PATH`.
    pub fn locate() -> Result<Browser, ViewError> {
        if let Some(p) = std::env::var_os("MACC_CHROMIUM") {
            let binary = PathBuf::from(p);
            return if binary.is_file() {
                Ok(Browser { binary })
            } else {
                Err(ViewError::BrowserNotFound {
                    tried: vec![format!("$MACC_CHROMIUM = {}", binary.display())],
                })
            };
        }
        let dirs: Vec<PathBuf> = std::env::var_os("PATH")
            .map(|p| std::env::split_paths(&p).collect())
            .unwrap_or_default();
        for name in BROWSER_NAMES {
            for dir in &dirs {
                let candidate = dir.join(name);
                if candidate.is_file() {
                    return Ok(Browser { binary: candidate });
                }
            }
        }
        Err(ViewError::BrowserNotFound {
            tried: BROWSER_NAMES
                .iter()
                .map(|n| format!("{n} on PATH"))
                .collect(),
        })
    }
}

/// How to take the screenshot.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShotOptions {
    /// The time step shown (passed as `#step=N`).
    pub step: u32,
    /// Window width in pixels.
    pub width: u32,
    /// Window height in pixels.
    pub height: u32,
    /// Chromium's `--virtual-time-budget`, in milliseconds of page time.
    pub virtual_time_budget_ms: u32,
    /// Wall-clock limit for one Chromium run; it is killed after that.
    pub timeout: Duration,
    /// Further Chromium flags, after [`CHROMIUM_FLAGS`] (e.g. `--disable-webgl` to check the
    /// page's no-WebGL message).
    pub extra_flags: Vec<String>,
}

impl ShotOptions {
    /// 1024×768 at time step `step`, 3 s of page time, 120 s wall-clock limit per run.
    pub fn at_step(step: u32) -> ShotOptions {
        ShotOptions {
            step,
            width: 1024,
            height: 768,
            virtual_time_budget_ms: 3000,
            timeout: Duration::from_secs(120),
            extra_flags: Vec::new(),
        }
    }
}

/// What the page reports about itself in `<pre id="status">`.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct PageStatus {
    /// The viewer script ran to the end of its set-up.
    pub ready: bool,
    /// A frame was drawn with WebGL (false when WebGL is unavailable).
    #[serde(default)]
    pub rendered: bool,
    /// The time step shown.
    #[serde(default)]
    pub step: u32,
    /// The timeline's makespan.
    #[serde(default)]
    pub makespan: u32,
    /// Script errors collected by the page (`window.__maccErrors`).
    #[serde(default)]
    pub errors: Vec<String>,
    /// The WebGL renderer string (e.g. SwiftShader's).
    #[serde(default)]
    pub renderer: String,
    /// Meshes in the scene.
    #[serde(default)]
    pub mesh_count: u32,
    /// Placed-block meshes at this step.
    #[serde(default)]
    pub block_meshes: u32,
    /// Ghost meshes (goal blocks not yet placed) at this step.
    #[serde(default)]
    pub ghost_meshes: u32,
    /// Robot meshes (one per robot, in the world or on the depot pad).
    #[serde(default)]
    pub robot_meshes: u32,
    /// Carried-block meshes at this step.
    #[serde(default)]
    pub carried_meshes: u32,
    /// Robots inside the world (not at the depot) at this step.
    #[serde(default)]
    pub robots_in_world: u32,
    /// What the per-robot timeline under the 3D view drew.
    #[serde(default)]
    pub gantt: Option<GanttStatus>,
}

/// The per-robot timeline's part of [`PageStatus`].
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
pub struct GanttStatus {
    /// One row per robot.
    pub rows: u32,
    /// Bars: runs of steps in which a robot does the same kind of thing.
    pub bars: u32,
    /// The steps at which a round starts (every robot at the depot, one enters next).
    pub rounds: Vec<u32>,
    /// The step the cursor marks (the one the 3D view shows).
    pub cursor: i64,
}

/// The result of [`capture`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Capture {
    /// Where the PNG was written.
    pub png: PathBuf,
    /// The page's status after loading.
    pub status: PageStatus,
    /// The DOM as Chromium dumped it (for checks of other elements).
    pub dom: String,
}

/// Renders `timeline`, opens it in headless Chromium at `opts.step` and writes a PNG
/// screenshot to `png_out`. Also returns the page's [`PageStatus`]; it is the caller's
/// business to check it (for errors, `rendered`, the step). Temporary files are removed.
pub fn capture(
    browser: &Browser,
    timeline: &Timeline,
    opts: &ShotOptions,
    png_out: &Path,
) -> Result<Capture, ViewError> {
    timeline.validate()?;
    capture_html(browser, &crate::render_html(timeline), opts, png_out)
}

/// Like [`capture`], for an already rendered page (e.g. one with a test script added).
pub fn capture_html(
    browser: &Browser,
    html: &str,
    opts: &ShotOptions,
    png_out: &Path,
) -> Result<Capture, ViewError> {
    let work = TempDir::new()?;
    let page = work.path.join("page.html");
    std::fs::write(&page, html).map_err(|source| ViewError::Io {
        path: page.clone(),
        source,
    })?;
    let url = format!("{}#step={}", file_url(&page), opts.step);
    let budget = format!("--virtual-time-budget={}", opts.virtual_time_budget_ms);
    let size = format!("--window-size={},{}", opts.width, opts.height);

    let shot = work.path.join("shot.png");
    run(
        browser,
        &work.path.join("profile-shot"),
        &opts.extra_flags,
        &[
            &budget,
            &size,
            &format!("--screenshot={}", shot.display()),
            &url,
        ],
        opts.timeout,
    )?;
    if !shot.is_file() {
        return Err(ViewError::NoScreenshot(shot));
    }
    if let Some(dir) = png_out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| ViewError::Io {
            path: dir.to_owned(),
            source,
        })?;
    }
    std::fs::copy(&shot, png_out).map_err(|source| ViewError::Io {
        path: png_out.to_owned(),
        source,
    })?;

    let dom = run(
        browser,
        &work.path.join("profile-dom"),
        &opts.extra_flags,
        &[&budget, &size, "--dump-dom", &url],
        opts.timeout,
    )?;
    let status = parse_status(&dom)?;
    Ok(Capture {
        png: png_out.to_owned(),
        status,
        dom,
    })
}

/// Extracts and decodes the JSON in `<pre id="status" …>…</pre>` of a dumped DOM.
pub fn parse_status(dom: &str) -> Result<PageStatus, ViewError> {
    // The element is the last `<pre id="status"` of the page (the viewer writes no other).
    let open = dom
        .rfind("<pre id=\"status\"")
        .ok_or_else(|| ViewError::NoStatus("no <pre id=\"status\"> in the DOM".into()))?;
    let body = open
        + dom[open..]
            .find('>')
            .ok_or_else(|| ViewError::NoStatus("unterminated <pre> tag".into()))?
        + 1;
    let close = body
        + dom[body..]
            .find("</pre>")
            .ok_or_else(|| ViewError::NoStatus("no </pre>".into()))?;
    let text = unescape_html(&dom[body..close]);
    serde_json::from_str(&text).map_err(|e| ViewError::NoStatus(format!("{e}: {text}")))
}

fn unescape_html(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&nbsp;", "\u{a0}")
        .replace("&amp;", "&")
}

/// `file://` URL of an absolute path, percent-encoding everything but unreserved characters.
fn file_url(path: &Path) -> String {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
    let mut url = String::from("file://");
    for b in abs.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            url.push(char::from(b));
        } else {
            url.push_str(&format!("%{b:02X}"));
        }
    }
    url
}

/// Runs Chromium with [`CHROMIUM_FLAGS`], a fresh profile, `extra` and `args`; returns its
/// stdout.
fn run(
    browser: &Browser,
    profile: &Path,
    extra: &[String],
    args: &[&str],
    timeout: Duration,
) -> Result<String, ViewError> {
    let out_path = profile.with_extension("stdout");
    let err_path = profile.with_extension("stderr");
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| ViewError::Io { path, source }
    };
    let stdout = std::fs::File::create(&out_path).map_err(io(&out_path))?;
    let stderr = std::fs::File::create(&err_path).map_err(io(&err_path))?;
    let mut child = Command::new(&browser.binary)
        .args(CHROMIUM_FLAGS)
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .args(args)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr)
        .spawn()
        .map_err(io(&browser.binary))?;
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().map_err(io(&browser.binary))? {
            break status;
        }
        if started.elapsed() > timeout {
            // Only the child we started is killed.
            let _ = child.kill();
            let _ = child.wait();
            return Err(ViewError::BrowserTimeout(timeout));
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let stdout = std::fs::read_to_string(&out_path).map_err(io(&out_path))?;
    if !status.success() {
        let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
        let tail: Vec<&str> = stderr.lines().rev().take(15).collect();
        return Err(ViewError::BrowserFailed {
            status: status.to_string(),
            stderr_tail: tail.into_iter().rev().collect::<Vec<_>>().join("\n"),
        });
    }
    Ok(stdout)
}

/// A temporary directory removed on drop.
#[derive(Debug)]
struct TempDir {
    path: PathBuf,
}

impl TempDir {
    fn new() -> Result<TempDir, ViewError> {
        use std::sync::atomic::{AtomicU32, Ordering};
        static COUNTER: AtomicU32 = AtomicU32::new(0);
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let path = std::env::temp_dir().join(format!(
            "macc-view-{}-{}-{nanos}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&path).map_err(|source| ViewError::Io {
            path: path.clone(),
            source,
        })?;
        Ok(TempDir { path })
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_is_read_from_dumped_dom() {
        let dom = "<html><body><pre id=\"status\" hidden=\"\">{\"ready\":true,\"rendered\":true,\
                   \"step\":7,\"errors\":[\"a &lt;b&gt; &amp; c\"],\"meshCount\":12}</pre></body></html>";
        let s = parse_status(dom).unwrap();
        assert!(s.ready && s.rendered);
        assert_eq!(s.step, 7);
        assert_eq!(s.mesh_count, 12);
        assert_eq!(s.errors, vec!["a <b> & c".to_owned()]);
        assert!(parse_status("<html></html>").is_err());
        assert!(parse_status("<pre id=\"status\">{not json</pre>").is_err());
    }

    #[test]
    fn file_urls_are_percent_encoded() {
        assert_eq!(
            file_url(Path::new("/tmp/a b/page#1.html")),
            "file:///tmp/a%20b/page%231.html"
        );
    }
}
