//! Closed-loop pHRI scenarios: the plant, the human and both controllers wired together.
//!
//! The plant (`hri-manipulator`) and the controllers (`hri-blf`, `hri-impedance`) meet only here,
//! and only through measured signals: the controllers see `x`, `ẋ`, `f_H`, `t` and the planned
//! `x_d(t)` with its derivatives, never the robot model.
//!
//! A scenario is a TOML file ([`ScenarioConfig`]) validated into a [`Scenario`] (every error names
//! the field and the value), run into a [`ScenarioRun`] (trace, [`Metrics`], failure if any). The
//! paper's Section 4 study ships as [`paper_adaptive`] and [`paper_fixed`], read from
//! `scenarios/paper-adaptive.toml` and `scenarios/paper-fixed.toml`.
//! Any value of a configuration can be changed by its path in the file
//! ([`ScenarioConfig::with_value`], e.g. `"inner.kappa_e_m"`), and many variants run in parallel
//! with [`sweep::run_many`].
//!
//! # Example
//!
//! ```
//! use hri_scenarios::{Scenario, paper_adaptive_config};
//!
//! let mut cfg = paper_adaptive_config();
//! cfg.time.t_final_s = 1.0; // a quick look
//! cfg.time.settle_time_s = 0.5;
//! let run = Scenario::new(cfg)?.run();
//! assert!(run.completed());
//! assert!(run.metrics.cost_c_n2s > 0.0);
//! # Ok::<(), hri_scenarios::ScenarioError>(())
//! ```

mod arrays;
mod closed_loop;
mod config;
pub mod coupled;
mod metrics;
mod output;
mod overrides;
pub mod plant;
pub mod replay;
mod run;
mod scenario;
mod study;
pub mod sweep;
mod trajectory;

pub use closed_loop::{CHANNELS, JointLimitFault, LoopFault, Snapshot, channel, inner_signals};
pub use config::read_config;
pub use config::{
    DisturbanceConfig, HumanConfig, InitialConfig, IntegratorConfig, LoopConfig, RobotConfig,
    ScenarioConfig, SimulationConfig, TimeConfig, TrajectoryConfig,
};
pub use hri_cascade::{Cascade, CascadeFault, CascadeState, Period};
/// The output discipline ([`hri_output`]): its errors and records appear in this crate's API.
pub use hri_output;
/// The trace a run records ([`ScenarioRun::trace`]).
pub use hri_sim::Trace;
pub use metrics::Metrics;
pub use output::{
    RunSummary, trace_file_name, trace_file_names, write_csv, write_trace, write_trace_csv,
};
pub use overrides::{OverrideError, with_value_in};
pub use run::{RunFailure, ScenarioRun};
pub use scenario::{
    ConfiguredHuman, MAX_NAME_LEN, MAX_PATH_PHASE_PER_STEP_RAD, PlanarLoop, PlanarPlant, Scenario,
    check_barrier_start, check_name, check_path_rate, check_run, outer_loop,
};
pub use study::{
    Checkpoint, ClosedLoop, LoopParts, Progress, START_STEPS, Study, StudyConfig,
    explain_start_fault, integrator_for, loop_step_s, run_times,
};
/// The TOML crate, whose `Value` [`ScenarioConfig::with_value`] takes.
pub use toml;
pub use trajectory::{Desired, Noise};

/// Errors of reading or building a scenario: one variant per part of the scenario, each keeping
/// the error of the crate that refused the value as its [`std::error::Error::source`]. The
/// message of the whole chain, field and value included, is [`hri_config::chain`] (or `{:#}`
/// through `anyhow`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The TOML did not parse: bad syntax, a wrong type, a missing or unknown key (the source
    /// names it).
    #[error("scenario file")]
    Parse(#[source] toml::de::Error),
    /// A checkpoint could not be written as TOML.
    #[error("writing the checkpoint")]
    Write(#[source] toml::ser::Error),
    /// An array of the scenario has another number of elements than the field holds (a
    /// fixed-size array given too long or too short), from a file or from
    /// [`ScenarioConfig::with_value`] alike.
    #[error("`{field}`: expected an array of {expected} elements, found {found}")]
    Shape {
        /// The array's dotted path, e.g. `robot.arm.link_masses_kg`.
        field: String,
        /// The length the field holds.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A value of the scenario's own tables (`time`, `simulation`, `initial`, `desired`,
    /// `disturbances`, `name`) is out of its range.
    #[error(transparent)]
    Value(#[from] hri_config::ValueError),
    /// A rule across fields does not hold (the message names the fields and their values).
    #[error("invalid `{field}`: {message}")]
    Invalid {
        /// The field (TOML path).
        field: String,
        /// What is wrong, with the values.
        message: String,
    },
    /// The times give a trace larger than the simulator allows.
    #[error("`time.t_final_s` / `time.output_interval_s`")]
    Times(#[source] hri_sim::SimConfigError),
    /// The robot's parameters (`[robot.arm]`).
    #[error("in `robot.arm`")]
    Robot(#[source] hri_manipulator::ConfigError),
    /// No start posture of an arm puts its tool at the plan's start (`robot.start_posture_rad`,
    /// `initial.offset_m`): out of reach, or outside the joint limits (the source says which).
    #[error("`robot.start_posture_rad` / `initial.offset_m`: no start posture")]
    StartPosture(#[source] hri_manipulator::IkError),
    /// The arm cannot start at `initial.x_m` with `initial.x_dot_m_s`.
    #[error("`initial.x_m` / `initial.x_dot_m_s`: not a state the arm can start in")]
    Start(#[source] hri_manipulator::KinematicsError),
    /// The human limb (`[human]`).
    #[error("in `human`")]
    Human(#[source] hri_human::HumanConfigError),
    /// The inner loop (`[inner]`).
    #[error("in `inner`")]
    Inner(#[source] hri_blf::ConfigError),
    /// The reference model and outer loop (`[outer]`).
    #[error("in `outer`")]
    Outer(#[source] hri_impedance::ConfigError),
    /// The reference model's start (`initial.x_b_m`, `initial.x_b_dot_m_s`).
    #[error("`initial.x_b_m` / `initial.x_b_dot_m_s`")]
    OuterStart(#[source] hri_impedance::ConfigError),
    /// The fixed-at-start mode could not freeze the impedance at `t = 0`.
    #[error("in `outer`: the impedance frozen at t = 0")]
    Frozen(#[source] hri_impedance::StartError),
}

/// The shipped paper scenario with adaptive impedance (Section 4, first case).
pub const PAPER_ADAPTIVE_TOML: &str = include_str!("../scenarios/paper-adaptive.toml");
/// The shipped paper scenario with fixed impedance (Section 4, comparison).
pub const PAPER_FIXED_TOML: &str = include_str!("../scenarios/paper-fixed.toml");

/// The paper's adaptive case as a configuration.
pub fn paper_adaptive_config() -> ScenarioConfig {
    // The shipped file is parsed and validated by this crate's tests: cannot fail.
    ScenarioConfig::from_toml(PAPER_ADAPTIVE_TOML).expect("the shipped scenario parses")
}

/// The paper's fixed case as a configuration.
pub fn paper_fixed_config() -> ScenarioConfig {
    // The shipped file is parsed and validated by this crate's tests: cannot fail.
    ScenarioConfig::from_toml(PAPER_FIXED_TOML).expect("the shipped scenario parses")
}

/// The paper's adaptive case, validated.
pub fn paper_adaptive() -> Scenario {
    // As above: cannot fail.
    Scenario::new(paper_adaptive_config()).expect("the shipped scenario is valid")
}

/// The paper's fixed case, validated.
pub fn paper_fixed() -> Scenario {
    // As above: cannot fail.
    Scenario::new(paper_fixed_config()).expect("the shipped scenario is valid")
}

/// The README's Rust snippets, compiled and run as doctests so that they cannot rot.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

#[cfg(test)]
mod tests;
