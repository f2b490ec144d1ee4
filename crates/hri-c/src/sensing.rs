//! The human's force as a robot measures it, through the C ABI ([`hri_api::ForceSensor`],
//! [`hri_api::ForceObserver`]; beyond the paper): a wrist force/torque sensor's pipeline and
//! an arm's generalised-momentum observer, stepped into caller-owned buffers, allocation-free,
//! their state saved and restored as flat doubles.

use crate::arm::ARMS;
use crate::table::{OBSERVER_TAG, SENSOR_TAG, Table};
use crate::{HriStatus, guarded, input, keep, output, text};
use hri_api::{ApiError, ArmError, ForceObserver, ForceSensor, ObserverConfig, SensingError};
use std::ffi::{c_char, c_int};

static SENSORS: Table<ForceSensor> = Table::new(SENSOR_TAG);
static OBSERVERS: Table<ForceObserver> = Table::new(OBSERVER_TAG);

/// The status of a sensing step's refusal.
fn status(e: SensingError) -> HriStatus {
    match e {
        SensingError::Arg(ArmError::Shape { .. }) => HriStatus::WrongLength,
        SensingError::Arg(ArmError::NonFinite { .. }) => HriStatus::NonFinite,
        SensingError::Sensor(_) => HriStatus::NonFinite,
        SensingError::Observer(hri_api::ObserverFault::NonFinite { .. }) => HriStatus::NonFinite,
        _ => HriStatus::InvalidValue,
    }
}

/// The status of a state that could not be restored.
fn state_status(e: &ApiError) -> HriStatus {
    match e {
        ApiError::Value(v) => match v.problem {
            hri_api::Problem::Length { .. } => HriStatus::WrongLength,
            hri_api::Problem::NonFinite(_) => HriStatus::NonFinite,
            _ => HriStatus::InvalidValue,
        },
        _ => HriStatus::InvalidValue,
    }
}

/// `flag` as 0 or 1 into `p`, unless it is NULL (an output the caller may leave out).
///
/// # Safety
///
/// `p` NULL or a writable `int`.
unsafe fn set_flag(p: *mut c_int, flag: bool) {
    if !p.is_null() {
        // SAFETY: writable (the contract).
        unsafe { *p = c_int::from(flag) };
    }
}

/// Restore the state of `handle`'s object in `table` from `n` doubles at `values` with `set`.
///
/// # Safety
///
/// `values`: `n` doubles.
unsafe fn restore_in<T>(
    table: &Table<T>,
    handle: u64,
    values: *const f64,
    n: usize,
    set: impl FnOnce(&mut T, &[f64]) -> Result<(), ApiError>,
) -> HriStatus {
    guarded(|| {
        table.with(handle, |x| {
            // SAFETY: `n` doubles (the contract).
            match unsafe { input(values, n) } {
                Ok(v) => set(x, v).map_or_else(|e| state_status(&e), |()| HriStatus::Ok),
                Err(st) => st,
            }
        })
    })
}

/// `reset` on `handle`'s object in `table`.
fn reset_in<T>(table: &Table<T>, handle: u64, reset: impl FnOnce(&mut T)) -> HriStatus {
    guarded(|| {
        table.with(handle, |x| {
            reset(x);
            HriStatus::Ok
        })
    })
}

/// A wrist force/torque sensor's pipeline from a TOML table of `hri_sensing::WrenchSensorConfig`'s
/// fields (`rate_hz`, `bias = { kind = "zero_at", t_s }` or `{ kind = "given", wrench_n_nm }`,
/// `tool_mass_kg`, `tool_com_m`, `tool_point_m`, `gravity_m_s2`, `cutoff_hz`, `dead_band_n`,
/// `dead_band_n_m`); its handle into `out`.
///
/// # Safety
///
/// `config_toml` NUL-terminated, `out` a writable `uint64_t`, `err` NULL or `err_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_sensor_new(
    config_toml: *const c_char,
    out: *mut u64,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    guarded(|| {
        // SAFETY: NUL-terminated (the contract).
        let Some(config) = (unsafe { text(config_toml) }) else {
            return HriStatus::NullPointer;
        };
        if out.is_null() {
            return HriStatus::NullPointer;
        }
        let made = ForceSensor::from_toml(&config);
        // SAFETY: the contract.
        unsafe { crate::deliver(made, err, err_len, |s| keep(&SENSORS, s, out, err, err_len)) }
    })
}

/// One sample at `t` (s): the raw `reading` (6 doubles: force N, torque N·m, sensor frame) with
/// the sensor at `rotation` (9 doubles, row-major: its axes in the base frame) into `wrench_out`
/// (6: the human's force and torque at the tool point, base frame); `zeroed` (NULL or an `int`)
/// is 1 once the bias is known (before a `zero_at` moment the wrench is zero).
/// `HRI_STATUS_NON_FINITE` for a reading that is not finite, `HRI_STATUS_INVALID_VALUE` for a
/// matrix that is not a rotation; the state is left as it was.
///
/// # Safety
///
/// `reading` 6 doubles, `rotation` 9, `wrench_out` 6 writable, `zeroed` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_sensor_step(
    handle: u64,
    t: f64,
    reading: *const f64,
    rotation: *const f64,
    wrench_out: *mut f64,
    zeroed: *mut c_int,
) -> HriStatus {
    guarded(|| {
        SENSORS.with(handle, |s| {
            // SAFETY: 6, 9 and 6 doubles (the contract).
            let (r, rot, out) =
                match unsafe { (input(reading, 6), input(rotation, 9), output(wrench_out, 6)) } {
                    (Ok(r), Ok(rot), Ok(out)) => (r, rot, out),
                    _ => return HriStatus::NullPointer,
                };
            match s.step(t, r, rot, out) {
                Ok(z) => {
                    // SAFETY: NULL or writable (the contract).
                    unsafe { set_flag(zeroed, z) };
                    HriStatus::Ok
                }
                Err(e) => status(e),
            }
        })
    })
}

/// The sensor's state into `out` (`n` must be 14: `[b, bias (6), f, filtered (6)]`).
///
/// # Safety
///
/// `out`: `n` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_sensor_state(handle: u64, out: *mut f64, n: usize) -> HriStatus {
    guarded(|| {
        SENSORS.with(handle, |s| {
            if n != 14 {
                return HriStatus::WrongLength;
            }
            // SAFETY: `n` writable doubles (the contract).
            match unsafe { output(out, n) } {
                Ok(o) => {
                    o.copy_from_slice(&s.state());
                    HriStatus::Ok
                }
                Err(st) => st,
            }
        })
    })
}

/// Restore what [`hri_sensor_state`] wrote (`n` = 14).
///
/// # Safety
///
/// `values`: `n` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_sensor_set_state(
    handle: u64,
    values: *const f64,
    n: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe { restore_in(&SENSORS, handle, values, n, |x, v| x.set_state(v)) }
}

/// Back to the state before the first sample.
#[unsafe(no_mangle)]
pub extern "C" fn hri_sensor_reset(handle: u64) -> HriStatus {
    reset_in(&SENSORS, handle, |x| x.reset())
}

/// Destroy a sensor.
#[unsafe(no_mangle)]
pub extern "C" fn hri_sensor_destroy(handle: u64) -> HriStatus {
    guarded(|| SENSORS.remove(handle))
}

/// The momentum observer of the arm `arm` (its description with gravity: `tau` are the
/// joints' total torques as a robot's torque sensors read them, a Panda's `tau_J`) from a TOML
/// table of `gain_per_s` (`K_O`, 1/s), `pinv_damping_m`, `singular_below` and
/// `torque_quadrature` (`"trapezoid"`, the default, or `"held"`); its handle into `out`.
///
/// # Safety
///
/// `config_toml` NUL-terminated, `out` a writable `uint64_t`, `err` NULL or `err_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_observer_new(
    arm: u64,
    config_toml: *const c_char,
    out: *mut u64,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    guarded(|| {
        // SAFETY: NUL-terminated (the contract).
        let Some(config) = (unsafe { text(config_toml) }) else {
            return HriStatus::NullPointer;
        };
        if out.is_null() {
            return HriStatus::NullPointer;
        }
        ARMS.with(arm, |a| {
            let made = hri_api::toml::from_str::<ObserverConfig>(&config)
                .map_err(ApiError::config)
                .and_then(|c| ForceObserver::new(a, &c));
            // SAFETY: the contract.
            unsafe {
                crate::deliver(made, err, err_len, |o| {
                    keep(&OBSERVERS, o, out, err, err_len)
                })
            }
        })
    })
}

/// One sample at `t` (s) with the joints at `q`, `q_dot` and their torques `tau` (`n` doubles
/// each, the arm's joints): the external joint torques' estimate `r` into `r_out` (`n`).
/// `HRI_STATUS_INVALID_VALUE` for a time not after the last sample's; the state is left as it
/// was on any refusal.
///
/// # Safety
///
/// `q`, `q_dot`, `tau`: `n` doubles; `r_out`: `n` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_observer_step(
    handle: u64,
    t: f64,
    q: *const f64,
    q_dot: *const f64,
    tau: *const f64,
    n: usize,
    r_out: *mut f64,
) -> HriStatus {
    guarded(|| {
        OBSERVERS.with(handle, |o| {
            if n != o.joints() {
                return HriStatus::WrongLength;
            }
            // SAFETY: `n` doubles each (the contract).
            let ins = unsafe {
                (
                    input(q, n),
                    input(q_dot, n),
                    input(tau, n),
                    output(r_out, n),
                )
            };
            let (Ok(q), Ok(qd), Ok(tau), Ok(r)) = ins else {
                return HriStatus::NullPointer;
            };
            o.step(t, q, qd, tau, r)
                .map_or_else(status, |()| HriStatus::Ok)
        })
    })
}

/// The force (`out_len` 3: at the tool point) or the wrench (`out_len` 6: force, then torque
/// about the tool point, base frame) the torques `r` stand for at `q` (`n` doubles each) into
/// `out`; `singular` (NULL or an `int`) is 1, and the force zero, where the Jacobian is too
/// near a singularity.
///
/// # Safety
///
/// `q`, `r`: `n` doubles; `out`: `out_len` writable; `singular` NULL or writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn hri_observer_wrench(
    handle: u64,
    q: *const f64,
    r: *const f64,
    n: usize,
    out: *mut f64,
    out_len: usize,
    singular: *mut c_int,
) -> HriStatus {
    guarded(|| {
        OBSERVERS.with(handle, |o| {
            if n != o.joints() {
                return HriStatus::WrongLength;
            }
            // SAFETY: `n`, `n` and `out_len` doubles (the contract).
            let ins = unsafe { (input(q, n), input(r, n), output(out, out_len)) };
            let (Ok(q), Ok(r), Ok(out)) = ins else {
                return HriStatus::NullPointer;
            };
            match o.wrench(q, r, out) {
                Ok(s) => {
                    // SAFETY: NULL or writable (the contract).
                    unsafe { set_flag(singular, s) };
                    HriStatus::Ok
                }
                Err(e) => status(e),
            }
        })
    })
}

/// The observer's state's length (`3 n + 2`) into `out`.
///
/// # Safety
///
/// `out` a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_observer_state_len(handle: u64, out: *mut usize) -> HriStatus {
    guarded(|| {
        if out.is_null() {
            return HriStatus::NullPointer;
        }
        OBSERVERS.with(handle, |o| {
            // SAFETY: writable (the contract).
            unsafe { *out = o.state_len() };
            HriStatus::Ok
        })
    })
}

/// The observer's state into `out` (`n` = [`hri_observer_state_len`]).
///
/// # Safety
///
/// `out`: `n` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_observer_state(handle: u64, out: *mut f64, n: usize) -> HriStatus {
    guarded(|| {
        OBSERVERS.with(handle, |o| {
            // SAFETY: `n` writable doubles (the contract).
            match unsafe { output(out, n) } {
                Ok(v) => o.state(v).map_or_else(status, |()| HriStatus::Ok),
                Err(st) => st,
            }
        })
    })
}

/// Restore what [`hri_observer_state`] wrote.
///
/// # Safety
///
/// `values`: `n` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_observer_set_state(
    handle: u64,
    values: *const f64,
    n: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe { restore_in(&OBSERVERS, handle, values, n, |x, v| x.set_state(v)) }
}

/// Back to the state before the first sample.
#[unsafe(no_mangle)]
pub extern "C" fn hri_observer_reset(handle: u64) -> HriStatus {
    reset_in(&OBSERVERS, handle, |x| x.reset())
}

/// Destroy an observer.
#[unsafe(no_mangle)]
pub extern "C" fn hri_observer_destroy(handle: u64) -> HriStatus {
    guarded(|| OBSERVERS.remove(handle))
}
