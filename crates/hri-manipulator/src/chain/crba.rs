//! The composite rigid body algorithm: the joint-space inertia.

use super::{ChainData, SerialChain};
use nalgebra::{SMatrix, SVector};

impl<const N: usize> SerialChain<N> {
    /// The joint-space inertia `M̄(q)` by the composite rigid body algorithm (Featherstone,
    /// Table 6.2), symmetric by construction.
    pub fn crba(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.fill_local(data, q);
        for i in 0..N {
            data.composite[i] = self.links[i].inertia;
        }
        for i in (1..N).rev() {
            let child = data.composite[i].act(&data.local[i]);
            data.composite[i - 1] += child;
        }
        let mut m = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            let mut f = data.composite[i].mul_motion(&self.subspace(i));
            m[(i, i)] = self.project(i, &f);
            let mut j = i;
            while j > 0 {
                f = data.local[j].act_force(&f);
                j -= 1;
                let mij = self.project(j, &f);
                m[(i, j)] = mij;
                m[(j, i)] = mij;
            }
        }
        m
    }
}
