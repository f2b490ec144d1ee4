//! The C ABI of the scheme (**beyond the paper**), for the real-time control stacks of real arms
//! (libfranka's torque callback, a ros2_control controller's `update`): the cascade of
//! Algorithm 1 behind its watchdog, an arm's model, and the runs of a study, behind opaque
//! handles; the header is `include/hri.h`. Every call translates to the boundary crate
//! `hri_api`, which decides; this crate only checks pointers and maps errors to statuses.
//!
//! # The contract
//!
//! - Every function returns an [`HriStatus`]; none panics across the boundary (each entry
//!   catches an unwind and returns `HRI_STATUS_PANIC`), none aborts on a caller's mistake: a
//!   NULL pointer, a buffer of the wrong length, a non-finite input and a handle that is unknown
//!   or destroyed each have a status.
//! - Handles are numbers, not pointers: a slot of a fixed table and a generation, so that a
//!   destroyed handle is refused (`HRI_STATUS_BAD_HANDLE`) instead of read.
//! - **Threads.** A handle is used by one call at a time: a call that finds its handle in use
//!   by another thread returns `HRI_STATUS_BUSY` at once and touches nothing (no lock, no
//!   wait: a real-time thread is never blocked). Different handles may be used from different
//!   threads freely; destroying a handle in use is refused with `HRI_STATUS_BUSY`.
//! - [`hri_controller_step`] and the arm's functions allocate nothing, take no lock and write
//!   only into the caller's buffers. The step always writes a finite command: the cascade's, or
//!   on a fault the watchdog's safe one, the status naming the fault.
//! - Vectors are `double` arrays with their lengths; matrices are row-major.

#![allow(unsafe_code)] // The boundary: raw pointers from C, each checked before it is read.

mod arm;
mod controller;
mod sensing;
mod study;
mod table;

pub use arm::*;
pub use controller::*;
pub use sensing::*;
pub use study::*;

use hri_api::{Fault, StateError};
use std::ffi::c_char;
use std::panic::{AssertUnwindSafe, catch_unwind};
use table::Table;

/// What a call did. The `HRI_STATUS_FAULT_*` values are the codes of the library's one list of
/// a controller's faults (the same names in Python and in the commands' messages).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HriStatus {
    /// Done.
    Ok = 0,
    /// A required pointer is NULL.
    NullPointer = 1,
    /// A buffer's length does not match (the task's axes, the arm's joints, the state's length).
    WrongLength = 2,
    /// The handle is unknown or was destroyed.
    BadHandle = 3,
    /// A configuration was refused, or a file could not be read; the error buffer holds the
    /// message naming the field (or the file) and the value.
    Config = 4,
    /// An input value is not finite (the arm's functions, a state to restore; the step reports
    /// a sample's as `HRI_STATUS_FAULT_NON_FINITE`).
    NonFinite = 5,
    /// A panic was caught (not expected: every input is checked).
    Panic = 6,
    /// The arm's task Jacobian lost rank here (a singular posture): no operational space.
    Singular = 7,
    /// No free handle: every slot of the table is in use (`HRI_MAX_HANDLES`).
    TooManyHandles = 8,
    /// A finite value out of its range (a period `<= 0`, a count that is not a whole number).
    InvalidValue = 9,
    /// Step: the sample's time is not later than the last accepted one; safe command written.
    FaultNotLater = 10,
    /// Step: too long since the last accepted sample (lost samples); zero force written.
    FaultGap = 11,
    /// Step: a measured signal is not finite; safe command written.
    FaultNonFinite = 12,
    /// Step: a fault of the loops not named below; safe command written.
    FaultController = 13,
    /// Step: the cascade's command was not finite; safe command written.
    FaultNonFiniteCommand = 14,
    /// Step: the inner loop's tracking error reached the barrier `κ_e` (24); safe command.
    FaultBarrierReached = 15,
    /// Step: a signal of the inner loop is not finite; safe command written.
    FaultInnerNonFinite = 16,
    /// Step: the inner loop's weights `Ŵ1` are not finite; safe command written.
    FaultInnerWeights = 17,
    /// Step: the outer loop's damping estimate left the Hurwitz region (28); safe command.
    FaultHurwitzLost = 18,
    /// Step: a signal or state of the outer loop is not finite; safe command written.
    FaultOuterNonFinite = 19,
    /// The handle is in use by another thread's call: nothing was done (no command written).
    Busy = 20,
    /// Step: the pose task's orientation error reached its barrier `κ_o` (24 on the rotation;
    /// beyond the paper); safe command written.
    FaultOrientationBarrierReached = 21,
    /// Not a fault: the controller has no sample whose loops' output it could give (none
    /// stepped yet, the last one faulted, or it was reset or restored); nothing was written.
    NoSample = 22,
}

impl HriStatus {
    /// The status of a controller's fault (its code is the fault's).
    pub fn of_fault(f: Fault) -> Self {
        match f {
            Fault::NotLater => HriStatus::FaultNotLater,
            Fault::Gap => HriStatus::FaultGap,
            Fault::NonFinite => HriStatus::FaultNonFinite,
            Fault::Controller => HriStatus::FaultController,
            Fault::NonFiniteCommand => HriStatus::FaultNonFiniteCommand,
            Fault::BarrierReached => HriStatus::FaultBarrierReached,
            Fault::InnerNonFinite => HriStatus::FaultInnerNonFinite,
            Fault::InnerWeights => HriStatus::FaultInnerWeights,
            Fault::HurwitzLost => HriStatus::FaultHurwitzLost,
            Fault::OuterNonFinite => HriStatus::FaultOuterNonFinite,
            Fault::OrientationBarrierReached => HriStatus::FaultOrientationBarrierReached,
        }
    }
}

/// How many controllers, how many arms, may live at once.
pub const HRI_MAX_HANDLES: usize = 64;

/// The version of the library, `major * 10000 + minor * 100 + patch`.
pub const HRI_VERSION: u32 = 100;

/// The library's version, `major * 10000 + minor * 100 + patch` (`HRI_VERSION` of the header
/// the caller was compiled with may differ from the library's it runs with).
#[unsafe(no_mangle)]
pub extern "C" fn hri_version() -> u32 {
    let v = |s: &str| s.parse::<u32>().unwrap_or(0);
    v(env!("CARGO_PKG_VERSION_MAJOR")) * 10000
        + v(env!("CARGO_PKG_VERSION_MINOR")) * 100
        + v(env!("CARGO_PKG_VERSION_PATCH"))
}

/// Run `f`, a panic becoming `HRI_STATUS_PANIC`.
fn guarded(f: impl FnOnce() -> HriStatus) -> HriStatus {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(HriStatus::Panic)
}

/// `len` doubles at `p`, which must not be NULL.
///
/// # Safety
///
/// `p` must point to `len` readable doubles (the contract of every function here).
unsafe fn input<'a>(p: *const f64, len: usize) -> Result<&'a [f64], HriStatus> {
    if p.is_null() {
        return Err(HriStatus::NullPointer);
    }
    // SAFETY: the caller's contract: `len` doubles at a non-NULL `p`.
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

/// `len` writable doubles at `p`, which must not be NULL.
///
/// # Safety
///
/// `p` must point to `len` writable doubles.
unsafe fn output<'a>(p: *mut f64, len: usize) -> Result<&'a mut [f64], HriStatus> {
    if p.is_null() {
        return Err(HriStatus::NullPointer);
    }
    // SAFETY: the caller's contract: `len` writable doubles at a non-NULL `p`.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, len) })
}

/// Where a scenario comes from at the boundary: its text, or the path of its file.
#[derive(Debug, Clone, Copy)]
enum Source {
    Text,
    File,
}

/// The scenario at `p`, a NUL-terminated text or path as `source` says; `None` for NULL.
///
/// # Safety
///
/// `p` NULL or NUL-terminated.
unsafe fn scenario_at(
    p: *const c_char,
    source: Source,
) -> Option<Result<hri_api::Scenario, hri_api::ApiError>> {
    if p.is_null() {
        return None;
    }
    // SAFETY: NUL-terminated (the contract).
    let s = unsafe { std::ffi::CStr::from_ptr(p) };
    Some(match source {
        Source::Text => match s.to_str() {
            Ok(t) => hri_api::Scenario::from_toml(t),
            Err(e) => Err(hri_api::ApiError::invalid(
                "scenario_toml",
                format!("the scenario text is not UTF-8: {e}"),
            )),
        },
        Source::File => hri_api::Scenario::from_file(std::path::Path::new(&*s.to_string_lossy())),
    })
}

/// A NUL-terminated string as UTF-8 (lossy), or NULL.
///
/// # Safety
///
/// `p` NULL or NUL-terminated.
unsafe fn text(p: *const c_char) -> Option<String> {
    // SAFETY: NUL-terminated (the contract).
    (!p.is_null()).then(|| {
        unsafe { std::ffi::CStr::from_ptr(p) }
            .to_string_lossy()
            .into_owned()
    })
}

/// Write `message` into the caller's buffer, cut on a character boundary to fit and always
/// NUL-terminated; nothing when the buffer is NULL or empty.
///
/// # Safety
///
/// `buf` must point to `len` writable bytes, or be NULL.
unsafe fn write_message(buf: *mut c_char, len: usize, message: &str) {
    if buf.is_null() || len == 0 {
        return;
    }
    let mut n = message.len().min(len - 1);
    while !message.is_char_boundary(n) {
        n -= 1;
    }
    // SAFETY: `len` writable bytes at `buf`; `n < len`.
    unsafe {
        std::ptr::copy_nonoverlapping(message.as_ptr().cast::<c_char>(), buf, n);
        *buf.add(n) = 0;
    }
}

/// The status of a refused configuration, its message (the whole chain) written into `err`.
///
/// # Safety
///
/// `err` NULL or `err_len` writable bytes.
unsafe fn refused(e: &hri_api::ApiError, err: *mut c_char, err_len: usize) -> HriStatus {
    // SAFETY: the contract on `err`.
    unsafe { write_message(err, err_len, &hri_api::chain(e)) };
    match e {
        hri_api::ApiError::Shape { .. } => HriStatus::WrongLength,
        hri_api::ApiError::NonFinite { .. } => HriStatus::NonFinite,
        _ => HriStatus::Config,
    }
}

/// `ok` of a made value, or its refusal's status with the message in `err`.
///
/// # Safety
///
/// `err` NULL or `err_len` writable bytes.
unsafe fn deliver<T>(
    made: Result<T, hri_api::ApiError>,
    err: *mut c_char,
    err_len: usize,
    ok: impl FnOnce(T) -> HriStatus,
) -> HriStatus {
    match made {
        Ok(v) => ok(v),
        // SAFETY: the contract on `err`.
        Err(e) => unsafe { refused(&e, err, err_len) },
    }
}

/// Keep `object` in `table` and write its handle into `out`, or say why not into `err`.
///
/// # Safety
///
/// `out` a writable `uint64_t`; `err` NULL or `err_len` writable bytes.
unsafe fn keep<T>(
    table: &Table<T>,
    object: T,
    out: *mut u64,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    match table.insert(Box::new(object)) {
        Ok(h) => {
            // SAFETY: writable (the contract).
            unsafe { *out = h };
            HriStatus::Ok
        }
        Err(s) => {
            let m =
                format!("all {HRI_MAX_HANDLES} handles of this kind are in use: destroy one first");
            // SAFETY: the contract on `err`.
            unsafe { write_message(err, err_len, &m) };
            s
        }
    }
}

/// The status of a state that could not be restored.
fn state_status(e: StateError) -> HriStatus {
    match e {
        StateError::Length { .. } => HriStatus::WrongLength,
        StateError::NonFinite { .. } => HriStatus::NonFinite,
        _ => HriStatus::InvalidValue,
    }
}

/// Panics inside, and returns `HRI_STATUS_PANIC`: for an integrator to check that a panic
/// stays on the library's side of the boundary in their build (a build with `panic = "abort"`
/// would abort instead; this library's is `unwind`).
#[unsafe(no_mangle)]
pub extern "C" fn hri_selftest_panic() -> HriStatus {
    guarded(|| panic!("hri_selftest_panic: a panic caught at the boundary"))
}
