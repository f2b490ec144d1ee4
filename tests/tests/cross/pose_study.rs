//! The shipped pose study of the Panda (beyond the paper; `hri_arm::PoseScenario`): both
//! scenarios complete with both errors inside their barriers, the adaptive one moves the
//! rotational impedance and the fixed one does not; and what a pose scenario refuses, each
//! error naming its field.

use hri_arm::{
    ArmScenario, ArmScenarioConfig, OrientationPlan, PANDA_ADAPTIVE_TOML, PANDA_POSE_ADAPTIVE_TOML,
    PANDA_POSE_FIXED_TOML, PoseScenario,
};
use hri_arm::{Study, StudyConfig};
use hri_loop::{Metrics, OrientationMetrics, ScenarioRun};

fn config(text: &str) -> ArmScenarioConfig {
    ArmScenarioConfig::from_toml(text).unwrap()
}

/// A pose run's two kinds of figures.
fn kinds(r: &ScenarioRun<6>) -> (Metrics<6>, OrientationMetrics) {
    (
        r.metrics,
        r.metrics
            .orientation
            .expect("a pose run's orientation figures"),
    )
}

/// `∫‖v‖² dt` over the trace's rows `rows` of channel `name`, by the trapezoid rule.
fn trapezoid(r: &ScenarioRun<6>, name: &str, rows: std::ops::Range<usize>) -> f64 {
    let t = r.trace.column("t").unwrap();
    let c: Vec<Vec<f64>> = rows
        .map(|i| r.trace.column(&format!("{name}{i}")).unwrap())
        .collect();
    let sq = |k: usize| c.iter().map(|v| v[k] * v[k]).sum::<f64>();
    (1..t.len())
        .map(|k| 0.5 * (sq(k) + sq(k - 1)) * (t[k] - t[k - 1]))
        .sum()
}

fn short(text: &str, t_final_s: f64) -> ArmScenarioConfig {
    let mut c = config(text);
    c.time.t_final_s = t_final_s;
    c
}

#[test]
fn the_shipped_pose_study_holds_both_barriers_and_adapts_the_rotation() {
    let runs: Vec<_> = [PANDA_POSE_FIXED_TOML, PANDA_POSE_ADAPTIVE_TOML]
        .iter()
        .map(|t| {
            let s = PoseScenario::new(short(t, 20.0)).unwrap();
            assert_eq!(s.joints(), 7);
            let r = s.run();
            assert!(r.completed(), "{}: {:?}", s.name(), r.failure);
            (s, r)
        })
        .collect();
    let mut figures = Vec::new();
    for (s, r) in &runs {
        let (p, o) = kinds(r);
        let kappa_o = s.config().inner.kappa_o_rad.unwrap();
        assert!(
            p.max_e1_m < s.kappa_e_m() && o.max_e1_rad < kappa_o,
            "{}: {p:?}",
            s.name()
        );
        // Each barrier's margin is its own kind's, in its own unit.
        assert!(
            (p.min_barrier_margin_m - (s.kappa_e_m() - p.max_e1_m)).abs() < 1e-3
                && (o.min_barrier_margin_rad - (kappa_o - o.max_e1_rad)).abs() < 1e-3,
            "{}: {p:?}",
            s.name()
        );
        // The start is 0.1 rad off the plan and the plan rocks by ±15°: the orientation is
        // really controlled, and tracked once settled.
        assert!(o.max_e1_rad >= 0.099, "{}: {o:?}", s.name());
        assert!(
            o.max_e1_settled_rad < 0.5 * o.max_e1_rad,
            "{}: {o:?}",
            s.name()
        );
        // The loop's quadratures split the kinds: each C is its own rows' integral (the
        // trapezoid over the trace's samples as the independent check).
        for (name, c, rows) in [
            ("force", p.cost_c_n2s, 1..4),
            ("torque", o.cost_torque_n2m2s, 4..7),
        ] {
            let trap = trapezoid(r, "f_h", rows);
            assert!(
                c > 0.0 && (c - trap).abs() < 1e-3 * trap,
                "{}: C of the {name} {c} against the trace's {trap}",
                s.name()
            );
        }
        eprintln!("{}: {p:?}", s.name());
        figures.push((p.cost_c_n2s, o.cost_torque_n2m2s));
    }
    let b = |r: &hri_loop::ScenarioRun<6>, i: usize| r.trace.column(&format!("b_r{i}")).unwrap();
    for i in 4..=6 {
        let fixed = b(&runs[0].1, i);
        assert!(
            fixed.iter().all(|&v| v == fixed[0]),
            "the fixed B_r{i} moved"
        );
    }
    let moved = (4..=6)
        .map(|i| {
            let a = b(&runs[1].1, i);
            a.iter().fold(0.0f64, |m, &v| m.max((v - a[0]).abs())) / a[0]
        })
        .fold(0.0, f64::max);
    assert!(
        moved > 0.01,
        "the adaptive rotational B_r moved by {moved} at most"
    );
    eprintln!(
        "C adaptive/fixed: force {:.4}, torque {:.4}",
        figures[1].0 / figures[0].0,
        figures[1].1 / figures[0].1
    );
}

fn refused(c: ArmScenarioConfig) -> String {
    match PoseScenario::new(c) {
        Ok(_) => panic!("accepted"),
        Err(e) => hri_config::chain(&e),
    }
}

#[test]
fn a_pose_scenario_refuses_what_it_cannot_honour_naming_the_field() {
    // The arm study refuses [pose], the pose study needs it.
    let e = ArmScenario::new(config(PANDA_POSE_ADAPTIVE_TOML)).unwrap_err();
    assert!(hri_config::chain(&e).contains("`pose`"), "{e}");
    let e = refused(config(PANDA_ADAPTIVE_TOML));
    assert!(e.contains("`pose`") && e.contains("[pose]"), "{e}");
    // A start beyond the orientation's barrier.
    let mut c = config(PANDA_POSE_ADAPTIVE_TOML);
    c.pose.as_mut().unwrap().start_offset_rad = [0.0, 0.6, 0.0];
    let e = refused(c);
    assert!(
        e.contains("pose.start_offset_rad") && e.contains("kappa_o_rad"),
        "{e}"
    );
    // A rocking of a quarter turn.
    let mut c = config(PANDA_POSE_ADAPTIVE_TOML);
    c.pose.as_mut().unwrap().orientation = OrientationPlan::Rock {
        amplitude_rad: 1.6,
        axis: [0.0, 1.0, 0.0],
        rate_rad_s: 1.0,
    };
    assert!(refused(c).contains("pose.orientation.amplitude_rad"));
    let mut c = config(PANDA_POSE_ADAPTIVE_TOML);
    c.pose.as_mut().unwrap().orientation = OrientationPlan::Rock {
        amplitude_rad: 0.2,
        axis: [0.0, 0.0, 0.0],
        rate_rad_s: 1.0,
    };
    assert!(refused(c).contains("pose.orientation.axis"));
    // The inner loop on three axes in a pose scenario: the orientation's bound is the error.
    let mut c = config(PANDA_POSE_ADAPTIVE_TOML);
    for v in [
        &mut c.inner.k1,
        &mut c.inner.ks,
        &mut c.inner.gamma,
        &mut c.inner.sigma,
    ] {
        v.truncate(3);
    }
    assert!(refused(c).contains("inner"));
    // A rotational gain too stiff for the step, named with the largest step that integrates it.
    let mut c = config(PANDA_POSE_ADAPTIVE_TOML);
    c.inner.ks[4] = 200.0;
    let e = refused(c);
    assert!(e.contains("inner.ks[4]") && e.contains("kg·m²"), "{e}");
    // The posture task is required on seven joints.
    let mut c = config(PANDA_POSE_ADAPTIVE_TOML);
    c.robot.posture = None;
    assert!(refused(c).contains("robot.posture"));
    // The person's rotational limb must be passive.
    let mut c = config(PANDA_POSE_ADAPTIVE_TOML);
    c.pose
        .as_mut()
        .unwrap()
        .human
        .stiffness_amplitude_n_m_per_rad = 30.0;
    assert!(refused(c).contains("pose.human"));
}

/// The UR5 has six joints: a pose task has no null space left on it, so a posture task is
/// refused; its shipped pose study (none) holds both barriers, fixed and adaptive.
#[test]
fn the_ur5s_pose_study_runs_without_a_posture_task() {
    let mut c = config(hri_arm::UR5_POSE_ADAPTIVE_TOML);
    c.robot.posture = Some(hri_manipulator::PostureConfig {
        posture_rad: c.robot.start_posture_rad.clone(),
        stiffness_nm_per_rad: 10.0,
        damping_nms_per_rad: 2.0,
    });
    let e = refused(c);
    assert!(
        e.contains("robot.posture") && e.contains("no null space"),
        "{e}"
    );
    let mut figures = Vec::new();
    for text in [
        hri_arm::UR5_POSE_FIXED_TOML,
        hri_arm::UR5_POSE_ADAPTIVE_TOML,
    ] {
        let s = PoseScenario::new(short(text, 20.0)).unwrap();
        assert_eq!(s.joints(), 6);
        let r = s.run();
        assert!(r.completed(), "{}: {:?}", s.name(), r.failure);
        let (p, o) = kinds(&r);
        let kappa_o = s.config().inner.kappa_o_rad.unwrap();
        assert!(
            p.max_e1_m < s.kappa_e_m() && o.max_e1_rad < kappa_o,
            "{}: {p:?}",
            s.name()
        );
        assert!(
            o.max_e1_settled_rad < 0.5 * o.max_e1_rad,
            "{}: {o:?}",
            s.name()
        );
        eprintln!("{}: {p:?}", s.name());
        figures.push((p.cost_c_n2s, o.cost_torque_n2m2s));
    }
    eprintln!(
        "UR5 C adaptive/fixed: force {:.4}, torque {:.4}",
        figures[1].0 / figures[0].0,
        figures[1].1 / figures[0].1
    );
}

/// The pose study's figures do not depend on the integrator: RK4 at 1 ms against DOPRI5 at
/// rtol 1e-8 (the accuracy check of `reproduce`), over 10 s of the adaptive scenario, for the
/// force's and the torque's C, the orientation's error and the rotational B_r at the end.
#[test]
fn the_pose_studys_figures_are_the_integrators_own_to_1e_4() {
    let rk4 = short(PANDA_POSE_ADAPTIVE_TOML, 10.0);
    let mut dopri = rk4.clone();
    dopri.simulation.integrator = hri_loop::IntegratorConfig::Dopri5 {
        rtol: 1e-8,
        atol: 1e-10,
        h_max_s: None,
        max_steps: Some(10_000_000),
    };
    let figures = |c: ArmScenarioConfig| {
        let s = PoseScenario::new(c).unwrap();
        let r = s.run();
        assert!(r.completed(), "{:?}", r.failure);
        let b = (4..=6)
            .map(|i| *r.trace.column(&format!("b_r{i}")).unwrap().last().unwrap())
            .collect::<Vec<_>>();
        (kinds(&r), b)
    };
    let (((ap, ao), ba), ((bp, bo), bb)) = (figures(rk4), figures(dopri));
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    for (name, x, y) in [
        ("C of the force", ap.cost_c_n2s, bp.cost_c_n2s),
        (
            "C of the torque",
            ao.cost_torque_n2m2s,
            bo.cost_torque_n2m2s,
        ),
        ("max ‖e1_o‖", ao.max_e1_rad, bo.max_e1_rad),
        (
            "settled ‖e1_o‖",
            ao.max_e1_settled_rad,
            bo.max_e1_settled_rad,
        ),
    ] {
        eprintln!("{name}: RK4 {x:.6e}, DOPRI5 {y:.6e}, rel {:.2e}", rel(x, y));
        assert!(rel(x, y) < 1e-4, "{name}: RK4 {x} against DOPRI5 {y}");
    }
    for (x, y) in ba.iter().zip(&bb) {
        assert!(rel(*x, *y) < 1e-6, "the rotational B_r: {x} against {y}");
    }
}
