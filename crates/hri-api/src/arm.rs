//! An arm's model at a run-time joint count ([`hri_arm::MIN_JOINTS`]..=[`hri_arm::MAX_JOINTS`]),
//! over slices, for another simulator's loop or a robot's: the dynamics of the description
//! (`M(q)`, the nonlinear effects, `G(q)`, ABA, RNEA), the tool point's kinematics (`x`, `J`,
//! `J̇q̇`), and the two maps the project's plant uses — a task command to joint torques through
//! the drives ([`Arm::joint_torques`]) and the plant's forward dynamics. Every function checks
//! its inputs (lengths, finiteness) and writes into the caller's buffers, allocation-free;
//! matrices are row-major.

use crate::error::ApiError;
use hri_arm::{ArmRobotConfig, ArmScenarioConfig, BundledArm};
use hri_cascade::nalgebra::{Matrix3, SMatrix, SVector};
use hri_manipulator::{
    ChainData, DriveLimits, DriveLimitsConfig, Manipulator, PostureConfig, PostureTask,
    RedundantArm, SerialChain, ToolPose,
};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Why an arm's function refused its inputs (real-time: `Copy`, allocation-free).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ArmError {
    /// An argument has another length (joints, task axes, the output's size).
    #[error("{arg}: {len} values, expected {expected} ({what})")]
    Shape {
        /// The argument.
        arg: &'static str,
        /// Its length.
        len: usize,
        /// The length expected.
        expected: usize,
        /// What the values are: "one per joint", "one per task axis", ...
        what: &'static str,
    },
    /// A value is not finite.
    #[error("{arg}[{index}] = {value} is not finite")]
    NonFinite {
        /// The argument.
        arg: &'static str,
        /// The element.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A value is finite but out of its range.
    #[error("{arg} = {value}: must be finite and > 0")]
    NotPositive {
        /// The argument.
        arg: &'static str,
        /// Its value.
        value: f64,
    },
    /// The arm is singular at this posture: the operational space (the task Jacobian lost
    /// rank) or the joint-space inertia (a body without inertia about its joint).
    #[error("{what}: the arm is singular at this posture")]
    Singular {
        /// The function.
        what: &'static str,
    },
}

/// What the drives did in [`Arm::joint_torques`]: bit `i` set for joint `i` held by a limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DriveReport {
    /// Whether the arm has drive limits.
    pub drives: bool,
    /// Joints held at their torque bound.
    pub at_torque_limit: u32,
    /// Joints held by their rate bound (and not at the torque bound).
    pub at_rate_limit: u32,
}

impl DriveReport {
    /// Whether any joint was held.
    pub fn limited(&self) -> bool {
        self.at_torque_limit | self.at_rate_limit != 0
    }
}

/// The buffers [`Arm::joint_torques`] writes.
#[derive(Debug)]
pub struct JointTorquesOut<'a> {
    /// The command's joint torques to send, without the robot's gravity compensation (`N`).
    pub torque: &'a mut [f64],
    /// What the drives deliver in total, the compensation included (`N`): the next call's
    /// `previous_total`. Equal to `torque` unless the robot compensates gravity.
    pub total: &'a mut [f64],
    /// The task force the torques deliver at the tool, `J̄ᵀτ̄` (3, N): `tau_task` unless a
    /// drive limit held.
    pub task_force: &'a mut [f64],
}

/// The functions of an arm, by what they compute.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Function {
    ToolPosition,
    Jacobian,
    JdotQdot,
    ToolRotation,
    BodyPositions,
    BodyRotations,
    Jacobian6,
    JdotQdot6,
    MassMatrix,
    Nle,
    Gravity,
    Aba,
    Rnea,
    ForwardDynamics,
}

impl Function {
    fn name(self) -> &'static str {
        match self {
            Function::ToolPosition => "tool_position",
            Function::Jacobian => "jacobian",
            Function::JdotQdot => "jacobian_dot_qdot",
            Function::ToolRotation => "tool_rotation",
            Function::BodyPositions => "body_positions",
            Function::BodyRotations => "body_rotations",
            Function::Jacobian6 => "jacobian6",
            Function::JdotQdot6 => "jacobian6_dot_qdot",
            Function::MassMatrix => "mass_matrix",
            Function::Nle => "nle",
            Function::Gravity => "gravity",
            Function::Aba => "aba",
            Function::Rnea => "rnea",
            Function::ForwardDynamics => "forward_dynamics",
        }
    }

    /// The doubles of the output for `n` joints.
    fn out_len(self, n: usize) -> usize {
        match self {
            Function::ToolPosition | Function::JdotQdot => 3,
            Function::Jacobian | Function::BodyPositions => 3 * n,
            Function::BodyRotations => 9 * n,
            Function::ToolRotation => 9,
            Function::Jacobian6 => 6 * n,
            Function::JdotQdot6 => 6,
            Function::MassMatrix => n * n,
            _ => n,
        }
    }
}

/// What the boundary holds of an arm of any joint count (one implementation per count).
trait Model: Send + Sync {
    fn joints(&self) -> &[hri_manipulator::ChainJoint];
    fn call(&mut self, f: Function, a: [&[f64]; 3], out: &mut [f64]) -> Result<(), ArmError>;
    #[allow(clippy::too_many_arguments)]
    fn joint_torques(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        previous_total: Option<&[f64]>,
        period_s: f64,
        out: JointTorquesOut<'_>,
    ) -> Result<DriveReport, ArmError>;
    fn set_posture(&mut self, posture: Option<&PostureConfig>) -> Result<(), ApiError>;
    fn set_drives(&mut self, drives: Option<&DriveLimitsConfig>) -> Result<(), ApiError>;
    fn clone_box(&self) -> Box<dyn Model>;
}

/// The model of an arm of `N` joints, with its scratch.
#[derive(Clone)]
struct ArmOf<const N: usize> {
    /// The description's chain, with its gravity: the model's dynamics.
    chain: SerialChain<N>,
    data: ChainData<N>,
    /// The arm as the plant simulates it (gravity removed when the robot compensates it), with
    /// the null-space posture task.
    plant: RedundantArm<SerialChain<N>, N, 3>,
    /// The same arm with the whole pose as its task (beyond the paper): the 6 × N Jacobian of
    /// the tool frame, its null-space posture task where seven joints leave one.
    pose: RedundantArm<ToolPose<N>, N, 6>,
    plant_data: ChainData<N>,
    drives: Option<DriveLimits<N>>,
    /// Whether the robot adds `Ḡ(q)` through its drives.
    compensated: bool,
}

/// The state at which [`torques_of`] maps a task force: `q`, `q̇`, the gravity the drives add
/// (`Ḡ(q)` when the robot compensates it, else 0), the last call's totals and the period.
type TorquesAt<'a, const N: usize> = (
    &'a SVector<f64, N>,
    &'a SVector<f64, N>,
    &'a SVector<f64, N>,
    Option<&'a [f64]>,
    f64,
);

/// The joint torques of the task force `tau` (M values) through `plant` (the tool point's
/// task or the whole pose's), then the drives' limits: [`Arm::joint_torques`].
fn torques_of<P, const N: usize, const M: usize>(
    plant: &P,
    d: &mut ChainData<N>,
    drives: Option<&DriveLimits<N>>,
    (q, qd, gravity, previous_total, period_s): TorquesAt<'_, N>,
    tau: &[f64],
    out: JointTorquesOut<'_>,
) -> Result<DriveReport, ArmError>
where
    P: Manipulator<N, M, Scratch = ChainData<N>>,
{
    let singular = |_| ArmError::Singular {
        what: "joint_torques",
    };
    let tau = SVector::<f64, M>::from_column_slice(tau);
    let (_, j) = plant.kinematics_in(d, q);
    let command = plant
        .command_torques_in(d, q, qd, &j, &tau)
        .map_err(singular)?;
    let Some(drives) = drives else {
        out.torque.copy_from_slice(command.as_slice());
        out.total.copy_from_slice(command.as_slice());
        out.task_force.copy_from_slice(tau.as_slice());
        return Ok(DriveReport::default());
    };
    let previous = previous_total.map(SVector::<f64, N>::from_column_slice);
    let delivered = drives.deliver(&command, gravity, previous.as_ref(), period_s);
    let force = plant
        .delivered_task_force_in(d, q, qd, &j, &delivered.applied)
        .map_err(singular)?;
    out.torque.copy_from_slice(delivered.applied.as_slice());
    out.total.copy_from_slice(delivered.total.as_slice());
    out.task_force.copy_from_slice(force.as_slice());
    Ok(DriveReport {
        drives: true,
        at_torque_limit: bits(&delivered.limited.at_torque_limit),
        at_rate_limit: bits(&delivered.limited.at_rate_limit),
    })
}

fn row_major<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>, out: &mut [f64]) {
    for r in 0..R {
        for c in 0..C {
            out[r * C + c] = m[(r, c)];
        }
    }
}

fn bits<const N: usize>(b: &[bool; N]) -> u32 {
    b.iter()
        .enumerate()
        .fold(0, |acc, (i, &x)| acc | (u32::from(x) << i))
}

impl<const N: usize> Model for ArmOf<N> {
    fn joints(&self) -> &[hri_manipulator::ChainJoint] {
        self.chain.joints()
    }

    fn call(&mut self, f: Function, a: [&[f64]; 3], out: &mut [f64]) -> Result<(), ArmError> {
        let v = |k: usize| SVector::<f64, N>::from_column_slice(a[k]);
        let (ch, d) = (&self.chain, &mut self.data);
        match f {
            Function::ToolPosition => out.copy_from_slice(ch.tool_position(d, &v(0)).as_slice()),
            Function::Jacobian => row_major(&ch.tool_jacobian(d, &v(0)), out),
            Function::JdotQdot => {
                out.copy_from_slice(ch.tool_acceleration_bias(d, &v(0), &v(1)).as_slice())
            }
            Function::ToolRotation => row_major(&ch.tool_placement(d, &v(0)).rotation, out),
            Function::BodyPositions => {
                let k = ch.forward_kinematics(d, &v(0));
                for (i, o) in out.chunks_exact_mut(3).enumerate() {
                    o.copy_from_slice(k.body(i).translation.as_slice());
                }
            }
            Function::BodyRotations => {
                let k = ch.forward_kinematics(d, &v(0));
                for (i, o) in out.chunks_exact_mut(9).enumerate() {
                    row_major(&k.body(i).rotation, o);
                }
            }
            Function::Jacobian6 => row_major(&ch.tool_jacobian6(d, &v(0)), out),
            Function::JdotQdot6 => {
                out.copy_from_slice(ch.tool_acceleration_bias6(d, &v(0), &v(1)).as_slice())
            }
            Function::MassMatrix => row_major(&ch.crba(d, &v(0)), out),
            Function::Nle => out.copy_from_slice(ch.nonlinear_effects(d, &v(0), &v(1)).as_slice()),
            Function::Gravity => out.copy_from_slice(ch.gravity_torque(d, &v(0)).as_slice()),
            Function::Rnea => out.copy_from_slice(ch.rnea(d, &v(0), &v(1), &v(2)).as_slice()),
            Function::Aba => {
                let qdd = ch.aba(d, &v(0), &v(1), &v(2));
                if qdd.iter().any(|x| !x.is_finite()) {
                    return Err(ArmError::Singular { what: f.name() });
                }
                out.copy_from_slice(qdd.as_slice());
            }
            Function::ForwardDynamics => {
                let (q, qd) = (v(0), v(1));
                let tau = SVector::<f64, 3>::from_column_slice(&a[2][..3]);
                let ext = SVector::<f64, 3>::from_column_slice(&a[2][3..]);
                let d = &mut self.plant_data;
                let (_, j) = self.plant.kinematics_in(d, &q);
                let map = self
                    .plant
                    .accel_map_in(d, &q, &qd, &j)
                    .map_err(|_| ArmError::Singular { what: f.name() })?;
                out.copy_from_slice(map.accel(&tau, &ext).as_slice());
            }
        }
        Ok(())
    }

    fn joint_torques(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        previous_total: Option<&[f64]>,
        period_s: f64,
        out: JointTorquesOut<'_>,
    ) -> Result<DriveReport, ArmError> {
        let (q, qd) = (
            SVector::<f64, N>::from_column_slice(q),
            SVector::<f64, N>::from_column_slice(qd),
        );
        let gravity = if self.compensated && self.drives.is_some() {
            self.chain.gravity_torque(&mut self.data, &q)
        } else {
            SVector::zeros()
        };
        let d = &mut self.plant_data;
        let at = (&q, &qd, &gravity, previous_total, period_s);
        if tau.len() == 6 {
            torques_of(&self.pose, d, self.drives.as_ref(), at, tau, out)
        } else {
            torques_of(&self.plant, d, self.drives.as_ref(), at, tau, out)
        }
    }

    fn set_posture(&mut self, posture: Option<&PostureConfig>) -> Result<(), ApiError> {
        let posture = posture
            .map(PostureTask::<N>::new)
            .transpose()
            .map_err(|e| ApiError::Value(e.within("robot.posture")))?;
        self.plant = RedundantArm::new(self.plant.arm().clone(), posture);
        self.pose = RedundantArm::new(self.pose.arm().clone(), posture);
        Ok(())
    }

    fn set_drives(&mut self, drives: Option<&DriveLimitsConfig>) -> Result<(), ApiError> {
        self.drives = drives
            .map(DriveLimits::<N>::new)
            .transpose()
            .map_err(|e| ApiError::Value(e.within("robot.drive")))?;
        Ok(())
    }

    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}

/// An arm's model: a bundled arm, a URDF file, or an arm scenario's robot (with its posture
/// task, drive limits, gravity compensation and start posture). The model's gravity is the
/// description's (`[0, 0, −9.81]` m/s² along the base's `z`) whether or not the robot
/// compensates it; the plant's maps ([`Arm::joint_torques`], [`Arm::forward_dynamics`]) remove
/// it when the robot does.
pub struct Arm {
    model: Box<dyn Model>,
    /// What it was made from (to rebuild it: a pickled arm).
    robot: ArmRobotConfig,
    name: String,
    start: Option<Vec<f64>>,
}

impl Clone for Arm {
    fn clone(&self) -> Self {
        Self {
            model: self.model.clone_box(),
            robot: self.robot.clone(),
            name: self.name.clone(),
            start: self.start.clone(),
        }
    }
}

impl std::fmt::Debug for Arm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Arm")
            .field("name", &self.name)
            .field("joints", &self.joints())
            .finish()
    }
}

/// A bundled arm by its name in a scenario file.
pub fn bundled_arm(name: &str) -> Result<BundledArm, ApiError> {
    match name {
        "panda" => Ok(BundledArm::Panda),
        "ur5" => Ok(BundledArm::Ur5),
        other => Err(ApiError::Choice(format!(
            "arm `{other}`: the bundled arms are \"panda\" and \"ur5\""
        ))),
    }
}

impl Arm {
    /// The arm of a `[robot]` table: its chain, posture task, drive limits and gravity
    /// compensation (the start posture is a scenario's: [`Arm::from_scenario`]).
    pub fn from_robot(robot: &ArmRobotConfig) -> Result<Self, ApiError> {
        Self::from_loaded(robot, &robot.load()?)
    }

    /// [`Arm::from_robot`] of a description already loaded from `robot`
    /// ([`ArmRobotConfig::load`]), for a caller that reads more of it.
    pub fn from_loaded(
        robot: &ArmRobotConfig,
        loaded: &hri_arm::LoadedRobot,
    ) -> Result<Self, ApiError> {
        let model: Box<dyn Model> = hri_arm::with_joints!(loaded.joint_names().len(), N => {
            let (light, weighed) = loaded.chains::<N>()?;
            let mut m = ArmOf::<N> {
                chain: weighed.unwrap_or_else(|| light.clone()),
                data: ChainData::new(),
                pose: RedundantArm::new(
                    ToolPose::new(light.clone(), &Matrix3::identity()).map_err(ApiError::config)?,
                    None,
                ),
                plant: RedundantArm::new(light, None),
                plant_data: ChainData::new(),
                drives: None,
                compensated: robot.gravity_compensation,
            };
            m.set_posture(robot.posture.as_ref())?;
            m.set_drives(robot.drive.as_ref())?;
            Box::new(m)
        }, return Err(loaded.count_error().into()));
        Ok(Self {
            model,
            robot: robot.clone(),
            name: loaded.name().to_owned(),
            start: None,
        })
    }

    /// A bundled arm, `"panda"` (7 joints, to the hand's centre point, fingers locked) or
    /// `"ur5"` (6, to the flange), without posture task or drive limits.
    pub fn bundled(name: &str) -> Result<Self, ApiError> {
        Self::from_robot(&ArmRobotConfig::bundled(bundled_arm(name)?))
    }

    /// The chain of a URDF file from its root link to `end_link` (3 to 7 movable joints not
    /// locked), the tool point `tool_offset_m` in that link's frame (its origin by default),
    /// without posture task or drive limits.
    pub fn from_urdf(
        urdf: PathBuf,
        end_link: String,
        tool_offset_m: Option<[f64; 3]>,
        locked_joints: Option<BTreeMap<String, f64>>,
    ) -> Result<Self, ApiError> {
        if let Some(t) = &tool_offset_m {
            crate::error::finite("tool_offset_m", t)?;
        }
        let mut robot = ArmRobotConfig::urdf(urdf, end_link);
        robot.tool_offset_m = tool_offset_m;
        robot.locked_joints = locked_joints;
        Self::from_robot(&robot)
    }

    /// The arm of an arm scenario, with its start posture (the scenario's inverse kinematics).
    pub fn from_scenario(config: &ArmScenarioConfig) -> Result<Self, ApiError> {
        let start = config.start_posture()?;
        let mut arm = Self::from_robot(&config.robot)?;
        arm.start = Some(start);
        Ok(arm)
    }

    /// With a start posture (a pickled arm's, restored; `None`: none).
    pub fn with_start_posture(mut self, start: Option<Vec<f64>>) -> Self {
        self.start = start;
        self
    }

    /// The `[robot]` table it was made from.
    pub fn robot(&self) -> &ArmRobotConfig {
        &self.robot
    }

    /// The robot's name in its description.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The number of joints.
    pub fn joints(&self) -> usize {
        self.model.joints().len()
    }

    /// The joints' names, root to tool.
    pub fn joint_names(&self) -> Vec<String> {
        self.model.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// The joints' position limits `(lower, upper)` (rad or m; infinite for a continuous
    /// joint).
    pub fn limits(&self) -> (Vec<f64>, Vec<f64>) {
        self.model
            .joints()
            .iter()
            .map(|j| (j.limits.lower, j.limits.upper))
            .unzip()
    }

    /// The scenario's start posture `q(0)` (rad), for an arm made from a scenario.
    pub fn start_posture(&self) -> Option<&[f64]> {
        self.start.as_deref()
    }

    /// Whether the robot adds `Ḡ(q)` through its drives (`robot.gravity_compensation`).
    pub fn gravity_compensation(&self) -> bool {
        self.robot.gravity_compensation
    }

    /// Set the null-space posture task of [`Arm::joint_torques`] (none: `None`).
    pub fn set_posture(&mut self, posture: Option<PostureConfig>) -> Result<(), ApiError> {
        self.model.set_posture(posture.as_ref())?;
        self.robot.posture = posture;
        Ok(())
    }

    /// Set the drives' limits of [`Arm::joint_torques`] (none: `None`).
    pub fn set_drives(&mut self, drives: Option<DriveLimitsConfig>) -> Result<(), ApiError> {
        self.model.set_drives(drives.as_ref())?;
        self.robot.drive = drives;
        Ok(())
    }

    fn check(&self, name: &'static str, v: &[f64], n: usize) -> Result<(), ArmError> {
        if v.len() != n {
            return Err(ArmError::Shape {
                arg: name,
                len: v.len(),
                expected: n,
                what: if n == self.joints() {
                    "one per joint"
                } else {
                    "one per task axis"
                },
            });
        }
        match v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            None => Ok(()),
            Some((index, &value)) => Err(ArmError::NonFinite {
                arg: name,
                index,
                value,
            }),
        }
    }

    fn eval(
        &mut self,
        f: Function,
        args: &[(&'static str, &[f64])],
        out: &mut [f64],
    ) -> Result<(), ArmError> {
        let n = self.joints();
        let mut a: [&[f64]; 3] = [&[]; 3];
        for (k, (name, v)) in args.iter().enumerate() {
            let len = if *name == "tau_f_ext" { 6 } else { n };
            self.check(name, v, len)?;
            a[k] = v;
        }
        let want = f.out_len(n);
        if out.len() != want {
            return Err(ArmError::Shape {
                arg: "out",
                len: out.len(),
                expected: want,
                what: "the output's size",
            });
        }
        self.model.call(f, a, out)
    }

    /// The tool point's position in the base frame (m), into `out` (3).
    pub fn tool_position(&mut self, q: &[f64], out: &mut [f64]) -> Result<(), ArmError> {
        self.eval(Function::ToolPosition, &[("q", q)], out)
    }

    /// The tool point's Jacobian `J(q) = ∂x/∂q` (3 × N, base frame, row-major) into `out`.
    pub fn jacobian(&mut self, q: &[f64], out: &mut [f64]) -> Result<(), ArmError> {
        self.eval(Function::Jacobian, &[("q", q)], out)
    }

    /// `J̇(q, q̇) q̇`, the tool point's acceleration at `q̈ = 0` (m/s², without gravity).
    pub fn jacobian_dot_qdot(
        &mut self,
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
    ) -> Result<(), ArmError> {
        self.eval(Function::JdotQdot, &[("q", q), ("q_dot", qd)], out)
    }

    /// The tool frame's rotation `R(q)` (3 × 3, row-major: the end link's axes in the base
    /// frame) into `out` (beyond the paper, for a pose task).
    pub fn tool_rotation(&mut self, q: &[f64], out: &mut [f64]) -> Result<(), ArmError> {
        self.eval(Function::ToolRotation, &[("q", q)], out)
    }

    /// The origin of every body's frame in the base frame (N × 3, row-major: joint `i`'s
    /// frame, which moves with it, in row `i`) into `out`: with the base's origin and the
    /// tool point, the arm's skeleton, which a replay draws.
    pub fn body_positions(&mut self, q: &[f64], out: &mut [f64]) -> Result<(), ArmError> {
        self.eval(Function::BodyPositions, &[("q", q)], out)
    }

    /// The rotation of every body's frame in the base frame (N × 9: body `i`'s 3 × 3 matrix by
    /// rows in row `i`) into `out`: with [`Self::body_positions`], each body's placement, which
    /// a replay turns the description's visual shapes by.
    pub fn body_rotations(&mut self, q: &[f64], out: &mut [f64]) -> Result<(), ArmError> {
        self.eval(Function::BodyRotations, &[("q", q)], out)
    }

    /// The tool frame's Jacobian (6 × N, row-major; rows 0-2 the tool point's velocity, 3-5 the
    /// angular velocity, both in the base frame: Pinocchio's `LOCAL_WORLD_ALIGNED`) into `out`.
    pub fn jacobian6(&mut self, q: &[f64], out: &mut [f64]) -> Result<(), ArmError> {
        self.eval(Function::Jacobian6, &[("q", q)], out)
    }

    /// `J̇₆(q, q̇) q̇`: the tool point's acceleration and the tool frame's angular acceleration
    /// at `q̈ = 0` without gravity (6 values, base frame).
    pub fn jacobian6_dot_qdot(
        &mut self,
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
    ) -> Result<(), ArmError> {
        self.eval(Function::JdotQdot6, &[("q", q), ("q_dot", qd)], out)
    }

    /// The joint-space inertia `M(q)` (N × N, CRBA, row-major).
    pub fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) -> Result<(), ArmError> {
        self.eval(Function::MassMatrix, &[("q", q)], out)
    }

    /// The nonlinear effects `C(q, q̇) q̇ + G(q)` (RNEA at `q̈ = 0`).
    pub fn nle(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) -> Result<(), ArmError> {
        self.eval(Function::Nle, &[("q", q), ("q_dot", qd)], out)
    }

    /// The gravity torques `G(q)` of the description.
    pub fn gravity(&mut self, q: &[f64], out: &mut [f64]) -> Result<(), ArmError> {
        self.eval(Function::Gravity, &[("q", q)], out)
    }

    /// Forward dynamics `q̈ = M⁻¹(τ − C q̇ − G)` by the articulated-body algorithm.
    pub fn aba(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        out: &mut [f64],
    ) -> Result<(), ArmError> {
        self.eval(Function::Aba, &[("q", q), ("q_dot", qd), ("tau", tau)], out)
    }

    /// Inverse dynamics `τ = M q̈ + C q̇ + G` by recursive Newton-Euler.
    pub fn rnea(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) -> Result<(), ArmError> {
        self.eval(
            Function::Rnea,
            &[("q", q), ("q_dot", qd), ("q_ddot", qdd)],
            out,
        )
    }

    /// The joint accelerations of the arm as the project's plant simulates it:
    /// `q̈ = M̄⁻¹(Jᵀ(τ + f_ext) + (I − JᵀJ̄ᵀ)τ₀ − C̄q̇ − Ḡ)` with the task force `tau_task` and the
    /// external force at the tool `f_ext` (3 each, N), the posture task, and gravity removed
    /// when the robot compensates it.
    pub fn forward_dynamics(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau_task: &[f64],
        f_ext: &[f64],
        out: &mut [f64],
    ) -> Result<(), ArmError> {
        self.check("tau_task", tau_task, 3)?;
        self.check("f_ext", f_ext, 3)?;
        let mut both = [0.0; 6];
        both[..3].copy_from_slice(tau_task);
        both[3..].copy_from_slice(f_ext);
        self.eval(
            Function::ForwardDynamics,
            &[("q", q), ("q_dot", qd), ("tau_f_ext", &both)],
            out,
        )
    }

    /// The joint torques of a task force `tau_task` (from the controller: 3 values, N, at the
    /// tool point; or 6, N and N·m, a pose task's wrench on the tool frame, beyond the paper) as
    /// the project's plant applies them: `τ̄ = Jᵀτ + (I − JᵀJ̄ᵀ)τ₀` with the task's Jacobian
    /// (3 × N, or the tool frame's 6 × N) and the posture task `τ₀` (none: 0; none either where
    /// the task leaves no null space), then the drives' limits when set. **What the limits
    /// bound** is the total torque each drive delivers: `τ̄` plus `Ḡ(q)` when the robot
    /// compensates gravity through the same drives ([`DriveLimits::deliver`], the plant's own
    /// rule). `previous_total` is the last call's `total`, one period `period_s` before (`None`
    /// on the first call: no rate limit). `out.task_force` has the task's length.
    /// Allocation-free.
    pub fn joint_torques(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau_task: &[f64],
        previous_total: Option<&[f64]>,
        period_s: f64,
        out: JointTorquesOut<'_>,
    ) -> Result<DriveReport, ArmError> {
        let n = self.joints();
        self.check("q", q, n)?;
        self.check("q_dot", qd, n)?;
        let task = if tau_task.len() == 6 && n >= 6 { 6 } else { 3 };
        self.check("tau_task", tau_task, task)?;
        if let Some(p) = previous_total {
            self.check("previous_total", p, n)?;
        }
        if !(period_s > 0.0 && period_s.is_finite()) {
            return Err(ArmError::NotPositive {
                arg: "period_s",
                value: period_s,
            });
        }
        for (arg, len, expected) in [
            ("torque", out.torque.len(), n),
            ("total", out.total.len(), n),
            ("task_force", out.task_force.len(), task),
        ] {
            if len != expected {
                return Err(ArmError::Shape {
                    arg,
                    len,
                    expected,
                    what: "the output's size",
                });
            }
        }
        self.model
            .joint_torques(q, qd, tau_task, previous_total, period_s, out)
    }
}
