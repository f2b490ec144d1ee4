//! Malformed, misspelt and out-of-range scenario files give errors that name the field.

use hri_scenarios::{PAPER_ADAPTIVE_TOML, Scenario};

fn edit(from: &str, to: &str) -> String {
    assert!(PAPER_ADAPTIVE_TOML.contains(from), "fixture lacks {from:?}");
    PAPER_ADAPTIVE_TOML.replacen(from, to, 1)
}

#[test]
fn bad_scenarios_name_the_field() {
    let cases: Vec<(String, &[&str])> = vec![
        // Parse errors: wrong type, unknown key, missing key, bad enum value.
        (
            edit("t_final_s = 50.0", "t_final_s = \"fifty\""),
            &["t_final_s"],
        ),
        (
            edit("t_final_s = 50.0", "t_final_secs = 50.0"),
            &["t_final_secs"],
        ),
        (edit("radius_m = 0.5\n", ""), &["radius_m"]),
        (
            edit("law = \"barrier\"", "law = \"barrierr\""),
            &["barrierr"],
        ),
        (
            edit("elbow = \"up\"", "elbow = \"sideways\""),
            &["sideways"],
        ),
        (
            edit("kind = \"adaptive\"", "kind = \"adaptiv\""),
            &["adaptiv"],
        ),
        // Value errors.
        (
            edit("t_final_s = 50.0", "t_final_s = -1.0"),
            &["time.t_final_s", "-1"],
        ),
        (
            edit("t_final_s = 50.0", "t_final_s = 0.0"),
            &["time.t_final_s"],
        ),
        (edit("dt_s = 0.001", "dt_s = 0.0"), &["dt_s"]),
        (edit("dt_s = 0.001", "dt_s = 60.0"), &["dt_s", "t_final_s"]),
        (
            edit("output_interval_s = 0.01", "output_interval_s = 0.0"),
            &["output_interval_s"],
        ),
        (
            edit("ks = [200.0, 200.0]", "ks = [200.0, 0.3]"),
            &["inner", "ks[1]"],
        ),
        (
            edit("k1 = [10.0, 10.0]", "k1 = [10.0, nan]"),
            &["inner", "k1[1]"],
        ),
        (edit("k1 = [10.0, 10.0]", "k1 = [10.0]"), &["inner", "k1"]),
        (
            edit("sigma = [0.02, 0.02]", "sigma = [0.02, inf]"),
            &["sigma[1]"],
        ),
        (
            edit("kappa_e_m = 1.0", "kappa_e_m = 0.5"),
            &["inner.kappa_e_m", "e1(0)"],
        ),
        // The same condition reached by moving the robot's start: both fields are named.
        (
            edit("x_m = [1.1, 0.6]", "x_m = [0.6, 0.5]"),
            &[
                "inner.kappa_e_m",
                "`initial.x_m` = [0.6, 0.5]",
                "initial.x_b_m",
            ],
        ),
        (edit("kappa_e_m = 1.0", "kappa_e_m = -1.0"), &["kappa_e_m"]),
        (
            edit("eta = [0.45, 0.45]", "eta = [0.45, 1.5]"),
            &["outer", "eta[1]"],
        ),
        (edit("eta = [0.45, 0.45]", "eta = [0.0, 0.45]"), &["eta[0]"]),
        (
            edit("x_m = [1.1, 0.6]", "x_m = [3.0, 0.6]"),
            &["initial.x_m", "unreachable"],
        ),
        (
            edit(
                "link_masses_kg = [3.0, 3.0]",
                "link_masses_kg = [3.0, -3.0]",
            ),
            &["robot.arm", "link_masses_kg[1]"],
        ),
        (
            edit("link_lengths_m = [1.0, 1.0]", "link_lengths_m = [0.0, 1.0]"),
            &["link_lengths_m[0]"],
        ),
        (
            edit("radius_m = 0.5", "radius_m = 0.0"),
            &["desired.radius_m"],
        ),
        (edit("width = 10.0", "width = 0.0"), &["outer", "width"]),
        (edit("nodes = 20", "nodes = 1"), &["inner", "nodes"]),
        (
            edit(
                "damping_amplitude_n_s_m = 20.0",
                "damping_amplitude_n_s_m = 30.0",
            ),
            &["human.gains", "damping"],
        ),
        (
            edit("ramp_rate_per_s = 0.3", "ramp_rate_per_s = 0.0"),
            &["ramp_rate_per_s"],
        ),
        (edit("m_r_kg = 1.0", "m_r_kg = 0.0"), &["outer", "m_r_kg"]),
        (
            edit("settle_time_s = 2.0", "settle_time_s = 80.0"),
            &["settle_time_s"],
        ),
        (
            edit("gravity_m_s2 = 9.81", "gravity_m_s2 = -9.81"),
            &["gravity_m_s2"],
        ),
    ];
    for (text, needles) in cases {
        let err = match Scenario::from_toml(&text) {
            Ok(_) => panic!("accepted a bad scenario; expected an error naming {needles:?}"),
            Err(e) => e.to_string(),
        };
        for n in needles {
            assert!(err.contains(n), "error {err:?} does not name {n:?}");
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
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("disturbances") && e.contains("sampled"), "{e}");
}
