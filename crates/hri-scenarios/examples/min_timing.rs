//! Noise-robust timing for A/B comparisons on a shared VM: runs each workload in many short
//! batches and prints the *minimum* batch time per operation (contention from other tenants
//! only ever adds time, so the minimum is the most reproducible statistic), next to the median.
//! Criterion (`cargo xtask bench`) remains the reference for the documented figures.
//!
//! `cargo run --release -p hri-scenarios --features probes --example min_timing`
use hri_blf::{ControlLoop, InnerLoop, InnerLoopConfig};
use hri_impedance::{ImpedanceConfig, ImpedanceLoop, OuterSignals};
use hri_scenarios::Study;
use hri_sim::OdeSystem;
use nalgebra::Vector2;
use std::hint::black_box;
use std::time::Instant;

fn stats(name: &str, batches: usize, per_batch: usize, mut f: impl FnMut()) {
    let mut t = Vec::with_capacity(batches);
    for _ in 0..batches {
        let t0 = Instant::now();
        for _ in 0..per_batch {
            f();
        }
        t.push(t0.elapsed().as_secs_f64() / per_batch as f64);
    }
    t.sort_by(f64::total_cmp);
    let (min, med) = (t[0], t[t.len() / 2]);
    let unit = if min < 1e-3 { (1e9, "ns") } else { (1e3, "ms") };
    println!(
        "{name:<44} min {:>9.1} {u}   median {:>9.1} {u}",
        min * unit.0,
        med * unit.0,
        u = unit.1
    );
}

fn main() {
    let inner = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let outer = ImpedanceLoop::<2>::new(&ImpedanceConfig::paper_adaptive()).unwrap();
    let mut w1 = inner.initial_weights();
    let mut os = outer.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let (mut iws, mut ows) = (inner.workspace(), outer.workspace());
    let sig = OuterSignals {
        x: Vector2::new(1.1, 0.6),
        x_dot: Vector2::new(0.1, -0.1),
        x_d: Vector2::new(1.5, 1.0),
        x_d_dot: Vector2::new(0.0, 0.5),
        x_d_ddot: Vector2::new(-0.5, 0.0),
        f_h: Vector2::new(2.0, -1.0),
    };
    let cascade = hri_scenarios::Cascade::new(
        outer.clone(),
        inner.clone(),
        hri_scenarios::Period::constant(1e-3),
    );
    let mut st = cascade.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    stats("controller step (Cascade::step)", 400, 2000, || {
        black_box(cascade.step(0.0, black_box(&sig), &mut st).unwrap().1.tau);
    });
    stats("controller step (two separate steps)", 400, 2000, || {
        let s = black_box(&sig);
        let oo = outer
            .step(
                0.0,
                &mut os,
                s,
                &mut ows,
                hri_scenarios::Period::constant(1e-3),
            )
            .unwrap();
        let is = hri_scenarios::inner_signals(s, &oo);
        black_box(
            inner
                .step(
                    0.0,
                    &mut w1,
                    &is,
                    &mut iws,
                    hri_scenarios::Period::constant(1e-3),
                )
                .unwrap()
                .tau,
        );
    });
    let s = hri_scenarios::paper_adaptive();
    let (mut sys, y) = s.continuous_system();
    let mut dy = vec![0.0; y.len()];
    stats("closed-loop RHS (adaptive)", 400, 2000, || {
        sys.rhs(black_box(0.3), black_box(&y), &mut dy).unwrap();
    });
    let (f, a) = (
        hri_scenarios::paper_fixed(),
        hri_scenarios::paper_adaptive(),
    );
    stats("paper study, both scenarios, RK4 1 ms, 50 s", 7, 1, || {
        black_box((f.run().metrics.cost_c_n2s, a.run().metrics.cost_c_n2s));
    });
    stats("  the fixed scenario alone", 7, 1, || {
        black_box(f.run().metrics.cost_c_n2s);
    });
    stats("  the adaptive scenario alone", 7, 1, || {
        black_box(a.run().metrics.cost_c_n2s);
    });
    stats("  both on two threads (rayon::join)", 7, 1, || {
        black_box(rayon::join(
            || f.run().metrics.cost_c_n2s,
            || a.run().metrics.cost_c_n2s,
        ));
    });
}
