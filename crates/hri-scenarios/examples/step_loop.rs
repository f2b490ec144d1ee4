//! A fixed workload for instruction counting: 10 000 sampled-data controller steps
//! ([`hri_scenarios::Cascade::step`]: outer loop, inner loop, then both updates) at the paper's
//! sizes.
//!
//! `cargo build --release -p hri-scenarios --features probes --example step_loop &&
//!  valgrind --tool=callgrind target/release/examples/step_loop`
use hri_blf::{InnerLoop, InnerLoopConfig};
use hri_impedance::{ImpedanceConfig, ImpedanceLoop, OuterSignals};
use nalgebra::Vector2;
use std::hint::black_box;

fn main() {
    let inner = InnerLoop::<2>::new(&InnerLoopConfig::paper()).expect("paper gains");
    let outer = ImpedanceLoop::<2>::new(&ImpedanceConfig::paper_adaptive()).expect("paper outer");
    let cascade = hri_scenarios::Cascade::new(outer, inner, hri_scenarios::Period::constant(1e-3));
    let mut st = cascade
        .initial_state(&[0.0, 0.0], &[0.0, 0.0])
        .expect("state");
    let mut tau = Vector2::zeros();
    for k in 0..10_000 {
        let t = k as f64 * 1e-3;
        let sig = OuterSignals {
            x: Vector2::new(1.1 + 0.01 * t.sin(), 0.6),
            x_dot: Vector2::new(0.1, -0.1),
            x_d: Vector2::new(1.5, 1.0),
            x_d_dot: Vector2::new(0.0, 0.5),
            x_d_ddot: Vector2::new(-0.5, 0.0),
            f_h: Vector2::new(2.0, -1.0),
        };
        tau += cascade
            .step(t, black_box(&sig), &mut st)
            .expect("step")
            .1
            .tau;
    }
    black_box(tau);
}
