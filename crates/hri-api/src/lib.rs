//! The one boundary between the library and its front ends (**beyond the paper**): the Python
//! package (`crates/hri-py`), the C ABI (`crates/hri-c`) and the commands (`xtask`) translate
//! this crate's calls into their own forms, and decide nothing themselves. Everything here has
//! run-time sizes and a slice interface, so that a front end needs no generic code:
//!
//! - [`Scenario`]: a scenario of any study, its kind found once from its text
//!   ([`StudyKind::of`]); its runs ([`RunRecord`], [`Figures`]), changes, sweeps ([`Sweep`]),
//!   the study pair ([`run_pair`]) and the controller and arm it describes.
//! - The controllers for a task of 2, 3 or 6 axes (6: the whole pose) ([`Cascade`], [`Supervised`], [`InnerLoop`],
//!   [`ImpedanceLoop`]), made from a [`ControllerSpec`]: `step` over slices, allocation-free;
//!   the state saved into and restored from a flat buffer ([`StateLayout`]).
//! - The one list of a controller's faults ([`Fault`]: a stable code and name per fault).
//! - An arm's model of 3 to 7 joints ([`Arm`]) with the plant's own map from a task command to
//!   joint torques through the drives ([`Arm::joint_torques`]).
//! - The human's force as a robot measures it: a wrist sensor's pipeline ([`ForceSensor`]) and
//!   the momentum observer of an [`Arm`] ([`ForceObserver`]), `step` over slices, their state
//!   as flat values.
//! - One error ([`ApiError`]) whose variants are the kinds a front end tells apart.
//!
//! ```
//! use hri_api::{Case, Scenario, Supervised};
//!
//! let scenario = Scenario::paper(Case::Adaptive)?;
//! let mut c = Supervised::new(scenario.controller_spec(), 1e-3, 3.0)?;
//! let (x, zero) = ([1.1, 0.6], [0.0; 2]);
//! let mut tau = [0.0; 2];
//! c.step(0.0, [&x, &zero, &[1.5, 1.0], &zero, &zero, &zero], &mut tau)
//!     .expect("a good sample");
//! assert!(tau.iter().all(|t| t.is_finite()));
//! # Ok::<(), hri_api::ApiError>(())
//! ```

mod arm;
mod controller;
mod error;
mod fault;
pub mod replay;
mod sensing;
mod study;

pub use arm::{Arm, ArmError, DriveReport, JointTorquesOut, bundled_arm};
pub use controller::{
    Adapted, Cascade, ControllerSpec, INNER_SIGNALS, ImpedanceLoop, InnerLoop, OUTER_OUTPUTS,
    SIGNALS, SampleError, StateError, StateLayout, StepError, Supervised, TASK_DIMS,
    check_task_dim, outer_signals,
};
pub use error::{ApiError, finite, sized};
pub use fault::{Fault, Faulted, action_name};
pub use sensing::{
    BiasConfig, ForceObserver, ForceSensor, ObserverConfig, ObserverFault, SensingError,
    SensorFault, TorqueQuadrature, WrenchSensorConfig,
};
pub use study::{
    Case, Desired, Figures, PairResult, REPLAY_SIGNALS, Replay, RunRecord, Scenario, StudyKind,
    Sweep, derive, paper_pair, paper_replay, run_many, run_pair, study_pairs,
};

/// The library's types a front end names (configurations, options, sweeps' inputs).
pub use hri_arm::{
    ArmRobotConfig, ArmScenarioConfig, ArmStudyOptions, BundledArm, Choice, DerivedStudy,
    MAX_JOINTS, MIN_JOINTS,
};
pub use hri_cascade::{ImpedanceConfig, InnerLoopConfig, SafeAction, WatchdogFault};
pub use hri_config::{Problem, ValueError, chain};
pub use hri_loop::sweep::{AnyMetrics, SweepResult};
pub use hri_loop::{JointPeaks, OverLimit, RunFailure, Trace, read_scenario_file, toml};
pub use hri_manipulator::{DriveLimitsConfig, PostureConfig};
pub use hri_sweep::{AnySpec, Shard, Summary, SweepError, SweepInput};
