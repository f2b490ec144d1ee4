//! Recursive Newton-Euler: inverse dynamics, the nonlinear effects, the gravity torques.

use super::{ChainData, SerialChain};
use crate::spatial::Motion;
use nalgebra::SVector;

impl<const N: usize> SerialChain<N> {
    /// Inverse dynamics by the recursive Newton-Euler algorithm: the joint efforts
    /// `τ = M̄(q) q̈ + C̄(q, q̇) q̇ + Ḡ(q)` of eq. (1) in joint space (Featherstone, *Rigid Body
    /// Dynamics Algorithms*, Table 5.1; gravity as a base acceleration `−g`).
    pub fn rnea(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.fill_local(data, q);
        let a0 = self.base_acceleration();
        for i in 0..N {
            let x = &data.local[i];
            let s = self.subspace(i);
            let (vp, ap) = if i == 0 {
                (Motion::ZERO, a0)
            } else {
                (data.v[i - 1], data.a[i - 1])
            };
            let vj = Motion {
                angular: s.angular * qd[i],
                linear: s.linear * qd[i],
            };
            let v = x.inv_act_motion(&vp).add_scaled(&s, qd[i]);
            let a = x
                .inv_act_motion(&ap)
                .add_scaled(&s, qdd[i])
                .add_scaled(&v.cross_motion(&vj), 1.0);
            let inertia = &self.links[i].inertia;
            data.f[i] = inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v));
            data.v[i] = v;
            data.a[i] = a;
        }
        let mut tau = SVector::<f64, N>::zeros();
        for i in (0..N).rev() {
            tau[i] = self.project(i, &data.f[i]);
            if i > 0 {
                let fp = data.local[i].act_force(&data.f[i]);
                data.f[i - 1] += fp;
            }
        }
        tau
    }

    /// The nonlinear effects `C̄(q, q̇) q̇ + Ḡ(q)`: RNEA at `q̈ = 0`.
    pub fn nonlinear_effects(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.rnea(data, q, qd, &SVector::zeros())
    }

    /// The gravity torques `Ḡ(q) = ∂U/∂q`: RNEA at `q̇ = q̈ = 0`.
    pub fn gravity_torque(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.rnea(data, q, &SVector::zeros(), &SVector::zeros())
    }
}
