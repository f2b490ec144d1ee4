//! The neuro-adaptive impedance inner loop of Section 3.2, with its barrier-Lyapunov version.
//!
//! The inner loop makes an *unknown* robot (1) follow the reference trajectory `x_m` produced by
//! the target impedance model (2). It sees only measured signals: it does not depend on any
//! robot model, and an RBF network `Ŵ1ᵀh1(Z1)` learns `M ẍ_r + C ẋ_r + G` online (15).
//!
//! Signals (per task axis, diagonal gains):
//!
//! ```text
//! e1 = x_m − x,   e2 = x_m − x_d,   ė1 = ẋ_m − ẋ,
//! ẋ_r = ẋ_m + K1 e1,   e_s = ė1 + K1 e1,   ẍ_r = ẍ_m + K1 ė1
//! ```
//!
//! Control laws:
//!
//! ```text
//! τ = −f_H + Ŵ1ᵀh1 + Ks e_s + e1                         (14)  Theorem 1
//! τ = −f_H + Ŵ1ᵀh1 + Ks e_s + e1 / (κ_e² − e1ᵀe1)        (24)  Theorem 2 (barrier)
//! dŴ1/dt = Γ (h1 e_sᵀ − σ Ŵ1)                             (16)
//! ```
//!
//! The network input `Z1` is built per axis `j` from the signals listed in
//! [`NetworkConfig::inputs`] (the paper's `[e1, e2, ė1, ẋ_r, ẍ_r, e_s]` by default), so each axis
//! has its own `s`-node network and weight vector `Ŵ1_j`; all axes share one centre layout.
//!
//! The controller follows the parameters/state split: [`InnerLoop`] is immutable and validated
//! once; the weights are a plain `&[f64]` owned by the caller (so a simulator can integrate them
//! with the plant); scratch space lives in an [`InnerWorkspace`]. [`InnerLoop::evaluate`] and
//! [`InnerLoop::step`] take `&self` and allocate nothing.
//!
//! # Example
//!
//! ```
//! use hri_blf::{ControlLoop, InnerLoop, InnerLoopConfig, InnerSignals, Period};
//! use nalgebra::Vector2;
//!
//! let ctrl = InnerLoop::<2>::new(&InnerLoopConfig::paper())?;
//! let mut w1 = ctrl.initial_weights();
//! let mut ws = ctrl.workspace();
//! let sig = InnerSignals {
//!     x: Vector2::new(1.1, 0.6),
//!     x_dot: Vector2::zeros(),
//!     x_d: Vector2::new(1.5, 1.0),
//!     x_m: Vector2::new(1.5, 1.0),
//!     x_m_dot: Vector2::new(0.0, 0.5),
//!     x_m_ddot: Vector2::new(-0.5, 0.0),
//!     f_h: Vector2::zeros(),
//! };
//! let out = ctrl.step(0.0, &mut w1, &sig, &mut ws, Period::new(1e-3)?)?;
//! assert!(out.barrier_margin > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod config;
mod lyapunov;

pub use config::{ConfigError, ControlLaw, InnerInput, InnerLoopConfig, NetworkConfig};
pub use hri_config::Period;
/// The step protocol of the workspace's controllers ([`ControlLoop::step`] is the sampled-data step).
pub use hri_control::{ControlLoop, Evaluation};
pub use lyapunov::{LyapunovConstants, lemma1_holds};

use config::PoseLaw;
pub use config::{OrientationLaw, POSE_AXES};
use hri_rbf::{AxesWorkspace, InputSelection, RbfNetwork};
use hri_so3::OrientationError;
use nalgebra::{SVector, Vector3};

/// The measured and reference signals the inner loop needs at one instant.
///
/// On a pose task (six axes, [`InnerLoopConfig::kappa_o_rad`]) rows 3-5 are the orientation's
/// (**beyond the paper**): `x`, `x_d`, `x_m` carry rotation vectors against one frame `R_c` of
/// the caller's choice (`R = exp(x_o) R_c`; nothing computed depends on `R_c`, and `R_c = R_d`,
/// so that `x_d,o = 0`, keeps them far from the log's branch at π), `x_dot`, `x_m_dot`,
/// `x_m_ddot` the angular velocities and accelerations `ω`, `ω_m`, `ω̇_m`, and `f_h` the
/// human's torque (N·m); all in world axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InnerSignals<const N: usize> {
    /// Measured end-effector position `x` (m).
    pub x: SVector<f64, N>,
    /// Measured end-effector velocity `ẋ` (m/s).
    pub x_dot: SVector<f64, N>,
    /// Desired trajectory `x_d` (m).
    pub x_d: SVector<f64, N>,
    /// Reference trajectory `x_m = x_d + x_b` from the impedance model (m).
    pub x_m: SVector<f64, N>,
    /// `ẋ_m` (m/s).
    pub x_m_dot: SVector<f64, N>,
    /// `ẍ_m` (m/s²).
    pub x_m_ddot: SVector<f64, N>,
    /// Measured interaction force `f_H` (N).
    pub f_h: SVector<f64, N>,
}

/// Everything the inner loop computed at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InnerOutput<const N: usize> {
    /// Cartesian control force `τ` of (14) or (24) (N).
    pub tau: SVector<f64, N>,
    /// The error signals `e1`, `ė1`, `e2`, `e_s`, `ẋ_r`, `ẍ_r` the law was evaluated on.
    pub errors: ErrorSignals<N>,
    /// The network term `Ŵ1ᵀh1` (N), the estimate of `M ẍ_r + C ẋ_r + G` (15).
    pub nn: SVector<f64, N>,
    /// `κ_e − ‖e1‖` (m) under (24) (of the position's rows `e1_p` on a pose task); `+∞` under
    /// (14).
    pub barrier_margin: f64,
    /// `κ_o − ‖e1_o‖` (rad) under (24) on a pose task; `+∞` under (14) and on a position task.
    pub orientation_margin: f64,
    /// Which axes of `tau` the command limit ([`InnerLoopConfig::command_limit_n`]) cut back;
    /// all `false` without a limit.
    pub saturated: [bool; N],
}

/// A real-time fault of the inner loop. `Copy`, carries the time and the offending value.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InnerFault {
    /// `‖e1‖ ≥ κ_e` under the barrier law (24): the precondition of Theorem 2 is violated and
    /// `e1/(κ_e² − e1ᵀe1)` would change sign or divide by zero.
    #[error("t = {t} s: barrier reached, ‖e1‖ = {e1_norm} m >= κ_e = {kappa_e} m")]
    BarrierReached {
        /// Time (s).
        t: f64,
        /// `‖e1‖` (m).
        e1_norm: f64,
        /// The bound `κ_e` (m).
        kappa_e: f64,
    },
    /// `‖e1_o‖ ≥ κ_o` under the barrier law (24) on a pose task: the tool's orientation reached
    /// its bound (**beyond the paper**).
    #[error(
        "t = {t} s: orientation barrier reached, ‖e1_o‖ = {angle_rad} rad >= κ_o = {kappa_o_rad} rad"
    )]
    OrientationBarrierReached {
        /// Time (s).
        t: f64,
        /// The orientation error's angle `‖e1_o‖ = ‖log(R_m Rᵀ)‖` (rad).
        angle_rad: f64,
        /// The bound `κ_o` (rad).
        kappa_o_rad: f64,
    },
    /// A measured or reference signal is NaN or infinite — or the command `τ` computed from
    /// finite ones overflowed (`signal` is then `"tau"`).
    #[error("t = {t} s: signal `{signal}`[{axis}] is not finite ({value})")]
    NonFiniteSignal {
        /// Time (s).
        t: f64,
        /// Which signal.
        signal: &'static str,
        /// Axis.
        axis: usize,
        /// Value.
        value: f64,
    },
    /// A network weight is NaN or infinite.
    #[error("t = {t} s: weight Ŵ1[{index}] is not finite ({value})")]
    NonFiniteWeight {
        /// Time (s).
        t: f64,
        /// Flat index into the weights.
        index: usize,
        /// Value.
        value: f64,
    },
}

/// Scratch space for [`InnerLoop::output`]; create it once with [`InnerLoop::workspace`]. Its
/// activations (`h1`, axis-major `N × s`) are [`AxesWorkspace::activations`].
pub type InnerWorkspace = AxesWorkspace;

/// The validated inner loop: gains, barrier and network, immutable.
#[derive(Debug, Clone)]
pub struct InnerLoop<const N: usize> {
    law: ControlLaw,
    k1: SVector<f64, N>,
    ks: SVector<f64, N>,
    gamma: SVector<f64, N>,
    sigma: SVector<f64, N>,
    kappa_e: f64,
    /// The orientation's law: `Some` exactly on a pose task.
    pose: Option<PoseLaw>,
    net: RbfNetwork,
    inputs: Vec<InnerInput>,
    /// `inputs` as slots of the per-axis signal table (`config::axis_table`).
    slots: InputSelection,
    initial_weight: f64,
    command_limit: Option<SVector<f64, N>>,
}

impl<const N: usize> InnerLoop<N> {
    /// Validate a configuration (see [`InnerLoopConfig`] for the rules) into a controller.
    pub fn new(config: &InnerLoopConfig) -> Result<Self, ConfigError> {
        let v = config.validate::<N>()?;
        let (net, slots) = config.network.build().map_err(ConfigError::Network)?;
        Ok(Self {
            law: config.law,
            k1: v.k1,
            ks: v.ks,
            gamma: v.gamma,
            sigma: v.sigma,
            kappa_e: config.kappa_e_m,
            pose: v.pose,
            net,
            inputs: config.network.inputs.clone(),
            slots,
            initial_weight: config.network.initial_weight,
            command_limit: v.command_limit,
        })
    }

    /// The limit on each axis of the command (N), if any.
    pub fn command_limit(&self) -> Option<&SVector<f64, N>> {
        self.command_limit.as_ref()
    }

    /// The control law in force.
    pub fn law(&self) -> ControlLaw {
        self.law
    }

    /// `diag K1`.
    pub fn k1(&self) -> &SVector<f64, N> {
        &self.k1
    }

    /// `diag Ks`.
    pub fn ks(&self) -> &SVector<f64, N> {
        &self.ks
    }

    /// `Γ` per axis.
    pub fn gamma(&self) -> &SVector<f64, N> {
        &self.gamma
    }

    /// `σ` per axis.
    pub fn sigma(&self) -> &SVector<f64, N> {
        &self.sigma
    }

    /// The barrier bound `κ_e` (m).
    pub fn kappa_e(&self) -> f64 {
        self.kappa_e
    }

    /// The orientation's barrier bound `κ_o` (rad) on a pose task under the scheme, `None` on a
    /// position task and under a fixed rotational impedance.
    pub fn kappa_o(&self) -> Option<f64> {
        match self.pose {
            Some(PoseLaw::Scheme { kappa_o }) => Some(kappa_o),
            _ => None,
        }
    }

    /// Whether the task is the whole pose (six axes, the last three the orientation's).
    pub fn is_pose(&self) -> bool {
        self.pose.is_some()
    }

    /// Whether axis `j`'s weights adapt: all but a fixed rotational impedance's.
    #[inline]
    fn adapts(&self, j: usize) -> bool {
        !(j >= 3 && matches!(self.pose, Some(PoseLaw::Fixed { .. })))
    }

    /// The per-axis network (shared layout).
    pub fn network(&self) -> &RbfNetwork {
        &self.net
    }

    /// The signals forming `Z1`, in order.
    pub fn inputs(&self) -> &[InnerInput] {
        &self.inputs
    }

    /// Number of weights, `N · s` (axis-major: axis `j` owns `[j*s, (j+1)*s)`).
    pub fn weight_len(&self) -> usize {
        N * self.net.nodes()
    }

    /// `Ŵ1(0)`: every weight equal to the configured initial value (the paper's 0).
    pub fn initial_weights(&self) -> Vec<f64> {
        vec![self.initial_weight; self.weight_len()]
    }

    /// Scratch buffers sized for this controller.
    pub fn workspace(&self) -> InnerWorkspace {
        AxesWorkspace::new(N, Some(&self.net))
    }

    /// The error signals `e1, ė1, e2, e_s, ẋ_r, ẍ_r` (no network, no checks). On a pose task the
    /// orientation's rows are those of `docs/theory.md`, "The whole pose":
    /// `e1_o = log(R_m Rᵀ)`, `ė1_o = ω_m − ω`, `e2_o = log(R_m R_dᵀ)`, `ẋ_r,o = ω_m + K1 e1_o`,
    /// `e_s,o = ẋ_r,o − ω`, `ẍ_r,o = ω̇_m + K1 J_l(e1_o)⁻¹(ω_m − R_mRᵀω)`.
    #[inline]
    pub fn errors(&self, s: &InnerSignals<N>) -> ErrorSignals<N> {
        let e1 = s.x_m - s.x;
        let e1_dot = s.x_m_dot - s.x_dot;
        let k1e1 = self.k1.component_mul(&e1);
        let mut e = ErrorSignals {
            e1,
            e1_dot,
            e2: s.x_m - s.x_d,
            es: e1_dot + k1e1,
            xr_dot: s.x_m_dot + k1e1,
            xr_ddot: s.x_m_ddot + self.k1.component_mul(&e1_dot),
        };
        if self.pose.is_some() {
            self.orientation_errors(s, &mut e);
        }
        e
    }

    /// The orientation's rows of [`Self::errors`] on a pose task (rows 3-5).
    fn orientation_errors(&self, s: &InnerSignals<N>, e: &mut ErrorSignals<N>) {
        let o = |v: &SVector<f64, N>| Vector3::new(v[3], v[4], v[5]);
        let r_m = hri_so3::exp(&o(&s.x_m));
        let err = OrientationError::new(&r_m, &hri_so3::exp(&o(&s.x)));
        let x_d = o(&s.x_d);
        let e2 = if x_d == Vector3::zeros() {
            // In the plan's own chart: log(R_m R_dᵀ) is x_m's rotation vector.
            hri_so3::log_of_exp(&o(&s.x_m))
        } else {
            hri_so3::log(&(r_m * hri_so3::exp(&x_d).transpose()))
        };
        let (omega, omega_m) = (o(&s.x_dot), o(&s.x_m_dot));
        let k1 = o(&self.k1);
        let e1_dot = omega_m - omega;
        let k1e1 = k1.component_mul(&err.e);
        let xr_ddot = o(&s.x_m_ddot) + k1.component_mul(&err.rate(&omega_m, &omega));
        for (i, j) in (3..6).enumerate() {
            e.e1[j] = err.e[i];
            e.e1_dot[j] = e1_dot[i];
            e.e2[j] = e2[i];
            e.es[j] = e1_dot[i] + k1e1[i];
            e.xr_dot[j] = omega_m[i] + k1e1[i];
            e.xr_ddot[j] = xr_ddot[i];
        }
    }

    /// Evaluate the control law (14)/(24) and the weight rates (16) at one instant.
    ///
    /// `w1` are the current weights (length [`Self::weight_len`]); the rates `dŴ1/dt` are written
    /// to `w1_rate` (same length). Allocation-free. Fails, without writing `w1_rate`, on a
    /// non-finite signal or weight and, under (24), when `‖e1‖ ≥ κ_e`.
    ///
    /// # Panics
    ///
    /// On a `w1`, `w1_rate` or workspace of another size than this loop's (a programming error,
    /// not a fault of the data).
    #[track_caller]
    pub fn evaluate(
        &self,
        t: f64,
        w1: &[f64],
        s: &InnerSignals<N>,
        ws: &mut InnerWorkspace,
        w1_rate: &mut [f64],
    ) -> Result<InnerOutput<N>, InnerFault> {
        let ev = self.output(t, w1, s, ws)?;
        ev.rates(w1, w1_rate);
        Ok(ev.into_output())
    }

    /// Evaluate the control law (14)/(24) only. The result holds the activations it was
    /// computed from (borrowing `ws` until it is dropped) and is the only way to the weight
    /// updates ([`InnerEval::rates`], [`InnerEval::advance`]), so an update always belongs to the
    /// output before it: a closed loop can apply the command first and update after.
    ///
    /// # Panics
    ///
    /// On a `w1` or workspace of another size than this loop's (a programming error).
    #[track_caller]
    pub fn output<'a>(
        &'a self,
        t: f64,
        w1: &[f64],
        s: &InnerSignals<N>,
        ws: &'a mut InnerWorkspace,
    ) -> Result<InnerEval<'a, N>, InnerFault> {
        self.assert_state("w1", w1.len());
        self.assert_workspace(ws);
        check_signals(t, s)?;
        let err = self.errors(s);
        let (barrier_term, margin, orientation_margin) = match (self.law, self.pose) {
            (ControlLaw::Quadratic, _) => (err.e1, f64::INFINITY, f64::INFINITY),
            (ControlLaw::Barrier, None) => {
                let (gap, margin) = barrier_gap(t, err.e1.norm_squared(), self.kappa_e)?;
                (err.e1 / gap, margin, f64::INFINITY)
            }
            (ControlLaw::Barrier, Some(PoseLaw::Scheme { kappa_o })) => {
                self.pose_barrier(t, &err.e1, Some(kappa_o))?
            }
            (ControlLaw::Barrier, Some(PoseLaw::Fixed { .. })) => {
                self.pose_barrier(t, &err.e1, None)?
            }
        };
        // All axes at once, so that their network evaluations can overlap.
        let tables: [[f64; 8]; N] = std::array::from_fn(|j| config::axis_table(j, s, &err));
        let nn = self
            .net
            .dot_axes(&self.slots, &tables, w1, ws)
            // Every buffer's size was asserted above: cannot fail.
            .expect("buffer sizes asserted");
        let mut nn = SVector::<f64, N>::from(nn);
        // A non-finite weight always makes its axis' output non-finite (inf·h is inf or NaN), so
        // the 2N outputs are checked instead of the N·s weights; the culprit is found only then.
        if !nn.iter().all(|v| v.is_finite()) {
            if let Some((index, &value)) = w1.iter().enumerate().find(|(_, w)| !w.is_finite()) {
                return Err(InnerFault::NonFiniteWeight { t, index, value });
            }
        }
        let mut tau = -s.f_h + nn + self.ks.component_mul(&err.es) + barrier_term;
        if let Some(PoseLaw::Fixed { k, d }) = &self.pose {
            // The classical controller on the orientation: T = K_o e1_o + D_o (ω_m − ω).
            for i in 0..3 {
                nn[3 + i] = 0.0;
                tau[3 + i] = k[i] * err.e1[3 + i] + d[i] * err.e1_dot[3 + i];
            }
        }
        // Finite signals and weights can still overflow the command (huge but finite values):
        // a robot must never be sent an infinite or NaN force.
        // (`p − p` is 0 exactly for a finite sum p, NaN otherwise: two instructions, where
        // `is_finite` per axis becomes an integer FP-class test; a sum that overflows from
        // finite terms only sends the check down the cold path.)
        let p = tau.sum();
        #[allow(clippy::eq_op)] // deliberate: 0 for finite p, NaN for ±∞ and NaN
        if p - p != 0.0 {
            non_finite_command(t, &tau)?;
        }
        let mut saturated = [false; N];
        if let Some(limit) = &self.command_limit {
            for j in 0..N {
                let c = tau[j].clamp(-limit[j], limit[j]);
                saturated[j] = c != tau[j];
                tau[j] = c;
            }
        }
        let held = std::array::from_fn(|j| if saturated[j] { tau[j].signum() } else { 0.0 });
        Ok(InnerEval {
            ctrl: self,
            h: ws.activations(),
            out: InnerOutput {
                tau,
                errors: err,
                nn,
                barrier_margin: margin,
                orientation_margin,
                saturated,
            },
            held,
        })
    }

    /// Law (24)'s barrier term on a pose task, one barrier per kind of error: the position's
    /// rows over `κ_e² − ‖e1_p‖²`, the orientation's over `κ_o² − ‖e1_o‖²` (zero without a
    /// bound: the fixed rotational impedance commands them); with both margins.
    #[inline]
    fn pose_barrier(
        &self,
        t: f64,
        e1: &SVector<f64, N>,
        kappa_o: Option<f64>,
    ) -> Result<(SVector<f64, N>, f64, f64), InnerFault> {
        let p_sq = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2];
        let (p_gap, margin) = barrier_gap(t, p_sq, self.kappa_e)?;
        let Some(kappa_o) = kappa_o else {
            let term = SVector::<f64, N>::from_fn(|j, _| if j < 3 { e1[j] / p_gap } else { 0.0 });
            return Ok((term, margin, f64::INFINITY));
        };
        let o_sq = e1[3] * e1[3] + e1[4] * e1[4] + e1[5] * e1[5];
        let o_angle = o_sq.sqrt();
        let o_gap = kappa_o * kappa_o - o_sq;
        if !(o_angle < kappa_o && o_gap > 0.0) {
            return Err(InnerFault::OrientationBarrierReached {
                t,
                angle_rad: o_angle,
                kappa_o_rad: kappa_o,
            });
        }
        let term = SVector::<f64, N>::from_fn(|j, _| e1[j] / if j < 3 { p_gap } else { o_gap });
        Ok((term, margin, kappa_o - o_angle))
    }

    /// A workspace is this loop's size (made by [`Self::workspace`] of this loop or of one of
    /// the same shape).
    #[inline]
    #[track_caller]
    fn assert_workspace(&self, ws: &InnerWorkspace) {
        ws.assert_fits(N, Some(&self.net), "InnerLoop");
    }
}

/// The law (14)/(24) at one instant ([`InnerLoop::output`]): the output, and the activations it
/// was computed from, borrowed from the workspace. The weight updates are methods of this value,
/// so they can only follow the output they belong to; it dereferences to the
/// [`InnerOutput`].
#[derive(Debug)]
#[must_use = "the output holds the command; drop it only after reading it"]
pub struct InnerEval<'a, const N: usize> {
    ctrl: &'a InnerLoop<N>,
    h: &'a [f64],
    out: InnerOutput<N>,
    /// Per axis, the direction in which the command is held (the sign a further change of the
    /// network term must not have), 0 where nothing holds it.
    held: [f64; N],
}

/// The inner loop in the workspace's step protocol: its state is `Ŵ1`
/// ([`InnerLoop::weight_len`] values), its output the command (14)/(24);
/// [`ControlLoop::step`] is the sampled-data step (the output, then `Ŵ1 ← Ŵ1 + dt · dŴ1/dt`).
impl<const N: usize> ControlLoop for InnerLoop<N> {
    type Signals = InnerSignals<N>;
    type Workspace = InnerWorkspace;
    type Output = InnerOutput<N>;
    type Fault = InnerFault;
    type Eval<'a> = InnerEval<'a, N>;
    const NAME: &'static str = "InnerLoop";

    fn state_len(&self) -> usize {
        self.weight_len()
    }

    #[track_caller]
    fn output<'a>(
        &'a self,
        t: f64,
        w1: &[f64],
        s: &InnerSignals<N>,
        ws: &'a mut InnerWorkspace,
    ) -> Result<InnerEval<'a, N>, InnerFault> {
        InnerLoop::output(self, t, w1, s, ws)
    }
}

impl<const N: usize> Evaluation for InnerEval<'_, N> {
    type Output = InnerOutput<N>;

    fn output(&self) -> InnerOutput<N> {
        self.out
    }

    #[track_caller]
    fn advance(self, w1: &mut [f64], period: Period) {
        InnerEval::advance(self, w1, period)
    }
}

impl<const N: usize> std::ops::Deref for InnerEval<'_, N> {
    type Target = InnerOutput<N>;

    fn deref(&self) -> &InnerOutput<N> {
        &self.out
    }
}

impl<const N: usize> InnerEval<'_, N> {
    /// The output: the command and the signals it was computed from.
    pub fn into_output(self) -> InnerOutput<N> {
        self.out
    }

    /// Tell the loop that the actuator did not deliver the command in full (beyond the paper):
    /// `shortfall[j] = τ_j − (task force delivered)_j`, 0 on an axis delivered as commanded. An
    /// axis with a shortfall counts as saturated from here on ([`InnerOutput::saturated`]), and
    /// the updates ([`Self::rates`], [`Self::advance`]) do not move its network term further in
    /// the shortfall's direction: the same wind-up guard as for the command limit, for limits
    /// the loop only learns of after its command (a robot's joint torque and torque-rate
    /// limits). An axis the command limit holds keeps that limit's direction.
    pub fn hold(&mut self, shortfall: &SVector<f64, N>) {
        for j in 0..N {
            let d = shortfall[j];
            if d != 0.0 && d.is_finite() {
                self.out.saturated[j] = true;
                if self.held[j] == 0.0 {
                    self.held[j] = d.signum();
                }
            }
        }
    }

    /// The weight rates (16), `dŴ1/dt = Γ(h1 e_s − σŴ1)`, into `w1_rate`, for the weights `w1`
    /// the output was computed with. Allocation-free.
    ///
    /// On an axis the command limit saturated, the rates are zero when they would move that
    /// axis' network term `Ŵ1ᵀh1` further out (its rate `Γ(e_s‖h1‖² − σŴ1ᵀh1)` of the sign of
    /// the saturated command): the weights do not wind up against the limit (beyond the paper).
    ///
    /// # Panics
    ///
    /// On a `w1` or `w1_rate` of another length than [`InnerLoop::weight_len`].
    #[inline]
    #[track_caller]
    pub fn rates(&self, w1: &[f64], w1_rate: &mut [f64]) {
        let c = self.ctrl;
        c.assert_state("w1", w1.len());
        c.assert_state("w1_rate", w1_rate.len());
        let sn = c.net.nodes();
        for j in 0..N {
            // Γ(h e_s − σ Ŵ) as (Γ e_s) h − (Γ σ) Ŵ: three flops per weight instead of four.
            let b = c.gamma[j] * self.out.errors.es[j];
            let cs = c.gamma[j] * c.sigma[j];
            let h = &self.h[j * sn..(j + 1) * sn];
            let w = &w1[j * sn..(j + 1) * sn];
            for ((r, &hi), &wi) in w1_rate[j * sn..(j + 1) * sn].iter_mut().zip(h).zip(w) {
                *r = b * hi - cs * wi;
            }
            if self.winds_up(j) || !c.adapts(j) {
                w1_rate[j * sn..(j + 1) * sn].fill(0.0);
            }
        }
    }

    /// Whether adapting axis `j` now would push its held command further out.
    #[inline]
    fn winds_up(&self, j: usize) -> bool {
        if self.held[j] == 0.0 {
            return false;
        }
        let c = self.ctrl;
        let sn = c.net.nodes();
        let h = &self.h[j * sn..(j + 1) * sn];
        let h_sq: f64 = h.iter().map(|x| x * x).sum();
        let nn_rate = c.gamma[j] * (self.out.errors.es[j] * h_sq - c.sigma[j] * self.out.nn[j]);
        nn_rate * self.held[j] > 0.0
    }

    /// The forward-Euler update of the weights `w1` the output was computed with over the
    /// controller period (`Ŵ1 ← Ŵ1 + dt · dŴ1/dt`), consuming the evaluation (read the output
    /// first). Allocation-free.
    ///
    /// An axis that would wind up against the command limit is not updated (as in
    /// [`Self::rates`]).
    ///
    /// # Panics
    ///
    /// On a `w1` of another length than [`InnerLoop::weight_len`].
    #[inline]
    #[track_caller]
    pub fn advance(self, w1: &mut [f64], period: Period) {
        let c = self.ctrl;
        c.assert_state("w1", w1.len());
        let dt = period.seconds();
        // (16) and the Euler update in one pass: Ŵ ← Ŵ + dt Γ (h e_s − σ Ŵ), evaluated as
        // (1 − dt Γ σ) Ŵ + (dt Γ e_s) h (three flops per weight instead of five).
        let sn = c.net.nodes();
        for j in 0..N {
            if self.winds_up(j) || !c.adapts(j) {
                continue;
            }
            let g = dt * c.gamma[j];
            let a = 1.0 - g * c.sigma[j];
            let b = g * self.out.errors.es[j];
            let h = &self.h[j * sn..(j + 1) * sn];
            for (w, &hi) in w1[j * sn..(j + 1) * sn].iter_mut().zip(h) {
                *w = a * *w + b * hi;
            }
        }
    }
}

/// The error signals of Section 3.2 at one instant (units as in [`InnerSignals`]: m, m/s, m/s²;
/// rad, rad/s, rad/s² on a pose task's orientation rows, which [`InnerLoop::errors`] defines).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorSignals<const N: usize> {
    /// `e1 = x_m − x`.
    pub e1: SVector<f64, N>,
    /// `ė1 = ẋ_m − ẋ`.
    pub e1_dot: SVector<f64, N>,
    /// `e2 = x_m − x_d`.
    pub e2: SVector<f64, N>,
    /// `e_s = ė1 + K1 e1`.
    pub es: SVector<f64, N>,
    /// `ẋ_r = ẋ_m + K1 e1`.
    pub xr_dot: SVector<f64, N>,
    /// `ẍ_r = ẍ_m + K1 ė1`.
    pub xr_ddot: SVector<f64, N>,
}

/// `(κ_e² − ‖e1‖², κ_e − ‖e1‖)` for `‖e1‖² = e1_sq`, or the fault at the barrier.
#[inline]
fn barrier_gap(t: f64, e1_sq: f64, kappa_e: f64) -> Result<(f64, f64), InnerFault> {
    let e1_norm = e1_sq.sqrt();
    let gap = kappa_e * kappa_e - e1_sq;
    if !(e1_norm < kappa_e && gap > 0.0) {
        return Err(InnerFault::BarrierReached {
            t,
            e1_norm,
            kappa_e,
        });
    }
    Ok((gap, kappa_e - e1_norm))
}

/// The fault for a command `τ` with a non-finite component, if it has one.
#[cold]
#[inline(never)]
fn non_finite_command<const N: usize>(t: f64, tau: &SVector<f64, N>) -> Result<(), InnerFault> {
    match tau.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((axis, &value)) => Err(InnerFault::NonFiniteSignal {
            t,
            signal: "tau",
            axis,
            value,
        }),
        None => Ok(()),
    }
}

fn check_signals<const N: usize>(t: f64, s: &InnerSignals<N>) -> Result<(), InnerFault> {
    // Fast path: the sum of finite signals is finite unless it overflows, and a NaN or ±∞ makes
    // it non-finite; only then are the signals scanned one by one (which also clears an
    // overflow false alarm).
    let probe = s.x + s.x_dot + s.x_d + s.x_m + s.x_m_dot + s.x_m_ddot + s.f_h;
    if probe.iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    for (signal, v) in [
        ("x", &s.x),
        ("x_dot", &s.x_dot),
        ("x_d", &s.x_d),
        ("x_m", &s.x_m),
        ("x_m_dot", &s.x_m_dot),
        ("x_m_ddot", &s.x_m_ddot),
        ("f_h", &s.f_h),
    ] {
        for (axis, &value) in v.iter().enumerate() {
            if !value.is_finite() {
                return Err(InnerFault::NonFiniteSignal {
                    t,
                    signal,
                    axis,
                    value,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
