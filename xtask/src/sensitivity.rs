//! `cargo xtask sensitivity`: C and the ratio adaptive/fixed under each unstated choice.

use anyhow::Result;
use hri_blf::InnerInput;
use hri_impedance::ImpedanceMode;
use hri_manipulator::{Elbow, MassDistribution};
use hri_scenarios::Study;
use hri_scenarios::{
    IntegratorConfig, LoopConfig, Scenario, ScenarioConfig, paper_adaptive_config,
    paper_fixed_config,
};
use rayon::prelude::*;
use std::fmt::Write;
use std::path::Path;

type Variant = (
    &'static str,
    &'static str,
    Box<dyn Fn(&mut ScenarioConfig) + Sync>,
);

/// Every variant: the scenario's unstated choices, then the numerics'.
fn variants() -> Vec<Variant> {
    let mut v = model_variants();
    v.extend(numerics_variants());
    v
}

/// The choices of the model and the controller the paper leaves unstated.
fn model_variants() -> Vec<Variant> {
    vec![
        ("canonical", "as in docs/reproduction.md", Box::new(|_| {})),
        ("t_f", "20 s", Box::new(|c| c.time.t_final_s = 20.0)),
        ("t_f", "30 s", Box::new(|c| c.time.t_final_s = 30.0)),
        ("t_f", "100 s", Box::new(|c| c.time.t_final_s = 100.0)),
        ("κ_e", "0.6 m", Box::new(|c| c.inner.kappa_e_m = 0.6)),
        ("κ_e", "2 m", Box::new(|c| c.inner.kappa_e_m = 2.0)),
        ("κ_e", "10 m", Box::new(|c| c.inner.kappa_e_m = 10.0)),
        (
            "inner law",
            "(14), no barrier",
            Box::new(|c| c.inner.law = hri_blf::ControlLaw::Quadratic),
        ),
        (
            "elbow branch",
            "down (q2 > 0)",
            Box::new(|c| c.robot.elbow = Elbow::Down),
        ),
        (
            "mass model",
            "uniform rods",
            Box::new(|c| c.robot.arm.mass_distribution = MassDistribution::UniformRod),
        ),
        (
            "NN inputs Z1",
            "paper + x, ẋ",
            Box::new(|c| {
                c.inner
                    .network
                    .inputs
                    .extend([InnerInput::X, InnerInput::XDot])
            }),
        ),
        (
            "x_b(0)",
            "x(0) − x_d(0) (reference starts at the robot)",
            Box::new(|c| {
                let d = c.desired.at(0.0).p;
                c.initial.x_b_m = [c.initial.x_m[0] - d[0], c.initial.x_m[1] - d[1]];
            }),
        ),
        (
            "fixed-case impedance",
            "B_r = 10, K_r = 25 (λ2 = 5)",
            Box::new(|c| set_fixed(c, 10.0)),
        ),
        (
            "fixed-case impedance",
            "B_r = 60, K_r = 900 (λ2 = 30)",
            Box::new(|c| set_fixed(c, 60.0)),
        ),
    ]
}

/// The integrator and the loop's rate.
fn numerics_variants() -> Vec<Variant> {
    vec![
        (
            "integrator",
            "RK4 dt = 0.5 ms",
            Box::new(|c| set_rk4(c, 5e-4)),
        ),
        (
            "integrator",
            "RK4 dt = 2 ms",
            Box::new(|c| set_rk4(c, 2e-3)),
        ),
        (
            "integrator",
            "RK4 dt = 5 ms",
            Box::new(|c| set_rk4(c, 5e-3)),
        ),
        (
            "integrator",
            "DOPRI5 rtol 1e-8",
            Box::new(|c| {
                c.simulation.integrator = IntegratorConfig::Dopri5 {
                    rtol: 1e-8,
                    atol: 1e-10,
                    h_max_s: None,
                    max_steps: None,
                }
            }),
        ),
        (
            "loop",
            "sampled 1 kHz",
            Box::new(|c| c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 }),
        ),
        (
            "loop",
            "sampled 500 Hz",
            Box::new(|c| c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 500.0 }),
        ),
        (
            "loop",
            "sampled 250 Hz",
            Box::new(|c| {
                c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 250.0 };
                c.time.output_interval_s = 0.02;
            }),
        ),
    ]
}

/// Give the fixed case (only) a user-chosen critically damped impedance.
fn set_fixed(c: &mut ScenarioConfig, b: f64) {
    if matches!(c.outer.mode, ImpedanceMode::FixedAtStart { .. }) {
        c.outer.mode = ImpedanceMode::Fixed {
            b_r: vec![b, b],
            k_r: vec![b * b / 4.0, b * b / 4.0],
        };
    }
}

fn set_rk4(c: &mut ScenarioConfig, dt: f64) {
    c.simulation.integrator = IntegratorConfig::Rk4 { dt_s: dt };
}

struct Row {
    choice: &'static str,
    value: &'static str,
    c_fixed: Result<f64, String>,
    c_adaptive: Result<f64, String>,
}

fn run_one(
    mut cfg: ScenarioConfig,
    f: &(dyn Fn(&mut ScenarioConfig) + Sync),
) -> Result<f64, String> {
    f(&mut cfg);
    let s = Scenario::new(cfg).map_err(|e| hri_config::chain(&e))?;
    let r = s.run();
    match r.failure {
        None => Ok(r.metrics.cost_c_n2s),
        Some(fail) => Err(format!("stopped: {}", fail.message)),
    }
}

/// Run every variant (both cases, in parallel) and write the table.
pub fn run(out: &Path) -> Result<()> {
    let (outputs, name) = crate::begin_single(out)?;
    let vs = variants();
    let bar = crate::progress(2 * vs.len());
    let start = std::time::Instant::now();
    let rows: Vec<Row> = vs
        .par_iter()
        .map(|(choice, value, f)| {
            let (c_fixed, c_adaptive) = rayon::join(
                || {
                    let _tick = crate::robustness::Tick(&bar);
                    run_one(paper_fixed_config(), f.as_ref())
                },
                || {
                    let _tick = crate::robustness::Tick(&bar);
                    run_one(paper_adaptive_config(), f.as_ref())
                },
            );
            Row {
                choice,
                value,
                c_fixed,
                c_adaptive,
            }
        })
        .collect();
    bar.finish_and_clear();
    println!(
        "{} runs in {:.1} s on {} threads",
        2 * vs.len(),
        start.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    let mut md = String::new();
    writeln!(
        md,
        "| unstated choice | value | C fixed (N²·s) | C adaptive (N²·s) | ratio |"
    )?;
    writeln!(md, "|---|---|---|---|---|")?;
    for r in &rows {
        let fmt = |v: &Result<f64, String>| match v {
            Ok(c) => format!("{c:.1}"),
            Err(e) => format!("— ({e})"),
        };
        let ratio = match (&r.c_fixed, &r.c_adaptive) {
            (Ok(f), Ok(a)) => format!("{:.3}", a / f),
            _ => "—".into(),
        };
        writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            r.choice,
            r.value,
            fmt(&r.c_fixed),
            fmt(&r.c_adaptive),
            ratio
        )?;
    }
    writeln!(
        md,
        "\npaper: C fixed = 5477, C adaptive = 1804, ratio = 0.329"
    )?;
    print!("{md}");
    crate::finish_single(outputs, &name, &md, "xtask sensitivity")?;
    println!("\nwrote {}", out.display());
    Ok(())
}
