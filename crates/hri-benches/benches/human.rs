//! Criterion benchmark of the paper's human limb force.
use criterion::{Criterion, criterion_group, criterion_main};
use hri_human::{HumanLimb, HumanSignals, PaperGains, SimplifiedLimb};
use nalgebra::Vector2;
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let h = SimplifiedLimb::new(PaperGains::paper());
    let s = HumanSignals {
        t: 3.0,
        x: Vector2::new(1.1, 0.6),
        x_dot: Vector2::new(0.2, -0.1),
        x_ddot: Vector2::zeros(),
        x_d: Vector2::new(1.5, 1.0),
    };
    c.bench_function("human_force_paper", |b| b.iter(|| h.force(black_box(&s))));
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
