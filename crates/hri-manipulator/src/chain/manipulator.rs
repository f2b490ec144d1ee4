//! The chain as a [`crate::Manipulator`] of a 3-D point task.

use super::{ChainData, SerialChain};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

impl<const N: usize> SerialChain<N> {
    /// `q̈ = A(τ + f) + b` for a task of `M` rows with Jacobian `j`: `A = M̄⁻¹Jᵀ`,
    /// `b = −M̄⁻¹(C̄q̇ + Ḡ)` (the tool point's task and the whole pose's share it).
    pub(super) fn accel_map_rows<const M: usize>(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
    ) -> Result<crate::AccelMap<N, M>, crate::KinematicsError> {
        let m = self.crba(data, q);
        let Some(ch) = crate::factor::Factor::new(&m) else {
            return Err(crate::KinematicsError::InertiaNotPositive {
                det: crate::determinant_and_inverse(&m).0,
            });
        };
        Ok(crate::AccelMap {
            gain: ch.solve_matrix(&j.transpose()),
            bias: -ch.solve(&self.nonlinear_effects(data, q, qd)),
            command_bias: nalgebra::SVector::zeros(),
        })
    }

    /// `(M̄ + JᵀM_add J) q̈ = Jᵀ(τ + f_0 − M_add J̇q̇) − C̄q̇ − Ḡ` for a task of `M` rows, with `(J,
    /// J̇q̇)` given.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn added_mass_rows<const M: usize>(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        (j, jd_qd): (&SMatrix<f64, M, N>, &SVector<f64, M>),
        tau_cartesian: &SVector<f64, M>,
        f_0: &SVector<f64, M>,
        m_add: &SMatrix<f64, M, M>,
    ) -> Result<SVector<f64, N>, crate::KinematicsError> {
        let jt = j.transpose();
        let m = self.crba(data, q) + jt * m_add * j;
        let rhs = jt * (tau_cartesian + f_0 - m_add * jd_qd) - self.nonlinear_effects(data, q, qd);
        crate::solve_spd(m, rhs)
    }
}

/// The chain as the plant of eq. (1) with its 3-D tool point as the task (`M = 3`). Each call
/// uses a fresh [`ChainData`] on the stack (no allocation); for repeated calls at one state, the
/// inherent methods with a reused scratch avoid recomputing the kinematics.
impl<const N: usize> crate::Manipulator<N, 3> for SerialChain<N> {
    /// The chain's scratch, which keeps one state's placements for the algorithms after the
    /// first: on it one closed-loop evaluation runs forward kinematics once.
    type Scratch = ChainData<N>;

    fn kinematics_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> (Vector3<f64>, SMatrix<f64, 3, N>) {
        self.tool_kinematics(data, q)
    }

    fn joint_dynamics_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let m = self.crba(data, q);
        (m, self.nonlinear_effects(data, q, qd))
    }

    fn accel_map_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, 3, N>,
    ) -> Result<crate::AccelMap<N, 3>, crate::KinematicsError> {
        self.accel_map_rows(data, q, qd, j)
    }

    fn jacobian_dot_times_velocity_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Vector3<f64> {
        self.tool_acceleration_bias(data, q, qd)
    }

    fn forward_dynamics_with_added_mass_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_cartesian: &Vector3<f64>,
        f_0: &Vector3<f64>,
        m_add: &Matrix3<f64>,
    ) -> Result<SVector<f64, N>, crate::KinematicsError> {
        let j = self.tool_jacobian(data, q);
        let jd_qd = self.tool_acceleration_bias(data, q, qd);
        self.added_mass_rows(data, q, qd, (&j, &jd_qd), tau_cartesian, f_0, m_add)
    }

    fn joint_inertia(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.crba(&mut ChainData::new(), q)
    }

    fn joint_coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.coriolis_matrix(&mut ChainData::new(), q, qd)
    }

    fn joint_gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.gravity_torque(&mut ChainData::new(), q)
    }

    fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        SerialChain::potential_energy(self, &mut ChainData::new(), q)
    }

    fn forward_kinematics(&self, q: &SVector<f64, N>) -> Vector3<f64> {
        self.tool_position(&mut ChainData::new(), q)
    }

    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, 3, N> {
        self.tool_jacobian(&mut ChainData::new(), q)
    }

    fn jacobian_dot(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, 3, N> {
        self.tool_jacobian_dot(&mut ChainData::new(), q, qd)
    }

    fn joint_bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.nonlinear_effects(&mut ChainData::new(), q, qd)
    }

    fn joint_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        self.joint_dynamics_in(&mut ChainData::new(), q, qd)
    }

    fn jacobian_dot_times_velocity(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Vector3<f64> {
        self.tool_acceleration_bias(&mut ChainData::new(), q, qd)
    }

    fn kinematics(&self, q: &SVector<f64, N>) -> (Vector3<f64>, SMatrix<f64, 3, N>) {
        self.tool_kinematics(&mut ChainData::new(), q)
    }

    fn singularity_tol(&self) -> f64 {
        self.singularity_tol
    }

    /// The tool frame's axes ([`SerialChain::tool_placement`]).
    fn tool_rotation_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> Option<Matrix3<f64>> {
        Some(self.tool_placement(data, q).rotation)
    }

    fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        SerialChain::kinetic_energy(self, &mut ChainData::new(), q, qd)
    }

    fn accel_map_given_jacobian(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, 3, N>,
    ) -> Result<crate::AccelMap<N, 3>, crate::KinematicsError> {
        self.accel_map_in(&mut ChainData::new(), q, qd, j)
    }

    fn forward_dynamics_joint(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_joint: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, crate::KinematicsError> {
        for (index, &value) in q.iter().chain(qd.iter()).enumerate() {
            if !value.is_finite() {
                return Err(crate::KinematicsError::NonFinite { index, value });
            }
        }
        let data = &mut ChainData::new();
        let qdd = self.aba(data, q, qd, tau_joint);
        if qdd.iter().any(|v| !v.is_finite()) {
            // Finite state, non-finite accelerations: M̄ is singular here (or τ is not finite).
            let m = self.crba(data, q);
            return Err(crate::KinematicsError::InertiaNotPositive {
                det: crate::determinant_and_inverse(&m).0,
            });
        }
        Ok(qdd)
    }

    fn forward_dynamics_with_added_mass(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_cartesian: &Vector3<f64>,
        f_0: &Vector3<f64>,
        m_add: &Matrix3<f64>,
    ) -> Result<SVector<f64, N>, crate::KinematicsError> {
        self.forward_dynamics_with_added_mass_in(
            &mut ChainData::new(),
            q,
            qd,
            tau_cartesian,
            f_0,
            m_add,
        )
    }
}
