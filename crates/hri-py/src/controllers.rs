//! The controllers for a robot's Python control loop, for a 2-axis task (the planar study) or a
//! 3-axis one (an arm's tool point): translations of `hri_api`'s cascade of Algorithm 1, each
//! loop on its own, and the cascade behind its watchdog. Each holds its loops and its state,
//! steps it in place, gives the state as a dict (the boundary's layout) and takes it back, and
//! pickles as the TOML of its configuration with its state.

use crate::convert::{fill, floats};
use crate::{ConfigError, FaultError, PyScenario, ShapeError, api_err};
use hri_api::{
    Cascade, ControllerSpec, ImpedanceLoop, InnerLoop, OUTER_OUTPUTS, SampleError, StateError,
    StateLayout, StepError, Supervised,
};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

fn step_err(e: StepError) -> PyErr {
    match e {
        StepError::Shape { .. } => ShapeError::new_err(e.to_string()),
        StepError::Time { .. } => ConfigError::new_err(e.to_string()),
        _ => FaultError::new_err(e.to_string()),
    }
}

fn state_err(e: StateError) -> PyErr {
    match e {
        StateError::Length { .. } => ShapeError::new_err(e.to_string()),
        _ => ConfigError::new_err(e.to_string()),
    }
}

/// A step's signals by their names ([`hri_api::SIGNALS`]), into stack buffers.
struct Signals<const K: usize> {
    buf: [[f64; 8]; K],
    len: [usize; K],
}

impl<const K: usize> Signals<K> {
    #[inline]
    fn read(v: [&Bound<'_, PyAny>; K], names: [&str; K], dim: usize) -> PyResult<Self> {
        let mut s = Self {
            buf: [[0.0; 8]; K],
            len: [0; K],
        };
        for k in 0..K {
            s.len[k] = fill(v[k], names[k], dim, &mut s.buf[k])?;
        }
        Ok(s)
    }

    #[inline]
    fn slices(&self) -> [&[f64]; K] {
        std::array::from_fn(|k| &self.buf[k][..self.len[k]])
    }
}

/// The state as a dict of the boundary's parts: lists of floats; a supervised controller's
/// `last_t` a float or `None`, `faulty_since_good` an int, `last_tau` a list or `None`.
fn state_dict<'py>(
    py: Python<'py>,
    layout: &StateLayout,
    flat: &[f64],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let mut at = 0;
    for &(name, len) in layout {
        let part = &flat[at..at + len];
        at += len;
        match name {
            "last_t" => d.set_item(name, (!part[0].is_nan()).then_some(part[0]))?,
            "faulty_since_good" => d.set_item(name, part[0] as u64)?,
            "last_tau" => d.set_item(
                name,
                (!part.iter().all(|x| x.is_nan())).then(|| part.to_vec()),
            )?,
            _ => d.set_item(name, part.to_vec())?,
        }
    }
    Ok(d)
}

/// The flat state of a dict [`state_dict`] gave (lengths checked; `None` where it means none).
fn state_flat(layout: &StateLayout, state: &Bound<'_, PyDict>) -> PyResult<Vec<f64>> {
    let mut flat = Vec::new();
    for &(name, len) in layout {
        let v = state
            .get_item(name)?
            .ok_or_else(|| ConfigError::new_err(format!("state: no `{name}`")))?;
        if v.is_none() && matches!(name, "last_t" | "last_tau") {
            flat.extend(std::iter::repeat_n(f64::NAN, len));
            continue;
        }
        if name == "faulty_since_good" {
            flat.push(v.extract::<u32>()? as f64);
            continue;
        }
        let values: Vec<f64> = if name == "last_t" {
            vec![v.extract()?]
        } else {
            v.extract()?
        };
        if values.len() != len {
            return Err(ShapeError::new_err(format!(
                "state `{name}`: {} values, expected {len}",
                values.len()
            )));
        }
        if let Some((i, x)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(ConfigError::new_err(format!(
                "state `{name}[{i}]` = {x} is not finite"
            )));
        }
        flat.extend(values);
    }
    Ok(flat)
}

/// The start's signals, a sequence of six vectors of the task's axes, flattened.
fn start_of(start: &Bound<'_, PyAny>, task_dim: usize) -> PyResult<Vec<f64>> {
    let six: Vec<Bound<'_, PyAny>> = start.extract().map_err(|_| {
        ShapeError::new_err("start: six vectors (x, x_dot, x_d, x_d_dot, x_d_ddot, f_h)")
    })?;
    if six.len() != 6 {
        return Err(ShapeError::new_err(format!(
            "start: {} vectors, expected six (x, x_dot, x_d, x_d_dot, x_d_ddot, f_h)",
            six.len()
        )));
    }
    let mut flat = Vec::with_capacity(6 * task_dim);
    for (v, name) in six.iter().zip(hri_api::SIGNALS) {
        let f = floats(v, &format!("start {name}"), task_dim)?;
        if f.len() != task_dim {
            return Err(ShapeError::new_err(format!(
                "start {name}: {} values, expected {task_dim} (one per task axis)",
                f.len()
            )));
        }
        flat.extend_from_slice(&f);
    }
    Ok(flat)
}

/// A scenario's controller spec, with the start's signals when given.
fn spec_of(scenario: &PyScenario, start: Option<&Bound<'_, PyAny>>) -> PyResult<ControllerSpec> {
    let spec = scenario.scenario.controller_spec();
    match start {
        Some(s) => {
            let flat = start_of(s, spec.task_dim)?;
            spec.with_start(&flat).map_err(api_err)
        }
        None => Ok(spec),
    }
}

/// The pose coordinates of `spec`'s task ([`ControllerSpec::pose_coordinates`]) from Python.
fn pose_coordinates_of<'py>(
    py: Python<'py>,
    spec: &ControllerSpec,
    position: &Bound<'py, PyAny>,
    rotation: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p = floats(position, "position", 3)?;
    let r = crate::convert::matrix(rotation, "rotation", 9)?;
    let x = spec.pose_coordinates(&p, &r).map_err(api_err)?;
    Ok(PyArray1::from_slice(py, &x))
}

/// The spec pickled as its parts.
fn spec_from_parts(
    inner_toml: Option<&str>,
    outer_toml: Option<&str>,
    task_dim: usize,
    x_b: Option<(Vec<f64>, Vec<f64>)>,
    start: Option<Vec<f64>>,
    chart_centre: Option<Vec<f64>>,
) -> PyResult<ControllerSpec> {
    let mut spec =
        ControllerSpec::from_tables(inner_toml, outer_toml, task_dim).map_err(api_err)?;
    if let Some((x_b0, x_b_dot0)) = x_b {
        spec = spec
            .with_reference_start(&x_b0, &x_b_dot0)
            .map_err(api_err)?;
    }
    if let Some(s) = start {
        spec = spec.with_start(&s).map_err(api_err)?;
    }
    if let Some(c) = chart_centre {
        spec = spec.with_chart_centre(&c).map_err(api_err)?;
    }
    Ok(spec)
}

fn toml_of<T: serde::Serialize>(v: &T) -> PyResult<String> {
    toml::to_string(v).map_err(|e| ConfigError::new_err(e.to_string()))
}

/// `obj` pickled as `type(obj)._from_parts(*parts)`.
fn reduce<'py>(
    obj: &Bound<'py, PyAny>,
    parts: Bound<'py, PyTuple>,
) -> PyResult<Bound<'py, PyTuple>> {
    let from_parts = obj.get_type().getattr("_from_parts")?;
    PyTuple::new(obj.py(), [from_parts, parts.into_any()])
}

/// The spec's parts for `_from_parts`: `(inner_toml, outer_toml, task_dim, x_b0, x_b_dot0,
/// start, chart_centre)` (the chart's centre by rows, a pose task's).
type SpecParts = (
    String,
    String,
    usize,
    Vec<f64>,
    Vec<f64>,
    Option<Vec<f64>>,
    Option<Vec<f64>>,
);

fn spec_parts(s: &ControllerSpec) -> PyResult<SpecParts> {
    Ok((
        toml_of(&s.inner)?,
        toml_of(&s.outer)?,
        s.task_dim,
        s.x_b0.clone(),
        s.x_b_dot0.clone(),
        s.start.clone(),
        s.chart_centre.map(|c| c.concat()),
    ))
}

/// The paper's two loops in cascade (Algorithm 1) as a sampled-data controller for a 2- or
/// 3-axis task, with its state: `step` gives the command and advances the state by one period.
/// What the outer loop gave at the last sample, as a dict of arrays (`None` before any).
fn adapted_dict<'py>(
    py: Python<'py>,
    a: Option<hri_api::Adapted<'_>>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(a) = a else { return Ok(None) };
    let d = PyDict::new(py);
    d.set_item("t_s", a.t_s)?;
    d.set_item("x_m", PyArray1::from_slice(py, a.x_m))?;
    d.set_item("b_r", PyArray1::from_slice(py, a.b_r))?;
    d.set_item("k_r", PyArray1::from_slice(py, a.k_r))?;
    Ok(Some(d))
}

#[pyclass(module = "hri_impedance", name = "Cascade")]
pub(crate) struct PyCascade {
    pub(crate) c: Cascade,
}

#[pymethods]
impl PyCascade {
    /// The controller of a scenario, planar (2 axes) or an arm's (3): its `[inner]` and
    /// `[outer]` tables, with the layers beyond the paper they configure, and its reference
    /// model's start `initial.x_b_m`, `initial.x_b_dot_m_s`; stepped every `period_s`. A
    /// `fixed_at_start` outer loop (the baseline) freezes its impedance at `start`, the six
    /// signals `(x, x_dot, x_d, x_d_dot, x_d_ddot, f_h)` at `t = 0`.
    #[staticmethod]
    #[pyo3(signature = (scenario, period_s = 1e-3, start = None))]
    fn from_scenario(
        scenario: &PyScenario,
        period_s: f64,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let c = Cascade::new(spec_of(scenario, start)?, period_s).map_err(api_err)?;
        Ok(Self { c })
    }

    /// The controller from TOML text of an `[inner]` table and an `[outer]` table (the
    /// scenario file's, without their headers), for `task_dim` axes, starting on the plan
    /// (`x_b = 0`).
    #[staticmethod]
    #[pyo3(signature = (inner_toml, outer_toml, period_s = 1e-3, task_dim = 2))]
    fn from_toml(
        inner_toml: &str,
        outer_toml: &str,
        period_s: f64,
        task_dim: usize,
    ) -> PyResult<Self> {
        let spec = spec_from_parts(
            Some(inner_toml),
            Some(outer_toml),
            task_dim,
            None,
            None,
            None,
        )?;
        Ok(Self {
            c: Cascade::new(spec, period_s).map_err(api_err)?,
        })
    }

    /// What `pickle` calls: the controller of these tables with this state.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn _from_parts(
        inner_toml: &str,
        outer_toml: &str,
        period_s: f64,
        task_dim: usize,
        x_b0: Vec<f64>,
        x_b_dot0: Vec<f64>,
        state: &Bound<'_, PyDict>,
        start: Option<Vec<f64>>,
        chart_centre: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let spec = spec_from_parts(
            Some(inner_toml),
            Some(outer_toml),
            task_dim,
            Some((x_b0, x_b_dot0)),
            start,
            chart_centre,
        )?;
        let mut c = Self {
            c: Cascade::new(spec, period_s).map_err(api_err)?,
        };
        c.set_state(state)?;
        Ok(c)
    }

    /// The sample period (s).
    #[getter]
    fn period_s(&self) -> f64 {
        self.c.period().seconds()
    }

    /// The task's dimension: 2, 3 or 6 (the whole pose).
    #[getter]
    fn task_dim(&self) -> usize {
        self.c.task_dim()
    }

    /// A pose task's coordinates `[p; log(R R_cᵀ)]` of the tool at `position` (m) with the
    /// rotation `rotation` (3 × 3, or 9 values by rows), in its scenario's chart: what `step`
    /// takes as `x` (and `x_d`) on six axes; `x_dot` is `[v; ω]`. Refused for a position task
    /// and for a matrix that is not a rotation.
    fn pose_coordinates<'py>(
        &self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        rotation: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        pose_coordinates_of(py, self.c.spec(), position, rotation)
    }

    /// One sample at time `t` (s, finite and later than the last step's) with the measured `x`
    /// (m), `x_dot` (m/s), the plan `x_d` (m), `x_d_dot` (m/s), `x_d_ddot` (m/s²) and the
    /// measured force `f_h` (N), each a real array or a sequence of `task_dim`: returns the
    /// command `τ` (N, task space) and advances the state. A real-time fault raises
    /// `FaultError` and leaves the state as it was; a bad `t` raises `ConfigError`.
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        x_dot: &Bound<'py, PyAny>,
        x_d: &Bound<'py, PyAny>,
        x_d_dot: &Bound<'py, PyAny>,
        x_d_ddot: &Bound<'py, PyAny>,
        f_h: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let d = self.c.task_dim();
        let v = Signals::read([x, x_dot, x_d, x_d_dot, x_d_ddot, f_h], hri_api::SIGNALS, d)?;
        let mut tau = [0.0; 6];
        let tau = &mut tau[..d];
        self.c.step(t, v.slices(), tau).map_err(step_err)?;
        Ok(PyArray1::from_slice(py, tau))
    }

    /// What the outer loop gave at the last sample: `{"t_s", "x_m", "b_r", "k_r"}` (the
    /// reference, the damping `B_r` and stiffness `K_r` in use, per kg of `M_r`, each an array
    /// of `task_dim`), or `None` before the first sample, after a faulted one, `set_state` or
    /// `reset`: what a loop driven in Python records beside its signals.
    fn adapted<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        adapted_dict(py, self.c.adapted())
    }

    /// The state: `{"outer": [x_b, ẋ_b, Ŵ2...], "w1": [Ŵ1...]}` (lists of floats).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut flat = vec![0.0; self.c.state_len()];
        self.c.save(&mut flat).map_err(state_err)?;
        state_dict(py, &self.c.layout(), &flat)
    }

    /// Restore a state from `state()`'s dict (lengths and finiteness checked; the clock is
    /// forgotten).
    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let flat = state_flat(&self.c.layout(), state)?;
        self.c.restore(&flat).map_err(state_err)
    }

    /// Back to the start: the initial state, no sample stepped yet.
    fn reset(&mut self) {
        self.c.reset();
    }

    /// Pickled as its tables, period, task dimension and state.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        let py = slf.py();
        let (inner, outer, dim, x_b0, x_b_dot0, start, chart) = spec_parts(me.c.spec())?;
        let parts = (
            inner,
            outer,
            me.c.period().seconds(),
            dim,
            x_b0,
            x_b_dot0,
            me.state(py)?,
            start,
            chart,
        )
            .into_pyobject(py)?;
        reduce(slf.as_any(), parts)
    }
}

/// The spec of a loop from its table's TOML or a scenario, exactly one of them.
fn one_of(
    what: &str,
    toml_text: Option<&str>,
    scenario: Option<&PyScenario>,
    task_dim: Option<usize>,
    start: Option<&Bound<'_, PyAny>>,
) -> PyResult<ControllerSpec> {
    let table = if what == "InnerLoop" {
        "inner_toml"
    } else {
        "outer_toml"
    };
    let spec = match (toml_text, scenario) {
        (Some(t), None) => {
            let d = task_dim.unwrap_or(2);
            if what == "InnerLoop" {
                spec_from_parts(Some(t), None, d, None, None, None)?
            } else {
                spec_from_parts(None, Some(t), d, None, None, None)?
            }
        }
        (None, Some(s)) => {
            let spec = s.scenario.controller_spec();
            if let Some(d) = task_dim
                && d != spec.task_dim
            {
                return Err(ConfigError::new_err(format!(
                    "{what}: task_dim = {d}, but scenario `{}` has {} axes",
                    s.scenario.name(),
                    spec.task_dim
                )));
            }
            spec
        }
        _ => {
            return Err(ConfigError::new_err(format!(
                "{what}: give exactly one of {table} and scenario"
            )));
        }
    };
    match start {
        Some(s) => {
            let flat = start_of(s, spec.task_dim)?;
            spec.with_start(&flat).map_err(api_err)
        }
        None => Ok(spec),
    }
}

/// The inner loop on its own (Section 3.2: the law (14) or (24), the weight law (16)) for a 2-
/// or 3-axis task, with its weights `Ŵ1`, stepped every period by forward Euler.
#[pyclass(module = "hri_impedance", name = "InnerLoop")]
pub(crate) struct PyInnerLoop {
    l: InnerLoop,
}

#[pymethods]
impl PyInnerLoop {
    /// From the TOML of an `[inner]` table (without its header; `task_dim` axes, 2 by default),
    /// or a scenario's (its own dimension).
    #[new]
    #[pyo3(signature = (inner_toml = None, scenario = None, period_s = 1e-3, task_dim = None))]
    fn new(
        inner_toml: Option<&str>,
        scenario: Option<&PyScenario>,
        period_s: f64,
        task_dim: Option<usize>,
    ) -> PyResult<Self> {
        let spec = one_of("InnerLoop", inner_toml, scenario, task_dim, None)?;
        Ok(Self {
            l: InnerLoop::new(spec, period_s).map_err(api_err)?,
        })
    }

    /// What `pickle` calls.
    #[staticmethod]
    fn _from_parts(
        inner_toml: &str,
        period_s: f64,
        task_dim: usize,
        state: &Bound<'_, PyDict>,
    ) -> PyResult<Self> {
        let spec = spec_from_parts(Some(inner_toml), None, task_dim, None, None, None)?;
        let mut l = Self {
            l: InnerLoop::new(spec, period_s).map_err(api_err)?,
        };
        l.set_state(state)?;
        Ok(l)
    }

    /// The task's dimension: 2, 3 or 6 (the whole pose).
    #[getter]
    fn task_dim(&self) -> usize {
        self.l.spec().task_dim
    }

    /// One sample: the command `τ` (N) of (14)/(24) on the measured `x`, `x_dot`, the plan
    /// `x_d`, the reference `x_m`, `x_m_dot`, `x_m_ddot` and the force `f_h`, then `Ŵ1` advanced
    /// by (16). A fault raises `FaultError` and leaves `Ŵ1` as it was.
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        x_dot: &Bound<'py, PyAny>,
        x_d: &Bound<'py, PyAny>,
        x_m: &Bound<'py, PyAny>,
        x_m_dot: &Bound<'py, PyAny>,
        x_m_ddot: &Bound<'py, PyAny>,
        f_h: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let d = self.l.spec().task_dim;
        let v = Signals::read(
            [x, x_dot, x_d, x_m, x_m_dot, x_m_ddot, f_h],
            hri_api::INNER_SIGNALS,
            d,
        )?;
        let mut tau = [0.0; 6];
        let tau = &mut tau[..d];
        self.l.step(t, v.slices(), tau).map_err(step_err)?;
        Ok(PyArray1::from_slice(py, tau))
    }

    /// `{"w1": [Ŵ1 ...]}`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state_dict(py, &self.l.layout(), self.l.state())
    }

    /// Restore `state()`'s dict.
    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let flat = state_flat(&self.l.layout(), state)?;
        self.l.restore(&flat).map_err(state_err)
    }

    /// Pickled as its table, period, task dimension and weights.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        let py = slf.py();
        let parts = (
            toml_of(&me.l.spec().inner)?,
            me.l.period().seconds(),
            me.l.spec().task_dim,
            me.state(py)?,
        )
            .into_pyobject(py)?;
        reduce(slf.as_any(), parts)
    }
}

/// The reference model (2) with the outer loop's impedance adaptation (28)-(34) on its own, for
/// a 2- or 3-axis task, with its state `[x_b, ẋ_b, Ŵ2]`, stepped every period by forward Euler.
#[pyclass(module = "hri_impedance", name = "ImpedanceLoop")]
pub(crate) struct PyImpedanceLoop {
    l: ImpedanceLoop,
}

#[pymethods]
impl PyImpedanceLoop {
    /// From the TOML of an `[outer]` table (without its header; `task_dim` axes, 2 by default,
    /// starting on the plan), or a scenario's (its own dimension, with its reference model's
    /// start `initial.x_b_m`, `initial.x_b_dot_m_s`). A `fixed_at_start` mode freezes its
    /// impedance at `start`, the six signals at `t = 0`.
    #[new]
    #[pyo3(signature = (outer_toml = None, scenario = None, period_s = 1e-3, task_dim = None, start = None))]
    fn new(
        outer_toml: Option<&str>,
        scenario: Option<&PyScenario>,
        period_s: f64,
        task_dim: Option<usize>,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let spec = one_of("ImpedanceLoop", outer_toml, scenario, task_dim, start)?;
        Ok(Self {
            l: ImpedanceLoop::new(spec, period_s).map_err(api_err)?,
        })
    }

    /// What `pickle` calls.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn _from_parts(
        outer_toml: &str,
        period_s: f64,
        task_dim: usize,
        state: &Bound<'_, PyDict>,
        x_b0: Vec<f64>,
        x_b_dot0: Vec<f64>,
        start: Option<Vec<f64>>,
        chart_centre: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let spec = spec_from_parts(
            None,
            Some(outer_toml),
            task_dim,
            Some((x_b0, x_b_dot0)),
            start,
            chart_centre,
        )?;
        let mut l = Self {
            l: ImpedanceLoop::new(spec, period_s).map_err(api_err)?,
        };
        l.set_state(state)?;
        Ok(l)
    }

    /// The task's dimension: 2, 3 or 6 (the whole pose).
    #[getter]
    fn task_dim(&self) -> usize {
        self.l.spec().task_dim
    }

    /// One sample on the measured `x`, `x_dot`, the plan `x_d`, `x_d_dot`, `x_d_ddot` and the
    /// force `f_h`: `{"x_m", "x_m_dot", "x_m_ddot", "b_r", "k_r"}` (float64 arrays), then the state
    /// advanced. A fault raises `FaultError` and leaves the state as it was.
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        x_dot: &Bound<'py, PyAny>,
        x_d: &Bound<'py, PyAny>,
        x_d_dot: &Bound<'py, PyAny>,
        x_d_ddot: &Bound<'py, PyAny>,
        f_h: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = self.l.spec().task_dim;
        let v = Signals::read([x, x_dot, x_d, x_d_dot, x_d_ddot, f_h], hri_api::SIGNALS, d)?;
        let mut out = [0.0; 30];
        let out = &mut out[..5 * d];
        self.l.step(t, v.slices(), out).map_err(step_err)?;
        let dict = PyDict::new(py);
        for (k, name) in OUTER_OUTPUTS.iter().enumerate() {
            dict.set_item(name, PyArray1::from_slice(py, &out[k * d..(k + 1) * d]))?;
        }
        Ok(dict)
    }

    /// `{"outer": [x_b, ẋ_b, Ŵ2 ...]}`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state_dict(py, &self.l.layout(), self.l.state())
    }

    /// Restore `state()`'s dict.
    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let flat = state_flat(&self.l.layout(), state)?;
        self.l.restore(&flat).map_err(state_err)
    }

    /// Pickled as its table, period, task dimension and state.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        let py = slf.py();
        let (_, outer, dim, x_b0, x_b_dot0, start, chart) = spec_parts(me.l.spec())?;
        let parts = (
            outer,
            me.l.period().seconds(),
            dim,
            me.state(py)?,
            x_b0,
            x_b_dot0,
            start,
            chart,
        )
            .into_pyobject(py)?;
        reduce(slf.as_any(), parts)
    }
}

/// The cascade behind its watchdog (beyond the paper), for a robot's loop: `step` never raises
/// on a sample and always returns a finite command, with the sample's status: a late,
/// repeated or non-finite sample, a gap of lost samples, or a fault of the loops is named, and
/// the command is the safe one (the last command held once, then zero force).
#[pyclass(module = "hri_impedance", name = "Supervised")]
pub(crate) struct PySupervised {
    s: Supervised,
}

#[pymethods]
impl PySupervised {
    /// A scenario's cascade (as `Cascade.from_scenario`) behind a watchdog that calls an
    /// interval of more than `max_gap_periods` (> 1) periods a gap.
    #[staticmethod]
    #[pyo3(signature = (scenario, period_s = 1e-3, max_gap_periods = 3.0, start = None))]
    fn from_scenario(
        scenario: &PyScenario,
        period_s: f64,
        max_gap_periods: f64,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let s = Supervised::new(spec_of(scenario, start)?, period_s, max_gap_periods)
            .map_err(api_err)?;
        Ok(Self { s })
    }

    /// A cascade (its tables, period and state at this moment) behind a watchdog.
    #[new]
    #[pyo3(signature = (cascade, max_gap_periods = 3.0))]
    fn new(cascade: &PyCascade, max_gap_periods: f64) -> PyResult<Self> {
        let s = Supervised::of_cascade(&cascade.c, max_gap_periods).map_err(api_err)?;
        Ok(Self { s })
    }

    /// What `pickle` calls.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn _from_parts(
        inner_toml: &str,
        outer_toml: &str,
        period_s: f64,
        task_dim: usize,
        x_b0: Vec<f64>,
        x_b_dot0: Vec<f64>,
        state: &Bound<'_, PyDict>,
        max_gap_periods: f64,
        start: Option<Vec<f64>>,
        chart_centre: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let spec = spec_from_parts(
            Some(inner_toml),
            Some(outer_toml),
            task_dim,
            Some((x_b0, x_b_dot0)),
            start,
            chart_centre,
        )?;
        let mut s = Self {
            s: Supervised::new(spec, period_s, max_gap_periods).map_err(api_err)?,
        };
        s.set_state(state)?;
        Ok(s)
    }

    /// The sample period (s).
    #[getter]
    fn period_s(&self) -> f64 {
        self.s.period().seconds()
    }

    /// The task's dimension: 2, 3 or 6 (the whole pose).
    #[getter]
    fn task_dim(&self) -> usize {
        self.s.task_dim()
    }

    /// [`Cascade.pose_coordinates`]: the pose task's `x` of a tool's position and rotation.
    fn pose_coordinates<'py>(
        &self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        rotation: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        pose_coordinates_of(py, self.s.spec(), position, rotation)
    }

    /// One sample, as `Cascade.step`: `{"tau": the command (finite, always), "fault": None or
    /// the fault's name (`hri_impedance.FAULTS`: "not_later", "gap", "non_finite",
    /// "barrier_reached", "hurwitz_lost", ...), "message": the fault's text naming the time and
    /// the signal, "action": None, "hold_last" or "zero_force"}`. Only a wrong array shape
    /// raises (`ShapeError`): a programming error, not a sample's.
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        x_dot: &Bound<'py, PyAny>,
        x_d: &Bound<'py, PyAny>,
        x_d_dot: &Bound<'py, PyAny>,
        x_d_ddot: &Bound<'py, PyAny>,
        f_h: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = self.s.task_dim();
        let v = Signals::read([x, x_dot, x_d, x_d_dot, x_d_ddot, f_h], hri_api::SIGNALS, d)?;
        let mut tau = [0.0; 6];
        let tau = &mut tau[..d];
        let status = self.s.step(t, v.slices(), tau);
        let d = PyDict::new(py);
        d.set_item("tau", PyArray1::from_slice(py, tau))?;
        match status {
            Ok(()) => {
                d.set_item("fault", py.None())?;
                d.set_item("message", py.None())?;
                d.set_item("action", py.None())?;
            }
            Err(SampleError::Faulted(f)) => {
                d.set_item("fault", f.fault.name())?;
                d.set_item("message", f.detail.to_string())?;
                d.set_item("action", hri_api::action_name(f.action))?;
            }
            Err(e) => return Err(ShapeError::new_err(e.to_string())),
        }
        Ok(d)
    }

    /// As `Cascade.adapted`: `None` also after a sample that faulted (its command is the
    /// watchdog's, not the loops').
    fn adapted<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        adapted_dict(py, self.s.adapted())
    }

    /// The cascade's state and the watchdog's memory: `{"outer", "w1", "last_t",
    /// "faulty_since_good", "last_tau"}`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut flat = vec![0.0; self.s.state_len()];
        self.s.save(&mut flat).map_err(state_err)?;
        state_dict(py, &self.s.layout(), &flat)
    }

    /// Restore `state()`'s dict (lengths and finiteness checked).
    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let flat = state_flat(&self.s.layout(), state)?;
        self.s.restore(&flat).map_err(state_err)
    }

    /// A new run of the robot's clock (time starting again at 0): the watchdog forgets the
    /// last sample's time, its held command and its count of faults; the loops keep what they
    /// learned.
    fn restart_clock(&mut self) {
        self.s.restart_clock();
    }

    /// Back to the start: the loops' initial state and a watchdog that has seen no sample.
    fn reset(&mut self) {
        self.s.reset();
    }

    /// Pickled as its tables, period, task dimension, state and watchdog.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        let py = slf.py();
        let (inner, outer, dim, x_b0, x_b_dot0, start, chart) = spec_parts(me.s.spec())?;
        let parts = (
            inner,
            outer,
            me.s.period().seconds(),
            dim,
            x_b0,
            x_b_dot0,
            me.state(py)?,
            me.s.max_gap_periods(),
            start,
            chart,
        )
            .into_pyobject(py)?;
        reduce(slf.as_any(), parts)
    }
}
