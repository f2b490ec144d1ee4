//! The controllers for a robot's Python control loop, for a 2-axis task (the planar study) or a
//! 3-axis one (an arm's tool point): the cascade of Algorithm 1, each loop on its own, and the
//! cascade behind its watchdog. Each holds its loops (immutable, validated once) and its state,
//! steps it in place, gives the state as a dict and takes it back, and pickles as the TOML of
//! its configuration with its state.

use crate::{ConfigError, FaultError, PyScenario, ShapeError, config_err};
use hri_cascade::nalgebra::SVector;
use hri_cascade::{
    Cascade, CascadeState, ControlLoop, ImpedanceConfig, ImpedanceLoop, ImpedanceMode, InnerLoop,
    InnerLoopConfig, InnerSignals, InnerWorkspace, OuterSignals, OuterWorkspace, Period,
    SafeAction, Supervised, SupervisedState, WatchdogConfig, WatchdogFault, WatchdogMemory,
};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// A value for a 2-axis task or a 3-axis one.
enum Dim<A, B> {
    Two(A),
    Three(B),
}

/// `$body` with `$x` the value of whichever task dimension `$e` holds.
macro_rules! by_dim {
    ($e:expr, $x:ident => $body:expr) => {
        match $e {
            Dim::Two($x) => $body,
            Dim::Three($x) => $body,
        }
    };
}

/// The task dimensions the controllers take.
fn check_dim(task_dim: usize) -> PyResult<()> {
    if matches!(task_dim, 2 | 3) {
        Ok(())
    } else {
        Err(ConfigError::new_err(format!(
            "task_dim = {task_dim}: the controllers take 2 axes (the planar arm) or 3 (an arm's tool point)"
        )))
    }
}

/// A task-space vector of `N` axes from a float64 array or a sequence of numbers (values as
/// they are: a non-finite one is the controller's to refuse).
pub(crate) fn vector<const N: usize>(
    v: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<SVector<f64, N>> {
    if let Ok(a) = v.cast::<PyArray1<f64>>() {
        let ro = a.readonly();
        let s = ro
            .as_slice()
            .map_err(|e| ShapeError::new_err(format!("{name}: {e}")))?;
        if s.len() != N {
            return Err(ShapeError::new_err(format!(
                "{name}: {} values, expected {N} (one per task axis)",
                s.len()
            )));
        }
        return Ok(SVector::from_column_slice(s));
    }
    if let Ok(a) = v.cast::<numpy::PyUntypedArray>() {
        return Err(ShapeError::new_err(format!(
            "{name}: an array of dtype {} and {} dimension(s); expected a float64 vector of {N}",
            a.dtype(),
            a.ndim()
        )));
    }
    let values: Vec<f64> = v.extract().map_err(|_| {
        ShapeError::new_err(format!(
            "{name}: expected {N} numbers (a float64 array or a sequence), got a {}",
            v.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })?;
    if values.len() != N {
        return Err(ShapeError::new_err(format!(
            "{name}: {} values, expected {N} (one per task axis)",
            values.len()
        )));
    }
    Ok(SVector::from_column_slice(&values))
}

/// The outer loop's (and the cascade's) signals from the six arguments of a `step`, in the
/// order `x, x_dot, x_d, x_d_dot, x_d_ddot, f_h`.
fn outer_signals<const N: usize>(v: [&Bound<'_, PyAny>; 6]) -> PyResult<OuterSignals<N>> {
    Ok(OuterSignals {
        x: vector::<N>(v[0], "x")?,
        x_dot: vector::<N>(v[1], "x_dot")?,
        x_d: vector::<N>(v[2], "x_d")?,
        x_d_dot: vector::<N>(v[3], "x_d_dot")?,
        x_d_ddot: vector::<N>(v[4], "x_d_ddot")?,
        f_h: vector::<N>(v[5], "f_h")?,
    })
}

/// A state vector from a dict entry, its length and finiteness checked.
fn state_entry(state: &Bound<'_, PyDict>, key: &str, want: usize) -> PyResult<Vec<f64>> {
    let v: Vec<f64> = state
        .get_item(key)?
        .ok_or_else(|| ConfigError::new_err(format!("state: no `{key}`")))?
        .extract()?;
    if v.len() != want {
        return Err(ShapeError::new_err(format!(
            "state `{key}`: {} values, expected {want}",
            v.len()
        )));
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(ConfigError::new_err(format!(
            "state `{key}[{i}]` = {x} is not finite"
        )));
    }
    Ok(v)
}

/// What a controller is made from: the loops' tables, the reference model's start, the
/// period and the task dimension (what it pickles as).
#[derive(Clone)]
struct Made {
    inner: InnerLoopConfig,
    outer: ImpedanceConfig,
    x_b0: Vec<f64>,
    x_b_dot0: Vec<f64>,
    period: Period,
    task_dim: usize,
    /// The signals at `t = 0` (`x, x_dot, x_d, x_d_dot, x_d_ddot, f_h`, flattened) that a
    /// `fixed_at_start` outer loop freezes its impedance at.
    start: Option<Vec<f64>>,
}

fn toml_of<T: serde::Serialize>(v: &T) -> PyResult<String> {
    toml::to_string(v).map_err(|e| config_err(&e))
}

impl Made {
    /// A scenario's loops (its `[inner]` and `[outer]` tables, `initial.x_b_m`,
    /// `initial.x_b_dot_m_s`), planar or an arm's.
    fn of_scenario(s: &PyScenario, period_s: f64) -> PyResult<Self> {
        let period = Period::new(period_s).map_err(|e| config_err(&e))?;
        if let Some(c) = s.scenario.planar() {
            return Ok(Self {
                inner: c.inner.clone(),
                outer: c.outer.clone(),
                x_b0: c.initial.x_b_m.to_vec(),
                x_b_dot0: c.initial.x_b_dot_m_s.to_vec(),
                period,
                task_dim: 2,
                start: None,
            });
        }
        let Some(c) = s.scenario.arm() else {
            return Err(ConfigError::new_err(format!(
                "scenario `{}`: neither planar nor an arm's",
                s.scenario.name()
            )));
        };
        Ok(Self {
            inner: c.inner.clone(),
            outer: c.outer.clone(),
            x_b0: c.initial.x_b_m.to_vec(),
            x_b_dot0: c.initial.x_b_dot_m_s.to_vec(),
            period,
            task_dim: 3,
            start: None,
        })
    }

    /// From the TOML of the tables, starting on the plan (`x_b = 0`).
    fn of_toml(
        inner_toml: Option<&str>,
        outer_toml: Option<&str>,
        period_s: f64,
        task_dim: usize,
    ) -> PyResult<Self> {
        check_dim(task_dim)?;
        Ok(Self {
            inner: match inner_toml {
                Some(t) => toml::from_str(t).map_err(|e| config_err(&e))?,
                None => InnerLoopConfig::paper(),
            },
            outer: match outer_toml {
                Some(t) => toml::from_str(t).map_err(|e| config_err(&e))?,
                None => ImpedanceConfig::paper_adaptive(),
            },
            x_b0: vec![0.0; task_dim],
            x_b_dot0: vec![0.0; task_dim],
            period: Period::new(period_s).map_err(|e| config_err(&e))?,
            task_dim,
            start: None,
        })
    }

    /// The outer loop, frozen at the start's signals for a `fixed_at_start` mode.
    fn outer_loop<const M: usize>(&self) -> PyResult<ImpedanceLoop<M>> {
        if !matches!(self.outer.mode, ImpedanceMode::FixedAtStart { .. }) {
            return ImpedanceLoop::<M>::new(&self.outer).map_err(|e| config_err(&e));
        }
        let Some(v) = &self.start else {
            return Err(ConfigError::new_err(
                "`outer.mode.kind = \"fixed_at_start\"` freezes the impedance at the start's \
                 signals: pass start=(x, x_dot, x_d, x_d_dot, x_d_ddot, f_h) at t = 0",
            ));
        };
        let at = |k: usize| SVector::<f64, M>::from_column_slice(&v[k * M..(k + 1) * M]);
        let s0 = OuterSignals {
            x: at(0),
            x_dot: at(1),
            x_d: at(2),
            x_d_dot: at(3),
            x_d_ddot: at(4),
            f_h: at(5),
        };
        ImpedanceLoop::<M>::fixed_at_start(&self.outer, 0.0, &self.x_b0, &self.x_b_dot0, &s0)
            .map_err(|e| config_err(&e))
    }

    /// With the start's signals (a sequence of six vectors of `task_dim`), checked.
    fn with_start(mut self, start: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let Some(start) = start else { return Ok(self) };
        let six: Vec<Bound<'_, PyAny>> = start.extract().map_err(|_| {
            ShapeError::new_err("start: six vectors (x, x_dot, x_d, x_d_dot, x_d_ddot, f_h)")
        })?;
        if six.len() != 6 {
            return Err(ShapeError::new_err(format!(
                "start: {} vectors, expected six (x, x_dot, x_d, x_d_dot, x_d_ddot, f_h)",
                six.len()
            )));
        }
        let names = ["x", "x_dot", "x_d", "x_d_dot", "x_d_ddot", "f_h"];
        let mut flat = Vec::with_capacity(6 * self.task_dim);
        for (v, name) in six.iter().zip(names) {
            let name = format!("start {name}");
            if self.task_dim == 2 {
                flat.extend_from_slice(vector::<2>(v, &name)?.as_slice());
            } else {
                flat.extend_from_slice(vector::<3>(v, &name)?.as_slice());
            }
        }
        self.start = Some(flat);
        Ok(self)
    }

    /// The arguments `_from_parts` takes back.
    fn parts<'py>(
        &self,
        py: Python<'py>,
        state: Bound<'py, PyDict>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        (
            toml_of(&self.inner)?,
            toml_of(&self.outer)?,
            self.period.seconds(),
            self.task_dim,
            self.x_b0.clone(),
            self.x_b_dot0.clone(),
            state,
            self.start.clone(),
        )
            .into_pyobject(py)
    }

    fn from_parts(
        inner_toml: &str,
        outer_toml: &str,
        period_s: f64,
        task_dim: usize,
        x_b0: Vec<f64>,
        x_b_dot0: Vec<f64>,
        start: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let mut m = Self::of_toml(Some(inner_toml), Some(outer_toml), period_s, task_dim)?;
        if let Some(v) = &start
            && v.len() != 6 * task_dim
        {
            return Err(ShapeError::new_err(format!(
                "start: {} values, expected {}",
                v.len(),
                6 * task_dim
            )));
        }
        m.x_b0 = x_b0;
        m.x_b_dot0 = x_b_dot0;
        m.start = start;
        Ok(m)
    }
}

/// `obj` pickled as `type(obj)._from_parts(*parts)`.
fn reduce<'py>(
    obj: &Bound<'py, PyAny>,
    parts: Bound<'py, PyTuple>,
) -> PyResult<Bound<'py, PyTuple>> {
    let from_parts = obj.get_type().getattr("_from_parts")?;
    PyTuple::new(obj.py(), [from_parts, parts.into_any()])
}

/// The cascade of one task dimension and its state.
struct CascadeOf<const M: usize> {
    cascade: Cascade<M>,
    state: CascadeState,
}

impl<const M: usize> CascadeOf<M> {
    fn new(m: &Made) -> PyResult<Self> {
        let inner = InnerLoop::<M>::new(&m.inner).map_err(|e| config_err(&e))?;
        let outer = m.outer_loop::<M>()?;
        let cascade = Cascade::new(outer, inner, m.period);
        let state = cascade
            .initial_state(&m.x_b0, &m.x_b_dot0)
            .map_err(|e| config_err(&e))?;
        Ok(Self { cascade, state })
    }

    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        v: [&Bound<'py, PyAny>; 6],
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = outer_signals::<M>(v)?;
        let (_, inner) = self
            .cascade
            .step(t, &s, &mut self.state)
            .map_err(|e| FaultError::new_err(format!("t = {t} s: {e}")))?;
        Ok(PyArray1::from_slice(py, inner.tau.as_slice()))
    }
}

fn cascade_state<'py>(py: Python<'py>, st: &CascadeState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("outer", st.outer().to_vec())?;
    d.set_item("w1", st.w1().to_vec())?;
    Ok(d)
}

fn set_cascade_state(st: &mut CascadeState, state: &Bound<'_, PyDict>) -> PyResult<()> {
    let outer = state_entry(state, "outer", st.outer().len())?;
    let w1 = state_entry(state, "w1", st.w1().len())?;
    st.outer_mut().copy_from_slice(&outer);
    st.w1_mut().copy_from_slice(&w1);
    Ok(())
}

/// The paper's two loops in cascade (Algorithm 1) as a sampled-data controller for a 2- or
/// 3-axis task, with its state: `step` gives the command and advances the state by one period.
#[pyclass(module = "hri_impedance", name = "Cascade")]
pub(crate) struct PyCascade {
    by: Dim<CascadeOf<2>, CascadeOf<3>>,
    made: Made,
}

impl PyCascade {
    fn new(made: Made) -> PyResult<Self> {
        let by = match made.task_dim {
            2 => Dim::Two(CascadeOf::new(&made)?),
            _ => Dim::Three(CascadeOf::new(&made)?),
        };
        Ok(Self { by, made })
    }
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
        Self::new(Made::of_scenario(scenario, period_s)?.with_start(start)?)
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
        Self::new(Made::of_toml(
            Some(inner_toml),
            Some(outer_toml),
            period_s,
            task_dim,
        )?)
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
    ) -> PyResult<Self> {
        let mut c = Self::new(Made::from_parts(
            inner_toml, outer_toml, period_s, task_dim, x_b0, x_b_dot0, start,
        )?)?;
        c.set_state(state)?;
        Ok(c)
    }

    /// The sample period (s).
    #[getter]
    fn period_s(&self) -> f64 {
        self.made.period.seconds()
    }

    /// The task's dimension: 2 or 3.
    #[getter]
    fn task_dim(&self) -> usize {
        self.made.task_dim
    }

    /// One sample at time `t` (s) with the measured `x` (m), `x_dot` (m/s), the plan `x_d` (m),
    /// `x_d_dot` (m/s), `x_d_ddot` (m/s²) and the measured force `f_h` (N), each a float64
    /// array or a sequence of `task_dim`: returns the command `τ` (N, task space) and advances
    /// the state. A real-time fault raises `FaultError` and leaves the state as it was.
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
        let v = [x, x_dot, x_d, x_d_dot, x_d_ddot, f_h];
        by_dim!(&mut self.by, c => c.step(py, t, v))
    }

    /// The state: `{"outer": [x_b, ẋ_b, Ŵ2...], "w1": [Ŵ1...]}` (lists of floats).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        by_dim!(&self.by, c => cascade_state(py, &c.state))
    }

    /// Restore a state from [`Self::state`]'s dict (lengths checked).
    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        by_dim!(&mut self.by, c => set_cascade_state(&mut c.state, state))
    }

    /// Pickled as its tables, period, task dimension and state.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        let parts = me.made.parts(slf.py(), me.state(slf.py())?)?;
        reduce(slf.as_any(), parts)
    }
}

/// The inner loop of one task dimension with its weights.
struct InnerOf<const M: usize> {
    inner: InnerLoop<M>,
    w1: Vec<f64>,
    ws: InnerWorkspace,
}

impl<const M: usize> InnerOf<M> {
    fn new(config: &InnerLoopConfig) -> PyResult<Self> {
        let inner = InnerLoop::<M>::new(config).map_err(|e| config_err(&e))?;
        Ok(Self {
            w1: inner.initial_weights(),
            ws: inner.workspace(),
            inner,
        })
    }

    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        period: Period,
        v: [&Bound<'py, PyAny>; 7],
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = InnerSignals {
            x: vector::<M>(v[0], "x")?,
            x_dot: vector::<M>(v[1], "x_dot")?,
            x_d: vector::<M>(v[2], "x_d")?,
            x_m: vector::<M>(v[3], "x_m")?,
            x_m_dot: vector::<M>(v[4], "x_m_dot")?,
            x_m_ddot: vector::<M>(v[5], "x_m_ddot")?,
            f_h: vector::<M>(v[6], "f_h")?,
        };
        let out = self
            .inner
            .step(t, &mut self.w1, &s, &mut self.ws, period)
            .map_err(|e| FaultError::new_err(format!("t = {t} s: inner loop: {e}")))?;
        Ok(PyArray1::from_slice(py, out.tau.as_slice()))
    }
}

/// The tables of one loop from TOML or a scenario, exactly one of them.
fn one_of(
    what: &str,
    toml_text: Option<&str>,
    scenario: Option<&PyScenario>,
    period_s: f64,
    task_dim: Option<usize>,
) -> PyResult<Made> {
    match (toml_text, scenario) {
        (Some(t), None) => {
            let d = task_dim.unwrap_or(2);
            if what == "InnerLoop" {
                Made::of_toml(Some(t), None, period_s, d)
            } else {
                Made::of_toml(None, Some(t), period_s, d)
            }
        }
        (None, Some(s)) => {
            let m = Made::of_scenario(s, period_s)?;
            if let Some(d) = task_dim
                && d != m.task_dim
            {
                return Err(ConfigError::new_err(format!(
                    "{what}: task_dim = {d}, but scenario `{}` has {} axes",
                    s.scenario.name(),
                    m.task_dim
                )));
            }
            Ok(m)
        }
        _ => Err(ConfigError::new_err(format!(
            "{what}: give exactly one of {} and scenario",
            if what == "InnerLoop" {
                "inner_toml"
            } else {
                "outer_toml"
            }
        ))),
    }
}

/// The inner loop on its own (Section 3.2: the law (14) or (24), the weight law (16)) for a 2-
/// or 3-axis task, with its weights `Ŵ1`, stepped every period by forward Euler.
#[pyclass(module = "hri_impedance", name = "InnerLoop")]
pub(crate) struct PyInnerLoop {
    by: Dim<InnerOf<2>, InnerOf<3>>,
    made: Made,
}

impl PyInnerLoop {
    fn of(made: Made) -> PyResult<Self> {
        let by = match made.task_dim {
            2 => Dim::Two(InnerOf::new(&made.inner)?),
            _ => Dim::Three(InnerOf::new(&made.inner)?),
        };
        Ok(Self { by, made })
    }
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
        Self::of(one_of(
            "InnerLoop",
            inner_toml,
            scenario,
            period_s,
            task_dim,
        )?)
    }

    /// What `pickle` calls.
    #[staticmethod]
    fn _from_parts(
        inner_toml: &str,
        period_s: f64,
        task_dim: usize,
        state: &Bound<'_, PyDict>,
    ) -> PyResult<Self> {
        let mut l = Self::of(Made::of_toml(Some(inner_toml), None, period_s, task_dim)?)?;
        l.set_state(state)?;
        Ok(l)
    }

    /// The task's dimension: 2 or 3.
    #[getter]
    fn task_dim(&self) -> usize {
        self.made.task_dim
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
        let period = self.made.period;
        let v = [x, x_dot, x_d, x_m, x_m_dot, x_m_ddot, f_h];
        by_dim!(&mut self.by, l => l.step(py, t, period, v))
    }

    /// `{"w1": [Ŵ1 ...]}`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("w1", by_dim!(&self.by, l => l.w1.clone()))?;
        Ok(d)
    }

    /// Restore `state()`'s dict.
    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        by_dim!(&mut self.by, l => {
            l.w1 = state_entry(state, "w1", l.w1.len())?;
            Ok(())
        })
    }

    /// Pickled as its table, period, task dimension and weights.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        let py = slf.py();
        let parts = (
            toml_of(&me.made.inner)?,
            me.made.period.seconds(),
            me.made.task_dim,
            me.state(py)?,
        )
            .into_pyobject(py)?;
        reduce(slf.as_any(), parts)
    }
}

/// The outer loop of one task dimension with its state.
struct OuterOf<const M: usize> {
    outer: ImpedanceLoop<M>,
    state: Vec<f64>,
    ws: OuterWorkspace,
}

impl<const M: usize> OuterOf<M> {
    fn new(m: &Made) -> PyResult<Self> {
        let outer = m.outer_loop::<M>()?;
        Ok(Self {
            state: outer
                .initial_state(&m.x_b0, &m.x_b_dot0)
                .map_err(|e| config_err(&e))?,
            ws: outer.workspace(),
            outer,
        })
    }

    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        period: Period,
        v: [&Bound<'py, PyAny>; 6],
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = outer_signals::<M>(v)?;
        let o = self
            .outer
            .step(t, &mut self.state, &s, &mut self.ws, period)
            .map_err(|e| FaultError::new_err(format!("t = {t} s: outer loop: {e}")))?;
        let d = PyDict::new(py);
        for (k, v) in [
            ("x_m", o.x_m),
            ("x_m_dot", o.x_m_dot),
            ("x_m_ddot", o.x_m_ddot),
            ("b_r", o.b_r),
            ("k_r", o.k_r),
        ] {
            d.set_item(k, PyArray1::from_slice(py, v.as_slice()))?;
        }
        Ok(d)
    }
}

/// The reference model (2) with the outer loop's impedance adaptation (28)-(34) on its own, for
/// a 2- or 3-axis task, with its state `[x_b, ẋ_b, Ŵ2]`, stepped every period by forward Euler.
#[pyclass(module = "hri_impedance", name = "ImpedanceLoop")]
pub(crate) struct PyImpedanceLoop {
    by: Dim<OuterOf<2>, OuterOf<3>>,
    made: Made,
}

impl PyImpedanceLoop {
    fn of(made: Made) -> PyResult<Self> {
        let by = match made.task_dim {
            2 => Dim::Two(OuterOf::new(&made)?),
            _ => Dim::Three(OuterOf::new(&made)?),
        };
        Ok(Self { by, made })
    }
}

#[pymethods]
impl PyImpedanceLoop {
    /// From the TOML of an `[outer]` table (without its header; `task_dim` axes, 2 by default,
    /// starting on the plan), or a scenario's (its own dimension, with its reference model's
    /// start `initial.x_b_m`, `initial.x_b_dot_m_s`).
    #[new]
    #[pyo3(signature = (outer_toml = None, scenario = None, period_s = 1e-3, task_dim = None, start = None))]
    fn new(
        outer_toml: Option<&str>,
        scenario: Option<&PyScenario>,
        period_s: f64,
        task_dim: Option<usize>,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Self::of(
            one_of("ImpedanceLoop", outer_toml, scenario, period_s, task_dim)?.with_start(start)?,
        )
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
    ) -> PyResult<Self> {
        let inner = toml_of(&InnerLoopConfig::paper())?;
        let made = Made::from_parts(
            &inner, outer_toml, period_s, task_dim, x_b0, x_b_dot0, start,
        )?;
        let mut l = Self::of(made)?;
        l.set_state(state)?;
        Ok(l)
    }

    /// The task's dimension: 2 or 3.
    #[getter]
    fn task_dim(&self) -> usize {
        self.made.task_dim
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
        let period = self.made.period;
        let v = [x, x_dot, x_d, x_d_dot, x_d_ddot, f_h];
        by_dim!(&mut self.by, l => l.step(py, t, period, v))
    }

    /// `{"outer": [x_b, ẋ_b, Ŵ2 ...]}`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("outer", by_dim!(&self.by, l => l.state.clone()))?;
        Ok(d)
    }

    /// Restore `state()`'s dict.
    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        by_dim!(&mut self.by, l => {
            l.state = state_entry(state, "outer", l.state.len())?;
            Ok(())
        })
    }

    /// Pickled as its table, period, task dimension and state.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        let py = slf.py();
        let parts = (
            toml_of(&me.made.outer)?,
            me.made.period.seconds(),
            me.made.task_dim,
            me.state(py)?,
            me.made.x_b0.clone(),
            me.made.x_b_dot0.clone(),
            me.made.start.clone(),
        )
            .into_pyobject(py)?;
        reduce(slf.as_any(), parts)
    }
}

/// The supervised cascade of one task dimension with its state.
struct SupervisedOf<const M: usize> {
    supervised: Supervised<M>,
    state: SupervisedState<M>,
}

impl<const M: usize> SupervisedOf<M> {
    fn new(m: &Made, watchdog: &WatchdogConfig) -> PyResult<Self> {
        let CascadeOf { cascade, .. } = CascadeOf::<M>::new(m)?;
        let supervised = Supervised::new(cascade, watchdog).map_err(|e| config_err(&e))?;
        let state = supervised
            .initial_state(&m.x_b0, &m.x_b_dot0)
            .map_err(|e| config_err(&e))?;
        Ok(Self { supervised, state })
    }

    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        v: [&Bound<'py, PyAny>; 6],
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = outer_signals::<M>(v)?;
        let c = self.supervised.step(t, &s, &mut self.state);
        let d = PyDict::new(py);
        d.set_item("tau", PyArray1::from_slice(py, c.tau.as_slice()))?;
        match c.status {
            Ok(_) => {
                d.set_item("fault", py.None())?;
                d.set_item("message", py.None())?;
                d.set_item("action", py.None())?;
            }
            Err((fault, action)) => {
                d.set_item("fault", fault_name(&fault))?;
                d.set_item("message", fault.to_string())?;
                d.set_item(
                    "action",
                    match action {
                        SafeAction::HoldLast => "hold_last",
                        SafeAction::ZeroForce => "zero_force",
                    },
                )?;
            }
        }
        Ok(d)
    }

    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = cascade_state(py, &self.state.cascade)?;
        let m = self.state.memory();
        d.set_item("last_t", m.last_t)?;
        d.set_item("last_tau", m.last_tau.map(|t| t.as_slice().to_vec()))?;
        d.set_item("faulty_since_good", m.faulty_since_good)?;
        Ok(d)
    }

    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let get = |key: &str| -> PyResult<Bound<'_, PyAny>> {
            state
                .get_item(key)?
                .ok_or_else(|| ConfigError::new_err(format!("state: no `{key}`")))
        };
        let last_t: Option<f64> = get("last_t")?.extract()?;
        let last_tau = match get("last_tau")?.extract::<Option<Vec<f64>>>()? {
            None => None,
            Some(_) => Some(SVector::from_column_slice(&state_entry(
                state, "last_tau", M,
            )?)),
        };
        let faulty_since_good: u32 = get("faulty_since_good")?.extract()?;
        if let Some(t) = last_t
            && !t.is_finite()
        {
            return Err(ConfigError::new_err(format!(
                "state `last_t` = {t} is not finite"
            )));
        }
        set_cascade_state(&mut self.state.cascade, state)?;
        self.state.set_memory(WatchdogMemory {
            last_t,
            last_tau,
            faulty_since_good,
        });
        Ok(())
    }
}

/// The watchdog's fault by name, as a status value.
fn fault_name(f: &WatchdogFault) -> &'static str {
    match f {
        WatchdogFault::NotLater { .. } => "not_later",
        WatchdogFault::Gap { .. } => "gap",
        WatchdogFault::NonFinite { .. } => "non_finite",
        WatchdogFault::Controller { .. } => "controller",
        WatchdogFault::NonFiniteCommand { .. } => "non_finite_command",
        _ => "other",
    }
}

/// The cascade behind its watchdog (beyond the paper), for a robot's loop: `step` never raises
/// on a sample and always returns a finite command, with the sample's status: a late,
/// repeated or non-finite sample, a gap of lost samples, or a fault of the loops is named, and
/// the command is the safe one (the last command held once, then zero force).
#[pyclass(module = "hri_impedance", name = "Supervised")]
pub(crate) struct PySupervised {
    by: Dim<SupervisedOf<2>, SupervisedOf<3>>,
    made: Made,
    watchdog: WatchdogConfig,
}

impl PySupervised {
    fn of(made: Made, watchdog: WatchdogConfig) -> PyResult<Self> {
        let by = match made.task_dim {
            2 => Dim::Two(SupervisedOf::new(&made, &watchdog)?),
            _ => Dim::Three(SupervisedOf::new(&made, &watchdog)?),
        };
        Ok(Self { by, made, watchdog })
    }
}

#[pymethods]
impl PySupervised {
    /// A scenario's cascade (as `Cascade.from_scenario`) behind a watchdog that calls an
    /// interval of more than `max_gap_periods` periods a gap.
    #[staticmethod]
    #[pyo3(signature = (scenario, period_s = 1e-3, max_gap_periods = 3.0, start = None))]
    fn from_scenario(
        scenario: &PyScenario,
        period_s: f64,
        max_gap_periods: f64,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Self::of(
            Made::of_scenario(scenario, period_s)?.with_start(start)?,
            WatchdogConfig { max_gap_periods },
        )
    }

    /// A cascade (its tables, period and state at this moment) behind a watchdog.
    #[new]
    #[pyo3(signature = (cascade, max_gap_periods = 3.0))]
    fn new(cascade: &PyCascade, max_gap_periods: f64) -> PyResult<Self> {
        let mut s = Self::of(cascade.made.clone(), WatchdogConfig { max_gap_periods })?;
        let (outer, w1) =
            by_dim!(&cascade.by, c => (c.state.outer().to_vec(), c.state.w1().to_vec()));
        by_dim!(&mut s.by, x => {
            x.state.cascade.outer_mut().copy_from_slice(&outer);
            x.state.cascade.w1_mut().copy_from_slice(&w1);
        });
        Ok(s)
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
    ) -> PyResult<Self> {
        let made = Made::from_parts(
            inner_toml, outer_toml, period_s, task_dim, x_b0, x_b_dot0, start,
        )?;
        let mut s = Self::of(made, WatchdogConfig { max_gap_periods })?;
        s.set_state(state)?;
        Ok(s)
    }

    /// The sample period (s).
    #[getter]
    fn period_s(&self) -> f64 {
        self.made.period.seconds()
    }

    /// The task's dimension: 2 or 3.
    #[getter]
    fn task_dim(&self) -> usize {
        self.made.task_dim
    }

    /// One sample, as `Cascade.step`: `{"tau": the command (finite, always), "fault": None or
    /// one of "not_later", "gap", "non_finite", "controller", "non_finite_command", "message":
    /// the fault's text naming the time and the signal, "action": None, "hold_last" or
    /// "zero_force"}`. Only a wrong array shape raises (`ShapeError`): a programming error, not
    /// a sample's.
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
        let v = [x, x_dot, x_d, x_d_dot, x_d_ddot, f_h];
        by_dim!(&mut self.by, s => s.step(py, t, v))
    }

    /// The cascade's state and the watchdog's memory: `{"outer", "w1", "last_t", "last_tau",
    /// "faulty_since_good"}`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        by_dim!(&self.by, s => s.state(py))
    }

    /// Restore `state()`'s dict (lengths and finiteness checked).
    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        by_dim!(&mut self.by, s => s.set_state(state))
    }

    /// Pickled as its tables, period, task dimension, state and watchdog.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        let py = slf.py();
        let m = &me.made;
        let parts = (
            toml_of(&m.inner)?,
            toml_of(&m.outer)?,
            m.period.seconds(),
            m.task_dim,
            m.x_b0.clone(),
            m.x_b_dot0.clone(),
            me.state(py)?,
            me.watchdog.max_gap_periods,
            m.start.clone(),
        )
            .into_pyobject(py)?;
        reduce(slf.as_any(), parts)
    }
}
