//! Mode (a) of the pose task on the Panda (beyond the paper): the scheme on the position and a
//! fixed rotational impedance about the plan (`inner.orientation_law = fixed_impedance`,
//! `[outer.orientation] reference = "plan"`), from the shipped pose scenario with those two
//! changes. Checked from the trace: the run completes, the position stays inside its barrier,
//! the reference orientation is the plan's at every sample, and the start's orientation error
//! decays while the person twists the tool against the fixed stiffness.

use hri_arm::{ArmScenarioConfig, PANDA_POSE_FIXED_TOML, PoseFigures, PoseScenario};
use hri_arm::{Study, StudyConfig};
use hri_blf::OrientationLaw;
use hri_impedance::OrientationReference;
use hri_loop::ScenarioRun;

/// The shipped pose scenario in mode (a), with `K_o` (N·m/rad) and `D_o` (N·m·s/rad).
fn mode_a(stiffness: f64, damping: f64, t_final_s: f64) -> ArmScenarioConfig {
    let mut c = ArmScenarioConfig::from_toml(PANDA_POSE_FIXED_TOML).unwrap();
    c.name = "panda-pose-mode-a".into();
    c.time.t_final_s = t_final_s;
    c.inner.kappa_o_rad = None;
    c.inner.orientation_law = Some(OrientationLaw::FixedImpedance {
        stiffness_n_m_per_rad: vec![stiffness; 3],
        damping_n_m_s_per_rad: vec![damping; 3],
    });
    c.outer.orientation = Some(OrientationReference::Plan);
    c
}

fn run(c: ArmScenarioConfig) -> (PoseScenario, ScenarioRun<6>) {
    let s = PoseScenario::new(c).unwrap();
    let r = s.run();
    assert!(r.completed(), "{:?}", r.failure);
    (s, r)
}

fn col(r: &ScenarioRun<6>, name: &str) -> Vec<f64> {
    r.trace.column(name).unwrap()
}

#[test]
fn mode_a_holds_the_orientation_to_its_plan_with_its_fixed_stiffness() {
    let (s, r) = run(mode_a(30.0, 3.0, 12.0));
    let f = PoseFigures::of(&r, s.config().time.settle_time_s);
    assert!(f.max_e1_m < s.kappa_e_m(), "{f:?}");
    // The reference orientation is the plan's: x_m's rotational rows are x_d's.
    for i in 4..=6 {
        let (m, d) = (col(&r, &format!("x_m{i}")), col(&r, &format!("x_d{i}")));
        assert!(
            m.iter().zip(&d).all(|(a, b)| (a - b).abs() < 1e-12),
            "x_m{i} left the plan"
        );
    }
    // The start is 0.1 rad off the plan; the fixed impedance brings the tool back (the plan's
    // rocking is tracked with the lag that D_o sets, the person twisting a few N·m against
    // 30 N·m/rad).
    assert!(
        f.max_e1_o_rad >= 0.099 && f.max_e1_o_settled_rad < 0.5 * f.max_e1_o_rad,
        "{f:?}"
    );
    eprintln!("mode (a), K_o = 30 N·m/rad: {f:?}");
}
