//! The controller through the C ABI: the supervised cascade of a scenario, 2, 3 or 6 axes
//! ([`hri_api::Supervised`]).

use crate::Source;
use crate::table::{CONTROLLER_TAG, Table};
use crate::{HriStatus, guarded, input, keep, output, scenario_at, state_status};
use hri_api::{ControllerSpec, SampleError, Supervised};
use std::ffi::c_char;

static CONTROLLERS: Table<Supervised> = Table::new(CONTROLLER_TAG);

/// What [`hri_controller_reset`] resets.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HriReset {
    /// A new run of the robot's clock (a second libfranka `control()`, a restarted
    /// ros2_control controller): the watchdog forgets the last sample's time, its held command
    /// and its count of faults; the impedance and the weights learned so far are kept.
    Clock = 0,
    /// Everything: the loops' initial state and a watchdog that has seen no sample, as made.
    All = 1,
}

/// The supervised controller of the scenario at `at` (its text or its file's path, as `source`
/// says), sampled every `rates[0]` s behind a watchdog of `rates[1]` periods, with its start
/// signals (`start_len` doubles at `start`, or NULL): kept with its handle in `out`, or the
/// refusal in `err`.
///
/// # Safety
///
/// `at` NULL or NUL-terminated; `start` NULL or `start_len` doubles; `out` writable; `err`
/// NULL or `err_len` bytes.
#[allow(clippy::too_many_arguments)]
unsafe fn new(
    at: *const c_char,
    source: Source,
    [period_s, max_gap_periods]: [f64; 2],
    start: *const f64,
    start_len: usize,
    out: *mut u64,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    guarded(|| {
        // SAFETY: NULL or NUL-terminated (the contract).
        let (Some(scenario), false) = (unsafe { scenario_at(at, source) }, out.is_null()) else {
            return HriStatus::NullPointer;
        };
        // SAFETY: `start_len` doubles at a non-NULL `start` (the contract).
        let start =
            (!start.is_null()).then(|| unsafe { std::slice::from_raw_parts(start, start_len) });
        let made = scenario.and_then(|s| {
            let mut spec: ControllerSpec = s.controller_spec();
            if let Some(v) = start {
                spec = spec.with_start(v)?;
            }
            Supervised::new(spec, period_s, max_gap_periods)
        });
        // SAFETY: the contract on `out` and `err`.
        unsafe {
            crate::deliver(made, err, err_len, |c| {
                keep(&CONTROLLERS, c, out, err, err_len)
            })
        }
    })
}

/// A controller from the text of a scenario file (planar: 2 axes; an arm's: 3): its loops,
/// sampled every `period_s`, behind a watchdog that calls more than `max_gap_periods` (> 1)
/// periods between accepted samples a gap. `start` (`6 · axes` values: `x, x_dot, x_d,
/// x_d_dot, x_d_ddot, f_h` at `t = 0`, or NULL) is needed by a `fixed_at_start` outer loop
/// only. On `HRI_STATUS_CONFIG` the message, naming the field and the value, is written into
/// `err` (`err_len` bytes, NUL-terminated, cut on a character boundary; `err` may be NULL).
///
/// # Safety
///
/// `scenario_toml` must be a NUL-terminated string; `start` NULL or `start_len` doubles;
/// `out` a writable `uint64_t`; `err` NULL or `err_len` writable bytes.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn hri_controller_new(
    scenario_toml: *const c_char,
    period_s: f64,
    max_gap_periods: f64,
    start: *const f64,
    start_len: usize,
    out: *mut u64,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        new(
            scenario_toml,
            Source::Text,
            [period_s, max_gap_periods],
            start,
            start_len,
            out,
            err,
            err_len,
        )
    }
}

/// [`hri_controller_new`] of a scenario file (its path, NUL-terminated): a regular file of at
/// most 16 MiB; one that cannot be read is `HRI_STATUS_CONFIG` with the path and the reason
/// in `err`.
///
/// # Safety
///
/// As [`hri_controller_new`], with `path` a NUL-terminated string.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn hri_controller_new_from_file(
    path: *const c_char,
    period_s: f64,
    max_gap_periods: f64,
    start: *const f64,
    start_len: usize,
    out: *mut u64,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe {
        new(
            path,
            Source::File,
            [period_s, max_gap_periods],
            start,
            start_len,
            out,
            err,
            err_len,
        )
    }
}

/// `value` of the controller of `handle` into `out`.
///
/// # Safety
///
/// `out` NULL or a writable `size_t`.
unsafe fn query(
    handle: u64,
    out: *mut usize,
    value: impl FnOnce(&Supervised) -> usize,
) -> HriStatus {
    guarded(|| {
        if out.is_null() {
            return HriStatus::NullPointer;
        }
        CONTROLLERS.with(handle, |c| {
            // SAFETY: writable (the contract).
            unsafe { *out = value(c) };
            HriStatus::Ok
        })
    })
}

/// The controller's task dimension (2, 3 or 6) into `out`.
///
/// # Safety
///
/// `out` must be a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_controller_task_dim(handle: u64, out: *mut usize) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe { query(handle, out, Supervised::task_dim) }
}

/// One sample at time `t` (s): the measured `x` (m), `x_dot` (m/s), the plan `x_d`, `x_d_dot`,
/// `x_d_ddot` and the measured force `f_h` (N), each `dim` doubles (the task's axes, base
/// frame); the task-space command (N) into `tau_out` (`dim` doubles). Allocation-free, no lock.
/// Whenever the pointers and `dim` are right, `tau_out` holds a finite command: the cascade's
/// (`HRI_STATUS_OK`) or the watchdog's safe one (an `HRI_STATUS_FAULT_*` naming why); a handle
/// in use by another thread is `HRI_STATUS_BUSY` and nothing is written.
///
/// The loops integrate over the interval measured since the last accepted sample's `t` (the
/// period `period_s` of [`hri_controller_new`] for the first sample after creation or a
/// reset, and for an interval within 1e-9 of it): a loop at another rate, or one that lost a
/// sample, integrates the time that passed. Pass the robot's own time stamps. An interval
/// over `max_gap_periods` periods is a gap (`HRI_STATUS_FAULT_GAP`).
///
/// # Safety
///
/// Each pointer must point to `dim` doubles (`tau_out` writable).
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn hri_controller_step(
    handle: u64,
    t: f64,
    x: *const f64,
    x_dot: *const f64,
    x_d: *const f64,
    x_d_dot: *const f64,
    x_d_ddot: *const f64,
    f_h: *const f64,
    dim: usize,
    tau_out: *mut f64,
) -> HriStatus {
    guarded(|| {
        CONTROLLERS.with(handle, |c| {
            if dim != c.task_dim() {
                return HriStatus::WrongLength;
            }
            // SAFETY: `dim` doubles at each pointer (the contract); NULL is refused.
            let read = |p| unsafe { input(p, dim) };
            let v = match (
                read(x),
                read(x_dot),
                read(x_d),
                read(x_d_dot),
                read(x_d_ddot),
                read(f_h),
            ) {
                (Ok(a), Ok(b), Ok(c), Ok(d), Ok(e), Ok(f)) => [a, b, c, d, e, f],
                _ => return HriStatus::NullPointer,
            };
            // SAFETY: `dim` writable doubles (the contract).
            let tau = match unsafe { output(tau_out, dim) } {
                Ok(t) => t,
                Err(s) => return s,
            };
            match c.step(t, v, tau) {
                Ok(()) => HriStatus::Ok,
                Err(SampleError::Faulted(f)) => HriStatus::of_fault(f.fault),
                Err(SampleError::Shape { .. }) => HriStatus::WrongLength,
            }
        })
    })
}

/// The pose task's coordinates of the tool (beyond the paper) into `out` (6 doubles): the
/// position `position` (3 doubles, m) and the rotation `rotation` (9 doubles, row-major: the
/// tool's axes in the base frame, e.g. the upper-left block of libfranka's column-major
/// `O_T_EE` read by rows) as `[p; log(R R_cᵀ)]`, `R_c` the scenario's chart centre: what a
/// six-axis `hri_controller_step` takes as `x` (and `x_d`); `x_dot` is `[v; ω]`, the angular
/// velocity in the base frame. Allocation-free on success. `HRI_STATUS_NON_FINITE` for a
/// non-finite input, `HRI_STATUS_INVALID_VALUE` for a matrix that is not a rotation (within
/// `1e-6` of orthonormal, determinant +1) or a controller that is not a pose task's.
///
/// # Safety
///
/// `position` 3 and `rotation` 9 readable doubles, `out` 6 writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_controller_pose_coordinates(
    handle: u64,
    position: *const f64,
    rotation: *const f64,
    out: *mut f64,
) -> HriStatus {
    guarded(|| {
        CONTROLLERS.with(handle, |c| {
            // SAFETY: 3 and 9 readable doubles, 6 writable ones (the contract); NULL refused.
            let (p, r, o) =
                match unsafe { (input(position, 3), input(rotation, 9), output(out, 6)) } {
                    (Ok(p), Ok(r), Ok(o)) => (p, r, o),
                    _ => return HriStatus::NullPointer,
                };
            if !p.iter().chain(r).all(|v| v.is_finite()) {
                return HriStatus::NonFinite;
            }
            match c.spec().pose_coordinates(p, r) {
                Ok(x) => {
                    o.copy_from_slice(&x);
                    HriStatus::Ok
                }
                Err(_) => HriStatus::InvalidValue,
            }
        })
    })
}

/// What the outer loop gave at the last sample (beyond the paper's interface, for a driver
/// that records it): its time (s) into `t_s`, and, `dim` doubles each (the task's axes), the
/// reference trajectory `x_m` (m; on a pose task's rotational rows the reference orientation
/// in the scenario's chart, rad), the damping `B_r` and the stiffness `K_r` in use (per kg of
/// `M_r`; per kg·m² on rotational rows). Any of `x_m`, `b_r`, `k_r` may be NULL (not written).
/// `HRI_STATUS_NO_SAMPLE`, nothing written, before the first sample, after one that faulted (its
/// command was the watchdog's), a reset or a restore. Allocation-free, no lock.
///
/// # Safety
///
/// `t_s` a writable double; each of `x_m`, `b_r`, `k_r` NULL or `dim` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_controller_adapted(
    handle: u64,
    t_s: *mut f64,
    x_m: *mut f64,
    b_r: *mut f64,
    k_r: *mut f64,
    dim: usize,
) -> HriStatus {
    guarded(|| {
        CONTROLLERS.with(handle, |c| {
            if t_s.is_null() {
                return HriStatus::NullPointer;
            }
            if dim != c.task_dim() {
                return HriStatus::WrongLength;
            }
            let Some(a) = c.adapted() else {
                return HriStatus::NoSample;
            };
            for (p, v) in [(x_m, a.x_m), (b_r, a.b_r), (k_r, a.k_r)] {
                if !p.is_null() {
                    // SAFETY: `dim` writable doubles at a non-NULL pointer (the contract).
                    match unsafe { output(p, dim) } {
                        Ok(o) => o.copy_from_slice(v),
                        Err(s) => return s,
                    }
                }
            }
            // SAFETY: a writable double (the contract), not NULL (checked).
            unsafe { *t_s = a.t_s };
            HriStatus::Ok
        })
    })
}

/// Reset the controller: its clock only (`HRI_RESET_CLOCK`, when the robot's control run
/// restarts its time at 0), or everything (`HRI_RESET_ALL`). Allocation-free for `Clock`.
#[unsafe(no_mangle)]
pub extern "C" fn hri_controller_reset(handle: u64, what: HriReset) -> HriStatus {
    guarded(|| {
        CONTROLLERS.with(handle, |c| {
            match what {
                HriReset::Clock => c.restart_clock(),
                HriReset::All => c.reset(),
            }
            HriStatus::Ok
        })
    })
}

/// The length of the controller's state (doubles), for [`hri_controller_save`].
///
/// # Safety
///
/// `out` must be a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_controller_state_len(handle: u64, out: *mut usize) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe { query(handle, out, Supervised::state_len) }
}

/// Save the controller's whole state (the cascade's and the watchdog's memory) into `buf`
/// (`len` = [`hri_controller_state_len`] doubles). Allocation-free.
///
/// # Safety
///
/// `buf` must point to `len` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_controller_save(handle: u64, buf: *mut f64, len: usize) -> HriStatus {
    guarded(|| {
        CONTROLLERS.with(handle, |c| {
            if len != c.state_len() {
                return HriStatus::WrongLength;
            }
            // SAFETY: `len` writable doubles (the contract).
            match unsafe { output(buf, len) } {
                Ok(out) => c
                    .save(out)
                    .map_or_else(crate::state_status, |()| HriStatus::Ok),
                Err(s) => s,
            }
        })
    })
}

/// Restore a state [`hri_controller_save`] wrote (lengths and values checked: nothing changes
/// unless it is `HRI_STATUS_OK`; a non-finite value is `HRI_STATUS_NON_FINITE`, a fault count
/// that is not a whole number `HRI_STATUS_INVALID_VALUE`). Allocation-free.
///
/// # Safety
///
/// `buf` must point to `len` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_controller_restore(
    handle: u64,
    buf: *const f64,
    len: usize,
) -> HriStatus {
    guarded(|| {
        CONTROLLERS.with(handle, |c| {
            if len != c.state_len() {
                return HriStatus::WrongLength;
            }
            // SAFETY: `len` doubles (the contract).
            match unsafe { input(buf, len) } {
                Ok(from) => c
                    .restore(from)
                    .map_or_else(state_status, |()| HriStatus::Ok),
                Err(s) => s,
            }
        })
    })
}

/// Free the controller; its handle is refused from now on (`HRI_STATUS_BUSY` while another
/// thread's call uses it).
#[unsafe(no_mangle)]
pub extern "C" fn hri_controller_destroy(handle: u64) -> HriStatus {
    guarded(|| CONTROLLERS.remove(handle))
}
