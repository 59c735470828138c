//! `macc report --html`: one self-contained page (no network, no library: the plots are SVG
//! drawn by the page's own script) with the plots of merged runs. The page embeds the merged
//! reports (provenance left out) and the anchors as JSON; `page/report.js` says what it draws
//! and how a headless browser reads back what it drew (`<pre id="status">`, `data-*`
//! attributes).

use super::Merged;
use super::anchors::Anchor;
use serde_json::{Value, json};

const TEMPLATE: &str = include_str!("page/report.html");
const CSS: &str = include_str!("page/report.css");
const REPORT_JS: &str = include_str!("page/report.js");

/// What the page shows besides the reports.
#[derive(Clone, Copy, Debug)]
pub struct PageInput<'a> {
    /// The page's heading.
    pub title: &'a str,
    /// The text summary (`macc report`'s own output).
    pub summary: &'a str,
    /// The published planner's figures, for the plots against them.
    pub anchors: Option<&'a [Anchor]>,
}

/// The page for `merged`.
pub fn render(merged: &Merged, input: PageInput<'_>) -> String {
    let structures: Vec<Value> = merged
        .reports
        .iter()
        .map(|r| {
            let mut v = serde_json::to_value(r).expect("reports always serialise");
            if let Value::Object(m) = &mut v {
                m.remove("provenance");
            }
            v
        })
        .collect();
    let provenance: Vec<String> = merged
        .provenances
        .iter()
        .map(|(p, n)| format!("{} — {n} lines", p.describe()))
        .chain(
            (merged.without_provenance > 0)
                .then(|| format!("{} lines without provenance", merged.without_provenance)),
        )
        .collect();
    let anchors = input.anchors.map(|a| {
        a.iter()
            .map(|a| {
                json!({
                    "structure": a.structure,
                    "solved": a.is_solved(),
                    "makespan": a.makespan,
                    "sum_of_costs": a.sum_of_costs,
                    "t_total_s": a.t_total_s,
                })
            })
            .collect::<Vec<_>>()
    });
    let data = json!({
        "title": input.title,
        "provenance": provenance,
        "summary": input.summary,
        "structures": structures,
        "anchors": anchors,
    });
    // `<`, `>` and `&` only occur inside JSON strings, where their escapes mean the same, so no
    // scenario name or reason can end the script element.
    let data = data
        .to_string()
        .replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026");
    TEMPLATE
        .replacen("{{TITLE}}", &escape_html(input.title), 1)
        .replacen("{{CSS}}", CSS, 1)
        .replacen("{{REPORT_JS}}", REPORT_JS, 1)
        .replacen("{{DATA_JSON}}", &data, 1)
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
