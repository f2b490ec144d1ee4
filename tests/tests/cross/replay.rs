//! The replay (beyond the paper): what `hri_api::replay` draws is the run's, and a run folder
//! replays as the runs in memory do.

use hri_api::replay::{ReplayRun, replay_dir, replay_of, title_of};
use hri_api::{Case, Scenario};
use hri_manipulator::{Manipulator, TwoLinkArm};

fn scenario(case: Case, t_final_s: f64) -> Scenario {
    Scenario::paper(case)
        .unwrap()
        .with_final_time(t_final_s)
        .unwrap()
}

#[test]
fn a_trace_reads_back_bit_for_bit() {
    let run = scenario(Case::Adaptive, 0.3).run().unwrap();
    let mut csv = Vec::new();
    hri_loop::write_trace(&run.trace, &mut csv).unwrap();
    let back = hri_loop::read_trace(&csv[..]).unwrap();
    assert_eq!(back.names(), run.trace.names());
    assert_eq!(back.units(), run.trace.units());
    assert_eq!(back.rows(), run.trace.rows());
    for i in 0..back.rows() {
        let same = back
            .row(i)
            .iter()
            .zip(run.trace.row(i))
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "row {i} differs");
    }
    let bad = String::from_utf8(csv).unwrap().replacen("t [s]", "t", 1);
    let e = hri_loop::read_trace(bad.as_bytes()).unwrap_err();
    assert!(e.to_string().contains("`t`"), "{e}");
}

#[test]
fn the_planar_skeleton_is_the_arms_and_the_adaptive_run_is_drawn_solid() {
    let (f, a) = (scenario(Case::Fixed, 0.5), scenario(Case::Adaptive, 0.5));
    let (rf, ra) = (f.run().unwrap(), a.run().unwrap());
    let runs = [
        ReplayRun::new(&f, &rf.trace, rf.failure.as_ref()),
        ReplayRun::new(&a, &ra.trace, ra.failure.as_ref()),
    ];
    let r = replay_of("paper", &runs).unwrap();
    assert!(r.planar);
    assert_eq!(r.kappa_e_m, Some(1.0));
    let roles: Vec<_> = r.cases.iter().map(|c| c.role).collect();
    assert_eq!(
        roles,
        [
            Some(hri_api::replay::Role::Ghost),
            Some(hri_api::replay::Role::Primary)
        ]
    );
    let c = &r.cases[1];
    let arm = TwoLinkArm::new(a.planar_config().unwrap().robot.arm).unwrap();
    let (q1, q2) = (
        ra.trace.column("q1").unwrap(),
        ra.trace.column("q2").unwrap(),
    );
    for i in [0, 17, c.t_s.len() - 1] {
        let q = nalgebra::Vector2::new(q1[i], q2[i]);
        let tip = arm.forward_kinematics(&q);
        let sk = &c.skeleton_m[i];
        assert_eq!(sk.len(), 3);
        assert_eq!(sk[0], [0.0; 3]);
        // The tip from the joint positions is the trace's tool point.
        assert!((sk[2][0] - tip[0]).abs() < 1e-12 && (sk[2][1] - tip[1]).abs() < 1e-12);
        let e = arm.elbow_position(&q);
        assert_eq!(sk[1], [e[0], e[1], 0.0]);
    }
    assert_eq!(c.b_r.len(), 2);
    assert!(c.tool_rotation.is_none() && c.torque_nm.is_none());
    assert!(
        r.header.iter().any(|(k, v)| k == "κ_e" && v == "1.0 m"),
        "{:?}",
        r.header
    );
}

#[test]
fn the_arms_skeleton_ends_at_its_tool_and_a_pose_run_carries_its_frame() {
    let s = Scenario::bundled_pose(hri_api::BundledArm::Panda, Case::Adaptive)
        .unwrap()
        .with_final_time(0.2)
        .unwrap();
    let run = s.run().unwrap();
    let r = replay_of("pose", &[ReplayRun::new(&s, &run.trace, None)]).unwrap();
    let c = &r.cases[0];
    assert_eq!(c.skeleton_m[0].len(), 7 + 2, "base, seven joints, tool");
    let rot = c.tool_rotation.as_ref().unwrap();
    for i in 0..c.t_s.len() {
        let sk = &c.skeleton_m[i];
        let d: f64 = (0..3)
            .map(|k| (sk[8][k] - c.x_m[i][k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(d < 1e-9, "row {i}: the skeleton's tool is {d} m from x");
        // A rotation: orthonormal rows.
        let m = rot[i];
        let dot = |a: usize, b: usize| (0..3).map(|k| m[3 * a + k] * m[3 * b + k]).sum::<f64>();
        assert!((dot(0, 0) - 1.0).abs() < 1e-9 && dot(0, 1).abs() < 1e-9);
    }
    assert_eq!(c.b_r_rotational.len(), 3);
    assert!(c.torque_nm.is_some());
}

#[test]
fn a_run_folder_replays_as_the_runs_in_memory_and_a_missing_trace_is_named() {
    let dir = std::env::temp_dir().join(format!("hri-replay-dir-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (f, a) = (scenario(Case::Fixed, 0.4), scenario(Case::Adaptive, 0.4));
    let (rf, ra) = (f.run().unwrap(), a.run().unwrap());
    for (s, r) in [(&f, &rf), (&a, &ra)] {
        let mut csv = Vec::new();
        hri_loop::write_trace(&r.trace, &mut csv).unwrap();
        std::fs::write(dir.join(format!("{}.csv", s.name())), csv).unwrap();
    }
    let config = |s: &Scenario| serde_json::to_value(s.planar_config().unwrap()).unwrap();
    let summary = serde_json::json!({
        "runs": [{ "name": f.name(), "failure": null }, { "name": a.name(), "failure": null }],
        "scenarios": [config(&f), config(&a)],
    });
    std::fs::write(dir.join("summary.json"), summary.to_string()).unwrap();
    let from_dir = replay_dir(&dir).unwrap();
    let runs = [
        ReplayRun::new(&f, &rf.trace, None),
        ReplayRun::new(&a, &ra.trace, None),
    ];
    let in_memory = replay_of("paper", &runs).unwrap();
    assert_eq!(from_dir, in_memory);
    assert_eq!(title_of(&["paper-fixed", "paper-adaptive"]), "paper");
    assert_eq!(title_of(&["a", "b"]), "a, b");
    std::fs::remove_file(dir.join(format!("{}.csv", a.name()))).unwrap();
    let e = replay_dir(&dir).unwrap_err().to_string();
    assert!(
        e.contains("paper-adaptive.csv") && e.contains("paper-adaptive.incomplete.csv"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
    let e = replay_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("summary.json"), "{e}");
}

#[test]
fn an_own_arms_visual_primitives_ride_on_its_bodies() {
    use hri_api::replay::Shape;
    let dir = std::env::temp_dir().join(format!("hri-replay-solids-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("arm4.urdf");
    std::fs::write(&urdf, hri_tests::serial_arm_urdf_with_visuals(4)).unwrap();
    let d = hri_arm::study_of(&hri_arm::ArmStudyOptions::new(urdf, "tool")).unwrap();
    let mut c = d.adaptive.clone();
    c.time.t_final_s = 0.3;
    c.time.settle_time_s = 0.15;
    let s = Scenario::from_toml_in(&hri_arm::StudyConfig::to_toml(&c), &dir).unwrap();
    let run = s.run().unwrap();
    let r = replay_of("own arm", &[ReplayRun::new(&s, &run.trace, None)]).unwrap();
    let case = &r.cases[0];
    // The base's box, a cylinder per link and the tool's sphere; the tool's mesh is named.
    let frames: Vec<usize> = case.solids.iter().map(|x| x.frame).collect();
    assert_eq!(frames, [0, 1, 2, 3, 4, 4]);
    assert!(matches!(case.solids[0].shape, Shape::Box { .. }));
    assert!(matches!(case.solids[5].shape, Shape::Sphere { radius_m } if radius_m == 0.03));
    assert_eq!(case.solids[2].rgba, Some([0.9, 0.45, 0.1, 1.0]));
    assert_eq!(
        case.solids[1].rgba,
        Some([0.6, 0.62, 0.66, 1.0]),
        "steel, by name"
    );
    let visuals = r.header.iter().find(|(k, _)| k == "visuals").unwrap();
    assert!(
        visuals.1.contains("6 primitives") && visuals.1.contains("1 links"),
        "{visuals:?}"
    );
    // The sphere, on the last body 0.05 m along its z, sits at the tool point at every row:
    // the body's rotation and position carry it there.
    let rot = case.body_rotations.as_ref().unwrap();
    let t = case.solids[5].translation_m;
    for i in 0..case.t_s.len() {
        let [w, x, y, z] = rot[i][3];
        let (v, u) = (t, [x, y, z]);
        // v' = v + 2w (u × v) + 2 u × (u × v)
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let uv = cross(u, v);
        let uuv = cross(u, uv);
        let p: Vec<f64> = (0..3)
            .map(|k| case.skeleton_m[i][4][k] + v[k] + 2.0 * (w * uv[k] + uuv[k]))
            .collect();
        let d: f64 = (0..3)
            .map(|k| (p[k] - case.x_m[i][k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(d < 1e-9, "row {i}: the tool's sphere is {d} m from x");
    }
    let html = r.to_html().unwrap();
    assert!(html.contains("\"kind\":\"cylinder\""));
    std::fs::remove_dir_all(&dir).ok();
}
