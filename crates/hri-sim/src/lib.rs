//! ODE integration and time loops for closed-loop simulation. Knows nothing of robots.
//!
//! * [`OdeSystem`]: any `ẏ = f(t, y)` over a flat state slice, with a typed, `Copy` fault.
//! * Integrators: fixed-step classical [`Rk4`] and the adaptive embedded Dormand-Prince 5(4) pair
//!   [`Dopri5`] (FSAL, error-per-unit-step control with a PI step-size controller), both
//!   allocation-free once built.
//! * Time loops: [`run_continuous`] (everything integrated together) and [`run_sampled`] (a
//!   [`SampledSystem`] is sampled at a fixed rate, its inputs held in between — zero-order hold —
//!   while the plant is integrated finely).
//! * [`Trace`]: a recorder sized up front, filled at a fixed output interval; on a fault the rows
//!   recorded so far are kept.
//!
//! # Example
//!
//! ```
//! use hri_sim::{Integrator, OdeSystem, Rk4, Trace, run_continuous, RunTimes};
//!
//! /// ẏ = −y.
//! struct Decay;
//! impl OdeSystem for Decay {
//!     type Fault = std::convert::Infallible;
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Fault> {
//!         dy[0] = -y[0];
//!         Ok(())
//!     }
//! }
//! impl hri_sim::Recorder for Decay {
//!     fn record(&mut self, t: f64, y: &[f64], row: &mut [f64]) { row[0] = t; row[1] = y[0]; }
//! }
//!
//! let mut integ = Integrator::Rk4(Rk4::new(1, 1e-2)?);
//! let mut trace = Trace::new(&[("t", "s"), ("y", "1")], 11);
//! let mut y = vec![1.0];
//! let cfg = RunTimes { t0_s: 0.0, t_final_s: 1.0, output_interval_s: 0.1 };
//! let report = run_continuous(&mut Decay, &mut integ, &mut y, &cfg, &mut trace);
//! assert!(report.status.is_ok());
//! assert!((y[0] - (-1.0f64).exp()).abs() < 1e-9);
//! assert_eq!(trace.rows(), 11);
//! # Ok::<(), hri_sim::SimConfigError>(())
//! ```

mod dopri5;
mod rk4;
mod trace;

pub use dopri5::{Dopri5, Dopri5Config};
pub use rk4::Rk4;
pub use trace::Trace;

use serde::{Deserialize, Serialize};
use std::fmt;

/// An ODE system `ẏ = f(t, y)` on a flat state.
///
/// `rhs` takes `&mut self` so that a system can keep its own scratch buffers (a closed loop owns
/// its controllers' workspaces); it must not change the system's behaviour, i.e. it must be a
/// pure function of `(t, y)` and of whatever the caller set between calls.
pub trait OdeSystem {
    /// A real-time fault raised by the right-hand side (e.g. a controller's barrier).
    type Fault: Copy + fmt::Debug + fmt::Display;
    /// State dimension.
    fn dim(&self) -> usize;
    /// Write `f(t, y)` into `dy`.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Fault>;
    /// Called after every accepted step with the accepted `(t, y)`. The integrators guarantee that
    /// the immediately preceding `rhs` call was at exactly this `(t, y)`, so an implementation
    /// may reuse what it computed there (e.g. to track maxima at every step at no extra cost).
    fn after_step(&mut self, _t: f64, _y: &[f64]) -> Result<(), Self::Fault> {
        Ok(())
    }
}

/// A system that records a row of named channels at output times.
pub trait Recorder {
    /// Fill `row` (length = the trace's channel count) for the state `(t, y)`. Called only at
    /// output times; it may do a fresh evaluation.
    fn record(&mut self, t: f64, y: &[f64], row: &mut [f64]);
}

/// A system whose inputs are sampled at discrete instants and held in between (the controller of
/// a sampled-data loop).
pub trait SampledSystem: OdeSystem {
    /// Sample the measurements at `(t, y)`, update the controller state and the held inputs.
    fn sample(&mut self, t: f64, y: &[f64]) -> Result<(), Self::Fault>;
}

/// Configuration errors of integrators and loops.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimConfigError {
    /// A value must be finite and `> 0`.
    #[error("`{field}` must be finite and > 0, got {value}")]
    NotPositive {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// One duration must not exceed another.
    #[error("`{field}` = {value} s must not exceed `{limit_field}` = {limit} s")]
    TooLarge {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The field it is compared with.
        limit_field: &'static str,
        /// That field's value.
        limit: f64,
    },
    /// The run would record more rows than [`RunTimes::MAX_OUTPUT_ROWS`] (the trace is
    /// allocated up front, so this is refused before anything runs).
    #[error(
        "`output_interval_s` = {interval} s over {span} s gives {rows} trace rows, more than the {limit} a trace may hold: raise the interval or shorten the run"
    )]
    TooManyRows {
        /// The output interval (s).
        interval: f64,
        /// The span `t_final_s − t0_s` (s).
        span: f64,
        /// Rows it would need.
        rows: usize,
        /// [`RunTimes::MAX_OUTPUT_ROWS`].
        limit: usize,
    },
    /// `output_interval_s` must be a whole multiple of the controller period.
    #[error(
        "`output_interval_s` = {interval} s is not a whole multiple of the controller period {period} s"
    )]
    NotMultiple {
        /// The output interval.
        interval: f64,
        /// The controller period.
        period: f64,
    },
}

/// A fault that stopped a run.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError<F: fmt::Debug + fmt::Display> {
    /// The system's right-hand side (or sampling) raised a fault.
    #[error("t = {t} s: {fault}")]
    Fault {
        /// Time of the evaluation that failed (s).
        t: f64,
        /// The system's fault.
        fault: F,
    },
    /// A state component became NaN or infinite.
    #[error("t = {t} s: state component {index} is not finite ({value})")]
    NonFinite {
        /// Time (s).
        t: f64,
        /// Index into the state.
        index: usize,
        /// Value.
        value: f64,
    },
    /// The adaptive step size fell below its minimum.
    #[error("t = {t} s: step size {h:e} s fell below the minimum {h_min:e} s")]
    StepTooSmall {
        /// Time (s).
        t: f64,
        /// The step size.
        h: f64,
        /// The minimum.
        h_min: f64,
    },
    /// The step budget of the adaptive integrator was exhausted.
    #[error("t = {t} s: more than {max_steps} steps")]
    TooManySteps {
        /// Time (s).
        t: f64,
        /// The budget.
        max_steps: u64,
    },
}

impl<F: fmt::Debug + fmt::Display> SimError<F> {
    /// The time at which the run stopped.
    pub fn time(&self) -> f64 {
        match *self {
            SimError::Fault { t, .. }
            | SimError::NonFinite { t, .. }
            | SimError::StepTooSmall { t, .. }
            | SimError::TooManySteps { t, .. } => t,
        }
    }
}

/// Counters of an integrator.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps (adaptive only).
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
}

/// Either integrator, chosen at run time. Serialisable with its step size, caches and counters,
/// so a saved run resumes with exactly the same steps.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Integrator {
    /// Fixed-step classical Runge-Kutta.
    Rk4(Rk4),
    /// Adaptive Dormand-Prince 5(4).
    Dopri5(Dopri5),
}

impl Integrator {
    /// Advance `y` from `t` to `t1` (`t1 > t`). On success the last `rhs` call was at
    /// `(t1, y(t1))`. On failure `y` holds the last accepted state and the returned error the
    /// time.
    pub fn advance<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &mut [f64],
        t1: f64,
    ) -> Result<(), SimError<S::Fault>> {
        match self {
            Integrator::Rk4(i) => i.advance(sys, t, y, t1),
            Integrator::Dopri5(i) => i.advance(sys, t, y, t1),
        }
    }

    /// Forget any cached derivative: call after changing the system's held inputs.
    pub fn invalidate(&mut self) {
        match self {
            Integrator::Rk4(i) => i.invalidate(),
            Integrator::Dopri5(i) => i.invalidate(),
        }
    }

    /// The counters so far.
    pub fn stats(&self) -> Stats {
        match self {
            Integrator::Rk4(i) => i.stats(),
            Integrator::Dopri5(i) => i.stats(),
        }
    }
}

/// The times of a run: its start, its end and the trace's output interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunTimes {
    /// Start time (s).
    pub t0_s: f64,
    /// Final time (s), `> t0_s`.
    pub t_final_s: f64,
    /// Trace output interval (s), `> 0` and `≤ t_final_s − t0_s`.
    pub output_interval_s: f64,
}

impl RunTimes {
    /// The most output rows a run may record: 4 × 10⁶ (≈ 1 GB with the closed loop's 31
    /// channels; 11 h of simulated time at a 10 ms interval). The trace is allocated up front,
    /// so a span and interval that need more are a configuration error, not an allocation
    /// failure.
    pub const MAX_OUTPUT_ROWS: usize = 4_000_000;

    /// Check the times (including the row count against [`Self::MAX_OUTPUT_ROWS`]).
    pub fn validate(&self) -> Result<(), SimConfigError> {
        let span = self.t_final_s - self.t0_s;
        if !(self.t0_s.is_finite() && span.is_finite() && span > 0.0) {
            return Err(SimConfigError::NotPositive {
                field: "t_final_s",
                value: self.t_final_s,
            });
        }
        positive("output_interval_s", self.output_interval_s)?;
        if self.output_interval_s > span {
            return Err(SimConfigError::TooLarge {
                field: "output_interval_s",
                value: self.output_interval_s,
                limit_field: "t_final_s",
                limit: span,
            });
        }
        let rows = self.output_rows();
        if rows > Self::MAX_OUTPUT_ROWS {
            return Err(SimConfigError::TooManyRows {
                interval: self.output_interval_s,
                span,
                rows,
                limit: Self::MAX_OUTPUT_ROWS,
            });
        }
        Ok(())
    }

    /// Number of output rows: `⌊span/interval⌋ + 1` (plus the final time if it falls between).
    pub fn output_rows(&self) -> usize {
        let n = ((self.t_final_s - self.t0_s) / self.output_interval_s + 1e-9).floor() as usize;
        n.saturating_add(2)
    }

    /// Output time `k`, never past the final time.
    fn output_time(&self, k: usize) -> f64 {
        (self.t0_s + k as f64 * self.output_interval_s).min(self.t_final_s)
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunReport<F: fmt::Debug + fmt::Display> {
    /// The last time reached (s): `t_final` on success, the fault time otherwise.
    pub t_end: f64,
    /// Integrator counters.
    pub stats: Stats,
    /// Controller samples taken (sampled loop only).
    pub samples: u64,
    /// `Ok` when the run reached `t_final`.
    pub status: Result<(), SimError<F>>,
}

pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), SimConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimConfigError::NotPositive { field, value })
    }
}

/// Non-zero (the sign bit) exactly when `v` is NaN or ±∞: the exponent field is all ones iff
/// adding one to it carries into bit 63. Integer operations only, so an OR over a slice
/// vectorises (a `bool` fold over `is_finite` does not).
#[inline(always)]
pub(crate) fn nonfinite_flag(v: f64) -> u64 {
    const EXP: u64 = 0x7FF0_0000_0000_0000;
    ((v.to_bits() & EXP) + (1 << 52)) & (1 << 63)
}

pub(crate) fn check_finite<F: fmt::Debug + fmt::Display>(
    t: f64,
    y: &[f64],
) -> Result<(), SimError<F>> {
    // A branch-free (vectorisable) scan first, the culprit only on a fault.
    if y.iter().fold(0, |acc, &v| acc | nonfinite_flag(v)) == 0 {
        return Ok(());
    }
    match y.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(SimError::NonFinite {
            t,
            index,
            value: y[index],
        }),
    }
}

fn record_row<S: Recorder>(sys: &mut S, trace: &mut Trace, t: f64, y: &[f64]) {
    if let Some(row) = trace.next_row() {
        sys.record(t, y, row);
    }
}

/// Where a run segment starts and stops, in output intervals (continuous loop) or controller
/// ticks (sampled loop), counted from `cfg.t0_s`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Segment {
    /// First index to run; 0 also records the initial row.
    pub from: u64,
    /// Stop after this index (`None`: run to `t_final`).
    pub to: Option<u64>,
}

/// Integrate the whole system from `cfg.t0_s` to `cfg.t_final_s`, recording a trace row every
/// `cfg.output_interval_s` (and at the start). `y` holds the initial state on entry and the last
/// accepted state on exit. The trace keeps every row recorded before a fault.
pub fn run_continuous<S: OdeSystem + Recorder>(
    sys: &mut S,
    integ: &mut Integrator,
    y: &mut [f64],
    cfg: &RunTimes,
    trace: &mut Trace,
) -> RunReport<S::Fault> {
    run_continuous_segment(sys, integ, y, cfg, trace, Segment::default()).0
}

/// [`run_continuous`] over a segment of output intervals: `seg.from = k` starts at output time
/// `k` with `y` the state there (and the integrator as it was left), so a run split into segments
/// — with the state, integrator and system saved and restored in between — gives the same bits
/// as one run. Returns the report and the next output index.
pub fn run_continuous_segment<S: OdeSystem + Recorder>(
    sys: &mut S,
    integ: &mut Integrator,
    y: &mut [f64],
    cfg: &RunTimes,
    trace: &mut Trace,
    seg: Segment,
) -> (RunReport<S::Fault>, u64) {
    let mut k = seg.from;
    let mut t = cfg.output_time(k as usize);
    let status = (|| {
        check_finite(t, y)?;
        if k == 0 {
            record_row(sys, trace, t, y);
        }
        while t < cfg.t_final_s && seg.to.is_none_or(|to| k < to) {
            k += 1;
            let t1 = cfg.output_time(k as usize);
            integ.advance(sys, t, y, t1).inspect_err(|e| t = e.time())?;
            t = t1;
            record_row(sys, trace, t, y);
        }
        Ok(())
    })();
    (
        RunReport {
            t_end: t,
            stats: integ.stats(),
            samples: 0,
            status,
        },
        k,
    )
}

/// Sampled-data loop: every `period_s` the system is sampled ([`SampledSystem::sample`]) and its
/// inputs held while the plant is integrated over the period. `cfg.output_interval_s` must be a
/// whole multiple of `period_s`; rows are recorded right after the sample at output times.
pub fn run_sampled<S: SampledSystem + Recorder>(
    sys: &mut S,
    integ: &mut Integrator,
    y: &mut [f64],
    cfg: &RunTimes,
    period_s: f64,
    trace: &mut Trace,
) -> Result<RunReport<S::Fault>, SimConfigError> {
    run_sampled_segment(sys, integ, y, cfg, period_s, trace, Segment::default()).map(|r| r.0)
}

/// [`run_sampled`] over a segment of controller ticks (see [`run_continuous_segment`]). Returns
/// the report and the next tick.
pub fn run_sampled_segment<S: SampledSystem + Recorder>(
    sys: &mut S,
    integ: &mut Integrator,
    y: &mut [f64],
    cfg: &RunTimes,
    period_s: f64,
    trace: &mut Trace,
    seg: Segment,
) -> Result<(RunReport<S::Fault>, u64), SimConfigError> {
    positive("controller period", period_s)?;
    let ratio = cfg.output_interval_s / period_s;
    let stride = ratio.round();
    if stride < 1.0 || (ratio - stride).abs() > 1e-6 * ratio {
        return Err(SimConfigError::NotMultiple {
            interval: cfg.output_interval_s,
            period: period_s,
        });
    }
    let stride = stride as u64;
    let span = cfg.t_final_s - cfg.t0_s;
    let ticks = (span / period_s - 1e-9).ceil() as u64;
    let last = seg.to.map_or(ticks, |to| to.min(ticks));
    let mut k = seg.from;
    let mut t = cfg.t0_s + k as f64 * period_s;
    let mut samples = 0u64;
    let status = (|| {
        check_finite(t, y)?;
        while k < last {
            t = cfg.t0_s + k as f64 * period_s;
            sys.sample(t, y)
                .map_err(|fault| SimError::Fault { t, fault })?;
            samples += 1;
            integ.invalidate();
            if k.is_multiple_of(stride) {
                record_row(sys, trace, t, y);
            }
            let t1 = (cfg.t0_s + (k + 1) as f64 * period_s).min(cfg.t_final_s);
            integ.advance(sys, t, y, t1).inspect_err(|e| t = e.time())?;
            k += 1;
            t = t1;
        }
        if k == ticks {
            t = cfg.t_final_s;
            if ticks.is_multiple_of(stride) {
                record_row(sys, trace, t, y);
            }
        }
        Ok(())
    })();
    Ok((
        RunReport {
            t_end: t,
            stats: integ.stats(),
            samples,
            status,
        },
        k,
    ))
}

#[cfg(test)]
mod tests;
