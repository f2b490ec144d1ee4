use super::*;
use sha2::{Digest, Sha256};

/// A case of `n` frames along a circle, two skeleton points and a tool.
fn circle(name: &str, n: usize) -> Case {
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
    let p = |t: f64| [0.5 + 0.1 * t.cos(), 0.1 * t.sin(), 0.3];
    Case {
        name: name.into(),
        role: None,
        stopped: None,
        skeleton_m: t
            .iter()
            .map(|&t| vec![[0.0; 3], [0.0, 0.0, 0.3], p(t)])
            .collect(),
        tool_rotation: None,
        x_m: t.iter().map(|&t| p(t)).collect(),
        x_d_m: t.iter().map(|&t| p(t)).collect(),
        x_ref_m: t.iter().map(|&t| p(t)).collect(),
        force_n: t.iter().map(|&t| [t.sin(), 0.0, -1.0]).collect(),
        torque_nm: None,
        b_r: vec![Series {
            label: "B_r,1".into(),
            unit: "N*s/(m*kg)".into(),
            values: t.iter().map(|&t| 10.0 - t).collect(),
        }],
        b_r_rotational: Vec::new(),
        cost_n2s: t.iter().map(|&t| 2.0 * t).collect(),
        solids: Vec::new(),
        body_rotations: None,
        t_s: t,
    }
}

/// `circle` with a box on the base and a cylinder on its one body, which turns about `z` by
/// `t` rad.
fn with_solids(mut c: Case) -> Case {
    let half = |a: f64| [(a / 2.0).cos(), 0.0, 0.0, (a / 2.0).sin()];
    c.solids = vec![
        Solid {
            frame: 0,
            translation_m: [0.0, 0.0, 0.05],
            rotation: [1.0, 0.0, 0.0, 0.0],
            shape: Shape::Box {
                size_m: [0.2, 0.2, 0.1],
            },
            rgba: Some([0.2, 0.2, 0.2, 1.0]),
        },
        Solid {
            frame: 1,
            translation_m: [0.0, 0.0, 0.15],
            rotation: half(0.3),
            shape: Shape::Cylinder {
                radius_m: 0.04,
                length_m: 0.3,
            },
            rgba: None,
        },
    ];
    // Given with `w ≥ 0` (as from a matrix), the quaternion jumps to its negative at every
    // half turn; the packed one follows its last instead.
    let canonical = |q: [f64; 4]| if q[0] < 0.0 { q.map(|v| -v) } else { q };
    c.body_rotations = Some(
        c.t_s
            .iter()
            .map(|&t| vec![canonical(half(t * 10.0))])
            .collect(),
    );
    c
}

/// The scene's JSON, parsed.
fn scene_of(r: &Replay) -> serde_json::Value {
    serde_json::from_str(&encode::scene(r).unwrap().replace("<\\/", "</")).unwrap()
}

/// A channel of a case decoded as the viewer does (inflate, sum the steps, scale).
fn decoded(case: &serde_json::Value, name: &str) -> Vec<f64> {
    use std::io::Read;
    let b64 = case["data"].as_str().unwrap();
    let bytes = unbase64(b64);
    let mut raw = Vec::new();
    flate2::read::DeflateDecoder::new(&bytes[..])
        .read_to_end(&mut raw)
        .unwrap();
    let n = case["frames"].as_u64().unwrap() as usize;
    let channels = case["channels"].as_array().unwrap();
    let k = channels.iter().position(|c| c["name"] == name).unwrap();
    let (offset, scale) = (
        channels[k]["offset"].as_f64().unwrap(),
        channels[k]["scale"].as_f64().unwrap(),
    );
    let mut q = 0u16;
    (0..n)
        .map(|i| {
            let at = 2 * (k * n + i);
            q = q.wrapping_add(u16::from_le_bytes([raw[at], raw[at + 1]]));
            offset + scale * f64::from(q)
        })
        .collect()
}

fn unbase64(s: &str) -> Vec<u8> {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let v: Vec<u32> = s
        .bytes()
        .filter(|&b| b != b'=')
        .map(|b| A.iter().position(|&a| a == b).unwrap() as u32)
        .collect();
    let mut out = Vec::new();
    for c in v.chunks(4) {
        let n = c
            .iter()
            .enumerate()
            .fold(0u32, |n, (k, &x)| n | (x << (18 - 6 * k)));
        out.extend(n.to_be_bytes()[1..c.len()].iter());
    }
    out
}

#[test]
fn the_vendored_renderer_is_the_one_its_checksums_name() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/three-0.188.0/");
    let sums = std::fs::read_to_string(format!("{dir}SHA256SUMS")).unwrap();
    let mut seen = 0;
    for line in sums.lines() {
        let (hash, file) = line.split_once("  ").unwrap();
        let bytes = std::fs::read(format!("{dir}{file}")).unwrap();
        let got: String = Sha256::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(got, hash, "{file}");
        seen += 1;
    }
    assert_eq!(seen, 4);
    assert_eq!(assets::THREE_VERSION, "0.188.0");
}

#[test]
fn base64_is_the_standard_one() {
    assert_eq!(encode::base64(b""), "");
    assert_eq!(encode::base64(b"f"), "Zg==");
    assert_eq!(encode::base64(b"fo"), "Zm8=");
    assert_eq!(encode::base64(b"foo"), "Zm9v");
    assert_eq!(encode::base64(b"foobar"), "Zm9vYmFy");
    let all: Vec<u8> = (0..=255).collect();
    assert_eq!(unbase64(&encode::base64(&all)), all);
}

#[test]
fn every_channel_comes_back_within_its_quantum() {
    let r = Replay::new("circle", false, vec![circle("a", 500)]);
    let s = scene_of(&r);
    let case = &s["cases"][0];
    assert_eq!(case["frames"], 500);
    assert_eq!(case["points"], 3);
    let c = &r.cases[0];
    for (name, truth) in [
        ("t", c.t_s.clone()),
        ("x1", c.x_m.iter().map(|p| p[1]).collect::<Vec<_>>()),
        ("f0", c.force_n.iter().map(|p| p[0]).collect()),
        ("s2_0", c.skeleton_m.iter().map(|p| p[2][0]).collect()),
        ("br0", c.b_r[0].values.clone()),
        ("c", c.cost_n2s.clone()),
    ] {
        let got = decoded(case, name);
        let (lo, hi) = truth
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let quantum = (hi - lo) / 65535.0;
        for (g, t) in got.iter().zip(&truth) {
            assert!((g - t).abs() <= 0.5 * quantum + 1e-15, "{name}: {g} vs {t}");
        }
    }
    // A constant channel is exact.
    assert!(decoded(case, "x2").iter().all(|&v| v == 0.3));
}

#[test]
fn a_long_case_is_decimated_to_the_ceiling_and_keeps_its_last_frame() {
    let mut r = Replay::new("long", false, vec![circle("a", 10_001)]);
    r.max_frames = 1000;
    let s = scene_of(&r);
    let n = s["cases"][0]["frames"].as_u64().unwrap();
    assert!(n <= 1000 && n > 900, "{n}");
    let t = decoded(&s["cases"][0], "t");
    assert!((t[t.len() - 1] - 100.0).abs() < 1e-9);
}

#[test]
fn a_trace_that_turns_nan_is_drawn_up_to_there_and_marked_stopped() {
    let mut c = circle("stopped", 100);
    for f in &mut c.force_n[60..] {
        *f = [f64::NAN; 3];
    }
    let s = scene_of(&Replay::new("x", false, vec![c]));
    let case = &s["cases"][0];
    assert_eq!(case["frames"], 60);
    assert!((case["stopped"]["t_s"].as_f64().unwrap() - 0.6).abs() < 1e-12);
    assert!(case["stopped"]["message"].as_str().unwrap().contains("f0"));
    // A stop the caller gives is kept as given.
    let mut c = circle("given", 100);
    c.stopped = Some(Stop {
        t_s: 0.5,
        message: "joint limit".into(),
    });
    c.x_m[50] = [f64::INFINITY; 3];
    let s = scene_of(&Replay::new("x", false, vec![c]));
    assert_eq!(s["cases"][0]["stopped"]["message"], "joint limit");
    assert_eq!(s["cases"][0]["frames"], 50);
}

#[test]
fn bad_input_is_refused_with_the_signal_and_nothing_is_written() {
    let mut c = circle("short", 50);
    c.force_n.pop();
    let mut out = Vec::new();
    let e = Replay::new("x", false, vec![c])
        .write_html(&mut out)
        .unwrap_err();
    assert!(e.to_string().contains("`force_n`"), "{e}");
    assert!(
        e.to_string().contains("49") && e.to_string().contains("50"),
        "{e}"
    );
    assert!(out.is_empty());
    let e = Replay::new("x", false, vec![]).to_html().unwrap_err();
    assert!(matches!(e, ReplayError::Empty(_)), "{e}");
    let mut c = circle("nan", 10);
    c.t_s[0] = f64::NAN;
    let e = Replay::new("x", false, vec![c]).to_html().unwrap_err();
    assert!(e.to_string().contains("no frame"), "{e}");
    let mut r = Replay::new("x", false, vec![circle("a", 10)]);
    r.kappa_e_m = Some(-0.1);
    let e = r.to_html().unwrap_err();
    assert!(
        e.to_string().contains("kappa_e_m") && e.to_string().contains("-0.1"),
        "{e}"
    );
    let mut c = circle("ragged", 10);
    c.skeleton_m[3].pop();
    let e = Replay::new("x", false, vec![c]).to_html().unwrap_err();
    assert!(e.to_string().contains("skeleton_m[3]"), "{e}");
}

#[test]
fn the_page_is_whole_offline_and_its_text_cannot_close_a_script() {
    let mut r = Replay::new("a </script> <b>", false, vec![circle("</script>", 20)]);
    r.header.push(("κ_e".into(), "0.05 m".into()));
    let html = r.to_html().unwrap();
    assert!(html.starts_with("<!doctype html>") && html.ends_with("</html>\n"));
    // The title is escaped, the scene's text cannot end its element early.
    assert!(html.contains("<title>a &lt;/script&gt; &lt;b&gt; — replay</title>"));
    let scene = html.split("id=\"scene\">").nth(1).unwrap();
    let scene = scene.split("</script>").next().unwrap();
    assert!(scene.contains("<\\/script>") && !scene.contains("</script"));
    // Nothing is fetched: no URL to load a script, a style or an image from.
    for needle in [
        "src=\"http",
        "href=\"http",
        "import(\"http",
        "from \"http",
        "@import",
    ] {
        assert!(!html.contains(needle), "{needle}");
    }
    assert!(html.contains("The MIT License"));
    for id in ["three-core", "three-module", "three-orbit", "scene"] {
        assert!(html.contains(&format!("id=\"{id}\"")), "{id}");
    }
}

#[test]
fn solids_are_laid_out_and_their_bodys_rotation_comes_back_continuous() {
    let c = with_solids(circle("a", 300));
    let r = Replay::new("solids", false, vec![c.clone()]);
    let v = scene_of(&r);
    let case = &v["cases"][0];
    assert_eq!(case["solids"].as_array().unwrap().len(), 2);
    assert_eq!(case["solids"][1]["shape"]["kind"], "cylinder");
    assert_eq!(case["solids"][0]["rgba"][0], 0.2);
    assert_eq!(case["rotated"], serde_json::json!([0]));
    // Each decoded quaternion is the body's rotation (±q) within the quantum, and the signs
    // chosen follow each other (no jump of the steps across the half turn).
    let q: Vec<Vec<f64>> = (0..4).map(|k| decoded(case, &format!("r0_{k}"))).collect();
    let rotations = c.body_rotations.as_ref().unwrap();
    for (i, f) in rotations.iter().enumerate() {
        let dot: f64 = (0..4).map(|k| q[k][i] * f[0][k]).sum();
        assert!((dot.abs() - 1.0).abs() < 1e-4, "frame {i}: {dot}");
        if i > 0 {
            let step: f64 = (0..4).map(|k| (q[k][i] - q[k][i - 1]).powi(2)).sum();
            assert!(step.sqrt() < 0.1, "frame {i}: a jump of {step}");
        }
    }
    // 3 s turn the body by 30 rad: the given quaternion jumped (|Δ| ≈ 2) along the way.
    assert!(
        rotations
            .windows(2)
            .any(|w| (w[1][0][3] - w[0][0][3]).abs() > 1.5)
    );
}

#[test]
fn bad_solids_are_refused_with_the_field() {
    let bad = |edit: &dyn Fn(&mut Case)| {
        let mut c = with_solids(circle("a", 10));
        edit(&mut c);
        let r = Replay::new("bad", false, vec![c]);
        let mut out = Vec::new();
        let e = r.write_html(&mut out).unwrap_err();
        assert!(out.is_empty());
        e.to_string()
    };
    assert!(bad(&|c| c.solids[1].frame = 2).contains("solids.frame"));
    assert!(
        bad(&|c| c.solids[0].shape = Shape::Sphere { radius_m: -1.0 }).contains("solids.shape")
    );
    assert!(bad(&|c| c.solids[1].rotation = [2.0, 0.0, 0.0, 0.0]).contains("solids.rotation"));
    assert!(bad(&|c| c.solids[0].rgba = Some([1.5, 0.0, 0.0, 1.0])).contains("solids.rgba"));
    assert!(bad(&|c| c.solids[0].translation_m[2] = f64::NAN).contains("solids.translation_m"));
    assert!(bad(&|c| c.body_rotations = None).contains("no body rotations"));
    assert!(
        bad(&|c| {
            c.body_rotations.as_mut().unwrap().pop();
        })
        .contains("body_rotations")
    );
    // A solid on the base alone needs no rotations.
    let mut c = with_solids(circle("a", 10));
    c.solids.truncate(1);
    c.body_rotations = None;
    Replay::new("base", false, vec![c]).to_html().unwrap();
}

#[test]
fn a_body_rotation_that_turns_nan_ends_the_case_there() {
    let mut c = with_solids(circle("a", 50));
    c.body_rotations.as_mut().unwrap()[30][0][2] = f64::NAN;
    let v = scene_of(&Replay::new("nan", false, vec![c]));
    assert_eq!(v["cases"][0]["frames"], 30);
    assert!(
        v["cases"][0]["stopped"]["message"]
            .as_str()
            .unwrap()
            .contains("r0_2")
    );
}
