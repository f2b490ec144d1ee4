//! Bad robot descriptions give named errors (the link or joint, and the value), never a panic.

use hri_manipulator::SerialChain;
use hri_urdf::{ChainError, ChainOptions, FromUrdf, PANDA_URDF};
use proptest::prelude::*;

const GOOD_INERTIAL: &str = r#"<inertial><origin xyz="0.1 0 0"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>"#;

/// A two-joint arm whose parts a test replaces: `{L1}`, `{L2}` the links' inertials, `{J1}`,
/// `{J2}` the joints' types, `{AXIS}` joint 2's axis, `{EXTRA}` more elements.
const TEMPLATE: &str = r#"<robot name="arm">
  <link name="base"/>
  <link name="link1">{L1}</link>
  <link name="link2">{L2}</link>
  <link name="tip"/>
  <joint name="j1" type="{J1}"><parent link="base"/><child link="link1"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="j2" type="{J2}"><parent link="link1"/><child link="link2"/>
    <origin xyz="{ORIGIN}" rpy="0 0 0"/>
    <axis xyz="{AXIS}"/><limit lower="{LOWER}" upper="2" effort="10" velocity="1"/></joint>
  <joint name="tool" type="fixed"><parent link="link2"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
  {EXTRA}
</robot>"#;

struct Arm {
    l1: String,
    l2: String,
    j1: &'static str,
    j2: &'static str,
    axis: &'static str,
    origin: &'static str,
    lower: &'static str,
    extra: String,
}

impl Default for Arm {
    fn default() -> Self {
        Self {
            l1: GOOD_INERTIAL.into(),
            l2: GOOD_INERTIAL.into(),
            j1: "revolute",
            j2: "revolute",
            axis: "0 1 0",
            origin: "1 0 0",
            lower: "-2",
            extra: String::new(),
        }
    }
}

impl Arm {
    fn urdf(&self) -> String {
        TEMPLATE
            .replace("{L1}", &self.l1)
            .replace("{L2}", &self.l2)
            .replace("{J1}", self.j1)
            .replace("{J2}", self.j2)
            .replace("{AXIS}", self.axis)
            .replace("{ORIGIN}", self.origin)
            .replace("{LOWER}", self.lower)
            .replace("{EXTRA}", &self.extra)
    }

    fn load(&self) -> Result<SerialChain<2>, ChainError> {
        SerialChain::<2>::from_urdf_str(&self.urdf(), &ChainOptions::to_link("tip"))
    }
}

fn inertial(mass: &str, tensor: [&str; 6]) -> String {
    format!(
        r#"<inertial><mass value="{mass}"/><inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial>"#,
        tensor[0], tensor[1], tensor[2], tensor[3], tensor[4], tensor[5]
    )
}

fn message(e: &ChainError) -> String {
    e.to_string()
}

#[test]
fn the_template_loads() {
    let arm = Arm::default().load().unwrap();
    assert_eq!(arm.joints()[1].name, "j2");
    assert!((arm.total_mass() - 3.0).abs() < 1e-15);
}

#[test]
fn malformed_xml_is_a_parse_error_with_its_source() {
    let e = SerialChain::<2>::from_urdf_str(
        "<robot name='x'><link name=",
        &ChainOptions::to_link("tip"),
    )
    .unwrap_err();
    assert!(matches!(e, ChainError::Urdf(_)), "{e:?}");
    assert!(std::error::Error::source(&e).is_some());
}

#[test]
fn a_moving_link_without_inertial_is_named() {
    let e = Arm {
        l2: String::new(),
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        matches!(&e, ChainError::NoInertia { link, joint } if link == "link2" && joint == "j2"),
        "{e:?}"
    );
    assert!(message(&e).contains("link2") && message(&e).contains("j2"));
}

#[test]
fn masses_and_tensors_that_no_body_has_are_refused() {
    let cases: [(String, &str); 5] = [
        (
            inertial("0", ["0.01", "0", "0", "0.01", "0", "0.01"]),
            "Mass",
        ),
        (
            inertial("-1", ["0.01", "0", "0", "0.01", "0", "0.01"]),
            "Mass",
        ),
        (
            inertial("nan", ["0.01", "0", "0", "0.01", "0", "0.01"]),
            "Mass",
        ),
        (
            inertial("1", ["0.01", "0.02", "0", "0.01", "0", "0.01"]),
            "NotPositiveDefinite",
        ),
        (
            inertial("1", ["0.01", "0", "0", "0.01", "0", "0.05"]),
            "Triangle",
        ),
    ];
    for (l2, kind) in cases {
        let e = Arm {
            l2: l2.clone(),
            ..Arm::default()
        }
        .load()
        .unwrap_err();
        let got = format!("{e:?}");
        assert!(got.starts_with(kind), "{l2}: {got}");
        assert!(message(&e).contains("link2"), "{e}");
    }
}

#[test]
fn a_graph_that_is_not_one_chain_is_refused() {
    // A second parent for link2.
    let e = Arm {
        extra:
            r#"<joint name="again" type="fixed"><parent link="base"/><child link="link2"/></joint>"#
                .into(),
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        matches!(&e, ChainError::TwoParents { link, .. } if link == "link2"),
        "{e:?}"
    );
    // A second root.
    let e = Arm {
        extra: r#"<link name="stray"/>"#.into(),
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        matches!(&e, ChainError::Roots { roots } if roots.len() == 2),
        "{e:?}"
    );
    assert!(message(&e).contains("stray"));
    // A movable branch off the chain.
    let e = Arm {
        extra: format!(
            r#"<link name="finger">{GOOD_INERTIAL}</link>
            <joint name="grip" type="prismatic"><parent link="link2"/><child link="finger"/>
              <axis xyz="1 0 0"/><limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>"#
        ),
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        matches!(&e, ChainError::OffChain { joint, .. } if joint == "grip"),
        "{e:?}"
    );
    // A joint naming a link that is not there.
    let e = Arm {
        extra: r#"<joint name="ghost" type="fixed"><parent link="nowhere"/><child link="tip"/></joint>"#.into(),
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        matches!(&e, ChainError::UnknownLink { joint, link, .. } if joint == "ghost" && link == "nowhere"),
        "{e:?}"
    );
}

#[test]
fn a_locked_branch_is_folded_in_and_a_locked_value_outside_its_limits_is_refused() {
    let extra = format!(
        r#"<link name="finger">{GOOD_INERTIAL}</link>
        <joint name="grip" type="prismatic"><parent link="link2"/><child link="finger"/>
          <axis xyz="1 0 0"/><limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>"#
    );
    let urdf = Arm {
        extra,
        ..Arm::default()
    }
    .urdf();
    let mut options = ChainOptions::to_link("tip");
    options.locked_joints.insert("grip".into(), 0.05);
    let arm = SerialChain::<2>::from_urdf_str(&urdf, &options).unwrap();
    assert!((arm.body_mass(1) - 3.0).abs() < 1e-15);
    options.locked_joints.insert("grip".into(), 0.5);
    let e = SerialChain::<2>::from_urdf_str(&urdf, &options).unwrap_err();
    assert!(
        matches!(&e, ChainError::LockedOutOfRange { joint, value, .. } if joint == "grip" && *value == 0.5),
        "{e:?}"
    );
    options.locked_joints.clear();
    options.locked_joints.insert("nope".into(), 0.0);
    let e = SerialChain::<2>::from_urdf_str(&urdf, &options).unwrap_err();
    assert!(
        matches!(&e, ChainError::Unknown { name, .. } if name == "nope"),
        "{e:?}"
    );
}

#[test]
fn joints_the_chain_cannot_hold_are_named() {
    for (kind, expected) in [
        ("floating", "floating"),
        ("planar", "planar"),
        ("spherical", "spherical"),
    ] {
        let e = Arm {
            j2: kind,
            ..Arm::default()
        }
        .load()
        .unwrap_err();
        assert!(
            matches!(&e, ChainError::Unsupported { joint, kind, .. } if joint == "j2" && kind == expected),
            "{e:?}"
        );
        // Such a joint cannot be locked either, and its message says so.
        let e = Arm {
            j2: kind,
            ..Arm::default()
        }
        .urdf();
        let mut options = ChainOptions::to_link("tip");
        options.locked_joints.insert("j2".into(), 0.0);
        let e = SerialChain::<1>::from_urdf_str(&e, &options).unwrap_err();
        assert!(e.to_string().contains("cannot be locked"), "{e}");
    }
    // A type URDF does not have.
    let e = Arm {
        j2: "hinge",
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        message(&e).contains("hinge")
            || format!("{:?}", std::error::Error::source(&e)).contains("hinge"),
        "{e}"
    );
}

#[test]
fn a_zero_axis_a_bad_origin_and_bad_limits_are_named() {
    let e = Arm {
        axis: "0 0 0",
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        matches!(&e, ChainError::Axis { joint, .. } if joint == "j2"),
        "{e:?}"
    );
    let e = Arm {
        origin: "1 nan 0",
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        matches!(&e, ChainError::Origin { name, field: "xyz", .. } if name == "j2"),
        "{e:?}"
    );
    let e = Arm {
        lower: "3",
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        matches!(&e, ChainError::Limit { joint, field: "upper", .. } if joint == "j2"),
        "{e:?}"
    );
}

/// Every number the description gives reads whole, with exactly its count: junk in a list, a
/// unit after a number or one number too many is refused naming the link or joint, the element,
/// the attribute and the token, never dropped (the arm would run with other numbers than the
/// file's, its C bit-identical to the clean arm's).
#[test]
fn junk_in_a_number_is_named_never_dropped() {
    let refused = |arm: Arm| match arm.load() {
        Err(e @ ChainError::Number(_)) => e.to_string(),
        other => panic!("expected a number error, got {other:?}"),
    };
    let e = refused(Arm {
        origin: "0.0 abc 0.0 0.4",
        ..Arm::default()
    });
    assert!(
        e.contains("joint `j2`")
            && e.contains("<origin xyz=")
            && e.contains("`abc` is not a number"),
        "{e}"
    );
    let e = refused(Arm {
        origin: "0.0 0.3m 0.0",
        ..Arm::default()
    });
    assert!(e.contains("`0.3m` is not a number"), "{e}");
    let e = refused(Arm {
        origin: "0 0 0 0.4",
        ..Arm::default()
    });
    assert!(e.contains("expected 3 numbers, found 4"), "{e}");
    let e = refused(Arm {
        axis: "1 y 0 0",
        ..Arm::default()
    });
    assert!(e.contains("<axis xyz=") && e.contains("`y`"), "{e}");
    let e = refused(Arm {
        l1: GOOD_INERTIAL.replace(r#"<mass value="1.5"/>"#, r#"<mass value="2.6kg"/>"#),
        ..Arm::default()
    });
    assert!(
        e.contains("link `link1`") && e.contains("<mass value=\"2.6kg\">"),
        "{e}"
    );
    // Variations: an rpy with a word in it, a tensor entry of two numbers, a colour of three
    // channels in a top-level material, a limit with a unit.
    let e = refused(Arm {
        extra: r#"<joint name="j3" type="fixed"><parent link="tip"/><child link="cap"/>
            <origin xyz="0 0 0" rpy="0 0 deg 0"/></joint><link name="cap"/>"#
            .into(),
        ..Arm::default()
    });
    assert!(
        e.contains("joint `j3`") && e.contains("rpy") && e.contains("`deg`"),
        "{e}"
    );
    let e = refused(Arm {
        l2: inertial("1", ["0.01 0", "0", "0", "0.02", "0", "0.02"]),
        ..Arm::default()
    });
    assert!(
        e.contains("link `link2`") && e.contains("ixx") && e.contains("found 2"),
        "{e}"
    );
    let e = refused(Arm {
        extra: r#"<material name="steel"><color rgba="0.5 0.5 0.5"/></material>"#.into(),
        ..Arm::default()
    });
    assert!(
        e.contains("material `steel`") && e.contains("expected 4 numbers, found 3"),
        "{e}"
    );
    let e = refused(Arm {
        lower: "-2rad",
        ..Arm::default()
    });
    assert!(e.contains("<limit lower=\"-2rad\">"), "{e}");
}

/// Locking what cannot be locked says why: a fixed joint (it has no position), a `<mimic>`
/// joint against its rule or without the joint it follows; a pair that keeps the rule loads.
#[test]
fn locked_joints_keep_the_description_s_rules() {
    let fingers = format!(
        r#"<link name="finger1">{GOOD_INERTIAL}</link><link name="finger2">{GOOD_INERTIAL}</link>
        <joint name="f1" type="revolute"><parent link="link2"/><child link="finger1"/>
          <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="f2" type="revolute"><parent link="link2"/><child link="finger2"/>
          <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
          <mimic joint="f1" multiplier="-1" offset="0.1"/></joint>"#
    );
    let urdf = Arm {
        extra: fingers,
        ..Arm::default()
    }
    .urdf();
    let load = |locked: &[(&str, f64)]| {
        let mut options = ChainOptions::to_link("tip");
        for (j, v) in locked {
            options.locked_joints.insert((*j).into(), *v);
        }
        SerialChain::<2>::from_urdf_str(&urdf, &options)
    };
    assert!(load(&[("f1", 0.5), ("f2", -0.4)]).is_ok());
    let e = load(&[("f1", 0.5), ("f2", 0.3)]).unwrap_err();
    assert!(matches!(e, ChainError::MimicRule { .. }), "{e:?}");
    assert!(e.to_string().contains("the rule gives -0.4"), "{e}");
    // Its leader free: it must be locked too (the branch's rule or the mimic's names it).
    let e = load(&[("f2", 0.3)]).unwrap_err();
    assert!(
        e.to_string().contains("`f1`") && e.to_string().contains("lock it"),
        "{e}"
    );
    let e = load(&[("f1", 0.5), ("f2", -0.4), ("tool", 0.0)]).unwrap_err();
    assert!(matches!(e, ChainError::LockedFixed { .. }), "{e:?}");
    assert!(e.to_string().contains("no position to lock"), "{e}");
}

/// A description that still holds xacro is named as such, with what to run.
#[test]
fn unexpanded_xacro_says_to_run_xacro() {
    for extra in [
        r#"<xacro:property xmlns:xacro="http://www.ros.org/wiki/xacro" name="l" value="1"/>"#,
        r#"<link name="cap"><visual><geometry><box size="${l} 1 1"/></geometry></visual></link>"#,
    ] {
        let e = Arm {
            extra: extra.into(),
            ..Arm::default()
        }
        .load()
        .unwrap_err();
        assert!(matches!(e, ChainError::Xacro { .. }), "{e:?}");
        assert!(
            e.to_string()
                .contains("xacro robot.urdf.xacro > robot.urdf"),
            "{e}"
        );
    }
}

/// An axis is a direction at any scale: `0 1e200 0` and `0 1e-300 0` are the axis `0 1 0`, so the
/// chain is the same chain (its dynamics bit for bit).
#[test]
fn an_axis_of_any_scale_is_its_direction() {
    let want = Arm::default().load().unwrap();
    let q = nalgebra::Vector2::new(0.3, -0.7);
    let m = |c: &SerialChain<2>| hri_manipulator::Manipulator::joint_inertia(c, &q);
    for axis in [
        "0 1e200 0",
        "0 1e-300 0",
        "0 1.7976931348623157e308 0",
        "0 3 0",
    ] {
        let c = Arm {
            axis,
            ..Arm::default()
        }
        .load()
        .unwrap_or_else(|e| panic!("{axis}: {e}"));
        assert_eq!(m(&c), m(&want), "{axis}");
    }
    // A tilted axis at a huge scale is the same tilted axis.
    let tilted = |axis| {
        m(&Arm {
            axis,
            ..Arm::default()
        }
        .load()
        .unwrap())
    };
    assert!((tilted("0 1e250 1e250") - tilted("0 1 1")).norm() < 1e-15);
}

#[test]
fn the_wrong_joint_count_and_an_unknown_tool_frame_are_named() {
    let urdf = Arm::default().urdf();
    let e = SerialChain::<3>::from_urdf_str(&urdf, &ChainOptions::to_link("tip")).unwrap_err();
    assert!(
        matches!(
            &e,
            ChainError::JointCount {
                expected: 3,
                found: 2,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(message(&e).contains("j1") && message(&e).contains("j2"));
    let e = SerialChain::<2>::from_urdf_str(&urdf, &ChainOptions::to_link("hand")).unwrap_err();
    assert!(
        matches!(&e, ChainError::Unknown { what: "end link", name } if name == "hand"),
        "{e:?}"
    );
    let mut options = ChainOptions::to_link("tip");
    options.gravity_m_s2[2] = f64::NAN;
    let e = SerialChain::<2>::from_urdf_str(&urdf, &options).unwrap_err();
    assert!(message(&e).contains("gravity_m_s2[2]"), "{e}");
    let e = SerialChain::<2>::from_urdf_file("/no/such/robot.urdf", &options).unwrap_err();
    assert!(matches!(e, ChainError::Read { .. }), "{e:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Cut or corrupt the Panda's description anywhere: an error or a chain, never a panic.
    #[test]
    fn a_damaged_description_never_panics(cut in 0..PANDA_URDF.len(), at in 0..PANDA_URDF.len(), byte in 0u8..128) {
        let options = hri_urdf::panda_options();
        let mut cut = cut;
        while !PANDA_URDF.is_char_boundary(cut) {
            cut -= 1;
        }
        let cut_text = &PANDA_URDF[..cut];
        let _ = SerialChain::<7>::from_urdf_str(cut_text, &options);
        let mut bytes = PANDA_URDF.as_bytes().to_vec();
        bytes[at] = byte;
        if let Ok(text) = String::from_utf8(bytes) {
            let _ = SerialChain::<7>::from_urdf_str(&text, &options);
        }
    }

    /// Any numbers in an inertial: an error naming the link, or a valid body.
    #[test]
    fn any_inertial_numbers_are_accepted_or_named(
        m in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), -1.0..5.0f64],
        t in prop::array::uniform6(-0.05..0.05f64),
    ) {
        let tensor = t.map(|v| v.to_string());
        let l2 = inertial(&m.to_string(), [&tensor[0], &tensor[1], &tensor[2], &tensor[3], &tensor[4], &tensor[5]]);
        match (Arm { l2, ..Arm::default() }).load() {
            Ok(arm) => prop_assert!(arm.body_mass(1) > 0.0),
            Err(e) => prop_assert!(e.to_string().contains("link2"), "{}", e),
        }
    }
}

#[test]
fn magnitudes_no_robot_has_are_refused() {
    let e = Arm {
        origin: "2000 0 0",
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        matches!(&e, ChainError::Origin { name, .. } if name == "j2"),
        "{e:?}"
    );
    let e = Arm {
        l2: inertial("1e7", ["1", "0", "0", "1", "0", "1"]),
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        matches!(&e, ChainError::Mass { link, .. } if link == "link2"),
        "{e:?}"
    );
    // A subnormal mass (and one below a microgram) is the mass's fault, named with its bound,
    // not a singular inertia at the first step of a run.
    for tiny in ["1e-310", "1e-12"] {
        let e = Arm {
            l2: inertial(tiny, ["1e-312", "0", "0", "1e-312", "0", "1e-312"]),
            ..Arm::default()
        }
        .load()
        .unwrap_err();
        assert!(
            matches!(&e, ChainError::Mass { link, .. } if link == "link2"),
            "{e:?}"
        );
        assert!(e.to_string().contains("at least 1e-9"), "{e}");
    }
    let e = Arm {
        l2: inertial("1", ["1e10", "0", "0", "1e10", "0", "1e10"]),
        ..Arm::default()
    }
    .load()
    .unwrap_err();
    assert!(
        matches!(&e, ChainError::NotPositiveDefinite { .. }),
        "{e:?}"
    );
    let mut options = ChainOptions::to_link("tip");
    options.tool_offset_m = [0.0, 2e3, 0.0];
    let e = SerialChain::<2>::from_urdf_str(&Arm::default().urdf(), &options).unwrap_err();
    assert!(
        e.to_string().contains("tool_offset_m[1]") && e.to_string().contains("1000"),
        "{e}"
    );
}

#[test]
fn visual_primitives_are_placed_on_their_bodies_and_bad_ones_are_named() {
    use hri_urdf::{Description, Primitive};
    let visual = |geometry: &str, material: &str| {
        format!(
            r#"<visual><origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/><geometry>{geometry}</geometry>{material}</visual>"#
        )
    };
    let arm = |geometry: &str, material: &str| Arm {
        l2: format!("{GOOD_INERTIAL}{}", visual(geometry, material)),
        extra: r#"<material name="blue"><color rgba="0 0 1 0.5"/></material>"#.into(),
        ..Arm::default()
    };
    let options = ChainOptions::to_link("tip");
    let good = arm(
        r#"<cylinder radius="0.05" length="0.5"/>"#,
        r#"<material name="blue"/>"#,
    );
    let v = Description::parse(&good.urdf())
        .unwrap()
        .visuals(&options)
        .unwrap();
    assert_eq!(v.shapes.len(), 1);
    assert!(v.meshes.is_empty());
    let s = &v.shapes[0];
    assert_eq!((s.link.as_str(), s.body), ("link2", Some(1)));
    assert_eq!(
        s.shape,
        Primitive::Cylinder {
            radius_m: 0.05,
            length_m: 0.5
        }
    );
    // The robot-level material's colour, the visual's origin in the body's frame.
    assert_eq!(s.rgba, Some([0.0, 0.0, 1.0, 0.5]));
    assert!((s.placement.translation.x - 0.25).abs() < 1e-15);
    assert!(
        (s.placement.rotation[(0, 2)] - 1.0).abs() < 1e-12,
        "its z along the body's x"
    );
    // A visual on a link fixed to a body is on that body, through the fixed joint.
    let tip = Arm {
        extra: r#"<link name="cap"><visual><geometry><sphere radius="0.1"/></geometry></visual></link>
          <joint name="cap_joint" type="fixed"><parent link="tip"/><child link="cap"/><origin xyz="0 0 0.2"/></joint>"#
            .into(),
        ..Arm::default()
    };
    let v = Description::parse(&tip.urdf())
        .unwrap()
        .visuals(&options)
        .unwrap();
    assert_eq!(v.shapes[0].body, Some(1));
    let t = v.shapes[0].placement.translation;
    assert!(
        (t - nalgebra::Vector3::new(0.5, 0.0, 0.2)).norm() < 1e-15,
        "{t}"
    );
    assert_eq!(v.shapes[0].rgba, None);
    // A mesh is named, not read.
    let mesh = arm(r#"<mesh filename="package://a.stl"/>"#, "");
    let v = Description::parse(&mesh.urdf())
        .unwrap()
        .visuals(&options)
        .unwrap();
    assert!(v.shapes.is_empty());
    assert_eq!(v.meshes, ["link2"]);
    for (geometry, material, field) in [
        (r#"<box size="0.1 0 0.1"/>"#, "", "box size y"),
        (r#"<sphere radius="-1"/>"#, "", "sphere radius"),
        (
            r#"<cylinder radius="0.1" length="1e9"/>"#,
            "",
            "cylinder length",
        ),
        (
            r#"<sphere radius="0.1"/>"#,
            r#"<material name="x"><color rgba="0 0 2 1"/></material>"#,
            "material rgba",
        ),
    ] {
        let e = Description::parse(&arm(geometry, material).urdf())
            .unwrap()
            .visuals(&options)
            .unwrap_err();
        let m = message(&e);
        assert!(
            matches!(&e, ChainError::Visual { link, .. } if link == "link2") && m.contains(field),
            "{m}"
        );
    }
    // The dynamics never read the visuals.
    assert!(arm(r#"<sphere radius="-1"/>"#, "").load().is_ok());
}
