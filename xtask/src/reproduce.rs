//! `cargo xtask reproduce`: the paper's Section 4 study.

use crate::plot::{
    self, BLACK_, BLUE_, GREEN_, ORANGE_, PURPLE_, Panel, RED_, Series, Stroke, after,
};
use crate::study::{AccuracyCheck, DOPRI5_CHECK, apply_times, label, stopped, write_traces};
use anyhow::{Context, Result, bail};
use hri_arm::{ArmScenarioConfig, BundledArm, is_arm_scenario};
use hri_output::RunOutputs;
use hri_scenarios::{
    IntegratorConfig, RunSummary, Scenario, ScenarioConfig, ScenarioRun, channel as ch,
    paper_adaptive_config, paper_fixed_config, trace_file_names,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The paper's reported criterion values (Section 4).
pub const PAPER_C_FIXED: f64 = 5477.0;
/// The paper's adaptive value.
pub const PAPER_C_ADAPTIVE: f64 = 1804.0;

const EXPECTED_JSON: &str = include_str!("../expected.json");

#[derive(clap::Args)]
/// The options of `cargo xtask reproduce`.
pub struct Args {
    /// Output folder.
    #[arg(long, default_value = "target/reproduce")]
    out: PathBuf,
    /// Run these scenario files instead of the paper's two (repeatable): planar ones, or arm
    /// scenarios in 3-D (a `[robot]` with a `model`), not both in one run.
    #[arg(long = "config", value_name = "FILE")]
    configs: Vec<PathBuf>,
    /// Run the shipped 3-D study of an arm instead (fixed and adaptive impedance on the Panda
    /// or the UR5; beyond the paper) and print the ratio of their C.
    #[arg(long, value_name = "ARM")]
    study: Option<Study>,
    /// Compare the figures of merit with the stored expected values; exit non-zero on drift.
    #[arg(long)]
    check: bool,
    /// Override the final time (s) for a quick look.
    #[arg(long = "t-final", value_name = "S", allow_negative_numbers = true)]
    t_final: Option<f64>,
    /// Override the RK4 step (s).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    dt: Option<f64>,
    /// `PATH=VALUE`: change one value of every scenario (a path of the scenario file, e.g.
    /// `inner.kappa_e_m=0.8`; VALUE in TOML syntax, a bare word is a string). A number given
    /// for an array of numbers sets every element (`inner.k1=5` is `inner.k1=[5, 5]`).
    /// Repeatable.
    #[arg(long = "set", value_name = "PATH=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
    /// Skip the DOPRI5 accuracy check.
    #[arg(long)]
    no_accuracy_check: bool,
    /// Skip the figures.
    #[arg(long)]
    no_plots: bool,
}

/// The shipped 3-D studies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Study {
    /// The Franka Emika Panda (7 joints).
    Panda,
    /// The Universal Robots UR5 (6 joints).
    Ur5,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct Tolerance {
    value: f64,
    rel_tol: f64,
}

#[derive(Debug, Deserialize)]
struct Expected {
    #[allow(dead_code)]
    source: String,
    scenarios: BTreeMap<String, BTreeMap<String, Tolerance>>,
    ratio_adaptive_over_fixed: Tolerance,
    dopri5_agreement_rel: f64,
}

#[derive(Serialize)]
struct Summary {
    runs: Vec<RunSummary>,
    paper_cost_c: BTreeMap<String, f64>,
    ratio_adaptive_over_fixed: Option<f64>,
    paper_ratio: f64,
    accuracy_check: Vec<AccuracyCheck>,
    /// What the command line changed (and what changed with it), by path.
    overrides: BTreeMap<String, serde_json::Value>,
    /// Every scenario exactly as it ran, after every change.
    scenarios: Vec<ScenarioConfig>,
}

use crate::MANIFEST;

/// Apply the command line's changes to one scenario. Returns what was changed besides what was
/// asked (a settle time lowered to fit `--t-final`), as `(path, value)`, so that it is said and
/// recorded.
#[doc(hidden)]
pub fn apply_overrides(cfg: &mut ScenarioConfig, args: &Args) -> Result<Vec<(String, f64)>> {
    let also = apply_times(
        &cfg.name,
        &mut cfg.time,
        &mut cfg.simulation,
        args.t_final,
        args.dt,
    )?;
    for (path, value) in parse_sets(&args.set)? {
        *cfg = cfg
            .with_value(&path, value)
            .with_context(|| format!("--set {path}: scenario `{}`", cfg.name))?;
    }
    Ok(also)
}

/// Read a scenario file.
/// Every `--set PATH=VALUE`, parsed: `(path, value)` in order.
fn parse_sets(set: &[String]) -> Result<Vec<(String, toml::Value)>> {
    Ok(set
        .iter()
        .map(|t| hri_sweep::parse_set(t))
        .collect::<Result<_, _>>()?)
}

pub(crate) fn load(path: &Path) -> Result<ScenarioConfig> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    ScenarioConfig::from_toml(&text).with_context(|| format!("in {}", path.display()))
}

/// The same scenario integrated by DOPRI5 at tight tolerances (the accuracy check).
fn with_dopri(cfg: &ScenarioConfig) -> ScenarioConfig {
    let mut c = cfg.clone();
    c.simulation.integrator = DOPRI5_CHECK;
    c
}

/// Where each scenario came from, for messages: its file, or the paper's study.
fn sources(args: &Args) -> Vec<String> {
    if args.configs.is_empty() {
        vec!["the paper's study".into(); 2]
    } else {
        args.configs
            .iter()
            .map(|p| format!("--config {}", p.display()))
            .collect()
    }
}

/// Two scenarios of one run must not share a name: their files would overwrite each other
/// (compared without case, as some file systems do).
fn check_unique_names(configs: &[ScenarioConfig], sources: &[String]) -> Result<()> {
    for (i, c) in configs.iter().enumerate() {
        if let Some(j) = configs[..i]
            .iter()
            .position(|d| d.name.eq_ignore_ascii_case(&c.name))
        {
            bail!(
                "two scenarios are named `{}` ({} and {}): their outputs would overwrite each \
                 other; give each scenario its own `name`",
                c.name,
                sources[j],
                sources[i]
            );
        }
    }
    Ok(())
}

/// Every file a run with these scenario names writes (both names of each trace: which one is
/// known only after the run).
fn planned_files(names: &[String], plan: &[(String, Figure)]) -> Vec<String> {
    let mut files: Vec<String> = names.iter().flat_map(|n| trace_file_names(n)).collect();
    files.push("summary.json".into());
    for (stem, _) in plan {
        files.push(format!("{stem}.png"));
        files.push(format!("{stem}.svg"));
    }
    files
}

/// The arm scenarios of `--study` or of `--config` files that are all arm scenarios; `None`
/// for a planar run.
fn arm_configs(args: &Args) -> Result<Option<Vec<(ArmScenarioConfig, String)>>> {
    if let Some(study) = args.study {
        if !args.configs.is_empty() {
            bail!("--study runs the shipped pair of scenarios: drop --config (or --study)");
        }
        let arm = match study {
            Study::Panda => BundledArm::Panda,
            Study::Ur5 => BundledArm::Ur5,
        };
        return Ok(Some(crate::arm_study::study(arm)));
    }
    let mut texts = Vec::new();
    for p in &args.configs {
        let text =
            std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
        texts.push((p, is_arm_scenario(&text), text));
    }
    let arms = texts.iter().filter(|(_, arm, _)| *arm).count();
    if arms == 0 {
        return Ok(None);
    }
    if arms < texts.len() {
        bail!(
            "the scenarios mix the planar arm ({}) and arms in 3-D ({}): run them separately",
            texts
                .iter()
                .filter(|t| !t.1)
                .map(|t| t.0.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            texts
                .iter()
                .filter(|t| t.1)
                .map(|t| t.0.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
        );
    }
    texts
        .into_iter()
        .map(|(p, _, text)| {
            let c = ArmScenarioConfig::from_toml(&text)
                .with_context(|| format!("in {}", p.display()))?;
            Ok((c, format!("--config {}", p.display())))
        })
        .collect::<Result<_>>()
        .map(Some)
}

/// Run, print, write; `Ok(false)` when a run failed or the check drifted.
pub fn run(args: Args) -> Result<bool> {
    if let Some(configs) = arm_configs(&args)? {
        if args.check {
            bail!(
                "--check compares the planar paper study: drop --check (or --study / the arm scenarios)"
            );
        }
        return crate::arm_study::run(crate::arm_study::Request {
            out: args.out.clone(),
            configs,
            inputs: args.configs.clone(),
            t_final: args.t_final,
            dt: args.dt,
            set: parse_sets(&args.set)?,
            no_accuracy_check: args.no_accuracy_check,
            no_plots: args.no_plots,
        });
    }
    let paper = args.configs.is_empty();
    if args.check && (!paper || args.t_final.is_some() || args.dt.is_some() || !args.set.is_empty())
    {
        bail!(
            "--check compares the canonical paper runs: drop --config, --t-final, --dt and --set"
        );
    }
    if args.check && args.no_accuracy_check {
        bail!(
            "--check compares the DOPRI5 agreement too, which --no-accuracy-check skips: drop one"
        );
    }
    let mut configs = if paper {
        vec![paper_fixed_config(), paper_adaptive_config()]
    } else {
        args.configs
            .iter()
            .map(|p| load(p))
            .collect::<Result<Vec<_>>>()?
    };
    let sources = sources(&args);
    let mut also_changed = BTreeMap::new();
    for c in &mut configs {
        for (path, value) in apply_overrides(c, &args)? {
            println!(
                "note: scenario `{}`: {path} lowered to {value} s, below --t-final",
                c.name
            );
            also_changed.insert(format!("{}: {path}", c.name), value);
        }
    }
    let scenarios = configs
        .iter()
        .zip(&sources)
        .map(|(c, from)| {
            Scenario::new(c.clone()).with_context(|| format!("scenario `{}` ({from})", c.name))
        })
        .collect::<Result<Vec<_>>>()?;
    check_unique_names(&configs, &sources)?;
    let names: Vec<String> = configs.iter().map(|c| c.name.clone()).collect();
    let plan = if args.no_plots {
        Vec::new()
    } else {
        figure_plan(&names)
    };
    // Everything the run will write is checked, and the directory locked, before the work.
    let planned = planned_files(&names, &plan);
    let planned: Vec<&str> = planned.iter().map(String::as_str).collect();
    let inputs: Vec<&Path> = args.configs.iter().map(PathBuf::as_path).collect();
    let outputs = RunOutputs::begin_reading(&args.out, MANIFEST, &planned, &inputs)?;

    // Each run's `sim_wall_s` is measured inside the run; runs go one after the other so the
    // wall times are not inflated by sharing the cores.
    let runs: Vec<ScenarioRun> = scenarios.iter().map(|s| s.run()).collect();
    let accuracy: Vec<AccuracyCheck> = if args.no_accuracy_check {
        Vec::new()
    } else {
        configs
            .par_iter()
            .zip(&runs)
            .filter(|(c, _)| matches!(c.simulation.integrator, IntegratorConfig::Rk4 { .. }))
            .map(|(c, r)| {
                let s = Scenario::new(with_dopri(c))
                    .with_context(|| format!("the DOPRI5 accuracy check of `{}`", c.name))?;
                Ok(AccuracyCheck::of(r, &s.run()))
            })
            .collect::<Result<Vec<_>>>()?
    };

    let mut ok = write_traces(&outputs, &runs)?;
    let find = |n: &str| runs.iter().find(|r| r.name == n);
    let ratio = match (find("paper-fixed"), find("paper-adaptive")) {
        (Some(f), Some(a)) => Some(a.metrics.cost_c_n2s / f.metrics.cost_c_n2s),
        _ => None,
    };
    print_table(&runs, ratio, &accuracy);
    let mut overrides = BTreeMap::new();
    if let Some(t) = args.t_final {
        overrides.insert("t_final_s".to_string(), t.into());
    }
    if let Some(dt) = args.dt {
        overrides.insert("dt_s".to_string(), dt.into());
    }
    for (path, value) in parse_sets(&args.set)? {
        overrides.insert(path, serde_json::to_value(value)?);
    }
    for (what, value) in also_changed {
        overrides.insert(what, value.into());
    }
    let summary = Summary {
        runs: runs.iter().map(RunSummary::from).collect(),
        paper_cost_c: BTreeMap::from([
            ("paper-fixed".to_string(), PAPER_C_FIXED),
            ("paper-adaptive".to_string(), PAPER_C_ADAPTIVE),
        ]),
        ratio_adaptive_over_fixed: ratio,
        paper_ratio: PAPER_C_ADAPTIVE / PAPER_C_FIXED,
        accuracy_check: accuracy,
        overrides,
        scenarios: configs,
    };
    outputs.write("summary.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &summary)?;
        writeln!(w)
    })?;
    let settle: Vec<f64> = summary
        .scenarios
        .iter()
        .map(|c| c.time.settle_time_s)
        .collect();
    figures(&plan, &runs, &settle, &outputs)?;
    let files = outputs.files().len();
    let manifest = outputs.finish("xtask reproduce", crate::VERSION)?;
    println!(
        "\nwrote {files} files into {}, listed with their checksums in {}",
        args.out.display(),
        manifest.display()
    );
    if args.check {
        ok &= check(&runs, ratio, &summary.accuracy_check)?;
    }
    Ok(ok)
}

fn print_table(runs: &[ScenarioRun], ratio: Option<f64>, acc: &[AccuracyCheck]) {
    println!(
        "\n| scenario | completed | C (N²·s) | paper C | max ‖e1‖ (m) | max ‖e2‖ (m) | final B_r | final K_r | sim wall (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for r in runs {
        let m = &r.metrics;
        let paper = match r.name.as_str() {
            "paper-fixed" => format!("{PAPER_C_FIXED}"),
            "paper-adaptive" => format!("{PAPER_C_ADAPTIVE}"),
            _ => "—".into(),
        };
        println!(
            "| {} | {} | {:.1} | {} | {:.4} | {:.4} | [{:.2}, {:.2}] | [{:.1}, {:.1}] | {:.3} |",
            r.name,
            if r.completed() { "yes" } else { "NO" },
            m.cost_c_n2s,
            paper,
            m.max_e1_m,
            m.max_e2_m,
            m.final_b_r[0],
            m.final_b_r[1],
            m.final_k_r[0],
            m.final_k_r[1],
            r.sim_wall_s
        );
    }
    if let Some(q) = ratio {
        println!(
            "\nratio C_adaptive / C_fixed = {q:.3} (paper: {:.3} = {PAPER_C_ADAPTIVE}/{PAPER_C_FIXED})",
            PAPER_C_ADAPTIVE / PAPER_C_FIXED
        );
    }
    for a in acc {
        println!(
            "accuracy: {} C with RK4 = {:.6}, with DOPRI5 (rtol 1e-8) = {:.6}, relative difference {:.2e}",
            a.scenario, a.cost_c_rk4, a.cost_c_dopri5, a.rel_diff
        );
    }
}

fn metric(m: &hri_scenarios::Metrics, key: &str) -> Option<f64> {
    let v = serde_json::to_value(m).ok()?;
    let (name, idx) = match key.split_once('[') {
        Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
        None => (key, None),
    };
    let f = v.get(name)?;
    match idx {
        Some(i) => f.get(i)?.as_f64(),
        None => f.as_f64(),
    }
}

fn check(runs: &[ScenarioRun], ratio: Option<f64>, acc: &[AccuracyCheck]) -> Result<bool> {
    let exp: Expected = serde_json::from_str(EXPECTED_JSON).context("xtask/expected.json")?;
    let mut ok = true;
    let mut report = |what: String, got: f64, t: &Tolerance| {
        let rel = (got - t.value).abs() / t.value.abs().max(1e-12);
        let pass = rel <= t.rel_tol;
        ok &= pass;
        println!(
            "check {:<44} {:>14.6} expected {:>14.6} rel {:.1e} (tol {:.0e}) {}",
            what,
            got,
            t.value,
            rel,
            t.rel_tol,
            if pass { "ok" } else { "DRIFT" }
        );
    };
    println!();
    for (name, fields) in &exp.scenarios {
        let Some(run) = runs.iter().find(|r| &r.name == name) else {
            bail!("expected values name scenario `{name}`, which did not run");
        };
        if !run.completed() {
            println!("check {name}: run did not complete");
            report(
                format!("{name}.completed"),
                0.0,
                &Tolerance {
                    value: 1.0,
                    rel_tol: 0.0,
                },
            );
        }
        for (key, tol) in fields {
            let got = metric(&run.metrics, key)
                .with_context(|| format!("unknown metric `{key}` in expected.json"))?;
            report(format!("{name}.{key}"), got, tol);
        }
    }
    if let Some(q) = ratio {
        report(
            "ratio_adaptive_over_fixed".into(),
            q,
            &exp.ratio_adaptive_over_fixed,
        );
    }
    for a in acc {
        let pass = a.rel_diff <= exp.dopri5_agreement_rel;
        println!(
            "check {:<44} {:>14.2e} limit {:.0e} {}",
            format!("{}: |C_rk4 − C_dopri5|/C", a.scenario),
            a.rel_diff,
            exp.dopri5_agreement_rel,
            if pass { "ok" } else { "DRIFT" }
        );
        ok &= pass;
    }
    println!("{}", if ok { "check passed" } else { "check FAILED" });
    Ok(ok)
}

/// A channel of a run's trace; a channel the trace does not hold is an error, not an empty line.
fn col(r: &ScenarioRun, name: &str) -> Result<Vec<f64>> {
    r.trace
        .column(name)
        .with_context(|| format!("run `{}` has no trace channel `{name}`", r.name))
}

fn pts(t: &[f64], v: &[f64]) -> Vec<(f64, f64)> {
    t.iter().copied().zip(v.iter().copied()).collect()
}

fn series<'a>(label: &'a str, color: plotters::style::RGBColor, p: Vec<(f64, f64)>) -> Series<'a> {
    Series {
        label,
        color,
        points: p,
        stroke: Stroke::Solid,
    }
}

/// A time-series panel of trace channels: `(legend, colour, channel)` each.
fn time_panel(
    r: &ScenarioRun,
    title: String,
    y_label: &'static str,
    lines: &[(&'static str, plotters::style::RGBColor, &str)],
) -> Result<Panel<'static>> {
    let t = col(r, ch::T)?;
    Ok(Panel {
        title,
        x_label: "time (s)",
        y_label,
        series: lines
            .iter()
            .map(|&(label, color, name)| Ok(series(label, color, pts(&t, &col(r, name)?))))
            .collect::<Result<_>>()?,
        equal_axes: false,
    })
}

fn tracking_panels(r: &ScenarioRun, what: &str) -> Result<Vec<Panel<'static>>> {
    let t = col(r, ch::T)?;
    let (des, act, refn, unit, q, labels) = if what == "pos" {
        (
            [ch::X_D1, ch::X_D2],
            [ch::X1, ch::X2],
            [ch::X_M1, ch::X_M2],
            "position (m)",
            "Position",
            ["desired x_d", "actual x", "reference x_m"],
        )
    } else {
        (
            [ch::X_D_DOT1, ch::X_D_DOT2],
            [ch::X_DOT1, ch::X_DOT2],
            [ch::X_M_DOT1, ch::X_M_DOT2],
            "velocity (m/s)",
            "Velocity",
            ["desired ẋ_d", "actual ẋ", "reference ẋ_m"],
        )
    };
    (0..2)
        .map(|k| {
            Ok(Panel {
                title: format!("{q}, axis {} ({})", k + 1, label(r)),
                x_label: "time (s)",
                y_label: unit,
                series: vec![
                    Series {
                        stroke: Stroke::Dashed,
                        ..series(labels[0], BLACK_, pts(&t, &col(r, des[k])?))
                    },
                    series(labels[1], RED_, pts(&t, &col(r, act[k])?)),
                    Series {
                        stroke: Stroke::Dotted,
                        ..series(labels[2], BLUE_, pts(&t, &col(r, refn[k])?))
                    },
                ],
                equal_axes: false,
            })
        })
        .collect()
}

/// One figure of the study, by what it draws and from which run (an index into the runs).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Figure {
    Positions(usize),
    Velocities(usize),
    Path(usize),
    ModelError(usize),
    Impedance(usize),
    Force(usize),
    /// The fixed case's positions and velocities on one page (the paper's Figure 5).
    FixedTracking(usize),
    /// The human's force, adaptive against fixed (the paper's Figure 6).
    Comparison {
        adaptive: usize,
        fixed: usize,
    },
}

/// The figures of runs with these names, with their file stems (each written as `.png` and
/// `.svg`): the paper's figure names for the paper's two runs, `<name>_<what>` for any other.
/// Known before the runs, so that every output can be checked before the work.
fn figure_plan(names: &[String]) -> Vec<(String, Figure)> {
    let mut plan = Vec::new();
    for (i, name) in names.iter().enumerate() {
        if name == "paper-fixed" {
            plan.push(("fig5_fixed_tracking".to_string(), Figure::FixedTracking(i)));
            continue;
        }
        let paper = name == "paper-adaptive";
        let stem = |figure: &str, what: &str| {
            if paper {
                figure.to_string()
            } else {
                format!("{name}_{what}")
            }
        };
        plan.extend([
            (stem("fig3a_positions", "positions"), Figure::Positions(i)),
            (
                stem("fig3b_velocities", "velocities"),
                Figure::Velocities(i),
            ),
            (stem("fig3c_path", "path"), Figure::Path(i)),
            (
                stem("fig3d_model_error", "model_error"),
                Figure::ModelError(i),
            ),
            (stem("fig4a_impedance", "impedance"), Figure::Impedance(i)),
            (stem("fig4b_force", "force"), Figure::Force(i)),
        ]);
    }
    let find = |n: &str| names.iter().position(|m| m == n);
    if let (Some(adaptive), Some(fixed)) = (find("paper-adaptive"), find("paper-fixed")) {
        plan.push((
            "fig6_force_comparison".to_string(),
            Figure::Comparison { adaptive, fixed },
        ));
    }
    plan
}

/// The panels of one figure; `settle` holds each run's settle time (s).
fn panels(figure: Figure, runs: &[ScenarioRun], settle: &[f64]) -> Result<Vec<Panel<'static>>> {
    Ok(match figure {
        Figure::Positions(i) => tracking_panels(&runs[i], "pos")?,
        Figure::Velocities(i) => {
            let whole = tracking_panels(&runs[i], "vel")?;
            let settled: Vec<Panel> = whole.iter().map(|p| after(p, settle[i])).collect();
            whole
                .into_iter()
                .zip(settled)
                .flat_map(|(a, b)| [a, b])
                .collect()
        }
        Figure::FixedTracking(i) => {
            let mut p = tracking_panels(&runs[i], "pos")?;
            let vel = tracking_panels(&runs[i], "vel")?;
            let settled: Vec<Panel> = vel.iter().map(|v| after(v, settle[i])).collect();
            p.extend(vel.into_iter().zip(settled).flat_map(|(a, b)| [a, b]));
            p
        }
        Figure::Path(i) => {
            let r = &runs[i];
            vec![Panel {
                title: format!("End-effector path ({})", label(r)),
                x_label: "x1 (m)",
                y_label: "x2 (m)",
                series: vec![
                    // The same look as the tracking figures: the plan dashed black, the
                    // robot solid red.
                    Series {
                        stroke: Stroke::Dashed,
                        ..series(
                            "desired x_d",
                            BLACK_,
                            pts(&col(r, ch::X_D1)?, &col(r, ch::X_D2)?),
                        )
                    },
                    series("actual x", RED_, pts(&col(r, ch::X1)?, &col(r, ch::X2)?)),
                ],
                equal_axes: true,
            }]
        }
        Figure::ModelError(i) => {
            let r = &runs[i];
            let whole = time_panel(
                r,
                format!("Model-following error e1 = x_m − x ({})", label(r)),
                "e1 (m)",
                &[
                    ("e1, axis 1", BLUE_, ch::E1_1),
                    ("e1, axis 2", RED_, ch::E1_2),
                    ("‖e1‖", GREEN_, ch::E1_NORM),
                ],
            )?;
            let settled = after(&whole, settle[i]);
            vec![whole, settled]
        }
        Figure::Impedance(i) => {
            let r = &runs[i];
            vec![
                time_panel(
                    r,
                    format!("Damping B_r ({})", label(r)),
                    "B_r (N·s/(m·kg))",
                    &[
                        ("B_r, axis 1", BLUE_, ch::B_R1),
                        ("B_r, axis 2", RED_, ch::B_R2),
                    ],
                )?,
                time_panel(
                    r,
                    format!("Stiffness K_r = (B_r/2)² ({})", label(r)),
                    "K_r (N/(m·kg))",
                    &[
                        ("K_r, axis 1", BLUE_, ch::K_R1),
                        ("K_r, axis 2", RED_, ch::K_R2),
                    ],
                )?,
            ]
        }
        Figure::Force(i) => {
            let r = &runs[i];
            vec![time_panel(
                r,
                format!("Human force f_H ({})", label(r)),
                "f_H (N)",
                &[
                    ("f_H, axis 1", BLUE_, ch::F_H1),
                    ("f_H, axis 2", RED_, ch::F_H2),
                ],
            )?]
        }
        Figure::Comparison { adaptive, fixed } => {
            let (a, f) = (&runs[adaptive], &runs[fixed]);
            let (ta, tf) = (col(a, ch::T)?, col(f, ch::T)?);
            (0..2)
                .map(|k| {
                    let name = [ch::F_H1, ch::F_H2][k];
                    Ok(Panel {
                        title: format!(
                            "Interaction force, axis {}: adaptive vs fixed impedance{}",
                            k + 1,
                            stopped(&[a, f])
                        ),
                        x_label: "time (s)",
                        y_label: "f_H (N)",
                        series: vec![
                            series("adaptive", BLUE_, pts(&ta, &col(a, name)?)),
                            series("fixed", RED_, pts(&tf, &col(f, name)?)),
                        ],
                        equal_axes: false,
                    })
                })
                .chain(std::iter::once(Ok(Panel {
                    title: format!("‖f_H‖: adaptive vs fixed impedance{}", stopped(&[a, f])),
                    x_label: "time (s)",
                    y_label: "‖f_H‖ (N)",
                    series: vec![
                        series("adaptive", PURPLE_, pts(&ta, &col(a, ch::F_H_NORM)?)),
                        series("fixed", ORANGE_, pts(&tf, &col(f, ch::F_H_NORM)?)),
                    ],
                    equal_axes: false,
                })))
                .collect::<Result<_>>()?
        }
    })
}

/// Draw every planned figure (in parallel) into the run's outputs.
fn figures(
    plan: &[(String, Figure)],
    runs: &[ScenarioRun],
    settle: &[f64],
    outputs: &RunOutputs,
) -> Result<()> {
    plan.par_iter()
        .map(|(stem, figure)| plot::figure(outputs, stem, &panels(*figure, runs, settle)?))
        .collect::<Result<Vec<()>>>()?;
    Ok(())
}
