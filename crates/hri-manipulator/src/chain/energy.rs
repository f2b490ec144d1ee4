//! The kinetic and potential energies.

use super::{ChainData, SerialChain};
use crate::spatial::Motion;
use nalgebra::SVector;

impl<const N: usize> SerialChain<N> {
    /// Kinetic energy `T = ½ Σ vᵢᵀ Iᵢ vᵢ = ½ q̇ᵀ M̄ q̇` (J).
    pub fn kinetic_energy(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> f64 {
        self.fill_local(data, q);
        let mut v = Motion::ZERO;
        let mut t = 0.0;
        for i in 0..N {
            v = data.local[i]
                .inv_act_motion(&v)
                .add_scaled(&self.subspace(i), qd[i]);
            t += self.links[i].inertia.mul_motion(&v).dot(&v);
        }
        0.5 * t
    }

    /// Potential energy `U = −Σ mᵢ gᵀ cᵢ` (J), zero with every centre of mass at the world
    /// origin's height.
    pub fn potential_energy(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) -> f64 {
        self.fill_local(data, q);
        self.fill_world(data);
        let mut u = 0.0;
        for i in 0..N {
            let w = &data.world[i];
            let inertia = &self.links[i].inertia;
            let h_world = w.rotation * inertia.first_moment + w.translation * inertia.mass;
            u -= self.gravity.dot(&h_world);
        }
        u
    }
}
