//! `cargo xtask bench`: run the criterion benchmarks and summarise their medians.

use anyhow::{Context, Result, bail};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

/// One benchmark's result: name, median and its 95 % interval (ns), and when it was written.
type Estimate = (String, f64, f64, f64, SystemTime);

fn estimates(dir: &Path, found: &mut Vec<Estimate>) -> Result<()> {
    for entry in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let p = entry?.path();
        if p.is_dir() {
            let est = p.join("new").join("estimates.json");
            if est.is_file() {
                let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&est)?)?;
                let med = &v["median"];
                let name = p
                    .strip_prefix(
                        dir.ancestors()
                            .find(|a| a.ends_with("criterion"))
                            .unwrap_or(dir),
                    )
                    .unwrap_or(&p)
                    .display()
                    .to_string();
                found.push((
                    name,
                    med["point_estimate"].as_f64().unwrap_or(f64::NAN),
                    med["confidence_interval"]["lower_bound"]
                        .as_f64()
                        .unwrap_or(f64::NAN),
                    med["confidence_interval"]["upper_bound"]
                        .as_f64()
                        .unwrap_or(f64::NAN),
                    std::fs::metadata(&est)
                        .and_then(|m| m.modified())
                        .unwrap_or(SystemTime::UNIX_EPOCH),
                ));
            } else {
                estimates(&p, found)?;
            }
        }
    }
    Ok(())
}

fn human(ns: f64) -> String {
    if ns >= 1e6 {
        format!("{:.2} ms", ns / 1e6)
    } else if ns >= 1e3 {
        format!("{:.2} µs", ns / 1e3)
    } else {
        format!("{ns:.1} ns")
    }
}

/// A bench target of the workspace and the text of its sources.
struct BenchTarget {
    package: String,
    name: String,
    source: String,
}

impl BenchTarget {
    /// Whether a benchmark whose name contains `filter` may be defined here: a benchmark's name
    /// starts with a group or function name written in the bench's source (the parts after a
    /// `/` may be formatted at run time), so the filter's first part must appear in it.
    fn may_hold(&self, filter: &str) -> bool {
        let first = filter.split('/').find(|p| !p.is_empty()).unwrap_or(filter);
        self.source.contains(first)
    }
}

/// The workspace's bench targets, from `cargo metadata`, with their sources (and the files
/// beside them, where shared bench code lives).
fn bench_targets(cargo: &str) -> Result<Vec<BenchTarget>> {
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .output()
        .context("running cargo metadata")?;
    if !out.status.success() {
        bail!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)?;
    let mut found = Vec::new();
    for p in v["packages"].as_array().into_iter().flatten() {
        for t in p["targets"].as_array().into_iter().flatten() {
            let is_bench = t["kind"]
                .as_array()
                .is_some_and(|k| k.iter().any(|k| k == "bench"));
            if !is_bench {
                continue;
            }
            let src = PathBuf::from(t["src_path"].as_str().unwrap_or_default());
            let mut source = std::fs::read_to_string(&src)
                .with_context(|| format!("reading {}", src.display()))?;
            // Shared bench code (`benches/common/...`) names benchmarks too.
            if let Some(dir) = src.parent() {
                for e in std::fs::read_dir(dir.join("common"))
                    .into_iter()
                    .flatten()
                    .flatten()
                {
                    source.push_str(&std::fs::read_to_string(e.path()).unwrap_or_default());
                }
            }
            found.push(BenchTarget {
                package: p["name"].as_str().unwrap_or_default().to_string(),
                name: t["name"].as_str().unwrap_or_default().to_string(),
                source,
            });
        }
    }
    Ok(found)
}

/// Run `cargo bench --workspace` (unless `summary_only`) and write the medians: of the
/// benchmarks that ran now (the results of earlier runs left in `target/criterion` are left out
/// and counted), or with `summary_only` of every result there; with `filter`, of the benchmarks
/// whose name contains it.
pub fn run(summary_only: bool, filter: Option<String>, out: &Path) -> Result<()> {
    // The results it reads are criterion's files below target/criterion: the summary may not
    // be one of them.
    let reads_it = out
        .file_name()
        .is_some_and(|n| n == "estimates.json" || n == "benchmark.json" || n == "sample.json")
        && out.components().any(|c| c.as_os_str() == "criterion");
    if reads_it {
        bail!(
            "--out {}: a file criterion writes and this command reads; write the summary \
             elsewhere",
            out.display()
        );
    }
    let (outputs, name) = crate::begin_single(out)?;
    let started = SystemTime::now();
    if !summary_only {
        cargo_bench(filter.as_deref())?;
    }
    let root = PathBuf::from("target/criterion");
    let (found, earlier) = results(&root, filter.as_deref(), (!summary_only).then_some(started))?;
    let mut md = String::from("| benchmark | median | 95 % CI |\n|---|---|---|\n");
    for (name, m, lo, hi, _) in &found {
        writeln!(
            md,
            "| {name} | {} | {} – {} |",
            human(*m),
            human(*lo),
            human(*hi)
        )?;
    }
    if earlier > 0 {
        writeln!(
            md,
            "\n{earlier} results of earlier runs in {} left out (`--summary-only` lists them)",
            root.display()
        )?;
    }
    print!("{md}");
    crate::finish_single(outputs, &name, &md, "xtask bench")?;
    println!("\nwrote {}", out.display());
    Ok(())
}

/// `cargo bench` of the bench targets (no library test harness printing "running 0 tests"),
/// and with a filter only of the targets that can hold a matching benchmark.
fn cargo_bench(filter: Option<&str>) -> Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(&cargo);
    cmd.arg("bench");
    match filter {
        None => {
            cmd.args(["--workspace", "--exclude", "xtask", "--benches"]);
        }
        Some(f) => {
            let targets = bench_targets(&cargo)?;
            let hits: Vec<&BenchTarget> = targets.iter().filter(|t| t.may_hold(f)).collect();
            if hits.is_empty() {
                let names: Vec<&str> = targets.iter().map(|t| t.name.as_str()).collect();
                bail!(
                    "--filter {f}: no benchmark's name contains it (bench targets: {})",
                    names.join(", ")
                );
            }
            println!(
                "--filter {f}: building {}",
                hits.iter()
                    .map(|t| format!("{}/{}", t.package, t.name))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            for t in &hits {
                cmd.args(["-p", &t.package]);
            }
            for t in &hits {
                cmd.args(["--bench", &t.name]);
            }
            cmd.args(["--", f]);
        }
    }
    let status = cmd.status().context("running cargo bench")?;
    if !status.success() {
        bail!("cargo bench failed: {status}");
    }
    Ok(())
}

/// The criterion results below `root` by name (whose name holds `filter`, when given), and
/// with `since` only those written since then: the results and how many earlier ones were
/// left out.
fn results(
    root: &Path,
    filter: Option<&str>,
    since: Option<SystemTime>,
) -> Result<(Vec<Estimate>, usize)> {
    let mut found = Vec::new();
    estimates(root, &mut found)?;
    if found.is_empty() {
        bail!(
            "no criterion results in {}{}",
            root.display(),
            if since.is_none() {
                ": run `cargo xtask bench` first"
            } else {
                ""
            }
        );
    }
    if let Some(f) = filter {
        found.retain(|e| e.0.contains(f));
        if found.is_empty() {
            bail!(
                "no benchmark result whose name contains `{f}` in {}",
                root.display()
            );
        }
    }
    let before = found.len();
    if let Some(started) = since {
        found.retain(|e| e.4 >= started);
        if found.is_empty() {
            bail!(
                "cargo bench ran, but wrote no result into {}",
                root.display()
            );
        }
    }
    let earlier = before - found.len();
    found.sort_by(|a, b| a.0.cmp(&b.0));
    Ok((found, earlier))
}
