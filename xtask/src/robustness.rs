//! `cargo xtask robustness`: seeded fault scenarios around the paper's adaptive case.

use anyhow::Result;
use hri_impedance::{HurwitzGuard, ImpedanceMode};
use hri_scenarios::{HumanConfig, LoopConfig, Scenario, ScenarioConfig, paper_adaptive_config};
use rayon::prelude::*;
use std::fmt::Write;
use std::path::Path;

type Edit = Box<dyn Fn(&mut ScenarioConfig) + Sync>;

fn sampled(c: &mut ScenarioConfig, hz: f64) {
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: hz };
    if hz < 1000.0 {
        c.time.output_interval_s = 0.02;
    }
}

fn eta(c: &mut ScenarioConfig, e: f64) {
    c.outer.allow_fast_learning = true;
    if let ImpedanceMode::Adaptive { eta, .. } = &mut c.outer.mode {
        *eta = vec![e, e];
    }
}

fn cases() -> Vec<(&'static str, Edit)> {
    vec![
        ("baseline (paper adaptive, continuous)", Box::new(|_| {})),
        ("baseline, sampled 1 kHz", Box::new(|c| sampled(c, 1000.0))),
        (
            "force noise σ = 0.5 N (1 kHz)",
            Box::new(|c| {
                sampled(c, 1000.0);
                c.disturbances.force_noise_n = 0.5;
                c.disturbances.seed = 1;
            }),
        ),
        (
            "force bias [+1, −1] N",
            Box::new(|c| c.disturbances.force_bias_n = [1.0, -1.0]),
        ),
        (
            "position 0.1 mm + velocity 1 mm/s noise (1 kHz)",
            Box::new(|c| {
                sampled(c, 1000.0);
                c.disturbances.position_noise_m = 1e-4;
                c.disturbances.velocity_noise_m_s = 1e-3;
                c.disturbances.seed = 2;
            }),
        ),
        (
            "force spikes 20 N, 20 ms every 5 s",
            Box::new(|c| c.disturbances.force_spikes = Some([5.0, 0.02, 20.0])),
        ),
        (
            "force spikes 200 N, 20 ms every 5 s",
            Box::new(|c| c.disturbances.force_spikes = Some([5.0, 0.02, 200.0])),
        ),
        (
            "actuator saturation ±300 N",
            Box::new(|c| c.disturbances.force_limit_n = Some(300.0)),
        ),
        (
            "human lets go 20-25 s, grabs again",
            Box::new(|c| {
                if let HumanConfig::Paper { release_s, .. } = &mut c.human {
                    *release_s = Some([20.0, 25.0]);
                }
            }),
        ),
        (
            "stiffening human (gains ×5)",
            Box::new(|c| {
                if let HumanConfig::Paper { gains, .. } = &mut c.human {
                    gains.gain_scale = 5.0;
                }
            }),
        ),
        (
            "human limb mass 1 kg, model (3) (1 kHz)",
            Box::new(|c| {
                sampled(c, 1000.0);
                if let HumanConfig::Paper { limb_mass_kg, .. } = &mut c.human {
                    *limb_mass_kg = [1.0, 1.0];
                }
            }),
        ),
        (
            "payload mismatch (+50 % on link 2)",
            Box::new(|c| c.robot.arm.tip_payload_kg = 1.5),
        ),
        ("sampled 500 Hz", Box::new(|c| sampled(c, 500.0))),
        ("sampled 250 Hz", Box::new(|c| sampled(c, 250.0))),
        ("learning rate η = 1.5", Box::new(|c| eta(c, 1.5))),
        ("learning rate η = 4.5", Box::new(|c| eta(c, 4.5))),
        (
            "long run t_f = 1000 s",
            Box::new(|c| c.time.t_final_s = 1000.0),
        ),
        (
            "long run t_f = 1000 s, projection B_r ∈ [5, 100]",
            Box::new(|c| {
                c.time.t_final_s = 1000.0;
                c.outer.guard = HurwitzGuard::Project {
                    b_min: 5.0,
                    b_max: 100.0,
                };
            }),
        ),
        (
            "η = 4.5 with projection B_r ∈ [5, 100]",
            Box::new(|c| {
                eta(c, 4.5);
                c.outer.guard = HurwitzGuard::Project {
                    b_min: 5.0,
                    b_max: 100.0,
                };
            }),
        ),
    ]
}

/// Run every case in parallel and write the table.
pub fn run(out: &Path) -> Result<()> {
    let (outputs, name) = crate::begin_single(out)?;
    let cs = cases();
    let bar = crate::progress(cs.len());
    let start = std::time::Instant::now();
    let rows: Vec<String> = cs
        .par_iter()
        .map(|(name, edit)| {
            let _tick = Tick(&bar);
            let mut cfg = paper_adaptive_config();
            edit(&mut cfg);
            let kappa = cfg.inner.kappa_e_m;
            match Scenario::new(cfg) {
                Err(e) => format!("| {name} | invalid | — | — | — | — | {e} |"),
                Ok(s) => {
                    let r = s.run();
                    let m = &r.metrics;
                    format!(
                        "| {name} | {} | {:.1} | {} / {kappa} | {:.1} | [{:.2}, {:.2}] | {} |",
                        if r.completed() { "yes" } else { "**no**" },
                        m.cost_c_n2s,
                        if m.max_e1_settled_m.is_nan() {
                            "— (stopped before)".to_string()
                        } else {
                            format!("{:.4}", m.max_e1_settled_m)
                        },
                        m.peak_f_h_n,
                        m.min_b_r[0],
                        m.min_b_r[1],
                        r.failure
                            .as_ref()
                            .map_or("—".to_string(), |f| f.message.clone())
                    )
                }
            }
        })
        .collect();
    bar.finish_and_clear();
    println!(
        "{} cases in {:.1} s on {} threads",
        cs.len(),
        start.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    let mut md = String::new();
    writeln!(
        md,
        "| case | completed | C (N²·s) | max ‖e1‖ after 2 s / κ_e (m) | peak ‖f_H‖ (N) | min B_r | error |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|")?;
    for r in rows {
        writeln!(md, "{r}")?;
    }
    print!("{md}");
    crate::finish_single(outputs, &name, &md, "xtask robustness")?;
    println!("\nwrote {}", out.display());
    Ok(())
}

/// Advances the progress bar when a run ends, however it ends.
pub(crate) struct Tick<'a>(pub(crate) &'a indicatif::ProgressBar);

impl Drop for Tick<'_> {
    fn drop(&mut self) {
        self.0.inc(1);
    }
}
