//! The planar scenario's side of "nothing silently wrong": a list's unknown name is named with
//! the valid ones (not taken for a wrong length), a path faster than the run's step resolves is
//! refused before the run, and a run that faults at its start names the inputs behind it.

use hri_config::chain;
use hri_scenarios::{
    IntegratorConfig, LoopConfig, PAPER_ADAPTIVE_TOML, Scenario, ScenarioConfig, TrajectoryConfig,
    paper_adaptive_config, toml,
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
