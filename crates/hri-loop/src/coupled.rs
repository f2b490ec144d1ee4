//! The closed loop of any [`Plant`] and the paper's controller, as one ODE with named state
//! ranges: continuous ([`ContinuousClosedLoop`], both loops' states integrated with the plant)
//! or sampled-data ([`SampledClosedLoop`], the [`Cascade`] stepped at its period with the
//! command held in between).
//!
//! The two systems meet through [`Measurements`] and the task command `τ` only; sensor and
//! actuator imperfections ([`Interface`]) are applied at that interface.

use crate::closed_loop::{LoopFault, Snapshot};
use crate::metrics::{Tracker, is_pose, sq_by_kind};
use crate::plant::{Measurements, Plant};
use crate::signals::Noise;
use hri_blf::{InnerLoop, InnerOutput, InnerWorkspace};
use hri_cascade::{Cascade, CascadeState, inner_signals};
use hri_impedance::{ImpedanceLoop, OuterOutput, OuterSignals, OuterWorkspace};
use hri_sim::{OdeSystem, Recorder, SampledSystem, Trace};
use nalgebra::SVector;
use std::ops::Range;

/// Where each part lives in the integrated state of a closed loop.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StateRanges {
    /// The plant's state (`[q, q̇]` for an arm).
    pub plant: Range<usize>,
    /// The outer loop's `[x_b, ẋ_b, Ŵ2, (B_r), (E)]` (continuous; empty when sampled).
    pub outer: Range<usize>,
    /// The inner loop's `Ŵ1` (continuous; empty when sampled).
    pub w1: Range<usize>,
    /// The quadratures `[∫‖f_H‖², ∫‖e1‖², ∫‖e2‖²]`: `quad..quad + 3`; on the pose task
    /// (`axes = 6`) of the position rows, followed by the orientation's `[∫‖τ_H‖², ∫‖e1_o‖²,
    /// ∫‖e2_o‖²]` at `quad + 3..quad + 6`.
    pub quad: usize,
    /// The task dimension `M`.
    pub axes: usize,
    /// The number of weights `Ŵ2` in `outer`.
    pub w2_len: usize,
}

impl StateRanges {
    /// The layout of a continuous loop: the plant's `plant_len`, then both loops' states (the
    /// outer loop's `outer_len` with `w2_len` weights, the inner loop's `w1_len` weights), then
    /// the quadratures, in `axes` task axes.
    pub fn continuous(
        plant_len: usize,
        outer_len: usize,
        w2_len: usize,
        w1_len: usize,
        axes: usize,
    ) -> Self {
        let (p, o, w) = (plant_len, outer_len, w1_len);
        Self {
            plant: 0..p,
            outer: p..p + o,
            w1: p + o..p + o + w,
            quad: p + o + w,
            axes,
            w2_len,
        }
    }

    /// The layout of a sampled-data loop: the plant's `plant_len`, then the quadratures (the
    /// controller's state is the cascade's, outside the integrated state).
    pub fn sampled(plant_len: usize, axes: usize) -> Self {
        Self::continuous(plant_len, 0, 0, 0, axes)
    }

    /// The state's length.
    pub fn len(&self) -> usize {
        self.quad + Self::quadratures(self.axes)
    }

    /// How many quadratures a task of `axes` axes integrates: three, six on the pose task.
    pub fn quadratures(axes: usize) -> usize {
        if is_pose(axes) { 6 } else { 3 }
    }

    /// Never empty (the quadratures are always there); for clippy's `len` convention.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// A readable name of component `i` (the plant's names from `plant_name`).
    pub fn name(&self, i: usize, plant_name: impl Fn(usize) -> String) -> String {
        let m = self.axes;
        if self.plant.contains(&i) {
            return plant_name(i - self.plant.start);
        }
        if self.outer.contains(&i) {
            let k = i - self.outer.start;
            return match k {
                _ if k < m => format!("x_b[{k}]"),
                _ if k < 2 * m => format!("x_b_dot[{}]", k - m),
                _ if k < 2 * m + self.w2_len => format!("w2[{}]", k - 2 * m),
                _ if k < 3 * m + self.w2_len => format!("b_r[{}]", k - 2 * m - self.w2_len),
                _ => "tank_j".into(),
            };
        }
        if self.w1.contains(&i) {
            return format!("w1[{}]", i - self.w1.start);
        }
        match i.checked_sub(self.quad) {
            Some(0) => "cost_c".into(),
            Some(1) => "int_e1_sq".into(),
            Some(2) => "int_e2_sq".into(),
            Some(3) if is_pose(m) => "cost_torque".into(),
            Some(4) if is_pose(m) => "int_e1_o_sq".into(),
            Some(5) if is_pose(m) => "int_e2_o_sq".into(),
            _ => format!("y[{i}]"),
        }
    }
}

/// Sensor and actuator imperfections at the interface of plant and controller: a bias and
/// periodic spikes on the measured force, seeded Gaussian noise on the measured position,
/// velocity and force (sampled loop only: a continuous loop has no sample instants), and a
/// symmetric saturation of the command per axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interface<const M: usize> {
    /// Constant bias on the measured force (N).
    pub force_bias_n: SVector<f64, M>,
    /// `[period_s, duration_s, magnitude_n]` of spikes on every axis of the measured force.
    pub force_spikes: Option<[f64; 3]>,
    /// Symmetric limit of the command per axis (N).
    pub force_limit_n: Option<f64>,
    /// Standard deviations of the noise on position (m), velocity (m/s) and force (N).
    pub noise_sd: [f64; 3],
    /// The noise generator.
    pub noise: Noise,
}

impl<const M: usize> Interface<M> {
    /// Perfect sensors and an unlimited actuator.
    pub fn ideal() -> Self {
        Self {
            force_bias_n: SVector::zeros(),
            force_spikes: None,
            force_limit_n: None,
            noise_sd: [0.0; 3],
            noise: Noise::new(0),
        }
    }

    /// The deterministic part of the force error: bias and spikes.
    #[inline]
    fn force_offset(&self, t: f64) -> SVector<f64, M> {
        let mut f = self.force_bias_n;
        if let Some([period, duration, magnitude]) = self.force_spikes {
            if (t % period) < duration && t >= period {
                f.add_scalar_mut(magnitude);
            }
        }
        f
    }

    #[inline]
    fn saturate(&self, tau: SVector<f64, M>) -> SVector<f64, M> {
        match self.force_limit_n {
            Some(l) => tau.map(|v| v.clamp(-l, l)),
            None => tau,
        }
    }

    fn gaussian(&mut self, sd: f64) -> SVector<f64, M> {
        if sd > 0.0 {
            SVector::from_fn(|_, _| sd * self.noise.gaussian())
        } else {
            SVector::zeros()
        }
    }
}

/// The trace's channels for `M` task axes, `(name, unit)` in column order; for `M = 2` the
/// planar loop's [`crate::CHANNELS`]. On the pose task (`m = 6`) rows 4 to 6 of each vector
/// are the orientation's, in its units, and two channels follow the rest: the orientation's
/// barrier margin and the torque's cost.
pub fn channels(m: usize) -> Vec<(String, &'static str)> {
    let mut out = vec![("t".to_string(), "s")];
    let axes =
        |out: &mut Vec<(String, &'static str)>, name: &str, [lin, ang]: [&'static str; 2]| {
            for i in 1..=m {
                let unit = if is_pose(m) && i > 3 { ang } else { lin };
                out.push((format!("{name}{i}"), unit));
            }
        };
    for (name, units) in [
        ("x", ["m", "rad"]),
        ("x_dot", ["m/s", "rad/s"]),
        ("x_d", ["m", "rad"]),
        ("x_d_dot", ["m/s", "rad/s"]),
        ("x_m", ["m", "rad"]),
        ("x_m_dot", ["m/s", "rad/s"]),
        ("e1_", ["m", "rad"]),
    ] {
        axes(&mut out, name, units);
    }
    out.push(("e1_norm".into(), "m"));
    axes(&mut out, "e2_", ["m", "rad"]);
    axes(&mut out, "f_h", ["N", "N*m"]);
    out.push(("f_h_norm".into(), "N"));
    axes(&mut out, "tau", ["N", "N*m"]);
    axes(&mut out, "b_r", ["N*s/(m*kg)", "N*m*s/(rad*kg*m^2)"]);
    axes(&mut out, "k_r", ["N/(m*kg)", "N*m/(rad*kg*m^2)"]);
    for (name, unit) in [
        ("barrier_margin", "m"),
        ("cost_c", "N^2*s"),
        ("w1_norm", "1"),
        ("w2_norm", "1"),
    ] {
        out.push((name.into(), unit));
    }
    axes(&mut out, "saturated", ["1", "1"]);
    out.push(("tank_j".into(), "J"));
    if is_pose(m) {
        out.push(("orientation_margin".into(), "rad"));
        out.push(("cost_torque".into(), "N^2*m^2*s"));
    }
    out
}

fn snapshot<const M: usize>(
    m: &Measurements<M>,
    f_h: SVector<f64, M>,
    tau: SVector<f64, M>,
    oo: &OuterOutput<M>,
    io: &InnerOutput<M>,
) -> Snapshot<M> {
    Snapshot {
        t: m.t,
        x: m.x,
        x_dot: m.x_dot,
        x_d: m.desired.p,
        x_d_dot: m.desired.v,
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
        orientation_margin: io.orientation_margin,
        saturated: io.saturated,
        tank_j: oo.tank_j,
    }
}

/// The quadratures' rates from `‖f_H‖²`, `‖e1‖²`, `‖e2‖²` by kind, into `dq` (three, or six
/// on the pose task: [`StateRanges::quad`]).
#[inline]
fn quadrature_rates(f: [f64; 2], e1: [f64; 2], e2: [f64; 2], dq: &mut [f64]) {
    dq[..3].copy_from_slice(&[f[0], e1[0], e2[0]]);
    if let Some(o) = dq.get_mut(3..6) {
        o.copy_from_slice(&[f[1], e1[1], e2[1]]);
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// One trace row from a snapshot, the quadratures from `quad` on (the costs) and the weights'
/// norms, in [`channels`]' order. On the pose task `e1_norm`, `f_h_norm` are the position
/// rows'.
/// Returns how many values it wrote (the plant's channels follow).
fn write_row<const M: usize>(
    s: &Snapshot<M>,
    quad: &[f64],
    w1: f64,
    w2: f64,
    row: &mut [f64],
) -> usize {
    let head = |v: &SVector<f64, M>| {
        if is_pose(M) {
            norm(&v.as_slice()[..3])
        } else {
            v.norm()
        }
    };
    let mut k = 0;
    let mut put = |v: f64| {
        row[k] = v;
        k += 1;
    };
    put(s.t);
    for v in [
        &s.x, &s.x_dot, &s.x_d, &s.x_d_dot, &s.x_m, &s.x_m_dot, &s.e1,
    ] {
        v.iter().for_each(|&c| put(c));
    }
    put(head(&s.e1));
    s.e2.iter().for_each(|&c| put(c));
    s.f_h.iter().for_each(|&c| put(c));
    put(head(&s.f_h));
    for v in [&s.tau, &s.b_r, &s.k_r] {
        v.iter().for_each(|&c| put(c));
    }
    put(s.barrier_margin);
    put(quad[0]);
    put(w1);
    put(w2);
    s.saturated
        .iter()
        .for_each(|&b| put(f64::from(u8::from(b))));
    put(s.tank_j);
    if is_pose(M) {
        put(s.orientation_margin);
        put(quad[3]);
    }
    k
}

/// The outer loop's measured signals: the measurements with the interface's force error.
#[inline]
fn outer_signals<const M: usize>(m: &Measurements<M>, f_h: SVector<f64, M>) -> OuterSignals<M> {
    OuterSignals {
        x: m.x,
        x_dot: m.x_dot,
        x_d: m.desired.p,
        x_d_dot: m.desired.v,
        x_d_ddot: m.desired.a,
        f_h,
    }
}

/// The continuous closed loop: `y = [plant | x_b, ẋ_b, Ŵ2, … | Ŵ1 | ∫‖f_H‖², ∫‖e1‖², ∫‖e2‖²]`
/// integrated together (the paper's setting).
///
/// One evaluation, ordered as the planar loop's for the critical path: the plant senses
/// (kinematics, plan, `f_0`) → the outer loop's output → the plant's command-independent
/// dynamics → the inner loop's output → the command through the interface → the plant's rate →
/// both loops' state rates and the quadratures.
pub struct ContinuousClosedLoop<P: Plant<M>, const M: usize> {
    pub(crate) plant: P,
    inner: InnerLoop<M>,
    outer: ImpedanceLoop<M>,
    iws: InnerWorkspace,
    ows: OuterWorkspace,
    iface: Interface<M>,
    ranges: StateRanges,
    pub(crate) last: Snapshot<M>,
    pub(crate) tracker: Tracker<M>,
    /// `last` is the evaluation at the latest `after_step` (no `rhs` since).
    accepted: bool,
    scratch: Vec<f64>,
}

impl<P: Plant<M>, const M: usize> ContinuousClosedLoop<P, M> {
    /// The loop of `plant` and both controllers; `settle_time_s` starts the metrics' settled
    /// window.
    pub fn new(
        plant: P,
        inner: InnerLoop<M>,
        outer: ImpedanceLoop<M>,
        iface: Interface<M>,
        settle_time_s: f64,
    ) -> Self {
        let ranges = StateRanges::continuous(
            plant.state_len(),
            outer.state_len(),
            outer.weight_len(),
            inner.weight_len(),
            M,
        );
        Self {
            iws: inner.workspace(),
            ows: outer.workspace(),
            plant,
            inner,
            outer,
            iface,
            scratch: vec![0.0; ranges.len()],
            ranges,
            last: Snapshot::default(),
            tracker: Tracker::new(settle_time_s),
            accepted: false,
        }
    }

    /// The state's layout.
    pub fn ranges(&self) -> &StateRanges {
        &self.ranges
    }

    /// The plant.
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// The snapshot of the most recent evaluation.
    pub fn last(&self) -> &Snapshot<M> {
        &self.last
    }

    /// The initial state: the plant's `plant0`, the reference model at `(x_b0, ẋ_b0)` and
    /// both networks at their initial weights, the quadratures at zero.
    pub fn initial_state(
        &self,
        plant0: &[f64],
        x_b0: &[f64],
        x_b_dot0: &[f64],
    ) -> Result<Vec<f64>, hri_impedance::ConfigError> {
        let r = &self.ranges;
        let mut y = vec![0.0; r.len()];
        y[r.plant.clone()].copy_from_slice(plant0);
        y[r.outer.clone()].copy_from_slice(&self.outer.initial_state(x_b0, x_b_dot0)?);
        y[r.w1.clone()].copy_from_slice(&self.inner.initial_weights());
        Ok(y)
    }

    /// A readable name of state component `i`.
    pub fn state_name(&self, i: usize) -> String {
        self.ranges.name(i, |k| self.plant.state_name(k))
    }

    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopFault> {
        let r = &self.ranges;
        let (meas, point) = self.plant.sense(t, &y[r.plant.clone()])?;
        let os = outer_signals(&meas, meas.f_h + self.iface.force_offset(t));
        let (outer_state, w1) = (&y[r.outer.clone()], &y[r.w1.clone()]);
        let oe = self
            .outer
            .output(t, outer_state, &os, &mut self.ows)
            .map_err(LoopFault::Outer)?;
        // The plant's command-independent dynamics, where the processor would otherwise wait
        // for the outer network's result (neither needs the other).
        let dynamics = self.plant.dynamics(point);
        let ie = self
            .inner
            .output(t, w1, &inner_signals(&os, &oe), &mut self.iws)
            .map_err(LoopFault::Inner)?;
        let tau = self.iface.saturate(ie.tau);
        let f_h = self.plant.rate(&dynamics, &tau, &mut dy[r.plant.clone()])?;
        oe.rates(&mut dy[r.outer.clone()]);
        ie.rates(w1, &mut dy[r.w1.clone()]);
        let q = r.quad;
        let (e1, e2) = (sq_by_kind(&ie.errors.e1), sq_by_kind(&ie.errors.e2));
        quadrature_rates(sq_by_kind(&f_h), e1, e2, &mut dy[q..]);
        self.last = snapshot(&meas, f_h, tau, &oe, &ie);
        Ok(())
    }
}

impl<P: Plant<M>, const M: usize> OdeSystem for ContinuousClosedLoop<P, M> {
    type Fault = LoopFault;

    fn dim(&self) -> usize {
        self.ranges.len()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopFault> {
        self.accepted = false;
        self.eval(t, y, dy)
    }

    fn after_step(&mut self, t: f64, y: &[f64]) -> Result<(), LoopFault> {
        // The contract: the last rhs was at this (t, y), so `last` is the accepted point.
        self.tracker.update(&self.last);
        self.accepted = true;
        let tau = self.last.tau;
        self.plant.accept(t, &y[self.ranges.plant.clone()], &tau)
    }
}

impl<P: Plant<M>, const M: usize> Recorder for ContinuousClosedLoop<P, M> {
    /// The row at `(t, y)`, reusing the accepted step's last evaluation when it is this point.
    fn record(&mut self, t: f64, y: &[f64], row: &mut [f64]) {
        let reuse = self.accepted && self.last.t.to_bits() == t.to_bits();
        if !reuse {
            let mut dy = std::mem::take(&mut self.scratch);
            let ok = self.eval(t, y, &mut dy).is_ok();
            self.scratch = dy;
            if !ok {
                row.fill(f64::NAN);
                row[0] = t;
                return;
            }
        }
        let s = self.last;
        let r = &self.ranges;
        self.tracker.at_output(t, y, r.quad, &s);
        let outer = &y[r.outer.clone()];
        let w2 = &outer[(2 * M).min(outer.len())..(2 * M + r.w2_len).min(outer.len())];
        let k = write_row(&s, &y[r.quad..], norm(&y[r.w1.clone()]), norm(w2), row);
        self.plant.trace_values(&y[r.plant.clone()], &mut row[k..]);
    }
}

/// The controller-side state of a sampled loop, for checkpoints.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct SampledState<const M: usize = 2> {
    outer_state: Vec<f64>,
    w1: Vec<f64>,
    #[serde(with = "crate::arrays")]
    tau_held: [f64; M],
    /// `‖e1‖², ‖e2‖²` by kind (`[position, orientation]`).
    e_sq_held: [[f64; 2]; 2],
    noise: Noise,
    last: Snapshot<M>,
}

impl<const M: usize> SampledState<M> {
    /// Whether the saved controller state has these sizes.
    pub(crate) fn fits(&self, outer_len: usize, w1_len: usize) -> bool {
        self.outer_state.len() == outer_len && self.w1.len() == w1_len
    }
}

/// The sampled-data closed loop: the plant state `y = [plant | ∫‖f_H‖², ∫‖e1‖², ∫‖e2‖²]` is
/// integrated with the command held between samples; the [`Cascade`] (Algorithm 1) is stepped
/// at each sample, its state advanced by forward Euler over the period.
pub struct SampledClosedLoop<P: Plant<M>, const M: usize> {
    pub(crate) plant: P,
    pub(crate) cascade: Cascade<M>,
    state: CascadeState,
    iface: Interface<M>,
    ranges: StateRanges,
    tau_held: SVector<f64, M>,
    /// `‖e1‖², ‖e2‖²` of the latest sample by kind (`[position, orientation]`).
    e_sq_held: [[f64; 2]; 2],
    last: Snapshot<M>,
    pub(crate) tracker: Tracker<M>,
    scratch: Vec<f64>,
}

impl<P: Plant<M>, const M: usize> SampledClosedLoop<P, M> {
    /// The loop of `plant` and `cascade` from the cascade's state `state`.
    pub fn new(
        plant: P,
        cascade: Cascade<M>,
        state: CascadeState,
        iface: Interface<M>,
        settle_time_s: f64,
    ) -> Self {
        let p = plant.state_len();
        let ranges = StateRanges::sampled(p, M);
        Self {
            plant,
            cascade,
            state,
            iface,
            scratch: vec![0.0; p],
            ranges,
            tau_held: SVector::zeros(),
            e_sq_held: [[0.0; 2]; 2],
            last: Snapshot::default(),
            tracker: Tracker::new(settle_time_s),
        }
    }

    /// The state's layout.
    pub fn ranges(&self) -> &StateRanges {
        &self.ranges
    }

    /// The plant.
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// The controller's state.
    pub fn controller_state(&self) -> &CascadeState {
        &self.state
    }

    /// The snapshot of the most recent sample (or observation).
    pub fn last(&self) -> &Snapshot<M> {
        &self.last
    }

    /// A readable name of state component `i`.
    pub fn state_name(&self, i: usize) -> String {
        self.ranges.name(i, |k| self.plant.state_name(k))
    }

    /// What a checkpoint keeps of the loop: the controller's state, the held command, the
    /// noise generator, the last sample.
    pub(crate) fn save(&self) -> SampledState<M> {
        SampledState {
            outer_state: self.state.outer().to_vec(),
            w1: self.state.w1().to_vec(),
            tau_held: self.tau_held.into(),
            e_sq_held: self.e_sq_held,
            noise: self.iface.noise,
            last: self.last,
        }
    }

    /// Restore what [`Self::save`] kept; `false` (and nothing changed) when its sizes are not
    /// this loop's.
    pub(crate) fn restore(&mut self, s: SampledState<M>) -> bool {
        if s.outer_state.len() != self.state.outer().len() || s.w1.len() != self.state.w1().len() {
            return false;
        }
        self.state.outer_mut().copy_from_slice(&s.outer_state);
        self.state.w1_mut().copy_from_slice(&s.w1);
        self.tau_held = SVector::from(s.tau_held);
        self.e_sq_held = s.e_sq_held;
        self.iface.noise = s.noise;
        self.last = s.last;
        true
    }

    /// The initial state: the plant's `plant0`, the quadratures at zero.
    pub fn initial_state(&self, plant0: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.ranges.len()];
        y[self.ranges.plant.clone()].copy_from_slice(plant0);
        y
    }

    /// What the controller sees at `(t, y)` with the command still held, and what it commands:
    /// with `advance`, the cascade's step (its state advanced); without, its outputs alone.
    fn observe(
        &mut self,
        t: f64,
        y: &[f64],
        noisy: bool,
        advance: bool,
    ) -> Result<Snapshot<M>, LoopFault> {
        let (meas, point) = self.plant.sense(t, &y[self.ranges.plant.clone()])?;
        // What the force sensor reads now, the held command acting (limb mass included).
        let dynamics = self.plant.dynamics(point);
        let f_true = self
            .plant
            .rate(&dynamics, &self.tau_held, &mut self.scratch)?;
        let f_sensed = self
            .plant
            .sensed_force(&dynamics, &f_true, &self.tau_held, advance)?;
        let mut seen = meas;
        let mut f_seen = f_sensed + self.iface.force_offset(t);
        if noisy {
            let [sx, sv, sf] = self.iface.noise_sd;
            seen.x += self.iface.gaussian(sx);
            seen.x_dot += self.iface.gaussian(sv);
            f_seen += self.iface.gaussian(sf);
        }
        let os = outer_signals(&seen, f_seen);
        let iface = &self.iface;
        let (oo, io) = if advance {
            // The command reaches the actuators; what they cannot deliver is held back from the
            // inner loop's weights (the wind-up guard) and marked saturated.
            let plant = &mut self.plant;
            self.cascade
                .step_with(t, &os, &mut self.state, |io| {
                    plant.actuate(&dynamics, &iface.saturate(io.tau))
                })
                .map_err(cascade_fault)?
        } else {
            let mut probe = self.state.clone();
            self.cascade
                .step(t, &os, &mut probe)
                .map_err(cascade_fault)?
        };
        let tau = iface.saturate(io.tau);
        Ok(snapshot(&meas, f_true, tau, &oo, &io))
    }
}

fn cascade_fault(f: hri_cascade::CascadeFault) -> LoopFault {
    match f {
        hri_cascade::CascadeFault::Outer(e) => LoopFault::Outer(e),
        hri_cascade::CascadeFault::Inner(e) => LoopFault::Inner(e),
        other => LoopFault::Cascade(other),
    }
}

impl<P: Plant<M>, const M: usize> OdeSystem for SampledClosedLoop<P, M> {
    type Fault = LoopFault;

    fn dim(&self) -> usize {
        self.ranges.len()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopFault> {
        let r = self.ranges.plant.clone();
        let (_, point) = self.plant.sense(t, &y[r.clone()])?;
        let dynamics = self.plant.dynamics(point);
        let f_h = self.plant.rate(&dynamics, &self.tau_held, &mut dy[r])?;
        let [e1, e2] = self.e_sq_held;
        quadrature_rates(sq_by_kind(&f_h), e1, e2, &mut dy[self.ranges.quad..]);
        Ok(())
    }
}

impl<P: Plant<M>, const M: usize> SampledSystem for SampledClosedLoop<P, M> {
    fn sample(&mut self, t: f64, y: &[f64]) -> Result<(), LoopFault> {
        let s = self.observe(t, y, true, true)?;
        self.tau_held = s.tau;
        self.e_sq_held = [sq_by_kind(&s.e1), sq_by_kind(&s.e2)];
        self.last = s;
        self.tracker.update(&s);
        self.plant.accept(t, &y[self.ranges.plant.clone()], &s.tau)
    }
}

impl<P: Plant<M>, const M: usize> Recorder for SampledClosedLoop<P, M> {
    /// At a sample instant the sample just taken (the weights' norms after its update); at
    /// `t_final` a fresh, noise-free observation.
    fn record(&mut self, t: f64, y: &[f64], row: &mut [f64]) {
        let s = if self.last.t == t {
            Ok(self.last)
        } else {
            self.observe(t, y, false, false)
        };
        match s {
            Ok(s) => {
                self.tracker.at_output(t, y, self.ranges.quad, &s);
                let outer = self.state.outer();
                let w2 = &outer[(2 * M).min(outer.len())
                    ..(2 * M + self.cascade.outer().weight_len()).min(outer.len())];
                let k = write_row(
                    &s,
                    &y[self.ranges.quad..],
                    norm(self.state.w1()),
                    norm(w2),
                    row,
                );
                self.plant
                    .trace_values(&y[self.ranges.plant.clone()], &mut row[k..]);
            }
            Err(_) => {
                row.fill(f64::NAN);
                row[0] = t;
            }
        }
    }
}

/// The trace of a loop on `m` axes: [`channels`], then the plant's own.
pub(crate) fn trace_for(
    m: usize,
    plant: Vec<(String, &'static str)>,
    rows: usize,
) -> hri_sim::Trace {
    let mut ch = channels(m);
    ch.extend(plant);
    let refs: Vec<(&str, &str)> = ch.iter().map(|(n, u)| (n.as_str(), *u)).collect();
    hri_sim::Trace::new(&refs, rows)
}

pub(crate) fn failure(
    status: Result<(), hri_sim::SimError<LoopFault>>,
    state_name: impl Fn(usize) -> String,
    describe: impl Fn(&LoopFault) -> String,
) -> Option<crate::run::RunFailure> {
    status.err().map(|e| crate::run::RunFailure {
        t_s: e.time(),
        fault: e,
        message: match e {
            hri_sim::SimError::NonFinite { t, index, value } => format!(
                "t = {t} s: state component {} is not finite ({value})",
                state_name(index)
            ),
            hri_sim::SimError::Fault { fault, .. } => describe(&fault),
            other => other.to_string(),
        },
    })
}

/// What a run reports of its plant: the joints' peaks, the sensing model's figures.
#[derive(Debug, Clone)]
pub(crate) struct PlantReport {
    joints: Vec<crate::JointPeaks>,
    sensing: Option<crate::sensing::SensingMetrics>,
}

impl PlantReport {
    pub(crate) fn of<const M: usize>(plant: &impl Plant<M>) -> Self {
        Self {
            joints: plant.joint_peaks(),
            sensing: plant.sensing_metrics(),
        }
    }
}

/// A run's result from what its loop reports at its end: the metrics from `tracker` (the run
/// from `t0` on, the quadratures at `quad`) and the plant's `joints`, the failure named by
/// `state_name` and `describe`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn assemble<const M: usize>(
    name: String,
    (tracker, t0, quad, report_of_plant): (&Tracker<M>, f64, usize, PlantReport),
    trace: Trace,
    report: hri_sim::RunReport<LoopFault>,
    sim_wall_s: f64,
    y: Vec<f64>,
    state_name: impl Fn(usize) -> String,
    describe: impl Fn(&LoopFault) -> String,
) -> crate::run::ScenarioRun<M> {
    let mut metrics = tracker.finish(t0, report.t_end, &y, quad);
    metrics.sensing = report_of_plant.sensing;
    crate::run::ScenarioRun {
        name,
        metrics,
        joints: report_of_plant.joints,
        trace,
        failure: failure(report.status, state_name, describe),
        stats: report.stats,
        samples: report.samples,
        sim_wall_s,
        final_state: y,
    }
}
