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
    let cascade = Cascade::new(outer.clone(), inner.clone(), Period::constant(1e-3));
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
        let oo2 = outer
            .step(t, &mut os, &s, &mut ows, Period::constant(1e-3))
            .unwrap();
        let io2 = inner
            .step(
                t,
                &mut w1,
                &inner_signals(&s, &oo2),
                &mut iws,
                Period::constant(1e-3),
            )
            .unwrap();
        assert_eq!((oo, io), (oo2, io2));
        assert_eq!(st.outer(), &os[..]);
        assert_eq!(st.w1(), &w1[..]);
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
    assert_eq!((st.outer(), st.w1()), (before.outer(), before.w1()));
    // The period is validated once, where it is made.
    for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert_eq!(Period::new(bad).unwrap_err().field, "period_s");
    }
}

/// A value drawn from the hostile end as often as from the ordinary range.
fn hostile() -> impl proptest::strategy::Strategy<Value = f64> {
    use proptest::prelude::*;
    prop_oneof![
        4 => -2.0..2.0f64,
        1 => prop_oneof![
            Just(0.0),
            Just(1e300),
            Just(-1e300),
            Just(f64::MAX),
            Just(f64::MIN),
            Just(1e-310),
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
        ],
    ]
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config::with_cases(2000))]
    /// Whatever the measurements (ordinary, huge, tiny, NaN, ±∞): `step` either returns a
    /// finite command and a finite reference, with a finite state after it, or a fault with the
    /// state untouched. Never a panic, never an infinite or NaN force.
    #[test]
    fn hostile_signals_give_a_finite_command_or_a_fault_that_changes_nothing(
        v in proptest::collection::vec(hostile(), 12),
        t in 0.0..10.0f64,
    ) {
        let cascade = Cascade::<2>::new(
            ImpedanceLoop::new(&ImpedanceConfig::paper_adaptive()).unwrap(),
            InnerLoop::new(&InnerLoopConfig::paper()).unwrap(),
            Period::constant(1e-3),
        );
        let mut st = cascade.initial_state(&[0.01, 0.0], &[0.0, 0.02]).unwrap();
        // A measured x near the plan, so that ordinary draws usually pass the barrier.
        let s = OuterSignals {
            x: Vector2::new(1.1 + 0.1 * v[0], 0.6 + 0.1 * v[1]),
            x_dot: Vector2::new(v[2], v[3]),
            x_d: Vector2::new(1.1 + 0.01 * v[4], 0.6 + 0.01 * v[5]),
            x_d_dot: Vector2::new(v[6], v[7]),
            x_d_ddot: Vector2::new(v[8], v[9]),
            f_h: Vector2::new(10.0 * v[10], 10.0 * v[11]),
        };
        let before = st.clone();
        match cascade.step(t, &s, &mut st) {
            Ok((oo, io)) => {
                proptest::prop_assert!(io.tau.iter().all(|x| x.is_finite()), "tau {:?}", io.tau);
                proptest::prop_assert!(oo.x_m_ddot.iter().all(|x| x.is_finite()));
                proptest::prop_assert!(st.outer.iter().chain(&st.w1).all(|x| x.is_finite()));
            }
            Err(e) => {
                proptest::prop_assert!(!e.to_string().is_empty());
                proptest::prop_assert_eq!(&st.outer, &before.outer);
                proptest::prop_assert_eq!(&st.w1, &before.w1);
            }
        }
    }
}

/// An axis the actuator holds keeps its network term from moving further in the held
/// direction, is marked saturated, and leaves the other axis exactly as a plain step would; a
/// zero shortfall is the plain step bit for bit.
#[test]
fn a_held_axis_does_not_wind_up_and_the_others_are_untouched() {
    let (outer, inner) = (
        ImpedanceLoop::<2>::new(&ImpedanceConfig::paper_adaptive()).unwrap(),
        InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap(),
    );
    let cascade = Cascade::new(outer, inner.clone(), Period::constant(1e-3));
    // The robot stays 5 cm short of the plan on axis 1: e_s > 0 there, and the network term
    // (and with it τ_1) grows.
    let s = OuterSignals {
        x: Vector2::new(1.05, 0.6),
        x_dot: Vector2::zeros(),
        x_d: Vector2::new(1.1, 0.6),
        x_d_dot: Vector2::zeros(),
        x_d_ddot: Vector2::zeros(),
        f_h: Vector2::zeros(),
    };
    let mut plain = cascade.initial_state(&[0.0; 2], &[0.0; 2]).unwrap();
    let mut zero = plain.clone();
    let mut held = plain.clone();
    let nn = |st: &CascadeState, j: usize| {
        let mut ws = inner.workspace();
        let sig = inner_signals(&s, &{
            let o = cascade.outer();
            let mut ows = o.workspace();
            *o.output(0.0, st.outer(), &s, &mut ows).unwrap()
        });
        inner.output(0.0, st.w1(), &sig, &mut ws).unwrap().nn[j]
    };
    for k in 0..500 {
        let t = k as f64 * 1e-3;
        let (_, a) = cascade.step(t, &s, &mut plain).unwrap();
        let (_, b) = cascade
            .step_with(t, &s, &mut zero, |_| nalgebra::SVector::zeros())
            .unwrap();
        assert_eq!(a, b);
        assert_eq!(plain.w1(), zero.w1());
        // The actuator delivers 1 N less than commanded on axis 1 (index 0).
        let (_, c) = cascade
            .step_with(t, &s, &mut held, |io| {
                assert!(io.tau[0].is_finite());
                Vector2::new(1.0, 0.0)
            })
            .unwrap();
        assert_eq!(c.saturated, [true, false]);
    }
    let sn = inner.network().nodes();
    assert_eq!(plain.w1()[sn..], held.w1()[sn..], "axis 2 moved");
    let (grown, kept) = (nn(&plain, 0), nn(&held, 0));
    assert!(grown > 1e-3, "the plain network term grew: {grown}");
    assert!(kept <= 1e-12, "the held axis wound up: {kept}");
}
