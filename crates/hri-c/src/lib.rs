//! The C ABI of the scheme (**beyond the paper**), for the real-time control stacks of real arms
//! (libfranka's torque callback, a ros2_control controller's `update`): the cascade of
//! Algorithm 1 behind its watchdog, and an arm's model, behind opaque handles; the header is
//! `include/hri.h`.
//!
//! # The contract
//!
//! - Every function returns an [`HriStatus`]; none panics across the boundary (each entry
//!   catches an unwind and returns [`HriStatus::Panic`]), none aborts on a caller's mistake: a
//!   NULL pointer, a buffer of the wrong length, a non-finite input and a handle that is unknown
//!   or destroyed each have a status.
//! - Handles are numbers, not pointers: a slot of a fixed table and a generation, so that a
//!   destroyed handle is refused ([`HriStatus::BadHandle`]) instead of read. A handle must not be
//!   used from two threads at once, nor destroyed while another thread uses it.
//! - [`hri_controller_step`] and the arm's functions allocate nothing, take no lock and write
//!   only into the caller's buffers. The step always writes a finite command: the cascade's, or
//!   on a fault the watchdog's safe one, the status naming the fault.
//! - Vectors are `double` arrays with their lengths; matrices are row-major.

#![allow(unsafe_code)] // The boundary: raw pointers from C, each checked before it is read.

use hri_cascade::nalgebra::SVector;
use hri_cascade::{
    Cascade, CascadeFault, ImpedanceConfig, ImpedanceLoop, ImpedanceMode, InnerFault, InnerLoop,
    InnerLoopConfig, OuterFault, OuterSignals, Period, Supervised, SupervisedState, WatchdogConfig,
    WatchdogFault, WatchdogMemory,
};
use hri_config::chain;
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicPtr, AtomicU32, Ordering};

mod arm;
pub use arm::*;

/// What a call did.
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
    /// A configuration was refused; the error buffer holds the message naming the field.
    Config = 4,
    /// An input value is not finite (the arm's functions; the step reports it as
    /// [`HriStatus::FaultNonFinite`]).
    NonFinite = 5,
    /// A panic was caught (not expected: every input is checked).
    Panic = 6,
    /// The arm's task Jacobian lost rank here (a singular posture): no operational space.
    Singular = 7,
    /// No free handle: every slot of the table is in use ([`HRI_MAX_HANDLES`]).
    TooManyHandles = 8,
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
}

/// How many controllers, and how many arms, may live at once.
pub const HRI_MAX_HANDLES: usize = 64;

/// A slot of a handle table: the object and its generation.
struct Slot<T> {
    generation: AtomicU32,
    object: AtomicPtr<T>,
}

/// A fixed table of objects addressed by `(slot, generation)` handles, lock-free.
struct Table<T> {
    slots: [Slot<T>; HRI_MAX_HANDLES],
    /// Set in the handles of this table (keeps a controller's handle from naming an arm).
    tag: u64,
}

impl<T> Table<T> {
    const fn new(tag: u64) -> Self {
        Self {
            slots: [const {
                Slot {
                    generation: AtomicU32::new(1),
                    object: AtomicPtr::new(std::ptr::null_mut()),
                }
            }; HRI_MAX_HANDLES],
            tag,
        }
    }

    /// Keep `object`; its handle.
    fn insert(&self, object: Box<T>) -> Result<u64, HriStatus> {
        let p = Box::into_raw(object);
        for (i, s) in self.slots.iter().enumerate() {
            if s.object
                .compare_exchange(std::ptr::null_mut(), p, Ordering::AcqRel, Ordering::Acquire)
                .is_ok()
            {
                let g = s.generation.load(Ordering::Acquire) as u64;
                return Ok(self.tag | (g << 16) | (i as u64 + 1));
            }
        }
        // SAFETY: `p` came from `Box::into_raw` above and was not stored.
        drop(unsafe { Box::from_raw(p) });
        Err(HriStatus::TooManyHandles)
    }

    fn slot(&self, handle: u64) -> Option<(&Slot<T>, u32)> {
        if handle & TAGS != self.tag {
            return None;
        }
        let i = (handle & 0xffff) as usize;
        let g = ((handle >> 16) & 0xffff_ffff) as u32;
        let s = self.slots.get(i.checked_sub(1)?)?;
        Some((s, g))
    }

    /// The object of `handle`, if it lives.
    ///
    /// # Safety
    ///
    /// The handle must not be used from another thread at the same time (the contract).
    #[allow(clippy::mut_from_ref)] // Objects behind raw pointers: one user per handle (the contract).
    unsafe fn get(&self, handle: u64) -> Option<&mut T> {
        let (s, g) = self.slot(handle)?;
        if s.generation.load(Ordering::Acquire) != g {
            return None;
        }
        let p = s.object.load(Ordering::Acquire);
        // SAFETY: a live slot's pointer came from `Box::into_raw`; the contract keeps it from
        // being used or freed concurrently.
        unsafe { p.as_mut() }
    }

    /// Free the object of `handle`; its handle is refused from now on.
    fn remove(&self, handle: u64) -> HriStatus {
        let Some((s, g)) = self.slot(handle) else {
            return HriStatus::BadHandle;
        };
        if s.generation
            .compare_exchange(
                g,
                g.wrapping_add(1).max(1),
                Ordering::AcqRel,
                Ordering::Acquire,
            )
            .is_err()
        {
            return HriStatus::BadHandle;
        }
        let p = s.object.swap(std::ptr::null_mut(), Ordering::AcqRel);
        if !p.is_null() {
            // SAFETY: the slot held it from `Box::into_raw`, and it is no longer reachable.
            drop(unsafe { Box::from_raw(p) });
        }
        HriStatus::Ok
    }
}

/// The bits of a handle that say its table.
const TAGS: u64 = 0xffff << 48;
const CONTROLLER_TAG: u64 = 0xc7 << 48;
const ARM_TAG: u64 = 0xa7 << 48;

/// Run `f`, a panic becoming [`HriStatus::Panic`].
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

/// Write `message` into the caller's buffer (truncated, always NUL-terminated); nothing when
/// the buffer is NULL or empty.
///
/// # Safety
///
/// `buf` must point to `len` writable bytes, or be NULL.
unsafe fn write_message(buf: *mut c_char, len: usize, message: &str) {
    if buf.is_null() || len == 0 {
        return;
    }
    let n = message.len().min(len - 1);
    // SAFETY: `len` writable bytes at `buf`; `n < len`.
    unsafe {
        std::ptr::copy_nonoverlapping(message.as_ptr().cast::<c_char>(), buf, n);
        *buf.add(n) = 0;
    }
}

/// What the C side holds of a controller of either task dimension.
trait Controller: Send {
    fn dim(&self) -> usize;
    fn state_len(&self) -> usize;
    fn step(&mut self, t: f64, v: [&[f64]; 6], tau: &mut [f64]) -> HriStatus;
    fn save(&self, out: &mut [f64]);
    fn restore(&mut self, from: &[f64]) -> HriStatus;
}

/// The supervised cascade of `M` axes and its state.
struct Supervising<const M: usize> {
    supervised: Supervised<M>,
    state: SupervisedState<M>,
}

impl<const M: usize> Controller for Supervising<M> {
    fn dim(&self) -> usize {
        M
    }

    fn state_len(&self) -> usize {
        // The cascade's state, then the watchdog's memory: last_t, faulty_since_good, last_tau.
        self.state.cascade.outer().len() + self.state.cascade.w1().len() + 2 + M
    }

    fn step(&mut self, t: f64, v: [&[f64]; 6], tau: &mut [f64]) -> HriStatus {
        let at = |k: usize| SVector::<f64, M>::from_column_slice(v[k]);
        let s = OuterSignals {
            x: at(0),
            x_dot: at(1),
            x_d: at(2),
            x_d_dot: at(3),
            x_d_ddot: at(4),
            f_h: at(5),
        };
        let c = self.supervised.step(t, &s, &mut self.state);
        tau.copy_from_slice(c.tau.as_slice());
        match c.status {
            Ok(_) => HriStatus::Ok,
            Err((fault, _)) => fault_status(&fault),
        }
    }

    fn save(&self, out: &mut [f64]) {
        let (o, w) = (self.state.cascade.outer(), self.state.cascade.w1());
        out[..o.len()].copy_from_slice(o);
        out[o.len()..o.len() + w.len()].copy_from_slice(w);
        let m = self.state.memory();
        let rest = &mut out[o.len() + w.len()..];
        rest[0] = m.last_t.unwrap_or(f64::NAN);
        rest[1] = f64::from(m.faulty_since_good);
        match m.last_tau {
            Some(tau) => rest[2..].copy_from_slice(tau.as_slice()),
            None => rest[2..].fill(f64::NAN),
        }
    }

    fn restore(&mut self, from: &[f64]) -> HriStatus {
        let (no, nw) = (
            self.state.cascade.outer().len(),
            self.state.cascade.w1().len(),
        );
        let (cascade, rest) = from.split_at(no + nw);
        if cascade.iter().any(|x| !x.is_finite()) {
            return HriStatus::NonFinite;
        }
        let faulty = rest[1];
        if !(faulty >= 0.0 && faulty <= f64::from(u32::MAX) && faulty.fract() == 0.0) {
            return HriStatus::NonFinite;
        }
        let tau = &rest[2..];
        let last_tau = if tau.iter().all(|x| x.is_nan()) {
            None
        } else if tau.iter().all(|x| x.is_finite()) {
            Some(SVector::from_column_slice(tau))
        } else {
            return HriStatus::NonFinite;
        };
        let last_t = if rest[0].is_nan() {
            None
        } else if rest[0].is_finite() {
            Some(rest[0])
        } else {
            return HriStatus::NonFinite;
        };
        self.state
            .cascade
            .outer_mut()
            .copy_from_slice(&cascade[..no]);
        self.state.cascade.w1_mut().copy_from_slice(&cascade[no..]);
        self.state.set_memory(WatchdogMemory {
            last_t,
            last_tau,
            faulty_since_good: faulty as u32,
        });
        HriStatus::Ok
    }
}

fn fault_status(f: &WatchdogFault) -> HriStatus {
    match f {
        WatchdogFault::NotLater { .. } => HriStatus::FaultNotLater,
        WatchdogFault::Gap { .. } => HriStatus::FaultGap,
        WatchdogFault::NonFinite { .. } => HriStatus::FaultNonFinite,
        WatchdogFault::Controller { fault, .. } => match fault {
            CascadeFault::Inner(InnerFault::BarrierReached { .. }) => {
                HriStatus::FaultBarrierReached
            }
            CascadeFault::Inner(InnerFault::NonFiniteSignal { .. }) => {
                HriStatus::FaultInnerNonFinite
            }
            CascadeFault::Inner(InnerFault::NonFiniteWeight { .. }) => HriStatus::FaultInnerWeights,
            CascadeFault::Outer(OuterFault::HurwitzLost { .. }) => HriStatus::FaultHurwitzLost,
            CascadeFault::Outer(OuterFault::NonFinite { .. }) => HriStatus::FaultOuterNonFinite,
            _ => HriStatus::FaultController,
        },
        _ => HriStatus::FaultNonFiniteCommand,
    }
}

static CONTROLLERS: Table<Box<dyn Controller>> = Table::new(CONTROLLER_TAG);

/// The loops of a scenario file's text: its `[inner]`, `[outer]` and the reference model's
/// start, and its task dimension (2 for the planar arm, 3 for an arm in 3-D).
/// A scenario's loops: `[inner]`, `[outer]`, `x_b(0)`, `ẋ_b(0)` and the task dimension.
type Loops = (InnerLoopConfig, ImpedanceConfig, Vec<f64>, Vec<f64>, usize);

fn loops_of(text: &str) -> Result<Loops, String> {
    if hri_arm::is_arm_scenario(text) {
        let c = hri_arm::ArmScenarioConfig::from_toml(text).map_err(|e| chain(&e))?;
        Ok((
            c.inner,
            c.outer,
            c.initial.x_b_m.to_vec(),
            c.initial.x_b_dot_m_s.to_vec(),
            3,
        ))
    } else {
        let c = hri_scenarios::ScenarioConfig::from_toml(text).map_err(|e| chain(&e))?;
        Ok((
            c.inner,
            c.outer,
            c.initial.x_b_m.to_vec(),
            c.initial.x_b_dot_m_s.to_vec(),
            2,
        ))
    }
}

fn supervising<const M: usize>(
    inner: &InnerLoopConfig,
    outer: &ImpedanceConfig,
    x_b0: &[f64],
    x_b_dot0: &[f64],
    period_s: f64,
    max_gap_periods: f64,
    start: Option<&[f64]>,
) -> Result<Box<dyn Controller>, String> {
    let period = Period::new(period_s).map_err(|e| chain(&e))?;
    let inner = InnerLoop::<M>::new(inner).map_err(|e| chain(&e))?;
    let outer = if matches!(outer.mode, ImpedanceMode::FixedAtStart { .. }) {
        let Some(v) = start else {
            return Err("`outer.mode.kind = \"fixed_at_start\"` freezes the impedance at the \
                        start's signals: pass start (x, x_dot, x_d, x_d_dot, x_d_ddot, f_h at t = 0)"
                .into());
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
        ImpedanceLoop::<M>::fixed_at_start(outer, 0.0, x_b0, x_b_dot0, &s0)
            .map_err(|e| chain(&e))?
    } else {
        ImpedanceLoop::<M>::new(outer).map_err(|e| chain(&e))?
    };
    let supervised = Supervised::new(
        Cascade::new(outer, inner, period),
        &WatchdogConfig { max_gap_periods },
    )
    .map_err(|e| chain(&e))?;
    let state = supervised
        .initial_state(x_b0, x_b_dot0)
        .map_err(|e| chain(&e))?;
    Ok(Box::new(Supervising { supervised, state }))
}

/// A controller from the text of a scenario file (planar: 2 axes; an arm's: 3): its loops,
/// sampled every `period_s`, behind a watchdog that calls more than `max_gap_periods` periods
/// between accepted samples a gap. `start` (`6 · axes` values: `x, x_dot, x_d, x_d_dot,
/// x_d_ddot, f_h` at `t = 0`, or NULL) is needed by a `fixed_at_start` outer loop only. On
/// [`HriStatus::Config`] the message, naming the field, is written into `err` (`err_len`
/// bytes, NUL-terminated; `err` may be NULL).
///
/// # Safety
///
/// `scenario_toml` must be a NUL-terminated string; `start` NULL or `start_len` doubles;
/// `out` a writable `uint64_t`; `err` NULL or `err_len` writable bytes.
#[unsafe(no_mangle)]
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
    guarded(|| {
        if scenario_toml.is_null() || out.is_null() {
            return HriStatus::NullPointer;
        }
        // SAFETY: a NUL-terminated string (the contract).
        let Ok(text) = unsafe { CStr::from_ptr(scenario_toml) }.to_str() else {
            // SAFETY: the contract on `err`.
            unsafe { write_message(err, err_len, "the scenario text is not UTF-8") };
            return HriStatus::Config;
        };
        let made = loops_of(text).and_then(|(inner, outer, xb, xbd, dim)| {
            let start = if start.is_null() {
                None
            } else if start_len != 6 * dim {
                return Err(format!(
                    "start: {start_len} values, expected {} (six vectors of {dim})",
                    6 * dim
                ));
            } else {
                // SAFETY: `start_len` doubles at a non-NULL `start` (the contract).
                Some(unsafe { std::slice::from_raw_parts(start, start_len) })
            };
            if dim == 2 {
                supervising::<2>(&inner, &outer, &xb, &xbd, period_s, max_gap_periods, start)
            } else {
                supervising::<3>(&inner, &outer, &xb, &xbd, period_s, max_gap_periods, start)
            }
        });
        match made {
            Ok(c) => match CONTROLLERS.insert(Box::new(c)) {
                Ok(h) => {
                    // SAFETY: a writable `uint64_t` (the contract).
                    unsafe { *out = h };
                    HriStatus::Ok
                }
                Err(s) => s,
            },
            Err(message) => {
                // SAFETY: the contract on `err`.
                unsafe { write_message(err, err_len, &message) };
                HriStatus::Config
            }
        }
    })
}

/// [`hri_controller_new`] of a scenario file (its path, NUL-terminated); a file that cannot be
/// read is [`HriStatus::Config`] with the path and the reason in `err`.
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
    guarded(|| {
        if path.is_null() || out.is_null() {
            return HriStatus::NullPointer;
        }
        // SAFETY: NUL-terminated (the contract).
        let path = unsafe { CStr::from_ptr(path) }
            .to_string_lossy()
            .into_owned();
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) => {
                // SAFETY: the contract on `err`.
                unsafe { write_message(err, err_len, &format!("cannot read {path}: {e}")) };
                return HriStatus::Config;
            }
        };
        let Ok(text) = std::ffi::CString::new(text) else {
            // SAFETY: the contract on `err`.
            unsafe { write_message(err, err_len, &format!("{path} holds a NUL byte")) };
            return HriStatus::Config;
        };
        // SAFETY: forwarded contract; `text` is NUL-terminated.
        unsafe {
            hri_controller_new(
                text.as_ptr(),
                period_s,
                max_gap_periods,
                start,
                start_len,
                out,
                err,
                err_len,
            )
        }
    })
}

/// The controller's task dimension (2 or 3) into `out`.
///
/// # Safety
///
/// `out` must be a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_controller_task_dim(handle: u64, out: *mut usize) -> HriStatus {
    guarded(|| {
        if out.is_null() {
            return HriStatus::NullPointer;
        }
        // SAFETY: the handle contract.
        let Some(c) = (unsafe { CONTROLLERS.get(handle) }) else {
            return HriStatus::BadHandle;
        };
        // SAFETY: writable (the contract).
        unsafe { *out = c.dim() };
        HriStatus::Ok
    })
}

/// One sample at time `t` (s): the measured `x` (m), `x_dot` (m/s), the plan `x_d`, `x_d_dot`,
/// `x_d_ddot` and the measured force `f_h` (N), each `dim` doubles (the task's axes, base
/// frame); the task-space command (N) into `tau_out` (`dim` doubles). Allocation-free, no lock.
/// Whenever the pointers and `dim` are right, `tau_out` holds a finite command: the cascade's
/// ([`HriStatus::Ok`]) or the watchdog's safe one (a `Fault*` status naming why).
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
        // SAFETY: the handle contract.
        let Some(c) = (unsafe { CONTROLLERS.get(handle) }) else {
            return HriStatus::BadHandle;
        };
        if dim != c.dim() {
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
        c.step(t, v, tau)
    })
}

/// The length of the controller's state (doubles), for [`hri_controller_save`].
///
/// # Safety
///
/// `out` must be a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_controller_state_len(handle: u64, out: *mut usize) -> HriStatus {
    guarded(|| {
        if out.is_null() {
            return HriStatus::NullPointer;
        }
        // SAFETY: the handle contract.
        let Some(c) = (unsafe { CONTROLLERS.get(handle) }) else {
            return HriStatus::BadHandle;
        };
        // SAFETY: writable (the contract).
        unsafe { *out = c.state_len() };
        HriStatus::Ok
    })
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
        // SAFETY: the handle contract.
        let Some(c) = (unsafe { CONTROLLERS.get(handle) }) else {
            return HriStatus::BadHandle;
        };
        if len != c.state_len() {
            return HriStatus::WrongLength;
        }
        // SAFETY: `len` writable doubles (the contract).
        match unsafe { output(buf, len) } {
            Ok(out) => {
                c.save(out);
                HriStatus::Ok
            }
            Err(s) => s,
        }
    })
}

/// Restore a state [`hri_controller_save`] wrote (lengths and values checked: nothing changes
/// unless it is [`HriStatus::Ok`]). Allocation-free.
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
        // SAFETY: the handle contract.
        let Some(c) = (unsafe { CONTROLLERS.get(handle) }) else {
            return HriStatus::BadHandle;
        };
        if len != c.state_len() {
            return HriStatus::WrongLength;
        }
        // SAFETY: `len` doubles (the contract).
        match unsafe { input(buf, len) } {
            Ok(from) => c.restore(from),
            Err(s) => s,
        }
    })
}

/// Panics inside, and returns [`HriStatus::Panic`]: for an integrator to check that a panic
/// stays on the library's side of the boundary in their build (a build with `panic = "abort"`
/// would abort instead; this library's is `unwind`).
#[unsafe(no_mangle)]
pub extern "C" fn hri_selftest_panic() -> HriStatus {
    guarded(|| panic!("hri_selftest_panic: a panic caught at the boundary"))
}

/// Free the controller; its handle is refused from now on.
#[unsafe(no_mangle)]
pub extern "C" fn hri_controller_destroy(handle: u64) -> HriStatus {
    guarded(|| CONTROLLERS.remove(handle))
}
