use super::*;
use nalgebra::Vector2;
use proptest::prelude::*;

fn signals(e1: Vector2<f64>) -> InnerSignals<2> {
    let x = Vector2::new(1.1, 0.6);
    InnerSignals {
        x,
        x_dot: Vector2::new(0.1, -0.2),
        x_d: Vector2::new(1.4, 0.9),
        x_m: x + e1,
        x_m_dot: Vector2::new(0.0, 0.5),
        x_m_ddot: Vector2::new(-0.5, 0.0),
        f_h: Vector2::new(3.0, -4.0),
    }
}

#[test]
fn paper_config_is_valid() {
    let c = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    assert_eq!(c.weight_len(), 40);
    assert_eq!(c.network().dim(), 6);
    assert!(c.initial_weights().iter().all(|&w| w == 0.0));
}

#[test]
fn invalid_configs_are_typed_and_name_the_field() {
    use hri_config::{Problem, ValueError};
    type Case = (
        Box<dyn Fn(&mut InnerLoopConfig)>,
        fn(&ConfigError) -> bool,
        &'static str,
    );
    fn value(e: &ConfigError, field: &str, problem: fn(&Problem) -> bool) -> bool {
        matches!(e, ConfigError::Value(ValueError { field: f, problem: p }) if f == field && problem(p))
    }
    let cases: Vec<Case> = vec![
        (
            Box::new(|c| c.ks[1] = 0.4),
            |e| matches!(e, ConfigError::KsTooSmall { axis: 1, value } if *value == 0.4),
            "ks[1]",
        ),
        (
            Box::new(|c| c.k1 = vec![10.0]),
            |e| {
                value(e, "k1", |p| {
                    matches!(
                        p,
                        Problem::Length {
                            expected: 2,
                            got: 1
                        }
                    )
                })
            },
            "k1",
        ),
        (
            Box::new(|c| c.k1[0] = f64::NAN),
            |e| {
                value(
                    e,
                    "k1[0]",
                    |p| matches!(p, Problem::NotPositive(v) if v.is_nan()),
                )
            },
            "k1[0]",
        ),
        (
            Box::new(|c| c.gamma[0] = 0.0),
            |e| value(e, "gamma[0]", |p| *p == Problem::NotPositive(0.0)),
            "gamma[0]",
        ),
        (
            Box::new(|c| c.sigma[1] = -0.02),
            |e| value(e, "sigma[1]", |p| *p == Problem::NotPositive(-0.02)),
            "sigma[1]",
        ),
        (
            Box::new(|c| c.kappa_e_m = 0.0),
            |e| value(e, "kappa_e_m", |p| *p == Problem::NotPositive(0.0)),
            "kappa_e_m",
        ),
        (
            Box::new(|c| c.network.width = -1.0),
            |e| value(e, "network.width", |p| *p == Problem::NotPositive(-1.0)),
            "network.width",
        ),
        (
            Box::new(|c| c.network.nodes = 1),
            |e| matches!(e, ConfigError::Network(hri_rbf::RbfError::TooFew { .. })),
            "nodes",
        ),
        (
            Box::new(|c| c.network.inputs.clear()),
            |e| value(e, "network.inputs", |p| *p == Problem::Empty),
            "network.inputs",
        ),
        (
            Box::new(|c| c.network.inputs.push(InnerInput::E1)),
            |e| value(e, "network.inputs", |p| matches!(p, Problem::Repeated(_))),
            "network.inputs",
        ),
        (
            Box::new(|c| c.network.centre_range = [1.0, -1.0]),
            |e| matches!(e, ConfigError::Network(_)),
            "centre_range",
        ),
        (
            Box::new(|c| c.network.initial_weight = f64::INFINITY),
            |e| {
                value(e, "network.initial_weight", |p| {
                    *p == Problem::NonFinite(f64::INFINITY)
                })
            },
            "initial_weight",
        ),
    ];
    for (mutate, is_expected, field) in cases {
        let mut c = InnerLoopConfig::paper();
        mutate(&mut c);
        let e = InnerLoop::<2>::new(&c).unwrap_err();
        assert!(is_expected(&e), "{field}: unexpected {e:?}");
        // The whole message, sources included, still names the field.
        let text = hri_config::chain(&e);
        assert!(text.contains(field), "expected `{field}` in: {text}");
    }
}

#[test]
fn quadratic_law_matches_eq_14() {
    let mut cfg = InnerLoopConfig::paper();
    cfg.law = ControlLaw::Quadratic;
    cfg.network.initial_weight = 0.3;
    let c = InnerLoop::<2>::new(&cfg).unwrap();
    let w = c.initial_weights();
    let mut ws = c.workspace();
    let s = signals(Vector2::new(0.2, -0.1));
    let out = c.output(0.0, &w, &s, &mut ws).unwrap().into_output();
    let e = c.errors(&s);
    let nn0: f64 = ws.activations()[..20].iter().map(|h| 0.3 * h).sum();
    assert!((out.nn[0] - nn0).abs() < 1e-12);
    let expect = -s.f_h + out.nn + Vector2::new(200.0, 200.0).component_mul(&e.es) + e.e1;
    assert!((out.tau - expect).norm() < 1e-12);
    assert_eq!(out.barrier_margin, f64::INFINITY);
    // Z1 for axis 0 is [e1, e2, ė1, ẋr, ẍr, es]_0.
    let z0 = [
        e.e1[0],
        e.e2[0],
        e.e1_dot[0],
        e.xr_dot[0],
        e.xr_ddot[0],
        e.es[0],
    ];
    let h0 = c.network().activations(&z0).unwrap();
    assert_eq!(&ws.activations()[..20], &h0[..]);
}

#[test]
fn barrier_law_matches_eq_24_and_faults_at_the_bound() {
    let c = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let w = c.initial_weights();
    let mut ws = c.workspace();
    let e1 = Vector2::new(0.6, 0.6);
    let s = signals(e1);
    let out = c.output(0.0, &w, &s, &mut ws).unwrap();
    let e = c.errors(&s);
    let expect = -s.f_h + Vector2::new(200.0, 200.0).component_mul(&e.es) + e1 / (1.0 - 0.72);
    assert!((out.tau - expect).norm() < 1e-9);
    assert!((out.barrier_margin - (1.0 - 0.72f64.sqrt())).abs() < 1e-15);
    let s = signals(Vector2::new(0.8, 0.6)); // ‖e1‖ = 1 = κ_e
    match c.output(2.5, &w, &s, &mut ws) {
        Err(InnerFault::BarrierReached {
            t,
            e1_norm,
            kappa_e,
        }) => {
            assert_eq!(t, 2.5);
            assert!((e1_norm - 1.0).abs() < 1e-12);
            assert_eq!(kappa_e, 1.0);
        }
        other => panic!("expected BarrierReached, got {other:?}"),
    }
}

#[test]
fn weight_rates_follow_eq_16_and_step_is_euler() {
    let mut cfg = InnerLoopConfig::paper();
    cfg.network.initial_weight = 0.5;
    cfg.gamma = vec![2.0, 3.0];
    let c = InnerLoop::<2>::new(&cfg).unwrap();
    let mut w = c.initial_weights();
    let mut ws = c.workspace();
    let mut rate = vec![0.0; c.weight_len()];
    let s = signals(Vector2::new(0.1, 0.2));
    let out = c.evaluate(0.0, &w, &s, &mut ws, &mut rate).unwrap();
    for j in 0..2 {
        for i in 0..20 {
            let h = ws.activations()[j * 20 + i];
            let g = cfg.gamma[j];
            let expect = g * (h * out.errors.es[j] - 0.02 * 0.5);
            assert!((rate[j * 20 + i] - expect).abs() < 1e-14);
        }
    }
    let w0 = w.clone();
    c.step(0.0, &mut w, &s, &mut ws, Period::constant(1e-3))
        .unwrap();
    for k in 0..w.len() {
        assert!((w[k] - (w0[k] + 1e-3 * rate[k])).abs() < 1e-15);
    }
}

#[test]
fn non_finite_signal_and_bad_lengths_are_faults() {
    let c = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let mut w = c.initial_weights();
    let mut ws = c.workspace();
    let mut s = signals(Vector2::new(0.1, 0.1));
    s.f_h[1] = f64::NAN;
    let e = c
        .step(1.0, &mut w, &s, &mut ws, Period::constant(1e-3))
        .unwrap_err();
    assert!(
        matches!(
            e,
            InnerFault::NonFiniteSignal {
                signal: "f_h",
                axis: 1,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        w.iter().all(|&v| v == 0.0),
        "weights must be untouched on a fault"
    );
    let s = signals(Vector2::new(0.1, 0.1));
    w[3] = f64::INFINITY;
    assert!(matches!(
        c.output(0.0, &w, &s, &mut ws),
        Err(InnerFault::NonFiniteWeight { index: 3, .. })
    ));
}

#[test]
fn input_selection_is_configurable() {
    let mut cfg = InnerLoopConfig::paper();
    cfg.network.inputs.extend([InnerInput::X, InnerInput::XDot]);
    let c = InnerLoop::<2>::new(&cfg).unwrap();
    assert_eq!(c.network().dim(), 8);
    let mut ws = c.workspace();
    let w = c.initial_weights();
    let _ = c
        .output(0.0, &w, &signals(Vector2::new(0.1, 0.0)), &mut ws)
        .unwrap();
    cfg.network.inputs.push(InnerInput::X);
    assert!(
        InnerLoop::<2>::new(&cfg)
            .unwrap_err()
            .to_string()
            .contains("twice")
    );
}

#[test]
fn lyapunov_functions_match_17_and_25() {
    let mut cfg = InnerLoopConfig::paper();
    cfg.network.initial_weight = 0.1;
    let c = InnerLoop::<2>::new(&cfg).unwrap();
    let w = c.initial_weights();
    let w_star = vec![0.3; 40];
    let e1 = Vector2::new(0.3, 0.4);
    let es = Vector2::new(1.0, -2.0);
    let m = nalgebra::Matrix2::new(2.0, 0.5, 0.5, 1.0);
    let quad = 0.5 * es.dot(&(m * es)) + 0.5 * 40.0 * 0.04;
    let v = c.lyapunov(&w, &w_star, &e1, &es, &m);
    assert!((v - (0.5 * (1.0f64 / (1.0 - 0.25)).ln() + quad)).abs() < 1e-12);
    assert_eq!(
        c.lyapunov(&w, &w_star, &Vector2::new(0.6, 0.8), &es, &m),
        f64::INFINITY
    );
    cfg.law = ControlLaw::Quadratic;
    let c = InnerLoop::<2>::new(&cfg).unwrap();
    let v = c.lyapunov(&w, &w_star, &e1, &es, &m);
    assert!((v - (0.5 * 0.25 + quad)).abs() < 1e-12);
    let k = c.lyapunov_constants(4.0, &w_star, 2.0);
    assert!((k.alpha1 - (0.02f64).min(399.0 / 4.0).min(20.0)).abs() < 1e-15);
    assert!((k.alpha2 - 0.5 * (2.0 * 0.02 * 20.0 * 0.09 + 4.0)).abs() < 1e-12);
    assert!((k.envelope(10.0, 0.0) - 10.0).abs() < 1e-12);
}

proptest! {
    #[test]
    fn lemma_1(chi in -0.999_999..0.999_999f64) {
        prop_assert!(lemma1_holds(chi));
    }

    #[test]
    fn barrier_term_keeps_sign_and_blows_up(dir in 0.0..std::f64::consts::TAU, frac in 0.0..0.999f64) {
        let c = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
        let mut quad_cfg = InnerLoopConfig::paper();
        quad_cfg.law = ControlLaw::Quadratic;
        let q = InnerLoop::<2>::new(&quad_cfg).unwrap();
        let w = c.initial_weights();
        let mut ws = c.workspace();
        let u = Vector2::new(dir.cos(), dir.sin());
        let at = |r: f64, ws: &mut InnerWorkspace| {
            let s = signals(u * r);
            let b = c.output(0.0, &w, &s, ws).unwrap().into_output();
            let p = q.output(0.0, &w, &s, ws).unwrap().into_output();
            // τ_barrier − τ_quadratic = e1 (1/(κ² − ‖e1‖²) − 1): isolate the barrier term.
            b.tau - p.tau + s.x_m - s.x
        };
        let r = frac;
        let term = at(r, &mut ws);
        if r > 0.0 {
            prop_assert!(term.dot(&u) > 0.0, "barrier term must point along e1");
        }
        let r2 = r + 0.5 * (1.0 - r);
        let term2 = at(r2, &mut ws);
        prop_assert!(term2.norm() > term.norm());
        let near = at(1.0 - 1e-9, &mut ws);
        prop_assert!(near.norm() > 1e8);
    }
}

#[test]
#[should_panic(expected = "InnerLoop::workspace of another loop?")]
fn a_workspace_of_another_size_is_a_programming_error() {
    let a = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let mut cfg = InnerLoopConfig::paper();
    cfg.network.nodes = 10;
    let mut ws = InnerLoop::<2>::new(&cfg).unwrap().workspace();
    let w = a.initial_weights();
    let _ = a.output(0.0, &w, &signals(Vector2::new(0.01, 0.02)), &mut ws);
}

#[test]
#[should_panic(expected = "`w1` has length 10, expected 40")]
fn weights_of_another_size_are_a_programming_error() {
    let c = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let w = c.initial_weights();
    let _ = c.output(
        0.0,
        &w[..10],
        &signals(Vector2::new(0.1, 0.1)),
        &mut c.workspace(),
    );
}

#[test]
#[should_panic(expected = "`w1_rate` has length 39, expected 40")]
fn a_rate_buffer_of_another_size_is_a_programming_error() {
    let c = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let w = c.initial_weights();
    let mut ws = c.workspace();
    let ev = c
        .output(0.0, &w, &signals(Vector2::new(0.1, 0.1)), &mut ws)
        .unwrap();
    ev.rates(&w, &mut [0.0; 39]);
}

#[test]
fn a_workspace_of_the_same_shape_serves() {
    // A workspace is a buffer, not an identity: one of a loop of the same shape gives the same
    // result.
    let a = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let mut cfg = InnerLoopConfig::paper();
    cfg.k1 = vec![3.0, 4.0];
    let b = InnerLoop::<2>::new(&cfg).unwrap();
    let w = a.initial_weights();
    let s = signals(Vector2::new(0.01, 0.02));
    let mut rate = vec![0.0; a.weight_len()];
    let own = a
        .evaluate(0.0, &w, &s, &mut a.workspace(), &mut rate)
        .unwrap();
    let other = a
        .evaluate(0.0, &w, &s, &mut b.workspace(), &mut rate)
        .unwrap();
    assert_eq!(own, other);
}

#[test]
fn output_then_rates_is_evaluate_and_output_then_advance_is_step() {
    let mut cfg = InnerLoopConfig::paper();
    cfg.network.initial_weight = 0.5;
    let c = InnerLoop::<2>::new(&cfg).unwrap();
    let w: Vec<f64> = (0..c.weight_len()).map(|k| 0.01 * k as f64 - 0.1).collect();
    let s = signals(Vector2::new(0.1, -0.2));
    let (mut ws, mut rate) = (c.workspace(), vec![0.0; c.weight_len()]);
    let whole = c.evaluate(0.3, &w, &s, &mut ws, &mut rate).unwrap();
    let mut ws2 = c.workspace();
    let ev = c.output(0.3, &w, &s, &mut ws2).unwrap();
    let mut rate2 = vec![f64::NAN; c.weight_len()];
    ev.rates(&w, &mut rate2);
    assert_eq!(*ev, whole);
    assert_eq!(rate2, rate, "bit for bit");
    // output + advance is step, bit for bit.
    let (mut w_step, mut w_adv) = (w.clone(), w.clone());
    let stepped = c
        .step(0.3, &mut w_step, &s, &mut ws, Period::constant(1e-3))
        .unwrap();
    let advanced = *ev;
    ev.advance(&mut w_adv, Period::constant(1e-3));
    assert_eq!(w_adv, w_step);
    assert_eq!(advanced, stepped);
}

#[test]
fn a_period_that_is_not_finite_and_positive_cannot_be_made() {
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = Period::new(dt).unwrap_err();
        assert_eq!(e.field, "period_s", "dt = {dt}");
    }
    // A step over a valid period moves the weights.
    let c = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let mut w = c.initial_weights();
    let w0 = w.clone();
    let mut ws = c.workspace();
    let s = signals(Vector2::new(0.1, -0.05));
    c.step(0.0, &mut w, &s, &mut ws, Period::new(1e-3).unwrap())
        .unwrap();
    assert_ne!(w, w0);
}

#[test]
fn a_command_that_overflows_from_finite_signals_is_a_fault_not_an_infinite_force() {
    let c = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let w = c.initial_weights();
    let mut ws = c.workspace();
    // Every signal finite, but ė1 = ẋ_m − ẋ overflows on axis 1, and so would τ.
    let mut s = signals(Vector2::new(0.1, 0.1));
    s.x_m_dot[1] = 1e308;
    s.x_dot[1] = -1e308;
    let e = c.output(0.5, &w, &s, &mut ws).unwrap_err();
    match e {
        InnerFault::NonFiniteSignal {
            t,
            signal: "tau",
            axis: 1,
            value,
        } => {
            assert_eq!(t, 0.5);
            assert!(!value.is_finite());
        }
        other => panic!("expected a non-finite tau, got {other:?}"),
    }
    // Large but representable values still give a (finite) command.
    s.x_m_dot[1] = 1e150;
    s.x_dot[1] = -1e150;
    let out = c.output(0.5, &w, &s, &mut ws).unwrap();
    assert!(out.tau.iter().all(|v| v.is_finite()));
}
