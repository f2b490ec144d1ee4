//! `cargo xtask sweep`: many variants of the paper's adaptive case, in parallel.

use anyhow::{Context, Result};
use hri_impedance::ImpedanceMode;
use hri_scenarios::{HumanConfig, Noise, ScenarioConfig, paper_adaptive_config, sweep};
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
    let configs = variants(n, t_final, seed);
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
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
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
    f.flush()?;
    println!("wrote {}", out.display());
    Ok(())
}
