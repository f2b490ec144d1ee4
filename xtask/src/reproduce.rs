//! `cargo xtask reproduce`: the paper's Section 4 study.

use crate::plot::{self, BLACK_, BLUE_, GREEN_, ORANGE_, PURPLE_, Panel, RED_, Series};
use anyhow::{Context, Result, bail};
use hri_scenarios::{
    IntegratorConfig, RunSummary, Scenario, ScenarioConfig, ScenarioRun, paper_adaptive_config,
    paper_fixed_config, write_csv,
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
pub struct Args {
    /// Output folder.
    #[arg(long, default_value = "target/reproduce")]
    out: PathBuf,
    /// Run these scenario files instead of the paper's two (repeatable).
    #[arg(long = "config", value_name = "FILE")]
    configs: Vec<PathBuf>,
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
    /// `inner.kappa_e_m=0.8`; VALUE in TOML syntax, a bare word is a string). Repeatable.
    #[arg(long = "set", value_name = "PATH=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
    /// Skip the DOPRI5 accuracy check.
    #[arg(long)]
    no_accuracy_check: bool,
    /// Skip the figures.
    #[arg(long)]
    no_plots: bool,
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
struct AccuracyCheck {
    scenario: String,
    cost_c_rk4: f64,
    cost_c_dopri5: f64,
    rel_diff: f64,
    dopri5_steps: u64,
    dopri5_sim_wall_s: f64,
}

#[derive(Serialize)]
struct Summary {
    runs: Vec<RunSummary>,
    paper_cost_c: BTreeMap<String, f64>,
    ratio_adaptive_over_fixed: Option<f64>,
    paper_ratio: f64,
    accuracy_check: Vec<AccuracyCheck>,
    overrides: BTreeMap<String, serde_json::Value>,
}

fn apply_overrides(cfg: &mut ScenarioConfig, args: &Args) -> Result<()> {
    if let Some(t) = args.t_final {
        cfg.time.t_final_s = t;
        cfg.time.settle_time_s = cfg.time.settle_time_s.min(0.5 * t.max(0.0));
    }
    if let Some(dt) = args.dt {
        match &mut cfg.simulation.integrator {
            IntegratorConfig::Rk4 { dt_s } => *dt_s = dt,
            IntegratorConfig::Dopri5 { .. } => {
                bail!(
                    "--dt sets the RK4 step, but scenario `{}` uses DOPRI5",
                    cfg.name
                )
            }
        }
    }
    for (path, value) in crate::sweep::parse_sets(&args.set)? {
        *cfg = cfg
            .with_value(&path, value)
            .with_context(|| format!("--set {path}: scenario `{}`", cfg.name))?;
    }
    Ok(())
}

/// Read a scenario file.
pub(crate) fn load(path: &Path) -> Result<ScenarioConfig> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    ScenarioConfig::from_toml(&text).with_context(|| format!("in {}", path.display()))
}

fn with_dopri(cfg: &ScenarioConfig) -> ScenarioConfig {
    let mut c = cfg.clone();
    c.simulation.integrator = IntegratorConfig::Dopri5 {
        rtol: 1e-8,
        atol: 1e-10,
        h_max_s: None,
    };
    c.name = format!("{}-dopri5", cfg.name);
    c
}

/// Run, print, write; `Ok(false)` when a run failed or the check drifted.
pub fn run(args: Args) -> Result<bool> {
    let paper = args.configs.is_empty();
    if args.check && (!paper || args.t_final.is_some() || args.dt.is_some() || !args.set.is_empty())
    {
        bail!(
            "--check compares the canonical paper runs: drop --config, --t-final, --dt and --set"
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
    for c in &mut configs {
        apply_overrides(c, &args)?;
    }
    let scenarios = configs
        .iter()
        .map(|c| Scenario::new(c.clone()).with_context(|| format!("scenario `{}`", c.name)))
        .collect::<Result<Vec<_>>>()?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;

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
            .filter_map(|(c, r)| {
                let s = Scenario::new(with_dopri(c)).ok()?;
                let d = s.run();
                let (a, b) = (r.metrics.cost_c_n2s, d.metrics.cost_c_n2s);
                Some(AccuracyCheck {
                    scenario: c.name.clone(),
                    cost_c_rk4: a,
                    cost_c_dopri5: b,
                    rel_diff: (a - b).abs() / b.abs().max(f64::MIN_POSITIVE),
                    dopri5_steps: d.stats.accepted,
                    dopri5_sim_wall_s: d.sim_wall_s,
                })
            })
            .collect()
    };

    let mut ok = true;
    for r in &runs {
        let path = write_csv(r, &args.out)?;
        if let Some(f) = &r.failure {
            ok = false;
            eprintln!(
                "run `{}` stopped at t = {} s: {} (partial trace kept in {})",
                r.name,
                f.t_s,
                f.message,
                path.display()
            );
        }
    }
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
    for (path, value) in crate::sweep::parse_sets(&args.set)? {
        overrides.insert(path, serde_json::to_value(value)?);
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
    };
    let summary_path = args.out.join("summary.json");
    std::fs::write(&summary_path, serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("writing {}", summary_path.display()))?;
    if !args.no_plots {
        figures(&runs, &args.out)?;
    }
    println!("\nwrote {}", args.out.display());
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

fn col(r: &ScenarioRun, name: &str) -> Vec<f64> {
    r.trace.column(name).unwrap_or_default()
}

fn pts(t: &[f64], v: &[f64]) -> Vec<(f64, f64)> {
    t.iter().copied().zip(v.iter().copied()).collect()
}

fn series<'a>(label: &'a str, color: plotters::style::RGBColor, p: Vec<(f64, f64)>) -> Series<'a> {
    Series {
        label,
        color,
        points: p,
        dashed: false,
    }
}

/// A time-series panel of trace channels: `(legend, colour, channel)` each.
fn time_panel(
    r: &ScenarioRun,
    title: String,
    y_label: &'static str,
    lines: &[(&'static str, plotters::style::RGBColor, &str)],
) -> Panel<'static> {
    let t = col(r, "t");
    Panel {
        title,
        x_label: "time (s)",
        y_label,
        series: lines
            .iter()
            .map(|&(label, color, ch)| series(label, color, pts(&t, &col(r, ch))))
            .collect(),
        equal_axes: false,
    }
}

fn tracking_panels(r: &ScenarioRun, what: &str) -> Vec<Panel<'static>> {
    let t = col(r, "t");
    let (des, act, refn, unit, q) = if what == "pos" {
        (
            ["x_d1", "x_d2"],
            ["x1", "x2"],
            ["x_m1", "x_m2"],
            "position (m)",
            "Position",
        )
    } else {
        (
            ["x_d_dot1", "x_d_dot2"],
            ["x_dot1", "x_dot2"],
            ["x_m_dot1", "x_m_dot2"],
            "velocity (m/s)",
            "Velocity",
        )
    };
    (0..2)
        .map(|k| Panel {
            title: format!("{q}, axis {} ({})", k + 1, r.name),
            x_label: "time (s)",
            y_label: unit,
            series: vec![
                series("desired x_d", BLACK_, pts(&t, &col(r, des[k]))),
                series("actual x", RED_, pts(&t, &col(r, act[k]))),
                Series {
                    dashed: true,
                    ..series("reference x_m", BLUE_, pts(&t, &col(r, refn[k])))
                },
            ],
            equal_axes: false,
        })
        .collect()
}

fn figures(runs: &[ScenarioRun], out: &Path) -> Result<()> {
    let find = |n: &str| runs.iter().find(|r| r.name == n);
    let mut jobs: Vec<(PathBuf, Vec<Panel>)> = Vec::new();
    let adaptive = find("paper-adaptive");
    let fixed = find("paper-fixed");
    // Per-scenario figures for any run; the paper's figure names for the paper runs.
    for r in runs {
        let (f3, f5) = match r.name.as_str() {
            "paper-adaptive" => (true, false),
            "paper-fixed" => (false, true),
            _ => (false, false),
        };
        let stem = |paper: &str, generic: &str| {
            if f3 {
                out.join(paper)
            } else {
                out.join(format!("{}_{generic}", r.name))
            }
        };
        if f5 {
            let mut p = tracking_panels(r, "pos");
            p.extend(tracking_panels(r, "vel"));
            jobs.push((out.join("fig5_fixed_tracking"), p));
            continue;
        }
        jobs.push((
            stem("fig3a_positions", "positions"),
            tracking_panels(r, "pos"),
        ));
        jobs.push((
            stem("fig3b_velocities", "velocities"),
            tracking_panels(r, "vel"),
        ));
        jobs.push((
            stem("fig3c_path", "path"),
            vec![Panel {
                title: format!("End-effector path ({})", r.name),
                x_label: "x1 (m)",
                y_label: "x2 (m)",
                series: vec![
                    series("desired x_d", RED_, pts(&col(r, "x_d1"), &col(r, "x_d2"))),
                    series("actual x", BLUE_, pts(&col(r, "x1"), &col(r, "x2"))),
                ],
                equal_axes: true,
            }],
        ));
        jobs.push((
            stem("fig3d_model_error", "model_error"),
            vec![time_panel(
                r,
                format!("Model-following error e1 = x_m − x ({})", r.name),
                "e1 (m)",
                &[
                    ("e1, axis 1", BLUE_, "e1_1"),
                    ("e1, axis 2", RED_, "e1_2"),
                    ("‖e1‖", GREEN_, "e1_norm"),
                ],
            )],
        ));
        jobs.push((
            stem("fig4a_impedance", "impedance"),
            vec![
                time_panel(
                    r,
                    format!("Damping B_r ({})", r.name),
                    "B_r (N·s/(m·kg))",
                    &[
                        ("B_r, axis 1", BLUE_, "b_r1"),
                        ("B_r, axis 2", RED_, "b_r2"),
                    ],
                ),
                time_panel(
                    r,
                    format!("Stiffness K_r = (B_r/2)² ({})", r.name),
                    "K_r (N/(m·kg))",
                    &[
                        ("K_r, axis 1", BLUE_, "k_r1"),
                        ("K_r, axis 2", RED_, "k_r2"),
                    ],
                ),
            ],
        ));
        jobs.push((
            stem("fig4b_force", "force"),
            vec![time_panel(
                r,
                format!("Human force f_H ({})", r.name),
                "f_H (N)",
                &[
                    ("f_H, axis 1", BLUE_, "f_h1"),
                    ("f_H, axis 2", RED_, "f_h2"),
                ],
            )],
        ));
    }
    if let (Some(a), Some(f)) = (adaptive, fixed) {
        let (ta, tf) = (col(a, "t"), col(f, "t"));
        let panels = (0..2)
            .map(|k| {
                let name = ["f_h1", "f_h2"][k];
                Panel {
                    title: format!(
                        "Interaction force, axis {}: adaptive vs fixed impedance",
                        k + 1
                    ),
                    x_label: "time (s)",
                    y_label: "f_H (N)",
                    series: vec![
                        series("adaptive", BLUE_, pts(&ta, &col(a, name))),
                        series("fixed", RED_, pts(&tf, &col(f, name))),
                    ],
                    equal_axes: false,
                }
            })
            .chain(std::iter::once(Panel {
                title: "‖f_H‖: adaptive vs fixed impedance".into(),
                x_label: "time (s)",
                y_label: "‖f_H‖ (N)",
                series: vec![
                    series("adaptive", PURPLE_, pts(&ta, &col(a, "f_h_norm"))),
                    series("fixed", ORANGE_, pts(&tf, &col(f, "f_h_norm"))),
                ],
                equal_axes: false,
            }))
            .collect();
        jobs.push((out.join("fig6_force_comparison"), panels));
    }
    jobs.par_iter()
        .map(|(stem, panels)| plot::figure(stem, panels))
        .collect::<Result<Vec<()>>>()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    fn args(cli: &[&str]) -> Args {
        Cli::try_parse_from(std::iter::once("reproduce").chain(cli.iter().copied()))
            .expect("valid options")
            .args
    }

    #[test]
    fn set_changes_every_scenario_and_names_the_option_and_scenario_on_error() {
        let a = args(&[
            "--set",
            "inner.kappa_e_m=0.8",
            "--set",
            "inner.law=quadratic",
        ]);
        for mut c in [paper_fixed_config(), paper_adaptive_config()] {
            apply_overrides(&mut c, &a).unwrap();
            assert_eq!(c.inner.kappa_e_m, 0.8);
            assert_eq!(c.inner.law, hri_blf::ControlLaw::Quadratic);
        }
        let mut c = paper_fixed_config();
        let e = format!(
            "{:#}",
            apply_overrides(&mut c, &args(&["--set", "outer.nosuch=1"])).unwrap_err()
        );
        assert!(
            e.contains("--set outer.nosuch") && e.contains("paper-fixed") && e.contains("= 1"),
            "{e}"
        );
        let e = run(args(&["--check", "--set", "inner.ks=100"]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("--set"), "{e}");
    }
}
