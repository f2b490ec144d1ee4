//! Offline least-squares fit of RBF weights (a computable stand-in for `W*` of eq. (8)).

use crate::{RbfError, RbfNetwork, dot};
use nalgebra::{DMatrix, DVector};

/// The result of [`fit_least_squares`].
#[derive(Debug, Clone, PartialEq)]
pub struct LeastSquaresFit {
    /// Fitted weights `W*` (length `nodes`).
    pub weights: Vec<f64>,
    /// Residuals `f(Z_k) − W*ᵀh(Z_k)` on the samples, in sample order.
    pub residuals: Vec<f64>,
    /// Sup residual on the samples, `ε̄ = max_k |f(Z_k) − W*ᵀh(Z_k)|` (the bound of eq. (5)
    /// measured on the data).
    pub eps_bar: f64,
    /// Root-mean-square residual.
    pub rms: f64,
}

/// Fit weights `W*` minimising `Σ_k (f_k − Wᵀh(Z_k))² + ridge · ‖W‖²` over samples `Z_k`.
///
/// `inputs` holds the samples row by row (`n × dim`, sample `k` at `inputs[k*dim..]`), `targets`
/// the `n` values `f_k`. `ridge ≥ 0` is a Tikhonov term: Gaussian design matrices are usually
/// badly conditioned, and a small ridge (e.g. `1e-10 · n`) keeps the weights from exploding
/// without changing the residual noticeably; with `ridge = 0` there must be at least `nodes`
/// samples. Solved by the singular-value decomposition of the (augmented) design matrix
/// (nalgebra), so the normal equations and their squared condition number are never formed, and
/// a rank-deficient design gives the minimum-norm solution.
///
/// Eq. (8) defines `W*` as the *minimax* weights; the least-squares weights are a valid constant
/// `W*` for the Lyapunov analysis of (17)-(23), which holds for any constant `W*` once `ε̄`
/// bounds the residual along the run.
pub fn fit_least_squares(
    net: &RbfNetwork,
    inputs: &[f64],
    targets: &[f64],
    ridge: f64,
) -> Result<LeastSquaresFit, RbfError> {
    check_samples(net, inputs, targets, ridge)?;
    let (dim, s, n) = (net.dim(), net.nodes(), targets.len());
    let extra = if ridge > 0.0 { s } else { 0 };
    let rows = n + extra;
    let mut h = vec![0.0; s];
    let mut design = DMatrix::<f64>::zeros(rows, s);
    for k in 0..n {
        net.activations_into(&inputs[k * dim..(k + 1) * dim], &mut h)?;
        for (j, &hj) in h.iter().enumerate() {
            design[(k, j)] = hj;
        }
    }
    let sq = ridge.sqrt();
    for j in 0..extra {
        design[(n + j, j)] = sq;
    }
    let mut rhs = DVector::<f64>::zeros(rows);
    for (k, &t) in targets.iter().enumerate() {
        rhs[k] = t;
    }
    let svd = design.svd(true, true);
    // Singular values below this relative cut-off are treated as zero (rank deficiency).
    let cutoff = svd.singular_values.max() * f64::EPSILON * rows.max(s) as f64;
    let weights: Vec<f64> = match svd.solve(&rhs, cutoff) {
        Ok(w) => w.iter().copied().collect(),
        Err(_) => return Err(RbfError::FitFailed { ridge }),
    };
    if weights.iter().any(|w| !w.is_finite()) {
        return Err(RbfError::FitFailed { ridge });
    }
    let mut residuals = Vec::with_capacity(n);
    for k in 0..n {
        net.activations_into(&inputs[k * dim..(k + 1) * dim], &mut h)?;
        residuals.push(targets[k] - dot(&weights, &h));
    }
    let eps_bar = residuals.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    let rms = (residuals.iter().map(|r| r * r).sum::<f64>() / n as f64).sqrt();
    Ok(LeastSquaresFit {
        weights,
        residuals,
        eps_bar,
        rms,
    })
}

/// The samples of [`fit_least_squares`]: `n × dim` inputs for `n` targets, all finite, a ridge
/// ≥ 0, and with no ridge at least as many samples as nodes.
fn check_samples(
    net: &RbfNetwork,
    inputs: &[f64],
    targets: &[f64],
    ridge: f64,
) -> Result<(), RbfError> {
    let dim = net.dim();
    let s = net.nodes();
    let n = targets.len();
    if inputs.len() != n * dim {
        return Err(RbfError::Length {
            what: "inputs",
            expected: n * dim,
            got: inputs.len(),
        });
    }
    if !(ridge.is_finite() && ridge >= 0.0) {
        return Err(RbfError::NotPositive {
            field: "ridge",
            value: ridge,
        });
    }
    if ridge == 0.0 && n < s {
        return Err(RbfError::TooFew {
            field: "samples",
            min: s,
            value: n,
        });
    }
    if n == 0 {
        return Err(RbfError::TooFew {
            field: "samples",
            min: 1,
            value: 0,
        });
    }
    if let Some(&bad) = inputs.iter().chain(targets).find(|v| !v.is_finite()) {
        return Err(RbfError::NonFinite {
            field: "samples",
            value: bad,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Width;

    #[test]
    fn exact_network_function_is_recovered() {
        let net = RbfNetwork::even_diagonal(1, 6, -1.0, 1.0, Width::Shared(0.5)).unwrap();
        let w_true = [0.3, -1.0, 2.0, 0.5, -0.2, 1.1];
        let xs: Vec<f64> = (0..200).map(|k| -1.2 + 2.4 * k as f64 / 199.0).collect();
        let ys: Vec<f64> = xs
            .iter()
            .map(|x| dot(&w_true, &net.activations(&[*x]).unwrap()))
            .collect();
        let fit = fit_least_squares(&net, &xs, &ys, 0.0).unwrap();
        for (a, b) in fit.weights.iter().zip(&w_true) {
            assert!((a - b).abs() < 1e-6, "{a} vs {b}");
        }
        assert!(fit.eps_bar < 1e-8);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let net = RbfNetwork::even_diagonal(2, 4, -1.0, 1.0, Width::Shared(1.0)).unwrap();
        assert!(matches!(
            fit_least_squares(&net, &[0.0; 3], &[0.0; 2], 0.0),
            Err(RbfError::Length { .. })
        ));
        assert!(matches!(
            fit_least_squares(&net, &[0.0; 4], &[0.0; 2], 0.0),
            Err(RbfError::TooFew { .. })
        ));
        assert!(matches!(
            fit_least_squares(&net, &[0.0, f64::NAN], &[0.0], 1e-6),
            Err(RbfError::NonFinite { .. })
        ));
        assert!(fit_least_squares(&net, &[0.0; 4], &[1.0; 2], -1.0).is_err());
    }
}
