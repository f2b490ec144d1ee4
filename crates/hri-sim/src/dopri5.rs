//! The adaptive embedded Dormand-Prince 5(4) pair (Hairer, Nørsett & Wanner, *Solving ODEs I*,
//! II.4-II.5): fifth-order solution, fourth-order error estimate, first-same-as-last.

use crate::{OdeSystem, SimConfigError, SimError, Stats, check_finite, positive};
use serde::{Deserialize, Serialize};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// The PI step-size control (Hairer, Nørsett & Wanner, II.4): β, the error's exponent
/// 1/5 − 0.75 β, the bounds of the change per step and the safety factor.
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const SAFE: f64 = 0.9;

/// Tolerances and limits of [`Dopri5`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dopri5Config {
    /// Relative tolerance, `> 0`.
    pub rtol: f64,
    /// Absolute tolerance, `> 0`.
    pub atol: f64,
    /// First step (s); chosen automatically when absent.
    #[serde(default)]
    pub h_init_s: Option<f64>,
    /// Largest step (s); unbounded when absent.
    #[serde(default)]
    pub h_max_s: Option<f64>,
    /// Smallest step (s) before the run is stopped.
    #[serde(default = "default_h_min")]
    pub h_min_s: f64,
    /// Step budget for the whole run.
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
}

fn default_h_min() -> f64 {
    1e-12
}

fn default_max_steps() -> u64 {
    100_000_000
}

impl Dopri5Config {
    /// Tolerances `rtol`, `atol` with the default limits.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            h_init_s: None,
            h_max_s: None,
            h_min_s: default_h_min(),
            max_steps: default_max_steps(),
        }
    }
}

/// Adaptive Dormand-Prince 5(4) with a PI step-size controller (β = 0.04), allocation-free after
/// construction. A fault raised by the system at a trial stage rejects the step and retries with
/// a smaller one; it stops the run only once the step would fall below `h_min_s`.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Dopri5 {
    cfg: Dopri5Config,
    k: [Vec<f64>; 7],
    y1: Vec<f64>,
    ytmp: Vec<f64>,
    h: f64,
    err_old: f64,
    k1_valid: bool,
    k1_t: f64,
    stats: Stats,
}

impl Dopri5 {
    /// An integrator for a system of dimension `dim`.
    pub fn new(dim: usize, cfg: Dopri5Config) -> Result<Self, SimConfigError> {
        positive("rtol", cfg.rtol)?;
        positive("atol", cfg.atol)?;
        positive("h_min_s", cfg.h_min_s)?;
        if let Some(h) = cfg.h_init_s {
            positive("h_init_s", h)?;
        }
        if let Some(h) = cfg.h_max_s {
            positive("h_max_s", h)?;
        }
        Ok(Self {
            cfg,
            k: std::array::from_fn(|_| vec![0.0; dim]),
            y1: vec![0.0; dim],
            ytmp: vec![0.0; dim],
            h: cfg.h_init_s.unwrap_or(0.0),
            err_old: 1e-4,
            k1_valid: false,
            k1_t: f64::NAN,
            stats: Stats::default(),
        })
    }

    /// Forget the cached first stage (call after changing the system's held inputs).
    pub fn invalidate(&mut self) {
        self.k1_valid = false;
    }

    /// Counters so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    fn h_max(&self) -> f64 {
        self.cfg.h_max_s.unwrap_or(f64::INFINITY)
    }

    fn scale(&self, a: f64, b: f64) -> f64 {
        self.cfg.atol + self.cfg.rtol * a.abs().max(b.abs())
    }

    fn rhs<S: OdeSystem>(
        stats: &mut Stats,
        sys: &mut S,
        t: f64,
        y: &[f64],
        out: &mut [f64],
    ) -> Result<(), SimError<S::Fault>> {
        stats.rhs_evals += 1;
        sys.rhs(t, y, out)
            .map_err(|fault| SimError::Fault { t, fault })
    }

    /// Hairer's starting-step heuristic (Solving ODEs I, II.4).
    fn initial_step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        span: f64,
    ) -> Result<f64, SimError<S::Fault>> {
        let n = y.len().max(1) as f64;
        let (mut d0, mut d1) = (0.0, 0.0);
        for (yi, fi) in y.iter().zip(&self.k[0]) {
            let sc = self.scale(*yi, *yi);
            d0 += (yi / sc).powi(2);
            d1 += (fi / sc).powi(2);
        }
        let (d0, d1) = ((d0 / n).sqrt(), (d1 / n).sqrt());
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(span).min(self.h_max());
        for ((t1, yi), fi) in self.ytmp.iter_mut().zip(y).zip(&self.k[0]) {
            *t1 = yi + h0 * fi;
        }
        let [_, k2, ..] = &mut self.k;
        Self::rhs(&mut self.stats, sys, t + h0, &self.ytmp, k2)?;
        let mut d2 = 0.0;
        for ((yi, f0), f1) in y.iter().zip(&self.k[0]).zip(&self.k[1]) {
            let sc = self.scale(*yi, *yi);
            d2 += ((f1 - f0) / sc).powi(2);
        }
        let d2 = (d2 / n).sqrt() / h0;
        let m = d1.max(d2);
        let h1 = if m <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / m).powf(0.2)
        };
        Ok((100.0 * h0).min(h1).min(span).min(self.h_max()))
    }

    /// Advance from `t` to `t1`, landing exactly on `t1`.
    pub fn advance<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &mut [f64],
        t1: f64,
    ) -> Result<(), SimError<S::Fault>> {
        let mut t = t;
        if t1 <= t {
            return Ok(());
        }
        if !(self.k1_valid && self.k1_t == t) {
            let [k1, ..] = &mut self.k;
            Self::rhs(&mut self.stats, sys, t, y, k1)?;
            self.k1_valid = true;
            self.k1_t = t;
        }
        if !(self.h > 0.0) {
            self.h = self.initial_step(sys, t, y, t1 - t)?;
        }
        let dim = y.len();
        let mut last_fault: Option<SimError<S::Fault>> = None;
        while t < t1 {
            if self.stats.accepted + self.stats.rejected >= self.cfg.max_steps {
                return Err(SimError::TooManySteps {
                    t,
                    max_steps: self.cfg.max_steps,
                });
            }
            let mut h = self.h.min(self.h_max());
            let landing = t + h >= t1 - 1e-12 * t1.abs().max(1.0);
            if landing {
                h = t1 - t;
            }
            if h < self.cfg.h_min_s && !landing {
                return Err(last_fault.unwrap_or(SimError::StepTooSmall {
                    t,
                    h,
                    h_min: self.cfg.h_min_s,
                }));
            }
            match self.try_step(sys, t, y, h, dim) {
                Ok(err) if err <= 1.0 => {
                    let tn = if landing { t1 } else { t + h };
                    self.accept(sys, y, h, err, tn, landing)?;
                    t = tn;
                    last_fault = None;
                }
                Ok(err) => {
                    self.stats.rejected += 1;
                    let fac11 = err.powf(EXPO1);
                    self.h = h / (fac11 / SAFE).min(1.0 / FAC_MIN);
                }
                Err(e) => {
                    // A fault at a trial stage: retry with a quarter of the step.
                    self.stats.rejected += 1;
                    self.h = 0.25 * h;
                    if self.h < self.cfg.h_min_s {
                        return Err(e);
                    }
                    last_fault = Some(e);
                }
            }
        }
        Ok(())
    }

    /// Take the trial step of size `h` just made (its error norm `err` ≤ 1) to `tn`: `y` becomes
    /// its 5th-order solution, the first stage of the next step is its last (FSAL), and the step
    /// size adapts by the PI rule.
    fn accept<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        y: &mut [f64],
        h: f64,
        err: f64,
        tn: f64,
        landing: bool,
    ) -> Result<(), SimError<S::Fault>> {
        let dim = y.len();
        // Checked before it replaces `y`: on a fault `y` keeps the last accepted state (the
        // contract of `Integrator::advance`).
        check_finite(tn, &self.y1[..dim])?;
        y.copy_from_slice(&self.y1[..dim]);
        // FSAL: the 7th stage is f at the new point.
        self.k.swap(0, 6);
        self.k1_t = tn;
        self.stats.accepted += 1;
        let fac11 = err.powf(EXPO1);
        let fac = (fac11 / self.err_old.powf(BETA) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        let h_new = h / fac;
        // A landing step may be artificially short: do not let it shrink h.
        self.h = if landing { h_new.max(self.h) } else { h_new };
        self.err_old = err.max(1e-4);
        sys.after_step(tn, y)
            .map_err(|fault| SimError::Fault { t: tn, fault })
    }

    /// One trial step of size `h`; returns the scaled error norm. The 5th-order solution is left
    /// in `y1` and its derivative in `k[6]`.
    fn try_step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
        dim: usize,
    ) -> Result<f64, SimError<S::Fault>> {
        let Self {
            k, ytmp, y1, stats, ..
        } = self;
        let [k1, k2, k3, k4, k5, k6, k7] = k;
        for i in 0..dim {
            ytmp[i] = y[i] + h * A21 * k1[i];
        }
        Self::rhs(stats, sys, t + C2 * h, ytmp, k2)?;
        for i in 0..dim {
            ytmp[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        Self::rhs(stats, sys, t + C3 * h, ytmp, k3)?;
        for i in 0..dim {
            ytmp[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        Self::rhs(stats, sys, t + C4 * h, ytmp, k4)?;
        for i in 0..dim {
            ytmp[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        Self::rhs(stats, sys, t + C5 * h, ytmp, k5)?;
        for i in 0..dim {
            ytmp[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        Self::rhs(stats, sys, t + h, ytmp, k6)?;
        for i in 0..dim {
            y1[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        Self::rhs(stats, sys, t + h, y1, k7)?;
        let mut err = 0.0;
        for i in 0..dim {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sc = self.cfg.atol + self.cfg.rtol * y[i].abs().max(y1[i].abs());
            err += (e / sc) * (e / sc);
        }
        let err = (err / dim.max(1) as f64).sqrt();
        Ok(if err.is_finite() { err } else { f64::INFINITY })
    }
}
