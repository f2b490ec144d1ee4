//! The Cholesky factor `A = L Lᵀ` of the small symmetric positive definite systems the closed
//! loop solves at every evaluation (`M̄`, `J M̄⁻¹ Jᵀ`), at fixed size: the loops over `N` are
//! unrolled by the compiler, the factor's diagonal is kept inverted so that the solves
//! multiply, and a solve with several right-hand sides runs along the rows of all of them at
//! once. Beyond the paper, for speed; `tests` holds it against nalgebra's.

use nalgebra::{SMatrix, SVector};

/// `L` (lower triangular, by rows) with `1 / Lᵢᵢ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Factor<const N: usize> {
    l: [[f64; N]; N],
    inv_diag: [f64; N],
}

impl<const N: usize> Factor<N> {
    /// The factor of `a` (its lower triangle is read), `None` when `a` is not positive
    /// definite (a pivot `≤ 0` or not a number).
    #[inline]
    pub(crate) fn new(a: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut l = [[0.0; N]; N];
        let mut inv_diag = [0.0; N];
        for j in 0..N {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            if !(d > 0.0) {
                return None;
            }
            let ljj = d.sqrt();
            l[j][j] = ljj;
            inv_diag[j] = 1.0 / ljj;
            for i in j + 1..N {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = s * inv_diag[j];
            }
        }
        Some(Self { l, inv_diag })
    }

    /// `A⁻¹ b`.
    #[inline]
    pub(crate) fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        self.solve_matrix(b)
    }

    /// `A⁻¹ B` for `M` right-hand sides, row by row of all of them.
    #[inline]
    pub(crate) fn solve_matrix<const M: usize>(
        &self,
        b: &SMatrix<f64, N, M>,
    ) -> SMatrix<f64, N, M> {
        let mut y = [[0.0; M]; N];
        for i in 0..N {
            let mut s: [f64; M] = std::array::from_fn(|c| b[(i, c)]);
            for k in 0..i {
                let l = self.l[i][k];
                for c in 0..M {
                    s[c] -= l * y[k][c];
                }
            }
            y[i] = s.map(|v| v * self.inv_diag[i]);
        }
        for i in (0..N).rev() {
            let mut s = y[i];
            for k in i + 1..N {
                let l = self.l[k][i];
                for c in 0..M {
                    s[c] -= l * y[k][c];
                }
            }
            y[i] = s.map(|v| v * self.inv_diag[i]);
        }
        SMatrix::from_fn(|i, c| y[i][c])
    }

    /// `A⁻¹`, symmetric.
    #[inline]
    pub(crate) fn inverse(&self) -> SMatrix<f64, N, N> {
        self.solve_matrix(&SMatrix::identity())
    }
}

#[cfg(test)]
mod tests {
    use super::Factor;
    use nalgebra::{SMatrix, SVector};

    fn spd<const N: usize>(seed: f64) -> SMatrix<f64, N, N> {
        let b = SMatrix::<f64, N, N>::from_fn(|i, j| ((i * 7 + j * 3) as f64 + seed).sin());
        b * b.transpose() + SMatrix::identity() * 0.1
    }

    #[test]
    fn the_factor_solves_as_nalgebras_does() {
        for seed in [0.0, 0.3, 1.7, 4.2] {
            let a = spd::<7>(seed);
            let f = Factor::new(&a).unwrap();
            let ch = a.cholesky().unwrap();
            let b = SVector::<f64, 7>::from_fn(|i, _| (i as f64 - seed).cos());
            let rhs = SMatrix::<f64, 7, 6>::from_fn(|i, c| (i as f64 * c as f64 + seed).sin());
            let scale = ch.inverse().abs().max();
            assert!((f.solve(&b) - ch.solve(&b)).abs().max() <= 1e-13 * scale * 10.0);
            assert!((f.solve_matrix(&rhs) - ch.solve(&rhs)).abs().max() <= 1e-13 * scale * 10.0);
            assert!((f.inverse() - ch.inverse()).abs().max() <= 1e-13 * scale * 10.0);
            assert!((a * f.solve(&b) - b).abs().max() <= 1e-12 * a.abs().max());
        }
    }

    #[test]
    fn what_is_not_positive_definite_has_no_factor() {
        let mut a = spd::<6>(0.5);
        a[(3, 3)] = -1.0;
        assert!(Factor::new(&a).is_none());
        a[(3, 3)] = f64::NAN;
        assert!(Factor::new(&a).is_none());
        assert!(Factor::new(&SMatrix::<f64, 3, 3>::zeros()).is_none());
    }
}
