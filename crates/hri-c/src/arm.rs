//! The arm's model through the C ABI: a bundled arm or an arm scenario's (any URDF of 3 to 7
//! joints), its dynamics and the tool point's kinematics, and the joint torques of a task
//! command with the null-space posture task and the drives' limits — all into caller-owned
//! buffers, allocation-free.

use crate::{ARM_TAG, HriStatus, Table, guarded, input, output, write_message};
use hri_arm::{ArmRobotConfig, BundledArm};
use hri_cascade::nalgebra::{SMatrix, SVector};
use hri_config::chain;
use hri_manipulator::{ChainData, DriveLimits, Manipulator, RedundantArm, SerialChain};
use std::ffi::{CStr, c_char};

/// What the C side holds of an arm of any joint count.
trait Arm: Send {
    fn joints(&self) -> usize;
    fn start(&self) -> Option<&[f64]>;
    fn call(
        &mut self,
        f: Function,
        a: [&[f64]; 4],
        out: &mut [f64],
        previous: Option<&[f64]>,
        period_s: f64,
    ) -> HriStatus;
}

/// The functions of an arm, by their inputs.
#[derive(Clone, Copy, PartialEq)]
enum Function {
    ToolPosition,
    Jacobian,
    JdotQdot,
    MassMatrix,
    Nle,
    Gravity,
    Aba,
    JointTorques,
    ForwardDynamics,
}

impl Function {
    /// How many doubles the output holds for an arm of `n` joints.
    fn out_len(self, n: usize) -> usize {
        match self {
            Function::ToolPosition | Function::JdotQdot => 3,
            Function::Jacobian => 3 * n,
            Function::MassMatrix => n * n,
            _ => n,
        }
    }
}

struct ArmOf<const N: usize> {
    chain: SerialChain<N>,
    data: ChainData<N>,
    drives: Option<DriveLimits<N>>,
    /// The arm as the project's plant simulates it: gravity removed when the robot
    /// compensates it, with the posture task in the null space.
    plant: RedundantArm<SerialChain<N>, N, 3>,
    plant_data: ChainData<N>,
    /// The scenario's start posture (its inverse kinematics), if made from a scenario.
    start: Option<Vec<f64>>,
}

fn row_major<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>, out: &mut [f64]) {
    for r in 0..R {
        for c in 0..C {
            out[r * C + c] = m[(r, c)];
        }
    }
}

impl<const N: usize> Arm for ArmOf<N> {
    fn joints(&self) -> usize {
        N
    }

    fn start(&self) -> Option<&[f64]> {
        self.start.as_deref()
    }

    fn call(
        &mut self,
        f: Function,
        a: [&[f64]; 4],
        out: &mut [f64],
        previous: Option<&[f64]>,
        period_s: f64,
    ) -> HriStatus {
        let v = |k: usize| SVector::<f64, N>::from_column_slice(a[k]);
        let (ch, d) = (&self.chain, &mut self.data);
        match f {
            Function::ToolPosition => out.copy_from_slice(ch.tool_position(d, &v(0)).as_slice()),
            Function::Jacobian => row_major(&ch.tool_jacobian(d, &v(0)), out),
            Function::JdotQdot => {
                out.copy_from_slice(ch.tool_acceleration_bias(d, &v(0), &v(1)).as_slice())
            }
            Function::MassMatrix => row_major(&ch.crba(d, &v(0)), out),
            Function::Nle => out.copy_from_slice(ch.nonlinear_effects(d, &v(0), &v(1)).as_slice()),
            Function::Gravity => out.copy_from_slice(ch.gravity_torque(d, &v(0)).as_slice()),
            Function::Aba => {
                let qdd = ch.aba(d, &v(0), &v(1), &v(2));
                if qdd.iter().any(|x| !x.is_finite()) {
                    return HriStatus::Singular;
                }
                out.copy_from_slice(qdd.as_slice());
            }
            Function::JointTorques => {
                let (q, qd) = (v(0), v(1));
                let tau = SVector::<f64, 3>::from_column_slice(a[2]);
                let d = &mut self.plant_data;
                let (_, j) = self.plant.kinematics_in(d, &q);
                let Ok(demanded) = self.plant.command_torques_in(d, &q, &qd, &j, &tau) else {
                    return HriStatus::Singular;
                };
                let torque = match (&self.drives, previous) {
                    (Some(drives), Some(p)) => {
                        drives
                            .apply(&demanded, &SVector::from_column_slice(p), period_s)
                            .torque
                    }
                    (Some(drives), None) => drives.apply(&demanded, &demanded, period_s).torque,
                    (None, _) => demanded,
                };
                out.copy_from_slice(torque.as_slice());
            }
            Function::ForwardDynamics => {
                let (q, qd) = (v(0), v(1));
                let tau = SVector::<f64, 3>::from_column_slice(a[2]);
                let f = SVector::<f64, 3>::from_column_slice(a[3]);
                let d = &mut self.plant_data;
                let (_, j) = self.plant.kinematics_in(d, &q);
                let Ok(map) = self.plant.accel_map_in(d, &q, &qd, &j) else {
                    return HriStatus::Singular;
                };
                out.copy_from_slice(map.accel(&tau, &f).as_slice());
            }
        }
        HriStatus::Ok
    }
}

static ARMS: Table<Box<dyn Arm>> = Table::new(ARM_TAG);

fn build(robot: &ArmRobotConfig, start: Option<Vec<f64>>) -> Result<Box<dyn Arm>, String> {
    let loaded = robot.load().map_err(|e| chain(&e))?;
    hri_arm::with_joints!(loaded.joint_names().len(), N => {
        let (light, weighed) = loaded.chains::<N>().map_err(|e| chain(&e))?;
        let posture = robot.posture_task::<N>().map_err(|e| chain(&e))?;
        let drives = robot.drive_limits::<N>().map_err(|e| chain(&e))?;
        Ok(Box::new(ArmOf::<N> {
            chain: weighed.unwrap_or_else(|| light.clone()),
            data: ChainData::new(),
            drives,
            plant: RedundantArm::new(light, posture),
            plant_data: ChainData::new(),
            start,
        }) as Box<dyn Arm>)
    }, Err(chain(&loaded.count_error())))
}

/// Keep `made` and write its handle, or the message.
///
/// # Safety
///
/// `out` writable; `err` NULL or `err_len` writable bytes.
unsafe fn keep(
    made: Result<Box<dyn Arm>, String>,
    out: *mut u64,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    match made {
        Ok(a) => match ARMS.insert(Box::new(a)) {
            Ok(h) => {
                // SAFETY: writable (the contract).
                unsafe { *out = h };
                HriStatus::Ok
            }
            Err(s) => s,
        },
        Err(m) => {
            // SAFETY: the contract on `err`.
            unsafe { write_message(err, err_len, &m) };
            HriStatus::Config
        }
    }
}

/// A bundled arm, `"panda"` (7 joints) or `"ur5"` (6), without posture task or drive limits.
///
/// # Safety
///
/// `name` a NUL-terminated string, `out` a writable `uint64_t`, `err` NULL or `err_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_new_bundled(
    name: *const c_char,
    out: *mut u64,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    guarded(|| {
        if name.is_null() || out.is_null() {
            return HriStatus::NullPointer;
        }
        // SAFETY: NUL-terminated (the contract).
        let name = unsafe { CStr::from_ptr(name) }.to_string_lossy();
        let model = match name.as_ref() {
            "panda" => BundledArm::Panda,
            "ur5" => BundledArm::Ur5,
            other => {
                // SAFETY: the contract on `err`.
                unsafe {
                    write_message(
                        err,
                        err_len,
                        &format!("arm `{other}`: the bundled arms are \"panda\" and \"ur5\""),
                    )
                };
                return HriStatus::Config;
            }
        };
        let robot = ArmRobotConfig {
            model: Some(model),
            urdf: None,
            end_link: None,
            tool_offset_m: None,
            locked_joints: None,
            gravity_compensation: false,
            start_posture_rad: Vec::new(),
            posture: None,
            ik: Default::default(),
            drive: None,
        };
        // SAFETY: the contract.
        unsafe { keep(build(&robot, None), out, err, err_len) }
    })
}

/// The arm of an arm scenario file's text (a bundled arm or a URDF file, with its posture task
/// and drive limits); a relative `robot.urdf` is taken relative to `dir` (NULL: the working
/// directory).
///
/// # Safety
///
/// `scenario_toml` NUL-terminated, `dir` NULL or NUL-terminated, `out` writable, `err` NULL or
/// `err_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_new_from_scenario(
    scenario_toml: *const c_char,
    dir: *const c_char,
    out: *mut u64,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    guarded(|| {
        if scenario_toml.is_null() || out.is_null() {
            return HriStatus::NullPointer;
        }
        // SAFETY: NUL-terminated (the contract).
        let text = unsafe { CStr::from_ptr(scenario_toml) }.to_string_lossy();
        let made = hri_arm::ArmScenarioConfig::from_toml(&text)
            .map_err(|e| chain(&e))
            .and_then(|mut c| {
                if !dir.is_null() {
                    // SAFETY: NUL-terminated (the contract).
                    let d = unsafe { CStr::from_ptr(dir) }
                        .to_string_lossy()
                        .into_owned();
                    c.resolve_paths(std::path::Path::new(&d));
                }
                let start = hri_arm::ArmScenario::new(c.clone())
                    .map_err(|e| chain(&e))?
                    .start_posture();
                build(&c.robot, Some(start))
            });
        // SAFETY: the contract.
        unsafe { keep(made, out, err, err_len) }
    })
}

/// The chain of a URDF file from its root link to `end_link` (3 to 7 movable joints; a gripper's
/// fingers or a branch must be locked: use [`hri_arm_new_from_scenario`] with
/// `robot.locked_joints` then), the tool point `tool_offset` (3 doubles, m, in the end link's
/// frame; NULL: its origin), without posture task or drive limits.
///
/// # Safety
///
/// `path`, `end_link` NUL-terminated; `tool_offset` NULL or 3 doubles; `out` writable; `err`
/// NULL or `err_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_new_urdf(
    path: *const c_char,
    end_link: *const c_char,
    tool_offset: *const f64,
    out: *mut u64,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    guarded(|| {
        if path.is_null() || end_link.is_null() || out.is_null() {
            return HriStatus::NullPointer;
        }
        let offset = if tool_offset.is_null() {
            None
        } else {
            // SAFETY: 3 doubles (the contract).
            match unsafe { input(tool_offset, 3) } {
                Ok(t) if t.iter().all(|x| x.is_finite()) => Some([t[0], t[1], t[2]]),
                Ok(_) => return HriStatus::NonFinite,
                Err(s) => return s,
            }
        };
        // SAFETY: NUL-terminated (the contract).
        let (path, end) = unsafe {
            (
                CStr::from_ptr(path).to_string_lossy().into_owned(),
                CStr::from_ptr(end_link).to_string_lossy().into_owned(),
            )
        };
        let robot = ArmRobotConfig {
            model: None,
            urdf: Some(path.into()),
            end_link: Some(end),
            tool_offset_m: offset,
            locked_joints: None,
            gravity_compensation: false,
            start_posture_rad: Vec::new(),
            posture: None,
            ik: Default::default(),
            drive: None,
        };
        // SAFETY: the contract.
        unsafe { keep(build(&robot, None), out, err, err_len) }
    })
}

/// The arm's number of joints into `out`.
///
/// # Safety
///
/// `out` a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_joints(handle: u64, out: *mut usize) -> HriStatus {
    guarded(|| {
        if out.is_null() {
            return HriStatus::NullPointer;
        }
        // SAFETY: the handle contract.
        let Some(a) = (unsafe { ARMS.get(handle) }) else {
            return HriStatus::BadHandle;
        };
        // SAFETY: writable.
        unsafe { *out = a.joints() };
        HriStatus::Ok
    })
}

/// One function of the arm: its inputs checked (non-NULL, `n` joints, finite), then `out`
/// (`out_len` doubles) written.
///
/// # Safety
///
/// Each pointer NULL or pointing to its length of doubles.
#[allow(clippy::too_many_arguments)]
unsafe fn call(
    handle: u64,
    f: Function,
    inputs: [*const f64; 4],
    used: usize,
    n: usize,
    out: *mut f64,
    out_len: usize,
    previous: *const f64,
    period_s: f64,
) -> HriStatus {
    guarded(|| {
        // SAFETY: the handle contract.
        let Some(a) = (unsafe { ARMS.get(handle) }) else {
            return HriStatus::BadHandle;
        };
        let joints = a.joints();
        if n != joints || out_len != f.out_len(joints) {
            return HriStatus::WrongLength;
        }
        let mut args: [&[f64]; 4] = [&[], &[], &[], &[]];
        for k in 0..used {
            let task = matches!(f, Function::JointTorques | Function::ForwardDynamics) && k >= 2;
            let len = if task { 3 } else { joints };
            // SAFETY: `len` doubles (the contract).
            match unsafe { input(inputs[k], len) } {
                Ok(s) if s.iter().all(|x| x.is_finite()) => args[k] = s,
                Ok(_) => return HriStatus::NonFinite,
                Err(s) => return s,
            }
        }
        let previous = if previous.is_null() {
            None
        } else {
            // SAFETY: `joints` doubles (the contract).
            match unsafe { input(previous, joints) } {
                Ok(s) if s.iter().all(|x| x.is_finite()) => Some(s),
                Ok(_) => return HriStatus::NonFinite,
                Err(s) => return s,
            }
        };
        if f == Function::JointTorques && !(period_s > 0.0 && period_s.is_finite()) {
            return HriStatus::NonFinite;
        }
        // SAFETY: `out_len` writable doubles (the contract).
        let out = match unsafe { output(out, out_len) } {
            Ok(o) => o,
            Err(s) => return s,
        };
        a.call(f, args, out, previous, period_s)
    })
}

const NONE: *const f64 = std::ptr::null();

/// The tool point's position in the base frame (m) into `out` (3 doubles).
///
/// # Safety
///
/// `q`: `n` doubles; `out`: `out_len` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_tool_position(
    handle: u64,
    q: *const f64,
    n: usize,
    out: *mut f64,
    out_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        call(
            handle,
            Function::ToolPosition,
            [q, NONE, NONE, NONE],
            1,
            n,
            out,
            out_len,
            NONE,
            0.0,
        )
    }
}

/// The tool point's Jacobian `J(q)` (3 × n, row-major) into `out` (`3n` doubles).
///
/// # Safety
///
/// As [`hri_arm_tool_position`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_jacobian(
    handle: u64,
    q: *const f64,
    n: usize,
    out: *mut f64,
    out_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        call(
            handle,
            Function::Jacobian,
            [q, NONE, NONE, NONE],
            1,
            n,
            out,
            out_len,
            NONE,
            0.0,
        )
    }
}

/// `J̇(q, q̇) q̇` (m/s², without gravity) into `out` (3 doubles).
///
/// # Safety
///
/// `q`, `q_dot`: `n` doubles; `out`: `out_len` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_jdot_qdot(
    handle: u64,
    q: *const f64,
    q_dot: *const f64,
    n: usize,
    out: *mut f64,
    out_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        call(
            handle,
            Function::JdotQdot,
            [q, q_dot, NONE, NONE],
            2,
            n,
            out,
            out_len,
            NONE,
            0.0,
        )
    }
}

/// The joint-space inertia `M(q)` (n × n, row-major) into `out` (`n²` doubles).
///
/// # Safety
///
/// As [`hri_arm_tool_position`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_mass_matrix(
    handle: u64,
    q: *const f64,
    n: usize,
    out: *mut f64,
    out_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        call(
            handle,
            Function::MassMatrix,
            [q, NONE, NONE, NONE],
            1,
            n,
            out,
            out_len,
            NONE,
            0.0,
        )
    }
}

/// The nonlinear effects `C(q, q̇) q̇ + G(q)` into `out` (`n` doubles).
///
/// # Safety
///
/// As [`hri_arm_jdot_qdot`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_nle(
    handle: u64,
    q: *const f64,
    q_dot: *const f64,
    n: usize,
    out: *mut f64,
    out_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        call(
            handle,
            Function::Nle,
            [q, q_dot, NONE, NONE],
            2,
            n,
            out,
            out_len,
            NONE,
            0.0,
        )
    }
}

/// The gravity torques `G(q)` into `out` (`n` doubles).
///
/// # Safety
///
/// As [`hri_arm_tool_position`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_gravity(
    handle: u64,
    q: *const f64,
    n: usize,
    out: *mut f64,
    out_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        call(
            handle,
            Function::Gravity,
            [q, NONE, NONE, NONE],
            1,
            n,
            out,
            out_len,
            NONE,
            0.0,
        )
    }
}

/// Forward dynamics `q̈ = M⁻¹(τ − C q̇ − G)` (ABA) into `out` (`n` doubles).
///
/// # Safety
///
/// `q`, `q_dot`, `tau`: `n` doubles; `out`: `out_len` writable doubles.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn hri_arm_aba(
    handle: u64,
    q: *const f64,
    q_dot: *const f64,
    tau: *const f64,
    n: usize,
    out: *mut f64,
    out_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        call(
            handle,
            Function::Aba,
            [q, q_dot, tau, NONE],
            3,
            n,
            out,
            out_len,
            NONE,
            0.0,
        )
    }
}

/// The joint torques of the task force `tau_task` (3 doubles, N): `Jᵀτ + (I − JᵀJ̄ᵀ)τ₀` with the
/// arm's posture task, then its drives' torque and torque-rate limits over `period_s` from
/// `previous` (the torques of the last period, `n` doubles; NULL: none) — without gravity —
/// into `out` (`n` doubles).
///
/// # Safety
///
/// `q`, `q_dot`: `n` doubles; `tau_task`: 3; `previous`: NULL or `n`; `out`: `out_len` writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn hri_arm_joint_torques(
    handle: u64,
    q: *const f64,
    q_dot: *const f64,
    n: usize,
    tau_task: *const f64,
    previous: *const f64,
    period_s: f64,
    out: *mut f64,
    out_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        call(
            handle,
            Function::JointTorques,
            [q, q_dot, tau_task, NONE],
            3,
            n,
            out,
            out_len,
            previous,
            period_s,
        )
    }
}

/// The joint accelerations of the arm as the project's plant simulates it, for a closed loop
/// written in C: `q̈ = M̄⁻¹(Jᵀ(τ + f_ext) + (I − JᵀJ̄ᵀ)τ₀ − C̄q̇ − Ḡ)` with the task force
/// `tau_task` (3, N), the external force at the tool `f_ext` (3, N; the human's), the posture
/// task, and gravity removed when the scenario's robot compensates it; into `out` (`n`).
///
/// # Safety
///
/// `q`, `q_dot`: `n` doubles; `tau_task`, `f_ext`: 3; `out`: `out_len` writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn hri_arm_forward_dynamics(
    handle: u64,
    q: *const f64,
    q_dot: *const f64,
    n: usize,
    tau_task: *const f64,
    f_ext: *const f64,
    out: *mut f64,
    out_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        call(
            handle,
            Function::ForwardDynamics,
            [q, q_dot, tau_task, f_ext],
            4,
            n,
            out,
            out_len,
            NONE,
            0.0,
        )
    }
}

/// The scenario's start posture (its inverse kinematics; `n` doubles) into `out`, for an arm
/// made by [`hri_arm_new_from_scenario`] ([`HriStatus::Config`] for a bundled arm's handle).
///
/// # Safety
///
/// `out`: `n` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_start_posture(handle: u64, out: *mut f64, n: usize) -> HriStatus {
    guarded(|| {
        // SAFETY: the handle contract.
        let Some(a) = (unsafe { ARMS.get(handle) }) else {
            return HriStatus::BadHandle;
        };
        if n != a.joints() {
            return HriStatus::WrongLength;
        }
        let Some(start) = a.start() else {
            return HriStatus::Config;
        };
        // SAFETY: `n` writable doubles (the contract).
        match unsafe { output(out, n) } {
            Ok(o) => {
                o.copy_from_slice(start);
                HriStatus::Ok
            }
            Err(s) => s,
        }
    })
}

/// Free the arm; its handle is refused from now on.
#[unsafe(no_mangle)]
pub extern "C" fn hri_arm_destroy(handle: u64) -> HriStatus {
    guarded(|| ARMS.remove(handle))
}
