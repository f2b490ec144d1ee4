//! `cargo xtask fuzz`: run the libFuzzer targets of `crates/hri-fuzz/fuzz` (cargo-fuzz, nightly)
//! for a time each, keep every input that broke a property in `crates/hri-fuzz/regressions/`
//! (which `cargo test` replays on stable), and report per target.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The targets and the seed directories each starts from (besides its own growing corpus).
const TARGETS: &[(&str, &[&str])] = &[
    (
        "scenario_toml",
        &["crates/hri-scenarios/scenarios", "crates/hri-arm/scenarios"],
    ),
    ("cascade_step", &[]),
    (
        "urdf",
        &["crates/hri-urdf/robots/panda", "crates/hri-urdf/robots/ur5"],
    ),
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// What one target's run reported.
struct Report {
    target: &'static str,
    runs: Option<u64>,
    corpus: usize,
    found: Vec<PathBuf>,
}

fn count_files(dir: &Path) -> usize {
    std::fs::read_dir(dir).map(|d| d.count()).unwrap_or(0)
}

/// Run every target (or the one named) for `seconds` each; `Ok(false)` when any found an input
/// that breaks its property (kept in `regressions/`).
pub fn run(seconds: u64, only: Option<&str>) -> Result<bool> {
    if seconds == 0 {
        bail!("--seconds must be at least 1");
    }
    if let Some(t) = only {
        if !TARGETS.iter().any(|(n, _)| *n == t) {
            let names: Vec<&str> = TARGETS.iter().map(|(n, _)| *n).collect();
            bail!(
                "--target {t}: no such fuzz target (targets: {})",
                names.join(", ")
            );
        }
    }
    let probe = Command::new("cargo")
        .args(["+nightly", "fuzz", "--version"])
        .output();
    match probe {
        Ok(o) if o.status.success() => {}
        _ => bail!(
            "cargo fuzz on a nightly toolchain is needed: `rustup toolchain install nightly` and `cargo install cargo-fuzz`"
        ),
    }
    let mut reports = Vec::new();
    for (target, seeds) in TARGETS {
        if only.is_none_or(|t| t == *target) {
            reports.push(fuzz_one(target, seeds, seconds)?);
        }
    }
    println!("| target | seconds | runs | corpus | inputs that broke the property |");
    println!("|---|---|---|---|---|");
    let mut clean = true;
    for r in &reports {
        clean &= r.found.is_empty();
        println!(
            "| {} | {seconds} | {} | {} | {} |",
            r.target,
            r.runs.map_or("?".to_string(), |n| n.to_string()),
            r.corpus,
            if r.found.is_empty() {
                "none".to_string()
            } else {
                format!(
                    "{} (kept in crates/hri-fuzz/regressions/{})",
                    r.found.len(),
                    r.target
                )
            }
        );
    }
    Ok(clean)
}

/// Fuzz `target` from its corpus and `seeds` for `seconds`; what it found is kept in
/// `regressions/`.
fn fuzz_one(target: &'static str, seeds: &[&str], seconds: u64) -> Result<Report> {
    let root = root();
    let fuzz_dir = root.join("crates/hri-fuzz/fuzz");
    let corpus = fuzz_dir.join("corpus").join(target);
    let artifacts = fuzz_dir.join("artifacts").join(target);
    std::fs::create_dir_all(&corpus).with_context(|| corpus.display().to_string())?;
    std::fs::create_dir_all(&artifacts).with_context(|| artifacts.display().to_string())?;
    let before: Vec<PathBuf> = list(&artifacts);
    eprintln!("fuzzing {target} for {seconds} s ...");
    let mut cmd = Command::new("cargo");
    cmd.current_dir(&fuzz_dir)
        .args(["+nightly", "fuzz", "run", "--fuzz-dir", "."])
        .arg(target)
        .arg(&corpus);
    for s in seeds {
        cmd.arg(root.join(s));
    }
    cmd.arg("--").arg(format!("-max_total_time={seconds}"));
    let out = cmd.output().context("running cargo fuzz")?;
    let log = String::from_utf8_lossy(&out.stderr);
    let runs = log
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix("Done ").and_then(|r| r.split(' ').next()))
        .and_then(|n| n.parse().ok());
    let found: Vec<PathBuf> = list(&artifacts)
        .into_iter()
        .filter(|p| !before.contains(p))
        .collect();
    if !out.status.success() && found.is_empty() {
        bail!("cargo fuzz run {target} failed without an artifact:\n{log}");
    }
    let keep = root.join("crates/hri-fuzz/regressions").join(target);
    for f in &found {
        let name = f.file_name().map(|n| n.to_os_string()).unwrap_or_default();
        std::fs::copy(f, keep.join(&name))
            .with_context(|| format!("keeping {} in {}", f.display(), keep.display()))?;
    }
    Ok(Report {
        target,
        runs,
        corpus: count_files(&corpus),
        found,
    })
}

fn list(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    v.sort();
    v
}
