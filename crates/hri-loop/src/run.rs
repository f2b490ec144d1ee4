//! The result of a run, whichever loop produced it.

use crate::closed_loop::LoopFault;
use crate::metrics::Metrics;
use hri_sim::{SimError, Stats, Trace};
use serde::Serialize;

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunFailure {
    /// Time of the fault (s).
    pub t_s: f64,
    /// The fault, in words, naming the signal and value (a state component by its name in the
    /// layout, e.g. `w2[0]`).
    pub message: String,
    /// The fault itself, typed: the loop's ([`SimError::Fault`] with the [`LoopFault`]) or the
    /// integrator's.
    #[serde(skip)]
    pub fault: SimError<LoopFault>,
}

/// The result of one run. The trace and metrics cover the run up to its end or its fault.
#[derive(Debug, Clone)]
pub struct ScenarioRun<const M: usize = 2> {
    /// The scenario's name.
    pub name: String,
    /// The recorded channels.
    pub trace: Trace,
    /// Figures of merit.
    pub metrics: Metrics<M>,
    /// Each joint's speed and effort against its description's limits (empty where the
    /// plant's joints have none, as the planar arm's): see [`crate::JointPeaks::exceeded`].
    pub joints: Vec<crate::JointPeaks>,
    /// `None` when the run reached `t_final`.
    pub failure: Option<RunFailure>,
    /// Integrator counters.
    pub stats: Stats,
    /// Controller samples (sampled loop).
    pub samples: u64,
    /// Wall time of the integration alone, without building or output (s).
    pub sim_wall_s: f64,
    /// The final flat state.
    pub final_state: Vec<f64>,
}

impl<const M: usize> ScenarioRun<M> {
    /// Whether the run reached `t_final` without a fault.
    pub fn completed(&self) -> bool {
        self.failure.is_none()
    }

    /// The joints' excursions over their description's limits, in words (empty when none).
    pub fn limit_excursions(&self) -> Vec<String> {
        crate::joints::limit_excursions(&self.joints)
    }
}

/// `C(adaptive) / C(fixed)` of a pair of runs, each given as its `C` (N²·s) and whether it
/// completed: only when both reached their final time. A run that stopped at a fault has `C`
/// over a shorter span, and a ratio of two spans is not the comparison the study makes.
pub fn cost_ratio(adaptive: (f64, bool), fixed: (f64, bool)) -> Option<f64> {
    (adaptive.1 && fixed.1).then(|| adaptive.0 / fixed.0)
}
