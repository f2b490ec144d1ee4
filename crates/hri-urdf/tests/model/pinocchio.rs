//! The serial-chain algorithms against Pinocchio, at 100 random states of each bundled arm and
//! 30 of each test arm (`tests/robots`):
//! forward kinematics of every body and link frame, the tool point, its Jacobian and `J̇ q̇`
//! (and the whole tool frame's: its rotation, the 6-row Jacobian and `J̇₆ q̇`),
//! `M`, the nonlinear effects, `G`, RNEA, ABA, the Coriolis matrix and the energies, to 1e-9
//! relative. The fixtures are committed JSON made by `tests/fixtures/make_pinocchio_fixtures.py`
//! (which says how to regenerate them); no Python is needed here.

use hri_manipulator::{ChainData, SerialChain};
use hri_urdf::{ChainOptions, FromUrdf};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use serde_json::Value;

const TOL: f64 = 1e-9;

fn fixture(name: &str) -> Value {
    let path = format!(
        "{}/tests/fixtures/pinocchio_{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn vector(v: &Value) -> DVector<f64> {
    DVector::from_iterator(
        v.as_array().unwrap().len(),
        v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()),
    )
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<DVector<f64>> = v.as_array().unwrap().iter().map(vector).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// `max |a − b| / max(1, max |b|)`: relative to the reference's scale, absolute near zero.
fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).abs().max() / b.abs().max().max(1.0)
}

fn dyn_m<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

fn dyn_v<const R: usize>(v: &SVector<f64, R>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, 1, v.as_slice())
}

fn col(v: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(v.len(), 1, v.as_slice())
}

fn options(f: &Value) -> ChainOptions {
    let mut o = ChainOptions::to_link(f["end_link"].as_str().unwrap());
    let off = vector(&f["tool_offset_m"]);
    o.tool_offset_m = [off[0], off[1], off[2]];
    let g = vector(&f["gravity_m_s2"]);
    o.gravity_m_s2 = [g[0], g[1], g[2]];
    for (k, v) in f["locked_joints"].as_object().unwrap() {
        o.locked_joints.insert(k.clone(), v.as_f64().unwrap());
    }
    o
}

fn check<const N: usize>(name: &str, urdf: &str) {
    let f = fixture(name);
    // The fixture was made from the description bundled here.
    use sha2::Digest;
    let hash: String = sha2::Sha256::digest(urdf.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(
        f["urdf_sha256"].as_str().unwrap(),
        hash,
        "{name}: fixture of another URDF"
    );
    let chain = SerialChain::<N>::from_urdf_str(urdf, &options(&f)).unwrap();
    let joints: Vec<&str> = f["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j.as_str().unwrap())
        .collect();
    let ours: Vec<&str> = chain.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(ours, joints);
    let states = f["states"].as_array().unwrap();
    assert!(states.len() >= 30);
    let d = &mut ChainData::new();
    let mut worst: Vec<(&str, f64)> = Vec::new();
    let mut note = |what: &'static str, e: f64, k: usize| {
        assert!(e < TOL, "{name} state {k}: {what} differs by {e:e}");
        match worst.iter_mut().find(|(w, _)| *w == what) {
            Some((_, m)) => *m = m.max(e),
            None => worst.push((what, e)),
        }
    };
    let mut frames_checked = 0;
    for (k, s) in states.iter().enumerate() {
        let q = SVector::<f64, N>::from_iterator(vector(&s["q"]).iter().copied());
        let v = SVector::<f64, N>::from_iterator(vector(&s["v"]).iter().copied());
        let a = SVector::<f64, N>::from_iterator(vector(&s["a"]).iter().copied());
        let tau = SVector::<f64, N>::from_iterator(vector(&s["tau"]).iter().copied());

        let kin = chain.forward_kinematics(d, &q);
        for (i, b) in s["bodies"].as_array().unwrap().iter().enumerate() {
            let p = kin.body(i);
            note(
                "body rotation",
                rel_err(&dyn_m(&p.rotation), &matrix(&b["rotation"])),
                k,
            );
            note(
                "body translation",
                rel_err(&dyn_v(&p.translation), &col(&vector(&b["translation"]))),
                k,
            );
        }
        if let Some(frames) = s.get("frames").and_then(Value::as_object) {
            for (fname, b) in frames {
                // Pinocchio's root frame "universe" has no link of that name.
                let Some(idx) = chain.frame_index(fname) else {
                    continue;
                };
                let p = kin.frame(idx);
                note(
                    "frame rotation",
                    rel_err(&dyn_m(&p.rotation), &matrix(&b["rotation"])),
                    k,
                );
                note(
                    "frame translation",
                    rel_err(&dyn_v(&p.translation), &col(&vector(&b["translation"]))),
                    k,
                );
                frames_checked += 1;
            }
        }
        note(
            "tool position",
            rel_err(
                &dyn_v(&kin.tool_position()),
                &col(&vector(&s["tool_position"])),
            ),
            k,
        );
        note(
            "jacobian",
            rel_err(&dyn_m(&chain.tool_jacobian(d, &q)), &matrix(&s["jacobian"])),
            k,
        );
        note(
            "J̇ q̇",
            rel_err(
                &dyn_v(&chain.tool_acceleration_bias(d, &q, &v)),
                &col(&vector(&s["jdot_qd"])),
            ),
            k,
        );
        // The whole tool frame (beyond the paper): its axes, the 6-row Jacobian and J̇₆q̇.
        note(
            "tool rotation",
            rel_err(
                &dyn_m(&chain.tool_placement(d, &q).rotation),
                &matrix(&s["tool_rotation"]),
            ),
            k,
        );
        note(
            "jacobian6",
            rel_err(
                &dyn_m(&chain.tool_jacobian6(d, &q)),
                &matrix(&s["jacobian6"]),
            ),
            k,
        );
        note(
            "J̇₆ q̇",
            rel_err(
                &dyn_v(&chain.tool_acceleration_bias6(d, &q, &v)),
                &col(&vector(&s["jdot_qd6"])),
            ),
            k,
        );
        note(
            "mass matrix",
            rel_err(&dyn_m(&chain.crba(d, &q)), &matrix(&s["mass_matrix"])),
            k,
        );
        note(
            "nonlinear effects",
            rel_err(
                &dyn_v(&chain.nonlinear_effects(d, &q, &v)),
                &col(&vector(&s["nonlinear_effects"])),
            ),
            k,
        );
        note(
            "gravity",
            rel_err(
                &dyn_v(&chain.gravity_torque(d, &q)),
                &col(&vector(&s["gravity"])),
            ),
            k,
        );
        note(
            "rnea",
            rel_err(
                &dyn_v(&chain.rnea(d, &q, &v, &a)),
                &col(&vector(&s["rnea"])),
            ),
            k,
        );
        note(
            "aba",
            rel_err(
                &dyn_v(&chain.aba(d, &q, &v, &tau)),
                &col(&vector(&s["aba"])),
            ),
            k,
        );
        note(
            "coriolis",
            rel_err(
                &dyn_m(&chain.coriolis_matrix(d, &q, &v)),
                &matrix(&s["coriolis"]),
            ),
            k,
        );
        let t = chain.kinetic_energy(d, &q, &v);
        note(
            "kinetic energy",
            (t - s["kinetic_energy"].as_f64().unwrap()).abs() / t.abs().max(1.0),
            k,
        );
        let u = chain.potential_energy(d, &q);
        note(
            "potential energy",
            (u - s["potential_energy"].as_f64().unwrap()).abs() / u.abs().max(1.0),
            k,
        );
    }
    assert!(
        frames_checked >= 10 * (chain.frames().len() - 1),
        "{frames_checked} frames checked"
    );
    eprintln!(
        "{name}: largest relative differences from Pinocchio {}: {worst:?}",
        f["pinocchio"]
    );
}

#[test]
fn panda_agrees_with_pinocchio() {
    check::<7>("panda", hri_urdf::PANDA_URDF);
}

#[test]
fn ur5_agrees_with_pinocchio() {
    check::<6>("ur5", hri_urdf::UR5_URDF);
}

/// The test arms the project ships: the UR10 (its tool offset off every axis) and the Kinova
/// JACO² (three continuous joints, Pinocchio's (cos, sin) pairs, drawn as angles).
#[test]
fn the_test_arms_agree_with_pinocchio() {
    check::<6>(
        "ur10",
        include_str!("../../../../tests/robots/ur10_robot.urdf"),
    );
    check::<6>(
        "kinova",
        include_str!("../../../../tests/robots/kinova.urdf"),
    );
}
