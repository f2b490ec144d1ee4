//! Mode (a) of the pose task on the Panda (beyond the paper): the scheme on the position and a
//! fixed rotational impedance about the plan (`inner.orientation_law = fixed_impedance`,
//! `[outer.orientation] reference = "plan"`): the shipped `panda-pose-fixed-orientation.toml`.
//! Checked from the trace and the run's figures: the run completes, the position stays inside its barrier, the
//! reference orientation is the plan's at every sample, and the start's orientation error decays
//! while the person twists the tool against the fixed stiffness.

use hri_arm::{ArmScenarioConfig, PANDA_POSE_FIXED_ORIENTATION_TOML, PoseScenario};
use hri_arm::{Study, StudyConfig};
use hri_loop::ScenarioRun;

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
    let mut c = ArmScenarioConfig::from_toml(PANDA_POSE_FIXED_ORIENTATION_TOML).unwrap();
    c.time.t_final_s = 12.0;
    let (s, r) = run(c);
    let (p, f) = (r.metrics, r.metrics.orientation.unwrap());
    assert!(p.max_e1_m < s.kappa_e_m(), "{p:?}");
    // No barrier on the orientation under a fixed rotational impedance.
    assert_eq!(f.min_barrier_margin_rad, f64::INFINITY, "{f:?}");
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
        f.max_e1_rad >= 0.099 && f.max_e1_settled_rad < 0.5 * f.max_e1_rad,
        "{f:?}"
    );
    eprintln!("mode (a), K_o = 30 N·m/rad: {f:?}");
}
