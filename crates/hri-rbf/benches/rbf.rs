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
}

criterion_group!(benches, bench);
criterion_main!(benches);
