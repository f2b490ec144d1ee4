//! The drives' limits on an `N`-joint arm: a torque bound and a torque-rate bound per joint,
//! applied to the joint torques a task force becomes ([`crate::OperationalSpace::joint_torque`]).
//! **Beyond the paper**, which commands the Cartesian force of a planar arm without limits.
//!
//! ```text
//! τ̄_i ← clamp(τ̄_i, τ̄_prev,i − ρ_i T, τ̄_prev,i + ρ_i T)      (rate, over the period T)
//! τ̄_i ← clamp(τ̄_i, −τ̄_max,i, τ̄_max,i)                         (magnitude, last: it always holds)
//! ```
//!
//! The task force the limited torques still deliver is `J̄ᵀ τ̄` ([`crate::OperationalSpace::
//! task_force`]): equal to the commanded one when nothing is limited, since `J̄ᵀ Jᵀ = I` and
//! `J̄ᵀ (I − Jᵀ J̄ᵀ) = 0`. Comparing the two per task axis tells a controller which of its axes
//! are held, for its weights' wind-up guard.

use hri_config::{ValueError, joints, positive};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// What a user writes for the drives' limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveLimitsConfig {
    /// `τ̄_max` per joint (N·m, or N for a prismatic joint), `> 0`.
    pub torque_nm: Vec<f64>,
    /// `ρ` per joint (N·m/s), `> 0`; absent: no rate limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_rate_nm_per_s: Option<Vec<f64>>,
}

/// Validated drive limits of an `N`-joint arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveLimits<const N: usize> {
    torque: SVector<f64, N>,
    rate: Option<SVector<f64, N>>,
}

/// The torques the drives apply, and which limit held each joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitedTorque<const N: usize> {
    /// The applied joint torques.
    pub torque: SVector<f64, N>,
    /// Joints held at their torque bound.
    pub at_torque_limit: [bool; N],
    /// Joints held by their rate bound (and not at the torque bound).
    pub at_rate_limit: [bool; N],
}

impl<const N: usize> LimitedTorque<N> {
    /// Whether any joint was held.
    pub fn limited(&self) -> bool {
        self.at_torque_limit
            .iter()
            .chain(&self.at_rate_limit)
            .any(|&b| b)
    }
}

/// What the drives deliver of a command ([`DriveLimits::deliver`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Delivered<const N: usize> {
    /// The command's part of what the drives deliver, `total − Ḡ(q)`: what a robot whose own
    /// controller adds `Ḡ(q)` is sent (N·m or N).
    pub applied: SVector<f64, N>,
    /// The total torque each drive delivers, the compensation included (N·m or N): the
    /// `previous_total` of the next sample.
    pub total: SVector<f64, N>,
    /// The limits' report on `total` (which joints each limit held).
    pub limited: LimitedTorque<N>,
}

impl<const N: usize> DriveLimits<N> {
    /// The one answer to what the drive limits bound: the **total** torque each drive delivers,
    /// the command's joint torques `command` plus the gravity torques `gravity` that the robot
    /// adds through the same drives when it compensates gravity (zero when it does not).
    /// `previous_total` is the last sample's [`Delivered::total`], one period `period_s` before
    /// (`None` for the first sample: no rate limit then). Allocation-free.
    pub fn deliver(
        &self,
        command: &SVector<f64, N>,
        gravity: &SVector<f64, N>,
        previous_total: Option<&SVector<f64, N>>,
        period_s: f64,
    ) -> Delivered<N> {
        let demanded = command + gravity;
        let previous = previous_total.copied().unwrap_or(demanded);
        let limited = self.apply(&demanded, &previous, period_s);
        Delivered {
            applied: limited.torque - gravity,
            total: limited.torque,
            limited,
        }
    }

    /// Check a configuration: one positive, finite bound per joint (the field and value named).
    pub fn new(config: &DriveLimitsConfig) -> Result<Self, ValueError> {
        let torque = SVector::from(joints::<N>("torque_nm", &config.torque_nm, positive)?);
        let rate = config
            .torque_rate_nm_per_s
            .as_deref()
            .map(|r| joints::<N>("torque_rate_nm_per_s", r, positive).map(SVector::from))
            .transpose()?;
        Ok(Self { torque, rate })
    }

    /// The torque bounds `τ̄_max`.
    pub fn torque_bounds(&self) -> &SVector<f64, N> {
        &self.torque
    }

    /// Apply the limits to the `demanded` torques, given the torques applied one period
    /// `period_s` before (`previous`; for the first sample, pass the demanded torques or the
    /// robot's current ones). Allocation-free.
    pub fn apply(
        &self,
        demanded: &SVector<f64, N>,
        previous: &SVector<f64, N>,
        period_s: f64,
    ) -> LimitedTorque<N> {
        let mut out = LimitedTorque {
            torque: *demanded,
            at_torque_limit: [false; N],
            at_rate_limit: [false; N],
        };
        for i in 0..N {
            let mut t = demanded[i];
            if let Some(r) = &self.rate {
                let step = r[i] * period_s;
                let held = t.clamp(previous[i] - step, previous[i] + step);
                out.at_rate_limit[i] = held != t;
                t = held;
            }
            let held = t.clamp(-self.torque[i], self.torque[i]);
            if held != t {
                out.at_torque_limit[i] = true;
                out.at_rate_limit[i] = false;
            }
            out.torque[i] = held;
        }
        out
    }
}
