//! Validating a [`ScenarioConfig`] into a runnable [`Scenario`], and running it.

use crate::config::{ScenarioConfig, TrajectoryConfig};
use hri_blf::InnerLoop;
use hri_config::{ValueError, finite, non_negative, positive};
use hri_human::{HumanLimb, HumanSignals};
use hri_impedance::{ImpedanceLoop, OuterSignals};
use hri_loop::coupled::{ContinuousClosedLoop, Interface};
use hri_loop::plant::ArmPlant;
use hri_loop::sensing::Sensing;
use hri_loop::{
    Checkpoint, ClosedLoop, ConfiguredHuman, LoopConfig, LoopParts, Noise, Progress, ScenarioError,
    ScenarioRun, Study, check_barrier_start, check_name, check_path_rate, check_run, outer_loop,
};
use hri_manipulator::{CartesianModel, Manipulator, TwoLinkArm};
use nalgebra::Vector2;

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
    sensing: Option<Sensing<2, 2>>,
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

impl Scenario {
    /// The most integration steps (RK4 steps, DOPRI5 steps implied by `h_max_s`, controller
    /// samples) a run may take: 10⁹, hours of computation (the paper's study takes 5 × 10⁴).
    pub const MAX_STEPS: u64 = hri_loop::MAX_STEPS;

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
        .with_sensing(self.sensing.clone())
        .with_friction(self.config.robot.joint_friction)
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
}

impl hri_loop::StudyConfig for ScenarioConfig {
    /// Parse a TOML scenario. Errors name the key for wrong types, missing or unknown fields,
    /// and the key with the expected and found lengths for an array of the wrong size
    /// ([`ScenarioError::Shape`]); value checks happen when the scenario is built.
    fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        hri_loop::read_config(text)
    }

    fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# could not serialise: {e}"))
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn time(&self) -> &hri_loop::TimeConfig {
        &self.time
    }

    fn simulation(&self) -> &hri_loop::SimulationConfig {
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
    ) -> (&mut hri_loop::TimeConfig, &mut hri_loop::SimulationConfig) {
        (&mut self.time, &mut self.simulation)
    }

    fn sensing(&self) -> &hri_loop::sensing::SensingConfig {
        &self.sensing
    }

    fn sensing_mut(&mut self) -> &mut hri_loop::sensing::SensingConfig {
        &mut self.sensing
    }
}

impl hri_loop::sweep::Sweepable for ScenarioConfig {
    fn check(&self) -> Result<(), ScenarioError> {
        Scenario::new(self.clone()).map(|_| ())
    }

    fn run_variant(self, index: usize) -> hri_loop::sweep::SweepResult {
        hri_loop::sweep::run_one::<Scenario, 2>(index, self)
    }

    fn metric_columns(&self) -> Vec<String> {
        hri_loop::sweep::metric_columns_sensed::<2>(&self.sensing)
    }
}

impl Study<2> for Scenario {
    type Config = ScenarioConfig;
    const KIND: &'static str = "planar";

    /// Validate a configuration. Every error names the field and the value.
    fn new(config: ScenarioConfig) -> Result<Self, ScenarioError> {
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
        check_desired(&c.desired, &c.simulation)?;
        // Human.
        let human = ConfiguredHuman::new(&c.human, c.simulation.loop_kind)?;
        check_disturbances(&c.disturbances, &c.simulation)?;
        // In the plane `x`-`y`, gravity along `−y`.
        let gravity = nalgebra::Vector3::new(0.0, -c.robot.arm.gravity_m_s2, 0.0);
        let rotation = arm.tool_rotation_in(&mut (), &q0).is_some();
        let sensing = Sensing::new(&c.sensing, &c.simulation, gravity, rotation)?;
        if let Some(f) = &c.robot.joint_friction {
            f.check()
                .map_err(|e| ScenarioError::Value(e.within("robot.joint_friction")))?;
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
            sensing,
        })
    }

    fn config(&self) -> &ScenarioConfig {
        &self.config
    }

    fn kappa_e_m(&self) -> f64 {
        self.config.inner.kappa_e_m
    }

    /// Run the scenario to `t_final` (or its first fault; one at the start names the inputs
    /// that set the first samples).
    fn run(&self) -> ScenarioRun {
        self.closed_loop().run()
    }

    /// Run from the start and pause at `t_pause_s` ([`ClosedLoop::run_until`]).
    fn run_until(&self, t_pause_s: f64) -> Result<Progress, ScenarioError> {
        self.closed_loop().run_until(t_pause_s)
    }

    /// Continue a paused run ([`ClosedLoop::resume`]).
    fn resume(&self, ck: Checkpoint, t_pause_s: Option<f64>) -> Result<Progress, ScenarioError> {
        self.closed_loop().resume(ck, t_pause_s)
    }

    fn desired_at(&self, t: f64) -> hri_loop::Desired<2> {
        hri_loop::plant::Plan::at(&self.config.desired, t)
    }

    fn human_force(&self, s: &HumanSignals<2>) -> Vector2<f64> {
        self.plant().human_force(s)
    }
}

/// `[desired]`: a path whose positions and first two derivatives are finite, at a rate the
/// step resolves.
fn check_desired(
    desired: &TrajectoryConfig,
    simulation: &hri_loop::SimulationConfig,
) -> Result<(), ScenarioError> {
    match *desired {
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
            check_path_rate("desired.angular_rate_rad_s", angular_rate_rad_s, simulation)?;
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
    Ok(())
}

/// `[disturbances]`: noise levels `≥ 0`, finite bias, positive limits, spikes shorter than
/// their period; measurement noise only in the sampled loop.
fn check_disturbances(
    d: &crate::DisturbanceConfig,
    simulation: &hri_loop::SimulationConfig,
) -> Result<(), ScenarioError> {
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
    if noisy && matches!(simulation.loop_kind, LoopConfig::Continuous) {
        return Err(invalid(
            "disturbances",
            "measurement noise needs simulation.loop.kind = \"sampled\" (white noise has no meaning inside a continuous right-hand side)",
        ));
    }
    Ok(())
}
