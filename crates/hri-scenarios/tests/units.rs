//! The planar study's own tests, on its public API (an integration test: the crate is not
//! compiled a second time for a test harness).

use hri_human::{HumanLimb, HumanSignals};
use hri_impedance::ImpedanceMode;
use hri_scenarios::*;
use nalgebra::Vector2;

#[test]
fn state_layout_names_every_part() {
    let s = paper_adaptive();
    let (sys, y) = s.continuous_system();
    let r = sys.ranges();
    assert_eq!(r.len(), 4 + 44 + 40 + 3);
    assert_eq!(y.len(), r.len());
    assert_eq!(
        (r.plant.clone(), r.outer.clone(), r.w1.clone()),
        (0..4, 4..48, 48..88)
    );
    assert_eq!(sys.state_name(0), "q[0]");
    assert_eq!(sys.state_name(3), "q_dot[1]");
    assert_eq!(sys.state_name(4), "x_b[0]");
    assert_eq!(sys.state_name(7), "x_b_dot[1]");
    assert_eq!(sys.state_name(8), "w2[0]");
    assert_eq!(sys.state_name(48), "w1[0]");
    assert_eq!(sys.state_name(r.quad), "cost_c");
    assert_eq!(sys.state_name(r.quad + 2), "int_e2_sq");
    // With the rate limits and the tank, their states follow the weights.
    let mut c = paper_adaptive_config();
    c.outer.guard = hri_impedance::HurwitzGuard::Project {
        b_min: 5.0,
        b_max: 100.0,
    };
    c.outer.limits = Some(hri_impedance::ImpedanceLimits {
        initial_b_r: vec![35.0, 35.0],
        b_rate_per_s: 20.0,
        k_rate_per_s: None,
        tracking_time_s: 0.05,
    });
    c.outer.passivity = Some(hri_impedance::EnergyTank {
        initial_j: 0.5,
        floor_j: 0.1,
        max_j: 1.0,
        band_j: 0.1,
    });
    let s = Scenario::new(c).unwrap();
    let (sys, _) = s.continuous_system();
    assert_eq!(sys.ranges().len(), 4 + 47 + 40 + 3);
    assert_eq!(sys.state_name(47), "w2[39]");
    assert_eq!(sys.state_name(48), "b_r[0]");
    assert_eq!(sys.state_name(49), "b_r[1]");
    assert_eq!(sys.state_name(50), "tank_j");
    assert_eq!(sys.state_name(51), "w1[0]");
}

/// The generic channel list for two axes is the planar study's, name for name.
#[test]
fn the_channels_of_two_axes_are_the_planar_ones() {
    let generic = coupled::channels(2);
    assert_eq!(generic.len(), CHANNELS.len());
    for ((n, u), (m, v)) in generic.iter().zip(CHANNELS) {
        assert_eq!((n.as_str(), *u), (*m, *v));
    }
}

/// The trace ends with the plant's channels: the arm's joint positions, the state's `q`.
#[test]
fn the_trace_ends_with_the_joint_positions() {
    let s = paper_fixed();
    let (q, _) = s.initial_joint_state();
    let mut c = paper_fixed_config();
    c.time.t_final_s = 0.05;
    c.time.settle_time_s = 0.01;
    let run = Scenario::new(c).unwrap().run();
    let names = run.trace.names();
    assert_eq!(names.len(), CHANNELS.len() + 2);
    assert_eq!(&names[CHANNELS.len()..], ["q1", "q2"]);
    assert_eq!(&run.trace.units()[CHANNELS.len()..], ["rad", "rad"]);
    let row = run.trace.row(0);
    assert_eq!(row[CHANNELS.len()..], [q[0], q[1]]);
    let last = run.trace.row(run.trace.rows() - 1);
    assert!(
        last[CHANNELS.len()] != q[0],
        "the posture moves along the path"
    );
}

#[test]
fn initial_state_places_the_arm_at_x0() {
    let s = paper_fixed();
    let (q, qd) = s.initial_joint_state();
    use hri_manipulator::Manipulator;
    let x = s.arm().forward_kinematics(&q);
    assert!((x - Vector2::new(1.1, 0.6)).norm() < 1e-12);
    assert_eq!(qd, Vector2::zeros());
    assert!(q[1] < 0.0, "elbow up");
    assert!(!s.outer().is_adaptive());
    assert_eq!(s.initial_state().len(), 4 + 4 + 40 + 3);
}

#[test]
fn released_human_applies_no_force() {
    let mut c = paper_adaptive_config();
    c.time.t_final_s = 7.0;
    if let HumanConfig::Paper { release_s, .. } = &mut c.human {
        *release_s = Some([5.0, 6.0]);
    }
    let r = Scenario::new(c).unwrap().run();
    assert!(r.completed());
    let t = r.trace.column("t").unwrap();
    let f = r.trace.column("f_h_norm").unwrap();
    for (ti, fi) in t.iter().zip(&f) {
        if *ti >= 5.0 && *ti < 6.0 {
            assert_eq!(*fi, 0.0, "t = {ti}");
        }
    }
    assert!(f.iter().zip(&t).any(|(fi, ti)| *ti > 6.0 && *fi > 0.0));
}

#[test]
fn configured_human_matches_eq_4() {
    let c = paper_adaptive_config();
    let HumanConfig::Paper { gains, .. } = c.human else {
        panic!("paper human")
    };
    let h = hri_human::SimplifiedLimb::new(gains);
    let s = HumanSignals {
        t: 3.0,
        x: Vector2::new(1.0, 0.8),
        x_dot: Vector2::new(0.2, -0.1),
        x_ddot: Vector2::zeros(),
        x_d: Vector2::new(1.2, 0.9),
    };
    let k = 1.0 - (-(0.3f64 * 3.0).powi(2)).exp();
    let f = h.force(&s);
    let expect0 =
        -k * (21.0 - 20.0 * 0.2f64.sin()) * 0.2 - k * (201.0 - 200.0 * 0.2f64.sin()) * (1.0 - 1.2);
    assert!((f[0] - expect0).abs() < 1e-12);
}

#[test]
fn sampled_loop_validates_its_rates() {
    let mut c = paper_fixed_config();
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 250.0 };
    let e = Scenario::new(c.clone()).unwrap_err();
    assert_eq!(field_of(&e), Some("time.output_interval_s"), "{e:?}");
    c.time.output_interval_s = 0.02;
    c.simulation.integrator = IntegratorConfig::Rk4 { dt_s: 0.01 };
    let e = Scenario::new(c.clone()).unwrap_err();
    assert_eq!(field_of(&e), Some("simulation.integrator.dt_s"), "{e:?}");
    assert!(e.to_string().contains("period"), "{e}");
    c.simulation.integrator = IntegratorConfig::Rk4 { dt_s: 0.001 };
    c.time.t_final_s = 1.0;
    c.time.settle_time_s = 0.5;
    let r = Scenario::new(c).unwrap().run();
    assert!(r.completed());
    assert_eq!(r.samples, 250);
}

#[test]
fn limb_mass_needs_the_sampled_loop_and_changes_the_force() {
    let mut c = paper_adaptive_config();
    c.time.t_final_s = 10.0;
    if let HumanConfig::Paper { limb_mass_kg, .. } = &mut c.human {
        *limb_mass_kg = [1.0, 1.0];
    }
    let e = Scenario::new(c.clone()).unwrap_err();
    assert_eq!(field_of(&e), Some("human.limb_mass_kg"), "{e:?}");
    assert!(e.to_string().contains("sampled"), "{e}");
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
    let with_mass = Scenario::new(c.clone()).unwrap().run();
    assert!(with_mass.completed(), "{:?}", with_mass.failure);
    if let HumanConfig::Paper { limb_mass_kg, .. } = &mut c.human {
        *limb_mass_kg = [0.0, 0.0];
    }
    let without = Scenario::new(c.clone()).unwrap().run();
    let (a, b) = (with_mass.metrics.cost_c_n2s, without.metrics.cost_c_n2s);
    assert!(
        (a - b).abs() > 1e-3 * b,
        "a 1 kg limb must change C: {a} vs {b}"
    );
    if let HumanConfig::Paper { limb_mass_kg, .. } = &mut c.human {
        *limb_mass_kg = [-1.0, 0.0];
    }
    let e = Scenario::new(c).unwrap_err();
    assert_eq!(field_of(&e), Some("human.limb_mass_kg[0]"), "{e:?}");
}

#[test]
fn record_after_a_step_reuses_its_evaluation_bit_for_bit() {
    use hri_sim::{OdeSystem, Recorder, Rk4};
    for s in [paper_adaptive(), paper_fixed()] {
        let (mut sys, mut y) = s.continuous_system();
        let mut rk4 = Rk4::new(y.len(), 1e-3).unwrap();
        rk4.advance(&mut sys, 0.0, &mut y, 0.05).unwrap();
        // Right after the step at t = 0.05: the step's last evaluation is reused.
        // The loop's channels, then the plant's: the arm's joint positions `q1`, `q2`.
        let width = CHANNELS.len() + 2;
        let mut reused = vec![0.0; width];
        sys.record(0.05, &y, &mut reused);
        // After an evaluation elsewhere the same point is evaluated afresh.
        let mut dy = vec![0.0; y.len()];
        sys.rhs(0.01, &y, &mut dy).unwrap();
        let mut fresh = vec![0.0; width];
        sys.record(0.05, &y, &mut fresh);
        assert_eq!(reused[0], 0.05);
        for (k, (a, b)) in reused.iter().zip(&fresh).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "channel {k}: {a} vs {b}");
        }
        // A record at another time never reuses the step's evaluation.
        let mut other = vec![0.0; width];
        rk4.advance(&mut sys, 0.05, &mut y, 0.06).unwrap();
        sys.record(0.061, &y, &mut other);
        assert_eq!(other[0], 0.061);
    }
}

#[test]
fn a_run_that_would_record_more_rows_than_a_trace_holds_is_refused_up_front() {
    let mut c = paper_fixed_config();
    c.time.t_final_s = 1e9;
    let e = Scenario::new(c.clone()).unwrap_err();
    assert!(
        matches!(
            e,
            ScenarioError::Times(hri_sim::SimConfigError::TooManyRows { .. })
        ),
        "{e:?}"
    );
    let e = hri_config::chain(&e);
    assert!(
        e.contains("output_interval_s") && e.contains("trace rows") && e.contains("1000000000"),
        "{e}"
    );
    // With a coarser interval the rows fit, but 10¹² RK4 steps would not end: refused too.
    c.time.output_interval_s = 1e3;
    let e = Scenario::new(c.clone()).unwrap_err();
    assert_eq!(field_of(&e), Some("simulation.integrator.dt_s"), "{e:?}");
    assert!(e.to_string().contains("integration steps"), "{e}");
    // A long run within both limits is accepted (nothing is run here): 10⁵ s at 1 ms.
    c.time.t_final_s = 1e5;
    c.time.output_interval_s = 0.1;
    assert!(Scenario::new(c.clone()).is_ok());
    // The sampled loop's samples are limited the same way.
    // (With DOPRI5, so that the step count does not refuse it first.)
    c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1e5 };
    c.simulation.integrator = IntegratorConfig::Dopri5 {
        rtol: 1e-6,
        atol: 1e-9,
        h_max_s: None,
        max_steps: None,
    };
    let e = Scenario::new(c).unwrap_err();
    assert_eq!(field_of(&e), Some("simulation.loop.rate_hz"), "{e:?}");
}

/// DOPRI5's step budget (`simulation.integrator.max_steps`): a run that needs more stops with
/// a named failure instead of running on; 0 is refused naming the field.
#[test]
fn a_dopri5_run_stops_at_its_step_budget() {
    let mut c = paper_adaptive_config();
    c.time.t_final_s = 2.0;
    c.time.settle_time_s = 1.0;
    c.simulation.integrator = IntegratorConfig::Dopri5 {
        rtol: 1e-8,
        atol: 1e-10,
        h_max_s: None,
        max_steps: Some(40),
    };
    let r = Scenario::new(c.clone()).unwrap().run();
    let f = r.failure.expect("stopped at its budget");
    assert!(f.message.contains("more than 40 steps"), "{}", f.message);
    assert!(r.stats.accepted + r.stats.rejected <= 40);
    // The budget is written only when given (files written before it read the same).
    assert!(c.to_toml().contains("max_steps = 40"));
    if let IntegratorConfig::Dopri5 { max_steps, .. } = &mut c.simulation.integrator {
        *max_steps = None;
    }
    assert!(!c.to_toml().contains("max_steps"));
    let c = c
        .with_value("simulation.integrator.max_steps", toml::Value::Integer(0))
        .unwrap();
    let e = Scenario::new(c).unwrap_err();
    assert_eq!(
        field_of(&e),
        Some("simulation.integrator.max_steps"),
        "{e:?}"
    );
}

/// The field a scenario-level error names (a rule across fields, or a value out of range).
fn field_of(e: &ScenarioError) -> Option<&str> {
    match e {
        ScenarioError::Invalid { field, .. } => Some(field),
        ScenarioError::Value(v) => Some(&v.field),
        _ => None,
    }
}

#[test]
fn a_trace_is_written_whole_and_replaces_the_other_name() {
    let dir = std::env::temp_dir().join(format!("hri-write-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut c = paper_fixed_config();
    c.time.t_final_s = 0.1;
    c.time.settle_time_s = 0.05;
    let run = Scenario::new(c).unwrap().run();
    // A partial trace of an earlier run under the other name is removed.
    std::fs::write(dir.join("paper-fixed.incomplete.csv"), "t [s]\n0\n").unwrap();
    let path = write_csv(&run, &dir).unwrap();
    assert_eq!(path, dir.join("paper-fixed.csv"));
    assert!(!dir.join("paper-fixed.incomplete.csv").exists());
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), 1 + run.trace.rows());
    assert!(text.starts_with("t [s],x1 [m]"), "{}", &text[..40]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_metric_columns_are_every_field_per_axis() {
    let m = paper_fixed().run().metrics;
    let cols = m.columns();
    // Every field of the serialised figures, the arrays per axis, and nothing else.
    let serde_json::Value::Object(fields) = serde_json::to_value(m).unwrap() else {
        panic!("an object")
    };
    let mut want: Vec<(String, f64)> = Vec::new();
    for (name, v) in fields {
        match v {
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    want.push((format!("{name}{}", i + 1), x.as_f64().unwrap()));
                }
            }
            v => want.push((name, v.as_f64().unwrap())),
        }
    }
    let mut have = cols.clone();
    have.sort_by(|a, b| a.0.cmp(&b.0));
    want.sort_by(|a, b| a.0.cmp(&b.0));
    assert_eq!(have, want);
    assert_eq!(cols[0].0, "cost_c_n2s");
    let undefined = Metrics::<2>::undefined().columns();
    assert_eq!(undefined.len(), cols.len());
    assert!(undefined.iter().all(|(_, v)| v.is_nan()));
}

#[test]
fn a_noise_stream_depends_on_its_seed_and_index_alone() {
    let draw = |seed, k| Noise::stream(seed, k).uniform();
    assert_eq!(draw(1, 5), draw(1, 5));
    let firsts: std::collections::BTreeSet<u64> = (0..1000)
        .flat_map(|k| [draw(1, k).to_bits(), draw(2, k).to_bits()])
        .collect();
    assert_eq!(
        firsts.len(),
        2000,
        "every (seed, stream) pair its own sequence"
    );
    // Uniform: the mean of the first draws of 10 000 streams is 1/2 within 4 standard errors.
    let mean = (0..10_000).map(|k| draw(7, k)).sum::<f64>() / 10_000.0;
    assert!(
        (mean - 0.5).abs() < 4.0 * (1.0f64 / 12.0 / 10_000.0).sqrt(),
        "{mean}"
    );
}

#[test]
fn the_impedance_layers_are_read_from_toml_and_run_in_both_loops() {
    let layers = r#"
[outer.limits]
initial_b_r = [35.0, 35.0]
b_rate_per_s = 20.0
k_rate_per_s = 200.0
tracking_time_s = 0.05

[outer.passivity]
initial_j = 0.005
floor_j = 0.001
max_j = 0.01
band_j = 0.001
"#;
    for sampled in [false, true] {
        let mut c = ScenarioConfig::from_toml(&format!("{PAPER_ADAPTIVE_TOML}\n{layers}")).unwrap();
        c.time.t_final_s = 4.0;
        c.time.settle_time_s = 2.0;
        if sampled {
            c.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
        }
        let run = Scenario::new(c).unwrap().run();
        assert!(run.completed(), "{:?}", run.failure);
        let tank = run.trace.column(channel::TANK_J).unwrap();
        let low = tank.iter().copied().fold(f64::INFINITY, f64::min);
        // The tank starts at 5 mJ; sampled, it never goes below its floor; continuous, RK4's
        // error at the fade is far below a microjoule.
        assert!(low >= 0.001 - 1e-9, "tank at {low} J (sampled: {sampled})");
        // Sampled, storage stops at the top exactly; continuous, at the first RK4 step (1 ms)
        // that reaches it, so the level may pass it by one step's dissipation Σ B_r ẋ_b² · h.
        let col = |n| run.trace.column(n).unwrap();
        let (b1, b2) = (col(channel::B_R1), col(channel::B_R2));
        let xb_dot = |m, d| -> Vec<f64> { col(m).iter().zip(col(d)).map(|(m, d)| m - d).collect() };
        let (v1, v2) = (
            xb_dot(channel::X_M_DOT1, channel::X_D_DOT1),
            xb_dot(channel::X_M_DOT2, channel::X_D_DOT2),
        );
        let step_dissipation = (0..b1.len())
            .map(|i| 1e-3 * (b1[i] * v1[i] * v1[i] + b2[i] * v2[i] * v2[i]))
            .fold(0.0, f64::max);
        let top = if sampled {
            0.01 + 1e-12
        } else {
            0.01 + 2.0 * step_dissipation
        };
        let high = tank.iter().copied().fold(0.0, f64::max);
        assert!(
            high <= top,
            "tank at {high} J, top {top} (sampled: {sampled})"
        );
        let b = run.trace.column(channel::B_R1).unwrap();
        // |dB_r/dt| ≤ 20 per second between output samples.
        let dt = run.trace.column(channel::T).unwrap();
        for i in 1..b.len() {
            assert!((b[i] - b[i - 1]).abs() <= 20.0 * (dt[i] - dt[i - 1]) * (1.0 + 1e-9) + 1e-12);
        }
    }
    // On the fixed case the layers have nothing to act on: refused, naming the table.
    let e = ScenarioConfig::from_toml(&format!("{PAPER_FIXED_TOML}\n{layers}"))
        .map_err(|e| e.to_string())
        .and_then(|c| {
            Scenario::new(c)
                .map(|_| ())
                .map_err(|e| hri_config::chain(&e))
        })
        .unwrap_err();
    assert!(e.contains("limits"), "{e}");
    // A misspelt key is named.
    let typo = layers.replace("b_rate_per_s", "b_rate");
    let e = ScenarioConfig::from_toml(&format!("{PAPER_ADAPTIVE_TOML}\n{typo}")).unwrap_err();
    let e = hri_config::chain(&e);
    assert!(e.contains("b_rate"), "{e}");
}

// Values by path.

#[test]
fn the_paper_configurations_survive_the_round_trip() {
    for c in [paper_adaptive_config(), paper_fixed_config()] {
        let same = c
            .with_value("inner.kappa_e_m", toml::Value::Float(c.inner.kappa_e_m))
            .unwrap();
        assert_eq!(same, c);
    }
}

#[test]
fn scalars_arrays_options_and_strings_are_set() {
    let c = paper_adaptive_config();
    let d = c
        .with_value("inner.kappa_e_m", toml::Value::Float(0.8))
        .unwrap();
    assert_eq!(d.inner.kappa_e_m, 0.8);
    // A number for an array of numbers: every axis.
    let d = c
        .with_value("outer.mode.eta", toml::Value::Float(0.3))
        .unwrap();
    let ImpedanceMode::Adaptive { eta, .. } = &d.outer.mode else {
        panic!("adaptive")
    };
    assert_eq!(eta, &vec![0.3, 0.3]);
    // An integer where a float is expected, as in a file.
    let d = c.with_value("inner.k1", toml::Value::Integer(7)).unwrap();
    assert_eq!(d.inner.k1, vec![7.0, 7.0]);
    // An array sets the array.
    let arr = toml::Value::Array(vec![toml::Value::Float(0.1), toml::Value::Float(0.2)]);
    let d = c.with_value("outer.mode.eta", arr).unwrap();
    let ImpedanceMode::Adaptive { eta, .. } = &d.outer.mode else {
        panic!("adaptive")
    };
    assert_eq!(eta, &vec![0.1, 0.2]);
    // An optional field absent from the file.
    let d = c
        .with_value("disturbances.force_limit_n", toml::Value::Float(50.0))
        .unwrap();
    assert_eq!(d.disturbances.force_limit_n, Some(50.0));
    // A string.
    let d = c
        .with_value("inner.law", toml::Value::String("quadratic".into()))
        .unwrap();
    assert_ne!(d.inner.law, c.inner.law);
    assert!(Scenario::new(d).is_ok());
}

#[test]
fn many_values_at_once_are_the_values_one_after_the_other() {
    let c = paper_adaptive_config();
    let values = [
        ("inner.kappa_e_m", toml::Value::Float(0.8)),
        ("outer.mode.eta", toml::Value::Float(0.3)),
        ("inner.law", toml::Value::String("quadratic".into())),
        ("disturbances.force_limit_n", toml::Value::Float(50.0)),
    ];
    let one_by_one = values
        .iter()
        .cloned()
        .try_fold(c.clone(), |c, (p, v)| c.with_value(p, v))
        .unwrap();
    assert_eq!(c.with_values(values.iter().cloned()).unwrap(), one_by_one);
    assert_eq!(c.with_values(std::iter::empty()).unwrap(), c);
    // The error is the refused value's own, wherever it comes.
    let bad = [
        ("inner.kappa_e_m", toml::Value::Float(0.8)),
        ("inner.law", toml::Value::String("nosuch".into())),
    ];
    let e = c.with_values(bad.iter().cloned()).unwrap_err();
    assert_eq!(e, c.with_value(bad[1].0, bad[1].1.clone()).unwrap_err());
    let e = c
        .with_values([("inner.nosuch.x", toml::Value::Float(1.0))])
        .unwrap_err();
    assert!(
        matches!(e, OverrideError::NoTable { whole: None, .. }),
        "{e:?}"
    );
}

#[test]
fn values_are_read_by_their_path() {
    let c = paper_adaptive_config();
    assert_eq!(
        c.value_at("inner.network.nodes"),
        Some(toml::Value::Integer(20))
    );
    assert_eq!(c.value_at("inner.kappa_e_m"), Some(toml::Value::Float(1.0)));
    assert_eq!(
        c.value_at("outer.mode.kind"),
        Some(toml::Value::String("adaptive".into()))
    );
    assert_eq!(c.value_at("inner.nosuch"), None);
    assert_eq!(c.value_at("disturbances.force_limit_n"), None);
    assert_eq!(c.value_at(""), None);
}

#[test]
fn bad_paths_and_values_name_the_path() {
    let c = paper_adaptive_config();
    let f = toml::Value::Float(1.0);
    for (path, value, want) in [
        ("", f.clone(), "not a path"),
        ("inner..k1", f.clone(), "not a path"),
        ("inner.kappa_e_m.x", f.clone(), "no table `inner.kappa_e_m`"),
        ("nosuch.key", f.clone(), "no table `nosuch`"),
        ("inner.kappa_typo", f.clone(), "kappa_typo"),
        (
            "inner.kappa_e_m",
            toml::Value::String("big".into()),
            "inner.kappa_e_m",
        ),
        ("inner.law", f.clone(), "inner.law"),
    ] {
        let e = c.with_value(path, value).unwrap_err().to_string();
        assert!(e.contains(want), "{path}: {e}");
        assert!(e.contains(&format!("`{path}`")), "{path}: {e}");
    }
    // Ranges are the scenario's to check, with the field's name.
    let d = c
        .with_value("inner.kappa_e_m", toml::Value::Float(-1.0))
        .unwrap();
    let e = Scenario::new(d).unwrap_err();
    assert!(
        matches!(&e, crate::ScenarioError::Inner(hri_blf::ConfigError::Value(v))
            if v.field == "kappa_e_m"),
        "{e:?}"
    );
}

// The planar path.

#[test]
fn circle_derivatives_match_finite_differences() {
    let c = TrajectoryConfig::Circle {
        centre_m: [1.0, 1.0],
        radius_m: 0.5,
        angular_rate_rad_s: 1.3,
        phase_rad: 0.2,
    };
    let h = 1e-6;
    for t in [0.0, 0.7, 3.1] {
        let d = c.at(t);
        let v = (c.at(t + h).p - c.at(t - h).p) / (2.0 * h);
        let a = (c.at(t + h).v - c.at(t - h).v) / (2.0 * h);
        assert!((v - d.v).norm() < 1e-8 && (a - d.a).norm() < 1e-8);
    }
    let d = c.at(0.0);
    assert!(
        (d.p - Vector2::new(1.0 + 0.5 * 0.2f64.cos(), 1.0 + 0.5 * 0.2f64.sin())).norm() < 1e-15
    );
}

// The noise of the loop.
#[test]
fn noise_is_deterministic_and_roughly_standard() {
    let mut a = Noise::new(7);
    let mut b = Noise::new(7);
    let xs: Vec<f64> = (0..20000).map(|_| a.gaussian()).collect();
    let ys: Vec<f64> = (0..20000).map(|_| b.gaussian()).collect();
    assert_eq!(xs, ys);
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
    assert!(
        mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
        "{mean} {var}"
    );
}
