//! The properties the fuzz targets check, as plain functions on bytes: the libFuzzer targets in
//! `fuzz/` (run by `cargo xtask fuzz`, nightly) call them on generated inputs, and
//! `tests/regressions.rs` (stable, part of `cargo test`) replays every input kept in
//! `regressions/`. Each function panics only when the property fails.
//!
//! * [`scenario_toml`]: any text → read and validate a scenario, planar or on an arm in 3-D:
//!   an error or a scenario, never a panic.
//! * [`cascade_step`]: any bytes → `f64` bit patterns for the time and every measured signal of
//!   a sequence of samples into the supervised controller: never a panic, never a non-finite
//!   command; and the bare `Cascade::step` returns an error or a finite command — for the
//!   paper's loops and for the loops with every layer beyond the paper on (projection, rate
//!   limits, energy tank, command limit); `Cascade::step_with`, told of an arbitrary actuator
//!   shortfall, likewise.
//! * [`urdf`]: any text → load a 2-, 6- or 7-joint chain: an error or a chain whose mass matrix
//!   at the zero posture is finite; and the chain to every link of the description as an arm
//!   scenario reads it (the joint count found at run time): an error or a chain.

use hri_cascade::nalgebra::Vector2;
use hri_cascade::{
    Cascade, EnergyTank, HurwitzGuard, ImpedanceConfig, ImpedanceLimits, ImpedanceLoop, InnerLoop,
    InnerLoopConfig, OuterSignals, Period, Supervised, WatchdogConfig,
};
use hri_manipulator::{ChainData, SerialChain};
use hri_scenarios::{Study, StudyConfig};
use hri_urdf::{ChainOptions, FromUrdf};

/// Scenario text: read, validate, and (when valid and short) never panic building the run.
pub fn scenario_toml(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if hri_arm::is_arm_scenario(text) {
        if let Ok(cfg) = hri_arm::ArmScenarioConfig::from_toml(text) {
            let _ = hri_arm::ArmScenario::new(cfg);
        }
    } else if let Ok(cfg) = hri_scenarios::ScenarioConfig::from_toml(text) {
        let _ = hri_scenarios::Scenario::new(cfg);
    }
}

fn f64s(data: &[u8]) -> impl Iterator<Item = f64> + '_ {
    data.chunks_exact(8).map(|c| {
        let mut b = [0u8; 8];
        b.copy_from_slice(c);
        f64::from_bits(u64::from_le_bytes(b))
    })
}

/// The paper's loops at 1 kHz, and the same with every layer beyond the paper switched on: the
/// projection guard, the rate limits on the impedance in use, the energy tank, the inner loop's
/// command limit.
fn cascades() -> [Cascade<2>; 2] {
    let plain = (
        InnerLoop::<2>::new(&InnerLoopConfig::paper()),
        ImpedanceLoop::<2>::new(&ImpedanceConfig::paper_adaptive()),
    );
    let mut ic = InnerLoopConfig::paper();
    ic.command_limit_n = Some(vec![400.0, 400.0]);
    let oc = ImpedanceConfig {
        guard: HurwitzGuard::Project {
            b_min: 5.0,
            b_max: 100.0,
        },
        limits: Some(ImpedanceLimits {
            initial_b_r: vec![35.0, 35.0],
            b_rate_per_s: 20.0,
            k_rate_per_s: Some(200.0),
            tracking_time_s: 0.05,
        }),
        passivity: Some(EnergyTank {
            initial_j: 0.005,
            floor_j: 0.001,
            max_j: 0.01,
            band_j: 0.001,
        }),
        ..ImpedanceConfig::paper_adaptive()
    };
    let layered = (InnerLoop::<2>::new(&ic), ImpedanceLoop::<2>::new(&oc));
    [plain, layered].map(|loops| {
        let (Ok(inner), Ok(outer)) = loops else {
            panic!("the fuzzed loops are valid");
        };
        Cascade::new(outer, inner, Period::constant(1e-3))
    })
}

/// Bytes as samples of 13 `f64` each (`t`, then `x`, `ẋ`, `x_d`, `ẋ_d`, `ẍ_d`, `f_H` on two
/// axes) into a supervised and a bare cascade, of the paper's loops and of the loops with every
/// layer beyond the paper on, at 1 kHz.
pub fn cascade_step(data: &[u8]) {
    let values: Vec<f64> = f64s(data).collect();
    for cascade in cascades() {
        samples_into(cascade, &values);
    }
}

fn samples_into(cascade: Cascade<2>, values: &[f64]) {
    let Ok(sup) = Supervised::new(cascade.clone(), &WatchdogConfig::default()) else {
        panic!("the default watchdog is valid");
    };
    let (Ok(mut st), Ok(mut bare), Ok(mut held)) = (
        sup.initial_state(&[0.0, 0.0], &[0.0, 0.0]),
        cascade.initial_state(&[0.0, 0.0], &[0.0, 0.0]),
        cascade.initial_state(&[0.0, 0.0], &[0.0, 0.0]),
    ) else {
        panic!("the zero start is valid");
    };
    for s in values.chunks_exact(13) {
        let v = |i: usize| Vector2::new(s[1 + 2 * i], s[2 + 2 * i]);
        let signals = OuterSignals {
            x: v(0),
            x_dot: v(1),
            x_d: v(2),
            x_d_dot: v(3),
            x_d_ddot: v(4),
            f_h: v(5),
        };
        let c = sup.step(s[0], &signals, &mut st);
        assert!(
            c.tau.iter().all(|x| x.is_finite()),
            "the supervised step commanded {:?} on {signals:?} at t = {}",
            c.tau,
            s[0]
        );
        if let Ok((_, io)) = cascade.step(s[0], &signals, &mut bare) {
            assert!(
                io.tau.iter().all(|x| x.is_finite()),
                "Cascade::step returned Ok with {:?} on {signals:?}",
                io.tau
            );
        }
        // The same samples to an actuator that falls short by the sample's `ẍ_d` values (any
        // bit pattern, NaN and infinities included).
        let shortfall = v(4);
        if let Ok((_, io)) = cascade.step_with(s[0], &signals, &mut held, |_| shortfall) {
            assert!(
                io.tau.iter().all(|x| x.is_finite()),
                "Cascade::step_with returned Ok with {:?} on {signals:?}, shortfall {shortfall:?}",
                io.tau
            );
        }
    }
}

fn chain<const N: usize>(text: &str, end_link: &str) {
    if let Ok(c) = SerialChain::<N>::from_urdf_str(text, &ChainOptions::to_link(end_link)) {
        let m = c.crba(&mut ChainData::new(), &nalgebra::SVector::<f64, N>::zeros());
        assert!(
            m.iter().all(|x| x.is_finite()),
            "a loaded chain has a non-finite M: {m}"
        );
    }
}

/// URDF text: a 2-joint chain to `tip`, the Panda's 7 to `panda_hand_tcp` (fingers not locked:
/// an error unless the text has no fingers) and the UR5's 6 to `tool0`.
pub fn urdf(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    chain::<2>(text, "tip");
    chain::<6>(text, "tool0");
    chain::<7>(text, "panda_hand_tcp");
    let _ = SerialChain::<7>::from_urdf_str(text, &hri_urdf::panda_options());
    // The count read at run time, to every link of the description.
    if let Ok(d) = hri_urdf::Description::parse(text) {
        for link in links(text) {
            let options = ChainOptions::to_link(link);
            if let Ok(joints) = d.chain_joints(&options) {
                counted::<3>(&d, &options, joints.len());
                counted::<5>(&d, &options, joints.len());
            }
            visuals(&d, &options);
        }
    }
}

/// The visual primitives along a chain: every one found has a finite placement, positive
/// finite sizes and a colour in [0, 1].
fn visuals(d: &hri_urdf::Description, options: &ChainOptions) {
    let Ok(v) = d.visuals(options) else { return };
    for s in &v.shapes {
        let p = &s.placement;
        assert!(
            p.translation
                .iter()
                .chain(p.rotation.iter())
                .all(|x| x.is_finite()),
            "a visual of `{}` has a non-finite placement",
            s.link
        );
        let sizes: Vec<f64> = match s.shape {
            hri_urdf::Primitive::Box { size_m } => size_m.to_vec(),
            hri_urdf::Primitive::Cylinder { radius_m, length_m }
            | hri_urdf::Primitive::Capsule { radius_m, length_m } => vec![radius_m, length_m],
            hri_urdf::Primitive::Sphere { radius_m } => vec![radius_m],
        };
        assert!(sizes.iter().all(|x| x.is_finite() && *x > 0.0), "{s:?}");
        assert!(
            s.rgba.iter().flatten().all(|c| (0.0..=1.0).contains(c)),
            "{s:?}"
        );
    }
}

/// A chain of `N` joints where `found` were counted: refused unless `N == found`.
fn counted<const N: usize>(d: &hri_urdf::Description, options: &ChainOptions, found: usize) {
    let chain = d.chain::<N>(options);
    assert!(
        N == found || chain.is_err(),
        "a chain of {found} joints built with {N}"
    );
}

/// The names of the `<link name="...">` elements of `text` (a few, for the property above).
fn links(text: &str) -> Vec<String> {
    text.match_indices("<link name=\"")
        .filter_map(|(i, m)| {
            let rest = &text[i + m.len()..];
            rest.find('"').map(|e| rest[..e].to_owned())
        })
        .take(16)
        .collect()
}
