//! The planar two-link arm in the vertical plane (Section 4 of the paper).
//!
//! Conventions: the base is at the origin, `x` points right and `y` up, gravity acts along `−y`.
//! `q1` is the angle of link 1 from the horizontal `x` axis, counter-clockwise positive; `q2` is
//! the angle of link 2 relative to link 1, counter-clockwise positive. The end effector is at
//! `x = L1 cos q1 + L2 cos(q1 + q2)`, `y = L1 sin q1 + L2 sin(q1 + q2)`.

use crate::{AccelMap, ConfigError, DEFAULT_SINGULARITY_TOL, KinematicsError, Manipulator};
use hri_config::{non_negative, positive};
use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

/// How the mass of each link is distributed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MassDistribution {
    /// A point mass at the distal end of each link, no rotational inertia: the textbook model
    /// (Lewis, Dawson & Abdallah, the paper's ref. \[23\]) and the default.
    #[default]
    PointAtEnd,
    /// A uniform rod: centre of mass at mid-length, inertia `m L² / 12` about it.
    UniformRod,
}

/// Which inverse-kinematics branch to take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Elbow {
    /// `q2 < 0`: the elbow lies above (counter-clockwise of) the line from the base to the tip.
    #[default]
    Up,
    /// `q2 > 0`: the elbow lies below the base-to-tip line.
    Down,
}

fn default_singularity_tol() -> f64 {
    DEFAULT_SINGULARITY_TOL
}

/// What a user writes to describe a two-link arm (SI units, unit in the field name).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwoLinkConfig {
    /// Link lengths `[L1, L2]` (m).
    pub link_lengths_m: [f64; 2],
    /// Link masses `[m1, m2]` (kg).
    pub link_masses_kg: [f64; 2],
    /// Gravitational acceleration `g` (m/s²), acting along `−y`. Zero switches gravity off.
    pub gravity_m_s2: f64,
    /// Mass distribution of the links.
    #[serde(default)]
    pub mass_distribution: MassDistribution,
    /// `|det J|` below this (m²) is a singular configuration.
    #[serde(default = "default_singularity_tol")]
    pub singularity_tol_m2: f64,
    /// A point mass carried at the tip of link 2 (kg), e.g. a payload; 0 by default. It is
    /// folded into link 2's mass, centre of mass and inertia (parallel-axis theorem).
    #[serde(default)]
    pub tip_payload_kg: f64,
}

impl TwoLinkConfig {
    /// The paper's arm (Section 4): `L1 = L2 = 1 m`, `m1 = m2 = 3 kg`, `g = 9.81 m/s²`, point
    /// masses at the link ends.
    pub fn paper() -> Self {
        Self {
            link_lengths_m: [1.0, 1.0],
            link_masses_kg: [3.0, 3.0],
            gravity_m_s2: 9.81,
            mass_distribution: MassDistribution::PointAtEnd,
            singularity_tol_m2: DEFAULT_SINGULARITY_TOL,
            tip_payload_kg: 0.0,
        }
    }
}

/// A validated planar two-link arm. Immutable; all methods are pure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoLinkArm {
    config: TwoLinkConfig,
    l1: f64,
    l2: f64,
    m1: f64,
    m2: f64,
    /// Distance of each link's centre of mass from its proximal joint.
    lc1: f64,
    lc2: f64,
    g: f64,
    /// The configuration-independent products of the model, computed once.
    k: Coefficients,
}

/// `M̄ = [[a + 2b c2, d + b c2], [d + b c2, d]]`, `C̄`'s `h = −b s2`, `Ḡ = (g1 c1 + g2 c12, g2 c12)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Coefficients {
    /// `a = m1 lc1² + I1 + m2 (l1² + lc2²) + I2` (`I1`, `I2` the links' rotational inertias
    /// about their centres of mass).
    a: f64,
    /// `b = m2 l1 lc2`.
    b: f64,
    /// `d = m2 lc2² + I2`.
    d: f64,
    /// `(m1 lc1 + m2 l1) g`.
    g1: f64,
    /// `m2 lc2 g`.
    g2: f64,
}

impl TwoLinkArm {
    /// Validate a configuration: lengths and masses finite and `> 0`, gravity finite and `≥ 0`,
    /// singularity threshold finite and `> 0`.
    pub fn new(config: TwoLinkConfig) -> Result<Self, ConfigError> {
        positive("link_lengths_m[0]", config.link_lengths_m[0])?;
        positive("link_lengths_m[1]", config.link_lengths_m[1])?;
        positive("link_masses_kg[0]", config.link_masses_kg[0])?;
        positive("link_masses_kg[1]", config.link_masses_kg[1])?;
        non_negative("gravity_m_s2", config.gravity_m_s2)?;
        positive("singularity_tol_m2", config.singularity_tol_m2)?;
        non_negative("tip_payload_kg", config.tip_payload_kg)?;
        let [l1, l2] = config.link_lengths_m;
        let [m1, m2_link] = config.link_masses_kg;
        let (lc1, lc2_link, i1, i2_link) = match config.mass_distribution {
            MassDistribution::PointAtEnd => (l1, l2, 0.0, 0.0),
            MassDistribution::UniformRod => (
                0.5 * l1,
                0.5 * l2,
                m1 * l1 * l1 / 12.0,
                m2_link * l2 * l2 / 12.0,
            ),
        };
        // Fold the tip payload into link 2 (parallel-axis theorem about the new centre of mass).
        let p = config.tip_payload_kg;
        let m2 = m2_link + p;
        let lc2 = (m2_link * lc2_link + p * l2) / m2;
        let i2 = i2_link + m2_link * (lc2_link - lc2).powi(2) + p * (l2 - lc2).powi(2);
        let g = config.gravity_m_s2;
        let k = Coefficients {
            a: m1 * lc1 * lc1 + i1 + m2 * (l1 * l1 + lc2 * lc2) + i2,
            b: m2 * l1 * lc2,
            d: m2 * lc2 * lc2 + i2,
            g1: (m1 * lc1 + m2 * l1) * g,
            g2: m2 * lc2 * g,
        };
        Ok(Self {
            config,
            l1,
            l2,
            m1,
            m2,
            lc1,
            lc2,
            g,
            k,
        })
    }

    /// The configuration this arm was built from.
    pub fn config(&self) -> &TwoLinkConfig {
        &self.config
    }

    /// Inverse kinematics on the chosen elbow branch: the joint angles that put the tip at `x`.
    ///
    /// Fails with [`KinematicsError::Unreachable`] when `|x|` lies outside `[|L1 − L2|, L1 + L2]`
    /// and with [`KinematicsError::NonFinite`] on a non-finite target. Angles are returned with
    /// `q1 ∈ (−π, π]` and `q2 ∈ [−π, π]`.
    pub fn inverse_kinematics(
        &self,
        x: &Vector2<f64>,
        elbow: Elbow,
    ) -> Result<Vector2<f64>, KinematicsError> {
        for i in 0..2 {
            if !x[i].is_finite() {
                return Err(KinematicsError::NonFinite {
                    index: i,
                    value: x[i],
                });
            }
        }
        let (l1, l2) = (self.l1, self.l2);
        let d2 = x.norm_squared();
        let c2 = (d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if !(-1.0..=1.0).contains(&c2) {
            return Err(KinematicsError::Unreachable {
                x: x[0],
                y: x[1],
                distance: d2.sqrt(),
                min_reach: (l1 - l2).abs(),
                max_reach: l1 + l2,
            });
        }
        let s2_abs = (1.0 - c2 * c2).max(0.0).sqrt();
        let s2 = match elbow {
            Elbow::Up => -s2_abs,
            Elbow::Down => s2_abs,
        };
        let q2 = s2.atan2(c2);
        let q1 = x[1].atan2(x[0]) - (l2 * s2).atan2(l1 + l2 * c2);
        // Wrap q1 into (−π, π].
        let q1 = (q1 + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        Ok(Vector2::new(q1, q2))
    }

    /// The elbow, the second joint's position `L1 (cos q1, sin q1)` (m): with the base and
    /// the tip, the arm's skeleton, which a replay draws.
    pub fn elbow_position(&self, q: &Vector2<f64>) -> Vector2<f64> {
        let (s1, c1) = q[0].sin_cos();
        Vector2::new(self.l1 * c1, self.l1 * s1)
    }

    /// `det J = L1 L2 sin q2` (m²).
    pub fn jacobian_determinant(&self, q: &Vector2<f64>) -> f64 {
        self.l1 * self.l2 * q[1].sin()
    }
}

impl Manipulator<2> for TwoLinkArm {
    /// The closed forms need none.
    type Scratch = ();

    fn joint_inertia(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        let c2 = q[1].cos();
        let k = &self.k;
        let m12 = k.d + k.b * c2;
        Matrix2::new(k.a + 2.0 * k.b * c2, m12, m12, k.d)
    }

    fn joint_coriolis(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Matrix2<f64> {
        // Christoffel form: c_kj = Σ_i ½(∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k) q̇_i.
        let h = -self.k.b * q[1].sin();
        Matrix2::new(h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0)
    }

    fn joint_gravity(&self, q: &Vector2<f64>) -> Vector2<f64> {
        let c1 = q[0].cos();
        let c12 = (q[0] + q[1]).cos();
        let g2 = self.k.g2 * c12;
        Vector2::new(self.k.g1 * c1 + g2, g2)
    }

    fn potential_energy(&self, q: &Vector2<f64>) -> f64 {
        let s1 = q[0].sin();
        let s12 = (q[0] + q[1]).sin();
        self.g * (self.m1 * self.lc1 * s1 + self.m2 * (self.l1 * s1 + self.lc2 * s12))
    }

    fn forward_kinematics(&self, q: &Vector2<f64>) -> Vector2<f64> {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        Vector2::new(self.l1 * c1 + self.l2 * c12, self.l1 * s1 + self.l2 * s12)
    }

    fn jacobian(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let (l1, l2) = (self.l1, self.l2);
        Matrix2::new(-l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12)
    }

    fn jacobian_dot(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Matrix2<f64> {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let (l1, l2) = (self.l1, self.l2);
        let w1 = qd[0];
        let w12 = qd[0] + qd[1];
        Matrix2::new(
            -l1 * c1 * w1 - l2 * c12 * w12,
            -l2 * c12 * w12,
            -l1 * s1 * w1 - l2 * s12 * w12,
            -l2 * s12 * w12,
        )
    }

    fn singularity_tol(&self) -> f64 {
        self.config.singularity_tol_m2
    }

    /// The forearm's turn `q1 + q2` about the plane's normal (`z`, out of the `x`-`y` plane).
    fn tool_rotation_in(
        &self,
        _scratch: &mut (),
        q: &Vector2<f64>,
    ) -> Option<nalgebra::Matrix3<f64>> {
        let (s, c) = (q[0] + q[1]).sin_cos();
        Some(nalgebra::Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0))
    }

    fn kinematics(&self, q: &Vector2<f64>) -> (Vector2<f64>, Matrix2<f64>) {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let (l1, l2) = (self.l1, self.l2);
        (
            Vector2::new(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12),
            Matrix2::new(-l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12),
        )
    }

    fn forward_dynamics_joint(
        &self,
        q: &Vector2<f64>,
        qd: &Vector2<f64>,
        tau_joint: &Vector2<f64>,
    ) -> Result<Vector2<f64>, KinematicsError> {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        self.joint_accel_from_trig([s1, c1, s12, c12], qd, tau_joint)
    }

    /// The Jacobian holds `l1 c1 + l2 c12`, `l2 c12`, `−l1 s1 − l2 s12` and `−l2 s12`, so the
    /// trigonometry of the dynamics is read off it instead of being recomputed (the closed loop
    /// calls this with the `J` of [`Manipulator::kinematics`] at the same `q`, as the trait
    /// requires; a debug build checks that).
    fn forward_dynamics_given_jacobian(
        &self,
        q: &Vector2<f64>,
        qd: &Vector2<f64>,
        j: &Matrix2<f64>,
        tau_cartesian: &Vector2<f64>,
        f_ext: &Vector2<f64>,
    ) -> Result<Vector2<f64>, KinematicsError> {
        debug_assert!(
            (j - self.jacobian(q)).abs().max() <= 1e-12 * (self.l1 + self.l2),
            "forward_dynamics_given_jacobian: `j` is not the Jacobian at `q`"
        );
        self.joint_accel_from_trig(
            self.trig_from_jacobian(j),
            qd,
            &(j.transpose() * (tau_cartesian + f_ext)),
        )
    }

    /// The closed form of [`Self::forward_dynamics_given_jacobian`] as an affine map, with the
    /// trigonometry read off `j` the same way: one division (`1/det M̄`) and no solve.
    #[inline]
    fn accel_map_given_jacobian(
        &self,
        _q: &Vector2<f64>,
        qd: &Vector2<f64>,
        j: &Matrix2<f64>,
    ) -> Result<AccelMap<2>, KinematicsError> {
        let t = self.joint_terms(self.trig_from_jacobian(j), qd)?;
        // M̄⁻¹ = [[m22, −m12], [−m12, m11]] / det.
        let inv = Matrix2::new(t.m22, -t.m12, -t.m12, t.m11) * t.inv_det;
        Ok(AccelMap {
            gain: inv * j.transpose(),
            bias: -(inv * Vector2::new(t.cq[0] + t.g[0], t.cq[1] + t.g[1])),
            command_bias: Vector2::zeros(),
        })
    }
}

impl TwoLinkArm {
    /// `[sin q1, cos q1, sin q12, cos q12]` read off the Jacobian at `q` (it holds
    /// `−l1 s1 − l2 s12`, `−l2 s12`, `l1 c1 + l2 c12` and `l2 c12`).
    #[inline]
    fn trig_from_jacobian(&self, j: &Matrix2<f64>) -> [f64; 4] {
        let (l1, l2) = (self.l1, self.l2);
        [
            (j[(0, 1)] - j[(0, 0)]) / l1,
            (j[(1, 0)] - j[(1, 1)]) / l1,
            -j[(0, 1)] / l2,
            j[(1, 1)] / l2,
        ]
    }

    /// `q̈ = M̄⁻¹(τ̄ − C̄ q̇ − Ḡ)` in closed form (2 × 2) from `[sin q1, cos q1, sin q12, cos q12]`
    /// (`q12 = q1 + q2`).
    #[inline]
    fn joint_accel_from_trig(
        &self,
        trig: [f64; 4],
        qd: &Vector2<f64>,
        tau_joint: &Vector2<f64>,
    ) -> Result<Vector2<f64>, KinematicsError> {
        let t = self.joint_terms(trig, qd)?;
        let r1 = tau_joint[0] - t.cq[0] - t.g[0];
        let r2 = tau_joint[1] - t.cq[1] - t.g[1];
        Ok(Vector2::new(
            (t.m22 * r1 - t.m12 * r2) / t.det,
            (t.m11 * r2 - t.m12 * r1) / t.det,
        ))
    }

    /// `M̄`, `det M̄`, `C̄ q̇` and `Ḡ` in closed form from `[sin q1, cos q1, sin q12, cos q12]`;
    /// `sin q2`, `cos q2` follow by the difference formulas. Fails when `det M̄` is not positive
    /// and finite.
    #[inline]
    fn joint_terms(
        &self,
        [s1, c1, s12, c12]: [f64; 4],
        qd: &Vector2<f64>,
    ) -> Result<JointTerms, KinematicsError> {
        let s2 = s12 * c1 - c12 * s1;
        let c2 = c12 * c1 + s12 * s1;
        let k = &self.k;
        let m22 = k.d;
        let m12 = k.d + k.b * c2;
        let m11 = k.a + 2.0 * k.b * c2;
        let h = -k.b * s2;
        let g2 = k.g2 * c12;
        let g1 = k.g1 * c1 + g2;
        // C̄ q̇ with C̄ = [[h q̇2, h(q̇1 + q̇2)], [−h q̇1, 0]].
        let cq1 = h * qd[1] * qd[0] + h * (qd[0] + qd[1]) * qd[1];
        let cq2 = -h * qd[0] * qd[0];
        let det = m11 * m22 - m12 * m12;
        let inv_det = 1.0 / det;
        // `0 < det < ∞` as `det > 0 && 1/det > 0`: the direct form is folded into an FP-class
        // test that x86-64 lowers to ~30 integer instructions.
        if !(det > 0.0 && inv_det > 0.0) {
            return Err(KinematicsError::Singular {
                det_abs: det.abs(),
                tol: 0.0,
            });
        }
        Ok(JointTerms {
            m11,
            m12,
            m22,
            det,
            inv_det,
            cq: [cq1, cq2],
            g: [g1, g2],
        })
    }
}

/// The configuration-dependent terms of the joint-space model at one state.
struct JointTerms {
    m11: f64,
    m12: f64,
    m22: f64,
    det: f64,
    inv_det: f64,
    /// `C̄ q̇`.
    cq: [f64; 2],
    /// `Ḡ`.
    g: [f64; 2],
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CartesianModel;

    #[test]
    fn paper_config_is_valid_and_ik_branches_differ() {
        let arm = TwoLinkArm::new(TwoLinkConfig::paper()).unwrap();
        let x = Vector2::new(1.1, 0.6);
        let up = arm.inverse_kinematics(&x, Elbow::Up).unwrap();
        let down = arm.inverse_kinematics(&x, Elbow::Down).unwrap();
        assert!(up[1] < 0.0 && down[1] > 0.0);
        // Elbow up: the elbow is above the base-to-tip line.
        let elbow = Vector2::new(up[0].cos(), up[0].sin());
        let cross = x[0] * elbow[1] - x[1] * elbow[0];
        assert!(cross > 0.0);
    }

    #[test]
    fn invalid_config_names_the_field() {
        let mut c = TwoLinkConfig::paper();
        c.link_masses_kg[1] = -1.0;
        let e = TwoLinkArm::new(c).unwrap_err();
        assert!(e.to_string().contains("link_masses_kg[1]"), "{e}");
        let mut c = TwoLinkConfig::paper();
        c.link_lengths_m[0] = f64::NAN;
        assert!(
            TwoLinkArm::new(c)
                .unwrap_err()
                .to_string()
                .contains("link_lengths_m[0]")
        );
    }

    #[test]
    fn unreachable_and_singular_are_typed_errors() {
        let arm = TwoLinkArm::new(TwoLinkConfig::paper()).unwrap();
        let e = arm
            .inverse_kinematics(&Vector2::new(3.0, 0.0), Elbow::Up)
            .unwrap_err();
        assert!(matches!(e, KinematicsError::Unreachable { .. }));
        let e = arm
            .inverse_kinematics(&Vector2::new(f64::NAN, 0.0), Elbow::Up)
            .unwrap_err();
        assert!(matches!(e, KinematicsError::NonFinite { index: 0, .. }));
        let q = Vector2::new(0.3, 0.0);
        let e = arm.cartesian_dynamics(&q, &Vector2::zeros()).unwrap_err();
        assert!(matches!(e, KinematicsError::Singular { .. }));
    }

    #[test]
    fn payload_on_point_mass_arm_adds_to_link_mass() {
        let mut c = TwoLinkConfig::paper();
        c.tip_payload_kg = 1.5;
        let a = TwoLinkArm::new(c).unwrap();
        let mut c2 = TwoLinkConfig::paper();
        c2.link_masses_kg[1] = 4.5;
        let b = TwoLinkArm::new(c2).unwrap();
        let q = Vector2::new(0.3, -0.9);
        assert!((a.joint_inertia(&q) - b.joint_inertia(&q)).norm() < 1e-12);
        assert!((a.joint_gravity(&q) - b.joint_gravity(&q)).norm() < 1e-12);
        // On a rod arm the payload moves link 2's centre of mass outwards.
        let mut r = TwoLinkConfig::paper();
        r.mass_distribution = MassDistribution::UniformRod;
        let r0 = TwoLinkArm::new(r).unwrap();
        r.tip_payload_kg = 1.0;
        let r1 = TwoLinkArm::new(r).unwrap();
        assert!(r1.joint_inertia(&q)[(1, 1)] > r0.joint_inertia(&q)[(1, 1)] + 0.99);
    }

    #[test]
    fn gravity_is_gradient_of_potential() {
        for dist in [MassDistribution::PointAtEnd, MassDistribution::UniformRod] {
            let mut c = TwoLinkConfig::paper();
            c.mass_distribution = dist;
            let arm = TwoLinkArm::new(c).unwrap();
            let q = Vector2::new(0.4, -1.1);
            let g = arm.joint_gravity(&q);
            let h = 1e-6;
            for i in 0..2 {
                let mut qp = q;
                let mut qm = q;
                qp[i] += h;
                qm[i] -= h;
                let fd = (arm.potential_energy(&qp) - arm.potential_energy(&qm)) / (2.0 * h);
                assert!((fd - g[i]).abs() < 1e-6, "{dist:?} {i}: {fd} vs {}", g[i]);
            }
        }
    }
}
