//! Forward kinematics and the tool's pose, Jacobian and its rate: the tool point's (3 rows)
//! and the whole tool frame's (6 rows, **beyond the paper**, for a pose task).
//!
//! The 6-row forms follow Pinocchio's `LOCAL_WORLD_ALIGNED` convention: a twist
//! `(v, ω) = J₆ q̇` is the velocity of the tool point and the tool frame's angular velocity,
//! both in world axes, linear rows first; its rate `J̇₆ q̇` is the tool point's classical
//! acceleration and the frame's angular acceleration at `q̈ = 0` without gravity.

use super::{ChainData, JointKind, Kinematics, SerialChain};
use crate::spatial::{Motion, Placement};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3, Vector6};

impl<const N: usize> SerialChain<N> {
    /// The joints' placements at `q` in `data` (kept there for the next algorithm at `q`).
    #[inline]
    pub(super) fn fill_local(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) {
        let bits: [u64; N] = std::array::from_fn(|i| q[i].to_bits());
        // The bits compared by an OR of XORs: an array `==` of this size is a `memcmp` call.
        let same = |b: &[u64; N]| b.iter().zip(&bits).fold(0, |acc, (x, y)| acc | (x ^ y)) == 0;
        if data
            .placed
            .is_some_and(|(id, b, _)| id == self.identity.0 && same(&b))
        {
            return;
        }
        // Every sine and cosine first: independent, so they overlap.
        let mut sc = [(0.0, 1.0); N];
        for (sc, qi) in sc.iter_mut().zip(q.iter()) {
            *sc = hri_so3::sin_cos(*qi);
        }
        for i in 0..N {
            data.local[i] = self.local_placement(i, q[i], sc[i]);
        }
        data.placed = Some((self.identity.0, bits, false));
    }

    /// The bodies' world placements from the joints' (after [`Self::fill_local`]).
    #[inline]
    pub(super) fn fill_world(&self, data: &mut ChainData<N>) {
        if let Some((_, _, world @ false)) = &mut data.placed {
            *world = true;
        } else {
            return;
        }
        data.world[0] = data.local[0];
        for i in 1..N {
            data.world[i] = data.world[i - 1].compose(&data.local[i]);
        }
    }

    /// Forward kinematics: the world placement of every body at `q`, returned as a view of the
    /// scratch that holds them ([`Kinematics::body`], [`Kinematics::frame`] for any link).
    pub fn forward_kinematics<'d>(
        &'d self,
        data: &'d mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> Kinematics<'d, N> {
        self.fill_local(data, q);
        self.fill_world(data);
        Kinematics {
            chain: self,
            world: &data.world,
        }
    }

    /// The world position of the tool point (m).
    pub fn tool_position(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) -> Vector3<f64> {
        self.forward_kinematics(data, q).tool_position()
    }

    /// Each joint's contribution to the tool's twist, `(linear, angular)` per unit rate, in
    /// world axes, handed to `column` (after the placements at `q` are in `data`).
    #[inline]
    fn each_column(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        mut column: impl FnMut(usize, Vector3<f64>, Vector3<f64>),
    ) {
        self.fill_local(data, q);
        self.fill_world(data);
        let p = data.world[N - 1].transform_point(&self.tool);
        for i in 0..N {
            let w = &data.world[i];
            let z = w.rotation * self.links[i].axis;
            match self.links[i].kind {
                JointKind::Revolute => column(i, z.cross(&(p - w.translation)), z),
                JointKind::Prismatic => column(i, z, Vector3::zeros()),
            }
        }
    }

    /// The tool point's Jacobian `J(q) = ∂x/∂q` (3 × N, world frame): column `i` is
    /// `zᵢ × (x − oᵢ)` for a revolute joint and `zᵢ` for a prismatic one.
    pub fn tool_jacobian(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> SMatrix<f64, 3, N> {
        let mut j = SMatrix::<f64, 3, N>::zeros();
        self.each_column(data, q, |i, linear, _| j.set_column(i, &linear));
        j
    }

    /// The tool frame's Jacobian (6 × N, `LOCAL_WORLD_ALIGNED`): rows 0-2 the tool point's
    /// [`Self::tool_jacobian`], rows 3-5 the angular velocity's, `zᵢ` for a revolute joint and
    /// 0 for a prismatic one (**beyond the paper**). Allocation-free.
    pub fn tool_jacobian6(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> SMatrix<f64, 6, N> {
        let mut j = SMatrix::<f64, 6, N>::zeros();
        self.each_column(data, q, |i, linear, angular| {
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&angular);
        });
        j
    }

    /// The tool frame's world placement: the tool point, and the axes of the link frame it was
    /// given in ([`Self::tool`]).
    pub fn tool_placement(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) -> Placement {
        self.fill_local(data, q);
        self.fill_world(data);
        let last = &data.world[N - 1];
        Placement {
            rotation: last.rotation * self.tool_rotation,
            translation: last.transform_point(&self.tool),
        }
    }

    /// Tool position and Jacobian together, sharing the kinematics.
    pub fn tool_kinematics(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> (Vector3<f64>, SMatrix<f64, 3, N>) {
        let j = self.tool_jacobian(data, q);
        (data.world[N - 1].transform_point(&self.tool), j)
    }

    /// The time derivative `J̇(q, q̇)` of [`Self::tool_jacobian`]: with `ωᵢ` the angular
    /// velocity of body `i`, `żᵢ = ωᵢ × zᵢ` and the column of a revolute joint
    /// `żᵢ × (x − oᵢ) + zᵢ × (ẋ − ȯᵢ)`.
    pub fn tool_jacobian_dot(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SMatrix<f64, 3, N> {
        let mut jd = SMatrix::<f64, 3, N>::zeros();
        self.each_column_rate(data, q, qd, |i, linear, _| jd.set_column(i, &linear));
        jd
    }

    /// The time derivative `J̇₆(q, q̇)` of [`Self::tool_jacobian6`]: the rows of
    /// [`Self::tool_jacobian_dot`], then `żᵢ = ωᵢ × zᵢ` for a revolute joint and 0 for a
    /// prismatic one (**beyond the paper**). Allocation-free.
    pub fn tool_jacobian_dot6(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SMatrix<f64, 6, N> {
        let mut jd = SMatrix::<f64, 6, N>::zeros();
        self.each_column_rate(data, q, qd, |i, linear, angular| {
            jd.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
            jd.fixed_view_mut::<3, 1>(3, i).copy_from(&angular);
        });
        jd
    }

    /// Each column `i` of `J̇₆`, linear and angular rows, to `f`.
    #[inline]
    fn each_column_rate(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        mut f: impl FnMut(usize, Vector3<f64>, Vector3<f64>),
    ) {
        let j = self.tool_jacobian(data, q);
        let p = data.world[N - 1].transform_point(&self.tool);
        let pd = j * qd;
        // World angular velocity and the velocity of each joint's origin.
        let mut omega = Vector3::zeros();
        let mut prev_origin = Vector3::zeros();
        let mut prev_origin_dot = Vector3::zeros();
        for i in 0..N {
            let w = &data.world[i];
            let z = w.rotation * self.links[i].axis;
            let o = w.translation;
            // o rides on the parent body (and slides along z for a prismatic joint).
            let mut o_dot = prev_origin_dot + omega.cross(&(o - prev_origin));
            if self.links[i].kind == JointKind::Prismatic {
                o_dot += z * qd[i];
            } else {
                omega += z * qd[i];
            }
            let z_dot = omega.cross(&z);
            match self.links[i].kind {
                JointKind::Revolute => f(i, z_dot.cross(&(p - o)) + z.cross(&(pd - o_dot)), z_dot),
                JointKind::Prismatic => f(i, z_dot, Vector3::zeros()),
            }
            prev_origin = o;
            prev_origin_dot = o_dot;
        }
    }

    /// `J̇(q, q̇) q̇`: the tool point's acceleration at `q̈ = 0` without gravity, by one
    /// forward pass of body velocities and accelerations.
    pub fn tool_acceleration_bias(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Vector3<f64> {
        self.tool_bias(data, q, qd).0
    }

    /// `J̇₆(q, q̇) q̇` (`LOCAL_WORLD_ALIGNED`): the tool point's classical acceleration and the
    /// tool frame's angular acceleration at `q̈ = 0` without gravity, world axes, linear first
    /// (**beyond the paper**). Allocation-free.
    pub fn tool_acceleration_bias6(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Vector6<f64> {
        let (linear, angular) = self.tool_bias(data, q, qd);
        Vector6::new(
            linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
        )
    }

    /// The tool's linear and angular acceleration at `q̈ = 0`, world axes.
    #[inline]
    fn tool_bias(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        self.fill_local(data, q);
        let mut v = Motion::ZERO;
        let mut a = Motion::ZERO;
        let mut r = Matrix3::identity();
        for i in 0..N {
            let x = &data.local[i];
            let s = self.subspace(i);
            let vj = Motion {
                angular: s.angular * qd[i],
                linear: s.linear * qd[i],
            };
            v = x.inv_act_motion(&v).add_scaled(&s, qd[i]);
            a = x.inv_act_motion(&a).add_scaled(&v.cross_motion(&vj), 1.0);
            r *= x.rotation;
        }
        let t = &self.tool;
        let v_p = v.linear + v.angular.cross(t);
        let a_p = a.linear + a.angular.cross(t) + v.angular.cross(&v_p);
        (r * a_p, r * a.angular)
    }
}
