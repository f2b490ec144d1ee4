//! The planar study's configuration: what a user writes in TOML, validated into a runnable
//! [`crate::Scenario`].

use hri_blf::InnerLoopConfig;
use hri_impedance::ImpedanceConfig;
use hri_loop::sensing::SensingConfig;
use hri_loop::{HumanConfig, SimulationConfig, TimeConfig};
use hri_manipulator::{Elbow, TwoLinkConfig};
use serde::{Deserialize, Serialize};

/// A whole scenario: plant, human, desired motion, controllers, simulation settings.
///
/// Read, written and changed by path through [`hri_loop::StudyConfig`]: `with_value` adds a
/// key missing from its table (an optional field, e.g. `disturbances.force_limit_n`) and sets
/// every element when a number is given where the configuration holds an array of numbers
/// (both axes of a per-axis gain, e.g. `outer.mode.eta`); the ranges are checked by
/// [`crate::Scenario`]'s `new`, as for a file.
///
/// ```
/// use hri_scenarios::{Scenario, Study, StudyConfig, paper_adaptive_config, toml::Value};
///
/// let cfg = paper_adaptive_config()
///     .with_value("outer.mode.eta", Value::Float(0.3))? // both axes
///     .with_value("time.t_final_s", Value::Float(5.0))?;
/// assert!(Scenario::new(cfg).is_ok());
/// let e = paper_adaptive_config().with_value("inner.kapa_e_m", Value::Float(1.0));
/// assert!(e.unwrap_err().to_string().contains("inner.kapa_e_m"));
/// # Ok::<(), hri_scenarios::OverrideError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioConfig {
    /// Short name, used for output file names.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Times of the run.
    pub time: TimeConfig,
    /// How the loop is simulated.
    pub simulation: SimulationConfig,
    /// The robot.
    pub robot: RobotConfig,
    /// Initial conditions.
    pub initial: InitialConfig,
    /// The human's intended motion `x_d`.
    pub desired: TrajectoryConfig,
    /// The human limb.
    pub human: HumanConfig,
    /// The inner loop (Section 3.2).
    pub inner: InnerLoopConfig,
    /// The reference model and outer loop (Section 3.3).
    pub outer: ImpedanceConfig,
    /// Sensor and actuator imperfections (none by default).
    #[serde(default)]
    pub disturbances: DisturbanceConfig,
    /// What the controller is given of the human's force (beyond the paper): the exact force
    /// by default.
    #[serde(default, skip_serializing_if = "SensingConfig::is_exact")]
    pub sensing: SensingConfig,
}

/// The robot: the planar two-link arm of Section 4, and the elbow branch used to place it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// The arm's physical parameters (`[robot.arm]`).
    pub arm: TwoLinkConfig,
    /// Inverse-kinematics branch for the initial configuration.
    #[serde(default)]
    pub elbow: Elbow,
    /// A friction on both joints that the arm's model (and so the controller and a momentum
    /// observer, `[sensing] kind = "joint_torques"`) does not know (beyond the paper); none by
    /// default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_friction: Option<hri_loop::sensing::JointFriction>,
}

/// Initial conditions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialConfig {
    /// End-effector position `x(0)` (m).
    pub x_m: [f64; 2],
    /// End-effector velocity `ẋ(0)` (m/s).
    pub x_dot_m_s: [f64; 2],
    /// Reference-model offset `x_b(0) = x_m(0) − x_d(0)` (m). Not stated in the paper;
    /// canonical 0 (the reference starts on the desired trajectory).
    #[serde(default)]
    pub x_b_m: [f64; 2],
    /// `ẋ_b(0)` (m/s); canonical 0.
    #[serde(default)]
    pub x_b_dot_m_s: [f64; 2],
}

/// The desired (human-intended) trajectory `x_d(t)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TrajectoryConfig {
    /// `x_d = c + r [cos(ωt + φ), sin(ωt + φ)]` (the paper: `c = [1, 1]`, `r = 0.5`, `ω = 1`).
    Circle {
        /// Centre `c` (m).
        centre_m: [f64; 2],
        /// Radius `r` (m), `> 0`.
        radius_m: f64,
        /// Angular rate `ω` (rad/s).
        angular_rate_rad_s: f64,
        /// Phase `φ` (rad).
        #[serde(default)]
        phase_rad: f64,
    },
    /// A fixed point.
    Fixed {
        /// Position (m).
        position_m: [f64; 2],
    },
}

/// Imperfect sensors and actuators. Noise is seeded, so runs stay deterministic.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceConfig {
    /// Seed of the noise generator.
    #[serde(default)]
    pub seed: u64,
    /// Standard deviation of white noise on the measured force (N), per sample.
    #[serde(default)]
    pub force_noise_n: f64,
    /// Constant bias on the measured force (N).
    #[serde(default)]
    pub force_bias_n: [f64; 2],
    /// Standard deviation of noise on the measured position (m).
    #[serde(default)]
    pub position_noise_m: f64,
    /// Standard deviation of noise on the measured velocity (m/s).
    #[serde(default)]
    pub velocity_noise_m_s: f64,
    /// Symmetric saturation of the Cartesian command per axis (N); none when absent.
    #[serde(default)]
    pub force_limit_n: Option<f64>,
    /// Force spikes on the measured force: `[period_s, duration_s, magnitude_n]`.
    #[serde(default)]
    pub force_spikes: Option<[f64; 3]>,
}
