//! The wrist sensor's pipeline against what it must do: the tool's weight removed exactly at
//! every orientation, a zeroed bias zero, the filter's textbook step response and −3 dB at its
//! cut-off, the dead-band's, and bad input refused or faulted with its field.

use hri_sensing::{BiasConfig, PipelineState, SensorFault, WrenchPipeline, WrenchSensorConfig};
use nalgebra::{Matrix3, Vector3, Vector6};
use proptest::prelude::*;

fn config() -> WrenchSensorConfig {
    WrenchSensorConfig {
        rate_hz: 1000.0,
        bias: BiasConfig::Given {
            wrench_n_nm: [1.5, -0.7, 3.0, 0.05, -0.02, 0.1],
        },
        tool_mass_kg: 0.8,
        tool_com_m: [0.01, -0.02, 0.06],
        tool_point_m: [0.0, 0.0, 0.1],
        gravity_m_s2: [0.0, 0.0, -9.81],
        cutoff_hz: None,
        dead_band_n: 0.0,
        dead_band_n_m: 0.0,
    }
}

/// What the sensor reads with the human's wrench `[f; τ_p]` (base frame, the torque about the
/// tool point) on the tool at orientation `r`: the wrench at the sensor in its frame, the
/// tool's weight and the bias added.
fn reading(p: &WrenchPipeline, r: &Matrix3<f64>, f: Vector3<f64>, tau_p: Vector3<f64>) -> [f64; 6] {
    let c = p.config();
    let (fs, taus) = (r.transpose() * f, r.transpose() * tau_p);
    let tau_s = taus + Vector3::from(c.tool_point_m).cross(&fs);
    let bias = match c.bias {
        BiasConfig::Given { wrench_n_nm } => Vector6::from(wrench_n_nm),
        BiasConfig::ZeroAt { .. } => Vector6::zeros(),
    };
    let w = Vector6::new(fs.x, fs.y, fs.z, tau_s.x, tau_s.y, tau_s.z) + p.tool_weight(r) + bias;
    w.into()
}

proptest! {
    #[test]
    fn the_tools_weight_is_removed_at_every_orientation(
        axis in prop::array::uniform3(-3.0..3.0f64),
        f in prop::array::uniform3(-20.0..20.0f64),
        tau in prop::array::uniform3(-2.0..2.0f64),
    ) {
        let p = WrenchPipeline::new(&config()).unwrap();
        let r = hri_so3::exp(&Vector3::from(axis));
        let (f, tau) = (Vector3::from(f), Vector3::from(tau));
        let mut st = p.initial_state();
        let out = p.step(&mut st, 0.0, &reading(&p, &r, f, tau), &r).unwrap();
        prop_assert!(out.zeroed);
        let want = Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z);
        prop_assert!((out.wrench - want).amax() < 1e-12, "{} against {}", out.wrench, want);
    }
}

#[test]
fn the_weight_turns_with_the_tool() {
    let p = WrenchPipeline::new(&config()).unwrap();
    // Upright, the tool pulls straight down along the sensor's z with m g.
    let w = p.tool_weight(&Matrix3::identity());
    assert!((w[2] + 0.8 * 9.81).abs() < 1e-12 && w[0] == 0.0 && w[1] == 0.0);
    // Upside down, it pushes along the sensor's +z.
    let flip = hri_so3::exp(&Vector3::new(std::f64::consts::PI, 0.0, 0.0));
    assert!((p.tool_weight(&flip)[2] - 0.8 * 9.81).abs() < 1e-12);
}

#[test]
fn a_zeroed_sensor_reads_zero_and_then_the_human() {
    let c = WrenchSensorConfig {
        bias: BiasConfig::ZeroAt { t_s: 0.5 },
        ..config()
    };
    let p = WrenchPipeline::new(&c).unwrap();
    let mut st = p.initial_state();
    assert_eq!(st.bias, None);
    let r = hri_so3::exp(&Vector3::new(0.3, -0.2, 0.1));
    // An unknown bias on the sensor, the tool resting: before the moment, zero and not zeroed.
    let unknown = Vector6::new(2.0, -1.0, 0.5, 0.1, 0.0, -0.05);
    let resting: [f64; 6] = (p.tool_weight(&r) + unknown).into();
    let out = p.step(&mut st, 0.2, &resting, &r).unwrap();
    assert!(!out.zeroed && out.wrench == Vector6::zeros());
    // At the moment: zeroed, and zero.
    let out = p.step(&mut st, 0.5, &resting, &r).unwrap();
    assert!(out.zeroed && out.wrench.amax() < 1e-12, "{}", out.wrench);
    // Then the human's push comes through, at another orientation.
    let r2 = hri_so3::exp(&Vector3::new(-0.4, 0.5, 0.2));
    let f = Vector3::new(3.0, -4.0, 5.0);
    let push: [f64; 6] = (Vector6::from(reading(&p, &r2, f, Vector3::zeros())) + unknown).into();
    let out = p.step(&mut st, 0.6, &push, &r2).unwrap();
    assert!((out.wrench - Vector6::new(3.0, -4.0, 5.0, 0.0, 0.0, 0.0)).amax() < 1e-12);
    // The state saves and restores.
    let text = serde_json_like(&st);
    assert!(text.contains("bias"));
    let flat = st.to_values();
    assert_eq!(PipelineState::from_values("state", &flat).unwrap(), st);
    let mut bad = flat;
    bad[7] = 2.0;
    let e = PipelineState::from_values("state", &bad).unwrap_err();
    assert_eq!(e.field, "state[7]", "{e}");
    assert!(PipelineState::from_values("state", &flat[..13]).is_err());
}

fn serde_json_like(st: &PipelineState) -> String {
    toml::to_string(st).unwrap()
}

#[test]
fn the_filter_has_its_textbook_step_response_and_minus_3_db_at_its_cut_off() {
    let fc = 10.0;
    let c = WrenchSensorConfig {
        cutoff_hz: Some(fc),
        tool_mass_kg: 0.0,
        bias: BiasConfig::Given {
            wrench_n_nm: [0.0; 6],
        },
        tool_point_m: [0.0; 3],
        ..config()
    };
    let p = WrenchPipeline::new(&c).unwrap();
    let r = Matrix3::identity();
    let dt = 1.0 / c.rate_hz;
    // A step at the second sample: after the time constant 1/(2π f_c), 1 − 1/e of it.
    let mut st = p.initial_state();
    p.step(&mut st, 0.0, &[0.0; 6], &r).unwrap();
    let tau_c = 1.0 / (2.0 * std::f64::consts::PI * fc);
    let mut y = 0.0;
    let mut k = 0usize;
    while (k as f64) * dt < tau_c - 1e-12 {
        k += 1;
        y = p
            .step(&mut st, k as f64 * dt, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], &r)
            .unwrap()
            .wrench[0];
    }
    let exact = 1.0 - (-(k as f64) * dt / tau_c).exp();
    assert!((y - exact).abs() < 1e-12, "{y} against {exact}");
    assert!((exact - (1.0 - (-1.0f64).exp())).abs() < 0.02);
    // A sine at the cut-off: −3 dB (the discrete filter's −3.01 dB within 0.05 dB at 1 kHz).
    let mut st = p.initial_state();
    let w = 2.0 * std::f64::consts::PI * fc;
    let (mut peak, n) = (0.0f64, 4000);
    for k in 0..n {
        let t = k as f64 * dt;
        let out = p
            .step(&mut st, t, &[0.0, 0.0, (w * t).sin(), 0.0, 0.0, 0.0], &r)
            .unwrap();
        if k > n / 2 {
            peak = peak.max(out.wrench[2].abs());
        }
    }
    let db = 20.0 * peak.log10();
    assert!((db + 3.0103).abs() < 0.05, "{db} dB at the cut-off");
}

#[test]
fn the_dead_band_zeroes_within_and_shrinks_beyond() {
    let c = WrenchSensorConfig {
        dead_band_n: 1.0,
        dead_band_n_m: 0.1,
        tool_mass_kg: 0.0,
        bias: BiasConfig::Given {
            wrench_n_nm: [0.0; 6],
        },
        tool_point_m: [0.0; 3],
        ..config()
    };
    let p = WrenchPipeline::new(&c).unwrap();
    let r = Matrix3::identity();
    let mut st = p.initial_state();
    let out = p
        .step(&mut st, 0.0, &[0.6, 0.0, 0.7, 0.05, 0.0, 0.0], &r)
        .unwrap();
    assert_eq!(out.wrench, Vector6::zeros());
    let out = p
        .step(&mut st, 0.001, &[3.0, 0.0, 4.0, 0.0, 0.3, 0.0], &r)
        .unwrap();
    // ‖f‖ = 5 less the band 1: 4 along the same direction; the torque 0.3 less 0.1.
    assert!((out.wrench - Vector6::new(2.4, 0.0, 3.2, 0.0, 0.2, 0.0)).amax() < 1e-12);
}

#[test]
fn bad_input_is_refused_naming_the_field_and_a_bad_reading_is_a_fault() {
    let refused = |c: WrenchSensorConfig, field: &str| {
        let e = WrenchPipeline::new(&c).unwrap_err();
        assert_eq!(e.field, field, "{e}");
    };
    refused(
        WrenchSensorConfig {
            cutoff_hz: Some(500.0),
            ..config()
        },
        "cutoff_hz",
    );
    refused(
        WrenchSensorConfig {
            cutoff_hz: Some(-1.0),
            ..config()
        },
        "cutoff_hz",
    );
    refused(
        WrenchSensorConfig {
            tool_mass_kg: -0.1,
            ..config()
        },
        "tool_mass_kg",
    );
    refused(
        WrenchSensorConfig {
            rate_hz: 0.0,
            ..config()
        },
        "rate_hz",
    );
    refused(
        WrenchSensorConfig {
            dead_band_n: -1.0,
            ..config()
        },
        "dead_band_n",
    );
    refused(
        WrenchSensorConfig {
            bias: BiasConfig::ZeroAt { t_s: -1.0 },
            ..config()
        },
        "bias.t_s",
    );
    refused(
        WrenchSensorConfig {
            tool_com_m: [0.0, f64::NAN, 0.0],
            ..config()
        },
        "tool_com_m[1]",
    );
    let e = WrenchPipeline::new(&WrenchSensorConfig {
        cutoff_hz: Some(500.0),
        ..config()
    })
    .unwrap_err();
    assert!(e.to_string().contains("Nyquist"), "{e}");
    // A centre of mass of the wrong length, and an unknown field, in a file.
    let text = |com: &str| {
        format!(
            "rate_hz = 1000.0\ntool_mass_kg = 1.0\ntool_com_m = {com}\n[bias]\nkind = \"zero_at\"\nt_s = 0.0\n"
        )
    };
    let e = toml::from_str::<WrenchSensorConfig>(&text("[0.0, 0.1]")).unwrap_err();
    assert!(
        e.to_string().contains("tool_com_m") || e.to_string().contains("3"),
        "{e}"
    );
    assert!(toml::from_str::<WrenchSensorConfig>(&text("[0.0, 0.1, 0.0]")).is_ok());
    let e = toml::from_str::<WrenchSensorConfig>(&format!("{}mass = 1\n", text("[0.0, 0.0, 0.0]")))
        .unwrap_err();
    assert!(e.to_string().contains("mass"), "{e}");
    // A NaN in the reading: a fault naming the component, the state untouched.
    let p = WrenchPipeline::new(&WrenchSensorConfig {
        cutoff_hz: Some(20.0),
        ..config()
    })
    .unwrap();
    let mut st = p.initial_state();
    p.step(&mut st, 0.0, &[1.0; 6], &Matrix3::identity())
        .unwrap();
    let before = st;
    let e = p
        .step(
            &mut st,
            0.001,
            &[1.0, 1.0, f64::NAN, 1.0, 1.0, 1.0],
            &Matrix3::identity(),
        )
        .unwrap_err();
    assert!(
        matches!(
            e,
            SensorFault::NonFinite {
                what: "reading",
                index: 2,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(st, before);
    assert!(e.to_string().contains("reading[2]"), "{e}");
    let mut r = Matrix3::identity();
    r[(1, 1)] = f64::INFINITY;
    let e = p.step(&mut st, 0.002, &[1.0; 6], &r).unwrap_err();
    assert!(
        matches!(
            e,
            SensorFault::NonFinite {
                what: "rotation",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(matches!(
        p.step(&mut st, f64::NAN, &[1.0; 6], &Matrix3::identity()),
        Err(SensorFault::Time(_))
    ));
}
