//! The articulated body algorithm: forward dynamics.

use super::{ChainData, SerialChain};
use crate::spatial::{Articulated, Force, Motion};
use nalgebra::SVector;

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
            data.articulated[i] = Articulated::rigid(inertia);
            data.f[i] = v.cross_force(&inertia.mul_motion(&v));
            data.v[i] = v;
        }
        // Pass 2: articulated inertias and biases, tip to base.
        for i in (0..N).rev() {
            let ia = data.articulated[i];
            let u_vec = if self.links[i].turns_about_own_z() {
                // `I S` for `S = (z, 0)`: A's third column and Bᵀ's.
                Force {
                    angular: ia.a.column(2).into_owned(),
                    linear: ia.b.row(2).transpose(),
                }
            } else {
                ia.mul_motion(&self.subspace(i))
            };
            let d = self.project(i, &u_vec);
            let u = tau[i] - self.project(i, &data.f[i]);
            data.u_vec[i] = u_vec;
            data.d[i] = d;
            data.u[i] = u;
            if i > 0 {
                let inv_d = 1.0 / d;
                let ia_a = ia.sub_outer(&u_vec, inv_d);
                let uk = u * inv_d;
                let mut pa = data.f[i] + ia_a.mul_motion(&data.c[i]);
                pa.angular += u_vec.angular * uk;
                pa.linear += u_vec.linear * uk;
                let x = &data.local[i];
                let parent = ia_a.act(x);
                data.articulated[i - 1] += parent;
                let pf = x.act_force(&pa);
                data.f[i - 1] += pf;
            }
        }
        // Pass 3: accelerations, base to tip.
        let a0 = self.base_acceleration();
        let mut qdd = SVector::<f64, N>::zeros();
        for i in 0..N {
            let ap = if i == 0 { a0 } else { data.a[i - 1] };
            let a_prime = data.local[i]
                .inv_act_motion(&ap)
                .add_scaled(&data.c[i], 1.0);
            let qi = (data.u[i] - data.u_vec[i].dot(&a_prime)) / data.d[i];
            qdd[i] = qi;
            data.a[i] = a_prime.add_scaled(&self.subspace(i), qi);
        }
        qdd
    }
}
