//! Figures of merit of a run.

use crate::closed_loop::Snapshot;
use serde::{Deserialize, Serialize};

/// Figures of merit of one run (SI units in the field names).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics<const M: usize = 2> {
    /// `C = ∫₀^{t_f} ‖f_H‖² dt`, summed over the axes, integrated with the state (N²·s).
    pub cost_c_n2s: f64,
    /// RMS of `‖e1‖` over the run (m).
    pub rms_e1_m: f64,
    /// Max of `‖e1‖` over every accepted step (continuous) or sample (sampled) (m).
    pub max_e1_m: f64,
    /// RMS of `‖e2‖` (m).
    pub rms_e2_m: f64,
    /// Max of `‖e2‖` (m).
    pub max_e2_m: f64,
    /// RMS of `‖e1‖` after the settle time (m). The four settled figures are NaN (`null` in
    /// JSON) when they cover nothing: a run that stopped before its settle time (see the run's
    /// `failure`), or — the RMS only — one that ended exactly at it.
    pub rms_e1_settled_m: f64,
    /// Max of `‖e1‖` after the settle time (m); NaN if the run stopped before it.
    pub max_e1_settled_m: f64,
    /// RMS of `‖e2‖` after the settle time (m); NaN as for `rms_e1_settled_m`.
    pub rms_e2_settled_m: f64,
    /// Max of `‖e2‖` after the settle time (m); NaN if the run stopped before it.
    pub max_e2_settled_m: f64,
    /// Peak `‖f_H‖` (N).
    pub peak_f_h_n: f64,
    /// Peak `‖τ‖` of the applied command (N).
    pub peak_tau_n: f64,
    /// `B_r` per axis at the end.
    #[serde(with = "crate::arrays")]
    pub final_b_r: [f64; M],
    /// `K_r` per axis at the end.
    #[serde(with = "crate::arrays")]
    pub final_k_r: [f64; M],
    /// Smallest `B_r` per axis over the run.
    #[serde(with = "crate::arrays")]
    pub min_b_r: [f64; M],
    /// Largest `B_r` per axis over the run.
    #[serde(with = "crate::arrays")]
    pub max_b_r: [f64; M],
    /// Smallest `K_r` per axis over the run.
    #[serde(with = "crate::arrays")]
    pub min_k_r: [f64; M],
    /// `min(κ_e − ‖e1‖)` over the run (m).
    pub min_barrier_margin_m: f64,
    /// The energy the stiffness changes put into the reference model (2),
    /// `Σ max(0, ½ ΔK_r x_b²)` over the accepted steps or samples (J): what a time-varying
    /// stiffness can inject at the port without any force from the human (beyond the paper;
    /// docs/theory.md, "Smooth, bounded and passive impedance").
    #[serde(default)]
    pub stiffening_energy_j: f64,
    /// The time the run reached (s).
    pub t_end_s: f64,
    /// Start of the settled window actually used (s).
    pub settle_from_s: f64,
}

impl<const M: usize> Metrics<M> {
    /// Every figure undefined (NaN): the figures of a run that did not take place.
    pub fn undefined() -> Self {
        let nan = f64::NAN;
        Self {
            cost_c_n2s: nan,
            rms_e1_m: nan,
            max_e1_m: nan,
            rms_e2_m: nan,
            max_e2_m: nan,
            rms_e1_settled_m: nan,
            max_e1_settled_m: nan,
            rms_e2_settled_m: nan,
            max_e2_settled_m: nan,
            peak_f_h_n: nan,
            peak_tau_n: nan,
            final_b_r: [nan; M],
            final_k_r: [nan; M],
            min_b_r: [nan; M],
            max_b_r: [nan; M],
            min_k_r: [nan; M],
            min_barrier_margin_m: nan,
            stiffening_energy_j: nan,
            t_end_s: nan,
            settle_from_s: nan,
        }
    }

    /// The figures as `(column, value)` pairs, in the order of the fields: the per-axis arrays
    /// as one column per axis (`final_b_r1`, `final_b_r2`, ...). The columns of a sweep's table.
    pub fn columns(&self) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        let mut scalar = |name: &str, v: f64| out.push((name.to_string(), v));
        scalar("cost_c_n2s", self.cost_c_n2s);
        scalar("rms_e1_m", self.rms_e1_m);
        scalar("max_e1_m", self.max_e1_m);
        scalar("rms_e2_m", self.rms_e2_m);
        scalar("max_e2_m", self.max_e2_m);
        scalar("rms_e1_settled_m", self.rms_e1_settled_m);
        scalar("max_e1_settled_m", self.max_e1_settled_m);
        scalar("rms_e2_settled_m", self.rms_e2_settled_m);
        scalar("max_e2_settled_m", self.max_e2_settled_m);
        scalar("peak_f_h_n", self.peak_f_h_n);
        scalar("peak_tau_n", self.peak_tau_n);
        for (name, a) in [
            ("final_b_r", self.final_b_r),
            ("final_k_r", self.final_k_r),
            ("min_b_r", self.min_b_r),
            ("max_b_r", self.max_b_r),
            ("min_k_r", self.min_k_r),
        ] {
            for (i, v) in a.iter().enumerate() {
                out.push((format!("{name}{}", i + 1), *v));
            }
        }
        let mut scalar = |name: &str, v: f64| out.push((name.to_string(), v));
        scalar("min_barrier_margin_m", self.min_barrier_margin_m);
        scalar("stiffening_energy_j", self.stiffening_energy_j);
        scalar("t_end_s", self.t_end_s);
        scalar("settle_from_s", self.settle_from_s);
        out
    }
}

/// `‖v‖` without overflow: the plain form, and the scaled one only when that overflows
/// (components beyond ~1e154 whose norm is still representable).
#[inline]
fn norm<const M: usize>(v: &nalgebra::SVector<f64, M>) -> f64 {
    let n = v.norm();
    if n < f64::INFINITY {
        n
    } else {
        v.iter().fold(0.0_f64, |acc, &c| acc.hypot(c))
    }
}

/// Running maxima and minima, updated at every accepted step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Tracker<const M: usize = 2> {
    settle: f64,
    settle_from: Option<f64>,
    quad_at_settle: [f64; 3],
    max_e1: f64,
    max_e2: f64,
    max_e1_s: f64,
    max_e2_s: f64,
    peak_f: f64,
    peak_tau: f64,
    #[serde(with = "crate::arrays")]
    min_b: [f64; M],
    #[serde(with = "crate::arrays")]
    max_b: [f64; M],
    #[serde(with = "crate::arrays")]
    min_k: [f64; M],
    min_margin: f64,
    #[serde(with = "crate::arrays")]
    final_b: [f64; M],
    #[serde(with = "crate::arrays")]
    final_k: [f64; M],
    /// `Σ max(0, ½ ΔK_r x_b²)` so far (`ΔK_r` against `final_k`, the previous update's).
    #[serde(default)]
    stiffening: f64,
}

impl<const M: usize> Tracker<M> {
    pub(crate) fn new(settle: f64) -> Self {
        Self {
            settle,
            settle_from: None,
            quad_at_settle: [0.0; 3],
            max_e1: 0.0,
            max_e2: 0.0,
            max_e1_s: 0.0,
            max_e2_s: 0.0,
            peak_f: 0.0,
            peak_tau: 0.0,
            min_b: [f64::INFINITY; M],
            max_b: [f64::NEG_INFINITY; M],
            min_k: [f64::INFINITY; M],
            min_margin: f64::INFINITY,
            final_b: [f64::NAN; M],
            final_k: [f64::NAN; M],
            stiffening: 0.0,
        }
    }

    #[inline]
    pub(crate) fn update(&mut self, s: &Snapshot<M>) {
        let e1 = norm(&s.e1);
        let e2 = norm(&s.e2);
        self.max_e1 = self.max_e1.max(e1);
        self.max_e2 = self.max_e2.max(e2);
        if s.t >= self.settle {
            self.max_e1_s = self.max_e1_s.max(e1);
            self.max_e2_s = self.max_e2_s.max(e2);
        }
        self.peak_f = self.peak_f.max(norm(&s.f_h));
        self.peak_tau = self.peak_tau.max(norm(&s.tau));
        for j in 0..M {
            self.min_b[j] = self.min_b[j].min(s.b_r[j]);
            self.max_b[j] = self.max_b[j].max(s.b_r[j]);
            self.min_k[j] = self.min_k[j].min(s.k_r[j]);
        }
        self.min_margin = self.min_margin.min(s.barrier_margin);
        // `final_k` still holds the previous update's K_r (NaN before the first: no increment).
        for j in 0..M {
            let dk = s.k_r[j] - self.final_k[j];
            if dk > 0.0 {
                self.stiffening += 0.5 * dk * s.e2[j] * s.e2[j];
            }
        }
        self.final_b = s.b_r.into();
        self.final_k = s.k_r.into();
    }

    /// Called at output times: the first at or after the settle time fixes the quadratures'
    /// offset for the settled RMS.
    pub(crate) fn at_output(&mut self, t: f64, y: &[f64], quad: usize, s: &Snapshot<M>) {
        if self.settle_from.is_none() && t >= self.settle {
            self.settle_from = Some(t);
            self.quad_at_settle = [y[quad], y[quad + 1], y[quad + 2]];
            // The state at the settle instant counts too.
            let e1 = norm(&s.e1);
            let e2 = norm(&s.e2);
            self.max_e1_s = self.max_e1_s.max(e1);
            self.max_e2_s = self.max_e2_s.max(e2);
        }
    }

    pub(crate) fn finish(&self, t0: f64, t_end: f64, y: &[f64], quad: usize) -> Metrics<M> {
        let span = (t_end - t0).max(f64::MIN_POSITIVE);
        let (settle_from, q0) = match self.settle_from {
            Some(ts) => (ts, self.quad_at_settle),
            None => (t_end, [y[quad], y[quad + 1], y[quad + 2]]),
        };
        let settled_span = t_end - settle_from;
        let settled_rms = |k: usize| {
            if settled_span > 0.0 {
                ((y[quad + k] - q0[k]).max(0.0) / settled_span).sqrt()
            } else {
                f64::NAN
            }
        };
        // No output time at or after the settle time: the settled window is empty.
        let settled_max = |m: f64| {
            if self.settle_from.is_some() {
                m
            } else {
                f64::NAN
            }
        };
        Metrics {
            cost_c_n2s: y[quad],
            rms_e1_m: (y[quad + 1] / span).sqrt(),
            max_e1_m: self.max_e1,
            rms_e2_m: (y[quad + 2] / span).sqrt(),
            max_e2_m: self.max_e2,
            rms_e1_settled_m: settled_rms(1),
            max_e1_settled_m: settled_max(self.max_e1_s),
            rms_e2_settled_m: settled_rms(2),
            max_e2_settled_m: settled_max(self.max_e2_s),
            peak_f_h_n: self.peak_f,
            peak_tau_n: self.peak_tau,
            final_b_r: self.final_b,
            final_k_r: self.final_k,
            min_b_r: self.min_b,
            max_b_r: self.max_b,
            min_k_r: self.min_k,
            min_barrier_margin_m: self.min_margin,
            stiffening_energy_j: self.stiffening,
            t_end_s: t_end,
            settle_from_s: settle_from,
        }
    }
}
