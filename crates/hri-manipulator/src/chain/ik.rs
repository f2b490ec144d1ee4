//! Joint limits and the damped-least-squares inverse kinematics of the tool point and of the
//! tool frame's whole pose.

use super::{ChainData, SerialChain};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// A joint outside its position limits (a real-time fault: `Copy`; the joint by its index in
/// [`SerialChain::joints`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("joint {joint} at {value} outside its limits [{lower}, {upper}]")]
pub struct LimitCrossed {
    /// Index of the joint in [`SerialChain::joints`].
    pub joint: usize,
    /// Its position (rad or m).
    pub value: f64,
    /// Lower limit.
    pub lower: f64,
    /// Upper limit.
    pub upper: f64,
}

fn default_ik_damping() -> f64 {
    0.05
}
fn default_ik_tolerance() -> f64 {
    1e-10
}
fn default_ik_iterations() -> usize {
    500
}
fn default_ik_step() -> f64 {
    0.2
}

/// The most iterations [`IkOptions::max_iterations`] may ask for: 10⁵, a fraction of a second
/// on a 7-joint arm (the default, 500, converges or gives up well before).
pub const MAX_IK_ITERATIONS: usize = 100_000;

/// Options of the damped-least-squares inverse kinematics ([`SerialChain::inverse_kinematics`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IkOptions {
    /// The damping `λ` of `Δq = Jᵀ(J Jᵀ + λ² I)⁻¹ e` (m), `> 0`: larger is steadier near
    /// singularities, slower near the solution. 0.05 m by default.
    #[serde(default = "default_ik_damping")]
    pub damping_m: f64,
    /// Position error at which the solution is accepted (m), `> 0`; 1e-10 m by default.
    #[serde(default = "default_ik_tolerance")]
    pub tolerance_m: f64,
    /// Iterations before the target is declared unreachable, in `1..=`[`MAX_IK_ITERATIONS`];
    /// 500 by default.
    #[serde(default = "default_ik_iterations")]
    pub max_iterations: usize,
    /// Largest joint step per iteration (rad or m, the largest component), `> 0`; 0.2 by
    /// default.
    #[serde(default = "default_ik_step")]
    pub max_step: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            damping_m: default_ik_damping(),
            tolerance_m: default_ik_tolerance(),
            max_iterations: default_ik_iterations(),
            max_step: default_ik_step(),
        }
    }
}

/// Why [`SerialChain::inverse_kinematics`] found no posture.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IkError {
    /// An option out of range.
    #[error(transparent)]
    Options(#[from] hri_config::ValueError),
    /// A non-finite target or start posture.
    #[error("{what} has a non-finite component {index} = {value}")]
    NonFinite {
        /// `"target"` or `"start posture"`.
        what: &'static str,
        /// The component.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// No posture reaches the target from the start (it is out of reach, or the iteration
    /// stalled at a singularity).
    #[error(
        "target {target:?} m not reached from the start posture: {residual_m:e} m left after {iterations} iterations"
    )]
    Unreachable {
        /// The target (m).
        target: [f64; 3],
        /// The distance left (m).
        residual_m: f64,
        /// Iterations done.
        iterations: usize,
    },
    /// No posture reaches the target pose from the start ([`SerialChain::pose_inverse_kinematics`]).
    #[error(
        "target pose at {target:?} m not reached from the start posture: {residual_m:e} m and {residual_rad:e} rad left after {iterations} iterations"
    )]
    PoseUnreachable {
        /// The target's position (m).
        target: [f64; 3],
        /// The distance left (m).
        residual_m: f64,
        /// The angle left (rad).
        residual_rad: f64,
        /// Iterations done.
        iterations: usize,
    },
    /// The posture found puts a joint outside its limits.
    #[error(
        "the posture reaching {target:?} m puts joint `{joint}` at {value}, outside [{lower}, {upper}]"
    )]
    OutsideLimits {
        /// The target (m).
        target: [f64; 3],
        /// The joint's name.
        joint: String,
        /// Its position (rad or m).
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
}

impl<const N: usize> SerialChain<N> {
    /// `Ok` when every joint is within its position limits, else the first that is not.
    pub fn check_limits(&self, q: &SVector<f64, N>) -> Result<(), LimitCrossed> {
        for (i, j) in self.joints.iter().enumerate() {
            let value = q[i];
            if !(value >= j.limits.lower && value <= j.limits.upper) {
                return Err(LimitCrossed {
                    joint: i,
                    value,
                    lower: j.limits.lower,
                    upper: j.limits.upper,
                });
            }
        }
        Ok(())
    }

    /// A posture that puts the tool point at `target` (world frame, m), by damped least squares
    /// from `start`: `Δq = Jᵀ(J Jᵀ + λ² I)⁻¹ (x* − x(q))`, each step scaled to at most
    /// [`IkOptions::max_step`]. On a redundant arm the result is the one the iteration reaches
    /// from `start` (start from the posture you want to stay near). The posture found must lie
    /// within the joint limits; otherwise [`IkError::OutsideLimits`] names the joint.
    pub fn inverse_kinematics(
        &self,
        data: &mut ChainData<N>,
        target: &Vector3<f64>,
        start: &SVector<f64, N>,
        options: &IkOptions,
    ) -> Result<SVector<f64, N>, IkError> {
        check_ik_inputs(options, target, start)?;
        let (q, residual, iterations) = damped_least_squares(start, options, |q| {
            let (x, j) = self.tool_kinematics(data, q);
            let e = target - x;
            let residual = e.norm();
            (e, j, residual <= options.tolerance_m, residual)
        });
        if !(residual <= options.tolerance_m) {
            return Err(IkError::Unreachable {
                target: [target.x, target.y, target.z],
                residual_m: residual,
                iterations,
            });
        }
        self.within_limits(q, target)
    }

    /// A posture that puts the tool frame at the pose `(target, rotation)` (world frame; m, and
    /// the tool's axes as [`Self::tool_placement`] gives them), by damped least squares on the
    /// whole pose from `start` (**beyond the paper**): `Δq = J₆ᵀ(J₆ J₆ᵀ + λ² I)⁻¹ [x* − x;
    /// log(R* Rᵀ)]` with the 6 × N Jacobian of [`Self::tool_jacobian6`], its angular rows on the
    /// world-axes rotation error, each step scaled to at most [`IkOptions::max_step`]. Accepted
    /// when the position error is within [`IkOptions::tolerance_m`] (m) and the angle within the
    /// same number in rad; `λ` damps both kinds alike (m and rad). `rotation` must be a
    /// rotation (the caller's: it is not checked here). Within the joint limits, as
    /// [`Self::inverse_kinematics`].
    pub fn pose_inverse_kinematics(
        &self,
        data: &mut ChainData<N>,
        target: &Vector3<f64>,
        rotation: &Matrix3<f64>,
        start: &SVector<f64, N>,
        options: &IkOptions,
    ) -> Result<SVector<f64, N>, IkError> {
        check_ik_inputs(options, target, start)?;
        if let Some((index, &value)) = rotation.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(IkError::NonFinite {
                what: "target rotation",
                index,
                value,
            });
        }
        let mut left = (f64::INFINITY, f64::INFINITY);
        let (q, _, iterations) = damped_least_squares(start, options, |q| {
            let pose = self.tool_placement(data, q);
            let j = self.tool_jacobian6(data, q);
            let (ep, eo) = (
                target - pose.translation,
                hri_so3::log(&(rotation * pose.rotation.transpose())),
            );
            left = (ep.norm(), eo.norm());
            let e = SVector::<f64, 6>::from_fn(|i, _| if i < 3 { ep[i] } else { eo[i - 3] });
            let done = left.0 <= options.tolerance_m && left.1 <= options.tolerance_m;
            (e, j, done, left.0.max(left.1))
        });
        if !(left.0 <= options.tolerance_m && left.1 <= options.tolerance_m) {
            return Err(IkError::PoseUnreachable {
                target: [target.x, target.y, target.z],
                residual_m: left.0,
                residual_rad: left.1,
                iterations,
            });
        }
        self.within_limits(q, target)
    }

    /// `q` when it is within the joint limits, else the joint that is not (reaching `target`).
    fn within_limits(
        &self,
        q: SVector<f64, N>,
        target: &Vector3<f64>,
    ) -> Result<SVector<f64, N>, IkError> {
        if let Err(c) = self.check_limits(&q) {
            return Err(IkError::OutsideLimits {
                target: [target.x, target.y, target.z],
                joint: self.joints[c.joint].name.clone(),
                value: c.value,
                lower: c.lower,
                upper: c.upper,
            });
        }
        Ok(q)
    }
}

/// The options in range and the target and start finite.
fn check_ik_inputs<const N: usize>(
    options: &IkOptions,
    target: &Vector3<f64>,
    start: &SVector<f64, N>,
) -> Result<(), IkError> {
    hri_config::positive("damping_m", options.damping_m)?;
    hri_config::positive("tolerance_m", options.tolerance_m)?;
    hri_config::positive("max_step", options.max_step)?;
    hri_config::count_within(
        "max_iterations",
        options.max_iterations as u64,
        1,
        MAX_IK_ITERATIONS as u64,
    )?;
    for (what, values) in [
        ("target", target.as_slice()),
        ("start posture", start.as_slice()),
    ] {
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(IkError::NonFinite { what, index, value });
        }
    }
    Ok(())
}

/// The damped-least-squares iteration from `start`: `error(q)` gives the task error `e`, its
/// Jacobian, whether `q` is accepted, and the residual to report; returns the last posture,
/// its residual and the iterations done.
fn damped_least_squares<const R: usize, const N: usize>(
    start: &SVector<f64, N>,
    options: &IkOptions,
    mut error: impl FnMut(&SVector<f64, N>) -> (SVector<f64, R>, SMatrix<f64, R, N>, bool, f64),
) -> (SVector<f64, N>, f64, usize) {
    let lambda2 = options.damping_m * options.damping_m;
    let mut q = *start;
    let mut residual = f64::INFINITY;
    let mut iterations = 0;
    while iterations < options.max_iterations {
        let (e, j, done, left) = error(&q);
        residual = left;
        if done {
            break;
        }
        let a = j * j.transpose() + SMatrix::<f64, R, R>::identity() * lambda2;
        let Some(ch) = a.cholesky() else { break };
        let mut dq = j.transpose() * ch.solve(&e);
        let largest = dq.abs().max();
        if largest > options.max_step {
            dq *= options.max_step / largest;
        }
        q += dq;
        iterations += 1;
    }
    (q, residual, iterations)
}
