//! End-to-end tests of the paper's Section 4 study (issue: reproduction).

use hri_scenarios::Study;
use hri_scenarios::{
    IntegratorConfig, LoopConfig, Scenario, ScenarioConfig, paper_adaptive_config,
    paper_fixed_config, write_trace_csv,
};

fn run(cfg: ScenarioConfig) -> hri_scenarios::ScenarioRun {
    let r = Scenario::new(cfg).expect("valid").run();
    assert!(r.completed(), "{:?}", r.failure);
    r
}

fn short(mut c: ScenarioConfig, t: f64) -> ScenarioConfig {
    c.time.t_final_s = t;
    c
}

#[test]
fn adaptive_impedance_lowers_the_interaction_cost() {
    let f = run(paper_fixed_config());
    let a = run(paper_adaptive_config());
    assert!(
        a.metrics.cost_c_n2s < f.metrics.cost_c_n2s,
        "C adaptive {} vs fixed {}",
        a.metrics.cost_c_n2s,
        f.metrics.cost_c_n2s
    );
    // Theorem 2: the barrier is never reached (‖e1‖ < κ_e at every accepted step), and the
    // smallest margin κ_e − ‖e1‖ is the one at the largest error.
    let kappa = paper_adaptive_config().inner.kappa_e_m;
    assert_eq!(kappa, paper_fixed_config().inner.kappa_e_m);
    for r in [&f, &a] {
        assert!(r.metrics.min_barrier_margin_m > 0.0);
        assert!(
            r.metrics.max_e1_m < kappa,
            "max ‖e1‖ = {}",
            r.metrics.max_e1_m
        );
        assert!(
            (kappa - r.metrics.max_e1_m - r.metrics.min_barrier_margin_m).abs() < 1e-12,
            "margin {} against κ_e − max ‖e1‖ = {}",
            r.metrics.min_barrier_margin_m,
            kappa - r.metrics.max_e1_m
        );
        // B_r stays positive: the reference model stays Hurwitz.
        assert!(r.metrics.min_b_r.iter().all(|&b| b > 0.0));
    }
    // The fixed case really is fixed.
    assert_eq!(f.metrics.min_b_r, f.metrics.max_b_r);
}

#[test]
fn rk4_and_dopri5_agree_on_c() {
    for base in [paper_fixed_config(), paper_adaptive_config()] {
        let base = short(base, 20.0);
        let mut d = base.clone();
        d.simulation.integrator = IntegratorConfig::Dopri5 {
            rtol: 1e-8,
            atol: 1e-10,
            h_max_s: None,
            max_steps: None,
        };
        let (a, b) = (run(base), run(d));
        let rel = (a.metrics.cost_c_n2s - b.metrics.cost_c_n2s).abs() / b.metrics.cost_c_n2s;
        assert!(rel < 1e-4, "{}: rel {rel:e}", a.name);
    }
}

/// The sampled-data loop (ZOH torque, Euler-updated controller states) differs from the
/// continuous one by O(T): at T = 1 ms the controller's time constants (1/K1 = 0.1 s, the
/// reference model's 2/B_r ≈ 0.05 s) are 50-100 T, so a first-order error of a few 1e-4 in C is
/// expected (measured: 1e-4 fixed, 3e-4 adaptive over 50 s). 2e-3 leaves a margin of ~6 while
/// still failing for a lost or doubled sample (which shifts C by several percent).
#[test]
fn continuous_and_sampled_1khz_agree() {
    for base in [paper_fixed_config(), paper_adaptive_config()] {
        let base = short(base, 20.0);
        let mut s = base.clone();
        s.simulation.loop_kind = LoopConfig::Sampled { rate_hz: 1000.0 };
        let (c, d) = (run(base), run(s));
        let rel = (c.metrics.cost_c_n2s - d.metrics.cost_c_n2s).abs() / c.metrics.cost_c_n2s;
        assert!(rel < 2e-3, "{}: rel {rel:e}", c.name);
        let de = (c.metrics.max_e2_m - d.metrics.max_e2_m).abs();
        assert!(de < 1e-3, "max e2 differs by {de}");
    }
}

#[test]
fn same_config_gives_bit_identical_csv() {
    let dir = std::env::temp_dir().join(format!("hri-det-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut bytes = Vec::new();
    for k in 0..2 {
        let r = run(short(paper_adaptive_config(), 5.0));
        let p = dir.join(format!("run{k}.csv"));
        write_trace_csv(&r.trace, &p).unwrap();
        bytes.push(std::fs::read(&p).unwrap());
    }
    assert_eq!(bytes[0], bytes[1]);
    let text = String::from_utf8(bytes[0].clone()).unwrap();
    assert!(text.starts_with("t [s],x1 [m],x2 [m]"), "header with units");
    std::fs::remove_dir_all(&dir).ok();
}

/// The canonical figures of merit, against the values stored for `cargo xtask reproduce
/// --check` (xtask/expected.json: measured with the canonical assumptions, RK4 at 1 ms; see the
/// file's `source`).
#[test]
fn canonical_figures_of_merit_regression() {
    let exp: serde_json::Value =
        serde_json::from_str(include_str!("../../../xtask/expected.json")).unwrap();
    for cfg in [paper_fixed_config(), paper_adaptive_config()] {
        let r = run(cfg);
        let m = serde_json::to_value(r.metrics).unwrap();
        let fields = exp["scenarios"][&r.name]
            .as_object()
            .expect("expected values");
        for (key, tol) in fields {
            let (name, idx) = match key.split_once('[') {
                Some((n, i)) => (n, Some(i.trim_end_matches(']').parse::<usize>().unwrap())),
                None => (key.as_str(), None),
            };
            let got = match idx {
                Some(i) => m[name][i].as_f64().unwrap(),
                None => m[name].as_f64().unwrap(),
            };
            let want = tol["value"].as_f64().unwrap();
            let rel_tol = tol["rel_tol"].as_f64().unwrap();
            let rel = (got - want).abs() / want.abs().max(1e-12);
            assert!(
                rel <= rel_tol,
                "{}.{key}: {got} vs {want} (rel {rel:e})",
                r.name
            );
        }
    }
}

#[test]
fn a_start_outside_the_hurwitz_region_is_refused_by_name() {
    let mut c = short(paper_adaptive_config(), 3.0);
    if let hri_impedance::ImpedanceMode::Adaptive { network, .. } = &mut c.outer.mode {
        network.initial_weight = -0.5; // B_r(0) = Ŵ2(0) Σh2 < 0
    }
    // Without the projection guard, a non-positive Ŵ2(0) is a configuration error naming the
    // field (it used to build and fault at t = 0 against the outer loop).
    let e = Scenario::new(c.clone()).unwrap_err();
    assert!(
        matches!(&e, hri_scenarios::ScenarioError::Outer(hri_impedance::ConfigError::Value(v))
            if v.field == "mode.network.initial_weight"
                && v.problem == hri_config::Problem::NotPositive(-0.5)),
        "{e:?}"
    );
    // With the projection guard it is allowed: B̂_r is clamped into [b_min, b_max].
    c.outer.guard = hri_impedance::HurwitzGuard::Project {
        b_min: 1.0,
        b_max: 100.0,
    };
    let r = Scenario::new(c).expect("builds").run();
    assert!(
        r.metrics.min_b_r.iter().all(|&b| b >= 1.0),
        "{:?}",
        r.metrics.min_b_r
    );
}

#[test]
fn a_mid_run_fault_keeps_the_trace_and_names_the_signal() {
    // A force-sensor spike of 5 kN at t = 1 s: f_H enters Z2 so far outside the centres that
    // every activation h2 underflows and B̂_r = Ŵ2ᵀh2 collapses to 0 (Hurwitz lost); a typed
    // fault with its time, and the rows before it are kept.
    let mut c = short(paper_adaptive_config(), 3.0);
    c.disturbances.force_spikes = Some([1.0, 0.05, 5000.0]);
    let r = Scenario::new(c).expect("builds").run();
    let f = r.failure.expect("must fault");
    assert!(
        f.message.contains("Hurwitz") && f.message.contains("t = 1 s"),
        "{}",
        f.message
    );
    assert!(f.t_s >= 1.0 && f.t_s < 1.1, "t = {}", f.t_s);
    assert!(r.trace.rows() >= 100, "rows kept: {}", r.trace.rows());
    let t_last = r.trace.row(r.trace.rows() - 1)[0];
    assert!(t_last <= f.t_s);
    assert!(r.metrics.t_end_s <= f.t_s);
}

#[test]
fn driving_the_arm_through_a_singularity_is_a_typed_fault() {
    // A desired circle through the base (|x_d| = 0 at t = π s): with L1 = L2 the arm must fold
    // (q2 → ±π, det J = L1 L2 sin q2 → 0). With a conservative singularity threshold of 0.3 m²
    // the plant reports a typed `Singular` fault with its time; the trace before it has no NaN.
    let mut c = short(paper_fixed_config(), 10.0);
    c.desired = hri_scenarios::TrajectoryConfig::Circle {
        centre_m: [0.5, 0.0],
        radius_m: 0.5,
        angular_rate_rad_s: 1.0,
        phase_rad: 0.0,
    };
    c.initial.x_m = [1.0, 0.05];
    c.robot.arm.singularity_tol_m2 = 0.3;
    let r = Scenario::new(c).expect("builds").run();
    let f = r.failure.expect("must fault");
    assert!(
        f.message.contains("plant") && f.message.contains("singular"),
        "{}",
        f.message
    );
    assert!(f.t_s > 0.5 && f.t_s < 10.0, "t = {}", f.t_s);
    for row in r.trace.iter_rows() {
        assert!(row.iter().all(|v| v.is_finite()), "NaN in a trace row");
    }
}

/// The planar study runs on the generic closed loop (plant and controller as two systems, any
/// arm, any task dimension) and gives the C that `xtask/expected.json` recorded from the loop
/// written for the planar arm alone, to 1e-9.
#[test]
fn the_generic_loop_gives_the_recorded_c() {
    let expected: serde_json::Value =
        serde_json::from_str(include_str!("../../../xtask/expected.json")).unwrap();
    for cfg in [paper_fixed_config(), paper_adaptive_config()] {
        let want = expected["scenarios"][&cfg.name]["cost_c_n2s"]["value"]
            .as_f64()
            .unwrap();
        let got = run(cfg.clone()).metrics.cost_c_n2s;
        assert!(
            (got - want).abs() <= 1e-9 * want,
            "{}: C = {got}, recorded {want}",
            cfg.name
        );
    }
}
