//! The Coriolis matrix in the Christoffel form of Property 1.

use super::{ChainData, SerialChain};
use crate::spatial::{Force, Motion, cross_motion_matrix, skew};
use nalgebra::{Matrix6, SMatrix, SVector, Vector6};

impl<const N: usize> SerialChain<N> {
    /// The Coriolis matrix `C̄(q, q̇)` in the form that makes `dM̄/dt − 2C̄` skew-symmetric
    /// (Property 1) and `C̄ q̇` the velocity terms of [`Self::nonlinear_effects`]: with the
    /// world-frame body Jacobians `J_k` and inertias `I_k`,
    /// `C̄ = Σ_k J_kᵀ (I_k J̇_k + B_k J_k)`, `B_k = ½ (v_k×* I_k − I_k v_k× + (I_k v_k)×̄*)`
    /// (Echeandia & Wensing, 2021), summed over the composite bodies so that
    /// `C̄_ij = S_iᵀ (I^C_m Ṡ_j + B^C_m S_j)`, `m = max(i, j)`. `O(N²)`; not for the control loop.
    pub fn coriolis_matrix(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SMatrix<f64, N, N> {
        self.fill_local(data, q);
        self.fill_world(data);
        let mut s_w = [Vector6::<f64>::zeros(); N];
        let mut sd_w = [Vector6::<f64>::zeros(); N];
        let mut ic = [Matrix6::<f64>::zeros(); N];
        let mut bc = [Matrix6::<f64>::zeros(); N];
        let mut v = Motion::ZERO;
        for i in 0..N {
            let s = data.world[i].act_motion(&self.subspace(i));
            v = v.add_scaled(&s, qd[i]);
            s_w[i] = s.to_vector();
            sd_w[i] = v.cross_motion(&s).to_vector();
            let inertia = self.links[i].inertia.act(&data.world[i]);
            let im = inertia.matrix();
            let h = inertia.mul_motion(&v);
            let crm = cross_motion_matrix(&v);
            // v×* = −(v×)ᵀ; (f ×̄*) m := m ×* f.
            let crf = -crm.transpose();
            let bar = force_cross_bar(&h);
            ic[i] = im;
            bc[i] = (crf * im - im * crm + bar) * 0.5;
        }
        for i in (1..N).rev() {
            let (ici, bci) = (ic[i], bc[i]);
            ic[i - 1] += ici;
            bc[i - 1] += bci;
        }
        let mut c = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            for j in 0..N {
                let m = i.max(j);
                c[(i, j)] = s_w[i].dot(&(ic[m] * sd_w[j] + bc[m] * s_w[j]));
            }
        }
        c
    }
}

/// The matrix of `m ↦ m ×* h` for a fixed force `h = (n, f)`: `[[−[n], −[f]], [−[f], 0]]`.
fn force_cross_bar(h: &Force) -> Matrix6<f64> {
    let sn = skew(&h.angular);
    let sf = skew(&h.linear);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-sn));
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sf));
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-sf));
    m
}
