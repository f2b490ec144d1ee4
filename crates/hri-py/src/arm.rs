//! `hri_impedance.Arm`: an arm's model for another simulator's loop (beyond the paper) — the
//! dynamics of a bundled arm or a URDF file (`M(q)`, the nonlinear effects, `G(q)`, ABA, RNEA),
//! the tool point's kinematics (`x`, `J`, `J̇q̇`), and the map the project's plant uses from a
//! task command to joint torques, `τ̄ = Jᵀτ + (I − JᵀJ̄ᵀ)τ₀` with the null-space posture task
//! `τ₀` and the drives' torque and torque-rate limits.

use crate::controllers::vector;
use crate::{ConfigError, FaultError, PyScenario, ShapeError, config_err};
use hri_arm::{ArmRobotConfig, BundledArm};
use hri_cascade::nalgebra::{SMatrix, SVector};
use hri_manipulator::{
    ChainData, DriveLimits, DriveLimitsConfig, Manipulator, PostureConfig, PostureTask,
    RedundantArm, SerialChain,
};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// What `Arm` does for an arm of any joint count (one implementation per count).
trait ArmModel: Send + Sync {
    fn joints(&self) -> usize;
    fn chain_joints(&self) -> Vec<(String, f64, f64)>;
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>>;
    fn nle<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn aba<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn tool_position<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>>;
    fn jacobian_dot_qdot<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn joint_torques<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau_task: &Bound<'py, PyAny>,
        previous: Option<&Bound<'py, PyAny>>,
        period_s: f64,
    ) -> PyResult<Bound<'py, PyDict>>;
    fn set_posture(&mut self, posture: Option<&PostureConfig>) -> PyResult<()>;
    fn set_drives(&mut self, drives: Option<&DriveLimitsConfig>) -> PyResult<()>;
}

/// The model of an arm of `N` joints, with its scratch.
struct ArmOf<const N: usize> {
    /// The chain with its null-space posture task (none until set).
    arm: RedundantArm<SerialChain<N>, N, 3>,
    data: ChainData<N>,
    drives: Option<DriveLimits<N>>,
}

/// `q` (or another joint vector) of `N` values: a float64 array or a sequence.
fn joints<const N: usize>(v: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, N>> {
    let v = vector::<N>(v, name)
        .map_err(|e| ShapeError::new_err(e.to_string().replace("per task axis", "per joint")))?;
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(ConfigError::new_err(format!(
            "{name}[{i}] = {x} is not finite"
        )));
    }
    Ok(v)
}

fn matrix<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    // nalgebra is column-major: its transpose's buffer is the row-major array.
    PyArray1::from_slice(py, m.transpose().as_slice()).reshape([R, C])
}

impl<const N: usize> ArmModel for ArmOf<N> {
    fn joints(&self) -> usize {
        N
    }

    fn chain_joints(&self) -> Vec<(String, f64, f64)> {
        self.arm
            .arm()
            .joints()
            .iter()
            .map(|j| (j.name.clone(), j.limits.lower, j.limits.upper))
            .collect()
    }

    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints::<N>(q, "q")?;
        matrix(py, &self.arm.arm().crba(&mut self.data, &q))
    }

    fn nle<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (joints::<N>(q, "q")?, joints::<N>(qd, "q_dot")?);
        let h = self.arm.arm().nonlinear_effects(&mut self.data, &q, &qd);
        Ok(PyArray1::from_slice(py, h.as_slice()))
    }

    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joints::<N>(q, "q")?;
        Ok(PyArray1::from_slice(
            py,
            self.arm.arm().gravity_torque(&mut self.data, &q).as_slice(),
        ))
    }

    fn aba<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd, tau) = (
            joints::<N>(q, "q")?,
            joints::<N>(qd, "q_dot")?,
            joints::<N>(tau, "tau")?,
        );
        let qdd = self.arm.arm().aba(&mut self.data, &q, &qd, &tau);
        if let Some((i, x)) = qdd.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(FaultError::new_err(format!(
                "aba: q_ddot[{i}] = {x}: the arm is singular at this posture (a body without inertia about its joint)"
            )));
        }
        Ok(PyArray1::from_slice(py, qdd.as_slice()))
    }

    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd, qdd) = (
            joints::<N>(q, "q")?,
            joints::<N>(qd, "q_dot")?,
            joints::<N>(qdd, "q_ddot")?,
        );
        Ok(PyArray1::from_slice(
            py,
            self.arm
                .arm()
                .rnea(&mut self.data, &q, &qd, &qdd)
                .as_slice(),
        ))
    }

    fn tool_position<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joints::<N>(q, "q")?;
        Ok(PyArray1::from_slice(
            py,
            self.arm.arm().tool_position(&mut self.data, &q).as_slice(),
        ))
    }

    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints::<N>(q, "q")?;
        matrix(py, &self.arm.arm().tool_jacobian(&mut self.data, &q))
    }

    fn jacobian_dot_qdot<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (joints::<N>(q, "q")?, joints::<N>(qd, "q_dot")?);
        let a = self
            .arm
            .arm()
            .tool_acceleration_bias(&mut self.data, &q, &qd);
        Ok(PyArray1::from_slice(py, a.as_slice()))
    }

    fn joint_torques<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau_task: &Bound<'py, PyAny>,
        previous: Option<&Bound<'py, PyAny>>,
        period_s: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (q, qd) = (joints::<N>(q, "q")?, joints::<N>(qd, "q_dot")?);
        let tau = vector::<3>(tau_task, "tau_task")?;
        if let Some((i, x)) = tau.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(ConfigError::new_err(format!(
                "tau_task[{i}] = {x} is not finite"
            )));
        }
        let data = &mut self.data;
        let (_, j) = self.arm.kinematics_in(data, &q);
        let singular = |e| FaultError::new_err(format!("joint_torques: {e}"));
        let demanded = self
            .arm
            .command_torques_in(data, &q, &qd, &j, &tau)
            .map_err(singular)?;
        let d = PyDict::new(py);
        let Some(drives) = &self.drives else {
            d.set_item("torque", PyArray1::from_slice(py, demanded.as_slice()))?;
            d.set_item("limited", false)?;
            return Ok(d);
        };
        if !(period_s > 0.0 && period_s.is_finite()) {
            return Err(ConfigError::new_err(format!(
                "period_s = {period_s}: must be finite and > 0"
            )));
        }
        let previous = match previous {
            Some(p) => joints::<N>(p, "previous")?,
            None => demanded,
        };
        let l = drives.apply(&demanded, &previous, period_s);
        d.set_item("torque", PyArray1::from_slice(py, l.torque.as_slice()))?;
        d.set_item("limited", l.limited())?;
        d.set_item("at_torque_limit", l.at_torque_limit.to_vec())?;
        d.set_item("at_rate_limit", l.at_rate_limit.to_vec())?;
        let delivered = self
            .arm
            .delivered_task_force_in(&mut self.data, &q, &qd, &j, &l.torque)
            .map_err(singular)?;
        d.set_item("task_force", PyArray1::from_slice(py, delivered.as_slice()))?;
        Ok(d)
    }

    fn set_posture(&mut self, posture: Option<&PostureConfig>) -> PyResult<()> {
        let posture = posture
            .map(PostureTask::<N>::new)
            .transpose()
            .map_err(|e| config_err(&e.within("posture")))?;
        self.arm = RedundantArm::new(self.arm.arm().clone(), posture);
        Ok(())
    }

    fn set_drives(&mut self, drives: Option<&DriveLimitsConfig>) -> PyResult<()> {
        self.drives = drives
            .map(DriveLimits::<N>::new)
            .transpose()
            .map_err(|e| config_err(&e.within("drive")))?;
        Ok(())
    }
}

/// An arm's model: a bundled arm (`Arm.bundled("panda")`), a URDF file (`Arm.from_urdf`), or the
/// arm of an arm scenario (`Arm.from_scenario`, with its posture task and drive limits). Every
/// method takes joint vectors as float64 arrays (or sequences) of the arm's joint count and
/// returns float64 arrays; the model's gravity is the file's (`[0, 0, −9.81]` m/s² along the
/// base's `z`), whether or not the robot compensates it.
#[pyclass(module = "hri_impedance", name = "Arm")]
pub(crate) struct PyArm {
    model: Box<dyn ArmModel>,
    name: String,
}

fn build(robot: &ArmRobotConfig) -> PyResult<(Box<dyn ArmModel>, String)> {
    let loaded = robot.load().map_err(|e| config_err(&e))?;
    let model: Box<dyn ArmModel> = hri_arm::with_joints!(loaded.joint_names().len(), N => {
        let chain = loaded.weighed_chain::<N>().map_err(|e| config_err(&e))?;
        Box::new(ArmOf::<N> {
            arm: RedundantArm::new(chain, None),
            data: ChainData::new(),
            drives: None,
        })
    }, return Err(config_err(&loaded.count_error())));
    Ok((model, loaded.name().to_owned()))
}

fn robot_of(
    model: Option<BundledArm>,
    urdf: Option<PathBuf>,
    end_link: Option<String>,
    tool_offset_m: Option<[f64; 3]>,
    locked_joints: Option<BTreeMap<String, f64>>,
) -> ArmRobotConfig {
    ArmRobotConfig {
        model,
        urdf,
        end_link,
        tool_offset_m,
        locked_joints,
        gravity_compensation: false,
        start_posture_rad: Vec::new(),
        posture: None,
        ik: Default::default(),
        drive: None,
    }
}

#[pymethods]
impl PyArm {
    /// A bundled arm, `"panda"` (7 joints, to the hand's centre point, fingers locked) or
    /// `"ur5"` (6, to the flange).
    #[staticmethod]
    fn bundled(arm: &str) -> PyResult<Self> {
        let (model, name) = build(&robot_of(
            Some(crate::bundled(arm)?),
            None,
            None,
            None,
            None,
        ))?;
        Ok(Self { model, name })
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
        let (model, name) = build(&robot_of(
            None,
            Some(urdf),
            Some(end_link),
            tool_offset_m,
            locked_joints,
        ))?;
        Ok(Self { model, name })
    }

    /// The arm of an arm scenario, with its posture task (`robot.posture`) and drive limits
    /// (`robot.drive`) for `joint_torques`.
    #[staticmethod]
    fn from_scenario(scenario: &PyScenario) -> PyResult<Self> {
        let Some(c) = scenario.scenario.arm() else {
            return Err(ConfigError::new_err(format!(
                "scenario `{}` is planar: Arm takes an arm scenario",
                scenario.scenario.name()
            )));
        };
        let (mut model, name) = build(&c.robot)?;
        model.set_posture(c.robot.posture.as_ref())?;
        model.set_drives(c.robot.drive.as_ref())?;
        Ok(Self { model, name })
    }

    /// The robot's name in its file.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The number of joints.
    #[getter]
    fn joints(&self) -> usize {
        self.model.joints()
    }

    /// The joints' names, root to tool.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.chain_joints().into_iter().map(|j| j.0).collect()
    }

    /// The joints' position limits `(lower, upper)` (rad or m; infinite for a continuous joint).
    #[getter]
    fn limits(&self) -> (Vec<f64>, Vec<f64>) {
        self.model
            .chain_joints()
            .into_iter()
            .map(|j| (j.1, j.2))
            .unzip()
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
        self.model.set_posture(p.as_ref())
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
        self.model.set_drives(d.as_ref())
    }

    /// The joint-space inertia `M(q)` (N × N, CRBA).
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.model.mass_matrix(py, q)
    }

    /// The nonlinear effects `C(q, q̇) q̇ + G(q)` (RNEA at `q̈ = 0`).
    fn nle<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.nle(py, q, q_dot)
    }

    /// The gravity torques `G(q)`.
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.gravity(py, q)
    }

    /// Forward dynamics `q̈ = M⁻¹(τ − C q̇ − G)` by the articulated-body algorithm.
    fn aba<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.aba(py, q, q_dot, tau)
    }

    /// Inverse dynamics `τ = M q̈ + C q̇ + G` by recursive Newton-Euler.
    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        q_ddot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.rnea(py, q, q_dot, q_ddot)
    }

    /// The tool point's position in the base frame (m).
    fn tool_position<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.tool_position(py, q)
    }

    /// The tool point's Jacobian `J(q) = ∂x/∂q` (3 × N, base frame).
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.model.jacobian(py, q)
    }

    /// `J̇(q, q̇) q̇`, the tool point's acceleration at `q̈ = 0` (m/s², without gravity).
    fn jacobian_dot_qdot<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.jacobian_dot_qdot(py, q, q_dot)
    }

    /// The joint torques of a task force `tau_task` (N, from the controller), as the project's
    /// plant applies it: `τ̄ = Jᵀτ + (I − JᵀJ̄ᵀ)τ₀` with the posture task `τ₀` (none: 0), then the
    /// drives' limits when set (`previous`: the torques applied one period `period_s` before,
    /// for the rate limit). `{"torque", "limited"}` and, with drives, `"at_torque_limit"`,
    /// `"at_rate_limit"` (per joint) and `"task_force"` (the force the limited torques deliver
    /// at the tool, `J̄ᵀτ̄`). Gravity is not included: add `gravity(q)` unless the robot or the
    /// simulator compensates it.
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
        self.model
            .joint_torques(py, q, q_dot, tau_task, previous, period_s)
    }

    fn __repr__(&self) -> String {
        format!("Arm(name={:?}, joints={})", self.name, self.model.joints())
    }
}
