//! A serial chain of rigid bodies with revolute and prismatic joints: the `n`-joint arm of
//! eq. (1), with its rigid-body algorithms.
//!
//! The model ([`SerialChain`]) is immutable once built (from a robot description's parts,
//! [`SerialChain::from_parts`]; the crate `hri-urdf` builds it from URDF); every
//! algorithm takes it, a caller-owned scratch [`ChainData`] and the state, and allocates
//! nothing (the Model/Data split of Pinocchio). Body `i` is the rigid body moved by joint `i`
//! (together with everything fixed to it); its frame is the frame of that joint's child link.
//!
//! | quantity | algorithm | function |
//! |---|---|---|
//! | every link frame | forward kinematics | [`SerialChain::forward_kinematics`] |
//! | `τ = M̄ q̈ + C̄ q̇ + Ḡ` | recursive Newton-Euler (RNEA) | [`SerialChain::rnea`] |
//! | `C̄ q̇ + Ḡ` | RNEA at `q̈ = 0` | [`SerialChain::nonlinear_effects`] |
//! | `Ḡ` | RNEA at `q̇ = q̈ = 0` | [`SerialChain::gravity_torque`] |
//! | `M̄` | composite rigid body (CRBA) | [`SerialChain::crba`] |
//! | `q̈` | articulated body (ABA) | [`SerialChain::aba`] |
//! | `C̄` (Christoffel form, Property 1) | composite form of `Σ Jᵀ(I J̇ + B J)` | [`SerialChain::coriolis_matrix`] |
//! | `x`, `J`, `J̇`, `J̇ q̇` of the tool point | geometric | [`SerialChain::tool_jacobian`] … |
//! | `T`, `U` | body sums | [`SerialChain::kinetic_energy`], [`SerialChain::potential_energy`] |
//!
//! One file per part, as Pinocchio has them: the model (`model.rs`), the data (`data.rs`), one
//! file per algorithm (`kinematics.rs`, `rnea.rs`, `crba.rs`, `aba.rs`, `coriolis.rs`,
//! `energy.rs`), the inverse kinematics (`ik.rs`), the chain as a
//! [`Manipulator`](crate::Manipulator) (`manipulator.rs`) and with the whole tool frame as its
//! task ([`ToolPose`], `pose.rs`).

mod aba;
mod coriolis;
mod crba;
mod data;
mod energy;
mod ik;
mod kinematics;
mod manipulator;
mod model;
mod pose;
mod rnea;

use data::Identity;
pub use data::{ChainData, Kinematics};
pub use ik::{IkError, IkOptions, LimitCrossed, MAX_IK_ITERATIONS};
pub use model::{
    ChainBody, ChainJoint, ChainParts, JointKind, JointLimits, LinkFrame, SerialChain,
};
pub use pose::ToolPose;
