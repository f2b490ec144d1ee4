//! The closed loop of any study: where a plant, the human and both controllers meet, through
//! measured signals only, and the one runner that runs, pauses and resumes it.
//!
//! The plant (`hri-manipulator`) and the controllers (`hri-blf`, `hri-impedance`) meet only here:
//! the controllers see `x`, `ẋ`, `f_H`, `t` and the planned `x_d(t)` with its derivatives, never
//! the robot model. A study (the planar study of the paper in `hri-scenarios`, the arms in 3-D
//! in `hri-arm`) validates its configuration into [`LoopParts`] — a [`plant::Plant`], both
//! loops, the [`coupled::Interface`] of its sensors and actuator, its start and times — and
//! [`ClosedLoop`] runs them: continuous ([`coupled::ContinuousClosedLoop`], both loops'
//! states integrated with the plant) or sampled ([`coupled::SampledClosedLoop`], the cascade
//! stepped at its period), to a [`ScenarioRun`] (trace, [`Metrics`], failure if any), with
//! [`Checkpoint`]s. The [`Study`] trait is what the front ends (xtask, the sweeps, Python) need
//! of any study; [`sweep`] runs many variants of any study in parallel.
//!
//! Shared by every study's configuration: [`TimeConfig`], [`SimulationConfig`],
//! [`HumanConfig`], the strict reader [`read_config`], values by path ([`with_value_in`]), and
//! the checks ([`check_run`], [`check_name`], [`check_barrier_start`], [`outer_loop`], ...).

mod arrays;
mod checks;
mod closed_loop;
mod config;
pub mod coupled;
mod error;
mod joints;
mod metrics;
mod output;
mod overrides;
pub mod plant;
mod run;
pub mod sensing;
mod signals;
mod study;
pub mod sweep;

pub use checks::{
    ConfiguredHuman, MAX_NAME_LEN, MAX_PATH_PHASE_PER_STEP_RAD, MAX_STEPS, check_barrier_start,
    check_name, check_path_rate, check_run, outer_loop,
};
pub use closed_loop::{CHANNELS, JointLimitFault, LoopFault, Snapshot, channel, inner_signals};
pub use config::{
    HumanConfig, IntegratorConfig, LoopConfig, SimulationConfig, TimeConfig, read_config,
};
pub use hri_cascade::{Cascade, CascadeFault, CascadeState, Period};
/// What the human's force is computed from ([`Study::human_force`]).
pub use hri_human::HumanSignals;
/// The output discipline ([`hri_output`]): its errors and records appear in this crate's API.
pub use hri_output;
/// The trace a run records ([`ScenarioRun::trace`]).
pub use hri_sim::Trace;
pub use joints::{JointPeaks, JointRateFault, JointWatch, OverLimit, Quantity, limit_excursions};
pub use metrics::{Metrics, OrientationMetrics};
pub use output::{
    RunSummary, TraceReadError, read_trace, trace_file_name, trace_file_names, write_csv,
    write_trace, write_trace_csv,
};
pub use overrides::{OverrideError, value_at_in, with_value_in, with_values_in};
pub use run::{RunFailure, ScenarioRun, cost_ratio};
pub use signals::{Desired, Noise};
pub use study::{
    Checkpoint, ClosedLoop, LoopParts, Progress, START_STEPS, Study, StudyConfig,
    explain_start_fault, integrator_for, loop_step_s, run_times,
};
/// The TOML crate, whose `Value` [`with_value_in`] takes.
pub use toml;

pub use error::{ScenarioError, SharedError, read_scenario_file};
