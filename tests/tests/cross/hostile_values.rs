//! Every numeric value of both paper scenario files, replaced by a hostile one (0, −1, a huge
//! or tiny magnitude, NaN, ±∞, a huge count), gives either a configuration error that names the
//! field, or a run that ends — completed or with a named failure — with finite figures of merit
//! up to its end. Never a panic, an allocation failure or a NaN where a number was promised.

use hri_scenarios::Study;
use hri_scenarios::{PAPER_ADAPTIVE_TOML, PAPER_FIXED_TOML, Scenario};
use toml::Value;

/// Paths (`a.b[2].c`) of every numeric leaf, with the leaf's key for the error check.
fn numeric_paths(v: &Value, path: &str, out: &mut Vec<(String, bool)>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                numeric_paths(v, &p, out);
            }
        }
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                numeric_paths(v, &format!("{path}[{i}]"), out);
            }
        }
        Value::Float(_) => out.push((path.to_string(), false)),
        Value::Integer(_) => out.push((path.to_string(), true)),
        _ => {}
    }
}

fn set(v: &mut Value, path: &str, new: Value) {
    let mut cur = v;
    for part in path.split('.') {
        let (key, idx) = match part.find('[') {
            Some(b) => (
                &part[..b],
                part[b + 1..part.len() - 1].parse::<usize>().ok(),
            ),
            None => (part, None),
        };
        cur = cur.get_mut(key).expect("path exists");
        if let Some(i) = idx {
            cur = cur.get_mut(i).expect("index exists");
        }
    }
    *cur = new;
}

/// The key an error should name: the last path segment without its index.
fn leaf_key(path: &str) -> &str {
    let last = path.rsplit('.').next().unwrap_or(path);
    last.split('[').next().unwrap_or(last)
}

#[test]
fn hostile_values_give_named_errors_or_finite_runs() {
    let floats = [
        0.0,
        -1.0,
        1e308,
        -1e308,
        1e-308,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let ints = [0i64, 1, -1, 1_000_000_000];
    let mut problems = Vec::new();
    let mut cases = 0usize;
    // The adaptive case once more with every optional part switched on — the sampled loop,
    // each disturbance, the human letting go, a limb mass, the projection guard — so that their
    // values are attacked too.
    let everything = format!(
        "{}\n{}",
        PAPER_ADAPTIVE_TOML.replace(
            r#"loop = { kind = "continuous" }"#,
            r#"loop = { kind = "sampled", rate_hz = 1000.0 }"#
        ),
        r#"[disturbances]
seed = 3
force_noise_n = 0.5
force_bias_n = [1.0, -1.0]
position_noise_m = 1e-4
velocity_noise_m_s = 1e-3
force_limit_n = 300.0
force_spikes = [0.5, 0.02, 20.0]
"#
    );
    assert!(everything.contains("sampled"));
    for (name, text) in [
        ("adaptive", PAPER_ADAPTIVE_TOML),
        ("fixed", PAPER_FIXED_TOML),
        ("adaptive, sampled, with everything", everything.as_str()),
    ] {
        let mut base: Value = toml::from_str(text).unwrap();
        // Short runs: one simulated second.
        set(&mut base, "time.t_final_s", Value::Float(1.0));
        set(&mut base, "time.settle_time_s", Value::Float(0.5));
        if name.contains("everything") {
            let human = base.get_mut("human").and_then(Value::as_table_mut).unwrap();
            human.insert(
                "release_s".into(),
                toml::toml! { v = [0.2, 0.4] }["v"].clone(),
            );
            human.insert(
                "limb_mass_kg".into(),
                toml::toml! { v = [0.5, 0.5] }["v"].clone(),
            );
            let outer = base.get_mut("outer").and_then(Value::as_table_mut).unwrap();
            outer.insert(
                "guard".into(),
                toml::toml! { v = { project = { b_min = 5.0, b_max = 100.0 } } }["v"].clone(),
            );
            let s = Scenario::from_toml(&toml::to_string(&base).unwrap())
                .expect("the everything case is valid");
            assert!(s.run().completed(), "the everything case runs");
        }
        let mut paths = Vec::new();
        numeric_paths(&base, "", &mut paths);
        // Every field an error may name: the sections and the full paths (without indices).
        let mut fields: Vec<String> = paths
            .iter()
            .map(|(p, _)| p.split('[').next().unwrap_or(p).to_string())
            .collect();
        fields.extend(["inner", "outer", "human", "initial", "robot", "desired"].map(String::from));
        fields.sort();
        fields.dedup();
        for (path, is_int) in &paths {
            let values: Vec<Value> = if *is_int {
                ints.iter().map(|&i| Value::Integer(i)).collect()
            } else {
                floats.iter().map(|&f| Value::Float(f)).collect()
            };
            for v in values {
                cases += 1;
                let mut doc = base.clone();
                let shown = v.to_string();
                set(&mut doc, path, v);
                let text = toml::to_string(&doc).unwrap();
                let what = format!("{name}: {path} = {shown}");
                let outcome = std::panic::catch_unwind(|| match Scenario::from_toml(&text) {
                    Err(e) => {
                        let msg = hri_config::chain(&e);
                        let names_a_field = msg.contains(leaf_key(path))
                            || fields.iter().any(|f| msg.contains(&format!("`{f}")));
                        (!names_a_field).then(|| format!("error names no field: {msg}"))
                    }
                    Ok(s) => {
                        let r = s.run();
                        let m = r.metrics;
                        let finite = [
                            m.cost_c_n2s,
                            m.max_e1_m,
                            m.max_e2_m,
                            m.peak_f_h_n,
                            m.peak_tau_n,
                            m.t_end_s,
                        ]
                        .iter()
                        .all(|x| x.is_finite());
                        (!finite).then(|| {
                            format!(
                                "non-finite metrics (failure: {:?}): {m:?}",
                                r.failure.map(|f| f.message)
                            )
                        })
                    }
                });
                match outcome {
                    Ok(None) => {}
                    Ok(Some(p)) => problems.push(format!("{what}: {p}")),
                    Err(_) => problems.push(format!("{what}: panicked")),
                }
            }
        }
    }
    assert!(cases > 1000, "{cases}");
    assert!(
        problems.is_empty(),
        "{} of {cases} cases:\n{}",
        problems.len(),
        problems.join("\n")
    );
}
