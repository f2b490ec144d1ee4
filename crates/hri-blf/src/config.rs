//! Configuration of the inner loop (what a user writes), validated once.

use crate::{ErrorSignals, InnerSignals};
use hri_config::{Problem, ValueError, axes, positive};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// Configuration errors; each names the field and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A value out of its range: the field and the value ([`hri_config::ValueError`]).
    #[error(transparent)]
    Value(#[from] ValueError),
    /// `2Ks − I` must be positive definite (Theorem 1): every `ks[j] > 0.5`.
    #[error("`ks[{axis}]` = {value}: 2Ks − I must be positive definite, so ks must exceed 0.5")]
    KsTooSmall {
        /// Axis.
        axis: usize,
        /// Value.
        value: f64,
    },
    /// A six-axis task (the whole pose) without the orientation's bound.
    #[error(
        "`kappa_o_rad`: a six-axis task is the whole pose (position, then orientation) and needs \
         the orientation's barrier bound, 0 < κ_o < π rad"
    )]
    OrientationBoundMissing,
    /// An orientation bound for a task that has no orientation.
    #[error(
        "`kappa_o_rad` = {value}: only a six-axis task (the whole pose) has an orientation; this \
         task has {axes} axes"
    )]
    NoOrientation {
        /// The bound given (rad).
        value: f64,
        /// The task's axes.
        axes: usize,
    },
    /// An orientation law for a task that has no orientation.
    #[error(
        "`orientation_law`: only a six-axis task (the whole pose) has an orientation; this task \
         has {axes} axes"
    )]
    NoOrientationLaw {
        /// The task's axes.
        axes: usize,
    },
    /// A barrier bound for an orientation held by a fixed impedance, which has no barrier.
    #[error(
        "`kappa_o_rad` = {value}: the orientation is held by a fixed impedance \
         (`orientation_law.law = \"fixed_impedance\"`), which has no barrier; remove it, or use \
         the scheme"
    )]
    FixedImpedanceBound {
        /// The bound given (rad).
        value: f64,
    },
    /// The RBF network could not be built from `network` (the cause is the source).
    #[error("`network`")]
    Network(#[source] hri_rbf::RbfError),
}

/// Which control law of Section 3.2 to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ControlLaw {
    /// Eq. (24): the barrier-Lyapunov law of Theorem 2, `e1/(κ_e² − e1ᵀe1)` (the paper's study).
    #[default]
    Barrier,
    /// Eq. (14): the law of Theorem 1, with the plain `e1` term.
    Quadratic,
}

/// One component of the per-axis network input `Z1` (evaluated on axis `j`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InnerInput {
    /// `e1_j = (x_m − x)_j`.
    E1,
    /// `e2_j = (x_m − x_d)_j`.
    E2,
    /// `ė1_j` (on a pose task's orientation rows the angular velocity error `ω_m − ω`).
    E1Dot,
    /// `ẋ_r,j`.
    XrDot,
    /// `ẍ_r,j`.
    XrDdot,
    /// `e_s,j`.
    Es,
    /// Measured position `x_j` (not in the paper's choice; for studies).
    X,
    /// Measured velocity `ẋ_j` (not in the paper's choice; for studies).
    XDot,
}

impl InnerInput {
    /// The paper's `Z1 = [e1, e2, ė1, ẋ_r, ẍ_r, e_s]` (Section 4).
    pub const PAPER: [InnerInput; 6] = [
        InnerInput::E1,
        InnerInput::E2,
        InnerInput::E1Dot,
        InnerInput::XrDot,
        InnerInput::XrDdot,
        InnerInput::Es,
    ];

    /// Where this signal sits in the per-axis table built by `axis_table` (its declaration
    /// order), so that assembling `Z1` is an indexed gather instead of a `match` per component.
    #[inline]
    pub(crate) fn slot(self) -> u8 {
        match self {
            InnerInput::E1 => 0,
            InnerInput::E2 => 1,
            InnerInput::E1Dot => 2,
            InnerInput::XrDot => 3,
            InnerInput::XrDdot => 4,
            InnerInput::Es => 5,
            InnerInput::X => 6,
            InnerInput::XDot => 7,
        }
    }
}

/// Every signal an [`InnerInput`] can name, on axis `j`, in [`InnerInput::slot`] order.
#[inline]
pub(crate) fn axis_table<const N: usize>(
    j: usize,
    s: &InnerSignals<N>,
    e: &ErrorSignals<N>,
) -> [f64; 8] {
    [
        e.e1[j],
        e.e2[j],
        e.e1_dot[j],
        e.xr_dot[j],
        e.xr_ddot[j],
        e.es[j],
        s.x[j],
        s.x_dot[j],
    ]
}

/// The per-axis RBF network `h1(Z1)` of the inner loop: the one network configuration of the
/// workspace ([`hri_rbf::NetworkConfig`]) fed with the inner loop's signals (the paper's 20
/// nodes on `[−1.5, 1.5]`, `ρ1 = 1`, `Ŵ1(0) = 0`, the six inputs of `Z1`).
pub type NetworkConfig = hri_rbf::NetworkConfig<InnerInput>;

impl hri_rbf::NetworkInput for InnerInput {
    fn paper() -> Vec<Self> {
        InnerInput::PAPER.to_vec()
    }

    #[inline]
    fn slot(self) -> u8 {
        InnerInput::slot(self)
    }
}

/// Configuration of the inner loop, Section 3.2. Per-axis lists hold the diagonals of the gain
/// matrices. A six-axis task is the whole pose (**beyond the paper**): axes 0-2 the tool point's
/// position, 3-5 its orientation, whose entries are in rotational units (`ks` in N·m·s/rad,
/// `command_limit_n` in N·m) and whose barrier is `kappa_o_rad` (docs/theory.md, "The whole
/// pose").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InnerLoopConfig {
    /// Control law, (24) or (14).
    #[serde(default)]
    pub law: ControlLaw,
    /// `diag K1` (1/s), each `> 0` (the paper's 10, 10).
    pub k1: Vec<f64>,
    /// `diag Ks` (N·s/m), each `> 0.5` so that `2Ks − I > 0` (the paper's 200, 200).
    pub ks: Vec<f64>,
    /// Adaptation gain `Γ` per axis, `> 0` (the paper's 1, 1).
    pub gamma: Vec<f64>,
    /// Leakage `σ` per axis, `> 0` (the paper's 0.02, 0.02).
    pub sigma: Vec<f64>,
    /// Barrier bound `κ_e` (m) of (24), `> 0`. Not given in the paper; see
    /// `docs/reproduction.md` (canonical value 1.0). Ignored by (14) except for reporting.
    pub kappa_e_m: f64,
    /// The orientation's barrier bound `κ_o` (rad) on a six-axis (pose) task, `0 < κ_o < π`:
    /// law (24) bounds the position's `‖e1_p‖ < κ_e` and the orientation's angle
    /// `‖e1_o‖ < κ_o` apart, so that metres and radians never share a norm. Required on a pose
    /// task, refused on any other. **Beyond the paper.**
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kappa_o_rad: Option<f64>,
    /// How a pose task's orientation rows are commanded: the scheme (the default) or a fixed
    /// rotational impedance. Refused on a position task. **Beyond the paper.**
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation_law: Option<OrientationLaw>,
    /// The network.
    pub network: NetworkConfig,
    /// A limit on each axis of the command, `|τ_i| ≤ limit_i` (N), each `> 0`; none by default
    /// (the paper has none). **Beyond the paper.** While an axis is saturated, its weights stop
    /// adapting in the direction that would push the command further out (anti-windup,
    /// [`crate::InnerEval::rates`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command_limit_n: Option<Vec<f64>>,
}

impl InnerLoopConfig {
    /// The values of Section 4 for a 2-axis task space, with the project's canonical
    /// `κ_e = 1 m` (the paper does not state it).
    pub fn paper() -> Self {
        Self {
            law: ControlLaw::Barrier,
            k1: vec![10.0, 10.0],
            ks: vec![200.0, 200.0],
            gamma: vec![1.0, 1.0],
            sigma: vec![0.02, 0.02],
            kappa_e_m: 1.0,
            kappa_o_rad: None,
            orientation_law: None,
            network: NetworkConfig {
                nodes: 20,
                centre_range: [-1.5, 1.5],
                width: 1.0,
                initial_weight: 0.0,
                inputs: InnerInput::PAPER.to_vec(),
            },
            command_limit_n: None,
        }
    }

    pub(crate) fn validate<const N: usize>(&self) -> Result<Validated<N>, ConfigError> {
        let k1 = axis_vector::<N>("k1", &self.k1)?;
        let ks = axis_vector::<N>("ks", &self.ks)?;
        for (axis, &value) in ks.iter().enumerate() {
            if value <= 0.5 {
                return Err(ConfigError::KsTooSmall { axis, value });
            }
        }
        let gamma = axis_vector::<N>("gamma", &self.gamma)?;
        let sigma = axis_vector::<N>("sigma", &self.sigma)?;
        positive("kappa_e_m", self.kappa_e_m)?;
        let kappa_o = self.orientation_bound::<N>()?;
        self.network.validate().map_err(|e| e.within("network"))?;
        let command_limit = match &self.command_limit_n {
            Some(l) => Some(axis_vector::<N>("command_limit_n", l)?),
            None => None,
        };
        Ok(Validated {
            pose: kappa_o,
            k1,
            ks,
            gamma,
            sigma,
            command_limit,
        })
    }
}

impl InnerLoopConfig {
    /// A pose task's orientation law (six axes), `None` on a position task; `κ_o` and the law
    /// refused where they do not belong, `κ_o` required by the scheme and refused by the fixed
    /// impedance.
    fn orientation_bound<const N: usize>(&self) -> Result<Option<PoseLaw>, ConfigError> {
        let law = self
            .orientation_law
            .as_ref()
            .unwrap_or(&OrientationLaw::Scheme);
        match (N == POSE_AXES, self.kappa_o_rad, law) {
            (false, Some(value), _) => Err(ConfigError::NoOrientation { value, axes: N }),
            (false, None, _) if self.orientation_law.is_some() => {
                Err(ConfigError::NoOrientationLaw { axes: N })
            }
            (false, None, _) => Ok(None),
            (true, None, OrientationLaw::Scheme) => Err(ConfigError::OrientationBoundMissing),
            (true, Some(k), OrientationLaw::Scheme) => {
                positive("kappa_o_rad", k)?;
                if k >= std::f64::consts::PI {
                    return Err(ValueError::new(
                        "kappa_o_rad",
                        Problem::Implausible {
                            value: k,
                            limit: std::f64::consts::PI,
                            reason: "an orientation error is at most π rad: a bound there \
                                     constrains nothing"
                                .into(),
                        },
                    )
                    .into());
                }
                Ok(Some(PoseLaw::Scheme { kappa_o: k }))
            }
            (true, Some(value), OrientationLaw::FixedImpedance { .. }) => {
                Err(ConfigError::FixedImpedanceBound { value })
            }
            (
                true,
                None,
                OrientationLaw::FixedImpedance {
                    stiffness_n_m_per_rad,
                    damping_n_m_s_per_rad,
                },
            ) => {
                let field = |f: &str| format!("orientation_law.{f}");
                Ok(Some(PoseLaw::Fixed {
                    k: axes::<3>(
                        &field("stiffness_n_m_per_rad"),
                        stiffness_n_m_per_rad,
                        positive,
                    )?,
                    d: axes::<3>(
                        &field("damping_n_m_s_per_rad"),
                        damping_n_m_s_per_rad,
                        positive,
                    )?,
                }))
            }
        }
    }
}

/// How a pose task's orientation rows (3-5) are commanded (**beyond the paper**;
/// docs/theory.md, "The whole pose").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum OrientationLaw {
    /// The scheme on the orientation too (mode (b)): the law (14)/(24) with the network, the
    /// barrier `κ_o` ([`InnerLoopConfig::kappa_o_rad`], required) and the measured torque
    /// cancelled, as on the position's rows.
    Scheme,
    /// A fixed rotational impedance, the classical controller (mode (a)):
    /// `T = K_o e1_o + D_o (ω_m − ω)` per axis, with `e1_o = log(R_m Rᵀ)`; no network (the
    /// rotational weights do not adapt and their term is not applied), no barrier (`kappa_o_rad`
    /// refused), the human's torque not cancelled: the person feels `K_o`, `D_o`. With the
    /// outer loop's `reference = "plan"`, `R_m` is the plan's `R_d`.
    FixedImpedance {
        /// `K_o` per rotational axis (N·m/rad), 3 entries, each `> 0`.
        stiffness_n_m_per_rad: Vec<f64>,
        /// `D_o` per rotational axis (N·m·s/rad), 3 entries, each `> 0`.
        damping_n_m_s_per_rad: Vec<f64>,
    },
}

/// What the validation of a pose task's orientation gives the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PoseLaw {
    /// The scheme, with the barrier bound `κ_o` (rad).
    Scheme { kappa_o: f64 },
    /// The fixed rotational impedance `K_o`, `D_o`.
    Fixed { k: [f64; 3], d: [f64; 3] },
}

/// The axes of a pose task: the position's three, then the orientation's three.
pub const POSE_AXES: usize = 6;

pub(crate) struct Validated<const N: usize> {
    pub pose: Option<PoseLaw>,
    pub command_limit: Option<SVector<f64, N>>,
    pub k1: SVector<f64, N>,
    pub ks: SVector<f64, N>,
    pub gamma: SVector<f64, N>,
    pub sigma: SVector<f64, N>,
}

/// A per-axis list of finite positive values as a vector of length `N`.
fn axis_vector<const N: usize>(field: &str, v: &[f64]) -> Result<SVector<f64, N>, ValueError> {
    Ok(SVector::from(axes::<N>(field, v, positive)?))
}
