//! Validating a [`ScenarioConfig`] into a runnable [`Scenario`], and running it.

use crate::ScenarioError;
use crate::config::{HumanConfig, IntegratorConfig, LoopConfig, ScenarioConfig, TrajectoryConfig};
use crate::coupled::{ContinuousClosedLoop, Interface};
use crate::plant::ArmPlant;
use crate::run::ScenarioRun;
use crate::study::{Checkpoint, ClosedLoop, LoopParts, Progress, Study, loop_step_s, run_times};
use crate::trajectory::Noise;
use hri_blf::{ControlLaw, InnerLoop};
use hri_config::{Problem, ValueError, finite, non_negative, positive};
use hri_human::{ConstantGains, HumanLimb, HumanSignals, PaperGains, SimplifiedLimb};
use hri_impedance::{ImpedanceLoop, ImpedanceMode, OuterSignals, StartError};
use hri_manipulator::{CartesianModel, Manipulator, TwoLinkArm};
use nalgebra::{SVector, Vector2};

/// The human limb a configuration describes: eq. (4) with paper or constant gains, optionally
/// letting go during an interval, in `M` task axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConfiguredHuman<const M: usize = 2> {
    model: HumanModel<M>,
    release: Option<[f64; 2]>,
    mass: SVector<f64, M>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum HumanModel<const M: usize> {
    Paper(SimplifiedLimb<PaperGains>),
    Constant(SimplifiedLimb<ConstantGains<M>>),
}

impl<const M: usize> ConfiguredHuman<M> {
    /// Validate `[human]` (`loop_kind`: a limb mass needs the sampled loop).
    pub fn new(c: &HumanConfig<M>, loop_kind: LoopConfig) -> Result<Self, ScenarioError> {
        Ok(match *c {
            HumanConfig::Paper {
                gains,
                release_s,
                limb_mass_kg,
            } => {
                gains.validate().map_err(ScenarioError::Human)?;
                check_interval("human.release_s", release_s)?;
                Self {
                    model: HumanModel::Paper(SimplifiedLimb::new(gains)),
                    release: release_s,
                    mass: limb_mass(limb_mass_kg, loop_kind)?,
                }
            }
            HumanConfig::Constant {
                damping_n_s_m,
                stiffness_n_m,
                release_s,
                limb_mass_kg,
            } => {
                let g = hri_human::constant_gains::<M>(&damping_n_s_m, &stiffness_n_m)
                    .map_err(ScenarioError::Human)?;
                check_interval("human.release_s", release_s)?;
                Self {
                    model: HumanModel::Constant(SimplifiedLimb::new(g)),
                    release: release_s,
                    mass: limb_mass(limb_mass_kg, loop_kind)?,
                }
            }
        })
    }
}

impl<const M: usize> HumanLimb<M> for ConfiguredHuman<M> {
    #[inline]
    fn force_static(&self, s: &HumanSignals<M>) -> SVector<f64, M> {
        if let Some([a, b]) = self.release {
            if s.t >= a && s.t < b {
                return SVector::zeros();
            }
        }
        match &self.model {
            HumanModel::Paper(h) => h.force_static(s),
            HumanModel::Constant(h) => h.force_static(s),
        }
    }

    /// `M_H` of (3). With the paper's gains the mass engages with the same onset ramp `K_in`
    /// as the damping and stiffness (the grasp tightens gradually); with constant gains it is
    /// constant. Zero while the human has let go.
    #[inline]
    fn limb_inertia(&self, t: f64) -> nalgebra::SMatrix<f64, M, M> {
        if let Some([a, b]) = self.release {
            if t >= a && t < b {
                return nalgebra::SMatrix::zeros();
            }
        }
        // Model (4) (no limb mass, the continuous loop's only case): skip the ramp's expm1.
        if self.mass == SVector::<f64, M>::zeros() {
            return nalgebra::SMatrix::zeros();
        }
        let k = match &self.model {
            HumanModel::Paper(h) => hri_human::onset_ramp(h.gains.ramp_rate_per_s, t),
            HumanModel::Constant(_) => 1.0,
        };
        nalgebra::SMatrix::from_diagonal(&(self.mass * k))
    }
}

/// The planar study's plant: the two-link arm, the configured human and the planar path.
pub type PlanarPlant = ArmPlant<TwoLinkArm, ConfiguredHuman, TrajectoryConfig, 2, 2>;

/// The planar study's continuous closed loop ([`Scenario::continuous_system`]).
pub type PlanarLoop = ContinuousClosedLoop<PlanarPlant, 2>;

/// A validated scenario, ready to run any number of times (each run starts from the same state).
#[derive(Debug, Clone)]
pub struct Scenario {
    config: ScenarioConfig,
    arm: TwoLinkArm,
    human: ConfiguredHuman,
    inner: InnerLoop<2>,
    outer: ImpedanceLoop<2>,
    q0: Vector2<f64>,
    qd0: Vector2<f64>,
}

fn invalid(field: impl Into<String>, message: impl ToString) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.into(),
        message: message.to_string(),
    }
}

fn finite2(field: &str, v: [f64; 2]) -> Result<(), ValueError> {
    hri_config::each(field, &v, finite)
}

fn check_interval(field: &str, iv: Option<[f64; 2]>) -> Result<(), ScenarioError> {
    if let Some([a, b]) = iv {
        if !(a.is_finite() && b.is_finite() && a >= 0.0 && a < b) {
            return Err(invalid(
                field,
                format!("need 0 <= start < end, got [{a}, {b}]"),
            ));
        }
    }
    Ok(())
}

/// The longest scenario name: a file stem that fits every file system with room for suffixes.
pub const MAX_NAME_LEN: usize = 64;

/// A scenario's name is the stem of the files written for it, so it must be a plain file name:
/// 1 to [`MAX_NAME_LEN`] ASCII letters, digits, `-`, `_` and `.`, starting with a letter or digit,
/// without `..`, not ending in `.` or `.incomplete` (the suffix of a partial trace), and not a
/// device name that Windows reserves (`CON`, `PRN`, `AUX`, `NUL`, `COM0`-`COM9`, `LPT0`-`LPT9`,
/// in any case, with or without an extension).
pub fn check_name(name: &str) -> Result<(), ScenarioError> {
    let bad = |why: &str| Err(invalid("name", format!("{name:?} {why}")));
    if name.is_empty() {
        return bad("is empty: give a file stem such as \"my-run\"");
    }
    if name.len() > MAX_NAME_LEN {
        return bad(&format!(
            "is {} characters long, more than {MAX_NAME_LEN}",
            name.len()
        ));
    }
    if let Some(ch) = name
        .chars()
        .find(|ch| !(ch.is_ascii_alphanumeric() || matches!(ch, '-' | '_' | '.')))
    {
        return bad(&format!(
            "holds {ch:?}: a name is a file stem of ASCII letters, digits, `-`, `_` and `.` \
             (no path separators)"
        ));
    }
    if !name.starts_with(|ch: char| ch.is_ascii_alphanumeric()) {
        return bad("must start with a letter or digit");
    }
    if name.contains("..") || name.ends_with('.') {
        return bad("must not contain `..` or end in `.`");
    }
    if name.ends_with(".incomplete") {
        return bad("must not end in `.incomplete`, the suffix of a partial trace");
    }
    let stem = name.split('.').next().unwrap_or(name).to_ascii_uppercase();
    let reserved = matches!(stem.as_str(), "CON" | "PRN" | "AUX" | "NUL")
        || ((stem.starts_with("COM") || stem.starts_with("LPT"))
            && stem.len() == 4
            && stem.as_bytes()[3].is_ascii_digit());
    if reserved {
        return bad("is a device name reserved on Windows");
    }
    Ok(())
}

/// Whether `span` is a whole number (at least one) of `step`s, to a millionth of a step: the
/// grids the loops run on (RK4 steps per output interval or per controller period, periods per
/// run) are honoured exactly only then.
fn whole_multiple(span: f64, step: f64) -> bool {
    let ratio = span / step;
    let n = ratio.round();
    n >= 1.0 && (ratio - n).abs() <= 1e-6
}

/// The limb mass of model (3): finite, non-negative, and only with the sampled loop.
fn limb_mass<const M: usize>(
    m: [f64; M],
    loop_kind: LoopConfig,
) -> Result<SVector<f64, M>, ScenarioError> {
    for (i, &v) in m.iter().enumerate() {
        non_negative(&format!("human.limb_mass_kg[{i}]"), v)?;
    }
    if m.iter().any(|&v| v > 0.0) && matches!(loop_kind, LoopConfig::Continuous) {
        return Err(invalid(
            "human.limb_mass_kg",
            "a limb mass (model (3)) needs simulation.loop.kind = \"sampled\": in the continuous loop the measured force would depend on the acceleration it causes (an algebraic loop)",
        ));
    }
    Ok(SVector::from(m))
}

/// The most a path's phase may advance in one step of the run (rad): 0.1, at least 63 steps a
/// revolution (**beyond the paper**; a bound of this project's, documented in
/// docs/robustness.md). A path faster than that is not resolved by the run's own step: its
/// first samples would jump the plan by a sizeable part of a revolution, the loop would fault
/// within milliseconds and the fault would name a controller state, not the path.
pub const MAX_PATH_PHASE_PER_STEP_RAD: f64 = 0.1;

/// A path's angular rate `rate_rad_s` (at `field`) that the run's step resolves:
/// `|ω| · step ≤` [`MAX_PATH_PHASE_PER_STEP_RAD`] for the step of [`loop_step_s`].
pub fn check_path_rate(
    field: &str,
    rate_rad_s: f64,
    simulation: &crate::config::SimulationConfig,
) -> Result<(), ScenarioError> {
    let Some(step) = loop_step_s(simulation) else {
        return Ok(());
    };
    let limit = MAX_PATH_PHASE_PER_STEP_RAD / step;
    if rate_rad_s.abs() > limit {
        return Err(ScenarioError::Value(ValueError::new(
            field,
            Problem::Implausible {
                value: rate_rad_s,
                limit,
                reason: format!(
                    "a step of {step} s (the RK4 step or the controller period) resolves a path \
                     of at most {MAX_PATH_PHASE_PER_STEP_RAD} rad per step: give a slower path \
                     or a shorter step"
                ),
            },
        )));
    }
    Ok(())
}

/// The checks of `[time]` and `[simulation]` every scenario shares: positive times that fit
/// together, a step or a controller period that divides them into whole steps, and no more
/// steps than a run may take.
pub fn check_run(
    time: &crate::config::TimeConfig,
    simulation: &crate::config::SimulationConfig,
) -> Result<(), ScenarioError> {
    // Times.
    positive("time.t_final_s", time.t_final_s)?;
    positive("time.output_interval_s", time.output_interval_s)?;
    if time.output_interval_s > time.t_final_s {
        return Err(invalid(
            "time.output_interval_s",
            format!(
                "{} s exceeds time.t_final_s = {} s",
                time.output_interval_s, time.t_final_s
            ),
        ));
    }
    // The times are valid by now; what the simulator's own check adds is the trace's row
    // limit (the trace is allocated up front).
    run_times(time).validate().map_err(ScenarioError::Times)?;
    non_negative("time.settle_time_s", time.settle_time_s)?;
    if time.settle_time_s >= time.t_final_s {
        return Err(invalid(
            "time.settle_time_s",
            format!(
                "{} s must be below time.t_final_s = {} s",
                time.settle_time_s, time.t_final_s
            ),
        ));
    }
    // Integrator and loop. A step (or a sample period) so small that the run would never end is refused: a typo
    // such as `dt_s = 1e-12` would otherwise hang the caller.
    let too_many = |field: &str, count: f64, what: &str| {
        if count > Scenario::MAX_STEPS as f64 {
            Err(invalid(
                field,
                format!(
                    "gives {count:.3e} {what} over time.t_final_s = {} s, more than the {:e} a \
                         run may take",
                    time.t_final_s,
                    Scenario::MAX_STEPS as f64
                ),
            ))
        } else {
            Ok(())
        }
    };
    let step = match simulation.integrator {
        IntegratorConfig::Rk4 { dt_s } => {
            positive("simulation.integrator.dt_s", dt_s)?;
            if dt_s > time.t_final_s {
                return Err(invalid(
                    "simulation.integrator.dt_s",
                    format!("{dt_s} s exceeds time.t_final_s = {} s", time.t_final_s),
                ));
            }
            too_many(
                "simulation.integrator.dt_s",
                time.t_final_s / dt_s,
                "integration steps",
            )?;
            Some(dt_s)
        }
        IntegratorConfig::Dopri5 {
            rtol,
            atol,
            h_max_s,
        } => {
            positive("simulation.integrator.rtol", rtol)?;
            positive("simulation.integrator.atol", atol)?;
            if let Some(h) = h_max_s {
                positive("simulation.integrator.h_max_s", h)?;
                too_many(
                    "simulation.integrator.h_max_s",
                    time.t_final_s / h,
                    "steps at least",
                )?;
            }
            None
        }
    };
    if let LoopConfig::Sampled { rate_hz } = simulation.loop_kind {
        positive("simulation.loop.rate_hz", rate_hz)?;
        too_many(
            "simulation.loop.rate_hz",
            time.t_final_s * rate_hz,
            "controller samples",
        )?;
        let period = 1.0 / rate_hz;
        if period > time.t_final_s {
            return Err(invalid(
                "simulation.loop.rate_hz",
                format!("period {period} s exceeds time.t_final_s"),
            ));
        }
        let ratio = time.output_interval_s / period;
        if ratio.round() < 1.0 || (ratio - ratio.round()).abs() > 1e-6 * ratio {
            return Err(invalid(
                "time.output_interval_s",
                format!(
                    "{} s is not a whole multiple of the controller period {period} s",
                    time.output_interval_s
                ),
            ));
        }
        if !whole_multiple(time.t_final_s, period) {
            return Err(invalid(
                "time.t_final_s",
                format!(
                    "{} s is not a whole multiple of the controller period {period} s \
                         (simulation.loop.rate_hz = {rate_hz}): the last period would be cut short",
                    time.t_final_s
                ),
            ));
        }
        if let Some(dt) = step {
            if !whole_multiple(period, dt) {
                return Err(invalid(
                    "simulation.integrator.dt_s",
                    format!(
                        "{dt} s does not divide the controller period {period} s \
                             (simulation.loop.rate_hz = {rate_hz}) into whole steps: the plant is \
                             integrated in equal steps over each period, so the step used would \
                             not be {dt} s; give the period or a whole fraction of it"
                    ),
                ));
            }
        }
    } else if let Some(dt) = step {
        if !whole_multiple(time.output_interval_s, dt) {
            return Err(invalid(
                "simulation.integrator.dt_s",
                format!(
                    "{dt} s does not divide time.output_interval_s = {} s into whole steps: \
                         the trace is recorded on the step grid, so the step used would not be \
                         {dt} s; give the output interval or a whole fraction of it (or set \
                         time.output_interval_s to a whole multiple of the step)",
                    time.output_interval_s
                ),
            ));
        }
    }
    if let Some(dt) = step {
        if !whole_multiple(time.t_final_s, dt) {
            return Err(invalid(
                "simulation.integrator.dt_s",
                format!(
                    "{dt} s does not divide time.t_final_s = {} s into whole steps: the last \
                         step would be cut short",
                    time.t_final_s
                ),
            ));
        }
    }
    Ok(())
}

/// Theorem 2's precondition `‖e1(0)‖ < κ_e` for the barrier law (24): `e10` is `‖e1(0)‖`,
/// `what` says what it is made of, for the message.
pub fn check_barrier_start(
    inner: &hri_blf::InnerLoopConfig,
    e10: f64,
    what: impl FnOnce() -> String,
) -> Result<(), ScenarioError> {
    if inner.law == ControlLaw::Barrier && !(e10 < inner.kappa_e_m) {
        return Err(invalid(
            "inner.kappa_e_m",
            format!(
                "κ_e = {} m must exceed ‖e1(0)‖ = {e10} m (Theorem 2), ‖e1(0)‖ = {}",
                inner.kappa_e_m,
                what()
            ),
        ));
    }
    Ok(())
}

/// The outer loop of `[outer]`, its start `[x_b, ẋ_b]` checked: adaptive or fixed as
/// configured; the fixed-at-start mode frozen at the signals `start` gives for `t = 0` (called
/// only in that mode).
pub fn outer_loop<const M: usize>(
    c: &hri_impedance::ImpedanceConfig,
    x_b: &[f64],
    x_b_dot: &[f64],
    start: impl FnOnce() -> Result<OuterSignals<M>, ScenarioError>,
) -> Result<ImpedanceLoop<M>, ScenarioError> {
    let outer = if matches!(c.mode, ImpedanceMode::FixedAtStart { .. }) {
        ImpedanceLoop::<M>::fixed_at_start(c, 0.0, x_b, x_b_dot, &start()?).map_err(
            |e| match e {
                StartError::Config(e) => ScenarioError::Outer(e),
                other => ScenarioError::Frozen(other),
            },
        )?
    } else {
        ImpedanceLoop::<M>::new(c).map_err(ScenarioError::Outer)?
    };
    // The start is checked here, once: the loops' start states are built from it later.
    outer
        .initial_state(x_b, x_b_dot)
        .map_err(ScenarioError::OuterStart)?;
    Ok(outer)
}

impl Scenario {
    /// The most integration steps (RK4 steps, DOPRI5 steps implied by `h_max_s`, controller
    /// samples) a run may take: 10⁹, hours of computation (the paper's study takes 5 × 10⁴).
    pub const MAX_STEPS: u64 = 1_000_000_000;

    /// Parse and validate a TOML scenario.
    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        Self::new(ScenarioConfig::from_toml(text)?)
    }

    /// Validate a configuration. Every error names the field and the value.
    pub fn new(config: ScenarioConfig) -> Result<Self, ScenarioError> {
        let c = &config;
        check_name(&c.name)?;
        check_run(&c.time, &c.simulation)?;
        // Plant.
        let arm = TwoLinkArm::new(c.robot.arm).map_err(ScenarioError::Robot)?;
        finite2("initial.x_m", c.initial.x_m)?;
        finite2("initial.x_dot_m_s", c.initial.x_dot_m_s)?;
        finite2("initial.x_b_m", c.initial.x_b_m)?;
        finite2("initial.x_b_dot_m_s", c.initial.x_b_dot_m_s)?;
        let x0 = Vector2::from(c.initial.x_m);
        let q0 = arm
            .inverse_kinematics(&x0, c.robot.elbow)
            .map_err(ScenarioError::Start)?;
        let qd0 = arm
            .joint_velocity(&q0, &Vector2::from(c.initial.x_dot_m_s))
            .map_err(ScenarioError::Start)?;
        // Desired trajectory.
        match c.desired {
            TrajectoryConfig::Circle {
                centre_m,
                radius_m,
                angular_rate_rad_s,
                phase_rad,
            } => {
                finite2("desired.centre_m", centre_m)?;
                positive("desired.radius_m", radius_m)?;
                if !angular_rate_rad_s.is_finite() {
                    return Err(invalid(
                        "desired.angular_rate_rad_s",
                        format!("must be finite, got {angular_rate_rad_s}"),
                    ));
                }
                if !phase_rad.is_finite() {
                    return Err(invalid(
                        "desired.phase_rad",
                        format!("must be finite, got {phase_rad}"),
                    ));
                }
                // Finite parameters can still give an infinite x_d, ẋ_d = rω or ẍ_d = rω².
                let reach = centre_m[0].abs().max(centre_m[1].abs()) + radius_m;
                if !reach.is_finite() {
                    return Err(invalid(
                        "desired.radius_m",
                        format!("{radius_m} m about centre {centre_m:?} m overflows x_d"),
                    ));
                }
                check_path_rate(
                    "desired.angular_rate_rad_s",
                    angular_rate_rad_s,
                    &c.simulation,
                )?;
                let w = angular_rate_rad_s.abs();
                if !(radius_m * w * w).is_finite() {
                    return Err(invalid(
                        "desired.angular_rate_rad_s",
                        format!(
                            "{angular_rate_rad_s} rad/s on radius {radius_m} m overflows ẍ_d = −rω²"
                        ),
                    ));
                }
            }
            TrajectoryConfig::Fixed { position_m } => finite2("desired.position_m", position_m)?,
        }
        // Human.
        let human = ConfiguredHuman::new(&c.human, c.simulation.loop_kind)?;
        // Disturbances.
        let d = &c.disturbances;
        non_negative("disturbances.force_noise_n", d.force_noise_n)?;
        non_negative("disturbances.position_noise_m", d.position_noise_m)?;
        non_negative("disturbances.velocity_noise_m_s", d.velocity_noise_m_s)?;
        finite2("disturbances.force_bias_n", d.force_bias_n)?;
        if let Some(l) = d.force_limit_n {
            positive("disturbances.force_limit_n", l)?;
        }
        if let Some([p, w, m]) = d.force_spikes {
            positive("disturbances.force_spikes[0] (period_s)", p)?;
            positive("disturbances.force_spikes[1] (duration_s)", w)?;
            if !m.is_finite() || w >= p {
                return Err(invalid(
                    "disturbances.force_spikes",
                    format!("need a finite magnitude and duration < period, got [{p}, {w}, {m}]"),
                ));
            }
        }
        let noisy = d.force_noise_n > 0.0 || d.position_noise_m > 0.0 || d.velocity_noise_m_s > 0.0;
        if noisy && matches!(c.simulation.loop_kind, LoopConfig::Continuous) {
            return Err(invalid(
                "disturbances",
                "measurement noise needs simulation.loop.kind = \"sampled\" (white noise has no meaning inside a continuous right-hand side)",
            ));
        }
        // Controllers.
        let inner = InnerLoop::<2>::new(&c.inner).map_err(ScenarioError::Inner)?;
        let d0 = c.desired.at(0.0);
        let x_m0 = d0.p + Vector2::from(c.initial.x_b_m);
        check_barrier_start(&c.inner, (x_m0 - x0).norm(), || {
            format!(
                "‖x_m(0) − x(0)‖, with x(0) = `initial.x_m` = {:?} m and x_m(0) = x_d(0) + \
                 `initial.x_b_m` = {:?} m",
                c.initial.x_m,
                [x_m0[0], x_m0[1]],
            )
        })?;
        // The fixed baseline: the network's impedance frozen at t = 0.
        let outer = outer_loop(&c.outer, &c.initial.x_b_m, &c.initial.x_b_dot_m_s, || {
            let xd0 = arm.cartesian_velocity(&q0, &qd0);
            let f0 = human.force(&HumanSignals {
                t: 0.0,
                x: x0,
                x_dot: xd0,
                x_ddot: Vector2::zeros(),
                x_d: d0.p,
            });
            Ok(OuterSignals {
                x: x0,
                x_dot: xd0,
                x_d: d0.p,
                x_d_dot: d0.v,
                x_d_ddot: d0.a,
                f_h: f0,
            })
        })?;
        Ok(Self {
            config,
            arm,
            human,
            inner,
            outer,
            q0,
            qd0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ScenarioConfig {
        &self.config
    }

    /// The plant.
    pub fn arm(&self) -> &TwoLinkArm {
        &self.arm
    }

    /// The inner loop.
    pub fn inner(&self) -> &InnerLoop<2> {
        &self.inner
    }

    /// The outer loop (frozen in the fixed-at-start mode).
    pub fn outer(&self) -> &ImpedanceLoop<2> {
        &self.outer
    }

    /// Initial joint state `(q(0), q̇(0))`.
    pub fn initial_joint_state(&self) -> (Vector2<f64>, Vector2<f64>) {
        (self.q0, self.qd0)
    }

    /// The initial state of the continuous loop ([`Self::continuous_system`]).
    pub fn initial_state(&self) -> Vec<f64> {
        self.continuous_system().1
    }

    /// The planar plant as a [`crate::plant::Plant`]: the arm, the human and the plan.
    pub fn plant(&self) -> PlanarPlant {
        ArmPlant::new(
            self.arm,
            self.human,
            self.config.desired,
            [(f64::NEG_INFINITY, f64::INFINITY); 2],
        )
    }

    /// The sensor and actuator imperfections of `[disturbances]`.
    fn interface(&self) -> Interface<2> {
        let d = &self.config.disturbances;
        Interface {
            force_bias_n: Vector2::from(d.force_bias_n),
            force_spikes: d.force_spikes,
            force_limit_n: d.force_limit_n,
            noise_sd: [d.position_noise_m, d.velocity_noise_m_s, d.force_noise_n],
            noise: Noise::new(d.seed),
        }
    }

    /// The closed loop of this scenario, which [`Study::run`] and the other runs drive.
    pub fn closed_loop(&self) -> ClosedLoop<PlanarPlant, 2> {
        let c = &self.config;
        let rate = match c.desired {
            TrajectoryConfig::Circle {
                angular_rate_rad_s,
                radius_m,
                ..
            } => format!(
                "the plan (desired.angular_rate_rad_s = {angular_rate_rad_s} rad/s on \
                 desired.radius_m = {radius_m} m), "
            ),
            TrajectoryConfig::Fixed { .. } => String::new(),
        };
        let start_drivers = format!(
            "{rate}the start (initial.x_m = {:?} m, initial.x_b_m = {:?} m) and the inner \
             loop's gains (inner.k1 = {:?}, inner.ks = {:?}, inner.kappa_e_m = {})",
            c.initial.x_m, c.initial.x_b_m, c.inner.k1, c.inner.ks, c.inner.kappa_e_m
        );
        ClosedLoop::new(LoopParts {
            name: c.name.clone(),
            plant: self.plant(),
            plant0: [self.q0.as_slice(), self.qd0.as_slice()].concat(),
            inner: self.inner.clone(),
            outer: self.outer.clone(),
            interface: self.interface(),
            x_b0: c.initial.x_b_m,
            x_b_dot0: c.initial.x_b_dot_m_s,
            time: c.time,
            simulation: c.simulation,
            start_drivers,
        })
        // Every part was checked in `new`: cannot fail.
        .expect("the checked scenario")
    }

    /// The continuous closed loop ([`crate::coupled::ContinuousClosedLoop`] of
    /// [`Self::plant`] and both loops) as an [`hri_sim::OdeSystem`], with its initial state,
    /// for users who drive the integration themselves.
    pub fn continuous_system(&self) -> (PlanarLoop, Vec<f64>) {
        self.closed_loop().continuous_system()
    }

    /// Run the scenario to `t_final` (or its first fault; one at the start names the inputs
    /// that set the first samples).
    pub fn run(&self) -> ScenarioRun {
        self.closed_loop().run()
    }

    /// Run from the start and pause at `t_pause_s` ([`ClosedLoop::run_until`]).
    pub fn run_until(&self, t_pause_s: f64) -> Result<Progress, ScenarioError> {
        self.closed_loop().run_until(t_pause_s)
    }

    /// Continue a paused run ([`ClosedLoop::resume`]).
    pub fn resume(
        &self,
        ck: Checkpoint,
        t_pause_s: Option<f64>,
    ) -> Result<Progress, ScenarioError> {
        self.closed_loop().resume(ck, t_pause_s)
    }
}

impl crate::study::StudyConfig for ScenarioConfig {
    fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        ScenarioConfig::from_toml(text)
    }

    fn to_toml(&self) -> String {
        ScenarioConfig::to_toml(self)
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn time(&self) -> &crate::config::TimeConfig {
        &self.time
    }

    fn simulation(&self) -> &crate::config::SimulationConfig {
        &self.simulation
    }

    fn set_name(&mut self, name: String) {
        self.name = name;
    }

    fn canonical() -> Option<Self> {
        Some(crate::paper_adaptive_config())
    }

    fn time_and_simulation_mut(
        &mut self,
    ) -> (
        &mut crate::config::TimeConfig,
        &mut crate::config::SimulationConfig,
    ) {
        (&mut self.time, &mut self.simulation)
    }

    fn with_value(&self, path: &str, value: toml::Value) -> Result<Self, crate::OverrideError> {
        ScenarioConfig::with_value(self, path, value)
    }
}

impl crate::sweep::Sweepable for ScenarioConfig {
    fn check(&self) -> Result<(), ScenarioError> {
        Scenario::new(self.clone()).map(|_| ())
    }

    fn run_variant(self, index: usize) -> crate::sweep::SweepResult {
        crate::sweep::run_one::<Scenario, 2>(index, self)
    }

    fn metric_columns() -> Vec<String> {
        crate::sweep::metric_columns::<2>()
    }
}

impl Study<2> for Scenario {
    type Config = ScenarioConfig;
    const KIND: &'static str = "planar";

    fn new(config: ScenarioConfig) -> Result<Self, ScenarioError> {
        Scenario::new(config)
    }

    fn config(&self) -> &ScenarioConfig {
        &self.config
    }

    fn kappa_e_m(&self) -> f64 {
        self.config.inner.kappa_e_m
    }

    fn run(&self) -> ScenarioRun {
        Scenario::run(self)
    }

    fn run_until(&self, t_pause_s: f64) -> Result<Progress, ScenarioError> {
        Scenario::run_until(self, t_pause_s)
    }

    fn resume(&self, ck: Checkpoint, t_pause_s: Option<f64>) -> Result<Progress, ScenarioError> {
        Scenario::resume(self, ck, t_pause_s)
    }
}
