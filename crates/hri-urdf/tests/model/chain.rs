//! The serial-chain algorithms against each other, against finite differences and against the
//! closed-form two-link arm: Property 1, CRBA = RNEA columns, ABA inverts RNEA, `Ḡ = ∂U/∂q`,
//! `J = ∂x/∂q`, `J̇ q̇ = d(J q̇)/dt`, and the URDF two-link arm equal to [`TwoLinkArm`].

use hri_manipulator::{
    ChainData, Manipulator, MassDistribution, SerialChain, TwoLinkArm, TwoLinkConfig,
};
use hri_urdf::{ChainOptions, FromUrdf, PANDA_HOME, UR5_HOME};
use nalgebra::{SMatrix, SVector, Vector2};
use proptest::prelude::*;

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(1e-300)
}

fn max_rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    let scale = b.abs().max().max(1.0);
    (a - b).abs().max() / scale
}

fn unit<const N: usize>(k: usize, h: f64) -> SVector<f64, N> {
    SVector::from_fn(|i, _| if i == k { h } else { 0.0 })
}

/// Property 1 and the algorithm identities at one state of a chain.
fn check_identities<const N: usize>(
    chain: &SerialChain<N>,
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    qdd: SVector<f64, N>,
) {
    let d = &mut ChainData::new();
    let m = chain.crba(d, &q);
    // M symmetric positive definite.
    assert!(max_rel(&m, &m.transpose()) == 0.0);
    let eig = nalgebra::DMatrix::from_column_slice(N, N, m.as_slice())
        .symmetric_eigen()
        .eigenvalues;
    assert!(eig.min() > 0.0, "M not positive definite: {eig}");

    // CRBA = columns of RNEA at unit accelerations (minus the bias).
    let g = chain.gravity_torque(d, &q);
    for k in 0..N {
        let col = chain.rnea(d, &q, &SVector::zeros(), &unit(k, 1.0)) - g;
        let err = (col - m.column(k)).abs().max() / m.abs().max();
        assert!(err < 1e-12, "column {k}: {err:e}");
    }

    // ABA inverts RNEA.
    let tau = chain.rnea(d, &q, &qd, &qdd);
    let back = chain.aba(d, &q, &qd, &tau);
    let err = (back - qdd).abs().max() / qdd.abs().max().max(1.0);
    assert!(err < 1e-9, "ABA(RNEA(q̈)) − q̈: {err:e}");

    // C̄ q̇ + Ḡ = nonlinear effects; Ṁ − 2C̄ skew with Ṁ by central differences along q̇.
    let c = chain.coriolis_matrix(d, &q, &qd);
    let nle = chain.nonlinear_effects(d, &q, &qd);
    let err = (c * qd + g - nle).abs().max() / nle.abs().max().max(1.0);
    assert!(err < 1e-12, "C q̇ + G − b: {err:e}");
    let h = 1e-6;
    let m_dot = (chain.crba(d, &(q + qd * h)) - chain.crba(d, &(q - qd * h))) / (2.0 * h);
    let n = m_dot - c * 2.0;
    let skew = (n + n.transpose()).abs().max() / m_dot.abs().max().max(1.0);
    assert!(skew < 1e-7, "Ṁ − 2C not skew: {skew:e}");
    let quad = qd.dot(&(n * qd)).abs() / (qd.dot(&(m_dot * qd)).abs().max(1.0));
    assert!(quad < 1e-7, "q̇ᵀ(Ṁ − 2C)q̇ = {quad:e}");

    // Energies: T = ½ q̇ᵀ M q̇, Ḡ = ∂U/∂q.
    let t = chain.kinetic_energy(d, &q, &qd);
    assert!(rel(t, 0.5 * qd.dot(&(m * qd)), t.abs().max(1.0)) < 1e-12);
    for k in 0..N {
        let e = unit::<N>(k, h);
        let du =
            (chain.potential_energy(d, &(q + e)) - chain.potential_energy(d, &(q - e))) / (2.0 * h);
        assert!(
            (du - g[k]).abs() < 1e-6 * g.abs().max().max(1.0),
            "∂U/∂q{k} = {du} vs G = {}",
            g[k]
        );
    }

    // J = ∂x/∂q, J̇ q̇ = d(J q̇)/dt, J̇ by columns, tool bias = J̇ q̇.
    let j = chain.tool_jacobian(d, &q);
    for k in 0..N {
        let e = unit::<N>(k, h);
        let dx = (chain.tool_position(d, &(q + e)) - chain.tool_position(d, &(q - e))) / (2.0 * h);
        assert!((dx - j.column(k)).abs().max() < 1e-8, "∂x/∂q{k}");
    }
    let jd = chain.tool_jacobian_dot(d, &q, &qd);
    let jd_fd =
        (chain.tool_jacobian(d, &(q + qd * h)) - chain.tool_jacobian(d, &(q - qd * h))) / (2.0 * h);
    assert!(
        (jd - jd_fd).abs().max() < 1e-7 * jd.abs().max().max(1.0),
        "J̇ vs finite differences"
    );
    let bias = chain.tool_acceleration_bias(d, &q, &qd);
    assert!(
        (bias - jd * qd).abs().max() < 1e-12 * bias.abs().max().max(1.0),
        "J̇ q̇ two ways"
    );
    assert!((bias - jd_fd * qd).abs().max() < 1e-6 * bias.abs().max().max(1.0));

    // The trait agrees with the inherent algorithms.
    let fd = chain.forward_dynamics_joint(&q, &qd, &tau).unwrap();
    assert!((fd - qdd).abs().max() < 1e-9 * qdd.abs().max().max(1.0));
    let map = chain.accel_map_given_jacobian(&q, &qd, &j).unwrap();
    let u = nalgebra::Vector3::new(3.0, -2.0, 1.0);
    let via_map = map.accel(&u, &nalgebra::Vector3::zeros());
    let via_aba = chain.aba(d, &q, &qd, &(j.transpose() * u));
    assert!((via_map - via_aba).abs().max() < 1e-9 * via_aba.abs().max().max(1.0));
}

fn panda_state() -> impl Strategy<Value = ([f64; 7], [f64; 7], [f64; 7])> {
    let chain = hri_urdf::panda();
    let lims: Vec<(f64, f64)> = chain
        .joints()
        .iter()
        .map(|j| (j.limits.lower, j.limits.upper))
        .collect();
    let q = lims.iter().map(|&(lo, hi)| lo..hi).collect::<Vec<_>>();
    (
        q.prop_map(|v| <[f64; 7]>::try_from(v).unwrap()),
        prop::array::uniform7(-2.0..2.0f64),
        prop::array::uniform7(-5.0..5.0f64),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn panda_identities(s in panda_state()) {
        let chain = hri_urdf::panda();
        check_identities(&chain, s.0.into(), s.1.into(), s.2.into());
    }

    #[test]
    fn ur5_identities(
        q in prop::array::uniform6(-3.1..3.1f64),
        qd in prop::array::uniform6(-2.0..2.0f64),
        qdd in prop::array::uniform6(-5.0..5.0f64),
    ) {
        let chain = hri_urdf::ur5();
        check_identities(&chain, q.into(), qd.into(), qdd.into());
    }
}

/// A chain of every joint form the algorithms branch on: a revolute joint about its frame's z,
/// a prismatic one along a skew axis, a revolute one about a skew axis, and tilted origins.
fn mixed_joint_urdf() -> String {
    let joint = |n: usize, kind: &str, parent: &str, xyz: &str, rpy: &str, axis: &str| {
        format!(
            "<joint name=\"j{n}\" type=\"{kind}\"><parent link=\"{parent}\"/>\
             <child link=\"l{n}\"/><origin xyz=\"{xyz}\" rpy=\"{rpy}\"/>\
             <axis xyz=\"{axis}\"/><limit lower=\"-2\" upper=\"2\" effort=\"50\" \
             velocity=\"2\"/></joint><link name=\"l{n}\"><inertial>\
             <origin xyz=\"0.02 -0.03 0.1\" rpy=\"0.2 -0.1 0.3\"/><mass value=\"{m}\"/>\
             <inertia ixx=\"0.03\" ixy=\"0.002\" ixz=\"-0.001\" iyy=\"0.025\" iyz=\"0.003\" \
             izz=\"0.02\"/></inertial></link>",
            m = 3.0 - 0.5 * n as f64
        )
    };
    format!(
        "<robot name=\"mixed\"><link name=\"base\"/>{}{}{}{}\
         <joint name=\"t\" type=\"fixed\"><parent link=\"l4\"/><child link=\"tip\"/>\
         <origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/></joint><link name=\"tip\"/></robot>",
        joint(1, "revolute", "base", "0 0 0.2", "0 0 0", "0 0 1"),
        joint(
            2,
            "prismatic",
            "l1",
            "0.1 0 0.3",
            "0.3 0 0.2",
            "0.3 0.5 0.8"
        ),
        joint(3, "revolute", "l2", "0 0.1 0.25", "-0.4 0.1 0", "1 1 0"),
        joint(4, "revolute", "l3", "0.05 0 0.2", "1.5708 0 0", "0 0 1"),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn mixed_joint_identities(
        q in prop::array::uniform4(-1.5..1.5f64),
        qd in prop::array::uniform4(-2.0..2.0f64),
        qdd in prop::array::uniform4(-5.0..5.0f64),
    ) {
        let chain =
            SerialChain::<4>::from_urdf_str(&mixed_joint_urdf(), &ChainOptions::to_link("tip"))
                .unwrap();
        check_identities(&chain, q.into(), qd.into(), qdd.into());
    }
}

#[test]
fn bundled_arms_load_with_their_joints_and_limits() {
    let panda = hri_urdf::panda();
    assert_eq!(panda.name(), "panda");
    let names: Vec<&str> = panda.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        (1..=7)
            .map(|i| format!("panda_joint{i}"))
            .collect::<Vec<_>>()
    );
    assert_eq!(panda.joints()[3].limits.lower, -3.0718);
    assert_eq!(panda.joints()[3].limits.upper, -0.0698);
    assert_eq!(panda.joints()[0].limits.effort, 87.0);
    assert_eq!(panda.joints()[6].limits.velocity, 2.61);
    // Links 1-7, plus the hand (0.73 kg) and the two fingers (0.015 kg each) folded into body 7.
    let moving: f64 = [
        4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522,
    ]
    .iter()
    .sum::<f64>()
        + 0.73
        + 0.03;
    assert!((panda.total_mass() - moving).abs() < 1e-12);
    assert!((panda.body_mass(6) - (0.735522 + 0.73 + 0.03)).abs() < 1e-12);
    let ur5 = hri_urdf::ur5();
    assert_eq!(ur5.joints()[0].name, "shoulder_pan_joint");
    assert_eq!(ur5.joints()[5].name, "wrist_3_joint");
    assert!((ur5.total_mass() - (3.7 + 8.393 + 2.275 + 1.219 + 1.219 + 0.1879)).abs() < 1e-12);
    // Every link keeps its frame.
    assert!(panda.frame_index("panda_leftfinger").is_some());
    assert!(ur5.frame_index("ee_link").is_some());
    assert_eq!(ur5.tool().0, "tool0");
}

#[test]
fn home_postures_are_within_limits_and_regular() {
    let panda = hri_urdf::panda();
    for (q, j) in PANDA_HOME.iter().zip(panda.joints()) {
        assert!(*q >= j.limits.lower && *q <= j.limits.upper, "{}", j.name);
    }
    let j = Manipulator::jacobian(&panda, &PANDA_HOME.into());
    assert!((j * j.transpose()).determinant() > 1e-4);
    let ur5 = hri_urdf::ur5();
    let j = Manipulator::jacobian(&ur5, &UR5_HOME.into());
    assert!((j * j.transpose()).determinant() > 1e-4);
}

/// The planar two-link arm of Section 4 as URDF: joints about `z`, links along `x`, uniform rods
/// (`I_zz = m L²/12` about the centre of mass), gravity along `−y`.
fn two_link_urdf(l: [f64; 2], m: [f64; 2]) -> String {
    let rod = |i: usize| {
        let izz = m[i] * l[i] * l[i] / 12.0;
        format!(
            r#"<inertial><origin xyz="{} 0 0"/><mass value="{}"/>
               <inertia ixx="{}" ixy="0" ixz="0" iyy="{izz}" iyz="0" izz="{izz}"/></inertial>"#,
            0.5 * l[i],
            m[i],
            1e-3 * m[i]
        )
    };
    format!(
        r#"<robot name="two_link">
          <link name="base"/>
          <link name="link1">{}</link>
          <link name="link2">{}</link>
          <link name="tip"/>
          <joint name="q1" type="continuous"><parent link="base"/><child link="link1"/><axis xyz="0 0 1"/></joint>
          <joint name="q2" type="continuous"><parent link="link1"/><child link="link2"/>
            <origin xyz="{} 0 0"/><axis xyz="0 0 1"/></joint>
          <joint name="tip_joint" type="fixed"><parent link="link2"/><child link="tip"/><origin xyz="{} 0 0"/></joint>
        </robot>"#,
        rod(0),
        rod(1),
        l[0],
        l[1]
    )
}

#[test]
fn two_link_arm_as_urdf_equals_the_closed_form() {
    let (l, m) = ([1.0, 0.8], [3.0, 2.0]);
    let arm = TwoLinkArm::new(TwoLinkConfig {
        link_lengths_m: l,
        link_masses_kg: m,
        mass_distribution: MassDistribution::UniformRod,
        ..TwoLinkConfig::paper()
    })
    .unwrap();
    let mut options = ChainOptions::to_link("tip");
    options.gravity_m_s2 = [0.0, -9.81, 0.0];
    let chain = SerialChain::<2>::from_urdf_str(&two_link_urdf(l, m), &options).unwrap();
    let d = &mut ChainData::new();
    for (q, qd) in [
        ([0.3, 1.2], [0.5, -0.7]),
        ([-1.0, -2.0], [2.0, 1.0]),
        ([2.5, 0.1], [-1.5, 3.0]),
    ] {
        let (q, qd) = (Vector2::from(q), Vector2::from(qd));
        let close =
            |a: f64, b: f64, what: &str| assert!((a - b).abs() < 1e-12, "{what}: {a} vs {b}");
        let (mb, mc) = (arm.joint_inertia(&q), chain.crba(d, &q));
        let (cb, cc) = (
            arm.joint_coriolis(&q, &qd),
            chain.coriolis_matrix(d, &q, &qd),
        );
        for i in 0..2 {
            for k in 0..2 {
                close(mb[(i, k)], mc[(i, k)], "M");
                close(cb[(i, k)], cc[(i, k)], "C");
            }
        }
        let (gb, gc) = (arm.joint_gravity(&q), chain.gravity_torque(d, &q));
        close(gb[0], gc[0], "G");
        close(gb[1], gc[1], "G");
        let (x, xc) = (arm.forward_kinematics(&q), chain.tool_position(d, &q));
        close(x[0], xc[0], "x");
        close(x[1], xc[1], "y");
        close(0.0, xc[2], "z");
        let (j, jc) = (arm.jacobian(&q), chain.tool_jacobian(d, &q));
        let (jd, jdc) = (
            arm.jacobian_dot(&q, &qd),
            chain.tool_jacobian_dot(d, &q, &qd),
        );
        for i in 0..2 {
            for k in 0..2 {
                close(j[(i, k)], jc[(i, k)], "J");
                close(jd[(i, k)], jdc[(i, k)], "J̇");
            }
        }
        close(arm.potential_energy(&q), chain.potential_energy(d, &q), "U");
    }
}
