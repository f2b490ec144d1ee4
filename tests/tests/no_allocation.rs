//! The hot paths allocate nothing: controller `evaluate`/`step`, the closed-loop right-hand side,
//! and the integrators' inner loop. A counting global allocator (per thread, so parallel tests
//! do not disturb each other) proves it. The allocator is the only unsafe code in the project.
#![allow(unsafe_code)]

use hri_blf::{ControlLoop, InnerLoop, InnerLoopConfig};
use hri_impedance::{ImpedanceConfig, ImpedanceLoop, OuterSignals};
use hri_scenarios::Study;
use hri_sim::{Integrator, OdeSystem, Rk4};
use nalgebra::Vector2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations<R>(f: impl FnOnce() -> R) -> (u64, R) {
    let before = ALLOCS.with(Cell::get);
    let r = f();
    (ALLOCS.with(Cell::get) - before, r)
}

#[test]
fn counter_sees_allocations() {
    let (n, v) = allocations(|| vec![1u8; 10]);
    assert!(n >= 1 && v.len() == 10);
}

#[test]
fn controller_steps_do_not_allocate() {
    let inner = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let outer = ImpedanceLoop::<2>::new(&ImpedanceConfig::paper_adaptive()).unwrap();
    let mut w1 = inner.initial_weights();
    let mut ostate = outer.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let mut iws = inner.workspace();
    let mut ows = outer.workspace();
    let mut w1_rate = vec![0.0; inner.weight_len()];
    let mut o_rate = vec![0.0; outer.state_len()];
    let (n, ()) = allocations(|| {
        for k in 0..10_000 {
            let t = k as f64 * 1e-3;
            let x = Vector2::new(1.1 + 0.1 * t.sin(), 0.6 + 0.1 * t.cos());
            let os = OuterSignals {
                x,
                x_dot: Vector2::new(0.1, -0.1),
                x_d: Vector2::new(1.0 + 0.5 * t.cos(), 1.0 + 0.5 * t.sin()),
                x_d_dot: Vector2::new(-0.5 * t.sin(), 0.5 * t.cos()),
                x_d_ddot: Vector2::new(-0.5 * t.cos(), -0.5 * t.sin()),
                f_h: Vector2::new(2.0 * t.sin(), -1.0),
            };
            let oo = outer
                .step(
                    t,
                    &mut ostate,
                    &os,
                    &mut ows,
                    hri_cascade::Period::constant(1e-3),
                )
                .unwrap();
            outer
                .evaluate(t, &ostate, &os, &mut ows, &mut o_rate)
                .unwrap();
            let is = hri_scenarios::inner_signals(&os, &oo);
            inner
                .step(
                    t,
                    &mut w1,
                    &is,
                    &mut iws,
                    hri_cascade::Period::constant(1e-3),
                )
                .unwrap();
            inner.evaluate(t, &w1, &is, &mut iws, &mut w1_rate).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in 10⁴ controller steps");
    // The same through the cascade (output, output, then both updates).
    let cascade = hri_scenarios::Cascade::new(
        outer.clone(),
        inner.clone(),
        hri_cascade::Period::constant(1e-3),
    );
    let mut st = cascade.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let (n, ()) = allocations(|| {
        for k in 0..10_000 {
            let t = k as f64 * 1e-3;
            let os = OuterSignals {
                x: Vector2::new(1.1 + 0.1 * t.sin(), 0.6 + 0.1 * t.cos()),
                x_dot: Vector2::new(0.1, -0.1),
                x_d: Vector2::new(1.0 + 0.5 * t.cos(), 1.0 + 0.5 * t.sin()),
                x_d_dot: Vector2::new(-0.5 * t.sin(), 0.5 * t.cos()),
                x_d_ddot: Vector2::new(-0.5 * t.cos(), -0.5 * t.sin()),
                f_h: Vector2::new(2.0 * t.sin(), -1.0),
            };
            cascade.step(t, &os, &mut st).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in 10⁴ cascade steps");
}

#[test]
fn closed_loop_rhs_and_rk4_do_not_allocate() {
    let s = hri_scenarios::paper_adaptive();
    let (mut sys, mut y) = s.continuous_system();
    let mut dy = vec![0.0; y.len()];
    let mut integ = Integrator::Rk4(Rk4::new(y.len(), 1e-3).unwrap());
    // Warm up once (nothing is lazily allocated, but be fair).
    sys.rhs(0.0, &y, &mut dy).unwrap();
    let (n, ()) = allocations(|| {
        for k in 0..1000 {
            sys.rhs(k as f64 * 1e-3, &y, &mut dy).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in 1000 right-hand sides");
    let (n, r) = allocations(|| integ.advance(&mut sys, 0.0, &mut y, 1.0));
    r.unwrap();
    assert_eq!(n, 0, "{n} allocations in 1000 RK4 steps of the closed loop");
}

/// The Panda in 3-D: the 7-joint dynamics, the operational-space map and both loops on three
/// axes, per right-hand side and per RK4 step.
#[test]
fn panda_closed_loop_does_not_allocate() {
    let s = hri_arm::ArmScenario::from_toml(hri_arm::PANDA_ADAPTIVE_TOML).unwrap();
    let (mut sys, mut y) = s.arm_loop::<7>().unwrap().continuous_system();
    let mut dy = vec![0.0; y.len()];
    let mut integ = Integrator::Rk4(Rk4::new(y.len(), 1e-3).unwrap());
    sys.rhs(0.0, &y, &mut dy).unwrap();
    let (n, ()) = allocations(|| {
        for k in 0..200 {
            sys.rhs(k as f64 * 1e-3, &y, &mut dy).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in 200 Panda right-hand sides");
    let (n, r) = allocations(|| integ.advance(&mut sys, 0.0, &mut y, 0.2));
    r.unwrap();
    assert_eq!(n, 0, "{n} allocations in 200 RK4 steps of the Panda's loop");
}

#[test]
fn dopri5_does_not_allocate() {
    let s = hri_scenarios::paper_fixed();
    let (mut sys, mut y) = s.continuous_system();
    let mut integ = Integrator::Dopri5(
        hri_sim::Dopri5::new(y.len(), hri_sim::Dopri5Config::with_tolerances(1e-6, 1e-9)).unwrap(),
    );
    let (n, r) = allocations(|| integ.advance(&mut sys, 0.0, &mut y, 1.0));
    r.unwrap();
    assert_eq!(n, 0, "{n} allocations in DOPRI5 steps");
}

#[test]
fn serial_chain_algorithms_do_not_allocate() {
    use hri_manipulator::{ChainData, Manipulator};
    use hri_urdf::PANDA_HOME;
    use nalgebra::SVector;
    let chain = hri_urdf::panda();
    let mut data = ChainData::new();
    let q = SVector::<f64, 7>::from(PANDA_HOME);
    let qd = SVector::<f64, 7>::from([0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6]);
    let qdd = SVector::<f64, 7>::from([1.0, -0.5, 0.2, 0.3, -1.0, 0.7, 0.1]);
    let (n, sum) = allocations(|| {
        let mut sum = 0.0;
        for _ in 0..100 {
            let d = &mut data;
            sum += chain.rnea(d, &q, &qd, &qdd)[0];
            sum += chain.crba(d, &q)[(0, 0)];
            sum += chain.aba(d, &q, &qd, &qdd)[0];
            sum += chain.nonlinear_effects(d, &q, &qd)[0];
            sum += chain.gravity_torque(d, &q)[0];
            sum += chain.tool_jacobian(d, &q)[(0, 0)];
            sum += chain.tool_jacobian_dot(d, &q, &qd)[(0, 0)];
            sum += chain.tool_acceleration_bias(d, &q, &qd)[0];
            sum += chain.coriolis_matrix(d, &q, &qd)[(0, 0)];
            sum += chain.forward_kinematics(d, &q).tool_position()[0];
            // The trait's methods, each on its own stack scratch.
            sum += chain.forward_dynamics_joint(&q, &qd, &qdd).unwrap()[0];
            sum += Manipulator::kinetic_energy(&chain, &q, &qd);
        }
        sum
    });
    assert!(sum.is_finite());
    assert_eq!(n, 0, "the serial-chain algorithms allocated {n} times");
}

#[test]
fn the_supervised_step_does_not_allocate_even_on_faults() {
    use hri_cascade::{Cascade, Supervised, WatchdogConfig};
    let cascade = Cascade::<2>::new(
        ImpedanceLoop::<2>::new(&ImpedanceConfig::paper_adaptive()).unwrap(),
        InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap(),
        hri_cascade::Period::constant(1e-3),
    );
    let sup = Supervised::new(cascade, &WatchdogConfig::default()).unwrap();
    let mut st = sup.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let (n, sum) = allocations(|| {
        let mut sum = 0.0;
        for k in 0..2_000 {
            let t = k as f64 * 1e-3;
            let mut s = OuterSignals {
                x: Vector2::new(1.5, 1.0),
                x_dot: Vector2::zeros(),
                x_d: Vector2::new(1.0 + 0.5 * t.cos(), 1.0 + 0.5 * t.sin()),
                x_d_dot: Vector2::new(-0.5 * t.sin(), 0.5 * t.cos()),
                x_d_ddot: Vector2::zeros(),
                f_h: Vector2::new(1.0, -0.5),
            };
            if k % 97 == 0 {
                s.f_h[0] = f64::NAN;
            }
            let t = if k % 131 == 0 { t - 1e-3 } else { t };
            sum += sup.step(t, &s, &mut st).tau[0];
        }
        sum
    });
    assert!(sum.is_finite());
    assert_eq!(n, 0, "Supervised::step allocated {n} times");
}

/// The whole pose (beyond the paper): the six-axis cascade step in both modes, the rotations it
/// computes, and the arm's pose task (`ToolPose`: kinematics, `J̇₆`, the map of a wrench).
#[test]
fn the_pose_task_does_not_allocate() {
    use hri_manipulator::{ChainData, Manipulator, ToolPose};
    use nalgebra::{SVector, Vector3};
    let six = |a: [f64; 3], b: [f64; 3]| {
        SVector::<f64, 6>::from_fn(|i, _| if i < 3 { a[i] } else { b[i - 3] })
    };
    let sig = OuterSignals {
        x: six([0.3, 0.1, 0.5], [0.05, -0.02, 0.01]),
        x_dot: six([0.1, -0.1, 0.0], [0.2, 0.1, -0.1]),
        x_d: six([0.32, 0.1, 0.48], [0.0, 0.1, 0.0]),
        x_d_dot: six([0.0, 0.15, 0.0], [0.1, 0.0, 0.05]),
        x_d_ddot: six([-0.1, 0.0, 0.0], [0.0, 0.02, 0.0]),
        f_h: six([2.0, -1.0, 0.5], [0.3, -0.2, 0.1]),
    };
    for fixed_orientation in [false, true] {
        // The shipped pose scenarios' loops: mode (b), or mode (a).
        let text = if fixed_orientation {
            hri_arm::PANDA_POSE_FIXED_ORIENTATION_TOML
        } else {
            hri_arm::PANDA_POSE_ADAPTIVE_TOML
        };
        let shipped =
            <hri_arm::ArmScenarioConfig as hri_arm::StudyConfig>::from_toml(text).unwrap();
        let (ic, oc) = (shipped.inner, shipped.outer);
        let cascade = hri_cascade::Cascade::new(
            ImpedanceLoop::<6>::new(&oc).unwrap(),
            InnerLoop::<6>::new(&ic).unwrap(),
            hri_cascade::Period::constant(1e-3),
        );
        let mut st = cascade.initial_state(&[0.0; 6], &[0.0; 6]).unwrap();
        let (n, sum) = allocations(|| {
            (0..1000)
                .map(|k| cascade.step(k as f64 * 1e-3, &sig, &mut st).unwrap().1.tau[4])
                .sum::<f64>()
        });
        assert!(sum.is_finite());
        assert_eq!(
            n, 0,
            "the six-axis step allocated {n} times (fixed orientation: {fixed_orientation})"
        );
    }
    let chain = hri_urdf::panda();
    let q = SVector::<f64, 7>::from(hri_urdf::PANDA_HOME);
    let qd = SVector::<f64, 7>::from([0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6]);
    let centre = chain.tool_placement(&mut ChainData::new(), &q).rotation;
    let pose = ToolPose::new(chain, &centre).unwrap();
    let mut data = ChainData::new();
    let (n, sum) = allocations(|| {
        let mut sum = 0.0;
        for _ in 0..100 {
            let d = &mut data;
            let (x, j) = pose.kinematics_in(d, &q);
            sum += x[3] + j[(5, 6)];
            sum += pose.chain().tool_jacobian_dot6(d, &q, &qd)[(4, 2)];
            sum += pose.jacobian_dot_times_velocity_in(d, &q, &qd)[5];
            let map = pose.accel_map_in(d, &q, &qd, &j).unwrap();
            sum += map.accel(&six([1.0; 3], [0.1; 3]), &SVector::zeros())[0];
            sum +=
                hri_so3::OrientationError::between(&Vector3::new(0.1, 0.2, 0.3), &Vector3::zeros())
                    .e[0];
        }
        sum
    });
    assert!(sum.is_finite());
    assert_eq!(n, 0, "the pose task's kinematics allocated {n} times");
}

#[test]
fn the_wrench_sensors_pipeline_does_not_allocate_even_on_a_fault() {
    use hri_sensing::{BiasConfig, WrenchPipeline, WrenchSensorConfig};
    let p = WrenchPipeline::new(&WrenchSensorConfig {
        rate_hz: 1000.0,
        bias: BiasConfig::ZeroAt { t_s: 0.0 },
        tool_mass_kg: 0.8,
        tool_com_m: [0.0, 0.0, 0.05],
        tool_point_m: [0.0, 0.0, 0.1],
        gravity_m_s2: [0.0, 0.0, -9.81],
        cutoff_hz: Some(20.0),
        dead_band_n: 0.5,
        dead_band_n_m: 0.05,
    })
    .unwrap();
    let mut st = p.initial_state();
    let r = hri_so3::exp(&nalgebra::Vector3::new(0.1, 0.2, -0.3));
    let (n, ok) = allocations(|| {
        let mut ok = true;
        for k in 0..100 {
            let reading = [1.0, 2.0, 3.0 + k as f64 * 0.01, 0.1, 0.2, 0.3];
            ok &= p.step(&mut st, k as f64 * 1e-3, &reading, &r).is_ok();
        }
        ok &= p.step(&mut st, 0.2, &[f64::NAN; 6], &r).is_err();
        ok
    });
    assert!(ok);
    assert_eq!(n, 0, "the pipeline's step allocated");
}

#[test]
fn the_momentum_observer_does_not_allocate() {
    use hri_sensing::{MomentumObserver, MomentumRule, ObserverConfig, ObserverState};
    let panda = hri_urdf::panda();
    let config = ObserverConfig {
        gain_per_s: 50.0,
        pinv_damping_m: 0.01,
        singular_below: 1e-3,
        torque_quadrature: hri_sensing::TorqueQuadrature::Held,
    };
    let obs = MomentumObserver::new(panda.clone(), &config).unwrap();
    // The rule on any arm's model (a closed loop's plant), with the task's own Jacobian.
    let rule = MomentumRule::new(&config).unwrap();
    let mut st2 = ObserverState::default();
    let (d, mut st) = (
        &mut hri_manipulator::ChainData::new(),
        ObserverState::default(),
    );
    let q = nalgebra::SVector::<f64, 7>::from([0.0, -0.78, 0.0, -2.36, 0.0, 1.57, 0.78]);
    let (qd, tau) = (
        nalgebra::SVector::repeat(0.1),
        nalgebra::SVector::repeat(1.0),
    );
    let (n, ok) = allocations(|| {
        let mut ok = true;
        for k in 0..50 {
            let r = obs.step(d, &mut st, k as f64 * 1e-3, (&q, &qd, &tau));
            ok &= r.is_ok();
            let r = r.unwrap_or_default();
            ok &= !obs.tool_wrench(d, &q, &r).singular && !obs.tool_force(d, &q, &r).singular;
            let r2 = rule.step_arm::<_, 7, 3>(&panda, &mut st2, k as f64 * 1e-3, (&q, &qd, &tau));
            let j = panda.tool_jacobian(d, &q);
            ok &= !rule.wrench(&j, &r2.unwrap_or_default()).singular;
        }
        ok
    });
    assert!(ok);
    assert_eq!(n, 0, "the observer allocated");
}

#[test]
fn the_boundarys_controllers_step_and_report_what_they_adapted_without_allocating() {
    use hri_api::{Cascade, Case, Scenario, Supervised};
    let spec = Scenario::paper(Case::Adaptive).unwrap().controller_spec();
    let mut c = Cascade::new(spec.clone(), 1e-3).unwrap();
    let mut s = Supervised::new(spec, 1e-3, 3.0).unwrap();
    let (x, z, x_d, f) = ([1.1, 0.6], [0.0; 2], [1.5, 1.0], [1.0, -0.5]);
    let v = [&x[..], &z, &x_d, &z, &z, &f];
    let (n, sum) = allocations(|| {
        let (mut tau, mut sum) = ([0.0; 2], 0.0);
        for k in 0..500 {
            let t = k as f64 * 1e-3;
            // Every 50th sample of the supervised one is late: its safe command, no output.
            let ts = if k % 50 == 49 { t - 2e-3 } else { t };
            if c.step(t, v, &mut tau).is_ok() {
                sum += c
                    .adapted()
                    .map_or(f64::NAN, |a| a.b_r[0] + a.k_r[1] + a.x_m[0]);
            }
            let _ = s.step(ts, v, &mut tau);
            sum += s.adapted().map_or(0.0, |a| a.b_r[1]);
        }
        sum
    });
    assert!(sum.is_finite());
    assert_eq!(n, 0, "the boundary's step and adapted allocated {n} times");
}
