//! From a task-space force to joint torques on an arm with more joints than task dimensions
//! (`N > M`), in Khatib's operational-space form, with a damped posture task in the null space.
//! **Beyond the paper**, which has a square Jacobian; for `N = M` the map is `τ̄ = Jᵀ τ`.
//!
//! ```text
//! Λ = (J M̄⁻¹ Jᵀ)⁻¹,   J̄ = M̄⁻¹ Jᵀ Λ   (the dynamically consistent generalised inverse)
//! τ̄ = Jᵀ τ + (I − Jᵀ J̄ᵀ) τ₀,          τ₀ = K_p (q_p − q) − K_d q̇
//! ```
//!
//! The null-space term produces no acceleration of the task point:
//! `J M̄⁻¹ (I − Jᵀ J̄ᵀ) = J M̄⁻¹ − (J M̄⁻¹ Jᵀ) Λ J M̄⁻¹ = 0`, so the controllers, which command `τ`
//! in the task space and know nothing of the robot, see the same task dynamics (1) as on a
//! square arm, while the posture task keeps the redundant joints from drifting.

use crate::factor::Factor;
use crate::{KinematicsError, determinant_and_inverse};
use hri_config::{ValueError, finite, joints, non_negative};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// What a user writes for the posture task `τ₀ = K_p (q_p − q) − K_d q̇`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostureConfig {
    /// The posture `q_p` the redundant joints are drawn to (rad or m, one per joint).
    pub posture_rad: Vec<f64>,
    /// Joint stiffness `K_p` (N·m/rad), `≥ 0`.
    pub stiffness_nm_per_rad: f64,
    /// Joint damping `K_d` (N·m·s/rad), `≥ 0`.
    pub damping_nms_per_rad: f64,
}

/// A validated posture task for an `N`-joint arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PostureTask<const N: usize> {
    posture: SVector<f64, N>,
    kp: f64,
    kd: f64,
}

impl<const N: usize> PostureTask<N> {
    /// Validate: `N` finite posture values, gains finite and `≥ 0`.
    pub fn new(config: &PostureConfig) -> Result<Self, ValueError> {
        let posture = joints::<N>("posture_rad", &config.posture_rad, finite)?;
        Ok(Self {
            posture: SVector::from(posture),
            kp: non_negative("stiffness_nm_per_rad", config.stiffness_nm_per_rad)?,
            kd: non_negative("damping_nms_per_rad", config.damping_nms_per_rad)?,
        })
    }

    /// The posture `q_p`.
    pub fn posture(&self) -> &SVector<f64, N> {
        &self.posture
    }

    /// `τ₀ = K_p (q_p − q) − K_d q̇` (N·m).
    #[inline]
    pub fn torque(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        (self.posture - q) * self.kp - qd * self.kd
    }
}

/// `q̈ = A (τ + f) + b` of an arm with the null-space torque of the posture torque `τ₀`
/// (`m` = `M̄`, `h` = `C̄q̇ + Ḡ`, `j` = `J` at one state), without forming `Λ` or `J̄`: with
/// `u = M̄⁻¹τ₀` and `w = (J M̄⁻¹ Jᵀ)⁻¹ J u` (one solve with the factor of `J M̄⁻¹ Jᵀ`), the
/// null-space torque is `(I − Jᵀ J̄ᵀ)τ₀ = τ₀ − Jᵀ w`, so `A = M̄⁻¹Jᵀ`, `b = u − M̄⁻¹Jᵀ w −
/// M̄⁻¹h`, and `command_bias = τ₀ − Jᵀ w` — the map [`OperationalSpace`] gives, to rounding,
/// at a fraction of its cost (the closed loop builds it at every evaluation). The faults are
/// [`OperationalSpace::new`]'s.
pub(crate) fn null_space_map<const N: usize, const M: usize>(
    m: &SMatrix<f64, N, N>,
    h: &SVector<f64, N>,
    j: &SMatrix<f64, M, N>,
    tau0: &SVector<f64, N>,
) -> Result<crate::AccelMap<N, M>, KinematicsError> {
    let (ch, minv_jt, ca) = factors(m, j)?;
    let u = ch.solve(tau0);
    let w = ca.solve(&(j * u));
    Ok(crate::AccelMap {
        bias: u - minv_jt * w - ch.solve(h),
        gain: minv_jt,
        command_bias: tau0 - j.transpose() * w,
    })
}

/// The factors of `M̄` and `J M̄⁻¹ Jᵀ` with `M̄⁻¹Jᵀ`, or [`OperationalSpace::new`]'s faults.
#[allow(clippy::type_complexity)]
fn factors<const N: usize, const M: usize>(
    inertia: &SMatrix<f64, N, N>,
    jacobian: &SMatrix<f64, M, N>,
) -> Result<(Factor<N>, SMatrix<f64, N, M>, Factor<M>), KinematicsError> {
    let Some(ch) = Factor::new(inertia) else {
        return Err(KinematicsError::InertiaNotPositive {
            det: determinant_and_inverse(inertia).0,
        });
    };
    let minv_jt = ch.solve_matrix(&jacobian.transpose());
    let a = jacobian * minv_jt;
    // An inertia whose factor exists but whose inverse overflows (a denormal mass) is the
    // inertia's fault, not the Jacobian's.
    if !a.iter().all(|v| v.is_finite()) {
        return Err(KinematicsError::InertiaNotPositive {
            det: determinant_and_inverse(inertia).0,
        });
    }
    let Some(ca) = Factor::new(&a) else {
        return Err(KinematicsError::TaskSingular {
            det: determinant_and_inverse(&a).0,
        });
    };
    Ok((ch, minv_jt, ca))
}

/// The operational-space quantities of one state: `J`, `Λ` and `J̄`.
#[derive(Debug, Clone, Copy)]
pub struct OperationalSpace<const N: usize, const M: usize> {
    jacobian: SMatrix<f64, M, N>,
    /// The Cholesky factor of `M̄`.
    inertia: Factor<N>,
    /// `M̄⁻¹ Jᵀ`.
    minv_jt: SMatrix<f64, N, M>,
    /// `Λ = (J M̄⁻¹ Jᵀ)⁻¹`, the task-space inertia (kg).
    lambda: SMatrix<f64, M, M>,
    /// `J̄ = M̄⁻¹ Jᵀ Λ`.
    j_bar: SMatrix<f64, N, M>,
}

impl<const N: usize, const M: usize> OperationalSpace<N, M> {
    /// From `M̄(q)` and `J(q)`. Fails with [`KinematicsError::InertiaNotPositive`] when `M̄` is
    /// not positive definite, [`KinematicsError::TaskSingular`] when `J M̄⁻¹ Jᵀ` is singular
    /// (`J` loses rank: a task singularity), with the determinant found.
    pub fn new(
        inertia: &SMatrix<f64, N, N>,
        jacobian: &SMatrix<f64, M, N>,
    ) -> Result<Self, KinematicsError> {
        let (ch, minv_jt, ca) = factors(inertia, jacobian)?;
        let lambda = ca.inverse();
        Ok(Self {
            jacobian: *jacobian,
            inertia: ch,
            minv_jt,
            lambda,
            j_bar: minv_jt * lambda,
        })
    }

    /// `M̄⁻¹ Jᵀ`, the joint accelerations per unit task force (a by-product of `Λ`).
    pub fn inertia_inverse_jt(&self) -> &SMatrix<f64, N, M> {
        &self.minv_jt
    }

    /// `M̄⁻¹ b`, with the factor of `M̄` computed for `Λ`.
    #[inline]
    pub fn inertia_solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        self.inertia.solve(b)
    }

    /// `Λ`, the task-space inertia (kg).
    pub fn task_inertia(&self) -> &SMatrix<f64, M, M> {
        &self.lambda
    }

    /// `J̄ = M̄⁻¹ Jᵀ Λ`.
    pub fn generalized_inverse(&self) -> &SMatrix<f64, N, M> {
        &self.j_bar
    }

    /// The null-space projector for torques, `I − Jᵀ J̄ᵀ`.
    pub fn null_space_projector(&self) -> SMatrix<f64, N, N> {
        SMatrix::<f64, N, N>::identity() - self.jacobian.transpose() * self.j_bar.transpose()
    }

    /// `τ̄ = Jᵀ τ + (I − Jᵀ J̄ᵀ) τ₀`: the joint torques of a task force `τ` and a null-space
    /// torque `τ₀`.
    #[inline]
    pub fn joint_torque(
        &self,
        tau_task: &SVector<f64, M>,
        tau_null: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let jt = self.jacobian.transpose();
        jt * tau_task + tau_null - jt * (self.j_bar.transpose() * tau_null)
    }

    /// The task force that joint torques `τ̄` deliver, `J̄ᵀ τ̄`: the inverse of
    /// [`Self::joint_torque`] for any null-space torque (`J̄ᵀ Jᵀ = I`, `J̄ᵀ (I − Jᵀ J̄ᵀ) = 0`), and
    /// for torques held by the drives ([`crate::DriveLimits`]) the force they still produce at
    /// the task point.
    #[inline]
    pub fn task_force(&self, joint_torque: &SVector<f64, N>) -> SVector<f64, M> {
        self.j_bar.transpose() * joint_torque
    }
}
