//! Malformed, misspelt and out-of-range scenario files give errors that name the field; what
//! would fault in a run is refused before it, and a fault at a run's start names its inputs.

use hri_scenarios::{PAPER_ADAPTIVE_TOML, Scenario, ScenarioError};
use hri_scenarios::{Study, StudyConfig};

/// The part of the scenario an error is about: what the tests match on.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Part {
    Parse,
    Value,
    Invalid,
    Inner,
    Outer,
    Start,
    Robot,
    Human,
}

fn part(e: &ScenarioError) -> Option<Part> {
    Some(match e {
        ScenarioError::Parse(_) => Part::Parse,
        ScenarioError::Value(_) => Part::Value,
        ScenarioError::Invalid { .. } => Part::Invalid,
        ScenarioError::Inner(_) => Part::Inner,
        ScenarioError::Outer(_) => Part::Outer,
        ScenarioError::Start(_) => Part::Start,
        ScenarioError::Robot(_) => Part::Robot,
        ScenarioError::Human(_) => Part::Human,
        _ => return None,
    })
}

fn edit(from: &str, to: &str) -> String {
    assert!(PAPER_ADAPTIVE_TOML.contains(from), "fixture lacks {from:?}");
    PAPER_ADAPTIVE_TOML.replacen(from, to, 1)
}

#[test]
fn bad_scenarios_name_the_field() {
    let cases: Vec<(String, Part, &[&str])> = vec![
        // Parse errors: wrong type, unknown key, missing key, bad enum value.
        (
            edit("t_final_s = 50.0", "t_final_s = \"fifty\""),
            Part::Parse,
            &["t_final_s"],
        ),
        (
            edit("t_final_s = 50.0", "t_final_secs = 50.0"),
            Part::Parse,
            &["t_final_secs"],
        ),
        (edit("radius_m = 0.5\n", ""), Part::Parse, &["radius_m"]),
        (
            edit("law = \"barrier\"", "law = \"barrierr\""),
            Part::Parse,
            &["barrierr"],
        ),
        (
            edit("elbow = \"up\"", "elbow = \"sideways\""),
            Part::Parse,
            &["sideways"],
        ),
        (
            edit("kind = \"adaptive\"", "kind = \"adaptiv\""),
            Part::Parse,
            &["adaptiv"],
        ),
        // Value errors.
        (
            edit("t_final_s = 50.0", "t_final_s = -1.0"),
            Part::Value,
            &["time.t_final_s", "-1"],
        ),
        (
            edit("t_final_s = 50.0", "t_final_s = 0.0"),
            Part::Value,
            &["time.t_final_s"],
        ),
        (edit("dt_s = 0.001", "dt_s = 0.0"), Part::Value, &["dt_s"]),
        (
            edit("dt_s = 0.001", "dt_s = 60.0"),
            Part::Invalid,
            &["dt_s", "t_final_s"],
        ),
        (
            edit("output_interval_s = 0.01", "output_interval_s = 0.0"),
            Part::Value,
            &["output_interval_s"],
        ),
        (
            edit("ks = [200.0, 200.0]", "ks = [200.0, 0.3]"),
            Part::Inner,
            &["inner", "ks[1]"],
        ),
        (
            edit("k1 = [10.0, 10.0]", "k1 = [10.0, nan]"),
            Part::Inner,
            &["inner", "k1[1]"],
        ),
        (
            edit("k1 = [10.0, 10.0]", "k1 = [10.0]"),
            Part::Inner,
            &["inner", "k1"],
        ),
        (
            edit("sigma = [0.02, 0.02]", "sigma = [0.02, inf]"),
            Part::Inner,
            &["sigma[1]"],
        ),
        (
            edit("kappa_e_m = 1.0", "kappa_e_m = 0.5"),
            Part::Invalid,
            &["inner.kappa_e_m", "e1(0)"],
        ),
        // The same condition reached by moving the robot's start: both fields are named.
        (
            edit("x_m = [1.1, 0.6]", "x_m = [0.6, 0.5]"),
            Part::Invalid,
            &[
                "inner.kappa_e_m",
                "`initial.x_m` = [0.6, 0.5]",
                "initial.x_b_m",
            ],
        ),
        (
            edit("kappa_e_m = 1.0", "kappa_e_m = -1.0"),
            Part::Inner,
            &["kappa_e_m"],
        ),
        (
            edit("eta = [0.45, 0.45]", "eta = [0.45, 1.5]"),
            Part::Outer,
            &["outer", "eta[1]"],
        ),
        (
            edit("eta = [0.45, 0.45]", "eta = [0.0, 0.45]"),
            Part::Outer,
            &["eta[0]"],
        ),
        (
            edit("x_m = [1.1, 0.6]", "x_m = [3.0, 0.6]"),
            Part::Start,
            &["initial.x_m", "unreachable"],
        ),
        (
            edit(
                "link_masses_kg = [3.0, 3.0]",
                "link_masses_kg = [3.0, -3.0]",
            ),
            Part::Robot,
            &["robot.arm", "link_masses_kg[1]"],
        ),
        (
            edit("link_lengths_m = [1.0, 1.0]", "link_lengths_m = [0.0, 1.0]"),
            Part::Robot,
            &["link_lengths_m[0]"],
        ),
        (
            edit("radius_m = 0.5", "radius_m = 0.0"),
            Part::Value,
            &["desired.radius_m"],
        ),
        (
            edit("width = 10.0", "width = 0.0"),
            Part::Outer,
            &["outer", "width"],
        ),
        (
            edit("nodes = 20", "nodes = 1"),
            Part::Inner,
            &["inner", "nodes"],
        ),
        (
            edit(
                "damping_amplitude_n_s_m = 20.0",
                "damping_amplitude_n_s_m = 30.0",
            ),
            Part::Human,
            &["in `human`", "damping_amplitude_n_s_m", "30"],
        ),
        (
            edit("ramp_rate_per_s = 0.3", "ramp_rate_per_s = 0.0"),
            Part::Human,
            &["ramp_rate_per_s"],
        ),
        (
            edit("m_r_kg = 1.0", "m_r_kg = 0.0"),
            Part::Outer,
            &["outer", "m_r_kg"],
        ),
        (
            edit("settle_time_s = 2.0", "settle_time_s = 80.0"),
            Part::Invalid,
            &["settle_time_s"],
        ),
        (
            edit("gravity_m_s2 = 9.81", "gravity_m_s2 = -9.81"),
            Part::Robot,
            &["gravity_m_s2"],
        ),
    ];
    for (text, want, needles) in cases {
        let err = match Scenario::from_toml(&text) {
            Ok(_) => panic!("accepted a bad scenario; expected an error naming {needles:?}"),
            Err(e) => e,
        };
        assert_eq!(part(&err), Some(want), "{needles:?}: {err:?}");
        // The whole message, with its sources, names the field and the value.
        let text = hri_config::chain(&err);
        for n in needles {
            assert!(text.contains(n), "error {text:?} does not name {n:?}");
        }
    }
}

#[test]
fn the_shipped_scenarios_round_trip_through_toml() {
    let c = hri_scenarios::paper_adaptive_config();
    let again = hri_scenarios::ScenarioConfig::from_toml(&c.to_toml()).unwrap();
    assert_eq!(c, again);
}

#[test]
fn noise_in_continuous_mode_is_refused_with_a_reason() {
    let text = format!("{PAPER_ADAPTIVE_TOML}\n[disturbances]\nforce_noise_n = 0.1\n");
    let e = Scenario::from_toml(&text).unwrap_err();
    assert!(
        matches!(&e, ScenarioError::Invalid { field, message }
            if field == "disturbances" && message.contains("sampled")),
        "{e:?}"
    );
}

// The planar scenario's side of "nothing silently wrong": a list's unknown name is named with
// the valid ones (not taken for a wrong length), a path faster than the run's step resolves is
// refused before the run, and a run that faults at its start names the inputs behind it.
mod nothing_silently_wrong {
    use hri_config::chain;
    use hri_scenarios::{
        IntegratorConfig, LoopConfig, PAPER_ADAPTIVE_TOML, Scenario, ScenarioConfig, Study,
        StudyConfig, TrajectoryConfig, paper_adaptive_config, toml,
    };

    fn refused(c: ScenarioConfig) -> String {
        chain(&Scenario::new(c).unwrap_err())
    }

    #[test]
    fn an_unknown_network_input_is_named_with_the_valid_ones() {
        let check = |m: &str, bad: &str| {
            assert!(m.contains(&format!("unknown variant `{bad}`")), "{m}");
            assert!(m.contains("`e1_dot`") && m.contains("`x_dot`"), "{m}");
            assert!(!m.contains("elements"), "taken for a length: {m}");
        };
        // By --set's path and in a file, the same words.
        let inputs = toml::Value::Array(vec!["e1".into(), "bogus".into()]);
        let e = paper_adaptive_config()
            .with_value("inner.network.inputs", inputs)
            .unwrap_err();
        check(&e.to_string(), "bogus");
        let text = PAPER_ADAPTIVE_TOML.replace("\"e1_dot\", \"xr_dot\"", "\"e1_dott\", \"xr_dot\"");
        assert_ne!(text, PAPER_ADAPTIVE_TOML);
        let e = ScenarioConfig::from_toml(&text).unwrap_err();
        check(&chain(&e), "e1_dott");
        // An array of the wrong length is still named as one.
        let e = paper_adaptive_config()
            .with_value("initial.x_m", toml::Value::Array(vec![1.0.into()]))
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("expected an array of 2 elements, found 1"),
            "{e}"
        );
    }

    fn with_rate(w: f64) -> ScenarioConfig {
        let mut c = paper_adaptive_config();
        if let TrajectoryConfig::Circle {
            angular_rate_rad_s, ..
        } = &mut c.desired
        {
            *angular_rate_rad_s = w;
        }
        c
    }

    #[test]
    fn a_path_faster_than_the_step_resolves_is_refused() {
        // The paper's RK4 step of 1 ms resolves up to 100 rad/s.
        let m = refused(with_rate(1e6));
        assert!(
            m.contains("desired.angular_rate_rad_s") && m.contains("is beyond 100"),
            "{m}"
        );
        assert!(Scenario::new(with_rate(100.0)).is_ok());
        assert!(Scenario::new(with_rate(-100.0)).is_ok());
        assert!(Scenario::new(with_rate(-100.5)).is_err());
        // Sampled at 100 Hz, the controller's period is the step: 10 rad/s.
        let mut c = with_rate(20.0);
        c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 100.0 };
        c.time.output_interval_s = 0.01;
        let m = refused(c.clone());
        assert!(m.contains("is beyond 10 ") && m.contains("0.01 s"), "{m}");
        if let TrajectoryConfig::Circle {
            angular_rate_rad_s, ..
        } = &mut c.desired
        {
            *angular_rate_rad_s = 10.0;
        }
        assert!(Scenario::new(c).is_ok());
        // DOPRI5 in the continuous loop adapts its step: no bound.
        let mut c = with_rate(500.0);
        c.simulation.integrator = IntegratorConfig::Dopri5 {
            rtol: 1e-6,
            atol: 1e-8,
            h_max_s: None,
            max_steps: None,
        };
        assert!(Scenario::new(c).is_ok());
    }

    #[test]
    fn a_fault_at_the_start_names_the_inputs_behind_it() {
        let mut c = paper_adaptive_config();
        c.time.t_final_s = 0.2;
        c.time.settle_time_s = 0.1;
        c.inner.ks = vec![1e9; 2];
        let f = Scenario::new(c).unwrap().run().failure.expect("faults");
        assert!(f.t_s <= 0.01, "{}", f.t_s);
        for needle in [
            "at the start of the run",
            "desired.angular_rate_rad_s = 1",
            "initial.x_m = [1.1, 0.6]",
            "inner.ks = [1000000000.0, 1000000000.0]",
        ] {
            assert!(f.message.contains(needle), "{needle}: {}", f.message);
        }
    }
}
