//! Criterion benchmarks of the closed loop: one right-hand side (plant + both loops + human),
//! and the whole paper study (both scenarios, t_f = 50 s, RK4 at 1 ms). The controller step
//! alone is in `hri-cascade`'s benches.
use criterion::{Criterion, criterion_group, criterion_main};
use hri_scenarios::{
    IntegratorConfig, Scenario, paper_adaptive, paper_adaptive_config, paper_fixed,
};
use hri_sim::OdeSystem;
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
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
