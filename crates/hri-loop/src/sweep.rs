//! Many scenario variants of any study in parallel (rayon), each a full independent run.

use crate::error::ScenarioError;
use crate::{Metrics, RunFailure, Study, StudyConfig};
use rayon::prelude::*;
use serde::Serialize;

/// The figures of merit of a run of any study: the planar study's two task axes, an arm's
/// three or an arm's whole pose, as one type for the sweeps' tables and the Python package. Serialised as the
/// [`Metrics`] it holds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum AnyMetrics {
    /// A planar run's (`M = 2`).
    Planar(Metrics<2>),
    /// A run's in 3-D (`M = 3`).
    Spatial(Metrics<3>),
    /// A pose run's (`M = 6`: position and orientation, their figures apart).
    Pose(Metrics<6>),
}

impl AnyMetrics {
    /// [`Metrics::columns`].
    pub fn columns(&self) -> Vec<(String, f64)> {
        match self {
            AnyMetrics::Planar(m) => m.columns(),
            AnyMetrics::Spatial(m) => m.columns(),
            AnyMetrics::Pose(m) => m.columns(),
        }
    }

    /// `C` (N²·s), of the force (a pose run's torque: [`Self::orientation`]).
    pub fn cost_c_n2s(&self) -> f64 {
        match self {
            AnyMetrics::Planar(m) => m.cost_c_n2s,
            AnyMetrics::Spatial(m) => m.cost_c_n2s,
            AnyMetrics::Pose(m) => m.cost_c_n2s,
        }
    }

    /// A pose run's orientation figures; `None` for a position task.
    pub fn orientation(&self) -> Option<&crate::OrientationMetrics> {
        match self {
            AnyMetrics::Pose(m) => m.orientation.as_ref(),
            _ => None,
        }
    }
}

impl From<Metrics<2>> for AnyMetrics {
    fn from(m: Metrics<2>) -> Self {
        AnyMetrics::Planar(m)
    }
}

impl From<Metrics<3>> for AnyMetrics {
    fn from(m: Metrics<3>) -> Self {
        AnyMetrics::Spatial(m)
    }
}

impl From<Metrics<6>> for AnyMetrics {
    fn from(m: Metrics<6>) -> Self {
        AnyMetrics::Pose(m)
    }
}

/// The outcome of one variant of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepResult {
    /// Position of the variant in the input.
    pub index: usize,
    /// The scenario's name.
    pub name: String,
    /// The configuration error, if the variant was invalid (the whole chain, field and value).
    pub invalid: Option<String>,
    /// Metrics of the run (absent when invalid).
    pub metrics: Option<AnyMetrics>,
    /// Why the run stopped early, if it did.
    pub failure: Option<RunFailure>,
    /// The joints' excursions over their description's speed and effort limits, in words
    /// ([`crate::ScenarioRun::limit_excursions`]; empty when none).
    pub limit_excursions: Vec<String>,
    /// Wall time of the integration (s).
    pub sim_wall_s: f64,
}

/// Run every configuration of study `S` on rayon's current thread pool, calling `progress`
/// after each run (from the worker threads). Results come back in input order; an invalid
/// configuration gives a result with `invalid` set rather than stopping the sweep.
pub fn run_many<S: Study<M>, const M: usize>(
    configs: &[S::Config],
    progress: impl Fn() + Sync,
) -> Vec<SweepResult>
where
    AnyMetrics: From<Metrics<M>>,
{
    configs
        .par_iter()
        .enumerate()
        .map(|(index, cfg)| {
            let r = run_one::<S, M>(index, cfg.clone());
            progress();
            r
        })
        .collect()
}

/// Run one configuration of study `S` as variant `index` of a sweep: its result, with
/// `invalid` set when the configuration does not validate.
pub fn run_one<S: Study<M>, const M: usize>(index: usize, cfg: S::Config) -> SweepResult
where
    AnyMetrics: From<Metrics<M>>,
{
    let name = cfg.name().to_string();
    match S::new(cfg) {
        Err(e) => SweepResult {
            index,
            name,
            invalid: Some(hri_config::chain(&e)),
            metrics: None,
            failure: None,
            limit_excursions: Vec::new(),
            sim_wall_s: 0.0,
        },
        Ok(s) => {
            let run = s.run();
            SweepResult {
                index,
                name: run.name.clone(),
                invalid: None,
                metrics: Some(run.metrics.into()),
                limit_excursions: run.limit_excursions(),
                failure: run.failure,
                sim_wall_s: run.sim_wall_s,
            }
        }
    }
}

/// The columns of the figures of merit of study `S`'s runs ([`Metrics::columns`]).
pub fn metric_columns<const M: usize>() -> Vec<String> {
    Metrics::<M>::undefined()
        .columns()
        .into_iter()
        .map(|(n, _)| n)
        .collect()
}

/// [`metric_columns`] of a study whose controller is given the force `sensing` says: the
/// estimate's figures after the rest when it is not the exact force.
pub fn metric_columns_sensed<const M: usize>(
    sensing: &crate::sensing::SensingConfig,
) -> Vec<String> {
    let mut m = Metrics::<M>::undefined();
    if !sensing.is_exact() {
        m.sensing = Some(crate::sensing::SensingMetrics::undefined(sensing.kind(), M));
    }
    m.columns().into_iter().map(|(n, _)| n).collect()
}

/// A configuration a sweep can vary: the link from it to the study that checks and runs it,
/// so that a sweep of any study needs only its configuration's type.
pub trait Sweepable: StudyConfig {
    /// Validate with its study's checks, without running (a sweep checks its variants first).
    fn check(&self) -> Result<(), ScenarioError>;

    /// Run as variant `index` of a sweep ([`run_one`] of its study).
    fn run_variant(self, index: usize) -> SweepResult;

    /// The columns of the figures of merit of its study's runs ([`metric_columns`]): the same
    /// for every configuration of one study kind.
    fn metric_columns(&self) -> Vec<String>;
}
