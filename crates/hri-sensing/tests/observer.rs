//! The momentum observer on the Panda and the UR5: a constant external torque seen as
//! `τ_ext (1 − e^{−K_O t})` at rest and in motion (an RK4 plant at a small step), the wrench it
//! stands for where the Jacobian is well conditioned, zero and flagged at a singularity, and
//! bad input refused or faulted with its field.

use hri_manipulator::{ChainData, SerialChain};
use hri_sensing::{MomentumObserver, ObserverConfig, ObserverFault, ObserverState};
use nalgebra::{SVector, Vector6};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// The Panda's usual home posture.
const HOME: [f64; 7] = [
    0.0,
    -FRAC_PI_4,
    0.0,
    -3.0 * FRAC_PI_4,
    0.0,
    FRAC_PI_2,
    FRAC_PI_4,
];

fn config(gain: f64) -> ObserverConfig {
    ObserverConfig {
        gain_per_s: gain,
        pinv_damping_m: 0.0,
        singular_below: 1e-3,
        torque_quadrature: Default::default(),
    }
}

/// The largest `|r − τ_ext (1 − e^{−K t})|` over `‖τ_ext‖` at the samples of a run.
fn worst(samples: &[(f64, SVector<f64, 7>)], tau_ext: &SVector<f64, 7>, k: f64) -> f64 {
    samples
        .iter()
        .map(|(t, r)| (r - tau_ext * (1.0 - (-k * t).exp())).amax() / tau_ext.amax())
        .fold(0.0, f64::max)
}

#[test]
fn a_constant_external_torque_at_rest_is_seen_as_a_first_order_lag() {
    let panda = hri_urdf::panda();
    let obs = MomentumObserver::new(panda.clone(), &config(50.0)).unwrap();
    let (d, mut st) = (&mut ChainData::new(), ObserverState::default());
    let q = SVector::from(HOME);
    let tau_ext = SVector::<f64, 7>::from([2.0, -1.5, 1.0, 0.5, -0.3, 0.2, 0.1]);
    // The drives hold the arm still against gravity and the external torque.
    let tau = panda.gravity_torque(d, &q) - tau_ext;
    let zero = SVector::zeros();
    let samples: Vec<_> = (0..200)
        .map(|k| {
            let t = k as f64 * 1e-3;
            (t, obs.step(d, &mut st, t, (&q, &zero, &tau)).unwrap())
        })
        .collect();
    let w = worst(&samples, &tau_ext, 50.0);
    assert!(w < 1e-12, "{w}");
}

/// The Panda driven along a moving target by a PD law on top of gravity, with a constant
/// external torque, integrated by RK4 at `h`; the observer sampled at every step.
fn in_motion(h: f64, t_end: f64, k: f64) -> f64 {
    let panda = hri_urdf::panda();
    let obs = MomentumObserver::new(panda.clone(), &config(k)).unwrap();
    let (d, mut st) = (&mut ChainData::new(), ObserverState::default());
    let tau_ext = SVector::<f64, 7>::from([2.0, -1.5, 1.0, 0.5, -0.3, 0.2, 0.1]);
    let q0 = SVector::from(HOME);
    let drive = |d: &mut ChainData<7>, t: f64, q: &SVector<f64, 7>, qd: &SVector<f64, 7>| {
        let target = q0 + SVector::repeat(0.3 * (2.0 * t).sin());
        panda.gravity_torque(d, q) + (target - q) * 40.0 - qd * 8.0
    };
    let f = |d: &mut ChainData<7>, t: f64, q: &SVector<f64, 7>, qd: &SVector<f64, 7>| {
        let tau = drive(d, t, q, qd) + tau_ext;
        panda.aba(d, q, qd, &tau)
    };
    let (mut q, mut qd) = (q0, SVector::<f64, 7>::zeros());
    let mut samples = Vec::new();
    let steps = (t_end / h).round() as usize;
    for n in 0..=steps {
        let t = n as f64 * h;
        let tau = drive(d, t, &q, &qd);
        samples.push((t, obs.step(d, &mut st, t, (&q, &qd, &tau)).unwrap()));
        let k1 = (qd, f(d, t, &q, &qd));
        let (q2, v2) = (q + k1.0 * (0.5 * h), qd + k1.1 * (0.5 * h));
        let k2 = (v2, f(d, t + 0.5 * h, &q2, &v2));
        let (q3, v3) = (q + k2.0 * (0.5 * h), qd + k2.1 * (0.5 * h));
        let k3 = (v3, f(d, t + 0.5 * h, &q3, &v3));
        let (q4, v4) = (q + k3.0 * h, qd + k3.1 * h);
        let k4 = (v4, f(d, t + h, &q4, &v4));
        q += (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (h / 6.0);
        qd += (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (h / 6.0);
    }
    assert!(qd.amax() > 0.1, "the arm moved");
    worst(&samples, &tau_ext, k)
}

#[test]
fn a_constant_external_torque_in_motion_is_seen_as_a_first_order_lag() {
    // Measured 7.1e-7 at h = 5e-5 s, 2.9e-6 at 1e-4 s: the trapezoid's error, h².
    let w = in_motion(5e-5, 0.5, 50.0);
    assert!(w < 1e-6, "{w}");
    let coarse = in_motion(1e-4, 0.5, 50.0);
    assert!((3.5..4.5).contains(&(coarse / w)), "{coarse} against {w}");
}

#[test]
fn the_wrench_it_stands_for_is_the_applied_one_and_zero_at_a_singularity() {
    let panda = hri_urdf::panda();
    let obs = MomentumObserver::new(panda.clone(), &config(50.0)).unwrap();
    let d = &mut ChainData::new();
    let q = SVector::from(HOME);
    let w = Vector6::new(3.0, -2.0, 4.0, 0.3, -0.2, 0.1);
    let tau_ext = panda.tool_jacobian6(d, &q).transpose() * w;
    let (mut st, zero) = (ObserverState::default(), SVector::zeros());
    let tau = panda.gravity_torque(d, &q) - tau_ext;
    let mut r = SVector::zeros();
    for k in 0..1000 {
        r = obs
            .step(d, &mut st, k as f64 * 1e-3, (&q, &zero, &tau))
            .unwrap();
    }
    let est = obs.tool_wrench(d, &q, &r);
    assert!(
        !est.singular && (est.wrench - w).amax() < 1e-9,
        "{}",
        est.wrench
    );
    // A force alone at the tool point, through the point's Jacobian.
    let f = nalgebra::Vector3::new(1.0, 2.0, -3.0);
    let r = panda.tool_jacobian(d, &q).transpose() * f;
    let est = obs.tool_force(d, &q, &r);
    assert!((est.wrench - f).amax() < 1e-9, "{}", est.wrench);
    // The UR5 stretched out, its wrist aligned: the whole frame's Jacobian loses rank.
    let ur5: SerialChain<6> = hri_urdf::ur5();
    let obs = MomentumObserver::new(ur5, &config(50.0)).unwrap();
    let est = obs.tool_wrench(
        &mut ChainData::new(),
        &SVector::zeros(),
        &SVector::repeat(1.0),
    );
    assert!(est.singular && est.wrench == Vector6::zeros(), "{est:?}");
}

#[test]
fn bad_input_is_refused_or_faulted_naming_it_and_the_state_round_trips() {
    let panda = hri_urdf::panda();
    for (c, field) in [
        (config(0.0), "gain_per_s"),
        (config(-10.0), "gain_per_s"),
        (
            ObserverConfig {
                pinv_damping_m: -1.0,
                ..config(10.0)
            },
            "pinv_damping_m",
        ),
        (
            ObserverConfig {
                singular_below: f64::NAN,
                ..config(10.0)
            },
            "singular_below",
        ),
    ] {
        let e = MomentumObserver::new(panda.clone(), &c).unwrap_err();
        assert_eq!(e.field, field, "{e}");
    }
    let obs = MomentumObserver::new(panda, &config(20.0)).unwrap();
    let (d, mut st) = (&mut ChainData::new(), ObserverState::default());
    let (q, z) = (SVector::from(HOME), SVector::zeros());
    obs.step(d, &mut st, 0.0, (&q, &z, &z)).unwrap();
    obs.step(d, &mut st, 0.001, (&q, &z, &SVector::repeat(1.0)))
        .unwrap();
    let before = st;
    let mut bad = q;
    bad[3] = f64::NAN;
    let e = obs.step(d, &mut st, 0.002, (&bad, &z, &z)).unwrap_err();
    assert!(
        matches!(
            e,
            ObserverFault::NonFinite {
                signal: "q",
                index: 3,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("q[3]"), "{e}");
    let e = obs.step(d, &mut st, 0.001, (&q, &z, &z)).unwrap_err();
    assert!(matches!(e, ObserverFault::NotLater { .. }), "{e:?}");
    assert_eq!(st, before);
    let text = serde_json::to_string(&st).unwrap();
    let back: ObserverState<7> = serde_json::from_str(&text).unwrap();
    assert!((back.r - st.r).amax() < 1e-15, "{back:?}");
    assert!(serde_json::from_str::<ObserverState<6>>(&text).is_err());
    // As flat values (a C or Python caller's), exactly, and refused with the argument named.
    let mut flat = [0.0; ObserverState::<7>::VALUES];
    st.to_values(&mut flat);
    assert_eq!(ObserverState::<7>::from_values("state", &flat).unwrap(), st);
    let e = ObserverState::<7>::from_values("state", &flat[1..]).unwrap_err();
    assert_eq!(e.field, "state", "{e}");
    flat[7] = 0.5;
    let e = ObserverState::<7>::from_values("state", &flat).unwrap_err();
    assert_eq!(e.field, "state[7]", "{e}");
}
