//! What every closed loop shares: its real-time faults, the trace's channel names, and the
//! snapshot of one evaluation. The loops themselves are in [`crate::coupled`].

use hri_blf::InnerFault;
pub use hri_cascade::inner_signals;
use hri_impedance::OuterFault;
use hri_manipulator::KinematicsError;
use nalgebra::SVector;

/// A real-time fault of the closed loop: which part failed, with its time and value.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LoopFault {
    /// The inner loop faulted (barrier reached, non-finite signal, ...).
    #[error("inner loop: {0}")]
    Inner(InnerFault),
    /// The outer loop faulted (Hurwitz lost, ...).
    #[error("outer loop: {0}")]
    Outer(OuterFault),
    /// The sampled controller faulted in a way neither loop names alone.
    #[error("controller: {0}")]
    Cascade(hri_cascade::CascadeFault),
    /// A joint crossed its position limit.
    #[error("plant: {0}")]
    JointLimit(JointLimitFault),
    /// A joint's speed or effort went over its description's limit, in a run told to stop
    /// there ([`crate::OverLimit::Stop`]).
    #[error("plant: {0}")]
    JointRate(crate::joints::JointRateFault),
    /// The sensing model refused a sample (`[sensing]`: a non-finite reading, ...).
    #[error("plant: {0}")]
    Sensing(crate::sensing::SensingFault),
    /// The plant faulted (singular Jacobian, ...).
    #[error("t = {t} s: plant: {err}")]
    Plant {
        /// Time (s).
        t: f64,
        /// The kinematic fault.
        err: KinematicsError,
    },
}

/// A joint position outside its limits while running: which joint, when, and where (a
/// real-time fault, `Copy`; the joint by its index, named by the scenario's message).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("t = {t} s: joint {joint} at {value} outside its limits [{lower}, {upper}]")]
pub struct JointLimitFault {
    /// Time (s).
    pub t: f64,
    /// Index of the joint.
    pub joint: usize,
    /// Its position (rad or m).
    pub value: f64,
    /// Lower limit.
    pub lower: f64,
    /// Upper limit.
    pub upper: f64,
}

/// The names of the channels every scenario records, as constants: a misspelt channel is a
/// compile error, not an empty column.
pub mod channel {
    /// Time (s).
    pub const T: &str = "t";
    /// End-effector position `x`, axis 1 (m).
    pub const X1: &str = "x1";
    /// End-effector position `x`, axis 2 (m).
    pub const X2: &str = "x2";
    /// End-effector velocity `ẋ`, axis 1 (m/s).
    pub const X_DOT1: &str = "x_dot1";
    /// End-effector velocity `ẋ`, axis 2 (m/s).
    pub const X_DOT2: &str = "x_dot2";
    /// Desired position `x_d`, axis 1 (m).
    pub const X_D1: &str = "x_d1";
    /// Desired position `x_d`, axis 2 (m).
    pub const X_D2: &str = "x_d2";
    /// Desired velocity `ẋ_d`, axis 1 (m/s).
    pub const X_D_DOT1: &str = "x_d_dot1";
    /// Desired velocity `ẋ_d`, axis 2 (m/s).
    pub const X_D_DOT2: &str = "x_d_dot2";
    /// Reference-model position `x_m`, axis 1 (m).
    pub const X_M1: &str = "x_m1";
    /// Reference-model position `x_m`, axis 2 (m).
    pub const X_M2: &str = "x_m2";
    /// Reference-model velocity `ẋ_m`, axis 1 (m/s).
    pub const X_M_DOT1: &str = "x_m_dot1";
    /// Reference-model velocity `ẋ_m`, axis 2 (m/s).
    pub const X_M_DOT2: &str = "x_m_dot2";
    /// Model-following error `e1 = x_m − x`, axis 1 (m).
    pub const E1_1: &str = "e1_1";
    /// Model-following error `e1`, axis 2 (m).
    pub const E1_2: &str = "e1_2";
    /// `‖e1‖` (m).
    pub const E1_NORM: &str = "e1_norm";
    /// Velocity error `e2`, axis 1 (m).
    pub const E2_1: &str = "e2_1";
    /// Velocity error `e2`, axis 2 (m).
    pub const E2_2: &str = "e2_2";
    /// Human force `f_H`, axis 1 (N).
    pub const F_H1: &str = "f_h1";
    /// Human force `f_H`, axis 2 (N).
    pub const F_H2: &str = "f_h2";
    /// `‖f_H‖` (N).
    pub const F_H_NORM: &str = "f_h_norm";
    /// Command `τ`, axis 1 (N).
    pub const TAU1: &str = "tau1";
    /// Command `τ`, axis 2 (N).
    pub const TAU2: &str = "tau2";
    /// Damping `B_r`, axis 1 (N*s/(m*kg)).
    pub const B_R1: &str = "b_r1";
    /// Damping `B_r`, axis 2 (N*s/(m*kg)).
    pub const B_R2: &str = "b_r2";
    /// Stiffness `K_r`, axis 1 (N/(m*kg)).
    pub const K_R1: &str = "k_r1";
    /// Stiffness `K_r`, axis 2 (N/(m*kg)).
    pub const K_R2: &str = "k_r2";
    /// Barrier margin `κ_e − ‖e1‖` (m).
    pub const BARRIER_MARGIN: &str = "barrier_margin";
    /// The running cost `C = ∫‖f_H‖² dt` (N^2*s).
    pub const COST_C: &str = "cost_c";
    /// `‖Ŵ1‖` (1).
    pub const W1_NORM: &str = "w1_norm";
    /// `‖Ŵ2‖` (1).
    pub const W2_NORM: &str = "w2_norm";
    /// 1 while the inner loop's command limit holds axis 1's command, else 0 (beyond the paper).
    pub const SATURATED1: &str = "saturated1";
    /// 1 while the command limit holds axis 2's command, else 0 (beyond the paper).
    pub const SATURATED2: &str = "saturated2";
    /// The energy tank's level, 0 without `outer.passivity` (J; beyond the paper).
    pub const TANK_J: &str = "tank_j";
}

/// The channels every planar scenario's loop records, `(name, unit)`, in the trace's column
/// order; the plant's own follow them ([`crate::plant::Plant::trace_channels`]: an arm's joint
/// positions `q1 … qN`).
pub const CHANNELS: &[(&str, &str)] = &[
    (channel::T, "s"),
    (channel::X1, "m"),
    (channel::X2, "m"),
    (channel::X_DOT1, "m/s"),
    (channel::X_DOT2, "m/s"),
    (channel::X_D1, "m"),
    (channel::X_D2, "m"),
    (channel::X_D_DOT1, "m/s"),
    (channel::X_D_DOT2, "m/s"),
    (channel::X_M1, "m"),
    (channel::X_M2, "m"),
    (channel::X_M_DOT1, "m/s"),
    (channel::X_M_DOT2, "m/s"),
    (channel::E1_1, "m"),
    (channel::E1_2, "m"),
    (channel::E1_NORM, "m"),
    (channel::E2_1, "m"),
    (channel::E2_2, "m"),
    (channel::F_H1, "N"),
    (channel::F_H2, "N"),
    (channel::F_H_NORM, "N"),
    (channel::TAU1, "N"),
    (channel::TAU2, "N"),
    (channel::B_R1, "N*s/(m*kg)"),
    (channel::B_R2, "N*s/(m*kg)"),
    (channel::K_R1, "N/(m*kg)"),
    (channel::K_R2, "N/(m*kg)"),
    (channel::BARRIER_MARGIN, "m"),
    (channel::COST_C, "N^2*s"),
    (channel::W1_NORM, "1"),
    (channel::W2_NORM, "1"),
    (channel::SATURATED1, "1"),
    (channel::SATURATED2, "1"),
    (channel::TANK_J, "J"),
];

/// Everything observable at one instant (true plant values, and the controller's outputs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Snapshot<const M: usize = 2> {
    /// Time (s).
    pub t: f64,
    /// True position (m).
    pub x: SVector<f64, M>,
    /// True velocity (m/s).
    pub x_dot: SVector<f64, M>,
    /// Desired position (m).
    pub x_d: SVector<f64, M>,
    /// Desired velocity (m/s).
    pub x_d_dot: SVector<f64, M>,
    /// Reference position (m).
    pub x_m: SVector<f64, M>,
    /// Reference velocity (m/s).
    pub x_m_dot: SVector<f64, M>,
    /// `e1 = x_m − x` as the controller sees it (m).
    pub e1: SVector<f64, M>,
    /// `e2 = x_m − x_d` (m).
    pub e2: SVector<f64, M>,
    /// `ė1` as the controller sees it (m/s).
    pub e1_dot: SVector<f64, M>,
    /// `e_s = ė1 + K1 e1` (m/s).
    pub es: SVector<f64, M>,
    /// `ẋ_r` (m/s).
    pub xr_dot: SVector<f64, M>,
    /// `ẍ_r` (m/s²).
    pub xr_ddot: SVector<f64, M>,
    /// True interaction force (N).
    pub f_h: SVector<f64, M>,
    /// Applied Cartesian command after saturation (N).
    pub tau: SVector<f64, M>,
    /// Damping in use.
    pub b_r: SVector<f64, M>,
    /// Stiffness in use.
    pub k_r: SVector<f64, M>,
    /// `κ_e − ‖e1‖` (m), of the position rows on the pose task.
    pub barrier_margin: f64,
    /// `κ_o − ‖e1_o‖` (rad) on the pose task under (24); `+∞` otherwise.
    #[serde(default = "infinite")]
    pub orientation_margin: f64,
    /// The axes on which the inner loop's command limit is active.
    #[serde(with = "crate::arrays")]
    pub saturated: [bool; M],
    /// The energy tank's level (J); 0 without `outer.passivity`.
    pub tank_j: f64,
}

fn infinite() -> f64 {
    f64::INFINITY
}

impl<const M: usize> Default for Snapshot<M> {
    fn default() -> Self {
        let z = SVector::zeros();
        Self {
            t: 0.0,
            x: z,
            x_dot: z,
            x_d: z,
            x_d_dot: z,
            x_m: z,
            x_m_dot: z,
            e1: z,
            e2: z,
            e1_dot: z,
            es: z,
            xr_dot: z,
            xr_ddot: z,
            f_h: z,
            tau: z,
            b_r: z,
            k_r: z,
            barrier_margin: 0.0,
            orientation_margin: f64::INFINITY,
            saturated: [false; M],
            tank_j: 0.0,
        }
    }
}
