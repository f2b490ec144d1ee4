//! The human's force as a robot measures it (**beyond the paper**, which hands the controller
//! the exact `f_H`): what turns a wrist force/torque sensor's raw reading into the wrench the
//! controller and the outer loop take.
//!
//! [`WrenchPipeline`] (from a [`WrenchSensorConfig`], validated once) steps one reading per
//! sample, allocation-free, its state explicit ([`PipelineState`], serde, to save and restore):
//!
//! 1. **Finite**: a reading with a NaN or an infinity is a [`SensorFault`] naming the
//!    component, never a NaN downstream.
//! 2. **Bias**: given (`bias = { kind = "given", wrench_n_nm }`), or taken at a named moment
//!    (`bias = { kind = "zero_at", t_s }`: the first sample at or after `t_s` zeroes the sensor,
//!    its reading less the tool's weight there becoming the bias; before it the pipeline gives
//!    zero, flagged `zeroed = false`).
//! 3. **The tool's weight**: a tool of mass `m` with its centre of mass `c` (sensor frame)
//!    pulls on the sensor with `F = m R_sᵀ g` and `c × F`, rotated with the tool (`R_s` the
//!    sensor's orientation in the base frame at the sample); removed.
//! 4. **Frames**: the torque moved from the sensor's origin to the tool point `p` (sensor
//!    frame: `τ_p = τ − p × f`), then both rotated to the base frame (`R_s f`, `R_s τ_p`).
//! 5. **Low-pass**: first order, `y ← y + α (u − y)` with `α = 1 − exp(−2π f_c Δt)` (the exact
//!    discretisation of `ẏ = 2π f_c (u − y)` for an input held over the sample), the cut-off
//!    `f_c` below the Nyquist frequency of the sample rate; started at the first output.
//! 6. **Dead-band**: on the force's and the torque's norms apart (N, N·m): a norm within the
//!    band gives zero, one beyond it is shrunk by the band (`v (1 − b/‖v‖)`), so the output is
//!    continuous in the reading.
//!
//! The output is the human's wrench on the robot at the tool point, base frame: the force (N)
//! and the torque about the tool point (N·m), what a pose task's `f_h` holds (a position task
//! takes the force).
//!
//! Without a wrist sensor, [`MomentumObserver`] estimates the external joint torques from the
//! joints' torques, positions and velocities alone (the generalised-momentum observer, with
//! its discrete rule in [`MomentumObserver::step`]), and the wrench at the tool they stand for
//! by a damped pseudo-inverse of `Jᵀ`, zero and flagged near a singularity.

mod observer;
mod pipeline;

pub use observer::{
    MomentumObserver, MomentumRule, ObserverConfig, ObserverFault, ObserverState, TorqueQuadrature,
    WrenchEstimate,
};
pub use pipeline::{
    BiasConfig, PipelineState, SensorFault, SensorOutput, WrenchPipeline, WrenchSensorConfig,
};
