//! `hri_impedance.ForceSensor` and `hri_impedance.MomentumObserver`: translations of
//! `hri_api::ForceSensor` and `hri_api::ForceObserver` (beyond the paper) — a wrist sensor's
//! pipeline and an arm's momentum observer, stepped from Python, their state as float64 arrays.

use crate::arm::PyArm;
use crate::convert::floats;
use crate::{ConfigError, FaultError, ShapeError, api_err, to_toml};
use hri_api::{ArmError, ForceObserver, ForceSensor, ObserverConfig, SensingError, toml};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

fn sensing_err(e: SensingError) -> PyErr {
    let m = e.to_string();
    match e {
        SensingError::Arg(ArmError::Shape { .. }) => ShapeError::new_err(m),
        SensingError::Sensor(_) | SensingError::Observer(_) => FaultError::new_err(m),
        _ => ConfigError::new_err(m),
    }
}

/// The keyword arguments as a TOML table's text (the library reads and checks it).
fn table(kwargs: Option<&Bound<'_, PyDict>>, extra: &[(&str, toml::Value)]) -> PyResult<String> {
    let mut t = toml::Table::new();
    for (k, v) in extra {
        t.insert((*k).to_string(), v.clone());
    }
    if let Some(d) = kwargs {
        for (k, v) in d.iter() {
            t.insert(k.extract()?, to_toml(&v)?);
        }
    }
    toml::to_string(&t).map_err(|e| ConfigError::new_err(e.to_string()))
}

/// A wrist force/torque sensor's pipeline: the bias given (`bias={"kind": "given",
/// "wrench_n_nm": [...]}`) or zeroed at a moment (`bias={"kind": "zero_at", "t_s": 0.0}`), the
/// tool's weight (`tool_mass_kg`, `tool_com_m`, sensor frame) removed, the torque moved to
/// `tool_point_m`, both rotated to the base frame, a first-order low-pass (`cutoff_hz`, below
/// half of `rate_hz`), a dead-band (`dead_band_n`, `dead_band_n_m`). Keywords are the fields of
/// `hri_sensing::WrenchSensorConfig` (unknown ones refused). Pickled with its state.
#[pyclass(module = "hri_impedance", name = "ForceSensor")]
pub(crate) struct PySensor {
    sensor: ForceSensor,
    text: String,
}

#[pymethods]
impl PySensor {
    #[new]
    #[pyo3(signature = (**config))]
    fn new(config: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let text = table(config, &[])?;
        Self::from_text(text)
    }

    /// What `pickle` calls: the sensor of a TOML table, at a state.
    #[staticmethod]
    fn _from_parts(text: String, state: Vec<f64>) -> PyResult<Self> {
        let mut s = Self::from_text(text)?;
        s.sensor.set_state(&state).map_err(api_err)?;
        Ok(s)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        let py = slf.py();
        let args = (me.text.clone(), me.sensor.state().to_vec()).into_pyobject(py)?;
        let from_parts = slf.get_type().getattr("_from_parts")?;
        PyTuple::new(py, [from_parts, args.into_any()])
    }

    /// One sample at `t` (s): the raw `reading` (6: force N, torque N·m, sensor frame) with
    /// the sensor at `rotation` (3 × 3 or 9 values row-major: its axes in the base frame).
    /// Returns `(wrench, zeroed)`: the human's wrench at the tool point in the base frame (6),
    /// and whether the bias is known (before a `zero_at` moment the wrench is zero).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        reading: &Bound<'py, PyAny>,
        rotation: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, bool)> {
        let reading = floats(reading, "reading", 6)?;
        let rotation = floats(&flat(rotation)?, "rotation", 9)?;
        let mut out = [0.0; 6];
        let zeroed = self
            .sensor
            .step(t, &reading, &rotation, &mut out)
            .map_err(sensing_err)?;
        Ok((PyArray1::from_slice(py, &out), zeroed))
    }

    /// The state as 14 values (`[b, bias (6), f, filtered (6)]`, the flags 1 where set).
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.sensor.state())
    }

    /// Restore what `state()` gave.
    fn set_state(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = floats(state, "state", 14)?;
        self.sensor.set_state(&v).map_err(api_err)
    }

    /// Back to the state before the first sample.
    fn reset(&mut self) {
        self.sensor.reset();
    }
}

impl PySensor {
    fn from_text(text: String) -> PyResult<Self> {
        Ok(Self {
            sensor: ForceSensor::from_toml(&text).map_err(api_err)?,
            text,
        })
    }
}

/// A 3 × 3 array (or any sequence) flattened row-major.
fn flat<'py>(v: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    match v.getattr("reshape") {
        Ok(reshape) => reshape.call1((-1,)),
        Err(_) => Ok(v.clone()),
    }
}

/// The generalised-momentum observer of an `Arm`: `step(t, q, q_dot, tau)` gives the external
/// joint torques' estimate `r` (`τ` the joints' total torques as a robot's torque sensors read
/// them, gravity included), `wrench(q, r)` the force at the tool point (or with `six=True` the
/// wrench on the tool frame) they stand for. Keywords: `gain_per_s` (`K_O`), `pinv_damping_m`,
/// `singular_below`, `torque_quadrature` (`"trapezoid"` or `"held"`). Pickled with its state.
#[pyclass(module = "hri_impedance", name = "MomentumObserver")]
pub(crate) struct PyObserver {
    observer: ForceObserver,
    arm: Py<PyArm>,
    text: String,
}

#[pymethods]
impl PyObserver {
    #[new]
    #[pyo3(signature = (arm, gain_per_s, **config))]
    fn new(
        arm: Bound<'_, PyArm>,
        gain_per_s: f64,
        config: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let text = table(config, &[("gain_per_s", toml::Value::Float(gain_per_s))])?;
        Self::from_text(arm, text)
    }

    /// What `pickle` calls: the observer of an arm and a TOML table, at a state.
    #[staticmethod]
    fn _from_parts(arm: Bound<'_, PyArm>, text: String, state: Vec<f64>) -> PyResult<Self> {
        let mut o = Self::from_text(arm, text)?;
        o.observer.set_state(&state).map_err(api_err)?;
        Ok(o)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        let py = slf.py();
        let mut state = vec![0.0; me.observer.state_len()];
        me.observer.state(&mut state).map_err(sensing_err)?;
        let args = (me.arm.clone_ref(py), me.text.clone(), state).into_pyobject(py)?;
        let from_parts = slf.get_type().getattr("_from_parts")?;
        PyTuple::new(py, [from_parts, args.into_any()])
    }

    /// One sample at `t` (s): the estimate `r` of the external joint torques (N·m, one per
    /// joint).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.observer.joints();
        let (q, qd, tau) = (
            floats(q, "q", n)?,
            floats(q_dot, "q_dot", n)?,
            floats(tau, "tau", n)?,
        );
        let mut r = vec![0.0; n];
        self.observer
            .step(t, &q, &qd, &tau, &mut r)
            .map_err(sensing_err)?;
        Ok(PyArray1::from_vec(py, r))
    }

    /// `(force, singular)`: the force at the tool point (3, N) the torques `r` stand for at
    /// `q`, or with `six=True` the wrench (force, then torque about the tool point; base
    /// frame); zero and `singular = True` where the Jacobian is too near a singularity.
    #[pyo3(signature = (q, r, six = false))]
    fn wrench<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        r: &Bound<'py, PyAny>,
        six: bool,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, bool)> {
        let n = self.observer.joints();
        let (q, r) = (floats(q, "q", n)?, floats(r, "r", n)?);
        let mut out = vec![0.0; if six { 6 } else { 3 }];
        let singular = self
            .observer
            .wrench(&q, &r, &mut out)
            .map_err(sensing_err)?;
        Ok((PyArray1::from_vec(py, out), singular))
    }

    /// The state as `3 N + 2` values (`[r (N), l, t, p (N), carry (N)]`).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut out = vec![0.0; self.observer.state_len()];
        self.observer.state(&mut out).map_err(sensing_err)?;
        Ok(PyArray1::from_vec(py, out))
    }

    /// Restore what `state()` gave.
    fn set_state(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = floats(state, "state", self.observer.state_len())?;
        self.observer.set_state(&v).map_err(api_err)
    }

    /// Back to the state before the first sample.
    fn reset(&mut self) {
        self.observer.reset();
    }
}

impl PyObserver {
    fn from_text(arm: Bound<'_, PyArm>, text: String) -> PyResult<Self> {
        let config: ObserverConfig =
            toml::from_str(&text).map_err(|e| ConfigError::new_err(e.to_string()))?;
        let observer = ForceObserver::new(&arm.borrow().arm, &config).map_err(api_err)?;
        Ok(Self {
            observer,
            arm: arm.unbind(),
            text,
        })
    }
}
