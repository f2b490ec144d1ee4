//! Criterion benchmarks of the two-link arm's model terms (issue: foundation).
use criterion::{Criterion, criterion_group, criterion_main};
use hri_manipulator::{CartesianModel, Manipulator, TwoLinkArm, TwoLinkConfig};
use nalgebra::Vector2;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let arm = TwoLinkArm::new(TwoLinkConfig::paper()).unwrap();
    let q = Vector2::new(0.3, -1.2);
    let qd = Vector2::new(0.4, -0.7);
    let mut g = c.benchmark_group("two_link");
    g.bench_function("joint_inertia", |b| {
        b.iter(|| arm.joint_inertia(black_box(&q)))
    });
    g.bench_function("joint_coriolis", |b| {
        b.iter(|| arm.joint_coriolis(black_box(&q), black_box(&qd)))
    });
    g.bench_function("joint_gravity", |b| {
        b.iter(|| arm.joint_gravity(black_box(&q)))
    });
    g.bench_function("jacobian", |b| b.iter(|| arm.jacobian(black_box(&q))));
    g.bench_function("jacobian_dot", |b| {
        b.iter(|| arm.jacobian_dot(black_box(&q), black_box(&qd)))
    });
    g.bench_function("cartesian_dynamics", |b| {
        b.iter(|| arm.cartesian_dynamics(black_box(&q), black_box(&qd)))
    });
    let tau = Vector2::new(10.0, 30.0);
    let f = Vector2::new(-1.0, 2.0);
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            arm.forward_dynamics(
                black_box(&q),
                black_box(&qd),
                black_box(&tau),
                black_box(&f),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
