//! Robot manipulator models for physical human-robot interaction.
//!
//! This crate is the *plant* of the paper: the rigid-body dynamics of a serial arm in joint space
//! and their Cartesian form, eq. (1),
//!
//! ```text
//! M(q) ẍ + C(q, q̇) ẋ + G(q) = τ + f_H,
//! M = J⁻ᵀ M̄ J⁻¹,  C = J⁻ᵀ (C̄ − M̄ J⁻¹ J̇) J⁻¹,  G = J⁻ᵀ Ḡ,  τ̄ = Jᵀ τ.
//! ```
//!
//! The controller crates never depend on this one: for them the robot is unknown. Only scenarios
//! and tests use it, to simulate the true arm and to evaluate true Lyapunov functions.
//!
//! * [`Manipulator`] is the abstraction, generic over the number of joints `N` and the task
//!   dimension `M` (`J` is `M × N`); `M = N` by default, as in the paper, where `J` is square.
//! * [`CartesianModel`] adds what needs a square `J`: `J⁻¹` and the Cartesian form of eq. (1).
//! * [`TwoLinkArm`] is the planar two-link arm in the vertical plane of Section 4.
//! * [`SerialChain`] is any serial arm of revolute and prismatic joints, with a 3-D tool point
//!   as its task (`M = 3`) and the rigid-body algorithms (RNEA, CRBA, ABA, Jacobians) on
//!   caller-owned scratch ([`ChainData`]), built from its parts ([`SerialChain::from_parts`]).
//!   The crate `hri-urdf` loads one from URDF and bundles the Panda and the UR5 (its docs show
//!   the Panda's `M(q)` and `G(q)`); the URDF parser stays out of a build that needs only the
//!   planar arm.
//! * [`OperationalSpace`] and [`PostureTask`] map a task force to joint torques on a redundant
//!   arm, and [`RedundantArm`] is such an arm with its posture task, itself a [`Manipulator`]
//!   whose dynamics include the null-space term (beyond the paper).
//!
//! # Example
//!
//! The planar arm of Section 4:
//!
//! ```
//! use hri_manipulator::{CartesianModel, Elbow, Manipulator, TwoLinkArm, TwoLinkConfig};
//! use nalgebra::Vector2;
//!
//! let arm = TwoLinkArm::new(TwoLinkConfig::paper())?;
//! let q = arm.inverse_kinematics(&Vector2::new(1.1, 0.6), Elbow::Up)?;
//! let x = arm.forward_kinematics(&q);
//! assert!((x - Vector2::new(1.1, 0.6)).norm() < 1e-12);
//! let cart = arm.cartesian_dynamics(&q, &Vector2::zeros())?;
//! assert!(cart.inertia.symmetric_eigenvalues().min() > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod chain;
mod drive;
mod factor;
mod operational;
mod redundant;
pub mod spatial;
mod two_link;

pub use chain::{
    ChainBody, ChainData, ChainJoint, ChainParts, IkError, IkOptions, JointKind, JointLimits,
    Kinematics, LimitCrossed, LinkFrame, MAX_IK_ITERATIONS, SerialChain, ToolPose,
};
pub use drive::{Delivered, DriveLimits, DriveLimitsConfig, LimitedTorque};
pub use operational::{OperationalSpace, PostureConfig, PostureTask};
pub use redundant::RedundantArm;
pub use two_link::{Elbow, MassDistribution, TwoLinkArm, TwoLinkConfig};

use nalgebra::{SMatrix, SVector};

/// Default threshold on `|det J|` below which the Jacobian is treated as singular (m² for the
/// planar two-link arm: `det J = L1 L2 sin q2`).
pub const DEFAULT_SINGULARITY_TOL: f64 = 1e-6;

/// Configuration errors: invalid physical parameters (the field and the value). The arm's
/// rules are all ranges of single values, so this is the workspace's shared value error.
pub type ConfigError = hri_config::ValueError;

/// Kinematic faults. These are `Copy` so that they can be returned from a real-time loop.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// The Cartesian target lies outside the workspace (`|cos q2| > 1`).
    #[error(
        "target ({x}, {y}) m is unreachable: distance {distance} m outside [{min_reach}, {max_reach}] m"
    )]
    Unreachable {
        /// Target x (m).
        x: f64,
        /// Target y (m).
        y: f64,
        /// Distance of the target from the base (m).
        distance: f64,
        /// Smallest reachable distance (m).
        min_reach: f64,
        /// Largest reachable distance (m).
        max_reach: f64,
    },
    /// `|det J|` fell below the singularity threshold: `J⁻¹` of eq. (1) does not exist.
    #[error("singular Jacobian: |det J| = {det_abs:e} below the threshold {tol:e}")]
    Singular {
        /// `|det J|` at the configuration.
        det_abs: f64,
        /// The threshold in force.
        tol: f64,
    },
    /// The joint-space inertia `M̄(q)` is not positive definite: no body of the arm has a mass
    /// and inertia the arithmetic can hold (a zero or denormal mass in the description).
    #[error(
        "the joint-space inertia M̄(q) is not positive definite (det = {det:e}): a body's mass or inertia is zero or too small to compute with; check the description's <mass> and <inertia>"
    )]
    InertiaNotPositive {
        /// `det M̄`.
        det: f64,
    },
    /// `J M̄⁻¹ Jᵀ` is singular: the Jacobian lost rank at this posture (a task singularity).
    #[error(
        "task singularity: J M̄⁻¹ Jᵀ is singular at this posture (det = {det:e}): the tool cannot move along some direction"
    )]
    TaskSingular {
        /// `det (J M̄⁻¹ Jᵀ)`.
        det: f64,
    },
    /// A non-finite joint position or velocity was given.
    #[error("non-finite joint state: component {index} = {value}")]
    NonFinite {
        /// Index in `[q; q̇]`.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// The Cartesian quantities of eq. (1) at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartesianDynamics<const N: usize> {
    /// `M = J⁻ᵀ M̄ J⁻¹` (kg).
    pub inertia: SMatrix<f64, N, N>,
    /// `C = J⁻ᵀ (C̄ − M̄ J⁻¹ J̇) J⁻¹` (kg/s).
    pub coriolis: SMatrix<f64, N, N>,
    /// `G = J⁻ᵀ Ḡ` (N).
    pub gravity: SVector<f64, N>,
    /// The Jacobian `J` at the state.
    pub jacobian: SMatrix<f64, N, N>,
    /// `J⁻¹`.
    pub jacobian_inv: SMatrix<f64, N, N>,
}

/// The forward dynamics (1), in joint space `M̄ q̈ + C̄ q̇ + Ḡ = Jᵀ(τ + f_ext)`, as an affine map
/// of the total task-space force `u = τ + f_ext`: `q̈ = A u + b` with `A = M̄⁻¹Jᵀ` and
/// `b = −M̄⁻¹(C̄ q̇ + Ḡ)`, at one state `(q, q̇)`.
///
/// Nothing in it depends on the command, so a closed loop can build it before its controller
/// runs and finish the plant with one `N × M` product afterwards
/// ([`Manipulator::accel_map_given_jacobian`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelMap<const N: usize, const M: usize = N> {
    /// `A = M̄⁻¹Jᵀ` (rad/s² per N).
    pub gain: SMatrix<f64, N, M>,
    /// `b = −M̄⁻¹(C̄ q̇ + Ḡ)` (rad/s²): the acceleration with no force applied.
    pub bias: SVector<f64, N>,
    /// What the arm adds of its own to the command's `Jᵀτ` (N·m): the posture task's
    /// null-space torque `(I − JᵀJ̄ᵀ)τ₀` of a redundant arm ([`RedundantArm`]), zero otherwise;
    /// so that the command's joint torques at this state are `Jᵀτ + command_bias`.
    pub command_bias: SVector<f64, N>,
}

impl<const N: usize, const M: usize> AccelMap<N, M> {
    /// `q̈ = A (τ + f_ext) + b`.
    #[inline]
    pub fn accel(
        &self,
        tau_cartesian: &SVector<f64, M>,
        f_ext: &SVector<f64, M>,
    ) -> SVector<f64, N> {
        self.gain * (tau_cartesian + f_ext) + self.bias
    }
}

/// A serial manipulator with `N` joints and an `M`-dimensional task space (`M = N` unless
/// given): the joint-space model of eq. (1) and the kinematics of the task point.
///
/// Implementors provide the joint-space model (`M̄`, `C̄` in Christoffel form, `Ḡ`) and the
/// kinematics (`x ∈ ℝᴹ`, `J ∈ ℝᴹˣᴺ`, `J̇`); forward dynamics and energies are provided
/// methods, which an implementor may override with faster algorithms ([`SerialChain`] does).
pub trait Manipulator<const N: usize, const M: usize = N> {
    /// Caller-owned scratch for the `*_in` methods, which a closed loop keeps and passes at
    /// every evaluation: an arm may keep there what one state's algorithms share (a serial
    /// chain its placements, so that one evaluation runs forward kinematics once). `()` for an
    /// arm whose closed forms need none. Create it with `Default`; its content is never read
    /// before an algorithm has written it for the state asked about.
    type Scratch: Default + Clone + std::fmt::Debug + Send + Sync;

    /// Joint-space inertia `M̄(q)` (symmetric positive definite).
    fn joint_inertia(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N>;
    /// Coriolis/centrifugal matrix `C̄(q, q̇)` in Christoffel form, so that `dM̄/dt − 2C̄` is
    /// skew-symmetric (Property 1).
    fn joint_coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N>;
    /// Gravity torques `Ḡ(q) = ∂U/∂q`.
    fn joint_gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N>;
    /// Potential energy `U(q)` (J), zero at the base height.
    fn potential_energy(&self, q: &SVector<f64, N>) -> f64;
    /// Forward kinematics `x(q)` of the end effector (m).
    fn forward_kinematics(&self, q: &SVector<f64, N>) -> SVector<f64, M>;
    /// Jacobian `J(q) = ∂x/∂q`.
    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, M, N>;
    /// Time derivative of the Jacobian `J̇(q, q̇)`.
    fn jacobian_dot(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, M, N>;

    /// The nonlinear effects `C̄(q, q̇) q̇ + Ḡ(q)` (inverse dynamics at `q̈ = 0`).
    fn joint_bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.joint_coriolis(q, qd) * qd + self.joint_gravity(q)
    }

    /// `(M̄(q), C̄(q, q̇) q̇ + Ḡ(q))` together: implementors may override it to share the
    /// kinematics between the two ([`SerialChain`] does).
    fn joint_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        (self.joint_inertia(q), self.joint_bias(q, qd))
    }

    /// `J̇(q, q̇) q̇`: the end effector's acceleration at `q̈ = 0`.
    fn jacobian_dot_times_velocity(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, M> {
        self.jacobian_dot(q, qd) * qd
    }

    /// Forward kinematics and Jacobian together, `(x(q), J(q))`. Implementors may override it to
    /// share the trigonometry between the two (the two-link arm does).
    fn kinematics(&self, q: &SVector<f64, N>) -> (SVector<f64, M>, SMatrix<f64, M, N>) {
        (self.forward_kinematics(q), self.jacobian(q))
    }

    /// The tool frame's axes in the base frame at `q` (a rotation), where the arm knows them:
    /// what a wrist sensor's reading is rotated by (**beyond the paper**). `None` by default;
    /// the planar arm gives the turn about its plane's normal, a serial chain its tool frame's.
    fn tool_rotation_in(
        &self,
        _scratch: &mut Self::Scratch,
        _q: &SVector<f64, N>,
    ) -> Option<nalgebra::Matrix3<f64>> {
        None
    }

    /// Threshold on `|det J|` below which a square Jacobian is singular
    /// ([`CartesianModel::jacobian_inverse`]).
    fn singularity_tol(&self) -> f64 {
        DEFAULT_SINGULARITY_TOL
    }

    /// Kinetic energy `½ q̇ᵀ M̄ q̇` (J).
    fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        0.5 * qd.dot(&(self.joint_inertia(q) * qd))
    }

    /// Cartesian velocity `ẋ = J q̇`.
    fn cartesian_velocity(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, M> {
        self.jacobian(q) * qd
    }

    /// Joint accelerations from `M̄ q̈ + C̄ q̇ + Ḡ = Jᵀ(τ + f_ext)`, eq. (1) mapped to joint space
    /// (`τ̄ = Jᵀτ`), for a task-space control force `τ` and an external task-space force `f_ext`
    /// (the human's `f_H`).
    fn forward_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_cartesian: &SVector<f64, M>,
        f_ext: &SVector<f64, M>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        self.forward_dynamics_given_jacobian(q, qd, &self.jacobian(q), tau_cartesian, f_ext)
    }

    /// [`Self::forward_dynamics`] with the Jacobian at `q` already computed (e.g. by
    /// [`Self::kinematics`]), to avoid computing it twice in a simulation step. `j` must be the
    /// Jacobian at `q`: implementations may read configuration-dependent terms from it (the
    /// two-link arm takes all of its trigonometry from `j`).
    fn forward_dynamics_given_jacobian(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
        tau_cartesian: &SVector<f64, M>,
        f_ext: &SVector<f64, M>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        self.forward_dynamics_joint(q, qd, &(j.transpose() * (tau_cartesian + f_ext)))
    }

    /// [`Self::forward_dynamics_given_jacobian`] as the affine map [`AccelMap`] of the task
    /// force, for a caller that knows the state before it knows the command (`j` must be the
    /// Jacobian at `q`). Agrees with [`Self::forward_dynamics_given_jacobian`] to rounding.
    fn accel_map_given_jacobian(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
    ) -> Result<AccelMap<N, M>, KinematicsError> {
        let m = self.joint_inertia(q);
        let Some(ch) = m.cholesky() else {
            return Err(KinematicsError::Singular {
                det_abs: determinant_and_inverse(&m).0.abs(),
                tol: 0.0,
            });
        };
        Ok(AccelMap {
            gain: ch.solve(&j.transpose()),
            bias: -ch.solve(&(self.joint_coriolis(q, qd) * qd + self.joint_gravity(q))),
            command_bias: SVector::zeros(),
        })
    }

    /// Joint accelerations from joint torques: `q̈ = M̄⁻¹(τ̄ − C̄ q̇ − Ḡ)`.
    fn forward_dynamics_joint(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_joint: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        let rhs = tau_joint - self.joint_coriolis(q, qd) * qd - self.joint_gravity(q);
        solve_spd(self.joint_inertia(q), rhs)
    }

    /// Forward dynamics with an extra task-space inertia `M_add` rigidly attached at the end
    /// effector, i.e. an external force `f = f_0 − M_add ẍ` (a human limb with mass, eq. (3)):
    /// `(M̄ + JᵀM_add J) q̈ = Jᵀ(τ + f_0) − JᵀM_add J̇ q̇ − C̄ q̇ − Ḡ`.
    fn forward_dynamics_with_added_mass(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_cartesian: &SVector<f64, M>,
        f_0: &SVector<f64, M>,
        m_add: &SMatrix<f64, M, M>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        let j = self.jacobian(q);
        let jt = j.transpose();
        let jd = self.jacobian_dot(q, qd);
        let m = self.joint_inertia(q) + jt * m_add * j;
        let rhs = jt * (tau_cartesian + f_0)
            - jt * (m_add * (jd * qd))
            - self.joint_coriolis(q, qd) * qd
            - self.joint_gravity(q);
        solve_spd(m, rhs)
    }

    /// [`Self::kinematics`] on caller-owned scratch, which keeps what the state's other `*_in`
    /// methods share.
    fn kinematics_in(
        &self,
        _scratch: &mut Self::Scratch,
        q: &SVector<f64, N>,
    ) -> (SVector<f64, M>, SMatrix<f64, M, N>) {
        self.kinematics(q)
    }

    /// [`Self::joint_dynamics`] on caller-owned scratch.
    fn joint_dynamics_in(
        &self,
        _scratch: &mut Self::Scratch,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        self.joint_dynamics(q, qd)
    }

    /// [`Self::accel_map_given_jacobian`] on caller-owned scratch.
    fn accel_map_in(
        &self,
        _scratch: &mut Self::Scratch,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
    ) -> Result<AccelMap<N, M>, KinematicsError> {
        self.accel_map_given_jacobian(q, qd, j)
    }

    /// [`Self::jacobian_dot_times_velocity`] on caller-owned scratch.
    fn jacobian_dot_times_velocity_in(
        &self,
        _scratch: &mut Self::Scratch,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, M> {
        self.jacobian_dot_times_velocity(q, qd)
    }

    /// [`Self::forward_dynamics_with_added_mass`] on caller-owned scratch.
    fn forward_dynamics_with_added_mass_in(
        &self,
        _scratch: &mut Self::Scratch,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_cartesian: &SVector<f64, M>,
        f_0: &SVector<f64, M>,
        m_add: &SMatrix<f64, M, M>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        self.forward_dynamics_with_added_mass(q, qd, tau_cartesian, f_0, m_add)
    }

    /// The joint torques `τ̄` that the task command `τ` becomes at `(q, q̇)` (`j`: the Jacobian
    /// there): `Jᵀτ` (eq. (1)) for an arm without a null space; a redundant arm adds its
    /// null-space task ([`RedundantArm`]). What drives receive, and what
    /// [`Self::accel_map_in`] integrates.
    fn command_torques_in(
        &self,
        _scratch: &mut Self::Scratch,
        _q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
        tau_task: &SVector<f64, M>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        Ok(j.transpose() * tau_task)
    }

    /// The task force that joint torques `τ̄` deliver at the tool, `J̄ᵀτ̄` with
    /// `J̄ = M̄⁻¹Jᵀ(JM̄⁻¹Jᵀ)⁻¹` ([`OperationalSpace::task_force`]; `J⁻ᵀτ̄` for a square `J`).
    fn delivered_task_force_in(
        &self,
        scratch: &mut Self::Scratch,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
        tau_joint: &SVector<f64, N>,
    ) -> Result<SVector<f64, M>, KinematicsError> {
        let (m, _) = self.joint_dynamics_in(scratch, q, qd);
        Ok(OperationalSpace::new(&m, j)?.task_force(tau_joint))
    }
}

/// What a square Jacobian (`M = N`, the paper's setting) adds to a [`Manipulator`]: `J⁻¹` and
/// the Cartesian form of eq. (1). Implemented for every `Manipulator<N, N>`.
pub trait CartesianModel<const N: usize>: Manipulator<N, N> {
    /// `J⁻¹`, or [`KinematicsError::Singular`] when `|det J|` is below
    /// [`Manipulator::singularity_tol`].
    fn jacobian_inverse(&self, q: &SVector<f64, N>) -> Result<SMatrix<f64, N, N>, KinematicsError> {
        invert_checked(&self.jacobian(q), self.singularity_tol())
    }

    /// Joint velocity `q̇ = J⁻¹ ẋ`.
    fn joint_velocity(
        &self,
        q: &SVector<f64, N>,
        xd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        Ok(self.jacobian_inverse(q)? * xd)
    }

    /// The Cartesian model of eq. (1): `M = J⁻ᵀM̄J⁻¹`, `C = J⁻ᵀ(C̄ − M̄J⁻¹J̇)J⁻¹`, `G = J⁻ᵀḠ`.
    fn cartesian_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<CartesianDynamics<N>, KinematicsError> {
        let j = self.jacobian(q);
        let j_inv = invert_checked(&j, self.singularity_tol())?;
        let j_inv_t = j_inv.transpose();
        let mb = self.joint_inertia(q);
        let cb = self.joint_coriolis(q, qd);
        let jd = self.jacobian_dot(q, qd);
        Ok(CartesianDynamics {
            inertia: j_inv_t * mb * j_inv,
            coriolis: j_inv_t * (cb - mb * j_inv * jd) * j_inv,
            gravity: j_inv_t * self.joint_gravity(q),
            jacobian: j,
            jacobian_inv: j_inv,
        })
    }
}

impl<const N: usize, T: Manipulator<N, N> + ?Sized> CartesianModel<N> for T {}

/// Determinant and inverse of a small square matrix by Gauss-Jordan elimination with partial
/// pivoting, on the stack (nalgebra's `determinant` needs type-level bounds that a const generic
/// `N` does not carry).
pub fn determinant_and_inverse<const N: usize>(
    a: &SMatrix<f64, N, N>,
) -> (f64, Option<SMatrix<f64, N, N>>) {
    let mut m = *a;
    let mut inv = SMatrix::<f64, N, N>::identity();
    let mut det = 1.0;
    for col in 0..N {
        let mut piv = col;
        for r in col + 1..N {
            if m[(r, col)].abs() > m[(piv, col)].abs() {
                piv = r;
            }
        }
        let p = m[(piv, col)];
        if p == 0.0 || !p.is_finite() {
            return (if p.is_finite() { 0.0 } else { f64::NAN }, None);
        }
        if piv != col {
            m.swap_rows(piv, col);
            inv.swap_rows(piv, col);
            det = -det;
        }
        det *= p;
        let ip = 1.0 / p;
        for c in 0..N {
            m[(col, c)] *= ip;
            inv[(col, c)] *= ip;
        }
        for r in 0..N {
            if r != col {
                let f = m[(r, col)];
                if f != 0.0 {
                    for c in 0..N {
                        m[(r, c)] -= f * m[(col, c)];
                        inv[(r, c)] -= f * inv[(col, c)];
                    }
                }
            }
        }
    }
    (det, Some(inv))
}

/// Invert a square matrix, failing with [`KinematicsError::Singular`] when `|det| < tol`.
fn invert_checked<const N: usize>(
    a: &SMatrix<f64, N, N>,
    tol: f64,
) -> Result<SMatrix<f64, N, N>, KinematicsError> {
    let (det, inv) = determinant_and_inverse(a);
    match inv {
        Some(inv) if det.abs() >= tol => Ok(inv),
        _ => Err(KinematicsError::Singular {
            det_abs: det.abs(),
            tol,
        }),
    }
}

pub(crate) fn solve_spd<const N: usize>(
    m: SMatrix<f64, N, N>,
    rhs: SVector<f64, N>,
) -> Result<SVector<f64, N>, KinematicsError> {
    match m.cholesky() {
        Some(ch) => Ok(ch.solve(&rhs)),
        None => Err(KinematicsError::Singular {
            det_abs: determinant_and_inverse(&m).0.abs(),
            tol: 0.0,
        }),
    }
}
