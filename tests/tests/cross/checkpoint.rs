//! A run saved mid-way (serde, through TOML text) and resumed gives bit-identical output.

//! Every study runs on the one runner, so the arms in 3-D pause and resume as the planar arm
//! does, the torques their drives hold included.

use hri_arm::{ArmScenario, BundledArm};
use hri_scenarios::{
    Checkpoint, IntegratorConfig, LoopConfig, Progress, Scenario, ScenarioConfig, ScenarioError,
    ScenarioRun, Study, paper_adaptive_config, write_trace_csv,
};

fn csv<const M: usize>(run: &ScenarioRun<M>, tag: &str) -> String {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let p = std::env::temp_dir().join(format!("hri-ck-{}-{n}-{tag}.csv", std::process::id()));
    write_trace_csv(&run.trace, &p).unwrap();
    let b = std::fs::read_to_string(&p).unwrap();
    std::fs::remove_file(&p).ok();
    b
}

fn first_difference(a: &str, b: &str) -> Option<(usize, String, String)> {
    a.lines()
        .zip(b.lines())
        .enumerate()
        .find(|(_, (x, y))| x != y)
        .map(|(i, (x, y))| (i, x.to_string(), y.to_string()))
        .or_else(|| {
            (a.lines().count() != b.lines().count())
                .then(|| (usize::MAX, String::new(), String::new()))
        })
}

fn split_run<S: Study<M>, const M: usize>(s: &S, pauses: &[f64]) -> ScenarioRun<M> {
    let mut progress = s.run_until(pauses[0]).unwrap();
    for k in 1..=pauses.len() {
        match progress {
            Progress::Paused(ck) => {
                // Through text, as a user would store it.
                let text = ck.to_toml().unwrap();
                let ck = Checkpoint::<M>::from_toml(&text).unwrap();
                progress = s.resume(ck, pauses.get(k).copied()).unwrap();
            }
            Progress::Finished(_) => panic!("finished before pause {k}"),
        }
    }
    match progress {
        Progress::Finished(r) => r,
        Progress::Paused(_) => panic!("still paused"),
    }
}

fn check(cfg: ScenarioConfig, pauses: &[f64]) {
    check_study(&Scenario::new(cfg).unwrap(), pauses);
}

fn check_study<S: Study<M>, const M: usize>(s: &S, pauses: &[f64]) {
    let whole = s.run();
    let split = split_run(s, pauses);
    assert!(whole.completed() && split.completed());
    let (a, b) = (csv(&whole, "whole"), csv(&split, "split"));
    assert!(
        first_difference(&a, &b).is_none(),
        "traces differ: {:?}",
        first_difference(&a, &b)
    );
    assert_eq!(whole.final_state, split.final_state);
    assert_eq!(
        serde_json::to_string(&whole.metrics).unwrap(),
        serde_json::to_string(&split.metrics).unwrap()
    );
    assert_eq!(whole.stats, split.stats);
    assert_eq!(whole.samples, split.samples);
    // The joints' peaks against their limits (an arm's) survive the pauses.
    assert_eq!(whole.joints, split.joints);
}

fn short() -> ScenarioConfig {
    let mut c = paper_adaptive_config();
    c.time.t_final_s = 6.0;
    c
}

#[test]
fn continuous_rk4_resumes_bit_for_bit() {
    check(short(), &[1.234, 3.0]);
}

#[test]
fn continuous_dopri5_resumes_bit_for_bit() {
    let mut c = short();
    c.simulation.integrator = IntegratorConfig::Dopri5 {
        rtol: 1e-7,
        atol: 1e-9,
        h_max_s: None,
        max_steps: None,
    };
    check(c, &[2.5]);
}

#[test]
fn sampled_with_noise_resumes_bit_for_bit() {
    let mut c = short();
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
    c.disturbances.force_noise_n = 0.3;
    c.disturbances.seed = 42;
    check(c, &[0.5, 4.0005]);
}

#[test]
fn a_checkpoint_from_another_scenario_is_refused() {
    let s = Scenario::new(short()).unwrap();
    let Progress::Paused(ck) = s.run_until(1.0).unwrap() else {
        panic!("expected a pause")
    };
    let mut other = short();
    other.name = "other".into();
    let o = Scenario::new(other).unwrap();
    let e = o.resume(ck, None).unwrap_err();
    assert!(
        matches!(&e, ScenarioError::Invalid { field, .. } if field == "checkpoint.scenario"),
        "{e:?}"
    );
}

#[test]
fn a_pause_time_that_is_not_a_number_is_refused() {
    let s = Scenario::new(paper_adaptive_config()).unwrap();
    for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = s.run_until(t).unwrap_err();
        assert!(
            matches!(&e, ScenarioError::Invalid { field, .. } if field == "t_pause_s"),
            "{t}: {e:?}"
        );
    }
    let Progress::Paused(ck) = s.run_until(1.0).unwrap() else {
        panic!("paused")
    };
    let e = s.resume(ck, Some(f64::NAN)).unwrap_err();
    assert!(
        matches!(&e, ScenarioError::Invalid { field, .. } if field == "t_pause_s"),
        "{e:?}"
    );
}

fn arm(arm: BundledArm, t_final_s: f64) -> hri_arm::ArmScenarioConfig {
    let [_, mut c] = arm.study();
    c.time.t_final_s = t_final_s;
    c.time.settle_time_s = 0.5 * t_final_s;
    c
}

#[test]
fn an_arm_in_3d_resumes_bit_for_bit_continuous_and_sampled() {
    check_study(
        &ArmScenario::new(arm(BundledArm::Panda, 1.0)).unwrap(),
        &[0.3],
    );
    let mut c = arm(BundledArm::Ur5, 1.0);
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
    check_study(&ArmScenario::new(c).unwrap(), &[0.25, 0.7]);
}

/// Paused while the drives hold the start's transient (their torque-rate limit acting): the
/// torques they hold are part of the checkpoint, or the resumed run would differ.
#[test]
fn the_torques_the_drives_hold_are_kept_across_a_pause() {
    let mut c = arm(BundledArm::Panda, 0.5);
    c.time.output_interval_s = 0.001;
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
    c.robot.drive = Some(hri_manipulator::DriveLimitsConfig {
        torque_nm: vec![87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0],
        torque_rate_nm_per_s: Some(vec![300.0; 7]),
    });
    let s = ArmScenario::new(c).unwrap();
    let Progress::Paused(ck) = s.run_until(0.0105).unwrap() else {
        panic!("expected a pause")
    };
    assert_eq!(ck.trace().column("saturated1").unwrap().last(), Some(&1.0));
    check_study(&s, &[0.0105, 0.2]);
}
