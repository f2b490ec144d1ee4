//! The articulated body algorithm: forward dynamics.

use super::{ChainData, SerialChain};
use crate::spatial::{Force, Motion, Placement, skew};
use nalgebra::{Matrix6, SVector};

impl<const N: usize> SerialChain<N> {
    /// Forward dynamics by the articulated body algorithm (Featherstone, Table 7.1): the
    /// joint accelerations `q̈ = M̄⁻¹(τ − C̄ q̇ − Ḡ)` for joint efforts `τ`, in `O(N)`.
    ///
    /// Returns non-finite values when the chain is singular at `q` (a body with no inertia
    /// about its joint); [`crate::Manipulator::forward_dynamics_joint`] turns that into an
    /// error.
    pub fn aba(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.fill_local(data, q);
        // Pass 1: velocities, velocity-product accelerations, rigid-body inertias and biases.
        for i in 0..N {
            let s = self.subspace(i);
            let vp = if i == 0 { Motion::ZERO } else { data.v[i - 1] };
            let vj = Motion {
                angular: s.angular * qd[i],
                linear: s.linear * qd[i],
            };
            let v = data.local[i].inv_act_motion(&vp).add_scaled(&s, qd[i]);
            data.c[i] = v.cross_motion(&vj);
            let inertia = &self.links[i].inertia;
            data.articulated[i] = inertia.matrix();
            data.f[i] = v.cross_force(&inertia.mul_motion(&v));
            data.v[i] = v;
        }
        // Pass 2: articulated inertias and biases, tip to base.
        for i in (0..N).rev() {
            let s = self.subspace(i).to_vector();
            let ia = data.articulated[i];
            let u_vec = ia * s;
            let d = s.dot(&u_vec);
            let u = tau[i] - self.project(i, &data.f[i]);
            data.u_vec[i] = u_vec;
            data.d[i] = d;
            data.u[i] = u;
            if i > 0 {
                let inv_d = 1.0 / d;
                let ia_a = ia - u_vec * u_vec.transpose() * inv_d;
                let pa = data.f[i].to_vector() + ia_a * data.c[i].to_vector() + u_vec * (u * inv_d);
                let x = &data.local[i];
                let parent = transform_articulated(&ia_a, x);
                data.articulated[i - 1] += parent;
                let pf = x.act_force(&Force::from_vector(&pa));
                data.f[i - 1] += pf;
            }
        }
        // Pass 3: accelerations, base to tip.
        let a0 = self.base_acceleration();
        let mut qdd = SVector::<f64, N>::zeros();
        for i in 0..N {
            let ap = if i == 0 { a0 } else { data.a[i - 1] };
            let a_prime = data.local[i].inv_act_motion(&ap).to_vector() + data.c[i].to_vector();
            let qi = (data.u[i] - data.u_vec[i].dot(&a_prime)) / data.d[i];
            qdd[i] = qi;
            let s = self.subspace(i).to_vector();
            data.a[i] = Motion::from_vector(&(a_prime + s * qi));
        }
        qdd
    }
}

/// `X* I X⁻¹` for the placement `x` of a child frame: a 6×6 articulated inertia given in the
/// child frame, expressed in the parent frame, by 3×3 blocks (`I = [[A, B], [Bᵀ, C]]`).
#[inline]
fn transform_articulated(ia: &Matrix6<f64>, x: &Placement) -> Matrix6<f64> {
    let r = &x.rotation;
    let rt = r.transpose();
    let a = r * ia.fixed_view::<3, 3>(0, 0) * rt;
    let b = r * ia.fixed_view::<3, 3>(0, 3) * rt;
    let c = r * ia.fixed_view::<3, 3>(3, 3) * rt;
    let t = skew(&x.translation);
    // [[1, T], [0, 1]] [[A, B], [Bᵀ, C]] [[1, 0], [Tᵀ, 1]] with Tᵀ = −T.
    let tc = t * c;
    let b2 = b + tc;
    let a2 = a + t * b.transpose() - b * t - tc * t;
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a2);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&b2);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&b2.transpose());
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&c);
    out
}
