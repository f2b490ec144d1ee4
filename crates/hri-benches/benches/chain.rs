//! Criterion benchmarks of the serial-chain algorithms on the bundled Panda (7 joints) and UR5
//! (6 joints), each with a reused scratch: RNEA, CRBA, ABA, the tool Jacobian (3 and 6 rows),
//! `J̇ q̇`, and forward dynamics by CRBA + Cholesky beside ABA.
use criterion::{Criterion, criterion_group, criterion_main};
use hri_manipulator::{ChainData, SerialChain};
use hri_urdf::{PANDA_HOME, UR5_HOME};
use nalgebra::SVector;
use std::hint::black_box;

fn arm<const N: usize>(c: &mut Criterion, group: &str, chain: SerialChain<N>, q: [f64; N]) {
    let q = SVector::<f64, N>::from(q);
    let qd = SVector::<f64, N>::from_fn(|i, _| 0.3 - 0.1 * i as f64);
    let qdd = SVector::<f64, N>::from_fn(|i, _| 1.0 - 0.25 * i as f64);
    let mut d = ChainData::new();
    let mut g = c.benchmark_group(group);
    g.bench_function("rnea", |b| {
        b.iter(|| chain.rnea(&mut d, black_box(&q), black_box(&qd), black_box(&qdd)))
    });
    g.bench_function("crba", |b| b.iter(|| chain.crba(&mut d, black_box(&q))));
    g.bench_function("aba", |b| {
        b.iter(|| chain.aba(&mut d, black_box(&q), black_box(&qd), black_box(&qdd)))
    });
    g.bench_function("crba_cholesky_forward_dynamics", |b| {
        b.iter(|| {
            let m = chain.crba(&mut d, black_box(&q));
            let rhs = black_box(&qdd) - chain.nonlinear_effects(&mut d, &q, black_box(&qd));
            m.cholesky().map(|ch| ch.solve(&rhs))
        })
    });
    g.bench_function("jacobian", |b| {
        b.iter(|| chain.tool_jacobian(&mut d, black_box(&q)))
    });
    // The whole tool frame (beyond the paper): 6 rows, at the same posture as the others (its
    // placements kept in the scratch), and at a posture that changes every call (forward
    // kinematics included, as Pinocchio's computeJointJacobians + getFrameJacobian does).
    g.bench_function("jacobian6", |b| {
        b.iter(|| chain.tool_jacobian6(&mut d, black_box(&q)))
    });
    let postures: Vec<SVector<f64, N>> = (0..64)
        .map(|k| q.map(|v| v + 0.01 * (k as f64 + 1.0).sin()))
        .collect();
    let mut k = 0;
    g.bench_function("jacobian6_new_posture", |b| {
        b.iter(|| {
            k = (k + 1) % postures.len();
            chain.tool_jacobian6(&mut d, black_box(&postures[k]))
        })
    });
    g.bench_function("jdot_qd", |b| {
        b.iter(|| chain.tool_acceleration_bias(&mut d, black_box(&q), black_box(&qd)))
    });
    g.bench_function("coriolis_matrix", |b| {
        b.iter(|| chain.coriolis_matrix(&mut d, black_box(&q), black_box(&qd)))
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    arm(c, "panda", hri_urdf::panda(), PANDA_HOME);
    arm(c, "ur5", hri_urdf::ur5(), UR5_HOME);
}

criterion_group!(benches, bench);
criterion_main!(benches);
