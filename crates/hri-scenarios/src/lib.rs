//! The paper's planar study: the two-link arm held by a human, on the closed loop of any study
//! ([`hri_loop`], re-exported here, where the plant and the controllers meet through measured
//! signals only).
//!
//! A scenario is a TOML file ([`ScenarioConfig`]) validated into a [`Scenario`] (every error names
//! the field and the value), run into a [`ScenarioRun`] (trace, [`Metrics`], failure if any). The
//! paper's Section 4 study ships as [`paper_adaptive`] and [`paper_fixed`], read from
//! `scenarios/paper-adaptive.toml` and `scenarios/paper-fixed.toml`.
//! Any value of a configuration can be changed by its path in the file
//! ([`ScenarioConfig::with_value`], e.g. `"inner.kappa_e_m"`), and many variants run in parallel
//! with [`sweep::run_many`] (of this study or any other).
//!
//! # Example
//!
//! ```
//! use hri_scenarios::{Scenario, Study, paper_adaptive_config};
//!
//! let mut cfg = paper_adaptive_config();
//! cfg.time.t_final_s = 1.0; // a quick look
//! cfg.time.settle_time_s = 0.5;
//! let run = Scenario::new(cfg)?.run();
//! assert!(run.completed());
//! assert!(run.metrics.cost_c_n2s > 0.0);
//! # Ok::<(), hri_scenarios::ScenarioError>(())
//! ```

mod config;
pub mod replay;
mod scenario;
mod trajectory;

pub use config::{DisturbanceConfig, InitialConfig, RobotConfig, ScenarioConfig, TrajectoryConfig};
/// The closed loop of any study, on which the planar study runs ([`hri_loop`]): its types are
/// this crate's too, so that the planar study needs one dependency.
pub use hri_loop::*;
pub use scenario::{PlanarLoop, PlanarPlant, Scenario};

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
