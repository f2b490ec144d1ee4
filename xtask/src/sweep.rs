//! `cargo xtask sweep`: many variants of the paper's adaptive case, in parallel.

use anyhow::{Context, Result, anyhow, bail};
use hri_impedance::ImpedanceMode;
use hri_scenarios::{HumanConfig, Noise, Scenario, ScenarioConfig, paper_adaptive_config, sweep};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Seeded random variants: learning rate, cost weights, human gain scale, κ_e.
fn variants(n: usize, t_final: f64, seed: u64) -> Vec<ScenarioConfig> {
    let mut rng = Noise::new(seed);
    let mut u = move || 0.5 * (1.0 + (rng.gaussian() / 3.0).tanh());
    (0..n)
        .map(|i| {
            let mut c = paper_adaptive_config();
            c.name = format!("variant-{i:05}");
            c.time.t_final_s = t_final;
            c.time.settle_time_s = c.time.settle_time_s.min(0.5 * t_final);
            if let ImpedanceMode::Adaptive { r1, r2, eta, .. } = &mut c.outer.mode {
                let e = 0.05 + 0.9 * u();
                *eta = vec![e, e];
                *r1 = 0.2 + 2.0 * u();
                *r2 = 10.0 * u();
            }
            if let HumanConfig::Paper { gains, .. } = &mut c.human {
                gains.gain_scale = 0.5 + 2.0 * u();
            }
            c.inner.kappa_e_m = 0.7 + 2.0 * u();
            c
        })
        .collect()
}

/// Run the sweep and write one CSV row per variant.
pub fn run(n: usize, t_final: f64, threads: Option<usize>, seed: u64, out: &Path) -> Result<()> {
    if n == 0 {
        bail!("--n 0: a sweep needs at least one variant");
    }
    if threads == Some(0) {
        bail!("--threads 0: give at least one worker thread (or omit it for all cores)");
    }
    let configs = variants(n, t_final, seed);
    // The options every variant shares are checked once, before anything runs: a bad --t-final
    // is one clear error, not n invalid rows.
    Scenario::new(configs[0].clone())
        .map_err(|e| anyhow!("--t-final {t_final}: the variants are invalid: {e}"))?;
    // And the output is created before the runs, so that a path that cannot be written fails
    // at once instead of after the whole sweep.
    crate::ensure_writable(out)?;
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(t) = threads {
            b = b.num_threads(t);
        }
        b.build().context("building the thread pool")?
    };
    let bar = ProgressBar::new(n as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} runs ({per_sec}, eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let start = Instant::now();
    let results = pool.install(|| sweep::run_many(&configs, || bar.inc(1)));
    let wall = start.elapsed().as_secs_f64();
    bar.finish();
    let completed = results
        .iter()
        .filter(|r| r.invalid.is_none() && r.failure.is_none())
        .count();
    let sim: f64 = results.iter().map(|r| r.sim_wall_s).sum();
    println!(
        "{n} variants of {t_final} s on {} threads: {wall:.2} s wall ({:.1} runs/s), {completed} completed; \
         summed integration time {sim:.2} s (parallel efficiency {:.2})",
        pool.current_num_threads(),
        n as f64 / wall,
        sim / wall / pool.current_num_threads() as f64
    );
    let invalid = results.iter().filter(|r| r.invalid.is_some()).count();
    let stopped = results.iter().filter(|r| r.failure.is_some()).count();
    if invalid + stopped > 0 {
        let first = results
            .iter()
            .find_map(|r| {
                r.invalid
                    .clone()
                    .or_else(|| r.failure.as_ref().map(|f| f.message.clone()))
                    .map(|m| format!("{}: {m}", r.name))
            })
            .unwrap_or_default();
        println!("{invalid} invalid, {stopped} stopped early (first: {first})");
    }
    let mut f = std::io::BufWriter::new(
        std::fs::File::create(out).with_context(|| format!("creating {}", out.display()))?,
    );
    writeln!(
        f,
        "index,name,eta,r1,r2,human_gain_scale,kappa_e_m,completed,cost_c_n2s,max_e2_m,min_b_r1,min_b_r2,error"
    )?;
    for (r, c) in results.iter().zip(&configs) {
        let (eta, r1, r2) = match &c.outer.mode {
            ImpedanceMode::Adaptive { eta, r1, r2, .. } => (eta[0], *r1, *r2),
            _ => (f64::NAN, f64::NAN, f64::NAN),
        };
        let scale = match &c.human {
            HumanConfig::Paper { gains, .. } => gains.gain_scale,
            _ => f64::NAN,
        };
        let m = r.metrics;
        let err = r
            .invalid
            .clone()
            .or_else(|| r.failure.as_ref().map(|f| f.message.clone()))
            .unwrap_or_default()
            .replace(',', ";");
        writeln!(
            f,
            "{},{},{eta},{r1},{r2},{scale},{},{},{},{},{},{},{err}",
            r.index,
            r.name,
            c.inner.kappa_e_m,
            r.invalid.is_none() && r.failure.is_none(),
            m.map_or(f64::NAN, |m| m.cost_c_n2s),
            m.map_or(f64::NAN, |m| m.max_e2_m),
            m.map_or(f64::NAN, |m| m.min_b_r[0]),
            m.map_or(f64::NAN, |m| m.min_b_r[1]),
        )?;
    }
    f.flush()
        .with_context(|| format!("writing {}", out.display()))?;
    println!("wrote {}", out.display());
    if completed == 0 {
        bail!("no variant completed (see {})", out.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("hri-sweep-test-{}-{name}", std::process::id()))
    }

    #[test]
    fn bad_options_are_refused_before_anything_runs_or_is_written() {
        let out = tmp("bad.csv");
        for (n, t_final, threads, flag) in [
            (0, 1.0, None, "--n 0"),
            (2, 1.0, Some(0), "--threads 0"),
            (2, 0.0, None, "--t-final 0"),
            (2, f64::NAN, None, "--t-final NaN"),
            (2, 0.005, None, "--t-final 0.005"),
        ] {
            let e = run(n, t_final, threads, 1, &out).unwrap_err().to_string();
            assert!(e.contains(flag), "{e}");
            assert!(!out.exists(), "nothing written for {flag}");
        }
        let e = run(2, 1.0, None, 1, Path::new("/proc/no-such-dir/x.csv")).unwrap_err();
        assert!(format!("{e:#}").contains("/proc/no-such-dir"), "{e:#}");
    }

    #[test]
    fn a_small_sweep_writes_one_row_per_variant() {
        let out = tmp("ok.csv");
        run(3, 0.5, Some(1), 7, &out).unwrap();
        let text = std::fs::read_to_string(&out).unwrap();
        std::fs::remove_file(&out).ok();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 4, "{text}");
        assert!(lines[0].starts_with("index,name,"));
        for (i, l) in lines[1..].iter().enumerate() {
            assert!(l.starts_with(&format!("{i},variant-{i:05},")), "{l}");
            assert!(l.contains(",true,"), "{l}");
        }
    }
}
