//! Run both paper scenarios and print their figures of merit.
//!
//! `cargo run --release -p hri-scenarios --example paper [t_final_s] [fixed|adaptive]`
//!
//! The second argument runs one scenario only (e.g. to profile it under callgrind).

use hri_scenarios::Study;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t_final: Option<f64> = std::env::args().nth(1).map(|s| s.parse()).transpose()?;
    let only = std::env::args().nth(2);
    let all = [
        hri_scenarios::paper_fixed_config(),
        hri_scenarios::paper_adaptive_config(),
    ];
    if let Some(o) = only.as_deref()
        && !matches!(o, "fixed" | "adaptive")
    {
        return Err(format!("scenario must be `fixed` or `adaptive`, got `{o}`").into());
    }
    for mut cfg in all {
        if let Some(o) = only.as_deref()
            && !cfg.name.ends_with(o)
        {
            continue;
        }
        if let Some(t) = t_final {
            cfg.time.t_final_s = t;
        }
        let run = hri_scenarios::Scenario::new(cfg)?.run();
        println!(
            "{:16} completed={} C={:.3} max|e1|={:.4} max|e2|={:.4} B={:?} K={:?} wall={:.3}s fail={:?}",
            run.name,
            run.completed(),
            run.metrics.cost_c_n2s,
            run.metrics.max_e1_m,
            run.metrics.max_e2_m,
            run.metrics.final_b_r,
            run.metrics.final_k_r,
            run.sim_wall_s,
            run.failure
        );
    }
    Ok(())
}
