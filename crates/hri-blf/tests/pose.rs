//! Theorem 2 on the whole pose (beyond the paper): the six-axis inner loop, law (24) with one
//! barrier for the position (`κ_e`, m) and one for the orientation (`κ_o`, rad), or law (14),
//! drives a free rigid body (mass `m`, principal inertia `I_b`, gravity) along a moving pose
//! `(p_d(t), R_d(t))`, with a measured human wrench that the law cancels. For random admissible
//! gains, bounds and initial errors inside them, integrated with RK4 at 0.1 ms, at every step:
//!
//! * `‖e1_p‖ < κ_e` and `‖e1_o‖ = ‖log(R_d Rᵀ)‖ < κ_o` under (24);
//! * `V(t)` of `docs/theory.md` ("The whole pose"; `InnerLoop::lyapunov` with the body's
//!   `Λ = diag(m I, R I_b Rᵀ)`) stays under the envelope of (23) for `W1* = 0`, with
//!   `ε̄1 = max ‖F‖`, `F = Λ ν̇_r + μ + ½ Λ̇ e_s`, `μ = (−m g, ω × I_w ω)`,
//!   `Λ̇ = diag(0, [ω]× I_w − I_w [ω]×)`, measured on the same run.
//!
//! The reference is the plan itself (`x_m = x_d`), reported in the chart of the plan:
//! `x_o = log(R R_dᵀ)`, `x_d,o = x_m,o = 0`, velocity rows `(v, ω)`.
//!
//! `PROPTEST_CASES=N` scales the number of cases (default 12).

use hri_blf::{ControlLaw, ControlLoop, InnerLoop, InnerLoopConfig, InnerSignals, OrientationLaw};
use hri_so3::{exp, hat, log};
use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};
use proptest::prelude::*;

type V6 = SVector<f64, 6>;

const G: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);
const DT: f64 = 1e-4;
const DURATION_S: f64 = 1.5;

#[derive(Debug, Clone)]
struct Case {
    barrier: bool,
    k1: [f64; 6],
    ks: [f64; 6],
    gamma: [f64; 6],
    sigma: [f64; 6],
    mass: f64,
    inertia: [f64; 3],
    p0: [f64; 3],
    r0: [f64; 3],
    /// The start's velocity away from the plan along the start's errors (m/s, rad/s), so that
    /// the errors first grow towards their bounds.
    outward: [f64; 2],
    kappa_e_margin: f64,
    kappa_o_margin: f64,
    tilt_rad: f64,
}

fn case() -> impl Strategy<Value = Case> {
    let axes = |lo: f64, hi: f64| proptest::array::uniform6(lo..hi);
    (
        (any::<bool>(), axes(2.0, 15.0), axes(5.0, 60.0)),
        (axes(0.2, 5.0), axes(0.005, 0.5)),
        (0.5..5.0f64, proptest::array::uniform3(0.01..0.2f64)),
        (
            proptest::array::uniform3(-0.05..0.05f64),
            proptest::array::uniform3(-0.5..0.5f64),
        ),
        (0.002..0.05f64, 0.005..0.2f64, 0.0..0.4f64),
        (0.0..0.5f64, 0.0..3.0f64),
    )
        .prop_map(
            |(
                (barrier, k1, ks),
                (gamma, sigma),
                (mass, inertia),
                (p0, r0),
                (ke, ko, tilt),
                (vp, vo),
            )| {
                Case {
                    barrier,
                    k1,
                    ks,
                    gamma,
                    sigma,
                    mass,
                    inertia,
                    p0,
                    r0,
                    outward: [vp, vo],
                    kappa_e_margin: ke,
                    kappa_o_margin: ko,
                    tilt_rad: tilt,
                }
            },
        )
}

/// The plan: a circle of 10 cm at 0.5 rad/s and the tool tilting by `tilt` about an axis that
/// turns with it, `R_d(t) = exp(φ(t))`, `φ = tilt · (cos t, sin t, 0)`; `ω_d`, `ω̇_d` by the left
/// Jacobian (`hri_so3::Displaced` with `R_d`'s own motion zero).
struct Plan {
    tilt: f64,
}

struct PlanAt {
    p: Vector3<f64>,
    v: Vector3<f64>,
    a: Vector3<f64>,
    r: Matrix3<f64>,
    omega: Vector3<f64>,
    omega_dot: Vector3<f64>,
}

impl Plan {
    fn at(&self, t: f64) -> PlanAt {
        let w = 0.5;
        let (s, c) = (w * t).sin_cos();
        let phi = self.tilt * Vector3::new(c, s, 0.0);
        let phi_dot = self.tilt * w * Vector3::new(-s, c, 0.0);
        let phi_ddot = -w * w * phi;
        let z = Vector3::zeros();
        let m = hri_so3::Displaced::new(&phi, &phi_dot, &z);
        PlanAt {
            p: 0.1 * Vector3::new(c, s, 0.0),
            v: 0.1 * w * Vector3::new(-s, c, 0.0),
            a: -0.1 * w * w * Vector3::new(c, s, 0.0),
            r: m.displacement,
            omega: m.omega,
            omega_dot: m.omega_dot(&phi_ddot, &z),
        }
    }
}

/// The body's state: `[p, v, q (w, x, y, z), ω, Ŵ1]`.
struct Body {
    mass: f64,
    inertia: Matrix3<f64>,
}

fn six(a: &Vector3<f64>, b: &Vector3<f64>) -> V6 {
    V6::from_fn(|i, _| if i < 3 { a[i] } else { b[i - 3] })
}

fn rotation(y: &[f64]) -> Matrix3<f64> {
    let q = nalgebra::Quaternion::new(y[6], y[7], y[8], y[9]);
    *UnitQuaternion::from_quaternion(q)
        .to_rotation_matrix()
        .matrix()
}

/// The human's wrench, measured exactly: a push and a twist that vary in time.
fn human(t: f64) -> V6 {
    six(
        &Vector3::new(2.0 * t.sin(), -1.0, 0.5 * (2.0 * t).cos()),
        &Vector3::new(0.3 * t.cos(), 0.2, -0.1 * t.sin()),
    )
}

struct Eval {
    signals: InnerSignals<6>,
    lambda: SMatrix<f64, 6, 6>,
    mu: V6,
    lambda_dot: SMatrix<f64, 6, 6>,
}

impl Body {
    fn eval(&self, plan: &Plan, t: f64, y: &[f64], human: fn(f64) -> V6) -> Eval {
        let r = rotation(y);
        let d = plan.at(t);
        let (v, omega) = (
            Vector3::new(y[3], y[4], y[5]),
            Vector3::new(y[10], y[11], y[12]),
        );
        let x_o = log(&(r * d.r.transpose()));
        let p = Vector3::new(y[0], y[1], y[2]);
        let z = Vector3::zeros();
        let signals = InnerSignals {
            x: six(&p, &x_o),
            x_dot: six(&v, &omega),
            x_d: six(&d.p, &z),
            x_m: six(&d.p, &z),
            x_m_dot: six(&d.v, &d.omega),
            x_m_ddot: six(&d.a, &d.omega_dot),
            f_h: human(t),
        };
        let i_w = r * self.inertia * r.transpose();
        let mut lambda = SMatrix::<f64, 6, 6>::zeros();
        lambda.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
        lambda.fixed_view_mut::<3, 3>(0, 0).scale_mut(self.mass);
        lambda.fixed_view_mut::<3, 3>(3, 3).copy_from(&i_w);
        let mut lambda_dot = SMatrix::<f64, 6, 6>::zeros();
        lambda_dot
            .fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(hat(&omega) * i_w - i_w * hat(&omega)));
        let mu = six(&(-self.mass * G), &omega.cross(&(i_w * omega)));
        Eval {
            signals,
            lambda,
            mu,
            lambda_dot,
        }
    }
}

fn config(c: &Case, kappa_e: f64, kappa_o: f64) -> InnerLoopConfig {
    let mut cfg = InnerLoopConfig::paper();
    cfg.law = if c.barrier {
        ControlLaw::Barrier
    } else {
        ControlLaw::Quadratic
    };
    cfg.k1 = c.k1.to_vec();
    cfg.ks = c.ks.to_vec();
    cfg.gamma = c.gamma.to_vec();
    cfg.sigma = c.sigma.to_vec();
    cfg.kappa_e_m = kappa_e;
    cfg.kappa_o_rad = Some(kappa_o);
    cfg
}

struct Run {
    barrier_held: bool,
    /// The largest `‖e1_p‖` (m) and `‖e1_o‖` (rad) of the run.
    max_e1: [f64; 2],
    kappa: [f64; 2],
    /// The orientation's error `e1_o` at the end.
    last_e1_o: Vector3<f64>,
    /// `(t, V)` at every step.
    v: Vec<(f64, f64)>,
    eps_bar: f64,
    lambda_max: f64,
    ctrl: InnerLoop<6>,
}

fn run(c: &Case) -> Run {
    run_with(c, |ke, ko| config(c, ke, ko), human)
}

/// [`run`] with the controller's configuration made from `(κ_e, κ_o)` and the human's wrench.
fn run_with(c: &Case, make: impl Fn(f64, f64) -> InnerLoopConfig, human: fn(f64) -> V6) -> Run {
    let body = Body {
        mass: c.mass,
        inertia: Matrix3::from_diagonal(&Vector3::from(c.inertia)),
    };
    let plan = Plan { tilt: c.tilt_rad };
    let d0 = plan.at(0.0);
    let p0 = d0.p + Vector3::from(c.p0);
    let r0 = exp(&Vector3::from(c.r0)) * d0.r;
    let q0 = UnitQuaternion::from_matrix(&r0);
    let kappa_e = Vector3::from(c.p0).norm() + c.kappa_e_margin;
    let kappa_o = (Vector3::from(c.r0).norm() + c.kappa_o_margin).min(3.0);
    let ctrl = InnerLoop::<6>::new(&make(kappa_e, kappa_o)).expect("admissible gains");
    let mut ws = ctrl.workspace();
    let nw = ctrl.weight_len();
    let mut y = vec![0.0; 13 + nw];
    y[..3].copy_from_slice(p0.as_slice());
    y[6..10].copy_from_slice(&[q0.w, q0.i, q0.j, q0.k]);
    let away = |v: Vector3<f64>, speed: f64| v.try_normalize(1e-12).unwrap_or_default() * speed;
    let v0 = d0.v + away(Vector3::from(c.p0), c.outward[0]);
    let w0 = d0.omega + away(Vector3::from(c.r0), c.outward[1]);
    y[3..6].copy_from_slice(v0.as_slice());
    y[10..13].copy_from_slice(w0.as_slice());
    let zero = vec![0.0; nw];
    let mut out = Run {
        barrier_held: true,
        max_e1: [0.0; 2],
        last_e1_o: Vector3::zeros(),
        kappa: [kappa_e, kappa_o],
        v: Vec::new(),
        eps_bar: 0.0,
        lambda_max: 0.0,
        ctrl: ctrl.clone(),
    };
    // The rate of the state, and at stage 0 what the check needs.
    let mut rate = |t: f64, y: &[f64], dy: &mut [f64], record: Option<&mut Run>| -> bool {
        let e = body.eval(&plan, t, y, human);
        let mut w_rate = vec![0.0; nw];
        let o = match ctrl.evaluate(t, &y[13..], &e.signals, &mut ws, &mut w_rate) {
            Ok(o) => o,
            Err(_) => return false,
        };
        let wrench = o.tau + e.signals.f_h;
        let r = rotation(y);
        let i_w = r * body.inertia * r.transpose();
        let omega = Vector3::new(y[10], y[11], y[12]);
        let f = Vector3::new(wrench[0], wrench[1], wrench[2]);
        let torque = Vector3::new(wrench[3], wrench[4], wrench[5]);
        let a = f / body.mass + G;
        let alpha = i_w
            .cholesky()
            .expect("an inertia")
            .solve(&(torque - omega.cross(&(i_w * omega))));
        let q = nalgebra::Quaternion::new(y[6], y[7], y[8], y[9]);
        let q_dot = nalgebra::Quaternion::from_imag(omega) * q * 0.5;
        dy[..3].copy_from_slice(&y[3..6]);
        dy[3..6].copy_from_slice(a.as_slice());
        dy[6..10].copy_from_slice(&[q_dot.w, q_dot.i, q_dot.j, q_dot.k]);
        dy[10..13].copy_from_slice(alpha.as_slice());
        dy[13..].copy_from_slice(&w_rate);
        if let Some(rec) = record {
            let e1 = o.errors.e1;
            rec.max_e1[0] = rec.max_e1[0].max(e1.rows(0, 3).norm());
            rec.max_e1[1] = rec.max_e1[1].max(e1.rows(3, 3).norm());
            rec.last_e1_o = Vector3::new(e1[3], e1[4], e1[5]);
            let es = o.errors.es;
            let f_true = e.lambda * o.errors.xr_ddot + e.mu + 0.5 * e.lambda_dot * es;
            rec.eps_bar = rec.eps_bar.max(f_true.norm());
            rec.lambda_max = rec.lambda_max.max(e.lambda.symmetric_eigenvalues().max());
            let v = ctrl.lyapunov(&y[13..], &zero, &o.errors.e1, &es, &e.lambda);
            rec.v.push((t, v));
        }
        true
    };
    out.barrier_held = rk4(&mut y, |t, y, dy, rec| {
        rate(t, y, dy, if rec { Some(&mut out) } else { None })
    });
    out
}

/// RK4 at [`DT`] for [`DURATION_S`] on `y` (the body's quaternion renormalised after each
/// step); `rate(t, y, dy, record)` is asked to record at each step's first stage. `false` when a
/// rate fails (a barrier reached).
fn rk4(y: &mut [f64], mut rate: impl FnMut(f64, &[f64], &mut [f64], bool) -> bool) -> bool {
    let n = y.len();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let stage = |tmp: &mut [f64], y: &[f64], k: &[f64], h: f64| {
        for ((o, a), b) in tmp.iter_mut().zip(y).zip(k) {
            *o = a + h * b;
        }
    };
    for i in 0..(DURATION_S / DT).round() as usize {
        let t = i as f64 * DT;
        if !rate(t, y, &mut k1, true) {
            return false;
        }
        stage(&mut tmp, y, &k1, 0.5 * DT);
        let ok2 = rate(t + 0.5 * DT, &tmp, &mut k2, false);
        stage(&mut tmp, y, &k2, 0.5 * DT);
        let ok3 = rate(t + 0.5 * DT, &tmp, &mut k3, false);
        stage(&mut tmp, y, &k3, DT);
        if !(ok2 && ok3 && rate(t + DT, &tmp, &mut k4, false)) {
            return false;
        }
        for j in 0..n {
            y[j] += DT / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        let q = nalgebra::Quaternion::new(y[6], y[7], y[8], y[9]).normalize();
        y[6..10].copy_from_slice(&[q.w, q.i, q.j, q.k]);
    }
    true
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(12),
        ..ProptestConfig::default()
    })]

    #[test]
    fn both_errors_stay_inside_their_bounds_and_v_under_its_envelope(c in case()) {
        let r = run(&c);
        prop_assert!(r.barrier_held, "a barrier was reached (or a signal not finite): {c:?}");
        if c.barrier {
            prop_assert!(r.max_e1[0] < r.kappa[0] && r.max_e1[1] < r.kappa[1]);
        }
        let k = r.ctrl.lyapunov_constants(r.lambda_max, &vec![0.0; r.ctrl.weight_len()], r.eps_bar);
        let v0 = r.v[0].1;
        prop_assert!(v0.is_finite());
        for &(t, v) in &r.v {
            let bound = k.envelope(v0, t);
            prop_assert!(v <= bound * (1.0 + 1e-9) + 1e-12, "t = {t}: V = {v} > {bound}; {c:?}");
        }
    }
}

/// The bounds have teeth: a start that moves away from the plan carries the errors of law (14)
/// past the bounds that law (24), from the same start, keeps them inside.
#[test]
fn law_24_holds_the_bounds_that_law_14_crosses() {
    let c = Case {
        barrier: true,
        k1: [5.0; 6],
        ks: [20.0, 20.0, 20.0, 2.0, 2.0, 2.0],
        gamma: [1.0; 6],
        sigma: [0.05; 6],
        mass: 2.0,
        inertia: [0.5, 0.8, 1.0],
        p0: [0.02, -0.01, 0.01],
        r0: [0.2, -0.1, 0.15],
        outward: [0.4, 3.0],
        kappa_e_margin: 0.01,
        kappa_o_margin: 0.05,
        tilt_rad: 0.25,
    };
    let barrier = run(&c);
    let plain = run(&Case {
        barrier: false,
        ..c.clone()
    });
    assert!(barrier.barrier_held && plain.barrier_held);
    let [ke, ko] = barrier.kappa;
    assert!(
        barrier.max_e1[0] < ke && barrier.max_e1[1] < ko,
        "law (24): {:?} against {:?}",
        barrier.max_e1,
        barrier.kappa
    );
    assert!(
        plain.max_e1[0] > ke && plain.max_e1[1] > ko,
        "law (14) stays inside too, so the case does not test the bounds: {:?} against {:?}",
        plain.max_e1,
        plain.kappa
    );
}

/// The orientation's error signals are consistent along any motion: `ẍ_r` is the derivative of
/// `ẋ_r`, `e_s = ẋ_r − ẋ`, and `d/dt ½‖e1_o‖² = e1_oᵀ ė1_o` with `ė1_o = ω_m − ω` (finite
/// differences in time; the tool turning at a varying rate, the plan tilting).
#[test]
fn the_orientations_error_signals_are_derivatives_of_each_other() {
    let mut cfg = InnerLoopConfig::paper();
    cfg.k1 = vec![3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
    for v in [&mut cfg.ks, &mut cfg.gamma, &mut cfg.sigma] {
        *v = vec![v[0]; 6];
    }
    cfg.kappa_o_rad = Some(3.0);
    let ctrl = InnerLoop::<6>::new(&cfg).unwrap();
    let plan = Plan { tilt: 0.3 };
    let (w0, alpha, r0) = (
        Vector3::new(0.4, -0.7, 1.1),
        Vector3::new(-1.5, 0.8, 0.6),
        exp(&Vector3::new(0.3, 0.5, -0.2)),
    );
    let signals = |t: f64| {
        let xi = w0 * t + alpha * (0.5 * t * t);
        let m = hri_so3::Displaced::new(&xi, &(w0 + alpha * t), &Vector3::zeros());
        let r = m.displacement * r0;
        let d = plan.at(t);
        let z = Vector3::zeros();
        let p = Vector3::new(0.1 * t, 0.0, -0.05 * t * t);
        InnerSignals {
            x: six(&p, &log(&(r * d.r.transpose()))),
            x_dot: six(&Vector3::new(0.1, 0.0, -0.1 * t), &m.omega),
            x_d: six(&d.p, &z),
            x_m: six(&d.p, &z),
            x_m_dot: six(&d.v, &d.omega),
            x_m_ddot: six(&d.a, &d.omega_dot),
            f_h: V6::zeros(),
        }
    };
    let h = 1e-5;
    for t in [0.0, 0.4, 1.3, 2.7] {
        let (now, before, after) = (
            ctrl.errors(&signals(t)),
            ctrl.errors(&signals(t - h)),
            ctrl.errors(&signals(t + h)),
        );
        let fd = (after.xr_dot - before.xr_dot) / (2.0 * h);
        assert!(
            (fd - now.xr_ddot).norm() < 1e-6 * (1.0 + fd.norm()),
            "t = {t}: d/dt ẋ_r = {fd} but ẍ_r = {}",
            now.xr_ddot
        );
        assert!((now.es - (now.xr_dot - signals(t).x_dot)).norm() < 1e-14);
        let size = |e: &hri_blf::ErrorSignals<6>| 0.5 * e.e1.rows(3, 3).norm_squared();
        let fd = (size(&after) - size(&before)) / (2.0 * h);
        let rate = now.e1.rows(3, 3).dot(&now.e1_dot.rows(3, 3));
        assert!((fd - rate).abs() < 1e-7, "t = {t}: {fd} vs {rate}");
    }
}

fn pose_config(kappa_o: Option<f64>) -> InnerLoopConfig {
    let mut cfg = InnerLoopConfig::paper();
    for v in [&mut cfg.k1, &mut cfg.ks, &mut cfg.gamma, &mut cfg.sigma] {
        *v = vec![v[0]; 6];
    }
    cfg.kappa_o_rad = kappa_o;
    cfg
}

#[test]
fn the_orientations_bound_is_required_on_a_pose_task_and_refused_elsewhere() {
    use hri_blf::ConfigError;
    let e = InnerLoop::<6>::new(&pose_config(None)).unwrap_err();
    assert_eq!(e, ConfigError::OrientationBoundMissing);
    assert!(e.to_string().contains("`kappa_o_rad`"), "{e}");
    let mut three = InnerLoopConfig::paper();
    for v in [
        &mut three.k1,
        &mut three.ks,
        &mut three.gamma,
        &mut three.sigma,
    ] {
        *v = vec![v[0]; 3];
    }
    three.kappa_o_rad = Some(0.5);
    let e = InnerLoop::<3>::new(&three).unwrap_err();
    assert_eq!(
        e,
        ConfigError::NoOrientation {
            value: 0.5,
            axes: 3
        }
    );
    assert!(e.to_string().contains("this task has 3 axes"), "{e}");
    for bad in [0.0, -0.1, f64::NAN, std::f64::consts::PI, 4.0] {
        let e = InnerLoop::<6>::new(&pose_config(Some(bad))).unwrap_err();
        let ConfigError::Value(v) = &e else {
            panic!("{bad}: {e:?}")
        };
        assert_eq!(v.field, "kappa_o_rad", "{e}");
    }
    assert!(InnerLoop::<6>::new(&pose_config(Some(3.1))).is_ok());
}

#[test]
fn the_orientation_has_its_own_barrier_and_margin() {
    let z = V6::zeros();
    // The tool 0.5 rad about z from the reference, 3 cm off it.
    let s = InnerSignals {
        x: six(&Vector3::new(0.03, 0.0, 0.0), &Vector3::new(0.0, 0.0, 0.5)),
        x_dot: z,
        x_d: z,
        x_m: z,
        x_m_dot: z,
        x_m_ddot: z,
        f_h: z,
    };
    let ctrl = InnerLoop::<6>::new(&pose_config(Some(0.6))).unwrap();
    let mut ws = ctrl.workspace();
    let mut w = ctrl.initial_weights();
    let mut rate = w.clone();
    let out = ctrl.evaluate(0.0, &w, &s, &mut ws, &mut rate).unwrap();
    assert!((out.orientation_margin - 0.1).abs() < 1e-12);
    assert!((out.barrier_margin - (1.0 - 0.03)).abs() < 1e-12);
    // e1_o = log(R_m Rᵀ) turns the tool back: −0.5 about z; its barrier term over κ_o² − 0.25.
    assert!((out.errors.e1[5] + 0.5).abs() < 1e-12);
    let expected = 200.0 * (-0.5 * 10.0) + (-0.5) / (0.36 - 0.25);
    assert!(
        (out.tau[5] - expected).abs() < 1e-9,
        "{} vs {expected}",
        out.tau[5]
    );
    let tight = InnerLoop::<6>::new(&pose_config(Some(0.4))).unwrap();
    let e = tight.evaluate(1.5, &w, &s, &mut ws, &mut rate).unwrap_err();
    assert_eq!(
        e,
        hri_blf::InnerFault::OrientationBarrierReached {
            t: 1.5,
            angle_rad: 0.5,
            kappa_o_rad: 0.4
        }
    );
    assert!(e.to_string().contains("orientation barrier reached"), "{e}");
    // Law (14): no barrier, no margin.
    let mut plain = pose_config(Some(0.4));
    plain.law = ControlLaw::Quadratic;
    let out = InnerLoop::<6>::new(&plain)
        .unwrap()
        .step(
            0.0,
            &mut w,
            &s,
            &mut ws,
            hri_blf::Period::new(1e-3).unwrap(),
        )
        .unwrap();
    assert_eq!(out.orientation_margin, f64::INFINITY);
}

fn fixed_law(cfg: &mut InnerLoopConfig, k: [f64; 3], d: [f64; 3]) {
    cfg.kappa_o_rad = None;
    cfg.orientation_law = Some(OrientationLaw::FixedImpedance {
        stiffness_n_m_per_rad: k.to_vec(),
        damping_n_m_s_per_rad: d.to_vec(),
    });
}

#[test]
fn a_fixed_rotational_impedance_is_refused_a_barrier_and_checked() {
    use hri_blf::ConfigError;
    let mut cfg = pose_config(Some(0.5));
    fixed_law(&mut cfg, [10.0; 3], [1.0; 3]);
    cfg.kappa_o_rad = Some(0.5);
    let e = InnerLoop::<6>::new(&cfg).unwrap_err();
    assert_eq!(e, ConfigError::FixedImpedanceBound { value: 0.5 });
    assert!(e.to_string().contains("no barrier"), "{e}");
    cfg.kappa_o_rad = None;
    cfg.orientation_law = Some(OrientationLaw::FixedImpedance {
        stiffness_n_m_per_rad: vec![10.0; 2],
        damping_n_m_s_per_rad: vec![1.0; 3],
    });
    let e = InnerLoop::<6>::new(&cfg).unwrap_err();
    assert!(
        e.to_string()
            .contains("`orientation_law.stiffness_n_m_per_rad`"),
        "{e}"
    );
    fixed_law(&mut cfg, [10.0, 10.0, -1.0], [1.0; 3]);
    assert!(InnerLoop::<6>::new(&cfg).is_err());
    let mut three = InnerLoopConfig::paper();
    for v in [
        &mut three.k1,
        &mut three.ks,
        &mut three.gamma,
        &mut three.sigma,
    ] {
        *v = vec![v[0]; 3];
    }
    three.orientation_law = Some(OrientationLaw::Scheme);
    let e = InnerLoop::<3>::new(&three).unwrap_err();
    assert_eq!(e, ConfigError::NoOrientationLaw { axes: 3 });
}

/// Under the fixed rotational impedance the orientation's rows are `K_o e1_o + D_o (ω_m − ω)`
/// and nothing else (the human's torque not cancelled, no network term, no adaptation), while
/// the position's rows are the scheme's as before.
#[test]
fn the_fixed_rotational_impedance_commands_the_classical_torque() {
    let mut cfg = pose_config(None);
    cfg.network.initial_weight = 0.3;
    fixed_law(&mut cfg, [12.0, 15.0, 20.0], [1.5, 2.0, 2.5]);
    let fixed = InnerLoop::<6>::new(&cfg).unwrap();
    let scheme = InnerLoop::<6>::new(&{
        let mut c = pose_config(Some(1.0));
        c.network.initial_weight = 0.3;
        c
    })
    .unwrap();
    let s = InnerSignals {
        x: six(
            &Vector3::new(0.01, 0.02, 0.0),
            &Vector3::new(0.1, -0.2, 0.05),
        ),
        x_dot: six(&Vector3::new(0.1, 0.0, 0.0), &Vector3::new(0.3, 0.1, -0.2)),
        x_d: V6::zeros(),
        x_m: six(&Vector3::zeros(), &Vector3::new(0.0, 0.0, 0.02)),
        x_m_dot: six(&Vector3::zeros(), &Vector3::new(0.05, 0.0, 0.0)),
        x_m_ddot: V6::zeros(),
        f_h: six(&Vector3::new(1.0, 2.0, 3.0), &Vector3::new(0.4, 0.5, 0.6)),
    };
    let mut ws = fixed.workspace();
    let w = fixed.initial_weights();
    let (mut rate, mut rate_s) = (vec![0.0; w.len()], vec![0.0; w.len()]);
    let out = fixed.evaluate(0.0, &w, &s, &mut ws, &mut rate).unwrap();
    let mut ws_s = scheme.workspace();
    let out_s = scheme
        .evaluate(0.0, &w, &s, &mut ws_s, &mut rate_s)
        .unwrap();
    let (k, d) = ([12.0, 15.0, 20.0], [1.5, 2.0, 2.5]);
    for i in 0..3 {
        let want = k[i] * out.errors.e1[3 + i] + d[i] * out.errors.e1_dot[3 + i];
        assert!(
            (out.tau[3 + i] - want).abs() < 1e-12,
            "{} vs {want}",
            out.tau[3 + i]
        );
        assert_eq!(out.nn[3 + i], 0.0);
        assert_eq!(
            out.tau[i], out_s.tau[i],
            "the position's rows are the scheme's"
        );
    }
    let nodes = fixed.network().nodes();
    assert!(rate[3 * nodes..].iter().all(|&r| r == 0.0));
    assert!(rate[..3 * nodes].iter().any(|&r| r != 0.0));
    assert_eq!(&rate[..3 * nodes], &rate_s[..3 * nodes]);
    assert_eq!(out.orientation_margin, f64::INFINITY);
    assert_eq!(fixed.kappa_o(), None);
}

/// A constant torque on a body held by the fixed rotational impedance about a constant
/// orientation settles at `e1_o = −K_o⁻¹ τ_H` per axis: the person feels `K_o`.
#[test]
fn a_person_twisting_against_the_fixed_impedance_feels_its_stiffness() {
    fn twist(_: f64) -> V6 {
        six(&Vector3::zeros(), &Vector3::new(0.6, -0.4, 0.9))
    }
    let c = Case {
        barrier: true,
        k1: [5.0; 6],
        ks: [20.0; 6],
        gamma: [1.0; 6],
        sigma: [0.05; 6],
        mass: 2.0,
        inertia: [0.05, 0.08, 0.1],
        p0: [0.0; 3],
        r0: [0.1, 0.0, -0.1],
        outward: [0.0, 0.0],
        kappa_e_margin: 0.05,
        kappa_o_margin: 0.5,
        tilt_rad: 0.0,
    };
    let k = [12.0, 15.0, 20.0];
    let r = run_with(
        &c,
        |ke, _| {
            let mut cfg = config(&c, ke, 1.0);
            fixed_law(&mut cfg, k, [2.0; 3]);
            cfg
        },
        twist,
    );
    assert!(r.barrier_held);
    let tau = twist(0.0);
    for i in 0..3 {
        let want = -tau[3 + i] / k[i];
        assert!(
            (r.last_e1_o[i] - want).abs() < 1e-3 * want.abs(),
            "axis {i}: {} vs {want}",
            r.last_e1_o[i]
        );
    }
}
