//! `[sensing]` (beyond the paper): what the controller is given of the human's force — the
//! exact force, a wrist sensor's pipeline, or the momentum observer — in the planar and the arm
//! studies. The plant applies the true force and `C` is of it.

use hri_loop::sensing::{JointFriction, JointTorqueModel, SensingConfig, WrenchSensorModel};
use hri_scenarios::{
    LoopConfig, Scenario, ScenarioConfig, ScenarioError, ScenarioRun, Study, StudyConfig,
    paper_adaptive_config,
};
use hri_sensing::BiasConfig;

fn sampled(t_final_s: f64) -> ScenarioConfig {
    let mut c = paper_adaptive_config();
    c.time.t_final_s = t_final_s;
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
    c.time.settle_time_s = c.time.settle_time_s.min(0.5 * t_final_s);
    c
}

fn sensor() -> WrenchSensorModel {
    WrenchSensorModel::ideal(BiasConfig::ZeroAt { t_s: 0.0 })
}

fn observer(gain_per_s: f64) -> JointTorqueModel {
    JointTorqueModel::with_gain(gain_per_s)
}

fn run(c: ScenarioConfig) -> ScenarioRun<2> {
    let r = Scenario::new(c).unwrap().run();
    assert!(r.completed(), "{:?}", r.failure);
    r
}

fn with(mut c: ScenarioConfig, s: SensingConfig) -> ScenarioConfig {
    c.sensing = s;
    c
}

#[test]
fn an_ideal_sensor_with_the_tools_weight_removed_gives_the_exact_run() {
    let exact = run(sampled(4.0));
    assert!(exact.metrics.sensing.is_none());
    // A 1.2 kg tool off the axis, its weight rotating with the forearm, a known bias: all of
    // it removed exactly by the pipeline that knows them.
    let mut s = sensor();
    s.tool_mass_kg = 1.2;
    s.tool_com_m = [0.03, -0.01, 0.02];
    s.tool_point_m = [0.0, 0.0, 0.05];
    s.bias_n_nm = [1.0, -2.0, 0.5, 0.1, 0.0, -0.2];
    let r = run(with(sampled(4.0), SensingConfig::WrenchSensor(s)));
    let m = r.metrics.sensing.unwrap();
    assert!(m.rms_error_n < 1e-12 * m.rms_force_n.max(1.0), "{m:?}");
    assert!(m.lag_s.abs() < 1e-9, "{m:?}");
    assert_eq!(m.samples, 4000);
    let rel = (r.metrics.cost_c_n2s - exact.metrics.cost_c_n2s).abs() / exact.metrics.cost_c_n2s;
    assert!(
        rel < 1e-10,
        "C {} vs exact {}",
        r.metrics.cost_c_n2s,
        exact.metrics.cost_c_n2s
    );
}

#[test]
fn a_wrong_tool_mass_leaves_its_weight_error_in_the_force() {
    let mut s = sensor();
    s.tool_mass_kg = 1.0;
    s.believed_tool_mass_kg = Some(1.2);
    s.bias = BiasConfig::Given {
        wrench_n_nm: [0.0; 6],
    };
    let r = run(with(sampled(2.0), SensingConfig::WrenchSensor(s)));
    let m = r.metrics.sensing.unwrap();
    // 0.2 kg of weight too much removed, in the plane: 0.2 · 9.81 N.
    assert!((m.rms_error_n - 0.2 * 9.81).abs() < 1e-9, "{m:?}");
    // Zeroed at t = 0 instead, the error is the weight error's turn with the forearm since
    // then, `Δm (g − R(t) R(0)ᵀ g)`: between none and twice the weight error.
    s.bias = BiasConfig::ZeroAt { t_s: 0.0 };
    let z = run(with(sampled(2.0), SensingConfig::WrenchSensor(s)));
    let mz = z.metrics.sensing.unwrap();
    assert!(
        mz.rms_error_n > 0.01 && mz.rms_error_n < 2.0 * 0.2 * 9.81,
        "{mz:?}"
    );
}

#[test]
fn the_filter_lags_by_its_time_constant() {
    let mut s = sensor();
    s.cutoff_hz = Some(8.0);
    let r = run(with(sampled(6.0), SensingConfig::WrenchSensor(s)));
    let m = r.metrics.sensing.unwrap();
    // A first-order low-pass delays a slow signal by 1/(2π f_c) ≈ 19.9 ms.
    let tau = 1.0 / (2.0 * std::f64::consts::PI * 8.0);
    assert!((m.lag_s - tau).abs() < 0.25 * tau, "{m:?}");
}

#[test]
fn the_observer_follows_the_force_with_its_gain_s_lag() {
    for k in [50.0, 200.0] {
        let r = run(with(sampled(6.0), SensingConfig::JointTorques(observer(k))));
        let m = r.metrics.sensing.unwrap();
        assert!(
            (m.lag_s - 1.0 / k).abs() < 0.3 / k + 1.5e-3,
            "K_O = {k}: {m:?}"
        );
        assert!(m.rms_error_n < 0.2 * m.rms_force_n, "K_O = {k}: {m:?}");
        assert_eq!(m.singular_samples, 0);
    }
}

#[test]
fn unmodelled_friction_is_seen_as_an_external_force() {
    let clean = run(with(
        sampled(4.0),
        SensingConfig::JointTorques(observer(100.0)),
    ));
    let mut c = with(sampled(4.0), SensingConfig::JointTorques(observer(100.0)));
    c.robot.joint_friction = Some(JointFriction {
        viscous_n_m_s_per_rad: 2.0,
        coulomb_n_m: 1.0,
        smoothing_rad_s: 0.05,
    });
    let rough = run(c);
    let (a, b) = (
        clean.metrics.sensing.unwrap(),
        rough.metrics.sensing.unwrap(),
    );
    assert!(b.rms_error_n > 2.0 * a.rms_error_n, "{a:?} {b:?}");
    // The plant moves differently with friction, so C changes too.
    assert!(rough.metrics.cost_c_n2s != clean.metrics.cost_c_n2s);
}

#[test]
fn a_run_with_sensing_resumes_bit_for_bit() {
    for s in [
        SensingConfig::WrenchSensor(WrenchSensorModel {
            noise_sd_n: 0.3,
            noise_sd_n_m: 0.01,
            seed: 9,
            cutoff_hz: Some(30.0),
            ..sensor()
        }),
        SensingConfig::JointTorques(JointTorqueModel {
            torque_noise_sd_n_m: 0.05,
            seed: 3,
            ..observer(80.0)
        }),
    ] {
        let study = Scenario::new(with(sampled(3.0), s)).unwrap();
        let whole = study.run();
        let hri_scenarios::Progress::Paused(ck) = study.run_until(1.2345).unwrap() else {
            panic!("paused")
        };
        let ck = hri_scenarios::Checkpoint::<2>::from_toml(&ck.to_toml().unwrap()).unwrap();
        let hri_scenarios::Progress::Finished(split) = study.resume(ck, None).unwrap() else {
            panic!("finished")
        };
        assert_eq!(whole.final_state, split.final_state);
        assert_eq!(
            serde_json::to_string(&whole.metrics).unwrap(),
            serde_json::to_string(&split.metrics).unwrap()
        );
    }
}

/// At 5 kHz the lag search spaces its shifts (1000 over 0.5 s, every third sample): the same lag,
/// the same cost per sample, and a resumed run is the whole run's.
#[test]
fn a_fast_controller_s_lag_is_found_on_spaced_shifts() {
    let mut c = with(sampled(2.0), SensingConfig::JointTorques(observer(100.0)));
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 5000.0 };
    c.simulation.integrator = hri_scenarios::IntegratorConfig::Rk4 { dt_s: 2e-4 };
    let study = Scenario::new(c).unwrap();
    let whole = study.run();
    assert!(whole.completed(), "{:?}", whole.failure);
    let m = whole.metrics.sensing.unwrap();
    assert_eq!(m.samples, 10_000);
    assert!((m.lag_s - 0.01).abs() < 0.003, "{m:?}");
    let hri_scenarios::Progress::Paused(ck) = study.run_until(0.7).unwrap() else {
        panic!("paused")
    };
    let hri_scenarios::Progress::Finished(split) = study.resume(ck, None).unwrap() else {
        panic!("finished")
    };
    assert_eq!(
        serde_json::to_string(&whole.metrics).unwrap(),
        serde_json::to_string(&split.metrics).unwrap()
    );
}

fn error_field(c: ScenarioConfig) -> String {
    match Scenario::new(c).unwrap_err() {
        ScenarioError::Invalid { field, .. } => field,
        ScenarioError::Value(v) => v.field,
        e => panic!("{e:?}"),
    }
}

#[test]
fn bad_sensing_values_are_refused_with_their_field() {
    let bad = |f: fn(&mut WrenchSensorModel)| {
        let mut s = sensor();
        f(&mut s);
        error_field(with(sampled(1.0), SensingConfig::WrenchSensor(s)))
    };
    assert_eq!(bad(|s| s.noise_sd_n = -1.0), "sensing.noise_sd_n");
    assert_eq!(bad(|s| s.tool_mass_kg = -0.1), "sensing.tool_mass_kg");
    assert_eq!(
        bad(|s| s.believed_tool_mass_kg = Some(-0.1)),
        "sensing.believed_tool_mass_kg"
    );
    assert_eq!(bad(|s| s.cutoff_hz = Some(600.0)), "sensing.cutoff_hz");
    assert_eq!(bad(|s| s.bias_n_nm[4] = f64::NAN), "sensing.bias_n_nm[4]");
    let bad_o = |f: fn(&mut JointTorqueModel)| {
        let mut o = observer(50.0);
        f(&mut o);
        error_field(with(sampled(1.0), SensingConfig::JointTorques(o)))
    };
    assert_eq!(bad_o(|o| o.gain_per_s = 0.0), "sensing.gain_per_s");
    assert_eq!(
        bad_o(|o| o.torque_noise_sd_n_m = -1.0),
        "sensing.torque_noise_sd_n_m"
    );
    let mut c = sampled(1.0);
    c.robot.joint_friction = Some(JointFriction {
        viscous_n_m_s_per_rad: 0.0,
        coulomb_n_m: 1.0,
        smoothing_rad_s: 0.0,
    });
    assert_eq!(error_field(c), "robot.joint_friction.smoothing_rad_s");
    // A continuous loop has no sample instants.
    let c = with(
        paper_adaptive_config(),
        SensingConfig::JointTorques(observer(50.0)),
    );
    assert_eq!(error_field(c), "sensing.kind");
}

#[test]
fn the_section_reads_and_writes_back_and_is_absent_when_exact() {
    let text = paper_adaptive_config().to_toml();
    assert!(!text.contains("sensing"), "{text}");
    let c = with(
        sampled(1.0),
        SensingConfig::WrenchSensor(WrenchSensorModel {
            cutoff_hz: Some(20.0),
            believed_tool_mass_kg: Some(0.5),
            ..sensor()
        }),
    );
    let back = ScenarioConfig::from_toml(&c.to_toml()).unwrap();
    assert_eq!(back, c);
    let typo = c.to_toml().replace("cutoff_hz", "cutof_hz");
    assert!(ScenarioConfig::from_toml(&typo).is_err());
}

mod arms {
    use super::{observer, sensor};
    use hri_arm::{
        ArmScenario, ArmScenarioConfig, PANDA_ADAPTIVE_TOML, PANDA_POSE_ADAPTIVE_TOML, PoseScenario,
    };
    use hri_loop::sensing::SensingConfig;
    use hri_loop::{LoopConfig, Study, StudyConfig};

    fn short(text: &str, s: SensingConfig) -> ArmScenarioConfig {
        let mut c = ArmScenarioConfig::from_toml(text).unwrap();
        c.time.t_final_s = 4.0;
        c.time.settle_time_s = 2.0;
        c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
        c.sensing = s;
        c
    }

    #[test]
    fn the_panda_with_an_ideal_sensor_runs_as_with_the_exact_force_and_observes_it_too() {
        let exact = ArmScenario::new(short(PANDA_ADAPTIVE_TOML, SensingConfig::Exact))
            .unwrap()
            .run();
        let mut s = sensor();
        s.tool_mass_kg = 0.7;
        s.tool_com_m = [0.0, 0.01, 0.06];
        let ideal = ArmScenario::new(short(PANDA_ADAPTIVE_TOML, SensingConfig::WrenchSensor(s)))
            .unwrap()
            .run();
        assert!(exact.completed() && ideal.completed());
        let m = ideal.metrics.sensing.unwrap();
        assert!(m.rms_error_n < 1e-11, "{m:?}");
        let c = |r: &hri_loop::ScenarioRun<3>| r.metrics.cost_c_n2s;
        assert!((c(&ideal) - c(&exact)).abs() < 1e-10 * c(&exact));
        let observed = ArmScenario::new(short(
            PANDA_ADAPTIVE_TOML,
            SensingConfig::JointTorques(observer(100.0)),
        ))
        .unwrap()
        .run();
        assert!(observed.completed(), "{:?}", observed.failure);
        let o = observed.metrics.sensing.unwrap();
        assert!(o.rms_error_n < 0.1 * o.rms_force_n, "{o:?}");
        // About the first-order lag 1/K_O = 10 ms (the force's own shape moves the best shift).
        assert!(o.lag_s > 0.005 && o.lag_s < 0.02, "{o:?}");
    }

    #[test]
    fn the_pose_task_sees_the_torque_too() {
        let mut s = sensor();
        s.tool_mass_kg = 0.7;
        s.tool_com_m = [0.0, 0.01, 0.06];
        s.tool_point_m = [0.0, 0.0, 0.1];
        let ideal = PoseScenario::new(short(
            PANDA_POSE_ADAPTIVE_TOML,
            SensingConfig::WrenchSensor(s),
        ))
        .unwrap()
        .run();
        assert!(ideal.completed(), "{:?}", ideal.failure);
        let m = ideal.metrics.sensing.unwrap();
        assert!(
            m.rms_error_n < 1e-10 && m.rms_error_n_m.unwrap() < 1e-10,
            "{m:?}"
        );
        let observed = PoseScenario::new(short(
            PANDA_POSE_ADAPTIVE_TOML,
            SensingConfig::JointTorques(observer(100.0)),
        ))
        .unwrap()
        .run();
        assert!(observed.completed(), "{:?}", observed.failure);
        let o = observed.metrics.sensing.unwrap();
        assert!(o.rms_error_n_m.unwrap().is_finite(), "{o:?}");
        assert!(o.rms_error_n < 0.1 * o.rms_force_n, "{o:?}");
    }
}

#[test]
fn a_centre_of_mass_of_the_wrong_length_is_refused_naming_it() {
    let mut c = sampled(1.0);
    c.sensing = SensingConfig::WrenchSensor(sensor());
    let text = c
        .to_toml()
        .replace("tool_com_m = [0.0, 0.0, 0.0]", "tool_com_m = [0.0, 0.0]");
    assert!(text.contains("tool_com_m = [0.0, 0.0]\n"), "{text}");
    let e = ScenarioConfig::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("sensing.tool_com_m") && e.contains('3'), "{e}");
}
