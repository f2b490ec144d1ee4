//! `--replay-screenshots`: a replay opened in a real browser (headless Chromium) at two
//! instants. Each view must load without an error, draw more than its background, differ
//! between the two instants, move the 2-D panel's cursor, and mark every run that stopped at a
//! fault; the two screenshots are written beside the results (and listed in the manifest).

use anyhow::{Context, Result, bail, ensure};
use hri_output::RunOutputs;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The instants, as fractions of the longest final time.
const AT: [f64; 2] = [0.25, 0.6];
/// The window (px).
const SIZE: (u32, u32) = (1280, 800);
/// The page's background in the 3-D view (`#f4f6f8`).
const BACKGROUND: [u8; 3] = [0xf4, 0xf6, 0xf8];
/// A pixel differs when a channel differs by more than this.
const TOLERANCE: u8 = 24;

/// The screenshots' file names at final time `t_final_s`, planned before the runs.
pub(crate) fn files(t_final_s: f64) -> Vec<String> {
    instants(t_final_s)
        .iter()
        .map(|t| format!("replay_t{t}s.png"))
        .collect()
}

fn instants(t_final_s: f64) -> [f64; 2] {
    AT.map(|f| (f * t_final_s * 10.0).round() / 10.0)
}

/// The browser: `$CHROMIUM`, else `chromium` or `chromium-browser` on the `PATH`.
fn chromium() -> Result<PathBuf> {
    if let Some(p) = std::env::var_os("CHROMIUM") {
        return Ok(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser"] {
            if dir.join(name).is_file() {
                return Ok(dir.join(name));
            }
        }
    }
    bail!(
        "--replay-screenshots needs Chromium: none on the PATH and $CHROMIUM unset \
         (Debian: apt-get install chromium)"
    )
}

/// Headless, offline, a fresh profile each time: a screenshot (`--screenshot=...`) or the DOM
/// after the page's scripts ran (`--dump-dom`).
fn browse(browser: &Path, url: &str, mode: &str, profile: &Path) -> Result<Vec<u8>> {
    std::fs::remove_dir_all(profile).ok();
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=20000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--window-size={},{}", SIZE.0, SIZE.1))
        .arg(mode)
        .arg(url)
        .output()
        .with_context(|| format!("starting {}", browser.display()))?;
    ensure!(
        out.status.success(),
        "{} {mode} {url}: {}",
        browser.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    Ok(out.stdout)
}

/// The `data-*` attributes of the page's `<body>`.
fn body_data(dom: &str) -> BTreeMap<String, String> {
    let body = dom
        .split("<body")
        .nth(1)
        .and_then(|b| b.split('>').next())
        .unwrap_or("");
    body.split(" data-")
        .skip(1)
        .filter_map(|a| {
            let (k, v) = a.split_once("=\"")?;
            Some((k.to_string(), v.split('"').next()?.replace("&amp;", "&")))
        })
        .collect()
}

/// The 3-D view's pixels (the left 60 % between header and controls).
fn view(png: &[u8]) -> Result<image::RgbImage> {
    let img = image::load_from_memory(png)
        .context("the screenshot is no PNG")?
        .to_rgb8();
    let (w, h) = img.dimensions();
    Ok(image::imageops::crop_imm(&img, 0, h / 8, w * 6 / 10, h * 3 / 4).to_image())
}

fn differs(a: &image::Rgb<u8>, b: [u8; 3]) -> bool {
    a.0.iter().zip(b).any(|(x, y)| x.abs_diff(y) > TOLERANCE)
}

/// What the page showed at one instant: its screenshot, its 3-D view and the share of it
/// drawn, the panel's cursor (px) and when it was ready (ms).
struct Look {
    png: Vec<u8>,
    view: image::RgbImage,
    drawn: f64,
    cursor: f64,
    ready_ms: String,
    solids: String,
}

/// Open `url` (an instant of the replay): its DOM after the scripts (loaded, no error, every
/// stop in `stopped` marked), then its screenshot (a view drawn beyond its background).
fn look(browser: &Path, url: &str, profile: &Path, t: f64, stopped: &[String]) -> Result<Look> {
    let dom = String::from_utf8_lossy(&browse(browser, url, "--dump-dom", profile)?).into_owned();
    let data = body_data(&dom);
    let get = |k: &str| data.get(k).map_or("", String::as_str);
    ensure!(
        get("ready") == "1",
        "replay at t = {t} s did not finish loading: {data:?}"
    );
    ensure!(
        get("errors") == "0",
        "replay at t = {t} s: console errors: {data:?}"
    );
    for name in stopped {
        ensure!(
            get("stopped")
                .split(';')
                .any(|s| s.starts_with(&format!("{name}@"))),
            "replay: run `{name}` stopped at a fault, the page does not mark it: {data:?}"
        );
    }
    let shot = profile.with_extension("png");
    browse(
        browser,
        url,
        &format!("--screenshot={}", shot.display()),
        profile,
    )?;
    let png = std::fs::read(&shot).with_context(|| format!("reading {}", shot.display()))?;
    std::fs::remove_file(&shot).ok();
    let view = view(&png)?;
    let drawn = view.pixels().filter(|p| differs(p, BACKGROUND)).count() as f64
        / f64::from(view.width() * view.height());
    ensure!(
        drawn > 0.01,
        "replay at t = {t} s: the 3-D view is blank ({drawn:.4} drawn)"
    );
    Ok(Look {
        png,
        view,
        drawn,
        cursor: get("cursor-x").parse::<f64>().unwrap_or(f64::NAN),
        ready_ms: get("load-ms").to_string(),
        solids: get("solids").to_string(),
    })
}

/// Open `html` at two instants of `t_final_s`, check what each shows, write the screenshots
/// into `outputs`. `stopped` names the runs that stopped at a fault.
pub(crate) fn check(
    outputs: &RunOutputs,
    html: &Path,
    t_final_s: f64,
    stopped: &[String],
) -> Result<()> {
    let browser = chromium()?;
    let profile = std::env::temp_dir().join(format!("hri-replay-chromium-{}", std::process::id()));
    let html = std::path::absolute(html)?;
    let mut looks = Vec::new();
    for (t, file) in instants(t_final_s).iter().zip(files(t_final_s)) {
        let url = format!("file://{}#t={t}", html.display());
        let l = look(&browser, &url, &profile, *t, stopped)?;
        outputs.write(&file, |w| w.write_all(&l.png))?;
        looks.push(l);
    }
    std::fs::remove_dir_all(&profile).ok();
    let (a, b) = (&looks[0], &looks[1]);
    let changed = a
        .view
        .pixels()
        .zip(b.view.pixels())
        .filter(|(p, q)| differs(p, q.0))
        .count() as f64
        / f64::from(a.view.width() * a.view.height());
    ensure!(
        changed > 1e-3,
        "replay: the view is the same at both instants ({changed:.5})"
    );
    ensure!(
        b.cursor > a.cursor,
        "replay: the panel's cursor did not follow the time ({} → {})",
        a.cursor,
        b.cursor
    );
    println!(
        "replay in {}: loads without error at both instants, draws {:.1} % / {:.1} % of its \
         view, {:.1} % changes between them, the panel's cursor at {:.0} → {:.0} px, {} solids \
         of the description, ready {} / {} ms after navigation{}",
        browser.display(),
        100.0 * a.drawn,
        100.0 * b.drawn,
        100.0 * changed,
        a.cursor,
        b.cursor,
        a.solids,
        a.ready_ms,
        b.ready_ms,
        if stopped.is_empty() {
            String::new()
        } else {
            format!(", {} stop(s) marked", stopped.len())
        }
    );
    Ok(())
}
