//! The scheme on the bundled arms in 3-D: the shipped scenario files, sampled against
//! continuous, the plant's null space, and the errors a user meets.

use hri_arm::PathConfig;
use hri_arm::{
    ArmScenario, ArmScenarioConfig, BundledArm, PANDA_ADAPTIVE_TOML, PANDA_FIXED_TOML,
    UR5_ADAPTIVE_TOML, UR5_FIXED_TOML, is_arm_scenario,
};
use hri_config::chain;
use hri_manipulator::{PostureTask, RedundantArm};
use hri_scenarios::plant::{ArmPlant, Plant};
use hri_scenarios::{LoopConfig, PAPER_ADAPTIVE_TOML, ScenarioError, toml};
use hri_scenarios::{Study, StudyConfig};
use nalgebra::SVector;

fn panda() -> ArmScenarioConfig {
    ArmScenarioConfig::from_toml(PANDA_ADAPTIVE_TOML).unwrap()
}

#[test]
fn the_shipped_files_are_arm_scenarios_that_validate_and_round_trip() {
    for (text, arm) in [
        (PANDA_ADAPTIVE_TOML, BundledArm::Panda),
        (PANDA_FIXED_TOML, BundledArm::Panda),
        (UR5_ADAPTIVE_TOML, BundledArm::Ur5),
        (UR5_FIXED_TOML, BundledArm::Ur5),
    ] {
        assert!(is_arm_scenario(text));
        let c = ArmScenarioConfig::from_toml(text).unwrap();
        assert_eq!(c.robot.model, Some(arm));
        assert_eq!(ArmScenarioConfig::from_toml(&c.to_toml()).unwrap(), c);
        let s = ArmScenario::new(c).unwrap();
        assert_eq!(s.start_posture().len(), arm.joints());
        assert_eq!(s.joint_names().len(), arm.joints());
    }
    assert!(!is_arm_scenario(PAPER_ADAPTIVE_TOML));
    let [fixed, adaptive] = BundledArm::Ur5.study();
    assert_eq!(
        (fixed.name.as_str(), adaptive.name.as_str()),
        ("ur5-fixed", "ur5-adaptive")
    );
}

/// The same study with the controller sampled at 1 kHz (the cascade of Algorithm 1, forward
/// Euler at each sample, the command held) and integrated with the plant: C within 1e-3.
#[test]
fn sampled_at_1_khz_and_continuous_agree_on_c() {
    for text in [PANDA_ADAPTIVE_TOML, UR5_FIXED_TOML] {
        let c = ArmScenarioConfig::from_toml(text).unwrap();
        let mut s = c.clone();
        s.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
        let (a, b) = (
            ArmScenario::new(c).unwrap().run(),
            ArmScenario::new(s).unwrap().run(),
        );
        assert!(a.completed() && b.completed());
        assert_eq!(b.samples, 50_000);
        let rel = (a.metrics.cost_c_n2s - b.metrics.cost_c_n2s).abs() / a.metrics.cost_c_n2s;
        assert!(
            rel < 1e-3,
            "{}: C continuous {} vs sampled {} (rel {rel:e})",
            a.name,
            a.metrics.cost_c_n2s,
            b.metrics.cost_c_n2s
        );
        // And the barrier held on both.
        assert!(a.metrics.min_barrier_margin_m > 0.0 && b.metrics.min_barrier_margin_m > 0.0);
    }
}

/// The posture task acts in the null space only: with and without it the plant gives the tool
/// the same acceleration, at states along the shipped run.
#[test]
fn the_posture_task_does_not_move_the_tool() {
    let sc = ArmScenario::new(panda()).unwrap();
    let (sys, y0) = sc.arm_loop::<7>().unwrap().continuous_system();
    let arm = sys.plant().arm().arm().clone();
    let path = panda().desired.validate().unwrap();
    let human = *sys.plant().human();
    let posture = PostureTask::<7>::new(panda().robot.posture.as_ref().unwrap()).unwrap();
    let strong = {
        let mut p = panda().robot.posture.unwrap();
        p.stiffness_nm_per_rad = 500.0;
        p.posture_rad = vec![1.0; 7];
        PostureTask::<7>::new(&p).unwrap()
    };
    let free = [(f64::NEG_INFINITY, f64::INFINITY); 7];
    let mut plants = [
        ArmPlant::new(RedundantArm::new(arm.clone(), None), human, path, free),
        ArmPlant::new(
            RedundantArm::new(arm.clone(), Some(posture)),
            human,
            path,
            free,
        ),
        ArmPlant::new(
            RedundantArm::new(arm.clone(), Some(strong)),
            human,
            path,
            free,
        ),
    ];
    let mut rng = 0x2545f4914f6cdd1du64;
    let mut unit = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for _ in 0..50 {
        let mut y: Vec<f64> = y0[..14].to_vec();
        for v in &mut y {
            *v += 0.3 * unit();
        }
        let tau = SVector::<f64, 3>::from_fn(|_, _| 40.0 * unit());
        let mut xdd = Vec::new();
        for p in &mut plants {
            let (_, point) = p.sense(0.7, &y).unwrap();
            let mut dy = vec![0.0; 14];
            let dynamics = p.dynamics(point);
            p.rate(&dynamics, &tau, &mut dy).unwrap();
            let q = SVector::<f64, 7>::from_column_slice(&y[..7]);
            let qd = SVector::<f64, 7>::from_column_slice(&y[7..]);
            let qdd = SVector::<f64, 7>::from_column_slice(&dy[7..]);
            let d = &mut hri_manipulator::ChainData::new();
            xdd.push(arm.tool_jacobian(d, &q) * qdd + arm.tool_acceleration_bias(d, &q, &qd));
        }
        for x in &xdd[1..] {
            assert!(
                (x - xdd[0]).norm() < 1e-10 * (1.0 + xdd[0].norm()),
                "{x} vs {}",
                xdd[0]
            );
        }
    }
}

#[test]
fn a_joint_past_its_limit_stops_the_run_with_the_joint_named() {
    // Without the gravity compensation the robot's own controller gives, the Panda sags and its
    // second joint leaves its range (docs/reproduction.md): a fault of the run, named.
    let mut c = panda();
    c.robot.gravity_compensation = false;
    c.time.t_final_s = 5.0;
    let run = ArmScenario::new(c).unwrap().run();
    let f = run.failure.expect("the run stops");
    assert!(f.message.contains("panda_joint2"), "{}", f.message);
    assert!(f.message.contains("outside its limits"), "{}", f.message);
    assert!(f.t_s > 0.5 && f.t_s < 5.0, "{}", f.t_s);
}

/// What can be known before a run is refused before it: a posture target outside the limits
/// (it would pull a joint out of its range while running), a posture task whose fastest mode
/// the step cannot integrate, a path faster than the step resolves, an IK that may not iterate.
#[test]
fn what_would_fault_in_the_run_is_refused_before_it() {
    let mut c = panda();
    // Past the last joint's upper limit of 2.8973 rad.
    c.robot.posture.as_mut().unwrap().posture_rad[6] = 3.5;
    let m = refused(c);
    assert!(
        m.contains("robot.posture.posture_rad[6]")
            && m.contains("panda_joint7")
            && m.contains("outside its limits [-2.8973, 2.8973]"),
        "{m}"
    );
    // And above the fourth joint's upper limit, which is below zero.
    let mut c = panda();
    c.robot.posture.as_mut().unwrap().posture_rad[3] = -0.01;
    let m = refused(c);
    assert!(
        m.contains("posture_rad[3]") && m.contains("panda_joint4"),
        "{m}"
    );

    // Stiffness so large that the posture task's mode is beyond any step.
    let mut c = panda();
    c.robot.posture.as_mut().unwrap().stiffness_nm_per_rad = 1e300;
    let m = refused(c);
    assert!(
        m.contains("robot.posture.stiffness_nm_per_rad") && m.contains("lower the gains"),
        "{m}"
    );
    // Damping that diverges at 1 ms (20 N·m·s/rad stops within 25 ms when let run) names the
    // damping; 15 runs and is taken.
    let mut c = panda();
    c.robot.posture.as_mut().unwrap().damping_nms_per_rad = 20.0;
    let m = refused(c.clone());
    assert!(m.contains("robot.posture.damping_nms_per_rad"), "{m}");
    c.robot.posture.as_mut().unwrap().damping_nms_per_rad = 15.0;
    assert!(ArmScenario::new(c.clone()).is_ok());
    // The same damping at a step of 0.25 ms is taken too: the bound is the step's.
    c.robot.posture.as_mut().unwrap().damping_nms_per_rad = 20.0;
    c.simulation.integrator = hri_scenarios::IntegratorConfig::Rk4 { dt_s: 0.00025 };
    assert!(ArmScenario::new(c).is_ok());

    // A path faster than the step resolves: 1e6 rad/s at 1 ms, and 150 rad/s too.
    for w in [1e6, 150.0, -150.0] {
        let mut c = panda();
        if let PathConfig::Circle {
            angular_rate_rad_s, ..
        } = &mut c.desired
        {
            *angular_rate_rad_s = w;
        }
        let m = refused(c);
        assert!(
            m.contains("desired.angular_rate_rad_s") && m.contains("is beyond 100"),
            "{w}: {m}"
        );
    }

    // A key of an absent optional table: named with the assignment that sets it whole (and a
    // misspelt table without one).
    let e = panda()
        .with_value(
            "robot.locked_joints.panda_joint1",
            hri_arm::toml::Value::Float(0.5),
        )
        .unwrap_err();
    assert!(
        e.to_string()
            .ends_with("set it whole, e.g. `robot.locked_joints={panda_joint1=0.5}`"),
        "{e}"
    );
    let e = panda()
        .with_value(
            "robot.lockd_joints.panda_joint1",
            hri_arm::toml::Value::Float(0.5),
        )
        .unwrap_err();
    assert!(!e.to_string().contains("set it whole"), "{e}");

    // A start posture written for another chain names the chain's joints.
    let mut c = panda();
    c.robot.start_posture_rad.pop();
    let m = refused(c);
    assert!(
        m.contains("`robot.start_posture_rad`")
            && m.contains("6 entries for a chain of 7 joints (panda_joint1, ")
            && m.contains("changed since"),
        "{m}"
    );

    // An IK tolerance that would let the start miss where the scenario puts it.
    let mut c = panda();
    c.robot.ik.tolerance_m = 0.01;
    let m = refused(c);
    assert!(
        m.contains("`robot.ik.tolerance_m`") && m.contains("at most 1e-6 m"),
        "{m}"
    );

    // An IK that may not iterate, and one that may not step.
    let mut c = panda();
    c.robot.ik.max_iterations = 0;
    let m = refused(c);
    assert_eq!(m, "`robot.ik.max_iterations` must be at least 1, got 0");
    // One that would iterate for ever is bounded (and the bound said); the bound itself runs.
    let mut c = panda();
    c.robot.ik.max_iterations = i64::MAX as usize;
    let m = refused(c);
    assert_eq!(
        m,
        "`robot.ik.max_iterations` must be at most 100000, got 9223372036854775807"
    );
    let mut c = panda();
    c.robot.ik.max_iterations = hri_manipulator::MAX_IK_ITERATIONS;
    assert!(hri_arm::ArmScenario::new(c).is_ok());
    let mut c = panda();
    c.robot.ik.max_step = 0.0;
    let m = refused(c);
    assert!(m.starts_with("`robot.ik.max_step`"), "{m}");

    // A normal parallel to the in-plane direction names both.
    let mut c = panda();
    if let PathConfig::Circle { in_plane_x, .. } = &mut c.desired {
        *in_plane_x = Some([-2.0, 0.0, -2.0]);
    }
    let m = refused(c);
    assert!(
        m.contains("`desired.in_plane_x` = [-2.0, 0.0, -2.0] is parallel to `desired.normal` = [1.0, 0.0, 1.0]"),
        "{m}"
    );
}

/// A plane's normal at any scale is the same plane: the study with `[1e200, 0, 1e200]` or
/// `[1e-200, 0, 1e-200]` is the study with `[1, 0, 1]`, bit for bit.
#[test]
fn a_normal_of_any_scale_gives_the_same_study() {
    let mut base = panda();
    base.time.t_final_s = 0.5;
    base.time.settle_time_s = 0.25;
    let want = ArmScenario::new(base.clone()).unwrap().run();
    for scale in [1e200, 1e-200, 1e300] {
        let mut c = base.clone();
        if let PathConfig::Circle { normal, .. } = &mut c.desired {
            *normal = normal.map(|x| x * scale);
        }
        let got = ArmScenario::new(c).unwrap().run();
        assert!(got.completed());
        assert_eq!(got.metrics.cost_c_n2s, want.metrics.cost_c_n2s, "{scale:e}");
        assert_eq!(
            got.trace.column("x_d1"),
            want.trace.column("x_d1"),
            "{scale:e}"
        );
    }
}

/// A run that faults at its start names the inputs that set its first samples; one that
/// faults later does not claim them.
#[test]
fn a_fault_at_the_start_names_the_inputs_behind_it() {
    let mut c = panda();
    c.time.t_final_s = 0.2;
    c.time.settle_time_s = 0.1;
    // A gain whose task-space mode the step cannot integrate is refused before the run, with
    // the largest step that would.
    c.inner.ks = vec![1e9; 3];
    let m = refused(c.clone());
    assert!(
        m.contains("`inner.ks[0]`")
            && m.contains("task-space mode")
            && m.contains("step of at most"),
        "{m}"
    );
    // One that is integrated but throws the arm at once: a stiff human pulling at the start.
    c.inner.ks = vec![200.0; 3];
    let text = toml::to_string(&c).unwrap().replace(
        "stiffness_offset_n_m = 201.0",
        "stiffness_offset_n_m = 1e12",
    );
    let c: ArmScenarioConfig = hri_arm::StudyConfig::from_toml(&text).unwrap();
    let run = ArmScenario::new(c).unwrap().run();
    let f = run
        .failure
        .expect("a human of 1e12 N/m throws the arm at once");
    assert!(f.t_s <= 0.01, "{}", f.t_s);
    for needle in [
        "at the start of the run",
        "desired.angular_rate_rad_s = 1",
        "initial.offset_m",
        "robot.posture.stiffness_nm_per_rad = 10",
        "inner.ks = [200.0",
    ] {
        assert!(f.message.contains(needle), "{needle}: {}", f.message);
    }
    // Without gravity compensation the fault comes after seconds: no claim about the start.
    let mut c = panda();
    c.robot.gravity_compensation = false;
    c.time.t_final_s = 5.0;
    let f = ArmScenario::new(c).unwrap().run().failure.unwrap();
    assert!(!f.message.contains("at the start"), "{}", f.message);
}

fn refused(c: ArmScenarioConfig) -> String {
    let e: ScenarioError = ArmScenario::new(c).unwrap_err();
    chain(&e)
}

#[test]
fn bad_arm_scenarios_are_refused_with_the_field_named() {
    let mut c = panda();
    c.robot.posture = None;
    let m = refused(c);
    assert!(
        m.contains("robot.posture") && m.contains("null space"),
        "{m}"
    );

    let mut c = panda();
    c.robot.start_posture_rad.pop();
    let m = refused(c);
    assert!(m.contains("robot.start_posture_rad"), "{m}");

    let mut c = panda();
    c.desired = PathConfig::Fixed {
        position_m: [2.0, 0.0, 0.5],
    };
    let m = refused(c);
    assert!(
        m.contains("robot.start_posture_rad") && m.contains("not reached"),
        "{m}"
    );

    let mut c = panda();
    c.initial.offset_m = [0.3, 0.0, 0.0];
    let m = refused(c);
    assert!(
        m.contains("inner.kappa_e_m") && m.contains("Theorem 2"),
        "{m}"
    );

    let mut c = panda();
    c.inner.k1 = vec![10.0, 10.0];
    let m = refused(c);
    assert!(m.contains("inner") && m.contains("k1"), "{m}");

    let mut c = panda();
    c.robot.posture.as_mut().unwrap().damping_nms_per_rad = -1.0;
    let m = refused(c);
    assert!(m.contains("robot.posture.damping_nms_per_rad"), "{m}");

    // Unknown keys and wrong lengths are refused by the reader, with the key.
    let e =
        ArmScenarioConfig::from_toml(&PANDA_ADAPTIVE_TOML.replace("[robot]", "[robot]\nmodle = 1"))
            .unwrap_err();
    assert!(chain(&e).contains("modle"), "{}", chain(&e));
    let e = ArmScenarioConfig::from_toml(
        &PANDA_ADAPTIVE_TOML.replace("offset_m = [0.0, 0.02, -0.02]", "offset_m = [0.0, 0.02]"),
    )
    .unwrap_err();
    assert!(
        matches!(&e, ScenarioError::Shape { field, expected: 3, found: 2 } if field == "initial.offset_m"),
        "{e:?}"
    );
    // And a value by its path, as for the planar scenarios.
    let c = panda()
        .with_value("inner.kappa_e_m", toml::Value::Float(0.15))
        .unwrap();
    assert_eq!(c.inner.kappa_e_m, 0.15);
    assert!(
        panda()
            .with_value("robot.modle", toml::Value::Integer(1))
            .is_err()
    );
}

/// The drives at the Panda's joint torque limits with a torque-rate limit of 300 N·m/s: the
/// start's transient is held for some samples (the task axes marked saturated in the trace and
/// kept from winding up), the run completes, and C stays that of the unlimited sampled loop.
#[test]
fn drive_limits_hold_the_start_and_the_run_completes() {
    let mut c = panda();
    c.time.t_final_s = 5.0;
    c.time.output_interval_s = 0.001;
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
    let free = ArmScenario::new(c.clone()).unwrap().run();
    c.robot.drive = Some(hri_manipulator::DriveLimitsConfig {
        torque_nm: vec![87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0],
        torque_rate_nm_per_s: Some(vec![300.0; 7]),
    });
    let held = ArmScenario::new(c.clone()).unwrap().run();
    assert!(held.completed(), "{:?}", held.failure);
    let sat = held.trace.column("saturated1").unwrap();
    let n = sat.iter().filter(|&&v| v == 1.0).count();
    assert!(n > 20, "held in {n} samples");
    assert!(
        free.trace
            .column("saturated1")
            .unwrap()
            .iter()
            .all(|&v| v == 0.0)
    );
    let rel = (held.metrics.cost_c_n2s - free.metrics.cost_c_n2s).abs() / free.metrics.cost_c_n2s;
    assert!(
        rel < 1e-2,
        "C {} vs {}",
        held.metrics.cost_c_n2s,
        free.metrics.cost_c_n2s
    );

    // Too weak to carry the arm: a named fault, never a non-finite value.
    c.robot.drive = Some(hri_manipulator::DriveLimitsConfig {
        torque_nm: vec![20.0, 20.0, 20.0, 20.0, 5.0, 5.0, 5.0],
        torque_rate_nm_per_s: None,
    });
    let weak = ArmScenario::new(c.clone()).unwrap().run();
    let f = weak.failure.expect("the weak drives cannot hold the path");
    assert!(
        f.message.contains("panda_joint") || f.message.contains("barrier"),
        "{}",
        f.message
    );
    for ch in ["tau1", "x1", "e1_norm"] {
        let v = weak.trace.column(ch).unwrap();
        let rows = weak.trace.rows();
        assert!(v[..rows - 1].iter().all(|x| x.is_finite()), "{ch}");
    }

    // Refused: drives in the continuous loop, a wrong count, a bound that is not positive.
    let mut d = panda();
    d.robot.drive = c.robot.drive.clone();
    let m = refused(d.clone());
    assert!(m.contains("robot.drive") && m.contains("sampled"), "{m}");
    d.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
    d.robot.drive.as_mut().unwrap().torque_nm.pop();
    let m = refused(d.clone());
    assert!(m.contains("robot.drive.torque_nm"), "{m}");
    d.robot.drive.as_mut().unwrap().torque_nm = vec![87.0, 87.0, 87.0, -1.0, 12.0, 12.0, 12.0];
    let m = refused(d);
    assert!(m.contains("robot.drive.torque_nm"), "{m}");
}

/// What the plant's drives deliver at one sample: within their bounds, the task force they
/// still produce is the command less the reported shortfall, and a command they can deliver has
/// no shortfall.
#[test]
fn the_drives_report_the_task_force_they_do_not_deliver() {
    use hri_manipulator::{DriveLimits, DriveLimitsConfig, OperationalSpace};
    let sc = ArmScenario::new(panda()).unwrap();
    let (sys, y0) = sc.arm_loop::<7>().unwrap().continuous_system();
    let base = sys.plant().clone();
    let limits = DriveLimits::<7>::new(&DriveLimitsConfig {
        torque_nm: vec![30.0; 7],
        torque_rate_nm_per_s: None,
    })
    .unwrap();
    // Without the compensation through the drives: what they hold is the command's alone.
    let mut plant = base
        .with_compensation(None)
        .with_drives(limits, hri_config::Period::new(1e-3).unwrap());
    let (_, point) = plant.sense(0.0, &y0[..14]).unwrap();
    let d = plant.dynamics(point);
    let small = SVector::<f64, 3>::new(1.0, -2.0, 0.5);
    assert_eq!(plant.actuate(&d, &small), SVector::<f64, 3>::zeros());
    assert!(!plant.drives_last().unwrap().limited());
    let big = SVector::<f64, 3>::new(400.0, -300.0, 250.0);
    let short = plant.actuate(&d, &big);
    let last = *plant.drives_last().unwrap();
    assert!(last.limited());
    assert!(last.torque.iter().all(|t| t.abs() <= 30.0));
    let arm = plant.arm().arm();
    let q = SVector::<f64, 7>::from_column_slice(&y0[..7]);
    let dd = &mut hri_manipulator::ChainData::new();
    let os = OperationalSpace::new(&arm.crba(dd, &q), &arm.tool_jacobian(dd, &q)).unwrap();
    let delivered = os.task_force(&last.torque);
    assert!(
        (big - short - delivered).norm() < 1e-9 * big.norm(),
        "{short} {delivered}"
    );
    assert!(short.norm() > 1.0);
}

/// The redundant arm's forward-dynamics map (built without `Λ`) is the operational space's:
/// `A = M̄⁻¹Jᵀ`, `b = M̄⁻¹((I − JᵀJ̄ᵀ)τ₀ − h)`, `command_bias = (I − JᵀJ̄ᵀ)τ₀`, to rounding,
/// on the Panda's tool point and whole pose over random states.
#[test]
fn the_null_space_map_is_the_operational_spaces() {
    use hri_manipulator::{
        ChainData, Manipulator, OperationalSpace, PostureConfig, PostureTask, RedundantArm,
        ToolPose,
    };
    let chain = hri_urdf::panda();
    let posture = PostureTask::<7>::new(&PostureConfig {
        posture_rad: vec![0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8],
        stiffness_nm_per_rad: 20.0,
        damping_nms_per_rad: 3.0,
    })
    .unwrap();
    fn check<A: Manipulator<7, M, Scratch = ChainData<7>>, const M: usize>(
        arm: &RedundantArm<A, 7, M>,
        posture: &PostureTask<7>,
    ) {
        let d = &mut ChainData::new();
        for k in 0..20 {
            let q = SVector::<f64, 7>::from_fn(|i, _| ((k * 7 + i) as f64 * 0.61).sin() * 1.2);
            let qd = SVector::<f64, 7>::from_fn(|i, _| ((k * 5 + i) as f64 * 0.37).cos());
            let (_, j) = arm.kinematics_in(d, &q);
            let map = arm.accel_map_in(d, &q, &qd, &j).unwrap();
            let (m, h) = arm.joint_dynamics_in(d, &q, &qd);
            let os = OperationalSpace::new(&m, &j).unwrap();
            let null = os.joint_torque(&SVector::zeros(), &posture.torque(&q, &qd));
            let bias = os.inertia_solve(&(null - h));
            let rel = |d: f64, scale: f64| d / scale.max(1.0);
            assert!(rel((map.bias - bias).amax(), bias.amax()) < 1e-12, "{k}");
            assert!(
                rel((map.command_bias - null).amax(), null.amax()) < 1e-12,
                "{k}"
            );
            assert_eq!(map.gain, *os.inertia_inverse_jt());
        }
    }
    check(&RedundantArm::new(chain.clone(), Some(posture)), &posture);
    let pose = ToolPose::new(chain, &nalgebra::Matrix3::identity()).unwrap();
    check(&RedundantArm::new(pose, Some(posture)), &posture);
}
