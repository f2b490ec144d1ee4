//! The Lyapunov functions (17), (25) and the constants α1, α2 of (22)-(23).
//!
//! These need the *true* Cartesian inertia `M(q)` and a constant `W1*`, which the controller does
//! not know: they are evaluated by tests and studies that have the plant, never by the loop.
//! The derivation is written out in `docs/theory.md`.

use crate::config::PoseLaw;
use crate::{ControlLaw, InnerLoop};
use nalgebra::{SMatrix, SVector};

/// `α1`, `α2` of (22): along any trajectory with `‖ε1‖ ≤ ε̄1` and `λ_max(M) ≤ m̄`,
/// `V̇ ≤ −α1 V + α2`, hence `V(t) ≤ (V(0) − α2/α1) e^{−α1 t} + α2/α1` (23).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LyapunovConstants {
    /// `α1 = min(2 λ_min(K1), λ_min(2Ks − I)/m̄, min_j σ_j Γ_j)` (1/s).
    pub alpha1: f64,
    /// `α2 = ½ (Σ_j σ_j ‖W1*_j‖² + ε̄1²)`.
    pub alpha2: f64,
}

impl LyapunovConstants {
    /// The ultimate bound `α2/α1` of (23).
    pub fn ultimate_bound(&self) -> f64 {
        self.alpha2 / self.alpha1
    }

    /// The envelope of (23): `(V(0) − α2/α1) e^{−α1 t} + α2/α1`.
    pub fn envelope(&self, v0: f64, t: f64) -> f64 {
        let b = self.ultimate_bound();
        (v0 - b) * (-self.alpha1 * t).exp() + b
    }
}

/// Lemma 1: `ln(1/(1 − χ²)) < χ²/(1 − χ²)` for `0 < |χ| < 1` (equality at `χ = 0`). Returns
/// whether the inequality (non-strict) holds at `χ`, evaluated in a cancellation-free form.
pub fn lemma1_holds(chi: f64) -> bool {
    let c2 = chi * chi;
    if c2 >= 1.0 {
        return false;
    }
    let lhs = -(-c2).ln_1p();
    let rhs = c2 / (1.0 - c2);
    lhs <= rhs
}

/// `½ ln(κ²/(κ² − e²))` for `e² = e_sq`, `+∞` at or beyond the bound.
fn barrier_potential(e_sq: f64, kappa: f64) -> f64 {
    let chi2 = e_sq / (kappa * kappa);
    if chi2 >= 1.0 {
        return f64::INFINITY;
    }
    -0.5 * (-chi2).ln_1p()
}

impl<const N: usize> InnerLoop<N> {
    /// The Lyapunov function of the law in force: (25) for the barrier law,
    /// `V = ½ ln(κ_e²/(κ_e² − e1ᵀe1)) + ½ e_sᵀ M e_s + ½ Σ_j Γ_j⁻¹ ‖W1*_j − Ŵ1_j‖²`, and (17)
    /// for (14), with `½ e1ᵀe1` as the first term. `+∞` when `‖e1‖ ≥ κ_e` under (24). On a pose
    /// task the barrier term is one per kind of error, `½ ln(κ_e²/(κ_e² − ‖e1_p‖²)) +
    /// ½ ln(κ_o²/(κ_o² − ‖e1_o‖²))`, and `M` is the tool's operational-space inertia for the
    /// twist (docs/theory.md, "The whole pose"). Under a fixed rotational impedance the
    /// orientation's rows have no term of the scheme's (its `e_s` rows and weights still enter
    /// as given): the function is the position's.
    ///
    /// `w1` and `w_star` are axis-major weight vectors of length [`Self::weight_len`]; `m` is the
    /// true Cartesian inertia at the current configuration.
    pub fn lyapunov(
        &self,
        w1: &[f64],
        w_star: &[f64],
        e1: &SVector<f64, N>,
        es: &SVector<f64, N>,
        m: &SMatrix<f64, N, N>,
    ) -> f64 {
        let (p, o) = (e1.rows(0, N.min(3)), e1.rows(N.min(3), N - N.min(3)));
        let e1_term = match (self.law(), self.pose) {
            (ControlLaw::Quadratic, Some(PoseLaw::Fixed { .. })) => 0.5 * p.norm_squared(),
            (ControlLaw::Quadratic, _) => 0.5 * e1.norm_squared(),
            (ControlLaw::Barrier, None) => barrier_potential(e1.norm_squared(), self.kappa_e()),
            (ControlLaw::Barrier, Some(PoseLaw::Fixed { .. })) => {
                barrier_potential(p.norm_squared(), self.kappa_e())
            }
            (ControlLaw::Barrier, Some(PoseLaw::Scheme { kappa_o })) => {
                barrier_potential(p.norm_squared(), self.kappa_e())
                    + barrier_potential(o.norm_squared(), kappa_o)
            }
        };
        let s = self.network().nodes();
        let mut w_term = 0.0;
        for j in 0..N {
            let d2: f64 = w_star[j * s..(j + 1) * s]
                .iter()
                .zip(&w1[j * s..(j + 1) * s])
                .map(|(a, b)| (a - b) * (a - b))
                .sum();
            w_term += 0.5 * d2 / self.gamma()[j];
        }
        e1_term + 0.5 * es.dot(&(m * es)) + w_term
    }

    /// `α1`, `α2` of (22) for an upper bound `lambda_max_m` of `λ_max(M)` along the trajectory,
    /// a constant `W1*` (axis-major) and a bound `eps_bar` of `‖ε1‖ = ‖Mẍ_r + Cẋ_r + G − W1*ᵀh1‖`.
    /// The same constants hold for (17) and (25) (Lemma 1; see `docs/theory.md`).
    pub fn lyapunov_constants(
        &self,
        lambda_max_m: f64,
        w_star: &[f64],
        eps_bar: f64,
    ) -> LyapunovConstants {
        let k1_min = self.k1().min();
        let ks_min = self.ks().min();
        let s = self.network().nodes();
        let mut sg_min = f64::INFINITY;
        let mut w_sq = 0.0;
        for j in 0..N {
            sg_min = sg_min.min(self.sigma()[j] * self.gamma()[j]);
            let n2: f64 = w_star[j * s..(j + 1) * s].iter().map(|w| w * w).sum();
            w_sq += self.sigma()[j] * n2;
        }
        LyapunovConstants {
            alpha1: (2.0 * k1_min)
                .min((2.0 * ks_min - 1.0) / lambda_max_m)
                .min(sg_min),
            alpha2: 0.5 * (w_sq + eps_bar * eps_bar),
        }
    }
}
