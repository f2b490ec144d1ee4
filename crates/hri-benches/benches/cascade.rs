//! Criterion benchmarks of the sampled-data controller step (both loops of the paper in
//! cascade), at the paper's sizes and over the number of nodes per network.
use criterion::{Criterion, criterion_group, criterion_main};
use hri_blf::{ControlLoop, InnerLoop, InnerLoopConfig};
use hri_impedance::{ImpedanceConfig, ImpedanceLoop, ImpedanceMode, OuterSignals};
use nalgebra::Vector2;
use std::hint::black_box;

/// One sampled-data controller step, [`hri_cascade::Cascade::step`]: outer loop (reference
/// model + impedance adaptation) then inner loop (BLF law + weight update), both Euler-stepped at
/// 1 kHz; at the paper's sizes, and with `s` nodes per network for the scaling group. For
/// comparison, the same step as the two loops' own `step` calls one after the other.
fn controller_step(c: &mut Criterion) {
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
        let cascade = hri_cascade::Cascade::new(
            outer.clone(),
            inner.clone(),
            hri_cascade::Period::constant(1e-3),
        );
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
            let oo = outer
                .step(
                    0.0,
                    &mut os,
                    s,
                    &mut ows,
                    hri_cascade::Period::constant(1e-3),
                )
                .unwrap();
            let is = hri_cascade::inner_signals(s, &oo);
            inner
                .step(
                    0.0,
                    &mut w1,
                    &is,
                    &mut iws,
                    hri_cascade::Period::constant(1e-3),
                )
                .unwrap()
                .tau
        })
    });
    pose_steps(c);
    let mut g = c.benchmark_group("controller_step_by_nodes");
    for nodes in [10usize, 20, 50, 100, 200] {
        let l = loops(nodes);
        g.bench_with_input(criterion::BenchmarkId::from_parameter(nodes), &l, run);
    }
    g.finish();
}

/// The six-axis step of the whole pose (beyond the paper), at the paper's network sizes: the
/// scheme on all six axes (mode (b), the outer loop adapting the rotational `B_r`), and the
/// scheme on the position with a fixed rotational impedance about the plan (mode (a)).
fn pose_steps(c: &mut Criterion) {
    use nalgebra::{SVector, Vector3};
    let six = |a: Vector3<f64>, b: Vector3<f64>| {
        SVector::<f64, 6>::from_fn(|i, _| if i < 3 { a[i] } else { b[i - 3] })
    };
    let sig = OuterSignals {
        x: six(Vector3::new(0.3, 0.1, 0.5), Vector3::new(0.05, -0.02, 0.01)),
        x_dot: six(Vector3::new(0.1, -0.1, 0.0), Vector3::new(0.2, 0.1, -0.1)),
        x_d: six(Vector3::new(0.32, 0.1, 0.48), Vector3::zeros()),
        x_d_dot: six(Vector3::new(0.0, 0.15, 0.0), Vector3::new(0.1, 0.0, 0.05)),
        x_d_ddot: six(Vector3::new(-0.1, 0.0, 0.0), Vector3::new(0.0, 0.02, 0.0)),
        f_h: six(Vector3::new(2.0, -1.0, 0.5), Vector3::new(0.3, -0.2, 0.1)),
    };
    let loops = |fixed_orientation: bool| {
        // The shipped pose scenarios' loops: mode (b), or mode (a).
        let text = if fixed_orientation {
            hri_arm::PANDA_POSE_FIXED_ORIENTATION_TOML
        } else {
            hri_arm::PANDA_POSE_ADAPTIVE_TOML
        };
        let shipped =
            <hri_arm::ArmScenarioConfig as hri_arm::StudyConfig>::from_toml(text).unwrap();
        let (ic, oc) = (shipped.inner, shipped.outer);
        hri_cascade::Cascade::new(
            ImpedanceLoop::<6>::new(&oc).unwrap(),
            InnerLoop::<6>::new(&ic).unwrap(),
            hri_cascade::Period::constant(1e-3),
        )
    };
    for (name, fixed) in [
        ("controller_step_pose_six_axes", false),
        ("controller_step_pose_fixed_orientation", true),
    ] {
        let cascade = loops(fixed);
        let mut st = cascade.initial_state(&[0.0; 6], &[0.0; 6]).unwrap();
        c.bench_function(name, |b| {
            b.iter(|| cascade.step(0.0, black_box(&sig), &mut st).unwrap().1.tau)
        });
    }
}

criterion_group!(benches, controller_step);
criterion_main!(benches);
