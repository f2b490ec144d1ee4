//! Spatial algebra for the serial-chain algorithms (Featherstone's notation, 6-D vectors as
//! pairs of 3-D ones): rigid placements, motion and force vectors, rigid-body inertias.
//!
//! Conventions. A [`Placement`] `(R, t)` of frame `b` in frame `a` maps coordinates
//! `p_a = R p_b + t`. A motion vector `(ω, v)` holds the angular velocity and the linear
//! velocity of the point at the frame's origin; a force vector `(n, f)` the moment about the
//! origin and the force. All quantities are in the frame they are expressed in; `act_*` maps
//! from `b` to `a`, `inv_act_*` from `a` to `b`.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// The pose of one frame in another: `p_parent = rotation · p_child + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Rotation from the child frame's axes to the parent's.
    pub rotation: Matrix3<f64>,
    /// Origin of the child frame in the parent frame (m).
    pub translation: Vector3<f64>,
}

impl Placement {
    /// The identity placement.
    pub const IDENTITY: Self = Self {
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        translation: Vector3::new(0.0, 0.0, 0.0),
    };

    /// A placement from URDF's `xyz` (m) and `rpy` (rad): `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let (sr, cr) = rpy[0].sin_cos();
        let (sp, cp) = rpy[1].sin_cos();
        let (sy, cy) = rpy[2].sin_cos();
        let rotation = Matrix3::new(
            cy * cp,
            cy * sp * sr - sy * cr,
            cy * sp * cr + sy * sr,
            sy * cp,
            sy * sp * sr + cy * cr,
            sy * sp * cr - cy * sr,
            -sp,
            cp * sr,
            cp * cr,
        );
        Self {
            rotation,
            translation: Vector3::from(xyz),
        }
    }

    /// `self ∘ child`: the placement of a frame given in `self`'s child frame.
    #[inline]
    pub fn compose(&self, child: &Placement) -> Placement {
        Placement {
            rotation: self.rotation * child.rotation,
            translation: self.translation + self.rotation * child.translation,
        }
    }

    /// The inverse placement (the parent in the child).
    #[inline]
    pub fn inverse(&self) -> Placement {
        let rt = self.rotation.transpose();
        Placement {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// A point given in the child frame, in the parent frame.
    #[inline]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// A motion vector from the child frame to the parent frame.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let w = self.rotation * m.angular;
        Motion {
            angular: w,
            linear: self.rotation * m.linear + self.translation.cross(&w),
        }
    }

    /// A motion vector from the parent frame to the child frame.
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion) -> Motion {
        let rt = self.rotation.transpose();
        Motion {
            angular: rt * m.angular,
            linear: rt * (m.linear - self.translation.cross(&m.angular)),
        }
    }

    /// A force vector from the child frame to the parent frame.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rotation * f.linear;
        Force {
            angular: self.rotation * f.angular + self.translation.cross(&lin),
            linear: lin,
        }
    }

    /// The 6×6 matrix of [`Self::act_motion`] in `(ω, v)` order.
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let r = self.rotation;
        let tr = skew(&self.translation) * r;
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&tr);
        x
    }
}

/// A spatial motion vector (twist or spatial acceleration).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Angular part `ω` (rad/s, or rad/s² for an acceleration).
    pub angular: Vector3<f64>,
    /// Linear part: the velocity of the point at the frame's origin (m/s, or m/s²).
    pub linear: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    pub const ZERO: Self = Self {
        angular: Vector3::new(0.0, 0.0, 0.0),
        linear: Vector3::new(0.0, 0.0, 0.0),
    };

    /// `self × m` (motion cross product, `crm(self) m`).
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            angular: self.angular.cross(&m.angular),
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        }
    }

    /// `self ×* f` (force cross product, `crf(self) f`).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            linear: self.angular.cross(&f.linear),
        }
    }

    /// `self · s` scaled: `self + s · k`.
    #[inline]
    pub fn add_scaled(&self, s: &Motion, k: f64) -> Motion {
        Motion {
            angular: self.angular + s.angular * k,
            linear: self.linear + s.linear * k,
        }
    }

    /// As a 6-vector `(ω, v)`.
    #[inline]
    pub fn to_vector(self) -> Vector6<f64> {
        Vector6::new(
            self.angular.x,
            self.angular.y,
            self.angular.z,
            self.linear.x,
            self.linear.y,
            self.linear.z,
        )
    }

    /// From a 6-vector `(ω, v)`.
    #[inline]
    pub fn from_vector(v: &Vector6<f64>) -> Motion {
        Motion {
            angular: Vector3::new(v[0], v[1], v[2]),
            linear: Vector3::new(v[3], v[4], v[5]),
        }
    }
}

/// A spatial force vector (wrench, or momentum).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Moment about the frame's origin (N·m).
    pub angular: Vector3<f64>,
    /// Force (N).
    pub linear: Vector3<f64>,
}

impl Force {
    /// The zero force.
    pub const ZERO: Self = Self {
        angular: Vector3::new(0.0, 0.0, 0.0),
        linear: Vector3::new(0.0, 0.0, 0.0),
    };

    /// The power `f · m` of this force on a motion.
    #[inline]
    pub fn dot(&self, m: &Motion) -> f64 {
        self.angular.dot(&m.angular) + self.linear.dot(&m.linear)
    }

    /// As a 6-vector `(n, f)`.
    #[inline]
    pub fn to_vector(self) -> Vector6<f64> {
        Vector6::new(
            self.angular.x,
            self.angular.y,
            self.angular.z,
            self.linear.x,
            self.linear.y,
            self.linear.z,
        )
    }

    /// From a 6-vector `(n, f)`.
    #[inline]
    pub fn from_vector(v: &Vector6<f64>) -> Force {
        Force {
            angular: Vector3::new(v[0], v[1], v[2]),
            linear: Vector3::new(v[3], v[4], v[5]),
        }
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force {
            angular: self.angular + o.angular,
            linear: self.linear + o.linear,
        }
    }
}

impl std::ops::AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.angular += o.angular;
        self.linear += o.linear;
    }
}

impl std::ops::Sub for Force {
    type Output = Force;
    #[inline]
    fn sub(self, o: Force) -> Force {
        Force {
            angular: self.angular - o.angular,
            linear: self.linear - o.linear,
        }
    }
}

/// The inertia of a rigid body (or of several rigidly joined), about a frame's origin:
/// mass `m`, first moment `h = m c` (`c` the centre of mass) and the rotational inertia `Ī`
/// about the origin (`Ī = I_c − m [c]×²`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// First moment of mass `m c` (kg·m).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame's origin (kg·m²).
    pub rotational: Matrix3<f64>,
}

impl Inertia {
    /// No mass.
    pub const ZERO: Self = Self {
        mass: 0.0,
        first_moment: Vector3::new(0.0, 0.0, 0.0),
        rotational: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// From the mass, the centre of mass and the rotational inertia about the centre of mass,
    /// all in this frame.
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        let sc = skew(&com);
        Inertia {
            mass,
            first_moment: com * mass,
            rotational: inertia_com - sc * sc * mass,
        }
    }

    /// The momentum `I m` of a motion: `n = Ī ω + h × v`, `f = m v − h × ω`.
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            angular: self.rotational * m.angular + self.first_moment.cross(&m.linear),
            linear: m.linear * self.mass - self.first_moment.cross(&m.angular),
        }
    }

    /// This inertia, given in a child frame, expressed about the parent frame of `x`.
    #[inline(always)]
    pub fn act(&self, x: &Placement) -> Inertia {
        let r = &x.rotation;
        let p = &x.translation;
        let rh = r * self.first_moment;
        // `R Ī Rᵀ − ([Rh]×[p]× + [p]×[Rh]×) − m [p]×[p]×`, with `[a]×[b]× = b aᵀ − (a·b) I`:
        // `R Ī Rᵀ − (p (Rh)ᵀ + Rh pᵀ) − m p pᵀ + (2 Rh·p + m p·p) I`, symmetric, the upper
        // triangle computed and mirrored.
        let t = r * self.rotational;
        let d = 2.0 * rh.dot(p) + self.mass * p.dot(p);
        let mut rot = Matrix3::zeros();
        for i in 0..3 {
            for j in i..3 {
                let rir = t[(i, 0)] * r[(j, 0)] + t[(i, 1)] * r[(j, 1)] + t[(i, 2)] * r[(j, 2)];
                let v = rir - (p[i] * rh[j] + rh[i] * p[j]) - self.mass * p[i] * p[j];
                rot[(i, j)] = v;
                rot[(j, i)] = v;
            }
            rot[(i, i)] += d;
        }
        Inertia {
            mass: self.mass,
            first_moment: rh + p * self.mass,
            rotational: rot,
        }
    }

    /// The 6×6 matrix of [`Self::mul_motion`] in `(ω, v)` → `(n, f)` order.
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        let sh = skew(&self.first_moment);
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotational);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&sh);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-sh));
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
        m
    }

    /// Centre of mass (m); the origin for a massless body.
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }
}

impl std::ops::Add for Inertia {
    type Output = Inertia;
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rotational: self.rotational + o.rotational,
        }
    }
}

impl std::ops::AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

/// A rigid body's inertia by its mass, centre of mass `c` and rotational inertia `I_c` about
/// `c`, in the body's frame: the form [`Self::act`] moves to another frame with fewer products
/// than [`Inertia::act`] (`c` moved as a point, `I_c` rotated, the parallel-axis term added
/// once, in the new frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CentredInertia {
    mass: f64,
    com: Vector3<f64>,
    rotational: Matrix3<f64>,
}

impl CentredInertia {
    /// From an inertia about a frame's origin, of positive mass: `c = h / m`,
    /// `I_c = Ī + m [c]×²` with `[c]×² = c cᵀ − (c·c) 1`.
    pub(crate) fn new(i: &Inertia) -> Self {
        let com = i.first_moment / i.mass;
        let mut rotational = i.rotational + com * com.transpose() * i.mass;
        let cc = com.dot(&com) * i.mass;
        for k in 0..3 {
            rotational[(k, k)] -= cc;
        }
        Self {
            mass: i.mass,
            com,
            rotational,
        }
    }

    /// The inertia about the parent frame of `x`, the body given in its child frame:
    /// `c' = R c + t`, `h' = m c'`, `Ī' = R I_c Rᵀ + m ((c'·c') 1 − c' c'ᵀ)`, symmetric, the
    /// upper triangle computed and mirrored. Equal to [`Inertia::act`] of the origin form up
    /// to round-off.
    #[inline(always)]
    pub(crate) fn act(&self, x: &Placement) -> Inertia {
        let r = &x.rotation;
        let c = r * self.com + x.translation;
        let h = c * self.mass;
        let d = h.dot(&c);
        let mut rot = congruence_symmetric(r, &self.rotational);
        for i in 0..3 {
            for j in i..3 {
                let v = rot[(i, j)] - h[i] * c[j];
                rot[(i, j)] = v;
                rot[(j, i)] = v;
            }
            rot[(i, i)] += d;
        }
        Inertia {
            mass: self.mass,
            first_moment: h,
            rotational: rot,
        }
    }
}

/// An articulated-body inertia (Featherstone, §7.2) by its 3 × 3 blocks, `[[A, B], [Bᵀ, C]]`
/// with `A` and `C` symmetric, acting on a motion `(ω, v)` as `n = A ω + B v`,
/// `f = Bᵀ ω + C v`. The symmetric blocks are computed by their upper triangles and mirrored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Articulated {
    pub(crate) a: Matrix3<f64>,
    pub(crate) b: Matrix3<f64>,
    pub(crate) c: Matrix3<f64>,
}

impl Articulated {
    pub(crate) const ZERO: Self = Self {
        a: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        b: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        c: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// A rigid body's inertia: `A = Ī`, `B = [h]×`, `C = m 1`.
    #[inline]
    pub(crate) fn rigid(i: &Inertia) -> Self {
        Self {
            a: i.rotational,
            b: skew(&i.first_moment),
            c: Matrix3::from_diagonal_element(i.mass),
        }
    }

    /// `I m`.
    #[inline]
    pub(crate) fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            angular: self.a * m.angular + self.b * m.linear,
            linear: self.b.tr_mul(&m.angular) + self.c * m.linear,
        }
    }

    /// `I − u uᵀ k`, `u` read as the 6-vector `(n, f)`.
    #[inline]
    pub(crate) fn sub_outer(&self, u: &Force, k: f64) -> Self {
        let (n, f) = (&u.angular, &u.linear);
        let (nk, fk) = (n * k, f * k);
        let mut out = *self;
        for i in 0..3 {
            for j in i..3 {
                out.a[(i, j)] -= nk[i] * n[j];
                out.a[(j, i)] = out.a[(i, j)];
                out.c[(i, j)] -= fk[i] * f[j];
                out.c[(j, i)] = out.c[(i, j)];
            }
            for j in 0..3 {
                out.b[(i, j)] -= nk[i] * f[j];
            }
        }
        out
    }

    /// `X* I X⁻¹`: this inertia, given in the child frame of `x`, in its parent frame. With
    /// `A', B', C'` the blocks rotated by `R` and `T = [t]×`:
    /// `B'' = B' + T C'`, `A'' = A' − B'' T − (B' T)ᵀ`, `C'' = C'`.
    #[inline]
    pub(crate) fn act(&self, x: &Placement) -> Self {
        let r = &x.rotation;
        let t = &x.translation;
        let a = congruence_symmetric(r, &self.a);
        let c = congruence_symmetric(r, &self.c);
        let b = r * self.b * r.transpose();
        // `T M` by columns (`t × m_j`), `M T` by rows (`m_i × t`).
        let tc = Matrix3::from_columns(&[
            t.cross(&c.column(0)),
            t.cross(&c.column(1)),
            t.cross(&c.column(2)),
        ]);
        let b2 = b + tc;
        let row_cross = |m: &Matrix3<f64>, i: usize| {
            let r = Vector3::new(m[(i, 0)], m[(i, 1)], m[(i, 2)]);
            r.cross(t)
        };
        let b2t = [row_cross(&b2, 0), row_cross(&b2, 1), row_cross(&b2, 2)];
        let bt = [row_cross(&b, 0), row_cross(&b, 1), row_cross(&b, 2)];
        let mut a2 = a;
        for i in 0..3 {
            for j in i..3 {
                a2[(i, j)] -= b2t[i][j] + bt[j][i];
                a2[(j, i)] = a2[(i, j)];
            }
        }
        Self { a: a2, b: b2, c }
    }

    /// The 6×6 matrix in `(ω, v)` → `(n, f)` order.
    #[cfg(test)]
    pub(crate) fn matrix(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.a);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&self.b);
        m.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&self.b.transpose());
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.c);
        m
    }
}

impl std::ops::AddAssign for Articulated {
    #[inline]
    fn add_assign(&mut self, o: Articulated) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }
}

/// `R S Rᵀ` for a symmetric `S`: `R S` in full, then the upper triangle of the product with
/// `Rᵀ`, mirrored.
#[inline(always)]
fn congruence_symmetric(r: &Matrix3<f64>, s: &Matrix3<f64>) -> Matrix3<f64> {
    let rs = r * s;
    let mut out = Matrix3::zeros();
    for i in 0..3 {
        for j in i..3 {
            let v = rs[(i, 0)] * r[(j, 0)] + rs[(i, 1)] * r[(j, 1)] + rs[(i, 2)] * r[(j, 2)];
            out[(i, j)] = v;
            out[(j, i)] = v;
        }
    }
    out
}

/// `[a]×`, the matrix of `a × ·`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The rotation by `angle` about the unit `axis` (Rodrigues' formula).
#[inline]
pub fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    rotation_about(axis, s, c)
}

/// The rotation about the unit `axis` by the angle whose sine and cosine are `s` and `c`.
#[inline]
pub(crate) fn rotation_about(axis: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// The 6×6 matrix of `m × ·` (motion cross product).
pub fn cross_motion_matrix(m: &Motion) -> Matrix6<f64> {
    let mut x = Matrix6::zeros();
    let w = skew(&m.angular);
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&m.linear));
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn placement() -> Placement {
        Placement::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -1.1, 2.0])
    }

    #[test]
    fn rotation_is_orthonormal_and_inverse_undoes_it() {
        let x = placement();
        assert!((x.rotation * x.rotation.transpose() - Matrix3::identity()).norm() < 1e-14);
        assert!((x.rotation.determinant() - 1.0).abs() < 1e-14);
        let id = x.compose(&x.inverse());
        assert!((id.rotation - Matrix3::identity()).norm() < 1e-14);
        assert!(id.translation.norm() < 1e-14);
    }

    #[test]
    fn vector_maps_agree_with_their_matrices() {
        let x = placement();
        let m = Motion {
            angular: Vector3::new(0.1, -0.7, 0.3),
            linear: Vector3::new(1.0, 0.2, -0.5),
        };
        let xm = x.motion_matrix();
        assert!((x.act_motion(&m).to_vector() - xm * m.to_vector()).norm() < 1e-14);
        assert!((x.inv_act_motion(&x.act_motion(&m)).to_vector() - m.to_vector()).norm() < 1e-14);
        // Force map = inverse transpose of the motion map.
        let f = Force {
            angular: Vector3::new(0.4, 0.1, -0.2),
            linear: Vector3::new(-1.0, 0.5, 2.0),
        };
        let xf = xm
            .try_inverse()
            .expect("a rigid motion map is invertible")
            .transpose();
        assert!((x.act_force(&f).to_vector() - xf * f.to_vector()).norm() < 1e-13);
        // Power is frame-independent.
        let p_child = f.dot(&m);
        let p_parent = x.act_force(&f).dot(&x.act_motion(&m));
        assert!((p_child - p_parent).abs() < 1e-13);
    }

    #[test]
    fn inertia_transform_is_the_congruence() {
        let i = Inertia::from_com(
            2.5,
            Vector3::new(0.1, -0.05, 0.2),
            Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2),
        );
        let x = placement();
        // I_parent = X* I X⁻¹ with X* = X⁻ᵀ the force map.
        let xm = x.motion_matrix();
        let xi = xm.try_inverse().expect("a rigid motion map is invertible");
        let expected = xi.transpose() * i.matrix() * xi;
        assert!((i.act(&x).matrix() - expected).norm() < 1e-13);
        let m = Motion {
            angular: Vector3::new(0.1, -0.7, 0.3),
            linear: Vector3::new(1.0, 0.2, -0.5),
        };
        assert!((i.mul_motion(&m).to_vector() - i.matrix() * m.to_vector()).norm() < 1e-14);
    }

    #[test]
    fn the_centred_form_moves_as_the_origin_form() {
        let i = Inertia::from_com(
            2.5,
            Vector3::new(0.1, -0.05, 0.2),
            Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2),
        );
        let x = placement();
        let (a, b) = (i.act(&x), CentredInertia::new(&i).act(&x));
        assert_eq!(a.mass, b.mass);
        assert!((a.first_moment - b.first_moment).norm() < 1e-15);
        assert!((a.rotational - b.rotational).norm() < 1e-14);
        assert_eq!(b.rotational, b.rotational.transpose());
    }

    #[test]
    fn articulated_blocks_agree_with_the_6x6_algebra() {
        let i = Inertia::from_com(
            2.5,
            Vector3::new(0.1, -0.05, 0.2),
            Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2),
        );
        let u = Force {
            angular: Vector3::new(0.2, -0.1, 0.05),
            linear: Vector3::new(-0.3, 0.4, 0.1),
        };
        // An articulated inertia that is not a rigid body's: a rigid one less a rank-one term.
        let ia = Articulated::rigid(&i).sub_outer(&u, 0.7);
        let expected = i.matrix() - u.to_vector() * u.to_vector().transpose() * 0.7;
        assert!((ia.matrix() - expected).norm() < 1e-15);
        assert_eq!(Articulated::rigid(&i).matrix(), i.matrix());
        let x = placement();
        let xi = x
            .motion_matrix()
            .try_inverse()
            .expect("a rigid motion map is invertible");
        let moved = xi.transpose() * ia.matrix() * xi;
        assert!((ia.act(&x).matrix() - moved).norm() < 1e-13);
        let m = Motion {
            angular: Vector3::new(0.1, -0.7, 0.3),
            linear: Vector3::new(1.0, 0.2, -0.5),
        };
        assert!((ia.mul_motion(&m).to_vector() - ia.matrix() * m.to_vector()).norm() < 1e-14);
    }

    #[test]
    fn rodrigues_matches_rpy_about_z() {
        let r = axis_angle(&Vector3::z(), 0.7);
        let x = Placement::from_xyz_rpy([0.0; 3], [0.0, 0.0, 0.7]);
        assert!((r - x.rotation).norm() < 1e-15);
    }
}
