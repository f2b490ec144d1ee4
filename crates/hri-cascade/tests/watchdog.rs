//! The watchdog of the sampled-data controller: injected dropouts, repeated samples, jitter of
//! ±20 % of the period, NaN bursts, loop faults and arbitrary bit patterns. No non-finite
//! command ever leaves it, and a fault is reported at the sample that carries it.

use hri_cascade::nalgebra::Vector2;
use hri_cascade::{
    Cascade, ImpedanceConfig, ImpedanceLoop, InnerLoop, InnerLoopConfig, OuterSignals, Period,
    SafeAction, Supervised, SupervisedState, WatchdogConfig, WatchdogFault,
};
use proptest::prelude::*;

const DT: f64 = 1e-3;

fn supervised() -> (Supervised<2>, SupervisedState<2>) {
    supervised_at(DT)
}

/// The toy plant of the crate's example: a 2 kg point mass pushed by the command and held by
/// the human's spring towards the paper's circle.
struct Toy {
    x: Vector2<f64>,
    v: Vector2<f64>,
}

impl Toy {
    fn new() -> Self {
        Self {
            x: Vector2::new(1.5, 1.0),
            v: Vector2::zeros(),
        }
    }

    fn signals(&self, t: f64) -> OuterSignals<2> {
        let x_d = Vector2::new(1.0 + 0.5 * t.cos(), 1.0 + 0.5 * t.sin());
        let x_d_dot = Vector2::new(-0.5 * t.sin(), 0.5 * t.cos());
        OuterSignals {
            x: self.x,
            x_dot: self.v,
            x_d,
            x_d_dot,
            x_d_ddot: -(x_d - Vector2::new(1.0, 1.0)),
            f_h: 50.0 * (x_d - self.x),
        }
    }

    fn advance(&mut self, tau: &Vector2<f64>, f_h: &Vector2<f64>, dt: f64) {
        let a = (tau + f_h) / 2.0;
        self.v += a * dt;
        self.x += self.v * dt;
    }
}

/// A small deterministic generator for the jitter.
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn jitter_within_twenty_percent_is_no_fault() {
    let (sup, mut st) = supervised();
    let mut toy = Toy::new();
    let (mut t, mut seed) = (0.0, 7u64);
    for _ in 0..3000 {
        let s = toy.signals(t);
        let c = sup.step(t, &s, &mut st);
        assert!(c.status.is_ok(), "t = {t}: {:?}", c.status);
        assert!(c.tau.iter().all(|v| v.is_finite()));
        let dt = DT * (0.8 + 0.4 * lcg(&mut seed));
        toy.advance(&c.tau, &s.f_h, dt);
        t += dt;
    }
}

#[test]
fn a_dropout_beyond_the_gap_limit_is_reported_at_the_next_sample_and_recovers() {
    let (sup, mut st) = supervised();
    let mut toy = Toy::new();
    let mut last_good = Vector2::zeros();
    for k in 0..400 {
        let t = k as f64 * DT;
        let s = toy.signals(t);
        // Samples 100..=101 lost (a gap of 3 periods: accepted); 200..=205 lost (7: a fault).
        if (100..=101).contains(&k) || (200..=205).contains(&k) {
            toy.advance(&last_good, &s.f_h, DT);
            continue;
        }
        let c = sup.step(t, &s, &mut st);
        match k {
            206 => {
                let (fault, action) = c.status.unwrap_err();
                assert!(
                    matches!(fault, WatchdogFault::Gap { periods, .. } if (periods - 7.0).abs() < 1e-6),
                    "{fault}"
                );
                assert_eq!(action, SafeAction::ZeroForce);
                assert_eq!(c.tau, Vector2::zeros());
            }
            _ => assert!(c.status.is_ok(), "sample {k}: {:?}", c.status),
        }
        last_good = c.tau;
        toy.advance(&c.tau, &s.f_h, DT);
    }
}

#[test]
fn a_repeated_sample_holds_the_last_command_once() {
    let (sup, mut st) = supervised();
    let toy = Toy::new();
    let s = toy.signals(0.0);
    let first = sup.step(0.0, &s, &mut st);
    assert!(first.status.is_ok());
    let again = sup.step(0.0, &s, &mut st);
    let (fault, action) = again.status.unwrap_err();
    assert!(
        matches!(fault, WatchdogFault::NotLater { t: 0.0, last: 0.0 }),
        "{fault}"
    );
    assert_eq!(action, SafeAction::HoldLast);
    assert_eq!(again.tau, first.tau);
    // Earlier than the last: still refused, now with zero force.
    let back = sup.step(-DT, &s, &mut st);
    assert_eq!(back.status.unwrap_err().1, SafeAction::ZeroForce);
    assert_eq!(back.tau, Vector2::zeros());
    assert!(sup.step(DT, &toy.signals(DT), &mut st).status.is_ok());
}

#[test]
fn a_nan_burst_holds_once_then_zeroes_and_recovers() {
    let (sup, mut st) = supervised();
    let mut toy = Toy::new();
    let mut held = Vector2::zeros();
    for k in 0..300 {
        let t = k as f64 * DT;
        let mut s = toy.signals(t);
        let burst = (100..110).contains(&k);
        if burst {
            s.f_h[1] = f64::NAN;
        }
        let c = sup.step(t, &s, &mut st);
        assert!(c.tau.iter().all(|v| v.is_finite()));
        if burst {
            let (fault, action) = c.status.unwrap_err();
            assert!(
                matches!(
                    fault,
                    WatchdogFault::NonFinite {
                        signal: "f_h",
                        axis: 1,
                        ..
                    }
                ),
                "{fault}"
            );
            if k == 100 {
                assert_eq!(action, SafeAction::HoldLast);
                assert_eq!(c.tau, held);
            } else {
                assert_eq!(action, SafeAction::ZeroForce);
            }
            toy.advance(&c.tau, &toy.signals(t).f_h, DT);
        } else if k == 110 {
            // Ten samples refused: the state is 11 periods old, past the gap limit of 3.
            let (fault, action) = c.status.unwrap_err();
            assert!(matches!(fault, WatchdogFault::Gap { .. }), "{fault}");
            assert_eq!(action, SafeAction::ZeroForce);
            toy.advance(&c.tau, &s.f_h, DT);
        } else {
            assert!(c.status.is_ok(), "sample {k}");
            held = c.tau;
            toy.advance(&c.tau, &s.f_h, DT);
        }
    }
}

#[test]
fn a_loop_fault_gives_the_safe_command_and_leaves_the_state() {
    let (sup, mut st) = supervised();
    let toy = Toy::new();
    assert!(sup.step(0.0, &toy.signals(0.0), &mut st).status.is_ok());
    let before = (st.cascade.outer().to_vec(), st.cascade.w1().to_vec());
    // The robot 5 m from the reference: past the barrier κ_e of (24).
    let mut s = toy.signals(DT);
    s.x += Vector2::new(5.0, 0.0);
    let c = sup.step(DT, &s, &mut st);
    let (fault, _) = c.status.unwrap_err();
    assert!(matches!(fault, WatchdogFault::Controller { .. }), "{fault}");
    assert!(fault.to_string().contains("barrier"), "{fault}");
    assert_eq!(
        (st.cascade.outer().to_vec(), st.cascade.w1().to_vec()),
        before
    );
}

#[test]
fn the_gap_limit_is_validated() {
    let cascade = supervised().0.cascade().clone();
    for bad in [1.0, 0.5, f64::NAN, f64::INFINITY] {
        let e = Supervised::new(
            cascade.clone(),
            &WatchdogConfig {
                max_gap_periods: bad,
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("max_gap_periods"), "{e}");
    }
}

/// The watchdog around a cascade of period `dt` and its state.
fn supervised_at(dt: f64) -> (Supervised<2>, SupervisedState<2>) {
    let cascade = Cascade::<2>::new(
        ImpedanceLoop::new(&ImpedanceConfig::paper_adaptive()).unwrap(),
        InnerLoop::new(&InnerLoopConfig::paper()).unwrap(),
        Period::constant(dt),
    );
    let sup = Supervised::new(cascade, &WatchdogConfig::default()).unwrap();
    let st = sup.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    (sup, st)
}

/// Run the toy loop at sample times `times` through `sup`; the commands.
fn commands(sup: &Supervised<2>, st: &mut SupervisedState<2>, times: &[f64]) -> Vec<Vector2<f64>> {
    let mut toy = Toy::new();
    let mut out = Vec::new();
    for (k, &t) in times.iter().enumerate() {
        let s = toy.signals(t);
        let c = sup.step(t, &s, st);
        assert!(c.status.is_ok(), "t = {t}: {:?}", c.status);
        let next = times.get(k + 1).map_or(DT, |n| n - t);
        toy.advance(&c.tau, &s.f_h, next);
        out.push(c.tau);
    }
    out
}

/// The cascade advances over the interval the loop measured: a loop at 500 Hz on a 1 kHz
/// cascade computes what a 500 Hz cascade computes (to rounding), not a 1 kHz one's numbers
/// at half the time; a loop on its nominal clock is the plain cascade bit for bit.
#[test]
fn the_state_advances_over_the_measured_interval() {
    let times: Vec<f64> = (0..1000).map(|k| k as f64 * 2.0 * DT).collect();
    let (fast, mut fast_st) = supervised_at(DT);
    let (slow, mut slow_st) = supervised_at(2.0 * DT);
    let a = commands(&fast, &mut fast_st, &times);
    let b = commands(&slow, &mut slow_st, &times);
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).norm() / y.norm().max(1.0))
        .fold(0.0, f64::max);
    // The measured intervals carry the rounding of the times (~1e-16 each), the 500 Hz
    // cascade's are exact: 1e-10 over 1000 samples, against the 3.5 % of C a nominal period
    // made of it.
    assert!(worst < 1e-10, "{worst:e}");
    let ours = |st: &SupervisedState<2>| st.cascade.outer().to_vec();
    assert!(
        ours(&fast_st)
            .iter()
            .zip(ours(&slow_st))
            .all(|(x, y)| (x - y).abs() <= 1e-10 * y.abs().max(1.0))
    );

    // 2.5 periods since the last sample: the state advances over 2.5 periods, not one.
    let (sup, mut st) = supervised_at(DT);
    let c = sup.cascade().clone();
    let zero = |_: &hri_cascade::InnerOutput<2>| Vector2::zeros();
    let (mut over, mut one) = (
        c.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap(),
        c.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap(),
    );
    let toy = Toy::new();
    for (t, interval) in [(0.0, DT), (2.5 * DT, 2.5 * DT)] {
        let s = toy.signals(t);
        assert!(sup.step(t, &s, &mut st).status.is_ok());
        c.step_over(t, Period::constant(interval), &s, &mut over, zero)
            .unwrap();
        c.step(t, &s, &mut one).unwrap();
    }
    assert_eq!(st.cascade.outer(), over.outer());
    assert_eq!(st.cascade.w1(), over.w1());
    assert_ne!(st.cascade.w1(), one.w1());

    // On the nominal clock (times k·T in floating point): the cascade's own steps, bit for bit.
    let (sup, mut st) = supervised_at(DT);
    let cascade = sup.cascade().clone();
    let mut plain = cascade.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let mut toy = Toy::new();
    for k in 0..3000 {
        let t = k as f64 * DT;
        let s = toy.signals(t);
        let c = sup.step(t, &s, &mut st);
        let (_, io) = cascade.step(t, &s, &mut plain).unwrap();
        assert_eq!(c.tau, io.tau, "sample {k}");
        toy.advance(&c.tau, &s.f_h, DT);
    }
    assert_eq!(st.cascade.outer(), plain.outer());
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>().prop_map(f64::from_bits),
        Just(f64::NAN),
        Just(f64::INFINITY),
        -10.0..10.0f64,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Arbitrary bit patterns in every signal and the time, after a few good samples: never a
    /// panic, never a non-finite command.
    #[test]
    fn arbitrary_inputs_never_give_a_non_finite_command(
        t in any_f64(),
        vals in prop::collection::vec(any_f64(), 12),
    ) {
        let (sup, mut st) = supervised();
        let toy = Toy::new();
        for k in 0..3 {
            let t = k as f64 * DT;
            prop_assert!(sup.step(t, &toy.signals(t), &mut st).status.is_ok());
        }
        let v = |i: usize| Vector2::new(vals[2 * i], vals[2 * i + 1]);
        let s = OuterSignals { x: v(0), x_dot: v(1), x_d: v(2), x_d_dot: v(3), x_d_ddot: v(4), f_h: v(5) };
        let c = sup.step(t, &s, &mut st);
        prop_assert!(c.tau.iter().all(|x| x.is_finite()), "{:?} from {s:?}", c.tau);
    }
}

/// The cascade's own tests, on the built library.
mod cascade {
    use hri_blf::InnerLoopConfig;
    use hri_cascade::*;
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
                    proptest::prop_assert!(st.outer().iter().chain(st.w1()).all(|x| x.is_finite()));
                }
                Err(e) => {
                    proptest::prop_assert!(!e.to_string().is_empty());
                    proptest::prop_assert_eq!(st.outer(), before.outer());
                    proptest::prop_assert_eq!(st.w1(), before.w1());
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
}
