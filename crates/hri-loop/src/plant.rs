//! The plant side of the closed loop: arm, human and plan, as one system that owns its part of
//! the integrated state (`[q, q̇]`) and reports [`Measurements`] to the controller.
//!
//! The plant and the controller meet only through [`Measurements`] (what the sensors read and
//! what the plan says) and the task-space command `τ` (what the controller sends back). The
//! controllers know nothing of the robot; the plant knows nothing of the controllers.

use crate::closed_loop::{JointLimitFault, LoopFault};
use crate::joints::{JointPeaks, JointWatch};
use crate::sensing::{JointFriction, SampleTruth, Sensing, SensingMetrics};
use crate::signals::Desired;
use hri_human::{HumanLimb, HumanSignals};
use hri_manipulator::{AccelMap, DriveLimits, KinematicsError, LimitedTorque, Manipulator};
use nalgebra::{SMatrix, SVector};

/// What the plant's sensors report at one instant, and the plan at that instant: everything the
/// controller sees of the plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurements<const M: usize> {
    /// Time (s).
    pub t: f64,
    /// End-effector position `x` (m).
    pub x: SVector<f64, M>,
    /// End-effector velocity `ẋ` (m/s).
    pub x_dot: SVector<f64, M>,
    /// Interaction force `f_H` as the plant produces it with no command change (N): `f_0` of
    /// (3)/(4). A limb mass adds `−M_H ẍ`, which [`Plant::rate`] returns.
    pub f_h: SVector<f64, M>,
    /// The planned motion `x_d`, `ẋ_d`, `ẍ_d` (m, m/s, m/s²).
    pub desired: Desired<M>,
}

/// A plant with an `M`-dimensional task space: it owns a slice of the integrated state, reports
/// measurements at a state, and gives the state's rate under a task-space command.
///
/// The protocol is in the types: [`Plant::sense`] returns the measurements with a
/// [`Plant::Point`] (the state and its kinematics), [`Plant::dynamics`] turns that point into
/// [`Plant::Dynamics`] (everything at that state that does not depend on the command), and
/// [`Plant::rate`] takes those, so that the rate is always of the state just sensed. A closed
/// loop may compute the dynamics while its controller works (between the two loops' outputs),
/// since neither waits for the other.
pub trait Plant<const M: usize> {
    /// What [`Plant::sense`] computed at a state.
    type Point;
    /// What [`Plant::dynamics`] computed from a point, for [`Plant::rate`].
    type Dynamics;

    /// Length of the plant's state.
    fn state_len(&self) -> usize;

    /// A readable name of state component `i` (`q[3]`, `q_dot[0]`), for messages.
    fn state_name(&self, i: usize) -> String;

    /// A fault in words; a plant may name what the fault gives by index (a joint).
    fn describe(&self, fault: &LoopFault) -> String {
        fault.to_string()
    }

    /// The measurements at `(t, y)` (`y`: the plant's state only), and the point for
    /// [`Plant::rate`]. A state the plant cannot be in (a joint past its limit, a singular
    /// task Jacobian) is a fault.
    fn sense(&mut self, t: f64, y: &[f64]) -> Result<(Measurements<M>, Self::Point), LoopFault>;

    /// The command-independent dynamics at a sensed point (on the plant's scratch, which
    /// [`Plant::sense`] filled for that state).
    fn dynamics(&mut self, point: Self::Point) -> Self::Dynamics;

    /// A sampled controller's command `tau` reaching the actuators at a sample instant, at the
    /// state of `dynamics`; returns the shortfall per task axis, `τ − (force delivered)`, 0 where
    /// the command is delivered in full. A plant whose drives hold a command (torque or
    /// torque-rate limits) applies what they deliver until the next sample; by default the
    /// command is delivered as it is (and [`Plant::rate`] applies the command it is given).
    fn actuate(&mut self, _dynamics: &Self::Dynamics, _tau: &SVector<f64, M>) -> SVector<f64, M> {
        SVector::zeros()
    }

    /// What the plant keeps besides its slice of the integrated state (the torques its drives
    /// hold), for a checkpoint; empty by default.
    fn save(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Restore what [`Plant::save`] gave; `false` (and nothing changed) when it is not this
    /// plant's.
    fn restore(&mut self, saved: &[f64]) -> bool {
        saved.is_empty()
    }

    /// At an accepted step (continuous loop) or a sample (sampled loop, after
    /// [`Plant::actuate`]): the plant's state `y` at `t` and the command `tau` acting from
    /// there. A plant that watches its joints' speed and effort ([`JointWatch`]) takes them
    /// here, and faults when told to stop at an excursion; nothing by default.
    fn accept(&mut self, _t: f64, _y: &[f64], _tau: &SVector<f64, M>) -> Result<(), LoopFault> {
        Ok(())
    }

    /// The joints' peaks against their description's limits, for the run's report; empty by
    /// default (and for a plant whose joints have none).
    fn joint_peaks(&self) -> Vec<JointPeaks> {
        Vec::new()
    }

    /// The human's force as the controller is given it at a sample (`[sensing]`, beyond the
    /// paper), from the true force `f_true` at the state of `dynamics` with the command `tau`
    /// held there: with `commit` the sensing model's state advances (a controller sample),
    /// without it is only read. The true force by default (`exact`).
    fn sensed_force(
        &mut self,
        _dynamics: &Self::Dynamics,
        f_true: &SVector<f64, M>,
        _tau: &SVector<f64, M>,
        _commit: bool,
    ) -> Result<SVector<f64, M>, LoopFault> {
        Ok(*f_true)
    }

    /// The sensing model's figures over the run so far; `None` for the exact force.
    fn sensing_metrics(&self) -> Option<SensingMetrics> {
        None
    }

    /// The plant's own channels of the trace, `(name, unit)`, after the loop's: what a
    /// reader needs of the plant's state beside the task-space signals (an arm's joint
    /// positions, to draw it); none by default.
    fn trace_channels(&self) -> Vec<(String, &'static str)> {
        Vec::new()
    }

    /// The values of [`Plant::trace_channels`] at the plant's state `y`, into `out` (as long
    /// as the channels).
    fn trace_values(&self, _y: &[f64], _out: &mut [f64]) {}

    /// The rate of the plant's state under the task command `tau` (N), written to `dy`;
    /// returns the interaction force the human applies there (N) — `f_0 − M_H ẍ` with a limb
    /// mass, else the sensed `f_0`. A plant with drives that hold the command applies what
    /// [`Plant::actuate`] last delivered instead.
    fn rate(
        &mut self,
        dynamics: &Self::Dynamics,
        tau: &SVector<f64, M>,
        dy: &mut [f64],
    ) -> Result<SVector<f64, M>, LoopFault>;
}

/// A desired motion `x_d(t)` in `M` task axes.
pub trait Plan<const M: usize> {
    /// `x_d(t)`, `ẋ_d(t)`, `ẍ_d(t)`.
    fn at(&self, t: f64) -> Desired<M>;
}

/// An arm with `N` joints and an `M`-dimensional task, held by a human, following a plan: the
/// plant of the closed loop for any [`Manipulator`].
///
/// The command becomes joint torques as the arm says ([`Manipulator::command_torques_in`]):
/// `τ̄ = Jᵀ τ` (eq. (1)) for a square arm; a redundant one resolves its null space itself
/// ([`hri_manipulator::RedundantArm`], **beyond the paper**), so that the plant knows nothing
/// of posture tasks. The arm's scratch ([`Manipulator::Scratch`]) lives here: one evaluation
/// (sense, dynamics, rate) computes the arm's kinematics once.
#[derive(Debug, Clone)]
pub struct ArmPlant<A: Manipulator<N, M>, H, P, const N: usize, const M: usize> {
    arm: A,
    human: H,
    plan: P,
    scratch: A::Scratch,
    limits: [(f64, f64); N],
    /// Whether any limit is finite (the planar arm has none: no check per evaluation).
    limited: bool,
    /// The joints' names, for messages (`q[i]` when empty).
    joint_names: Vec<String>,
    /// The unit of each joint's position in the trace (`rad` unless told).
    joint_units: [&'static str; N],
    /// The drives' limits, when modelled (sampled loops only).
    drives: Option<Drives<N>>,
    /// The arm with gravity, when the plant's arm has its gravity compensated by the robot:
    /// the compensation `Ḡ(q)` passes through the same drives (their limits, their effort).
    weighed: Option<A>,
    /// The joints' speed and effort against their description's limits, when it gives any.
    watch: Option<JointWatch<N>>,
    /// The command's joint torques `Jᵀτ + command_bias` of the last rate evaluated, with the
    /// point and command they are of (for the watch, which takes them at the accepted point
    /// instead of computing them again).
    last_command: Option<LastCommand<N, M>>,
    /// Where the last singular state met was, `(q, x)`, and what the study advises against it,
    /// for the message of a singularity fault.
    singular_at: Option<(SVector<f64, N>, SVector<f64, M>)>,
    singular_advice: String,
    /// The last `(t, x_d(t))` evaluated (`t` NaN: none yet): RK4 evaluates each time twice.
    desired_at: (f64, Desired<M>),
    /// What the controller is given of the human's force, when not the exact force.
    sensing: Option<Sensing<N, M>>,
    /// A joint friction the arm's model lacks (`[sensing]`'s observer study), when modelled.
    friction: Option<JointFriction>,
}

/// The drives of an [`ArmPlant`] (beyond the paper): their limits, the sample period they act
/// over, and the torques they hold.
#[derive(Debug, Clone)]
struct Drives<const N: usize> {
    limits: DriveLimits<N>,
    period_s: f64,
    /// The controller's part of the joint torques held since the last sample (`None` before
    /// the first), and the drives' total torques then (for the rate limit).
    held: Option<(SVector<f64, N>, SVector<f64, N>)>,
    /// The last sample's limits: which joints were held.
    last: Option<LimitedTorque<N>>,
}

/// The command's joint torques at a point, as the last rate evaluation found them.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LastCommand<const N: usize, const M: usize> {
    t: f64,
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    tau: SVector<f64, M>,
    torques: SVector<f64, N>,
}

/// What [`ArmPlant::sense`] computed at one state: the state, the Jacobian, `f_0`.
#[derive(Debug, Clone, Copy)]
pub struct ArmPoint<const N: usize, const M: usize> {
    t: f64,
    x: SVector<f64, M>,
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    j: SMatrix<f64, M, N>,
    f_0: SVector<f64, M>,
}

/// What [`ArmPlant::dynamics`] computed at a point: `q̈ = A (τ + f) + b`, the posture task
/// included in `b`.
#[derive(Debug, Clone, Copy)]
pub struct ArmDynamics<const N: usize, const M: usize> {
    point: ArmPoint<N, M>,
    map: Result<AccelMap<N, M>, KinematicsError>,
    /// The drives' held torques, when they hold any: then `map.bias` includes them and the
    /// task command no longer enters.
    held: Option<SVector<f64, N>>,
}

impl<A, H, P, const N: usize, const M: usize> ArmPlant<A, H, P, N, M>
where
    A: Manipulator<N, M>,
    H: HumanLimb<M>,
    P: Plan<M>,
{
    /// The plant; `limits` are the joints' position limits `(lower, upper)` (infinite for
    /// none), checked at every evaluation.
    pub fn new(arm: A, human: H, plan: P, limits: [(f64, f64); N]) -> Self {
        let nan = SVector::repeat(f64::NAN);
        Self {
            arm,
            human,
            plan,
            scratch: A::Scratch::default(),
            limited: limits.iter().any(|(l, u)| l.is_finite() || u.is_finite()),
            limits,
            joint_names: Vec::new(),
            joint_units: ["rad"; N],
            drives: None,
            weighed: None,
            watch: None,
            last_command: None,
            singular_at: None,
            singular_advice: String::new(),
            desired_at: (
                f64::NAN,
                Desired {
                    p: nan,
                    v: nan,
                    a: nan,
                },
            ),
            sensing: None,
            friction: None,
        }
    }

    /// What the controller is given of the human's force (`None`: the exact force).
    pub fn with_sensing(mut self, sensing: Option<Sensing<N, M>>) -> Self {
        self.sensing = sensing;
        self
    }

    /// A joint friction `τ_f(q̇)` opposing the motion that the arm's model lacks (beyond the
    /// paper): `M̄ q̈ + C̄ q̇ + Ḡ + τ_f = τ̄ + Jᵀ f_H`.
    pub fn with_friction(mut self, friction: Option<JointFriction>) -> Self {
        self.friction = friction;
        self
    }

    /// The joints' names, for the messages of the plant's faults and states.
    pub fn with_joint_names(mut self, names: Vec<String>) -> Self {
        self.joint_names = names;
        self
    }

    /// The unit of each joint's position in the trace's `q1 … qN` (`"m"` for a prismatic
    /// joint; `"rad"` for every joint unless told).
    pub fn with_joint_units(mut self, units: [&'static str; N]) -> Self {
        self.joint_units = units;
        self
    }

    /// The arm.
    pub fn arm(&self) -> &A {
        &self.arm
    }

    /// The human limb.
    pub fn human(&self) -> &H {
        &self.human
    }

    /// The plan.
    pub fn plan(&self) -> &P {
        &self.plan
    }

    /// The human's force at the signals `s`: `f_0 − M_H ẍ` of (3) (`f_0` alone without a limb
    /// mass), what [`Plant::rate`] applies at a state.
    pub fn human_force(&self, s: &HumanSignals<M>) -> SVector<f64, M> {
        self.human.force_static(s) - self.human.limb_inertia(s.t) * s.x_ddot
    }

    /// The joint state at the start of a plant state `y = [q, q̇]`.
    fn joints(y: &[f64]) -> (SVector<f64, N>, SVector<f64, N>) {
        (
            SVector::from_column_slice(&y[..N]),
            SVector::from_column_slice(&y[N..2 * N]),
        )
    }

    #[inline]
    fn check_limits(&self, t: f64, q: &SVector<f64, N>) -> Result<(), LoopFault> {
        if !self.limited {
            return Ok(());
        }
        for (i, &(lower, upper)) in self.limits.iter().enumerate() {
            let value = q[i];
            if !(value >= lower && value <= upper) && value.is_finite() {
                return Err(LoopFault::JointLimit(JointLimitFault {
                    t,
                    joint: i,
                    value,
                    lower,
                    upper,
                }));
            }
        }
        Ok(())
    }
}

impl<A, H, P, const N: usize, const M: usize> Plant<M> for ArmPlant<A, H, P, N, M>
where
    A: Manipulator<N, M>,
    H: HumanLimb<M>,
    P: Plan<M>,
{
    type Point = ArmPoint<N, M>;
    type Dynamics = ArmDynamics<N, M>;

    fn state_len(&self) -> usize {
        2 * N
    }

    /// The joint positions `q1 … qN` (beyond the paper: the arm's posture, which a replay
    /// draws and the task-space channels do not give on a redundant arm).
    fn trace_channels(&self) -> Vec<(String, &'static str)> {
        (0..N)
            .map(|i| (format!("q{}", i + 1), self.joint_units[i]))
            .collect()
    }

    fn trace_values(&self, y: &[f64], out: &mut [f64]) {
        out[..N].copy_from_slice(&y[..N]);
    }

    fn state_name(&self, i: usize) -> String {
        let (what, k) = if i < N { ("q", i) } else { ("q_dot", i - N) };
        match self.joint_names.get(k) {
            Some(name) => format!("{what}[{k}] ({name})"),
            None => format!("{what}[{k}]"),
        }
    }

    fn describe(&self, fault: &LoopFault) -> String {
        match (fault, self.joint_names.is_empty()) {
            (LoopFault::JointLimit(f), false) => format!(
                "t = {} s: plant: joint `{}` at {} outside its limits [{}, {}]",
                f.t, self.joint_names[f.joint], f.value, f.lower, f.upper
            ),
            (
                LoopFault::Plant {
                    t,
                    err:
                        err @ (KinematicsError::Singular { .. } | KinematicsError::TaskSingular { .. }),
                },
                false,
            ) => self.singular_message(*t, err),
            (LoopFault::JointRate(f), false) => {
                let (what, attribute) = f.quantity.words();
                format!(
                    "t = {} s: plant: joint `{}`'s {what} {} is over the description's \
                     {attribute}=\"{}\" (robot.speed_effort_limits = \"stop\"; \"report\" runs on \
                     and reports every excursion)",
                    f.t, self.joint_names[f.joint], f.value, f.limit
                )
            }
            _ => fault.to_string(),
        }
    }

    #[inline]
    fn sense(&mut self, t: f64, y: &[f64]) -> Result<(Measurements<M>, ArmPoint<N, M>), LoopFault> {
        let (q, qd) = Self::joints(y);
        self.check_limits(t, &q)?;
        let (x, j) = self.arm.kinematics_in(&mut self.scratch, &q);
        let x_dot = j * qd;
        if t.to_bits() != self.desired_at.0.to_bits() {
            self.desired_at = (t, self.plan.at(t));
        }
        let d = self.desired_at.1;
        let f_0 = self.human.force_static(&HumanSignals {
            t,
            x,
            x_dot,
            x_ddot: SVector::zeros(),
            x_d: d.p,
        });
        // A square Jacobian below the arm's threshold: (1) and the controllers' analysis are
        // undefined there (the joint-space plant would integrate through it).
        if N == M {
            let det = square_determinant(&j);
            let tol = self.arm.singularity_tol();
            if !(det.abs() >= tol) {
                self.singular_at = Some((q, x));
                return Err(LoopFault::Plant {
                    t,
                    err: KinematicsError::Singular {
                        det_abs: det.abs(),
                        tol,
                    },
                });
            }
        }
        Ok((
            Measurements {
                t,
                x,
                x_dot,
                f_h: f_0,
                desired: d,
            },
            ArmPoint {
                t,
                x,
                q,
                qd,
                j,
                f_0,
            },
        ))
    }

    #[inline]
    fn dynamics(&mut self, point: ArmPoint<N, M>) -> ArmDynamics<N, M> {
        let held = self.drives.as_ref().and_then(|d| d.held).map(|(h, _)| h);
        let map = match &held {
            Some(h) => self.held_map(&point, h),
            None => self
                .arm
                .accel_map_in(&mut self.scratch, &point.q, &point.qd, &point.j),
        };
        let map = match self.friction {
            Some(f) => map.and_then(|m| self.with_friction_map(&point, m, &f)),
            None => map,
        };
        ArmDynamics { map, point, held }
    }

    fn actuate(&mut self, d: &ArmDynamics<N, M>, tau: &SVector<f64, M>) -> SVector<f64, M> {
        let Some(drives) = self.drives.as_mut() else {
            return SVector::zeros();
        };
        let p = &d.point;
        // A state the dynamics cannot be computed at faults in `rate`; nothing to send.
        let Ok(command) = self
            .arm
            .command_torques_in(&mut self.scratch, &p.q, &p.qd, &p.j, tau)
        else {
            return SVector::zeros();
        };
        let gravity = self
            .weighed
            .as_ref()
            .map_or_else(SVector::zeros, |a| a.joint_gravity(&p.q));
        let previous = drives.held.map(|(_, total)| total);
        let delivered =
            drives
                .limits
                .deliver(&command, &gravity, previous.as_ref(), drives.period_s);
        let applied = delivered.applied;
        drives.held = Some((applied, delivered.total));
        drives.last = Some(delivered.limited);
        if !delivered.limited.limited() {
            return SVector::zeros();
        }
        match self
            .arm
            .delivered_task_force_in(&mut self.scratch, &p.q, &p.qd, &p.j, &applied)
        {
            Ok(delivered) => tau - delivered,
            Err(_) => SVector::zeros(),
        }
    }

    /// What the plant keeps besides its state: the watch's peaks ([`JointWatch::save`],
    /// when the joints are watched), then the drives' held torques `[controller's part;
    /// total]` (`2N` values, after the first sample with drives). (Which joints the last sample
    /// limited is not kept: it is reported, never used, and the next sample says it again.)
    fn save(&self) -> Vec<f64> {
        let mut out: Vec<f64> = self.watch.iter().flat_map(|w| w.save()).collect();
        if let Some(s) = &self.sensing {
            s.save(&mut out);
        }
        if let Some((applied, total)) = self.drives.as_ref().and_then(|d| d.held) {
            out.extend(applied.iter().chain(total.iter()));
        }
        out
    }

    fn restore(&mut self, saved: &[f64]) -> bool {
        let w = self.watch.map_or(0, |_| JointWatch::<N>::SAVED_LEN);
        if saved.len() < w {
            return false;
        }
        let (peaks, rest) = saved.split_at(w);
        let mut sensing = self.sensing.clone();
        let used = match sensing.as_mut() {
            Some(s) => match s.restore(rest) {
                Some(n) => n,
                None => return false,
            },
            None => 0,
        };
        let held = &rest[used..];
        let held = match (self.drives.is_some(), held.len()) {
            (_, 0) => None,
            (true, n) if n == 2 * N => Some((
                SVector::from_column_slice(&held[..N]),
                SVector::from_column_slice(&held[N..]),
            )),
            _ => return false,
        };
        if let Some(watch) = self.watch.as_mut() {
            watch.restore(peaks);
        }
        self.sensing = sensing;
        if let Some(d) = self.drives.as_mut() {
            d.held = held;
        }
        true
    }

    /// The joints' speed and the drives' effort: what the drives hold after a sample with
    /// drives, else the command's joint torques at this state (with `Ḡ(q)` when the robot
    /// compensates gravity).
    fn accept(&mut self, t: f64, y: &[f64], tau: &SVector<f64, M>) -> Result<(), LoopFault> {
        if self.watch.is_none() {
            return Ok(());
        }
        let (q, qd) = Self::joints(y);
        let effort = match (self.drives.as_ref().and_then(|d| d.held), self.last_command) {
            (Some((_, total)), _) => Some(total),
            (None, last) => {
                // The last rate's, when it was of this point and command (the continuous loop
                // evaluates the accepted point last); else computed here.
                let this = |c: &LastCommand<N, M>| {
                    c.t.to_bits() == t.to_bits() && c.q == q && c.qd == qd && c.tau == *tau
                };
                let command = match last {
                    Some(c) if this(&c) => Some(c.torques),
                    _ => {
                        let (_, j) = self.arm.kinematics_in(&mut self.scratch, &q);
                        self.arm
                            .command_torques_in(&mut self.scratch, &q, &qd, &j, tau)
                            .ok()
                    }
                };
                let gravity = self
                    .weighed
                    .as_ref()
                    .map_or_else(SVector::zeros, |a| a.joint_gravity(&q));
                command.map(|c| c + gravity)
            }
        };
        self.watch.as_mut().map_or(Ok(()), |w| {
            w.update(t, &qd, effort.as_ref())
                .map_err(LoopFault::JointRate)
        })
    }

    /// The sensing model's estimate at the point of `d`: the joints' torques those the drives
    /// hold, else the held command's at this state, `Jᵀτ + command_bias` (its posture task
    /// included) from the map `d` already holds.
    fn sensed_force(
        &mut self,
        d: &ArmDynamics<N, M>,
        f_true: &SVector<f64, M>,
        tau: &SVector<f64, M>,
        commit: bool,
    ) -> Result<SVector<f64, M>, LoopFault> {
        if self.sensing.is_none() {
            return Ok(*f_true);
        }
        let p = &d.point;
        let tau_joint = match (d.held, &d.map) {
            (Some(h), _) => h,
            (None, Ok(map)) => p.j.transpose() * tau + map.command_bias,
            (None, Err(err)) => return Err(self.fault_at(p, *err)),
        };
        let truth = SampleTruth {
            t: p.t,
            f_true: *f_true,
            q: &p.q,
            qd: &p.qd,
            j: &p.j,
            rotation: self.arm.tool_rotation_in(&mut self.scratch, &p.q),
            tau_joint,
        };
        self.sensing.as_mut().map_or(Ok(*f_true), |s| {
            s.sense(&self.arm, &truth, commit)
                .map_err(LoopFault::Sensing)
        })
    }

    fn sensing_metrics(&self) -> Option<SensingMetrics> {
        self.sensing.as_ref().map(Sensing::metrics)
    }

    fn joint_peaks(&self) -> Vec<JointPeaks> {
        self.watch
            .as_ref()
            .map_or_else(Vec::new, |w| w.report(&self.joint_names))
    }

    #[inline]
    fn rate(
        &mut self,
        d: &ArmDynamics<N, M>,
        tau: &SVector<f64, M>,
        dy: &mut [f64],
    ) -> Result<SVector<f64, M>, LoopFault> {
        let p = &d.point;
        let t = p.t;
        let m_h = self.human.limb_inertia(t);
        if let (Some(_), None, Ok(map)) = (&self.watch, &d.held, &d.map) {
            self.last_command = Some(LastCommand {
                t,
                q: p.q,
                qd: p.qd,
                tau: *tau,
                torques: p.j.transpose() * tau + map.command_bias,
            });
        }
        // Drives that hold torques apply them in place of the task command.
        let tau = if d.held.is_some() {
            &SVector::zeros()
        } else {
            tau
        };
        let (qdd, f_h) = if m_h == SMatrix::<f64, M, M>::zeros() {
            let map = d.map.map_err(|err| self.fault_at(p, err))?;
            (map.accel(tau, &p.f_0), p.f_0)
        } else {
            // Model (3): `f_H = f_0 − M_H ẍ`, solved with the plant.
            let qdd = self
                .with_limb_mass(p, tau, d.held.as_ref(), &m_h)
                .map_err(|err| self.fault_at(p, err))?;
            let x_ddot = p.j * qdd
                + self
                    .arm
                    .jacobian_dot_times_velocity_in(&mut self.scratch, &p.q, &p.qd);
            (qdd, p.f_0 - m_h * x_ddot)
        };
        dy[..N].copy_from_slice(p.qd.as_slice());
        dy[N..2 * N].copy_from_slice(qdd.as_slice());
        Ok(f_h)
    }
}

impl<A, H, P, const N: usize, const M: usize> ArmPlant<A, H, P, N, M>
where
    A: Manipulator<N, M>,
    H: HumanLimb<M>,
    P: Plan<M>,
{
    /// The plant's fault `err` at point `p`, its place kept for the message.
    fn fault_at(&mut self, p: &ArmPoint<N, M>, err: KinematicsError) -> LoopFault {
        self.singular_at = Some((p.q, p.x));
        LoopFault::Plant { t: p.t, err }
    }

    /// A singularity in words: where the tool and the joints were, and the study's advice.
    fn singular_message(&self, t: f64, err: &KinematicsError) -> String {
        let place = self.singular_at.map_or(String::new(), |(q, x)| {
            let joints: Vec<String> = q
                .iter()
                .zip(&self.joint_names)
                .map(|(v, n)| format!("{n} = {v:.4}"))
                .collect();
            format!(
                " with the tool at x = [{}] m and the joints at {}",
                x.iter()
                    .map(|v| format!("{v:.4}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                joints.join(", ")
            )
        });
        let advice = if self.singular_advice.is_empty() {
            String::new()
        } else {
            format!(": {}", self.singular_advice)
        };
        format!("t = {t} s: plant: {err}{place}{advice}")
    }

    /// What the study advises when the arm meets a singularity (the fields that move the path
    /// or the start away from it), for the fault's message.
    pub fn with_singular_advice(mut self, advice: String) -> Self {
        self.singular_advice = advice;
        self
    }

    /// `q̈` with the limb mass `M_H` rigidly at the tool: `(M̄ + JᵀM_H J) q̈ = Jᵀ(τ + f_0) −
    /// JᵀM_H J̇q̇ + (I − JᵀJ̄ᵀ)τ₀ − C̄q̇ − Ḡ` (the posture term only on a redundant arm), or with
    /// the drives' `held` torques in place of `Jᵀτ + (I − JᵀJ̄ᵀ)τ₀`.
    fn with_limb_mass(
        &mut self,
        p: &ArmPoint<N, M>,
        tau: &SVector<f64, M>,
        held: Option<&SVector<f64, N>>,
        m_h: &SMatrix<f64, M, M>,
    ) -> Result<SVector<f64, N>, KinematicsError> {
        let jt = p.j.transpose();
        let friction = self.friction.map(|f| f.torque(&p.qd));
        let Some(held) = held else {
            let qdd = self.arm.forward_dynamics_with_added_mass_in(
                &mut self.scratch,
                &p.q,
                &p.qd,
                tau,
                &p.f_0,
                m_h,
            )?;
            let Some(f) = friction else {
                return Ok(qdd);
            };
            let (m, _) = self.arm.joint_dynamics_in(&mut self.scratch, &p.q, &p.qd);
            return Ok(qdd - solve_spd(m + jt * m_h * p.j, f)?);
        };
        let (m, h) = self.arm.joint_dynamics_in(&mut self.scratch, &p.q, &p.qd);
        let jdqd = self
            .arm
            .jacobian_dot_times_velocity_in(&mut self.scratch, &p.q, &p.qd);
        let rhs =
            held + jt * p.f_0 - jt * (m_h * jdqd) - h - friction.unwrap_or_else(SVector::zeros);
        solve_spd(m + jt * m_h * p.j, rhs)
    }

    /// The map with the friction's `−M̄⁻¹τ_f(q̇)` in its bias.
    fn with_friction_map(
        &mut self,
        p: &ArmPoint<N, M>,
        mut map: AccelMap<N, M>,
        friction: &JointFriction,
    ) -> Result<AccelMap<N, M>, KinematicsError> {
        let (m, _) = self.arm.joint_dynamics_in(&mut self.scratch, &p.q, &p.qd);
        map.bias -= solve_spd(m, friction.torque(&p.qd))?;
        Ok(map)
    }

    /// `q̈ = A f + b` with the drives' `held` joint torques in `b`: `A = M̄⁻¹Jᵀ`,
    /// `b = M̄⁻¹(τ̄_held − C̄q̇ − Ḡ)`.
    fn held_map(
        &mut self,
        p: &ArmPoint<N, M>,
        held: &SVector<f64, N>,
    ) -> Result<AccelMap<N, M>, KinematicsError> {
        let (m, h) = self.arm.joint_dynamics_in(&mut self.scratch, &p.q, &p.qd);
        let ch = m
            .cholesky()
            .ok_or_else(|| KinematicsError::InertiaNotPositive {
                det: hri_manipulator::determinant_and_inverse(&m).0,
            })?;
        Ok(AccelMap {
            gain: ch.solve(&p.j.transpose()),
            bias: ch.solve(&(held - h)),
            command_bias: SVector::zeros(),
        })
    }

    /// The drives' limits on the joint torques (**beyond the paper**; for a sampled loop of
    /// period `period`): at each sample the command becomes joint torques
    /// `Jᵀτ + (I − JᵀJ̄ᵀ)τ₀`, the drives limit them (with `Ḡ(q)` added when the plant's
    /// arm has its gravity compensated by the robot, which the same drives deliver:
    /// [`Self::with_compensation`]), and hold what they deliver until the next sample.
    /// [`Plant::actuate`] reports the task axes the held torques do not deliver.
    pub fn with_drives(mut self, limits: DriveLimits<N>, period: hri_config::Period) -> Self {
        self.drives = Some(Drives {
            limits,
            period_s: period.seconds(),
            held: None,
            last: None,
        });
        self
    }

    /// The arm with gravity, for a plant whose arm has its gravity compensated by the robot:
    /// the compensation `Ḡ(q)` passes through the same drives, so their limits
    /// ([`Self::with_drives`]) and the effort watched ([`Self::with_joint_watch`]) include it.
    pub fn with_compensation(mut self, weighed: Option<A>) -> Self {
        self.weighed = weighed;
        self
    }

    /// Watch the joints' speed and effort against their description's limits (beyond the
    /// paper): their peaks are reported with the run ([`Plant::joint_peaks`]) and, with
    /// [`crate::OverLimit::Stop`], the first excursion stops it.
    pub fn with_joint_watch(mut self, watch: Option<JointWatch<N>>) -> Self {
        self.watch = watch;
        self
    }

    /// What the drives did at the last sample (which joints their limits held), if the plant
    /// has drives and a sample has reached them.
    pub fn drives_last(&self) -> Option<&LimitedTorque<N>> {
        self.drives.as_ref().and_then(|d| d.last.as_ref())
    }
}

/// `A⁻¹ b` for a symmetric positive definite `A`, or the singular fault with `|det A|`.
fn solve_spd<const N: usize>(
    a: SMatrix<f64, N, N>,
    b: SVector<f64, N>,
) -> Result<SVector<f64, N>, KinematicsError> {
    a.cholesky()
        .map(|ch| ch.solve(&b))
        .ok_or_else(|| KinematicsError::InertiaNotPositive {
            det: hri_manipulator::determinant_and_inverse(&a).0,
        })
}

/// `det J` of a square Jacobian: the closed form for 2 × 2 (the planar arm, every evaluation),
/// [`hri_manipulator::determinant_and_inverse`] otherwise.
#[inline]
fn square_determinant<const N: usize, const M: usize>(j: &SMatrix<f64, M, N>) -> f64 {
    let a = j.as_slice();
    if N == 2 && M == 2 {
        return a[0] * a[3] - a[2] * a[1];
    }
    hri_manipulator::determinant_and_inverse(&SMatrix::<f64, N, N>::from_column_slice(a)).0
}
