//! Renders the bridge fixture at its middle step with headless Chromium, checks the picture
//! the same way the browser test does, and writes it to `screenshots/bridge.png` (or the path
//! given as the first argument).
//!
//! ```sh
//! cargo run -p macc-view --example bridge_screenshot
//! ```

#[path = "../tests/support/pixels.rs"]
mod pixels;

use std::path::PathBuf;

use macc_view::fixture;
use macc_view::screenshot::{Browser, ShotOptions, capture};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("screenshots/bridge.png")
        });
    let timeline = fixture::bridge();
    let browser = Browser::locate()?;
    let shot = capture(
        &browser,
        &timeline,
        &ShotOptions::at_step(timeline.makespan / 2),
        &out,
    )?;
    println!("page status: {:?}", shot.status);
    let summary = pixels::analyse(&std::fs::read(&shot.png)?, pixels::PANEL_WIDTH)?;
    println!("pixels: {summary:?}");
    pixels::check_bridge(&shot.status, &summary, timeline.makespan / 2)?;
    println!("wrote {}", out.display());
    Ok(())
}
