//! Desired paths `x_d(t)` in 3-D, with analytic derivatives: a circle in any plane and a
//! figure-eight (Gerono's lemniscate) in any plane. **Beyond the paper**, whose path is the
//! planar circle of [`hri_loop::TrajectoryConfig`]; for the 3-D studies of arms.
//!
//! A plane is given by its centre and normal `n`; its in-plane axes are `u`, the given
//! `in_plane_x` direction projected onto the plane, and `v = n × u`, so that the motion runs
//! counter-clockwise about `n`. When `in_plane_x` is not given it is the world axis least aligned
//! with `n` (`x` for a horizontal plane): the choice is documented, never implicit.

use hri_config::{Problem, ValueError, direction, finite, positive};
use hri_loop::Desired;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// What a scenario file writes for a 3-D desired path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PathConfig {
    /// `x_d = c + r (cos θ u + sin θ v)`, `θ = ωt + φ`.
    Circle {
        /// Centre `c` (m).
        centre_m: [f64; 3],
        /// Normal of the plane (any length but zero).
        normal: [f64; 3],
        /// Direction of `θ = 0` in the plane (projected onto it); see the module's docs.
        #[serde(default)]
        in_plane_x: Option<[f64; 3]>,
        /// Radius `r` (m), `> 0`.
        radius_m: f64,
        /// Angular rate `ω` (rad/s).
        angular_rate_rad_s: f64,
        /// Phase `φ` (rad).
        #[serde(default)]
        phase_rad: f64,
    },
    /// `x_d = c + a sin θ u + b sin θ cos θ v`, `θ = ωt + φ`: a figure-eight of width `2a`
    /// along `u` and height `b` along `v`, through the centre at `θ = 0` and `θ = π`.
    FigureEight {
        /// Centre `c` (m).
        centre_m: [f64; 3],
        /// Normal of the plane (any length but zero).
        normal: [f64; 3],
        /// Direction of the long axis in the plane (projected onto it).
        #[serde(default)]
        in_plane_x: Option<[f64; 3]>,
        /// Half-width `a` along `u` (m), `> 0`.
        half_width_m: f64,
        /// Height `b` along `v` (m), `> 0`: the lobes reach `±b/2`.
        height_m: f64,
        /// Angular rate `ω` (rad/s).
        angular_rate_rad_s: f64,
        /// Phase `φ` (rad).
        #[serde(default)]
        phase_rad: f64,
    },
    /// A fixed point.
    Fixed {
        /// Position (m).
        position_m: [f64; 3],
    },
}

/// A validated 3-D desired path with its plane's axes computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Path3 {
    kind: Kind,
    centre: Vector3<f64>,
    u: Vector3<f64>,
    v: Vector3<f64>,
    w: f64,
    phase: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Circle { r: f64 },
    FigureEight { a: f64, b: f64 },
    Fixed,
}

fn vector(field: &str, v: [f64; 3]) -> Result<Vector3<f64>, ValueError> {
    for (i, x) in v.iter().enumerate() {
        finite(&format!("{field}[{i}]"), *x)?;
    }
    Ok(Vector3::from(v))
}

/// `(u, v)` of the plane with normal `n`: `u` from `x_hint` (or the world axis least aligned
/// with `n`) projected onto the plane, `v = n × u`. Both directions are normalised at any scale
/// ([`hri_config::direction`]): a normal written `[1e200, 0, 1e200]` is the plane of
/// `[1, 0, 1]`.
fn plane_axes(
    normal: [f64; 3],
    x_hint: Option<[f64; 3]>,
) -> Result<(Vector3<f64>, Vector3<f64>), ValueError> {
    let n = Vector3::from(direction("normal", normal)?);
    let hint = match x_hint {
        Some(h) => Vector3::from(direction("in_plane_x", h)?),
        None => {
            let k = (0..3)
                .min_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
                .unwrap_or(0);
            Vector3::ith(k, 1.0)
        }
    };
    let u = hint - n * n.dot(&hint);
    let un = u.norm();
    // A hint (nearly) along the normal (within 1e-9 rad) leaves no direction in the plane.
    if !(un > 1e-9) {
        return Err(ValueError::new(
            "in_plane_x",
            Problem::Parallel {
                value: x_hint.map_or_else(|| hint.as_slice().to_vec(), |h| h.to_vec()),
                other: "normal".into(),
                other_value: normal.to_vec(),
            },
        ));
    }
    let u = u / un;
    Ok((u, n.cross(&u)))
}

/// A path of size `size` (m) about `centre` at rate `w` whose position, speed `size·ω` and
/// acceleration `size·ω²` (up to the figure-eight's factor 4) are all finite.
fn representable(
    centre: &Vector3<f64>,
    size: f64,
    size_field: &str,
    w: f64,
) -> Result<(), ValueError> {
    let reach = centre.amax() + size;
    if !reach.is_finite() {
        return Err(ValueError::new(size_field, Problem::NonFinite(reach)));
    }
    let a = 4.0 * size * w * w;
    if !a.is_finite() {
        return Err(ValueError::new(
            "angular_rate_rad_s",
            Problem::Implausible {
                value: w,
                limit: (f64::MAX / (4.0 * size)).sqrt(),
                reason: format!("the path's acceleration on a size of {size} m overflows"),
            },
        ));
    }
    Ok(())
}

impl PathConfig {
    /// The path's angular rate `ω` (rad/s); `None` for a fixed point.
    pub fn angular_rate_rad_s(&self) -> Option<f64> {
        match *self {
            PathConfig::Circle {
                angular_rate_rad_s, ..
            }
            | PathConfig::FigureEight {
                angular_rate_rad_s, ..
            } => Some(angular_rate_rad_s),
            PathConfig::Fixed { .. } => None,
        }
    }

    /// Validate: finite centre and direction (of any scale), non-zero normal, an `in_plane_x`
    /// not along the normal, sizes `> 0`, finite rate and phase, and a position, velocity and
    /// acceleration that do not overflow. Fields are named as in the file.
    pub fn validate(&self) -> Result<Path3, ValueError> {
        let p = self.validate_fields()?;
        let size = match p.kind {
            Kind::Circle { r } => Some((r, "radius_m")),
            Kind::FigureEight { a, b } if a >= b => Some((a, "half_width_m")),
            Kind::FigureEight { b, .. } => Some((b, "height_m")),
            Kind::Fixed => None,
        };
        if let Some((size, field)) = size {
            representable(&p.centre, size, field, p.w)?;
        }
        Ok(p)
    }

    fn validate_fields(&self) -> Result<Path3, ValueError> {
        match *self {
            PathConfig::Circle {
                centre_m,
                normal,
                in_plane_x,
                radius_m,
                angular_rate_rad_s,
                phase_rad,
            } => {
                let (u, v) = plane_axes(normal, in_plane_x)?;
                Ok(Path3 {
                    kind: Kind::Circle {
                        r: positive("radius_m", radius_m)?,
                    },
                    centre: vector("centre_m", centre_m)?,
                    u,
                    v,
                    w: finite("angular_rate_rad_s", angular_rate_rad_s)?,
                    phase: finite("phase_rad", phase_rad)?,
                })
            }
            PathConfig::FigureEight {
                centre_m,
                normal,
                in_plane_x,
                half_width_m,
                height_m,
                angular_rate_rad_s,
                phase_rad,
            } => {
                let (u, v) = plane_axes(normal, in_plane_x)?;
                Ok(Path3 {
                    kind: Kind::FigureEight {
                        a: positive("half_width_m", half_width_m)?,
                        b: positive("height_m", height_m)?,
                    },
                    centre: vector("centre_m", centre_m)?,
                    u,
                    v,
                    w: finite("angular_rate_rad_s", angular_rate_rad_s)?,
                    phase: finite("phase_rad", phase_rad)?,
                })
            }
            PathConfig::Fixed { position_m } => Ok(Path3 {
                kind: Kind::Fixed,
                centre: vector("position_m", position_m)?,
                u: Vector3::x(),
                v: Vector3::y(),
                w: 0.0,
                phase: 0.0,
            }),
        }
    }
}

impl Path3 {
    /// The plane's in-plane axes `(u, v)` (unit, orthogonal, `u × v = n`).
    pub fn plane_axes(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.u, self.v)
    }

    /// `x_d(t)`, `ẋ_d(t)`, `ẍ_d(t)`.
    #[inline]
    pub fn at(&self, t: f64) -> Desired<3> {
        let w = self.w;
        let th = w * t + self.phase;
        let (s, c) = th.sin_cos();
        // Coordinates (α, β) along (u, v) and their first two derivatives.
        let ((a0, b0), (a1, b1), (a2, b2)) = match self.kind {
            Kind::Circle { r } => (
                (r * c, r * s),
                (-r * w * s, r * w * c),
                (-r * w * w * c, -r * w * w * s),
            ),
            Kind::FigureEight { a, b } => {
                // b sin θ cos θ = (b/2) sin 2θ.
                let (s2, c2) = (2.0 * th).sin_cos();
                (
                    (a * s, 0.5 * b * s2),
                    (a * w * c, b * w * c2),
                    (-a * w * w * s, -2.0 * b * w * w * s2),
                )
            }
            Kind::Fixed => ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0)),
        };
        Desired {
            p: self.centre + self.u * a0 + self.v * b0,
            v: self.u * a1 + self.v * b1,
            a: self.u * a2 + self.v * b2,
        }
    }
}

impl hri_loop::plant::Plan<3> for Path3 {
    #[inline]
    fn at(&self, t: f64) -> Desired<3> {
        Path3::at(self, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle() -> PathConfig {
        PathConfig::Circle {
            centre_m: [0.5, 0.0, 0.4],
            normal: [0.0, 1.0, 1.0],
            in_plane_x: None,
            radius_m: 0.1,
            angular_rate_rad_s: 1.3,
            phase_rad: 0.2,
        }
    }

    fn eight() -> PathConfig {
        PathConfig::FigureEight {
            centre_m: [0.4, 0.1, 0.5],
            normal: [1.0, 0.0, 0.0],
            in_plane_x: Some([0.0, 1.0, 0.0]),
            half_width_m: 0.15,
            height_m: 0.1,
            angular_rate_rad_s: 0.7,
            phase_rad: 0.0,
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for cfg in [circle(), eight()] {
            let p = cfg.validate().unwrap();
            let h = 1e-6;
            for t in [0.0, 0.7, 3.1, 10.0] {
                let d = p.at(t);
                let v = (p.at(t + h).p - p.at(t - h).p) / (2.0 * h);
                let a = (p.at(t + h).v - p.at(t - h).v) / (2.0 * h);
                assert!((v - d.v).norm() < 1e-8, "{cfg:?} v at {t}");
                assert!((a - d.a).norm() < 1e-8, "{cfg:?} a at {t}");
            }
        }
    }

    #[test]
    fn the_circle_lies_in_its_plane_at_its_radius() {
        let p = circle().validate().unwrap();
        let n = Vector3::new(0.0, 1.0, 1.0).normalize();
        let (u, v) = p.plane_axes();
        assert!((u.cross(&v) - n).norm() < 1e-15);
        for k in 0..50 {
            let x = p.at(k as f64 * 0.13).p - Vector3::new(0.5, 0.0, 0.4);
            assert!(x.dot(&n).abs() < 1e-15);
            assert!((x.norm() - 0.1).abs() < 1e-15);
        }
    }

    /// Every direction that can be written gives the path it names: components at any scale,
    /// up to the largest finite numbers and down to the subnormal ones.
    #[test]
    fn directions_at_any_scale_give_the_same_path() {
        let scaled = |cfg: PathConfig, s: f64| match cfg {
            PathConfig::Circle {
                centre_m,
                normal,
                in_plane_x,
                radius_m,
                angular_rate_rad_s,
                phase_rad,
            } => PathConfig::Circle {
                centre_m,
                normal: normal.map(|x| x * s),
                in_plane_x: in_plane_x.map(|h| h.map(|x| x * s)),
                radius_m,
                angular_rate_rad_s,
                phase_rad,
            },
            PathConfig::FigureEight {
                centre_m,
                normal,
                in_plane_x,
                half_width_m,
                height_m,
                angular_rate_rad_s,
                phase_rad,
            } => PathConfig::FigureEight {
                centre_m,
                normal: normal.map(|x| x * s),
                in_plane_x: in_plane_x.map(|h| h.map(|x| x * s)),
                half_width_m,
                height_m,
                angular_rate_rad_s,
                phase_rad,
            },
            fixed => fixed,
        };
        let mut tilted = circle();
        if let PathConfig::Circle { in_plane_x, .. } = &mut tilted {
            *in_plane_x = Some([1.0, 0.0, 0.0]);
        }
        for cfg in [circle(), eight(), tilted] {
            let want = cfg.validate().unwrap();
            for s in [1e200, 1e300, 1e-200, 1e-310, 5e-324, 7.0] {
                let p = scaled(cfg, s).validate().unwrap();
                let ((u0, v0), (u, v)) = (want.plane_axes(), p.plane_axes());
                assert!((u - u0).norm() < 1e-15, "{s:e} {u} {u0}");
                assert!((v - v0).norm() < 1e-15, "{s:e} {v} {v0}");
                for t in [0.0, 1.3, 4.0] {
                    let (a, b) = (want.at(t).p, p.at(t).p);
                    assert!((a - b).norm() < 1e-15, "{cfg:?} at scale {s:e}: {a} vs {b}");
                }
            }
        }
        // The one case of [1e200, 0, 1e200] named in the report: a circle, not a line.
        let mut big = circle();
        if let PathConfig::Circle { normal, .. } = &mut big {
            *normal = [1e200, 0.0, 1e200];
        }
        let p = big.validate().unwrap();
        for k in 0..20 {
            let r = (p.at(k as f64 * 0.3).p - Vector3::new(0.5, 0.0, 0.4)).norm();
            assert!((r - 0.1).abs() < 1e-15, "radius {r}");
        }
    }

    #[test]
    fn the_figure_eight_crosses_its_centre_and_spans_its_size() {
        let p = eight().validate().unwrap();
        let c = Vector3::new(0.4, 0.1, 0.5);
        let period = std::f64::consts::TAU / 0.7;
        assert!((p.at(0.0).p - c).norm() < 1e-15);
        assert!((p.at(0.5 * period).p - c).norm() < 1e-12);
        let (mut wmax, mut hmax) = (0.0f64, 0.0f64);
        for k in 0..1000 {
            let x = p.at(k as f64 * period / 1000.0).p - c;
            assert!(x.x.abs() < 1e-15, "out of the plane x = 0.4");
            wmax = wmax.max(x.y.abs());
            hmax = hmax.max(x.z.abs());
        }
        assert!(
            (wmax - 0.15).abs() < 1e-6 && (hmax - 0.05).abs() < 1e-6,
            "{wmax} {hmax}"
        );
    }

    #[test]
    fn bad_paths_are_named() {
        let bad = |cfg: PathConfig, field: &str| {
            let e = cfg.validate().unwrap_err();
            assert_eq!(e.field, field, "{e}");
        };
        let with = |f: &dyn Fn(&mut PathConfig)| {
            let mut c = circle();
            f(&mut c);
            c
        };
        bad(
            with(&|c| {
                if let PathConfig::Circle { normal, .. } = c {
                    *normal = [0.0; 3];
                }
            }),
            "normal",
        );
        bad(
            with(&|c| {
                if let PathConfig::Circle { in_plane_x, .. } = c {
                    *in_plane_x = Some([0.0, 2.0, 2.0]);
                }
            }),
            "in_plane_x",
        );
        bad(
            with(&|c| {
                if let PathConfig::Circle { radius_m, .. } = c {
                    *radius_m = -0.1;
                }
            }),
            "radius_m",
        );
        bad(
            with(&|c| {
                if let PathConfig::Circle { centre_m, .. } = c {
                    centre_m[2] = f64::NAN;
                }
            }),
            "centre_m[2]",
        );
        // A normal parallel to the hint is named with both values.
        let e = with(&|c| {
            if let PathConfig::Circle { in_plane_x, .. } = c {
                *in_plane_x = Some([0.0, -3.0, -3.0]);
            }
        })
        .validate()
        .unwrap_err();
        assert!(
            matches!(&e.problem, Problem::Parallel { other, .. } if other == "normal"),
            "{e}"
        );
        assert!(e.to_string().contains("[0.0, -3.0, -3.0]"), "{e}");
        assert!(e.to_string().contains("[0.0, 1.0, 1.0]"), "{e}");
        // Unknown keys are refused by the file reader.
        let e = toml::from_str::<PathConfig>(
            "kind = \"circle\"\ncentre_m = [0, 0, 0]\nnormal = [0, 0, 1]\nradius_m = 1\nangular_rate_rad_s = 1\nradius = 2",
        )
        .unwrap_err();
        assert!(e.to_string().contains("radius"), "{e}");
    }
}
