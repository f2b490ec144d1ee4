//! The page: the vendored renderer (deflated once per process), the viewer and the scene.

use crate::ReplayError;
use crate::encode::{base64, deflate};
use std::sync::OnceLock;

/// The vendored three.js version (`assets/three-<version>/`).
pub const THREE_VERSION: &str = "0.188.0";

/// The renderer's files as the page inlines them: `(element id, file)`.
const THREE: [(&str, &str); 3] = [
    (
        "three-core",
        include_str!("../assets/three-0.188.0/three.core.js"),
    ),
    (
        "three-module",
        include_str!("../assets/three-0.188.0/three.module.js"),
    ),
    (
        "three-orbit",
        include_str!("../assets/three-0.188.0/OrbitControls.js"),
    ),
];

const VIEWER_JS: &str = include_str!("viewer.js");
const VIEWER_CSS: &str = include_str!("viewer.css");
const LICENSE: &str = include_str!("../assets/three-0.188.0/LICENSE");

/// The renderer's `<script>` elements, deflated and in base64 (computed once per process:
/// about 2.2 MB of source, at deflate's level 3, 30 ms and 0.5 MB, where level 6 would take
/// 90 ms for 0.43 MB).
fn renderer() -> Result<&'static str, ReplayError> {
    static BLOCK: OnceLock<String> = OnceLock::new();
    if let Some(b) = BLOCK.get() {
        return Ok(b);
    }
    let mut block = String::new();
    for (id, source) in THREE {
        block.push_str(&format!(
            "<script type=\"application/octet-stream\" id=\"{id}\">{}</script>\n",
            base64(&deflate(source.as_bytes(), 3)?)
        ));
    }
    Ok(BLOCK.get_or_init(|| block))
}

/// `&`, `<`, `>` and `"` as entities.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The whole page for a scene's JSON.
pub(crate) fn page(title: &str, scene: &str) -> Result<String, ReplayError> {
    let renderer = renderer()?;
    let licence = escape(LICENSE.trim());
    Ok(format!(
        "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"generator\" content=\"hri-replay (three.js {THREE_VERSION})\">\n\
         <title>{title} — replay</title>\n<style>\n{VIEWER_CSS}</style>\n</head>\n<body>\n\
         <header id=\"header\"><h1>{title}</h1><div id=\"status\">loading…</div></header>\n\
         <main><div id=\"view\"></div><div id=\"panel-box\"><canvas id=\"panel\"></canvas></div></main>\n\
         <footer id=\"controls\">\
         <button id=\"play\" type=\"button\">play</button>\
         <input id=\"slider\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" step=\"1\">\
         <span id=\"time\">t = 0 s</span>\
         <label>speed <select id=\"speed\"><option>0.25</option><option>0.5</option>\
         <option selected>1</option><option>2</option><option>5</option><option>10</option>\
         </select>×</label><div id=\"legend\"></div></footer>\n\
         <!-- three.js {THREE_VERSION}, https://threejs.org, inlined:\n{licence}\n-->\n\
         {renderer}<script type=\"application/json\" id=\"scene\">{scene}</script>\n\
         <script type=\"module\">\n{VIEWER_JS}</script>\n</body>\n</html>\n",
        title = escape(title),
    ))
}
