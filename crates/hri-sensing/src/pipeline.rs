//! The wrist force/torque sensor's pipeline: bias, the tool's weight, frames, low-pass,
//! dead-band (the crate's documentation gives the steps and their equations).

use hri_config::{Problem, ValueError};
use nalgebra::{Matrix3, Vector3, Vector6};
use serde::{Deserialize, Serialize};

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

/// The sensor's bias: given, or taken at a named moment (zeroing).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BiasConfig {
    /// A known bias (sensor frame): force (N), then torque (N·m).
    Given {
        /// `[f_x, f_y, f_z, τ_x, τ_y, τ_z]` (N, N·m).
        wrench_n_nm: [f64; 6],
    },
    /// Zero the sensor at the first sample at or after `t_s`: its reading there, less the
    /// tool's weight, is the bias (the human must not touch the tool then).
    ZeroAt {
        /// When (s), `≥ 0`.
        t_s: f64,
    },
}

/// A wrist force/torque sensor as the controller's pipeline knows it (beyond the paper). Every
/// field is in the sensor's frame unless it says otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WrenchSensorConfig {
    /// The sample rate of the readings (Hz), `> 0`: the filter's step, and its Nyquist bound.
    pub rate_hz: f64,
    /// The bias: given, or zeroed at a moment.
    pub bias: BiasConfig,
    /// The mass the pipeline believes the tool beyond the sensor has (kg), `≥ 0`.
    pub tool_mass_kg: f64,
    /// The tool's centre of mass (m).
    pub tool_com_m: [f64; 3],
    /// The tool point, where the human's wrench is wanted (m).
    #[serde(default)]
    pub tool_point_m: [f64; 3],
    /// Gravity in the base frame (m/s²).
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: [f64; 3],
    /// The first-order low-pass filter's cut-off (Hz), `0 < f_c < rate_hz / 2`; none when
    /// absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cutoff_hz: Option<f64>,
    /// The dead-band on the force's norm (N), `≥ 0`; 0: none.
    #[serde(default)]
    pub dead_band_n: f64,
    /// The dead-band on the torque's norm (N·m), `≥ 0`; 0: none.
    #[serde(default)]
    pub dead_band_n_m: f64,
}

/// A reading the pipeline cannot use (real-time: `Copy`): the time and the component.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SensorFault {
    /// A component of the reading, or of the sensor's rotation, is not finite.
    #[error("t = {t} s: the force/torque sensor's {what}[{index}] is not finite ({value})")]
    NonFinite {
        /// The sample's time (s).
        t: f64,
        /// `"reading"` or `"rotation"`.
        what: &'static str,
        /// The component.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The sample's time is not finite.
    #[error("the force/torque sensor's sample time is not finite ({0})")]
    Time(f64),
}

/// The pipeline's state between samples (serde: saved and restored with a run).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PipelineState {
    /// The bias in use (sensor frame), once known.
    pub bias: Option<[f64; 6]>,
    /// The filter's output so far (base frame), once started.
    pub filtered: Option<[f64; 6]>,
}

impl PipelineState {
    /// How many values [`Self::to_values`] gives.
    pub const VALUES: usize = 14;

    /// The state as flat values, for a caller that keeps it outside Rust (a checkpoint, a C or
    /// Python caller): `[b, bias (6), f, filtered (6)]`, `b` and `f` 1 where the option is set
    /// (its values 0 where not).
    pub fn to_values(&self) -> [f64; Self::VALUES] {
        let mut out = [0.0; Self::VALUES];
        for (k, v) in [self.bias, self.filtered].iter().enumerate() {
            out[7 * k] = f64::from(u8::from(v.is_some()));
            out[7 * k + 1..7 * k + 7].copy_from_slice(&v.unwrap_or([0.0; 6]));
        }
        out
    }

    /// The state [`Self::to_values`] gave; `field` names the argument in the error (a length
    /// other than 14, a flag other than 0 or 1, a value not finite).
    pub fn from_values(field: &str, v: &[f64]) -> Result<Self, ValueError> {
        hri_config::length(field, v.len(), Self::VALUES)?;
        hri_config::each(field, v, hri_config::finite)?;
        let part = |k: usize| -> Result<Option<[f64; 6]>, ValueError> {
            let values: [f64; 6] = std::array::from_fn(|i| v[7 * k + 1 + i]);
            match v[7 * k] {
                0.0 => Ok(None),
                1.0 => Ok(Some(values)),
                other => Err(ValueError::new(
                    format!("{field}[{}]", 7 * k),
                    Problem::Beyond {
                        limit: 1.0,
                        value: other,
                    },
                )),
            }
        };
        Ok(Self {
            bias: part(0)?,
            filtered: part(1)?,
        })
    }
}

/// One sample's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorOutput {
    /// The human's wrench on the robot at the tool point, base frame: force (N), torque (N·m).
    pub wrench: Vector6<f64>,
    /// Whether the bias is known (given, or zeroed at or before this sample); before it the
    /// wrench is zero.
    pub zeroed: bool,
}

/// The validated pipeline: immutable, stepped with its state.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchPipeline {
    config: WrenchSensorConfig,
    /// The filter's gain per sample, `1 − exp(−2π f_c Δt)`; 1 without a filter.
    alpha: f64,
}

fn invalid(field: &str, problem: Problem) -> ValueError {
    ValueError::new(field, problem)
}

impl WrenchPipeline {
    /// The pipeline of `config`, every field checked (the error names it).
    pub fn new(config: &WrenchSensorConfig) -> Result<Self, ValueError> {
        let c = config;
        let rate = hri_config::positive("rate_hz", c.rate_hz)?;
        match c.bias {
            BiasConfig::Given { wrench_n_nm } => {
                hri_config::each("bias.wrench_n_nm", &wrench_n_nm, hri_config::finite)?;
            }
            BiasConfig::ZeroAt { t_s } => {
                hri_config::non_negative("bias.t_s", t_s)?;
            }
        }
        hri_config::non_negative("tool_mass_kg", c.tool_mass_kg)?;
        for (field, v) in [
            ("tool_com_m", c.tool_com_m),
            ("tool_point_m", c.tool_point_m),
            ("gravity_m_s2", c.gravity_m_s2),
        ] {
            hri_config::each(field, &v, hri_config::finite)?;
        }
        hri_config::non_negative("dead_band_n", c.dead_band_n)?;
        hri_config::non_negative("dead_band_n_m", c.dead_band_n_m)?;
        let alpha = match c.cutoff_hz {
            None => 1.0,
            Some(f) => {
                hri_config::positive("cutoff_hz", f)?;
                let nyquist = 0.5 * rate;
                if !(f < nyquist) {
                    return Err(invalid(
                        "cutoff_hz",
                        Problem::NotBelow {
                            bound: nyquist,
                            why: "the Nyquist frequency, half of rate_hz",
                            value: f,
                        },
                    ));
                }
                -(-2.0 * std::f64::consts::PI * f / rate).exp_m1()
            }
        };
        Ok(Self {
            config: *config,
            alpha,
        })
    }

    /// What it was made from.
    pub fn config(&self) -> &WrenchSensorConfig {
        &self.config
    }

    /// The state before the first sample: the given bias, no filter output yet.
    pub fn initial_state(&self) -> PipelineState {
        PipelineState {
            bias: match self.config.bias {
                BiasConfig::Given { wrench_n_nm } => Some(wrench_n_nm),
                BiasConfig::ZeroAt { .. } => None,
            },
            filtered: None,
        }
    }

    /// The wrench the tool's weight puts on the sensor (sensor frame) with the sensor at
    /// `r_sensor` (its axes in the base frame): `[F; c × F]`, `F = m R_sᵀ g`.
    pub fn tool_weight(&self, r_sensor: &Matrix3<f64>) -> Vector6<f64> {
        let c = &self.config;
        let f = r_sensor.transpose() * Vector3::from(c.gravity_m_s2) * c.tool_mass_kg;
        let tau = Vector3::from(c.tool_com_m).cross(&f);
        Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z)
    }

    /// One sample at time `t` (s): the sensor's raw `reading` (sensor frame: force N, torque
    /// N·m) with the sensor at `r_sensor` (a rotation: its axes in the base frame, from the
    /// arm's kinematics). Allocation-free; `state` is left as it was on a fault.
    pub fn step(
        &self,
        state: &mut PipelineState,
        t: f64,
        reading: &[f64; 6],
        r_sensor: &Matrix3<f64>,
    ) -> Result<SensorOutput, SensorFault> {
        check_inputs(t, reading, r_sensor)?;
        let raw = Vector6::from_column_slice(reading);
        let weight = self.tool_weight(r_sensor);
        let bias = match (state.bias, self.config.bias) {
            (Some(b), _) => Vector6::from(b),
            (None, BiasConfig::ZeroAt { t_s }) if t >= t_s => {
                let b = raw - weight;
                state.bias = Some(b.into());
                b
            }
            _ => {
                return Ok(SensorOutput {
                    wrench: Vector6::zeros(),
                    zeroed: false,
                });
            }
        };
        let w = raw - bias - weight;
        let (f, tau) = (w.fixed_rows::<3>(0), w.fixed_rows::<3>(3));
        let tau_p = tau - Vector3::from(self.config.tool_point_m).cross(&f);
        let (f, tau) = (r_sensor * f, r_sensor * tau_p);
        let u = Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z);
        let y = match state.filtered {
            Some(prev) => {
                let prev = Vector6::from(prev);
                prev + (u - prev) * self.alpha
            }
            None => u,
        };
        state.filtered = Some(y.into());
        Ok(SensorOutput {
            wrench: self.dead_band(y),
            zeroed: true,
        })
    }

    /// The dead-band on the force's and the torque's norms apart.
    fn dead_band(&self, y: Vector6<f64>) -> Vector6<f64> {
        let band = |v: Vector3<f64>, b: f64| {
            let n = v.norm();
            if b == 0.0 {
                v
            } else if n <= b {
                Vector3::zeros()
            } else {
                v * (1.0 - b / n)
            }
        };
        let f = band(y.fixed_rows::<3>(0).into(), self.config.dead_band_n);
        let tau = band(y.fixed_rows::<3>(3).into(), self.config.dead_band_n_m);
        Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z)
    }
}

/// The time, the reading and the rotation finite.
fn check_inputs(t: f64, reading: &[f64; 6], r: &Matrix3<f64>) -> Result<(), SensorFault> {
    if !t.is_finite() {
        return Err(SensorFault::Time(t));
    }
    let bad = |what: &'static str, v: &[f64]| {
        v.iter()
            .enumerate()
            .find(|(_, x)| !x.is_finite())
            .map(|(index, &value)| SensorFault::NonFinite {
                t,
                what,
                index,
                value,
            })
    };
    match bad("reading", reading).or_else(|| bad("rotation", r.as_slice())) {
        Some(f) => Err(f),
        None => Ok(()),
    }
}
