//! The operational-space map of a redundant arm (beyond the paper), the damped-least-squares
//! inverse kinematics and the joint-limit check, on the bundled Panda (7 joints, 3-D task) and
//! UR5 (6 joints).

use hri_manipulator::{
    ChainData, DriveLimits, DriveLimitsConfig, IkError, IkOptions, OperationalSpace, PostureConfig,
    PostureTask, SerialChain,
};
use hri_urdf::{PANDA_HOME, UR5_HOME};
use nalgebra::{SVector, Vector3};
use proptest::prelude::*;

fn panda_posture(lims: &[(f64, f64)]) -> impl Strategy<Value = [f64; 7]> {
    lims.iter()
        .map(|&(lo, hi)| lo + 0.05..hi - 0.05)
        .collect::<Vec<_>>()
        .prop_map(|v| <[f64; 7]>::try_from(v).unwrap())
}

fn limits<const N: usize>(chain: &SerialChain<N>) -> Vec<(f64, f64)> {
    chain
        .joints()
        .iter()
        .map(|j| (j.limits.lower.max(-3.0), j.limits.upper.min(3.0)))
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// `J M̄⁻¹ (I − Jᵀ J̄ᵀ) τ₀ = 0`: the posture torque accelerates no task direction; and the
    /// task force alone gives `ẍ = Λ⁻¹ τ` at rest without gravity's share.
    #[test]
    fn the_null_space_does_no_work_in_the_task_space(
        q in panda_posture(&limits(&hri_urdf::panda())),
        tau0 in prop::array::uniform7(-20.0..20.0f64),
        tau in prop::array::uniform3(-20.0..20.0f64),
    ) {
        let chain = hri_urdf::panda();
        let d = &mut ChainData::new();
        let q = SVector::<f64, 7>::from(q);
        let m = chain.crba(d, &q);
        let j = chain.tool_jacobian(d, &q);
        let os = OperationalSpace::<7, 3>::new(&m, &j).unwrap();
        let tau0 = SVector::<f64, 7>::from(tau0);
        let minv = m.try_inverse().unwrap();
        let leak = j * minv * os.null_space_projector() * tau0;
        prop_assert!(leak.norm() < 1e-10 * (1.0 + (j * minv * tau0).norm()), "{leak}");
        // The whole map: the task acceleration of τ̄ is Λ⁻¹ τ whatever τ₀ is.
        let tau = Vector3::from(tau);
        let xdd = j * minv * os.joint_torque(&tau, &tau0);
        let expect = os.task_inertia().try_inverse().unwrap() * tau;
        prop_assert!((xdd - expect).norm() < 1e-9 * (1.0 + expect.norm()), "{xdd} vs {expect}");
        // Λ is symmetric positive definite.
        let l = os.task_inertia();
        prop_assert!((l - l.transpose()).norm() < 1e-9 * l.norm());
        prop_assert!(l.cholesky().is_some());
        // The task force the joint torques deliver is the commanded one, whatever τ₀ is.
        let back = os.task_force(&os.joint_torque(&tau, &tau0));
        prop_assert!((back - tau).norm() < 1e-9 * (1.0 + tau.norm()), "{back} vs {tau}");
    }

    /// The drives' limits hold every joint within its torque and rate bounds, flag exactly the
    /// joints they held, and change nothing (nor the delivered task force) when none is reached.
    #[test]
    fn drive_limits_hold_the_joints_and_say_which(
        q in panda_posture(&limits(&hri_urdf::panda())),
        tau in prop::array::uniform3(-200.0..200.0f64),
        prev in prop::array::uniform7(-30.0..30.0f64),
    ) {
        let chain = hri_urdf::panda();
        let d = &mut ChainData::new();
        let q = SVector::<f64, 7>::from(q);
        let os = OperationalSpace::<7, 3>::new(&chain.crba(d, &q), &chain.tool_jacobian(d, &q))
            .unwrap();
        // The Panda's drives: 87 N·m on joints 1-4, 12 N·m on 5-7; 1000 N·m/s.
        let bounds = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0];
        let lim = DriveLimits::<7>::new(&DriveLimitsConfig {
            torque_nm: bounds.to_vec(),
            torque_rate_nm_per_s: Some(vec![1000.0; 7]),
        })
        .unwrap();
        let tau = Vector3::from(tau);
        let demanded = os.joint_torque(&tau, &SVector::zeros());
        let prev = SVector::<f64, 7>::from(prev);
        let out = lim.apply(&demanded, &prev, 1e-3);
        for i in 0..7 {
            prop_assert!(out.torque[i].abs() <= bounds[i]);
            let held = out.at_torque_limit[i] || out.at_rate_limit[i];
            prop_assert_eq!(held, out.torque[i] != demanded[i], "joint {}", i);
            if !out.at_torque_limit[i] {
                prop_assert!((out.torque[i] - prev[i]).abs() <= 1.0 + 1e-12);
            }
        }
        if !out.limited() {
            prop_assert_eq!(out.torque, demanded);
            let back = os.task_force(&out.torque);
            prop_assert!((back - tau).norm() < 1e-9 * (1.0 + tau.norm()));
        }
    }
}

#[test]
fn drive_limits_name_a_bad_bound_and_hold_a_large_demand() {
    let bad = |t: Vec<f64>, r: Option<Vec<f64>>| {
        DriveLimits::<7>::new(&DriveLimitsConfig {
            torque_nm: t,
            torque_rate_nm_per_s: r,
        })
        .unwrap_err()
        .to_string()
    };
    assert!(bad(vec![87.0; 6], None).contains("torque_nm"));
    let e = bad(vec![87.0, 87.0, 87.0, -1.0, 12.0, 12.0, 12.0], None);
    assert!(e.contains("torque_nm") && e.contains("-1"), "{e}");
    let e = bad(vec![87.0; 7], Some(vec![0.0; 7]));
    assert!(e.contains("torque_rate_nm_per_s"), "{e}");
    // Without a rate bound a demand far beyond the bound is held at it, with the joint named.
    let lim = DriveLimits::<7>::new(&DriveLimitsConfig {
        torque_nm: vec![87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0],
        torque_rate_nm_per_s: None,
    })
    .unwrap();
    let demand = SVector::<f64, 7>::from([500.0, -500.0, 0.0, 1.0, 13.0, -12.0, 0.5]);
    let out = lim.apply(&demand, &SVector::zeros(), 1e-3);
    assert_eq!(
        out.torque,
        SVector::<f64, 7>::from([87.0, -87.0, 0.0, 1.0, 12.0, -12.0, 0.5])
    );
    assert_eq!(
        out.at_torque_limit,
        [true, true, false, false, true, false, false]
    );
    assert!(out.limited() && out.at_rate_limit.iter().all(|&b| !b));
}

#[test]
fn on_a_square_arm_the_map_is_the_transpose() {
    use hri_manipulator::{Manipulator, TwoLinkArm, TwoLinkConfig};
    use nalgebra::Vector2;
    let arm = TwoLinkArm::new(TwoLinkConfig::paper()).unwrap();
    let q = Vector2::new(0.4, 1.1);
    let os = OperationalSpace::<2, 2>::new(&arm.joint_inertia(&q), &arm.jacobian(&q)).unwrap();
    assert!(os.null_space_projector().norm() < 1e-12);
    let tau = Vector2::new(3.0, -1.0);
    let t = os.joint_torque(&tau, &Vector2::new(5.0, 7.0));
    assert!((t - arm.jacobian(&q).transpose() * tau).norm() < 1e-12);
}

#[test]
fn the_posture_task_is_validated_and_pulls_to_its_posture() {
    let cfg = PostureConfig {
        posture_rad: PANDA_HOME.to_vec(),
        stiffness_nm_per_rad: 10.0,
        damping_nms_per_rad: 2.0,
    };
    let task = PostureTask::<7>::new(&cfg).unwrap();
    let q = SVector::<f64, 7>::from(PANDA_HOME);
    assert_eq!(
        task.torque(&q, &SVector::zeros()),
        SVector::<f64, 7>::zeros()
    );
    let t = task.torque(&(q + SVector::repeat(0.1)), &SVector::repeat(1.0));
    assert!((t - SVector::<f64, 7>::repeat(-3.0)).norm() < 1e-12);
    let e = PostureTask::<6>::new(&cfg).unwrap_err();
    assert!(
        e.to_string().contains("posture_rad") && e.to_string().contains("one per joint"),
        "{e}"
    );
    let e = PostureTask::<7>::new(&PostureConfig {
        damping_nms_per_rad: -1.0,
        ..cfg
    })
    .unwrap_err();
    assert!(e.to_string().contains("damping_nms_per_rad"), "{e}");
}

#[test]
fn ik_reaches_targets_of_both_arms_within_their_limits() {
    let panda = hri_urdf::panda();
    let d = &mut ChainData::new();
    let home = SVector::<f64, 7>::from(PANDA_HOME);
    let x0 = panda.tool_position(d, &home);
    for offset in [[0.1, 0.0, 0.0], [0.0, -0.15, 0.05], [-0.05, 0.1, -0.1]] {
        let target = x0 + Vector3::from(offset);
        let q = panda
            .inverse_kinematics(d, &target, &home, &IkOptions::default())
            .unwrap();
        assert!((panda.tool_position(d, &q) - target).norm() < 1e-10);
        assert!(panda.check_limits(&q).is_ok());
    }
    let ur5 = hri_urdf::ur5();
    let d = &mut ChainData::new();
    let home = SVector::<f64, 6>::from(UR5_HOME);
    let target = ur5.tool_position(d, &home) + Vector3::new(0.05, 0.1, -0.05);
    let q = ur5
        .inverse_kinematics(d, &target, &home, &IkOptions::default())
        .unwrap();
    assert!((ur5.tool_position(d, &q) - target).norm() < 1e-10);
}

#[test]
fn ik_names_what_it_cannot_do() {
    let panda = hri_urdf::panda();
    let d = &mut ChainData::new();
    let home = SVector::<f64, 7>::from(PANDA_HOME);
    let far = Vector3::new(2.0, 0.0, 0.5);
    let e = panda
        .inverse_kinematics(d, &far, &home, &IkOptions::default())
        .unwrap_err();
    assert!(
        matches!(e, IkError::Unreachable { residual_m, .. } if residual_m > 0.5),
        "{e:?}"
    );
    let e = panda
        .inverse_kinematics(
            d,
            &Vector3::new(f64::NAN, 0.0, 0.0),
            &home,
            &IkOptions::default(),
        )
        .unwrap_err();
    assert!(
        matches!(
            e,
            IkError::NonFinite {
                what: "target",
                index: 0,
                ..
            }
        ),
        "{e:?}"
    );
    let bad = IkOptions {
        damping_m: 0.0,
        ..IkOptions::default()
    };
    let e = panda.inverse_kinematics(d, &far, &home, &bad).unwrap_err();
    assert!(e.to_string().contains("damping_m"), "{e}");
    // A target reached only with joint 4 past its upper limit (−0.0698 rad): the arm stretched
    // straight up.
    let mut straight = home;
    straight[1] = 0.0;
    straight[3] = 0.0;
    straight[5] = 0.0;
    let up = panda.tool_position(d, &straight);
    let e = panda
        .inverse_kinematics(d, &up, &straight, &IkOptions::default())
        .unwrap_err();
    assert!(
        matches!(&e, IkError::OutsideLimits { joint, .. } if joint == "panda_joint4"),
        "{e:?}"
    );
}

#[test]
fn a_crossed_limit_is_named_with_its_value() {
    let panda = hri_urdf::panda();
    let mut q = SVector::<f64, 7>::from(PANDA_HOME);
    assert!(panda.check_limits(&q).is_ok());
    q[3] = 0.1;
    let c = panda.check_limits(&q).unwrap_err();
    assert_eq!((c.joint, c.value, c.upper), (3, 0.1, -0.0698));
    q[3] = f64::NAN;
    assert!(panda.check_limits(&q).is_err());
}

/// The redundant arm resolves its null space itself: its accelerations are Khatib's form written
/// out by hand, its command's joint torques are the operational-space map's, and the task
/// point's acceleration is the posture task's free of it.
#[test]
fn the_redundant_arm_is_the_operational_space_form() {
    use hri_manipulator::{Manipulator, RedundantArm};
    let chain = hri_urdf::panda();
    let posture = PostureTask::<7>::new(&PostureConfig {
        posture_rad: PANDA_HOME.to_vec(),
        stiffness_nm_per_rad: 10.0,
        damping_nms_per_rad: 2.0,
    })
    .unwrap();
    let arm = RedundantArm::<_, 7, 3>::new(chain.clone(), Some(posture));
    let plain = RedundantArm::<_, 7, 3>::new(chain.clone(), None);
    let q = SVector::<f64, 7>::from(PANDA_HOME) + SVector::repeat(0.1);
    let qd = SVector::<f64, 7>::from_fn(|i, _| 0.1 * i as f64 - 0.3);
    let (tau, f) = (Vector3::new(3.0, -1.0, 2.0), Vector3::new(0.5, 0.2, -0.4));
    let d = &mut ChainData::new();
    let (m, h) = (chain.crba(d, &q), chain.nonlinear_effects(d, &q, &qd));
    let j = chain.tool_jacobian(d, &q);
    let os = OperationalSpace::new(&m, &j).unwrap();
    let command = os.joint_torque(&tau, &posture.torque(&q, &qd));
    let by_hand = m
        .cholesky()
        .unwrap()
        .solve(&(command + j.transpose() * f - h));
    let scratch = &mut ChainData::new();
    let got = arm
        .accel_map_in(scratch, &q, &qd, &j)
        .unwrap()
        .accel(&tau, &f);
    assert!(
        (got - by_hand).norm() < 1e-9 * by_hand.norm(),
        "{got} {by_hand}"
    );
    assert_eq!(got, arm.forward_dynamics(&q, &qd, &tau, &f).unwrap());
    assert_eq!(
        arm.command_torques_in(scratch, &q, &qd, &j, &tau).unwrap(),
        command
    );
    // The task point's acceleration is the same with and without the posture task.
    let jdqd = chain.tool_acceleration_bias(d, &q, &qd);
    let mut xdd = |a: &RedundantArm<SerialChain<7>, 7, 3>| {
        j * a
            .accel_map_in(scratch, &q, &qd, &j)
            .unwrap()
            .accel(&tau, &f)
            + jdqd
    };
    let (with, without) = (xdd(&arm), xdd(&plain));
    assert!((with - without).norm() < 1e-9);
    // Without a posture task, the wrapped arm's own dynamics, bit for bit.
    assert_eq!(
        plain.accel_map_in(scratch, &q, &qd, &j).unwrap(),
        chain.accel_map_given_jacobian(&q, &qd, &j).unwrap()
    );
    assert_eq!(
        plain
            .command_torques_in(scratch, &q, &qd, &j, &tau)
            .unwrap(),
        j.transpose() * tau
    );
    // The delivered task force of the command is the command.
    let back = arm
        .delivered_task_force_in(scratch, &q, &qd, &j, &command)
        .unwrap();
    assert!((back - tau).norm() < 1e-9, "{back}");
}

/// One scratch for one state's algorithms gives what a fresh scratch for each gives, bit for
/// bit; and a scratch used by another chain, or at another posture, is never read stale.
#[test]
fn a_reused_scratch_gives_the_fresh_results() {
    let panda = hri_urdf::panda();
    // The same arm without gravity: the same joints, other dynamics.
    let mut options = hri_urdf::panda_options();
    options.gravity_m_s2 = [0.0; 3];
    let weightless =
        <SerialChain<7> as hri_urdf::FromUrdf>::from_urdf_str(hri_urdf::PANDA_URDF, &options)
            .unwrap();
    // A taller first link: other placements of every body at the same q.
    let taller_text = hri_urdf::PANDA_URDF.replacen("xyz=\"0 0 0.333\"", "xyz=\"0 0 0.5\"", 1);
    assert_ne!(taller_text, hri_urdf::PANDA_URDF);
    let longer = <SerialChain<7> as hri_urdf::FromUrdf>::from_urdf_str(
        &taller_text,
        &hri_urdf::panda_options(),
    )
    .unwrap();
    let q0 = SVector::<f64, 7>::from(PANDA_HOME);
    assert_ne!(
        longer.tool_position(&mut ChainData::new(), &q0),
        panda.tool_position(&mut ChainData::new(), &q0)
    );
    let shared = &mut ChainData::new();
    for k in 0..6 {
        let q = SVector::<f64, 7>::from(PANDA_HOME) + SVector::repeat(0.05 * k as f64);
        let qd = SVector::<f64, 7>::repeat(0.2);
        for chain in [&panda, &weightless, &longer] {
            let fresh = |f: &dyn Fn(&mut ChainData<7>) -> Vec<f64>| f(&mut ChainData::new());
            let x = chain.tool_kinematics(shared, &q);
            assert_eq!(x, chain.tool_kinematics(&mut ChainData::new(), &q));
            let m = chain.crba(shared, &q);
            let h = chain.nonlinear_effects(shared, &q, &qd);
            assert_eq!(
                m.as_slice(),
                &fresh(&|d| chain.crba(d, &q).as_slice().to_vec())[..]
            );
            assert_eq!(
                h.as_slice(),
                &fresh(&|d| chain.nonlinear_effects(d, &q, &qd).as_slice().to_vec())[..]
            );
        }
    }
}
