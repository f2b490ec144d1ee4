//! The whole pose on an arm in 3-D (**beyond the paper**): the tool's position and orientation
//! as a six-axis task, in the closed loop of the arm study. An arm scenario with a `[pose]`
//! section is a pose scenario ([`PoseScenario`]); the rest of the file is the arm scenario's,
//! with the inner and outer loops on six axes (rows 3-5 the orientation's, in rotational units:
//! docs/theory.md, "The whole pose"):
//!
//! - the plan: the path `[desired]` for the tool point and `[pose.orientation]` for the tool's
//!   axes, `R_d(t) = exp(φ(t)) R_b`, with `R_b` the tool's orientation at the start posture
//!   turned by `pose.start_offset_rad` (the start's orientation error is then
//!   `−start_offset_rad`, as `initial.offset_m` is the position's);
//! - the human's torque: the limb model (4) on the orientation, `[pose.human]`;
//! - the mode: the scheme on six axes (`inner.kappa_o_rad`, `[outer.orientation]
//!   reference = "model"`), or the scheme on the position with a fixed rotational impedance
//!   about the plan (`inner.orientation_law = { law = "fixed_impedance", … }`,
//!   `[outer.orientation] reference = "plan"`).
//!
//! The measurements carry the orientation in the chart of `R_b` ([`ToolPose`]): `x_o =
//! log(R R_bᵀ)`, `x_d,o = φ(t)`.

use crate::{ArmScenario, ArmScenarioConfig, Path3, at_rest, invalid};
use crate::{TaskMode, check_modes, check_posture};
use hri_human::{PaperGains, PoseLimb};
use hri_loop::coupled::Interface;
use hri_loop::plant::{ArmPlant, Plan, Plant};
use hri_loop::{
    Checkpoint, ClosedLoop, ConfiguredHuman, Desired, HumanSignals, LoopConfig, LoopParts,
    Progress, ScenarioError, ScenarioRun, Study, check_name, check_run, loop_step_s, outer_loop,
};
use hri_manipulator::{ChainData, RedundantArm, SerialChain, ToolPose};
use hri_so3::Displaced;
use nalgebra::{Matrix3, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// The `[pose]` section of an arm scenario: what makes it a pose scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseConfig {
    /// The plan's orientation along the path.
    pub orientation: OrientationPlan,
    /// The plan's base orientation `R_b` turned from the tool's at the start posture by this
    /// rotation vector (rad, world axes): the start's orientation error is its negative.
    #[serde(default)]
    pub start_offset_rad: [f64; 3],
    /// The human's model (4) on the orientation.
    pub human: RotationalLimb,
}

/// The plan's orientation `R_d(t) = exp(φ(t)) R_b`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum OrientationPlan {
    /// `φ = 0`: the tool holds the base orientation.
    Constant,
    /// `φ(t) = A sin(ω t) n`: the tool rocks by `±A` about the world axis `n`.
    Rock {
        /// `A` (rad), `0 ≤ A < π/2`.
        amplitude_rad: f64,
        /// `n` (any length but zero).
        axis: [f64; 3],
        /// `ω` (rad/s), `> 0`.
        rate_rad_s: f64,
    },
}

/// The limb model (4) on the orientation with the paper's time-varying form, in rotational
/// units: `C_H,o = K_in (c_0 − c_1 sin ω_i)`, `G_H,o = K_in (g_0 − g_1 sin ω_i)`, the onset ramp
/// `K_in = 1 − exp(−m²t²)` ([`hri_human::PaperGains`] with these values).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotationalLimb {
    /// `m` of the onset ramp (1/s).
    pub ramp_rate_per_s: f64,
    /// `c_0` (N·m·s/rad).
    pub damping_offset_n_m_s_per_rad: f64,
    /// `c_1` (N·m·s/rad), `|c_1| < c_0`.
    pub damping_amplitude_n_m_s_per_rad: f64,
    /// `g_0` (N·m/rad).
    pub stiffness_offset_n_m_per_rad: f64,
    /// `g_1` (N·m/rad), `|g_1| < g_0`.
    pub stiffness_amplitude_n_m_per_rad: f64,
}

impl RotationalLimb {
    /// The gains, validated (each named under `pose.human`).
    fn gains(&self) -> Result<PaperGains, ScenarioError> {
        let g = PaperGains {
            ramp_rate_per_s: self.ramp_rate_per_s,
            damping_offset_n_s_m: self.damping_offset_n_m_s_per_rad,
            damping_amplitude_n_s_m: self.damping_amplitude_n_m_s_per_rad,
            stiffness_offset_n_m: self.stiffness_offset_n_m_per_rad,
            stiffness_amplitude_n_m: self.stiffness_amplitude_n_m_per_rad,
            gain_scale: 1.0,
        };
        g.validate().map_err(|e| {
            invalid(
                "pose.human",
                format!("{e} (the names are the translational ones; here in N·m·s/rad, N·m/rad)"),
            )
        })?;
        Ok(g)
    }
}

/// The plan of a pose scenario: the path for the tool point and `φ(t)` for its axes, in the
/// chart of the base orientation.
#[derive(Debug, Clone)]
pub struct PosePlan {
    path: Path3,
    orientation: PlanOrientation,
}

/// The orientation part of a pose plan, checked: `φ(t)` in the chart of the base orientation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlanOrientation {
    orientation: OrientationPlan,
    /// `n` of [`OrientationPlan::Rock`], normalised.
    axis: Vector3<f64>,
}

impl PlanOrientation {
    /// `pose.orientation`, checked (every error names its field).
    pub(crate) fn of(pose: &PoseConfig) -> Result<Self, ScenarioError> {
        let axis = match pose.orientation {
            OrientationPlan::Constant => Vector3::zeros(),
            OrientationPlan::Rock {
                amplitude_rad,
                axis,
                rate_rad_s,
            } => {
                let f = |n: &str| format!("pose.orientation.{n}");
                hri_config::non_negative(&f("amplitude_rad"), amplitude_rad)?;
                if amplitude_rad >= std::f64::consts::FRAC_PI_2 {
                    return Err(invalid(
                        f("amplitude_rad"),
                        format!(
                            "{amplitude_rad} rad: a rocking of a quarter turn or more each way \
                             is not a tilt of the tool (at most π/2 rad)"
                        ),
                    ));
                }
                hri_config::positive(&f("rate_rad_s"), rate_rad_s)?;
                Vector3::from(hri_config::direction(&f("axis"), axis)?)
            }
        };
        Ok(Self {
            orientation: pose.orientation,
            axis,
        })
    }

    /// `φ, φ̇, φ̈` at `t`.
    pub(crate) fn phi(&self, t: f64) -> [Vector3<f64>; 3] {
        match self.orientation {
            OrientationPlan::Constant => [Vector3::zeros(); 3],
            OrientationPlan::Rock {
                amplitude_rad: a,
                rate_rad_s: w,
                ..
            } => {
                let (s, c) = (w * t).sin_cos();
                [
                    self.axis * (a * s),
                    self.axis * (a * w * c),
                    self.axis * (-a * w * w * s),
                ]
            }
        }
    }
}

fn six(a: &Vector3<f64>, b: &Vector3<f64>) -> SVector<f64, 6> {
    SVector::from_fn(|i, _| if i < 3 { a[i] } else { b[i - 3] })
}

impl Plan<6> for PosePlan {
    fn at(&self, t: f64) -> Desired<6> {
        let p = self.path.at(t);
        let [phi, phi_dot, phi_ddot] = self.orientation.phi(t);
        // The chart's centre does not move: R_d's motion is φ's through the left Jacobian.
        let d = Displaced::new(&phi, &phi_dot, &Vector3::zeros());
        Desired {
            p: six(&p.p, &phi),
            v: six(&p.v, &d.omega),
            a: six(&p.a, &d.omega_dot(&phi_ddot, &Vector3::zeros())),
        }
    }
}

/// The human of a pose scenario: `[human]` on the position, `[pose.human]` on the orientation.
pub type PoseHuman = PoseLimb<ConfiguredHuman<3>, PaperGains>;

/// The arm of a pose scenario: the chain's pose task with its posture task in the null space
/// of the whole pose.
pub type PoseModel<const N: usize> = RedundantArm<ToolPose<N>, N, 6>;

/// The plant of a pose scenario with `N` joints.
pub type PosePlantOf<const N: usize> = ArmPlant<PoseModel<N>, PoseHuman, PosePlan, N, 6>;

/// The closed loop of a pose scenario with `N` joints.
pub type PoseLoop<const N: usize> = ClosedLoop<PosePlantOf<N>, 6>;

#[derive(Debug, Clone)]
enum PoseArm {
    J6(Box<PoseLoop<6>>),
    J7(Box<PoseLoop<7>>),
}

macro_rules! each_pose_arm {
    ($arm:expr, $l:ident => $body:expr) => {
        match $arm {
            PoseArm::J6($l) => $body,
            PoseArm::J7($l) => $body,
        }
    };
}

/// A validated pose scenario, ready to run any number of times: an arm scenario with `[pose]`.
///
/// Its runs' [`Metrics`](hri_loop::Metrics) keep the kinds apart: the scalar figures are the
/// position's (the force's `C` in N²·s, `‖e1_p‖` in m) and
/// [`Metrics::orientation`](hri_loop::Metrics::orientation) the orientation's (the torque's
/// `C` in N²·m²·s, `‖e1_o‖` in rad, the orientation's barrier margin).
#[derive(Debug, Clone)]
pub struct PoseScenario {
    config: ArmScenarioConfig,
    arm: PoseArm,
}

/// The fewest joints a pose task needs: one per axis of the whole pose.
pub const POSE_MIN_JOINTS: usize = 6;

impl PoseScenario {
    fn setup<const N: usize>(
        c: &ArmScenarioConfig,
        pose: &PoseConfig,
        chain: SerialChain<N>,
        weighed: Option<SerialChain<N>>,
    ) -> Result<PoseLoop<N>, ScenarioError> {
        let start = ArmScenario::start_seed::<N>(c, &chain)?;
        let posture = Self::posture::<N>(c)?;
        let path = c
            .desired
            .validate()
            .map_err(|e| ScenarioError::Value(e.within("desired")))?;
        if let Some(w) = c.desired.angular_rate_rad_s() {
            hri_loop::check_path_rate("desired.angular_rate_rad_s", w, &c.simulation)?;
        }
        let offset = crate::finite3("initial.offset_m", c.initial.offset_m)?;
        let q0 = ArmScenario::start::<N>(c, &chain, &path, offset, start)?;
        if let (Some(p), Some(task)) = (&c.robot.posture, &posture) {
            check_posture(&chain, p, task, &q0, &c.simulation)?;
        }
        let start_drivers = ArmScenario::start_drivers(c, &path);
        let plan = Self::plan(pose, path)?;
        let delta = crate::finite3("pose.start_offset_rad", pose.start_offset_rad)?;
        let base = hri_so3::exp(&delta) * chain.tool_placement(&mut ChainData::new(), &q0).rotation;
        Self::check_start(c, offset, delta)?;
        let inner = hri_blf::InnerLoop::<6>::new(&c.inner).map_err(ScenarioError::Inner)?;
        check_pose_modes(&chain, &c.inner, &q0, &c.simulation)?;
        let human = Self::human(c, pose)?;
        let sensing = crate::sensing_of::<N, 6>(c, &chain, weighed.as_ref())?;
        let mut plant = Self::plant(c, (chain, weighed), &base, posture, human, plan)?
            .with_sensing(sensing)
            .with_friction(c.robot.joint_friction);
        let (x_b0, x_b_dot0) = c.reference_start();
        // A pose scenario's (`c.pose` is set): six values each, so this cannot fail.
        let six = |v: Vec<f64>| -> [f64; 6] { v.try_into().expect("a pose task's six axes") };
        let (x_b0, x_b_dot0) = (six(x_b0), six(x_b_dot0));
        let outer = outer_loop(&c.outer, &x_b0, &x_b_dot0, || {
            let (m, _) = plant.sense(0.0, &at_rest(&q0)).map_err(|f| {
                invalid("robot.start_posture_rad", format!("the start posture: {f}"))
            })?;
            Ok(hri_impedance::OuterSignals {
                x: m.x,
                x_dot: m.x_dot,
                x_d: m.desired.p,
                x_d_dot: m.desired.v,
                x_d_ddot: m.desired.a,
                f_h: m.f_h,
            })
        })?;
        if let (Some(drives), LoopConfig::Sampled { rate_hz }) =
            (ArmScenario::drives::<N>(c)?, c.simulation.loop_kind)
        {
            // The rate was checked by `check_run`: cannot fail.
            let period = hri_cascade::Period::from_rate_hz(rate_hz).expect("validated rate");
            plant = plant.with_drives(drives, period);
        }
        ClosedLoop::new(LoopParts {
            name: c.name.clone(),
            plant,
            plant0: at_rest(&q0),
            inner,
            outer,
            interface: Interface::ideal(),
            x_b0,
            x_b_dot0,
            time: c.time,
            simulation: c.simulation,
            start_drivers,
        })
    }

    /// The plan, its orientation checked.
    fn plan(pose: &PoseConfig, path: Path3) -> Result<PosePlan, ScenarioError> {
        Ok(PosePlan {
            path,
            orientation: PlanOrientation::of(pose)?,
        })
    }

    /// The start's errors inside the barriers: `‖x_b(0) − offset‖ < κ_e` and the orientation's
    /// `‖start_offset_rad‖ < κ_o` (its reference starts on the plan).
    fn check_start(
        c: &ArmScenarioConfig,
        offset: Vector3<f64>,
        delta: Vector3<f64>,
    ) -> Result<(), ScenarioError> {
        hri_loop::check_barrier_start(
            &c.inner,
            (Vector3::from(c.initial.x_b_m) - offset).norm(),
            || "‖initial.x_b_m − initial.offset_m‖".into(),
        )?;
        let angle = delta.norm();
        match c.inner.kappa_o_rad {
            Some(k) if c.inner.law == hri_blf::ControlLaw::Barrier && !(angle < k) => Err(invalid(
                "pose.start_offset_rad",
                format!(
                    "the start's orientation error is {angle} rad (‖pose.start_offset_rad‖), not \
                     below the barrier inner.kappa_o_rad = {k} rad: law (24) holds the error \
                     inside the barrier only from a start inside it"
                ),
            )),
            _ => Ok(()),
        }
    }

    /// `[human]` on the position and `[pose.human]` on the orientation (a release of the
    /// person's grip, `human.release_s`, is the position's alone and refused here).
    fn human(c: &ArmScenarioConfig, pose: &PoseConfig) -> Result<PoseHuman, ScenarioError> {
        if let hri_loop::HumanConfig::Paper {
            release_s: Some(_), ..
        } = c.human
        {
            return Err(invalid(
                "human.release_s",
                "a release of the grip acts on the force alone; a pose scenario's human holds \
                 the tool throughout",
            ));
        }
        Ok(PoseLimb {
            position: ConfiguredHuman::<3>::new(&c.human, c.simulation.loop_kind)?,
            orientation: pose.human.gains()?,
        })
    }

    /// The posture task: required on a seven-joint arm (one joint beyond the whole pose),
    /// refused on a six-joint one, which has no null space left for it.
    fn posture<const N: usize>(
        c: &ArmScenarioConfig,
    ) -> Result<Option<hri_manipulator::PostureTask<N>>, ScenarioError> {
        match (c.robot.posture_task::<N>()?, N > POSE_MIN_JOINTS) {
            (Some(_), false) => Err(invalid(
                "robot.posture",
                format!(
                    "a {N}-joint arm has no null space beyond the whole pose: its posture task \
                     would act on nothing; remove [robot.posture]"
                ),
            )),
            (None, true) => Err(invalid(
                "robot.posture",
                format!(
                    "required: the {N}-joint arm has a {}-dimensional null space beyond the \
                     whole pose, which drifts without a posture task",
                    N - POSE_MIN_JOINTS
                ),
            )),
            (p, _) => Ok(p),
        }
    }

    fn plant<const N: usize>(
        c: &ArmScenarioConfig,
        (chain, weighed): (SerialChain<N>, Option<SerialChain<N>>),
        base: &Matrix3<f64>,
        posture: Option<hri_manipulator::PostureTask<N>>,
        human: PoseHuman,
        plan: PosePlan,
    ) -> Result<PosePlantOf<N>, ScenarioError> {
        let limit = |i: usize| chain.joints()[i].limits;
        let limits = std::array::from_fn(|i| (limit(i).lower, limit(i).upper));
        let watch = hri_loop::JointWatch::new(
            std::array::from_fn(|i| limit(i).velocity),
            std::array::from_fn(|i| limit(i).effort),
            c.robot.speed_effort_limits,
        );
        let names = chain.joints().iter().map(|j| j.name.clone()).collect();
        let units = crate::joint_units(&chain);
        let pose = |ch| ToolPose::new(ch, base).map_err(|e| invalid("pose", e));
        let arm = RedundantArm::new(pose(chain)?, posture);
        let weighed = match weighed {
            Some(w) => Some(RedundantArm::new(pose(w)?, None)),
            None => None,
        };
        Ok(ArmPlant::new(arm, human, plan, limits)
            .with_joint_names(names)
            .with_joint_units(units)
            .with_compensation(weighed)
            .with_joint_watch(watch)
            .with_singular_advice(crate::singular_advice(&c.desired)))
    }

    /// The start posture `q(0)` (rad).
    pub fn start_posture(&self) -> Vec<f64> {
        fn q0<const N: usize>(l: &PoseLoop<N>) -> Vec<f64> {
            l.parts().plant0[..N].to_vec()
        }
        each_pose_arm!(&self.arm, l => q0(l))
    }

    /// The chart's centre `R_c`: the orientation rows of the task are `x_o = log(R R_cᵀ)` of the
    /// tool's rotation `R` ([`hri_so3::chart`]), the plan's `φ(t)` (`R_d = exp(φ) R_c`); a
    /// controller fed from outside (a robot's `O_T_EE`) takes the rotation in these coordinates.
    pub fn chart_centre(&self) -> Matrix3<f64> {
        each_pose_arm!(&self.arm, l => *l.parts().plant.arm().arm().centre())
    }

    /// The arm's number of joints.
    pub fn joints(&self) -> usize {
        fn n<const N: usize>(_: &PoseLoop<N>) -> usize {
            N
        }
        each_pose_arm!(&self.arm, l => n(l))
    }

    /// The closed loop when the arm has `N` joints (for benchmarks and users who drive the
    /// integration themselves); `None` for another count.
    pub fn pose_loop<const N: usize>(&self) -> Option<&PoseLoop<N>> {
        each_pose_arm!(&self.arm, l => (&**l as &dyn std::any::Any).downcast_ref::<PoseLoop<N>>())
    }
}

/// The inner loop's modes at the start posture against the run's step, on both kinds of axes
/// ([`crate::MAX_POSTURE_MODE_PER_STEP`], as the position's task modes): the position's axes
/// on the least eigenvalue of the pose's inertia `Λ₆`'s position block (kg), the orientation's
/// on its rotation block's (kg·m²), with `K_s`, `K1` under the scheme and `D_o`, `K_o` under a
/// fixed rotational impedance.
fn check_pose_modes<const N: usize>(
    chain: &SerialChain<N>,
    inner: &hri_blf::InnerLoopConfig,
    q0: &SVector<f64, N>,
    simulation: &hri_loop::SimulationConfig,
) -> Result<(), ScenarioError> {
    let Some(step) = loop_step_s(simulation) else {
        return Ok(());
    };
    let m = hri_manipulator::Manipulator::joint_inertia(chain, q0);
    let j = chain.tool_jacobian6(&mut ChainData::new(), q0);
    let Ok(os) = hri_manipulator::OperationalSpace::<N, 6>::new(&m, &j) else {
        return Ok(());
    };
    let lam = os.task_inertia();
    let least = |r: usize| {
        lam.fixed_view::<3, 3>(r, r)
            .into_owned()
            .symmetric_eigenvalues()
            .min()
    };
    let (lp, lo) = (least(0), least(3));
    let scheme = |i: usize| TaskMode {
        field: format!("inner.ks[{i}]"),
        with: format!("with inner.k1[{i}] = {:e}", inner.k1[i]),
        damping: inner.ks[i],
        stiffness: inner.ks[i] * inner.k1[i],
        inertia: if i < 3 {
            (lp, "mass", "kg")
        } else {
            (lo, "inertia", "kg·m²")
        },
    };
    let fixed = |i: usize, k: &[f64], d: &[f64]| TaskMode {
        field: format!("inner.orientation_law.damping_n_m_s_per_rad[{i}]"),
        with: format!(
            "with inner.orientation_law.stiffness_n_m_per_rad[{i}] = {:e}",
            k[i]
        ),
        damping: d[i],
        stiffness: k[i],
        inertia: (lo, "inertia", "kg·m²"),
    };
    let axes = (0..6).map(|i| match &inner.orientation_law {
        Some(hri_blf::OrientationLaw::FixedImpedance {
            stiffness_n_m_per_rad: k,
            damping_n_m_s_per_rad: d,
        }) if i >= 3 => fixed(i - 3, k, d),
        _ => scheme(i),
    });
    check_modes(step, axes)
}

impl Study<6> for PoseScenario {
    type Config = ArmScenarioConfig;
    const KIND: &'static str = "pose";

    /// Validate a pose scenario (an arm scenario with `[pose]`). Every error names the field.
    fn new(config: ArmScenarioConfig) -> Result<Self, ScenarioError> {
        check_name(&config.name)?;
        check_run(&config.time, &config.simulation)?;
        let Some(pose) = config.pose.clone() else {
            return Err(invalid(
                "pose",
                "a pose scenario has a [pose] section (the plan's orientation and the human's \
                 torque); without one it is the arm study of the tool point",
            ));
        };
        let robot = config.robot.load()?;
        let n = robot.joint_names().len();
        let arm = match n {
            6 => {
                let (chain, weighed) = robot.chains::<6>()?;
                PoseArm::J6(Box::new(Self::setup(&config, &pose, chain, weighed)?))
            }
            7 => {
                let (chain, weighed) = robot.chains::<7>()?;
                PoseArm::J7(Box::new(Self::setup(&config, &pose, chain, weighed)?))
            }
            n if n < POSE_MIN_JOINTS => {
                return Err(invalid(
                    "pose",
                    format!(
                        "the arm has {n} joints: the whole pose has six axes, so a pose task \
                         needs six joints at least ({})",
                        robot.joint_names().join(", ")
                    ),
                ));
            }
            _ => return Err(robot.count_error()),
        };
        Ok(Self { config, arm })
    }

    fn config(&self) -> &ArmScenarioConfig {
        &self.config
    }

    fn kappa_e_m(&self) -> f64 {
        self.config.inner.kappa_e_m
    }

    fn run(&self) -> ScenarioRun<6> {
        each_pose_arm!(&self.arm, l => l.run())
    }

    fn run_until(&self, t_pause_s: f64) -> Result<Progress<6>, ScenarioError> {
        each_pose_arm!(&self.arm, l => l.run_until(t_pause_s))
    }

    fn resume(
        &self,
        ck: Checkpoint<6>,
        t_pause_s: Option<f64>,
    ) -> Result<Progress<6>, ScenarioError> {
        each_pose_arm!(&self.arm, l => l.resume(ck, t_pause_s))
    }

    fn desired_at(&self, t: f64) -> Desired<6> {
        each_pose_arm!(&self.arm, l => l.parts().plant.plan().at(t))
    }

    fn human_force(&self, s: &HumanSignals<6>) -> SVector<f64, 6> {
        each_pose_arm!(&self.arm, l => l.parts().plant.human_force(s))
    }
}
