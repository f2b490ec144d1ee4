//! The whole tool frame as a task ([`ToolPose`], beyond the paper) on the Panda and the UR5:
//! `J̇₆` against finite differences of `J₆` and `J̇₆q̇` against the bias, the chart's rows
//! (`exp(x_o) R_c = R`, the angular rows of `J₆` the rotation's angular velocity), and the
//! forward dynamics of a wrench equal to ABA's with `J₆ᵀτ`.

use hri_manipulator::{ChainData, Manipulator, SerialChain, ToolPose};
use nalgebra::{Matrix3, SMatrix, SVector, Vector6};
use proptest::prelude::*;

fn check<const N: usize>(chain: &SerialChain<N>, q: SVector<f64, N>, qd: SVector<f64, N>) {
    let d = &mut ChainData::new();
    let h = 1e-6;
    let j = chain.tool_jacobian6(d, &q);
    let jd = chain.tool_jacobian_dot6(d, &q, &qd);
    let fd = (chain.tool_jacobian6(d, &(q + qd * h)) - chain.tool_jacobian6(d, &(q - qd * h)))
        / (2.0 * h);
    let scale = jd.abs().max().max(1.0);
    assert!((fd - jd).abs().max() < 1e-6 * scale, "J̇₆ {fd} vs {jd}");
    let bias = chain.tool_acceleration_bias6(d, &q, &qd);
    assert!((jd * qd - bias).abs().max() < 1e-10 * bias.abs().max().max(1.0));
    let three = chain.tool_jacobian_dot(d, &q, &qd);
    assert_eq!(three, jd.fixed_rows::<3>(0).into_owned());

    // The chart about the start's orientation turned by a little.
    let r0 = chain.tool_placement(d, &q).rotation;
    let centre = r0 * hri_so3::exp(&nalgebra::Vector3::new(0.2, -0.1, 0.3));
    let pose = ToolPose::new(chain.clone(), &centre).unwrap();
    let (x, j_pose) = pose.kinematics_in(d, &q);
    assert_eq!(j_pose, j);
    let p = chain.tool_position(d, &q);
    assert_eq!(x.fixed_rows::<3>(0).into_owned(), p);
    let o = nalgebra::Vector3::new(x[3], x[4], x[5]);
    assert!((pose.rotation_at(&o) - r0).abs().max() < 1e-12);
    let rot = |q: SVector<f64, N>| {
        let x = pose.forward_kinematics(&q);
        pose.rotation_at(&nalgebra::Vector3::new(x[3], x[4], x[5]))
    };
    let r_dot = (rot(q + qd * h) - rot(q - qd * h)) / (2.0 * h);
    let omega = hri_so3::vee(&(r_dot * r0.transpose()));
    let v = j * qd;
    let omega_j = nalgebra::Vector3::new(v[3], v[4], v[5]);
    assert!(
        (omega - omega_j).norm() < 1e-6 * (1.0 + omega_j.norm()),
        "{omega} vs {omega_j}"
    );

    // A wrench's forward dynamics: the map and the added-mass form equal ABA with J₆ᵀτ.
    let tau = Vector6::new(3.0, -2.0, 1.0, 0.5, -0.3, 0.2);
    let map = pose.accel_map_in(d, &q, &qd, &j).unwrap();
    let via_map = map.accel(&tau, &Vector6::zeros());
    let via_aba = chain.aba(d, &q, &qd, &(j.transpose() * tau));
    assert!((via_map - via_aba).abs().max() < 1e-9 * via_aba.abs().max().max(1.0));
    let zero = SMatrix::<f64, 6, 6>::zeros();
    let added = pose
        .forward_dynamics_with_added_mass_in(d, &q, &qd, &tau, &Vector6::zeros(), &zero)
        .unwrap();
    assert!((added - via_aba).abs().max() < 1e-9 * via_aba.abs().max().max(1.0));
    assert_eq!(pose.jacobian_dot(&q, &qd), jd);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn panda_pose(q in prop::array::uniform7(-2.5..2.5f64), qd in prop::array::uniform7(-2.0..2.0f64)) {
        check(&hri_urdf::panda(), q.into(), qd.into());
    }

    #[test]
    fn ur5_pose(q in prop::array::uniform6(-3.1..3.1f64), qd in prop::array::uniform6(-2.0..2.0f64)) {
        check(&hri_urdf::ur5(), q.into(), qd.into());
    }
}

#[test]
fn a_centre_that_is_not_a_rotation_is_refused() {
    let e = ToolPose::new(hri_urdf::panda(), &(Matrix3::identity() * 1.1)).unwrap_err();
    assert_eq!(e.field, "centre");
    assert!(ToolPose::new(hri_urdf::panda(), &-Matrix3::identity()).is_err());
}

/// The whole pose's inverse kinematics reaches poses of both arms (a displaced and turned tool
/// from a posture away from the start) and names what it cannot reach.
#[test]
fn the_pose_ik_reaches_poses_of_both_arms_and_names_what_it_cannot() {
    use hri_manipulator::{IkError, IkOptions};
    use nalgebra::Vector3;
    fn reach<const N: usize>(chain: &SerialChain<N>, home: SVector<f64, N>) {
        let d = &mut ChainData::new();
        let opts = IkOptions::default();
        for (dp, dr) in [
            ([0.05, 0.0, -0.03], [0.0, 0.2, 0.0]),
            ([0.0, -0.08, 0.04], [0.15, -0.1, 0.25]),
        ] {
            let x0 = chain.tool_placement(d, &home);
            let target = x0.translation + Vector3::from(dp);
            let rotation = hri_so3::exp(&Vector3::from(dr)) * x0.rotation;
            let q = chain
                .pose_inverse_kinematics(d, &target, &rotation, &home, &opts)
                .unwrap();
            let got = chain.tool_placement(d, &q);
            assert!((got.translation - target).norm() < 1e-10);
            let angle = hri_so3::log(&(rotation * got.rotation.transpose())).norm();
            assert!(angle < 1e-10, "{angle}");
            assert!(chain.check_limits(&q).is_ok());
        }
        // Far out of reach: named with both residuals.
        let far = Vector3::new(3.0, 0.0, 0.5);
        let e = chain
            .pose_inverse_kinematics(d, &far, &Matrix3::identity(), &home, &opts)
            .unwrap_err();
        assert!(
            matches!(e, IkError::PoseUnreachable { residual_m, .. } if residual_m > 1.0),
            "{e:?}"
        );
        let mut bad = Matrix3::identity();
        bad[(1, 2)] = f64::NAN;
        let e = chain
            .pose_inverse_kinematics(d, &far, &bad, &home, &opts)
            .unwrap_err();
        assert!(e.to_string().contains("target rotation"), "{e}");
    }
    reach(
        &hri_urdf::panda(),
        SVector::from([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]),
    );
    reach(
        &hri_urdf::ur5(),
        SVector::from([0.0, -1.571, 1.571, -1.571, -1.571, 0.0]),
    );
}
