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

/// Drives the page's controls from a script (buttons, keyboard, slider, orbit drag, wheel zoom,
/// ghost toggle, playback) and checks that each does what it says, without script errors.
#[test]
fn controls_work() {
    let Some(browser) = browser_or_skip("controls_work") else {
        return;
    };
    let probe = r##"<script type="module">
const v = window.maccView, out = {};
const $ = (id) => document.getElementById(id);
const status = () => JSON.parse($("status").textContent);
out.start = v.step;
v.setStep(5); out.afterSet = v.step;
$("btn-fwd").click(); out.afterFwd = v.step;
$("btn-back").click(); $("btn-back").click(); out.afterBack = v.step;
$("btn-last").click(); out.afterLast = v.step;
out.lastActions = document.querySelector("#actions-head").textContent;
$("btn-first").click(); out.afterFirst = v.step;
window.dispatchEvent(new KeyboardEvent("keydown", { key: "ArrowRight" })); out.afterKey = v.step;
$("slider").value = "9"; $("slider").dispatchEvent(new Event("input")); out.afterSlider = v.step;
out.rows = document.querySelectorAll("#actions tbody tr").length;
out.actions = document.querySelector("#actions tbody").textContent;
out.frames = v.frames.length;
const canvas = document.querySelector("#viewport canvas");
const o0 = v.orbit();
canvas.dispatchEvent(new PointerEvent("pointerdown", { clientX: 500, clientY: 300, button: 0, pointerId: 7, bubbles: true }));
canvas.dispatchEvent(new PointerEvent("pointermove", { clientX: 560, clientY: 330, pointerId: 7 }));
canvas.dispatchEvent(new PointerEvent("pointerup", { clientX: 560, clientY: 330, pointerId: 7 }));
const o1 = v.orbit();
out.rotated = o1.theta !== o0.theta && o1.phi !== o0.phi && o1.radius === o0.radius;
canvas.dispatchEvent(new WheelEvent("wheel", { deltaY: 300, cancelable: true }));
out.zoomedOut = v.orbit().radius > o1.radius;
v.setStep(3);
out.ghostsOn = status().ghostMeshes;
$("ghost-toggle").checked = false; $("ghost-toggle").dispatchEvent(new Event("change"));
out.ghostsOff = status().ghostMeshes;
$("speed").value = "16"; $("speed").dispatchEvent(new Event("change"));
v.setStep(0); v.play();
out.playLabel = $("btn-play").textContent;
setTimeout(() => {
  out.afterPlay = v.step;
  out.stoppedLabel = $("btn-play").textContent;
  out.errors = window.__maccErrors.slice();
  const pre = document.createElement("pre");
  pre.id = "probe";
  pre.textContent = JSON.stringify(out);
  document.body.append(pre);
}, 2500);
</script>
</body>"##;
    let timeline = fixture::bridge();
    let html = macc_view::render_html(&timeline).replacen("</body>", probe, 1);
    let out = std::env::temp_dir().join(format!(
        "macc-view-test-{}-controls.png",
        std::process::id()
    ));
    let mut opts = ShotOptions::at_step(2);
    opts.virtual_time_budget_ms = 6000;
    let shot = macc_view::screenshot::capture_html(&browser, &html, &opts, &out)
        .unwrap_or_else(|e| panic!("running the page failed: {e}"));
    std::fs::remove_file(&out).ok();
    let start = shot
        .dom
        .find("<pre id=\"probe\">")
        .expect("the probe script finished")
        + 16;
    let end = start + shot.dom[start..].find("</pre>").unwrap();
    let json = shot.dom[start..end]
        .replace("&quot;", "\"")
        .replace("&amp;", "&");
    let p: serde_json::Value =
        serde_json::from_str(&json).unwrap_or_else(|e| panic!("{e}: {json}"));
    eprintln!("probe: {p}");
    let m = u64::from(timeline.makespan);
    assert_eq!(p["errors"], serde_json::json!([]), "script errors");
    assert_eq!(p["start"], 2, "#step=2 was honoured");
    assert_eq!(p["afterSet"], 5);
    assert_eq!(p["afterFwd"], 6);
    assert_eq!(p["afterBack"], 4);
    assert_eq!(p["afterLast"], m);
    assert!(p["lastActions"].as_str().unwrap().contains("end of plan"));
    assert_eq!(p["afterFirst"], 0);
    assert_eq!(p["afterKey"], 1);
    assert_eq!(p["afterSlider"], 9);
    assert_eq!(p["rows"], 2);
    assert!(
        p["actions"]
            .as_str()
            .unwrap()
            .contains(&timeline.frames[9].actions[0])
    );
    assert_eq!(p["frames"], m + 1);
    assert_eq!(p["rotated"], true, "dragging orbits the camera");
    assert_eq!(p["zoomedOut"], true, "the wheel zooms");
    assert_eq!(
        p["ghostsOn"], 2,
        "at step 3 the deck and the right pillar are still to come"
    );
    assert_eq!(p["ghostsOff"], 0, "the ghost toggle hides them");
    assert_eq!(p["playLabel"], "pause");
    assert_eq!(p["afterPlay"], m, "playback runs to the end");
    assert_eq!(p["stoppedLabel"], "play", "playback stops at the end");
}

/// The kinds of the timeline's bars, computed here from the fixture the way the page states
/// them: per robot, runs of steps with the same kind (nothing while at the depot).
fn expected_bars(timeline: &macc_view::Timeline) -> Vec<(usize, &'static str, u32, u32)> {
    let mut bars = Vec::new();
    for robot in 0..timeline.robot_count() {
        let mut open: Option<(usize, &'static str, u32, u32)> = None;
        for t in 0..timeline.makespan {
            let frame = &timeline.frames[t as usize];
            let state = frame.robots[robot];
            let word = frame.actions[robot].split(' ').next().unwrap_or("wait");
            let kind = match word {
                "enter" | "exit" => Some("enter"),
                "place" => Some("place"),
                "pickup" => Some("pickup"),
                "move" | "turn" if state.carrying.is_some() => Some("carry"),
                "move" | "turn" => Some("move"),
                _ => state.at.map(|_| "wait"),
            };
            match (&mut open, kind) {
                (Some(o), Some(k)) if o.1 == k => o.3 = t + 1,
                (_, k) => {
                    bars.extend(open.take());
                    open = k.map(|k| (robot, k, t, t + 1));
                }
            }
        }
        bars.extend(open);
    }
    bars
}

#[test]
fn gantt_rows_bars_rounds_and_cursor() {
    let Some(browser) = browser_or_skip("gantt_rows_bars_rounds_and_cursor") else {
        return;
    };
    let timeline = fixture::bridge();
    let step = timeline.makespan / 2;
    let (shot, _) = shoot(&browser, step, &[], "gantt");
    assert!(shot.status.errors.is_empty(), "{:?}", shot.status.errors);
    let gantt = shot
        .status
        .gantt
        .clone()
        .expect("the page reports its timeline");
    assert_eq!(gantt.rows as usize, timeline.robot_count());
    assert_eq!(gantt.cursor, i64::from(step));
    let expected = expected_bars(&timeline);
    assert_eq!(gantt.bars as usize, expected.len());
    // Every bar of the DOM, in order, with its robot, kind and steps.
    let drawn: Vec<(usize, String, u32, u32)> = shot
        .dom
        .split("<rect")
        .skip(1)
        .filter(|tag| tag.contains("gantt-bar"))
        .map(|tag| {
            let attr = |name: &str| {
                let start = tag.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
                tag[start..start + tag[start..].find('"').unwrap()].to_string()
            };
            (
                attr("data-robot").parse().unwrap(),
                attr("data-kind"),
                attr("data-start").parse().unwrap(),
                attr("data-end").parse().unwrap(),
            )
        })
        .collect();
    let expected: Vec<(usize, String, u32, u32)> = expected
        .into_iter()
        .map(|(r, k, s, e)| (r, k.to_string(), s, e))
        .collect();
    assert_eq!(drawn, expected);
    assert!(drawn.iter().any(|b| b.1 == "place") && drawn.iter().any(|b| b.1 == "carry"));
    // Rounds start where every robot is at the depot and one enters next.
    let at_depot = |t: usize| timeline.frames[t].robots.iter().all(|r| r.at.is_none());
    let rounds: Vec<u32> = (0..timeline.makespan as usize)
        .filter(|&t| at_depot(t) && !at_depot(t + 1))
        .map(|t| t as u32)
        .collect();
    assert!(!rounds.is_empty());
    assert_eq!(gantt.rounds, rounds);
}
