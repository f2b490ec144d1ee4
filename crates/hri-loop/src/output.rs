//! Writing runs: CSV traces with units (whole or absent under their final names), and a
//! JSON-ready summary.

use crate::{Metrics, ScenarioRun};
use hri_output::{FileRecord, OutputError};
use hri_sim::Trace;
use serde::Serialize;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// What `summary.json` records for one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary<const M: usize = 2> {
    /// Scenario name.
    pub name: String,
    /// Whether the run reached `t_final`.
    pub completed: bool,
    /// The fault, if any.
    pub failure: Option<crate::RunFailure>,
    /// Figures of merit.
    pub metrics: Metrics<M>,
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
    /// Each joint's speed and effort against its description's limits (absent where the
    /// joints have none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub joint_limits: Vec<crate::JointPeaks>,
    /// The joints' excursions over those limits, in words (absent when none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub limit_excursions: Vec<String>,
}

impl<const M: usize> From<&ScenarioRun<M>> for RunSummary<M> {
    fn from(r: &ScenarioRun<M>) -> Self {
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
            joint_limits: r.joints.clone(),
            limit_excursions: r.limit_excursions(),
        }
    }
}

/// Write a trace as CSV into `w`: a header `name [unit]`, then one row per sample.
pub fn write_trace(trace: &Trace, w: &mut dyn Write) -> io::Result<()> {
    let mut w = csv::Writer::from_writer(w);
    let header: Vec<String> = trace
        .names()
        .iter()
        .zip(trace.units())
        .map(|(n, u)| format!("{n} [{u}]"))
        .collect();
    w.write_record(&header)?;
    // `Display` of an f64 is the shortest string that reads back to the same bits.
    for row in trace.iter_rows() {
        w.write_record(row.iter().map(|v| v.to_string()))?;
    }
    w.flush()
}

/// Why a trace could not be read back.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TraceReadError {
    /// The CSV could not be read.
    #[error("trace: {0}")]
    Csv(#[from] csv::Error),
    /// A header cell is not `name [unit]`.
    #[error("trace: header column {column} is `{cell}`, not `name [unit]`")]
    Header {
        /// The column (from 0).
        column: usize,
        /// What it holds.
        cell: String,
    },
    /// A cell is not a number.
    #[error("trace: row {row}, column `{channel}`: `{cell}` is not a number")]
    Value {
        /// The data row (from 1).
        row: usize,
        /// The column's channel.
        channel: String,
        /// What it holds.
        cell: String,
    },
    /// A row has another number of cells than the header.
    #[error("trace: row {row} has {got} values, the header {expected}")]
    Width {
        /// The data row (from 1).
        row: usize,
        /// Its cells.
        got: usize,
        /// The header's.
        expected: usize,
    },
}

/// A trace as [`write_trace`] wrote it (`name [unit]` headers, one row per output), read back
/// with every value bit for bit.
pub fn read_trace(r: impl io::Read) -> Result<Trace, TraceReadError> {
    let mut csv = csv::Reader::from_reader(r);
    let channels = csv
        .headers()?
        .iter()
        .enumerate()
        .map(|(column, cell)| {
            cell.strip_suffix(']')
                .and_then(|c| c.split_once(" ["))
                .map(|(n, u)| (n.to_string(), u.to_string()))
                .ok_or_else(|| TraceReadError::Header {
                    column,
                    cell: cell.to_string(),
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut values = Vec::new();
    let mut rows = 0;
    for (k, record) in csv.records().enumerate() {
        let record = record?;
        if record.len() != channels.len() {
            return Err(TraceReadError::Width {
                row: k + 1,
                got: record.len(),
                expected: channels.len(),
            });
        }
        for (cell, (channel, _)) in record.iter().zip(&channels) {
            values.push(cell.parse::<f64>().map_err(|_| TraceReadError::Value {
                row: k + 1,
                channel: channel.clone(),
                cell: cell.to_string(),
            })?);
        }
        rows += 1;
    }
    let refs: Vec<(&str, &str)> = channels
        .iter()
        .map(|(n, u)| (n.as_str(), u.as_str()))
        .collect();
    let mut trace = Trace::new(&refs, rows);
    for row in values.chunks_exact(channels.len().max(1)) {
        if let Some(slot) = trace.next_row() {
            slot.copy_from_slice(row);
        }
    }
    Ok(trace)
}

/// Write a trace as a CSV file ([`write_trace`]) atomically: `path` holds the whole trace or
/// what it held before, never a part ([`hri_output::write_atomic`]).
pub fn write_trace_csv(trace: &Trace, path: &Path) -> Result<FileRecord, OutputError> {
    hri_output::write_atomic(path, |w| write_trace(trace, w))
}

/// The file names of a run's trace: `[<name>.csv, <name>.incomplete.csv]`, the second for a run
/// that stopped early, so that a partial trace is never mistaken for a whole one.
pub fn trace_file_names(name: &str) -> [String; 2] {
    [format!("{name}.csv"), format!("{name}.incomplete.csv")]
}

/// The name of `run`'s trace file (see [`trace_file_names`]) and the other one, which an
/// earlier run may have left.
pub fn trace_file_name<const M: usize>(run: &ScenarioRun<M>) -> (String, String) {
    let [whole, partial] = trace_file_names(&run.name);
    if run.completed() {
        (whole, partial)
    } else {
        (partial, whole)
    }
}

/// Write a run's trace as `<dir>/<name>.csv`, or `<name>.incomplete.csv` for a run that stopped
/// early ([`trace_file_name`]), atomically, and remove the other name if an earlier run left it,
/// so the directory never holds both. Returns the path written.
pub fn write_csv<const M: usize>(run: &ScenarioRun<M>, dir: &Path) -> Result<PathBuf, OutputError> {
    let (name, other) = trace_file_name(run);
    let path = dir.join(name);
    write_trace_csv(&run.trace, &path)?;
    let stale = dir.join(other);
    match std::fs::remove_file(&stale) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => Err(OutputError::Io {
            path: stale,
            op: "removing an earlier run's trace",
            source: e,
        }),
        _ => Ok(path),
    }
}
