//! Many scenario variants in parallel (rayon), each a full independent run.

use crate::{Metrics, RunFailure, Scenario, ScenarioConfig};
use rayon::prelude::*;
use serde::Serialize;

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
    pub metrics: Option<Metrics>,
    /// Why the run stopped early, if it did.
    pub failure: Option<RunFailure>,
    /// Wall time of the integration (s).
    pub sim_wall_s: f64,
}

/// Run every configuration on rayon's current thread pool, calling `progress` after each run
/// (from the worker threads). Results come back in input order; an invalid configuration gives a
/// result with `invalid` set rather than stopping the sweep.
pub fn run_many(configs: &[ScenarioConfig], progress: impl Fn() + Sync) -> Vec<SweepResult> {
    configs
        .par_iter()
        .enumerate()
        .map(|(index, cfg)| {
            let r = run_one(index, cfg.clone());
            progress();
            r
        })
        .collect()
}

/// Run one configuration as variant `index` of a sweep: its result, with `invalid` set when the
/// configuration does not validate.
pub fn run_one(index: usize, cfg: ScenarioConfig) -> SweepResult {
    let name = cfg.name.clone();
    match Scenario::new(cfg) {
        Err(e) => SweepResult {
            index,
            name,
            invalid: Some(hri_config::chain(&e)),
            metrics: None,
            failure: None,
            sim_wall_s: 0.0,
        },
        Ok(s) => {
            let run = s.run();
            SweepResult {
                index,
                name: run.name.clone(),
                invalid: None,
                metrics: Some(run.metrics),
                failure: run.failure,
                sim_wall_s: run.sim_wall_s,
            }
        }
    }
}
