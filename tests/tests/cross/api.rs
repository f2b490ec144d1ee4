//! The front ends' boundary (`hri-api`): its controllers are the library's, its one fault list
//! has a code and a name per fault, its arm's joint torques follow the plant's rule, and a
//! scenario's kind is found from its text alone.

use hri_api::{
    Arm, ArmError, Cascade, Case, ControllerSpec, Fault, JointTorquesOut, Scenario, StepError,
    StudyKind, Supervised, toml,
};
use hri_cascade::{SafeAction, WatchdogConfig};
use hri_scenarios::StudyConfig;

#[test]
fn the_fault_list_has_one_code_and_one_name_per_fault() {
    // The codes run from 10 and skip 20 (C's HRI_STATUS_BUSY, not a fault).
    for (i, f) in Fault::ALL.iter().enumerate() {
        let code = 10 + i as u32;
        assert_eq!(f.code(), if code >= 20 { code + 1 } else { code });
        assert_eq!(Fault::from_name(f.name()), Some(*f));
    }
    let names: std::collections::BTreeSet<_> = Fault::ALL.iter().map(|f| f.name()).collect();
    assert_eq!(names.len(), Fault::ALL.len());
    assert_eq!(hri_api::action_name(SafeAction::HoldLast), "hold_last");
}

fn slices(s: &hri_cascade::OuterSignals<2>) -> [Vec<f64>; 6] {
    [s.x, s.x_dot, s.x_d, s.x_d_dot, s.x_d_ddot, s.f_h].map(|v| v.as_slice().to_vec())
}

#[test]
fn the_boundarys_controllers_give_the_librarys_commands_bit_for_bit() {
    let (cascade, mut st, samples) = hri_scenarios::replay::paper_replay(2.0).unwrap();
    let spec = Scenario::paper(Case::Adaptive).unwrap().controller_spec();
    let mut api = Cascade::new(spec.clone(), 1e-3).unwrap();
    let mut sup = Supervised::new(spec, 1e-3, 3.0).unwrap();
    let lib_sup =
        hri_cascade::Supervised::new(cascade.clone(), &WatchdogConfig::default()).unwrap();
    let mut lib_st = lib_sup.initial_state(&[0.0; 2], &[0.0; 2]).unwrap();
    let (mut tau, mut tau_s) = ([0.0; 2], [0.0; 2]);
    assert!(api.adapted().is_none() && sup.adapted().is_none());
    for (t, s) in &samples {
        let (oo, io) = cascade.step(*t, s, &mut st).unwrap();
        let v = slices(s);
        let v = std::array::from_fn(|k| v[k].as_slice());
        api.step(*t, v, &mut tau).unwrap();
        sup.step(*t, v, &mut tau_s).unwrap();
        let c = lib_sup.step(*t, s, &mut lib_st);
        assert_eq!(&tau[..], io.tau.as_slice());
        assert_eq!(&tau_s[..], c.tau.as_slice());
        // What the outer loop gave at this sample, as the library's output has it.
        for a in [api.adapted().unwrap(), sup.adapted().unwrap()] {
            assert_eq!(a.t_s, *t);
            assert_eq!(a.x_m, oo.x_m.as_slice());
            assert_eq!(a.b_r, oo.b_r.as_slice());
            assert_eq!(a.k_r, oo.k_r.as_slice());
        }
    }
    // The state saved flat is the library's.
    let mut flat = vec![0.0; api.state_len()];
    api.save(&mut flat).unwrap();
    assert_eq!(&flat[..st.outer().len()], st.outer());
    assert_eq!(&flat[st.outer().len()..], st.w1());
    assert_eq!(
        api.layout().iter().map(|p| p.1).sum::<usize>(),
        api.state_len()
    );
}

#[test]
fn a_cascade_refuses_times_that_do_not_advance_and_its_state_round_trips() {
    let spec = Scenario::paper(Case::Adaptive).unwrap().controller_spec();
    let mut c = Cascade::new(spec, 1e-3).unwrap();
    let (x, z) = ([1.1, 0.6], [0.0; 2]);
    let v = [&x[..], &z, &[1.5, 1.0], &z, &z, &z];
    let mut tau = [0.0; 2];
    c.step(0.0, v, &mut tau).unwrap();
    let first = tau;
    for bad in [f64::NAN, f64::INFINITY, 0.0, -1.0] {
        assert!(
            matches!(c.step(bad, v, &mut tau), Err(StepError::Time { .. })),
            "t = {bad}"
        );
    }
    assert!(matches!(
        c.step(1e-3, [&x[..1], &z, &z, &z, &z, &z], &mut tau),
        Err(StepError::Shape {
            signal: "x",
            len: 1,
            expected: 2
        })
    ));
    // A refused sample leaves no outer output behind it.
    assert!(c.adapted().is_none());
    let mut saved = vec![0.0; c.state_len()];
    c.save(&mut saved).unwrap();
    c.step(1e-3, v, &mut tau).unwrap();
    assert_eq!(c.adapted().map(|a| a.t_s), Some(1e-3));
    c.restore(&saved).unwrap();
    assert!(c.adapted().is_none());
    // The restored state (and a forgotten clock) give the same command again.
    let mut again = [0.0; 2];
    c.step(1e-3, v, &mut again).unwrap();
    assert_eq!(tau, again);
    c.reset();
    assert!(c.adapted().is_none());
    c.step(0.0, v, &mut tau).unwrap();
    assert_eq!(tau, first);
    saved[0] = f64::NAN;
    assert!(c.restore(&saved).is_err());
    assert!(c.restore(&saved[1..]).is_err());
}

#[test]
fn a_supervised_controller_names_its_faults_and_restarts_its_clock() {
    let spec = Scenario::bundled(hri_api::BundledArm::Panda, Case::Adaptive)
        .unwrap()
        .controller_spec();
    assert_eq!(spec.task_dim, 3);
    let mut c = Supervised::new(spec.clone(), 1e-3, 3.0).unwrap();
    let (x, z) = ([0.4, 0.0, 0.5], [0.0; 3]);
    let v = [&x[..], &z, &x, &z, &z, &z];
    let mut tau = [0.0; 3];
    c.step(1e6, v, &mut tau).unwrap();
    assert_eq!(c.adapted().map(|a| a.b_r.len()), Some(3));
    let late = c.step(0.0, v, &mut tau).unwrap_err();
    // The safe command is not the loops': no outer output for it.
    assert!(c.adapted().is_none());
    let hri_api::SampleError::Faulted(f) = late else {
        panic!("{late:?}")
    };
    assert_eq!(f.fault, Fault::NotLater);
    assert!(f.detail.to_string().contains("not later"));
    c.restart_clock();
    c.step(0.0, v, &mut tau).unwrap();
    // The gap bound is named with its limit.
    let e = Supervised::new(spec.clone(), 1e-3, 1.0).unwrap_err();
    let m = hri_api::chain(&e);
    assert!(
        m.contains("max_gap_periods") && m.contains("> 1") && m.contains("got 1"),
        "{m}"
    );
    // A fixed-at-start baseline needs its start, of six vectors.
    let fixed = Scenario::bundled(hri_api::BundledArm::Panda, Case::Fixed)
        .unwrap()
        .controller_spec();
    let m = hri_api::chain(&Supervised::new(fixed.clone(), 1e-3, 3.0).unwrap_err());
    assert!(m.contains("outer.mode.kind") && m.contains("start"), "{m}");
    assert!(fixed.clone().with_start(&[0.0; 17]).is_err());
    let start: Vec<f64> = [x, z, x, z, z, z].concat();
    Supervised::new(fixed.with_start(&start).unwrap(), 1e-3, 3.0).unwrap();
    assert!(ControllerSpec::from_tables(None, None, 4).is_err());
}

#[test]
fn the_kind_of_every_shipped_scenario_is_found_from_its_text() {
    for t in [hri_arm::PANDA_ADAPTIVE_TOML, hri_arm::UR5_FIXED_TOML] {
        assert_eq!(StudyKind::of(t), StudyKind::Arm);
        assert_eq!(Scenario::from_toml(t).unwrap().task_dim(), 3);
    }
    for t in [
        hri_arm::PANDA_POSE_ADAPTIVE_TOML,
        hri_arm::PANDA_POSE_FIXED_ORIENTATION_TOML,
        hri_arm::UR5_POSE_ADAPTIVE_TOML,
    ] {
        assert_eq!(StudyKind::of(t), StudyKind::Pose);
        let s = Scenario::from_toml(t).unwrap();
        assert_eq!(s.task_dim(), 6);
        // Its controller is the pose task's, in the plan's chart.
        let spec = s.controller_spec();
        assert_eq!((spec.task_dim, spec.x_b0.len()), (6, 6));
        assert!(spec.chart_centre.is_some());
        let c = Supervised::new(spec, 1e-3, 3.0).unwrap();
        assert_eq!(c.task_dim(), 6);
    }
    let p = hri_scenarios::PAPER_FIXED_TOML;
    assert_eq!(StudyKind::of(p), StudyKind::Planar);
    assert_eq!(Scenario::from_toml(p).unwrap().task_dim(), 2);
}

/// A pose task's coordinates of a tool's position and rotation: `[p; log(R R_cᵀ)]` in the
/// scenario's chart (its plan's start orientation), so the start's are the run's `x(0)`; a
/// matrix that is not a rotation, a quaternion-less zero matrix, and a position task's
/// controller are refused, naming the argument.
#[test]
fn a_tools_rotation_becomes_the_pose_tasks_coordinates() {
    let s = Scenario::from_toml(hri_arm::PANDA_POSE_ADAPTIVE_TOML)
        .unwrap()
        .with_final_time(0.01)
        .unwrap();
    let run = s.run().unwrap();
    let x0: Vec<f64> = (1..=6)
        .map(|i| run.trace.column(&format!("x{i}")).unwrap()[0])
        .collect();
    let mut arm = s.arm().unwrap();
    let q0 = s.start_posture().unwrap().unwrap();
    let (mut p, mut r) = ([0.0; 3], [0.0; 9]);
    arm.tool_position(&q0, &mut p).unwrap();
    arm.tool_rotation(&q0, &mut r).unwrap();
    let spec = s.controller_spec();
    let x = spec.pose_coordinates(&p, &r).unwrap();
    for i in 0..6 {
        assert!((x[i] - x0[i]).abs() < 1e-12, "{x:?} against {x0:?}");
    }
    // The start is 0.1 rad off the plan: the orientation's coordinates are −start_offset_rad.
    assert!((x[4] + 0.1).abs() < 1e-9 && x[3].abs() < 1e-9, "{x:?}");
    for (bad, what) in [
        ([0.0; 9], "rotation"),
        ([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0], "rotation"),
    ] {
        let e = spec.pose_coordinates(&p, &bad).unwrap_err();
        assert!(hri_config::chain(&e).contains(what), "{e}");
    }
    let e = spec.pose_coordinates(&p, &r[..8]).unwrap_err();
    assert!(e.to_string().contains("rotation"), "{e}");
    let e = Scenario::paper(Case::Adaptive)
        .unwrap()
        .controller_spec()
        .pose_coordinates(&p, &r)
        .unwrap_err();
    assert!(hri_config::chain(&e).contains("no orientation"), "{e}");
}

#[test]
fn changes_checked_together_take_what_one_at_a_time_refuses() {
    let s = Scenario::paper(Case::Adaptive).unwrap();
    let short = [
        ("time.settle_time_s", toml::Value::Float(0.5)),
        ("time.t_final_s", toml::Value::Float(1.0)),
    ];
    assert!(s.with_value("time.t_final_s", short[1].1.clone()).is_err());
    let both = s.with_values(&short).unwrap();
    assert_eq!(
        both.value_at("time.t_final_s"),
        Some(toml::Value::Float(1.0))
    );
    let f = s.with_final_time(1.0).unwrap().run().unwrap().figures();
    assert!(f.completed && f.failure_t_s.is_nan() && f.task_dim == 2);
    assert!(f.final_b_r[2].is_nan() && f.cost_c_n2s > 0.0);
}

#[test]
fn the_arms_joint_torques_bound_the_total_the_drives_deliver() {
    let mut c = hri_arm::ArmScenarioConfig::from_toml(hri_arm::PANDA_ADAPTIVE_TOML).unwrap();
    c.robot.drive = Some(hri_api::DriveLimitsConfig {
        torque_nm: vec![5.0; 7],
        torque_rate_nm_per_s: Some(vec![1000.0; 7]),
    });
    assert!(c.robot.gravity_compensation);
    let mut arm = Arm::from_robot(&c.robot).unwrap();
    let q = [0.1, -0.7, 0.2, -2.3, 0.1, 1.6, 0.7];
    let qd = [0.0; 7];
    let (mut torque, mut total, mut force, mut g) = ([0.0; 7], [0.0; 7], [0.0; 3], [0.0; 7]);
    let out = JointTorquesOut {
        torque: &mut torque,
        total: &mut total,
        task_force: &mut force,
    };
    let r = arm
        .joint_torques(&q, &qd, &[1.0, 0.0, 0.0], None, 1e-3, out)
        .unwrap();
    arm.gravity(&q, &mut g).unwrap();
    assert!(r.drives);
    for i in 0..7 {
        // What the drives deliver, gravity included, is within the bound; the command is the
        // rest of it.
        assert!(total[i].abs() <= 5.0 + 1e-12, "{total:?}");
        assert!((torque[i] - (total[i] - g[i])).abs() < 1e-12);
        assert_eq!(
            r.at_torque_limit >> i & 1 == 1,
            (total[i].abs() - 5.0).abs() < 1e-12
        );
    }
    assert!(
        r.limited(),
        "the Panda's gravity alone exceeds 5 N·m at this posture: {g:?}"
    );
    let out = JointTorquesOut {
        torque: &mut torque,
        total: &mut total,
        task_force: &mut force,
    };
    assert_eq!(
        arm.joint_torques(&q, &qd, &[1.0, 0.0, 0.0], None, 0.0, out),
        Err(ArmError::NotPositive {
            arg: "period_s",
            value: 0.0
        })
    );
    assert!(matches!(
        arm.mass_matrix(&q[..6], &mut [0.0; 49]),
        Err(ArmError::Shape {
            arg: "q",
            len: 6,
            expected: 7,
            ..
        })
    ));
}

fn floats(v: [f64; 3]) -> toml::Value {
    toml::Value::Array(v.iter().map(|&x| toml::Value::Float(x)).collect())
}

/// `robot.gravity_m_s2` (a wall or ceiling mount) reaches the model, the plant and what the
/// boundary gives every front end, from the scenario alone.
#[test]
fn the_robots_gravity_reaches_the_model_and_the_plant() {
    let base = Scenario::bundled(hri_api::BundledArm::Panda, Case::Adaptive)
        .unwrap()
        .with_final_time(0.5)
        .unwrap();
    let explicit = base
        .with_value("robot.gravity_m_s2", floats([0.0, 0.0, -9.81]))
        .unwrap();
    let (a, b) = (base.run().unwrap(), explicit.run().unwrap());
    assert_eq!(a.metrics.cost_c_n2s(), b.metrics.cost_c_n2s());
    let free = toml::Value::Boolean(false);
    let floor = base
        .with_value("robot.gravity_compensation", free.clone())
        .unwrap();
    let ceiling = floor
        .with_value("robot.gravity_m_s2", floats([0.0, 0.0, 9.81]))
        .unwrap();
    let q = [0.1, -0.7, 0.2, -2.3, 0.1, 1.6, 0.7];
    let (mut g_floor, mut g_ceiling) = ([0.0; 7], [0.0; 7]);
    floor.arm().unwrap().gravity(&q, &mut g_floor).unwrap();
    ceiling.arm().unwrap().gravity(&q, &mut g_ceiling).unwrap();
    for i in 0..7 {
        assert!(
            (g_floor[i] + g_ceiling[i]).abs() < 1e-12,
            "{g_floor:?} {g_ceiling:?}"
        );
    }
    assert!(g_floor.iter().any(|g| g.abs() > 1.0));
    // The plant falls the other way: the uncompensated runs differ.
    let (f, c) = (floor.run().unwrap(), ceiling.run().unwrap());
    assert_ne!(f.metrics.cost_c_n2s(), c.metrics.cost_c_n2s());
    let e = base
        .with_value("robot.gravity_m_s2", floats([0.0, f64::NAN, -9.81]))
        .unwrap_err();
    let m = hri_api::chain(&e);
    assert!(m.contains("robot.gravity_m_s2") && m.contains("NaN"), "{m}");
}

/// An unknown key inside a tagged table (the outer loop's network inside `outer.mode`) is named
/// by its own path, not by the enum's table; where the reader names the key's own table, its
/// words stand.
#[test]
fn an_unknown_key_in_a_nested_table_is_named_by_its_path() {
    let text = hri_scenarios::PAPER_ADAPTIVE_TOML.replace(
        "[outer.mode.network]\n",
        "[outer.mode.network]\nbogus = 1\n",
    );
    let m = hri_api::chain(&Scenario::from_toml(&text).unwrap_err());
    assert!(
        m.contains("`outer.mode.network.bogus`") && m.contains("expected one of"),
        "{m}"
    );
    let arm = hri_arm::PANDA_ADAPTIVE_TOML.replace("[inner]\n", "[inner]\nstray = true\n");
    let m = hri_api::chain(&Scenario::from_toml(&arm).unwrap_err());
    assert!(m.contains("`stray`") && m.contains("in `inner`"), "{m}");
}

/// What a simulator outside the library needs of a scenario — the plan and the human's force —
/// is what the scenario's own runs use: at every output time of a run, `desired_at` gives the
/// trace's `x_d` and `human_force` of the trace's `x`, `ẋ`, `x_d` gives its `f_H`.
#[test]
fn the_plan_and_the_human_a_simulator_gets_are_the_runs_own() {
    for (s, n) in [
        (
            Scenario::paper(Case::Adaptive)
                .unwrap()
                .with_final_time(2.0)
                .unwrap(),
            2,
        ),
        (
            Scenario::bundled(hri_api::BundledArm::Panda, Case::Adaptive)
                .unwrap()
                .with_final_time(1.0)
                .unwrap(),
            3,
        ),
    ] {
        let run = s.run().unwrap();
        let ch = |name: String| run.trace.column(&name).unwrap();
        let axes = |what: &str| {
            (1..=n)
                .map(|i| ch(format!("{what}{i}")))
                .collect::<Vec<_>>()
        };
        let (t, x, x_dot, x_d, f_h) = (
            ch("t".into()),
            axes("x"),
            axes("x_dot"),
            axes("x_d"),
            axes("f_h"),
        );
        let mut worst = 0.0_f64;
        for k in (0..t.len()).step_by(7) {
            let at = |v: &[Vec<f64>]| v.iter().map(|c| c[k]).collect::<Vec<f64>>();
            let d = s.desired_at(t[k]).unwrap();
            for (a, b) in d.p.iter().zip(at(&x_d)) {
                worst = worst.max((a - b).abs());
            }
            let f = s
                .human_force(t[k], &at(&x), &at(&x_dot), &vec![0.0; n], &at(&x_d))
                .unwrap();
            for (a, b) in f.iter().zip(at(&f_h)) {
                worst = worst.max((a - b).abs() / b.abs().max(1.0));
            }
            assert_eq!((d.v.len(), d.a.len()), (n, n));
        }
        assert!(worst < 1e-12, "{}: {worst:e}", s.name());
        // Bad signals are named.
        let e = s.human_force(0.0, &[0.0; 1], &vec![0.0; n], &vec![0.0; n], &vec![0.0; n]);
        assert!(e.unwrap_err().to_string().contains("x: 1 values"));
        let nan = vec![f64::NAN; n];
        let e = s.human_force(0.0, &vec![0.0; n], &nan, &vec![0.0; n], &vec![0.0; n]);
        assert!(e.unwrap_err().to_string().contains("x_dot[0] = NaN"));
        assert!(s.desired_at(f64::INFINITY).is_err());
        // Finite but absurd: the force would overflow, and says so instead of returning inf.
        let far = vec![1e308; n];
        let e = s.human_force(10.0, &far, &vec![0.0; n], &vec![0.0; n], &vec![-1e308; n]);
        assert!(e.unwrap_err().to_string().contains("f_h"), "{}", s.name());
    }
}

/// The whole tool frame through the boundary: the 6-row Jacobian's linear rows are the 3-row
/// one, its angular rows give the rotation's rate (`Ṙ Rᵀ = [ω]×`, by finite differences), the
/// rotation is one, and `J̇₆q̇` extends `J̇q̇`; wrong lengths are named.
#[test]
fn the_arm_gives_the_tool_frames_pose_and_six_row_jacobian() {
    let mut arm = Arm::bundled("panda").unwrap();
    let n = arm.joints();
    let q: Vec<f64> = (0..n).map(|i| 0.3 - 0.15 * i as f64).collect();
    let qd: Vec<f64> = (0..n).map(|i| 0.2 + 0.05 * i as f64).collect();
    let (mut j3, mut j6) = (vec![0.0; 3 * n], vec![0.0; 6 * n]);
    arm.jacobian(&q, &mut j3).unwrap();
    arm.jacobian6(&q, &mut j6).unwrap();
    assert_eq!(&j6[..3 * n], &j3[..]);
    let rot = |arm: &mut Arm, q: &[f64]| {
        let mut r = [0.0; 9];
        arm.tool_rotation(q, &mut r).unwrap();
        nalgebra::Matrix3::from_row_slice(&r)
    };
    let r = rot(&mut arm, &q);
    assert!(
        (r.transpose() * r - nalgebra::Matrix3::identity())
            .abs()
            .max()
            < 1e-14
    );
    let h = 1e-7;
    let ahead: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + h * b).collect();
    let behind: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - h * b).collect();
    let w = hri_so3::vee(
        &((rot(&mut arm, &ahead) - rot(&mut arm, &behind)) / (2.0 * h) * r.transpose()),
    );
    let omega = nalgebra::DMatrix::from_row_slice(6, n, &j6).rows(3, 3)
        * nalgebra::DVector::from_column_slice(&qd);
    assert!(
        (w - nalgebra::Vector3::new(omega[0], omega[1], omega[2])).norm() < 1e-7,
        "{w} {omega}"
    );
    let (mut b3, mut b6) = ([0.0; 3], [0.0; 6]);
    arm.jacobian_dot_qdot(&q, &qd, &mut b3).unwrap();
    arm.jacobian6_dot_qdot(&q, &qd, &mut b6).unwrap();
    assert_eq!(&b6[..3], &b3[..]);
    assert!(arm.jacobian6(&q, &mut j3).is_err());
    assert!(arm.tool_rotation(&q[..3], &mut [0.0; 9]).is_err());
}

/// A pose task's wrench to joint torques through the boundary's arm (beyond the paper): on the
/// UR5 (no null space) exactly `J₆ᵀw`; on the Panda the posture task's torque beside it, which
/// the operational space does not see (`J̄₆ᵀτ̄ = w`); the wrong output size is a shape error
/// naming the argument.
#[test]
fn a_pose_tasks_wrench_maps_to_joint_torques_by_the_plants_rule() {
    use nalgebra::{DMatrix, DVector};
    let w = [3.0, -2.0, 1.5, 0.4, -0.3, 0.2];
    for (text, n) in [
        (hri_arm::UR5_POSE_ADAPTIVE_TOML, 6),
        (hri_arm::PANDA_POSE_ADAPTIVE_TOML, 7),
    ] {
        let s = Scenario::from_toml(text).unwrap();
        assert_eq!(s.kind(), StudyKind::Pose);
        assert_eq!(s.task_dim(), 6);
        let mut arm = s.arm().unwrap();
        let q = s.start_posture().unwrap().unwrap();
        let qd = vec![0.1; n];
        let (mut torque, mut total, mut force) = (vec![0.0; n], vec![0.0; n], [0.0; 6]);
        let out = JointTorquesOut {
            torque: &mut torque,
            total: &mut total,
            task_force: &mut force,
        };
        arm.joint_torques(&q, &qd, &w, None, 1e-3, out).unwrap();
        let mut j = vec![0.0; 6 * n];
        arm.jacobian6(&q, &mut j).unwrap();
        let j = DMatrix::from_row_slice(6, n, &j);
        let tau = DVector::from_column_slice(&torque);
        let jt_w = j.transpose() * DVector::from_column_slice(&w);
        if n == 6 {
            assert!((&tau - &jt_w).amax() < 1e-12, "{tau} against {jt_w}");
        } else {
            let mut m = vec![0.0; n * n];
            arm.mass_matrix(&q, &mut m).unwrap();
            let m_inv = DMatrix::from_row_slice(n, n, &m).try_inverse().unwrap();
            let lambda = (&j * &m_inv * j.transpose()).try_inverse().unwrap();
            let delivered = lambda * &j * &m_inv * &tau;
            let w = DVector::from_column_slice(&w);
            assert!((&delivered - &w).amax() < 1e-9, "{delivered} against {w}");
            assert!(
                (&tau - &jt_w).amax() > 1e-6,
                "the posture task's torque is there"
            );
        }
    }
    // A wrench with a tool point's task force buffer: the output's size named.
    let mut arm = Arm::bundled("panda").unwrap();
    let (mut torque, mut total, mut force) = ([0.0; 7], [0.0; 7], [0.0; 3]);
    let out = JointTorquesOut {
        torque: &mut torque,
        total: &mut total,
        task_force: &mut force,
    };
    let e = arm
        .joint_torques(&[0.0; 7], &[0.0; 7], &w, None, 1e-3, out)
        .unwrap_err();
    assert!(e.to_string().contains("task_force"), "{e}");
}

/// The boundary's wrist sensor: the tool's weight removed at any orientation, the bias zeroed,
/// a matrix that is no rotation refused with its deviation, the state as flat values.
#[test]
fn the_boundary_s_force_sensor_removes_the_tool_and_keeps_its_state() {
    use hri_api::{ForceSensor, SensingError};
    let mut s = ForceSensor::from_toml(
        "rate_hz = 1000.0\nbias = { kind = \"zero_at\", t_s = 0.0 }\ntool_mass_kg = 0.8\n\
         tool_com_m = [0.0, 0.01, 0.05]\n",
    )
    .unwrap();
    let r0 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    // At rest the sensor reads the tool's weight and an unknown offset: zeroed, zero.
    let mut weight = [0.0; 6];
    let g = nalgebra::Vector3::new(0.0, 0.0, -9.81 * 0.8);
    let tau = nalgebra::Vector3::new(0.0, 0.01, 0.05).cross(&g);
    weight[..3].copy_from_slice(g.as_slice());
    weight[3..].copy_from_slice(tau.as_slice());
    let offset = [0.3, -0.2, 0.1, 0.01, 0.0, 0.02];
    let reading: Vec<f64> = weight.iter().zip(offset).map(|(w, o)| w + o).collect();
    let mut out = [0.0; 6];
    assert!(s.step(0.0, &reading, &r0, &mut out).unwrap());
    assert!(out.iter().all(|v| v.abs() < 1e-12), "{out:?}");
    let saved = s.state();
    // Not a rotation: refused, the state untouched.
    let skew = [1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let e = s.step(0.001, &reading, &skew, &mut out).unwrap_err();
    assert!(matches!(e, SensingError::NotARotation { .. }), "{e:?}");
    assert_eq!(s.state(), saved);
    let e = s.step(0.001, &reading[..5], &r0, &mut out).unwrap_err();
    assert!(e.to_string().contains("reading"), "{e}");
    s.reset();
    s.set_state(&saved).unwrap();
    assert_eq!(s.state(), saved);
    assert!(s.set_state(&saved[..3]).is_err());
    assert!(ForceSensor::from_toml("rate_hz = 1000.0\nbias = { kind = \"zero_at\", t_s = 0.0 }\ntool_mass_kg = 0.0\ntool_com_m = [0.0, 0.0, 0.0]\ncutoff_hz = 700.0\n").is_err());
}

/// The boundary's momentum observer of a bundled arm: a constant external torque at rest is
/// seen as the first-order lag, its wrench through the tool's Jacobian, bad lengths refused.
#[test]
fn the_boundary_s_observer_sees_an_external_torque_at_rest() {
    use hri_api::{ForceObserver, ObserverConfig, TorqueQuadrature};
    let mut arm = Arm::bundled("panda").unwrap();
    let config = ObserverConfig {
        gain_per_s: 50.0,
        pinv_damping_m: 0.0,
        singular_below: 1e-3,
        torque_quadrature: TorqueQuadrature::Held,
    };
    let mut o = ForceObserver::new(&arm, &config).unwrap();
    let q = [0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8];
    let mut g = [0.0; 7];
    arm.gravity(&q, &mut g).unwrap();
    let ext = [1.0, -0.5, 0.4, 0.3, -0.2, 0.1, 0.05];
    let tau: Vec<f64> = g.iter().zip(ext).map(|(g, e)| g - e).collect();
    let (zero, mut r) = ([0.0; 7], [0.0; 7]);
    for k in 0..=200 {
        o.step(k as f64 * 1e-3, &q, &zero, &tau, &mut r).unwrap();
    }
    let lag = 1.0 - (-50.0f64 * 0.2).exp();
    for (ri, e) in r.iter().zip(ext) {
        assert!((ri - e * lag).abs() < 1e-9, "{r:?}");
    }
    let mut w = [0.0; 6];
    assert!(!o.wrench(&q, &r, &mut w).unwrap());
    assert!(w.iter().all(|v| v.is_finite()));
    let mut st = vec![0.0; o.state_len()];
    o.state(&mut st).unwrap();
    assert_eq!(st.len(), 23);
    o.reset();
    o.set_state(&st).unwrap();
    let e = o.step(0.3, &q[..6], &zero, &tau, &mut r).unwrap_err();
    assert!(e.to_string().contains("q: 6 values, expected 7"), "{e}");
    let bad = ObserverConfig {
        gain_per_s: 0.0,
        ..config
    };
    let e = ForceObserver::new(&arm, &bad).unwrap_err();
    assert!(e.to_string().contains("gain_per_s"), "{e}");
}
