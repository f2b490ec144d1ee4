//! The command limit of the inner loop (beyond the paper): the command never exceeds it, the
//! saturated axes are reported, and the weights do not wind up against it.

use hri_blf::{InnerLoop, InnerLoopConfig, InnerSignals, Period};
use nalgebra::Vector2;

fn signals(x: Vector2<f64>) -> InnerSignals<2> {
    InnerSignals {
        x,
        x_dot: Vector2::zeros(),
        x_d: Vector2::new(1.5, 1.0),
        x_m: Vector2::new(1.5, 1.0),
        x_m_dot: Vector2::new(0.0, 0.5),
        x_m_ddot: Vector2::zeros(),
        f_h: Vector2::new(1.0, -0.5),
    }
}

fn limited(limit: [f64; 2]) -> InnerLoop<2> {
    let mut c = InnerLoopConfig::paper();
    c.command_limit_n = Some(limit.to_vec());
    InnerLoop::new(&c).unwrap()
}

#[test]
fn the_command_stays_within_the_limit_and_the_saturated_axes_are_named() {
    let free = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let lim = limited([20.0, 1000.0]);
    let s = signals(Vector2::new(1.3, 1.1));
    let w1 = free.initial_weights();
    let (mut a, mut b) = (free.workspace(), lim.workspace());
    let raw = free.output(0.0, &w1, &s, &mut a).unwrap().tau;
    let out = lim.output(0.0, &w1, &s, &mut b).unwrap();
    assert!(raw[0].abs() > 20.0 && raw[1].abs() < 1000.0, "{raw}");
    assert_eq!(out.saturated, [true, false]);
    assert_eq!(out.tau[0], 20.0 * raw[0].signum());
    assert_eq!(out.tau[1], raw[1]);
    assert_eq!(
        free.output(0.0, &w1, &s, &mut a).unwrap().saturated,
        [false, false]
    );
}

#[test]
fn a_saturated_axis_stops_adapting_outward_and_the_others_adapt_as_without_a_limit() {
    let free = InnerLoop::<2>::new(&InnerLoopConfig::paper()).unwrap();
    let lim = limited([20.0, 1000.0]);
    let s = signals(Vector2::new(1.3, 1.1));
    let w1 = free.initial_weights();
    let n = free.weight_len() / 2;
    let (mut a, mut b) = (free.workspace(), lim.workspace());
    let (mut rf, mut rl) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    let ef = free.output(0.0, &w1, &s, &mut a).unwrap();
    ef.rates(&w1, &mut rf);
    let el = lim.output(0.0, &w1, &s, &mut b).unwrap();
    el.rates(&w1, &mut rl);
    // Axis 0 is saturated and its free rates would raise Ŵ1ᵀh in the command's direction.
    let h_dir: f64 = rf[..n].iter().sum::<f64>() * el.tau[0].signum();
    assert!(h_dir > 0.0, "the case must wind up");
    assert!(rl[..n].iter().all(|&r| r == 0.0));
    assert_eq!(rl[n..], rf[n..]);
    // advance agrees with rates.
    let (mut wf, mut wl) = (w1.clone(), w1.clone());
    let p = Period::constant(1e-3);
    ef.advance(&mut wf, p);
    el.advance(&mut wl, p);
    assert_eq!(wl[..n], w1[..n]);
    assert_eq!(wl[n..], wf[n..]);
}

#[test]
fn a_saturated_axis_adapts_when_adapting_pulls_the_command_back() {
    let lim = limited([20.0, 1000.0]);
    let mut w1 = lim.initial_weights();
    let n = lim.weight_len() / 2;
    let s = signals(Vector2::new(1.3, 1.1));
    // Large weights of the command's sign on axis 0: σ-leakage pulls them (and the command) back.
    let mut ws = lim.workspace();
    let dir = lim.output(0.0, &w1, &s, &mut ws).unwrap().tau[0].signum();
    for w in &mut w1[..n] {
        *w = 1e4 * dir;
    }
    let e = lim.output(0.0, &w1, &s, &mut ws).unwrap();
    assert!(e.saturated[0]);
    let mut r = vec![0.0; 2 * n];
    e.rates(&w1, &mut r);
    assert!(
        r[..n].iter().any(|&v| v != 0.0),
        "leakage pulling back is not wind-up"
    );
}

#[test]
fn a_bad_limit_is_named() {
    for (limit, what) in [
        (vec![10.0], "command_limit_n"),
        (vec![10.0, -1.0], "command_limit_n[1]"),
    ] {
        let mut c = InnerLoopConfig::paper();
        c.command_limit_n = Some(limit);
        let e = InnerLoop::<2>::new(&c).unwrap_err();
        assert!(
            hri_config::chain(&e).contains(what),
            "{}",
            hri_config::chain(&e)
        );
    }
}
