//! The check of Theorems 1 and 2 along a computed trajectory, for any number of task axes: the
//! planar arm's (`lyapunov.rs`) and the Panda's (`lyapunov_panda.rs`). Derivation in
//! docs/theory.md.

use super::probe::Accepted;
use hri_blf::{ControlLaw, InnerLoop};
use hri_scenarios::Snapshot;
use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;
use std::ops::Range;

/// What the check needs at one accepted step.
pub struct Point<const N: usize> {
    /// Time (s).
    pub t: f64,
    /// `e1`, `e_s`.
    pub e1: SVector<f64, N>,
    /// `e_s`.
    pub es: SVector<f64, N>,
    /// The inner network's input per axis, `Z1_j`.
    pub z1: [[f64; 6]; N],
    /// `Ŵ1`.
    pub w1: Vec<f64>,
    /// The function the network stands for (`M ẍ_r + C ẋ_r + G`, or its redundant-arm form).
    pub target: SVector<f64, N>,
    /// The task-space inertia at the step.
    pub inertia: SMatrix<f64, N, N>,
    /// Its largest eigenvalue.
    pub lambda_max: f64,
}

/// The per-axis input `Z1` of the paper (`e1, e2, ė1, ẋ_r, ẍ_r, e_s`) from a snapshot.
pub fn z1<const N: usize>(s: &Snapshot<N>, j: usize) -> [f64; 6] {
    [
        s.e1[j],
        s.e2[j],
        s.e1_dot[j],
        s.xr_dot[j],
        s.xr_ddot[j],
        s.es[j],
    ]
}

/// The check's points of a run's accepted steps, `Ŵ1` at `w1` in the state, and per step
/// `target` = (the function the network stands for, the true task-space inertia, its largest
/// eigenvalue).
pub fn points<const N: usize>(
    steps: &[Accepted<N>],
    w1: Range<usize>,
    target: impl Fn(&Accepted<N>) -> (SVector<f64, N>, SMatrix<f64, N, N>, f64),
) -> Vec<Point<N>> {
    steps
        .iter()
        .map(|a| {
            let (target, inertia, lambda_max) = target(a);
            Point {
                t: a.s.t,
                e1: a.s.e1,
                es: a.s.es,
                z1: std::array::from_fn(|j| z1(&a.s, j)),
                w1: a.y[w1.clone()].to_vec(),
                target,
                inertia,
                lambda_max,
            }
        })
        .collect()
}

/// `‖e1‖ < κ_e` (barrier law), `V ≤ V(0) + α2/α1` and the envelope (23) at every point, with
/// `ε̄1` and `λ_max` measured over the points for the constant `w_star`.
pub fn check<const N: usize>(
    inner: &InnerLoop<N>,
    points: &[Point<N>],
    w_star: &[f64],
) -> Result<(), TestCaseError> {
    let net = inner.network();
    let sn = net.nodes();
    let mut eps_bar = 0.0f64;
    let mut lmax = 0.0f64;
    for p in points {
        let mut approx = SVector::<f64, N>::zeros();
        for j in 0..N {
            let h = net.activations(&p.z1[j]).unwrap();
            approx[j] = hri_rbf::dot(&w_star[j * sn..(j + 1) * sn], &h);
        }
        eps_bar = eps_bar.max((p.target - approx).norm());
        lmax = lmax.max(p.lambda_max);
    }
    let k = inner.lyapunov_constants(lmax, w_star, eps_bar);
    let p0 = &points[0];
    let v0 = inner.lyapunov(&p0.w1, w_star, &p0.e1, &p0.es, &p0.inertia);
    let bound = v0 + k.ultimate_bound();
    for p in points {
        let v = inner.lyapunov(&p.w1, w_star, &p.e1, &p.es, &p.inertia);
        // Slack for integration error only (rtol 1e-9 on the state).
        let slack = 1e-7 * (1.0 + bound.abs());
        prop_assert!(
            v <= bound + slack,
            "t = {}: V = {v} > V(0) + α2/α1 = {bound}",
            p.t
        );
        let env = k.envelope(v0, p.t);
        prop_assert!(
            v <= env + slack,
            "t = {}: V = {v} above the envelope (23) {env} (α1 = {}, α2 = {})",
            p.t,
            k.alpha1,
            k.alpha2
        );
        if inner.law() == ControlLaw::Barrier {
            prop_assert!(
                p.e1.norm() < inner.kappa_e(),
                "t = {}: ‖e1‖ = {} ≥ κ_e",
                p.t,
                p.e1.norm()
            );
        }
    }
    Ok(())
}

/// `W1*`, axis by axis, the ridge-regularised (`0.1 · n`) least-squares fit of the target on
/// the points' own inputs.
pub fn fit<const N: usize>(inner: &InnerLoop<N>, points: &[Point<N>]) -> Vec<f64> {
    let sn = inner.network().nodes();
    let mut w_star = vec![0.0; inner.weight_len()];
    for j in 0..N {
        let inputs: Vec<f64> = points.iter().flat_map(|p| p.z1[j]).collect();
        let targets: Vec<f64> = points.iter().map(|p| p.target[j]).collect();
        let fit = hri_rbf::fit_least_squares(
            inner.network(),
            &inputs,
            &targets,
            1e-1 * points.len() as f64,
        )
        .unwrap();
        w_star[j * sn..(j + 1) * sn].copy_from_slice(&fit.weights);
    }
    w_star
}

/// Both checks of a run: for `W1* = 0` and for the fit.
pub fn check_both<const N: usize>(
    inner: &InnerLoop<N>,
    points: &[Point<N>],
) -> Result<(), TestCaseError> {
    check(inner, points, &vec![0.0; inner.weight_len()])?;
    check(inner, points, &fit(inner, points))
}
