//! The classical fixed-step fourth-order Runge-Kutta method.

use crate::{OdeSystem, SimConfigError, SimError, Stats, check_finite, positive};

/// Fixed-step RK4 with pre-allocated stage buffers.
///
/// Each step ends with one evaluation of `f` at the new point, which is both the first stage of
/// the next step (so a step costs four evaluations) and what lets [`OdeSystem::after_step`] reuse
/// the last evaluation.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Rk4 {
    dt: f64,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
    k1_valid: bool,
    k1_t: f64,
    stats: Stats,
}

impl Rk4 {
    /// An integrator for a system of dimension `dim` with nominal step `dt_s > 0`.
    pub fn new(dim: usize, dt_s: f64) -> Result<Self, SimConfigError> {
        positive("dt_s", dt_s)?;
        Ok(Self {
            dt: dt_s,
            k1: vec![0.0; dim],
            k2: vec![0.0; dim],
            k3: vec![0.0; dim],
            k4: vec![0.0; dim],
            tmp: vec![0.0; dim],
            k1_valid: false,
            k1_t: f64::NAN,
            stats: Stats::default(),
        })
    }

    /// The nominal step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Forget the cached first stage (call after changing the system's held inputs).
    pub fn invalidate(&mut self) {
        self.k1_valid = false;
    }

    /// Counters so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Advance from `t` to `t1` in `n = round((t1 − t)/dt)` equal steps (at least one), so the
    /// nominal step is kept exactly when the span is a multiple of it.
    pub fn advance<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &mut [f64],
        t1: f64,
    ) -> Result<(), SimError<S::Fault>> {
        let span = t1 - t;
        if span <= 0.0 {
            return Ok(());
        }
        let n = ((span / self.dt).round() as u64).max(1);
        let h = span / n as f64;
        if !(self.k1_valid && self.k1_t == t) {
            self.eval(sys, t, y, Stage::K1)?;
        }
        for i in 0..n {
            let ti = if i == 0 { t } else { t + i as f64 * h };
            let tn = if i + 1 == n {
                t1
            } else {
                t + (i + 1) as f64 * h
            };
            axpy_into(&mut self.tmp, y, 0.5 * h, &self.k1);
            self.eval_tmp(sys, ti + 0.5 * h, Stage::K2)?;
            axpy_into(&mut self.tmp, y, 0.5 * h, &self.k2);
            self.eval_tmp(sys, ti + 0.5 * h, Stage::K3)?;
            axpy_into(&mut self.tmp, y, h, &self.k3);
            self.eval_tmp(sys, tn, Stage::K4)?;
            // The update and its finiteness flag in one pass (indexed over equal-length
            // re-slices, the form LLVM vectorises; bit-identical to the textbook loop). The
            // same pass keeps the old state in the stage buffer (one store per element, cheaper
            // than a copy), so that a non-finite result can put `y` back at the last accepted
            // state: the contract of `Integrator::advance`.
            let h6 = h / 6.0;
            let m = y.len();
            let (k1, k2, k3, k4) = (&self.k1[..m], &self.k2[..m], &self.k3[..m], &self.k4[..m]);
            let saved = &mut self.tmp[..m];
            let mut flags = 0u64;
            for j in 0..m {
                let old = y[j];
                let v = old + h6 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
                saved[j] = old;
                y[j] = v;
                flags |= crate::nonfinite_flag(v);
            }
            if flags != 0 {
                if let Err(e) = check_finite(tn, y) {
                    y.copy_from_slice(saved);
                    return Err(e);
                }
            }
            self.stats.accepted += 1;
            // First stage of the next step, and the evaluation `after_step` may reuse.
            self.k1_valid = false;
            self.eval(sys, tn, y, Stage::K1)?;
            sys.after_step(tn, y)
                .map_err(|fault| SimError::Fault { t: tn, fault })?;
        }
        Ok(())
    }

    fn eval<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        stage: Stage,
    ) -> Result<(), SimError<S::Fault>> {
        self.stats.rhs_evals += 1;
        let out = match stage {
            Stage::K1 => &mut self.k1,
            Stage::K2 => &mut self.k2,
            Stage::K3 => &mut self.k3,
            Stage::K4 => &mut self.k4,
        };
        sys.rhs(t, y, out)
            .map_err(|fault| SimError::Fault { t, fault })?;
        if stage == Stage::K1 {
            self.k1_valid = true;
            self.k1_t = t;
        }
        Ok(())
    }

    fn eval_tmp<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        stage: Stage,
    ) -> Result<(), SimError<S::Fault>> {
        let tmp = std::mem::take(&mut self.tmp);
        let r = self.eval(sys, t, &tmp, stage);
        self.tmp = tmp;
        r
    }
}

/// `out = y + a k`, element-wise (equal-length re-slices: no bounds checks, vectorised).
#[inline]
fn axpy_into(out: &mut [f64], y: &[f64], a: f64, k: &[f64]) {
    let m = out.len().min(y.len()).min(k.len());
    let (out, y, k) = (&mut out[..m], &y[..m], &k[..m]);
    for j in 0..m {
        out[j] = y[j] + a * k[j];
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Stage {
    K1,
    K2,
    K3,
    K4,
}
