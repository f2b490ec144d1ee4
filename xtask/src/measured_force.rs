//! `cargo xtask robustness`'s rows of the measured force (`[sensing]`, beyond the paper): the
//! paper's pair (fixed and adaptive) and the Panda's, each with the controller given the force
//! a wrist sensor or the momentum observer measures instead of the exact one.

use hri_arm::{ArmScenario, ArmScenarioConfig, PANDA_ADAPTIVE_TOML, PANDA_FIXED_TOML};
use hri_scenarios::sensing::{
    BiasConfig, JointFriction, JointTorqueModel, SensingConfig, WrenchSensorModel,
};
use hri_scenarios::{LoopConfig, Scenario, ScenarioRun, paper_adaptive_config, paper_fixed_config};
use hri_scenarios::{Study, StudyConfig};
use rayon::prelude::*;

/// The table's header.
pub(crate) const HEADER: &str = "| case | completed | C adaptive (N²·s) | C / C exact | C adaptive / C fixed | estimate's RMS error (N) | lag (ms) | max ‖e1‖ after 2 s (m) | barrier held | error |\n|---|---|---|---|---|---|---|---|---|---|\n";

/// A sensor zeroed at the start (the human's force is zero there), otherwise ideal; its noise
/// seeded.
fn sensor() -> WrenchSensorModel {
    WrenchSensorModel {
        seed: 7,
        ..WrenchSensorModel::ideal(BiasConfig::ZeroAt { t_s: 0.0 })
    }
}

/// The observer at gain `k` (1/s), noise-free (its noise seeded), on a plant without friction.
fn observer(k: f64) -> JointTorqueModel {
    JointTorqueModel {
        seed: 7,
        ..JointTorqueModel::with_gain(k)
    }
}

fn wrench(edit: impl Fn(&mut WrenchSensorModel)) -> SensingConfig {
    let mut s = sensor();
    edit(&mut s);
    SensingConfig::WrenchSensor(s)
}

fn torques(k: f64, edit: impl Fn(&mut JointTorqueModel)) -> SensingConfig {
    let mut o = observer(k);
    edit(&mut o);
    SensingConfig::JointTorques(o)
}

fn friction(viscous: f64, coulomb: f64) -> Option<JointFriction> {
    Some(JointFriction {
        viscous_n_m_s_per_rad: viscous,
        coulomb_n_m: coulomb,
        smoothing_rad_s: 0.01,
    })
}

/// A 1 kg tool, its centre of mass 5 cm out along the sensor's axis.
fn tool(s: &mut WrenchSensorModel, believed: Option<f64>) {
    s.tool_mass_kg = 1.0;
    s.tool_com_m = [0.0, 0.0, 0.05];
    s.believed_tool_mass_kg = believed;
}

/// One row's scenario: what the controller is given, and the plant's unmodelled friction (its
/// reference is the exact force on the same plant).
pub(crate) struct Case {
    name: &'static str,
    sensing: SensingConfig,
    friction: Option<JointFriction>,
}

fn cases(list: Vec<(&'static str, SensingConfig)>) -> Vec<Case> {
    list.into_iter()
        .map(|(name, sensing)| Case {
            name,
            sensing,
            friction: None,
        })
        .collect()
}

/// The exact force and the observer on a plant with friction `(b, f_c)`.
fn with_friction(cs: &mut Vec<Case>, names: [&'static str; 2], (b, f_c): (f64, f64)) {
    for (name, sensing) in [
        (names[0], SensingConfig::Exact),
        (names[1], torques(50.0, |_| {})),
    ] {
        cs.push(Case {
            name,
            sensing,
            friction: friction(b, f_c),
        });
    }
}

/// The planar cases: the first is the exact force, the reference of the rest on its plant.
pub(crate) fn planar_cases() -> Vec<Case> {
    let mut cs = cases(vec![
        ("exact force (1 kHz)", SensingConfig::Exact),
        ("wrist sensor, zeroed at t = 0, ideal", wrench(|_| {})),
        (
            "wrist sensor, noise σ = 0.5 N",
            wrench(|s| s.noise_sd_n = 0.5),
        ),
        (
            "wrist sensor, noise σ = 2 N",
            wrench(|s| s.noise_sd_n = 2.0),
        ),
        (
            "wrist sensor, noise σ = 2 N, low-pass 20 Hz",
            wrench(|s| {
                s.noise_sd_n = 2.0;
                s.cutoff_hz = Some(20.0);
            }),
        ),
        (
            "wrist sensor, low-pass 5 Hz",
            wrench(|s| s.cutoff_hz = Some(5.0)),
        ),
        ("wrist sensor, 1 kg tool known", wrench(|s| tool(s, None))),
        (
            "wrist sensor, 1 kg tool believed 0.8 kg (−20 %)",
            wrench(|s| tool(s, Some(0.8))),
        ),
        (
            "wrist sensor, 1 kg tool believed 1.2 kg (+20 %)",
            wrench(|s| tool(s, Some(1.2))),
        ),
        (
            "wrist sensor, bias drift 0.05 N/s per axis",
            wrench(|s| s.bias_drift_n_nm_per_s = [0.05, 0.05, 0.05, 0.0, 0.0, 0.0]),
        ),
        (
            "wrist sensor, noise σ = 0.5 N, dead-band 1 N",
            wrench(|s| {
                s.noise_sd_n = 0.5;
                s.dead_band_n = 1.0;
            }),
        ),
        ("joint torques, K_O = 10/s", torques(10.0, |_| {})),
        ("joint torques, K_O = 50/s", torques(50.0, |_| {})),
        ("joint torques, K_O = 200/s", torques(200.0, |_| {})),
        (
            "joint torques, K_O = 50/s, torque noise σ = 0.1 N·m",
            torques(50.0, |o| o.torque_noise_sd_n_m = 0.1),
        ),
        (
            "joint torques, K_O = 50/s, torque noise σ = 1 N·m",
            torques(50.0, |o| o.torque_noise_sd_n_m = 1.0),
        ),
    ]);
    with_friction(
        &mut cs,
        [
            "exact force, joint friction 0.5 N·m·s/rad + 0.5 N·m",
            "joint torques, K_O = 50/s, the same friction",
        ],
        (0.5, 0.5),
    );
    with_friction(
        &mut cs,
        [
            "exact force, joint friction 2 N·m·s/rad + 2 N·m",
            "joint torques, K_O = 50/s, the same friction",
        ],
        (2.0, 2.0),
    );
    cs
}

/// The Panda's cases (20 s).
pub(crate) fn arm_cases() -> Vec<Case> {
    let mut cs = cases(vec![
        ("Panda, exact force (1 kHz)", SensingConfig::Exact),
        (
            "Panda, wrist sensor, 0.7 kg tool known, noise σ = 0.5 N, low-pass 20 Hz",
            wrench(|s| {
                s.tool_mass_kg = 0.7;
                s.tool_com_m = [0.0, 0.0, 0.06];
                s.noise_sd_n = 0.5;
                s.cutoff_hz = Some(20.0);
            }),
        ),
        (
            "Panda, wrist sensor, 0.7 kg tool believed 0.84 kg (+20 %)",
            wrench(|s| {
                s.tool_mass_kg = 0.7;
                s.tool_com_m = [0.0, 0.0, 0.06];
                s.believed_tool_mass_kg = Some(0.84);
            }),
        ),
        ("Panda, joint torques, K_O = 50/s", torques(50.0, |_| {})),
        (
            "Panda, joint torques, K_O = 50/s, torque noise σ = 0.1 N·m",
            torques(50.0, |o| o.torque_noise_sd_n_m = 0.1),
        ),
    ]);
    with_friction(
        &mut cs,
        [
            "Panda, exact force, joint friction 0.2 N·m·s/rad + 0.2 N·m",
            "Panda, joint torques, K_O = 50/s, the same friction",
        ],
        (0.2, 0.2),
    );
    cs
}

/// A case's pair of runs (fixed, adaptive).
type Pair<const M: usize> = (ScenarioRun<M>, ScenarioRun<M>);

/// The planar pair of a case, sampled at 1 kHz.
fn planar_pair(case: &Case) -> Result<Pair<2>, String> {
    let run = |mut c: hri_scenarios::ScenarioConfig| {
        c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
        c.sensing = case.sensing;
        c.robot.joint_friction = case.friction;
        Scenario::new(c).map(|s| s.run()).map_err(|e| e.to_string())
    };
    Ok((run(paper_fixed_config())?, run(paper_adaptive_config())?))
}

/// The Panda's pair of a case, sampled at 1 kHz over 20 s.
fn arm_pair(case: &Case) -> Result<Pair<3>, String> {
    let run = |text: &str| {
        let mut c = ArmScenarioConfig::from_toml(text).map_err(|e| e.to_string())?;
        c.time.t_final_s = 20.0;
        c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
        c.sensing = case.sensing;
        c.robot.joint_friction = case.friction;
        ArmScenario::new(c)
            .map(|s| s.run())
            .map_err(|e| e.to_string())
    };
    Ok((run(PANDA_FIXED_TOML)?, run(PANDA_ADAPTIVE_TOML)?))
}

/// The rows of `cases`, run in parallel by `pair`, each against the exact force's run on the
/// same plant (the case with the same friction and the exact force).
pub(crate) fn rows<const M: usize>(
    cases: &[Case],
    pair: fn(&Case) -> Result<Pair<M>, String>,
    kappa_e_m: f64,
) -> Vec<String> {
    let pairs: Vec<_> = cases.par_iter().map(pair).collect();
    let exact = |friction: &Option<JointFriction>| {
        cases
            .iter()
            .zip(&pairs)
            .find(|(c, _)| c.sensing.is_exact() && c.friction == *friction)
            .and_then(|(_, p)| p.as_ref().ok())
            .map(|(_, a)| a.metrics.cost_c_n2s)
    };
    cases
        .iter()
        .zip(&pairs)
        .map(|(c, p)| match p {
            Err(e) => format!("| {} | invalid | — | — | — | — | — | — | — | {e} |", c.name),
            Ok(p) => row(c.name, p, exact(&c.friction), kappa_e_m),
        })
        .collect()
}

/// One row: the adaptive case's completion, C (of the true force) against the exact force's
/// and the fixed case's, the estimate's figures, the settled error, the barrier.
fn row<const M: usize>(
    name: &str,
    (fixed, adaptive): &Pair<M>,
    exact: Option<f64>,
    kappa: f64,
) -> String {
    let m = &adaptive.metrics;
    let both = fixed.completed() && adaptive.completed();
    let est = m.sensing;
    let held = m.min_barrier_margin_m > 0.0 && adaptive.completed();
    let fault = [fixed, adaptive]
        .iter()
        .find_map(|r| {
            r.failure
                .as_ref()
                .map(|f| format!("{}: {}", r.name, f.message))
        })
        .unwrap_or_else(|| "—".into());
    format!(
        "| {name} | {} | {:.1} | {} | {} | {} | {} | {:.4} | {} (κ_e = {kappa} m) | {fault} |",
        if both { "yes" } else { "**no**" },
        m.cost_c_n2s,
        exact.map_or("—".into(), |e| format!("{:.3}", m.cost_c_n2s / e)),
        if both {
            format!("{:.3}", m.cost_c_n2s / fixed.metrics.cost_c_n2s)
        } else {
            "—".into()
        },
        est.map_or("0 (exact)".into(), |s| format!("{:.3}", s.rms_error_n)),
        est.map_or("—".into(), |s| format!("{:.1}", 1e3 * s.lag_s)),
        m.max_e1_settled_m,
        if held { "yes" } else { "**no**" },
    )
}

/// Both tables' rows: the planar pair's and the Panda's.
pub(crate) fn tables() -> (Vec<String>, Vec<String>) {
    let start = std::time::Instant::now();
    let planar = rows(
        &planar_cases(),
        planar_pair,
        paper_adaptive_config().inner.kappa_e_m,
    );
    // The shipped file is parsed by hri-arm's tests: cannot fail.
    let kappa = ArmScenarioConfig::from_toml(PANDA_ADAPTIVE_TOML)
        .expect("the shipped Panda scenario parses")
        .inner
        .kappa_e_m;
    let arm = rows(&arm_cases(), arm_pair, kappa);
    println!(
        "{} measured-force cases (fixed and adaptive each) in {:.1} s",
        planar.len() + arm.len(),
        start.elapsed().as_secs_f64()
    );
    (planar, arm)
}

/// A run whose controller was given a measured force (`[sensing]`), beside the same scenario
/// with the exact force: what measuring the force cost the human.
#[derive(Debug, Clone, serde::Serialize)]
pub(crate) struct SensingCheck {
    pub(crate) scenario: String,
    pub(crate) kind: hri_scenarios::sensing::SensingKind,
    /// `C` of the true force with the measured force given to the controller (N²·s).
    pub(crate) cost_c_n2s: f64,
    /// `C` of the same scenario with the exact force (N²·s).
    pub(crate) cost_c_exact_n2s: f64,
    /// Their ratio, when both runs completed.
    pub(crate) ratio_over_exact: Option<f64>,
    /// The estimate's figures over the measured run.
    pub(crate) estimate: Option<hri_scenarios::sensing::SensingMetrics>,
}

/// The exact-force run of each scenario whose `[sensing]` is not the exact force, in parallel.
pub(crate) fn checks<S: Study<M>, const M: usize>(
    configs: &[S::Config],
    runs: &[ScenarioRun<M>],
) -> anyhow::Result<Vec<SensingCheck>> {
    use anyhow::Context;
    configs
        .par_iter()
        .zip(runs)
        .filter(|(c, _)| !c.sensing().is_exact())
        .map(|(c, r)| {
            let mut exact = c.clone();
            *exact.sensing_mut() = SensingConfig::Exact;
            let e = S::new(exact)
                .with_context(|| format!("the exact-force run of `{}`", c.name()))?
                .run();
            Ok(SensingCheck {
                scenario: c.name().to_string(),
                kind: c.sensing().kind(),
                cost_c_n2s: r.metrics.cost_c_n2s,
                cost_c_exact_n2s: e.metrics.cost_c_n2s,
                ratio_over_exact: hri_scenarios::cost_ratio(
                    (r.metrics.cost_c_n2s, r.completed()),
                    (e.metrics.cost_c_n2s, e.completed()),
                ),
                estimate: r.metrics.sensing,
            })
        })
        .collect()
}

/// The checks in words, after the table.
pub(crate) fn print(checks: &[SensingCheck]) {
    for c in checks {
        let ratio = c
            .ratio_over_exact
            .map_or("not given: a run stopped early".into(), |q| {
                format!("{q:.4}")
            });
        let est = c.estimate.map_or(String::new(), |s| {
            format!(
                "; the estimate's RMS error {:.3} N (the force's RMS {:.3} N), lag {:.1} ms",
                s.rms_error_n,
                s.rms_force_n,
                1e3 * s.lag_s
            )
        });
        println!(
            "measured force ({}, {}): C = {:.4} N²·s, with the exact force {:.4} N²·s, ratio {ratio}{est}",
            c.scenario,
            c.kind.name(),
            c.cost_c_n2s,
            c.cost_c_exact_n2s
        );
    }
}
