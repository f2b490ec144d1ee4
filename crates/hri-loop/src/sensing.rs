//! What the controller is given of the human's force (**beyond the paper**, which hands it the
//! exact `f_H`): the `[sensing]` section of every study, and its model on the plant's side.
//!
//! - `exact` (the default): the force the human applies, as every study had it.
//! - `wrench_sensor`: a wrist force/torque sensor at the tool reads, in its own frame, the
//!   human's wrench, the tool's weight (its true mass and centre of mass, quasi-static: the
//!   tool's inertial forces are not modelled), its bias (with a drift) and seeded Gaussian
//!   noise; the controller's [`hri_sensing::WrenchPipeline`] turns that into the force (with
//!   the tool mass *it believes*, which may be wrong on purpose) at the controller's rate.
//! - `joint_torques`: no wrist sensor; the generalised-momentum observer
//!   ([`hri_sensing::MomentumRule`]) on the plant's own joint-space model reads the joints'
//!   positions, velocities and torques (the torques the drives apply at the sample, before its
//!   new command, with seeded noise; integrated as held over the interval, which they are:
//!   [`hri_sensing::TorqueQuadrature::Held`]) and the force is its estimate through the task's damped
//!   pseudo-inverse. A joint friction the model lacks (`robot.joint_friction`, on the
//!   plant's side) is what the observer then takes for an external torque.
//!
//! The plant always applies the true force, and the cost `C` is of it (what the human feels);
//! the controller and the outer loop get the estimate. Sampled loops only: a sensor has sample
//! instants. The run reports the estimate's RMS error and its lag ([`SensingMetrics`]).

use crate::signals::Noise;
use hri_config::{ValueError, each, finite, non_negative, positive};
use hri_manipulator::Manipulator;
use hri_sensing::{
    MomentumRule, ObserverConfig, ObserverFault, ObserverState, PipelineState, SensorFault,
    WrenchPipeline, WrenchSensorConfig,
};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3, Vector6};
use serde::{Deserialize, Serialize};

/// How the wrist sensor's pipeline knows its bias (a field of [`WrenchSensorModel`]).
pub use hri_sensing::BiasConfig;

/// The `[sensing]` section: what the controller sees of the human's force.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
// A configuration read once per scenario: being `Copy` is worth more than its size.
#[allow(clippy::large_enum_variant)]
pub enum SensingConfig {
    /// The force the human applies (the paper's setting; the default).
    #[default]
    Exact,
    /// A wrist force/torque sensor and its pipeline.
    WrenchSensor(WrenchSensorModel),
    /// The momentum observer from the joints' torques.
    JointTorques(JointTorqueModel),
}

impl SensingConfig {
    /// Whether the controller gets the exact force (what a scenario file without `[sensing]`
    /// says).
    pub fn is_exact(&self) -> bool {
        matches!(self, Self::Exact)
    }

    /// The section's kind.
    pub fn kind(&self) -> SensingKind {
        match self {
            Self::Exact => SensingKind::Exact,
            Self::WrenchSensor(_) => SensingKind::WrenchSensor,
            Self::JointTorques(_) => SensingKind::JointTorques,
        }
    }
}

/// A wrist force/torque sensor as it is (the plant's side) and its pipeline as the controller
/// runs it. The sensor's frame is the tool frame (the arm's tool rotation); its origin is
/// where `tool_point_m` is measured from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WrenchSensorModel {
    /// The sensor's true bias at `t = 0` (sensor frame: N, then N·m); 0 by default.
    #[serde(default)]
    pub bias_n_nm: [f64; 6],
    /// The bias's drift, constant (N/s, then N·m/s); 0 by default.
    #[serde(default)]
    pub bias_drift_n_nm_per_s: [f64; 6],
    /// The standard deviation of the noise on each force component (N), `≥ 0`.
    #[serde(default)]
    pub noise_sd_n: f64,
    /// The standard deviation of the noise on each torque component (N·m), `≥ 0`.
    #[serde(default)]
    pub noise_sd_n_m: f64,
    /// The noise generator's seed.
    #[serde(default)]
    pub seed: u64,
    /// The tool's true mass beyond the sensor (kg), `≥ 0`.
    #[serde(default)]
    pub tool_mass_kg: f64,
    /// The tool's true centre of mass (sensor frame, m).
    #[serde(default)]
    pub tool_com_m: [f64; 3],
    /// The tool point, where the human holds the tool and the task's `x` is (sensor frame, m).
    #[serde(default)]
    pub tool_point_m: [f64; 3],
    /// How the pipeline knows the bias: `{ kind = "zero_at", t_s }` (zeroed at the first sample
    /// at or after `t_s`, the human not touching the tool then) or `{ kind = "given",
    /// wrench_n_nm }`.
    pub bias: BiasConfig,
    /// The tool mass the pipeline removes (kg), when not the true one (a wrong mass to study).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub believed_tool_mass_kg: Option<f64>,
    /// The tool's centre of mass the pipeline assumes (m), when not the true one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub believed_tool_com_m: Option<[f64; 3]>,
    /// The pipeline's first-order low-pass cut-off (Hz), below half the controller's rate;
    /// none when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cutoff_hz: Option<f64>,
    /// The pipeline's dead-band on the force's norm (N); 0: none.
    #[serde(default)]
    pub dead_band_n: f64,
    /// The pipeline's dead-band on the torque's norm (N·m); 0: none.
    #[serde(default)]
    pub dead_band_n_m: f64,
}

impl WrenchSensorModel {
    /// An ideal sensor (no bias, drift, noise or tool; no filter or dead-band) whose pipeline
    /// knows its bias as `bias` says: the start of a study that changes one thing.
    pub fn ideal(bias: BiasConfig) -> Self {
        Self {
            bias_n_nm: [0.0; 6],
            bias_drift_n_nm_per_s: [0.0; 6],
            noise_sd_n: 0.0,
            noise_sd_n_m: 0.0,
            seed: 0,
            tool_mass_kg: 0.0,
            tool_com_m: [0.0; 3],
            tool_point_m: [0.0; 3],
            bias,
            believed_tool_mass_kg: None,
            believed_tool_com_m: None,
            cutoff_hz: None,
            dead_band_n: 0.0,
            dead_band_n_m: 0.0,
        }
    }
}

impl JointTorqueModel {
    /// The observer of gain `gain_per_s` (1/s), undamped, with no singularity bound and
    /// noise-free torques.
    pub fn with_gain(gain_per_s: f64) -> Self {
        Self {
            gain_per_s,
            pinv_damping_m: 0.0,
            singular_below: 0.0,
            torque_noise_sd_n_m: 0.0,
            seed: 0,
        }
    }
}

/// The momentum observer from the joints' torques.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointTorqueModel {
    /// The observer's gain `K_O` (1/s), `> 0`.
    pub gain_per_s: f64,
    /// The damping `λ` of the wrench's pseudo-inverse (m), `≥ 0`; 0 by default.
    #[serde(default)]
    pub pinv_damping_m: f64,
    /// The task Jacobian's least singular value below which no force is given (zero), `≥ 0`;
    /// 0 by default.
    #[serde(default)]
    pub singular_below: f64,
    /// The standard deviation of the noise on each joint torque read (N·m), `≥ 0`.
    #[serde(default)]
    pub torque_noise_sd_n_m: f64,
    /// The noise generator's seed.
    #[serde(default)]
    pub seed: u64,
}

/// An unmodelled friction on every joint (the same on each): `τ_f = b q̇ + f_c tanh(q̇ / ε)`,
/// opposing the motion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointFriction {
    /// `b` (N·m·s/rad), `≥ 0`.
    #[serde(default)]
    pub viscous_n_m_s_per_rad: f64,
    /// `f_c` (N·m), `≥ 0`.
    #[serde(default)]
    pub coulomb_n_m: f64,
    /// `ε` (rad/s), `> 0`: the speed over which the Coulomb term turns (smooth, so that the
    /// plant stays an ODE).
    pub smoothing_rad_s: f64,
}

impl JointFriction {
    /// `τ_f(q̇)`.
    pub fn torque<const N: usize>(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        qd.map(|w| {
            self.viscous_n_m_s_per_rad * w + self.coulomb_n_m * (w / self.smoothing_rad_s).tanh()
        })
    }

    /// Every field in its range (the error names it).
    pub fn check(&self) -> Result<(), ValueError> {
        non_negative("viscous_n_m_s_per_rad", self.viscous_n_m_s_per_rad)?;
        non_negative("coulomb_n_m", self.coulomb_n_m)?;
        positive("smoothing_rad_s", self.smoothing_rad_s)?;
        Ok(())
    }
}

/// The kind of a `[sensing]` section, as the file names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensingKind {
    /// `exact`.
    Exact,
    /// `wrench_sensor`.
    WrenchSensor,
    /// `joint_torques`.
    JointTorques,
}

impl SensingKind {
    /// The kind as the file names it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::WrenchSensor => "wrench_sensor",
            Self::JointTorques => "joint_torques",
        }
    }
}

/// A sample the sensing model cannot use (real-time: `Copy`).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SensingFault {
    /// The wrist sensor's pipeline refused the reading.
    #[error("sensing: {0}")]
    Sensor(#[from] SensorFault),
    /// The momentum observer refused the sample.
    #[error("sensing: {0}")]
    Observer(#[from] ObserverFault),
}

/// The estimate's figures over a run (beyond the paper), beside the cost of the true force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensingMetrics {
    /// What the controller saw.
    pub kind: SensingKind,
    /// RMS over the samples of `‖f̂ − f_H‖` on the force's rows (N).
    pub rms_error_n: f64,
    /// RMS of the torque's error on the pose task (N·m); absent on a position task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms_error_n_m: Option<f64>,
    /// The estimate's lag behind the true force (s): the shift `d ∈ [0, 0.5 s]` of the true
    /// force that brings it closest to the estimate in RMS, over at most [`MAX_LAGS`] shifts a
    /// whole number of samples apart (one sample up to 2 kHz), refined by a parabola through the
    /// best three.
    pub lag_s: f64,
    /// RMS of `‖f_H‖` over the same samples (N), the scale of the error.
    pub rms_force_n: f64,
    /// Samples at which the observer's Jacobian was too near a singularity to give a force.
    pub singular_samples: u64,
    /// The samples the figures are over.
    pub samples: u64,
}

impl SensingMetrics {
    /// Every figure undefined (NaN), of a task of `m` axes.
    pub fn undefined(kind: SensingKind, m: usize) -> Self {
        Self {
            kind,
            rms_error_n: f64::NAN,
            rms_error_n_m: (m == 6).then_some(f64::NAN),
            lag_s: f64::NAN,
            rms_force_n: f64::NAN,
            singular_samples: 0,
            samples: 0,
        }
    }

    /// The figures as a sweep's columns (`sensing_` before each name; the torque's only on
    /// the pose task).
    pub fn columns(&self) -> Vec<(String, f64)> {
        let mut out = vec![
            ("sensing_rms_error_n".to_string(), self.rms_error_n),
            ("sensing_lag_s".to_string(), self.lag_s),
            ("sensing_rms_force_n".to_string(), self.rms_force_n),
            (
                "sensing_singular_samples".to_string(),
                self.singular_samples as f64,
            ),
        ];
        if let Some(t) = self.rms_error_n_m {
            out.insert(1, ("sensing_rms_error_n_m".to_string(), t));
        }
        out
    }
}

/// The longest lag [`SensingMetrics::lag_s`] looks for (s).
pub const LAG_WINDOW_S: f64 = 0.5;

/// The most lags the search compares per sample: at controller rates above 2 kHz the lags are
/// spaced by more than one sample (the parabola still refines within a spacing).
pub const MAX_LAGS: usize = 1000;

/// What the plant knows at a sample, for its sensing model.
#[derive(Debug, Clone, Copy)]
pub struct SampleTruth<'a, const N: usize, const M: usize> {
    /// The sample's time (s).
    pub t: f64,
    /// The force the human applies (the task's rows: N, and N·m on the pose task).
    pub f_true: SVector<f64, M>,
    /// The joints' positions and velocities.
    pub q: &'a SVector<f64, N>,
    /// `q̇`.
    pub qd: &'a SVector<f64, N>,
    /// The task Jacobian at `q`.
    pub j: &'a SMatrix<f64, M, N>,
    /// The tool frame's axes in the base frame, when the arm gives them.
    pub rotation: Option<Matrix3<f64>>,
    /// The joint torques the drives apply at the sample (before its new command).
    pub tau_joint: SVector<f64, N>,
}

/// A validated `[sensing]` section other than `exact`, with its state: the plant's model of
/// what the controller is given of the human's force.
#[derive(Debug, Clone)]
pub struct Sensing<const N: usize, const M: usize> {
    model: Model<N>,
    tracker: EstimateTracker<M>,
}

#[derive(Debug, Clone)]
// One per plant, stepped in place: its size costs nothing.
#[allow(clippy::large_enum_variant)]
enum Model<const N: usize> {
    Wrench {
        sensor: WrenchSensorModel,
        /// The tool's true weight on the sensor (the pipeline of the true tool, for its
        /// [`WrenchPipeline::tool_weight`]).
        truth: WrenchPipeline,
        pipeline: WrenchPipeline,
        state: PipelineState,
        noise: Noise,
    },
    Torques {
        rule: MomentumRule,
        state: ObserverState<N>,
        sd: f64,
        noise: Noise,
    },
}

fn invalid(field: &str, message: impl Into<String>) -> crate::ScenarioError {
    crate::ScenarioError::Invalid {
        field: format!("sensing.{field}"),
        message: message.into(),
    }
}

fn value(e: ValueError) -> crate::ScenarioError {
    crate::ScenarioError::Value(e.within("sensing"))
}

impl<const N: usize, const M: usize> Sensing<N, M> {
    /// The model of `config` (`None` for `exact`) in the loop of `simulation` (sampled at the
    /// controller's rate; a continuous loop is refused), with gravity `gravity_m_s2` in the base frame (the tool's
    /// weight; the real one, whether or not the robot compensates the arm's), on an arm that
    /// gives its tool's rotation or not (a wrist sensor needs it). Every field checked; the
    /// error names it.
    pub fn new(
        config: &SensingConfig,
        simulation: &crate::SimulationConfig,
        gravity_m_s2: Vector3<f64>,
        rotation_known: bool,
    ) -> Result<Option<Self>, crate::ScenarioError> {
        if config.is_exact() {
            return Ok(None);
        }
        let crate::LoopConfig::Sampled { rate_hz } = simulation.loop_kind else {
            return Err(invalid(
                "kind",
                format!(
                    "\"{}\" needs simulation.loop.kind = \"sampled\": a sensor and an observer \
                     read at sample instants, which a continuous loop has not",
                    config.kind().name()
                ),
            ));
        };
        let model = match config {
            SensingConfig::Exact => return Ok(None),
            SensingConfig::WrenchSensor(s) => {
                if !rotation_known {
                    return Err(invalid(
                        "kind",
                        "\"wrench_sensor\" needs the tool's rotation, which this arm does not give",
                    ));
                }
                wrench_model(s, rate_hz, gravity_m_s2)?
            }
            SensingConfig::JointTorques(o) => torque_model(o)?,
        };
        let period = 1.0 / rate_hz;
        Ok(Some(Self {
            model,
            tracker: EstimateTracker::new((LAG_WINDOW_S / period).round() as usize + 1, period),
        }))
    }

    /// The force the controller is given at a sample (`commit`: the model's state advances,
    /// as at a controller sample; without, it is read on a copy).
    pub fn sense<A: Manipulator<N, M>>(
        &mut self,
        arm: &A,
        s: &SampleTruth<'_, N, M>,
        commit: bool,
    ) -> Result<SVector<f64, M>, SensingFault> {
        if !commit {
            return self.clone().sense(arm, s, true);
        }
        let (f, singular) = match &mut self.model {
            Model::Wrench {
                sensor,
                truth,
                pipeline,
                state,
                noise,
            } => {
                let rotation = s.rotation.unwrap_or_else(Matrix3::identity);
                let raw = reading(sensor, truth, noise, s.t, &to_wrench(&s.f_true), &rotation);
                let out = pipeline.step(state, s.t, &raw, &rotation)?;
                (from_wrench(&out.wrench), false)
            }
            Model::Torques {
                rule,
                state,
                sd,
                noise,
            } => {
                let tau = s.tau_joint + SVector::from_fn(|_, _| *sd * noise.gaussian());
                let r = rule.step_arm(arm, state, s.t, (s.q, s.qd, &tau))?;
                let w = rule.wrench(s.j, &r);
                (w.wrench, w.singular)
            }
        };
        self.tracker.add(&f, &s.f_true, singular);
        Ok(f)
    }

    /// The run's figures so far.
    pub fn metrics(&self) -> SensingMetrics {
        let kind = match self.model {
            Model::Wrench { .. } => SensingKind::WrenchSensor,
            Model::Torques { .. } => SensingKind::JointTorques,
        };
        self.tracker.metrics(kind)
    }
}

/// The wrist sensor's model: its own fields checked, and the pipeline of the tool the
/// controller believes in (the pipeline's own checks, its fields within `sensing`).
fn wrench_model<const N: usize>(
    s: &WrenchSensorModel,
    rate_hz: f64,
    gravity: Vector3<f64>,
) -> Result<Model<N>, crate::ScenarioError> {
    each("bias_n_nm", &s.bias_n_nm, finite).map_err(value)?;
    each("bias_drift_n_nm_per_s", &s.bias_drift_n_nm_per_s, finite).map_err(value)?;
    non_negative("noise_sd_n", s.noise_sd_n).map_err(value)?;
    non_negative("noise_sd_n_m", s.noise_sd_n_m).map_err(value)?;
    non_negative("tool_mass_kg", s.tool_mass_kg).map_err(value)?;
    each("tool_com_m", &s.tool_com_m, finite).map_err(value)?;
    if let Some(m) = s.believed_tool_mass_kg {
        non_negative("believed_tool_mass_kg", m).map_err(value)?;
    }
    if let Some(c) = s.believed_tool_com_m {
        each("believed_tool_com_m", &c, finite).map_err(value)?;
    }
    let pipeline_of = |mass: f64, com: [f64; 3], bias: BiasConfig| WrenchSensorConfig {
        rate_hz,
        bias,
        tool_mass_kg: mass,
        tool_com_m: com,
        tool_point_m: s.tool_point_m,
        gravity_m_s2: gravity.into(),
        cutoff_hz: s.cutoff_hz,
        dead_band_n: s.dead_band_n,
        dead_band_n_m: s.dead_band_n_m,
    };
    let believed = pipeline_of(
        s.believed_tool_mass_kg.unwrap_or(s.tool_mass_kg),
        s.believed_tool_com_m.unwrap_or(s.tool_com_m),
        s.bias,
    );
    let pipeline = WrenchPipeline::new(&believed).map_err(|e| match e.field.as_str() {
        "tool_mass_kg" => value(ValueError::new("believed_tool_mass_kg", e.problem)),
        "tool_com_m" => value(ValueError::new("believed_tool_com_m", e.problem)),
        _ => value(e),
    })?;
    let truth = WrenchPipeline::new(&pipeline_of(
        s.tool_mass_kg,
        s.tool_com_m,
        BiasConfig::Given {
            wrench_n_nm: [0.0; 6],
        },
    ))
    .map_err(value)?;
    Ok(Model::Wrench {
        sensor: *s,
        state: pipeline.initial_state(),
        truth,
        pipeline,
        noise: Noise::new(s.seed),
    })
}

/// The observer's model, its fields checked.
fn torque_model<const N: usize>(o: &JointTorqueModel) -> Result<Model<N>, crate::ScenarioError> {
    let rule = MomentumRule::new(&ObserverConfig {
        gain_per_s: o.gain_per_s,
        pinv_damping_m: o.pinv_damping_m,
        singular_below: o.singular_below,
        // The drives hold each sample's command until the next.
        torque_quadrature: hri_sensing::TorqueQuadrature::Held,
    })
    .map_err(value)?;
    non_negative("torque_noise_sd_n_m", o.torque_noise_sd_n_m).map_err(value)?;
    Ok(Model::Torques {
        rule,
        state: ObserverState::default(),
        sd: o.torque_noise_sd_n_m,
        noise: Noise::new(o.seed),
    })
}

/// The task's rows as a wrench `[f; τ]`: the planar task's two force rows, the point's three,
/// the pose's six.
fn to_wrench<const M: usize>(f: &SVector<f64, M>) -> Vector6<f64> {
    Vector6::from_fn(|i, _| if i < M { f[i] } else { 0.0 })
}

/// The task's rows of a wrench (a task has at most six).
fn from_wrench<const M: usize>(w: &Vector6<f64>) -> SVector<f64, M> {
    SVector::from_fn(|i, _| w[i])
}

/// The sensor's raw reading (sensor frame, at its origin) of the human's wrench `w` (base
/// frame, at the tool point) with the sensor at `r`: the wrench moved to the sensor's origin
/// (`τ_s = Rᵀτ + p × Rᵀf`), the true tool's weight, the bias with its drift, the noise.
fn reading(
    s: &WrenchSensorModel,
    truth: &WrenchPipeline,
    noise: &mut Noise,
    t: f64,
    w: &Vector6<f64>,
    r: &Matrix3<f64>,
) -> [f64; 6] {
    let f = r.transpose() * w.fixed_rows::<3>(0);
    let tau = r.transpose() * w.fixed_rows::<3>(3) + Vector3::from(s.tool_point_m).cross(&f);
    let human = Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z);
    let bias = Vector6::from(s.bias_n_nm) + Vector6::from(s.bias_drift_n_nm_per_s) * t;
    let mut raw = human + truth.tool_weight(r) + bias;
    for (i, v) in raw.iter_mut().enumerate() {
        let sd = if i < 3 { s.noise_sd_n } else { s.noise_sd_n_m };
        if sd > 0.0 {
            *v += sd * noise.gaussian();
        }
    }
    raw.into()
}

/// The estimate against the truth over the samples: the squared error of the force's rows at
/// each lag of the truth up to the window, and of the torque's at none.
#[derive(Debug, Clone)]
struct EstimateTracker<const M: usize> {
    period_s: f64,
    /// The last `window` true forces' rows (position rows), newest at `head`.
    ring: Vec<Vector3<f64>>,
    head: usize,
    /// `Σ ‖f̂_k − f_{k−d}‖²` and its count per lag `d = i · stride`.
    sq: Vec<(f64, u64)>,
    /// The lags' spacing (samples): the window in at most [`MAX_LAGS`] lags, so that a fast
    /// controller's run costs no more per sample.
    stride: usize,
    torque_sq: f64,
    force_sq: f64,
    singular: u64,
    samples: u64,
}

/// The rows of the force (the first three; two on the planar task).
fn force_rows<const M: usize>(f: &SVector<f64, M>) -> Vector3<f64> {
    Vector3::from_fn(|i, _| if i < M.min(3) { f[i] } else { 0.0 })
}

impl<const M: usize> EstimateTracker<M> {
    fn new(window: usize, period_s: f64) -> Self {
        let stride = window.div_ceil(MAX_LAGS).max(1);
        Self {
            period_s,
            ring: vec![Vector3::zeros(); window],
            head: 0,
            sq: vec![(0.0, 0); window.div_ceil(stride)],
            stride,
            torque_sq: 0.0,
            force_sq: 0.0,
            singular: 0,
            samples: 0,
        }
    }

    fn add(&mut self, est: &SVector<f64, M>, truth: &SVector<f64, M>, singular: bool) {
        let w = self.ring.len();
        self.head = (self.head + 1) % w;
        self.ring[self.head] = force_rows(truth);
        let e = force_rows(est);
        let seen = (self.samples as usize + 1).min(w);
        for (i, acc) in self.sq.iter_mut().enumerate() {
            let d = i * self.stride;
            if d >= seen {
                break;
            }
            let past = self.ring[(self.head + w - d) % w];
            acc.0 += (e - past).norm_squared();
            acc.1 += 1;
        }
        if M == 6 {
            self.torque_sq += (est.rows(3, 3) - truth.rows(3, 3)).norm_squared();
        }
        self.force_sq += force_rows(truth).norm_squared();
        self.singular += u64::from(singular);
        self.samples += 1;
    }

    fn metrics(&self, kind: SensingKind) -> SensingMetrics {
        let n = self.samples.max(1) as f64;
        let mean = |(s, c): (f64, u64)| if c == 0 { f64::INFINITY } else { s / c as f64 };
        let means: Vec<f64> = self.sq.iter().map(|&a| mean(a)).collect();
        let best = (0..means.len())
            .min_by(|&a, &b| means[a].total_cmp(&means[b]))
            .unwrap_or(0);
        SensingMetrics {
            kind,
            rms_error_n: mean(self.sq[0]).sqrt(),
            rms_error_n_m: (M == 6).then(|| (self.torque_sq / n).sqrt()),
            lag_s: (best as f64 + parabola(&means, best)) * (self.stride as f64 * self.period_s),
            rms_force_n: (self.force_sq / n).sqrt(),
            singular_samples: self.singular,
            samples: self.samples,
        }
    }
}

/// The vertex's offset from `i` of the parabola through `v[i − 1], v[i], v[i + 1]` (0 at an
/// end, or where the three do not curve up).
fn parabola(v: &[f64], i: usize) -> f64 {
    if i == 0 || i + 1 >= v.len() || !v[i + 1].is_finite() {
        return 0.0;
    }
    let (a, b, c) = (v[i - 1], v[i], v[i + 1]);
    let curve = a - 2.0 * b + c;
    if curve > 0.0 {
        0.5 * (a - c) / curve
    } else {
        0.0
    }
}

/// A generator's 64 bits as two exact halves (a checkpoint's values are `f64`).
fn put_noise(out: &mut Vec<f64>, n: &Noise) {
    let s = n.state();
    out.extend([(s >> 32) as f64, (s & 0xFFFF_FFFF) as f64]);
}

fn take_noise(v: &[f64]) -> Noise {
    Noise::from_state(((v[0] as u64) << 32) | v[1] as u64)
}

impl<const N: usize, const M: usize> Sensing<N, M> {
    /// The state as flat values, for a checkpoint (fixed length for one configuration).
    pub fn save(&self, out: &mut Vec<f64>) {
        match &self.model {
            Model::Wrench { state, noise, .. } => {
                out.extend(state.to_values());
                put_noise(out, noise);
            }
            Model::Torques { state, noise, .. } => {
                let at = out.len();
                out.resize(at + ObserverState::<N>::VALUES, 0.0);
                state.to_values(&mut out[at..]);
                put_noise(out, noise);
            }
        }
        let tr = &self.tracker;
        out.extend([
            tr.head as f64,
            tr.samples as f64,
            tr.singular as f64,
            tr.torque_sq,
            tr.force_sq,
        ]);
        out.extend(tr.ring.iter().flat_map(|v| v.iter().copied()));
        out.extend(tr.sq.iter().flat_map(|&(s, c)| [s, c as f64]));
    }

    /// Restore what [`Self::save`] wrote at the start of `v`, returning how many values it
    /// took; `None` (and nothing changed) when they are not this model's.
    pub fn restore(&mut self, v: &[f64]) -> Option<usize> {
        let mut next = self.clone();
        let model = match &mut next.model {
            Model::Wrench { state, noise, .. } => {
                let n = PipelineState::VALUES;
                *state = PipelineState::from_values("sensing", v.get(..n)?).ok()?;
                *noise = take_noise(v.get(n..n + 2)?);
                n + 2
            }
            Model::Torques { state, noise, .. } => {
                let n = ObserverState::<N>::VALUES;
                *state = ObserverState::from_values("sensing", v.get(..n)?).ok()?;
                *noise = take_noise(v.get(n..n + 2)?);
                n + 2
            }
        };
        let tr = &mut next.tracker;
        let (w, lags) = (tr.ring.len(), tr.sq.len());
        let rest = v.get(model..model + 5 + 3 * w + 2 * lags)?;
        (tr.head, tr.samples, tr.singular) = (rest[0] as usize, rest[1] as u64, rest[2] as u64);
        (tr.torque_sq, tr.force_sq) = (rest[3], rest[4]);
        let (ring, sq) = rest[5..].split_at(3 * w);
        for (k, v) in tr.ring.iter_mut().enumerate() {
            *v = Vector3::from_column_slice(&ring[3 * k..3 * k + 3]);
        }
        for (k, a) in tr.sq.iter_mut().enumerate() {
            *a = (sq[2 * k], sq[2 * k + 1] as u64);
        }
        *self = next;
        Some(model + 5 + 3 * w + 2 * lags)
    }
}
