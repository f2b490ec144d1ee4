//! Property tests of the RBF network (eqs. (6)-(7)) and of the least-squares fit.

use hri_rbf::{RbfNetwork, Width, fit_least_squares};
use proptest::prelude::*;

/// The stated agreement of the fast paths with the direct evaluation (6): relative `1e-10`
/// where the activation exceeds `1e-280`, an activation in `[0, 1e-280]` below.
fn agrees(fast: f64, direct: f64) -> bool {
    if direct > 1e-280 {
        (fast - direct).abs() <= 1e-10 * direct
    } else {
        (0.0..=1e-280).contains(&fast)
    }
}

/// Every activation of `net` at `z` (fast path) against the direct evaluation, by [`agrees`];
/// returns how many were above `1e-280` (compared relatively).
fn check_against_direct(net: &RbfNetwork, z: &[f64], what: &str) -> usize {
    let n = net.nodes();
    let (mut fast, mut direct) = (vec![0.0; n], vec![0.0; n]);
    net.activations_into(z, &mut fast).unwrap();
    net.activations_direct_into(z, &mut direct).unwrap();
    for (i, (&a, &b)) in fast.iter().zip(&direct).enumerate() {
        assert!(
            agrees(a, b),
            "{:?}, dim {}, {n} nodes, {what}, z {z:?}: node {i}: fast {a:e} vs direct {b:e}",
            net.layout(),
            net.dim()
        );
    }
    direct.iter().filter(|&&b| b > 1e-280).count()
}

proptest! {
    /// The even-diagonal recurrence agrees with the direct evaluation of (6).
    #[test]
    fn fast_path_matches_direct_evaluation(
        dim in 1usize..9, nodes in 2usize..201, rho in 0.1..20.0f64, lo in -3.0..0.0f64, span in 0.1..6.0f64,
        z in proptest::collection::vec(-50.0..50.0f64, 8), scale in prop_oneof![Just(0.01), Just(0.1), Just(1.0)],
    ) {
        let net = RbfNetwork::even_diagonal(dim, nodes, lo, lo + span, Width::Shared(rho)).unwrap();
        let z: Vec<f64> = z[..dim].iter().map(|v| v * scale).collect();
        let mut fast = vec![0.0; nodes];
        let mut direct = vec![0.0; nodes];
        net.activations_into(&z, &mut fast).unwrap();
        net.activations_direct_into(&z, &mut direct).unwrap();
        let w: Vec<f64> = (0..nodes).map(|i| ((i * 7 % 11) as f64 - 5.0) * 0.3).collect();
        let mut h2 = vec![0.0; nodes];
        let y = net.activations_dot_into(&z, &mut h2, &w).unwrap();
        prop_assert_eq!(&h2, &fast);
        let y_ref: f64 = w.iter().zip(&direct).map(|(a, b)| a * b).sum();
        let scale: f64 = w.iter().zip(&direct).map(|(a, b)| (a * b).abs()).sum();
        prop_assert!((y - y_ref).abs() <= 1e-10 * scale + 1e-280, "output {y} vs {y_ref}");
        for i in 0..nodes {
            let (a, b) = (fast[i], direct[i]);
            let ok = agrees(a, b);
            prop_assert!(ok, "node {i}: fast {a:e} vs direct {b:e}");
            prop_assert!((0.0..=1.0).contains(&a));
        }
    }

    /// Every other layout (tensor grids, explicit centres, per-node widths): the paired
    /// exponentials stay within 1 ulp of the libm-based direct evaluation, node by node, and the
    /// output is the dot product of those activations.
    #[test]
    fn general_layouts_match_direct_evaluation_within_an_ulp(
        dim in 1usize..7, nodes in 2usize..41, rho in 0.05..10.0f64,
        c in proptest::collection::vec(-3.0..3.0f64, 240), z in proptest::collection::vec(-30.0..30.0f64, 6),
        scale in prop_oneof![Just(0.01), Just(0.3), Just(1.0)], per_node in any::<bool>(),
    ) {
        let width = if per_node {
            Width::PerNode((0..nodes).map(|i| rho * (1.0 + 0.1 * i as f64)).collect())
        } else {
            Width::Shared(rho)
        };
        let net = RbfNetwork::from_centres(dim, &c[..nodes * dim], width).unwrap();
        let z: Vec<f64> = z[..dim].iter().map(|v| v * scale).collect();
        let (mut fast, mut direct) = (vec![0.0; nodes], vec![0.0; nodes]);
        net.activations_into(&z, &mut fast).unwrap();
        net.activations_direct_into(&z, &mut direct).unwrap();
        for i in 0..nodes {
            let (a, b) = (fast[i], direct[i]);
            // One ulp of a normal result; underflowed results are libm's on both paths.
            let ok = if b >= f64::MIN_POSITIVE { (a - b).abs() <= f64::EPSILON * b } else { a == b };
            prop_assert!(ok, "node {i}: fast {a:e} vs direct {b:e}");
        }
        let w: Vec<f64> = (0..nodes).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut h2 = vec![0.0; nodes];
        let y = net.activations_dot_into(&z, &mut h2, &w).unwrap();
        prop_assert_eq!(&h2, &fast);
        prop_assert_eq!(y.to_bits(), hri_rbf::dot(&w, &fast).to_bits());
    }

    /// The batched evaluation of several inputs is bit-identical to separate evaluations, on
    /// both the diagonal fast path and the direct one.
    #[test]
    fn batched_inputs_match_separate_calls(
        dim in 1usize..7, nodes in 2usize..60, rho in 0.2..10.0f64,
        za in proptest::collection::vec(-5.0..5.0f64, 6), zb in proptest::collection::vec(-50.0..50.0f64, 6),
        per_node in any::<bool>(),
    ) {
        let width = if per_node { Width::PerNode(vec![rho; nodes]) } else { Width::Shared(rho) };
        let net = RbfNetwork::even_diagonal(dim, nodes, -1.5, 1.5, width).unwrap();
        let wa: Vec<f64> = (0..nodes).map(|i| (i as f64 * 0.37).sin()).collect();
        let wb: Vec<f64> = (0..nodes).map(|i| (i as f64 * 0.11).cos()).collect();
        let (mut ha, mut hb) = (vec![0.0; nodes], vec![0.0; nodes]);
        let out = net
            .activations_dot_many([&za[..dim], &zb[..dim]], [&mut ha, &mut hb], [&wa, &wb])
            .unwrap();
        let (mut ra, mut rb) = (vec![0.0; nodes], vec![0.0; nodes]);
        let ya = net.activations_dot_into(&za[..dim], &mut ra, &wa).unwrap();
        let yb = net.activations_dot_into(&zb[..dim], &mut rb, &wb).unwrap();
        prop_assert_eq!(out[0].to_bits(), ya.to_bits());
        prop_assert_eq!(out[1].to_bits(), yb.to_bits());
        prop_assert_eq!(ha, ra);
        prop_assert_eq!(hb, rb);
    }

    #[test]
    fn activations_lie_in_unit_interval(
        dim in 1usize..7, nodes in 2usize..30, rho in 0.1..10.0f64,
        z in proptest::collection::vec(-3.0..3.0f64, 7),
    ) {
        let net = RbfNetwork::even_diagonal(dim, nodes, -1.5, 1.5, Width::Shared(rho)).unwrap();
        let h = net.activations(&z[..dim]).unwrap();
        for &v in &h {
            prop_assert!((0.0..=1.0).contains(&v));
        }
        // Strictly positive wherever the exponent does not underflow.
        for (i, &v) in h.iter().enumerate() {
            let d2: f64 = z[..dim].iter().zip(net.centre(i)).map(|(a, b)| (a - b) * (a - b)).sum();
            if d2 / (rho * rho) < 700.0 {
                prop_assert!(v > 0.0);
            }
        }
    }

    #[test]
    fn activation_is_one_at_its_centre(dim in 1usize..7, nodes in 2usize..30, i in 0usize..30) {
        let net = RbfNetwork::even_diagonal(dim, nodes, -1.5, 1.5, Width::Shared(1.0)).unwrap();
        let i = i % nodes;
        let h = net.activations(net.centre(i)).unwrap();
        prop_assert_eq!(h[i], 1.0);
        for (j, &v) in h.iter().enumerate() {
            if j != i {
                prop_assert!(v < 1.0);
            }
        }
    }

    #[test]
    fn activation_decreases_with_distance(rho in 0.2..5.0f64, a in 0.0..2.0f64, b in 0.0..2.0f64) {
        let net = RbfNetwork::from_centres(1, &[0.0, 5.0], Width::Shared(rho)).unwrap();
        let (near, far) = if a < b { (a, b) } else { (b, a) };
        let hn = net.activations(&[near]).unwrap()[0];
        let hf = net.activations(&[far]).unwrap()[0];
        prop_assert!(hn >= hf);
    }
}

/// The least-squares fit of a smooth function improves as the number of nodes grows.
#[test]
fn ls_fit_improves_with_more_nodes() {
    let f = |x: f64, y: f64| (1.3 * x).sin() * (0.7 * y).cos() + 0.2 * x * y;
    let n = 30;
    let mut inputs = Vec::new();
    let mut targets = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let x = -1.0 + 2.0 * i as f64 / (n - 1) as f64;
            let y = -1.0 + 2.0 * j as f64 / (n - 1) as f64;
            inputs.extend([x, y]);
            targets.push(f(x, y));
        }
    }
    let mut last = f64::INFINITY;
    // Nested grids (2 ⊂ 3 ⊂ 5 ⊂ 9 points per axis) with a fixed width: each basis contains the
    // previous one, so the least-squares residual cannot grow; it must strictly shrink here.
    for points in [2usize, 3, 5, 9] {
        let rho = 0.6;
        let net = RbfNetwork::tensor_grid(&[(-1.0, 1.0), (-1.0, 1.0)], points, Width::Shared(rho))
            .unwrap();
        let fit = fit_least_squares(&net, &inputs, &targets, 1e-12).unwrap();
        assert!(
            fit.rms < last,
            "rms {} with {} nodes did not improve on {}",
            fit.rms,
            net.nodes(),
            last
        );
        assert!(fit.eps_bar >= fit.rms);
        last = fit.rms;
    }
    assert!(last < 2e-3, "final rms {last}");
}

/// A non-finite input poisons only its own lane of a batch; wrong lengths are errors.
#[test]
fn batch_lanes_are_independent_and_lengths_checked() {
    let net = RbfNetwork::even_diagonal(2, 5, -1.0, 1.0, Width::Shared(1.0)).unwrap();
    let w = [1.0; 5];
    let (mut h0, mut h1) = ([0.0; 5], [0.0; 5]);
    let out = net
        .activations_dot_many(
            [&[0.1, 0.2], &[f64::NAN, 0.0]],
            [&mut h0, &mut h1],
            [&w, &w],
        )
        .unwrap();
    assert!(out[0].is_finite() && h0.iter().all(|v| v.is_finite()));
    assert!(out[1].is_nan() && h1.iter().all(|v| v.is_nan()));
    let mut short = [0.0; 4];
    assert!(
        net.activations_dot_many([&[0.0, 0.0]], [&mut short], [&w])
            .is_err()
    );
    assert!(
        net.activations_dot_many([&[0.0, 0.0]], [&mut h0], [&w[..3]])
            .is_err()
    );
}

/// Narrow widths with few nodes, where the recurrence's node-to-node factor
/// `g = exp(−2qΔ²/ρ²)` underflows while activations of the neighbouring nodes are still far
/// above it: the left first ratio must then come from its own exponential, not from `g / r`
/// (which gave 0 for an activation of 1e-144: found by `activations_lie_in_unit_interval`).
#[test]
fn narrow_widths_where_the_node_factor_underflows_match_direct_evaluation() {
    let mut checked = 0usize;
    for dim in 1..=6 {
        for nodes in 2..=6 {
            for rho in [0.05, 0.1, 0.15, 0.2, 0.3, 0.5] {
                let net =
                    RbfNetwork::even_diagonal(dim, nodes, -1.5, 1.5, Width::Shared(rho)).unwrap();
                for k in 0..=200 {
                    let z = vec![-3.0 + 6.0 * k as f64 / 200.0; dim];
                    checked += check_against_direct(&net, &z, &format!("rho {rho}"));
                }
            }
        }
    }
    assert!(checked > 10_000, "{checked}");
}

/// Inputs far outside the centres — large, of mixed signs, near the overflow of their squares
/// and sums, infinite — give the direct evaluation's activations (0 where it underflows), never
/// NaN (a sum `ΣZ` that overflowed gave NaN activations before), in the even-diagonal
/// recurrence and in the general two-lane path; a NaN component gives NaN activations.
#[test]
fn extreme_inputs_match_direct_evaluation() {
    let mags = [
        1e3,
        1e20,
        1e150,
        1e154,
        1e155,
        1e200,
        1e300,
        f64::MAX,
        f64::INFINITY,
    ];
    for dim in 1..=6 {
        for nodes in [2, 3, 20] {
            for rho in [0.1, 1.0, 10.0, 1e100] {
                let diagonal =
                    RbfNetwork::even_diagonal(dim, nodes, -1.5, 1.5, Width::Shared(rho)).unwrap();
                let ranges: Vec<(f64, f64)> = (0..dim).map(|k| (-1.5, 1.0 + k as f64)).collect();
                let grid = RbfNetwork::tensor_grid(&ranges, nodes.min(3), Width::Shared(rho));
                for (net, &m) in [Some(diagonal), grid.ok()]
                    .iter()
                    .flatten()
                    .flat_map(|n| mags.iter().map(move |m| (n, m)))
                {
                    for pattern in 0..(1u32 << dim) {
                        // Signs from the pattern's bits; one component kept moderate.
                        let z: Vec<f64> = (0..dim)
                            .map(|k| {
                                let s = if pattern >> k & 1 == 1 { -1.0 } else { 1.0 };
                                if k == 0 && dim > 1 { 0.3 } else { s * m }
                            })
                            .collect();
                        check_against_direct(net, &z, &format!("rho {rho}"));
                    }
                }
            }
        }
    }
    let net = RbfNetwork::even_diagonal(3, 20, -1.5, 1.5, Width::Shared(1.0)).unwrap();
    for z in [[f64::NAN, 0.0, 0.0], [1.0, f64::NAN, f64::INFINITY]] {
        let h = net.activations(&z).unwrap();
        assert!(h.iter().all(|v| v.is_nan()), "{z:?}: {h:?}");
    }
}
