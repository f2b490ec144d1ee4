//! The paper's scheme on a serial arm in 3-D (**beyond the paper**, whose study is the planar
//! two-link arm): the bundled Franka Emika Panda (7 joints) or Universal Robots UR5 (6 joints),
//! the tool point as the task (`M = 3`), the human's model (4) on each Cartesian axis, a 3-D
//! path ([`PathConfig`]), and the same two loops as the planar study, run on the same closed loop
//! ([`hri_loop::coupled`]).
//!
//! What the arm adds to the planar scenario, each an explicit field of [`ArmScenarioConfig`]:
//! the arm (`robot.model`), whether its own controller compensates gravity
//! (`robot.gravity_compensation`), the posture task in the null space of a redundant arm
//! (`robot.posture`), and the start posture (`robot.start_posture_rad`, from which
//! damped-least-squares IK places the tool at `x_d(0) + initial.offset_m`). The arm starts at
//! rest; a joint that leaves its limits while running stops the run with the joint named.
//!
//! # Example
//!
//! ```
//! use hri_arm::{ArmScenario, BundledArm, Study};
//!
//! // The shipped Panda study, fixed and adaptive impedance, shortened for a quick look.
//! let [mut fixed, mut adaptive] = BundledArm::Panda.study();
//! for c in [&mut fixed, &mut adaptive] {
//!     c.time.t_final_s = 2.0;
//!     c.time.settle_time_s = 1.0;
//! }
//! let (f, a) = (ArmScenario::new(fixed)?.run(), ArmScenario::new(adaptive)?.run());
//! assert!(f.completed() && a.completed());
//! assert_eq!(a.metrics.final_b_r.len(), 3); // one per Cartesian axis
//! assert!(a.metrics.max_e1_settled_m < 0.01); // the tool follows the reference model
//! assert!(a.trace.column("x3").is_some());
//! # Ok::<(), hri_arm::ScenarioError>(())
//! ```

use hri_blf::{InnerLoop, InnerLoopConfig};
use hri_cascade::Period;
use hri_impedance::{ImpedanceConfig, OuterSignals};
use hri_loop::JointWatch;
use hri_loop::coupled::Interface;
use hri_loop::plant::{ArmPlant, Plant};
use hri_loop::{
    ClosedLoop, ConfiguredHuman, LoopParts, check_barrier_start, check_name, check_path_rate,
    check_run, loop_step_s, outer_loop,
};
use hri_manipulator::{DriveLimits, PostureTask, RedundantArm, SerialChain};
use nalgebra::{SVector, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The unit of each joint's position in a trace: `m` for a prismatic joint, `rad` otherwise.
pub(crate) fn joint_units<const N: usize>(chain: &SerialChain<N>) -> [&'static str; N] {
    std::array::from_fn(|i| match chain.joints()[i].kind {
        hri_manipulator::JointKind::Prismatic => "m",
        hri_manipulator::JointKind::Revolute => "rad",
    })
}

/// What moves an arm's path or start away from a singular posture, in the file's terms (the
/// message of a singularity met while running).
fn singular_advice(desired: &PathConfig) -> String {
    let path = match desired {
        PathConfig::Circle { .. } => {
            "a smaller circle or another centre: desired.radius_m, \
                                      desired.centre_m"
        }
        PathConfig::FigureEight { .. } => {
            "a smaller figure or another centre: \
                                           desired.half_width_m, desired.height_m, \
                                           desired.centre_m"
        }
        PathConfig::Fixed { .. } => "another target: desired.position_m",
    };
    format!(
        "the plan leads the arm through a posture where the tool loses a direction of motion; \
         keep the path away from it ({path}), or start from another posture \
         (robot.start_posture_rad; --start-posture when the study is derived)"
    )
}

/// The bundled arms ([`hri_urdf`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BundledArm {
    /// The Franka Emika Panda with its hand, to the hand's tool centre point (7 joints).
    Panda,
    /// The Universal Robots UR5, to the tool flange (6 joints).
    Ur5,
}

impl BundledArm {
    /// Its number of joints.
    pub fn joints(self) -> usize {
        match self {
            BundledArm::Panda => 7,
            BundledArm::Ur5 => 6,
        }
    }
}

pub use hri_loop::{
    Checkpoint, HumanConfig, IntegratorConfig, JointPeaks, LoopConfig, Metrics, OverLimit,
    Progress, RunSummary, ScenarioError, ScenarioRun, SimulationConfig, Study, StudyConfig,
    TimeConfig,
};
pub use hri_loop::{Trace, toml};
/// The types of an arm scenario's fields and of its run, from the crates that define them, so
/// that this crate is the one dependency a 3-D study needs.
pub use hri_manipulator::{DriveLimitsConfig, IkOptions, PostureConfig};
pub use path::{Path3, PathConfig};

mod path;

/// The shipped Panda scenario, adaptive impedance.
pub const PANDA_ADAPTIVE_TOML: &str = include_str!("../scenarios/panda-adaptive.toml");
/// The shipped Panda scenario, fixed impedance (the baseline).
pub const PANDA_FIXED_TOML: &str = include_str!("../scenarios/panda-fixed.toml");
/// The shipped UR5 scenario, adaptive impedance.
pub const UR5_ADAPTIVE_TOML: &str = include_str!("../scenarios/ur5-adaptive.toml");
/// The shipped UR5 scenario, fixed impedance (the baseline).
pub const UR5_FIXED_TOML: &str = include_str!("../scenarios/ur5-fixed.toml");
/// The shipped pose study of the Panda (beyond the paper): the scheme on the whole pose of the
/// tool, adaptive impedance on all six axes ([`PoseScenario`]).
pub const PANDA_POSE_ADAPTIVE_TOML: &str = include_str!("../scenarios/panda-pose-adaptive.toml");
/// Its fixed-impedance baseline.
pub const PANDA_POSE_FIXED_TOML: &str = include_str!("../scenarios/panda-pose-fixed.toml");
/// Mode (a) of the Panda's pose study: the scheme on the position, a fixed rotational impedance
/// about the plan.
pub const PANDA_POSE_FIXED_ORIENTATION_TOML: &str =
    include_str!("../scenarios/panda-pose-fixed-orientation.toml");
/// The shipped pose study of the UR5 (six joints, no posture task), adaptive impedance.
pub const UR5_POSE_ADAPTIVE_TOML: &str = include_str!("../scenarios/ur5-pose-adaptive.toml");
/// Its fixed-impedance baseline.
pub const UR5_POSE_FIXED_TOML: &str = include_str!("../scenarios/ur5-pose-fixed.toml");

impl BundledArm {
    /// The shipped study of this arm, `[fixed, adaptive]`.
    pub fn study(self) -> [ArmScenarioConfig; 2] {
        let (fixed, adaptive) = match self {
            BundledArm::Panda => (PANDA_FIXED_TOML, PANDA_ADAPTIVE_TOML),
            BundledArm::Ur5 => (UR5_FIXED_TOML, UR5_ADAPTIVE_TOML),
        };
        // The shipped files are parsed and validated by this crate's tests: cannot fail.
        [fixed, adaptive]
            .map(|t| ArmScenarioConfig::from_toml(t).expect("the shipped scenario parses"))
    }

    /// The shipped pose study of this arm (beyond the paper; [`PoseScenario`]), `[fixed,
    /// adaptive]`: the whole pose of the tool along the arm's path, the tool rocking.
    pub fn pose_study(self) -> [ArmScenarioConfig; 2] {
        let (fixed, adaptive) = match self {
            BundledArm::Panda => (PANDA_POSE_FIXED_TOML, PANDA_POSE_ADAPTIVE_TOML),
            BundledArm::Ur5 => (UR5_POSE_FIXED_TOML, UR5_POSE_ADAPTIVE_TOML),
        };
        // The shipped files are parsed and validated by this crate's tests: cannot fail.
        [fixed, adaptive]
            .map(|t| ArmScenarioConfig::from_toml(t).expect("the shipped scenario parses"))
    }

    /// Its name in a scenario file (`panda`, `ur5`).
    pub fn name(self) -> &'static str {
        match self {
            BundledArm::Panda => "panda",
            BundledArm::Ur5 => "ur5",
        }
    }
}

/// The robot of an arm scenario (`[robot]`): a bundled arm (`model`) or the user's own URDF
/// file (`urdf` with `end_link`), with the rest of the fields the same for both.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmRobotConfig {
    /// A bundled arm: `"panda"` or `"ur5"`, shorthand for its file and its
    /// [`ChainOptions`](hri_urdf::ChainOptions) (the Panda to its hand's tool centre point with
    /// the fingers locked, the UR5 to its flange). `end_link`, `tool_offset_m` and
    /// `locked_joints`, when given, replace the bundled choice. Give `model` or `urdf`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<BundledArm>,
    /// A URDF file (only its kinematic and inertial elements are read): absolute, or relative to
    /// the scenario file ([`ArmScenarioConfig::from_file`] resolves it when it reads the file;
    /// a configuration made from text resolves it against the working directory). The chain's
    /// joint count is read from the file: 3 to [`MAX_JOINTS`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<PathBuf>,
    /// The SHA-256 (hex) of the `urdf` file this scenario was made for (a derived study writes
    /// it): when given, a file whose bytes differ (edited since, or another file) is refused
    /// instead of running under a path, a start and a barrier derived for another arm. Remove
    /// it to run the scenario on the file as it is now.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf_sha256: Option<String>,
    /// The link that carries the tool point; the chain's joints are the movable joints from the
    /// root link to it that are not locked. Required with `urdf`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_link: Option<String>,
    /// The tool point in `end_link`'s frame (m); its origin by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool_offset_m: Option<[f64; 3]>,
    /// Movable joints held at a position (rad or m) as rigid, by name: a gripper's fingers, a
    /// branch off the chain, a joint the study does not use. None by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub locked_joints: Option<BTreeMap<String, f64>>,
    /// Gravity in the base frame (m/s²): `[0, 0, −9.81]` by default, an arm standing on the
    /// floor. An arm on a wall or a ceiling has its base turned: `[9.81, 0, 0]` for a base
    /// whose `z` points along the floor and `x` up, `[0, 0, 9.81]` hanging from the ceiling.
    /// The plant, the model's `G(q)` and what a compensating robot adds all use it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_m_s2: Option<[f64; 3]>,
    /// Whether the robot's own controller adds the gravity torques `Ḡ(q)` to the commanded
    /// torques, as the Panda's and the UR's torque interfaces do. With it the plant is
    /// `M̄q̈ + C̄q̇ = τ̄`, and the inner network learns `M ẍ_r + C ẋ_r` only; without it the
    /// network must learn `G` too, as in (15). No default: say which robot you have.
    pub gravity_compensation: bool,
    /// The posture the start's inverse kinematics starts from (rad, one per joint): on a
    /// redundant arm the start posture is the one the iteration reaches from here.
    pub start_posture_rad: Vec<f64>,
    /// The posture task `τ₀ = K_p (q_p − q) − K_d q̇` in the null space
    /// (`τ̄ = Jᵀτ + (I − JᵀJ̄ᵀ)τ₀`); required on an arm with more than 3 joints, which
    /// would otherwise drift in its null space.
    #[serde(default)]
    pub posture: Option<PostureConfig>,
    /// Options of the start's inverse kinematics.
    #[serde(default)]
    pub ik: IkOptions,
    /// The drives' torque and torque-rate limits per joint (**beyond the paper**; needs the
    /// sampled loop): at each sample the command's joint torques (with `Ḡ(q)` when the robot
    /// compensates gravity, which the same drives deliver) are limited and held until the next
    /// sample; the task axes they do not deliver are marked saturated and kept from winding up
    /// the inner loop's weights. None by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive: Option<DriveLimitsConfig>,
    /// What a run does when a joint's speed `|q̇_i|` or its drive's effort `|τ̄_i|` (gravity
    /// compensation included) goes over the description's `velocity` or `effort` limit
    /// (**beyond the paper**): `"report"` (the default) runs on and reports each joint's peak
    /// and the first time it went over (the summary's `joint_limits` and
    /// `limit_excursions`, the console), `"stop"` stops the run there with a fault naming
    /// the joint (a robot's safety layer). Checked at every accepted step (continuous loop) or
    /// sample (sampled loop); a limit of 0 or none is not watched. To hold the effort instead
    /// of reporting it, give the drives' limits (`robot.drive`).
    #[serde(default, skip_serializing_if = "is_report")]
    pub speed_effort_limits: OverLimit,
    /// A friction on every joint that the arm's model (and so the controller and a momentum
    /// observer, `[sensing] kind = "joint_torques"`) does not know (**beyond the paper**); none
    /// by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_friction: Option<hri_loop::sensing::JointFriction>,
}

fn is_report(a: &OverLimit) -> bool {
    *a == OverLimit::Report
}

/// The start of an arm scenario (`[initial]`); the arm starts at rest.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmInitialConfig {
    /// The tool's start relative to the plan's, `x(0) − x_d(0)` (m); 0 by default.
    #[serde(default)]
    pub offset_m: [f64; 3],
    /// Reference-model offset `x_b(0) = x_m(0) − x_d(0)` (m); 0 by default.
    #[serde(default)]
    pub x_b_m: [f64; 3],
    /// `ẋ_b(0)` (m/s); 0 by default.
    #[serde(default)]
    pub x_b_dot_m_s: [f64; 3],
}

/// A scenario on a serial arm in 3-D: what a user writes in TOML (`deny_unknown_fields`
/// throughout). The controllers' tables are the planar scenario's, with three values per axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmScenarioConfig {
    /// Short name, used for output file names.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Times of the run.
    pub time: TimeConfig,
    /// How the loop is simulated.
    pub simulation: SimulationConfig,
    /// The arm.
    pub robot: ArmRobotConfig,
    /// Initial conditions.
    #[serde(default)]
    pub initial: ArmInitialConfig,
    /// The human's intended motion `x_d` in 3-D.
    pub desired: PathConfig,
    /// The human limb, model (4) on each axis (model (3) with a limb mass needs the sampled
    /// loop).
    pub human: HumanConfig<3>,
    /// The inner loop (Section 3.2).
    pub inner: InnerLoopConfig,
    /// The reference model and outer loop (Section 3.3).
    pub outer: ImpedanceConfig,
    /// The whole pose (**beyond the paper**): with it the scenario is a pose scenario
    /// ([`PoseScenario`]), `[inner]` and `[outer]` on six axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose: Option<PoseConfig>,
    /// What the controller is given of the human's force (beyond the paper): the exact force
    /// by default.
    #[serde(
        default,
        skip_serializing_if = "hri_loop::sensing::SensingConfig::is_exact"
    )]
    pub sensing: hri_loop::sensing::SensingConfig,
}

impl ArmScenarioConfig {
    /// The reference model's start `(x_b(0), ẋ_b(0))`, one value per task axis:
    /// `initial.x_b_m`, `initial.x_b_dot_m_s` on the position, and on a pose scenario the
    /// orientation's reference starting on the plan (`ξ_b = 0`, `ξ̇_b = 0`) after them.
    pub fn reference_start(&self) -> (Vec<f64>, Vec<f64>) {
        let task = |p: [f64; 3]| {
            let mut v = p.to_vec();
            if self.pose.is_some() {
                v.extend([0.0; 3]);
            }
            v
        };
        (task(self.initial.x_b_m), task(self.initial.x_b_dot_m_s))
    }

    /// The start posture `q(0)` of its study (the tool point's, or with `[pose]` the whole
    /// pose's): where the inverse kinematics places the tool on the plan's start (rad, root to
    /// tool), validating the scenario.
    pub fn start_posture(&self) -> Result<Vec<f64>, ScenarioError> {
        Ok(match self.pose {
            Some(_) => PoseScenario::new(self.clone())?.start_posture(),
            None => ArmScenario::new(self.clone())?.start_posture(),
        })
    }

    /// A relative `robot.urdf` made absolute against `dir` (the scenario file's directory).
    pub fn resolve_paths(&mut self, dir: &Path) {
        if let Some(u) = &self.robot.urdf
            && u.is_relative()
        {
            let joined = dir.join(u);
            self.robot.urdf = Some(std::path::absolute(&joined).unwrap_or(joined));
        }
    }
}

/// Whether a scenario file describes an arm in 3-D (its `[robot]` names a `model` or a `urdf`)
/// rather than the planar two-link arm (`[robot.arm]`).
pub fn is_arm_scenario(text: &str) -> bool {
    arm_table(text).is_some()
}

/// Whether the text is an arm scenario with a `[pose]` section: the pose study's
/// ([`PoseScenario`]; beyond the paper).
pub fn is_pose_scenario(text: &str) -> bool {
    arm_table(text).is_some_and(|t| t.contains_key("pose"))
}

/// The text's table when it is an arm scenario's (`[robot]` names a `model` or a `urdf`).
fn arm_table(text: &str) -> Option<toml::Table> {
    toml::from_str::<toml::Table>(text).ok().filter(|t| {
        t.get("robot")
            .and_then(|r| r.as_table())
            .is_some_and(|r| r.contains_key("model") || r.contains_key("urdf"))
    })
}

/// The plant's start `[q(0), q̇(0) = 0]`: the arm starts at rest.
fn at_rest<const N: usize>(q0: &SVector<f64, N>) -> Vec<f64> {
    let mut y = q0.as_slice().to_vec();
    y.resize(2 * N, 0.0);
    y
}

/// A serial arm in 3-D with its null-space posture task, as the plant simulates it.
pub type ArmModel<const N: usize> = RedundantArm<SerialChain<N>, N, 3>;

/// The plant of an arm scenario with `N` joints.
pub type ArmPlantOf<const N: usize> = ArmPlant<ArmModel<N>, ConfiguredHuman<3>, Path3, N, 3>;

/// The closed loop of an arm scenario with `N` joints.
pub type ArmLoop<const N: usize> = ClosedLoop<ArmPlantOf<N>, 3>;

/// The most joints an arm may have (and [`MIN_JOINTS`] the fewest: a 3-D task needs three).
/// Every count in between is a closed loop compiled for that count (the chain's matrices are
/// sized at compile time, which is what makes a step allocation-free and fast); each count
/// costs build time, and seven covers the serial arms in use (Panda, iiwa, Gen3, xArm 7,
/// Sawyer). An arm with more joints can lock the ones its study does not use
/// (`robot.locked_joints`).
pub const MAX_JOINTS: usize = 7;
/// The fewest joints an arm may have: one per axis of the 3-D task.
pub const MIN_JOINTS: usize = 3;

/// `$body` with `$l` the closed loop of whichever arm `$arm` holds (the one place that names
/// every joint count: the code for an arm of `N` joints is written once, generic in `N`).
macro_rules! each_arm {
    ($arm:expr, $l:ident => $body:expr) => {
        match $arm {
            Arm::J3($l) => $body,
            Arm::J4($l) => $body,
            Arm::J5($l) => $body,
            Arm::J6($l) => $body,
            Arm::J7($l) => $body,
        }
    };
}

/// `$body` with `N` the const joint count `$n` (one of [`MIN_JOINTS`]..=[`MAX_JOINTS`]);
/// `$other` for any other count: how code generic in the joint count is called with a count
/// read at run time (a front end's own arm types use it too).
///
/// ```
/// fn joints<const N: usize>() -> usize {
///     N
/// }
/// let n = 6;
/// assert_eq!(hri_arm::with_joints!(n, N => joints::<N>(), 0), 6);
/// assert_eq!(hri_arm::with_joints!(9, N => joints::<N>(), 0), 0);
/// ```
#[macro_export]
macro_rules! with_joints {
    ($n:expr, N => $body:expr, $other:expr) => {
        match $n {
            3 => {
                const N: usize = 3;
                $body
            }
            4 => {
                const N: usize = 4;
                $body
            }
            5 => {
                const N: usize = 5;
                $body
            }
            6 => {
                const N: usize = 6;
                $body
            }
            7 => {
                const N: usize = 7;
                $body
            }
            _ => $other,
        }
    };
}

macro_rules! arm_from {
    ($($v:ident $n:literal),*) => {$(
        impl From<Box<ArmLoop<$n>>> for Arm {
            fn from(l: Box<ArmLoop<$n>>) -> Self {
                Arm::$v(l)
            }
        }
    )*};
}
arm_from!(J3 3, J4 4, J5 5, J6 6, J7 7);

mod defaults;
mod pose;
pub use defaults::{
    ArmStudyOptions, CIRCLE_POINTS, Choice, DeriveError, DerivedStudy, LIMIT_MARGIN,
    MIN_SINGULAR_FRACTION, PANDA_LEAST_INERTIA_KG_M2, RADIUS_MARGIN, study_of,
};
pub use pose::{
    OrientationPlan, POSE_MIN_JOINTS, PoseConfig, PoseHuman, PoseLoop, PoseModel, PosePlan,
    PosePlantOf, PoseScenario, RotationalLimb,
};

#[derive(Debug, Clone)]
enum Arm {
    J3(Box<ArmLoop<3>>),
    J4(Box<ArmLoop<4>>),
    J5(Box<ArmLoop<5>>),
    J6(Box<ArmLoop<6>>),
    J7(Box<ArmLoop<7>>),
}

/// A validated arm scenario, ready to run any number of times.
#[derive(Debug, Clone)]
pub struct ArmScenario {
    config: ArmScenarioConfig,
    arm: Arm,
}

/// The most the start may miss `x_d(0) + initial.offset_m` (m): the bound on
/// `robot.ik.tolerance_m` in a scenario (the IK's own default is 1e-10 m).
pub const MAX_START_MISS_M: f64 = 1e-6;

fn invalid(field: impl Into<String>, message: impl ToString) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.into(),
        message: message.to_string(),
    }
}

fn finite3(field: &str, v: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
    for (i, &x) in v.iter().enumerate() {
        hri_config::finite(&format!("{field}[{i}]"), x)?;
    }
    Ok(Vector3::from(v))
}

impl ArmRobotConfig {
    /// The description this robot is cut from and how: the bundled arm's or the file's, with
    /// `end_link`, `tool_offset_m` and `locked_joints` applied. Refuses both or neither of
    /// `model` and `urdf`, and `urdf` without `end_link`.
    pub fn chain_source(&self) -> Result<(ChainSource, hri_urdf::ChainOptions), ScenarioError> {
        let (source, mut options) = match (&self.model, &self.urdf) {
            (Some(m), None) => (
                ChainSource::Bundled(*m),
                match m {
                    BundledArm::Panda => hri_urdf::panda_options(),
                    BundledArm::Ur5 => hri_urdf::ur5_options(),
                },
            ),
            (None, Some(path)) => {
                let Some(end) = &self.end_link else {
                    return Err(invalid(
                        "robot.end_link",
                        format!(
                            "required with robot.urdf = {:?}: name the link that carries the tool",
                            path.display().to_string()
                        ),
                    ));
                };
                (
                    ChainSource::File(path.clone()),
                    hri_urdf::ChainOptions::to_link(end.clone()),
                )
            }
            (Some(m), Some(path)) => {
                return Err(invalid(
                    "robot.model",
                    format!(
                        "{:?} and robot.urdf = {:?} both name the arm: give one",
                        m.name(),
                        path.display().to_string()
                    ),
                ));
            }
            (None, None) => {
                return Err(invalid(
                    "robot.urdf",
                    "missing: name the arm by robot.urdf = \"PATH\" (with robot.end_link) or \
                     robot.model = \"panda\" | \"ur5\"",
                ));
            }
        };
        if let Some(end) = &self.end_link {
            options.end_link = end.clone();
        }
        if let Some(t) = self.tool_offset_m {
            options.tool_offset_m = t;
        }
        if let Some(l) = &self.locked_joints {
            options.locked_joints = l.clone();
        }
        if let Some(g) = self.gravity_m_s2 {
            options.gravity_m_s2 = g;
        }
        Ok((source, options))
    }

    /// The parsed description, the options of its chain ([`ArmRobotConfig::chain_source`]) and,
    /// for a file, the SHA-256 of its bytes (checked against `urdf_sha256` when given).
    #[allow(clippy::type_complexity)]
    pub fn description(
        &self,
    ) -> Result<
        (
            hri_urdf::Description,
            hri_urdf::ChainOptions,
            ChainSource,
            Option<String>,
        ),
        ScenarioError,
    > {
        let (source, options) = self.chain_source()?;
        let mut sha256 = None;
        let description = match &source {
            ChainSource::Bundled(BundledArm::Panda) => {
                hri_urdf::Description::parse(hri_urdf::PANDA_URDF)
            }
            ChainSource::Bundled(BundledArm::Ur5) => {
                hri_urdf::Description::parse(hri_urdf::UR5_URDF)
            }
            ChainSource::File(path) => {
                let text = hri_urdf::read_text(path).map_err(|e| source.error(e))?;
                let now = hri_output::sha256_hex(text.as_bytes());
                self.check_sha256(path, &now)?;
                sha256 = Some(now);
                hri_urdf::Description::parse(&text)
            }
        }
        .map_err(|e| source.error(e))?;
        Ok((description, options, source, sha256))
    }

    /// The file's digest `now` against `urdf_sha256`, when given.
    fn check_sha256(&self, path: &Path, now: &str) -> Result<(), ScenarioError> {
        let Some(recorded) = &self.urdf_sha256 else {
            return Ok(());
        };
        if now.eq_ignore_ascii_case(recorded.trim()) {
            return Ok(());
        }
        Err(ScenarioError::Invalid {
            field: "robot.urdf_sha256".into(),
            message: format!(
                "robot.urdf {} has the SHA-256 {now}, the scenario was made for {recorded}: the \
                 file changed since (or is another file). Derive the study of the file as it is \
                 (`cargo xtask reproduce --urdf ...`), or remove robot.urdf_sha256 to run this \
                 scenario on it unchanged",
                path.display()
            ),
        })
    }
}

/// Where an arm's description comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ChainSource {
    /// A bundled arm (`robot.model`).
    Bundled(BundledArm),
    /// A URDF file (`robot.urdf`).
    File(PathBuf),
}

impl ChainSource {
    /// `error` of this description, as the scenario's error naming the field.
    pub fn error(&self, error: hri_urdf::ChainError) -> ScenarioError {
        let (field, description) = match self {
            ChainSource::Bundled(m) => ("robot.model", format!("{:?} (bundled)", m.name())),
            ChainSource::File(p) => ("robot.urdf", format!("{:?}", p.display().to_string())),
        };
        let field = match &error {
            hri_urdf::ChainError::Unknown {
                what: "end link", ..
            }
            | hri_urdf::ChainError::JointCount { .. } => "robot.end_link",
            hri_urdf::ChainError::Unknown { .. }
            | hri_urdf::ChainError::OffChain { .. }
            | hri_urdf::ChainError::LockedOutOfRange { .. }
            | hri_urdf::ChainError::LockedFixed { .. }
            | hri_urdf::ChainError::MimicRule { .. } => "robot.locked_joints",
            hri_urdf::ChainError::Value(v) if v.field.starts_with("tool_offset_m") => {
                "robot.tool_offset_m"
            }
            hri_urdf::ChainError::Value(v) if v.field.starts_with("locked_joints") => {
                "robot.locked_joints"
            }
            hri_urdf::ChainError::Value(v) if v.field.starts_with("gravity_m_s2") => {
                "robot.gravity_m_s2"
            }
            _ => field,
        };
        ScenarioError::Description {
            field: field.into(),
            description,
            source: hri_loop::SharedError::new(error),
        }
    }
}

/// An arm scenario's robot with its description parsed once ([`ArmRobotConfig::load`]): the
/// chain's joints are known, and chains of that count are built from it. What the study, the
/// derived study and the front ends' arm models (Python's `Arm`, the C ABI's) share.
#[derive(Debug, Clone)]
pub struct LoadedRobot {
    description: hri_urdf::Description,
    options: hri_urdf::ChainOptions,
    source: ChainSource,
    joints: Vec<String>,
    compensated: bool,
    sha256: Option<String>,
}

impl ArmRobotConfig {
    /// A bundled arm with the bundled cut, no locked joints beyond it, and everything else
    /// absent: no gravity compensation, no posture task, no drive limits, the IK's defaults
    /// (set the fields a study needs).
    pub fn bundled(model: BundledArm) -> Self {
        Self {
            model: Some(model),
            ..Self::empty()
        }
    }

    /// The chain of a URDF file to `end_link`, otherwise as [`ArmRobotConfig::bundled`].
    pub fn urdf(path: PathBuf, end_link: String) -> Self {
        Self {
            urdf: Some(path),
            end_link: Some(end_link),
            ..Self::empty()
        }
    }

    fn empty() -> Self {
        Self {
            model: None,
            urdf: None,
            urdf_sha256: None,
            end_link: None,
            tool_offset_m: None,
            locked_joints: None,
            gravity_m_s2: None,
            gravity_compensation: false,
            start_posture_rad: Vec::new(),
            posture: None,
            ik: IkOptions::default(),
            drive: None,
            speed_effort_limits: OverLimit::Report,
            joint_friction: None,
        }
    }

    /// Parse the description and find the chain's joints (every error names the field).
    pub fn load(&self) -> Result<LoadedRobot, ScenarioError> {
        let (description, options, source, sha256) = self.description()?;
        let joints = description
            .chain_joints(&options)
            .map_err(|e| source.error(e))?;
        Ok(LoadedRobot {
            description,
            options,
            source,
            joints,
            compensated: self.gravity_compensation,
            sha256,
        })
    }

    /// The posture task `robot.posture` for an arm of `N` joints, if given.
    pub fn posture_task<const N: usize>(&self) -> Result<Option<PostureTask<N>>, ScenarioError> {
        self.posture
            .as_ref()
            .map(PostureTask::<N>::new)
            .transpose()
            .map_err(|e| ScenarioError::Value(e.within("robot.posture")))
    }

    /// The drive limits `robot.drive` for an arm of `N` joints, if given.
    pub fn drive_limits<const N: usize>(&self) -> Result<Option<DriveLimits<N>>, ScenarioError> {
        self.drive
            .as_ref()
            .map(DriveLimits::<N>::new)
            .transpose()
            .map_err(|e| ScenarioError::Value(e.within("robot.drive")))
    }
}

impl LoadedRobot {
    /// The chain's joints, root to tool.
    pub fn joint_names(&self) -> &[String] {
        &self.joints
    }

    /// The SHA-256 of the description file's bytes as read (none for a bundled arm).
    pub fn urdf_sha256(&self) -> Option<&str> {
        self.sha256.as_deref()
    }

    /// The robot's name in its description.
    pub fn name(&self) -> &str {
        self.description.name()
    }

    /// The link that carries the tool point.
    pub fn end_link(&self) -> &str {
        &self.options.end_link
    }

    /// The description's visual primitives along the chain, each in the frame of the body it
    /// moves with, for a viewer (the links with meshes named, not read). A bad size or colour
    /// names the link (`robot.urdf`).
    pub fn visuals(&self) -> Result<hri_urdf::Visuals, ScenarioError> {
        self.description
            .visuals(&self.options)
            .map_err(|e| self.source.error(e))
    }

    /// The named error of a joint count outside [`MIN_JOINTS`]..=[`MAX_JOINTS`].
    pub fn count_error(&self) -> ScenarioError {
        let n = self.joints.len();
        invalid(
            "robot.end_link",
            format!(
                "the chain to `{}` has {n} movable joints {:?}; an arm in 3-D needs {MIN_JOINTS} \
                 to {MAX_JOINTS}: {}",
                self.options.end_link,
                self.joints,
                if n < MIN_JOINTS {
                    "choose an end link further out, or unlock joints (robot.locked_joints)"
                } else {
                    "lock the joints the study does not use (robot.locked_joints)"
                }
            ),
        )
    }

    /// The chain of `N` joints as the plant simulates it (without gravity when the robot
    /// compensates it), and then, when it does, the chain with gravity as well (what the drives
    /// deliver, and a model's `G(q)`).
    pub fn chains<const N: usize>(
        &self,
    ) -> Result<(SerialChain<N>, Option<SerialChain<N>>), ScenarioError> {
        let build = |o: &hri_urdf::ChainOptions| {
            self.description
                .chain::<N>(o)
                .map_err(|e| self.source.error(e))
        };
        let weighed = build(&self.options)?;
        if !self.compensated {
            return Ok((weighed, None));
        }
        let mut light = self.options.clone();
        light.gravity_m_s2 = [0.0; 3];
        Ok((build(&light)?, Some(weighed)))
    }

    /// The chain of `N` joints with the description's gravity, whether or not the robot
    /// compensates it.
    pub fn weighed_chain<const N: usize>(&self) -> Result<SerialChain<N>, ScenarioError> {
        self.description
            .chain::<N>(&self.options)
            .map_err(|e| self.source.error(e))
    }
}

/// The least eigenvalue of the joint-space inertia `M̄(q)` (kg·m²): the lightest direction of the
/// arm at `q`, which sets the posture task's fastest mode.
pub(crate) fn least_inertia<const N: usize>(chain: &SerialChain<N>, q: &SVector<f64, N>) -> f64 {
    let inertia = hri_manipulator::Manipulator::joint_inertia(chain, q);
    nalgebra::DMatrix::from_column_slice(N, N, inertia.as_slice())
        .symmetric_eigenvalues()
        .min()
}

/// The largest `|s| · step` the posture task's fastest mode may have (**beyond the paper**; a
/// bound of this project's, documented in docs/robustness.md): RK4's stability limit on the
/// real axis (2.785; on the imaginary one it is 2.83). On the Panda at 1 ms the bound falls
/// between a damping of 17 N·m·s/rad (2.76 per step, runs) and 20 (3.25, diverges within
/// 25 ms).
pub const MAX_POSTURE_MODE_PER_STEP: f64 = 2.78;

/// The posture task checked against the arm and the run before the run: its target within the
/// joint limits, and gains whose fastest mode at the start posture `q0` the run's step
/// integrates. The mode:
/// with `K_p I`, `K_d I` on the joints, `q̈ = −M̄⁻¹(K_p q + K_d q̇)` has, along the eigenvector of
/// `M̄` with the least eigenvalue `m`, the roots of `s² + (K_d/m) s + K_p/m = 0` (the fastest
/// of the joint space; the null space's own modes are no faster).
fn check_posture<const N: usize>(
    chain: &SerialChain<N>,
    config: &PostureConfig,
    task: &PostureTask<N>,
    q0: &SVector<f64, N>,
    simulation: &hri_loop::SimulationConfig,
) -> Result<(), ScenarioError> {
    for (i, j) in chain.joints().iter().enumerate() {
        let v = task.posture()[i];
        if !(v >= j.limits.lower && v <= j.limits.upper) {
            return Err(invalid(
                format!("robot.posture.posture_rad[{i}]"),
                format!(
                    "{v} rad for joint `{}` is outside its limits [{}, {}]: the posture task \
                     would pull the arm out of its range",
                    j.name, j.limits.lower, j.limits.upper
                ),
            ));
        }
    }
    let Some(step) = loop_step_s(simulation) else {
        return Ok(());
    };
    let m = least_inertia(chain, q0);
    if !(m > 0.0) {
        return Ok(());
    }
    let (kp, kd) = (config.stiffness_nm_per_rad, config.damping_nms_per_rad);
    let (fastest, overdamped) = fastest_root(kp / m, kd / m);
    if !(fastest * step <= MAX_POSTURE_MODE_PER_STEP) {
        let (field, value) = if overdamped {
            ("robot.posture.damping_nms_per_rad", kd)
        } else {
            ("robot.posture.stiffness_nm_per_rad", kp)
        };
        return Err(invalid(
            field,
            format!(
                "{value:e} (with K_p = {kp:e} N·m/rad, K_d = {kd:e} N·m·s/rad) gives the posture task a \
                 mode of {fastest:.4e} 1/s on this arm (its lightest inertia at the start is \
                 {m:.4e} kg·m²), beyond the {:.4e} 1/s that a step of {step} s integrates \
                 ({MAX_POSTURE_MODE_PER_STEP} per step): lower the gains or the step",
                MAX_POSTURE_MODE_PER_STEP / step
            ),
        ));
    }
    Ok(())
}

/// The fastest root of `s² + a s + w2 = 0` (`w2, a ≥ 0`) in magnitude, without overflow for any
/// finite values: underdamped `√w2`; overdamped `(a/2)(1 + √(1 − 4 w2/a²))`; and whether it
/// is overdamped.
fn fastest_root(w2: f64, a: f64) -> (f64, bool) {
    let overdamped = a > 0.0 && (4.0 * w2 / a) / a < 1.0;
    let fastest = if overdamped {
        0.5 * a * (1.0 + (1.0 - (4.0 * w2 / a) / a).sqrt())
    } else {
        w2.sqrt()
    };
    (fastest, overdamped)
}

/// The inner loop's task-space modes at the start posture `q0` against the run's step (**beyond
/// the paper**, the bound of [`MAX_POSTURE_MODE_PER_STEP`]): with the command `−K_s e_s`,
/// `e_s = ė1 + K1 e1`, on the tool's inertia `Λ = (J M̄⁻¹ Jᵀ)⁻¹`, an axis along `Λ`'s least
/// eigenvalue `λ` has the roots of `λ s² + K_s s + K_s K1 = 0`. A tool offset that makes `λ`
/// small (a light wrist far from the tool) makes them fast: refused naming the gains, the mass
/// and the largest step that integrates them.
fn check_task_modes<const N: usize>(
    chain: &SerialChain<N>,
    inner: &InnerLoopConfig,
    q0: &SVector<f64, N>,
    simulation: &hri_loop::SimulationConfig,
) -> Result<(), ScenarioError> {
    let Some(step) = loop_step_s(simulation) else {
        return Ok(());
    };
    let m = hri_manipulator::Manipulator::joint_inertia(chain, q0);
    let j = chain.tool_jacobian(&mut hri_manipulator::ChainData::new(), q0);
    // A singular start is the start's own error, named where the run meets it.
    let Ok(os) = hri_manipulator::OperationalSpace::<N, 3>::new(&m, &j) else {
        return Ok(());
    };
    let lambda = os.task_inertia().symmetric_eigenvalues().min();
    if !(lambda > 0.0) {
        return Ok(());
    }
    let axes = inner
        .ks
        .iter()
        .zip(&inner.k1)
        .enumerate()
        .map(|(i, (&ks, &k1))| TaskMode {
            field: format!("inner.ks[{i}]"),
            with: format!("with inner.k1[{i}] = {k1:e}"),
            damping: ks,
            stiffness: ks * k1,
            inertia: (lambda, "mass", "kg"),
        });
    check_modes(step, axes)
}

/// One task axis's mode for [`check_modes`]: `λ s² + damping s + stiffness = 0`, with the
/// field that sets it and the least inertia `λ` (its word and unit).
pub(crate) struct TaskMode {
    pub(crate) field: String,
    /// What else sets the mode, in words.
    pub(crate) with: String,
    pub(crate) damping: f64,
    pub(crate) stiffness: f64,
    pub(crate) inertia: (f64, &'static str, &'static str),
}

/// Each axis's fastest mode against the step (at most [`MAX_POSTURE_MODE_PER_STEP`] per step),
/// refused naming the field, the inertia and the largest step that integrates it; an axis
/// without a positive inertia is the start's own fault, named where the run meets it.
pub(crate) fn check_modes(
    step: f64,
    axes: impl IntoIterator<Item = TaskMode>,
) -> Result<(), ScenarioError> {
    for a in axes {
        let (l, word, unit) = a.inertia;
        if !(l > 0.0) {
            continue;
        }
        let (fastest, _) = fastest_root(a.stiffness / l, a.damping / l);
        if !(fastest * step <= MAX_POSTURE_MODE_PER_STEP) {
            return Err(invalid(
                a.field,
                format!(
                    "{:e} ({}) gives the inner loop a task-space mode of {fastest:.4e} 1/s on \
                     this arm (the tool's least effective {word} at the start is {l:.4e} \
                     {unit}), beyond the {:.4e} 1/s that a step of {step} s integrates \
                     ({MAX_POSTURE_MODE_PER_STEP} per step): lower the gains, move the tool \
                     point (robot.tool_offset_m), or take a step of at most {:.3e} s (--dt, \
                     simulation.integrator.dt_s; and the controller's rate in a sampled loop)",
                    a.damping,
                    a.with,
                    MAX_POSTURE_MODE_PER_STEP / step,
                    MAX_POSTURE_MODE_PER_STEP / fastest
                ),
            ));
        }
    }
    Ok(())
}

/// The scenario's `[sensing]` on the chain (a task of `M` axes): the tool's weight under the
/// real gravity, the chain's own when the robot does not compensate it, else the weighed
/// arm's.
pub(crate) fn sensing_of<const N: usize, const M: usize>(
    c: &ArmScenarioConfig,
    chain: &SerialChain<N>,
    weighed: Option<&SerialChain<N>>,
) -> Result<Option<hri_loop::sensing::Sensing<N, M>>, ScenarioError> {
    if let Some(f) = &c.robot.joint_friction {
        f.check()
            .map_err(|e| ScenarioError::Value(e.within("robot.joint_friction")))?;
    }
    let gravity = weighed.unwrap_or(chain).gravity();
    hri_loop::sensing::Sensing::new(&c.sensing, &c.simulation, gravity, true)
}

impl ArmScenario {
    /// `weighed`: the arm with gravity when `chain` has it compensated (for the drives).
    fn setup<const N: usize>(
        c: &ArmScenarioConfig,
        chain: SerialChain<N>,
        weighed: Option<SerialChain<N>>,
    ) -> Result<ArmLoop<N>, ScenarioError> {
        let start = Self::start_seed::<N>(c, &chain)?;
        let posture = Self::posture::<N>(c)?;
        let drives = Self::drives::<N>(c)?;
        let path = c
            .desired
            .validate()
            .map_err(|e| ScenarioError::Value(e.within("desired")))?;
        if let Some(w) = c.desired.angular_rate_rad_s() {
            check_path_rate("desired.angular_rate_rad_s", w, &c.simulation)?;
        }

        let offset = finite3("initial.offset_m", c.initial.offset_m)?;
        finite3("initial.x_b_m", c.initial.x_b_m)?;
        finite3("initial.x_b_dot_m_s", c.initial.x_b_dot_m_s)?;
        let q0 = Self::start::<N>(c, &chain, &path, offset, start)?;
        if let (Some(p), Some(task)) = (&c.robot.posture, &posture) {
            check_posture(&chain, p, task, &q0, &c.simulation)?;
        }
        let human = ConfiguredHuman::<3>::new(&c.human, c.simulation.loop_kind)?;
        let inner = InnerLoop::<3>::new(&c.inner).map_err(ScenarioError::Inner)?;
        check_task_modes(&chain, &c.inner, &q0, &c.simulation)?;
        // e1(0) = x_b(0) − offset.
        check_barrier_start(
            &c.inner,
            (Vector3::from(c.initial.x_b_m) - offset).norm(),
            || "‖initial.x_b_m − initial.offset_m‖".into(),
        )?;
        let sensing = sensing_of::<N, 3>(c, &chain, weighed.as_ref())?;
        let mut plant = Self::plant(c, (chain, weighed), posture, human, path)
            .with_sensing(sensing)
            .with_friction(c.robot.joint_friction);
        // The fixed baseline: the network's impedance frozen at the start's signals.
        let outer = outer_loop(&c.outer, &c.initial.x_b_m, &c.initial.x_b_dot_m_s, || {
            let (m, _) = plant.sense(0.0, &at_rest(&q0)).map_err(|f| {
                invalid("robot.start_posture_rad", format!("the start posture: {f}"))
            })?;
            Ok(OuterSignals {
                x: m.x,
                x_dot: m.x_dot,
                x_d: m.desired.p,
                x_d_dot: m.desired.v,
                x_d_ddot: m.desired.a,
                f_h: m.f_h,
            })
        })?;
        if let (Some(drives), LoopConfig::Sampled { rate_hz }) = (drives, c.simulation.loop_kind) {
            // The rate was checked by `check_run`: cannot fail.
            let period = Period::from_rate_hz(rate_hz).expect("validated rate");
            plant = plant.with_drives(drives, period);
        }
        ClosedLoop::new(LoopParts {
            name: c.name.clone(),
            plant,
            plant0: at_rest(&q0),
            inner,
            outer,
            interface: Interface::ideal(),
            x_b0: c.initial.x_b_m,
            x_b_dot0: c.initial.x_b_dot_m_s,
            time: c.time,
            simulation: c.simulation,
            start_drivers: Self::start_drivers(c, &path),
        })
    }

    /// The start posture's seed `robot.start_posture_rad`: one finite value per joint of the
    /// chain (a scenario written for another chain is told so).
    fn start_seed<const N: usize>(
        c: &ArmScenarioConfig,
        chain: &SerialChain<N>,
    ) -> Result<[f64; N], ScenarioError> {
        let given = c.robot.start_posture_rad.len();
        if given != N {
            let names: Vec<&str> = chain.joints().iter().map(|j| j.name.as_str()).collect();
            return Err(invalid(
                "robot.start_posture_rad",
                format!(
                    "{given} entries for a chain of {N} joints ({}): one per joint, root to \
                     tool; a scenario written for another chain (the description or the locked \
                     joints changed since) needs its start posture again",
                    names.join(", ")
                ),
            ));
        }
        hri_config::joints::<N>(
            "start_posture_rad",
            &c.robot.start_posture_rad,
            hri_config::finite,
        )
        .map_err(|e| ScenarioError::Value(e.within("robot")))
    }

    /// The plant: the arm with its posture task, the human, the plan, the joints' position
    /// limits and their speed and effort watch, the compensating robot's arm with gravity
    /// (`weighed`), and what to say at a singularity (the drives are added by the caller).
    fn plant<const N: usize>(
        c: &ArmScenarioConfig,
        (chain, weighed): (SerialChain<N>, Option<SerialChain<N>>),
        posture: Option<PostureTask<N>>,
        human: ConfiguredHuman<3>,
        path: Path3,
    ) -> ArmPlantOf<N> {
        let limit = |i: usize| chain.joints()[i].limits;
        let limits = std::array::from_fn(|i| (limit(i).lower, limit(i).upper));
        let watch = JointWatch::new(
            std::array::from_fn(|i| limit(i).velocity),
            std::array::from_fn(|i| limit(i).effort),
            c.robot.speed_effort_limits,
        );
        let names = chain.joints().iter().map(|j| j.name.clone()).collect();
        let units = joint_units(&chain);
        let arm = RedundantArm::new(chain, posture);
        ArmPlant::new(arm, human, path, limits)
            .with_joint_names(names)
            .with_joint_units(units)
            .with_compensation(weighed.map(|w| RedundantArm::new(w, None)))
            .with_joint_watch(watch)
            .with_singular_advice(singular_advice(&c.desired))
    }

    /// The posture task, required on an arm with more than 3 joints.
    fn posture<const N: usize>(
        c: &ArmScenarioConfig,
    ) -> Result<Option<PostureTask<N>>, ScenarioError> {
        match c.robot.posture_task::<N>()? {
            Some(p) => Ok(Some(p)),
            None if N > 3 => Err(invalid(
                "robot.posture",
                format!(
                    "required: the {N}-joint arm has a {}-dimensional null space beyond the \
                     3-D task, which drifts without a posture task",
                    N - 3
                ),
            )),
            None => Ok(None),
        }
    }

    /// The drive limits (sampled loop only).
    fn drives<const N: usize>(
        c: &ArmScenarioConfig,
    ) -> Result<Option<DriveLimits<N>>, ScenarioError> {
        let Some(limits) = c.robot.drive_limits::<N>()? else {
            return Ok(None);
        };
        if matches!(c.simulation.loop_kind, LoopConfig::Continuous) {
            return Err(invalid(
                "robot.drive",
                "drive limits need simulation.loop.kind = \"sampled\": the drives hold \
                 the torques of a sample until the next one, and limit their rate over \
                 the sample period",
            ));
        }
        Ok(Some(limits))
    }

    /// The start posture: the IK from `robot.start_posture_rad` to the plan's start plus the
    /// offset.
    fn start<const N: usize>(
        c: &ArmScenarioConfig,
        chain: &SerialChain<N>,
        path: &Path3,
        offset: Vector3<f64>,
        seed: [f64; N],
    ) -> Result<SVector<f64, N>, ScenarioError> {
        let tol = c.robot.ik.tolerance_m;
        if tol > MAX_START_MISS_M {
            return Err(invalid(
                "robot.ik.tolerance_m",
                format!(
                    "{tol} m lets the start miss x_d(0) + initial.offset_m by as much: at most \
                     {MAX_START_MISS_M:e} m, so that the run starts where the scenario says"
                ),
            ));
        }
        let target = path.at(0.0).p + offset;
        chain
            .inverse_kinematics(
                &mut hri_manipulator::ChainData::new(),
                &target,
                &SVector::from(seed),
                &c.robot.ik,
            )
            .map_err(|e| match e {
                // An option out of range is the option's error, named in the file's terms.
                hri_manipulator::IkError::Options(v) => ScenarioError::Value(v.within("robot.ik")),
                e => ScenarioError::StartPosture(e),
            })
    }

    /// The values that set a run's first samples, for the message of a fault at the start.
    fn start_drivers(c: &ArmScenarioConfig, path: &Path3) -> String {
        let d0 = path.at(0.0);
        let posture = c.robot.posture.as_ref().map_or(String::new(), |p| {
            format!(
                ", the posture task (robot.posture.stiffness_nm_per_rad = {}, \
                 robot.posture.damping_nms_per_rad = {})",
                p.stiffness_nm_per_rad, p.damping_nms_per_rad
            )
        });
        format!(
            "the path (desired.angular_rate_rad_s = {}: ‖ẋ_d(0)‖ = {:.4e} m/s, ‖ẍ_d(0)‖ = \
             {:.4e} m/s²), the start (initial.offset_m = {:?} m){posture} and the inner \
             loop's gains (inner.k1 = {:?}, inner.ks = {:?})",
            c.desired
                .angular_rate_rad_s()
                .map_or("none".into(), |w| w.to_string()),
            d0.v.norm(),
            d0.a.norm(),
            c.initial.offset_m,
            c.inner.k1,
            c.inner.ks
        )
    }

    /// The start posture `q(0)` the inverse kinematics found (rad).
    pub fn start_posture(&self) -> Vec<f64> {
        fn q0<const N: usize>(l: &ArmLoop<N>) -> Vec<f64> {
            l.parts().plant0[..N].to_vec()
        }
        each_arm!(&self.arm, l => q0(l))
    }

    /// The joints' names, in the chain's order.
    pub fn joint_names(&self) -> Vec<String> {
        fn names<const N: usize>(l: &ArmLoop<N>) -> Vec<String> {
            let chain = l.parts().plant.arm().arm();
            chain.joints().iter().map(|j| j.name.clone()).collect()
        }
        each_arm!(&self.arm, l => names(l))
    }

    /// The inner loop.
    pub fn inner(&self) -> &InnerLoop<3> {
        each_arm!(&self.arm, l => &l.parts().inner)
    }

    /// The arm's number of joints.
    pub fn joints(&self) -> usize {
        fn n<const N: usize>(_: &ArmLoop<N>) -> usize {
            N
        }
        each_arm!(&self.arm, l => n(l))
    }

    /// The closed loop, for benchmarks and for users who drive the integration themselves, when
    /// the arm has `N` joints; `None` for another count.
    pub fn arm_loop<const N: usize>(&self) -> Option<&ArmLoop<N>> {
        each_arm!(&self.arm, l => (&**l as &dyn std::any::Any).downcast_ref::<ArmLoop<N>>())
    }
}

impl StudyConfig for ArmScenarioConfig {
    /// Parse a TOML arm scenario; errors name the key (and an array of the wrong length with
    /// its lengths, [`ScenarioError::Shape`]).
    fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        hri_loop::read_config(text)
    }

    /// Read a scenario file: a relative `robot.urdf` is taken relative to the file's directory
    /// and made absolute, so that the configuration (and every copy of it written with a run's
    /// results) names the same file from anywhere.
    fn from_file(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let mut c = Self::from_toml(&hri_loop::read_scenario_file(path)?)?;
        c.resolve_paths(path.parent().unwrap_or(Path::new("")));
        Ok(c)
    }

    fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# could not serialise: {e}"))
    }

    fn files_read(&self) -> Vec<PathBuf> {
        self.robot.urdf.iter().cloned().collect()
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn time(&self) -> &TimeConfig {
        &self.time
    }

    fn simulation(&self) -> &SimulationConfig {
        &self.simulation
    }

    fn set_name(&mut self, name: String) {
        self.name = name;
    }

    fn time_and_simulation_mut(&mut self) -> (&mut TimeConfig, &mut SimulationConfig) {
        (&mut self.time, &mut self.simulation)
    }

    fn sensing(&self) -> &hri_loop::sensing::SensingConfig {
        &self.sensing
    }

    fn sensing_mut(&mut self) -> &mut hri_loop::sensing::SensingConfig {
        &mut self.sensing
    }
}

/// A sweep of an arm scenario runs its study: the tool point's, or with `[pose]` the whole
/// pose's ([`PoseScenario`]).
impl hri_loop::sweep::Sweepable for ArmScenarioConfig {
    fn check(&self) -> Result<(), ScenarioError> {
        match self.pose {
            Some(_) => PoseScenario::new(self.clone()).map(|_| ()),
            None => ArmScenario::new(self.clone()).map(|_| ()),
        }
    }

    fn run_variant(self, index: usize) -> hri_loop::sweep::SweepResult {
        match self.pose {
            Some(_) => hri_loop::sweep::run_one::<PoseScenario, 6>(index, self),
            None => hri_loop::sweep::run_one::<ArmScenario, 3>(index, self),
        }
    }

    fn metric_columns(&self) -> Vec<String> {
        match self.pose {
            Some(_) => hri_loop::sweep::metric_columns_sensed::<6>(&self.sensing),
            None => hri_loop::sweep::metric_columns_sensed::<3>(&self.sensing),
        }
    }
}

impl Study<3> for ArmScenario {
    type Config = ArmScenarioConfig;
    const KIND: &'static str = "arm";

    /// Validate a configuration. Every error names the field and the value.
    fn new(config: ArmScenarioConfig) -> Result<Self, ScenarioError> {
        check_name(&config.name)?;
        check_run(&config.time, &config.simulation)?;
        if config.pose.is_some() {
            return Err(invalid(
                "pose",
                "a scenario with [pose] controls the whole pose: it is a pose scenario                  (hri_arm::PoseScenario), not the arm study of the tool point",
            ));
        }
        let robot = config.robot.load()?;
        let arm = with_joints!(robot.joint_names().len(), N => {
            let (chain, weighed) = robot.chains::<N>()?;
            Arm::from(Box::new(Self::setup(&config, chain, weighed)?))
        }, return Err(robot.count_error()));
        Ok(Self { config, arm })
    }

    fn config(&self) -> &ArmScenarioConfig {
        &self.config
    }

    fn kappa_e_m(&self) -> f64 {
        self.config.inner.kappa_e_m
    }

    /// Run to `t_final` (or the first fault; one at the start names the inputs that set the
    /// first samples).
    fn run(&self) -> ScenarioRun<3> {
        each_arm!(&self.arm, l => l.run())
    }

    /// Run from the start and pause at `t_pause_s` ([`hri_loop::ClosedLoop::run_until`]).
    fn run_until(&self, t_pause_s: f64) -> Result<Progress<3>, ScenarioError> {
        each_arm!(&self.arm, l => l.run_until(t_pause_s))
    }

    /// Continue a paused run ([`hri_loop::ClosedLoop::resume`]).
    fn resume(
        &self,
        ck: Checkpoint<3>,
        t_pause_s: Option<f64>,
    ) -> Result<Progress<3>, ScenarioError> {
        each_arm!(&self.arm, l => l.resume(ck, t_pause_s))
    }

    fn desired_at(&self, t: f64) -> hri_loop::Desired<3> {
        each_arm!(&self.arm, l => l.parts().plant.plan().at(t))
    }

    fn human_force(&self, s: &hri_loop::HumanSignals<3>) -> Vector3<f64> {
        each_arm!(&self.arm, l => l.parts().plant.human_force(s))
    }
}
