//! An unactuated serial chain falling under gravity conserves `T + U`: ABA (forward dynamics)
//! and the energies of `hri-manipulator`, integrated by the project's DOPRI5 with tight
//! tolerances for 10 s, both bundled arms.

use hri_manipulator::{ChainData, SerialChain};
use hri_sim::{Dopri5, Dopri5Config, OdeSystem};
use hri_urdf::{PANDA_HOME, UR5_HOME};
use nalgebra::SVector;

struct Falling<const N: usize> {
    chain: SerialChain<N>,
    data: ChainData<N>,
}

impl<const N: usize> OdeSystem for Falling<N> {
    type Fault = std::convert::Infallible;

    fn dim(&self) -> usize {
        2 * N
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Fault> {
        let q = SVector::<f64, N>::from_column_slice(&y[..N]);
        let qd = SVector::<f64, N>::from_column_slice(&y[N..]);
        let qdd = self.chain.aba(&mut self.data, &q, &qd, &SVector::zeros());
        dy[..N].copy_from_slice(qd.as_slice());
        dy[N..].copy_from_slice(qdd.as_slice());
        Ok(())
    }
}

/// The largest `|E(t) − E(0)| / |E(0)|` over 10 s, sampled every 0.05 s, and the largest kinetic
/// energy reached (to show the arm really moved).
fn drift<const N: usize>(chain: SerialChain<N>, q0: [f64; N], qd0: [f64; N]) -> (f64, f64) {
    let mut sys = Falling {
        chain,
        data: ChainData::new(),
    };
    let energy = |sys: &mut Falling<N>, y: &[f64]| {
        let q = SVector::<f64, N>::from_column_slice(&y[..N]);
        let qd = SVector::<f64, N>::from_column_slice(&y[N..]);
        let t = sys.chain.kinetic_energy(&mut sys.data, &q, &qd);
        (t + sys.chain.potential_energy(&mut sys.data, &q), t)
    };
    let mut y: Vec<f64> = q0.iter().chain(qd0.iter()).copied().collect();
    let (e0, _) = energy(&mut sys, &y);
    let mut integ = Dopri5::new(2 * N, Dopri5Config::with_tolerances(1e-12, 1e-12)).unwrap();
    let (mut worst, mut t_max) = (0.0f64, 0.0f64);
    for k in 0..200 {
        let (t0, t1) = (k as f64 * 0.05, (k + 1) as f64 * 0.05);
        integ.advance(&mut sys, t0, &mut y, t1).unwrap();
        let (e, t) = energy(&mut sys, &y);
        worst = worst.max((e - e0).abs() / e0.abs());
        t_max = t_max.max(t);
    }
    (worst, t_max)
}

#[test]
fn a_falling_panda_conserves_energy() {
    let (worst, t_max) = drift(
        hri_urdf::panda(),
        PANDA_HOME,
        [0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6],
    );
    eprintln!("Panda: relative energy drift {worst:.2e} over 10 s, T_max {t_max:.1} J");
    assert!(t_max > 5.0, "the arm hardly moved: T_max = {t_max} J");
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
}

#[test]
fn a_falling_ur5_conserves_energy() {
    let (worst, t_max) = drift(hri_urdf::ur5(), UR5_HOME, [0.5, 0.0, -0.3, 0.2, 0.4, -0.1]);
    eprintln!("UR5: relative energy drift {worst:.2e} over 10 s, T_max {t_max:.1} J");
    assert!(t_max > 5.0, "the arm hardly moved: T_max = {t_max} J");
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
}
