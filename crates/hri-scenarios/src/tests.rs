use super::*;
use hri_human::{HumanLimb, HumanSignals};
use nalgebra::Vector2;

#[test]
fn state_layout_names_every_part() {
    let s = paper_adaptive();
    let sys = s.continuous_system();
    let l = sys.core().layout();
    assert_eq!(l.len, 4 + 44 + 40 + 3);
    assert_eq!(l.name(0), "q[0]");
    assert_eq!(l.name(3), "q_dot[1]");
    assert_eq!(l.name(4), "x_b[0]");
    assert_eq!(l.name(7), "x_b_dot[1]");
    assert_eq!(l.name(8), "w2[0]");
    assert_eq!(l.name(48), "w1[0]");
    assert_eq!(l.name(l.quad), "cost_c");
    assert_eq!(l.name(l.quad + 2), "int_e2_sq");
}

#[test]
fn initial_state_places_the_arm_at_x0() {
    let s = paper_fixed();
    let (q, qd) = s.initial_joint_state();
    use hri_manipulator::Manipulator;
    let x = s.arm().forward_kinematics(&q);
    assert!((x - Vector2::new(1.1, 0.6)).norm() < 1e-12);
    assert_eq!(qd, Vector2::zeros());
    assert!(q[1] < 0.0, "elbow up");
    assert!(!s.outer().is_adaptive());
    assert_eq!(s.initial_state().len(), 4 + 4 + 40 + 3);
}

#[test]
fn released_human_applies_no_force() {
    let mut c = paper_adaptive_config();
    c.time.t_final_s = 7.0;
    if let HumanConfig::Paper { release_s, .. } = &mut c.human {
        *release_s = Some([5.0, 6.0]);
    }
    let r = Scenario::new(c).unwrap().run();
    assert!(r.completed());
    let t = r.trace.column("t").unwrap();
    let f = r.trace.column("f_h_norm").unwrap();
    for (ti, fi) in t.iter().zip(&f) {
        if *ti >= 5.0 && *ti < 6.0 {
            assert_eq!(*fi, 0.0, "t = {ti}");
        }
    }
    assert!(f.iter().zip(&t).any(|(fi, ti)| *ti > 6.0 && *fi > 0.0));
}

#[test]
fn configured_human_matches_eq_4() {
    let c = paper_adaptive_config();
    let HumanConfig::Paper { gains, .. } = c.human else {
        panic!("paper human")
    };
    let h = hri_human::SimplifiedLimb::new(gains);
    let s = HumanSignals {
        t: 3.0,
        x: Vector2::new(1.0, 0.8),
        x_dot: Vector2::new(0.2, -0.1),
        x_ddot: Vector2::zeros(),
        x_d: Vector2::new(1.2, 0.9),
    };
    let k = 1.0 - (-(0.3f64 * 3.0).powi(2)).exp();
    let f = h.force(&s);
    let expect0 =
        -k * (21.0 - 20.0 * 0.2f64.sin()) * 0.2 - k * (201.0 - 200.0 * 0.2f64.sin()) * (1.0 - 1.2);
    assert!((f[0] - expect0).abs() < 1e-12);
}

#[test]
fn sampled_loop_validates_its_rates() {
    let mut c = paper_fixed_config();
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 250.0 };
    let e = Scenario::new(c.clone()).unwrap_err().to_string();
    assert!(e.contains("output_interval_s"), "{e}");
    c.time.output_interval_s = 0.02;
    c.simulation.integrator = IntegratorConfig::Rk4 { dt_s: 0.01 };
    let e = Scenario::new(c.clone()).unwrap_err().to_string();
    assert!(e.contains("dt_s") && e.contains("period"), "{e}");
    c.simulation.integrator = IntegratorConfig::Rk4 { dt_s: 0.001 };
    c.time.t_final_s = 1.0;
    c.time.settle_time_s = 0.5;
    let r = Scenario::new(c).unwrap().run();
    assert!(r.completed());
    assert_eq!(r.samples, 250);
}

#[test]
fn limb_mass_needs_the_sampled_loop_and_changes_the_force() {
    let mut c = paper_adaptive_config();
    c.time.t_final_s = 10.0;
    if let HumanConfig::Paper { limb_mass_kg, .. } = &mut c.human {
        *limb_mass_kg = [1.0, 1.0];
    }
    let e = Scenario::new(c.clone()).unwrap_err().to_string();
    assert!(
        e.contains("human.limb_mass_kg") && e.contains("sampled"),
        "{e}"
    );
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
    let with_mass = Scenario::new(c.clone()).unwrap().run();
    assert!(with_mass.completed(), "{:?}", with_mass.failure);
    if let HumanConfig::Paper { limb_mass_kg, .. } = &mut c.human {
        *limb_mass_kg = [0.0, 0.0];
    }
    let without = Scenario::new(c.clone()).unwrap().run();
    let (a, b) = (with_mass.metrics.cost_c_n2s, without.metrics.cost_c_n2s);
    assert!(
        (a - b).abs() > 1e-3 * b,
        "a 1 kg limb must change C: {a} vs {b}"
    );
    if let HumanConfig::Paper { limb_mass_kg, .. } = &mut c.human {
        *limb_mass_kg = [-1.0, 0.0];
    }
    let e = Scenario::new(c).unwrap_err().to_string();
    assert!(e.contains("limb_mass_kg[0]"), "{e}");
}

#[test]
fn record_after_a_step_reuses_its_evaluation_bit_for_bit() {
    use hri_sim::{OdeSystem, Recorder, Rk4};
    for s in [paper_adaptive(), paper_fixed()] {
        let mut sys = s.continuous_system();
        let mut y = s.initial_state();
        let mut rk4 = Rk4::new(y.len(), 1e-3).unwrap();
        rk4.advance(&mut sys, 0.0, &mut y, 0.05).unwrap();
        // Right after the step at t = 0.05: the step's last evaluation is reused.
        let mut reused = vec![0.0; CHANNELS.len()];
        sys.record(0.05, &y, &mut reused);
        // After an evaluation elsewhere the same point is evaluated afresh.
        let mut dy = vec![0.0; y.len()];
        sys.rhs(0.01, &y, &mut dy).unwrap();
        let mut fresh = vec![0.0; CHANNELS.len()];
        sys.record(0.05, &y, &mut fresh);
        assert_eq!(reused[0], 0.05);
        for (k, (a, b)) in reused.iter().zip(&fresh).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "{}: {a} vs {b}", CHANNELS[k].0);
        }
        // A record at another time never reuses the step's evaluation.
        let mut other = vec![0.0; CHANNELS.len()];
        rk4.advance(&mut sys, 0.05, &mut y, 0.06).unwrap();
        sys.record(0.061, &y, &mut other);
        assert_eq!(other[0], 0.061);
    }
}

#[test]
fn cascade_step_is_the_two_steps_bit_for_bit_and_atomic_on_a_fault() {
    use hri_blf::{InnerFault, InnerLoop, InnerLoopConfig};
    use hri_impedance::{ImpedanceConfig, ImpedanceLoop, OuterSignals};
    let (outer, inner) = (
        ImpedanceLoop::<2>::new(&ImpedanceConfig::paper_adaptive()).unwrap(),
        InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap(),
    );
    let cascade = Cascade::new(outer.clone(), inner.clone(), 1e-3).unwrap();
    let mut st = cascade.initial_state(&[0.01, 0.0], &[0.0, 0.02]).unwrap();
    let mut os = outer.initial_state(&[0.01, 0.0], &[0.0, 0.02]).unwrap();
    let mut w1 = inner.initial_weights();
    let (mut ows, mut iws) = (outer.workspace(), inner.workspace());
    let sig = |t: f64| OuterSignals {
        x: Vector2::new(1.1 + 0.05 * t.sin(), 0.6),
        x_dot: Vector2::new(0.05 * t.cos(), -0.1),
        x_d: Vector2::new(1.1, 0.6 + 0.1 * t),
        x_d_dot: Vector2::new(0.0, 0.1),
        x_d_ddot: Vector2::zeros(),
        f_h: Vector2::new(2.0 * t.cos(), -1.0),
    };
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        let s = sig(t);
        let (oo, io) = cascade.step(t, &s, &mut st).unwrap();
        let oo2 = outer.step(t, &mut os, &s, &mut ows, 1e-3).unwrap();
        let io2 = inner
            .step(t, &mut w1, &inner_signals(&s, &oo2), &mut iws, 1e-3)
            .unwrap();
        assert_eq!((oo, io), (oo2, io2));
        assert_eq!(st.outer, os);
        assert_eq!(st.w1, w1);
    }
    // A position error beyond the barrier bound κ_e: the inner loop faults after the outer
    // loop's output, and neither state moves.
    let before = st.clone();
    let mut far = sig(0.2);
    far.x[0] += 5.0;
    let e = cascade.step(0.2, &far, &mut st).unwrap_err();
    assert!(
        matches!(e, LoopFault::Inner(InnerFault::BarrierReached { .. })),
        "{e}"
    );
    assert_eq!((st.outer, st.w1), (before.outer, before.w1));
    // The period is validated once.
    for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let e = Cascade::new(outer.clone(), inner.clone(), bad).unwrap_err();
        assert!(e.to_string().contains("period_s"), "{e}");
    }
}
