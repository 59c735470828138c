//! Headless-browser tests of the viewer page.
//!
//! They run Debian's `chromium` (found on `PATH`, or `$MACC_CHROMIUM`) with `--headless
//! --no-sandbox --disable-gpu` (WebGL on SwiftShader), screenshot the bridge fixture at its
//! middle step and read the page's status. Without a browser they **fail**, naming the missing
//! binary; set `MACC_SKIP_BROWSER=1` to skip them instead (a loud note is printed).

#[path = "support/pixels.rs"]
mod pixels;

use std::io::Write;

use macc_view::fixture;
use macc_view::screenshot::{Browser, Capture, ShotOptions, capture};

/// The browser, or `None` when `MACC_SKIP_BROWSER=1` asks to skip; panics if it is missing.
fn browser_or_skip(test: &str) -> Option<Browser> {
    if std::env::var("MACC_SKIP_BROWSER").is_ok_and(|v| v == "1") {
        // Written to the real stderr, past the test harness's output capture.
        let note = format!(
            "\n!!!!!!!! SKIPPED {test}: MACC_SKIP_BROWSER=1 is set, the viewer was NOT \
             tested in a browser !!!!!!!!\n"
        );
        std::io::stderr().write_all(note.as_bytes()).ok();
        return None;
    }
    match Browser::locate() {
        Ok(b) => Some(b),
        Err(e) => panic!(
            "{e}\n(the browser tests need headless Chromium; set MACC_SKIP_BROWSER=1 to skip them)"
        ),
    }
}

fn shoot(browser: &Browser, step: u32, extra: &[&str], name: &str) -> (Capture, Vec<u8>) {
    let out =
        std::env::temp_dir().join(format!("macc-view-test-{}-{name}.png", std::process::id()));
    let mut opts = ShotOptions::at_step(step);
    opts.extra_flags = extra.iter().map(|s| (*s).to_owned()).collect();
    let shot = capture(browser, &fixture::bridge(), &opts, &out)
        .unwrap_or_else(|e| panic!("taking the screenshot failed: {e}"));
    let bytes = std::fs::read(&shot.png).expect("screenshot readable");
    std::fs::remove_file(&out).ok();
    (shot, bytes)
}

#[test]
fn bridge_renders_in_headless_chromium() {
    let Some(browser) = browser_or_skip("bridge_renders_in_headless_chromium") else {
        return;
    };
    let timeline = fixture::bridge();
    let step = timeline.makespan / 2;
    let (shot, png) = shoot(&browser, step, &[], "mid");
    let px = pixels::analyse(&png, pixels::PANEL_WIDTH).expect("screenshot is a PNG");
    eprintln!("status: {:?}\npixels: {px:?}", shot.status);
    assert_eq!((px.width + pixels::PANEL_WIDTH, px.height), (1024, 768));
    if let Err(problems) = pixels::check_bridge(&shot.status, &px, step) {
        panic!("the viewer page is not right:\n{problems}");
    }
    assert!(
        shot.status.renderer.contains("SwiftShader") || !shot.status.renderer.is_empty(),
        "no WebGL renderer reported"
    );
}

/// The checks can fail: at step 0 no block is placed and every robot is at the depot, so
/// there is no structure blue in the picture and the bridge check must reject it.
#[test]
fn empty_first_step_fails_the_bridge_check() {
    let Some(browser) = browser_or_skip("empty_first_step_fails_the_bridge_check") else {
        return;
    };
    let (shot, png) = shoot(&browser, 0, &[], "first");
    assert!(shot.status.errors.is_empty(), "{:?}", shot.status.errors);
    assert_eq!(shot.status.step, 0);
    assert_eq!(shot.status.block_meshes, 0);
    assert_eq!(shot.status.ghost_meshes, 3);
    let px = pixels::analyse(&png, pixels::PANEL_WIDTH).unwrap();
    assert!(
        px.blue < 200,
        "blue pixels without structure blocks: {px:?}"
    );
    assert!(
        px.yellow > 500,
        "the robots parked on the depot pad are drawn: {px:?}"
    );
    let problems = pixels::check_bridge(&shot.status, &px, 0).unwrap_err();
    assert!(problems.contains("structure-blue"), "{problems}");
}

/// Without WebGL the page says so plainly, reports `rendered: false` and an error, and the
/// bridge check rejects it.
#[test]
fn page_without_webgl_reports_it() {
    let Some(browser) = browser_or_skip("page_without_webgl_reports_it") else {
        return;
    };
    let (shot, png) = shoot(
        &browser,
        7,
        &["--disable-webgl", "--disable-webgl2"],
        "nowebgl",
    );
    assert!(!shot.status.rendered, "{:?}", shot.status);
    assert!(
        shot.status
            .errors
            .iter()
            .any(|e| e.contains("WebGL 2 is unavailable")),
        "{:?}",
        shot.status.errors
    );
    let px = pixels::analyse(&png, pixels::PANEL_WIDTH).unwrap();
    assert!(pixels::check_bridge(&shot.status, &px, 7).is_err());
}
