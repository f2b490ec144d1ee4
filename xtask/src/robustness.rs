//! `cargo xtask robustness`: seeded fault scenarios around the paper's adaptive case.

use anyhow::Result;
use hri_arm::{ArmScenario, ArmScenarioConfig, PANDA_ADAPTIVE_TOML};
use hri_impedance::{EnergyTank, HurwitzGuard, ImpedanceLimits, ImpedanceMode};
use hri_scenarios::{
    HumanConfig, LoopConfig, Scenario, ScenarioConfig, ScenarioRun, channel, paper_adaptive_config,
    paper_fixed_config,
};
use hri_scenarios::{Study, StudyConfig};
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

/// The projection `B_r ∈ [5, 100]` (the bounds of the impedance in use).
fn project(c: &mut ScenarioConfig) {
    c.outer.guard = HurwitzGuard::Project {
        b_min: 5.0,
        b_max: 100.0,
    };
}

/// `B_r(0)` of the paper's network at the start, the value the fixed case freezes (found once,
/// from a 10 ms run of the fixed case, for every case that starts the limits there).
fn start_b_r() -> Vec<f64> {
    static START: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    START
        .get_or_init(|| {
            let mut c = paper_fixed_config();
            c.time.t_final_s = 0.01;
            c.time.settle_time_s = 0.005;
            // The shipped fixed case validates (its own tests and `reproduce --check`).
            let s = Scenario::new(c).expect("the paper's fixed case is valid");
            s.run().metrics.final_b_r.to_vec()
        })
        .clone()
}

/// The projection and rate limits: `|dB_r/dt| ≤ 20 N·s/m per s`, `|dK_r/dt| ≤ 200 N/m per s`,
/// following the estimate with `τ = 50 ms`, from the start's `B_r`.
fn limits(c: &mut ScenarioConfig) {
    project(c);
    c.outer.limits = Some(ImpedanceLimits {
        initial_b_r: start_b_r(),
        b_rate_per_s: 20.0,
        k_rate_per_s: Some(200.0),
        tracking_time_s: 0.05,
    });
}

/// The limits and an energy tank holding at most `max_j` (starting half full, floor and fading
/// band a tenth of the top).
fn tank(c: &mut ScenarioConfig, max_j: f64) {
    limits(c);
    c.outer.passivity = Some(EnergyTank {
        initial_j: 0.5 * max_j,
        floor_j: 0.1 * max_j,
        max_j,
        band_j: 0.1 * max_j,
    });
}

/// White noise of σ = 0.5 N on the measured force, seeded, at 1 kHz (noise needs the sampled
/// loop).
fn force_noise(c: &mut ScenarioConfig) {
    sampled(c, 1000.0);
    c.disturbances.force_noise_n = 0.5;
    c.disturbances.seed = 1;
}

fn spikes_200(c: &mut ScenarioConfig) {
    c.disturbances.force_spikes = Some([5.0, 0.02, 200.0]);
}

fn cases() -> Vec<(&'static str, Edit)> {
    [
        signal_cases(),
        human_and_plant_cases(),
        rate_cases(),
        layer_cases(),
    ]
    .into_iter()
    .flatten()
    .collect()
}

/// The baselines, and faults of the measured signals and the actuator.
fn signal_cases() -> Vec<(&'static str, Edit)> {
    vec![
        ("baseline (paper adaptive, continuous)", Box::new(|_| {})),
        ("baseline, sampled 1 kHz", Box::new(|c| sampled(c, 1000.0))),
        (
            "force noise σ = 0.5 N (1 kHz)",
            Box::new(|c| {
                force_noise(c);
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
    ]
}

/// A human who lets go, stiffens or has a limb mass, and a payload the model does not know.
fn human_and_plant_cases() -> Vec<(&'static str, Edit)> {
    vec![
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
    ]
}

/// Slower controller rates, faster learning, and a long run.
fn rate_cases() -> Vec<(&'static str, Edit)> {
    vec![
        ("sampled 500 Hz", Box::new(|c| sampled(c, 500.0))),
        ("sampled 250 Hz", Box::new(|c| sampled(c, 250.0))),
        ("learning rate η = 1.5", Box::new(|c| eta(c, 1.5))),
        ("learning rate η = 4.5", Box::new(|c| eta(c, 4.5))),
        (
            "long run t_f = 1000 s",
            Box::new(|c| c.time.t_final_s = 1000.0),
        ),
    ]
}

/// The layers beyond the paper (projection, rate limits, energy tank, command limit) against
/// the faults above.
fn layer_cases() -> Vec<(&'static str, Edit)> {
    let mut cases = projection_and_rate_cases();
    cases.extend(tank_and_command_cases());
    cases
}

/// The projection of B_r and the rate limits against the faults above.
fn projection_and_rate_cases() -> Vec<(&'static str, Edit)> {
    vec![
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
                project(c);
            }),
        ),
        (
            "rate limits |Ḃ_r| ≤ 20/s, |K̇_r| ≤ 200 N/m/s (with the projection)",
            Box::new(limits),
        ),
        (
            "force spikes 200 N, 20 ms every 5 s, projection",
            Box::new(|c| {
                spikes_200(c);
                project(c);
            }),
        ),
        (
            "force spikes 200 N, 20 ms every 5 s, rate limits",
            Box::new(|c| {
                spikes_200(c);
                limits(c);
            }),
        ),
        (
            "force noise σ = 0.5 N (1 kHz), rate limits",
            Box::new(|c| {
                force_noise(c);
                limits(c);
            }),
        ),
    ]
}

/// The energy tank and the inner loop's command limit against the faults above.
fn tank_and_command_cases() -> Vec<(&'static str, Edit)> {
    vec![
        (
            "energy tank ≤ 1 J (with the rate limits)",
            Box::new(|c| tank(c, 1.0)),
        ),
        (
            "energy tank ≤ 10 mJ (with the rate limits)",
            Box::new(|c| tank(c, 0.01)),
        ),
        (
            "energy tank ≤ 1 mJ (with the rate limits)",
            Box::new(|c| tank(c, 0.001)),
        ),
        (
            "energy tank ≤ 10 mJ, force spikes 200 N",
            Box::new(|c| {
                tank(c, 0.01);
                spikes_200(c);
            }),
        ),
        (
            "energy tank ≤ 10 mJ, force noise σ = 0.5 N (1 kHz)",
            Box::new(|c| {
                force_noise(c);
                tank(c, 0.01);
            }),
        ),
        (
            "inner command limit ±50 N (1 kHz)",
            Box::new(|c| {
                sampled(c, 1000.0);
                c.inner.command_limit_n = Some(vec![50.0, 50.0]);
            }),
        ),
        (
            "inner command limit ±400 N (1 kHz)",
            Box::new(|c| {
                sampled(c, 1000.0);
                c.inner.command_limit_n = Some(vec![400.0, 400.0]);
            }),
        ),
        (
            "long run t_f = 1000 s, rate limits and tank ≤ 10 mJ",
            Box::new(|c| {
                c.time.t_final_s = 1000.0;
                tank(c, 0.01);
            }),
        ),
    ]
}

/// The table's header.
const TABLE_HEADER: &str = "| case | completed | C (N²·s) | max ‖e1‖ (after 2 s) / κ_e (m) | max ‖τ‖ (N) | min B_r | stiffening energy (J) | min tank (mJ) | error |\n|---|---|---|---|---|---|---|---|---|\n";

/// Run every case in parallel and write the table.
pub fn run(out: &Path) -> Result<()> {
    // The table, and the tank's level over time in the case named by `TANK_CASE`.
    let (outputs, name) = crate::begin_single(out)?;
    let tank_name = tank_file_name(out);
    outputs.remove_stale(&tank_name)?;
    let (rows, tank) = planar_rows();
    let mut md = String::from(TABLE_HEADER);
    for r in rows {
        writeln!(md, "{r}")?;
    }
    writeln!(
        md,
        "\nThe Panda in 3-D (`panda-adaptive.toml`, sampled at 1 kHz, 20 s, every sample \
         recorded), its drives limited:\n"
    )?;
    md.push_str(TABLE_HEADER);
    for r in arm_rows() {
        writeln!(md, "{r}")?;
    }
    let (planar, arm) = crate::measured_force::tables();
    writeln!(
        md,
        "\nThe measured force (`[sensing]`): the paper's pair sampled at 1 kHz, the controller \
         given what a wrist sensor or the momentum observer measures; C of the true force:\n"
    )?;
    md.push_str(crate::measured_force::HEADER);
    for r in planar {
        writeln!(md, "{r}")?;
    }
    writeln!(md, "\nThe same on the Panda (20 s, 1 kHz):\n")?;
    md.push_str(crate::measured_force::HEADER);
    for r in arm {
        writeln!(md, "{r}")?;
    }
    print!("{md}");
    outputs.write(&name, |w| w.write_all(md.as_bytes()))?;
    if let Some(csv) = tank {
        outputs.write(&tank_name, |w| w.write_all(csv.as_bytes()))?;
        println!(
            "\nwrote {} (`{TANK_CASE}`)",
            outputs.path(&tank_name).display()
        );
    }
    outputs.finish("xtask robustness", crate::VERSION)?;
    println!("wrote {}", out.display());
    Ok(())
}

/// The planar cases' rows, run in parallel, and the tank's trace of [`TANK_CASE`].
fn planar_rows() -> (Vec<String>, Option<String>) {
    let cs = cases();
    let bar = crate::progress(cs.len());
    let start = std::time::Instant::now();
    let tank_trace = std::sync::Mutex::new(None);
    let rows: Vec<String> = cs
        .par_iter()
        .map(|(name, edit)| {
            let _tick = Tick(&bar);
            let mut cfg = paper_adaptive_config();
            edit(&mut cfg);
            let kappa = cfg.inner.kappa_e_m;
            match Scenario::new(cfg) {
                Err(e) => format!("| {name} | invalid | — | — | — | — | — | — | — | {e} |"),
                Ok(s) => {
                    let r = s.run();
                    if *name == TANK_CASE {
                        *tank_trace.lock().unwrap_or_else(|e| e.into_inner()) = Some(tank_csv(&r));
                    }
                    let tank = if s.config().outer.passivity.is_some() {
                        r.trace.column(channel::TANK_J).map_or("—".into(), |v| {
                            format!(
                                "{:.3}",
                                1e3 * v.iter().copied().fold(f64::INFINITY, f64::min)
                            )
                        })
                    } else {
                        "—".into()
                    };
                    row(name, kappa, &r, &tank)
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
    let tank = tank_trace.into_inner().unwrap_or_else(|e| e.into_inner());
    (rows, tank)
}

/// The Panda cases' rows, run in parallel.
fn arm_rows() -> Vec<String> {
    let start = std::time::Instant::now();
    let rows: Vec<String> = arm_cases()
        .par_iter()
        .map(|(name, edit)| {
            // The shipped file is parsed by hri-scenarios' tests: cannot fail.
            let mut cfg = ArmScenarioConfig::from_toml(PANDA_ADAPTIVE_TOML)
                .expect("the shipped Panda scenario parses");
            cfg.time.t_final_s = 20.0;
            cfg.time.output_interval_s = 0.001;
            cfg.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
            edit(&mut cfg);
            let kappa = cfg.inner.kappa_e_m;
            match ArmScenario::new(cfg) {
                Err(e) => format!("| {name} | invalid | — | — | — | — | — | — | — | {e} |"),
                Ok(s) => row(name, kappa, &s.run(), "—"),
            }
        })
        .collect();
    println!(
        "{} Panda cases in {:.1} s",
        rows.len(),
        start.elapsed().as_secs_f64()
    );
    rows
}

type ArmEdit = Box<dyn Fn(&mut ArmScenarioConfig) + Sync>;

/// The Panda's drives: the description's effort limits (87 N·m on the first four joints, 12 on
/// the wrist), with a torque-rate limit of `rate` N·m/s per joint, or `scale` of the efforts.
fn drives(c: &mut ArmScenarioConfig, scale: f64, rate: Option<f64>) {
    c.robot.drive = Some(hri_manipulator::DriveLimitsConfig {
        torque_nm: [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
            .map(|t| t * scale)
            .to_vec(),
        torque_rate_nm_per_s: rate.map(|r| vec![r; 7]),
    });
}

/// The Panda cases: the drives' limits (beyond the paper), and the inner command limit in 3-D.
fn arm_cases() -> Vec<(&'static str, ArmEdit)> {
    vec![
        ("Panda, unlimited", Box::new(|_| {})),
        (
            "Panda, drives at the effort limits (87/12 N·m)",
            Box::new(|c| drives(c, 1.0, None)),
        ),
        (
            "Panda, effort limits, torque rate ≤ 300 N·m/s",
            Box::new(|c| drives(c, 1.0, Some(300.0))),
        ),
        (
            "Panda, effort limits, torque rate ≤ 100 N·m/s",
            Box::new(|c| drives(c, 1.0, Some(100.0))),
        ),
        (
            "Panda, drives at 25 % of the effort limits",
            Box::new(|c| drives(c, 0.25, None)),
        ),
        (
            "Panda, inner command limit ±40 N",
            Box::new(|c| c.inner.command_limit_n = Some(vec![40.0; 3])),
        ),
    ]
}

/// One row of a table: completed or the fault, C, max ‖e1‖ against κ_e, the largest command
/// and in how many recorded samples some axis was held (command limit or drives), the smallest
/// B_r per axis, the stiffening energy, the tank's lowest level.
fn row<const M: usize>(name: &str, kappa: f64, r: &ScenarioRun<M>, tank: &str) -> String {
    let m = &r.metrics;
    let flags: Vec<Vec<f64>> = (1..=M)
        .filter_map(|k| r.trace.column(&format!("saturated{k}")))
        .collect();
    let saturated = (0..r.trace.rows())
        .filter(|&i| flags.iter().any(|f| f[i] > 0.0))
        .count();
    let min_b: Vec<String> = m.min_b_r.iter().map(|b| format!("{b:.2}")).collect();
    format!(
        "| {name} | {} | {:.1} | {:.4} ({}) / {kappa} | {:.1}{} | [{}] | {:.3} | {tank} | {} |",
        if r.completed() { "yes" } else { "**no**" },
        m.cost_c_n2s,
        m.max_e1_m,
        if m.max_e1_settled_m.is_nan() {
            "—".to_string()
        } else {
            format!("{:.4}", m.max_e1_settled_m)
        },
        m.peak_tau_n,
        if saturated > 0 {
            format!(" (held at the limit in {saturated} samples)")
        } else {
            String::new()
        },
        min_b.join(", "),
        m.stiffening_energy_j,
        r.failure
            .as_ref()
            .map_or("—".to_string(), |f| f.message.clone())
    )
}

/// The case whose tank level over time is written beside the table.
const TANK_CASE: &str = "energy tank ≤ 10 mJ (with the rate limits)";

/// `STEM-tank.csv` beside the table `STEM.md`.
fn tank_file_name(out: &Path) -> String {
    let stem = out
        .file_stem()
        .map_or_else(|| "robustness".into(), |s| s.to_string_lossy().into_owned());
    format!("{stem}-tank.csv")
}

/// The tank's level and the impedance in use over time, at the trace's output times.
fn tank_csv(r: &hri_scenarios::ScenarioRun) -> String {
    let names = [
        channel::T,
        channel::TANK_J,
        channel::B_R1,
        channel::B_R2,
        channel::K_R1,
        channel::K_R2,
    ];
    let cols: Vec<Vec<f64>> = names
        .iter()
        .map(|n| r.trace.column(n).unwrap_or_default())
        .collect();
    let mut csv = format!("{}\n", names.join(","));
    for i in 0..cols[0].len() {
        let row: Vec<String> = cols
            .iter()
            .map(|c| c.get(i).map_or(String::new(), f64::to_string))
            .collect();
        let _ = writeln!(csv, "{}", row.join(","));
    }
    csv
}

/// Advances the progress bar when a run ends, however it ends.
pub(crate) struct Tick<'a>(pub(crate) &'a indicatif::ProgressBar);

impl Drop for Tick<'_> {
    fn drop(&mut self) {
        self.0.inc(1);
    }
}
