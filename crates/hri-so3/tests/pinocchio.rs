//! exp, log, Jlog and Jexp against Pinocchio's `exp3`, `log3`, `Jlog3` and `Jexp3` on 278
//! cases: random, near 0, near π and exactly π (committed JSON made by
//! `tests/fixtures/make_pinocchio_so3.py`, which says how to regenerate it; no Python here).

use nalgebra::{Matrix3, Vector3};
use serde_json::Value;

fn fixture() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/pinocchio_so3.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn vector(v: &Value) -> Vector3<f64> {
    let a = v.as_array().unwrap();
    Vector3::from_fn(|i, _| a[i].as_f64().unwrap())
}

fn matrix(v: &Value) -> Matrix3<f64> {
    let rows = v.as_array().unwrap();
    Matrix3::from_fn(|i, j| rows[i][j].as_f64().unwrap())
}

fn err(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    (a - b).abs().max()
}

#[test]
fn exp_log_and_their_jacobians_equal_pinocchios() {
    let f = fixture();
    let cases = f["cases"].as_array().unwrap();
    assert!(cases.len() > 250);
    let mut kinds = std::collections::BTreeMap::<&str, usize>::new();
    let mut worst = std::collections::BTreeMap::<&str, f64>::new();
    for c in cases {
        let kind = c["kind"].as_str().unwrap();
        *kinds.entry(kind).or_default() += 1;
        let w = vector(&c["omega"]);
        let r = matrix(&c["rotation"]);
        if kind != "pi" {
            assert!(err(&hri_so3::exp(&w), &r) < 1e-14, "{kind} exp {w}");
            assert!(
                err(&hri_so3::jexp(&w), &matrix(&c["jexp3"])) < 1e-12,
                "{kind} jexp {w}"
            );
        }
        let ours = hri_so3::log(&r);
        let theirs = vector(&c["log3"]);
        // Near π the angle of a rounded matrix is known to ~ε/(π − θ) only (the two sides
        // take it from the matrix by different formulas): compare the rotations the two logs
        // give as well as the vectors.
        let gap = std::f64::consts::PI - w.norm();
        let tol = if gap > 0.5 {
            1e-12
        } else {
            1e-13 / gap.max(1e-6)
        };
        if kind == "pi" {
            // Both signs are the rotation; each side picks one.
            let same = (ours - theirs).norm().min((ours + theirs).norm());
            assert!(same < 1e-12, "{kind} log {ours} vs {theirs}");
            assert!((ours.norm() - std::f64::consts::PI).abs() < 1e-14);
        } else {
            assert!(
                (ours - theirs).norm() < tol,
                "{kind} log {ours} vs {theirs}"
            );
        }
        assert!(err(&hri_so3::exp(&ours), &r) < 1e-14, "{kind} exp(log)");
        let jl = matrix(&c["jlog3"]);
        let ours_jl = if kind == "pi" && (ours - theirs).norm() > 1e-6 {
            // Jlog at the other sign of the axis: its ½[ω]× term changes sign.
            hri_so3::jlog(&r) - hri_so3::hat(&ours)
        } else {
            hri_so3::jlog(&r)
        };
        // Pinocchio's Jlog3 takes θ from the matrix's trace, which near 0 knows θ to ~1e-9
        // relative, and its closed form 1/θ² − … amplifies that: its entries are off by up to
        // 3e-10 below θ ≈ 1e-3 (ours are the series there; `properties.rs` holds them by finite
        // differences).
        let jtol = if w.norm() < 1e-2 {
            1e-9
        } else {
            tol.max(1e-12)
        };
        let e = err(&ours_jl, &jl);
        worst
            .entry(kind)
            .and_modify(|m: &mut f64| *m = m.max(e))
            .or_insert(e);
        assert!(e < jtol, "{kind} jlog {w}: {ours_jl} vs {jl}");
    }
    assert_eq!(kinds.len(), 4, "{kinds:?}");
    eprintln!("largest |Jlog − Jlog3| by kind: {worst:?}");
}
