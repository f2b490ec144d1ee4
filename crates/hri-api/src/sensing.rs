//! The human's force as a robot measures it, at the boundary (**beyond the paper**): a wrist
//! force/torque sensor's pipeline ([`ForceSensor`]) and the generalised-momentum observer of
//! any [`Arm`] ([`ForceObserver`]), over slices, allocation-free in `step`, their state saved
//! into and restored from flat values (what a C or Python caller keeps).

use crate::arm::{Arm, ArmError};
use crate::error::ApiError;
use hri_manipulator::{ChainData, SerialChain};
use hri_sensing::{MomentumObserver, ObserverState, PipelineState, WrenchPipeline};
use nalgebra::{Matrix3, SVector};

pub use hri_sensing::{
    BiasConfig, ObserverConfig, ObserverFault, SensorFault, TorqueQuadrature, WrenchSensorConfig,
};

/// Why a sensing step refused a sample (real-time: `Copy`, allocation-free).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SensingError {
    /// An argument has another length, or a value in it is not finite.
    #[error(transparent)]
    Arg(#[from] ArmError),
    /// The sensor's orientation is not a rotation: `max |RᵀR − I|` and `det R`.
    #[error(
        "rotation: not a rotation (max |RᵀR − I| = {deviation:e}, det = {det}); give the sensor's \
         axes in the base frame, row-major"
    )]
    NotARotation {
        /// The largest entry of `RᵀR − I`.
        deviation: f64,
        /// `det R`.
        det: f64,
    },
    /// The pipeline refused the reading.
    #[error(transparent)]
    Sensor(#[from] SensorFault),
    /// The observer refused the sample.
    #[error(transparent)]
    Observer(#[from] ObserverFault),
}

fn shape(arg: &'static str, len: usize, expected: usize, what: &'static str) -> ArmError {
    ArmError::Shape {
        arg,
        len,
        expected,
        what,
    }
}

fn sized(arg: &'static str, v: &[f64], n: usize, what: &'static str) -> Result<(), ArmError> {
    if v.len() != n {
        return Err(shape(arg, v.len(), n, what));
    }
    match v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        Some((index, &value)) => Err(ArmError::NonFinite { arg, index, value }),
        None => Ok(()),
    }
}

/// A row-major rotation, checked to [`hri_so3::ROTATION_TOLERANCE`].
fn rotation(v: &[f64]) -> Result<Matrix3<f64>, SensingError> {
    sized("rotation", v, 9, "a 3 × 3 matrix, row-major")?;
    let r = Matrix3::from_row_slice(v);
    let deviation = (r.transpose() * r - Matrix3::identity()).amax();
    let det = r.determinant();
    if deviation > hri_so3::ROTATION_TOLERANCE || det <= 0.0 {
        return Err(SensingError::NotARotation { deviation, det });
    }
    Ok(r)
}

/// A wrist force/torque sensor's pipeline ([`hri_sensing::WrenchPipeline`]): the bias, the
/// tool's weight, the frames, the low-pass filter, the dead-band.
#[derive(Debug, Clone)]
pub struct ForceSensor {
    pipeline: WrenchPipeline,
    state: PipelineState,
}

impl ForceSensor {
    /// The pipeline of `config`, every field checked (the error names it).
    pub fn new(config: &WrenchSensorConfig) -> Result<Self, ApiError> {
        let pipeline = WrenchPipeline::new(config)?;
        Ok(Self {
            state: pipeline.initial_state(),
            pipeline,
        })
    }

    /// The pipeline of a TOML table of [`WrenchSensorConfig`]'s fields (unknown keys refused).
    pub fn from_toml(text: &str) -> Result<Self, ApiError> {
        let config: WrenchSensorConfig = toml::from_str(text).map_err(ApiError::config)?;
        Self::new(&config)
    }

    /// What it was made from.
    pub fn config(&self) -> &WrenchSensorConfig {
        self.pipeline.config()
    }

    /// One sample at `t` (s): the sensor's raw `reading` (6: force N, torque N·m, sensor
    /// frame) with the sensor at `rotation` (9, row-major: its axes in the base frame), the
    /// human's wrench at the tool point in the base frame into `out` (6). Returns whether the
    /// bias is known (before a `zero_at` moment the wrench is zero). The state is left as it
    /// was on an error.
    pub fn step(
        &mut self,
        t: f64,
        reading: &[f64],
        rotation_rows: &[f64],
        out: &mut [f64],
    ) -> Result<bool, SensingError> {
        if reading.len() != 6 {
            return Err(shape("reading", reading.len(), 6, "force N, then torque N·m").into());
        }
        if out.len() != 6 {
            return Err(shape("out", out.len(), 6, "force N, then torque N·m").into());
        }
        let r = rotation(rotation_rows)?;
        let reading: [f64; 6] = std::array::from_fn(|i| reading[i]);
        let s = self.pipeline.step(&mut self.state, t, &reading, &r)?;
        out.copy_from_slice(s.wrench.as_slice());
        Ok(s.zeroed)
    }

    /// The state as flat values ([`PipelineState::to_values`], 14).
    pub fn state(&self) -> [f64; PipelineState::VALUES] {
        self.state.to_values()
    }

    /// Restore what [`Self::state`] gave (the error names `state` and the element).
    pub fn set_state(&mut self, values: &[f64]) -> Result<(), ApiError> {
        self.state = PipelineState::from_values("state", values)?;
        Ok(())
    }

    /// Back to the state before the first sample (the given bias, no filter output).
    pub fn reset(&mut self) {
        self.state = self.pipeline.initial_state();
    }
}

/// The observer of an arm of `N` joints with its state and scratch.
#[derive(Clone)]
struct ObserverOf<const N: usize> {
    observer: MomentumObserver<N>,
    state: ObserverState<N>,
    data: ChainData<N>,
}

/// What the boundary holds of an observer of any joint count.
trait AnyObserver: Send + Sync {
    fn step(&mut self, t: f64, signals: [&[f64]; 3], r_out: &mut [f64])
    -> Result<(), SensingError>;
    fn wrench(&mut self, q: &[f64], r: &[f64], out: &mut [f64]) -> Result<bool, SensingError>;
    fn state(&self, out: &mut [f64]);
    fn set_state(&mut self, values: &[f64]) -> Result<(), ApiError>;
    fn reset(&mut self);
    fn clone_box(&self) -> Box<dyn AnyObserver>;
}

/// The observer of `chain` (the model with gravity the robot's torques see).
fn observer_of<const N: usize>(
    chain: SerialChain<N>,
    config: &ObserverConfig,
) -> Result<Box<dyn AnyObserver>, ApiError> {
    Ok(Box::new(ObserverOf {
        observer: MomentumObserver::new(chain, config)?,
        state: ObserverState::default(),
        data: ChainData::new(),
    }))
}

impl<const N: usize> AnyObserver for ObserverOf<N> {
    fn step(
        &mut self,
        t: f64,
        [q, qd, tau]: [&[f64]; 3],
        r_out: &mut [f64],
    ) -> Result<(), SensingError> {
        for (arg, v) in [("q", q), ("q_dot", qd), ("tau", tau), ("r", &*r_out)] {
            if v.len() != N {
                return Err(shape(arg, v.len(), N, "one per joint").into());
            }
        }
        let v = |s: &[f64]| SVector::<f64, N>::from_column_slice(s);
        let signals = (&v(q), &v(qd), &v(tau));
        let r = self
            .observer
            .step(&mut self.data, &mut self.state, t, signals)?;
        r_out.copy_from_slice(r.as_slice());
        Ok(())
    }

    fn wrench(&mut self, q: &[f64], r: &[f64], out: &mut [f64]) -> Result<bool, SensingError> {
        sized("q", q, N, "one per joint")?;
        sized("r", r, N, "one per joint")?;
        let (q, r) = (
            SVector::<f64, N>::from_column_slice(q),
            SVector::<f64, N>::from_column_slice(r),
        );
        match out.len() {
            3 => {
                let e = self.observer.tool_force(&mut self.data, &q, &r);
                out.copy_from_slice(e.wrench.as_slice());
                Ok(e.singular)
            }
            6 => {
                let e = self.observer.tool_wrench(&mut self.data, &q, &r);
                out.copy_from_slice(e.wrench.as_slice());
                Ok(e.singular)
            }
            n => Err(shape("out", n, 3, "3 (the tool point's force) or 6 (the wrench)").into()),
        }
    }

    fn state(&self, out: &mut [f64]) {
        self.state.to_values(out);
    }

    fn set_state(&mut self, values: &[f64]) -> Result<(), ApiError> {
        self.state = ObserverState::from_values("state", values)?;
        Ok(())
    }

    fn reset(&mut self) {
        self.state = ObserverState::default();
    }

    fn clone_box(&self) -> Box<dyn AnyObserver> {
        Box::new(self.clone())
    }
}

/// The generalised-momentum observer of an [`Arm`] ([`hri_sensing::MomentumObserver`]) on
/// the arm's description with its gravity: `τ` are the joints' total torques as a robot's
/// torque sensors read them (a Panda's `tau_J`), gravity included whether or not the robot
/// compensates it.
pub struct ForceObserver {
    model: Box<dyn AnyObserver>,
    joints: usize,
    config: ObserverConfig,
}

impl Clone for ForceObserver {
    fn clone(&self) -> Self {
        Self {
            model: self.model.clone_box(),
            joints: self.joints,
            config: self.config,
        }
    }
}

impl std::fmt::Debug for ForceObserver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ForceObserver")
            .field("joints", &self.joints)
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

impl ForceObserver {
    /// The observer of `arm`, every field of `config` checked (the error names it).
    pub fn new(arm: &Arm, config: &ObserverConfig) -> Result<Self, ApiError> {
        // The arm's description again, at its joint count: its chain with gravity.
        let loaded = arm.robot().load()?;
        let model = hri_arm::with_joints!(loaded.joint_names().len(), N => {
            let (light, weighed) = loaded.chains::<N>()?;
            observer_of::<N>(weighed.unwrap_or(light), config)?
        }, return Err(loaded.count_error().into()));
        Ok(Self {
            model,
            joints: arm.joints(),
            config: *config,
        })
    }

    /// Its parameters.
    pub fn config(&self) -> &ObserverConfig {
        &self.config
    }

    /// The arm's joints.
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// One sample at `t` (s) with the joints at `q`, `q_dot` and their torques `tau` (each one
    /// per joint): the external joint torques' estimate `r` into `r_out`. The state is left as
    /// it was on an error.
    pub fn step(
        &mut self,
        t: f64,
        q: &[f64],
        q_dot: &[f64],
        tau: &[f64],
        r_out: &mut [f64],
    ) -> Result<(), SensingError> {
        self.model.step(t, [q, q_dot, tau], r_out)
    }

    /// The force (`out` of 3: at the tool point) or the wrench (`out` of 6: force, then torque
    /// about the tool point, base frame) the torques `r` stand for at `q`; `true` (and zero)
    /// where the Jacobian is too near a singularity.
    pub fn wrench(&mut self, q: &[f64], r: &[f64], out: &mut [f64]) -> Result<bool, SensingError> {
        self.model.wrench(q, r, out)
    }

    /// How many values [`Self::state`] writes: `3 N + 2`.
    pub fn state_len(&self) -> usize {
        3 * self.joints + 2
    }

    /// The state as flat values ([`ObserverState::to_values`]) into `out` ([`Self::state_len`]).
    pub fn state(&self, out: &mut [f64]) -> Result<(), SensingError> {
        if out.len() != self.state_len() {
            return Err(shape("out", out.len(), self.state_len(), "3 N + 2 values").into());
        }
        self.model.state(out);
        Ok(())
    }

    /// Restore what [`Self::state`] wrote (the error names `state` and the element).
    pub fn set_state(&mut self, values: &[f64]) -> Result<(), ApiError> {
        self.model.set_state(values)
    }

    /// Back to the state before the first sample.
    pub fn reset(&mut self) {
        self.model.reset();
    }
}
