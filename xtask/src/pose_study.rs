//! The pose studies' part of the study pipeline (`cargo xtask reproduce --study panda-pose|
//! ur5-pose`, `reproduce --config` with pose scenario files, `reproduce --urdf ... --pose`;
//! beyond the paper): the position's figures of the arm studies, and the orientation's — its
//! error against κ_o, the rotational impedance, the human's torque — beside them; the table
//! and the summary with the force's and the torque's C apart.

use crate::arm_study::{self, AXES, AXIS_COLOURS};
use crate::plot::{BLACK_, BLUE_, GREEN_, ORANGE_, PURPLE_, Panel, RED_, Series, Stroke, after};
use crate::study::{
    AccuracyCheck, Figure, Report, SummaryParts, col, label, line, pairs, pts, stopped,
};
use anyhow::Result;
use hri_arm::{ArmScenarioConfig, PoseScenario};
use hri_scenarios::ScenarioRun;
use std::collections::BTreeMap;

/// `C(adaptive) / C(fixed)` of the torque of each pair whose runs both completed.
pub(crate) fn torque_ratios(
    names: &[String],
    of: impl Fn(usize) -> (f64, bool),
) -> BTreeMap<String, f64> {
    pairs(names)
        .into_iter()
        .filter_map(|(stem, f, a)| Some((stem, hri_scenarios::cost_ratio(of(a), of(f))?)))
        .collect()
}

/// A pose run's orientation figures (present on every run of a pose study).
fn orientation(m: &hri_scenarios::Metrics<6>) -> hri_scenarios::OrientationMetrics {
    m.orientation
        .expect("a pose run's metrics hold the orientation's")
}

/// The pose studies' part of the pipeline.
pub(crate) struct PoseReport;

impl Report<6> for PoseReport {
    type Study = PoseScenario;

    fn replay_scenario(
        c: &hri_arm::ArmScenarioConfig,
    ) -> Result<hri_api::Scenario, hri_api::ApiError> {
        hri_api::Scenario::of_arm(c.clone())
    }

    fn figure_plan(names: &[String]) -> Vec<(String, Figure)> {
        let mut plan = arm_study::figure_plan(names);
        for (i, n) in names.iter().enumerate() {
            for f in [Figure::OrientationError(i), Figure::RotationalImpedance(i)] {
                plan.push((f.stem(n), f));
            }
        }
        for (stem, fixed, adaptive) in pairs(names) {
            let f = Figure::TorqueComparison { fixed, adaptive };
            plan.push((f.stem(&stem), f));
        }
        plan
    }

    fn panels(
        figure: Figure,
        runs: &[ScenarioRun<6>],
        kappa: &[f64],
        settle: &[f64],
    ) -> Result<Vec<Panel<'static>>> {
        match figure {
            Figure::OrientationError(i) => orientation_error_panels(&runs[i], settle[i]),
            Figure::RotationalImpedance(i) => rotational_impedance_panels(&runs[i]),
            Figure::TorqueComparison { fixed, adaptive } => {
                torque_comparison_panels(&runs[adaptive], &runs[fixed])
            }
            other => arm_study::panels(other, runs, kappa, settle),
        }
    }

    fn print_table(
        runs: &[ScenarioRun<6>],
        kappa: &[f64],
        ratios: &BTreeMap<String, f64>,
        accuracy: &[AccuracyCheck],
    ) {
        print_table(runs, kappa, ratios, accuracy)
    }

    fn write_summary(
        p: SummaryParts<ArmScenarioConfig, 6>,
        w: &mut dyn std::io::Write,
    ) -> std::io::Result<()> {
        let names: Vec<String> = p.runs.iter().map(|r| r.name.clone()).collect();
        let torque = torque_ratios(&names, |i| {
            let r = &p.runs[i];
            (orientation(&r.metrics).cost_torque_n2m2s, r.completed)
        });
        serde_json::to_writer_pretty(&mut *w, &arm_study::Summary::of(p, Some(torque)))?;
        writeln!(w)
    }
}

fn print_table(
    runs: &[ScenarioRun<6>],
    kappa: &[f64],
    ratios: &BTreeMap<String, f64>,
    acc: &[AccuracyCheck],
) {
    let w = arm_study::name_width(runs);
    println!(
        "\n{:<w$} {:>9} {:>10} {:>12} {:>10} {:>7} {:>12} {:>12} {:>13} {:>8}",
        "scenario",
        "completed",
        "C f N²s",
        "C τ N²m²s",
        "max‖e1‖ m",
        "κ_e m",
        "max‖e1_o‖",
        "κ_o margin",
        "settled e1_o",
        "wall s"
    );
    for (r, k) in runs.iter().zip(kappa) {
        let (m, o) = (&r.metrics, orientation(&r.metrics));
        println!(
            "{:<w$} {:>9} {:>10.2} {:>12.4} {:>10.4} {:>7.3} {:>12.4} {:>12.4} {:>13.5} {:>8.3}",
            r.name,
            if r.completed() { "yes" } else { "NO" },
            m.cost_c_n2s,
            o.cost_torque_n2m2s,
            m.max_e1_m,
            k,
            o.max_e1_rad,
            o.min_barrier_margin_rad,
            o.max_e1_settled_rad,
            r.sim_wall_s
        );
    }
    arm_study::print_excursions(runs);
    let names: Vec<String> = runs.iter().map(|r| r.name.clone()).collect();
    let torque = torque_ratios(&names, |i| {
        (
            orientation(&runs[i].metrics).cost_torque_n2m2s,
            runs[i].completed(),
        )
    });
    for (stem, ratio) in ratios {
        println!("C adaptive / fixed ({stem}): force {ratio:.4}");
    }
    for (stem, ratio) in &torque {
        println!("C adaptive / fixed ({stem}): torque {ratio:.4}");
    }
    arm_study::print_accuracy(acc);
}

/// `‖e1_o‖` against the barrier κ_o (as the controller held it: `‖e1_o‖` plus its margin; none
/// under a fixed rotational impedance), and `e1_o` per axis, whole and after settling.
fn orientation_error_panels(r: &ScenarioRun<6>, settle: f64) -> Result<Vec<Panel<'static>>> {
    let t = col(r, "t")?;
    let e: Vec<Vec<f64>> = (4..=6)
        .map(|k| col(r, &format!("e1_{k}")))
        .collect::<Result<_>>()?;
    let norm: Vec<f64> = (0..t.len())
        .map(|i| e.iter().map(|c| c[i] * c[i]).sum::<f64>().sqrt())
        .collect();
    let margin = col(r, "orientation_margin")?;
    let bound: Vec<(f64, f64)> = t
        .iter()
        .zip(norm.iter().zip(&margin))
        .filter(|(_, (_, m))| m.is_finite())
        .map(|(&s, (n, m))| (s, n + m))
        .collect();
    let mut series = vec![line("‖e1_o‖", GREEN_, pts(&t, &norm))];
    if !bound.is_empty() {
        series.push(Series {
            stroke: Stroke::Dashed,
            ..line("κ_o", BLACK_, bound)
        });
    }
    let whole = Panel {
        title: format!(
            "‖e1_o‖ = ‖log(R_m Rᵀ)‖ against the barrier κ_o ({})",
            label(r)
        ),
        x_label: "time (s)",
        y_label: "‖e1_o‖ (rad)",
        series,
        equal_axes: false,
    };
    let axes = Panel {
        title: format!("e1_o per world axis ({})", label(r)),
        x_label: "time (s)",
        y_label: "e1_o (rad)",
        series: e
            .iter()
            .enumerate()
            .map(|(k, c)| {
                line(
                    ["e1_o, x", "e1_o, y", "e1_o, z"][k],
                    AXIS_COLOURS[k],
                    pts(&t, c),
                )
            })
            .collect(),
        equal_axes: false,
    };
    let settled = after(&axes, settle);
    Ok(vec![whole, axes, settled])
}

/// The rotational impedance in use per world axis: `B_r` and `K_r` of rows 4 to 6.
fn rotational_impedance_panels(r: &ScenarioRun<6>) -> Result<Vec<Panel<'static>>> {
    let t = col(r, "t")?;
    let per_axis = |name: &str, labels: [&'static str; 3]| -> Result<Vec<Series<'static>>> {
        (0..3)
            .map(|k| {
                Ok(line(
                    labels[k],
                    AXIS_COLOURS[k],
                    pts(&t, &col(r, &format!("{name}{}", k + 4))?),
                ))
            })
            .collect()
    };
    Ok(vec![
        Panel {
            title: format!("Rotational damping B_r per axis ({})", label(r)),
            x_label: "time (s)",
            y_label: "B_r (N·m·s/(rad·kg·m²))",
            series: per_axis("b_r", ["B_r, about x", "B_r, about y", "B_r, about z"])?,
            equal_axes: false,
        },
        Panel {
            title: format!("Rotational stiffness K_r per axis ({})", label(r)),
            x_label: "time (s)",
            y_label: "K_r (N·m/(rad·kg·m²))",
            series: per_axis("k_r", ["K_r, about x", "K_r, about y", "K_r, about z"])?,
            equal_axes: false,
        },
    ])
}

/// The human's torque per world axis and its norm, adaptive against fixed.
fn torque_comparison_panels(a: &ScenarioRun<6>, f: &ScenarioRun<6>) -> Result<Vec<Panel<'static>>> {
    let (ta, tf) = (col(a, "t")?, col(f, "t")?);
    let torque = |r: &ScenarioRun<6>| -> Result<Vec<Vec<f64>>> {
        (4..=6).map(|k| col(r, &format!("f_h{k}"))).collect()
    };
    let (qa, qf) = (torque(a)?, torque(f)?);
    let norm = |q: &[Vec<f64>]| -> Vec<f64> {
        (0..q[0].len())
            .map(|i| q.iter().map(|c| c[i] * c[i]).sum::<f64>().sqrt())
            .collect()
    };
    let mut out: Vec<Panel<'static>> = (0..3)
        .map(|k| Panel {
            title: format!(
                "Human torque about {}: adaptive vs fixed impedance{}",
                AXES[k],
                stopped(&[a, f])
            ),
            x_label: "time (s)",
            y_label: "τ_H (N·m)",
            series: vec![
                line("adaptive", BLUE_, pts(&ta, &qa[k])),
                line("fixed", RED_, pts(&tf, &qf[k])),
            ],
            equal_axes: false,
        })
        .collect();
    out.push(Panel {
        title: format!("‖τ_H‖: adaptive vs fixed impedance{}", stopped(&[a, f])),
        x_label: "time (s)",
        y_label: "‖τ_H‖ (N·m)",
        series: vec![
            line("adaptive", PURPLE_, pts(&ta, &norm(&qa))),
            line("fixed", ORANGE_, pts(&tf, &norm(&qf))),
        ],
        equal_axes: false,
    });
    Ok(out)
}
