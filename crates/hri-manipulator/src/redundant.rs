//! An arm with its null-space posture task: the redundancy resolved on the robot's side
//! ([`RedundantArm`]). **Beyond the paper**, whose arm is square.

use crate::{AccelMap, KinematicsError, Manipulator, OperationalSpace, PostureTask, solve_spd};
use nalgebra::{SMatrix, SVector};

/// An arm with its null-space posture task, itself a [`Manipulator`].
/// **Beyond the paper**, whose arm is square.
///
/// [`RedundantArm`] wraps any [`Manipulator`] with `N > M` joints and a [`PostureTask`] and is
/// itself a [`Manipulator`] whose task command is Khatib's operational-space form
/// ([`OperationalSpace`]):
///
/// ```text
/// τ̄ = Jᵀ τ + (I − Jᵀ J̄ᵀ) τ₀,   τ₀ = K_p (q_p − q) − K_d q̇,
/// M̄ q̈ + C̄ q̇ + Ḡ = τ̄ + Jᵀ f_ext.
/// ```
///
/// Its forward dynamics ([`Manipulator::accel_map_in`], [`Manipulator::forward_dynamics`],
/// [`Manipulator::forward_dynamics_with_added_mass_in`]) and the joint torques of a command
/// ([`Manipulator::command_torques_in`]) include the posture term; its kinematics, joint-space
/// model and energies are the wrapped arm's. Without a posture task (or with `N = M`) it is the
/// wrapped arm. A closed loop that simulates it needs to know nothing of the redundancy.
///
/// ```
/// use hri_manipulator::{Manipulator, PostureConfig, PostureTask, RedundantArm, TwoLinkArm};
/// # use hri_manipulator::TwoLinkConfig;
/// # use nalgebra::Vector2;
/// // A square arm has no null space: the wrapper changes nothing.
/// let arm = TwoLinkArm::new(TwoLinkConfig::paper())?;
/// let posture = PostureTask::<2>::new(&PostureConfig {
///     posture_rad: vec![0.5, 1.0],
///     stiffness_nm_per_rad: 10.0,
///     damping_nms_per_rad: 2.0,
/// })?;
/// let wrapped = RedundantArm::<_, 2, 2>::new(arm.clone(), Some(posture));
/// let (q, qd) = (Vector2::new(0.3, 1.2), Vector2::new(0.1, -0.2));
/// let tau = Vector2::new(1.0, -2.0);
/// let f = Vector2::zeros();
/// assert_eq!(
///     wrapped.forward_dynamics(&q, &qd, &tau, &f)?,
///     arm.forward_dynamics(&q, &qd, &tau, &f)?
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RedundantArm<A, const N: usize, const M: usize> {
    arm: A,
    /// The posture task, kept only where there is a null space (`N > M`).
    posture: Option<PostureTask<N>>,
}

impl<A: Manipulator<N, M>, const N: usize, const M: usize> RedundantArm<A, N, M> {
    /// `arm` with the null-space task `posture` (ignored when `N ≤ M`: no null space).
    pub fn new(arm: A, posture: Option<PostureTask<N>>) -> Self {
        Self {
            arm,
            posture: posture.filter(|_| N > M),
        }
    }

    /// The wrapped arm.
    pub fn arm(&self) -> &A {
        &self.arm
    }

    /// The posture task, if the arm has a null space and one was given.
    pub fn posture(&self) -> Option<&PostureTask<N>> {
        self.posture.as_ref()
    }

    /// `M̄`, `C̄q̇ + Ḡ`, the operational space at the state and the null-space torque
    /// `(I − JᵀJ̄ᵀ)τ₀` of the posture task `posture`.
    #[inline]
    #[allow(clippy::type_complexity)]
    fn null_space(
        &self,
        scratch: &mut A::Scratch,
        posture: &PostureTask<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
    ) -> Result<
        (
            SMatrix<f64, N, N>,
            SVector<f64, N>,
            OperationalSpace<N, M>,
            SVector<f64, N>,
        ),
        KinematicsError,
    > {
        let (m, h) = self.arm.joint_dynamics_in(scratch, q, qd);
        let os = OperationalSpace::new(&m, j)?;
        let tau_null = os.joint_torque(&SVector::zeros(), &posture.torque(q, qd));
        Ok((m, h, os, tau_null))
    }
}

impl<A: Manipulator<N, M>, const N: usize, const M: usize> Manipulator<N, M>
    for RedundantArm<A, N, M>
{
    type Scratch = A::Scratch;

    fn joint_inertia(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.arm.joint_inertia(q)
    }

    fn joint_coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.arm.joint_coriolis(q, qd)
    }

    fn joint_gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.arm.joint_gravity(q)
    }

    fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        self.arm.potential_energy(q)
    }

    fn forward_kinematics(&self, q: &SVector<f64, N>) -> SVector<f64, M> {
        self.arm.forward_kinematics(q)
    }

    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, M, N> {
        self.arm.jacobian(q)
    }

    fn jacobian_dot(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, M, N> {
        self.arm.jacobian_dot(q, qd)
    }

    fn joint_bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.arm.joint_bias(q, qd)
    }

    fn joint_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        self.arm.joint_dynamics(q, qd)
    }

    fn jacobian_dot_times_velocity(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, M> {
        self.arm.jacobian_dot_times_velocity(q, qd)
    }

    fn kinematics(&self, q: &SVector<f64, N>) -> (SVector<f64, M>, SMatrix<f64, M, N>) {
        self.arm.kinematics(q)
    }

    fn singularity_tol(&self) -> f64 {
        self.arm.singularity_tol()
    }

    fn tool_rotation_in(
        &self,
        scratch: &mut A::Scratch,
        q: &SVector<f64, N>,
    ) -> Option<nalgebra::Matrix3<f64>> {
        self.arm.tool_rotation_in(scratch, q)
    }

    fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        self.arm.kinetic_energy(q, qd)
    }

    fn forward_dynamics_given_jacobian(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
        tau_cartesian: &SVector<f64, M>,
        f_ext: &SVector<f64, M>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        if self.posture.is_none() {
            return self
                .arm
                .forward_dynamics_given_jacobian(q, qd, j, tau_cartesian, f_ext);
        }
        Ok(self
            .accel_map_in(&mut A::Scratch::default(), q, qd, j)?
            .accel(tau_cartesian, f_ext))
    }

    fn accel_map_given_jacobian(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
    ) -> Result<AccelMap<N, M>, KinematicsError> {
        self.accel_map_in(&mut A::Scratch::default(), q, qd, j)
    }

    fn forward_dynamics_joint(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_joint: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        self.arm.forward_dynamics_joint(q, qd, tau_joint)
    }

    fn forward_dynamics_with_added_mass(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_cartesian: &SVector<f64, M>,
        f_0: &SVector<f64, M>,
        m_add: &SMatrix<f64, M, M>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        self.forward_dynamics_with_added_mass_in(
            &mut A::Scratch::default(),
            q,
            qd,
            tau_cartesian,
            f_0,
            m_add,
        )
    }

    fn kinematics_in(
        &self,
        scratch: &mut A::Scratch,
        q: &SVector<f64, N>,
    ) -> (SVector<f64, M>, SMatrix<f64, M, N>) {
        self.arm.kinematics_in(scratch, q)
    }

    fn joint_dynamics_in(
        &self,
        scratch: &mut A::Scratch,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        self.arm.joint_dynamics_in(scratch, q, qd)
    }

    fn jacobian_dot_times_velocity_in(
        &self,
        scratch: &mut A::Scratch,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, M> {
        self.arm.jacobian_dot_times_velocity_in(scratch, q, qd)
    }

    /// `q̈ = A(τ + f) + b` with the posture task's null-space torque in `b`:
    /// `A = M̄⁻¹Jᵀ`, `b = M̄⁻¹((I − JᵀJ̄ᵀ)τ₀ − C̄q̇ − Ḡ)`, the factor of `M̄` that `Λ` needed
    /// serving both.
    #[inline]
    fn accel_map_in(
        &self,
        scratch: &mut A::Scratch,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
    ) -> Result<AccelMap<N, M>, KinematicsError> {
        let Some(posture) = &self.posture else {
            return self.arm.accel_map_in(scratch, q, qd, j);
        };
        let (m, h) = self.arm.joint_dynamics_in(scratch, q, qd);
        crate::operational::null_space_map(&m, &h, j, &posture.torque(q, qd))
    }

    /// `(M̄ + JᵀM_add J) q̈ = Jᵀ(τ + f_0) − JᵀM_add J̇q̇ + (I − JᵀJ̄ᵀ)τ₀ − C̄q̇ − Ḡ`.
    fn forward_dynamics_with_added_mass_in(
        &self,
        scratch: &mut A::Scratch,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_cartesian: &SVector<f64, M>,
        f_0: &SVector<f64, M>,
        m_add: &SMatrix<f64, M, M>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        let Some(posture) = &self.posture else {
            return self.arm.forward_dynamics_with_added_mass_in(
                scratch,
                q,
                qd,
                tau_cartesian,
                f_0,
                m_add,
            );
        };
        let (_, j) = self.arm.kinematics_in(scratch, q);
        let (m, h, _, tau_null) = self.null_space(scratch, posture, q, qd, &j)?;
        let jt = j.transpose();
        let jdqd = self.arm.jacobian_dot_times_velocity_in(scratch, q, qd);
        let rhs = jt * (tau_cartesian + f_0) - jt * (m_add * jdqd) + tau_null - h;
        solve_spd(m + jt * m_add * j, rhs)
    }

    /// `τ̄ = Jᵀτ + (I − JᵀJ̄ᵀ)τ₀`.
    fn command_torques_in(
        &self,
        scratch: &mut A::Scratch,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
        tau_task: &SVector<f64, M>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        match &self.posture {
            None => self.arm.command_torques_in(scratch, q, qd, j, tau_task),
            Some(posture) => {
                let (m, _) = self.arm.joint_dynamics_in(scratch, q, qd);
                Ok(OperationalSpace::new(&m, j)?.joint_torque(tau_task, &posture.torque(q, qd)))
            }
        }
    }
}
