//! Criterion benchmarks of RBF evaluation at the paper's sizes and beyond.
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use hri_rbf::{RbfNetwork, Width, dot};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("rbf_activations");
    for dim in [5usize, 6] {
        for nodes in [10usize, 20, 50, 100, 200] {
            let net = RbfNetwork::even_diagonal(dim, nodes, -1.5, 1.5, Width::Shared(1.0)).unwrap();
            let z: Vec<f64> = (0..dim).map(|k| 0.1 * k as f64 - 0.2).collect();
            let mut h = vec![0.0; nodes];
            g.bench_with_input(
                BenchmarkId::new(format!("dim{dim}"), nodes),
                &nodes,
                |b, _| {
                    b.iter(|| {
                        net.activations_into(black_box(&z), black_box(&mut h))
                            .unwrap()
                    })
                },
            );
        }
    }
    g.finish();
    // Input dimension at the paper's s = 20: the recurrence's cost is the input sums plus a
    // dimension-free walk.
    let mut g = c.benchmark_group("rbf_activations_s20_by_dim");
    for dim in [1usize, 2, 6, 12, 24] {
        let net = RbfNetwork::even_diagonal(dim, 20, -1.5, 1.5, Width::Shared(1.0)).unwrap();
        let z: Vec<f64> = (0..dim).map(|k| 0.05 * k as f64 - 0.2).collect();
        let mut h = vec![0.0; 20];
        g.bench_with_input(BenchmarkId::from_parameter(dim), &dim, |b, _| {
            b.iter(|| {
                net.activations_into(black_box(&z), black_box(&mut h))
                    .unwrap()
            })
        });
    }
    g.finish();
    // A general layout (explicit, scattered centres): one distance per node, the exponentials
    // in pairs (`activations_into`) against one libm call per node (`activations_direct_into`).
    for (name, direct) in [("rbf_general_dim6", false), ("rbf_general_dim6_libm", true)] {
        let mut g = c.benchmark_group(name);
        for nodes in [10usize, 20, 50, 100, 200] {
            let centres: Vec<f64> = (0..nodes * 6)
                .map(|i| ((i * 7919 % 1000) as f64 / 500.0 - 1.0) * 1.5)
                .collect();
            let net = RbfNetwork::from_centres(6, &centres, Width::Shared(1.0)).unwrap();
            let z = [0.1, -0.2, 0.05, 0.3, -0.1, 0.0];
            let mut h = vec![0.0; nodes];
            g.bench_with_input(BenchmarkId::from_parameter(nodes), &nodes, |b, _| {
                b.iter(|| {
                    if direct {
                        net.activations_direct_into(black_box(&z), black_box(&mut h))
                    } else {
                        net.activations_into(black_box(&z), black_box(&mut h))
                    }
                    .unwrap()
                })
            });
        }
        g.finish();
    }
    let net = RbfNetwork::even_diagonal(6, 20, -1.5, 1.5, Width::Shared(1.0)).unwrap();
    let z = [0.1, -0.2, 0.05, 0.3, -0.1, 0.0];
    let w = vec![0.25; 20];
    let mut h = vec![0.0; 20];
    c.bench_function("rbf_output_dim6_s20", |b| {
        b.iter(|| {
            net.activations_into(black_box(&z), &mut h).unwrap();
            dot(black_box(&w), &h)
        })
    });
    // The fused path the controllers use: activations and Ŵᵀh in one pass.
    c.bench_function("rbf_activations_dot_dim6_s20", |b| {
        b.iter(|| {
            net.activations_dot_into(black_box(&z), &mut h, black_box(&w))
                .unwrap()
        })
    });
    // Inputs far outside the centres (the outer loop's f_H): the peak is an end node and one
    // walk covers all s nodes.
    let z_far = [3.0, 2.5, 4.0, 3.5, 5.0, 2.0];
    c.bench_function("rbf_activations_dot_dim6_s20_edge", |b| {
        b.iter(|| {
            net.activations_dot_into(black_box(&z_far), &mut h, black_box(&w))
                .unwrap()
        })
    });
}

/// The recurrence's two-lane exponential against `wide`'s and libm's, over 256 pairs of the
/// arguments the networks see (`−d²/ρ²` and the first ratio's exponent, in [−30, 0]).
fn exp_two_lanes(c: &mut Criterion) {
    let args: Vec<[f64; 2]> = (0..256)
        .map(|i| {
            let u = i as f64 / 255.0;
            [-30.0 * u, -0.5 - 7.0 * u * u]
        })
        .collect();
    let mut g = c.benchmark_group("exp_two_lanes");
    g.bench_function("hri_rbf_exp_pair", |b| {
        b.iter(|| {
            args.iter()
                .map(|&x| hri_rbf::exp_pair(black_box(x))[0])
                .sum::<f64>()
        })
    });
    g.bench_function("wide_f64x2_exp", |b| {
        b.iter(|| {
            args.iter()
                .map(|&x| wide::f64x2::from(black_box(x)).exp().to_array()[0])
                .sum::<f64>()
        })
    });
    g.bench_function("libm_exp_twice", |b| {
        b.iter(|| {
            args.iter()
                .map(|&x| {
                    let x = black_box(x);
                    x[0].exp() + x[1].exp()
                })
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, bench, exp_two_lanes);
criterion_main!(benches);
