//! Criterion benchmarks of the closed loop: one right-hand side (plant + both loops + human),
//! and the whole paper study (both scenarios, t_f = 50 s, RK4 at 1 ms); the Panda's RHS and
//! the Panda's and the UR5's 50 s studies in 3-D. The controller step alone is in
//! `hri-cascade`'s benches.
use criterion::{Criterion, criterion_group, criterion_main};
use hri_arm::{ArmScenario, ArmScenarioConfig, PANDA_ADAPTIVE_TOML, UR5_ADAPTIVE_TOML};
use hri_scenarios::{
    IntegratorConfig, Scenario, paper_adaptive, paper_adaptive_config, paper_fixed,
};
use hri_scenarios::{Study, StudyConfig};
use hri_sim::OdeSystem;
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let s = paper_adaptive();
    let (mut sys, y) = s.continuous_system();
    let mut dy = vec![0.0; y.len()];
    c.bench_function("closed_loop_rhs_paper", |b| {
        b.iter(|| sys.rhs(black_box(0.3), black_box(&y), &mut dy).unwrap())
    });
    // The Panda in 3-D: 7 joints, the operational-space map and the posture task, both loops
    // on three axes.
    let panda =
        ArmScenario::new(ArmScenarioConfig::from_toml(PANDA_ADAPTIVE_TOML).unwrap()).unwrap();
    let (mut psys, py) = panda.arm_loop::<7>().unwrap().continuous_system();
    let mut pdy = vec![0.0; py.len()];
    c.bench_function("closed_loop_rhs_panda", |b| {
        b.iter(|| psys.rhs(black_box(0.3), black_box(&py), &mut pdy).unwrap())
    });
    // The whole pose of the Panda's tool (beyond the paper): both loops on six axes, the
    // chain's pose task, the human's torque.
    let pose = hri_arm::PoseScenario::new(
        ArmScenarioConfig::from_toml(hri_arm::PANDA_POSE_ADAPTIVE_TOML).unwrap(),
    )
    .unwrap();
    let (mut qsys, qy) = pose.pose_loop::<7>().unwrap().continuous_system();
    let mut qdy = vec![0.0; qy.len()];
    c.bench_function("closed_loop_rhs_panda_pose", |b| {
        b.iter(|| qsys.rhs(black_box(0.3), black_box(&qy), &mut qdy).unwrap())
    });
    let mut g = c.benchmark_group("arm_study");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    for (name, text) in [
        ("panda_adaptive_rk4_1ms_50s", PANDA_ADAPTIVE_TOML),
        ("ur5_adaptive_rk4_1ms_50s", UR5_ADAPTIVE_TOML),
    ] {
        let s = ArmScenario::new(ArmScenarioConfig::from_toml(text).unwrap()).unwrap();
        g.bench_function(name, |b| b.iter(|| black_box(s.run().metrics.cost_c_n2s)));
    }
    g.finish();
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
        max_steps: None,
    };
    let ad = Scenario::new(cfg).unwrap();
    let mut cfg = hri_scenarios::paper_fixed_config();
    cfg.simulation.integrator = IntegratorConfig::Dopri5 {
        rtol: 1e-6,
        atol: 1e-9,
        h_max_s: None,
        max_steps: None,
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
