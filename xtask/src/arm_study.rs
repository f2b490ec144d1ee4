//! The arm studies' part of the study pipeline (`cargo xtask reproduce --study panda|ur5`,
//! `reproduce --config` with arm scenario files; beyond the paper): the figures of a run in
//! 3-D, the table's columns, the summary's fields.

use crate::plot::{BLACK_, BLUE_, GREEN_, ORANGE_, PURPLE_, Panel, RED_, Series, Stroke, after};
use crate::study::{
    AccuracyCheck, Figure, Report, SummaryParts, col, label, line, pairs, pts, stopped,
};
use anyhow::Result;
use hri_arm::{ArmScenario, ArmScenarioConfig, BundledArm};
use hri_scenarios::{RunSummary, ScenarioRun};
use serde::Serialize;
use std::collections::BTreeMap;

/// The shipped study of an arm, `[fixed, adaptive]`, with its source for messages; `pose`:
/// its pose study.
pub fn study(arm: BundledArm, pose: bool) -> Vec<(ArmScenarioConfig, String)> {
    let (pair, what) = if pose {
        (arm.pose_study(), "pose study")
    } else {
        (arm.study(), "study")
    };
    pair.into_iter()
        .map(|c| (c, format!("the {} {what}", arm.name())))
        .collect()
}

/// An arm study's `summary.json` (the tool point's, `M = 3`, or the whole pose's, `M = 6`).
#[derive(Serialize)]
pub(crate) struct Summary<const M: usize> {
    pub(crate) runs: Vec<RunSummary<M>>,
    /// `C(adaptive) / C(fixed)` of each pair `<stem>-adaptive` / `<stem>-fixed`, by stem (the
    /// force's on a pose study).
    pub(crate) ratio_adaptive_over_fixed: BTreeMap<String, f64>,
    /// A pose study's ratio of the torque's C, by stem.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) ratio_torque_adaptive_over_fixed: Option<BTreeMap<String, f64>>,
    /// The pairs whose ratio is not given (a run stopped at a fault), with why.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub(crate) ratio_withheld: BTreeMap<String, String>,
    pub(crate) accuracy_check: Vec<AccuracyCheck>,
    /// Each measured-force run beside its exact-force run (absent without `[sensing]`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub(crate) sensing_check: Vec<crate::measured_force::SensingCheck>,
    pub(crate) overrides: BTreeMap<String, serde_json::Value>,
    pub(crate) scenarios: Vec<ArmScenarioConfig>,
}

impl<const M: usize> Summary<M> {
    /// Of the pipeline's parts, with a pose study's torque ratios.
    pub(crate) fn of(
        p: SummaryParts<ArmScenarioConfig, M>,
        torque: Option<BTreeMap<String, f64>>,
    ) -> Self {
        Self {
            runs: p.runs,
            ratio_adaptive_over_fixed: p.ratios,
            ratio_torque_adaptive_over_fixed: torque,
            ratio_withheld: p.ratios_withheld,
            accuracy_check: p.accuracy,
            sensing_check: p.sensing,
            overrides: p.overrides,
            scenarios: p.scenarios,
        }
    }
}

/// The arm studies' part of the pipeline.
pub(crate) struct ArmReport;

/// The figures of the tool point's study of runs with these names (the pose study's position
/// figures too).
pub(crate) fn figure_plan(names: &[String]) -> Vec<(String, Figure)> {
    let mut plan = Vec::new();
    for (i, n) in names.iter().enumerate() {
        for f in [
            Figure::Path(i),
            Figure::Positions(i),
            Figure::ModelError(i),
            Figure::Impedance(i),
        ] {
            plan.push((f.stem(n), f));
        }
    }
    for (stem, fixed, adaptive) in pairs(names) {
        let f = Figure::Comparison { fixed, adaptive };
        plan.push((f.stem(&stem), f));
    }
    plan
}

impl Report<3> for ArmReport {
    type Study = ArmScenario;

    fn replay_scenario(
        c: &hri_arm::ArmScenarioConfig,
    ) -> Result<hri_api::Scenario, hri_api::ApiError> {
        hri_api::Scenario::of_arm(c.clone())
    }

    fn figure_plan(names: &[String]) -> Vec<(String, Figure)> {
        figure_plan(names)
    }

    fn panels(
        figure: Figure,
        runs: &[ScenarioRun<3>],
        kappa: &[f64],
        settle: &[f64],
    ) -> Result<Vec<Panel<'static>>> {
        panels(figure, runs, kappa, settle)
    }

    fn print_table(
        runs: &[ScenarioRun<3>],
        kappa: &[f64],
        ratios: &BTreeMap<String, f64>,
        accuracy: &[AccuracyCheck],
    ) {
        print_table(runs, kappa, ratios, accuracy)
    }

    fn write_summary(
        p: SummaryParts<ArmScenarioConfig, 3>,
        w: &mut dyn std::io::Write,
    ) -> std::io::Result<()> {
        serde_json::to_writer_pretty(&mut *w, &Summary::of(p, None))?;
        writeln!(w)
    }
}

fn print_table(
    runs: &[ScenarioRun<3>],
    kappa: &[f64],
    ratios: &BTreeMap<String, f64>,
    acc: &[AccuracyCheck],
) {
    let w = name_width(runs);
    println!(
        "\n{:<w$} {:>9} {:>12} {:>11} {:>8} {:>13} {:>10} {:>11} {:>9}",
        "scenario",
        "completed",
        "C (N²s)",
        "max‖e1‖ m",
        "κ_e m",
        "settled ‖e1‖",
        "peak ‖τ‖ N",
        "over limits",
        "wall s"
    );
    for (r, k) in runs.iter().zip(kappa) {
        let m = &r.metrics;
        let over = r.limit_excursions().len();
        println!(
            "{:<w$} {:>9} {:>12.2} {:>11.4} {:>8.3} {:>13.5} {:>10.1} {:>11} {:>9.3}",
            r.name,
            if r.completed() { "yes" } else { "NO" },
            m.cost_c_n2s,
            m.max_e1_m,
            k,
            m.max_e1_settled_m,
            m.peak_tau_n,
            if over == 0 {
                "-".to_string()
            } else {
                over.to_string()
            },
            r.sim_wall_s
        );
    }
    print_excursions(runs);
    for (stem, ratio) in ratios {
        println!("C adaptive / fixed ({stem}): {ratio:.4}");
    }
    print_accuracy(acc);
}

/// The name column as wide as the longest name (a derived study's names are the robot's).
pub(crate) fn name_width<const M: usize>(runs: &[ScenarioRun<M>]) -> usize {
    runs.iter()
        .map(|r| r.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(16)
}

/// Each run's excursions over its description's limits, and what to do about them.
pub(crate) fn print_excursions<const M: usize>(runs: &[ScenarioRun<M>]) {
    let mut over = false;
    for r in runs {
        for e in r.limit_excursions() {
            println!("`{}`: {e}", r.name);
            over = true;
        }
    }
    if over {
        println!(
            "  (the run went on past its description's limits: slow the path \
             (desired.angular_rate_rad_s), soften the gains, hold the effort with robot.drive, \
             or set robot.speed_effort_limits = \"stop\" to stop at the first excursion)"
        );
    }
}

/// Each DOPRI5 check's line: the force's C by both integrators, and a pose run's torque's.
pub(crate) fn print_accuracy(acc: &[AccuracyCheck]) {
    for a in acc {
        if let Some(line) = a.failure_line() {
            println!("{line}");
            continue;
        }
        println!(
            "accuracy `{}`: RK4 C = {:.6}, DOPRI5 C = {:.6}, relative difference {:.2e}",
            a.scenario, a.cost_c_rk4, a.cost_c_dopri5, a.rel_diff
        );
        if let Some(t) = &a.torque {
            println!(
                "accuracy `{}`: RK4 C of the torque = {:.6}, DOPRI5 = {:.6}, relative difference {:.2e}",
                a.scenario, t.cost_torque_rk4, t.cost_torque_dopri5, t.rel_diff
            );
        }
    }
}

pub(crate) const AXES: [&str; 3] = ["x", "y", "z"];
pub(crate) const AXIS_COLOURS: [plotters::style::RGBColor; 3] = [BLUE_, RED_, GREEN_];

pub(crate) fn panels<const M: usize>(
    figure: Figure,
    runs: &[ScenarioRun<M>],
    kappa: &[f64],
    settle: &[f64],
) -> Result<Vec<Panel<'static>>> {
    match figure {
        Figure::Path(i) => path_panels(&runs[i]),
        Figure::Positions(i) => position_panels(&runs[i]),
        Figure::ModelError(i) => model_error_panels(&runs[i], kappa[i], settle[i]),
        Figure::Impedance(i) => impedance_panels(&runs[i]),
        Figure::Comparison { fixed, adaptive } => comparison_panels(&runs[adaptive], &runs[fixed]),
        Figure::Velocities(_)
        | Figure::Force(_)
        | Figure::FixedTracking(_)
        | Figure::OrientationError(_)
        | Figure::RotationalImpedance(_)
        | Figure::TorqueComparison { .. } => {
            anyhow::bail!("the 3-D report draws no `{}` figure", figure.what())
        }
    }
}

/// The path's three projections: plan dashed black, tool solid red.
pub(crate) fn path_panels<const M: usize>(r: &ScenarioRun<M>) -> Result<Vec<Panel<'static>>> {
    [(0, 1), (0, 2), (1, 2)]
        .into_iter()
        .map(|(a, b)| {
            let (ka, kb) = (a + 1, b + 1);
            Ok(Panel {
                title: format!(
                    "Tool path, {}-{} projection ({})",
                    AXES[a],
                    AXES[b],
                    label(r)
                ),
                x_label: ["x (m)", "y (m)", "z (m)"][a],
                y_label: ["x (m)", "y (m)", "z (m)"][b],
                series: vec![
                    Series {
                        stroke: Stroke::Dashed,
                        ..line(
                            "desired x_d",
                            BLACK_,
                            pts(&col(r, &format!("x_d{ka}"))?, &col(r, &format!("x_d{kb}"))?),
                        )
                    },
                    line(
                        "actual x",
                        RED_,
                        pts(&col(r, &format!("x{ka}"))?, &col(r, &format!("x{kb}"))?),
                    ),
                ],
                equal_axes: true,
            })
        })
        .collect::<Result<_>>()
}

/// Each axis's position: the plan, the tool and the reference.
pub(crate) fn position_panels<const M: usize>(r: &ScenarioRun<M>) -> Result<Vec<Panel<'static>>> {
    let t = col(r, "t")?;
    (1..=3)
        .map(|k| {
            Ok(Panel {
                title: format!("Position, {} ({})", AXES[k - 1], label(r)),
                x_label: "time (s)",
                y_label: "position (m)",
                series: vec![
                    Series {
                        stroke: Stroke::Dashed,
                        ..line("desired x_d", BLACK_, pts(&t, &col(r, &format!("x_d{k}"))?))
                    },
                    line("actual x", RED_, pts(&t, &col(r, &format!("x{k}"))?)),
                    Series {
                        stroke: Stroke::Dotted,
                        ..line(
                            "reference x_m",
                            BLUE_,
                            pts(&t, &col(r, &format!("x_m{k}"))?),
                        )
                    },
                ],
                equal_axes: false,
            })
        })
        .collect::<Result<_>>()
}

/// `‖e1‖` against the barrier, and `e1` per axis, whole and after settling.
pub(crate) fn model_error_panels<const M: usize>(
    r: &ScenarioRun<M>,
    kappa: f64,
    settle: f64,
) -> Result<Vec<Panel<'static>>> {
    let t = col(r, "t")?;
    let bound: Vec<(f64, f64)> = t.iter().map(|&s| (s, kappa)).collect();
    let whole = Panel {
        title: format!("‖e1‖ = ‖x_m − x‖ against the barrier κ_e ({})", label(r)),
        x_label: "time (s)",
        y_label: "‖e1‖ (m)",
        series: vec![
            line("‖e1‖", GREEN_, pts(&t, &col(r, "e1_norm")?)),
            Series {
                stroke: Stroke::Dashed,
                ..line("κ_e", BLACK_, bound)
            },
        ],
        equal_axes: false,
    };
    let axes = Panel {
        title: format!("e1 per axis ({})", label(r)),
        x_label: "time (s)",
        y_label: "e1 (m)",
        series: (1..=3)
            .map(|k| {
                Ok(line(
                    ["e1, x", "e1, y", "e1, z"][k - 1],
                    AXIS_COLOURS[k - 1],
                    pts(&t, &col(r, &format!("e1_{k}"))?),
                ))
            })
            .collect::<Result<_>>()?,
        equal_axes: false,
    };
    let settled = after(&axes, settle);
    Ok(vec![whole, axes, settled])
}

/// The impedance in use per axis: `B_r` and `K_r`.
pub(crate) fn impedance_panels<const M: usize>(r: &ScenarioRun<M>) -> Result<Vec<Panel<'static>>> {
    let t = col(r, "t")?;
    let per_axis = |name: &str, labels: [&'static str; 3]| -> Result<Vec<Series<'static>>> {
        (1..=3)
            .map(|k| {
                Ok(line(
                    labels[k - 1],
                    AXIS_COLOURS[k - 1],
                    pts(&t, &col(r, &format!("{name}{k}"))?),
                ))
            })
            .collect()
    };
    Ok(vec![
        Panel {
            title: format!("Damping B_r per axis ({})", label(r)),
            x_label: "time (s)",
            y_label: "B_r (N·s/(m·kg))",
            series: per_axis("b_r", ["B_r, x", "B_r, y", "B_r, z"])?,
            equal_axes: false,
        },
        Panel {
            title: format!("Stiffness K_r = (B_r/2)² per axis ({})", label(r)),
            x_label: "time (s)",
            y_label: "K_r (N/(m·kg))",
            series: per_axis("k_r", ["K_r, x", "K_r, y", "K_r, z"])?,
            equal_axes: false,
        },
    ])
}

/// The human's force per axis and its norm, adaptive against fixed.
pub(crate) fn comparison_panels<const M: usize>(
    a: &ScenarioRun<M>,
    f: &ScenarioRun<M>,
) -> Result<Vec<Panel<'static>>> {
    let (ta, tf) = (col(a, "t")?, col(f, "t")?);
    let mut out: Vec<Panel<'static>> = (1..=3)
        .map(|k| {
            let name = format!("f_h{k}");
            Ok(Panel {
                title: format!(
                    "Interaction force, {}: adaptive vs fixed impedance{}",
                    AXES[k - 1],
                    stopped(&[a, f])
                ),
                x_label: "time (s)",
                y_label: "f_H (N)",
                series: vec![
                    line("adaptive", BLUE_, pts(&ta, &col(a, &name)?)),
                    line("fixed", RED_, pts(&tf, &col(f, &name)?)),
                ],
                equal_axes: false,
            })
        })
        .collect::<Result<_>>()?;
    out.push(Panel {
        title: format!("‖f_H‖: adaptive vs fixed impedance{}", stopped(&[a, f])),
        x_label: "time (s)",
        y_label: "‖f_H‖ (N)",
        series: vec![
            line("adaptive", PURPLE_, pts(&ta, &col(a, "f_h_norm")?)),
            line("fixed", ORANGE_, pts(&tf, &col(f, "f_h_norm")?)),
        ],
        equal_axes: false,
    });
    Ok(out)
}
