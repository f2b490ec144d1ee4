//! Criterion benchmarks of the closed loop: one right-hand side (plant + both loops + human),
//! and the whole paper study (both scenarios, t_f = 50 s, RK4 at 1 ms).
use criterion::{Criterion, criterion_group, criterion_main};
use hri_scenarios::{
    IntegratorConfig, Scenario, paper_adaptive, paper_adaptive_config, paper_fixed,
};
use hri_sim::OdeSystem;
use std::hint::black_box;
use std::time::Duration;

/// One sampled-data controller step, [`hri_scenarios::Cascade::step`]: outer loop (reference
/// model + impedance adaptation) then inner loop (BLF law + weight update), both Euler-stepped at
/// 1 kHz; at the paper's sizes, and with `s` nodes per network for the scaling group. For
/// comparison, the same step as the two loops' own `step` calls one after the other.
fn controller_step(c: &mut Criterion) {
    use hri_blf::{InnerLoop, InnerLoopConfig};
    use hri_impedance::{ImpedanceConfig, ImpedanceLoop, ImpedanceMode, OuterSignals};
    use nalgebra::Vector2;
    let sig = OuterSignals {
        x: Vector2::new(1.1, 0.6),
        x_dot: Vector2::new(0.1, -0.1),
        x_d: Vector2::new(1.5, 1.0),
        x_d_dot: Vector2::new(0.0, 0.5),
        x_d_ddot: Vector2::new(-0.5, 0.0),
        f_h: Vector2::new(2.0, -1.0),
    };
    let loops = |nodes: usize| {
        let mut ic = InnerLoopConfig::paper();
        ic.network.nodes = nodes;
        let mut oc = ImpedanceConfig::paper_adaptive();
        if let ImpedanceMode::Adaptive { network, .. } = &mut oc.mode {
            network.nodes = nodes;
        }
        (
            InnerLoop::<2>::new(&ic).unwrap(),
            ImpedanceLoop::<2>::new(&oc).unwrap(),
        )
    };
    let run = |b: &mut criterion::Bencher, (inner, outer): &(InnerLoop<2>, ImpedanceLoop<2>)| {
        let cascade = hri_scenarios::Cascade::new(outer.clone(), inner.clone(), 1e-3).unwrap();
        let mut st = cascade.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
        b.iter(|| cascade.step(0.0, black_box(&sig), &mut st).unwrap().1.tau)
    };
    let paper = loops(20);
    c.bench_function("controller_step_paper_inner_plus_outer", |b| run(b, &paper));
    c.bench_function("controller_step_paper_two_separate_steps", |b| {
        let (inner, outer) = &paper;
        let mut w1 = inner.initial_weights();
        let mut os = outer.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
        let (mut iws, mut ows) = (inner.workspace(), outer.workspace());
        b.iter(|| {
            let s = black_box(&sig);
            let oo = outer.step(0.0, &mut os, s, &mut ows, 1e-3).unwrap();
            let is = hri_scenarios::inner_signals(s, &oo);
            inner.step(0.0, &mut w1, &is, &mut iws, 1e-3).unwrap().tau
        })
    });
    let mut g = c.benchmark_group("controller_step_by_nodes");
    for nodes in [10usize, 20, 50, 100, 200] {
        let l = loops(nodes);
        g.bench_with_input(criterion::BenchmarkId::from_parameter(nodes), &l, run);
    }
    g.finish();
}

fn bench(c: &mut Criterion) {
    controller_step(c);
    let s = paper_adaptive();
    let mut sys = s.continuous_system();
    let y = s.initial_state();
    let mut dy = vec![0.0; y.len()];
    c.bench_function("closed_loop_rhs_paper", |b| {
        b.iter(|| sys.rhs(black_box(0.3), black_box(&y), &mut dy).unwrap())
    });
    let (f, a) = (paper_fixed(), paper_adaptive());
    let mut g = c.benchmark_group("paper_study");
    g.sample_size(10).measurement_time(Duration::from_secs(6));
    g.bench_function("both_scenarios_rk4_1ms_50s", |b| {
        b.iter(|| {
            let rf = f.run();
            let ra = a.run();
            black_box((rf.metrics.cost_c_n2s, ra.metrics.cost_c_n2s))
        })
    });
    // The same study with its two independent scenarios on two threads (rayon::join): the
    // wall time a user of the 2-core machine sees when running them concurrently.
    g.bench_function("both_scenarios_rk4_1ms_50s_two_threads", |b| {
        b.iter(|| {
            let (rf, ra) = rayon::join(|| f.run(), || a.run());
            black_box((rf.metrics.cost_c_n2s, ra.metrics.cost_c_n2s))
        })
    });
    let mut cfg = paper_adaptive_config();
    cfg.simulation.integrator = IntegratorConfig::Dopri5 {
        rtol: 1e-6,
        atol: 1e-9,
        h_max_s: None,
    };
    let ad = Scenario::new(cfg).unwrap();
    let mut cfg = hri_scenarios::paper_fixed_config();
    cfg.simulation.integrator = IntegratorConfig::Dopri5 {
        rtol: 1e-6,
        atol: 1e-9,
        h_max_s: None,
    };
    let fd = Scenario::new(cfg).unwrap();
    g.bench_function("both_scenarios_dopri5_1e-6_50s", |b| {
        b.iter(|| black_box((fd.run().metrics.cost_c_n2s, ad.run().metrics.cost_c_n2s)))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
