//! The one study pipeline of `cargo xtask reproduce`, for any [`Study`]: the command line's
//! changes, validation, the files planned and locked before the work, the runs one after the
//! other, the DOPRI5 accuracy check, the traces, the table, `summary.json`, the figures and the
//! manifest. What differs between the planar study and the arms in 3-D (the figures, the
//! table's columns, the summary's extra fields) is the study's [`Report`].

use crate::plot::{self, Panel, Series, Stroke};
use anyhow::{Context, Result, bail};
use hri_output::RunOutputs;
use hri_scenarios::{
    IntegratorConfig, RunSummary, ScenarioRun, SimulationConfig, Study, StudyConfig, TimeConfig,
    trace_file_name, trace_file_names, write_trace,
};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The integrator of the accuracy check: DOPRI5 at tight tolerances, within its step budget.
fn dopri5_check(max_steps: u64) -> IntegratorConfig {
    IntegratorConfig::Dopri5 {
        rtol: 1e-8,
        atol: 1e-10,
        h_max_s: None,
        max_steps: Some(max_steps),
    }
}

/// The accuracy check's step budget: this many times the RK4 run's steps (at least
/// [`CHECK_MIN_STEPS`]). DOPRI5 at [`dopri5_check`]'s tolerances takes about a quarter of the
/// paper's RK4 steps; a check that needs ten times as many is stopped and reported, not left
/// running for minutes.
pub(crate) const CHECK_STEPS_PER_RK4_STEP: u64 = 10;
/// The least step budget of the accuracy check.
pub(crate) const CHECK_MIN_STEPS: u64 = 100_000;

/// C of a run with RK4 against the same scenario with [`dopri5_check`].
#[derive(Debug, Clone, Serialize)]
pub(crate) struct AccuracyCheck {
    pub(crate) scenario: String,
    pub(crate) cost_c_rk4: f64,
    pub(crate) cost_c_dopri5: f64,
    /// `|C_rk4 − C_dopri5| / |C_dopri5|`; NaN (`null`) when the DOPRI5 run did not finish.
    pub(crate) rel_diff: f64,
    pub(crate) dopri5_steps: u64,
    pub(crate) dopri5_sim_wall_s: f64,
    /// Why the DOPRI5 run stopped before its final time, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) dopri5_failure: Option<String>,
    /// A pose run's: the torque's C by both integrators.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) torque: Option<TorqueAgreement>,
}

/// The torque's C of a pose run with RK4 against DOPRI5.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct TorqueAgreement {
    pub(crate) cost_torque_rk4: f64,
    pub(crate) cost_torque_dopri5: f64,
    /// `|C_rk4 − C_dopri5| / |C_dopri5|`; NaN when the DOPRI5 run did not finish.
    pub(crate) rel_diff: f64,
}

impl AccuracyCheck {
    /// The check of the RK4 run `rk4` by the DOPRI5 run `dopri5` of the same scenario.
    pub(crate) fn of<const M: usize>(rk4: &ScenarioRun<M>, dopri5: &ScenarioRun<M>) -> Self {
        let (a, b) = (rk4.metrics.cost_c_n2s, dopri5.metrics.cost_c_n2s);
        let failure = dopri5.failure.as_ref().map(|f| f.message.clone());
        let rel = |a: f64, b: f64| {
            if failure.is_some() {
                f64::NAN
            } else {
                (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
            }
        };
        let torque = rk4
            .metrics
            .orientation
            .zip(dopri5.metrics.orientation)
            .map(|(a, b)| TorqueAgreement {
                cost_torque_rk4: a.cost_torque_n2m2s,
                cost_torque_dopri5: b.cost_torque_n2m2s,
                rel_diff: rel(a.cost_torque_n2m2s, b.cost_torque_n2m2s),
            });
        Self {
            scenario: rk4.name.clone(),
            cost_c_rk4: a,
            cost_c_dopri5: b,
            rel_diff: rel(a, b),
            dopri5_steps: dopri5.stats.accepted,
            dopri5_sim_wall_s: dopri5.sim_wall_s,
            dopri5_failure: failure,
            torque,
        }
    }

    /// The line that says the check did not finish, if it did not.
    pub(crate) fn failure_line(&self) -> Option<String> {
        self.dopri5_failure.as_ref().map(|f| {
            format!(
                "accuracy `{}`: the DOPRI5 check did not finish ({f}): no agreement figure",
                self.scenario
            )
        })
    }
}

/// A run's name for a figure's title, marked when the run stopped before its final time, so
/// that a figure of a partial run is never taken for a finished one's.
pub(crate) fn label<const M: usize>(r: &ScenarioRun<M>) -> String {
    match &r.failure {
        Some(f) => format!("{}, STOPPED at t = {} s", r.name, f.t_s),
        None => r.name.clone(),
    }
}

/// The mark of a figure that compares `runs`: empty when all completed, else which stopped.
pub(crate) fn stopped<const M: usize>(runs: &[&ScenarioRun<M>]) -> String {
    let marks: Vec<String> = runs
        .iter()
        .filter(|r| r.failure.is_some())
        .map(|r| label(r))
        .collect();
    if marks.is_empty() {
        String::new()
    } else {
        format!(" [{}]", marks.join("; "))
    }
}

/// Write each run's trace (`<name>.csv`, or `<name>.incomplete.csv` for a run that stopped,
/// the other name removed) and say where each stopped run stopped, in the terminal and in the
/// manifest ([`RunOutputs::mark_incomplete`], which `verify` reports); `Ok(false)` when one
/// did.
pub(crate) fn write_traces<const M: usize>(
    outputs: &RunOutputs,
    runs: &[ScenarioRun<M>],
) -> Result<bool> {
    let mut ok = true;
    for r in runs {
        let (file, other) = trace_file_name(r);
        outputs.remove_stale(&other)?;
        let path = outputs.write(&file, |w| write_trace(&r.trace, w))?;
        if let Some(f) = &r.failure {
            ok = false;
            outputs.mark_incomplete(format!(
                "run `{}` stopped at t = {} s: {} (its trace {} is partial)",
                r.name, f.t_s, f.message, file
            ));
            eprintln!(
                "run `{}` stopped at t = {} s: {} (partial trace kept in {})",
                r.name,
                f.t_s,
                f.message,
                path.display()
            );
        }
    }
    Ok(ok)
}

/// `--t-final` and `--dt` on a scenario's `[time]` and `[simulation]` (the scenario `name`d in
/// the error). Returns what was changed besides what was asked (a settle time lowered to fit
/// `--t-final`), as `(path, value)`, so that it is said and recorded.
pub(crate) fn apply_times(
    name: &str,
    time: &mut TimeConfig,
    simulation: &mut SimulationConfig,
    t_final: Option<f64>,
    dt: Option<f64>,
) -> Result<Vec<(String, f64)>> {
    let mut also = Vec::new();
    if let Some(settle) = t_final.and_then(|t| time.set_final_time(t)) {
        also.push(("time.settle_time_s".to_string(), settle));
    }
    if let Some(dt) = dt {
        match &mut simulation.integrator {
            IntegratorConfig::Rk4 { dt_s } => *dt_s = dt,
            IntegratorConfig::Dopri5 { .. } => {
                bail!("--dt sets the RK4 step, but scenario `{name}` uses DOPRI5")
            }
        }
    }
    Ok(also)
}

/// A run of the pipeline: the scenarios with where each came from, and the command line.
pub(crate) struct Request<C> {
    /// Output folder.
    pub(crate) out: PathBuf,
    /// The scenarios, each with where it came from (for messages).
    pub(crate) configs: Vec<(C, String)>,
    /// The files read (none may be written).
    pub(crate) inputs: Vec<PathBuf>,
    /// Write each scenario as it runs, `<name>.toml`, beside the results (to rerun with
    /// `--config`).
    pub(crate) scenario_files: bool,
    /// `--t-final`.
    pub(crate) t_final: Option<f64>,
    /// `--dt`.
    pub(crate) dt: Option<f64>,
    /// `--set`, parsed.
    pub(crate) set: Vec<(String, toml::Value)>,
    /// Skip the DOPRI5 check.
    pub(crate) no_accuracy_check: bool,
    /// Skip the figures.
    pub(crate) no_plots: bool,
    /// Skip `replay.html`.
    pub(crate) no_replay: bool,
    /// Open the replay in headless Chromium, check it and save two screenshots.
    pub(crate) replay_screenshots: bool,
}

/// What the pipeline gives back for checks after it (the planar study's `--check`).
pub(crate) struct Outcome<const M: usize> {
    /// Whether every run completed.
    pub(crate) ok: bool,
    pub(crate) runs: Vec<ScenarioRun<M>>,
    /// `C(adaptive) / C(fixed)` of each pair `<stem>-adaptive` / `<stem>-fixed`, by stem.
    pub(crate) ratios: BTreeMap<String, f64>,
    pub(crate) accuracy: Vec<AccuracyCheck>,
}

/// What every study's `summary.json` holds, for [`Report::write_summary`] to lay out.
pub(crate) struct SummaryParts<C, const M: usize> {
    pub(crate) runs: Vec<RunSummary<M>>,
    pub(crate) ratios: BTreeMap<String, f64>,
    /// The pairs whose ratio is not given, with why (a run of the pair stopped at a fault).
    pub(crate) ratios_withheld: BTreeMap<String, String>,
    pub(crate) accuracy: Vec<AccuracyCheck>,
    /// Each measured-force run beside its exact-force run (none without `[sensing]`).
    pub(crate) sensing: Vec<crate::measured_force::SensingCheck>,
    /// What the command line changed (and what changed with it), by path.
    pub(crate) overrides: BTreeMap<String, serde_json::Value>,
    /// Every scenario exactly as it ran, after every change.
    pub(crate) scenarios: Vec<C>,
}

/// What a study kind adds to the pipeline.
pub(crate) trait Report<const M: usize> {
    /// The study.
    type Study: Study<M>;

    /// The figures of runs with these names, with their file stems (each written as `.png` and
    /// `.svg`), known before the runs so that every output is checked before the work.
    fn figure_plan(names: &[String]) -> Vec<(String, Figure)>;

    /// The panels of one figure of its plan; `kappa` and `settle` hold each run's `κ_e` (m)
    /// and settle time (s).
    fn panels(
        figure: Figure,
        runs: &[ScenarioRun<M>],
        kappa: &[f64],
        settle: &[f64],
    ) -> Result<Vec<Panel<'static>>>;

    /// The table printed after the runs.
    fn print_table(
        runs: &[ScenarioRun<M>],
        kappa: &[f64],
        ratios: &BTreeMap<String, f64>,
        accuracy: &[AccuracyCheck],
    );

    /// The boundary's scenario of one config, which the replay draws from.
    fn replay_scenario(
        config: &<Self::Study as Study<M>>::Config,
    ) -> Result<hri_api::Scenario, hri_api::ApiError>;

    /// `summary.json`'s text.
    fn write_summary(
        parts: SummaryParts<<Self::Study as Study<M>>::Config, M>,
        w: &mut dyn std::io::Write,
    ) -> std::io::Result<()>;
}

/// What a figure of a study's report draws and from which runs (indices into the runs): the one
/// vocabulary of the planar and the 3-D reports. Each report plans the figures it draws; a
/// figure's file stem is [`Figure::stem`] unless the report names it otherwise (the paper's
/// figure numbers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Figure {
    /// The tool's positions against the reference and the plan, per axis.
    Positions(usize),
    /// Its velocities, whole and after the settle time.
    Velocities(usize),
    /// The path, against the plan.
    Path(usize),
    /// The model-following error e1 = x_m − x, whole and after the settle time.
    ModelError(usize),
    /// The impedance B_r, K_r per axis.
    Impedance(usize),
    /// The human's force per axis.
    Force(usize),
    /// The positions and velocities on one page (the paper's Figure 5, of its fixed case).
    FixedTracking(usize),
    /// The human's force, adaptive against fixed.
    Comparison { fixed: usize, adaptive: usize },
    /// A pose run's orientation error `e1_o` against its barrier κ_o, whole and per axis.
    OrientationError(usize),
    /// A pose run's rotational impedance `B_r`, `K_r` per axis.
    RotationalImpedance(usize),
    /// The human's torque about the tool, adaptive against fixed.
    TorqueComparison { fixed: usize, adaptive: usize },
}

impl Figure {
    /// What it draws, as its file stem ends.
    pub(crate) fn what(self) -> &'static str {
        match self {
            Figure::Positions(_) => "positions",
            Figure::Velocities(_) => "velocities",
            Figure::Path(_) => "path",
            Figure::ModelError(_) => "model_error",
            Figure::Impedance(_) => "impedance",
            Figure::Force(_) => "force",
            Figure::FixedTracking(_) => "fixed_tracking",
            Figure::Comparison { .. } => "force_comparison",
            Figure::OrientationError(_) => "orientation_error",
            Figure::RotationalImpedance(_) => "rotational_impedance",
            Figure::TorqueComparison { .. } => "torque_comparison",
        }
    }

    /// Its file stem for the run (or the pair) named `of`: `<of>_<what>`.
    pub(crate) fn stem(self, of: &str) -> String {
        format!("{of}_{}", self.what())
    }
}

/// The command line's changes to one scenario: `--t-final`, `--dt`, then every `--set` in
/// order. Returns what was changed besides what was asked (a settle time lowered to fit
/// `--t-final`), as `(path, value)`, so that it is said and recorded.
pub(crate) fn apply<C: StudyConfig>(
    c: &mut C,
    t_final: Option<f64>,
    dt: Option<f64>,
    set: &[(String, toml::Value)],
) -> Result<Vec<(String, f64)>> {
    let name = c.name().to_string();
    let (time, simulation) = c.time_and_simulation_mut();
    let also = apply_times(&name, time, simulation, t_final, dt)?;
    for (path, value) in set {
        *c = c
            .with_value(path, value.clone())
            .with_context(|| format!("--set {path}: scenario `{}`", c.name()))?;
    }
    Ok(also)
}

/// The pairs `<stem>-fixed` / `<stem>-adaptive` among the names, as `(stem, fixed, adaptive)`.
pub(crate) fn pairs(names: &[String]) -> Vec<(String, usize, usize)> {
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    hri_api::study_pairs(&names)
}

/// Two scenarios of one run must not share a name: their files would overwrite each other
/// (compared without case, as some file systems do).
fn check_unique_names(names: &[String], sources: &[String]) -> Result<()> {
    for (i, n) in names.iter().enumerate() {
        if let Some(j) = names[..i].iter().position(|m| m.eq_ignore_ascii_case(n)) {
            bail!(
                "two scenarios are named `{n}` ({} and {}): their outputs would overwrite each \
                 other; give each scenario its own `name`",
                sources[j],
                sources[i]
            );
        }
    }
    Ok(())
}

/// Every file a run with these scenario names writes (both names of each trace: which one is
/// known only after the run).
fn planned_files<F>(names: &[String], plan: &[(String, F)]) -> Vec<String> {
    let mut files: Vec<String> = names.iter().flat_map(|n| trace_file_names(n)).collect();
    files.push("summary.json".into());
    for (stem, _) in plan {
        files.push(format!("{stem}.png"));
        files.push(format!("{stem}.svg"));
    }
    files
}

/// Run, print, write, for any study; `ok` is false when a run failed.
pub(crate) fn run<R: Report<M>, const M: usize>(
    req: Request<<R::Study as Study<M>>::Config>,
) -> Result<Outcome<M>> {
    let (configs, sources, also_changed) = changed_configs(&req)?;
    let scenarios = configs
        .iter()
        .zip(&sources)
        .map(|(c, from)| {
            R::Study::new(c.clone()).with_context(|| format!("scenario `{}` ({from})", c.name()))
        })
        .collect::<Result<Vec<_>>>()?;
    let names: Vec<String> = configs.iter().map(|c| c.name().to_string()).collect();
    check_unique_names(&names, &sources)?;
    let plan = if req.no_plots {
        Vec::new()
    } else {
        R::figure_plan(&names)
    };
    // Everything the run will write is checked, and the directory locked, before the work.
    let mut planned = planned_files(&names, &plan);
    if req.scenario_files {
        planned.extend(names.iter().map(|n| format!("{n}.toml")));
    }
    let t_final = longest_final_time(&configs);
    let shots_at = req.replay_screenshots.then_some(t_final);
    let replays = if req.no_replay {
        None
    } else {
        crate::replay::plan(shots_at, &mut planned);
        Some(
            configs
                .iter()
                .map(R::replay_scenario)
                .collect::<Result<Vec<_>, _>>()?,
        )
    };
    let planned: Vec<&str> = planned.iter().map(String::as_str).collect();
    // The files given and those the scenarios name (an arm's URDF), recorded in the manifest.
    let mut inputs: Vec<PathBuf> = req.inputs.clone();
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    for p in configs.iter().flat_map(StudyConfig::files_read) {
        if !inputs.iter().any(|i| absolute(i) == absolute(&p)) {
            inputs.push(p);
        }
    }
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    let outputs = RunOutputs::begin_reading(&req.out, crate::MANIFEST, &planned, &inputs)?;
    if req.scenario_files {
        write_scenario_files(&outputs, &configs, &sources)?;
    }
    // Each run's `sim_wall_s` is measured inside the run; runs go one after the other so the
    // wall times are not inflated by sharing the cores.
    let runs: Vec<ScenarioRun<M>> = scenarios.iter().map(Study::run).collect();
    // A stopped run is said (and its trace written) before the accuracy checks run.
    let ok = write_traces(&outputs, &runs)?;
    let accuracy = if req.no_accuracy_check {
        Vec::new()
    } else {
        accuracy_checks::<R::Study, M>(&configs, &runs)?
    };
    let sensing = crate::measured_force::checks::<R::Study, M>(&configs, &runs)?;
    let (ratios, ratios_withheld) = pair_ratios(&names, &runs);
    let kappa: Vec<f64> = scenarios.iter().map(Study::kappa_e_m).collect();
    R::print_table(&runs, &kappa, &ratios, &accuracy);
    crate::measured_force::print(&sensing);
    for (stem, why) in &ratios_withheld {
        println!("C adaptive / fixed ({stem}): not given, {why}");
    }
    let overrides = overrides_of(&req, also_changed)?;
    let settle: Vec<f64> = configs.iter().map(|c| c.time().settle_time_s).collect();
    outputs.write("summary.json", |w| {
        R::write_summary(
            SummaryParts {
                runs: runs.iter().map(RunSummary::from).collect(),
                ratios: ratios.clone(),
                ratios_withheld,
                accuracy: accuracy.clone(),
                sensing,
                overrides,
                scenarios: configs,
            },
            w,
        )
    })?;
    if let Some(scenarios) = &replays {
        crate::replay::finish(&outputs, scenarios, &runs, shots_at)?;
    }
    plan.par_iter()
        .map(|(stem, figure)| {
            plot::figure(&outputs, stem, &R::panels(*figure, &runs, &kappa, &settle)?)
        })
        .collect::<Result<Vec<()>>>()?;
    let files = outputs.files().len();
    let manifest = outputs.finish("xtask reproduce", crate::VERSION)?;
    println!(
        "\nwrote {files} files into {}, listed with their checksums in {}",
        req.out.display(),
        manifest.display()
    );
    Ok(Outcome {
        ok,
        runs,
        ratios,
        accuracy,
    })
}

/// The longest final time of the scenarios (s).
fn longest_final_time<C: StudyConfig>(configs: &[C]) -> f64 {
    configs
        .iter()
        .map(|c| c.time().t_final_s)
        .fold(0.0, f64::max)
}

/// `C(adaptive) / C(fixed)` of each pair `<stem>-fixed` / `<stem>-adaptive` whose runs both
/// completed ([`hri_scenarios::cost_ratio`]), and for the others why it is not given.
fn pair_ratios<const M: usize>(
    names: &[String],
    runs: &[ScenarioRun<M>],
) -> (BTreeMap<String, f64>, BTreeMap<String, String>) {
    let (mut ratios, mut withheld) = (BTreeMap::new(), BTreeMap::new());
    for (stem, f, a) in pairs(names) {
        let (fixed, adaptive) = (&runs[f], &runs[a]);
        let of = |r: &ScenarioRun<M>| (r.metrics.cost_c_n2s, r.completed());
        match hri_scenarios::cost_ratio(of(adaptive), of(fixed)) {
            Some(q) => {
                ratios.insert(stem, q);
            }
            None => {
                let why: Vec<String> = [fixed, adaptive]
                    .iter()
                    .filter(|r| !r.completed())
                    .map(|r| label(r))
                    .collect();
                let why = format!(
                    "a run stopped before its final time ({}): the C of different spans \
                     do not compare",
                    why.join("; ")
                );
                withheld.insert(stem, why);
            }
        }
    }
    (ratios, withheld)
}

/// The request's scenarios with the command line's changes applied, where each came from, and
/// what the changes lowered beside them (each said in the terminal).
#[allow(clippy::type_complexity)]
fn changed_configs<C: StudyConfig>(
    req: &Request<C>,
) -> Result<(Vec<C>, Vec<String>, BTreeMap<String, f64>)> {
    let mut configs = Vec::new();
    let mut sources = Vec::new();
    let mut also_changed = BTreeMap::new();
    for (c, from) in &req.configs {
        let mut c = c.clone();
        for (path, value) in apply(&mut c, req.t_final, req.dt, &req.set)? {
            println!(
                "note: scenario `{}`: {path} lowered to {value} s, below --t-final",
                c.name()
            );
            also_changed.insert(format!("{}: {path}", c.name()), value);
        }
        configs.push(c);
        sources.push(from.clone());
    }
    Ok((configs, sources, also_changed))
}

/// `<name>.toml` of each scenario as it runs, with where it came from.
fn write_scenario_files<C: StudyConfig>(
    outputs: &RunOutputs,
    configs: &[C],
    sources: &[String],
) -> Result<()> {
    for (c, from) in configs.iter().zip(sources) {
        outputs.write(&format!("{}.toml", c.name()), |w| {
            writeln!(
                w,
                "# Scenario `{}`, {}, as it runs (after the command line's changes):\n\
                 # edit it and rerun with `cargo xtask reproduce --config <this file> ...`.\n",
                one_line(c.name()),
                one_line(from)
            )?;
            w.write_all(c.to_toml().as_bytes())
        })?;
    }
    Ok(())
}

/// `text` for one line of a comment in a written file: its control characters (a newline in a
/// path) escaped as Rust writes them (`\n`), so that nothing spills out of the comment.
fn one_line(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// The DOPRI5 check of each run that was integrated by RK4 and completed (a stopped run has
/// nothing to compare over its span), in parallel, each within its step budget
/// ([`CHECK_STEPS_PER_RK4_STEP`]).
fn accuracy_checks<S: Study<M>, const M: usize>(
    configs: &[S::Config],
    runs: &[ScenarioRun<M>],
) -> Result<Vec<AccuracyCheck>>
where
    S::Config: Sync,
{
    configs
        .par_iter()
        .zip(runs)
        .filter(|(c, r)| {
            r.completed() && matches!(c.simulation().integrator, IntegratorConfig::Rk4 { .. })
        })
        .map(|(c, r)| {
            let mut d = c.clone();
            let budget = (CHECK_STEPS_PER_RK4_STEP * r.stats.accepted).max(CHECK_MIN_STEPS);
            d.time_and_simulation_mut().1.integrator = dopri5_check(budget);
            let s = S::new(d)
                .with_context(|| format!("the DOPRI5 accuracy check of `{}`", c.name()))?;
            Ok(AccuracyCheck::of(r, &s.run()))
        })
        .collect()
}

/// What the command line changed, for the summary: `--t-final`, `--dt`, each `--set` and what
/// they lowered beside them.
fn overrides_of<C>(
    req: &Request<C>,
    also_changed: BTreeMap<String, f64>,
) -> Result<BTreeMap<String, serde_json::Value>> {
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
    Ok(overrides)
}

/// A channel of a run's trace; a channel the trace does not hold is an error, not an empty line.
pub(crate) fn col<const M: usize>(r: &ScenarioRun<M>, name: &str) -> Result<Vec<f64>> {
    r.trace
        .column(name)
        .with_context(|| format!("run `{}` has no trace channel `{name}`", r.name))
}

/// Points `(a_i, b_i)`.
pub(crate) fn pts(a: &[f64], b: &[f64]) -> Vec<(f64, f64)> {
    a.iter().copied().zip(b.iter().copied()).collect()
}

/// A solid line.
pub(crate) fn line<'a>(
    label: &'a str,
    color: plotters::style::RGBColor,
    points: Vec<(f64, f64)>,
) -> Series<'a> {
    Series {
        label,
        color,
        points,
        stroke: Stroke::Solid,
    }
}
