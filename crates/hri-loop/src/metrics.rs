//! Figures of merit of a run.

use crate::closed_loop::Snapshot;
use serde::{Deserialize, Serialize};

/// Figures of merit of one run (SI units in the field names).
///
/// On the pose task (`M = 6`, beyond the paper) the scalar figures here are the position's
/// (the first three rows: N, m) and [`Self::orientation`] holds the orientation's (the last
/// three: N·m, rad), so that no norm mixes units; the per-axis arrays keep all six axes.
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
    /// The orientation's figures on the pose task (`M = 6`); `None` (absent in JSON) on a
    /// position task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<OrientationMetrics>,
    /// The force estimate's figures when the controller is not given the exact force
    /// (`[sensing]`, beyond the paper; `C` above is always of the true force); `None` (absent
    /// in JSON) with the exact force.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing: Option<crate::sensing::SensingMetrics>,
}

/// The orientation's figures of merit of a pose run (beyond the paper): the torque about the
/// tool and the geodesic errors `e1_o = log(R_m Rᵀ)`, `e2_o` (docs/theory.md, "The whole
/// pose"), as [`Metrics`]' position figures are of the force and `e1`, `e2`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrientationMetrics {
    /// `∫₀^{t_f} ‖τ_H‖² dt` of the human's torque, integrated with the state (N²·m²·s).
    pub cost_torque_n2m2s: f64,
    /// RMS of `‖e1_o‖` over the run (rad).
    pub rms_e1_rad: f64,
    /// Max of `‖e1_o‖` (rad).
    pub max_e1_rad: f64,
    /// RMS of `‖e2_o‖` (rad).
    pub rms_e2_rad: f64,
    /// Max of `‖e2_o‖` (rad).
    pub max_e2_rad: f64,
    /// RMS of `‖e1_o‖` after the settle time (rad); NaN as [`Metrics::rms_e1_settled_m`].
    pub rms_e1_settled_rad: f64,
    /// Max of `‖e1_o‖` after the settle time (rad); NaN if the run stopped before it.
    pub max_e1_settled_rad: f64,
    /// RMS of `‖e2_o‖` after the settle time (rad).
    pub rms_e2_settled_rad: f64,
    /// Max of `‖e2_o‖` after the settle time (rad).
    pub max_e2_settled_rad: f64,
    /// Peak `‖τ_H‖` of the human's torque (N·m).
    pub peak_torque_h_n_m: f64,
    /// Peak `‖τ‖` of the command's torque rows (N·m).
    pub peak_tau_n_m: f64,
    /// `min(κ_o − ‖e1_o‖)` over the run (rad); `+∞` without the orientation's barrier (a
    /// fixed rotational impedance, or law (14)).
    pub min_barrier_margin_rad: f64,
}

impl OrientationMetrics {
    fn of(k: KindFigures) -> Self {
        Self {
            cost_torque_n2m2s: k.cost,
            rms_e1_rad: k.rms_e1,
            max_e1_rad: k.max_e1,
            rms_e2_rad: k.rms_e2,
            max_e2_rad: k.max_e2,
            rms_e1_settled_rad: k.rms_e1_settled,
            max_e1_settled_rad: k.max_e1_settled,
            rms_e2_settled_rad: k.rms_e2_settled,
            max_e2_settled_rad: k.max_e2_settled,
            peak_torque_h_n_m: k.peak_f,
            peak_tau_n_m: k.peak_tau,
            min_barrier_margin_rad: k.min_margin,
        }
    }

    /// Every figure undefined (NaN).
    fn undefined() -> Self {
        let nan = f64::NAN;
        Self::of(KindFigures {
            cost: nan,
            rms_e1: nan,
            max_e1: nan,
            rms_e2: nan,
            max_e2: nan,
            rms_e1_settled: nan,
            max_e1_settled: nan,
            rms_e2_settled: nan,
            max_e2_settled: nan,
            peak_f: nan,
            peak_tau: nan,
            min_margin: nan,
        })
    }

    /// The figures as `(column, value)` pairs in the order of the fields, each column's name
    /// prefixed `o_` where it would otherwise repeat a position column's.
    fn columns(&self) -> [(&'static str, f64); 12] {
        [
            ("cost_torque_n2m2s", self.cost_torque_n2m2s),
            ("rms_e1_o_rad", self.rms_e1_rad),
            ("max_e1_o_rad", self.max_e1_rad),
            ("rms_e2_o_rad", self.rms_e2_rad),
            ("max_e2_o_rad", self.max_e2_rad),
            ("rms_e1_o_settled_rad", self.rms_e1_settled_rad),
            ("max_e1_o_settled_rad", self.max_e1_settled_rad),
            ("rms_e2_o_settled_rad", self.rms_e2_settled_rad),
            ("max_e2_o_settled_rad", self.max_e2_settled_rad),
            ("peak_torque_h_n_m", self.peak_torque_h_n_m),
            ("peak_tau_o_n_m", self.peak_tau_n_m),
            ("min_barrier_margin_o_rad", self.min_barrier_margin_rad),
        ]
    }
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
            orientation: is_pose(M).then(OrientationMetrics::undefined),
            sensing: None,
        }
    }

    /// The figures as `(column, value)` pairs, in the order of the fields: the per-axis arrays
    /// as one column per axis (`final_b_r1`, `final_b_r2`, ...), a pose run's orientation
    /// figures last. The columns of a sweep's table.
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
        if let Some(o) = &self.orientation {
            out.extend(o.columns().map(|(n, v)| (n.to_string(), v)));
        }
        if let Some(s) = &self.sensing {
            out.extend(s.columns());
        }
        out
    }
}

/// Whether a task of `M` axes is the pose task: three position rows (m, N), then three
/// orientation rows (rad, N·m) — beyond the paper. Its figures are kept apart by kind, so that
/// units never mix in one norm.
#[inline]
pub(crate) const fn is_pose(m: usize) -> bool {
    m == 6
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

/// `‖v‖` of a slice, as [`norm`].
#[inline]
fn norm_of(v: &[f64]) -> f64 {
    let n = v.iter().map(|c| c * c).sum::<f64>().sqrt();
    if n < f64::INFINITY {
        n
    } else {
        v.iter().fold(0.0_f64, |acc, &c| acc.hypot(c))
    }
}

/// `‖v‖` by kind, `[position, orientation]`: on the pose task rows `0..3` and `3..6`;
/// otherwise every row, and 0.
#[inline]
pub(crate) fn norm_by_kind<const M: usize>(v: &nalgebra::SVector<f64, M>) -> [f64; 2] {
    if is_pose(M) {
        let (p, o) = v.as_slice().split_at(3);
        [norm_of(p), norm_of(o)]
    } else {
        [norm(v), 0.0]
    }
}

/// `‖v‖²` by kind, as [`norm_by_kind`].
#[inline]
pub(crate) fn sq_by_kind<const M: usize>(v: &nalgebra::SVector<f64, M>) -> [f64; 2] {
    if is_pose(M) {
        let (p, o) = v.as_slice().split_at(3);
        let sq = |a: &[f64]| a.iter().map(|c| c * c).sum::<f64>();
        [sq(p), sq(o)]
    } else {
        [v.norm_squared(), 0.0]
    }
}

/// The running maxima of one kind of a task's rows (position, or a pose's orientation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Peaks {
    quad_at_settle: [f64; 3],
    max_e1: f64,
    max_e2: f64,
    max_e1_s: f64,
    max_e2_s: f64,
    peak_f: f64,
    peak_tau: f64,
    min_margin: f64,
}

impl Peaks {
    const fn new() -> Self {
        Self {
            quad_at_settle: [0.0; 3],
            max_e1: 0.0,
            max_e2: 0.0,
            max_e1_s: 0.0,
            max_e2_s: 0.0,
            peak_f: 0.0,
            peak_tau: 0.0,
            min_margin: f64::INFINITY,
        }
    }

    /// `[‖e1‖, ‖e2‖, ‖f_H‖, ‖τ‖, margin]` of this kind at an accepted step or sample.
    #[inline]
    fn update(&mut self, [e1, e2, f, tau, margin]: [f64; 5], settled: bool) {
        self.max_e1 = self.max_e1.max(e1);
        self.max_e2 = self.max_e2.max(e2);
        if settled {
            self.max_e1_s = self.max_e1_s.max(e1);
            self.max_e2_s = self.max_e2_s.max(e2);
        }
        self.peak_f = self.peak_f.max(f);
        self.peak_tau = self.peak_tau.max(tau);
        self.min_margin = self.min_margin.min(margin);
    }

    /// The settle instant: the quadratures there, and the errors at it.
    fn settle(&mut self, quad: &[f64], e1: f64, e2: f64) {
        self.quad_at_settle.copy_from_slice(quad);
        self.max_e1_s = self.max_e1_s.max(e1);
        self.max_e2_s = self.max_e2_s.max(e2);
    }

    /// The kind's figures from its quadratures `quad` at the end, the run's `span` and the
    /// settled window (`None` when it covers nothing).
    fn figures(&self, quad: &[f64], span: f64, settled: Option<(f64, [f64; 3])>) -> KindFigures {
        let rms = |k: usize| (quad[k] / span).sqrt();
        let settled_rms = |k: usize| match settled {
            Some((w, q0)) if w > 0.0 => ((quad[k] - q0[k]).max(0.0) / w).sqrt(),
            _ => f64::NAN,
        };
        let settled_max = |m: f64| if settled.is_some() { m } else { f64::NAN };
        KindFigures {
            cost: quad[0],
            rms_e1: rms(1),
            max_e1: self.max_e1,
            rms_e2: rms(2),
            max_e2: self.max_e2,
            rms_e1_settled: settled_rms(1),
            max_e1_settled: settled_max(self.max_e1_s),
            rms_e2_settled: settled_rms(2),
            max_e2_settled: settled_max(self.max_e2_s),
            peak_f: self.peak_f,
            peak_tau: self.peak_tau,
            min_margin: self.min_margin,
        }
    }
}

/// One kind's figures, before they take their units' names.
struct KindFigures {
    cost: f64,
    rms_e1: f64,
    max_e1: f64,
    rms_e2: f64,
    max_e2: f64,
    rms_e1_settled: f64,
    max_e1_settled: f64,
    rms_e2_settled: f64,
    max_e2_settled: f64,
    peak_f: f64,
    peak_tau: f64,
    min_margin: f64,
}

/// Running maxima and minima, updated at every accepted step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Tracker<const M: usize = 2> {
    settle: f64,
    settle_from: Option<f64>,
    /// The position's (every row's, off the pose task).
    #[serde(flatten)]
    pos: Peaks,
    /// The orientation's, on the pose task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rot: Option<Peaks>,
    #[serde(with = "crate::arrays")]
    min_b: [f64; M],
    #[serde(with = "crate::arrays")]
    max_b: [f64; M],
    #[serde(with = "crate::arrays")]
    min_k: [f64; M],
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
            pos: Peaks::new(),
            rot: is_pose(M).then(Peaks::new),
            min_b: [f64::INFINITY; M],
            max_b: [f64::NEG_INFINITY; M],
            min_k: [f64::INFINITY; M],
            final_b: [f64::NAN; M],
            final_k: [f64::NAN; M],
            stiffening: 0.0,
        }
    }

    #[inline]
    pub(crate) fn update(&mut self, s: &Snapshot<M>) {
        let ([e1, e1_o], [e2, e2_o]) = (norm_by_kind(&s.e1), norm_by_kind(&s.e2));
        let ([f, f_o], [tau, tau_o]) = (norm_by_kind(&s.f_h), norm_by_kind(&s.tau));
        let settled = s.t >= self.settle;
        self.pos.update([e1, e2, f, tau, s.barrier_margin], settled);
        if let Some(rot) = &mut self.rot {
            rot.update([e1_o, e2_o, f_o, tau_o, s.orientation_margin], settled);
        }
        for j in 0..M {
            self.min_b[j] = self.min_b[j].min(s.b_r[j]);
            self.max_b[j] = self.max_b[j].max(s.b_r[j]);
            self.min_k[j] = self.min_k[j].min(s.k_r[j]);
        }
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
    /// offset for the settled RMS. The quadratures start at `y[quad]`.
    pub(crate) fn at_output(&mut self, t: f64, y: &[f64], quad: usize, s: &Snapshot<M>) {
        if self.settle_from.is_none() && t >= self.settle {
            self.settle_from = Some(t);
            // The state at the settle instant counts too.
            let ([e1, e1_o], [e2, e2_o]) = (norm_by_kind(&s.e1), norm_by_kind(&s.e2));
            self.pos.settle(&y[quad..quad + 3], e1, e2);
            if let Some(rot) = &mut self.rot {
                rot.settle(&y[quad + 3..quad + 6], e1_o, e2_o);
            }
        }
    }

    pub(crate) fn finish(&self, t0: f64, t_end: f64, y: &[f64], quad: usize) -> Metrics<M> {
        let span = (t_end - t0).max(f64::MIN_POSITIVE);
        // No output time at or after the settle time: the settled window is empty.
        let window = |p: &Peaks| self.settle_from.map(|ts| (t_end - ts, p.quad_at_settle));
        let p = self
            .pos
            .figures(&y[quad..quad + 3], span, window(&self.pos));
        let orientation = self
            .rot
            .map(|r| OrientationMetrics::of(r.figures(&y[quad + 3..quad + 6], span, window(&r))));
        Metrics {
            cost_c_n2s: p.cost,
            rms_e1_m: p.rms_e1,
            max_e1_m: p.max_e1,
            rms_e2_m: p.rms_e2,
            max_e2_m: p.max_e2,
            rms_e1_settled_m: p.rms_e1_settled,
            max_e1_settled_m: p.max_e1_settled,
            rms_e2_settled_m: p.rms_e2_settled,
            max_e2_settled_m: p.max_e2_settled,
            peak_f_h_n: p.peak_f,
            peak_tau_n: p.peak_tau,
            final_b_r: self.final_b,
            final_k_r: self.final_k,
            min_b_r: self.min_b,
            max_b_r: self.max_b,
            min_k_r: self.min_k,
            min_barrier_margin_m: p.min_margin,
            stiffening_energy_j: self.stiffening,
            t_end_s: t_end,
            settle_from_s: self.settle_from.unwrap_or(t_end),
            orientation,
            sensing: None,
        }
    }
}
