//! The paper's two loops in cascade — Algorithm 1 — as one sampled-data controller, for a real
//! robot's control loop.
//!
//! The outer loop ([`ImpedanceLoop`]: the reference model (2) with the impedance adaptation
//! (28)-(34)) produces the reference trajectory `x_m, ẋ_m, ẍ_m`; the inner loop
//! ([`InnerLoop`]: the law (14)/(24) with the weight law (16)) makes the unknown robot track it.
//! [`Cascade`] holds both, immutable, and steps them every [`Period`] on the measurements; the
//! state is a [`CascadeState`] passed as `&mut`. This crate depends on the two controller crates
//! only (no robot model, no simulator): the controllers do not know the robot. It re-exports
//! everything its API needs (the loops, their configurations, signals, outputs and faults, and
//! `nalgebra`), so it is the one dependency a robot's control loop needs.
//!
//! # Signals and units
//!
//! Every sample takes [`OuterSignals`], task-space vectors of `N` axes in SI units:
//!
//! | field | what | unit |
//! |---|---|---|
//! | `x`, `x_dot` | the measured end-effector position and velocity | m, m/s |
//! | `x_d`, `x_d_dot`, `x_d_ddot` | the plan (the human's intended motion) and its derivatives | m, m/s, m/s² |
//! | `f_h` | the measured interaction force of the human on the robot | N |
//!
//! The command is the inner output's `tau`, a task-space force (N); on a redundant or joint-space
//! robot, map it to torques with `Jᵀ`. The reference model's state is the **offset**
//! `x_b = x_m − x_d` from the plan, not a position: [`Cascade::initial_state`] takes `x_b(0)` and
//! `ẋ_b(0)` (zeros start the reference on the plan, the paper's choice).
//!
//! # A 1 kHz loop
//!
//! Against a toy plant (a point mass of 2 kg the command pushes, held by the human's spring), the
//! whole loop of a robot's controller:
//!
//! ```
//! use hri_cascade::nalgebra::Vector2;
//! use hri_cascade::{Cascade, ImpedanceConfig, ImpedanceLoop, InnerLoop, InnerLoopConfig};
//! use hri_cascade::{OuterSignals, Period};
//!
//! const DT: Period = Period::constant(1e-3); // 1 kHz
//! let cascade = Cascade::<2>::new(
//!     ImpedanceLoop::new(&ImpedanceConfig::paper_adaptive())?,
//!     InnerLoop::new(&InnerLoopConfig::paper())?,
//!     DT,
//! );
//! let mut state = cascade.initial_state(&[0.0, 0.0], &[0.0, 0.0])?; // x_m(0) = x_d(0)
//! // The toy robot: a 2 kg point mass, starting on the plan.
//! let (mass, mut x, mut v) = (2.0, Vector2::new(1.5, 1.0), Vector2::zeros());
//! for k in 0..2000 {
//!     let t = k as f64 * DT.seconds();
//!     let x_d = Vector2::new(1.0 + 0.5 * t.cos(), 1.0 + 0.5 * t.sin()); // the paper's circle
//!     let x_d_dot = Vector2::new(-0.5 * t.sin(), 0.5 * t.cos());
//!     let f_h = 50.0 * (x_d - x); // the human pulls towards the plan
//!     let s = OuterSignals { x, x_dot: v, x_d, x_d_dot, x_d_ddot: -(x_d - Vector2::new(1.0, 1.0)), f_h };
//!     let (_, inner) = cascade.step(t, &s, &mut state)?; // the command first, updates after
//!     // The robot moves under the command and the human's force for one period.
//!     let a = (inner.tau + f_h) / mass;
//!     v += a * DT.seconds();
//!     x += v * DT.seconds();
//! }
//! assert!(x.iter().all(|v| v.is_finite()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The simulation of the same scheme — plant, human, both loops integrated together or sampled —
//! is `hri-scenarios`, which uses this crate for its cascade.

pub use hri_blf::Period;
pub use hri_blf::{
    ControlLaw, InnerFault, InnerLoop, InnerLoopConfig, InnerOutput, InnerSignals, InnerWorkspace,
};
pub use hri_blf::{ControlLoop, Evaluation};
pub use hri_impedance::{
    EnergyTank, HurwitzGuard, ImpedanceConfig, ImpedanceLimits, ImpedanceLoop, ImpedanceMode,
    OuterFault, OuterOutput, OuterSignals, OuterWorkspace,
};
/// The linear algebra of the signals (`nalgebra::Vector2` and friends), the version this crate
/// is built with.
pub use nalgebra;

/// A real-time fault of the cascade: which loop failed, with its time and value.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CascadeFault {
    /// The outer loop faulted (Hurwitz lost, non-finite signal, ...).
    #[error("outer loop: {0}")]
    Outer(OuterFault),
    /// The inner loop faulted (barrier reached, non-finite signal, ...).
    #[error("inner loop: {0}")]
    Inner(InnerFault),
}

/// The inner loop's signals at one instant from the outer loop's: the same measurements and
/// plan, with the reference trajectory `x_m, ẋ_m, ẍ_m` the outer loop produced from (2) — the
/// cascade of Algorithm 1 (outer loop first, then the inner loop tracks its output).
#[inline]
pub fn inner_signals<const N: usize>(s: &OuterSignals<N>, oo: &OuterOutput<N>) -> InnerSignals<N> {
    InnerSignals {
        x: s.x,
        x_dot: s.x_dot,
        x_d: s.x_d,
        x_m: oo.x_m,
        x_m_dot: oo.x_m_dot,
        x_m_ddot: oo.x_m_ddot,
        f_h: s.f_h,
    }
}

/// Both loops of the scheme in cascade — the outer loop's reference model (2) with the impedance
/// adaptation (28)-(34) produces `x_m, ẋ_m, ẍ_m`, which the inner loop's law (14)/(24) tracks with
/// the weight law (16) — advanced by forward Euler over a fixed sample period (Algorithm 1).
///
/// [`Cascade::step`] computes what the command needs first (the outer loop's output, then the
/// inner loop's) and only then advances both loops' states, which nothing in the command waits
/// for: the same numbers as [`ImpedanceLoop::step`] followed by [`InnerLoop::step`], in about
/// three quarters of the time on the development machine (docs/benchmarks.md), and a step that
/// faults leaves the whole state as it was (with two separate steps, an inner fault would come
/// after the outer loop had advanced).
///
/// Parameters are immutable (`&self`); the state is a [`CascadeState`] passed as `&mut`.
///
/// # Example
///
/// ```
/// use hri_cascade::nalgebra::Vector2;
/// use hri_cascade::{Cascade, ImpedanceConfig, ImpedanceLoop, InnerLoop, InnerLoopConfig};
/// use hri_cascade::{OuterSignals, Period};
///
/// let cascade = Cascade::<2>::new(
///     ImpedanceLoop::new(&ImpedanceConfig::paper_adaptive())?,
///     InnerLoop::new(&InnerLoopConfig::paper())?,
///     Period::new(1e-3)?,
/// );
/// let mut state = cascade.initial_state(&[0.0, 0.0], &[0.0, 0.0])?;
/// // One sample: the measured position, velocity and force, and the plan x_d with derivatives.
/// let s = OuterSignals {
///     x: Vector2::new(1.1, 0.6),
///     x_dot: Vector2::zeros(),
///     x_d: Vector2::new(1.1, 0.6),
///     x_d_dot: Vector2::new(0.0, 0.1),
///     x_d_ddot: Vector2::zeros(),
///     f_h: Vector2::new(1.0, -0.5),
/// };
/// let (outer, inner) = cascade.step(0.0, &s, &mut state)?;
/// assert!(inner.tau.iter().all(|v| v.is_finite()));
/// assert!(outer.b_r.iter().all(|&b| b > 0.0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Cascade<const N: usize> {
    outer: ImpedanceLoop<N>,
    inner: InnerLoop<N>,
    period: Period,
}

/// The state of a [`Cascade`]: the outer loop's `[x_b, ẋ_b, Ŵ2]`, the inner loop's `Ŵ1`, and the
/// loops' scratch buffers (sized once, so that a step allocates nothing).
/// Its sizes are fixed when it is made ([`Cascade::initial_state`]): the states are reachable as
/// slices, which can be read and changed but not resized.
#[derive(Debug, Clone)]
pub struct CascadeState {
    outer: Vec<f64>,
    w1: Vec<f64>,
    ows: OuterWorkspace,
    iws: InnerWorkspace,
}

impl CascadeState {
    /// `[x_b, ẋ_b, Ŵ2]` ([`ImpedanceLoop::state_len`] values).
    pub fn outer(&self) -> &[f64] {
        &self.outer
    }

    /// `[x_b, ẋ_b, Ŵ2]`, to change in place (to restore a saved state, say).
    pub fn outer_mut(&mut self) -> &mut [f64] {
        &mut self.outer
    }

    /// `Ŵ1`, axis-major ([`InnerLoop::weight_len`] values).
    pub fn w1(&self) -> &[f64] {
        &self.w1
    }

    /// `Ŵ1`, to change in place.
    pub fn w1_mut(&mut self) -> &mut [f64] {
        &mut self.w1
    }
}

impl<const N: usize> Cascade<N> {
    /// The two loops, stepped every `period`.
    pub fn new(outer: ImpedanceLoop<N>, inner: InnerLoop<N>, period: Period) -> Self {
        Self {
            outer,
            inner,
            period,
        }
    }

    /// The outer loop.
    pub fn outer(&self) -> &ImpedanceLoop<N> {
        &self.outer
    }

    /// The inner loop.
    pub fn inner(&self) -> &InnerLoop<N> {
        &self.inner
    }

    /// The sample period.
    pub fn period(&self) -> Period {
        self.period
    }

    /// The state at the start: the reference model at the offset `x_b(0) = x_m(0) − x_d(0)` (m)
    /// and `ẋ_b(0)` (m/s) — not the robot's position: zeros start the reference on the plan —,
    /// both networks at their configured initial weights, and the loops' workspaces.
    pub fn initial_state(
        &self,
        x_b0: &[f64],
        x_b_dot0: &[f64],
    ) -> Result<CascadeState, hri_impedance::ConfigError> {
        Ok(CascadeState {
            outer: self.outer.initial_state(x_b0, x_b_dot0)?,
            w1: self.inner.initial_weights(),
            ows: self.outer.workspace(),
            iws: self.inner.workspace(),
        })
    }

    /// One sample at time `t` with the measured signals `s`: both loops' outputs (the command is
    /// `.1.tau`), then both states advanced by one period. Allocation-free. On a fault (a
    /// non-finite signal, the barrier reached, the Hurwitz condition lost) the state is
    /// untouched.
    ///
    /// # Panics
    ///
    /// On a state made by another cascade of other sizes (a programming error).
    #[inline]
    #[track_caller]
    pub fn step(
        &self,
        t: f64,
        s: &OuterSignals<N>,
        st: &mut CascadeState,
    ) -> Result<(OuterOutput<N>, InnerOutput<N>), CascadeFault> {
        self.step_with(t, s, st, |_| nalgebra::SVector::zeros())
    }

    /// [`Self::step`] for an actuator that may not deliver the command in full (beyond the
    /// paper): after both outputs, `actuate` gets the inner loop's output (the command is
    /// `.tau`), sends it and returns the shortfall per task axis, `τ − (force delivered)`, 0
    /// where delivered; the held axes are then marked saturated in the returned output and the
    /// inner loop's weights are kept from winding up on them
    /// ([`hri_blf::InnerEval::hold`]) before both updates. Allocation-free when `actuate` is.
    ///
    /// # Panics
    ///
    /// On a state made by another cascade of other sizes (a programming error).
    #[inline]
    #[track_caller]
    pub fn step_with(
        &self,
        t: f64,
        s: &OuterSignals<N>,
        st: &mut CascadeState,
        actuate: impl FnOnce(&InnerOutput<N>) -> nalgebra::SVector<f64, N>,
    ) -> Result<(OuterOutput<N>, InnerOutput<N>), CascadeFault> {
        self.step_over(t, self.period, s, st, actuate)
    }

    /// [`Self::step_with`] with both states advanced over `interval` instead of the configured
    /// period (**beyond the paper**, whose samples come at a fixed rate): the interval a robot's
    /// loop measured since its last sample, so that a loop run at another rate than the
    /// scenario's, or one that lost a sample, integrates the time that passed
    /// ([`Supervised`] does, bounded by its gap limit). Allocation-free when `actuate` is.
    ///
    /// # Panics
    ///
    /// On a state made by another cascade of other sizes (a programming error).
    #[inline]
    #[track_caller]
    pub fn step_over(
        &self,
        t: f64,
        interval: Period,
        s: &OuterSignals<N>,
        st: &mut CascadeState,
        actuate: impl FnOnce(&InnerOutput<N>) -> nalgebra::SVector<f64, N>,
    ) -> Result<(OuterOutput<N>, InnerOutput<N>), CascadeFault> {
        let oe = self
            .outer
            .output(t, &st.outer, s, &mut st.ows)
            .map_err(CascadeFault::Outer)?;
        let mut ie = self
            .inner
            .output(t, &st.w1, &inner_signals(s, &oe), &mut st.iws)
            .map_err(CascadeFault::Inner)?;
        // Both outputs first (the command is ready), then both updates.
        let shortfall = actuate(&ie);
        ie.hold(&shortfall);
        let (oo, io) = (*oe, *ie);
        oe.advance(&mut st.outer, interval);
        ie.advance(&mut st.w1, interval);
        Ok((oo, io))
    }
}

mod watchdog;
pub use watchdog::{
    Command, NOMINAL_SLACK, SafeAction, Supervised, SupervisedState, WatchdogConfig, WatchdogFault,
    WatchdogMemory,
};
