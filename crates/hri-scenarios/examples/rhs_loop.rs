//! A fixed workload for instruction counting (`valgrind --tool=callgrind`), independent of
//! machine noise: 10 000 closed-loop right-hand sides of the paper's adaptive case.
//!
//! `cargo build --release -p hri-scenarios --features probes --example rhs_loop &&
//!  valgrind --tool=callgrind target/release/examples/rhs_loop`
use hri_sim::OdeSystem;
use std::hint::black_box;

fn main() {
    let (mut sys, y) = hri_scenarios::paper_adaptive().continuous_system();
    let mut dy = vec![0.0; y.len()];
    for k in 0..10_000 {
        sys.rhs(black_box(k as f64 * 1e-4), black_box(&y), &mut dy)
            .expect("rhs");
    }
    black_box(&dy);
}
