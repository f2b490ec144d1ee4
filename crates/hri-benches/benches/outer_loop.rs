//! Criterion benchmark of the reference model and outer loop: output + rates.
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use hri_impedance::{ImpedanceConfig, ImpedanceLoop, ImpedanceMode, OuterSignals};
use nalgebra::Vector2;
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let s = OuterSignals {
        x: Vector2::new(1.1, 0.6),
        x_dot: Vector2::new(0.05, -0.1),
        x_d: Vector2::new(1.5, 1.0),
        x_d_dot: Vector2::new(0.0, 0.5),
        x_d_ddot: Vector2::new(-0.5, 0.0),
        f_h: Vector2::new(3.0, -2.0),
    };
    let mut g = c.benchmark_group("outer_loop_evaluate");
    for nodes in [10usize, 20, 50, 100, 200] {
        let mut cfg = ImpedanceConfig::paper_adaptive();
        if let ImpedanceMode::Adaptive { network, .. } = &mut cfg.mode {
            network.nodes = nodes;
        }
        let o = ImpedanceLoop::<2>::new(&cfg).unwrap();
        let st = o.initial_state(&[0.01, -0.01], &[0.1, 0.0]).unwrap();
        let mut ws = o.workspace();
        let mut rate = vec![0.0; o.state_len()];
        g.bench_with_input(BenchmarkId::from_parameter(nodes), &nodes, |b, _| {
            b.iter(|| {
                o.evaluate(0.0, black_box(&st), black_box(&s), &mut ws, &mut rate)
                    .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
