//! Criterion benchmark of the inner loop: output + weight rates at the paper's sizes, and scaling
//! in the number of nodes.
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use hri_blf::{ControlLoop, InnerLoop, InnerLoopConfig, InnerSignals};
use nalgebra::Vector2;
use std::hint::black_box;
use std::time::Duration;

fn signals() -> InnerSignals<2> {
    InnerSignals {
        x: Vector2::new(1.1, 0.6),
        x_dot: Vector2::new(0.1, -0.2),
        x_d: Vector2::new(1.4, 0.9),
        x_m: Vector2::new(1.3, 0.8),
        x_m_dot: Vector2::new(0.0, 0.5),
        x_m_ddot: Vector2::new(-0.5, 0.0),
        f_h: Vector2::new(3.0, -4.0),
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("inner_loop_evaluate");
    for nodes in [10usize, 20, 50, 100, 200] {
        let mut cfg = InnerLoopConfig::paper();
        cfg.network.nodes = nodes;
        cfg.network.initial_weight = 0.1;
        let ctrl = InnerLoop::<2>::new(&cfg).unwrap();
        let w = ctrl.initial_weights();
        let mut ws = ctrl.workspace();
        let mut rate = vec![0.0; ctrl.weight_len()];
        let s = signals();
        g.bench_with_input(BenchmarkId::from_parameter(nodes), &nodes, |b, _| {
            b.iter(|| {
                ctrl.evaluate(0.0, black_box(&w), black_box(&s), &mut ws, &mut rate)
                    .unwrap()
            })
        });
    }
    g.finish();
    let ctrl = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let mut w = ctrl.initial_weights();
    let mut ws = ctrl.workspace();
    let s = signals();
    c.bench_function("inner_loop_step_paper", |b| {
        b.iter(|| {
            ctrl.step(
                0.0,
                &mut w,
                black_box(&s),
                &mut ws,
                hri_blf::Period::constant(1e-3),
            )
            .unwrap()
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
