//! The sampled-data controller step ([`hri_scenarios::Cascade::step`], the paper's two loops at
//! 1 kHz) over the measurements of the paper's adaptive run, replayed in order: the cost of the
//! step along a real trajectory, and its distribution step by step — what a real-time loop has
//! to budget for — next to the same figures for one fixed input.
//!
//! `cargo run --release -p hri-scenarios --features probes --example step_latency [PASSES]` (default 10 passes
//! over the 50 001 samples of the 50 s run)
//!
//! Two measures:
//! - batch: the best pass's time over its number of steps (no timer inside the loop);
//! - per step: every step timed with `Instant`, whose own cost (timed back to back, printed
//!   first) is included in every figure. The tail (p99.9, max) also holds the VM's and the
//!   kernel's interruptions, which no code controls; the step itself has no slow path on these
//!   inputs (a fault would abort the replay).

use hri_impedance::OuterSignals;
use hri_scenarios::{Cascade, CascadeState};
use std::hint::black_box;
use std::time::Instant;

fn percentiles(name: &str, ns: &mut [u32]) {
    ns.sort_unstable();
    let at = |p: f64| ns[((ns.len() - 1) as f64 * p).round() as usize];
    println!(
        "{name:<30} p50 {:>5} ns   p90 {:>5}   p99 {:>5}   p99.9 {:>6}   max {:>8}   ({} steps)",
        at(0.5),
        at(0.9),
        at(0.99),
        at(0.999),
        ns[ns.len() - 1],
        ns.len()
    );
}

/// `passes` runs over the replay's times, with the replay's signals or (`fixed`) one input
/// throughout, each from the initial state. Fills `ns` with per-step times when given; returns
/// the best pass's mean time per step (s).
fn passes(
    cascade: &Cascade<2>,
    st0: &CascadeState,
    samples: &[hri_scenarios::replay::Sample],
    fixed: Option<&OuterSignals<2>>,
    passes: usize,
    mut ns: Option<&mut [u32]>,
) -> f64 {
    let mut st = st0.clone();
    let mut best = f64::INFINITY;
    let mut k = 0;
    for _ in 0..passes {
        st.outer_mut().copy_from_slice(st0.outer());
        st.w1_mut().copy_from_slice(st0.w1());
        let start = Instant::now();
        for (t, s) in samples {
            let s = fixed.unwrap_or(s);
            match ns.as_deref_mut() {
                Some(ns) => {
                    let t0 = Instant::now();
                    let out = cascade.step(*t, black_box(s), &mut st);
                    let dt = t0.elapsed();
                    black_box(out.expect("the replay stays fault-free").1.tau);
                    ns[k] = u32::try_from(dt.as_nanos()).unwrap_or(u32::MAX);
                    k += 1;
                }
                None => {
                    let out = cascade.step(*t, black_box(s), &mut st);
                    black_box(out.expect("the replay stays fault-free").1.tau);
                }
            }
        }
        best = best.min(start.elapsed().as_secs_f64() / samples.len() as f64);
    }
    best
}

fn main() {
    let n_passes: usize = match std::env::args().nth(1) {
        None => 10,
        Some(a) => match a.parse() {
            Ok(n) if n > 0 => n,
            _ => {
                eprintln!("error: PASSES must be a whole number > 0, got `{a}`");
                std::process::exit(2);
            }
        },
    };
    let (cascade, st0, samples) =
        hri_scenarios::replay::paper_replay(50.0).expect("the paper's run replays");
    // The fixed input: the run's signals at t = 25 s (a steady-state sample).
    let fixed = samples[samples.len() / 2].1;
    let mut timer = vec![0u32; 100_000];
    for v in timer.iter_mut() {
        let t0 = Instant::now();
        *v = u32::try_from(black_box(t0.elapsed()).as_nanos()).unwrap_or(u32::MAX);
    }
    percentiles("timer (Instant, back to back)", &mut timer);
    let replay = passes(&cascade, &st0, &samples, None, n_passes, None);
    let one = passes(&cascade, &st0, &samples, Some(&fixed), n_passes, None);
    println!(
        "batch, best of {n_passes} passes:   replay {:.1} ns per step, one fixed input {:.1} ns",
        replay * 1e9,
        one * 1e9
    );
    let mut ns = vec![0u32; n_passes * samples.len()];
    passes(&cascade, &st0, &samples, None, n_passes, Some(&mut ns));
    percentiles("per step, replay", &mut ns);
    passes(
        &cascade,
        &st0,
        &samples,
        Some(&fixed),
        n_passes,
        Some(&mut ns),
    );
    percentiles("per step, one fixed input", &mut ns);
}
