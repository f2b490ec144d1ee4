//! The scene as the viewer reads it: JSON for the layout, and per case every channel's frames
//! quantised to 16 bits over the channel's range, differenced along time (a smooth signal's
//! steps are small numbers, which deflate well), deflated and in base64.

use crate::{Case, Replay, ReplayError, Role, Stop};
use serde_json::{Value, json};
use std::io::Write;

/// A case's channels in the order they are packed: `(name, values)`.
type Channels = Vec<(String, Vec<f64>)>;

/// The scene's JSON text (`</` escaped, so that it can sit in a `<script>` element).
pub(crate) fn scene(r: &Replay) -> Result<String, ReplayError> {
    if r.cases.is_empty() {
        return Err(ReplayError::Empty("no case to draw".into()));
    }
    if let Some(k) = r.kappa_e_m {
        if !(k.is_finite() && k >= 0.0) {
            return Err(invalid("kappa_e_m", k, "a finite radius ≥ 0 (m)"));
        }
    }
    if r.max_frames < 2 {
        return Err(invalid("max_frames", r.max_frames as f64, "at least 2"));
    }
    let cases = r
        .cases
        .iter()
        .map(|c| case(c, r.max_frames))
        .collect::<Result<Vec<_>, _>>()?;
    let v = json!({
        "title": r.title,
        "header": r.header,
        "planar": r.planar,
        "kappa_e_m": r.kappa_e_m,
        "cases": cases,
    });
    Ok(v.to_string().replace("</", "<\\/"))
}

fn invalid(field: &'static str, value: f64, why: &'static str) -> ReplayError {
    ReplayError::Invalid { field, value, why }
}

/// One case's JSON: its layout and its packed frames.
fn case(c: &Case, max_frames: usize) -> Result<Value, ReplayError> {
    let points = c.skeleton_m.first().map_or(0, Vec::len);
    let rotated = check_solids(c, points)?;
    let mut channels = channels(c, points)?;
    channels.extend(rotation_channels(c, &rotated));
    let finite = finite_frames(&channels);
    if finite == 0 {
        return Err(ReplayError::Empty(format!(
            "case `{}` has no frame whose values are all finite",
            c.name
        )));
    }
    let stopped = stop_of(c, &channels, finite);
    let kept = kept_frames(finite, max_frames);
    let mut layout = Vec::with_capacity(channels.len());
    let mut packed = Vec::with_capacity(channels.len() * kept.len() * 2);
    for (name, values) in &channels {
        let (offset, scale) = pack(values, &kept, &mut packed);
        layout.push(json!({ "name": name, "offset": offset, "scale": scale }));
    }
    let layout_of = |series: &[crate::Series], prefix: &str| -> Vec<Value> {
        series
            .iter()
            .enumerate()
            .map(|(k, s)| json!({ "label": s.label, "unit": s.unit, "channel": format!("{prefix}{k}") }))
            .collect()
    };
    Ok(json!({
        "name": c.name,
        "role": c.role.unwrap_or(Role::Primary),
        "stopped": stopped,
        "frames": kept.len(),
        "points": points,
        "rotation": c.tool_rotation.is_some(),
        "torque": c.torque_nm.is_some(),
        "b_r": layout_of(&c.b_r, "br"),
        "b_r_rotational": layout_of(&c.b_r_rotational, "bo"),
        "solids": c.solids,
        "rotated": rotated,
        "channels": layout,
        "data": base64(&deflate(&packed, 6)?),
    }))
}

/// Every channel of a case, each checked to have one value per frame.
fn channels(c: &Case, points: usize) -> Result<Channels, ReplayError> {
    let n = c.t_s.len();
    let len = |signal: &str, got: usize| {
        if got == n {
            Ok(())
        } else {
            Err(ReplayError::Length {
                case: c.name.clone(),
                signal: signal.to_string(),
                got,
                expected: n,
            })
        }
    };
    let mut out: Channels = vec![("t".into(), c.t_s.clone())];
    len("skeleton_m", c.skeleton_m.len())?;
    for (i, frame) in c.skeleton_m.iter().enumerate() {
        if frame.len() != points {
            return Err(ReplayError::Length {
                case: c.name.clone(),
                signal: format!("skeleton_m[{i}] (points)"),
                got: frame.len(),
                expected: points,
            });
        }
    }
    for p in 0..points {
        out.extend(xyz(&format!("s{p}_"), c.skeleton_m.iter().map(|f| f[p])));
    }
    for (field, name, v) in [
        ("x_m", "x", &c.x_m),
        ("x_d_m", "xd", &c.x_d_m),
        ("x_ref_m", "xr", &c.x_ref_m),
        ("force_n", "f", &c.force_n),
    ] {
        len(field, v.len())?;
        out.extend(xyz(name, v.iter().copied()));
    }
    if let Some(tq) = &c.torque_nm {
        len("torque_nm", tq.len())?;
        out.extend(xyz("tq", tq.iter().copied()));
    }
    if let Some(r) = &c.tool_rotation {
        len("tool_rotation", r.len())?;
        out.extend((0..9).map(|k| (format!("R{k}"), r.iter().map(|m| m[k]).collect())));
    }
    for (prefix, series) in [("br", &c.b_r), ("bo", &c.b_r_rotational)] {
        for (k, s) in series.iter().enumerate() {
            len(&s.label, s.values.len())?;
            out.push((format!("{prefix}{k}"), s.values.clone()));
        }
    }
    len("cost_n2s", c.cost_n2s.len())?;
    out.push(("c".into(), c.cost_n2s.clone()));
    Ok(out)
}

/// The solids checked (frames that exist, finite positive sizes, colours in [0, 1], unit
/// rotations); the bodies whose rotation they need, in order.
fn check_solids(c: &Case, points: usize) -> Result<Vec<usize>, ReplayError> {
    let bodies = points.saturating_sub(2);
    let mut rotated = Vec::new();
    for s in &c.solids {
        if s.frame > bodies {
            return Err(invalid(
                "solids.frame",
                s.frame as f64,
                "0 (the base) or a body's 1 … N of the skeleton",
            ));
        }
        let sizes: &[f64] = match &s.shape {
            crate::Shape::Box { size_m } => size_m,
            crate::Shape::Cylinder { radius_m, length_m }
            | crate::Shape::Capsule { radius_m, length_m } => &[*radius_m, *length_m],
            crate::Shape::Sphere { radius_m } => &[*radius_m],
        };
        if let Some(&v) = sizes.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(invalid("solids.shape", v, "a finite length > 0 (m)"));
        }
        if let Some(&v) = s.translation_m.iter().find(|v| !v.is_finite()) {
            return Err(invalid("solids.translation_m", v, "finite (m)"));
        }
        let norm = s.rotation.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !((norm - 1.0).abs() <= 1e-6) {
            return Err(invalid(
                "solids.rotation",
                norm,
                "a unit quaternion (its norm)",
            ));
        }
        if let Some(&v) = s.rgba.iter().flatten().find(|v| !(0.0..=1.0).contains(*v)) {
            return Err(invalid("solids.rgba", v, "each component in [0, 1]"));
        }
        if s.frame > 0 && !rotated.contains(&(s.frame - 1)) {
            rotated.push(s.frame - 1);
        }
    }
    rotated.sort_unstable();
    if rotated.is_empty() {
        return Ok(rotated);
    }
    let Some(r) = &c.body_rotations else {
        return Err(ReplayError::Empty(format!(
            "case `{}` has solids on bodies but no body rotations",
            c.name
        )));
    };
    if r.len() != c.t_s.len() {
        return Err(ReplayError::Length {
            case: c.name.clone(),
            signal: "body_rotations".into(),
            got: r.len(),
            expected: c.t_s.len(),
        });
    }
    if let Some((i, f)) = r.iter().enumerate().find(|(_, f)| f.len() != bodies) {
        return Err(ReplayError::Length {
            case: c.name.clone(),
            signal: format!("body_rotations[{i}] (bodies)"),
            got: f.len(),
            expected: bodies,
        });
    }
    Ok(rotated)
}

/// The rotations of the `rotated` bodies as channels `r<b>_0 … r<b>_3`, each quaternion's
/// sign chosen to follow the one before (`q` and `−q` are one rotation; a continuous sign
/// keeps the steps small).
fn rotation_channels(c: &Case, rotated: &[usize]) -> Channels {
    let Some(frames) = &c.body_rotations else {
        return Vec::new();
    };
    let mut out = Vec::with_capacity(4 * rotated.len());
    for &b in rotated {
        let mut prev = [1.0, 0.0, 0.0, 0.0];
        let q: Vec<[f64; 4]> = frames
            .iter()
            .map(|f| {
                let q = f[b];
                let dot: f64 = q.iter().zip(&prev).map(|(a, b)| a * b).sum();
                let q = if dot < 0.0 { q.map(|v| -v) } else { q };
                if q.iter().all(|v| v.is_finite()) {
                    prev = q;
                }
                q
            })
            .collect();
        out.extend((0..4).map(|k| (format!("r{b}_{k}"), q.iter().map(|v| v[k]).collect())));
    }
    out
}

fn xyz(
    name: &str,
    v: impl Iterator<Item = [f64; 3]> + Clone,
) -> impl Iterator<Item = (String, Vec<f64>)> {
    (0..3).map(move |k| (format!("{name}{k}"), v.clone().map(|p| p[k]).collect()))
}

/// How many frames from the first are finite in every channel.
fn finite_frames(channels: &Channels) -> usize {
    let n = channels[0].1.len();
    (0..n)
        .position(|i| channels.iter().any(|(_, v)| !v[i].is_finite()))
        .unwrap_or(n)
}

/// The case's stop: the one given, else the first frame that is not finite, if any.
fn stop_of(c: &Case, channels: &Channels, finite: usize) -> Option<Stop> {
    if c.stopped.is_some() || finite == c.t_s.len() {
        return c.stopped.clone();
    }
    let (signal, _) = channels
        .iter()
        .find(|(_, v)| !v[finite].is_finite())
        .map_or(("t", 0.0), |(s, v)| (s.as_str(), v[finite]));
    Some(Stop {
        t_s: c.t_s[finite],
        message: format!("the trace is not finite from here on (signal `{signal}`)"),
    })
}

/// The frames kept of `n`: every k-th, the smallest k that keeps at most `max`, and the last.
fn kept_frames(n: usize, max: usize) -> Vec<usize> {
    let k = n.div_ceil(max - 1).max(1);
    let mut kept: Vec<usize> = (0..n).step_by(k).collect();
    if kept.last() != Some(&(n - 1)) {
        kept.push(n - 1);
    }
    kept
}

/// The kept frames of one channel into `out`, quantised over its range and differenced
/// (little-endian, wrapping); returns `(offset, scale)`: a frame's value is
/// `offset + scale · (the running sum of the steps)`.
fn pack(values: &[f64], kept: &[usize], out: &mut Vec<u8>) -> (f64, f64) {
    let (lo, hi) = kept
        .iter()
        .map(|&i| values[i])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let scale = if hi > lo {
        (hi - lo) / f64::from(u16::MAX)
    } else {
        0.0
    };
    let mut previous = 0u16;
    for &i in kept {
        let q = if scale > 0.0 {
            ((values[i] - lo) / scale)
                .round()
                .clamp(0.0, f64::from(u16::MAX)) as u16
        } else {
            0
        };
        out.extend_from_slice(&q.wrapping_sub(previous).to_le_bytes());
        previous = q;
    }
    (lo, scale)
}

/// Raw deflate at `level` (what the browser's `DecompressionStream("deflate-raw")` inflates).
pub(crate) fn deflate(bytes: &[u8], level: u32) -> Result<Vec<u8>, ReplayError> {
    let mut e = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::new(level));
    e.write_all(bytes)?;
    Ok(e.finish()?)
}

/// Standard base64 with padding.
pub(crate) fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                s.push(char::from(A[((n >> (18 - 6 * k)) & 63) as usize]));
            } else {
                s.push('=');
            }
        }
    }
    s
}
