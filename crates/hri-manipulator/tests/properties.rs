//! Property tests of the two-link arm: Property 1 of the paper, kinematics, energy.

use hri_manipulator::{
    CartesianModel, Elbow, Manipulator, MassDistribution, TwoLinkArm, TwoLinkConfig,
};
use nalgebra::{Matrix2, Vector2, Vector4};
use proptest::prelude::*;

fn arm(dist: MassDistribution, g: f64) -> TwoLinkArm {
    let mut c = TwoLinkConfig::paper();
    c.mass_distribution = dist;
    c.gravity_m_s2 = g;
    TwoLinkArm::new(c).unwrap()
}

fn dist() -> impl Strategy<Value = MassDistribution> {
    prop_oneof![
        Just(MassDistribution::PointAtEnd),
        Just(MassDistribution::UniformRod)
    ]
}

/// Joint angles away from the singularity `sin q2 = 0`.
fn q_regular() -> impl Strategy<Value = Vector2<f64>> {
    (-3.0..3.0f64, 0.2..2.9f64, any::<bool>())
        .prop_map(|(q1, q2, neg)| Vector2::new(q1, if neg { -q2 } else { q2 }))
}

fn v2(r: f64) -> impl Strategy<Value = Vector2<f64>> {
    (-r..r, -r..r).prop_map(|(a, b)| Vector2::new(a, b))
}

/// The arm through the trait's provided methods only (no closed-form overrides).
struct Generic(TwoLinkArm);

impl Manipulator<2> for Generic {
    type Scratch = ();
    fn joint_inertia(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        self.0.joint_inertia(q)
    }
    fn joint_coriolis(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Matrix2<f64> {
        self.0.joint_coriolis(q, qd)
    }
    fn joint_gravity(&self, q: &Vector2<f64>) -> Vector2<f64> {
        self.0.joint_gravity(q)
    }
    fn potential_energy(&self, q: &Vector2<f64>) -> f64 {
        self.0.potential_energy(q)
    }
    fn forward_kinematics(&self, q: &Vector2<f64>) -> Vector2<f64> {
        self.0.forward_kinematics(q)
    }
    fn jacobian(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        self.0.jacobian(q)
    }
    fn jacobian_dot(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Matrix2<f64> {
        self.0.jacobian_dot(q, qd)
    }
}

/// dM̄/dt along q̇ by a central difference.
fn inertia_dot(arm: &TwoLinkArm, q: &Vector2<f64>, qd: &Vector2<f64>) -> Matrix2<f64> {
    let h = 1e-6;
    (arm.joint_inertia(&(q + qd * h)) - arm.joint_inertia(&(q - qd * h))) / (2.0 * h)
}

proptest! {
    #[test]
    fn joint_and_cartesian_inertia_are_spd(d in dist(), q in q_regular()) {
        let arm = arm(d, 9.81);
        let mb = arm.joint_inertia(&q);
        prop_assert!((mb - mb.transpose()).norm() < 1e-12);
        prop_assert!(mb.symmetric_eigenvalues().min() > 0.0);
        let cart = arm.cartesian_dynamics(&q, &Vector2::zeros()).unwrap();
        let m = cart.inertia;
        prop_assert!((m - m.transpose()).norm() <= 1e-9 * m.norm());
        prop_assert!(m.symmetric_eigenvalues().min() > 0.0);
    }

    #[test]
    fn property_1_joint_space_skew_symmetry(d in dist(), q in q_regular(), qd in v2(3.0), th in v2(5.0)) {
        let arm = arm(d, 9.81);
        let n = inertia_dot(&arm, &q, &qd) - 2.0 * arm.joint_coriolis(&q, &qd);
        prop_assert!(th.dot(&(n * th)).abs() < 1e-6 * (1.0 + th.norm_squared() * qd.norm()));
    }

    #[test]
    fn property_1_cartesian_skew_symmetry(d in dist(), q in q_regular(), qd in v2(2.0), th in v2(5.0)) {
        let arm = arm(d, 9.81);
        let h = 1e-6;
        let m_at = |q: Vector2<f64>| arm.cartesian_dynamics(&q, &Vector2::zeros()).unwrap().inertia;
        let m_dot = (m_at(q + qd * h) - m_at(q - qd * h)) / (2.0 * h);
        let c = arm.cartesian_dynamics(&q, &qd).unwrap().coriolis;
        let val = th.dot(&((m_dot - 2.0 * c) * th));
        let scale = 1.0 + th.norm_squared() * (m_dot.norm() + c.norm());
        prop_assert!(val.abs() < 1e-5 * scale, "thetaᵀ(Ṁ − 2C)theta = {}", val);
    }

    #[test]
    fn jacobian_dot_matches_finite_difference(q in q_regular(), qd in v2(3.0)) {
        let arm = arm(MassDistribution::PointAtEnd, 9.81);
        let h = 1e-6;
        let fd = (arm.jacobian(&(q + qd * h)) - arm.jacobian(&(q - qd * h))) / (2.0 * h);
        prop_assert!((fd - arm.jacobian_dot(&q, &qd)).norm() < 1e-7 * (1.0 + qd.norm()));
    }

    #[test]
    fn kinematics_and_closed_form_dynamics_match_the_generic_paths(d in dist(), q in q_regular(), qd in v2(3.0), tau in v2(30.0)) {
        let arm = arm(d, 9.81);
        let (x, j) = arm.kinematics(&q);
        prop_assert_eq!(x, arm.forward_kinematics(&q));
        prop_assert_eq!(j, arm.jacobian(&q));
        // The 2 × 2 closed form against a Cholesky solve of M̄ q̈ = τ̄ − C̄ q̇ − Ḡ.
        let rhs = tau - arm.joint_coriolis(&q, &qd) * qd - arm.joint_gravity(&q);
        let qdd_ref = arm.joint_inertia(&q).cholesky().unwrap().solve(&rhs);
        let qdd = arm.forward_dynamics_joint(&q, &qd, &tau).unwrap();
        prop_assert!((qdd - qdd_ref).norm() <= 1e-10 * (1.0 + qdd_ref.norm()));
        // The path that reads its trigonometry off J agrees with the one computing it from q.
        let f = Vector2::new(0.3 * tau[1], -0.2 * tau[0]);
        let jt_tau = j.transpose() * (tau + f);
        let via_q = arm.forward_dynamics_joint(&q, &qd, &jt_tau).unwrap();
        let via_j = arm.forward_dynamics_given_jacobian(&q, &qd, &j, &tau, &f).unwrap();
        prop_assert!((via_j - via_q).norm() <= 1e-12 * (1.0 + via_q.norm()), "{via_j} vs {via_q}");
    }

    #[test]
    fn the_affine_acceleration_map_is_the_forward_dynamics(d in dist(), q in q_regular(), qd in v2(3.0), tau in v2(30.0), f in v2(30.0)) {
        let arm = arm(d, 9.81);
        let j = arm.jacobian(&q);
        let reference = arm.forward_dynamics_given_jacobian(&q, &qd, &j, &tau, &f).unwrap();
        let scale = 1e-12 * (1.0 + reference.norm() + tau.norm() + f.norm());
        // The closed form of the two-link arm and the trait's generic (Cholesky) one.
        for map in [
            arm.accel_map_given_jacobian(&q, &qd, &j).unwrap(),
            Generic(arm).accel_map_given_jacobian(&q, &qd, &j).unwrap(),
        ] {
            let qdd = map.accel(&tau, &f);
            prop_assert!((qdd - reference).norm() <= scale, "{qdd} vs {reference}");
            // b is the unforced acceleration, A the response to a unit force.
            let zero = Vector2::zeros();
            let unforced = arm.forward_dynamics_given_jacobian(&q, &qd, &j, &zero, &zero).unwrap();
            prop_assert!((map.bias - unforced).norm() <= 1e-12 * (1.0 + unforced.norm()));
        }
    }

    #[test]
    fn jacobian_matches_finite_difference_of_fk(q in q_regular()) {
        let arm = arm(MassDistribution::PointAtEnd, 9.81);
        let h = 1e-6;
        let j = arm.jacobian(&q);
        for k in 0..2 {
            let mut e = Vector2::zeros();
            e[k] = h;
            let col = (arm.forward_kinematics(&(q + e)) - arm.forward_kinematics(&(q - e))) / (2.0 * h);
            prop_assert!((col - j.column(k)).norm() < 1e-8);
        }
    }

    #[test]
    fn fk_of_ik_is_identity_on_both_branches(r in 0.05..1.99f64, phi in -3.1..3.1f64, up in any::<bool>()) {
        let arm = arm(MassDistribution::PointAtEnd, 9.81);
        let x = Vector2::new(r * phi.cos(), r * phi.sin());
        let elbow = if up { Elbow::Up } else { Elbow::Down };
        let q = arm.inverse_kinematics(&x, elbow).unwrap();
        prop_assert!((arm.forward_kinematics(&q) - x).norm() < 1e-10);
        let on_branch = if up { q[1] <= 0.0 } else { q[1] >= 0.0 };
        prop_assert!(on_branch);
    }

    #[test]
    fn cartesian_model_reproduces_joint_dynamics(d in dist(), q in q_regular(), qd in v2(2.0), tau in v2(20.0), f in v2(20.0)) {
        // M ẍ + C ẋ + G = τ + f_H with ẍ = J q̈ + J̇ q̇ from the joint-space forward dynamics.
        let arm = arm(d, 9.81);
        let qdd = arm.forward_dynamics(&q, &qd, &tau, &f).unwrap();
        let cart = arm.cartesian_dynamics(&q, &qd).unwrap();
        let xd = arm.jacobian(&q) * qd;
        let xdd = arm.jacobian(&q) * qdd + arm.jacobian_dot(&q, &qd) * qd;
        let lhs = cart.inertia * xdd + cart.coriolis * xd + cart.gravity;
        prop_assert!((lhs - (tau + f)).norm() < 1e-7 * (1.0 + (tau + f).norm() + lhs.norm()));
    }

    #[test]
    fn added_mass_equals_explicit_inertial_force(q in q_regular(), qd in v2(2.0), tau in v2(20.0), f0 in v2(20.0), mh in 0.1..5.0f64) {
        let arm = arm(MassDistribution::PointAtEnd, 9.81);
        let madd = Matrix2::from_diagonal_element(mh);
        let qdd = arm.forward_dynamics_with_added_mass(&q, &qd, &tau, &f0, &madd).unwrap();
        let xdd = arm.jacobian(&q) * qdd + arm.jacobian_dot(&q, &qd) * qd;
        let f = f0 - madd * xdd;
        let qdd2 = arm.forward_dynamics(&q, &qd, &tau, &f).unwrap();
        prop_assert!((qdd - qdd2).norm() < 1e-8 * (1.0 + qdd.norm()));
    }
}

fn rk4_unforced(arm: &TwoLinkArm, y: Vector4<f64>, dt: f64) -> Vector4<f64> {
    let f = |y: Vector4<f64>| {
        let q = Vector2::new(y[0], y[1]);
        let qd = Vector2::new(y[2], y[3]);
        let qdd = arm
            .forward_dynamics_joint(&q, &qd, &Vector2::zeros())
            .unwrap();
        Vector4::new(qd[0], qd[1], qdd[0], qdd[1])
    };
    let k1 = f(y);
    let k2 = f(y + k1 * (dt / 2.0));
    let k3 = f(y + k2 * (dt / 2.0));
    let k4 = f(y + k3 * dt);
    y + (k1 + 2.0 * k2 + 2.0 * k3 + k4) * (dt / 6.0)
}

fn energy(arm: &TwoLinkArm, y: &Vector4<f64>) -> (f64, f64) {
    let q = Vector2::new(y[0], y[1]);
    let qd = Vector2::new(y[2], y[3]);
    (arm.kinetic_energy(&q, &qd), arm.potential_energy(&q))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    #[test]
    fn unforced_arm_conserves_energy(d in dist(), q in q_regular(), qd in v2(1.0)) {
        let arm = arm(d, 9.81);
        let mut y = Vector4::new(q[0], q[1], qd[0], qd[1]);
        let (k0, u0) = energy(&arm, &y);
        let e0 = k0 + u0;
        for _ in 0..2000 {
            y = rk4_unforced(&arm, y, 1e-3);
        }
        let (k, u) = energy(&arm, &y);
        prop_assert!(((k + u) - e0).abs() < 1e-6 * (1.0 + e0.abs()), "E drifted from {e0} to {}", k + u);
    }

    #[test]
    fn without_gravity_kinetic_energy_is_constant(d in dist(), q in q_regular(), qd in v2(2.0)) {
        let arm = arm(d, 0.0);
        let mut y = Vector4::new(q[0], q[1], qd[0], qd[1]);
        let (k0, _) = energy(&arm, &y);
        for _ in 0..2000 {
            y = rk4_unforced(&arm, y, 1e-3);
        }
        let (k, u) = energy(&arm, &y);
        prop_assert!(u == 0.0);
        prop_assert!((k - k0).abs() < 1e-7 * (1.0 + k0), "K drifted from {k0} to {k}");
    }
}

/// The operational space of an inertia that is not positive definite, or of a Jacobian that lost
/// rank, says which: the inertia (a mass too small for the arithmetic), or a task singularity.
#[test]
fn a_degenerate_operational_space_names_its_cause() {
    use hri_manipulator::{KinematicsError, OperationalSpace};
    use nalgebra::{SMatrix, SVector};
    let j = SMatrix::<f64, 3, 3>::identity();
    let denormal = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::from([1.0, 1.0, 1e-320]));
    let e = OperationalSpace::<3, 3>::new(&denormal, &j).err();
    let zero = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::from([1.0, 1.0, 0.0]));
    let e0 = OperationalSpace::<3, 3>::new(&zero, &j).err();
    for e in [e, e0] {
        assert!(
            matches!(e, Some(KinematicsError::InertiaNotPositive { .. })),
            "{e:?}"
        );
        assert!(e.unwrap().to_string().contains("<mass>"));
    }
    let rank2 = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::from([1.0, 1.0, 0.0]));
    let e = OperationalSpace::<3, 3>::new(&SMatrix::identity(), &rank2).err();
    assert!(
        matches!(e, Some(KinematicsError::TaskSingular { .. })),
        "{e:?}"
    );
}
