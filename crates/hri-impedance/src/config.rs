//! Configuration of the reference model and outer loop, validated once.

use hri_config::{ValueError, axes, finite, non_negative, positive};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// Configuration errors; each names the field and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A value out of its range: the field and the value ([`hri_config::ValueError`]).
    #[error(transparent)]
    Value(#[from] ValueError),
    /// The learning rate must lie in `(0, 1)` as in (32), unless explicitly allowed.
    #[error(
        "`{field}` = {value}: the learning rate must lie in (0, 1) (eq. 32); set `allow_fast_learning = true` to study faster rates"
    )]
    LearningRate {
        /// The field.
        field: String,
        /// Its value.
        value: f64,
    },
    /// The projection interval must satisfy `0 < b_min < b_max`.
    #[error("`guard.project`: need 0 < b_min < b_max, got b_min = {b_min}, b_max = {b_max}")]
    BadProjection {
        /// Lower bound.
        b_min: f64,
        /// Upper bound.
        b_max: f64,
    },
    /// The cost weights `r1`, `r2` must not both be zero.
    #[error("`r1` and `r2` are both zero: the cost (31) is empty")]
    EmptyCost,
    /// A six-axis task (the whole pose) without its orientation's reference model.
    #[error(
        "`orientation`: a six-axis task is the whole pose (position, then orientation) and needs \
         the orientation's reference model ([outer.orientation], m_r_kg_m2)"
    )]
    OrientationMissing,
    /// An orientation's reference model for a task that has no orientation.
    #[error(
        "`orientation`: only a six-axis task (the whole pose) has an orientation; this task has \
         {axes} axes"
    )]
    NoOrientation {
        /// The task's axes.
        axes: usize,
    },
    /// A start displaced in orientation under `reference = "plan"`, where the reference is the
    /// plan itself.
    #[error(
        "`x_b0` / `x_b_dot0`[{index}] = {value}: the orientation's reference is the plan \
         (`reference = \"plan\"`), so its start offset is 0"
    )]
    PlanOffset {
        /// The index in `x_b0` or `x_b_dot0` (3-5).
        index: usize,
        /// The value given.
        value: f64,
    },
    /// An orientation cost weight that the mode needs and is missing, or that it does not use.
    #[error("`orientation.{field}`: {reason}")]
    OrientationCost {
        /// `"r1"` or `"r2"`.
        field: &'static str,
        /// Why, in words.
        reason: &'static str,
    },
    /// `ImpedanceMode::FixedAtStart` freezes the impedance the network gives at the start, so
    /// it is built with the start: [`crate::ImpedanceLoop::fixed_at_start`].
    #[error(
        "`mode.kind = \"fixed_at_start\"` needs the start's state and signals: build it with ImpedanceLoop::fixed_at_start"
    )]
    NeedsStart,
    /// A layer beyond the paper set where it cannot act (the reason says which and why).
    #[error("`{field}`: {reason}")]
    Layer {
        /// The layer's table.
        field: &'static str,
        /// Why it is refused.
        reason: &'static str,
    },
    /// The energy tank's levels must satisfy `0 ≤ floor_j ≤ initial_j ≤ max_j`,
    /// `floor_j < max_j`, `band_j > 0`.
    #[error(
        "`passivity`: need 0 ≤ floor_j ≤ initial_j ≤ max_j, floor_j < max_j and band_j > 0, got floor_j = {floor_j}, initial_j = {initial_j}, max_j = {max_j}, band_j = {band_j}"
    )]
    BadTank {
        /// The floor.
        floor_j: f64,
        /// The start.
        initial_j: f64,
        /// The top.
        max_j: f64,
        /// The band.
        band_j: f64,
    },
    /// The RBF network could not be built from `mode.network` (the cause is the source).
    #[error("`mode.network`")]
    Network(#[source] hri_rbf::RbfError),
}

/// One component of the per-axis network input `Z2` (evaluated on axis `i`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OuterInput {
    /// `e1_i = (x_m − x)_i`.
    E1,
    /// `e2_i = x_b,i`.
    E2,
    /// `ẋ_b,i`.
    XbDot,
    /// `ė1_i`.
    E1Dot,
    /// `f_H,i`.
    #[serde(rename = "f_h")]
    FH,
}

impl OuterInput {
    /// The paper's `Z2 = [e1, e2, ẋ_b, ė1, f_H]` (Section 4).
    pub const PAPER: [OuterInput; 5] = [
        OuterInput::E1,
        OuterInput::E2,
        OuterInput::XbDot,
        OuterInput::E1Dot,
        OuterInput::FH,
    ];

    /// Position in the per-axis table `[e1, e2 = x_b, ẋ_b, ė1, f_H]` the outer loop gathers
    /// `Z2` from.
    #[inline]
    pub(crate) fn slot(self) -> u8 {
        match self {
            OuterInput::E1 => 0,
            OuterInput::E2 => 1,
            OuterInput::XbDot => 2,
            OuterInput::E1Dot => 3,
            OuterInput::FH => 4,
        }
    }
}

fn paper_inputs() -> Vec<OuterInput> {
    OuterInput::PAPER.to_vec()
}

/// The per-axis RBF network `h2(Z2)` of the outer loop: the one network configuration of the
/// workspace ([`hri_rbf::NetworkConfig`]) fed with the outer loop's signals (the paper's 20
/// nodes on `[−1.5, 1.5]`, `ρ2 = 10`, `Ŵ2(0) = 2`, the five inputs of `Z2`). `Ŵ2(0)` must be
/// `> 0` unless the projection guard is on (`B̂_r(0) = Ŵ2(0) Σ h2` must be positive for the
/// Hurwitz condition (28)).
pub type OuterNetworkConfig = hri_rbf::NetworkConfig<OuterInput>;

impl hri_rbf::NetworkInput for OuterInput {
    fn paper() -> Vec<Self> {
        paper_inputs()
    }

    #[inline]
    fn slot(self) -> u8 {
        OuterInput::slot(self)
    }
}

/// How the impedance parameters are obtained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ImpedanceMode {
    /// The outer loop of Algorithm 1: `B̂_r` from the network, adapted by (33).
    Adaptive {
        /// Weight of `f_H²` in the cost (31) (the paper's 1).
        r1: f64,
        /// Weight of `e2²` in the cost (31) (the paper's 5).
        r2: f64,
        /// Learning rate `η_i` per axis (the paper's 0.45), in `(0, 1)`.
        eta: Vec<f64>,
        /// The network.
        network: OuterNetworkConfig,
    },
    /// The paper's comparison baseline: the same network evaluated once at `t = 0`, then
    /// `B_r`, `K_r` frozen (outer loop off). Built with `ImpedanceLoop::fixed_at_start`.
    FixedAtStart {
        /// As for `adaptive` (kept so the two cases differ only by the mode).
        r1: f64,
        /// As for `adaptive`.
        r2: f64,
        /// As for `adaptive`.
        eta: Vec<f64>,
        /// The network evaluated at `t = 0`.
        network: OuterNetworkConfig,
    },
    /// User-given constant impedance (Hurwitz for any `b_r, k_r > 0`).
    Fixed {
        /// `B_r` per axis (N·s/m per kg of `M_r`).
        b_r: Vec<f64>,
        /// `K_r` per axis (N/m per kg of `M_r`).
        k_r: Vec<f64>,
    },
}

/// What to do when the adapted `B̂_r` leaves the Hurwitz region.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum HurwitzGuard {
    /// Paper-faithful: `B̂_r ≤ 0` is a typed fault ([`crate::OuterFault::HurwitzLost`]).
    #[default]
    Error,
    /// A departure from the paper: clamp `B_r` into `[b_min, b_max]` and project the weight rate
    /// so the estimate does not move further out.
    Project {
        /// Lower bound, `> 0`.
        b_min: f64,
        /// Upper bound, `> b_min`.
        b_max: f64,
    },
}

fn one() -> f64 {
    1.0
}

/// Configuration of the reference model (2) and the impedance source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpedanceConfig {
    /// `M_r` (kg), every axis (the paper's 1, from `λ1 = 1` in (29)).
    #[serde(default = "one")]
    pub m_r_kg: f64,
    /// Where `B_r`, `K_r` come from.
    pub mode: ImpedanceMode,
    /// Guard on the Hurwitz condition.
    #[serde(default)]
    pub guard: HurwitzGuard,
    /// Allow learning rates `η ≥ 1` (outside the paper's `(0, 1)`), for studies.
    #[serde(default)]
    pub allow_fast_learning: bool,
    /// Beyond the paper: the impedance in use as a state that follows the estimate at a bounded
    /// rate (`[outer.limits]`); absent, `B_r = B̂_r` at every instant as in (30).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<ImpedanceLimits>,
    /// Beyond the paper: an energy tank that withholds the stiffness changes it cannot pay for
    /// (`[outer.passivity]`; needs `limits`); absent, no passivity layer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub passivity: Option<EnergyTank>,
    /// Beyond the paper: the orientation's reference model on a six-axis (pose) task, whose
    /// axes 3-5 are the rotation (docs/theory.md, "The whole pose"). Required on a pose task,
    /// refused on any other. The per-axis lists (`eta`, `b_r`, `k_r`, `initial_b_r`) then have
    /// six entries, the last three per unit of `M_r,o`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<OrientationReference>,
}

/// Where a pose task's reference orientation comes from (**beyond the paper**).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reference", rename_all = "snake_case", deny_unknown_fields)]
pub enum OrientationReference {
    /// The reference model (2) on the rotation (the scheme on all six axes):
    /// `M_r,o ξ̈_b + B_r,o ξ̇_b + K_r,o ξ_b = τ_H` on the rotation vector `ξ_b` of `R_m R_dᵀ`,
    /// with the orientation's inertia and, in the adaptive modes, the weights of its cost (31),
    /// `Ξ_i = ½ r1 τ_H,i² + ½ r2 ξ_b,i²` (torques in N·m, angles in rad: other units than the
    /// position's, so other weights).
    Model {
        /// `M_r,o` (kg·m²), every rotational axis, `> 0`.
        m_r_kg_m2: f64,
        /// `r1` of the orientation's cost (1/(N·m)²); the adaptive modes need it, the fixed
        /// one refuses it.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        r1: Option<f64>,
        /// `r2` of the orientation's cost (1/rad²); as `r1`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        r2: Option<f64>,
    },
    /// The plan itself, `R_m = R_d` (`ξ_b ≡ 0`): for an inner loop that holds the orientation
    /// with a fixed rotational impedance (`hri_blf::OrientationLaw::FixedImpedance`). The
    /// rotational entries of the per-axis lists are then not used: the impedance there is not
    /// adapted and its `B_r`, `K_r` act on nothing.
    Plan,
}

/// Beyond the paper: rate limits on the impedance in use (docs/theory.md, "Smooth, bounded and
/// passive impedance"). `B_r` becomes a state: below the rate limits it follows the estimate
/// (`B̂_r`, clamped into the projection's `[b_min, b_max]` when that guard is on: the bounds are
/// the projection's, there is one mechanism) as a first-order lag of time constant
/// `tracking_time_s`; its rate is clamped to `b_rate_per_s`, and to what keeps
/// `|dK_r/dt| = B_r |dB_r/dt| / (2 M_r)` within `k_rate_per_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpedanceLimits {
    /// `B_r(0)` per axis (N·s/m), `> 0`: where the impedance in use starts (the paper's
    /// network gives `B̂_r(0)`, which the fixed case freezes).
    pub initial_b_r: Vec<f64>,
    /// The largest `|dB_r/dt|` (N·s/m per s), `> 0`.
    pub b_rate_per_s: f64,
    /// The largest `|dK_r/dt|` (N/m per s), `> 0`; absent: only the `B_r` rate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_rate_per_s: Option<f64>,
    /// `τ` (s), `> 0`: how fast `B_r` follows the estimate below the rate limits.
    pub tracking_time_s: f64,
}

/// Beyond the paper: an energy tank on the reference model (2), in the spirit of Ferraguti et
/// al. (2013). The tank stores the power the model dissipates, `B_r ẋ_b²`, while below
/// `max_j`; a stiffness change that would inject power `½ K̇_r x_b² > 0` is paid from it, and
/// withheld (faded out over `band_j` above the floor) when the tank cannot pay. Equations in
/// docs/theory.md.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnergyTank {
    /// The tank's level at the start (J), in `[floor_j, max_j]`.
    pub initial_j: f64,
    /// The level below which nothing is drawn (J), `≥ 0`.
    pub floor_j: f64,
    /// The level above which dissipated energy is no longer stored (J), `> floor_j` (exact in
    /// the sampled step; integrated continuously, the level may pass it by one step's
    /// dissipation).
    pub max_j: f64,
    /// The band above the floor over which stiffening fades out (J), `> 0`.
    pub band_j: f64,
}

impl ImpedanceConfig {
    /// The paper's adaptive case (Section 4): `r1 = 1`, `r2 = 5`, `η = 0.45`, 20 nodes in
    /// `[−1.5, 1.5]`, `ρ2 = 10`, `Ŵ2(0) = 2`.
    pub fn paper_adaptive() -> Self {
        Self {
            m_r_kg: 1.0,
            mode: ImpedanceMode::Adaptive {
                r1: 1.0,
                r2: 5.0,
                eta: vec![0.45, 0.45],
                network: OuterNetworkConfig {
                    nodes: 20,
                    centre_range: [-1.5, 1.5],
                    width: 10.0,
                    initial_weight: 2.0,
                    inputs: paper_inputs(),
                },
            },
            guard: HurwitzGuard::Error,
            allow_fast_learning: false,
            limits: None,
            passivity: None,
            orientation: None,
        }
    }

    /// The paper's fixed case: the adaptive network frozen at `t = 0`.
    pub fn paper_fixed() -> Self {
        let mut c = Self::paper_adaptive();
        if let ImpedanceMode::Adaptive {
            r1,
            r2,
            eta,
            network,
        } = c.mode
        {
            c.mode = ImpedanceMode::FixedAtStart {
                r1,
                r2,
                eta,
                network,
            };
        }
        c
    }

    pub(crate) fn validate<const N: usize>(&self) -> Result<(), ConfigError> {
        positive("m_r_kg", self.m_r_kg)?;
        if let HurwitzGuard::Project { b_min, b_max } = self.guard {
            if !(b_min.is_finite() && b_max.is_finite() && b_min > 0.0 && b_min < b_max) {
                return Err(ConfigError::BadProjection { b_min, b_max });
            }
        }
        match &self.mode {
            ImpedanceMode::Fixed { b_r, k_r } => {
                positive_axis::<N>("mode.b_r", b_r)?;
                positive_axis::<N>("mode.k_r", k_r)?;
            }
            ImpedanceMode::Adaptive {
                r1,
                r2,
                eta,
                network,
            }
            | ImpedanceMode::FixedAtStart {
                r1,
                r2,
                eta,
                network,
            } => {
                non_negative("mode.r1", *r1)?;
                non_negative("mode.r2", *r2)?;
                if *r1 == 0.0 && *r2 == 0.0 {
                    return Err(ConfigError::EmptyCost);
                }
                positive_axis::<N>("mode.eta", eta)?;
                if !self.allow_fast_learning {
                    for (i, &e) in eta.iter().enumerate() {
                        if e >= 1.0 {
                            return Err(ConfigError::LearningRate {
                                field: format!("mode.eta[{i}]"),
                                value: e,
                            });
                        }
                    }
                }
                network.validate().map_err(|e| e.within("mode.network"))?;
                // B̂_r(0) = Ŵ2(0)·Σh2 with every activation > 0: without the projection guard a
                // non-positive start is the Hurwitz fault at t = 0, so it is named here.
                if self.guard == HurwitzGuard::Error {
                    positive("mode.network.initial_weight", network.initial_weight)?;
                }
            }
        }
        self.validate_orientation::<N>()?;
        self.validate_layers::<N>()
    }

    /// The orientation's model: present exactly on a pose task, with the cost weights its
    /// mode uses and no others.
    fn validate_orientation<const N: usize>(&self) -> Result<(), ConfigError> {
        let (m_r, r1, r2) = match (N == POSE_AXES, &self.orientation) {
            (true, None) => return Err(ConfigError::OrientationMissing),
            (false, Some(_)) => return Err(ConfigError::NoOrientation { axes: N }),
            (false, None) | (true, Some(OrientationReference::Plan)) => return Ok(()),
            (true, Some(OrientationReference::Model { m_r_kg_m2, r1, r2 })) => {
                (*m_r_kg_m2, *r1, *r2)
            }
        };
        positive("orientation.m_r_kg_m2", m_r)?;
        let fixed = matches!(self.mode, ImpedanceMode::Fixed { .. });
        for (field, v) in [("r1", r1), ("r2", r2)] {
            match (fixed, v) {
                (true, Some(_)) => {
                    return Err(ConfigError::OrientationCost {
                        field,
                        reason: "a fixed impedance has no cost to weigh; remove it",
                    });
                }
                (false, None) => {
                    return Err(ConfigError::OrientationCost {
                        field,
                        reason: "the adaptive modes weigh the human's torque (r1) and the \
                                 displacement (r2) of the orientation's cost (31); give both",
                    });
                }
                (false, Some(v)) => {
                    non_negative(&format!("orientation.{field}"), v)?;
                }
                (true, None) => {}
            }
        }
        if r1 == Some(0.0) && r2 == Some(0.0) {
            return Err(ConfigError::EmptyCost);
        }
        Ok(())
    }

    fn validate_layers<const N: usize>(&self) -> Result<(), ConfigError> {
        let adaptive = matches!(self.mode, ImpedanceMode::Adaptive { .. });
        if let Some(l) = &self.limits {
            if !adaptive {
                return Err(ConfigError::Layer {
                    field: "limits",
                    reason: "only the adaptive mode changes the impedance; a fixed one has nothing to limit",
                });
            }
            positive_axis::<N>("limits.initial_b_r", &l.initial_b_r)?;
            positive("limits.b_rate_per_s", l.b_rate_per_s)?;
            if let Some(k) = l.k_rate_per_s {
                positive("limits.k_rate_per_s", k)?;
            }
            positive("limits.tracking_time_s", l.tracking_time_s)?;
        }
        if let Some(t) = &self.passivity {
            if self.limits.is_none() {
                return Err(ConfigError::Layer {
                    field: "passivity",
                    reason: "the tank withholds changes of the impedance in use, a state only with `limits`: add [outer.limits]",
                });
            }
            let ok = [t.initial_j, t.floor_j, t.max_j, t.band_j]
                .iter()
                .all(|v| v.is_finite())
                && t.floor_j >= 0.0
                && t.floor_j <= t.initial_j
                && t.initial_j <= t.max_j
                && t.floor_j < t.max_j
                && t.band_j > 0.0;
            if !ok {
                return Err(ConfigError::BadTank {
                    floor_j: t.floor_j,
                    initial_j: t.initial_j,
                    max_j: t.max_j,
                    band_j: t.band_j,
                });
            }
        }
        Ok(())
    }
}

/// The axes of a pose task: the position's three, then the orientation's three.
pub const POSE_AXES: usize = 6;

fn positive_axis<const N: usize>(field: &str, v: &[f64]) -> Result<(), ValueError> {
    axes::<N>(field, v, positive).map(|_| ())
}

/// A per-axis list of finite values as a vector of length `N`.
pub(crate) fn finite_axis<const N: usize>(
    field: &str,
    v: &[f64],
) -> Result<SVector<f64, N>, ValueError> {
    Ok(SVector::from(axes::<N>(field, v, finite)?))
}
