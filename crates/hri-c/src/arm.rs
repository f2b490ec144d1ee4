//! The arm's model through the C ABI ([`hri_api::Arm`]): a bundled arm, a URDF file or an arm
//! scenario's (any URDF of 3 to 7 joints), its dynamics and the tool point's kinematics, the
//! plant's forward dynamics, and the joint torques of a task command with the null-space
//! posture task and the drives' limits — all into caller-owned buffers, allocation-free.

use crate::table::{ARM_TAG, Table};
use crate::{HriStatus, guarded, input, keep, output, text};
use hri_api::{Arm, ArmError, JointTorquesOut, Scenario};
use std::ffi::c_char;

pub(crate) static ARMS: Table<Arm> = Table::new(ARM_TAG);

/// The status of an arm function's refusal.
fn status(e: ArmError) -> HriStatus {
    match e {
        ArmError::Shape { .. } => HriStatus::WrongLength,
        ArmError::NonFinite { .. } => HriStatus::NonFinite,
        ArmError::Singular { .. } => HriStatus::Singular,
        _ => HriStatus::InvalidValue,
    }
}

/// Keep a made arm, or write why not.
///
/// # Safety
///
/// `out` writable; `err` NULL or `err_len` writable bytes.
unsafe fn kept(
    made: Result<Arm, hri_api::ApiError>,
    out: *mut u64,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    // SAFETY: the contract.
    unsafe { crate::deliver(made, err, err_len, |a| keep(&ARMS, a, out, err, err_len)) }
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
        // SAFETY: NUL-terminated (the contract).
        let Some(name) = (unsafe { text(name) }) else {
            return HriStatus::NullPointer;
        };
        if out.is_null() {
            return HriStatus::NullPointer;
        }
        // SAFETY: the contract.
        unsafe { kept(Arm::bundled(&name), out, err, err_len) }
    })
}

/// The arm of an arm scenario file's text (a bundled arm or a URDF file, with its posture task,
/// drive limits, gravity compensation and start posture); a relative `robot.urdf` is taken
/// relative to `dir` (NULL: the working directory).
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
        // SAFETY: NUL-terminated (the contract).
        let Some(toml) = (unsafe { text(scenario_toml) }) else {
            return HriStatus::NullPointer;
        };
        if out.is_null() {
            return HriStatus::NullPointer;
        }
        // SAFETY: NULL or NUL-terminated (the contract).
        let made = match unsafe { text(dir) } {
            Some(d) => Scenario::from_toml_in(&toml, std::path::Path::new(&d)),
            None => Scenario::from_toml(&toml),
        }
        .and_then(|s| s.arm());
        // SAFETY: the contract.
        unsafe { kept(made, out, err, err_len) }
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
        // SAFETY: NUL-terminated (the contract).
        let (Some(path), Some(end)) = (unsafe { text(path) }, unsafe { text(end_link) }) else {
            return HriStatus::NullPointer;
        };
        if out.is_null() {
            return HriStatus::NullPointer;
        }
        let offset = if tool_offset.is_null() {
            None
        } else {
            // SAFETY: 3 doubles (the contract).
            let t = unsafe { std::slice::from_raw_parts(tool_offset, 3) };
            Some([t[0], t[1], t[2]])
        };
        let made = Arm::from_urdf(path.into(), end, offset, None);
        // SAFETY: the contract.
        unsafe { kept(made, out, err, err_len) }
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
        ARMS.with(handle, |a| {
            // SAFETY: writable.
            unsafe { *out = a.joints() };
            HriStatus::Ok
        })
    })
}

/// The inputs of an arm function as slices: each pointer with its length (`n` checked against
/// the arm's joints first, so that no slice is made of a wrong length).
///
/// # Safety
///
/// Each pointer NULL or pointing to its length of doubles; `out` to `out_len` writable.
unsafe fn with_args(
    handle: u64,
    n: usize,
    inputs: &[(*const f64, Option<usize>)],
    out: *mut f64,
    out_len: usize,
    f: impl FnOnce(&mut Arm, [&[f64]; 4], &mut [f64]) -> Result<(), ArmError>,
) -> HriStatus {
    guarded(|| {
        ARMS.with(handle, |a| {
            if n != a.joints() {
                return HriStatus::WrongLength;
            }
            let mut args: [&[f64]; 4] = [&[]; 4];
            for (k, &(p, task)) in inputs.iter().enumerate() {
                // SAFETY: `n` (a joint vector) or the task's length (3, or a pose task's 6)
                // doubles (the contract).
                match unsafe { input(p, task.unwrap_or(n)) } {
                    Ok(s) => args[k] = s,
                    Err(s) => return s,
                }
            }
            // SAFETY: `out_len` writable doubles (the contract).
            match unsafe { output(out, out_len) } {
                Ok(o) => f(a, args, o).map_or_else(status, |()| HriStatus::Ok),
                Err(s) => s,
            }
        })
    })
}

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
        with_args(handle, n, &[(q, None)], out, out_len, |a, v, o| {
            a.tool_position(v[0], o)
        })
    }
}

/// The tool frame's rotation `R(q)` (3 × 3, row-major: the end link's axes in the base frame)
/// into `out` (9 doubles).
///
/// # Safety
///
/// As [`hri_arm_tool_position`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_tool_rotation(
    handle: u64,
    q: *const f64,
    n: usize,
    out: *mut f64,
    out_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        with_args(handle, n, &[(q, None)], out, out_len, |a, v, o| {
            a.tool_rotation(v[0], o)
        })
    }
}

/// The tool frame's Jacobian (6 × n, row-major: the tool point's velocity rows, then the
/// angular velocity's, both in the base frame) into `out` (`6n` doubles).
///
/// # Safety
///
/// As [`hri_arm_tool_position`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_jacobian6(
    handle: u64,
    q: *const f64,
    n: usize,
    out: *mut f64,
    out_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        with_args(handle, n, &[(q, None)], out, out_len, |a, v, o| {
            a.jacobian6(v[0], o)
        })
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
        with_args(handle, n, &[(q, None)], out, out_len, |a, v, o| {
            a.jacobian(v[0], o)
        })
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
    let ins = [(q, None), (q_dot, None)];
    // SAFETY: forwarded contract.
    unsafe {
        with_args(handle, n, &ins, out, out_len, |a, v, o| {
            a.jacobian_dot_qdot(v[0], v[1], o)
        })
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
        with_args(handle, n, &[(q, None)], out, out_len, |a, v, o| {
            a.mass_matrix(v[0], o)
        })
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
    let ins = [(q, None), (q_dot, None)];
    // SAFETY: forwarded contract.
    unsafe {
        with_args(handle, n, &ins, out, out_len, |a, v, o| {
            a.nle(v[0], v[1], o)
        })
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
        with_args(handle, n, &[(q, None)], out, out_len, |a, v, o| {
            a.gravity(v[0], o)
        })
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
    let ins = [(q, None), (q_dot, None), (tau, None)];
    // SAFETY: forwarded contract.
    unsafe {
        with_args(handle, n, &ins, out, out_len, |a, v, o| {
            a.aba(v[0], v[1], v[2], o)
        })
    }
}

/// The joint torques of the task force `tau_task` (3 doubles, N), as the project's plant
/// applies them: `τ̄ = Jᵀτ + (I − JᵀJ̄ᵀ)τ₀` with the arm's posture task, then its drives'
/// torque and torque-rate limits over `period_s` (> 0). The limits bound the **total** torque
/// each drive delivers: `τ̄` plus `G(q)` when the scenario's robot compensates gravity through
/// the same drives. `previous_total` is the last call's `total_out` (`n` doubles; NULL on the
/// first call: no rate limit). Into `torque_out` (`n`): what to send a robot whose own
/// controller adds `G(q)` (libfranka, a UR's torque interface); into `total_out` (`n`, or
/// NULL): what the drives deliver in total, equal to `torque_out` unless the robot compensates
/// gravity. `out_len` is the length of each output.
///
/// # Safety
///
/// `q`, `q_dot`: `n` doubles; `tau_task`: 3; `previous_total`: NULL or `n`; `torque_out`:
/// `out_len` writable; `total_out`: NULL or `out_len` writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn hri_arm_joint_torques(
    handle: u64,
    q: *const f64,
    q_dot: *const f64,
    n: usize,
    tau_task: *const f64,
    previous_total: *const f64,
    period_s: f64,
    torque_out: *mut f64,
    total_out: *mut f64,
    out_len: usize,
) -> HriStatus {
    let ins = [(q, None), (q_dot, None), (tau_task, Some(3))];
    let outs = (previous_total, period_s, torque_out, total_out, out_len);
    // SAFETY: forwarded contract.
    unsafe { joint_torques(handle, n, ins, outs) }
}

/// [`hri_arm_joint_torques`] of a pose task's wrench `wrench` (6 doubles: the force, N, and
/// the torque about the tool, N·m, base frame; beyond the paper) through the tool frame's
/// 6 × n Jacobian: `τ̄ = J₆ᵀw + (I − J₆ᵀJ̄₆ᵀ)τ₀`, the posture task only where seven joints
/// leave a null space; an arm of fewer than six joints gives `HRI_STATUS_WRONG_LENGTH`.
///
/// # Safety
///
/// As [`hri_arm_joint_torques`], with `wrench` 6 doubles.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn hri_arm_pose_joint_torques(
    handle: u64,
    q: *const f64,
    q_dot: *const f64,
    n: usize,
    wrench: *const f64,
    previous_total: *const f64,
    period_s: f64,
    torque_out: *mut f64,
    total_out: *mut f64,
    out_len: usize,
) -> HriStatus {
    let ins = [(q, None), (q_dot, None), (wrench, Some(6))];
    let outs = (previous_total, period_s, torque_out, total_out, out_len);
    // SAFETY: forwarded contract.
    unsafe { joint_torques(handle, n, ins, outs) }
}

/// What [`joint_torques`] writes, and from what: `previous_total`, `period_s`, `torque_out`,
/// `total_out`, `out_len`.
type TorqueOuts = (*const f64, f64, *mut f64, *mut f64, usize);

/// The joint torques of the task force at `ins[2]` (its length the task's).
///
/// # Safety
///
/// As [`hri_arm_joint_torques`].
unsafe fn joint_torques(
    handle: u64,
    n: usize,
    ins: [(*const f64, Option<usize>); 3],
    (previous_total, period_s, torque_out, total_out, out_len): TorqueOuts,
) -> HriStatus {
    let task = ins[2].1.unwrap_or(3);
    // SAFETY: forwarded contract.
    unsafe {
        with_args(handle, n, &ins, torque_out, out_len, |a, v, torque| {
            let previous =
                (!previous_total.is_null()).then(|| std::slice::from_raw_parts(previous_total, n));
            let mut total = [0.0; hri_api::MAX_JOINTS];
            let mut force = [0.0; 6];
            let total: &mut [f64] = if total_out.is_null() {
                &mut total[..out_len.min(hri_api::MAX_JOINTS)]
            } else {
                std::slice::from_raw_parts_mut(total_out, out_len)
            };
            let out = JointTorquesOut {
                torque,
                total,
                task_force: &mut force[..task],
            };
            a.joint_torques(v[0], v[1], v[2], previous, period_s, out)
                .map(|_| ())
        })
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
    let ins = [
        (q, None),
        (q_dot, None),
        (tau_task, Some(3)),
        (f_ext, Some(3)),
    ];
    // SAFETY: forwarded contract.
    unsafe {
        with_args(handle, n, &ins, out, out_len, |a, v, o| {
            a.forward_dynamics(v[0], v[1], v[2], v[3], o)
        })
    }
}

/// The scenario's start posture (its inverse kinematics; `n` doubles) into `out`, for an arm
/// made by [`hri_arm_new_from_scenario`] (`HRI_STATUS_CONFIG` for an arm without a scenario).
///
/// # Safety
///
/// `out`: `n` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_arm_start_posture(handle: u64, out: *mut f64, n: usize) -> HriStatus {
    guarded(|| {
        ARMS.with(handle, |a| {
            if n != a.joints() {
                return HriStatus::WrongLength;
            }
            let Some(start) = a.start_posture() else {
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
    })
}

/// Free the arm; its handle is refused from now on.
#[unsafe(no_mangle)]
pub extern "C" fn hri_arm_destroy(handle: u64) -> HriStatus {
    guarded(|| ARMS.remove(handle))
}
