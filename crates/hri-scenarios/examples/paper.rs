//! Run both paper scenarios and print their figures of merit.
//!
//! `cargo run --release -p hri-scenarios --example paper [t_final_s]`
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t_final: Option<f64> = std::env::args().nth(1).map(|s| s.parse()).transpose()?;
    for mut cfg in [
        hri_scenarios::paper_fixed_config(),
        hri_scenarios::paper_adaptive_config(),
    ] {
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
