//! `cargo xtask reproduce`: the paper's Section 4 study.

use crate::arm_study::ArmReport;
use crate::plot::{BLACK_, BLUE_, GREEN_, ORANGE_, PURPLE_, Panel, RED_, Series, Stroke, after};
use crate::study::{
    self, AccuracyCheck, Figure, Report, Request, SummaryParts, col, label, line, pts, stopped,
};
use anyhow::{Context, Result, bail};
use hri_api::StudyKind;
use hri_arm::{ArmScenarioConfig, ArmStudyOptions, BundledArm};
use hri_scenarios::StudyConfig;
use hri_scenarios::{
    RunSummary, Scenario, ScenarioConfig, ScenarioRun, channel as ch, paper_adaptive_config,
    paper_fixed_config,
};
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
    /// Run the study of your own arm from its URDF file (beyond the paper): a fixed and an
    /// adaptive scenario with every value the paper does not give derived from the arm (start
    /// posture, path, posture task, κ_e; docs/reproduction.md), said, and written as scenario
    /// files beside the results to edit and rerun with --config. Needs --end-link.
    #[arg(long, value_name = "FILE")]
    urdf: Option<PathBuf>,
    /// With --urdf: the link that carries the tool point.
    #[arg(long = "end-link", value_name = "LINK", requires = "urdf")]
    end_link: Option<String>,
    /// With --urdf: hold a movable joint rigid at VALUE (rad or m), e.g. a gripper's finger or
    /// a branch off the chain. Repeatable.
    #[arg(
        long = "locked",
        value_name = "JOINT=VALUE",
        requires = "urdf",
        allow_hyphen_values = true
    )]
    locked: Vec<String>,
    /// With --urdf: the tool point in the end link's frame (m), `X,Y,Z`.
    #[arg(
        long = "tool-offset",
        value_name = "X,Y,Z",
        requires = "urdf",
        allow_hyphen_values = true
    )]
    tool_offset: Option<String>,
    /// With --urdf: the start posture (rad or m, one per joint, root to tool), `Q1,Q2,...`;
    /// each joint's mid-range by default.
    #[arg(
        long = "start-posture",
        value_name = "Q1,Q2,...",
        requires = "urdf",
        allow_hyphen_values = true
    )]
    start_posture: Option<String>,
    /// With --urdf: the scenarios' names are `NAME-fixed` and `NAME-adaptive` (the robot's name
    /// in the file by default).
    #[arg(long, value_name = "NAME", requires = "urdf")]
    name: Option<String>,
    /// With --urdf: derive the pose study instead (the tool's whole pose on six axes, the
    /// shipped Panda pose study's values; six or seven joints; beyond the paper).
    #[arg(long, requires = "urdf")]
    pose: bool,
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
    /// Skip replay.html, the run watched in 3-D in a browser.
    #[arg(long)]
    no_replay: bool,
    /// Open replay.html in headless Chromium at two instants, check that it loads without an
    /// error, draws, moves and marks every stopped run, and save the two screenshots beside
    /// the results (Chromium from $CHROMIUM or the PATH).
    #[arg(long, conflicts_with = "no_replay")]
    replay_screenshots: bool,
}

/// The shipped 3-D studies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Study {
    /// The Franka Emika Panda (7 joints).
    Panda,
    /// The Universal Robots UR5 (6 joints).
    Ur5,
    /// The Panda's whole pose: the tool's position and orientation (beyond the paper).
    PandaPose,
    /// The UR5's whole pose.
    Ur5Pose,
}

/// The expected figures of `reproduce --study panda-pose --check`.
const EXPECTED_POSE_JSON: &str = include_str!("../expected-pose.json");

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
    /// A pose study's ratio of the torque's C.
    #[serde(default)]
    ratio_torque_adaptive_over_fixed: Option<Tolerance>,
    dopri5_agreement_rel: f64,
}

#[derive(Serialize)]
struct Summary {
    runs: Vec<RunSummary>,
    paper_cost_c: BTreeMap<String, f64>,
    ratio_adaptive_over_fixed: Option<f64>,
    /// Why the paper pair's ratio is not given (a run stopped at a fault).
    #[serde(skip_serializing_if = "Option::is_none")]
    ratio_withheld: Option<String>,
    paper_ratio: f64,
    accuracy_check: Vec<AccuracyCheck>,
    /// Each measured-force run beside its exact-force run (absent without `[sensing]`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    sensing_check: Vec<crate::measured_force::SensingCheck>,
    /// What the command line changed (and what changed with it), by path.
    overrides: BTreeMap<String, serde_json::Value>,
    /// Every scenario exactly as it ran, after every change.
    scenarios: Vec<ScenarioConfig>,
}

/// Apply the command line's changes to one scenario. Returns what was changed besides what was
/// asked (a settle time lowered to fit `--t-final`), as `(path, value)`, so that it is said and
/// recorded.
#[doc(hidden)]
pub fn apply_overrides(cfg: &mut ScenarioConfig, args: &Args) -> Result<Vec<(String, f64)>> {
    crate::study::apply(cfg, args.t_final, args.dt, &parse_sets(&args.set)?)
}

/// Every `--set PATH=VALUE`, parsed: `(path, value)` in order.
fn parse_sets(set: &[String]) -> Result<Vec<(String, toml::Value)>> {
    Ok(set
        .iter()
        .map(|t| hri_sweep::parse_set(t))
        .collect::<Result<_, _>>()?)
}

/// Read a scenario file.
pub(crate) fn load(path: &Path) -> Result<ScenarioConfig> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    ScenarioConfig::from_toml(&text).with_context(|| format!("in {}", path.display()))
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

/// Numbers separated by commas (`--tool-offset`, `--start-posture`), the flag named in errors.
fn numbers(flag: &str, text: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|t| {
            let t = t.trim();
            let v: f64 = t
                .parse()
                .with_context(|| format!("{flag} {text:?}: `{t}` is not a number"))?;
            if !v.is_finite() {
                bail!("{flag} {text:?}: `{t}` is not finite");
            }
            Ok(v)
        })
        .collect()
}

/// The command-line flag that sets an option of [`ArmStudyOptions`].
fn flag_of(option: &str) -> &'static str {
    match option {
        "start_posture_rad" => "--start-posture Q1,Q2,...",
        "locked_joints" => "--locked JOINT=VALUE",
        "end_link" => "--end-link LINK",
        "tool_offset_m" => "--tool-offset X,Y,Z",
        "name" => "--name NAME",
        _ => "",
    }
}

/// The study of the arm of `--urdf`: its options from the command line, the pair derived and
/// what was chosen said.
fn own_arm(args: &Args, urdf: &Path) -> Result<Vec<(ArmScenarioConfig, String)>> {
    if !args.configs.is_empty() || args.study.is_some() {
        bail!("--urdf derives its own pair of scenarios: drop --config and --study (or --urdf)");
    }
    let Some(end_link) = &args.end_link else {
        bail!(
            "--urdf {} needs --end-link LINK: the link that carries the tool point",
            urdf.display()
        );
    };
    let mut options = ArmStudyOptions::new(urdf, end_link.clone());
    for l in &args.locked {
        let Some((joint, value)) = l.split_once('=') else {
            bail!("--locked {l:?}: write JOINT=VALUE, e.g. --locked finger_joint=0");
        };
        let v = numbers("--locked", value)?;
        let [v] = v[..] else {
            bail!("--locked {l:?}: one value per joint");
        };
        if options
            .locked_joints
            .insert(joint.trim().to_string(), v)
            .is_some()
        {
            bail!("--locked names joint `{}` twice", joint.trim());
        }
    }
    if let Some(t) = &args.tool_offset {
        let v = numbers("--tool-offset", t)?;
        let Ok(v) = <[f64; 3]>::try_from(v.as_slice()) else {
            bail!("--tool-offset {t:?}: give three numbers X,Y,Z (m)");
        };
        options.tool_offset_m = v;
    }
    if let Some(q) = &args.start_posture {
        options.start_posture_rad = Some(numbers("--start-posture", q)?);
    }
    options.name = args.name.clone();
    options.pose = args.pose;
    let derived = hri_api::derive(&options).map_err(|e| {
        let hint = e.option().map(flag_of).unwrap_or_default();
        let message = hri_config::chain(&e);
        if hint.is_empty() {
            anyhow::anyhow!("--urdf {}: {message}", urdf.display())
        } else {
            anyhow::anyhow!(
                "--urdf {}: {message}\n  on the command line: {hint}",
                urdf.display()
            )
        }
    })?;
    println!(
        "the study of `{}` ({} joints: {}), derived from {}:",
        end_link,
        derived.joints.len(),
        derived.joints.join(", "),
        urdf.display()
    );
    for c in &derived.choices {
        println!("  {} = {}\n      ({})", c.field, c.value, c.why);
    }
    println!("  the rest: the shipped Panda study's (the paper's gains, networks and times)\n");
    let from = format!("derived from --urdf {}", urdf.display());
    Ok(vec![
        (derived.fixed, from.clone()),
        (derived.adaptive, from),
    ])
}

/// The arm scenarios of `--study` or of `--config` files that are all arm scenarios; `None`
/// for a planar run.
fn arm_configs(args: &Args) -> Result<Option<Vec<(ArmScenarioConfig, String)>>> {
    if let Some(urdf) = &args.urdf {
        return own_arm(args, urdf).map(Some);
    }
    if let Some(study) = args.study {
        if !args.configs.is_empty() {
            bail!("--study runs the shipped pair of scenarios: drop --config (or --study)");
        }
        return Ok(Some(match study {
            Study::Panda => crate::arm_study::study(BundledArm::Panda, false),
            Study::Ur5 => crate::arm_study::study(BundledArm::Ur5, false),
            Study::PandaPose => crate::arm_study::study(BundledArm::Panda, true),
            Study::Ur5Pose => crate::arm_study::study(BundledArm::Ur5, true),
        }));
    }
    let mut texts = Vec::new();
    for p in &args.configs {
        let text =
            hri_api::read_scenario_file(p).map_err(|e| anyhow::anyhow!(hri_config::chain(&e)))?;
        texts.push((p, StudyKind::of(&text).is_arm(), text));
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
        .map(|(p, _, _)| {
            let c =
                ArmScenarioConfig::from_file(p).with_context(|| format!("in {}", p.display()))?;
            Ok((c, format!("--config {}", p.display())))
        })
        .collect::<Result<_>>()
        .map(Some)
}

/// The pipeline's request of these scenarios and the command line.
fn request<C>(args: &Args, configs: Vec<(C, String)>) -> Result<Request<C>> {
    Ok(Request {
        out: args.out.clone(),
        configs,
        inputs: args.configs.iter().chain(&args.urdf).cloned().collect(),
        scenario_files: args.urdf.is_some(),
        t_final: args.t_final,
        dt: args.dt,
        set: parse_sets(&args.set)?,
        no_accuracy_check: args.no_accuracy_check,
        no_plots: args.no_plots,
        no_replay: args.no_replay,
        replay_screenshots: args.replay_screenshots,
    })
}

/// Run, print, write; `Ok(false)` when a run failed or the check drifted.
pub fn run(args: Args) -> Result<bool> {
    if let Some(configs) = arm_configs(&args)? {
        return run_arms(&args, configs);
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
    let configs = if paper {
        vec![paper_fixed_config(), paper_adaptive_config()]
    } else {
        args.configs
            .iter()
            .map(|p| load(p))
            .collect::<Result<Vec<_>>>()?
    };
    let configs = configs.into_iter().zip(sources(&args)).collect();
    let outcome = study::run::<PlanarReport, 2>(request(&args, configs)?)?;
    let mut ok = outcome.ok;
    if args.check {
        ok &= check(
            &outcome.runs,
            [outcome.ratios.get("paper").copied(), None],
            &outcome.accuracy,
            EXPECTED_JSON,
        )?;
    }
    Ok(ok)
}

/// Run arm scenarios: the tool point's study, or the whole pose's when every scenario has
/// `[pose]` (a mix is refused: their tables and figures differ).
fn run_arms(args: &Args, configs: Vec<(ArmScenarioConfig, String)>) -> Result<bool> {
    let (poses, points): (Vec<_>, Vec<_>) = configs.iter().partition(|(c, _)| c.pose.is_some());
    if poses.is_empty() {
        if args.check {
            bail!(
                "--check compares the planar paper study or --study panda-pose: drop --check (or \
                 --study / the arm scenarios)"
            );
        }
        return Ok(study::run::<ArmReport, 3>(request(args, configs)?)?.ok);
    }
    if !points.is_empty() {
        let list = |v: &[&(ArmScenarioConfig, String)]| {
            v.iter()
                .map(|(c, from)| format!("`{}` ({from})", c.name))
                .collect::<Vec<_>>()
                .join(", ")
        };
        bail!(
            "the scenarios mix the tool point's study ({}) and the whole pose's ({}): run them \
             separately",
            list(&points),
            list(&poses)
        );
    }
    let canonical = args.study == Some(Study::PandaPose)
        && args.t_final.is_none()
        && args.dt.is_none()
        && args.set.is_empty();
    if args.check && !canonical {
        bail!(
            "--check of a pose study compares the canonical runs of --study panda-pose: drop \
             --config, --urdf, --t-final, --dt and --set (or --check)"
        );
    }
    if args.check && args.no_accuracy_check {
        bail!(
            "--check compares the DOPRI5 agreement too, which --no-accuracy-check skips: drop one"
        );
    }
    let outcome = study::run::<crate::pose_study::PoseReport, 6>(request(args, configs)?)?;
    let mut ok = outcome.ok;
    if args.check {
        let torque = crate::pose_study::torque_ratios(
            &outcome
                .runs
                .iter()
                .map(|r| r.name.clone())
                .collect::<Vec<_>>(),
            |i| {
                let r = &outcome.runs[i];
                let o = r
                    .metrics
                    .orientation
                    .map_or(f64::NAN, |o| o.cost_torque_n2m2s);
                (o, r.completed())
            },
        );
        ok &= check(
            &outcome.runs,
            [
                outcome.ratios.get("panda-pose").copied(),
                torque.get("panda-pose").copied(),
            ],
            &outcome.accuracy,
            EXPECTED_POSE_JSON,
        )?;
    }
    Ok(ok)
}

/// The planar study's part of the pipeline: the paper's figures, its table, its summary.
struct PlanarReport;

impl Report<2> for PlanarReport {
    type Study = Scenario;

    fn replay_scenario(c: &ScenarioConfig) -> Result<hri_api::Scenario, hri_api::ApiError> {
        hri_api::Scenario::planar(c.clone())
    }

    fn figure_plan(names: &[String]) -> Vec<(String, Figure)> {
        figure_plan(names)
    }

    fn panels(
        figure: Figure,
        runs: &[ScenarioRun],
        _kappa: &[f64],
        settle: &[f64],
    ) -> Result<Vec<Panel<'static>>> {
        panels(figure, runs, settle)
    }

    fn print_table(
        runs: &[ScenarioRun],
        _kappa: &[f64],
        ratios: &BTreeMap<String, f64>,
        accuracy: &[AccuracyCheck],
    ) {
        print_table(runs, ratios.get("paper").copied(), accuracy)
    }

    fn write_summary(
        p: SummaryParts<ScenarioConfig, 2>,
        w: &mut dyn std::io::Write,
    ) -> std::io::Result<()> {
        let summary = Summary {
            runs: p.runs,
            paper_cost_c: BTreeMap::from([
                ("paper-fixed".to_string(), PAPER_C_FIXED),
                ("paper-adaptive".to_string(), PAPER_C_ADAPTIVE),
            ]),
            ratio_adaptive_over_fixed: p.ratios.get("paper").copied(),
            ratio_withheld: p.ratios_withheld.get("paper").cloned(),
            paper_ratio: PAPER_C_ADAPTIVE / PAPER_C_FIXED,
            accuracy_check: p.accuracy,
            sensing_check: p.sensing,
            overrides: p.overrides,
            scenarios: p.scenarios,
        };
        serde_json::to_writer_pretty(&mut *w, &summary)?;
        writeln!(w)
    }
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
        if let Some(line) = a.failure_line() {
            println!("{line}");
            continue;
        }
        println!(
            "accuracy: {} C with RK4 = {:.6}, with DOPRI5 (rtol 1e-8) = {:.6}, relative difference {:.2e}",
            a.scenario, a.cost_c_rk4, a.cost_c_dopri5, a.rel_diff
        );
    }
}

/// A figure of `m` by its key in the expected values: a field (`cost_c_n2s`), an element of a
/// per-axis one (`final_b_r[1]`), or a nested one (`orientation.max_e1_rad`).
fn metric<const M: usize>(m: &hri_scenarios::Metrics<M>, key: &str) -> Option<f64> {
    let mut v = serde_json::to_value(m).ok()?;
    let (path, idx) = match key.split_once('[') {
        Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
        None => (key, None),
    };
    for part in path.split('.') {
        v = v.get(part)?.clone();
    }
    match idx {
        Some(i) => v.get(i)?.as_f64(),
        None => v.as_f64(),
    }
}

/// The runs' figures, the pair's ratios `[force, torque]` and the DOPRI5 agreement against the
/// expected values of `expected_json`.
fn check<const M: usize>(
    runs: &[ScenarioRun<M>],
    [ratio, torque_ratio]: [Option<f64>; 2],
    acc: &[AccuracyCheck],
    expected_json: &str,
) -> Result<bool> {
    let exp: Expected = serde_json::from_str(expected_json).context("the expected values")?;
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
    if let (Some(q), Some(t)) = (torque_ratio, &exp.ratio_torque_adaptive_over_fixed) {
        report("ratio_torque_adaptive_over_fixed".into(), q, t);
    }
    for a in acc {
        let torque = a.torque.as_ref().map(|t| ("τ", t.rel_diff));
        for (what, rel) in std::iter::once(("", a.rel_diff)).chain(torque) {
            let pass = rel <= exp.dopri5_agreement_rel;
            println!(
                "check {:<44} {:>14.2e} limit {:.0e} {}",
                format!("{}: |C{what}_rk4 − C{what}_dopri5|/C{what}", a.scenario),
                rel,
                exp.dopri5_agreement_rel,
                if pass { "ok" } else { "DRIFT" }
            );
            ok &= pass;
        }
    }
    println!("{}", if ok { "check passed" } else { "check FAILED" });
    Ok(ok)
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
            .map(|&(label, color, name)| Ok(line(label, color, pts(&t, &col(r, name)?))))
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
                        ..line(labels[0], BLACK_, pts(&t, &col(r, des[k])?))
                    },
                    line(labels[1], RED_, pts(&t, &col(r, act[k])?)),
                    Series {
                        stroke: Stroke::Dotted,
                        ..line(labels[2], BLUE_, pts(&t, &col(r, refn[k])?))
                    },
                ],
                equal_axes: false,
            })
        })
        .collect()
}

/// The figures of runs with these names, with their file stems (each written as `.png` and
/// `.svg`): the paper's figure names for the paper's two runs, `<name>_<what>` for any other.
/// Known before the runs, so that every output can be checked before the work.
fn figure_plan(names: &[String]) -> Vec<(String, Figure)> {
    let mut plan = Vec::new();
    for (i, name) in names.iter().enumerate() {
        if name == "paper-fixed" {
            let f = Figure::FixedTracking(i);
            plan.push((f.stem("fig5"), f));
            continue;
        }
        let paper = name == "paper-adaptive";
        for (number, f) in [
            ("fig3a", Figure::Positions(i)),
            ("fig3b", Figure::Velocities(i)),
            ("fig3c", Figure::Path(i)),
            ("fig3d", Figure::ModelError(i)),
            ("fig4a", Figure::Impedance(i)),
            ("fig4b", Figure::Force(i)),
        ] {
            let stem = if paper { f.stem(number) } else { f.stem(name) };
            plan.push((stem, f));
        }
    }
    let find = |n: &str| names.iter().position(|m| m == n);
    if let (Some(adaptive), Some(fixed)) = (find("paper-adaptive"), find("paper-fixed")) {
        let f = Figure::Comparison { fixed, adaptive };
        plan.push((f.stem("fig6"), f));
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
        Figure::Path(i) => path_panels(&runs[i])?,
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
        Figure::Impedance(i) => impedance_panels(&runs[i])?,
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
        Figure::Comparison { adaptive, fixed } => comparison_panels(&runs[adaptive], &runs[fixed])?,
        Figure::OrientationError(_)
        | Figure::RotationalImpedance(_)
        | Figure::TorqueComparison { .. } => {
            bail!("the planar report draws no `{}` figure", figure.what())
        }
    })
}

/// The end effector's path against the plan.
fn path_panels(r: &ScenarioRun) -> Result<Vec<Panel<'static>>> {
    Ok(vec![Panel {
        title: format!("End-effector path ({})", label(r)),
        x_label: "x1 (m)",
        y_label: "x2 (m)",
        series: vec![
            // The same look as the tracking figures: the plan dashed black, the
            // robot solid red.
            Series {
                stroke: Stroke::Dashed,
                ..line(
                    "desired x_d",
                    BLACK_,
                    pts(&col(r, ch::X_D1)?, &col(r, ch::X_D2)?),
                )
            },
            line("actual x", RED_, pts(&col(r, ch::X1)?, &col(r, ch::X2)?)),
        ],
        equal_axes: true,
    }])
}

/// The impedance in use: `B_r` and `K_r` per axis.
fn impedance_panels(r: &ScenarioRun) -> Result<Vec<Panel<'static>>> {
    Ok(vec![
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
    ])
}

/// The human's force per axis and its norm, adaptive against fixed (Fig. 6).
fn comparison_panels(a: &ScenarioRun, f: &ScenarioRun) -> Result<Vec<Panel<'static>>> {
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
                    line("adaptive", BLUE_, pts(&ta, &col(a, name)?)),
                    line("fixed", RED_, pts(&tf, &col(f, name)?)),
                ],
                equal_axes: false,
            })
        })
        .chain(std::iter::once(Ok(Panel {
            title: format!("‖f_H‖: adaptive vs fixed impedance{}", stopped(&[a, f])),
            x_label: "time (s)",
            y_label: "‖f_H‖ (N)",
            series: vec![
                line("adaptive", PURPLE_, pts(&ta, &col(a, ch::F_H_NORM)?)),
                line("fixed", ORANGE_, pts(&tf, &col(f, ch::F_H_NORM)?)),
            ],
            equal_axes: false,
        })))
        .collect::<Result<_>>()
}
