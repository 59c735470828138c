//! Rendering a [`Timeline`] into one self-contained HTML page.

use std::path::Path;
use std::sync::OnceLock;

use crate::{Timeline, ViewError};

const TEMPLATE: &str = include_str!("page/viewer.html");
const CSS: &str = include_str!("page/viewer.css");
const VIEWER_JS: &str = include_str!("page/viewer.js");
/// The per-robot timeline under the 3D view.
const GANTT_JS: &str = include_str!("page/gantt.js");
/// three.js r170, vendored unchanged from the npm package (see `assets/three/README.md`).
const THREE_MODULE: &str = include_str!("../assets/three/three.module.min.js");
/// The three.js version that is inlined into every page.
pub const THREE_VERSION: &str = "0.170.0";
/// three.js's licence text, shipped next to the vendored file.
pub const THREE_LICENSE: &str = include_str!("../assets/three/LICENSE");

/// Renders `timeline` as one self-contained HTML page: three.js, the viewer's script and
/// style, and the timeline as JSON are all inlined, so the page fetches nothing when opened.
///
/// The timeline is not validated here; [`write_html`] does that first, and a caller that
/// builds pages by hand should call [`Timeline::validate`].
pub fn render_html(timeline: &Timeline) -> String {
    let json = json_for_script(timeline);
    let three = three_as_global();
    fill(
        TEMPLATE,
        &[
            ("TITLE", &escape_html(&timeline.name)),
            ("CSS", CSS),
            ("TIMELINE_JSON", &json),
            ("GANTT_JS", GANTT_JS),
            ("THREE", three),
            ("VIEWER_JS", VIEWER_JS),
        ],
    )
}

/// Validates `timeline` ([`Timeline::validate`]) and writes [`render_html`]'s page to `path`.
pub fn write_html(timeline: &Timeline, path: impl AsRef<Path>) -> Result<(), ViewError> {
    let path = path.as_ref();
    timeline.validate()?;
    std::fs::write(path, render_html(timeline)).map_err(|source| ViewError::Io {
        path: path.to_owned(),
        source,
    })
}

/// The timeline as JSON that is safe inside a `<script>` element: `<`, `>` and `&` only occur
/// inside JSON strings, where their `\uXXXX` escapes mean the same, so `</script>` or `<!--`
/// in a robot's action text cannot end the element.
fn json_for_script(timeline: &Timeline) -> String {
    let json = serde_json::to_string(timeline).expect("a Timeline always serialises to JSON");
    json.replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
}

fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Replaces each `{{KEY}}` of `template` by its value. Only the template is scanned, so a
/// value that happens to contain `{{...}}` is inserted verbatim.
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let extra: usize = values.iter().map(|(_, v)| v.len()).sum();
    let mut out = String::with_capacity(template.len() + extra);
    let mut rest = template;
    while let Some(start) = rest.find("{{") {
        let Some(len) = rest[start + 2..].find("}}") else {
            break;
        };
        let key = &rest[start + 2..start + 2 + len];
        let value = values
            .iter()
            .find(|(k, _)| *k == key)
            .unwrap_or_else(|| panic!("the page template uses an unknown key {{{{{key}}}}}"))
            .1;
        out.push_str(&rest[..start]);
        out.push_str(value);
        rest = &rest[start + 2 + len + 2..];
    }
    out.push_str(rest);
    out
}

/// three.js's ES module with its single trailing `export{a as B,...};` statement turned into
/// `window.THREE=Object.freeze({B:a,...});`, so that it can run as an inline module script
/// (which cannot be imported from) and hand its namespace to the viewer's script.
fn three_as_global() -> &'static str {
    static CACHE: OnceLock<String> = OnceLock::new();
    CACHE.get_or_init(|| {
        expose_exports(THREE_MODULE, "THREE")
            .expect("the vendored three.js ends in one export{...}")
    })
}

fn expose_exports(module: &str, global: &str) -> Option<String> {
    let start = module.rfind("export{")?;
    let close = start + module[start..].find('}')?;
    let tail = module[close + 1..].trim_start_matches(';');
    if !tail.trim().is_empty() || module[..start].contains("export{") {
        return None;
    }
    let mut fields = Vec::new();
    for entry in module[start + "export{".len()..close].split(',') {
        let mut words = entry.split_whitespace();
        let local = words.next()?;
        let exported = match (words.next(), words.next(), words.next()) {
            (None, _, _) => local,
            (Some("as"), Some(name), None) => name,
            _ => return None,
        };
        fields.push(format!("{exported}:{local}"));
    }
    Some(format!(
        "{}window.{global}=Object.freeze({{{}}});\n",
        &module[..start],
        fields.join(",")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixture;

    #[test]
    fn three_namespace_is_exposed() {
        let js = three_as_global();
        assert!(!js.contains("export{"));
        let tail = &js[js.rfind("window.THREE=").unwrap()..];
        for name in [
            "WebGLRenderer:",
            "PerspectiveCamera:",
            "BoxGeometry:",
            "EdgesGeometry:",
            "MeshLambertMaterial:",
            "CanvasTexture:",
            "SRGBColorSpace:",
            "REVISION:",
        ] {
            assert!(tail.contains(name), "three.js namespace lacks {name}");
        }
        assert!(THREE_MODULE.contains(&format!("const t=\"{}\"", &THREE_VERSION[2..5])));
        assert!(THREE_LICENSE.contains("MIT License"));
    }

    #[test]
    fn expose_exports_handles_plain_and_renamed_names() {
        let out = expose_exports("const a=1,b=2;export{a as A,b};", "G").unwrap();
        assert_eq!(out, "const a=1,b=2;window.G=Object.freeze({A:a,b:b});\n");
        assert!(expose_exports("export{a};export{b};", "G").is_none());
        assert!(expose_exports("export{a};foo()", "G").is_none());
    }

    #[test]
    fn page_is_self_contained_and_script_safe() {
        let mut t = fixture::bridge();
        t.name = "<b>bridge</b> & \"co\"".into();
        t.frames[0].actions[0] = "wait </script><script>alert(1)</script>".into();
        let html = render_html(&t);
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(
            html.contains(
                "<title>&lt;b&gt;bridge&lt;/b&gt; &amp; &quot;co&quot; — macc view</title>"
            )
        );
        // Exactly the page's own five script elements close.
        assert_eq!(html.matches("</script>").count(), 5);
        assert!(!html.contains("{{"), "unfilled template key");
        // Nothing is loaded from elsewhere.
        for needle in [
            "src=\"http",
            "href=\"http",
            "import(",
            "from\"",
            "from '",
            "from \"",
        ] {
            assert!(
                !html.contains(needle),
                "page references something external: {needle}"
            );
        }
        // The JSON inside the page decodes to the same timeline.
        let start = html.find("id=\"macc-timeline\">").unwrap() + "id=\"macc-timeline\">".len();
        let end = start + html[start..].find("</script>").unwrap();
        let back: Timeline = serde_json::from_str(&html[start..end]).unwrap();
        assert_eq!(back, t);
    }

    #[test]
    fn viewer_keeps_its_test_hooks() {
        for hook in [
            "window.maccView",
            "setStep",
            "preserveDrawingBuffer: true",
            "dataset.ready",
            "step=",
        ] {
            assert!(VIEWER_JS.contains(hook), "viewer.js lost {hook}");
        }
        assert!(TEMPLATE.contains("window.__maccErrors = []"));
        assert!(TEMPLATE.contains("<pre id=\"status\""));
    }

    #[test]
    fn write_html_validates_first() {
        let dir = std::env::temp_dir().join(format!("macc-view-write-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ok = dir.join("ok.html");
        write_html(&fixture::bridge(), &ok).unwrap();
        assert!(
            std::fs::read_to_string(&ok)
                .unwrap()
                .contains("window.THREE=Object.freeze")
        );
        let mut bad = fixture::bridge();
        bad.frames.pop();
        let err = write_html(&bad, dir.join("bad.html")).unwrap_err();
        assert!(matches!(err, ViewError::InvalidTimeline(_)), "{err}");
        assert!(!dir.join("bad.html").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
