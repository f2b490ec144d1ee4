//! `cargo xtask reproduce --study panda|ur5` and `reproduce --config` with arm scenario files:
//! the paper's scheme on a serial arm in 3-D (beyond the paper), fixed against adaptive
//! impedance. Table, a CSV trace of every channel per run, `summary.json`, figures.

use crate::plot::{
    self, BLACK_, BLUE_, GREEN_, ORANGE_, PURPLE_, Panel, RED_, Series, Stroke, after,
};
use crate::study::{AccuracyCheck, DOPRI5_CHECK, apply_times, label, stopped, write_traces};
use anyhow::{Context, Result, bail};
use hri_arm::{ArmScenario, ArmScenarioConfig, BundledArm};
use hri_output::RunOutputs;
use hri_scenarios::{IntegratorConfig, RunSummary, ScenarioRun};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What the planar `reproduce` hands over: the scenarios and the command line's changes.
pub struct Request {
    /// Output folder.
    pub out: PathBuf,
    /// The scenarios with where each came from.
    pub configs: Vec<(ArmScenarioConfig, String)>,
    /// The files read (none may be written).
    pub inputs: Vec<PathBuf>,
    /// `--t-final`.
    pub t_final: Option<f64>,
    /// `--dt`.
    pub dt: Option<f64>,
    /// `--set`, parsed.
    pub set: Vec<(String, toml::Value)>,
    /// Skip the DOPRI5 check.
    pub no_accuracy_check: bool,
    /// Skip the figures.
    pub no_plots: bool,
}

/// The shipped study of an arm, `[fixed, adaptive]`, with its source for messages.
pub fn study(arm: BundledArm) -> Vec<(ArmScenarioConfig, String)> {
    arm.study()
        .into_iter()
        .map(|c| (c, format!("the {} study", arm.name())))
        .collect()
}

#[derive(Serialize)]
struct Summary {
    runs: Vec<RunSummary<3>>,
    /// `C(adaptive) / C(fixed)` of each pair `<stem>-adaptive` / `<stem>-fixed`, by stem.
    ratio_adaptive_over_fixed: BTreeMap<String, f64>,
    accuracy_check: Vec<AccuracyCheck>,
    overrides: BTreeMap<String, serde_json::Value>,
    scenarios: Vec<ArmScenarioConfig>,
}

fn apply(c: &mut ArmScenarioConfig, req: &Request) -> Result<Vec<(String, f64)>> {
    let also = apply_times(&c.name, &mut c.time, &mut c.simulation, req.t_final, req.dt)?;
    for (path, value) in &req.set {
        *c = c
            .with_value(path, value.clone())
            .with_context(|| format!("--set {path}: scenario `{}`", c.name))?;
    }
    Ok(also)
}

/// The pairs `<stem>-fixed` / `<stem>-adaptive` among the names, as `(stem, fixed, adaptive)`.
fn pairs(names: &[String]) -> Vec<(String, usize, usize)> {
    names
        .iter()
        .enumerate()
        .filter_map(|(a, n)| {
            let stem = n.strip_suffix("-adaptive")?;
            let f = names.iter().position(|m| *m == format!("{stem}-fixed"))?;
            Some((stem.to_string(), f, a))
        })
        .collect()
}

/// The figures of the runs, `(file stem, what)`, known before the runs.
#[derive(Debug, Clone, Copy)]
enum Figure {
    Path(usize),
    Positions(usize),
    ModelError(usize),
    Impedance(usize),
    Comparison { fixed: usize, adaptive: usize },
}

fn figure_plan(names: &[String]) -> Vec<(String, Figure)> {
    let mut plan = Vec::new();
    for (i, n) in names.iter().enumerate() {
        plan.push((format!("{n}_path"), Figure::Path(i)));
        plan.push((format!("{n}_positions"), Figure::Positions(i)));
        plan.push((format!("{n}_model_error"), Figure::ModelError(i)));
        plan.push((format!("{n}_impedance"), Figure::Impedance(i)));
    }
    for (stem, fixed, adaptive) in pairs(names) {
        plan.push((
            format!("{stem}_force_comparison"),
            Figure::Comparison { fixed, adaptive },
        ));
    }
    plan
}

/// Run, print, write; `Ok(false)` when a run failed.
pub fn run(req: Request) -> Result<bool> {
    let mut configs = Vec::new();
    let mut also_changed = BTreeMap::new();
    for (mut c, from) in req.configs.clone() {
        for (path, value) in apply(&mut c, &req)? {
            println!(
                "note: scenario `{}`: {path} lowered to {value} s, below --t-final",
                c.name
            );
            also_changed.insert(format!("{}: {path}", c.name), value);
        }
        configs.push((c, from));
    }
    let scenarios = configs
        .iter()
        .map(|(c, from)| {
            ArmScenario::new(c.clone()).with_context(|| format!("scenario `{}` ({from})", c.name))
        })
        .collect::<Result<Vec<_>>>()?;
    let names: Vec<String> = configs.iter().map(|(c, _)| c.name.clone()).collect();
    for (i, n) in names.iter().enumerate() {
        if let Some(j) = names[..i].iter().position(|m| m.eq_ignore_ascii_case(n)) {
            bail!(
                "two scenarios are named `{n}` ({} and {}): their outputs would overwrite each \
                 other; give each scenario its own `name`",
                configs[j].1,
                configs[i].1
            );
        }
    }
    let plan = if req.no_plots {
        Vec::new()
    } else {
        figure_plan(&names)
    };
    let mut planned: Vec<String> = names
        .iter()
        .flat_map(|n| hri_scenarios::trace_file_names(n))
        .collect();
    planned.push("summary.json".into());
    for (stem, _) in &plan {
        planned.push(format!("{stem}.png"));
        planned.push(format!("{stem}.svg"));
    }
    let planned: Vec<&str> = planned.iter().map(String::as_str).collect();
    let inputs: Vec<&Path> = req.inputs.iter().map(PathBuf::as_path).collect();
    let outputs = RunOutputs::begin_reading(&req.out, crate::MANIFEST, &planned, &inputs)?;

    // One after the other, so that each run's wall time is its own.
    let runs: Vec<ScenarioRun<3>> = scenarios.iter().map(ArmScenario::run).collect();
    let accuracy = if req.no_accuracy_check {
        Vec::new()
    } else {
        configs
            .par_iter()
            .zip(&runs)
            .filter(|((c, _), _)| matches!(c.simulation.integrator, IntegratorConfig::Rk4 { .. }))
            .map(|((c, _), r)| {
                let mut d = c.clone();
                d.simulation.integrator = DOPRI5_CHECK;
                let d = ArmScenario::new(d)
                    .with_context(|| format!("the DOPRI5 accuracy check of `{}`", c.name))?
                    .run();
                Ok(AccuracyCheck::of(r, &d))
            })
            .collect::<Result<Vec<_>>>()?
    };
    let ok = write_traces(&outputs, &runs)?;
    let ratios: BTreeMap<String, f64> = pairs(&names)
        .into_iter()
        .map(|(stem, f, a)| {
            (
                stem,
                runs[a].metrics.cost_c_n2s / runs[f].metrics.cost_c_n2s,
            )
        })
        .collect();
    let kappa: Vec<f64> = scenarios.iter().map(ArmScenario::kappa_e_m).collect();
    print_table(&runs, &kappa, &ratios, &accuracy);
    let mut overrides = BTreeMap::new();
    if let Some(t) = req.t_final {
        overrides.insert("t_final_s".to_string(), t.into());
    }
    if let Some(dt) = req.dt {
        overrides.insert("dt_s".to_string(), dt.into());
    }
    for (path, value) in &req.set {
        overrides.insert(path.clone(), serde_json::to_value(value)?);
    }
    for (what, value) in also_changed {
        overrides.insert(what, value.into());
    }
    let settle: Vec<f64> = configs.iter().map(|(c, _)| c.time.settle_time_s).collect();
    let summary = Summary {
        runs: runs.iter().map(RunSummary::from).collect(),
        ratio_adaptive_over_fixed: ratios,
        accuracy_check: accuracy,
        overrides,
        scenarios: configs.into_iter().map(|(c, _)| c).collect(),
    };
    outputs.write("summary.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &summary)?;
        writeln!(w)
    })?;
    plan.par_iter()
        .map(|(stem, figure)| {
            plot::figure(&outputs, stem, &panels(*figure, &runs, &kappa, &settle)?)
        })
        .collect::<Result<Vec<()>>>()?;
    let files = outputs.files().len();
    let manifest = outputs.finish("xtask reproduce", crate::VERSION)?;
    println!(
        "\nwrote {files} files into {}, listed with their checksums in {}",
        req.out.display(),
        manifest.display()
    );
    Ok(ok)
}

fn print_table(
    runs: &[ScenarioRun<3>],
    kappa: &[f64],
    ratios: &BTreeMap<String, f64>,
    acc: &[AccuracyCheck],
) {
    println!(
        "\n{:<16} {:>9} {:>12} {:>11} {:>8} {:>13} {:>10} {:>9}",
        "scenario",
        "completed",
        "C (N²s)",
        "max‖e1‖ m",
        "κ_e m",
        "settled ‖e1‖",
        "peak ‖τ‖ N",
        "wall s"
    );
    for (r, k) in runs.iter().zip(kappa) {
        let m = &r.metrics;
        println!(
            "{:<16} {:>9} {:>12.2} {:>11.4} {:>8.3} {:>13.5} {:>10.1} {:>9.3}",
            r.name,
            if r.completed() { "yes" } else { "NO" },
            m.cost_c_n2s,
            m.max_e1_m,
            k,
            m.max_e1_settled_m,
            m.peak_tau_n,
            r.sim_wall_s
        );
    }
    for (stem, ratio) in ratios {
        println!("C adaptive / fixed ({stem}): {ratio:.4}");
    }
    for a in acc {
        println!(
            "accuracy `{}`: RK4 C = {:.6}, DOPRI5 C = {:.6}, relative difference {:.2e}",
            a.scenario, a.cost_c_rk4, a.cost_c_dopri5, a.rel_diff
        );
    }
}

fn col(r: &ScenarioRun<3>, name: &str) -> Result<Vec<f64>> {
    r.trace
        .column(name)
        .with_context(|| format!("run `{}` has no trace channel `{name}`", r.name))
}

fn pts(a: &[f64], b: &[f64]) -> Vec<(f64, f64)> {
    a.iter().copied().zip(b.iter().copied()).collect()
}

fn line(
    label: &'static str,
    color: plotters::style::RGBColor,
    points: Vec<(f64, f64)>,
) -> Series<'static> {
    Series {
        label,
        color,
        points,
        stroke: Stroke::Solid,
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];
const AXIS_COLOURS: [plotters::style::RGBColor; 3] = [BLUE_, RED_, GREEN_];

fn panels(
    figure: Figure,
    runs: &[ScenarioRun<3>],
    kappa: &[f64],
    settle: &[f64],
) -> Result<Vec<Panel<'static>>> {
    Ok(match figure {
        Figure::Path(i) => {
            let r = &runs[i];
            // The three projections of the path: plan dashed black, tool solid red.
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
                                    pts(
                                        &col(r, &format!("x_d{ka}"))?,
                                        &col(r, &format!("x_d{kb}"))?,
                                    ),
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
                .collect::<Result<_>>()?
        }
        Figure::Positions(i) => {
            let r = &runs[i];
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
                .collect::<Result<_>>()?
        }
        Figure::ModelError(i) => {
            let r = &runs[i];
            let t = col(r, "t")?;
            let bound: Vec<(f64, f64)> = t.iter().map(|&s| (s, kappa[i])).collect();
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
            let settled = after(&axes, settle[i]);
            vec![whole, axes, settled]
        }
        Figure::Impedance(i) => {
            let r = &runs[i];
            let t = col(r, "t")?;
            let per_axis =
                |name: &str, labels: [&'static str; 3]| -> Result<Vec<Series<'static>>> {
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
            vec![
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
            ]
        }
        Figure::Comparison { fixed, adaptive } => {
            let (a, f) = (&runs[adaptive], &runs[fixed]);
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
            out
        }
    })
}
