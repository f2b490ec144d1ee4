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
mod convert;
mod replay;
mod sensing;

use arm::PyArm;
use controllers::{PyCascade, PyImpedanceLoop, PyInnerLoop, PySupervised};
use hri_api::{ApiError, Case, RunRecord, Scenario, SweepInput, SweepResult, toml};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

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
    ConfigError::new_err(hri_api::chain(e))
}

/// The exception of a refusal of the boundary, by its kind; the message is the whole chain.
pub(crate) fn api_err(e: ApiError) -> PyErr {
    let message = hri_api::chain(&e);
    match &e {
        ApiError::Shape { .. } => ShapeError::new_err(message),
        ApiError::Read(_) | ApiError::Run(_) => RunError::new_err(message),
        ApiError::Derive(_) => match e.option() {
            Some(option) => ConfigError::new_err(format!("{message} (keyword `{option}`)")),
            None => ConfigError::new_err(message),
        },
        _ => ConfigError::new_err(message),
    }
}

/// A Python value as the TOML value `--set` would give.
pub(crate) fn to_toml(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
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

/// A scenario: the parameters of one run, read from TOML and validated (every error names the
/// field and the value): the planar arm of the paper's study, or an arm in 3-D (a `[robot]`
/// table with a `model` or a `urdf`). Immutable: `with_value` returns a changed copy.
#[pyclass(module = "hri_impedance", name = "Scenario", frozen)]
#[derive(Clone)]
pub(crate) struct PyScenario {
    pub(crate) scenario: Scenario,
}

fn py_scenario(scenario: Result<Scenario, ApiError>) -> PyResult<PyScenario> {
    scenario
        .map(|scenario| PyScenario { scenario })
        .map_err(api_err)
}

/// What the study of a user's arm is derived from ([`hri_api::ArmStudyOptions`]).
struct DeriveArgs {
    urdf: std::path::PathBuf,
    end_link: String,
    locked_joints: Option<std::collections::BTreeMap<String, f64>>,
    tool_offset_m: Option<[f64; 3]>,
    start_posture_rad: Option<Vec<f64>>,
    gravity_compensation: bool,
    name: Option<String>,
    /// The pose study (the tool's whole pose; beyond the paper).
    pose: bool,
}

/// The derived study; a refusal names the keyword argument to change.
fn derive(a: DeriveArgs) -> PyResult<hri_api::DerivedStudy> {
    let mut o = hri_api::ArmStudyOptions::new(a.urdf, a.end_link);
    o.locked_joints = a.locked_joints.unwrap_or_default();
    o.tool_offset_m = a.tool_offset_m.unwrap_or([0.0; 3]);
    o.start_posture_rad = a.start_posture_rad;
    o.gravity_compensation = a.gravity_compensation;
    o.name = a.name;
    o.pose = a.pose;
    hri_api::derive(&o).map_err(api_err)
}

#[pymethods]
impl PyScenario {
    /// A scenario from TOML text (the format of `scenarios/*.toml`, planar or arm).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        py_scenario(Scenario::from_toml(text))
    }

    /// A scenario from a TOML file (a regular file of at most 16 MiB); an arm's relative
    /// `robot.urdf` is taken relative to the file.
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        py_scenario(Scenario::from_file(&path))
    }

    /// One case (`"adaptive"` or `"fixed"`) of the study of your own arm, derived from its URDF
    /// file as `cargo xtask reproduce --urdf` derives it (start posture, path, posture task,
    /// κ_e from the arm; the rest the shipped Panda study's). `locked_joints` maps joint names
    /// to positions, `tool_offset_m` is `[x, y, z]` in the end link's frame, `start_posture_rad`
    /// one value per joint (each joint's mid-range by default); `pose=True` derives the pose
    /// study (the tool's whole pose, six or seven joints; beyond the paper) as `--pose` does.
    #[staticmethod]
    #[pyo3(signature = (urdf, end_link, case = "adaptive", *, locked_joints = None, tool_offset_m = None, start_posture_rad = None, gravity_compensation = true, name = None, pose = false))]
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
        pose: bool,
    ) -> PyResult<Self> {
        let case = Case::parse(case).map_err(api_err)?;
        let d = derive(DeriveArgs {
            urdf,
            end_link,
            locked_joints,
            tool_offset_m,
            start_posture_rad,
            gravity_compensation,
            name,
            pose,
        })?;
        py_scenario(Scenario::of_arm(case.of([d.fixed, d.adaptive])))
    }

    /// The paper's study, `"adaptive"` or `"fixed"` impedance (Section 4).
    #[staticmethod]
    fn paper(case: &str) -> PyResult<Self> {
        py_scenario(Case::parse(case).and_then(Scenario::paper))
    }

    /// The shipped 3-D study of a bundled arm, `"panda"` or `"ur5"`, case `"adaptive"` or
    /// `"fixed"` impedance (beyond the paper).
    #[staticmethod]
    fn arm(arm: &str, case: &str) -> PyResult<Self> {
        py_scenario(
            hri_api::bundled_arm(arm)
                .and_then(|a| Ok((a, Case::parse(case)?)))
                .and_then(|(a, c)| Scenario::bundled(a, c)),
        )
    }

    /// The shipped pose study of a bundled arm (beyond the paper), `"panda"` or `"ur5"`, case
    /// `"adaptive"` or `"fixed"`: the tool's whole pose, six axes (position, then orientation).
    #[staticmethod]
    fn arm_pose(arm: &str, case: &str) -> PyResult<Self> {
        py_scenario(
            hri_api::bundled_arm(arm)
                .and_then(|a| Ok((a, Case::parse(case)?)))
                .and_then(|(a, c)| Scenario::bundled_pose(a, c)),
        )
    }

    /// A pose scenario's task coordinates of a tool at `position` (3 values, m) with the
    /// rotation `rotation` (a 3 × 3 array, or 9 values by rows: the tool's axes in the base
    /// frame): `[p; log(R R_cᵀ)]` in the plan's chart, what its controller takes as `x` (its
    /// rate is `[v; ω]`, `Arm.jacobian6(q) @ q_dot`). A matrix that is not a rotation is refused.
    fn pose_coordinates<'py>(
        &self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        rotation: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = convert::floats(position, "position", 3)?;
        let r = convert::matrix(rotation, "rotation", 9)?;
        let x = self.scenario.pose_coordinates(&p, &r).map_err(api_err)?;
        Ok(PyArray1::from_slice(py, &x))
    }

    /// Whether this is an arm scenario in 3-D (the tool point or the whole pose; else the
    /// planar arm).
    #[getter]
    fn is_arm(&self) -> bool {
        self.scenario.kind().is_arm()
    }

    /// Whether this is a pose scenario (an arm's with `[pose]`: the tool's whole pose).
    #[getter]
    fn is_pose(&self) -> bool {
        self.scenario.kind() == hri_api::StudyKind::Pose
    }

    /// The task's dimension: 2 for the planar arm, 3 for an arm's tool point, 6 for its whole
    /// pose.
    #[getter]
    fn task_dim(&self) -> usize {
        self.scenario.task_dim()
    }

    /// An arm scenario's start posture `q(0)`, where its inverse kinematics places the tool on
    /// the plan's start (rad, root to tool; the arm starts at rest), for another simulator to
    /// start from; `None` for the planar arm. (`value("robot.start_posture_rad")` is the
    /// iteration's seed, not where it ends.)
    #[getter]
    fn start_posture(&self) -> PyResult<Option<Vec<f64>>> {
        self.scenario.start_posture().map_err(api_err)
    }

    /// The plan at time `t` (s) that the scenario's runs follow, for a simulator outside the
    /// library: `(x_d, x_d_dot, x_d_ddot)`, float64 arrays of `task_dim` values (m, m/s, m/s²).
    fn desired<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Three<'py>> {
        let d = self.scenario.desired_at(t).map_err(api_err)?;
        let [p, v, a] = [d.p, d.v, d.a].map(|v| PyArray1::from_vec(py, v));
        Ok((p, v, a))
    }

    /// The human's force on the tool (N, a float64 array of `task_dim` values) as the
    /// scenario's runs apply it, at time `t` with the tool at `x`, `x_dot` and the plan at
    /// `x_d`: eq. (4) with the scenario's gains and release, less `M_H x_ddot` with a limb mass
    /// (eq. (3); `x_ddot` zero by default).
    #[pyo3(signature = (t, x, x_dot, x_d, x_ddot = None))]
    fn human_force<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        x_dot: &Bound<'py, PyAny>,
        x_d: &Bound<'py, PyAny>,
        x_ddot: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.scenario.task_dim();
        let [x, x_dot, x_d] =
            [(x, "x"), (x_dot, "x_dot"), (x_d, "x_d")].map(|(v, name)| convert::floats(v, name, n));
        let x_ddot = match x_ddot {
            Some(v) => convert::floats(v, "x_ddot", n)?.to_vec(),
            None => vec![0.0; n],
        };
        let f = self
            .scenario
            .human_force(t, &x?, &x_dot?, &x_ddot, &x_d?)
            .map_err(api_err)?;
        Ok(PyArray1::from_vec(py, f))
    }

    /// A copy with the value at `path` (dotted, as in the file and `--set`, e.g.
    /// `"inner.kappa_e_m"`) replaced; the copy is validated.
    fn with_value(&self, path: &str, value: &Bound<'_, PyAny>) -> PyResult<Self> {
        py_scenario(self.scenario.with_value(path, to_toml(value)?))
    }

    /// A copy with every change of `values` (`{path: value}`, in order) made, then validated
    /// together: changes that hold only together (a shorter `time.t_final_s` with its
    /// `time.settle_time_s`) are taken.
    fn with_values(&self, values: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut changes = Vec::with_capacity(values.len());
        for (k, v) in values.iter() {
            changes.push((k.extract::<String>()?, to_toml(&v)?));
        }
        let changes: Vec<(&str, toml::Value)> = changes
            .iter()
            .map(|(k, v)| (k.as_str(), v.clone()))
            .collect();
        py_scenario(self.scenario.with_values(&changes))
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
        let run = py.detach(|| scenario.run()).map_err(api_err)?;
        Ok(PyRun { run, scenario })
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

/// A sweep: many variants of a scenario, described as `cargo xtask sweep` describes them, with
/// the same table. `base` is the scenario every variant starts from (`None`: the paper's
/// adaptive case with a 20 s final time and, without `grid` or `vary`, its default variation);
/// `set`, `grid` and `vary` are lists of the command line's `PATH=VALUE`, `PATH=V1,V2,...` and
/// `PATH=LO:HI[:log]`; `n` draws per grid point; `seed`; `t_final_s` for every variant.
/// Variant `k` depends on `k` and the seed alone, so any range of rows can be run anywhere.
#[pyclass(module = "hri_impedance", name = "Sweep", frozen)]
struct PySweep {
    sweep: hri_api::Sweep,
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
        let sweep =
            hri_api::Sweep::new(base.as_ref().map(|b| &b.scenario), input).map_err(api_err)?;
        Ok(Self { sweep })
    }

    fn __len__(&self) -> usize {
        usize::try_from(self.sweep.spec().len()).unwrap_or(usize::MAX)
    }

    /// The SHA-256 of the sweep's definition (base, dimensions, draws, seed, version): equal for
    /// equal sweeps, and the `sweep=` of the CLI's shard files.
    #[getter]
    fn hash(&self) -> String {
        self.sweep.spec().hash().to_string()
    }

    /// The table's columns.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.sweep.spec().columns()
    }

    /// The table's header line, with its newline.
    fn header(&self) -> String {
        self.sweep.spec().header()
    }

    /// What was changed without being asked (a settle time lowered below a short final time).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.sweep.spec().notes().to_vec()
    }

    /// Variant `k` as a scenario (not validated: an invalid variant is a row with its reason).
    fn variant(&self, k: u64) -> PyResult<PyScenario> {
        let v = self
            .sweep
            .variant(k)
            .map_err(|e| pyo3::exceptions::PyIndexError::new_err(hri_api::chain(&e)))?;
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
        let len = self.sweep.spec().len();
        let stop = stop.unwrap_or(len);
        if start > stop || stop > len {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "rows({start}, {stop}): the sweep has {len} variants; give 0 ≤ start ≤ stop ≤ {len}"
            )));
        }
        self.run(py, threads, |spec, pool, out| {
            let mut summary = hri_api::Summary::default();
            spec.stream_range(pool, start..stop, out, &|| {}, &mut summary)
        })
    }

    /// The whole table (header and rows), equal byte for byte to `cargo xtask sweep`'s.
    #[pyo3(signature = (threads = None))]
    fn table(&self, py: Python<'_>, threads: Option<usize>) -> PyResult<String> {
        self.run(py, threads, |spec, pool, out| {
            spec.write_on(pool, None, out, &|| {}).map(|_| ())
        })
    }

    /// Shard `index` of `count` as the CLI writes it (`--shard index/count`): header, its rows
    /// (variants `k` with `k % count == index`) and the closing line.
    #[pyo3(signature = (index, count, threads = None))]
    fn shard(
        &self,
        py: Python<'_>,
        index: u64,
        count: u64,
        threads: Option<usize>,
    ) -> PyResult<String> {
        let shard = hri_api::Shard::new(index, count).map_err(|e| config_err(&e))?;
        self.run(py, threads, |spec, pool, out| {
            spec.write_on(pool, Some(shard), out, &|| {}).map(|_| ())
        })
    }

    fn __repr__(&self) -> String {
        let spec = self.sweep.spec();
        format!(
            "Sweep({} variants: {}; hash {})",
            spec.len(),
            spec.describe(),
            &spec.hash()[..12]
        )
    }

    /// Pickled as the arguments it was built from (for multiprocessing and Dask).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let (base, i) = slf.get().sweep.input();
        let base = match base {
            Some(scenario) => Bound::new(py, PyScenario { scenario })?.into_any(),
            None => py.None().into_bound(py),
        };
        let args = (base, i.set, i.grid, i.vary, i.n, i.seed, i.t_final_s).into_pyobject(py)?;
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
            &dyn hri_api::AnySpec,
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
        let spec = self.sweep.spec();
        let out = py.detach(move || {
            let mut out = Vec::new();
            work(spec, pool.as_ref(), &mut out).map(|()| out)
        });
        let out = out.map_err(|e| RunError::new_err(e.to_string()))?;
        String::from_utf8(out).map_err(|e| RunError::new_err(e.to_string()))
    }
}

/// Three float64 arrays, a tuple in Python (`x_d`, `ẋ_d`, `ẍ_d`).
type Three<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// The result of a run: every trace channel as a float64 array, the metrics, and the failure
/// if the run stopped early.
#[pyclass(module = "hri_impedance", name = "Run", frozen)]
pub(crate) struct PyRun {
    pub(crate) run: RunRecord,
    /// The scenario it is a run of (for its replay).
    pub(crate) scenario: Scenario,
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
        self.run.completed()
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

    /// An arm's joints against its description's speed and effort limits: one dict per joint
    /// (`joint`, `speed_limit`, `peak_speed`, `peak_speed_t_s`, `speed_over_from_s`, and the
    /// same for `effort`; `None` where the description gives no limit or the joint never went
    /// over); empty for the planar arm.
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        serde_to_py(py, &self.run.joints)
    }

    /// The joints' excursions over those limits, in words (empty when none).
    #[getter]
    fn limit_excursions(&self) -> Vec<String> {
        self.run.limit_excursions()
    }
}

/// The 3-D study of an arm (beyond the paper), both cases on two threads: a bundled arm
/// (`"panda"` or `"ur5"`, as `cargo xtask reproduce --study ARM`), or your own from its URDF
/// file (`urdf=`, `end_link=`, as `cargo xtask reproduce --urdf`):
/// `{"fixed": metrics, "adaptive": metrics, "ratio": C_adaptive / C_fixed}`, and for a URDF
/// also `"scenarios"` (the two `Scenario`s), `"joints"` and `"choices"` (each derived value:
/// `{"field", "value", "why"}`). `pose=True`: the pose study (the tool's whole pose, beyond
/// the paper: `--study panda-pose`, `--urdf … --pose`), with `"ratio_torque"` beside.
#[pyfunction]
#[pyo3(signature = (arm = None, *, urdf = None, end_link = None, locked_joints = None, tool_offset_m = None, start_posture_rad = None, gravity_compensation = true, name = None, t_final_s = None, pose = false))]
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
    pose: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let shorten = |s: Result<Scenario, ApiError>| -> PyResult<Scenario> {
        let s = s.map_err(api_err)?;
        match t_final_s {
            Some(t) => s.with_final_time(t).map_err(api_err),
            None => Ok(s),
        }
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
            let a = hri_api::bundled_arm(arm).map_err(api_err)?;
            let of = if pose {
                Scenario::bundled_pose
            } else {
                Scenario::bundled
            };
            let pair = [
                shorten(of(a, Case::Fixed))?,
                shorten(of(a, Case::Adaptive))?,
            ];
            study_pair(py, &pair)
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
                pose,
            })?;
            let pair = [
                shorten(Scenario::of_arm(d.fixed))?,
                shorten(Scenario::of_arm(d.adaptive))?,
            ];
            let out = study_pair(py, &pair)?;
            with_derivation(py, &out, pair, d.joints, &d.choices)?;
            Ok(out)
        }
        (Some(_), Some(_)) => Err(ConfigError::new_err("give arm or urdf=, not both")),
        (None, None) => Err(ConfigError::new_err(
            "name the arm: arm_study(\"panda\" | \"ur5\") or arm_study(urdf=PATH, end_link=LINK)",
        )),
    }
}

/// A derived study's result with its `"scenarios"` (the two `Scenario`s), `"joints"` and
/// `"choices"`.
fn with_derivation<'py>(
    py: Python<'py>,
    out: &Bound<'py, PyDict>,
    [fixed, adaptive]: [Scenario; 2],
    joints: Vec<String>,
    derived: &[hri_api::Choice],
) -> PyResult<()> {
    let scenarios = PyDict::new(py);
    scenarios.set_item("fixed", Py::new(py, PyScenario { scenario: fixed })?)?;
    scenarios.set_item("adaptive", Py::new(py, PyScenario { scenario: adaptive })?)?;
    out.set_item("scenarios", scenarios)?;
    out.set_item("joints", joints)?;
    out.set_item("choices", choices(py, derived)?)?;
    Ok(())
}

/// The derivation's choices as `[{"field", "value", "why"}, ...]`.
fn choices<'py>(py: Python<'py>, choices: &[hri_api::Choice]) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for c in choices {
        let x = PyDict::new(py);
        x.set_item("field", &c.field)?;
        x.set_item("value", &c.value)?;
        x.set_item("why", &c.why)?;
        out.append(x)?;
    }
    Ok(out)
}

/// The paper's study, both cases on two threads, as `cargo xtask reproduce` computes it:
/// `{"fixed": metrics, "adaptive": metrics, "ratio": C_adaptive / C_fixed}`.
#[pyfunction]
fn paper_study<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let pair = [
        Scenario::paper(Case::Fixed).map_err(api_err)?,
        Scenario::paper(Case::Adaptive).map_err(api_err)?,
    ];
    study_pair(py, &pair)
}

/// A study's pair `[fixed, adaptive]` run on two threads: both metrics and the ratio of C; a
/// run that stopped is a `FaultError` naming it.
fn study_pair<'py>(
    py: Python<'py>,
    [fixed, adaptive]: &[Scenario; 2],
) -> PyResult<Bound<'py, PyDict>> {
    let r = py
        .detach(|| hri_api::run_pair([fixed, adaptive]))
        .map_err(api_err)?;
    for run in [&r.fixed, &r.adaptive] {
        if let Some(fail) = &run.failure {
            return Err(FaultError::new_err(format!(
                "`{}` stopped at t = {} s: {}",
                run.name, fail.t_s, fail.message
            )));
        }
    }
    let d = PyDict::new(py);
    d.set_item("fixed", serde_to_py(py, &r.fixed.metrics)?)?;
    d.set_item("adaptive", serde_to_py(py, &r.adaptive.metrics)?)?;
    d.set_item("ratio", r.ratio())?;
    if let Some(q) = r.torque_ratio() {
        d.set_item("ratio_torque", q)?;
    }
    Ok(d)
}

/// Run many scenarios on all cores (rayon; the GIL released): one dict per scenario, in order,
/// with `index`, `name`, `invalid` (the error of a scenario that did not validate), `metrics`,
/// `failure`, `limit_excursions` and `sim_wall_s`, the columns of `cargo xtask sweep`.
#[pyfunction]
fn run_many<'py>(
    py: Python<'py>,
    scenarios: Vec<PyRef<'py, PyScenario>>,
) -> PyResult<Bound<'py, PyList>> {
    let scenarios: Vec<Scenario> = scenarios.iter().map(|s| s.scenario.clone()).collect();
    let results: Vec<SweepResult> = py.detach(|| hri_api::run_many(&scenarios));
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
    let r = py
        .detach(move || hri_api::paper_replay(t_final_s))
        .map_err(api_err)?;
    let n = r.t.len();
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, r.t))?;
    for (name, c) in hri_api::REPLAY_SIGNALS.iter().zip(r.signals) {
        d.set_item(name, PyArray1::from_vec(py, c).reshape([n, 2])?)?;
    }
    Ok(d)
}

/// The package's native module, `hri_impedance._native` (re-exported by `hri_impedance`).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("HriError", py.get_type::<HriError>())?;
    // A value out of its range is also a `ValueError` (what `except ValueError` code catches):
    // the second base added to the class made with one (its layout is `Exception`'s, as
    // `ValueError`'s is, so Python takes the new bases).
    let value_error = py.get_type::<pyo3::exceptions::PyValueError>();
    py.get_type::<ConfigError>().setattr(
        "__bases__",
        PyTuple::new(py, [py.get_type::<HriError>(), value_error])?,
    )?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("ShapeError", py.get_type::<ShapeError>())?;
    m.add("FaultError", py.get_type::<FaultError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add("FAULTS", hri_api::Fault::ALL.map(|f| f.name()).to_vec())?;
    m.add_class::<PyScenario>()?;
    m.add_class::<PyRun>()?;
    m.add_class::<PyCascade>()?;
    m.add_class::<PyInnerLoop>()?;
    m.add_class::<PyImpedanceLoop>()?;
    m.add_class::<PySupervised>()?;
    m.add_class::<PyArm>()?;
    m.add_class::<sensing::PySensor>()?;
    m.add_class::<sensing::PyObserver>()?;
    m.add_class::<PySweep>()?;
    m.add_class::<replay::PyReplay>()?;
    m.add_function(wrap_pyfunction!(replay::replay, m)?)?;
    m.add_function(wrap_pyfunction!(paper_study, m)?)?;
    m.add_function(wrap_pyfunction!(arm_study, m)?)?;
    m.add_function(wrap_pyfunction!(run_many, m)?)?;
    m.add_function(wrap_pyfunction!(paper_replay, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
