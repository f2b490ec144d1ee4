//! Malformed, misspelt and out-of-range scenario files give errors that name the field.

use hri_scenarios::{PAPER_ADAPTIVE_TOML, Scenario, ScenarioError};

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
