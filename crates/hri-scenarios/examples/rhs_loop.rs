//! A fixed workload for instruction counting (`valgrind --tool=callgrind`), independent of
//! machine noise: 10 000 closed-loop right-hand sides of the paper's adaptive case, then one
//! second of the study with RK4 at 1 ms. With the argument `coupled`, the same on the
//! two-systems loop (`Scenario::coupled_continuous_system`).
//!
//! `cargo build --release -p hri-scenarios --example rhs_loop &&
//!  valgrind --tool=callgrind target/release/examples/rhs_loop [coupled]`
use hri_sim::OdeSystem;
use std::hint::black_box;

fn main() {
    let s = hri_scenarios::paper_adaptive();
    if std::env::args().nth(1).as_deref() == Some("coupled") {
        let (sys, y) = s.coupled_continuous_system();
        drive(sys, &y);
    } else {
        drive(s.continuous_system(), &s.initial_state());
    }
}

fn drive<S: OdeSystem>(mut sys: S, y: &[f64]) {
    let mut dy = vec![0.0; y.len()];
    for k in 0..10_000 {
        sys.rhs(black_box(k as f64 * 1e-4), black_box(y), &mut dy)
            .ok()
            .expect("rhs");
    }
    black_box(&dy);
}
