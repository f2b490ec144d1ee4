//! The latency of one controller step, through the C ABI and in Rust, side by side, over the
//! same inputs: the measurements of the Panda study's sampled-data run (50 s at 1 kHz, 3 axes)
//! and of the paper's planar run (its replay, 2 axes). p50 / p99 / max of each call, timed one
//! by one (a monotonic clock around the call).
//!
//!     cargo run --release --manifest-path crates/hri-c/Cargo.toml --example step_latency

use hri::*;
use hri_cascade::nalgebra::SVector;
use hri_cascade::{OuterSignals, Supervised, WatchdogConfig};
use hri_scenarios::{Study, StudyConfig};
use std::ffi::CString;
use std::ptr::{null, null_mut};
use std::time::Instant;

const PANDA: &str = include_str!("../../hri-arm/scenarios/panda-adaptive.toml");
const PAPER: &str = include_str!("../../hri-scenarios/scenarios/paper-adaptive.toml");

fn percentiles(mut ns: Vec<f64>) -> String {
    ns.sort_by(f64::total_cmp);
    let n = ns.len();
    format!(
        "p50 {:.0} ns, p99 {:.0} ns, max {:.0} ns",
        ns[n / 2],
        ns[n * 99 / 100],
        ns[n - 1]
    )
}

/// Time the C ABI's step and the Rust supervised cascade's over `samples`.
fn compare<const M: usize>(
    label: &str,
    toml_text: &str,
    supervised: Supervised<M>,
    samples: &[(f64, OuterSignals<M>)],
) {
    let text = CString::new(toml_text).unwrap();
    let mut h = 0;
    assert_eq!(
        unsafe { hri_controller_new(text.as_ptr(), 1e-3, 3.0, null(), 0, &mut h, null_mut(), 0) },
        HriStatus::Ok
    );
    let mut st = supervised.initial_state(&[0.0; M], &[0.0; M]).unwrap();
    let (mut c_ns, mut rust_ns) = (
        Vec::with_capacity(samples.len()),
        Vec::with_capacity(samples.len()),
    );
    let mut tau = [0.0; M];
    // Alternate which goes first, so that neither gains from the other's warm caches.
    for (k, (t, s)) in samples.iter().enumerate() {
        let mut c_call = || {
            let start = Instant::now();
            let status = unsafe {
                hri_controller_step(
                    h,
                    *t,
                    s.x.as_ptr(),
                    s.x_dot.as_ptr(),
                    s.x_d.as_ptr(),
                    s.x_d_dot.as_ptr(),
                    s.x_d_ddot.as_ptr(),
                    s.f_h.as_ptr(),
                    M,
                    tau.as_mut_ptr(),
                )
            };
            c_ns.push(start.elapsed().as_nanos() as f64);
            assert_eq!(status, HriStatus::Ok);
        };
        let mut rust_call = || {
            let start = Instant::now();
            let c = std::hint::black_box(supervised.step(*t, s, &mut st));
            rust_ns.push(start.elapsed().as_nanos() as f64);
            c.tau
        };
        let rust_tau = if k % 2 == 0 {
            c_call();
            rust_call()
        } else {
            let r = rust_call();
            c_call();
            r
        };
        assert_eq!(rust_tau.as_slice(), &tau[..]);
    }
    println!("{label} ({} steps)", samples.len());
    println!("  C ABI hri_controller_step: {}", percentiles(c_ns));
    println!("  Rust Supervised::step:     {}", percentiles(rust_ns));
    hri_controller_destroy(h);
}

fn main() {
    // The Panda's sampled run: its measurements at every sample.
    let mut c = hri_arm::ArmScenarioConfig::from_toml(PANDA).unwrap();
    c.time.output_interval_s = 1e-3;
    c.simulation.loop_kind = hri_scenarios::LoopConfig::Sampled { rate_hz: 1000.0 };
    let run = hri_arm::ArmScenario::new(c.clone()).unwrap().run();
    let col = |n: &str| run.trace.column(n).unwrap();
    let axes = |p: &str| [1, 2, 3].map(|i| col(&format!("{p}{i}")));
    let (t, x, v, xd, xdd, f) = (
        col("t"),
        axes("x"),
        axes("x_dot"),
        axes("x_d"),
        axes("x_d_dot"),
        axes("f_h"),
    );
    let (centre, w) = match c.desired {
        hri_arm::PathConfig::Circle {
            centre_m,
            angular_rate_rad_s,
            ..
        } => (centre_m, angular_rate_rad_s),
        _ => unreachable!("a circle"),
    };
    let at = |a: &[Vec<f64>; 3], k: usize| SVector::<f64, 3>::new(a[0][k], a[1][k], a[2][k]);
    let samples: Vec<(f64, OuterSignals<3>)> = (0..t.len() - 1)
        .map(|k| {
            let x_d = at(&xd, k);
            (
                t[k],
                OuterSignals {
                    x: at(&x, k),
                    x_dot: at(&v, k),
                    x_d,
                    x_d_dot: at(&xdd, k),
                    x_d_ddot: (x_d - SVector::from(centre)) * (-w * w),
                    f_h: at(&f, k),
                },
            )
        })
        .collect();
    let cascade = hri_cascade::Cascade::new(
        hri_cascade::ImpedanceLoop::new(&c.outer).unwrap(),
        hri_cascade::InnerLoop::new(&c.inner).unwrap(),
        hri_cascade::Period::from_rate_hz(1000.0).unwrap(),
    );
    let supervised = Supervised::new(cascade, &WatchdogConfig::default()).unwrap();
    compare(
        "the Panda study's sampled run, 3 axes",
        &c.to_toml(),
        supervised,
        &samples,
    );

    // The paper's planar run, replayed.
    let (cascade, _, replay) = hri_scenarios::replay::paper_replay(50.0).unwrap();
    let supervised = Supervised::new(cascade, &WatchdogConfig::default()).unwrap();
    compare("the paper's planar run, 2 axes", PAPER, supervised, &replay);
}
