//! The closed loop: plant + human + inner loop + outer loop, meeting only through measured
//! signals (`x`, `ẋ`, `f_H`, `t`, and the planned `x_d` with its derivatives).

use crate::config::{DisturbanceConfig, TrajectoryConfig};
use crate::metrics::Tracker;
use crate::trajectory::{Desired, Noise};
use hri_blf::{InnerFault, InnerLoop, InnerWorkspace};
pub use hri_cascade::inner_signals;
use hri_human::{HumanLimb, HumanSignals};
use hri_impedance::{ImpedanceLoop, OuterFault, OuterSignals, OuterWorkspace, Period};
use hri_manipulator::{KinematicsError, Manipulator};
use hri_sim::{OdeSystem, Recorder, SampledSystem};
use nalgebra::{SVector, Vector2};

/// A real-time fault of the closed loop: which part failed, with its time and value.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LoopFault {
    /// The inner loop faulted (barrier reached, non-finite signal, ...).
    #[error("inner loop: {0}")]
    Inner(InnerFault),
    /// The outer loop faulted (Hurwitz lost, ...).
    #[error("outer loop: {0}")]
    Outer(OuterFault),
    /// The sampled controller faulted in a way neither loop names alone.
    #[error("controller: {0}")]
    Cascade(hri_cascade::CascadeFault),
    /// A joint crossed its position limit.
    #[error("plant: {0}")]
    JointLimit(crate::plant::JointLimitFault),
    /// The plant faulted (singular Jacobian, ...).
    #[error("t = {t} s: plant: {err}")]
    Plant {
        /// Time (s).
        t: f64,
        /// The kinematic fault.
        err: KinematicsError,
    },
}

/// The names of the channels every scenario records, as constants: a misspelt channel is a
/// compile error, not an empty column.
pub mod channel {
    /// Time (s).
    pub const T: &str = "t";
    /// End-effector position `x`, axis 1 (m).
    pub const X1: &str = "x1";
    /// End-effector position `x`, axis 2 (m).
    pub const X2: &str = "x2";
    /// End-effector velocity `ẋ`, axis 1 (m/s).
    pub const X_DOT1: &str = "x_dot1";
    /// End-effector velocity `ẋ`, axis 2 (m/s).
    pub const X_DOT2: &str = "x_dot2";
    /// Desired position `x_d`, axis 1 (m).
    pub const X_D1: &str = "x_d1";
    /// Desired position `x_d`, axis 2 (m).
    pub const X_D2: &str = "x_d2";
    /// Desired velocity `ẋ_d`, axis 1 (m/s).
    pub const X_D_DOT1: &str = "x_d_dot1";
    /// Desired velocity `ẋ_d`, axis 2 (m/s).
    pub const X_D_DOT2: &str = "x_d_dot2";
    /// Reference-model position `x_m`, axis 1 (m).
    pub const X_M1: &str = "x_m1";
    /// Reference-model position `x_m`, axis 2 (m).
    pub const X_M2: &str = "x_m2";
    /// Reference-model velocity `ẋ_m`, axis 1 (m/s).
    pub const X_M_DOT1: &str = "x_m_dot1";
    /// Reference-model velocity `ẋ_m`, axis 2 (m/s).
    pub const X_M_DOT2: &str = "x_m_dot2";
    /// Model-following error `e1 = x_m − x`, axis 1 (m).
    pub const E1_1: &str = "e1_1";
    /// Model-following error `e1`, axis 2 (m).
    pub const E1_2: &str = "e1_2";
    /// `‖e1‖` (m).
    pub const E1_NORM: &str = "e1_norm";
    /// Velocity error `e2`, axis 1 (m).
    pub const E2_1: &str = "e2_1";
    /// Velocity error `e2`, axis 2 (m).
    pub const E2_2: &str = "e2_2";
    /// Human force `f_H`, axis 1 (N).
    pub const F_H1: &str = "f_h1";
    /// Human force `f_H`, axis 2 (N).
    pub const F_H2: &str = "f_h2";
    /// `‖f_H‖` (N).
    pub const F_H_NORM: &str = "f_h_norm";
    /// Command `τ`, axis 1 (N).
    pub const TAU1: &str = "tau1";
    /// Command `τ`, axis 2 (N).
    pub const TAU2: &str = "tau2";
    /// Damping `B_r`, axis 1 (N*s/(m*kg)).
    pub const B_R1: &str = "b_r1";
    /// Damping `B_r`, axis 2 (N*s/(m*kg)).
    pub const B_R2: &str = "b_r2";
    /// Stiffness `K_r`, axis 1 (N/(m*kg)).
    pub const K_R1: &str = "k_r1";
    /// Stiffness `K_r`, axis 2 (N/(m*kg)).
    pub const K_R2: &str = "k_r2";
    /// Barrier margin `κ_e − ‖e1‖` (m).
    pub const BARRIER_MARGIN: &str = "barrier_margin";
    /// The running cost `C = ∫‖f_H‖² dt` (N^2*s).
    pub const COST_C: &str = "cost_c";
    /// `‖Ŵ1‖` (1).
    pub const W1_NORM: &str = "w1_norm";
    /// `‖Ŵ2‖` (1).
    pub const W2_NORM: &str = "w2_norm";
    /// 1 while the inner loop's command limit holds axis 1's command, else 0 (beyond the paper).
    pub const SATURATED1: &str = "saturated1";
    /// 1 while the command limit holds axis 2's command, else 0 (beyond the paper).
    pub const SATURATED2: &str = "saturated2";
    /// The energy tank's level, 0 without `outer.passivity` (J; beyond the paper).
    pub const TANK_J: &str = "tank_j";
}

/// The channels every scenario records, `(name, unit)`, in the trace's column order.
pub const CHANNELS: &[(&str, &str)] = &[
    (channel::T, "s"),
    (channel::X1, "m"),
    (channel::X2, "m"),
    (channel::X_DOT1, "m/s"),
    (channel::X_DOT2, "m/s"),
    (channel::X_D1, "m"),
    (channel::X_D2, "m"),
    (channel::X_D_DOT1, "m/s"),
    (channel::X_D_DOT2, "m/s"),
    (channel::X_M1, "m"),
    (channel::X_M2, "m"),
    (channel::X_M_DOT1, "m/s"),
    (channel::X_M_DOT2, "m/s"),
    (channel::E1_1, "m"),
    (channel::E1_2, "m"),
    (channel::E1_NORM, "m"),
    (channel::E2_1, "m"),
    (channel::E2_2, "m"),
    (channel::F_H1, "N"),
    (channel::F_H2, "N"),
    (channel::F_H_NORM, "N"),
    (channel::TAU1, "N"),
    (channel::TAU2, "N"),
    (channel::B_R1, "N*s/(m*kg)"),
    (channel::B_R2, "N*s/(m*kg)"),
    (channel::K_R1, "N/(m*kg)"),
    (channel::K_R2, "N/(m*kg)"),
    (channel::BARRIER_MARGIN, "m"),
    (channel::COST_C, "N^2*s"),
    (channel::W1_NORM, "1"),
    (channel::W2_NORM, "1"),
    (channel::SATURATED1, "1"),
    (channel::SATURATED2, "1"),
    (channel::TANK_J, "J"),
];

/// Everything observable at one instant (true plant values, and the controller's outputs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Snapshot<const M: usize = 2> {
    /// Time (s).
    pub t: f64,
    /// True position (m).
    pub x: SVector<f64, M>,
    /// True velocity (m/s).
    pub x_dot: SVector<f64, M>,
    /// Desired position (m).
    pub x_d: SVector<f64, M>,
    /// Desired velocity (m/s).
    pub x_d_dot: SVector<f64, M>,
    /// Reference position (m).
    pub x_m: SVector<f64, M>,
    /// Reference velocity (m/s).
    pub x_m_dot: SVector<f64, M>,
    /// `e1 = x_m − x` as the controller sees it (m).
    pub e1: SVector<f64, M>,
    /// `e2 = x_m − x_d` (m).
    pub e2: SVector<f64, M>,
    /// `ė1` as the controller sees it (m/s).
    pub e1_dot: SVector<f64, M>,
    /// `e_s = ė1 + K1 e1` (m/s).
    pub es: SVector<f64, M>,
    /// `ẋ_r` (m/s).
    pub xr_dot: SVector<f64, M>,
    /// `ẍ_r` (m/s²).
    pub xr_ddot: SVector<f64, M>,
    /// True interaction force (N).
    pub f_h: SVector<f64, M>,
    /// Applied Cartesian command after saturation (N).
    pub tau: SVector<f64, M>,
    /// Damping in use.
    pub b_r: SVector<f64, M>,
    /// Stiffness in use.
    pub k_r: SVector<f64, M>,
    /// `κ_e − ‖e1‖` (m).
    pub barrier_margin: f64,
    /// The axes on which the inner loop's command limit is active.
    #[serde(with = "crate::arrays")]
    pub saturated: [bool; M],
    /// The energy tank's level (J); 0 without `outer.passivity`.
    pub tank_j: f64,
}

impl<const M: usize> Default for Snapshot<M> {
    fn default() -> Self {
        let z = SVector::zeros();
        Self {
            t: 0.0,
            x: z,
            x_dot: z,
            x_d: z,
            x_d_dot: z,
            x_m: z,
            x_m_dot: z,
            e1: z,
            e2: z,
            e1_dot: z,
            es: z,
            xr_dot: z,
            xr_ddot: z,
            f_h: z,
            tau: z,
            b_r: z,
            k_r: z,
            barrier_margin: 0.0,
            saturated: [false; M],
            tank_j: 0.0,
        }
    }
}

/// What the plant side computes once per evaluation.
struct PlantView {
    /// The joint state `(q, q̇)` it was computed at.
    q: Vector2<f64>,
    qd: Vector2<f64>,
    x: Vector2<f64>,
    x_dot: Vector2<f64>,
    f_h: Vector2<f64>,
    j: nalgebra::Matrix2<f64>,
    d: Desired,
}

/// Where each part lives in the flat state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLayout {
    /// Range of the outer-loop state `[x_b, ẋ_b, Ŵ2]`, then `B_r` in use (2, with
    /// `outer.limits`) and the tank's level (1, with `outer.passivity`) (continuous mode; 0
    /// length otherwise).
    pub outer: (usize, usize),
    /// The number of weights `Ŵ2` in `outer`.
    pub w2_len: usize,
    /// Range of `Ŵ1` (continuous mode; 0 length otherwise).
    pub w1: (usize, usize),
    /// Index of the quadratures `[∫‖f_H‖², ∫‖e1‖², ∫‖e2‖²]`.
    pub quad: usize,
    /// Total length.
    pub len: usize,
}

impl StateLayout {
    /// A readable name for state component `i` (for error messages).
    pub fn name(&self, i: usize) -> String {
        let outer_w2 = self.outer.0 + 4;
        match i {
            0 | 1 => format!("q[{i}]"),
            2 | 3 => format!("q_dot[{}]", i - 2),
            _ if i >= self.outer.0 && i < self.outer.0 + 2 && self.outer.1 > self.outer.0 => {
                format!("x_b[{}]", i - self.outer.0)
            }
            _ if i >= self.outer.0 + 2 && i < outer_w2 && self.outer.1 > self.outer.0 => {
                format!("x_b_dot[{}]", i - self.outer.0 - 2)
            }
            _ if i >= outer_w2 && i < outer_w2 + self.w2_len => format!("w2[{}]", i - outer_w2),
            _ if i >= outer_w2 + self.w2_len && i < self.outer.1 => {
                let r = i - outer_w2 - self.w2_len;
                if r < 2 {
                    format!("b_r[{r}]")
                } else {
                    "tank_j".into()
                }
            }
            _ if i >= self.w1.0 && i < self.w1.1 => format!("w1[{}]", i - self.w1.0),
            _ if i == self.quad => "cost_c".into(),
            _ if i == self.quad + 1 => "int_e1_sq".into(),
            _ if i == self.quad + 2 => "int_e2_sq".into(),
            _ => format!("y[{i}]"),
        }
    }
}

/// Measurement and actuation imperfections, applied at the controller's interface.
#[derive(Debug, Clone)]
pub(crate) struct Disturbances {
    pub cfg: DisturbanceConfig,
    pub noise: Noise,
}

impl Disturbances {
    /// The deterministic part of the force error: bias and spikes.
    #[inline]
    fn force_offset(&self, t: f64) -> Vector2<f64> {
        let mut f = Vector2::from(self.cfg.force_bias_n);
        if let Some([period, duration, magnitude]) = self.cfg.force_spikes {
            if (t % period) < duration && t >= period {
                f += Vector2::new(magnitude, magnitude);
            }
        }
        f
    }

    #[inline]
    fn saturate(&self, tau: Vector2<f64>) -> Vector2<f64> {
        match self.cfg.force_limit_n {
            Some(l) => tau.map(|v| v.clamp(-l, l)),
            None => tau,
        }
    }

    fn gaussian2(&mut self, sd: f64) -> Vector2<f64> {
        if sd > 0.0 {
            Vector2::new(sd * self.noise.gaussian(), sd * self.noise.gaussian())
        } else {
            Vector2::zeros()
        }
    }
}

/// The parts shared by both loop kinds.
pub struct Core<M, H> {
    pub(crate) arm: M,
    pub(crate) human: H,
    pub(crate) desired: TrajectoryConfig,
    /// The last `(t, x_d(t))` evaluated (`t` NaN: none yet).
    desired_at: (f64, Desired),
    pub(crate) inner: InnerLoop<2>,
    pub(crate) outer: ImpedanceLoop<2>,
    pub(crate) iws: InnerWorkspace,
    pub(crate) ows: OuterWorkspace,
    pub(crate) dist: Disturbances,
    pub(crate) layout: StateLayout,
    /// The snapshot of the most recent evaluation.
    pub(crate) last: Snapshot,
    pub(crate) tracker: Tracker,
    scratch: Vec<f64>,
}

impl<M: Manipulator<2>, H: HumanLimb<2>> Core<M, H> {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        arm: M,
        human: H,
        desired: TrajectoryConfig,
        inner: InnerLoop<2>,
        outer: ImpedanceLoop<2>,
        dist: Disturbances,
        layout: StateLayout,
        tracker: Tracker,
    ) -> Self {
        let iws = inner.workspace();
        let ows = outer.workspace();
        Self {
            arm,
            human,
            // NaN everywhere, so that even a NaN time matching the empty slot gives NaN x_d.
            desired_at: (
                f64::NAN,
                Desired {
                    p: Vector2::repeat(f64::NAN),
                    v: Vector2::repeat(f64::NAN),
                    a: Vector2::repeat(f64::NAN),
                },
            ),
            desired,
            inner,
            outer,
            iws,
            ows,
            dist,
            last: Snapshot::default(),
            tracker,
            scratch: vec![0.0; layout.len],
            layout,
        }
    }

    /// The layout of the flat state.
    pub fn layout(&self) -> StateLayout {
        self.layout
    }

    /// Plant kinematics, the Jacobian, the desired trajectory and the true human force at
    /// `(t, q, q̇)`, each computed once.
    #[inline]
    fn plant_view(&mut self, t: f64, y: &[f64]) -> PlantView {
        let q = Vector2::new(y[0], y[1]);
        let qd = Vector2::new(y[2], y[3]);
        let (x, j) = self.arm.kinematics(&q);
        let x_dot = j * qd;
        // `x_d(t)` depends on time only, and RK4 evaluates each time twice (the two middle
        // stages, and the last stage with the next step's first): reuse the last one.
        if t.to_bits() != self.desired_at.0.to_bits() {
            self.desired_at = (t, self.desired.at(t));
        }
        let d = self.desired_at.1;
        // f_0 of (3)/(4): the `− M_H ẍ` part is solved with the plant in `plant_accel` (with
        // ẍ = 0, `force` would return the same value after evaluating `M_H(t)` for nothing).
        let f_h = self.human.force_static(&HumanSignals {
            t,
            x,
            x_dot,
            x_ddot: Vector2::zeros(),
            x_d: d.p,
        });
        PlantView {
            q,
            qd,
            x,
            x_dot,
            f_h,
            j,
            d,
        }
    }

    /// The joint-space plant would integrate through a singularity, but the Cartesian model (1)
    /// — and with it the controllers' analysis — is undefined there: stop with a fault.
    #[inline]
    fn check_jacobian(&self, t: f64, pv: &PlantView) -> Result<(), LoopFault> {
        Self::jacobian_regular(&self.arm, t, pv)
    }

    /// `|det J|` at or above the arm's singularity threshold (a function of the arm alone, so
    /// that it can run while the controllers' evaluations hold their workspaces).
    fn jacobian_regular(arm: &M, t: f64, pv: &PlantView) -> Result<(), LoopFault> {
        let det = pv.j[(0, 0)] * pv.j[(1, 1)] - pv.j[(0, 1)] * pv.j[(1, 0)];
        let tol = arm.singularity_tol();
        if det.abs() >= tol {
            Ok(())
        } else {
            Err(LoopFault::Plant {
                t,
                err: KinematicsError::Singular {
                    det_abs: det.abs(),
                    tol,
                },
            })
        }
    }

    /// Joint accelerations under the command `tau`, and the true human force. With a limb mass
    /// `M_H` (model (3)) the force is `f_H = f_0 − M_H ẍ`, solved together with the plant
    /// (`(M̄ + JᵀM_H J) q̈ = …`, [`Manipulator::forward_dynamics_with_added_mass`]); without one it
    /// is `f_0` of (4).
    #[inline]
    fn plant_accel(
        &self,
        t: f64,
        pv: &PlantView,
        tau: &Vector2<f64>,
    ) -> Result<(Vector2<f64>, Vector2<f64>), LoopFault> {
        let (q, qd) = (pv.q, pv.qd);
        self.check_jacobian(t, pv)?;
        let m_h = self.human.limb_inertia(t);
        if m_h == nalgebra::Matrix2::zeros() {
            let qdd = self
                .arm
                .forward_dynamics_given_jacobian(&q, &qd, &pv.j, tau, &pv.f_h)
                .map_err(|err| LoopFault::Plant { t, err })?;
            return Ok((qdd, pv.f_h));
        }
        let qdd = self
            .arm
            .forward_dynamics_with_added_mass(&q, &qd, tau, &pv.f_h, &m_h)
            .map_err(|err| LoopFault::Plant { t, err })?;
        let x_ddot = pv.j * qdd + self.arm.jacobian_dot(&q, &qd) * qd;
        Ok((qdd, pv.f_h - m_h * x_ddot))
    }

    /// Both controllers' outputs on measured signals (outer loop first: it produces `x_m` for
    /// the inner loop), with the outer loop's signals; their activations are left in the
    /// workspaces for the updates that follow (the sampled loop's `advance`).
    fn snapshot(
        t: f64,
        pv: &PlantView,
        tau: Vector2<f64>,
        oo: &hri_impedance::OuterOutput<2>,
        io: &hri_blf::InnerOutput<2>,
    ) -> Snapshot {
        let (d, x, x_dot, f_h) = (&pv.d, pv.x, pv.x_dot, pv.f_h);
        Snapshot {
            t,
            x,
            x_dot,
            x_d: d.p,
            x_d_dot: d.v,
            x_m: oo.x_m,
            x_m_dot: oo.x_m_dot,
            e1: io.errors.e1,
            e2: io.errors.e2,
            e1_dot: io.errors.e1_dot,
            es: io.errors.es,
            xr_dot: io.errors.xr_dot,
            xr_ddot: io.errors.xr_ddot,
            f_h,
            tau,
            b_r: oo.b_r,
            k_r: oo.k_r,
            barrier_margin: io.barrier_margin,
            saturated: io.saturated,
            tank_j: oo.tank_j,
        }
    }

    fn write_row(&self, s: &Snapshot, y: &[f64], outer_state: &[f64], w1: &[f64], row: &mut [f64]) {
        let vals = [
            s.t,
            s.x[0],
            s.x[1],
            s.x_dot[0],
            s.x_dot[1],
            s.x_d[0],
            s.x_d[1],
            s.x_d_dot[0],
            s.x_d_dot[1],
            s.x_m[0],
            s.x_m[1],
            s.x_m_dot[0],
            s.x_m_dot[1],
            s.e1[0],
            s.e1[1],
            s.e1.norm(),
            s.e2[0],
            s.e2[1],
            s.f_h[0],
            s.f_h[1],
            s.f_h.norm(),
            s.tau[0],
            s.tau[1],
            s.b_r[0],
            s.b_r[1],
            s.k_r[0],
            s.k_r[1],
            s.barrier_margin,
            y[self.layout.quad],
            norm(w1),
            norm(weights_of(outer_state, self.outer.weight_len())),
            f64::from(u8::from(s.saturated[0])),
            f64::from(u8::from(s.saturated[1])),
            s.tank_j,
        ];
        row.copy_from_slice(&vals);
    }
}

/// The weights `Ŵ2` of an outer-loop state `[x_b, ẋ_b, Ŵ2, (B_r, tank)]`.
fn weights_of(outer_state: &[f64], len: usize) -> &[f64] {
    let from = 4.min(outer_state.len());
    &outer_state[from..(from + len).min(outer_state.len())]
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The continuous closed loop: `y = [q, q̇, x_b, ẋ_b, Ŵ2, Ŵ1, ∫‖f_H‖², ∫‖e1‖², ∫‖e2‖²]`,
/// all integrated together (the paper's setting).
pub struct ContinuousLoop<M, H> {
    pub(crate) core: Core<M, H>,
    /// `core.last` is the evaluation at the point of the latest `after_step` (no `rhs` since),
    /// so a record there can reuse it.
    accepted: bool,
}

impl<M: Manipulator<2>, H: HumanLimb<2>> ContinuousLoop<M, H> {
    pub(crate) fn new(core: Core<M, H>) -> Self {
        Self {
            core,
            accepted: false,
        }
    }

    /// The shared parts.
    pub fn core(&self) -> &Core<M, H> {
        &self.core
    }

    /// The snapshot of the most recent right-hand-side evaluation.
    pub fn last(&self) -> &Snapshot {
        &self.core.last
    }

    /// One evaluation, ordered for the critical path (in RK4 every evaluation waits for the last
    /// one's `q̈`): plant view → outer loop's output → the plant's affine map → inner loop's output
    /// → `q̈`, and only then the work nothing waits for (both loops' state rates, the
    /// quadratures, the snapshot).
    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopFault> {
        let c = &mut self.core;
        let l = c.layout;
        let pv = c.plant_view(t, y);
        let os = OuterSignals {
            x: pv.x,
            x_dot: pv.x_dot,
            x_d: pv.d.p,
            x_d_dot: pv.d.v,
            x_d_ddot: pv.d.a,
            f_h: pv.f_h + c.dist.force_offset(t),
        };
        let (outer_state, w1) = (&y[l.outer.0..l.outer.1], &y[l.w1.0..l.w1.1]);
        let oe = c
            .outer
            .output(t, outer_state, &os, &mut c.ows)
            .map_err(LoopFault::Outer)?;
        // The plant's part that does not depend on the command (q̈ = A(τ + f) + b), where the
        // processor waits for the outer network's result: it fills that gap instead of following
        // the command. (Continuous loops have no limb mass — refused in validation: the measured
        // force would depend on ẍ, an algebraic loop — so the force is pv.f_h and (1) is all of
        // the plant.)
        debug_assert!(
            c.human.limb_inertia(t) == nalgebra::Matrix2::zeros(),
            "a continuous loop with a limb mass (refused by Scenario::new)"
        );
        let plant = c.arm.accel_map_given_jacobian(&pv.q, &pv.qd, &pv.j);
        let ie = c
            .inner
            .output(t, w1, &inner_signals(&os, &oe), &mut c.iws)
            .map_err(LoopFault::Inner)?;
        let tau = c.dist.saturate(ie.tau);
        Core::<M, H>::jacobian_regular(&c.arm, t, &pv)?;
        let qdd = plant
            .map_err(|err| LoopFault::Plant { t, err })?
            .accel(&tau, &pv.f_h);
        let (head, rest) = dy.split_at_mut(l.outer.0);
        let (outer_rate, rest) = rest.split_at_mut(l.outer.1 - l.outer.0);
        let (w1_rate, quad) = rest.split_at_mut(l.w1.1 - l.w1.0);
        head[0] = y[2];
        head[1] = y[3];
        head[2] = qdd[0];
        head[3] = qdd[1];
        oe.rates(outer_rate);
        ie.rates(w1, w1_rate);
        quad[0] = pv.f_h.norm_squared();
        quad[1] = ie.errors.e1.norm_squared();
        quad[2] = ie.errors.e2.norm_squared();
        c.last = Core::<M, H>::snapshot(t, &pv, tau, &oe, &ie);
        Ok(())
    }
}

impl<M: Manipulator<2>, H: HumanLimb<2>> OdeSystem for ContinuousLoop<M, H> {
    type Fault = LoopFault;

    fn dim(&self) -> usize {
        self.core.layout.len
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopFault> {
        self.accepted = false;
        self.eval(t, y, dy)
    }

    fn after_step(&mut self, _t: f64, _y: &[f64]) -> Result<(), LoopFault> {
        // The contract: the last rhs was at this (t, y), so `last` is the accepted point.
        let c = &mut self.core;
        c.tracker.update(&c.last);
        self.accepted = true;
        Ok(())
    }
}

impl<M: Manipulator<2>, H: HumanLimb<2>> Recorder for ContinuousLoop<M, H> {
    /// The row at `(t, y)`. Right after an accepted step at this `t` (the drivers record the
    /// state they just integrated to, with no evaluation in between) the step's own last
    /// evaluation is that point, so it is reused; otherwise the loop is evaluated afresh.
    fn record(&mut self, t: f64, y: &[f64], row: &mut [f64]) {
        let reuse = self.accepted && self.core.last.t.to_bits() == t.to_bits();
        if !reuse {
            let mut dy = std::mem::take(&mut self.core.scratch);
            let ok = self.eval(t, y, &mut dy).is_ok();
            self.core.scratch = dy;
            if !ok {
                row.fill(f64::NAN);
                row[0] = t;
                return;
            }
        }
        let s = self.core.last;
        self.core.tracker.at_output(t, y, self.core.layout.quad, &s);
        let l = self.core.layout;
        self.core
            .write_row(&s, y, &y[l.outer.0..l.outer.1], &y[l.w1.0..l.w1.1], row);
    }
}

/// The controller-side state of a sampled loop, for checkpoints.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct SampledState {
    outer_state: Vec<f64>,
    w1: Vec<f64>,
    tau_held: [f64; 2],
    e_sq_held: [f64; 2],
    noise: Noise,
    last: Snapshot,
}

/// The sampled-data closed loop: the plant state `y = [q, q̇, ∫‖f_H‖², ∫‖e1‖², ∫‖e2‖²]` is
/// integrated with the command held between controller samples; the controller states live
/// here and advance by forward Euler at each sample.
pub struct SampledLoop<M, H> {
    pub(crate) core: Core<M, H>,
    pub(crate) outer_state: Vec<f64>,
    pub(crate) w1: Vec<f64>,
    pub(crate) period: Period,
    tau_held: Vector2<f64>,
    e_sq_held: [f64; 2],
}

impl<M: Manipulator<2>, H: HumanLimb<2>> SampledLoop<M, H> {
    pub(crate) fn new(
        core: Core<M, H>,
        outer_state: Vec<f64>,
        w1: Vec<f64>,
        period: Period,
    ) -> Self {
        Self {
            core,
            outer_state,
            w1,
            period,
            tau_held: Vector2::zeros(),
            e_sq_held: [0.0; 2],
        }
    }

    /// The shared parts.
    pub fn core(&self) -> &Core<M, H> {
        &self.core
    }

    /// The controller states `(outer, Ŵ1)`.
    pub fn controller_state(&self) -> (&[f64], &[f64]) {
        (&self.outer_state, &self.w1)
    }

    pub(crate) fn save(&self) -> SampledState {
        SampledState {
            outer_state: self.outer_state.clone(),
            w1: self.w1.clone(),
            tau_held: [self.tau_held[0], self.tau_held[1]],
            e_sq_held: self.e_sq_held,
            noise: self.core.dist.noise,
            last: self.core.last,
        }
    }

    pub(crate) fn restore(&mut self, s: SampledState) {
        self.outer_state = s.outer_state;
        self.w1 = s.w1;
        self.tau_held = Vector2::from(s.tau_held);
        self.e_sq_held = s.e_sq_held;
        self.core.dist.noise = s.noise;
        self.core.last = s.last;
    }

    /// Evaluate the controllers at `(t, y)` without advancing them; returns the snapshot.
    /// (The outputs are returned too, for `sample`'s Euler updates.)
    /// What the controller sees and commands at `(t, y)`: both loops' outputs on the measured
    /// signals (with noise when `noisy`), as a snapshot. With `advance`, the controller states
    /// are then advanced by forward Euler over one period, as in `Cascade::step`.
    fn observe(
        &mut self,
        t: f64,
        y: &[f64],
        noisy: bool,
        advance: bool,
    ) -> Result<Snapshot, LoopFault> {
        let mut pv = self.core.plant_view(t, y);
        // What the sensor reads now, with the command still held (limb mass included).
        pv.f_h = self.core.plant_accel(t, &pv, &self.tau_held)?.1;
        let (mut xm, mut vm, mut fm) = (pv.x, pv.x_dot, pv.f_h + self.core.dist.force_offset(t));
        if noisy {
            let cfg = self.core.dist.cfg;
            xm += self.core.dist.gaussian2(cfg.position_noise_m);
            vm += self.core.dist.gaussian2(cfg.velocity_noise_m_s);
            fm += self.core.dist.gaussian2(cfg.force_noise_n);
        }
        let os = OuterSignals {
            x: xm,
            x_dot: vm,
            x_d: pv.d.p,
            x_d_dot: pv.d.v,
            x_d_ddot: pv.d.a,
            f_h: fm,
        };
        let c = &mut self.core;
        let oe = c
            .outer
            .output(t, &self.outer_state, &os, &mut c.ows)
            .map_err(LoopFault::Outer)?;
        let ie = c
            .inner
            .output(t, &self.w1, &inner_signals(&os, &oe), &mut c.iws)
            .map_err(LoopFault::Inner)?;
        let tau = c.dist.saturate(ie.tau);
        let (oo, io) = (*oe, *ie);
        if advance {
            oe.advance(&mut self.outer_state, self.period);
            ie.advance(&mut self.w1, self.period);
        }
        Ok(Core::<M, H>::snapshot(t, &pv, tau, &oo, &io))
    }
}

impl<M: Manipulator<2>, H: HumanLimb<2>> OdeSystem for SampledLoop<M, H> {
    type Fault = LoopFault;

    fn dim(&self) -> usize {
        self.core.layout.len
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopFault> {
        let pv = self.core.plant_view(t, y);
        let (qdd, f_h) = self.core.plant_accel(t, &pv, &self.tau_held)?;
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = qdd[0];
        dy[3] = qdd[1];
        let q = self.core.layout.quad;
        dy[q] = f_h.norm_squared();
        dy[q + 1] = self.e_sq_held[0];
        dy[q + 2] = self.e_sq_held[1];
        Ok(())
    }
}

impl<M: Manipulator<2>, H: HumanLimb<2>> SampledSystem for SampledLoop<M, H> {
    fn sample(&mut self, t: f64, y: &[f64]) -> Result<(), LoopFault> {
        let s = self.observe(t, y, true, true)?;
        self.tau_held = s.tau;
        self.e_sq_held = [s.e1.norm_squared(), s.e2.norm_squared()];
        self.core.last = s;
        self.core.tracker.update(&s);
        Ok(())
    }
}

impl<M: Manipulator<2>, H: HumanLimb<2>> Recorder for SampledLoop<M, H> {
    fn record(&mut self, t: f64, y: &[f64], row: &mut [f64]) {
        // At a sample instant this is the sample just taken (the weight norms in the row are
        // those after its Euler update); at t_final it is a fresh, noise-free observation.
        let s = if self.core.last.t == t {
            Ok(self.core.last)
        } else {
            self.observe(t, y, false, false)
        };
        match s {
            Ok(s) => {
                self.core.tracker.at_output(t, y, self.core.layout.quad, &s);
                self.core.write_row(&s, y, &self.outer_state, &self.w1, row);
            }
            Err(_) => {
                row.fill(f64::NAN);
                row[0] = t;
            }
        }
    }
}
