use super::*;
use hri_blf::InnerLoopConfig;
use hri_impedance::ImpedanceConfig;
use nalgebra::Vector2;

#[test]
fn cascade_step_is_the_two_steps_bit_for_bit_and_atomic_on_a_fault() {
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
        matches!(e, CascadeFault::Inner(InnerFault::BarrierReached { .. })),
        "{e}"
    );
    assert_eq!((st.outer, st.w1), (before.outer, before.w1));
    // The period is validated once.
    for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let e = Cascade::new(outer.clone(), inner.clone(), bad).unwrap_err();
        assert!(matches!(e, CascadeConfigError::Period { .. }), "{e}");
        assert!(e.to_string().contains("period_s"), "{e}");
    }
}
