//! The chain with the tool's whole pose as its task (six axes, **beyond the paper**).

use super::{ChainData, SerialChain};
use crate::{AccelMap, KinematicsError, Manipulator};
use hri_config::ValueError;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3, Vector6};

/// A serial chain whose task is the tool's whole pose, the plant of a pose task
/// (**beyond the paper**):
///
/// ```text
/// x = (p, log(R R_cᵀ)),     J q̇ = J₆ q̇ = (v, ω),     J̇q̇ = J̇₆ q̇
/// ```
///
/// `p` the tool point and `R` the tool frame's axes ([`SerialChain::tool_placement`]); the
/// orientation's rows a rotation vector against a fixed frame `R_c`, the chart's centre, so that
/// `R = exp(x_o) R_c`; the Jacobian the tool frame's `LOCAL_WORLD_ALIGNED` one
/// ([`SerialChain::tool_jacobian6`]), whose angular rows give the angular velocity `ω` — not the
/// rate of `x_o`. These are the signals of the six-axis controllers (`hri_blf`'s and
/// `hri_impedance`'s pose task), which compute every orientation error through `exp`, whatever
/// `R_c` is. The chart only has to keep `x_o` off the log's branch at `|x_o| = π` for
/// continuous traces: a centre at the plan's orientation (its start, or its middle) keeps it
/// there while the tool stays within a half turn of it.
///
/// The task command `τ = (f, T)` is a wrench at the tool point in world axes, `τ̄ = J₆ᵀτ`
/// ([`Manipulator::command_torques_in`]); a [`crate::RedundantArm`] of it puts its posture task
/// in the null space of the whole pose (none on a six-joint arm).
#[derive(Debug, Clone, PartialEq)]
pub struct ToolPose<const N: usize> {
    chain: SerialChain<N>,
    centre: Matrix3<f64>,
}

impl<const N: usize> ToolPose<N> {
    /// The pose task of `chain` in the chart centred at `centre` (a rotation, checked:
    /// `centre` names it in the error, `RᵀR` within [`hri_so3::ROTATION_TOLERANCE`] of `I` and
    /// `det R > 0`; projected onto SO(3)).
    pub fn new(chain: SerialChain<N>, centre: &Matrix3<f64>) -> Result<Self, ValueError> {
        let rows = std::array::from_fn(|i| std::array::from_fn(|j| centre[(i, j)]));
        Ok(Self {
            chain,
            centre: hri_so3::rotation("centre", rows)?,
        })
    }

    /// The chain.
    pub fn chain(&self) -> &SerialChain<N> {
        &self.chain
    }

    /// The chart's centre `R_c`.
    pub fn centre(&self) -> &Matrix3<f64> {
        &self.centre
    }

    /// The rotation whose chart coordinates are `x_o`: `exp(x_o) R_c`.
    pub fn rotation_at(&self, x_o: &Vector3<f64>) -> Matrix3<f64> {
        hri_so3::exp(x_o) * self.centre
    }

    /// The chart coordinates of the rotation `r`: `log(R R_cᵀ)`.
    pub fn chart(&self, r: &Matrix3<f64>) -> Vector3<f64> {
        hri_so3::chart(r, &self.centre)
    }

    fn pose(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) -> Vector6<f64> {
        let t = self.chain.tool_placement(data, q);
        let o = self.chart(&t.rotation);
        let p = t.translation;
        Vector6::new(p.x, p.y, p.z, o.x, o.y, o.z)
    }
}

impl<const N: usize> Manipulator<N, 6> for ToolPose<N> {
    /// The chain's scratch: one evaluation runs forward kinematics once.
    type Scratch = ChainData<N>;

    fn kinematics_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> (Vector6<f64>, SMatrix<f64, 6, N>) {
        let x = self.pose(data, q);
        (x, self.chain.tool_jacobian6(data, q))
    }

    fn joint_dynamics_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        self.chain.joint_dynamics_in(data, q, qd)
    }

    fn accel_map_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, 6, N>,
    ) -> Result<AccelMap<N, 6>, KinematicsError> {
        self.chain.accel_map_rows(data, q, qd, j)
    }

    fn jacobian_dot_times_velocity_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Vector6<f64> {
        self.chain.tool_acceleration_bias6(data, q, qd)
    }

    fn forward_dynamics_with_added_mass_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_cartesian: &Vector6<f64>,
        f_0: &Vector6<f64>,
        m_add: &SMatrix<f64, 6, 6>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        let j = self.chain.tool_jacobian6(data, q);
        let jd_qd = self.chain.tool_acceleration_bias6(data, q, qd);
        self.chain
            .added_mass_rows(data, q, qd, (&j, &jd_qd), tau_cartesian, f_0, m_add)
    }

    fn joint_inertia(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        Manipulator::<N, 3>::joint_inertia(&self.chain, q)
    }

    fn joint_coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        Manipulator::<N, 3>::joint_coriolis(&self.chain, q, qd)
    }

    fn joint_gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        Manipulator::<N, 3>::joint_gravity(&self.chain, q)
    }

    fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        Manipulator::<N, 3>::potential_energy(&self.chain, q)
    }

    fn forward_kinematics(&self, q: &SVector<f64, N>) -> Vector6<f64> {
        self.pose(&mut ChainData::new(), q)
    }

    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, 6, N> {
        self.chain.tool_jacobian6(&mut ChainData::new(), q)
    }

    fn jacobian_dot(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, 6, N> {
        self.chain.tool_jacobian_dot6(&mut ChainData::new(), q, qd)
    }

    fn joint_bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        Manipulator::<N, 3>::joint_bias(&self.chain, q, qd)
    }

    fn joint_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        Manipulator::<N, 3>::joint_dynamics(&self.chain, q, qd)
    }

    fn jacobian_dot_times_velocity(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Vector6<f64> {
        self.chain
            .tool_acceleration_bias6(&mut ChainData::new(), q, qd)
    }

    fn kinematics(&self, q: &SVector<f64, N>) -> (Vector6<f64>, SMatrix<f64, 6, N>) {
        self.kinematics_in(&mut ChainData::new(), q)
    }

    fn singularity_tol(&self) -> f64 {
        Manipulator::<N, 3>::singularity_tol(&self.chain)
    }

    /// The tool frame's axes ([`SerialChain::tool_placement`]).
    fn tool_rotation_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> Option<Matrix3<f64>> {
        Some(self.chain.tool_placement(data, q).rotation)
    }

    fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        Manipulator::<N, 3>::kinetic_energy(&self.chain, q, qd)
    }

    fn accel_map_given_jacobian(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, 6, N>,
    ) -> Result<AccelMap<N, 6>, KinematicsError> {
        self.accel_map_in(&mut ChainData::new(), q, qd, j)
    }

    fn forward_dynamics_joint(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_joint: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        Manipulator::<N, 3>::forward_dynamics_joint(&self.chain, q, qd, tau_joint)
    }

    fn forward_dynamics_with_added_mass(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_cartesian: &Vector6<f64>,
        f_0: &Vector6<f64>,
        m_add: &SMatrix<f64, 6, 6>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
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
