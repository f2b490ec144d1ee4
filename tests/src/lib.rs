//! Cross-crate tests live in tests/; this library holds what they and the command line's tests
//! share: the robot descriptions the tests use ([`robot`]) and the arms they write themselves
//! ([`serial_arm_urdf`]).

use std::path::PathBuf;

/// A robot description the tests ship (`tests/robots/`, with their licences there).
pub fn robot(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("robots")
        .join(file)
}

/// The URDF text of a serial arm with `joints` revolute joints (1 to 9), written for the tests:
/// a base joint about `z`, a shoulder and an elbow about `y`, then wrist joints about `x`, `y`,
/// `z` in turn; aluminium-like links of 0.4 m, 0.35 m and 0.1 m for the wrist, 4 kg down to
/// 0.5 kg, each a solid rod's inertia; limits that put the mid-range posture away from the
/// stretched-out singularity (shoulder `[−0.5, 2.0]`, elbow `[0.2, 2.6]`, the rest
/// `[−2.8, 2.6]`); the tool frame `tool` 0.05 m past the last joint.
pub fn serial_arm_urdf(joints: usize) -> String {
    assert!((1..=9).contains(&joints), "1 to 9 joints");
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"test_arm_{joints}\">\n  <link name=\"base\"/>\n"
    );
    let mut parent = "base".to_string();
    for i in 0..joints {
        let (axis, origin, lower, upper) = match i {
            0 => ("0 0 1", "0 0 0.3", -2.8, 2.8),
            1 => ("0 1 0", "0 0 0.1", -0.5, 2.0),
            2 => ("0 1 0", "0 0 0.4", 0.2, 2.6),
            k => (
                ["1 0 0", "0 1 0", "0 0 1"][(k - 3) % 3],
                if k == 3 { "0 0 0.35" } else { "0 0 0.1" },
                -2.8,
                2.6,
            ),
        };
        let length: f64 = match i {
            0 => 0.1,
            1 => 0.4,
            2 => 0.35,
            _ => 0.1,
        };
        let mass = (4.0 - 0.7 * i as f64).max(0.5);
        // A rod of radius 0.04 m along z, centred half-way.
        let ixx = mass * (3.0 * 0.04 * 0.04 + length * length) / 12.0;
        let izz = mass * 0.04 * 0.04 / 2.0;
        let link = format!("link{}", i + 1);
        s.push_str(&format!(
            "  <joint name=\"joint{n}\" type=\"revolute\">\n    <parent link=\"{parent}\"/>\n    \
             <child link=\"{link}\"/>\n    <origin xyz=\"{origin}\" rpy=\"0 0 0\"/>\n    \
             <axis xyz=\"{axis}\"/>\n    <limit lower=\"{lower}\" upper=\"{upper}\" \
             effort=\"100\" velocity=\"2\"/>\n  </joint>\n  <link name=\"{link}\">\n    \
             <inertial>\n      <origin xyz=\"0 0 {c}\" rpy=\"0 0 0\"/>\n      <mass \
             value=\"{mass}\"/>\n      <inertia ixx=\"{ixx}\" ixy=\"0\" ixz=\"0\" iyy=\"{ixx}\" \
             iyz=\"0\" izz=\"{izz}\"/>\n    </inertial>\n  </link>\n",
            n = i + 1,
            c = 0.5 * length,
        ));
        parent = link;
    }
    s.push_str(&format!(
        "  <joint name=\"tool_joint\" type=\"fixed\">\n    <parent link=\"{parent}\"/>\n    \
         <child link=\"tool\"/>\n    <origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/>\n  </joint>\n  \
         <link name=\"tool\"/>\n</robot>\n"
    ));
    s
}

/// [`serial_arm_urdf`] with visual primitives, as a description drawn in a viewer has them: a
/// box on the base (0.25 × 0.25 × 0.3 m, inline grey), each link a cylinder of radius 0.04 m
/// from its joint to the next (the robot-level material `steel`, or an inline orange on every
/// other link), a sphere of 0.03 m at the tool and, on the tool, a mesh (which is not drawn).
pub fn serial_arm_urdf_with_visuals(joints: usize) -> String {
    let visual = |origin: &str, geometry: &str, material: &str| {
        format!(
            "    <visual>\n      <origin xyz=\"{origin}\" rpy=\"0 0 0\"/>\n      \
             <geometry>{geometry}</geometry>\n      {material}\n    </visual>\n"
        )
    };
    let mut s = serial_arm_urdf(joints).replacen(
        "  <link name=\"base\"/>\n",
        &format!(
            "  <material name=\"steel\"><color rgba=\"0.6 0.62 0.66 1\"/></material>\n  \
             <link name=\"base\">\n{}  </link>\n",
            visual(
                "0 0 0.15",
                "<box size=\"0.25 0.25 0.3\"/>",
                "<material name=\"grey\"><color rgba=\"0.3 0.3 0.3 1\"/></material>"
            )
        ),
        1,
    );
    for i in 0..joints {
        let length = [0.1, 0.4, 0.35].get(i).copied().unwrap_or(0.1);
        let material = if i % 2 == 0 {
            "<material name=\"steel\"/>"
        } else {
            "<material name=\"orange\"><color rgba=\"0.9 0.45 0.1 1\"/></material>"
        };
        let link = format!("  <link name=\"link{}\">\n", i + 1);
        let v = visual(
            &format!("0 0 {}", 0.5 * length),
            &format!("<cylinder radius=\"0.04\" length=\"{length}\"/>"),
            material,
        );
        s = s.replacen(&link, &format!("{link}{v}"), 1);
    }
    let tool = format!(
        "  <link name=\"tool\">\n{}{}  </link>\n",
        visual(
            "0 0 0",
            "<sphere radius=\"0.03\"/>",
            "<material name=\"steel\"/>"
        ),
        visual("0 0 0", "<mesh filename=\"package://tool.stl\"/>", "")
    );
    s.replacen("  <link name=\"tool\"/>\n", &tool, 1)
}
