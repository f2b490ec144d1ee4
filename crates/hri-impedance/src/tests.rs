use super::*;
use nalgebra::Vector2;
use proptest::prelude::*;

fn sig(f_h: Vector2<f64>) -> OuterSignals<2> {
    OuterSignals {
        x: Vector2::new(1.1, 0.6),
        x_dot: Vector2::new(0.05, -0.1),
        x_d: Vector2::new(1.5, 1.0),
        x_d_dot: Vector2::new(0.0, 0.5),
        x_d_ddot: Vector2::new(-0.5, 0.0),
        f_h,
    }
}

fn adaptive() -> ImpedanceLoop<2> {
    ImpedanceLoop::new(&ImpedanceConfig::paper_adaptive()).unwrap()
}

/// A fixed impedance `B_r = 30`, `K_r = 225` on both axes.
fn fixed_30_225() -> ImpedanceLoop<2> {
    ImpedanceLoop::<2>::new(&ImpedanceConfig {
        mode: ImpedanceMode::Fixed {
            b_r: vec![30.0, 30.0],
            k_r: vec![225.0, 225.0],
        },
        ..ImpedanceConfig::paper_adaptive()
    })
    .unwrap()
}

#[test]
fn paper_initial_impedance_and_reference_model() {
    let o = adaptive();
    assert_eq!(o.state_len(), 44);
    let mut st = o.initial_state(&[0.01, -0.02], &[0.1, 0.2]).unwrap();
    let mut ws = o.workspace();
    let s = sig(Vector2::new(3.0, -1.0));
    let out = o.output(0.0, &st, &s, &mut ws).unwrap().into_output();
    let h: f64 = ws.activations()[..20].iter().sum();
    assert!((out.b_r[0] - 2.0 * h).abs() < 1e-12);
    assert!(
        out.b_r[0] > 30.0 && out.b_r[0] < 40.0,
        "B_r(0) = {}",
        out.b_r[0]
    );
    for j in 0..2 {
        assert!((out.k_r[j] - (out.b_r[j] / 2.0).powi(2)).abs() < 1e-12);
        let expect = s.f_h[j] - out.b_r[j] * st[2 + j] - out.k_r[j] * st[j];
        assert!((out.x_b_ddot[j] - expect).abs() < 1e-12);
        assert_eq!(out.x_m[j], s.x_d[j] + st[j]);
        assert_eq!(out.x_m_dot[j], s.x_d_dot[j] + st[2 + j]);
        assert_eq!(out.x_m_ddot[j], s.x_d_ddot[j] + out.x_b_ddot[j]);
    }
    let before = st.clone();
    o.step(0.0, &mut st, &s, &mut ws, Period::constant(1e-3))
        .unwrap();
    assert!((st[0] - (before[0] + 1e-3 * before[2])).abs() < 1e-15);
}

#[test]
fn frozen_loop_keeps_initial_impedance() {
    // A fixed-at-start loop cannot be built without its start: there is no unfrozen one to
    // misuse.
    assert_eq!(
        ImpedanceLoop::<2>::new(&ImpedanceConfig::paper_fixed()).unwrap_err(),
        ConfigError::NeedsStart
    );
    let a = adaptive();
    let st = a.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let s0 = sig(Vector2::zeros());
    let mut ws = a.workspace();
    let b0 = a.output(0.0, &st, &s0, &mut ws).unwrap().into_output();
    let f = ImpedanceLoop::<2>::fixed_at_start(
        &ImpedanceConfig::paper_fixed(),
        0.0,
        &[0.0, 0.0],
        &[0.0, 0.0],
        &s0,
    )
    .unwrap();
    assert_eq!(
        a.frozen(0.0, &st, &s0)
            .unwrap()
            .output(3.0, &[0.1, 0.1, 0.0, 0.0], &s0, &mut f.workspace())
            .unwrap()
            .b_r,
        b0.b_r
    );
    assert!(!f.is_adaptive());
    assert_eq!(f.state_len(), 4);
    let fst = f.initial_state(&[0.1, 0.1], &[0.0, 0.0]).unwrap();
    let mut fws = f.workspace();
    let out = f
        .output(3.0, &fst, &sig(Vector2::new(50.0, 1.0)), &mut fws)
        .unwrap();
    assert_eq!(out.b_r, b0.b_r);
    assert_eq!(out.k_r, b0.k_r);
}

#[test]
fn hurwitz_loss_is_a_typed_fault_and_projection_clamps() {
    let mut cfg = ImpedanceConfig::paper_adaptive();
    if let ImpedanceMode::Adaptive { network, .. } = &mut cfg.mode {
        network.initial_weight = -0.1;
    }
    // Without the projection guard a non-positive Ŵ2(0) is refused when the loop is built.
    let e = ImpedanceLoop::<2>::new(&cfg).unwrap_err();
    assert_eq!(
        e,
        ConfigError::Value(hri_config::ValueError::new(
            "mode.network.initial_weight",
            hri_config::Problem::NotPositive(-0.1)
        ))
    );
    assert!(e.to_string().contains("-0.1"), "{e}");
    // Weights that reach it at run time are the typed fault.
    let o = adaptive();
    let mut st = o.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    st[4..].fill(-0.1);
    let mut ws = o.workspace();
    match o.output(4.0, &st, &sig(Vector2::zeros()), &mut ws) {
        Err(OuterFault::HurwitzLost { t, axis: 0, b_r }) => {
            assert_eq!(t, 4.0);
            assert!(b_r < 0.0);
        }
        other => panic!("expected HurwitzLost, got {other:?}"),
    }
    cfg.guard = HurwitzGuard::Project {
        b_min: 1.0,
        b_max: 100.0,
    };
    let o = ImpedanceLoop::<2>::new(&cfg).unwrap();
    let mut ws = o.workspace();
    let mut st = o.initial_state(&[0.0, 0.0], &[-0.3, -0.3]).unwrap();
    let out = o
        .output(0.0, &st, &sig(Vector2::zeros()), &mut ws)
        .unwrap()
        .into_output();
    assert_eq!(out.b_r, Vector2::new(1.0, 1.0));
    assert!(out.b_hat[0] < 0.0);
    // A force along ẋ_b makes (33) push B̂ down; at the lower bound that is projected out.
    st[2] = -0.3;
    let mut rate = vec![0.0; o.state_len()];
    o.evaluate(0.0, &st, &sig(Vector2::new(-5.0, -5.0)), &mut ws, &mut rate)
        .unwrap();
    let db: f64 = hri_rbf::dot(&rate[4..24], &ws.activations()[..20]);
    assert!(db.abs() < 1e-12, "dB̂/dt = {db}");
}

#[test]
fn an_underflowing_stiffness_is_a_fault_not_an_infinite_rate() {
    // A huge force drives every activation towards 0: B̂_r is tiny but positive and
    // K_r = B̂_r²/4 underflows; (33) must not divide by it.
    let o = adaptive();
    let st = o.initial_state(&[0.0, 0.0], &[0.1, 0.1]).unwrap();
    let mut ws = o.workspace();
    let mut rate = vec![0.0; o.state_len()];
    let r = o.evaluate(1.0, &st, &sig(Vector2::new(265.0, 0.0)), &mut ws, &mut rate);
    match r {
        Err(OuterFault::HurwitzLost { axis: 0, b_r, .. }) => assert!((0.0..1e-150).contains(&b_r)),
        other => panic!("expected HurwitzLost, got {other:?}"),
    }
    assert!(rate.iter().all(|r| r.is_finite()));
}

#[test]
fn invalid_configs_name_the_field() {
    type Case = (Box<dyn Fn(&mut ImpedanceConfig)>, &'static str);
    let cases: Vec<Case> = vec![
        (Box::new(|c| c.m_r_kg = 0.0), "m_r_kg"),
        (
            Box::new(|c| {
                if let ImpedanceMode::Adaptive { eta, .. } = &mut c.mode {
                    eta[1] = 1.5;
                }
            }),
            "mode.eta[1]",
        ),
        (
            Box::new(|c| {
                if let ImpedanceMode::Adaptive { r1, .. } = &mut c.mode {
                    *r1 = -1.0;
                }
            }),
            "mode.r1",
        ),
        (
            Box::new(|c| {
                if let ImpedanceMode::Adaptive { network, .. } = &mut c.mode {
                    network.width = f64::NAN;
                }
            }),
            "mode.network.width",
        ),
        (
            Box::new(|c| {
                c.guard = HurwitzGuard::Project {
                    b_min: 5.0,
                    b_max: 1.0,
                }
            }),
            "guard.project",
        ),
        (
            Box::new(|c| {
                c.mode = ImpedanceMode::Fixed {
                    b_r: vec![1.0, 0.0],
                    k_r: vec![1.0, 1.0],
                }
            }),
            "mode.b_r[1]",
        ),
        (
            Box::new(|c| {
                c.mode = ImpedanceMode::Fixed {
                    b_r: vec![1.0, 2.0],
                    k_r: vec![1.0],
                }
            }),
            "mode.k_r",
        ),
    ];
    for (mutate, field) in cases {
        let mut c = ImpedanceConfig::paper_adaptive();
        mutate(&mut c);
        let e = ImpedanceLoop::<2>::new(&c).unwrap_err();
        // The variant that owns the rule, naming the field.
        let typed = match &e {
            ConfigError::Value(v) => v.field == field,
            ConfigError::LearningRate { field: f, value } => f == field && *value == 1.5,
            ConfigError::BadProjection { b_min, b_max } => (*b_min, *b_max) == (5.0, 1.0),
            _ => false,
        };
        assert!(typed, "{field}: unexpected {e:?}");
        assert!(e.to_string().contains(field), "expected `{field}` in: {e}");
    }
    let mut c = ImpedanceConfig::paper_adaptive();
    if let ImpedanceMode::Adaptive { eta, .. } = &mut c.mode {
        eta[0] = 4.5;
    }
    c.allow_fast_learning = true;
    assert!(ImpedanceLoop::<2>::new(&c).is_ok());
    let o = adaptive();
    assert!(
        o.initial_state(&[0.0], &[0.0, 0.0])
            .unwrap_err()
            .to_string()
            .contains("x_b0_m")
    );
}

#[test]
fn non_finite_inputs_are_faults() {
    let o = adaptive();
    let mut st = o.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let mut ws = o.workspace();
    let mut s = sig(Vector2::zeros());
    s.f_h[0] = f64::INFINITY;
    let before = st.clone();
    let e = o
        .step(0.0, &mut st, &s, &mut ws, Period::constant(1e-3))
        .unwrap_err();
    assert!(matches!(
        e,
        OuterFault::NonFinite {
            signal: "f_h",
            index: 0,
            ..
        }
    ));
    assert_eq!(st, before);
}

proptest! {
    #[test]
    fn reference_model_is_hurwitz_for_every_positive_b(b in 1e-6..1e4f64, m in 0.1..10.0f64) {
        let k = b * b / (4.0 * m);
        let poles = reference_poles(m, b, k);
        for (re, im) in poles {
            prop_assert!(re < 0.0);
            prop_assert!((re + b / (2.0 * m)).abs() <= 1e-6 * b / m + 1e-9, "pole {re} vs {}", -b / (2.0 * m));
            prop_assert!(im.abs() <= 1e-6 * b / m);
        }
    }

    /// (33) is −η times the gradient of the cost (31) through (2), with K_r held at the current
    /// estimate, checked against a central finite difference in the weights.
    #[test]
    fn adaptation_is_the_cost_gradient(
        xb0 in -0.3..0.3f64, xb1 in -0.3..0.3f64, v0 in -0.5..0.5f64, v1 in -0.5..0.5f64,
        f0 in -20.0..20.0f64, f1 in -20.0..20.0f64, w0 in 0.5..3.0f64,
    ) {
        let mut cfg = ImpedanceConfig::paper_adaptive();
        if let ImpedanceMode::Adaptive { network, .. } = &mut cfg.mode {
            network.initial_weight = w0;
        }
        let o = ImpedanceLoop::<2>::new(&cfg).unwrap();
        let mut st = o.initial_state(&[xb0, xb1], &[v0, v1]).unwrap();
        // Perturb weights so they are not all equal.
        for (k, w) in st[4..].iter_mut().enumerate() {
            *w += 0.01 * (k as f64).sin();
        }
        let s = sig(Vector2::new(f0, f1));
        let mut ws = o.workspace();
        let mut rate = vec![0.0; o.state_len()];
        let out = o.evaluate(0.0, &st, &s, &mut ws, &mut rate).unwrap();
        let (r1, r2, eta) = (1.0, 5.0, 0.45);
        for j in 0..2 {
            let h = ws.activations()[j * 20..(j + 1) * 20].to_vec();
            let w = st[4 + j * 20..4 + (j + 1) * 20].to_vec();
            let (k, xb, xbd, xbdd, fh) = (out.k_r[j], out.x_b[j], out.x_b_dot[j], out.x_b_ddot[j], s.f_h[j]);
            // Ξ as a function of the weights through B = Wᵀh and the impedance relation (2).
            let cost = |w: &[f64]| {
                let b = hri_rbf::dot(w, &h);
                let f_of_b = xbdd + b * xbd + k * xb;
                let e2_of_b = (fh - xbdd - b * xbd) / k;
                0.5 * r1 * f_of_b * f_of_b + 0.5 * r2 * e2_of_b * e2_of_b
            };
            for i in [0usize, 7, 19] {
                let d = 1e-6;
                let mut wp = w.clone();
                let mut wm = w.clone();
                wp[i] += d;
                wm[i] -= d;
                let grad = (cost(&wp) - cost(&wm)) / (2.0 * d);
                let r = rate[4 + j * 20 + i];
                prop_assert!((r + eta * grad).abs() <= 1e-5 * (1.0 + r.abs()), "axis {j} node {i}: rate {r} vs −η∇Ξ {}", -eta * grad);
            }
        }
    }
}

#[test]
#[should_panic(expected = "ImpedanceLoop::workspace of another loop?")]
fn a_workspace_of_another_size_is_a_programming_error() {
    let o = adaptive();
    let mut cfg = ImpedanceConfig::paper_adaptive();
    if let ImpedanceMode::Adaptive { network, .. } = &mut cfg.mode {
        network.nodes = 10;
    }
    let small = ImpedanceLoop::<2>::new(&cfg).unwrap();
    let st = o.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let s = sig(Vector2::new(3.0, -1.0));
    let _ = o.output(0.0, &st, &s, &mut small.workspace());
}

#[test]
#[should_panic(expected = "ImpedanceLoop::workspace of another loop?")]
fn a_fixed_loops_workspace_is_a_programming_error_for_an_adaptive_loop() {
    let o = adaptive();
    let st = o.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let s = sig(Vector2::new(3.0, -1.0));
    let _ = o.output(0.0, &st, &s, &mut fixed_30_225().workspace());
}

#[test]
#[should_panic(expected = "`state` has length 43, expected 44")]
fn a_state_of_another_size_is_a_programming_error() {
    let o = adaptive();
    let st = o.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let s = sig(Vector2::new(3.0, -1.0));
    let _ = o.output(0.0, &st[1..], &s, &mut o.workspace());
}

#[test]
#[should_panic(expected = "`rate` has length 43, expected 44")]
fn a_rate_buffer_of_another_size_is_a_programming_error() {
    let o = adaptive();
    let st = o.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let s = sig(Vector2::new(3.0, -1.0));
    let mut ws = o.workspace();
    o.output(0.0, &st, &s, &mut ws)
        .unwrap()
        .rates(&mut [0.0; 43]);
}

#[test]
fn output_then_rates_is_evaluate_and_output_then_advance_is_step() {
    let a = adaptive();
    let mut st = a.initial_state(&[0.02, -0.01], &[0.1, 0.0]).unwrap();
    for (k, v) in st[4..].iter_mut().enumerate() {
        *v += 0.01 * k as f64;
    }
    let s = sig(Vector2::new(3.0, -2.0));
    let fixed = a.frozen(0.0, &st, &s).unwrap();
    for (c, st) in [(&a, &st[..]), (&fixed, &st[..4])] {
        let (mut ws, mut rate) = (c.workspace(), vec![0.0; c.state_len()]);
        let whole = c.evaluate(0.5, st, &s, &mut ws, &mut rate).unwrap();
        let mut ws2 = c.workspace();
        let ev = c.output(0.5, st, &s, &mut ws2).unwrap();
        let mut rate2 = vec![f64::NAN; c.state_len()];
        ev.rates(&mut rate2);
        assert_eq!(*ev, whole);
        assert_eq!(rate2, rate, "bit for bit");
        // output + advance is step, bit for bit.
        let (mut stepped, mut advanced) = (st.to_vec(), st.to_vec());
        let o1 = c
            .step(
                0.5,
                &mut stepped,
                &s,
                &mut c.workspace(),
                Period::constant(1e-3),
            )
            .unwrap();
        let o2 = *ev;
        ev.advance(&mut advanced, Period::constant(1e-3));
        assert_eq!(advanced, stepped);
        assert_eq!(o1, o2);
    }
}

#[test]
fn a_step_over_a_period_moves_the_state_of_either_mode() {
    let a = adaptive();
    let st0 = a.initial_state(&[0.02, -0.01], &[0.1, 0.0]).unwrap();
    let s = sig(Vector2::new(3.0, -2.0));
    let fixed = a.frozen(0.0, &st0, &s).unwrap();
    for (c, st0) in [(&a, &st0[..]), (&fixed, &st0[..4])] {
        let mut st = st0.to_vec();
        let mut ws = c.workspace();
        c.step(0.1, &mut st, &s, &mut ws, Period::constant(1e-3))
            .unwrap();
        assert_ne!(st, st0);
    }
}

#[test]
fn a_reference_acceleration_that_overflows_from_finite_values_is_a_fault() {
    let fixed = fixed_30_225();
    let mut ws = fixed.workspace();
    // f_H and ẋ_b finite, but f_H − B_r ẋ_b overflows on axis 0.
    let s = sig(Vector2::new(1e308, 0.0));
    let st = [0.0, 0.0, -1e307, 0.0];
    let e = fixed.output(0.25, &st, &s, &mut ws).unwrap_err();
    match e {
        OuterFault::NonFinite {
            t,
            signal: "x_b_ddot",
            index: 0,
            value,
        } => {
            assert_eq!(t, 0.25);
            assert!(!value.is_finite());
        }
        other => panic!("expected a non-finite x_b_ddot, got {other:?}"),
    }
    let st = [0.0, 0.0, -1e300, 0.0];
    let s = sig(Vector2::new(1e300, 0.0));
    let out = fixed.output(0.25, &st, &s, &mut ws).unwrap();
    assert!(out.x_m_ddot.iter().all(|v| v.is_finite()));
}

/// The paper's adaptive loop with the projection guard, rate limits starting at the network's
/// `B̂_r(0)`, and optionally a tank.
fn limited(tank: Option<EnergyTank>) -> (ImpedanceLoop<2>, ImpedanceLoop<2>) {
    let base = ImpedanceConfig {
        guard: HurwitzGuard::Project {
            b_min: 5.0,
            b_max: 100.0,
        },
        ..ImpedanceConfig::paper_adaptive()
    };
    let plain = ImpedanceLoop::<2>::new(&base).unwrap();
    let st = plain.initial_state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let b0 = plain
        .output(0.0, &st, &sig(Vector2::zeros()), &mut plain.workspace())
        .unwrap()
        .b_r;
    let cfg = ImpedanceConfig {
        limits: Some(ImpedanceLimits {
            initial_b_r: b0.as_slice().to_vec(),
            b_rate_per_s: 20.0,
            k_rate_per_s: Some(200.0),
            tracking_time_s: 0.05,
        }),
        passivity: tank,
        ..base
    };
    (plain, ImpedanceLoop::<2>::new(&cfg).unwrap())
}

/// `K_r` on axis 0 at 1 kHz over 0.3 s with a 200 N spike on both axes from 0.1 s to 0.11 s.
fn spike_run(o: &ImpedanceLoop<2>) -> (Vec<f64>, Vec<OuterOutput<2>>) {
    let mut st = o.initial_state(&[0.02, -0.01], &[0.0, 0.0]).unwrap();
    let mut ws = o.workspace();
    let (mut k, mut outs) = (Vec::new(), Vec::new());
    for i in 0..300 {
        let t = i as f64 * 1e-3;
        let f = if (100..110).contains(&i) {
            Vector2::new(200.0, 200.0)
        } else {
            Vector2::new(2.0, -1.0)
        };
        let out = o
            .step(t, &mut st, &sig(f), &mut ws, Period::constant(1e-3))
            .unwrap();
        k.push(out.k_r[0]);
        outs.push(out);
    }
    (k, outs)
}

#[test]
fn a_200_n_spike_of_10_ms_changes_k_r_by_no_more_than_the_rate_limit() {
    let (plain, limited) = limited(None);
    let (k_plain, _) = spike_run(&plain);
    let (k_lim, outs) = spike_run(&limited);
    // Across the spike (the sample before it to the last inside it: ten periods).
    let change = |k: &[f64]| {
        k[99..=109]
            .iter()
            .map(|v| (v - k[99]).abs())
            .fold(0.0, f64::max)
    };
    let allowed = 200.0 * 0.010;
    assert!(
        change(&k_lim) <= allowed * (1.0 + 1e-12),
        "K_r moved {} N/m, the limit allows {allowed}",
        change(&k_lim)
    );
    // Without the limits the same spike steps the stiffness to the projection's floor.
    assert!(
        change(&k_plain) > 50.0 * allowed,
        "without limits K_r moved only {}",
        change(&k_plain)
    );
    // At every sample the rates are within their limits: |Ḃ_r| ≤ 20, |K̇_r| ≤ 200.
    for o in &outs {
        for j in 0..2 {
            assert!(o.b_r_rate[j].abs() <= 20.0 + 1e-12);
            assert!(o.b_r[j] * o.b_r_rate[j].abs() / 2.0 <= 200.0 + 1e-9);
            assert!((5.0..=100.0).contains(&o.b_r[j]), "{}", o.b_r[j]);
        }
    }
}

#[test]
fn the_tank_never_falls_below_its_floor_and_withholds_stiffening_when_empty() {
    let tank = EnergyTank {
        initial_j: 0.002,
        floor_j: 0.001,
        max_j: 0.01,
        band_j: 0.0005,
    };
    let (_, o) = limited(Some(tank));
    assert_eq!(o.state_len(), 44 + 2 + 1);
    let (_, outs) = spike_run(&o);
    let mut drawn = 0.0;
    for out in &outs {
        assert!(out.tank_j >= tank.floor_j, "tank at {} J", out.tank_j);
        assert!(out.tank_j <= tank.max_j + 1e-12);
        drawn += 1e-3 * out.injected_w;
    }
    assert!(drawn > 0.0, "the run stiffens: the tank pays for it");
    // An empty tank (at its floor) with the model at rest: no dissipation to refill it, so a
    // stiffening is withheld entirely; softening is not.
    let mut st = o.initial_state(&[0.05, 0.05], &[0.0, 0.0]).unwrap();
    let (bi, ti) = o.layer_indices();
    let (bi, ti) = (bi.unwrap(), ti.unwrap());
    st[ti] = tank.floor_j;
    st[bi] = 10.0; // below the estimate: it wants to stiffen
    st[bi + 1] = 90.0; // above: it wants to soften
    let mut ws = o.workspace();
    let s = sig(Vector2::zeros());
    let out = o.output(0.0, &st, &s, &mut ws).unwrap();
    assert_eq!(out.b_r_rate[0], 0.0, "stiffening withheld");
    assert!(out.b_r_rate[1] < 0.0, "softening allowed");
    assert!(out.tank_rate_w >= 0.0);
    let before = st.clone();
    out.advance(&mut st, Period::constant(1e-3));
    assert_eq!(st[bi], before[bi]);
    assert!(st[bi + 1] < before[bi + 1]);
    assert!(st[ti] >= tank.floor_j);
    // The continuous rates are the output's.
    let mut rate = vec![0.0; o.state_len()];
    let out = o.output(0.0, &before, &s, &mut ws).unwrap();
    out.rates(&mut rate);
    assert_eq!(rate[bi..bi + 2], *out.b_r_rate.as_slice());
    assert_eq!(rate[ti], out.tank_rate_w);
}

#[test]
fn the_layers_are_refused_where_they_cannot_act() {
    let limits = ImpedanceLimits {
        initial_b_r: vec![30.0, 30.0],
        b_rate_per_s: 20.0,
        k_rate_per_s: None,
        tracking_time_s: 0.05,
    };
    let tank = EnergyTank {
        initial_j: 1.0,
        floor_j: 0.1,
        max_j: 2.0,
        band_j: 0.1,
    };
    let with = |mode: Option<ImpedanceMode>, l: Option<ImpedanceLimits>, t: Option<EnergyTank>| {
        let mut c = ImpedanceConfig::paper_adaptive();
        if let Some(m) = mode {
            c.mode = m;
        }
        c.limits = l;
        c.passivity = t;
        ImpedanceLoop::<2>::new(&c).map(|_| ())
    };
    let fixed = ImpedanceMode::Fixed {
        b_r: vec![30.0, 30.0],
        k_r: vec![225.0, 225.0],
    };
    assert!(matches!(
        with(Some(fixed), Some(limits.clone()), None),
        Err(ConfigError::Layer {
            field: "limits",
            ..
        })
    ));
    assert!(matches!(
        with(None, None, Some(tank)),
        Err(ConfigError::Layer {
            field: "passivity",
            ..
        })
    ));
    let low = EnergyTank {
        initial_j: 0.05,
        ..tank
    };
    let e = with(None, Some(limits.clone()), Some(low)).unwrap_err();
    assert!(matches!(e, ConfigError::BadTank { .. }), "{e}");
    assert!(e.to_string().contains("initial_j = 0.05"), "{e}");
    let bad_rate = ImpedanceLimits {
        b_rate_per_s: 0.0,
        ..limits.clone()
    };
    let e = with(None, Some(bad_rate), None).unwrap_err().to_string();
    assert!(e.contains("limits.b_rate_per_s"), "{e}");
    let short = ImpedanceLimits {
        initial_b_r: vec![30.0],
        ..limits.clone()
    };
    let e = with(None, Some(short), None).unwrap_err().to_string();
    assert!(e.contains("limits.initial_b_r"), "{e}");
    assert!(with(None, Some(limits), Some(tank)).is_ok());
    // Off by default: the paper's loop and layout.
    assert_eq!(adaptive().state_len(), 44);
    assert_eq!(adaptive().layer_indices(), (None, None));
}
