//! Writing runs: CSV traces with units, and a JSON-ready summary.

use crate::{Metrics, ScenarioError, ScenarioRun};
use hri_sim::Trace;
use serde::Serialize;
use std::path::Path;

/// What `summary.json` records for one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub name: String,
    /// Whether the run reached `t_final`.
    pub completed: bool,
    /// The fault, if any.
    pub failure: Option<crate::RunFailure>,
    /// Figures of merit.
    pub metrics: Metrics,
    /// Wall time of the integration alone (s).
    pub sim_wall_s: f64,
    /// Accepted integrator steps.
    pub steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Controller samples (sampled loop).
    pub samples: u64,
    /// Trace rows written.
    pub trace_rows: usize,
}

impl From<&ScenarioRun> for RunSummary {
    fn from(r: &ScenarioRun) -> Self {
        Self {
            name: r.name.clone(),
            completed: r.completed(),
            failure: r.failure.clone(),
            metrics: r.metrics,
            sim_wall_s: r.sim_wall_s,
            steps: r.stats.accepted,
            rhs_evals: r.stats.rhs_evals,
            samples: r.samples,
            trace_rows: r.trace.rows(),
        }
    }
}

/// Write a trace as CSV: a header `name [unit]`, then one row per sample.
pub fn write_trace_csv(trace: &Trace, path: &Path) -> Result<(), ScenarioError> {
    let io = |e: &dyn std::fmt::Display| ScenarioError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut w = csv::Writer::from_path(path).map_err(|e| io(&e))?;
    let header: Vec<String> = trace
        .names()
        .iter()
        .zip(trace.units())
        .map(|(n, u)| format!("{n} [{u}]"))
        .collect();
    w.write_record(&header).map_err(|e| io(&e))?;
    // `Display` of an f64 is the shortest string that reads back to the same bits.
    for row in trace.iter_rows() {
        w.write_record(row.iter().map(|v| v.to_string()))
            .map_err(|e| io(&e))?;
    }
    w.flush().map_err(|e| io(&e))?;
    Ok(())
}

/// Write a run's trace as `<dir>/<name>.csv`; a run that stopped early is written as
/// `<name>.incomplete.csv`, so a partial trace is never mistaken for a whole one. Returns the
/// path written.
pub fn write_csv(run: &ScenarioRun, dir: &Path) -> Result<std::path::PathBuf, ScenarioError> {
    let file = if run.completed() {
        format!("{}.csv", run.name)
    } else {
        format!("{}.incomplete.csv", run.name)
    };
    let path = dir.join(file);
    write_trace_csv(&run.trace, &path)?;
    Ok(path)
}
