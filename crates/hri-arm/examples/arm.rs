//! Run an arm scenario file and print its figures: `cargo run -p hri-arm --example arm --
//! crates/hri-arm/scenarios/panda-adaptive.toml`.

use hri_arm::ArmScenario;
use hri_arm::Study;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for path in std::env::args().skip(1) {
        let text = std::fs::read_to_string(&path)?;
        let sc = ArmScenario::from_toml(&text).map_err(|e| hri_config::chain(&e))?;
        println!("{path}: q0 = {:.3?}", sc.start_posture());
        let run = sc.run();
        let m = &run.metrics;
        println!(
            "  completed {} ({:?}) in {:.3} s: C = {:.2} N²s, max‖e1‖ = {:.4} m, settled max‖e1‖ = {:.4} m, peak τ {:.1} N, B_r {:.2?}, K_r {:.2?}",
            run.completed(),
            run.failure.as_ref().map(|f| &f.message),
            run.sim_wall_s,
            m.cost_c_n2s,
            m.max_e1_m,
            m.max_e1_settled_m,
            m.peak_tau_n,
            m.final_b_r,
            m.final_k_r
        );
    }
    Ok(())
}
