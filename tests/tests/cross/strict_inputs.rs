//! Every value a scenario asks for is the value a run uses, or the scenario is refused: arrays of
//! the wrong length (from a file and through `with_value`, one code path), steps the loops cannot
//! honour, and names that are not plain file stems.

use hri_scenarios::{
    OverrideError, PAPER_ADAPTIVE_TOML, PAPER_FIXED_TOML, Scenario, ScenarioConfig, ScenarioError,
    paper_adaptive_config, toml,
};
use hri_scenarios::{Study, StudyConfig};

/// Every array in a configuration, by dotted path, with its length.
fn arrays(prefix: &str, v: &toml::Value, out: &mut Vec<(String, usize)>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                arrays(&p, v, out);
            }
        }
        toml::Value::Array(a) => out.push((prefix.to_string(), a.len())),
        _ => {}
    }
}

/// The paper's configurations plus the optional arrays they leave out (a release interval,
/// force spikes) and the constant-gain human, so that every array field is exercised.
fn configurations() -> Vec<ScenarioConfig> {
    let mut full = paper_adaptive_config();
    full.disturbances.force_spikes = Some([5.0, 0.02, 20.0]);
    let constant = format!(
        "{}\n",
        PAPER_ADAPTIVE_TOML
            .replace("[human.gains]", "[human_gains_unused]")
            .replace(
                "kind = \"paper\"",
                "kind = \"constant\"\ndamping_n_s_m = [21.0, 21.0]\nstiffness_n_m = [201.0, 201.0]\nrelease_s = [10.0, 12.0]"
            )
    );
    // The gains table of the paper's human has no place in a constant one: drop it.
    let mut t: toml::Table = toml::from_str(&constant).unwrap();
    t.remove("human_gains_unused");
    let constant = ScenarioConfig::from_toml(&toml::to_string(&t).unwrap()).unwrap();
    vec![
        full,
        ScenarioConfig::from_toml(PAPER_FIXED_TOML).unwrap(),
        constant,
    ]
}

/// `cfg` written as a file, with the array at `path` resized to `len` (repeating its first
/// element).
fn file_with_length(cfg: &ScenarioConfig, path: &str, len: usize) -> String {
    let mut root = toml::Value::try_from(cfg).unwrap();
    let mut v = &mut root;
    for k in path.split('.') {
        v = v.get_mut(k).unwrap();
    }
    let toml::Value::Array(a) = v else {
        panic!("{path} is not an array")
    };
    let first = a[0].clone();
    a.resize(len, first);
    toml::to_string(&root).unwrap()
}

fn resized(cfg: &ScenarioConfig, path: &str, len: usize) -> toml::Value {
    let first = cfg.value_at(path).unwrap().as_array().unwrap()[0].clone();
    toml::Value::Array(vec![first; len])
}

#[test]
fn an_array_of_the_wrong_length_is_refused_from_a_file_and_from_with_value_alike() {
    let mut checked = 0;
    let mut shaped = std::collections::BTreeSet::new();
    for cfg in configurations() {
        let mut all = Vec::new();
        arrays("", &toml::Value::try_from(&cfg).unwrap(), &mut all);
        for (path, len) in all {
            // A network's input list is a list of any length by design.
            if path.ends_with(".inputs") {
                continue;
            }
            let leaf = path.rsplit('.').next().unwrap();
            for wrong in [len + 1, len + 2, len - 1] {
                let from_file = ScenarioConfig::from_toml(&file_with_length(&cfg, &path, wrong))
                    .and_then(Scenario::new);
                let from_set = cfg
                    .with_value(&path, resized(&cfg, &path, wrong))
                    .map_err(|e| hri_config::chain(&e))
                    .and_then(|c| Scenario::new(c).map_err(|e| hri_config::chain(&e)));
                let (Err(f), Err(s)) = (&from_file, &from_set) else {
                    panic!(
                        "`{path}` with {wrong} elements instead of {len}: file {:?}, with_value {:?}",
                        from_file.as_ref().map(|_| "accepted"),
                        from_set.as_ref().map(|_| "accepted")
                    );
                };
                let f = hri_config::chain(f);
                assert!(f.contains(leaf), "file, `{path}` × {wrong}: {f}");
                assert!(s.contains(leaf), "with_value, `{path}` × {wrong}: {s}");
                // A fixed-size array is refused by the one shape check: the same words, with
                // the expected and the found lengths, whichever way the value came.
                if let Err(ScenarioError::Shape {
                    field,
                    expected,
                    found,
                }) = &from_file
                {
                    assert_eq!(
                        (field.as_str(), *expected, *found),
                        (path.as_str(), len, wrong)
                    );
                    let e = cfg
                        .with_value(&path, resized(&cfg, &path, wrong))
                        .unwrap_err();
                    assert!(
                        matches!(&e, OverrideError::Shape { path: p, expected: x, found: y, .. }
                            if p == &path && *x == len && *y == wrong),
                        "{e}"
                    );
                    let words = format!("expected an array of {len} elements, found {wrong}");
                    assert!(f.contains(&words) && s.contains(&words), "{f} / {s}");
                    shaped.insert(path.clone());
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 60, "only {checked} cases");
    // The fixed-size arrays, inside tagged tables (`desired`, `human`) and outside, too long and
    // too short, all reach the shape check.
    for fixed in [
        "initial.x_m",
        "initial.x_b_dot_m_s",
        "robot.arm.link_masses_kg",
        "desired.centre_m",
        "human.release_s",
        "human.damping_n_s_m",
        "human.limb_mass_kg",
        "disturbances.force_spikes",
        "disturbances.force_bias_n",
        "inner.network.centre_range",
        "outer.mode.network.centre_range",
    ] {
        assert!(
            shaped.contains(fixed),
            "{fixed} not refused by the shape check: {shaped:?}"
        );
    }
}

#[test]
fn the_shapes_the_paper_files_give_are_accepted() {
    for text in [PAPER_ADAPTIVE_TOML, PAPER_FIXED_TOML] {
        Scenario::new(ScenarioConfig::from_toml(text).unwrap()).unwrap();
    }
}

/// A scenario of `t_final_s` with the given times and loop.
fn timed(t_final: f64, output: f64, integrator: &str, sampled_hz: Option<f64>) -> ScenarioConfig {
    let mut c = paper_adaptive_config();
    c.time.t_final_s = t_final;
    c.time.output_interval_s = output;
    c.time.settle_time_s = 0.5 * t_final;
    c = c
        .with_value(
            "simulation.integrator",
            toml::from_str::<toml::Table>(&format!("v = {integrator}")).unwrap()["v"].clone(),
        )
        .unwrap();
    if let Some(hz) = sampled_hz {
        c.simulation.loop_kind = hri_scenarios::LoopConfig::Sampled { rate_hz: hz };
    }
    c
}

/// `(t_final, output interval, integrator, sampled rate, Ok(steps taken) or Err(a field the
/// error names))`.
type StepCase = (f64, f64, String, Option<f64>, Result<u64, &'static str>);

#[test]
fn a_step_is_honoured_exactly_or_refused() {
    let rk4 = |dt: f64| format!("{{ kind = \"rk4\", dt_s = {dt} }}");
    let cases: Vec<StepCase> = vec![
        (1.0, 0.01, rk4(0.001), None, Ok(1000)),
        (1.0, 0.01, rk4(0.01), None, Ok(100)),
        (1.0, 0.01, rk4(0.002), None, Ok(500)),
        (1.0, 0.01, rk4(0.005), None, Ok(200)),
        // Larger than the output interval: it would be cut to the interval.
        (1.0, 0.01, rk4(0.5), None, Err("output_interval_s")),
        (1.0, 0.01, rk4(0.02), None, Err("output_interval_s")),
        // Not a whole fraction of the interval: it would be rounded (to 0.00333… s).
        (1.0, 0.01, rk4(0.003), None, Err("output_interval_s")),
        // A run that does not end on the step grid: its last step would be short.
        (1.0005, 0.01, rk4(0.001), None, Err("t_final_s")),
        // Sampled: the step divides the controller period; the run is whole periods.
        (1.0, 0.01, rk4(0.0005), Some(1000.0), Ok(2000)),
        (1.0, 0.01, rk4(0.001), Some(1000.0), Ok(1000)),
        (
            1.0,
            0.01,
            rk4(0.0007),
            Some(1000.0),
            Err("controller period"),
        ),
        (1.0, 0.02, rk4(0.002), Some(250.0), Ok(500)),
        (1.0, 0.02, rk4(0.003), Some(250.0), Err("controller period")),
        (1.0005, 0.01, rk4(0.0005), Some(1000.0), Err("t_final_s")),
        (1.0, 0.015, rk4(0.001), Some(1000.0), Ok(1000)),
        (
            1.0,
            0.0105,
            rk4(0.001),
            Some(1000.0),
            Err("output_interval_s"),
        ),
    ];
    for (t_final, output, integrator, hz, want) in cases {
        let cfg = timed(t_final, output, &integrator, hz);
        let what = format!("t_f {t_final}, output {output}, {integrator}, sampled {hz:?}");
        match (Scenario::new(cfg), want) {
            (Ok(s), Ok(steps)) => {
                let run = s.run();
                assert!(run.completed(), "{what}: {:?}", run.failure);
                assert_eq!(run.stats.accepted, steps, "{what}: steps taken");
            }
            (Err(e), Err(field)) => {
                let e = hri_config::chain(&e);
                assert!(e.contains(field), "{what}: {e}");
            }
            (Ok(_), Err(field)) => panic!("{what}: accepted, expected a refusal naming {field}"),
            (Err(e), Ok(_)) => panic!("{what}: refused: {e}"),
        }
    }
}

#[test]
fn a_name_is_a_plain_file_stem() {
    let long = "a".repeat(hri_scenarios::MAX_NAME_LEN + 1);
    for bad in [
        "",
        "../../escaped",
        "a/b",
        "a\\b",
        "/abs",
        ".hidden",
        "-dash-first",
        "a..b",
        "trailing.",
        "with space",
        "tab\there",
        "ünïcode",
        "run.incomplete",
        "con",
        "NUL",
        "lpt1",
        "Com3.csv",
        long.as_str(),
    ] {
        let mut c = paper_adaptive_config();
        c.name = bad.into();
        match Scenario::new(c) {
            Err(ScenarioError::Invalid { field, message }) => {
                assert_eq!(field, "name", "{bad:?}: {message}");
                assert!(message.contains(&format!("{bad:?}")), "{bad:?}: {message}");
            }
            other => panic!("{bad:?}: {:?}", other.map(|_| "accepted")),
        }
    }
    for good in [
        "paper-adaptive",
        "run_2",
        "sweep.v1",
        "A1",
        "console",
        "com10",
    ] {
        let mut c = paper_adaptive_config();
        c.name = good.into();
        assert!(Scenario::new(c).is_ok(), "{good:?}");
    }
}
