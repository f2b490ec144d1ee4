//! The Python package `hri_impedance`: the scenarios and the paper's study (traces as numpy
//! arrays), sweeps on all cores, and the sampled-data controller of Algorithm 1 for a robot's
//! Python control loop. This is the native module `hri_impedance._native`; the package
//! (`python/hri_impedance/`) re-exports it, adds `hri_impedance.dask` (sweeps on a Dask
//! cluster), and holds the type stubs.
//!
//! Every error is a Python exception under `HriError` with the Rust error's whole message (a
//! configuration error names the field and the value, a real-time fault the time and the
//! signal); a Rust panic would surface as `pyo3_runtime.PanicException` rather than abort the
//! interpreter, and none is expected: every input is checked.

mod arm;
mod controllers;

use arm::PyArm;
use controllers::{PyCascade, PyImpedanceLoop, PyInnerLoop, PySupervised};
use hri_arm::{ArmScenario, ArmScenarioConfig, BundledArm, is_arm_scenario};
use hri_scenarios::sweep::{AnyMetrics, SweepResult, Sweepable};
use hri_scenarios::{
    Metrics, Scenario, ScenarioConfig, ScenarioError, ScenarioRun, Study, StudyConfig,
};
use hri_sweep::SweepInput;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rayon::prelude::*;
use std::sync::Arc;

create_exception!(
    hri_impedance,
    HriError,
    PyException,
    "The base of every error of hri_impedance."
);
create_exception!(
    hri_impedance,
    ConfigError,
    HriError,
    "A configuration or input out of its range; the message names the field and the value."
);
create_exception!(
    hri_impedance,
    ShapeError,
    ConfigError,
    "An array of the wrong length or dtype; the message names the argument."
);
create_exception!(
    hri_impedance,
    FaultError,
    HriError,
    "A real-time fault of a controller (barrier reached, non-finite signal, Hurwitz lost); the message names the time and the signal."
);
create_exception!(
    hri_impedance,
    RunError,
    HriError,
    "A run that could not be done (the scenario's file unreadable, a trace channel unknown)."
);

fn config_err(e: &dyn std::error::Error) -> PyErr {
    ConfigError::new_err(hri_config::chain(e))
}

/// A Python value as the TOML value `--set` would give.
fn to_toml(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(k.extract()?, to_toml(&x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(
            items.iter().map(to_toml).collect::<PyResult<_>>()?,
        ));
    }
    if let Ok(a) = v.cast::<PyArray1<f64>>() {
        let ro = a.readonly();
        let s = ro
            .as_slice()
            .map_err(|e| ShapeError::new_err(format!("array: {e}")))?;
        return Ok(toml::Value::Array(
            s.iter().map(|&x| toml::Value::Float(x)).collect(),
        ));
    }
    Err(ConfigError::new_err(format!(
        "cannot use a {} as a scenario value (bool, int, float, str, list, dict or a float64 array)",
        v.get_type().name()?
    )))
}

fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(toml_to_py(py, x)?)?;
            }
            l.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, toml_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        serde_json::Value::Null => py.None().into_bound(py),
        serde_json::Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        serde_json::Value::Number(n) => match n.as_i64() {
            Some(i) if n.is_i64() => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        serde_json::Value::String(s) => s.into_pyobject(py)?.into_any(),
        serde_json::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x)?)?;
            }
            l.into_any()
        }
        serde_json::Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn serde_to_py<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let j = serde_json::to_value(v).map_err(|e| RunError::new_err(e.to_string()))?;
    json_to_py(py, &j)
}

/// The configuration of a scenario of study `S` (the planar study, `Of<Scenario, 2>`, or an
/// arm in 3-D, `Of<ArmScenario, 3>`): the configuration with the study that runs it, so that
/// every operation of the Python scenario is written once, for any study.
struct Of<S: Study<M>, const M: usize>(S::Config);

/// What the Python package does with a scenario of any study.
trait AnyScenario: Send + Sync + 'static {
    fn name(&self) -> &str;
    fn to_toml(&self) -> String;
    fn task_dim(&self) -> usize;
    fn value_at(&self, path: &str) -> Option<toml::Value>;
    /// The changed copy, validated.
    fn with_value(&self, path: &str, v: toml::Value) -> PyResult<Arc<dyn AnyScenario>>;
    fn run(&self) -> Result<RunRecord, ScenarioError>;
    fn run_variant(&self, index: usize) -> SweepResult;
    /// The planar configuration, for the controllers.
    fn planar(&self) -> Option<&ScenarioConfig>;
    /// An arm's configuration, for the controllers.
    fn arm(&self) -> Option<&ArmScenarioConfig>;
    fn sweep(&self, input: SweepInput<()>) -> Result<Box<dyn AnySweep>, hri_sweep::SweepError>;
}

impl<S: Study<M>, const M: usize> Of<S, M>
where
    S::Config: Sweepable,
    AnyMetrics: From<Metrics<M>>,
{
    /// The scenario of a configuration, validated.
    fn validated(config: S::Config) -> PyResult<Arc<dyn AnyScenario>> {
        S::new(config.clone()).map_err(|e| config_err(&e))?;
        Ok(Arc::new(Self(config)))
    }
}

impl<S: Study<M>, const M: usize> AnyScenario for Of<S, M>
where
    S::Config: Sweepable,
    AnyMetrics: From<Metrics<M>>,
{
    fn name(&self) -> &str {
        self.0.name()
    }

    fn to_toml(&self) -> String {
        self.0.to_toml()
    }

    fn task_dim(&self) -> usize {
        M
    }

    fn value_at(&self, path: &str) -> Option<toml::Value> {
        self.0.value_at(path)
    }

    fn with_value(&self, path: &str, v: toml::Value) -> PyResult<Arc<dyn AnyScenario>> {
        Self::validated(self.0.with_value(path, v).map_err(|e| config_err(&e))?)
    }

    fn run(&self) -> Result<RunRecord, ScenarioError> {
        S::new(self.0.clone()).map(|s| RunRecord::of(s.run()))
    }

    fn run_variant(&self, index: usize) -> SweepResult {
        self.0.clone().run_variant(index)
    }

    fn planar(&self) -> Option<&ScenarioConfig> {
        (&self.0 as &dyn std::any::Any).downcast_ref()
    }

    fn arm(&self) -> Option<&ArmScenarioConfig> {
        (&self.0 as &dyn std::any::Any).downcast_ref()
    }

    fn sweep(&self, input: SweepInput<()>) -> Result<Box<dyn AnySweep>, hri_sweep::SweepError> {
        Swept::<S, M>::build(Some(self.0.clone()), input)
    }
}

/// A scenario: the parameters of one run, read from TOML and validated (every error names the
/// field and the value): the planar arm of the paper's study, or a bundled arm in 3-D (a
/// `[robot]` table with a `model`). Immutable: `with_value` returns a changed copy.
#[pyclass(module = "hri_impedance", name = "Scenario", frozen)]
#[derive(Clone)]
struct PyScenario {
    pub(crate) scenario: Arc<dyn AnyScenario>,
}

type Planar = Of<Scenario, 2>;
type Spatial = Of<ArmScenario, 3>;

fn py_scenario(scenario: PyResult<Arc<dyn AnyScenario>>) -> PyResult<PyScenario> {
    scenario.map(|scenario| PyScenario { scenario })
}

#[pymethods]
impl PyScenario {
    /// A scenario from TOML text (the format of `scenarios/*.toml`, planar or arm).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        py_scenario(if is_arm_scenario(text) {
            Spatial::validated(ArmScenarioConfig::from_toml(text).map_err(|e| config_err(&e))?)
        } else {
            Planar::validated(ScenarioConfig::from_toml(text).map_err(|e| config_err(&e))?)
        })
    }

    /// A scenario from a TOML file; an arm's relative `robot.urdf` is taken relative to the
    /// file.
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| RunError::new_err(format!("{}: {e}", path.display())))?;
        if is_arm_scenario(&text) {
            let c = ArmScenarioConfig::from_file(&path).map_err(|e| match e {
                ScenarioError::Read { .. } => RunError::new_err(hri_config::chain(&e)),
                e => config_err(&e),
            })?;
            return py_scenario(Spatial::validated(c));
        }
        Self::from_toml(&text)
    }

    /// One case (`"adaptive"` or `"fixed"`) of the study of your own arm, derived from its URDF
    /// file as `cargo xtask reproduce --urdf` derives it (start posture, path, posture task,
    /// κ_e from the arm; the rest the shipped Panda study's). `locked_joints` maps joint names
    /// to positions, `tool_offset_m` is `[x, y, z]` in the end link's frame, `start_posture_rad`
    /// one value per joint (each joint's mid-range by default).
    #[staticmethod]
    #[pyo3(signature = (urdf, end_link, case = "adaptive", *, locked_joints = None, tool_offset_m = None, start_posture_rad = None, gravity_compensation = true, name = None))]
    #[allow(clippy::too_many_arguments)]
    fn from_urdf(
        urdf: std::path::PathBuf,
        end_link: String,
        case: &str,
        locked_joints: Option<std::collections::BTreeMap<String, f64>>,
        tool_offset_m: Option<[f64; 3]>,
        start_posture_rad: Option<Vec<f64>>,
        gravity_compensation: bool,
        name: Option<String>,
    ) -> PyResult<Self> {
        if !matches!(case, "adaptive" | "fixed") {
            return Err(ConfigError::new_err(format!(
                "case `{case}`: the cases are \"adaptive\" and \"fixed\""
            )));
        }
        let d = derive(DeriveArgs {
            urdf,
            end_link,
            locked_joints,
            tool_offset_m,
            start_posture_rad,
            gravity_compensation,
            name,
        })?;
        py_scenario(Spatial::validated(if case == "fixed" {
            d.fixed
        } else {
            d.adaptive
        }))
    }

    /// The paper's study, `"adaptive"` or `"fixed"` impedance (Section 4).
    #[staticmethod]
    fn paper(case: &str) -> PyResult<Self> {
        match case {
            "adaptive" => py_scenario(Planar::validated(hri_scenarios::paper_adaptive_config())),
            "fixed" => py_scenario(Planar::validated(hri_scenarios::paper_fixed_config())),
            other => Err(ConfigError::new_err(format!(
                "case `{other}`: the paper's cases are \"adaptive\" and \"fixed\""
            ))),
        }
    }

    /// The shipped 3-D study of a bundled arm, `"panda"` or `"ur5"`, case `"adaptive"` or
    /// `"fixed"` impedance (beyond the paper).
    #[staticmethod]
    fn arm(arm: &str, case: &str) -> PyResult<Self> {
        let [fixed, adaptive] = bundled(arm)?.study();
        match case {
            "adaptive" => py_scenario(Spatial::validated(adaptive)),
            "fixed" => py_scenario(Spatial::validated(fixed)),
            other => Err(ConfigError::new_err(format!(
                "case `{other}`: the cases are \"adaptive\" and \"fixed\""
            ))),
        }
    }

    /// Whether this is an arm scenario in 3-D (else the planar arm).
    #[getter]
    fn is_arm(&self) -> bool {
        self.scenario.planar().is_none()
    }

    /// The task's dimension: 2 for the planar arm, 3 for an arm in 3-D.
    #[getter]
    fn task_dim(&self) -> usize {
        self.scenario.task_dim()
    }

    /// An arm scenario's start posture `q(0)` as its inverse kinematics places the tool (rad,
    /// root to tool; the arm starts at rest), for another simulator to start from; `None` for
    /// the planar arm.
    #[getter]
    fn start_posture(&self) -> PyResult<Option<Vec<f64>>> {
        let Some(c) = self.scenario.arm() else {
            return Ok(None);
        };
        let s = ArmScenario::new(c.clone()).map_err(|e| config_err(&e))?;
        Ok(Some(s.start_posture()))
    }

    /// A copy with the value at `path` (dotted, as in the file and `--set`, e.g.
    /// `"inner.kappa_e_m"`) replaced; the copy is validated.
    fn with_value(&self, path: &str, value: &Bound<'_, PyAny>) -> PyResult<Self> {
        py_scenario(self.scenario.with_value(path, to_toml(value)?))
    }

    /// The value at `path`, as Python values (`None` when there is none).
    fn value<'py>(&self, py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.scenario.value_at(path) {
            Some(v) => toml_to_py(py, &v),
            None => Ok(py.None().into_bound(py)),
        }
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.scenario.name().to_string()
    }

    /// The whole scenario as TOML text.
    fn to_toml(&self) -> String {
        self.scenario.to_toml()
    }

    /// Run it (the GIL is released while Rust runs).
    fn run(&self, py: Python<'_>) -> PyResult<PyRun> {
        let scenario = self.scenario.clone();
        let run = py
            .detach(move || scenario.run())
            .map_err(|e| config_err(&e))?;
        Ok(PyRun { run })
    }

    fn __repr__(&self) -> String {
        format!("Scenario(name={:?})", self.scenario.name())
    }

    /// Pickled as its TOML text (for multiprocessing and Dask).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let from_toml = slf.get_type().getattr("from_toml")?;
        let text = slf.get().scenario.to_toml();
        PyTuple::new(
            slf.py(),
            [from_toml, PyTuple::new(slf.py(), [text])?.into_any()],
        )
    }
}

fn bundled(arm: &str) -> PyResult<BundledArm> {
    match arm {
        "panda" => Ok(BundledArm::Panda),
        "ur5" => Ok(BundledArm::Ur5),
        other => Err(ConfigError::new_err(format!(
            "arm `{other}`: the bundled arms are \"panda\" and \"ur5\""
        ))),
    }
}

/// A sweep: many variants of a scenario, described as `cargo xtask sweep` describes them, with
/// the same table. `base` is the scenario every variant starts from (`None`: the paper's
/// adaptive case with a 20 s final time and, without `grid` or `vary`, its default variation);
/// `set`, `grid` and `vary` are lists of the command line's `PATH=VALUE`, `PATH=V1,V2,...` and
/// `PATH=LO:HI[:log]`; `n` draws per grid point; `seed`; `t_final_s` for every variant.
/// Variant `k` depends on `k` and the seed alone, so any range of rows can be run anywhere.
#[pyclass(module = "hri_impedance", name = "Sweep", frozen)]
struct PySweep {
    spec: Box<dyn AnySweep>,
}

/// A sweep of study `S`.
struct Swept<S: Study<M>, const M: usize>(hri_sweep::SweepSpec<S::Config>);

/// What the Python package does with a sweep of any study.
trait AnySweep: Send + Sync + 'static {
    fn len(&self) -> u64;
    fn hash(&self) -> &str;
    fn columns(&self) -> Vec<String>;
    fn header(&self) -> String;
    fn notes(&self) -> &[String];
    fn describe(&self) -> String;
    fn variant(&self, k: u64) -> Result<Arc<dyn AnyScenario>, hri_sweep::SweepError>;
    /// What it was built from: the base (`None`: the planar study's canonical case) and the
    /// other arguments.
    fn input(&self) -> (Option<Arc<dyn AnyScenario>>, SweepInput<()>);
    fn write_on(
        &self,
        pool: Option<&rayon::ThreadPool>,
        shard: Option<hri_sweep::Shard>,
        out: &mut dyn std::io::Write,
    ) -> std::io::Result<()>;
    fn stream_rows(
        &self,
        pool: Option<&rayon::ThreadPool>,
        rows: std::ops::Range<u64>,
        out: &mut dyn std::io::Write,
    ) -> std::io::Result<()>;
}

impl<S: Study<M>, const M: usize> Swept<S, M>
where
    S::Config: Sweepable,
    AnyMetrics: From<Metrics<M>>,
{
    /// The sweep of `base` (`None`: the study's canonical scenario) with `input`'s arguments.
    fn build(
        base: Option<S::Config>,
        input: SweepInput<()>,
    ) -> Result<Box<dyn AnySweep>, hri_sweep::SweepError> {
        let spec = SweepInput {
            base,
            base_source: input.base_source,
            t_final_s: input.t_final_s,
            set: input.set,
            grid: input.grid,
            vary: input.vary,
            n: input.n,
            seed: input.seed,
        }
        .build()?;
        Ok(Box::new(Self(spec)))
    }
}

impl<S: Study<M>, const M: usize> AnySweep for Swept<S, M>
where
    S::Config: Sweepable,
    AnyMetrics: From<Metrics<M>>,
{
    fn len(&self) -> u64 {
        self.0.len()
    }

    fn hash(&self) -> &str {
        self.0.hash()
    }

    fn columns(&self) -> Vec<String> {
        self.0.columns()
    }

    fn header(&self) -> String {
        self.0.header()
    }

    fn notes(&self) -> &[String] {
        self.0.notes()
    }

    fn describe(&self) -> String {
        self.0.describe()
    }

    fn variant(&self, k: u64) -> Result<Arc<dyn AnyScenario>, hri_sweep::SweepError> {
        Ok(Arc::new(Of::<S, M>(self.0.variant(k)?.config)))
    }

    fn input(&self) -> (Option<Arc<dyn AnyScenario>>, SweepInput<()>) {
        let i = self.0.input();
        let base = i
            .base
            .clone()
            .map(|c| Arc::new(Of::<S, M>(c)) as Arc<dyn AnyScenario>);
        let rest = SweepInput {
            base: None,
            base_source: i.base_source.clone(),
            t_final_s: i.t_final_s,
            set: i.set.clone(),
            grid: i.grid.clone(),
            vary: i.vary.clone(),
            n: i.n,
            seed: i.seed,
        };
        (base, rest)
    }

    fn write_on(
        &self,
        pool: Option<&rayon::ThreadPool>,
        shard: Option<hri_sweep::Shard>,
        out: &mut dyn std::io::Write,
    ) -> std::io::Result<()> {
        self.0.write_on(pool, shard, out, &|| {}).map(|_| ())
    }

    fn stream_rows(
        &self,
        pool: Option<&rayon::ThreadPool>,
        rows: std::ops::Range<u64>,
        out: &mut dyn std::io::Write,
    ) -> std::io::Result<()> {
        let mut summary = hri_sweep::Summary::default();
        self.0.stream_rows(pool, rows, out, &|| {}, &mut summary)
    }
}
#[pymethods]
impl PySweep {
    #[new]
    #[pyo3(signature = (base = None, set = Vec::new(), grid = Vec::new(), vary = Vec::new(), n = None, seed = 1, t_final_s = None))]
    fn new(
        base: Option<PyRef<'_, PyScenario>>,
        set: Vec<String>,
        grid: Vec<String>,
        vary: Vec<String>,
        n: Option<u64>,
        seed: u64,
        t_final_s: Option<f64>,
    ) -> PyResult<Self> {
        let input = SweepInput {
            base: None,
            base_source: base.as_ref().map(|b| format!("base {}", b.scenario.name())),
            t_final_s,
            set,
            grid,
            vary,
            n,
            seed,
        };
        let spec = match base {
            Some(b) => b.scenario.sweep(input),
            None => Swept::<Scenario, 2>::build(None, input),
        }
        .map_err(|e| config_err(&e))?;
        Ok(Self { spec })
    }

    fn __len__(&self) -> usize {
        usize::try_from(self.spec.len()).unwrap_or(usize::MAX)
    }

    /// The SHA-256 of the sweep's definition (base, dimensions, draws, seed, version): equal for
    /// equal sweeps, and the `sweep=` of the CLI's shard files.
    #[getter]
    fn hash(&self) -> String {
        self.spec.hash().to_string()
    }

    /// The table's columns.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.spec.columns()
    }

    /// The table's header line, with its newline.
    fn header(&self) -> String {
        self.spec.header()
    }

    /// What was changed without being asked (a settle time lowered below a short final time).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.spec.notes().to_vec()
    }

    /// Variant `k` as a scenario (not validated: an invalid variant is a row with its reason).
    fn variant(&self, k: u64) -> PyResult<PyScenario> {
        let v = self
            .spec
            .variant(k)
            .map_err(|e| pyo3::exceptions::PyIndexError::new_err(e.to_string()))?;
        Ok(PyScenario { scenario: v })
    }

    /// The rows of variants `start..stop` (default: all), each with its newline, as the CLI
    /// writes them; run in Rust with the GIL released, on `threads` threads (default: all
    /// cores).
    #[pyo3(signature = (start = 0, stop = None, threads = None))]
    fn rows(
        &self,
        py: Python<'_>,
        start: u64,
        stop: Option<u64>,
        threads: Option<usize>,
    ) -> PyResult<String> {
        let len = self.spec.len();
        let stop = stop.unwrap_or(len);
        if start > stop || stop > len {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "rows({start}, {stop}): the sweep has {len} variants; give 0 ≤ start ≤ stop ≤ {len}"
            )));
        }
        self.run(py, threads, |spec, pool, out| {
            spec.stream_rows(pool, start..stop, out)
        })
    }

    /// The whole table (header and rows), equal byte for byte to `cargo xtask sweep`'s.
    #[pyo3(signature = (threads = None))]
    fn table(&self, py: Python<'_>, threads: Option<usize>) -> PyResult<String> {
        self.run(py, threads, |spec, pool, out| {
            spec.write_on(pool, None, out)
        })
    }

    /// Shard `index` of `count`'s file (variants `k` with `k mod count = index`), as
    /// `cargo xtask sweep --shard index/count` writes it, for `cargo xtask sweep merge`.
    #[pyo3(signature = (index, count, threads = None))]
    fn shard(
        &self,
        py: Python<'_>,
        index: u64,
        count: u64,
        threads: Option<usize>,
    ) -> PyResult<String> {
        let shard = hri_sweep::Shard::new(index, count).map_err(|e| config_err(&e))?;
        self.run(py, threads, |spec, pool, out| {
            spec.write_on(pool, Some(shard), out)
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Sweep({} variants: {}; hash {})",
            self.spec.len(),
            self.spec.describe(),
            &self.spec.hash()[..12]
        )
    }

    /// Pickled as the arguments it was built from (for multiprocessing and Dask).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let (base, i) = slf.get().spec.input();
        let base = match base {
            Some(scenario) => Bound::new(py, PyScenario { scenario })?.into_any(),
            None => py.None().into_bound(py),
        };
        let args = (
            base,
            i.set.clone(),
            i.grid.clone(),
            i.vary.clone(),
            i.n,
            i.seed,
            i.t_final_s,
        )
            .into_pyobject(py)?;
        PyTuple::new(py, [slf.get_type().into_any(), args.into_any()])
    }
}

impl PySweep {
    /// Run `work` into a string with the GIL released, on a pool of `threads` (rayon's global
    /// pool if `None`).
    fn run(
        &self,
        py: Python<'_>,
        threads: Option<usize>,
        work: impl FnOnce(
            &dyn AnySweep,
            Option<&rayon::ThreadPool>,
            &mut dyn std::io::Write,
        ) -> std::io::Result<()>
        + Send,
    ) -> PyResult<String> {
        let pool = match threads {
            Some(0) => {
                return Err(ConfigError::new_err(
                    "threads = 0: give at least one (or None for all cores)",
                ));
            }
            Some(t) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .map_err(|e| RunError::new_err(e.to_string()))?,
            ),
            None => None,
        };
        let spec = &*self.spec;
        let out = py.detach(move || {
            let mut out = Vec::new();
            work(spec, pool.as_ref(), &mut out).map(|()| out)
        });
        let out = out.map_err(|e| RunError::new_err(e.to_string()))?;
        String::from_utf8(out).map_err(|e| RunError::new_err(e.to_string()))
    }
}

/// The result of a run of any study, as Python sees it.
struct RunRecord {
    trace: hri_scenarios::Trace,
    failure: Option<hri_scenarios::RunFailure>,
    metrics: AnyMetrics,
    sim_wall_s: f64,
}

impl RunRecord {
    fn of<const M: usize>(r: ScenarioRun<M>) -> Self
    where
        AnyMetrics: From<Metrics<M>>,
    {
        Self {
            trace: r.trace,
            failure: r.failure,
            metrics: r.metrics.into(),
            sim_wall_s: r.sim_wall_s,
        }
    }
}

/// The result of a run: every trace channel as a float64 array, the metrics, and the failure
/// if the run stopped early.
#[pyclass(module = "hri_impedance", name = "Run", frozen)]
struct PyRun {
    run: RunRecord,
}

#[pymethods]
impl PyRun {
    /// `[(name, unit), ...]` of the trace's channels, in column order.
    #[getter]
    fn channels(&self) -> Vec<(String, String)> {
        let tr = &self.run.trace;
        tr.names()
            .iter()
            .cloned()
            .zip(tr.units().iter().cloned())
            .collect()
    }

    /// One channel as a float64 array (`RunError` naming the channel when there is none).
    fn trace<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let tr = &self.run.trace;
        match tr.column(name) {
            Some(c) => Ok(PyArray1::from_vec(py, c)),
            None => Err(RunError::new_err(format!(
                "no trace channel `{name}` (channels: {})",
                tr.names().join(", ")
            ))),
        }
    }

    /// Every channel: `{name: float64 array}`.
    fn traces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for name in self.run.trace.names() {
            d.set_item(name, self.trace(py, name)?)?;
        }
        Ok(d)
    }

    /// The metrics (`cost_c_n2s` is the paper's C), as a dict, over the run up to its end or
    /// its fault; per-axis figures have one value per task axis (2 planar, 3 on an arm).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        serde_to_py(py, &self.run.metrics)
    }

    /// Whether the run reached its final time.
    #[getter]
    fn completed(&self) -> bool {
        self.run.failure.is_none()
    }

    /// `(t_s, message)` of the fault that stopped the run, or `None`.
    #[getter]
    fn failure(&self) -> Option<(f64, String)> {
        self.run
            .failure
            .as_ref()
            .map(|f| (f.t_s, f.message.clone()))
    }

    /// Wall time of the integration (s).
    #[getter]
    fn sim_wall_s(&self) -> f64 {
        self.run.sim_wall_s
    }
}

/// What the study of a user's arm is derived from ([`hri_arm::ArmStudyOptions`]).
struct DeriveArgs {
    urdf: std::path::PathBuf,
    end_link: String,
    locked_joints: Option<std::collections::BTreeMap<String, f64>>,
    tool_offset_m: Option<[f64; 3]>,
    start_posture_rad: Option<Vec<f64>>,
    gravity_compensation: bool,
    name: Option<String>,
}

/// The derived study; a refusal names the keyword argument to change.
fn derive(a: DeriveArgs) -> PyResult<hri_arm::DerivedStudy> {
    let mut o = hri_arm::ArmStudyOptions::new(a.urdf, a.end_link);
    o.locked_joints = a.locked_joints.unwrap_or_default();
    o.tool_offset_m = a.tool_offset_m.unwrap_or([0.0; 3]);
    o.start_posture_rad = a.start_posture_rad;
    o.gravity_compensation = a.gravity_compensation;
    o.name = a.name;
    hri_arm::study_of(&o).map_err(|e| {
        let message = hri_config::chain(&e);
        match e.option() {
            Some(option) => ConfigError::new_err(format!("{message} (keyword `{option}`)")),
            None => ConfigError::new_err(message),
        }
    })
}

/// The 3-D study of an arm (beyond the paper), both cases on two threads: a bundled arm
/// (`"panda"` or `"ur5"`, as `cargo xtask reproduce --study ARM`), or your own from its URDF
/// file (`urdf=`, `end_link=`, as `cargo xtask reproduce --urdf`):
/// `{"fixed": metrics, "adaptive": metrics, "ratio": C_adaptive / C_fixed}`, and for a URDF
/// also `"scenarios"` (the two `Scenario`s), `"joints"` and `"choices"` (each derived value:
/// `{"field", "value", "why"}`).
#[pyfunction]
#[pyo3(signature = (arm = None, *, urdf = None, end_link = None, locked_joints = None, tool_offset_m = None, start_posture_rad = None, gravity_compensation = true, name = None, t_final_s = None))]
#[allow(clippy::too_many_arguments)]
fn arm_study<'py>(
    py: Python<'py>,
    arm: Option<&str>,
    urdf: Option<std::path::PathBuf>,
    end_link: Option<String>,
    locked_joints: Option<std::collections::BTreeMap<String, f64>>,
    tool_offset_m: Option<[f64; 3]>,
    start_posture_rad: Option<Vec<f64>>,
    gravity_compensation: bool,
    name: Option<String>,
    t_final_s: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let shorten = |mut pair: [ArmScenarioConfig; 2]| -> PyResult<[ArmScenarioConfig; 2]> {
        if let Some(t) = t_final_s {
            for c in &mut pair {
                *c = c
                    .with_value("time.t_final_s", toml::Value::Float(t))
                    .map_err(|e| config_err(&e))?;
                if c.time.settle_time_s >= t {
                    c.time.settle_time_s = 0.5 * t;
                }
            }
        }
        Ok(pair)
    };
    match (arm, urdf) {
        (Some(arm), None) => {
            if end_link.is_some()
                || locked_joints.is_some()
                || tool_offset_m.is_some()
                || start_posture_rad.is_some()
                || name.is_some()
            {
                return Err(ConfigError::new_err(format!(
                    "arm {arm:?} is a bundled arm with its shipped study: end_link, locked_joints, tool_offset_m, start_posture_rad and name go with urdf="
                )));
            }
            study_pair::<ArmScenario, 3>(py, shorten(bundled(arm)?.study())?)
        }
        (None, Some(urdf)) => {
            let Some(end_link) = end_link else {
                return Err(ConfigError::new_err(format!(
                    "urdf={:?} needs end_link=: the link that carries the tool point",
                    urdf.display().to_string()
                )));
            };
            let d = derive(DeriveArgs {
                urdf,
                end_link,
                locked_joints,
                tool_offset_m,
                start_posture_rad,
                gravity_compensation,
                name,
            })?;
            let pair = shorten([d.fixed, d.adaptive])?;
            let out = study_pair::<ArmScenario, 3>(py, pair.clone())?;
            let scenarios = PyDict::new(py);
            let [fixed, adaptive] = pair;
            scenarios.set_item(
                "fixed",
                Py::new(py, py_scenario(Spatial::validated(fixed))?)?,
            )?;
            scenarios.set_item(
                "adaptive",
                Py::new(py, py_scenario(Spatial::validated(adaptive))?)?,
            )?;
            out.set_item("scenarios", scenarios)?;
            out.set_item("joints", d.joints)?;
            let choices = PyList::empty(py);
            for c in &d.choices {
                let x = PyDict::new(py);
                x.set_item("field", &c.field)?;
                x.set_item("value", &c.value)?;
                x.set_item("why", &c.why)?;
                choices.append(x)?;
            }
            out.set_item("choices", choices)?;
            Ok(out)
        }
        (Some(_), Some(_)) => Err(ConfigError::new_err("give arm or urdf=, not both")),
        (None, None) => Err(ConfigError::new_err(
            "name the arm: arm_study(\"panda\" | \"ur5\") or arm_study(urdf=PATH, end_link=LINK)",
        )),
    }
}

/// The paper's study, both cases on two threads, as `cargo xtask reproduce` computes it:
/// `{"fixed": metrics, "adaptive": metrics, "ratio": C_adaptive / C_fixed}`.
#[pyfunction]
fn paper_study<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    study_pair::<Scenario, 2>(
        py,
        [
            hri_scenarios::paper_fixed_config(),
            hri_scenarios::paper_adaptive_config(),
        ],
    )
}

/// A study's pair `[fixed, adaptive]` run on two threads: both metrics and the ratio of C; a
/// run that stopped is a `FaultError` naming it.
fn study_pair<'py, S: Study<M>, const M: usize>(
    py: Python<'py>,
    [fixed, adaptive]: [S::Config; 2],
) -> PyResult<Bound<'py, PyDict>> {
    let (f, a) = py.detach(|| {
        rayon::join(
            || S::new(fixed).map(|s| s.run()),
            || S::new(adaptive).map(|s| s.run()),
        )
    });
    let (f, a) = (
        f.map_err(|e| config_err(&e))?,
        a.map_err(|e| config_err(&e))?,
    );
    for r in [&f, &a] {
        if let Some(fail) = &r.failure {
            return Err(FaultError::new_err(format!(
                "`{}` stopped at t = {} s: {}",
                r.name, fail.t_s, fail.message
            )));
        }
    }
    let d = PyDict::new(py);
    d.set_item("fixed", serde_to_py(py, &f.metrics)?)?;
    d.set_item("adaptive", serde_to_py(py, &a.metrics)?)?;
    d.set_item("ratio", a.metrics.cost_c_n2s / f.metrics.cost_c_n2s)?;
    Ok(d)
}

/// Run many scenarios on all cores (rayon; the GIL released): one dict per scenario, in order,
/// with `index`, `name`, `invalid` (the error of a scenario that did not validate), `metrics`,
/// `failure` and `sim_wall_s`, the columns of `cargo xtask sweep`.
#[pyfunction]
fn run_many<'py>(
    py: Python<'py>,
    scenarios: Vec<PyRef<'py, PyScenario>>,
) -> PyResult<Bound<'py, PyList>> {
    let scenarios: Vec<Arc<dyn AnyScenario>> =
        scenarios.iter().map(|s| s.scenario.clone()).collect();
    let results: Vec<SweepResult> = py.detach(|| {
        scenarios
            .par_iter()
            .enumerate()
            .map(|(index, s)| s.run_variant(index))
            .collect()
    });
    let out = PyList::empty(py);
    for r in &results {
        out.append(serde_to_py(py, r)?)?;
    }
    Ok(out)
}

/// The measurements of the paper's adaptive run at 1 kHz over `[0, t_final_s]`, to replay
/// into a controller, with the commands of the Rust cascade over them:
/// `{"t": (n,), "x", "x_dot", "x_d", "x_d_dot", "x_d_ddot", "f_h", "tau": (n, 2)}`, all float64.
#[pyfunction]
#[pyo3(signature = (t_final_s = 10.0))]
fn paper_replay<'py>(py: Python<'py>, t_final_s: f64) -> PyResult<Bound<'py, PyDict>> {
    let (cascade, mut st, samples) = py
        .detach(move || hri_scenarios::replay::paper_replay(t_final_s))
        .map_err(|e| config_err(&e))?;
    let n = samples.len();
    let mut cols: [Vec<f64>; 7] = std::array::from_fn(|_| Vec::with_capacity(2 * n));
    let mut t = Vec::with_capacity(n);
    for (ti, s) in &samples {
        let (_, io) = cascade
            .step(*ti, s, &mut st)
            .map_err(|e| FaultError::new_err(format!("t = {ti} s: {e}")))?;
        t.push(*ti);
        for (c, v) in cols
            .iter_mut()
            .zip([s.x, s.x_dot, s.x_d, s.x_d_dot, s.x_d_ddot, s.f_h, io.tau])
        {
            c.extend_from_slice(v.as_slice());
        }
    }
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, t))?;
    let names = ["x", "x_dot", "x_d", "x_d_dot", "x_d_ddot", "f_h", "tau"];
    for (name, c) in names.iter().zip(cols) {
        d.set_item(name, PyArray1::from_vec(py, c).reshape([n, 2])?)?;
    }
    Ok(d)
}

/// The package's native module, `hri_impedance._native` (re-exported by `hri_impedance`).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("HriError", py.get_type::<HriError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("ShapeError", py.get_type::<ShapeError>())?;
    m.add("FaultError", py.get_type::<FaultError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add_class::<PyScenario>()?;
    m.add_class::<PyRun>()?;
    m.add_class::<PyCascade>()?;
    m.add_class::<PyInnerLoop>()?;
    m.add_class::<PyImpedanceLoop>()?;
    m.add_class::<PySupervised>()?;
    m.add_class::<PyArm>()?;
    m.add_class::<PySweep>()?;
    m.add_function(wrap_pyfunction!(paper_study, m)?)?;
    m.add_function(wrap_pyfunction!(arm_study, m)?)?;
    m.add_function(wrap_pyfunction!(run_many, m)?)?;
    m.add_function(wrap_pyfunction!(paper_replay, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
