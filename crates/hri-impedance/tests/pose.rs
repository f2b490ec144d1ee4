//! The reference model on the whole pose (beyond the paper): six axes, the last three the
//! orientation's, `M_r,o ξ̈_b + B_r,o ξ̇_b + K_r,o ξ_b = τ_H` on the rotation vector of
//! `R_m R_dᵀ`, with `R_m`'s motion by the left Jacobian (docs/theory.md, "The whole pose").

use hri_impedance::{
    ConfigError, ControlLoop, ImpedanceConfig, ImpedanceLoop, ImpedanceMode, OrientationReference,
    OuterSignals, Period,
};
use hri_so3::{exp, log};
use nalgebra::{SVector, Vector3};

type V6 = SVector<f64, 6>;

fn six(a: Vector3<f64>, b: Vector3<f64>) -> V6 {
    V6::from_fn(|i, _| if i < 3 { a[i] } else { b[i - 3] })
}

fn rows3(v: &V6) -> Vector3<f64> {
    Vector3::new(v[3], v[4], v[5])
}

fn fixed(orientation: Option<OrientationReference>) -> ImpedanceConfig {
    let mut c = ImpedanceConfig::paper_adaptive();
    c.mode = ImpedanceMode::Fixed {
        b_r: vec![20.0, 20.0, 20.0, 8.0, 9.0, 10.0],
        k_r: vec![100.0, 100.0, 100.0, 16.0, 20.0, 25.0],
    };
    c.orientation = orientation;
    c
}

fn adaptive(orientation: Option<OrientationReference>) -> ImpedanceConfig {
    let mut c = ImpedanceConfig::paper_adaptive();
    if let ImpedanceMode::Adaptive { eta, .. } = &mut c.mode {
        *eta = vec![0.45; 6];
    }
    c.orientation = orientation;
    c
}

const ROT: OrientationReference = model(0.2, None, None);

const fn model(m_r_kg_m2: f64, r1: Option<f64>, r2: Option<f64>) -> OrientationReference {
    OrientationReference::Model { m_r_kg_m2, r1, r2 }
}

#[test]
fn a_pose_task_needs_its_orientations_model_and_only_a_pose_task_has_one() {
    let e = ImpedanceLoop::<6>::new(&fixed(None)).unwrap_err();
    assert_eq!(e, ConfigError::OrientationMissing);
    assert!(e.to_string().contains("m_r_kg_m2"), "{e}");
    let mut three = ImpedanceConfig::paper_adaptive();
    if let ImpedanceMode::Adaptive { eta, .. } = &mut three.mode {
        *eta = vec![0.45; 3];
    }
    three.orientation = Some(ROT);
    let e = ImpedanceLoop::<3>::new(&three).unwrap_err();
    assert_eq!(e, ConfigError::NoOrientation { axes: 3 });
    let e = ImpedanceLoop::<6>::new(&fixed(Some(model(0.0, None, None)))).unwrap_err();
    assert!(e.to_string().contains("`orientation.m_r_kg_m2`"), "{e}");
    let e = ImpedanceLoop::<6>::new(&fixed(Some(model(0.2, Some(1.0), None)))).unwrap_err();
    assert!(
        matches!(e, ConfigError::OrientationCost { field: "r1", .. }),
        "{e}"
    );
    let e = ImpedanceLoop::<6>::new(&adaptive(Some(model(0.2, Some(1.0), None)))).unwrap_err();
    assert!(e.to_string().contains("`orientation.r2`"), "{e}");
    let e =
        ImpedanceLoop::<6>::new(&adaptive(Some(model(0.2, Some(-1.0), Some(1.0))))).unwrap_err();
    assert!(e.to_string().contains("`orientation.r1`"), "{e}");
    assert!(
        ImpedanceLoop::<6>::new(&fixed(Some(ROT)))
            .unwrap()
            .is_pose()
    );
}

/// The plan: a point at rest and an orientation turning at a varying rate, in the chart of a
/// fixed frame (`x_d,o = log(R_d)`).
fn plan(t: f64) -> (V6, V6, V6) {
    let (w0, a) = (Vector3::new(0.3, -0.2, 0.5), Vector3::new(0.4, 0.1, -0.3));
    let phi = w0 * t + a * (0.5 * t * t);
    let d = hri_so3::Displaced::new(&phi, &(w0 + a * t), &Vector3::zeros());
    let omega_dot = d.omega_dot(&a, &Vector3::zeros());
    let z = Vector3::zeros();
    (
        six(Vector3::new(0.4, 0.0, 0.3), log(&d.displacement)),
        six(z, d.omega),
        six(z, omega_dot),
    )
}

/// The human twists the tool: a torque that varies in time, and a push.
fn signals(t: f64) -> OuterSignals<6> {
    let (x_d, x_d_dot, x_d_ddot) = plan(t);
    OuterSignals {
        x: x_d,
        x_dot: x_d_dot,
        x_d,
        x_d_dot,
        x_d_ddot,
        f_h: six(
            Vector3::new(1.0, 0.0, -0.5),
            Vector3::new(0.4 * t.cos(), 0.3, -0.2 * (2.0 * t).sin()),
        ),
    }
}

/// Along a run of the fixed pose model: `ξ_b` follows (2) with `M_r,o` (the rotational axes'
/// own inertia), `R_m = exp(x_m,o) = exp(ξ_b) R_d`, and `ẋ_m,o`, `ẍ_m,o` are `R_m`'s angular
/// velocity and acceleration (finite differences of `R_m(t)`).
#[test]
fn the_reference_orientation_moves_as_its_model_says() {
    let outer = ImpedanceLoop::<6>::new(&fixed(Some(ROT))).unwrap();
    let mut ws = outer.workspace();
    let mut state = outer.initial_state(&[0.0; 6], &[0.0; 6]).unwrap();
    let dt = 1e-5;
    let period = Period::new(dt).unwrap();
    let mut r_m = Vec::new();
    let mut outs = Vec::new();
    let steps = 40_000;
    for i in 0..=steps {
        let t = i as f64 * dt;
        let out = outer
            .step(t, &mut state, &signals(t), &mut ws, period)
            .unwrap();
        r_m.push(exp(&rows3(&out.x_m)));
        outs.push(out);
        let (x_d, ..) = plan(t);
        let expected = exp(&rows3(&out.x_b)) * exp(&rows3(&x_d));
        assert!((r_m[i] - expected).abs().max() < 1e-12);
        // (2) per axis, the orientation's with its inertia 0.2 kg·m².
        let tau = rows3(&signals(t).f_h);
        for j in 3..6 {
            let model = (tau[j - 3] - out.b_r[j] * out.x_b_dot[j] - out.k_r[j] * out.x_b[j]) / 0.2;
            assert!((out.x_b_ddot[j] - model).abs() < 1e-12);
        }
    }
    // The motion has grown: the human's torque displaced the reference by a visible angle.
    let last = outs.last().unwrap();
    assert!(rows3(&last.x_b).norm() > 0.01, "{}", last.x_b);
    for i in [10_000, 25_000, 39_000] {
        let h = 100;
        let omega_at = |k: usize| {
            let d = (r_m[k + 1] - r_m[k - 1]) / (2.0 * dt);
            hri_so3::vee(&(d * r_m[k].transpose()))
        };
        let w = omega_at(i);
        let m = rows3(&outs[i].x_m_dot);
        assert!((w - m).norm() < 1e-6 * (1.0 + m.norm()), "{w} vs {m}");
        let wd = (omega_at(i + h) - omega_at(i - h)) / (2.0 * h as f64 * dt);
        let md = rows3(&outs[i].x_m_ddot);
        assert!((wd - md).norm() < 1e-4 * (1.0 + md.norm()), "{wd} vs {md}");
    }
}

/// The adaptive pose model weighs the orientation's cost with its own `r1`, `r2`: the weight
/// rates of a rotational axis are (33) with them, the position's with the position's.
#[test]
fn the_orientation_adapts_with_its_own_cost_weights() {
    let rot = model(0.2, Some(3.0), Some(0.5));
    let outer = ImpedanceLoop::<6>::new(&adaptive(Some(rot))).unwrap();
    let mut ws = outer.workspace();
    let state = outer
        .initial_state(
            &[0.01, 0.0, 0.0, 0.02, -0.01, 0.03],
            &[0.1, 0.0, 0.0, 0.2, 0.1, -0.3],
        )
        .unwrap();
    let s = signals(0.7);
    let mut rate = vec![0.0; outer.state_len()];
    let out = outer.evaluate(0.7, &state, &s, &mut ws, &mut rate).unwrap();
    let nodes = outer.network().unwrap().nodes();
    let h = ws.activations().to_vec();
    for j in 0..6 {
        let (r1, r2) = if j < 3 { (1.0, 5.0) } else { (3.0, 0.5) };
        let g = 0.45
            * (-r1 * s.f_h[j] * out.x_b_dot[j] + r2 * out.x_b[j] * out.x_b_dot[j] / out.k_r[j]);
        for i in 0..nodes {
            let got = rate[12 + j * nodes + i];
            let want = g * h[j * nodes + i];
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "axis {j}: {got} vs {want}"
            );
        }
        // K_r = B_r²/(4 M_r) with the axis' own M_r.
        let m = if j < 3 { 1.0 } else { 0.2 };
        assert!((out.k_r[j] - out.b_r[j] * out.b_r[j] / (4.0 * m)).abs() < 1e-12);
    }
}

/// `reference = "plan"`: the reference orientation is the plan, whatever the human's torque,
/// while the position's model runs as before; a start displaced in orientation is refused.
#[test]
fn under_reference_plan_the_reference_orientation_is_the_plan() {
    let outer = ImpedanceLoop::<6>::new(&adaptive(Some(OrientationReference::Plan))).unwrap();
    let e = outer
        .initial_state(&[0.0, 0.0, 0.0, 0.0, 0.1, 0.0], &[0.0; 6])
        .unwrap_err();
    assert_eq!(
        e,
        ConfigError::PlanOffset {
            index: 4,
            value: 0.1
        }
    );
    assert!(e.to_string().contains("reference = \"plan\""), "{e}");
    let mut state = outer.initial_state(&[0.0; 6], &[0.0; 6]).unwrap();
    let mut ws = outer.workspace();
    let period = Period::new(1e-3).unwrap();
    for i in 0..2000 {
        let t = i as f64 * 1e-3;
        let s = signals(t);
        let out = outer.step(t, &mut state, &s, &mut ws, period).unwrap();
        let (x_d, x_d_dot, x_d_ddot) = plan(t);
        assert!((rows3(&out.x_m) - rows3(&x_d)).norm() < 1e-12);
        assert_eq!(rows3(&out.x_m_dot), rows3(&x_d_dot));
        assert!((rows3(&out.x_m_ddot) - rows3(&x_d_ddot)).norm() < 1e-12);
        assert_eq!(rows3(&out.x_b), Vector3::zeros());
        if i == 1999 {
            assert!(
                out.x_b.rows(0, 3).norm() > 1e-4,
                "the position still yields: {}",
                out.x_b
            );
        }
    }
}
