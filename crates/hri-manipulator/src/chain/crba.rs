//! The composite rigid body algorithm: the joint-space inertia.

use super::{ChainData, JointKind, SerialChain};
use crate::spatial::Motion;
use nalgebra::{SMatrix, SVector, Vector3};

impl<const N: usize> SerialChain<N> {
    /// The joint-space inertia `M̄(q)` by the composite rigid body algorithm (Featherstone,
    /// Table 6.2), symmetric by construction. In world axes: each body's inertia is moved to
    /// the world once (independent transforms, and the world placements are those the tool's
    /// kinematics at `q` already left in `data`), the composites are plain sums, and
    /// `M̄ᵢⱼ = Sⱼᵀ Icᵢ Sᵢ` with the joints' axes in the world, so no force is carried down the
    /// chain.
    pub fn crba(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.fill_local(data, q);
        self.fill_world(data);
        let mut s = [Motion::ZERO; N];
        for i in 0..N {
            let w = &data.world[i];
            let z = w.rotation * self.links[i].axis;
            s[i] = match self.links[i].kind {
                JointKind::Revolute => Motion {
                    angular: z,
                    linear: w.translation.cross(&z),
                },
                JointKind::Prismatic => Motion {
                    angular: Vector3::zeros(),
                    linear: z,
                },
            };
            data.composite[i] = self.links[i].at_com.act(w);
        }
        for i in (1..N).rev() {
            let child = data.composite[i];
            data.composite[i - 1] += child;
        }
        let mut m = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            let f = data.composite[i].mul_motion(&s[i]);
            for j in 0..=i {
                let mij = f.dot(&s[j]);
                m[(i, j)] = mij;
                m[(j, i)] = mij;
            }
        }
        m
    }
}
