//! A study's runs through the C ABI: a scenario (file or text) run to its end, its figures of
//! merit read without parsing JSON.

use crate::{HriStatus, Source, guarded, scenario_at};
use hri_api::Scenario;
use std::ffi::c_char;

/// The figures of merit of a run.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HriFigures {
    /// `C = ∫‖f_H‖² dt` (N²·s), up to the end or the fault.
    pub cost_c_n2s: f64,
    /// `max ‖e1‖` (m).
    pub max_e1_m: f64,
    /// `max ‖e1‖` after the settle time (m).
    pub max_e1_settled_m: f64,
    /// `B_r` at the end, per axis (the first `task_dim` used; NaN beyond).
    pub final_b_r: [f64; 6],
    /// The task's dimension (2 planar, 3 an arm's position, 6 its whole pose).
    pub task_dim: usize,
    /// A pose run's `∫‖τ_H‖² dt` of the human's torque (N²·m²·s); NaN on a position task.
    pub cost_torque_n2m2s: f64,
    /// A pose run's `max ‖e1_o‖` (rad); NaN on a position task.
    pub max_e1_o_rad: f64,
    /// A pose run's `max ‖e1_o‖` after the settle time (rad); NaN on a position task.
    pub max_e1_o_settled_rad: f64,
    /// 1 if the run reached its final time, 0 if it stopped at a fault.
    pub completed: i32,
    /// When it stopped at a fault (s); NaN when it completed.
    pub failure_t_s: f64,
    /// How many times a joint's speed or effort went over the description's limit (an arm's;
    /// at most one per joint and limit; 0 for the planar arm): the excursions are in the
    /// summary that `cargo xtask reproduce --config` writes.
    pub limit_excursions: u32,
}

/// Run `scenario` (its final time `t_final_s` when finite and > 0, else the file's).
fn run(scenario: Scenario, t_final_s: f64) -> Result<HriFigures, hri_api::ApiError> {
    let s = if t_final_s.is_finite() && t_final_s > 0.0 {
        scenario.with_final_time(t_final_s)?
    } else {
        scenario
    };
    let f = s.run()?.figures();
    Ok(HriFigures {
        cost_c_n2s: f.cost_c_n2s,
        max_e1_m: f.max_e1_m,
        max_e1_settled_m: f.max_e1_settled_m,
        final_b_r: f.final_b_r,
        task_dim: f.task_dim,
        cost_torque_n2m2s: f.cost_torque_n2m2s,
        max_e1_o_rad: f.max_e1_o_rad,
        max_e1_o_settled_rad: f.max_e1_o_settled_rad,
        completed: i32::from(f.completed),
        failure_t_s: f.failure_t_s,
        limit_excursions: f.limit_excursions,
    })
}

/// Run the scenario at `at` (its text or its file's path, as `source` says) and write its
/// figures into `out`, or say why not.
///
/// # Safety
///
/// `at` NULL or NUL-terminated; `out` writable; `err` NULL or `err_len` bytes.
unsafe fn run_at(
    at: *const c_char,
    source: Source,
    t_final_s: f64,
    out: *mut HriFigures,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    guarded(|| {
        // SAFETY: NULL or NUL-terminated (the contract).
        let (Some(scenario), false) = (unsafe { scenario_at(at, source) }, out.is_null()) else {
            return HriStatus::NullPointer;
        };
        let made = scenario.and_then(|s| run(s, t_final_s));
        // SAFETY: the contract.
        unsafe {
            crate::deliver(made, err, err_len, |f| {
                *out = f;
                HriStatus::Ok
            })
        }
    })
}

/// Run the scenario file at `path` (planar or an arm's, as `cargo xtask reproduce --config`
/// runs it; a relative `robot.urdf` relative to the file) to its final time, or to
/// `t_final_s` when that is finite and > 0 (the settle time halved if it is not below), and
/// write its figures of merit into `out`. A run that stops at a fault is `HRI_STATUS_OK` with
/// `completed = 0` and the time; a file or scenario refused is `HRI_STATUS_CONFIG` with the
/// message in `err`. Not for a real-time thread: it runs the whole simulation (a 50 s study
/// takes about a second).
///
/// # Safety
///
/// `path` NUL-terminated; `out` writable; `err` NULL or `err_len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_run_scenario_file(
    path: *const c_char,
    t_final_s: f64,
    out: *mut HriFigures,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe { run_at(path, Source::File, t_final_s, out, err, err_len) }
}

/// [`hri_run_scenario_file`] of a scenario's text (an arm's relative `robot.urdf` relative to
/// the working directory).
///
/// # Safety
///
/// `scenario_toml` NUL-terminated; `out` writable; `err` NULL or `err_len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hri_run_scenario(
    scenario_toml: *const c_char,
    t_final_s: f64,
    out: *mut HriFigures,
    err: *mut c_char,
    err_len: usize,
) -> HriStatus {
    // SAFETY: forwarded contract.
    unsafe { run_at(scenario_toml, Source::Text, t_final_s, out, err, err_len) }
}
