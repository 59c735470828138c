//! Pixel checks of a viewer screenshot, shared by `tests/browser.rs` and the
//! `bridge_screenshot` example (included with `#[path]`).

use macc_view::screenshot::PageStatus;

/// Colour classes counted in a screenshot, by hue (robust to the scene's shading).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PixelSummary {
    pub width: u32,
    pub height: u32,
    /// Structure blue (hue 205°–235°).
    pub blue: u64,
    /// Scaffold purple (hue 262°–292°).
    pub purple: u64,
    /// Robot yellow (hue 40°–58°, bright).
    pub yellow: u64,
    /// Carried-block green (hue 115°–150°).
    pub green: u64,
    /// Distinct colours after quantising each channel to 5 bits.
    pub distinct_colours: usize,
    /// Share of the image taken by its most common quantised colour.
    pub top_colour_share: f64,
}

/// Width of the viewer's side panel (`#panel` in `viewer.css`); the 3D view is to its right.
pub const PANEL_WIDTH: u32 = 300;

/// Decodes a PNG and counts the colour classes of its part right of `x0` (pass
/// [`PANEL_WIDTH`] to look at the 3D view only, not at the legend's colour swatches).
pub fn analyse(png_bytes: &[u8], x0: u32) -> Result<PixelSummary, String> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| format!("not a PNG: {e}"))?;
    let size = reader
        .output_buffer_size()
        .ok_or("PNG too large to decode")?;
    let mut buf = vec![0; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| format!("PNG decoding failed: {e}"))?;
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => return Err(format!("unexpected PNG colour type {other:?}")),
    };
    if x0 >= info.width {
        return Err(format!("the image is only {} pixels wide", info.width));
    }
    let mut s = PixelSummary {
        width: info.width - x0,
        height: info.height,
        ..PixelSummary::default()
    };
    let mut histogram = std::collections::HashMap::<u16, u64>::new();
    let pixels = &buf[..info.buffer_size()];
    let row_len = info.line_size;
    let skip = x0 as usize * channels;
    let region = pixels
        .chunks_exact(row_len)
        .flat_map(|row| row[skip..info.width as usize * channels].chunks_exact(channels));
    for px in region {
        let (r, g, b) = (px[0], px[1], px[2]);
        let q = (u16::from(r >> 3) << 10) | (u16::from(g >> 3) << 5) | u16::from(b >> 3);
        *histogram.entry(q).or_default() += 1;
        let (h, sat, val) = hsv(r, g, b);
        if sat < 0.4 || val < 0.25 {
            continue;
        }
        match h {
            h if (205.0..235.0).contains(&h) => s.blue += 1,
            h if (262.0..292.0).contains(&h) => s.purple += 1,
            h if (40.0..58.0).contains(&h) && val > 0.5 => s.yellow += 1,
            h if (115.0..150.0).contains(&h) => s.green += 1,
            _ => {}
        }
    }
    s.distinct_colours = histogram.len();
    let total = u64::from(s.width) * u64::from(s.height);
    let top = histogram.values().copied().max().unwrap_or(0);
    s.top_colour_share = top as f64 / total.max(1) as f64;
    Ok(s)
}

fn hsv(r: u8, g: u8, b: u8) -> (f64, f64, f64) {
    let (r, g, b) = (
        f64::from(r) / 255.0,
        f64::from(g) / 255.0,
        f64::from(b) / 255.0,
    );
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = max - min;
    let h = if d == 0.0 {
        0.0
    } else if max == r {
        60.0 * ((g - b) / d).rem_euclid(6.0)
    } else if max == g {
        60.0 * ((b - r) / d + 2.0)
    } else {
        60.0 * ((r - g) / d + 4.0)
    };
    let s = if max == 0.0 { 0.0 } else { d / max };
    (h, s, max)
}

/// Checks the page status and the picture of the bridge fixture at `step` (its middle step,
/// where structure, scaffold, both robots and two carried blocks are all in view).
pub fn check_bridge(status: &PageStatus, px: &PixelSummary, step: u32) -> Result<(), String> {
    let mut problems = Vec::new();
    if !status.errors.is_empty() {
        problems.push(format!(
            "the page reported script errors: {:?}",
            status.errors
        ));
    }
    if !status.ready || !status.rendered {
        problems.push(format!(
            "the page did not render (ready={}, rendered={})",
            status.ready, status.rendered
        ));
    }
    if status.step != step {
        problems.push(format!("the page shows step {}, not {step}", status.step));
    }
    if status.block_meshes != 2 || status.robots_in_world != 2 || status.carried_meshes != 2 {
        problems.push(format!(
            "unexpected scene at step {step}: {} blocks, {} robots in the world, {} carried",
            status.block_meshes, status.robots_in_world, status.carried_meshes
        ));
    }
    let total = u64::from(px.width) * u64::from(px.height);
    if total == 0 {
        problems.push("the screenshot is empty".into());
    }
    // At 1024×768 one block face is a few thousand pixels; require a meaningful share.
    let need = |name: &str, got: u64, per_mille: u64, problems: &mut Vec<String>| {
        let min = total * per_mille / 1000;
        if got < min {
            problems.push(format!("only {got} {name} pixels, expected at least {min}"));
        }
    };
    need("structure-blue", px.blue, 4, &mut problems);
    need("scaffold-purple", px.purple, 2, &mut problems);
    need("robot-yellow", px.yellow, 3, &mut problems);
    need("carried-green", px.green, 3, &mut problems);
    if px.distinct_colours < 50 || px.top_colour_share > 0.9 {
        problems.push(format!(
            "the image is (nearly) one colour: {} distinct colours, top colour {:.1}%",
            px.distinct_colours,
            px.top_colour_share * 100.0
        ));
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("\n"))
    }
}
