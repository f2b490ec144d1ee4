//! What the planar study (`reproduce`) and the arm studies (`reproduce --study`) share: the
//! DOPRI5 accuracy check of a run, and writing the runs' traces.

use anyhow::{Result, bail};
use hri_output::RunOutputs;
use hri_scenarios::{
    IntegratorConfig, ScenarioRun, SimulationConfig, TimeConfig, trace_file_name, write_trace,
};
use serde::Serialize;

/// The integrator of the accuracy check: DOPRI5 at tight tolerances.
pub(crate) const DOPRI5_CHECK: IntegratorConfig = IntegratorConfig::Dopri5 {
    rtol: 1e-8,
    atol: 1e-10,
    h_max_s: None,
};

/// C of a run with RK4 against the same scenario with [`DOPRI5_CHECK`].
#[derive(Serialize)]
pub(crate) struct AccuracyCheck {
    pub(crate) scenario: String,
    pub(crate) cost_c_rk4: f64,
    pub(crate) cost_c_dopri5: f64,
    pub(crate) rel_diff: f64,
    pub(crate) dopri5_steps: u64,
    pub(crate) dopri5_sim_wall_s: f64,
}

impl AccuracyCheck {
    /// The check of the RK4 run `rk4` by the DOPRI5 run `dopri5` of the same scenario.
    pub(crate) fn of<const M: usize>(rk4: &ScenarioRun<M>, dopri5: &ScenarioRun<M>) -> Self {
        let (a, b) = (rk4.metrics.cost_c_n2s, dopri5.metrics.cost_c_n2s);
        Self {
            scenario: rk4.name.clone(),
            cost_c_rk4: a,
            cost_c_dopri5: b,
            rel_diff: (a - b).abs() / b.abs().max(f64::MIN_POSITIVE),
            dopri5_steps: dopri5.stats.accepted,
            dopri5_sim_wall_s: dopri5.sim_wall_s,
        }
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
    if let Some(t) = t_final {
        time.t_final_s = t;
        // The metrics "after settling" need a settle time below the final time: a short look
        // keeps the second half.
        if t.is_finite() && t > 0.0 && time.settle_time_s >= t {
            time.settle_time_s = 0.5 * t;
            also.push(("time.settle_time_s".to_string(), 0.5 * t));
        }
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
