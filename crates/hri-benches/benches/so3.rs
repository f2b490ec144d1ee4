//! Criterion benchmarks of the rotations the pose task computes at every step (beyond the
//! paper): `exp`, `log`, the orientation error with its rate map, and a displaced rotation's
//! motion.
use criterion::{Criterion, criterion_group, criterion_main};
use hri_so3::{Displaced, OrientationError, exp, log};
use nalgebra::Vector3;
use std::hint::black_box;

fn so3(c: &mut Criterion) {
    let w = Vector3::new(0.3, -0.2, 0.4);
    let r = exp(&w);
    let r_m = exp(&Vector3::new(0.25, -0.1, 0.45));
    c.bench_function("so3_exp", |b| b.iter(|| exp(black_box(&w))));
    c.bench_function("so3_log", |b| b.iter(|| log(black_box(&r))));
    c.bench_function("so3_orientation_error", |b| {
        b.iter(|| OrientationError::new(black_box(&r_m), black_box(&r)))
    });
    let (xi_dot, xi_ddot, omega_d) = (
        Vector3::new(0.1, 0.2, -0.1),
        Vector3::new(1.0, -0.5, 0.2),
        Vector3::new(0.0, 0.3, 0.1),
    );
    c.bench_function("so3_displaced_motion", |b| {
        b.iter(|| {
            let d = Displaced::new(black_box(&w), black_box(&xi_dot), black_box(&omega_d));
            d.omega_dot(black_box(&xi_ddot), &Vector3::zeros())
        })
    });
}

criterion_group!(benches, so3);
criterion_main!(benches);
