//! A user's own arm: any URDF from the scenario file, and its study derived from the file alone.

use hri_arm::{
    ArmScenario, ArmScenarioConfig, ArmStudyOptions, BundledArm, DeriveError, ScenarioError,
    study_of,
};
use hri_arm::{Study, StudyConfig};
use hri_tests::{robot, serial_arm_urdf};
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hri-own-arm-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The generated arm of `n` joints, written into `dir`.
fn written_arm(dir: &Path, n: usize) -> PathBuf {
    let p = dir.join(format!("arm{n}.urdf"));
    std::fs::write(&p, serial_arm_urdf(n)).unwrap();
    p
}

fn bundled_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../crates/hri-urdf/robots/{name}"))
}

fn shortened(mut c: ArmScenarioConfig, t_final_s: f64) -> ArmScenarioConfig {
    c.time.t_final_s = t_final_s;
    c.time.settle_time_s = 0.5 * t_final_s;
    c
}

/// Both cases of a derived study run for `t_final_s` without a fault, the barrier held.
fn runs(d: &hri_arm::DerivedStudy, t_final_s: f64, joints: usize) {
    for c in [&d.fixed, &d.adaptive] {
        let s = ArmScenario::new(shortened(c.clone(), t_final_s)).unwrap();
        assert_eq!(s.joints(), joints);
        let r = s.run();
        assert!(r.completed(), "{}: {:?}", c.name, r.failure);
        assert!(r.metrics.cost_c_n2s.is_finite() && r.metrics.cost_c_n2s > 0.0);
        assert!(
            r.metrics.max_e1_m < c.inner.kappa_e_m,
            "{}: max |e1| {} m against κ_e {} m",
            c.name,
            r.metrics.max_e1_m,
            c.inner.kappa_e_m
        );
    }
}

#[test]
fn every_supported_joint_count_loads_and_runs_a_short_study() {
    let dir = temp_dir("counts");
    for n in hri_arm::MIN_JOINTS..=hri_arm::MAX_JOINTS {
        let d = study_of(&ArmStudyOptions::new(written_arm(&dir, n), "tool"))
            .unwrap_or_else(|e| panic!("{n} joints: {}", hri_config::chain(&e)));
        assert_eq!(d.joints.len(), n);
        assert_eq!(d.fixed.name, format!("test_arm_{n}-fixed"));
        // A posture task exactly where there is a null space.
        assert_eq!(d.adaptive.robot.posture.is_some(), n > 3, "{n} joints");
        runs(&d, 2.0, n);
    }
}

#[test]
fn joint_counts_outside_the_range_are_refused_with_the_count_and_the_range() {
    let dir = temp_dir("outside");
    for n in [1, 2, 8, 9] {
        let e = study_of(&ArmStudyOptions::new(written_arm(&dir, n), "tool")).unwrap_err();
        assert!(
            matches!(&e, DeriveError::JointCount { found, .. } if *found == n),
            "{e:?}"
        );
        let text = e.to_string();
        assert!(text.contains(&format!("{n} movable joints")), "{text}");
        assert!(text.contains("3 to 7"), "{text}");
        assert_eq!(
            e.option(),
            Some(if n < 3 { "end_link" } else { "locked_joints" })
        );
        // The same from a scenario file.
        let mut c = BundledArm::Panda.study()[1].clone();
        c.robot.model = None;
        c.robot.urdf = Some(written_arm(&dir, n));
        c.robot.end_link = Some("tool".into());
        let e = ArmScenario::new(c).unwrap_err();
        let text = hri_config::chain(&e);
        assert!(
            text.contains("robot.end_link") && text.contains(&format!("{n} movable joints")),
            "{text}"
        );
    }
    // An 8-joint arm runs with one joint locked.
    let mut o = ArmStudyOptions::new(written_arm(&dir, 8), "tool");
    o.locked_joints.insert("joint8".into(), 0.3);
    assert_eq!(study_of(&o).unwrap().joints.len(), 7);
}

/// A shipped study with its arm named by its file instead of `model`.
fn from_file(mut c: ArmScenarioConfig) -> ArmScenarioConfig {
    let (file, options) = match c.robot.model.take().unwrap() {
        BundledArm::Panda => ("panda/panda.urdf", hri_urdf::panda_options()),
        BundledArm::Ur5 => ("ur5/ur5_robot.urdf", hri_urdf::ur5_options()),
    };
    c.robot.urdf = Some(bundled_file(file));
    c.robot.end_link = Some(options.end_link);
    if !options.locked_joints.is_empty() {
        c.robot.locked_joints = Some(options.locked_joints);
    }
    c
}

#[test]
fn the_bundled_arms_from_their_files_give_their_studies_bit_for_bit() {
    for arm in [BundledArm::Panda, BundledArm::Ur5] {
        for c in arm.study() {
            let c = shortened(c, 3.0);
            let bundled = ArmScenario::new(c.clone()).unwrap().run();
            let file = ArmScenario::new(from_file(c.clone())).unwrap().run();
            assert!(bundled.completed() && file.completed());
            assert_eq!(bundled.trace, file.trace, "{}", c.name);
            assert_eq!(bundled.metrics, file.metrics, "{}", c.name);
        }
    }
    // The sampled loop with the drives too (the chain with gravity, which they deliver).
    let mut c = shortened(BundledArm::Panda.study()[1].clone(), 1.0);
    c = c
        .with_value(
            "simulation.loop",
            toml::from_str("kind = \"sampled\"\nrate_hz = 1000.0").unwrap(),
        )
        .unwrap();
    c.robot.drive = Some(toml::from_str("torque_nm = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]\ntorque_rate_nm_per_s = [1000.0, 1000.0, 1000.0, 1000.0, 1000.0, 1000.0, 1000.0]").unwrap());
    let bundled = ArmScenario::new(c.clone()).unwrap().run();
    let file = ArmScenario::new(from_file(c)).unwrap().run();
    assert!(bundled.completed());
    assert_eq!(bundled.trace, file.trace);
}

#[test]
fn a_relative_urdf_path_is_taken_from_the_scenario_file() {
    let dir = temp_dir("relative");
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    std::fs::copy(robot("ur10_robot.urdf"), dir.join("robots/ur10.urdf")).unwrap();
    let d = study_of(&ArmStudyOptions::new(robot("ur10_robot.urdf"), "tool0")).unwrap();
    let mut c = d.adaptive.clone();
    c.robot.urdf = Some("robots/ur10.urdf".into());
    std::fs::write(dir.join("ur10.toml"), c.to_toml()).unwrap();
    // Read from elsewhere: the path is the file's, made absolute.
    let read = ArmScenarioConfig::from_file(dir.join("ur10.toml")).unwrap();
    assert_eq!(
        read.robot.urdf.as_deref(),
        Some(
            std::path::absolute(dir.join("robots/ur10.urdf"))
                .unwrap()
                .as_path()
        )
    );
    assert_eq!(ArmScenario::new(read).unwrap().joints(), 6);
    // Parsed from text, it is the working directory's, and a missing file is named.
    let e = ArmScenario::new(ArmScenarioConfig::from_toml(&c.to_toml()).unwrap()).unwrap_err();
    let text = hri_config::chain(&e);
    assert!(
        text.contains("robot.urdf") && text.contains("robots/ur10.urdf"),
        "{text}"
    );
}

#[test]
fn the_derived_study_picks_a_reachable_path_on_each_fixture_arm() {
    let kinova = {
        let mut o = ArmStudyOptions::new(robot("kinova.urdf"), "j2s6s200_end_effector");
        o.start_posture_rad = Some(vec![0.0, 2.9, 1.3, 0.0, 2.0, 0.0]);
        o
    };
    for (o, n) in [
        (ArmStudyOptions::new(robot("ur10_robot.urdf"), "tool0"), 6),
        (kinova, 6),
    ] {
        let d = study_of(&o).unwrap_or_else(|e| panic!("{}", hri_config::chain(&e)));
        let hri_arm::PathConfig::Circle {
            radius_m, centre_m, ..
        } = d.adaptive.desired
        else {
            panic!("a circle")
        };
        let reach = nalgebra::Vector3::from(centre_m).norm();
        assert!(
            radius_m >= 0.02 * reach && radius_m <= 0.25 * reach,
            "{radius_m}"
        );
        // One whole lap and a little more: the path is reached all around.
        runs(&d, 7.0, n);
        // What was chosen is said, field by field.
        for field in [
            "robot.start_posture_rad",
            "desired",
            "inner.kappa_e_m",
            "robot.posture",
        ] {
            assert!(d.choices.iter().any(|c| c.field == field), "{field}");
        }
    }
}

#[test]
fn what_the_derivation_cannot_do_is_a_named_error_with_the_option_to_change() {
    let panda = bundled_file("panda/panda.urdf");
    // A branch not locked: the fingers.
    let e = study_of(&ArmStudyOptions::new(&panda, "panda_hand_tcp")).unwrap_err();
    assert_eq!(e.option(), Some("locked_joints"), "{e:?}");
    let text = hri_config::chain(&e);
    assert!(text.contains("panda_finger_joint"), "{text}");
    // Too few joints for a 3-D task.
    let e = study_of(&ArmStudyOptions::new(&panda, "panda_link2")).unwrap_err();
    assert!(
        matches!(e, DeriveError::JointCount { found: 2, .. }),
        "{e:?}"
    );
    // An unknown end link.
    let e = study_of(&ArmStudyOptions::new(&panda, "no_such_link")).unwrap_err();
    assert_eq!(e.option(), Some("end_link"), "{e:?}");
    // The mid-range posture of the Kinova arm stands straight up: no circle about its tool is
    // reachable; the message says to give a start posture.
    let e = study_of(&ArmStudyOptions::new(
        robot("kinova.urdf"),
        "j2s6s200_end_effector",
    ))
    .unwrap_err();
    assert!(matches!(e, DeriveError::Unreachable { .. }), "{e:?}");
    assert_eq!(e.option(), Some("start_posture_rad"));
    assert!(e.to_string().contains("start_posture_rad"), "{e}");
    // A start posture outside, or near, the limits; or of the wrong length.
    let mut o = ArmStudyOptions::new(&panda, "panda_hand_tcp");
    o.locked_joints = hri_urdf::panda_options().locked_joints;
    for (q, joint) in [
        (vec![0.0, 0.0, 0.0, 0.5, 0.0, 1.8, 0.0], "panda_joint4"),
        (vec![0.0, 0.0, 0.0, -1.5, 0.0, 0.1, 0.0], "panda_joint6"),
    ] {
        o.start_posture_rad = Some(q);
        let e = study_of(&o).unwrap_err();
        assert!(
            matches!(&e, DeriveError::NearLimit { joint: j, .. } if j == joint),
            "{e:?}"
        );
    }
    o.start_posture_rad = Some(vec![0.0; 6]);
    assert!(matches!(
        study_of(&o).unwrap_err(),
        DeriveError::StartLength { found: 6, .. }
    ));
    // A tool offset beyond any robot.
    o.start_posture_rad = None;
    o.tool_offset_m = [0.0, 0.0, 1e6];
    let e = study_of(&o).unwrap_err();
    assert_eq!(e.option(), Some("tool_offset_m"), "{e:?}");
}

#[test]
fn bad_robot_descriptions_in_a_scenario_are_named_errors() {
    let dir = temp_dir("bad");
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/hri-fuzz/regressions/urdf");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&corpus)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    files.push(write(
        "malformed.urdf",
        "<robot name=\"x\"><link name=\"a\"></robot>",
    ));
    files.push(write(
        "massless.urdf",
        &serial_arm_urdf(3).replace("<mass value=\"2.6", "<mass value=\"0.0"),
    ));
    files.push(write("empty.urdf", ""));
    files.push(dir.join("missing.urdf"));
    for f in files {
        let mut c = BundledArm::Panda.study()[1].clone();
        c.robot.model = None;
        c.robot.urdf = Some(f.clone());
        c.robot.end_link = Some("tool".into());
        let e = ArmScenario::new(c).unwrap_err();
        // The corpus also holds arms that load (for the fuzzer to mutate): with the Panda's
        // seven start values they are refused for the start posture's length, by name.
        let loads = study_of(&ArmStudyOptions::new(&f, "tool")).is_ok();
        let text = hri_config::chain(&e);
        if loads {
            assert!(text.contains("robot.start_posture_rad"), "{text}");
            continue;
        }
        assert!(
            matches!(&e, ScenarioError::Description { field, .. } if field.starts_with("robot.")),
            "{}: {e:?}",
            f.display()
        );
        assert!(text.contains(&f.display().to_string()), "{text}");
    }
    // Both names of the arm, or neither; a file without its end link.
    let mut c = BundledArm::Panda.study()[1].clone();
    c.robot.urdf = Some(robot("ur10_robot.urdf"));
    assert!(hri_config::chain(&ArmScenario::new(c.clone()).unwrap_err()).contains("give one"));
    c.robot.model = None;
    assert!(
        hri_config::chain(&ArmScenario::new(c.clone()).unwrap_err()).contains("robot.end_link")
    );
    c.robot.urdf = None;
    assert!(hri_config::chain(&ArmScenario::new(c).unwrap_err()).contains("robot.urdf"));
}

#[test]
fn the_posture_gains_reference_is_the_bundled_pandas_least_inertia() {
    let panda = hri_urdf::panda();
    let m = hri_manipulator::Manipulator::joint_inertia(
        &panda,
        &nalgebra::SVector::from(hri_urdf::PANDA_HOME),
    );
    let least = nalgebra::DMatrix::from_column_slice(7, 7, m.as_slice())
        .symmetric_eigenvalues()
        .min();
    assert!(
        (least - hri_arm::PANDA_LEAST_INERTIA_KG_M2).abs() < 1e-6,
        "{least}"
    );
}

/// An arm whose every joint and tool point sit at the base has no reach: said as such, with
/// the option that gives it one, not as a start posture to change.
#[test]
fn an_arm_without_reach_is_named_as_such() {
    let dir = temp_dir("no-reach");
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
    let mut urdf = String::from("<robot name=\"point\">\n<link name=\"base\"/>\n");
    let mut parent = "base".to_owned();
    for (i, axis) in ["0 0 1", "0 1 0", "1 0 0"].iter().enumerate() {
        let link = format!("l{i}");
        urdf.push_str(&format!(
            "<link name=\"{link}\">{inertial}</link>\n<joint name=\"j{i}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{link}\"/><axis xyz=\"{axis}\"/><limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"1\"/></joint>\n"
        ));
        parent = link;
    }
    urdf.push_str("</robot>\n");
    let path = dir.join("point.urdf");
    std::fs::write(&path, urdf).unwrap();
    let e = study_of(&ArmStudyOptions::new(&path, "l2")).unwrap_err();
    assert!(matches!(e, hri_arm::DeriveError::NoReach { .. }), "{e:?}");
    assert_eq!(e.option(), Some("tool_offset_m"));
    assert!(e.to_string().contains("the arm has no reach"), "{e}");
    // With a tool offset it reaches out.
    let mut options = ArmStudyOptions::new(&path, "l2");
    options.tool_offset_m = [0.3, 0.0, 0.0];
    let e = study_of(&options).err();
    assert!(
        !matches!(e, Some(hri_arm::DeriveError::NoReach { .. })),
        "{e:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The test arm with every length times `f` (inertias times `f²`).
fn scaled_arm(joints: usize, f: f64) -> String {
    let urdf = hri_tests::serial_arm_urdf(joints);
    let scale_attr = |text: &str, key: &str, by: f64| -> String {
        let mut out = String::new();
        let mut rest = text;
        let pat = format!("{key}=\"");
        while let Some(i) = rest.find(&pat) {
            let (head, tail) = rest.split_at(i + pat.len());
            out.push_str(head);
            let end = tail.find('"').unwrap();
            let scaled: Vec<String> = tail[..end]
                .split_whitespace()
                .map(|v| (v.parse::<f64>().unwrap() * by).to_string())
                .collect();
            out.push_str(&scaled.join(" "));
            rest = &tail[end..];
        }
        out.push_str(rest);
        out
    };
    let mut s = scale_attr(&urdf, "xyz", f);
    for k in ["ixx", "iyy", "izz"] {
        s = scale_attr(&s, k, f * f);
    }
    // `xyz` of the axes was scaled with the origins: a direction at any scale is the same axis.
    s
}

/// A millimetre-sized and a kilometre-sized arm derive their study: the IK's damping and
/// tolerance follow the arm's size (said among the choices), not the defaults made for arms of
/// about half a metre.
#[test]
fn arms_far_from_a_metre_derive_their_study() {
    let dir = temp_dir("sizes");
    for f in [0.005, 1000.0] {
        let path = dir.join(format!("arm-{f}.urdf"));
        std::fs::write(&path, scaled_arm(4, f)).unwrap();
        let d =
            study_of(&ArmStudyOptions::new(&path, "tool")).unwrap_or_else(|e| panic!("{f}: {e}"));
        let ik = d.choices.iter().find(|c| c.field == "robot.ik");
        assert!(
            ik.is_some_and(|c| c.why.contains("outside the 0.1-2.5 m")),
            "{f}: {:?}",
            d.choices
        );
        let damping = d.adaptive.robot.ik.damping_m;
        assert!((damping < 0.05) == (f < 1.0), "{f}: damping {damping} m");
    }
    // An arm of ordinary size keeps the defaults.
    let path = dir.join("arm-1.urdf");
    std::fs::write(&path, scaled_arm(4, 1.0)).unwrap();
    let d = study_of(&ArmStudyOptions::new(&path, "tool")).unwrap();
    assert!(d.choices.iter().all(|c| c.field != "robot.ik"));
    assert_eq!(d.adaptive.robot.ik, hri_arm::IkOptions::default());
    std::fs::remove_dir_all(&dir).ok();
}

/// The description's speed and effort limits are watched: a run past them reports every joint
/// that went over (peak, limit, when), or stops at the first with `"stop"`; limits it keeps
/// to are reported as kept.
#[test]
fn the_descriptions_speed_and_effort_limits_are_reported_or_stop_the_run() {
    let dir = temp_dir("limits");
    let clean = serial_arm_urdf(6);
    let with_limits = |effort: &str, velocity: &str| {
        let text = clean.replace(
            "effort=\"100\" velocity=\"2\"",
            &format!("effort=\"{effort}\" velocity=\"{velocity}\""),
        );
        assert_ne!(text, clean);
        let p = dir.join(format!("arm-{effort}-{velocity}.urdf"));
        std::fs::write(&p, text).unwrap();
        let d = study_of(&ArmStudyOptions::new(p, "tool")).unwrap();
        shortened(d.adaptive, 0.3)
    };
    let tight = with_limits("1", "0.01");
    let r = ArmScenario::new(tight.clone()).unwrap().run();
    assert!(r.completed(), "{:?}", r.failure);
    assert_eq!(r.joints.len(), 6);
    for j in &r.joints {
        assert_eq!((j.speed_limit, j.effort_limit), (Some(0.01), Some(1.0)));
        // Flagged exactly when the peak is over, the first time no later than the peak's.
        assert_eq!(j.speed_over_from_s.is_some(), j.peak_speed > 0.01, "{j:?}");
        assert_eq!(j.effort_over_from_s.is_some(), j.peak_effort > 1.0, "{j:?}");
        if let (Some(from), Some(at)) = (j.speed_over_from_s, j.peak_speed_t_s) {
            assert!(from <= at);
        }
    }
    let words = r.limit_excursions();
    assert!(
        words.iter().any(|w| w.contains("joint `joint1`: effort")),
        "{words:?}"
    );
    assert!(words.iter().any(|w| w.contains(": speed")), "{words:?}");
    let summary = serde_json::to_value(hri_arm::RunSummary::from(&r)).unwrap();
    assert_eq!(
        summary["limit_excursions"].as_array().unwrap().len(),
        words.len()
    );
    assert_eq!(summary["joint_limits"].as_array().unwrap().len(), 6);

    // Told to stop: the run stops at the first excursion, named with the attribute.
    let mut stop = tight.clone();
    stop.robot.speed_effort_limits = hri_arm::OverLimit::Stop;
    let s = ArmScenario::new(stop).unwrap().run();
    let f = s.failure.expect("stopped at the first excursion");
    let first = r
        .joints
        .iter()
        .flat_map(|j| [j.speed_over_from_s, j.effort_over_from_s])
        .flatten()
        .fold(f64::INFINITY, f64::min);
    assert_eq!(f.t_s, first, "{}", f.message);
    assert!(
        f.message.contains("velocity=\"0.01\"") || f.message.contains("effort=\"1\""),
        "{}",
        f.message
    );
    assert!(
        f.message.contains("robot.speed_effort_limits"),
        "{}",
        f.message
    );

    // Limits the run keeps to: each joint reported, none over; a stopping run completes.
    let mut roomy = with_limits("1000", "100");
    roomy.robot.speed_effort_limits = hri_arm::OverLimit::Stop;
    let r = ArmScenario::new(roomy).unwrap().run();
    assert!(r.completed(), "{:?}", r.failure);
    assert!(r.joints.iter().all(|j| !j.exceeded() && j.peak_speed > 0.0));
    assert!(r.limit_excursions().is_empty());
}

/// A path that stretches the arm straight (a 3-joint arm whose joints have no limits to stop
/// it first) stops at the singularity with its place — the tool, each joint — and the fields
/// that move the path or the start away from it.
#[test]
fn a_singularity_met_while_running_is_named_with_its_place_and_the_fields_that_avoid_it() {
    let dir = temp_dir("singular");
    let p = dir.join("continuous3.urdf");
    let text = serial_arm_urdf(3).replace("type=\"revolute\"", "type=\"continuous\"");
    std::fs::write(&p, text).unwrap();
    let mut o = ArmStudyOptions::new(&p, "tool");
    o.start_posture_rad = Some(vec![0.0, 0.5, 1.2]);
    let mut c = study_of(&o).unwrap().fixed;
    let hri_arm::PathConfig::Circle {
        centre_m, radius_m, ..
    } = c.desired
    else {
        panic!("a circle")
    };
    // The same start, the circle turned into the radial plane and out of reach.
    let x = nalgebra::Vector3::from(centre_m) + nalgebra::Vector3::new(0.0, radius_m, 0.0);
    let out = x.normalize();
    let r = 0.15;
    let normal = out.cross(&nalgebra::Vector3::y()).normalize();
    c.desired = hri_arm::PathConfig::Circle {
        centre_m: (x + r * out).into(),
        normal: normal.into(),
        in_plane_x: Some((-out).into()),
        radius_m: r,
        angular_rate_rad_s: 1.0,
        phase_rad: 0.0,
    };
    c.inner.kappa_e_m = 0.5;
    let run = ArmScenario::new(shortened(c, 4.0)).unwrap().run();
    let f = run.failure.expect("stretched straight");
    for part in [
        "singular Jacobian",
        "with the tool at x = [",
        "joint3 = ",
        "desired.radius_m",
        "desired.centre_m",
        "robot.start_posture_rad",
    ] {
        assert!(f.message.contains(part), "{part}: {}", f.message);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The pose study of an own arm (`reproduce --urdf ... --pose`, beyond the paper): derived for
/// six and seven joints, its circle the one the whole pose's IK follows with the tool rocking;
/// both cases run with both errors inside their barriers; six joints get no posture task; too
/// few joints, and a start at a singularity of the pose, are named errors with what to change.
#[test]
fn the_pose_study_of_an_own_arm_is_derived_and_runs() {
    use hri_arm::PoseScenario;
    let mut panda = ArmStudyOptions::new(bundled_file("panda/panda.urdf"), "panda_hand_tcp");
    panda.locked_joints = hri_urdf::panda_options().locked_joints;
    panda.pose = true;
    let mut ur5 = ArmStudyOptions::new(bundled_file("ur5/ur5_robot.urdf"), "tool0");
    ur5.pose = true;
    let h = std::f64::consts::FRAC_PI_2;
    ur5.start_posture_rad = Some(vec![0.0, -h, h, -h, -h, 0.0]);
    for (o, joints) in [(&panda, 7), (&ur5, 6)] {
        let d = study_of(o).unwrap_or_else(|e| panic!("{}", hri_config::chain(&e)));
        assert!(d.fixed.name.ends_with("-pose-fixed"), "{}", d.fixed.name);
        assert!(d.adaptive.pose.is_some() && d.fixed.pose.is_some());
        assert_eq!(d.adaptive.robot.posture.is_some(), joints == 7);
        assert!(d.choices.iter().any(|c| c.field == "pose"));
        for c in [&d.fixed, &d.adaptive] {
            let s = PoseScenario::new(shortened(c.clone(), 8.0)).unwrap();
            assert_eq!(s.joints(), joints);
            let r = s.run();
            assert!(r.completed(), "{}: {:?}", c.name, r.failure);
            let o = r.metrics.orientation.unwrap();
            assert!(r.metrics.max_e1_m < c.inner.kappa_e_m, "{:?}", r.metrics);
            assert!(o.max_e1_rad < c.inner.kappa_o_rad.unwrap(), "{o:?}");
        }
    }
    // Five joints are too few for the whole pose: named, with the option to change.
    let dir = temp_dir("pose-five");
    let mut five = ArmStudyOptions::new(written_arm(&dir, 5), "tool");
    five.pose = true;
    let e = study_of(&five).unwrap_err();
    assert!(
        matches!(e, DeriveError::PoseJoints { found: 5, .. }),
        "{e:?}"
    );
    assert_eq!(e.option(), Some("end_link"));
    // The UR5's mid-range posture (every joint at 0) is a singularity of the wrist: no circle
    // is reachable with the tool's orientation; the message says to give a start posture.
    ur5.start_posture_rad = None;
    let e = study_of(&ur5).unwrap_err();
    assert!(matches!(e, DeriveError::Unreachable { .. }), "{e:?}");
    assert_eq!(e.option(), Some("start_posture_rad"));
}
