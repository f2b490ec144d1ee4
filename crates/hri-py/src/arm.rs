//! `hri_impedance.Arm`: a translation of `hri_api::Arm`, an arm's model for another
//! simulator's loop (beyond the paper) — the dynamics of a bundled arm or a URDF file (`M(q)`,
//! the nonlinear effects, `G(q)`, ABA, RNEA), the tool point's kinematics (`x`, `J`, `J̇q̇`),
//! and the map the project's plant uses from a task command to joint torques through the
//! drives.

use crate::convert::floats;
use crate::{ConfigError, FaultError, PyScenario, ShapeError, api_err};
use hri_api::{Arm, ArmError, ArmRobotConfig, DriveLimitsConfig, JointTorquesOut, PostureConfig};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::collections::BTreeMap;
use std::path::PathBuf;

fn arm_err(e: ArmError) -> PyErr {
    let m = e.to_string();
    match e {
        ArmError::Shape { .. } => ShapeError::new_err(m),
        ArmError::Singular { .. } => FaultError::new_err(m),
        _ => ConfigError::new_err(m),
    }
}

/// An arm's model: a bundled arm (`Arm.bundled("panda")`), a URDF file (`Arm.from_urdf`), or the
/// arm of an arm scenario (`Arm.from_scenario`, with its posture task, drive limits, gravity
/// compensation and start posture). Every method takes joint vectors as real arrays (or
/// sequences) of the arm's joint count and returns float64 arrays; the model's gravity is the
/// file's (`[0, 0, −9.81]` m/s² along the base's `z`), whether or not the robot compensates it.
/// Pickled as its `[robot]` table.
#[pyclass(module = "hri_impedance", name = "Arm")]
pub(crate) struct PyArm {
    pub(crate) arm: Arm,
}

/// The arguments of a function, each checked against its length by the boundary.
type Args<'a, 'py> = &'a [&'a Bound<'py, PyAny>];

impl PyArm {
    /// `f` on the arguments' values into a vector of `len` values.
    fn call<'py>(
        &mut self,
        py: Python<'py>,
        args: Args<'_, 'py>,
        names: &[&str],
        len: usize,
        f: impl FnOnce(&mut Arm, &[&[f64]], &mut [f64]) -> Result<(), ArmError>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.arm.joints();
        let values = args
            .iter()
            .zip(names)
            .map(|(a, name)| {
                floats(
                    a,
                    name,
                    if name.starts_with("tau_t") || *name == "f_ext" {
                        3
                    } else {
                        n
                    },
                )
            })
            .collect::<PyResult<Vec<_>>>()?;
        let slices: Vec<&[f64]> = values.iter().map(|v| &v[..]).collect();
        let mut out = vec![0.0; len];
        f(&mut self.arm, &slices, &mut out).map_err(arm_err)?;
        Ok(PyArray1::from_vec(py, out))
    }

    fn square<'py>(
        v: Bound<'py, PyArray1<f64>>,
        rows: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let cols = v.len()? / rows;
        v.reshape([rows, cols])
    }
}

#[pymethods]
impl PyArm {
    /// A bundled arm, `"panda"` (7 joints, to the hand's centre point, fingers locked) or
    /// `"ur5"` (6, to the flange).
    #[staticmethod]
    fn bundled(arm: &str) -> PyResult<Self> {
        Ok(Self {
            arm: Arm::bundled(arm).map_err(api_err)?,
        })
    }

    /// The chain of a URDF file from its root link to `end_link` (3 to 7 movable joints not
    /// locked), the tool point `tool_offset_m` in that link's frame.
    #[staticmethod]
    #[pyo3(signature = (urdf, end_link, *, locked_joints = None, tool_offset_m = None))]
    fn from_urdf(
        urdf: PathBuf,
        end_link: String,
        locked_joints: Option<BTreeMap<String, f64>>,
        tool_offset_m: Option<[f64; 3]>,
    ) -> PyResult<Self> {
        let arm = Arm::from_urdf(urdf, end_link, tool_offset_m, locked_joints).map_err(api_err)?;
        Ok(Self { arm })
    }

    /// The arm of an arm scenario, with its posture task (`robot.posture`), drive limits
    /// (`robot.drive`) and gravity compensation for `joint_torques`, and its start posture.
    #[staticmethod]
    fn from_scenario(scenario: &PyScenario) -> PyResult<Self> {
        Ok(Self {
            arm: scenario.scenario.arm().map_err(api_err)?,
        })
    }

    /// What `pickle` calls: the arm of a `[robot]` table's TOML, with its start posture.
    #[staticmethod]
    fn _from_parts(robot_toml: &str, start: Option<Vec<f64>>) -> PyResult<Self> {
        let robot: ArmRobotConfig =
            toml::from_str(robot_toml).map_err(|e| ConfigError::new_err(e.to_string()))?;
        let arm = Arm::from_robot(&robot).map_err(api_err)?;
        Ok(Self {
            arm: arm.with_start_posture(start),
        })
    }

    /// Pickled as its `[robot]` table and its start posture (for multiprocessing and Dask).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        let py = slf.py();
        let robot =
            toml::to_string(me.arm.robot()).map_err(|e| ConfigError::new_err(e.to_string()))?;
        let start = me.arm.start_posture().map(<[f64]>::to_vec);
        let from_parts = slf.get_type().getattr("_from_parts")?;
        PyTuple::new(
            py,
            [from_parts, (robot, start).into_pyobject(py)?.into_any()],
        )
    }

    /// The robot's name in its file.
    #[getter]
    fn name(&self) -> &str {
        self.arm.name()
    }

    /// The number of joints.
    #[getter]
    fn joints(&self) -> usize {
        self.arm.joints()
    }

    /// The joints' names, root to tool.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.arm.joint_names()
    }

    /// The joints' position limits `(lower, upper)` (rad or m; infinite for a continuous joint).
    #[getter]
    fn limits(&self) -> (Vec<f64>, Vec<f64>) {
        self.arm.limits()
    }

    /// The scenario's start posture `q(0)` (rad) for an arm made from a scenario, else `None`.
    #[getter]
    fn start_posture(&self) -> Option<Vec<f64>> {
        self.arm.start_posture().map(<[f64]>::to_vec)
    }

    /// Whether the robot adds `G(q)` through its drives (`robot.gravity_compensation`).
    #[getter]
    fn gravity_compensation(&self) -> bool {
        self.arm.gravity_compensation()
    }

    /// The null-space posture task of `joint_torques`: `τ₀ = K_p (q_p − q) − K_d q̇` toward
    /// `posture_rad`, or none (`posture_rad = None`).
    #[pyo3(signature = (posture_rad = None, stiffness_nm_per_rad = 0.0, damping_nms_per_rad = 0.0))]
    fn set_posture(
        &mut self,
        posture_rad: Option<Vec<f64>>,
        stiffness_nm_per_rad: f64,
        damping_nms_per_rad: f64,
    ) -> PyResult<()> {
        let p = posture_rad.map(|posture_rad| PostureConfig {
            posture_rad,
            stiffness_nm_per_rad,
            damping_nms_per_rad,
        });
        self.arm.set_posture(p).map_err(api_err)
    }

    /// The drives' limits of `joint_torques`: `torque_nm` per joint and optionally
    /// `torque_rate_nm_per_s` per joint, or none (`torque_nm = None`).
    #[pyo3(signature = (torque_nm = None, torque_rate_nm_per_s = None))]
    fn set_drives(
        &mut self,
        torque_nm: Option<Vec<f64>>,
        torque_rate_nm_per_s: Option<Vec<f64>>,
    ) -> PyResult<()> {
        let d = torque_nm.map(|torque_nm| DriveLimitsConfig {
            torque_nm,
            torque_rate_nm_per_s,
        });
        self.arm.set_drives(d).map_err(api_err)
    }

    /// The joint-space inertia `M(q)` (N × N, CRBA).
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.arm.joints();
        let v = self.call(py, &[q], &["q"], n * n, |a, v, o| a.mass_matrix(v[0], o))?;
        Self::square(v, n)
    }

    /// The nonlinear effects `C(q, q̇) q̇ + G(q)` (RNEA at `q̈ = 0`).
    fn nle<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.arm.joints();
        self.call(py, &[q, q_dot], &["q", "q_dot"], n, |a, v, o| {
            a.nle(v[0], v[1], o)
        })
    }

    /// The gravity torques `G(q)`.
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.arm.joints();
        self.call(py, &[q], &["q"], n, |a, v, o| a.gravity(v[0], o))
    }

    /// Forward dynamics `q̈ = M⁻¹(τ − C q̇ − G)` by the articulated-body algorithm.
    fn aba<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.arm.joints();
        self.call(
            py,
            &[q, q_dot, tau],
            &["q", "q_dot", "tau"],
            n,
            |a, v, o| a.aba(v[0], v[1], v[2], o),
        )
    }

    /// Inverse dynamics `τ = M q̈ + C q̇ + G` by recursive Newton-Euler.
    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        q_ddot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.arm.joints();
        let names = ["q", "q_dot", "q_ddot"];
        self.call(py, &[q, q_dot, q_ddot], &names, n, |a, v, o| {
            a.rnea(v[0], v[1], v[2], o)
        })
    }

    /// The tool point's position in the base frame (m).
    fn tool_position<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.call(py, &[q], &["q"], 3, |a, v, o| a.tool_position(v[0], o))
    }

    /// The tool point's Jacobian `J(q) = ∂x/∂q` (3 × N, base frame).
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.arm.joints();
        let v = self.call(py, &[q], &["q"], 3 * n, |a, v, o| a.jacobian(v[0], o))?;
        Self::square(v, 3)
    }

    /// `J̇(q, q̇) q̇`, the tool point's acceleration at `q̈ = 0` (m/s², without gravity).
    fn jacobian_dot_qdot<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.call(py, &[q, q_dot], &["q", "q_dot"], 3, |a, v, o| {
            a.jacobian_dot_qdot(v[0], v[1], o)
        })
    }

    /// The tool frame's rotation `R(q)` (3 × 3: the end link's axes in the base frame).
    fn tool_rotation<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v = self.call(py, &[q], &["q"], 9, |a, v, o| a.tool_rotation(v[0], o))?;
        Self::square(v, 3)
    }

    /// The tool frame's Jacobian (6 × N: the tool point's velocity rows, then the angular
    /// velocity's, both in the base frame; Pinocchio's LOCAL_WORLD_ALIGNED).
    fn jacobian6<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.arm.joints();
        let v = self.call(py, &[q], &["q"], 6 * n, |a, v, o| a.jacobian6(v[0], o))?;
        Self::square(v, 6)
    }

    /// `J̇₆(q, q̇) q̇`: the tool point's acceleration and the tool frame's angular acceleration
    /// at `q̈ = 0`, without gravity (6 values, base frame).
    fn jacobian6_dot_qdot<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.call(py, &[q, q_dot], &["q", "q_dot"], 6, |a, v, o| {
            a.jacobian6_dot_qdot(v[0], v[1], o)
        })
    }

    /// The joint accelerations of the arm as the project's plant simulates it, with the task
    /// force `tau_task` and the external force at the tool `f_ext` (N): `M̄⁻¹(Jᵀ(τ + f_ext) +
    /// (I − JᵀJ̄ᵀ)τ₀ − C̄q̇ − Ḡ)`, gravity removed when the robot compensates it.
    fn forward_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        tau_task: &Bound<'py, PyAny>,
        f_ext: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.arm.joints();
        let names = ["q", "q_dot", "tau_task", "f_ext"];
        self.call(py, &[q, q_dot, tau_task, f_ext], &names, n, |a, v, o| {
            a.forward_dynamics(v[0], v[1], v[2], v[3], o)
        })
    }

    /// The joint torques of a task force `tau_task` (N, from the controller: 3 values at the
    /// tool point, or a pose task's 6, force and torque, through the tool frame's 6 × N
    /// Jacobian), as the project's plant applies it: `τ̄ = Jᵀτ + (I − JᵀJ̄ᵀ)τ₀` with the posture
    /// task `τ₀` (none: 0; none where the task leaves no null space), then the
    /// drives' limits when set. The limits bound the **total** each drive delivers: `τ̄` plus
    /// `G(q)` when the robot compensates gravity through the same drives. `previous` is the
    /// last call's `"total"` one period `period_s` before (`None`: no rate limit). Returns
    /// `{"torque"` (to send; gravity not included: add `gravity(q)` unless the robot or the
    /// simulator compensates it), `"total"` (what the drives deliver), `"limited"}` and, with
    /// drives, `"at_torque_limit"`, `"at_rate_limit"` (per joint) and `"task_force"` (the force
    /// the torques deliver at the tool, `J̄ᵀτ̄`).
    #[pyo3(signature = (q, q_dot, tau_task, previous = None, period_s = 1e-3))]
    fn joint_torques<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        tau_task: &Bound<'py, PyAny>,
        previous: Option<&Bound<'py, PyAny>>,
        period_s: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.arm.joints();
        let (q, qd, tau) = (
            floats(q, "q", n)?,
            floats(q_dot, "q_dot", n)?,
            floats(tau_task, "tau_task", 3)?,
        );
        let previous = previous.map(|p| floats(p, "previous", n)).transpose()?;
        // The task force as long as the task (the library checks `tau_task` first).
        let (mut torque, mut total, mut force) = (vec![0.0; n], vec![0.0; n], vec![0.0; tau.len()]);
        let out = JointTorquesOut {
            torque: &mut torque,
            total: &mut total,
            task_force: &mut force,
        };
        let r = self
            .arm
            .joint_torques(&q, &qd, &tau, previous.as_deref(), period_s, out)
            .map_err(arm_err)?;
        let d = PyDict::new(py);
        d.set_item("torque", PyArray1::from_vec(py, torque))?;
        d.set_item("total", PyArray1::from_vec(py, total))?;
        d.set_item("limited", r.limited())?;
        if r.drives {
            let bits = |b: u32| (0..n).map(|i| b >> i & 1 == 1).collect::<Vec<_>>();
            d.set_item("at_torque_limit", bits(r.at_torque_limit))?;
            d.set_item("at_rate_limit", bits(r.at_rate_limit))?;
            d.set_item("task_force", PyArray1::from_slice(py, &force))?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Arm(name={:?}, joints={})",
            self.arm.name(),
            self.arm.joints()
        )
    }
}
