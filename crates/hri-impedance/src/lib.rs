//! The target impedance model and its outer-loop adaptation (Section 3.3, Algorithm 1).
//!
//! The reference model (2) turns the measured human force into the reference trajectory that the
//! inner loop tracks:
//!
//! ```text
//! M_r ẍ_b + B_r ẋ_b + K_r x_b = f_H,    x_m = x_d + x_b,   e2 = x_m − x_d = x_b     (2)
//! ```
//!
//! Per axis, the Hurwitz parametrisation (28)-(29) with `λ1 = 1` gives `M_r = 1`, `B_r = 2λ2`,
//! `K_r = λ2²`: a double pole at `−λ2 = −B_r/2`, stable for every `B_r > 0`. This crate
//! generalises it to any `M_r > 0` as `K_r = B_r²/(4 M_r)` (still a double pole at
//! `−B_r/(2M_r)`; `M_r = 1` is the paper's case).
//!
//! The outer loop (30)-(34) estimates `B̂_r,i = Ŵ2iᵀ h2,i(Z2,i)` with an RBF network per axis,
//! `Z2 = [e1, e2, ẋ_b, ė1, f_H]`, and adapts the weights by steepest descent on
//! `Ξ_i = ½ r1 f_H,i² + ½ r2 e2,i²` (31):
//!
//! ```text
//! dŴ2i/dt = −η_i r1 f_H,i ẋ_b,i h2,i + η_i r2 e2,i (ẋ_b,i / K_r,i) h2,i        (33)
//! ```
//!
//! where `K_r,i` is the *current* estimate `K̂_r,i = (B̂_r,i/2)²` and, as in the paper's
//! derivation, `K_r` is held fixed when differentiating with respect to `B_r`
//! (`∂f_H/∂B_r = ẋ_b` and `∂e2/∂B_r = −ẋ_b/K_r`, both read off (2)).
//!
//! On six axes the task is the whole pose (**beyond the paper**; [`ImpedanceConfig::orientation`]):
//! axes 3-5 carry the model on the rotation vector `ξ_b` of `R_m R_dᵀ` with the orientation's
//! own `M_r,o` and cost weights, and the signals and outputs carry orientations as
//! [`hri_so3`] and the inner loop do (rotation vectors against the caller's frame `R_c`,
//! angular velocities and accelerations): `x_m,o = log(exp(ξ_b) R_d R_cᵀ)`, `ẋ_m,o = ω_m`,
//! `ẍ_m,o = ω̇_m` ([`hri_so3::Displaced`]). docs/theory.md, "The whole pose".
//!
//! State layout (a flat slice the caller owns, so a simulator can integrate it):
//! `[x_b (N), ẋ_b (N), Ŵ2 (N·s, axis-major)]`; in a fixed-impedance mode there are no weights.
//!
//! # Example
//!
//! ```
//! use hri_impedance::{ControlLoop, ImpedanceConfig, ImpedanceLoop, OuterSignals, Period};
//! use nalgebra::Vector2;
//!
//! let outer = ImpedanceLoop::<2>::new(&ImpedanceConfig::paper_adaptive())?;
//! let mut state = outer.initial_state(&[0.0, 0.0], &[0.0, 0.0])?;
//! let mut ws = outer.workspace();
//! let sig = OuterSignals {
//!     x: Vector2::new(1.1, 0.6),
//!     x_dot: Vector2::zeros(),
//!     x_d: Vector2::new(1.5, 1.0),
//!     x_d_dot: Vector2::new(0.0, 0.5),
//!     x_d_ddot: Vector2::new(-0.5, 0.0),
//!     f_h: Vector2::new(1.0, 2.0),
//! };
//! let out = outer.step(0.0, &mut state, &sig, &mut ws, Period::new(1e-3)?)?;
//! // The reference model is critically damped: K_r = (B_r/2)².
//! assert!((out.k_r[0] - (out.b_r[0] / 2.0).powi(2)).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod config;

pub use config::{
    ConfigError, EnergyTank, HurwitzGuard, ImpedanceConfig, ImpedanceLimits, ImpedanceMode,
    OrientationReference, OuterInput, OuterNetworkConfig, POSE_AXES,
};

pub use hri_config::Period;
/// The step protocol of the workspace's controllers ([`ControlLoop::step`] is the sampled-data step).
pub use hri_control::{ControlLoop, Evaluation};
use hri_rbf::{AxesWorkspace, InputSelection, RbfNetwork};
use hri_so3::Displaced;
use nalgebra::{SVector, Vector3};

/// A pose task's reference orientation `R_m = exp(ξ_b) R_d` and its angular velocity into the
/// rotational rows of `x_m`, `ẋ_m` (in the signals' chart), with the geodesic error
/// `e1_o = log(R_m Rᵀ)` for the network; the motion, for the acceleration once `ξ̈_b` is known.
#[inline]
fn pose_reference<const N: usize>(
    s: &OuterSignals<N>,
    x_b: &SVector<f64, N>,
    x_b_dot: &SVector<f64, N>,
    x_m: &mut SVector<f64, N>,
    x_m_dot: &mut SVector<f64, N>,
) -> (Displaced, Vector3<f64>) {
    let d = Displaced::new(&rows3(x_b), &rows3(x_b_dot), &rows3(&s.x_d_dot));
    let r_m = d.displacement * hri_so3::exp(&rows3(&s.x_d));
    // e1_o = log(R_m Rᵀ) (its rate is not needed here).
    let e1 = hri_so3::log(&(r_m * hri_so3::exp(&rows3(&s.x)).transpose()));
    let x_m_o = if rows3(&s.x_d) == Vector3::zeros() {
        // In the plan's own chart: R_m R_cᵀ = exp(ξ_b).
        hri_so3::log_of_exp(&rows3(x_b))
    } else {
        hri_so3::log(&r_m)
    };
    x_m.fixed_rows_mut::<3>(3).copy_from(&x_m_o);
    x_m_dot.fixed_rows_mut::<3>(3).copy_from(&d.omega);
    (d, e1)
}

/// Where a pose task's reference orientation comes from ([`OrientationReference`], validated).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PoseReference {
    Model,
    Plan,
}

/// Rows 3-5 of a pose task's vector: the orientation's.
#[inline]
fn rows3<const N: usize>(v: &SVector<f64, N>) -> Vector3<f64> {
    Vector3::new(v[3], v[4], v[5])
}

/// The signals the outer loop needs at one instant (all measured or planned, none from a model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OuterSignals<const N: usize> {
    /// Measured position `x` (m).
    pub x: SVector<f64, N>,
    /// Measured velocity `ẋ` (m/s).
    pub x_dot: SVector<f64, N>,
    /// Desired trajectory `x_d` (m).
    pub x_d: SVector<f64, N>,
    /// `ẋ_d` (m/s).
    pub x_d_dot: SVector<f64, N>,
    /// `ẍ_d` (m/s²).
    pub x_d_ddot: SVector<f64, N>,
    /// Measured interaction force `f_H` (N).
    pub f_h: SVector<f64, N>,
}

impl<const N: usize> OuterSignals<N> {
    /// The first signal component that is NaN or infinite, as `(signal, axis, value)` with the
    /// field's name (`"x"`, `"x_dot"`, `"x_d"`, `"x_d_dot"`, `"x_d_ddot"`, `"f_h"`), if any.
    pub fn first_non_finite(&self) -> Option<(&'static str, usize, f64)> {
        [
            ("x", &self.x),
            ("x_dot", &self.x_dot),
            ("x_d", &self.x_d),
            ("x_d_dot", &self.x_d_dot),
            ("x_d_ddot", &self.x_d_ddot),
            ("f_h", &self.f_h),
        ]
        .into_iter()
        .find_map(|(signal, v)| {
            v.iter()
                .enumerate()
                .find(|(_, x)| !x.is_finite())
                .map(|(axis, &value)| (signal, axis, value))
        })
    }
}

/// What the outer loop computed at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OuterOutput<const N: usize> {
    /// Damping `B_r` in use (after any projection) (N·s/m per kg of `M_r`).
    pub b_r: SVector<f64, N>,
    /// The raw estimate `B̂_r = Ŵ2ᵀh2` before any projection (equal to `b_r` without one).
    pub b_hat: SVector<f64, N>,
    /// Stiffness `K_r = B_r²/(4 M_r)`, or the user's in a fixed mode (N/m per kg).
    pub k_r: SVector<f64, N>,
    /// `x_b = x_m − x_d = e2` (m).
    pub x_b: SVector<f64, N>,
    /// `ẋ_b` (m/s).
    pub x_b_dot: SVector<f64, N>,
    /// `ẍ_b = (f_H − B_r ẋ_b − K_r x_b)/M_r`, eq. (2) (m/s²).
    pub x_b_ddot: SVector<f64, N>,
    /// Reference trajectory `x_m = x_d + x_b` (m); on a pose task's rotational rows the
    /// reference orientation `log(exp(ξ_b) R_d R_cᵀ)` in the signals' chart (rad).
    pub x_m: SVector<f64, N>,
    /// `ẋ_m` (m/s); `ω_m` on a pose task's rotational rows (rad/s).
    pub x_m_dot: SVector<f64, N>,
    /// `ẍ_m` (m/s²); `ω̇_m` on a pose task's rotational rows (rad/s²).
    pub x_m_ddot: SVector<f64, N>,
    /// Beyond the paper (`limits`): `dB_r/dt` of the impedance in use, after the rate limits and
    /// the tank (N·s/m per s); zero without limits.
    pub b_r_rate: SVector<f64, N>,
    /// Beyond the paper (`limits`): the power the stiffness change injects into the reference
    /// model, `Σ max(0, ½ K̇_r x_b²)` (W); zero without limits.
    pub injected_w: f64,
    /// Beyond the paper (`passivity`): the tank's level (J); zero without a tank.
    pub tank_j: f64,
    /// Beyond the paper (`passivity`): the tank's rate, stored minus drawn (W); zero without.
    pub tank_rate_w: f64,
}

/// A real-time fault of the outer loop: `Copy`, with the time and the offending value.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OuterFault {
    /// `B̂_r ≤ 0` on an axis (or so small that `K_r = B̂_r²/4` underflows to 0): the reference
    /// model (28) is no longer Hurwitz, and (33) would divide by `K_r = 0`.
    #[error(
        "t = {t} s: B̂_r[{axis}] = {b_r:e} is not positive (or K_r underflowed), the reference model is no longer Hurwitz"
    )]
    HurwitzLost {
        /// Time (s).
        t: f64,
        /// Axis.
        axis: usize,
        /// The estimate.
        b_r: f64,
    },
    /// A signal or state value is NaN or infinite — or the reference model's acceleration
    /// computed from finite ones overflowed (`signal` is then `"x_b_ddot"` or `"x_m_ddot"`).
    #[error("t = {t} s: `{signal}`[{index}] is not finite ({value})")]
    NonFinite {
        /// Time (s).
        t: f64,
        /// Which signal or state part.
        signal: &'static str,
        /// Index.
        index: usize,
        /// Value.
        value: f64,
    },
}

/// Scratch space for [`ImpedanceLoop::output`]; create it once with
/// [`ImpedanceLoop::workspace`]. Its activations (`h2`, axis-major; empty in a fixed mode) are
/// [`AxesWorkspace::activations`].
pub type OuterWorkspace = AxesWorkspace;

// One value per loop, built once and never moved on a hot path: boxing the network would only
// add an indirection to every evaluation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Mode<const N: usize> {
    Adaptive {
        net: RbfNetwork,
        inputs: Vec<OuterInput>,
        /// `inputs` as slots of the per-axis table (`OuterInput::slot`).
        slots: InputSelection,
        /// `r1`, `r2` per axis (the orientation's own on a pose task's rotational axes).
        r1: SVector<f64, N>,
        r2: SVector<f64, N>,
        eta: SVector<f64, N>,
        initial_weight: f64,
    },
    Fixed {
        b_r: SVector<f64, N>,
        k_r: SVector<f64, N>,
    },
}

/// The validated reference model and outer loop, immutable.
#[derive(Debug, Clone)]
pub struct ImpedanceLoop<const N: usize> {
    /// `M_r` per axis (the orientation's `M_r,o` on a pose task's rotational axes).
    m_r: SVector<f64, N>,
    /// `1/M_r` and `1/(4 M_r)`: (2) and `K_r = B_r²/(4 M_r)` without a division on the hot
    /// path (exact for the paper's `M_r = 1`).
    inv_m_r: SVector<f64, N>,
    inv_4m_r: SVector<f64, N>,
    /// On a pose task (axes 3-5 the orientation's), where its reference comes from.
    pose: Option<PoseReference>,
    mode: Mode<N>,
    guard: HurwitzGuard,
    limits: Option<Limits<N>>,
    tank: Option<EnergyTank>,
}

/// [`ImpedanceLimits`], validated and in the form the hot path uses.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Limits<const N: usize> {
    initial_b: SVector<f64, N>,
    b_rate: f64,
    /// `2 M_r k_rate` per axis (∞ without a stiffness rate): `|dB_r/dt| ≤ this / B_r`.
    k_rate_2m: SVector<f64, N>,
    inv_tau: f64,
}

impl<const N: usize> ImpedanceLoop<N> {
    /// Validate a configuration into a loop. `ImpedanceMode::FixedAtStart` freezes the
    /// impedance the network gives at the start, so it needs the start: it is refused here
    /// ([`ConfigError::NeedsStart`]) and built by [`Self::fixed_at_start`].
    pub fn new(config: &ImpedanceConfig) -> Result<Self, ConfigError> {
        if matches!(config.mode, ImpedanceMode::FixedAtStart { .. }) {
            return Err(ConfigError::NeedsStart);
        }
        Self::build(config)
    }

    /// The loop of `config`, with `ImpedanceMode::FixedAtStart` frozen at the impedance its
    /// network gives at time `t0` for the start `x_b(t0) = x_b0`, `ẋ_b(t0) = x_b_dot0` and the
    /// signals `s0` (the paper's comparison baseline at `t0 = 0`). Any other mode is built as by
    /// [`Self::new`].
    pub fn fixed_at_start(
        config: &ImpedanceConfig,
        t0: f64,
        x_b0: &[f64],
        x_b_dot0: &[f64],
        s0: &OuterSignals<N>,
    ) -> Result<Self, StartError> {
        let adaptive = Self::build(config)?;
        if !matches!(config.mode, ImpedanceMode::FixedAtStart { .. }) {
            return Ok(adaptive);
        }
        let state = adaptive.initial_state(x_b0, x_b_dot0)?;
        Ok(adaptive.frozen(t0, &state, s0)?)
    }

    fn build(config: &ImpedanceConfig) -> Result<Self, ConfigError> {
        config.validate::<N>()?;
        let rot = config.orientation;
        // Per axis: the position's value on axes 0-2 (all axes off a pose task), the
        // orientation's on 3-5.
        let per_axis = |p: f64, o: Option<f64>| {
            SVector::<f64, N>::from_fn(|j, _| match o {
                Some(o) if j >= 3 => o,
                _ => p,
            })
        };
        // Under `reference = "plan"` the rotational model is not integrated (`ξ_b ≡ 0`) and its
        // cost weighs nothing.
        let (m_r_o, r1_o, r2_o) = match rot {
            Some(OrientationReference::Model { m_r_kg_m2, r1, r2 }) => (Some(m_r_kg_m2), r1, r2),
            Some(OrientationReference::Plan) => (Some(1.0), Some(0.0), Some(0.0)),
            None => (None, None, None),
        };
        let m_r = per_axis(config.m_r_kg, m_r_o);
        let mode = match &config.mode {
            ImpedanceMode::Fixed { b_r, k_r } => Mode::Fixed {
                b_r: SVector::from_column_slice(b_r),
                k_r: SVector::from_column_slice(k_r),
            },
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
                let (net, slots) = network.build().map_err(ConfigError::Network)?;
                Mode::Adaptive {
                    net,
                    inputs: network.inputs.clone(),
                    slots,
                    r1: per_axis(*r1, r1_o),
                    r2: per_axis(*r2, r2_o),
                    eta: SVector::from_column_slice(eta),
                    initial_weight: network.initial_weight,
                }
            }
        };
        let limits = config.limits.as_ref().map(|l| Limits {
            initial_b: SVector::from_column_slice(&l.initial_b_r),
            b_rate: l.b_rate_per_s,
            k_rate_2m: l
                .k_rate_per_s
                .map_or(SVector::repeat(f64::INFINITY), |k| m_r.map(|m| 2.0 * m * k)),
            inv_tau: 1.0 / l.tracking_time_s,
        });
        Ok(Self {
            m_r,
            inv_m_r: m_r.map(|m| 1.0 / m),
            inv_4m_r: m_r.map(|m| 1.0 / (4.0 * m)),
            pose: rot.map(|o| match o {
                OrientationReference::Model { .. } => PoseReference::Model,
                OrientationReference::Plan => PoseReference::Plan,
            }),
            mode,
            guard: config.guard,
            limits,
            tank: config.passivity,
        })
    }

    /// A fixed-impedance copy of this loop with `B_r`, `K_r` frozen at their current values for
    /// the given state and signals (the paper's comparison baseline when called at `t = 0`).
    pub fn frozen(
        &self,
        t: f64,
        state: &[f64],
        s: &OuterSignals<N>,
    ) -> Result<ImpedanceLoop<N>, OuterFault> {
        let mut ws = self.workspace();
        let out = self.output(t, state, s, &mut ws)?.into_output();
        Ok(ImpedanceLoop {
            m_r: self.m_r,
            inv_m_r: self.inv_m_r,
            inv_4m_r: self.inv_4m_r,
            pose: self.pose,
            mode: Mode::Fixed {
                b_r: out.b_r,
                k_r: out.k_r,
            },
            guard: self.guard,
            // A frozen impedance does not change: nothing to limit or pay for.
            limits: None,
            tank: None,
        })
    }

    /// Whether the impedance adapts (false in a fixed mode).
    pub fn is_adaptive(&self) -> bool {
        matches!(self.mode, Mode::Adaptive { .. })
    }

    /// `M_r` per axis (kg; kg·m² on a pose task's rotational axes).
    pub fn m_r(&self) -> &SVector<f64, N> {
        &self.m_r
    }

    /// Whether the task is the whole pose (six axes, the last three the orientation's).
    pub fn is_pose(&self) -> bool {
        self.pose.is_some()
    }

    /// The network of the adaptive mode.
    pub fn network(&self) -> Option<&RbfNetwork> {
        match &self.mode {
            Mode::Adaptive { net, .. } => Some(net),
            Mode::Fixed { .. } => None,
        }
    }

    /// The signals forming `Z2`, in order (empty in a fixed mode).
    pub fn inputs(&self) -> &[OuterInput] {
        match &self.mode {
            Mode::Adaptive { inputs, .. } => inputs,
            Mode::Fixed { .. } => &[],
        }
    }

    /// Number of network weights, `N·s` (0 in a fixed mode).
    pub fn weight_len(&self) -> usize {
        self.network().map_or(0, |n| N * n.nodes())
    }

    /// Length of the state slice: `2N + weight_len`, `+ N` with `limits` (the impedance in use
    /// `B_r`), `+ 1` with `passivity` (the tank's level).
    pub fn state_len(&self) -> usize {
        2 * N
            + self.weight_len()
            + if self.limits.is_some() { N } else { 0 }
            + usize::from(self.tank.is_some())
    }

    /// Where `B_r` in use starts in the state (with `limits`).
    #[inline]
    fn b_index(&self) -> usize {
        2 * N + self.weight_len()
    }

    /// The range of the weights `Ŵ2` in the state.
    #[inline]
    fn weights(&self) -> std::ops::Range<usize> {
        2 * N..2 * N + self.weight_len()
    }

    /// The state's layout beyond the paper's: `(B_r in use, tank level)` indices, when present.
    pub fn layer_indices(&self) -> (Option<usize>, Option<usize>) {
        let b = self.limits.map(|_| self.b_index());
        let t = self.tank.map(|_| self.b_index() + N);
        (b, t)
    }

    /// The impedance the estimate asks for: `B̂_r` clamped into the projection's
    /// `[b_min, b_max]` when that guard is on (the `B_r` in use without limits, the target of
    /// the `B_r` state with them).
    #[inline]
    fn projected(&self, b_hat: f64) -> f64 {
        match self.guard {
            HurwitzGuard::Project { b_min, b_max } => b_hat.clamp(b_min, b_max),
            HurwitzGuard::Error => b_hat,
        }
    }

    /// The initial state `[x_b(0), ẋ_b(0), Ŵ2(0)]`. The paper does not state `x_b(0)`; the
    /// project's canonical choice is `x_m(0) = x_d(0)`, i.e. zeros (see `docs/reproduction.md`).
    pub fn initial_state(&self, x_b0: &[f64], x_b_dot0: &[f64]) -> Result<Vec<f64>, ConfigError> {
        let xb = config::finite_axis::<N>("x_b0_m", x_b0)?;
        let xbd = config::finite_axis::<N>("x_b_dot0_m_s", x_b_dot0)?;
        if self.pose == Some(PoseReference::Plan) {
            for (index, &value) in xb.iter().chain(xbd.iter()).enumerate() {
                if index % N >= 3 && value != 0.0 {
                    return Err(ConfigError::PlanOffset {
                        index: index % N,
                        value,
                    });
                }
            }
        }
        let mut v = Vec::with_capacity(self.state_len());
        v.extend(xb.iter());
        v.extend(xbd.iter());
        if let Mode::Adaptive { initial_weight, .. } = &self.mode {
            v.extend(std::iter::repeat_n(*initial_weight, self.weight_len()));
        }
        if let Some(l) = &self.limits {
            v.extend(l.initial_b.iter());
        }
        if let Some(t) = &self.tank {
            v.push(t.initial_j);
        }
        Ok(v)
    }

    /// Scratch buffers sized for this loop.
    pub fn workspace(&self) -> OuterWorkspace {
        AxesWorkspace::new(N, self.network())
    }

    /// Evaluate the reference model (2) and the impedance estimate (30) only. The result holds
    /// the force and the activations it was computed from (borrowing `ws` until it is dropped)
    /// and is the only way to the state updates ([`OuterEval::rates`], [`OuterEval::advance`]),
    /// so an update always belongs to the output before it.
    ///
    /// # Panics
    ///
    /// On a `state` or workspace of another size than this loop's (a programming error).
    #[track_caller]
    pub fn output<'a>(
        &'a self,
        t: f64,
        state: &[f64],
        s: &OuterSignals<N>,
        ws: &'a mut OuterWorkspace,
    ) -> Result<OuterEval<'a, N>, OuterFault> {
        self.assert_state("state", state.len());
        self.assert_workspace(ws);
        check_signals(t, s, state)?;
        let x_b = SVector::<f64, N>::from_column_slice(&state[..N]);
        let x_b_dot = SVector::<f64, N>::from_column_slice(&state[N..2 * N]);
        let mut x_m = s.x_d + x_b;
        let mut x_m_dot = s.x_d_dot + x_b_dot;
        let displaced = self
            .pose
            .map(|_| pose_reference(s, &x_b, &x_b_dot, &mut x_m, &mut x_m_dot));
        let (b_hat, k_r, b_r) = match &self.mode {
            Mode::Fixed { b_r, k_r } => (*b_r, *k_r, *b_r),
            Mode::Adaptive { net, slots, .. } => {
                let mut e1 = x_m - s.x;
                if let Some((_, e1_o)) = &displaced {
                    e1.fixed_rows_mut::<3>(3).copy_from(e1_o);
                }
                let e1_dot = x_m_dot - s.x_dot;
                // All axes at once, so that their network evaluations can overlap.
                let tables: [[f64; 8]; N] = std::array::from_fn(|j| {
                    [
                        e1[j], x_b[j], x_b_dot[j], e1_dot[j], s.f_h[j], 0.0, 0.0, 0.0,
                    ]
                });
                let b_hat = net
                    .dot_axes(slots, &tables, &state[self.weights()], ws)
                    // Every buffer's size was asserted above: cannot fail.
                    .expect("buffer sizes asserted");
                let b_hat = SVector::<f64, N>::from(b_hat);
                check_weights(t, state, b_hat.iter().all(|b| b.is_finite()))?;
                let (k_r, b_r) = self.impedance_of_estimate(t, state, &b_hat)?;
                (b_hat, k_r, b_r)
            }
        };
        let layer = self.layer_rates(state, &b_hat, &b_r, &x_b, &x_b_dot);
        let x_b_ddot = (s.f_h - b_r.component_mul(&x_b_dot) - k_r.component_mul(&x_b))
            .component_mul(&self.inv_m_r);
        let (x_b_ddot, x_m_ddot) = self.reference_acceleration(s, x_b_ddot, displaced.as_ref());
        // Finite signals and state can still overflow the reference model's acceleration (huge
        // but finite values): the reference trajectory must stay finite.
        // (`ẍ_d` is finite, so a finite `ẍ_m` means a finite `ẍ_b`; and `p − p` is 0 exactly
        // for a finite sum p: see the inner loop's check of its command.)
        let p = x_m_ddot.sum();
        #[allow(clippy::eq_op)] // deliberate: 0 for finite p, NaN for ±∞ and NaN
        if p - p != 0.0 {
            non_finite_acceleration(t, &x_b_ddot, &x_m_ddot)?;
        }
        Ok(OuterEval {
            ctrl: self,
            f_h: s.f_h,
            h: ws.activations(),
            out: OuterOutput {
                b_r,
                b_hat,
                k_r,
                x_b,
                x_b_dot,
                x_b_ddot,
                x_m,
                x_m_dot,
                x_m_ddot,
                b_r_rate: layer.b_rate,
                injected_w: layer.injected_w,
                tank_j: layer.tank_j,
                tank_rate_w: layer.tank_rate_w,
            },
        })
    }

    /// `(K_r, B_r)` in use from the estimate `B̂_r` of (30): `B̂_r` itself through the Hurwitz
    /// guard (a fault at `B̂_r ≤ 0`, or its projection), or with rate limits the impedance
    /// held in the state (the estimate being its target); `K_r = B_r²/(4 M_r)` from `B_r`, the
    /// critically damped form of (28)-(29).
    #[inline(always)]
    fn impedance_of_estimate(
        &self,
        t: f64,
        state: &[f64],
        b_hat: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, SVector<f64, N>), OuterFault> {
        let mut b_r = *b_hat;
        for j in 0..N {
            match self.guard {
                HurwitzGuard::Error => {
                    if !(b_hat[j] > 0.0) {
                        return Err(OuterFault::HurwitzLost {
                            t,
                            axis: j,
                            b_r: b_hat[j],
                        });
                    }
                }
                HurwitzGuard::Project { .. } => b_r[j] = self.projected(b_hat[j]),
            }
        }
        // With limits, the impedance in use is the state, and the (projected) estimate its
        // target.
        if let Some(i) = self.limits.map(|_| self.b_index()) {
            check_layer_state(t, state, i, N + usize::from(self.tank.is_some()))?;
            b_r = SVector::<f64, N>::from_column_slice(&state[i..i + N]);
        }
        let k_r = b_r.zip_map(&self.inv_4m_r, |b, i| b * b * i);
        // A tiny positive B̂_r (activations underflowing for inputs far outside the centres) can
        // square to K_r = 0, and (33) divides by K_r: treat it as lost.
        // (`0 < k < ∞` is written as `k > 0 && 1/k > 0`: the direct form gets folded into an
        // FP-class test that x86-64 lowers to ~25 integer instructions per axis.)
        for j in 0..N {
            if !(k_r[j] > 0.0 && 1.0 / k_r[j] > 0.0) {
                return Err(OuterFault::HurwitzLost {
                    t,
                    axis: j,
                    b_r: b_r[j],
                });
            }
        }
        Ok((k_r, b_r))
    }

    /// The rates of the layers beyond the paper (zero without them): `dB_r/dt` of the
    /// impedance in use toward its target (the estimate, clamped by the projection guard), rate
    /// limited, and faded out while the tank cannot pay for the power it injects; the tank's
    /// rate. docs/theory.md, "Smooth, bounded and passive impedance".
    #[inline]
    fn layer_rates(
        &self,
        state: &[f64],
        b_hat: &SVector<f64, N>,
        b_r: &SVector<f64, N>,
        x_b: &SVector<f64, N>,
        x_b_dot: &SVector<f64, N>,
    ) -> LayerRates<N> {
        let Some(l) = &self.limits else {
            return LayerRates::default();
        };
        let mut u = SVector::<f64, N>::zeros();
        let mut p = SVector::<f64, N>::zeros();
        for j in 0..N {
            let target = self.projected(b_hat[j]);
            let rho = l.b_rate.min(l.k_rate_2m[j] / b_r[j]);
            u[j] = ((target - b_r[j]) * l.inv_tau).clamp(-rho, rho);
            // ½ K̇_r x_b² with K̇_r = B_r Ḃ_r / (2 M_r).
            p[j] = b_r[j] * u[j] * x_b[j] * x_b[j] * self.inv_4m_r[j];
        }
        let (mut tank_j, mut tank_rate_w) = (0.0, 0.0);
        if let Some(tank) = &self.tank {
            let e = state[self.b_index() + N];
            let gate = ((e - tank.floor_j) / tank.band_j).clamp(0.0, 1.0);
            for j in 0..N {
                if p[j] > 0.0 {
                    u[j] *= gate;
                    p[j] *= gate;
                }
            }
            let stored = b_r.component_mul(x_b_dot).dot(x_b_dot)
                + p.iter().map(|&v| (-v).max(0.0)).sum::<f64>();
            let drawn: f64 = p.iter().map(|&v| v.max(0.0)).sum();
            let sigma = if e < tank.max_j { 1.0 } else { 0.0 };
            tank_j = e;
            tank_rate_w = sigma * stored - drawn;
        }
        LayerRates {
            b_rate: u,
            injected_w: p.iter().map(|&v| v.max(0.0)).sum(),
            tank_j,
            tank_rate_w,
        }
    }

    /// Evaluate the outer loop and write the state rates `[ẋ_b, ẍ_b, dŴ2/dt]` into `rate`
    /// (length [`Self::state_len`]). Allocation-free.
    ///
    /// With [`HurwitzGuard::Project`], a weight rate that would push `B̂_r` further outside
    /// `[b_min, b_max]` is projected onto the tangent of the bound (its component along `h2` is
    /// removed — all of it, since (33) is parallel to `h2`), so `B̂_r` does not move further out.
    #[track_caller]
    pub fn evaluate(
        &self,
        t: f64,
        state: &[f64],
        s: &OuterSignals<N>,
        ws: &mut OuterWorkspace,
        rate: &mut [f64],
    ) -> Result<OuterOutput<N>, OuterFault> {
        let ev = self.output(t, state, s, ws)?;
        ev.rates(rate);
        Ok(ev.into_output())
    }

    /// `(ẍ_b, ẍ_m)` from the model's `ẍ_b`: on a pose task `ξ̈_b` held at zero under
    /// `reference = "plan"`, and the rotational rows of `ẍ_m` the reference's `ω̇_m`.
    #[inline]
    fn reference_acceleration(
        &self,
        s: &OuterSignals<N>,
        mut x_b_ddot: SVector<f64, N>,
        displaced: Option<&(Displaced, Vector3<f64>)>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        if self.pose == Some(PoseReference::Plan) {
            // The reference orientation is the plan: ξ_b stays at its zero start.
            x_b_ddot.fixed_rows_mut::<3>(3).fill(0.0);
        }
        let mut x_m_ddot = s.x_d_ddot + x_b_ddot;
        if let Some((d, _)) = displaced {
            let o = d.omega_dot(&rows3(&x_b_ddot), &rows3(&s.x_d_ddot));
            x_m_ddot.fixed_rows_mut::<3>(3).copy_from(&o);
        }
        (x_b_ddot, x_m_ddot)
    }

    /// The scalar factor of (33) per axis, `dŴ2j/dt = g_j h2,j` with
    /// `g_j = η_j(−r1 f_H,j ẋ_b,j + r2 e2,j ẋ_b,j / K_r,j)` and `K_r` the current estimate.
    /// Because the rate is parallel to `h2,j`, the projection of [`HurwitzGuard::Project`]
    /// (removing the rate's component along `h2,j` when it would push `B̂_r,j = Ŵ2jᵀh2,j`
    /// further outside `[b_min, b_max]`) sets `g_j` to zero.
    #[inline]
    fn weight_gains(&self, out: &OuterOutput<N>, f_h: &SVector<f64, N>) -> SVector<f64, N> {
        let Mode::Adaptive { r1, r2, eta, .. } = &self.mode else {
            return SVector::zeros();
        };
        let mut g = SVector::<f64, N>::zeros();
        for j in 0..N {
            let gj = eta[j]
                * (-r1[j] * f_h[j] * out.x_b_dot[j]
                    + r2[j] * out.x_b[j] * out.x_b_dot[j] / out.k_r[j]);
            // dB̂/dt = g_j ‖h‖², so its sign is the sign of g_j.
            let outward = match self.guard {
                HurwitzGuard::Project { b_min, b_max } => {
                    (out.b_hat[j] >= b_max && gj > 0.0) || (out.b_hat[j] <= b_min && gj < 0.0)
                }
                HurwitzGuard::Error => false,
            };
            g[j] = if outward { 0.0 } else { gj };
        }
        g
    }

    /// A workspace is this loop's size (made by [`Self::workspace`] of this loop or of one of
    /// the same shape).
    #[inline]
    #[track_caller]
    fn assert_workspace(&self, ws: &OuterWorkspace) {
        ws.assert_fits(N, self.network(), "ImpedanceLoop");
    }
}

/// The reference model and impedance at one instant ([`ImpedanceLoop::output`]): the output,
/// the measured force and the activations (borrowed) it was computed from. The state updates are
/// methods of this value, so they can only follow the output they belong to; it dereferences to
/// the [`OuterOutput`].
#[derive(Debug)]
#[must_use = "the output holds the reference trajectory; drop it only after reading it"]
pub struct OuterEval<'a, const N: usize> {
    ctrl: &'a ImpedanceLoop<N>,
    /// The measured force of the output: (33) needs it.
    f_h: SVector<f64, N>,
    h: &'a [f64],
    out: OuterOutput<N>,
}

/// The outer loop in the workspace's step protocol: its state is `[x_b, ẋ_b, Ŵ2, …]`
/// ([`ImpedanceLoop::state_len`] values), its output the reference model's and the impedance;
/// [`ControlLoop::step`] is the sampled-data step (the output, then the Euler update).
impl<const N: usize> ControlLoop for ImpedanceLoop<N> {
    type Signals = OuterSignals<N>;
    type Workspace = OuterWorkspace;
    type Output = OuterOutput<N>;
    type Fault = OuterFault;
    type Eval<'a> = OuterEval<'a, N>;
    const NAME: &'static str = "ImpedanceLoop";

    fn state_len(&self) -> usize {
        ImpedanceLoop::state_len(self)
    }

    #[track_caller]
    fn output<'a>(
        &'a self,
        t: f64,
        state: &[f64],
        s: &OuterSignals<N>,
        ws: &'a mut OuterWorkspace,
    ) -> Result<OuterEval<'a, N>, OuterFault> {
        ImpedanceLoop::output(self, t, state, s, ws)
    }
}

impl<const N: usize> Evaluation for OuterEval<'_, N> {
    type Output = OuterOutput<N>;

    fn output(&self) -> OuterOutput<N> {
        self.out
    }

    #[track_caller]
    fn advance(self, state: &mut [f64], period: Period) {
        OuterEval::advance(self, state, period)
    }
}

impl<const N: usize> std::ops::Deref for OuterEval<'_, N> {
    type Target = OuterOutput<N>;

    fn deref(&self) -> &OuterOutput<N> {
        &self.out
    }
}

impl<const N: usize> OuterEval<'_, N> {
    /// The output: the impedance and the reference trajectory.
    pub fn into_output(self) -> OuterOutput<N> {
        self.out
    }

    /// The state rates `[ẋ_b, ẍ_b, dŴ2/dt]` into `rate` (length
    /// [`ImpedanceLoop::state_len`]). Allocation-free.
    ///
    /// With [`HurwitzGuard::Project`], a weight rate that would push `B̂_r` further outside
    /// `[b_min, b_max]` is projected onto the tangent of the bound (its component along `h2` is
    /// removed — all of it, since (33) is parallel to `h2`), so `B̂_r` does not move further out.
    ///
    /// # Panics
    ///
    /// On a `rate` of another length than [`ImpedanceLoop::state_len`].
    #[inline]
    #[track_caller]
    pub fn rates(&self, rate: &mut [f64]) {
        let (c, out) = (self.ctrl, &self.out);
        c.assert_state("rate", rate.len());
        rate[..N].copy_from_slice(out.x_b_dot.as_slice());
        rate[N..2 * N].copy_from_slice(out.x_b_ddot.as_slice());
        if let Some(net) = c.network() {
            let sn = net.nodes();
            let g = c.weight_gains(out, &self.f_h);
            for j in 0..N {
                let h = &self.h[j * sn..(j + 1) * sn];
                let r = &mut rate[2 * N + j * sn..2 * N + (j + 1) * sn];
                for (ri, &hi) in r.iter_mut().zip(h) {
                    *ri = g[j] * hi;
                }
            }
        }
        let (b, tank) = c.layer_indices();
        if let Some(i) = b {
            rate[i..i + N].copy_from_slice(out.b_r_rate.as_slice());
        }
        if let Some(i) = tank {
            rate[i] = out.tank_rate_w;
        }
    }

    /// The forward-Euler update of the `state` the output was computed with over the
    /// controller period, consuming the evaluation (read the output first). Allocation-free.
    ///
    /// # Panics
    ///
    /// On a `state` of another length than [`ImpedanceLoop::state_len`].
    #[inline]
    #[track_caller]
    pub fn advance(self, state: &mut [f64], period: Period) {
        let (c, out) = (self.ctrl, &self.out);
        c.assert_state("state", state.len());
        let dt = period.seconds();
        for j in 0..N {
            state[j] += dt * out.x_b_dot[j];
            state[N + j] += dt * out.x_b_ddot[j];
        }
        if let Some(net) = c.network() {
            let sn = net.nodes();
            let g = c.weight_gains(out, &self.f_h);
            for j in 0..N {
                let gj = dt * g[j];
                let h = &self.h[j * sn..(j + 1) * sn];
                for (w, &hi) in state[2 * N + j * sn..2 * N + (j + 1) * sn]
                    .iter_mut()
                    .zip(h)
                {
                    *w += gj * hi;
                }
            }
        }
        self.advance_layers(state, dt);
    }

    /// The Euler step of the layers beyond the paper: `B_r` moves toward its target by at most
    /// the gap (a step longer than the tracking time does not overshoot), and the tank never
    /// falls below its floor (the stiffening is scaled down to what the tank holds above it).
    #[inline]
    fn advance_layers(&self, state: &mut [f64], dt: f64) {
        let (c, out) = (self.ctrl, &self.out);
        let (Some(bi), tank) = c.layer_indices() else {
            return;
        };
        let mut u = out.b_r_rate;
        if let (Some(ti), Some(t)) = (tank, c.tank) {
            let e = state[ti];
            let drawn = out.injected_w;
            let gain = out.tank_rate_w + drawn;
            let allowed = ((e - t.floor_j) / dt + gain).max(0.0);
            let mut e_next = e + dt * out.tank_rate_w;
            if drawn > allowed {
                let scale = allowed / drawn;
                for j in 0..N {
                    // Stiffening with a deflection: the axes that draw from the tank.
                    if u[j] > 0.0 && out.x_b[j] != 0.0 {
                        u[j] *= scale;
                    }
                }
                e_next = (e + dt * (gain - scale * drawn)).max(t.floor_j);
            }
            // Storage stops at the top: a step from below it does not carry the level past it.
            state[ti] = if e_next > t.max_j && e <= t.max_j {
                t.max_j
            } else {
                e_next
            };
        }
        for j in 0..N {
            let gap = c.projected(out.b_hat[j]) - state[bi + j];
            let step = dt * u[j];
            state[bi + j] += if step.abs() > gap.abs() && step * gap > 0.0 {
                gap
            } else {
                step
            };
        }
    }
}

/// Why [`ImpedanceLoop::fixed_at_start`] could not build the loop.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StartError {
    /// The configuration or the start's values are out of range.
    #[error("the configuration")]
    Config(#[from] ConfigError),
    /// The network's impedance at the start could not be evaluated.
    #[error("freezing the impedance at the start")]
    Fault(#[from] OuterFault),
}

/// The roots of `M_r s² + B_r s + K_r` (28) for one axis, as `(re, im)` pairs. With the
/// parametrisation `K_r = B_r²/(4M_r)` both roots equal `−B_r/(2M_r)`.
pub fn reference_poles(m_r: f64, b_r: f64, k_r: f64) -> [(f64, f64); 2] {
    let disc = b_r * b_r - 4.0 * m_r * k_r;
    let re = -b_r / (2.0 * m_r);
    if disc >= 0.0 {
        // Numerically stable real roots.
        let q = -0.5 * (b_r + disc.sqrt());
        if q == 0.0 {
            return [(0.0, 0.0), (0.0, 0.0)];
        }
        let r1 = q / m_r;
        let r2 = k_r / q;
        [(r1, 0.0), (r2, 0.0)]
    } else {
        let im = (-disc).sqrt() / (2.0 * m_r);
        [(re, im), (re, -im)]
    }
}

/// The fault for a reference acceleration with a non-finite component, if it has one
/// (`x_b_ddot` first, the reference model's own; then `x_m_ddot = ẍ_d + ẍ_b`).
#[cold]
#[inline(never)]
fn non_finite_acceleration<const N: usize>(
    t: f64,
    x_b_ddot: &SVector<f64, N>,
    x_m_ddot: &SVector<f64, N>,
) -> Result<(), OuterFault> {
    for (signal, v) in [("x_b_ddot", x_b_ddot), ("x_m_ddot", x_m_ddot)] {
        if let Some((index, &value)) = v.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(OuterFault::NonFinite {
                t,
                signal,
                index,
                value,
            });
        }
    }
    Ok(())
}

fn check_signals<const N: usize>(
    t: f64,
    s: &OuterSignals<N>,
    state: &[f64],
) -> Result<(), OuterFault> {
    // Fast path: a finite sum means every term is finite (NaN and ±∞ propagate); only a
    // non-finite sum — a bad value or a harmless overflow — scans the terms one by one.
    let probe = s.x + s.x_dot + s.x_d + s.x_d_dot + s.x_d_ddot + s.f_h;
    let state_probe = state.iter().take(2 * N).fold(0.0, |a, v| a + v);
    if probe.iter().all(|v| v.is_finite()) && state_probe.is_finite() {
        return Ok(());
    }
    if let Some((signal, index, value)) = s.first_non_finite() {
        return Err(OuterFault::NonFinite {
            t,
            signal,
            index,
            value,
        });
    }
    // The reference-model state is checked here; the weights through B̂_r (a non-finite weight
    // makes its axis' estimate non-finite), see `check_weights`.
    for (index, &value) in state.iter().enumerate().take(2 * N) {
        if !value.is_finite() {
            return Err(OuterFault::NonFinite {
                t,
                signal: "state",
                index,
                value,
            });
        }
    }
    Ok(())
}

/// The rates of the layers beyond the paper at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LayerRates<const N: usize> {
    b_rate: SVector<f64, N>,
    injected_w: f64,
    tank_j: f64,
    tank_rate_w: f64,
}

impl<const N: usize> Default for LayerRates<N> {
    fn default() -> Self {
        Self {
            b_rate: SVector::zeros(),
            injected_w: 0.0,
            tank_j: 0.0,
            tank_rate_w: 0.0,
        }
    }
}

/// The layers' state (`B_r` in use, the tank) is finite.
#[inline]
fn check_layer_state(t: f64, state: &[f64], from: usize, len: usize) -> Result<(), OuterFault> {
    match state[from..from + len]
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
    {
        Some((i, &value)) => Err(OuterFault::NonFinite {
            t,
            signal: "state",
            index: from + i,
            value,
        }),
        None => Ok(()),
    }
}

fn check_weights(t: f64, state: &[f64], b_hat_finite: bool) -> Result<(), OuterFault> {
    if b_hat_finite {
        return Ok(());
    }
    match state.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, &value)) => Err(OuterFault::NonFinite {
            t,
            signal: "state",
            index,
            value,
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests;
