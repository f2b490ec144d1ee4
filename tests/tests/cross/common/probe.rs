//! A continuous closed loop integrated accurately, with what it computed at every accepted
//! step kept: the Lyapunov tests' trajectories.

use hri_scenarios::coupled::ContinuousClosedLoop;
use hri_scenarios::plant::Plant;
use hri_scenarios::{LoopFault, Snapshot};
use hri_sim::{Dopri5, Dopri5Config, Integrator, OdeSystem, SimError};

/// One accepted step: the state and the loop's snapshot there.
pub struct Accepted<const M: usize> {
    /// The whole state.
    pub y: Vec<f64>,
    /// What the loop computed at it.
    pub s: Snapshot<M>,
}

struct Probe<P: Plant<M>, const M: usize> {
    inner: ContinuousClosedLoop<P, M>,
    steps: Vec<Accepted<M>>,
}

impl<P: Plant<M>, const M: usize> Probe<P, M> {
    fn push(&mut self, y: &[f64]) {
        self.steps.push(Accepted {
            y: y.to_vec(),
            s: *self.inner.last(),
        });
    }
}

impl<P: Plant<M>, const M: usize> OdeSystem for Probe<P, M> {
    type Fault = LoopFault;
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopFault> {
        self.inner.rhs(t, y, dy)
    }
    fn after_step(&mut self, t: f64, y: &[f64]) -> Result<(), LoopFault> {
        self.inner.after_step(t, y)?;
        self.push(y);
        Ok(())
    }
}

/// The loop from `y` at t = 0 to `t_final` with DOPRI5 (rtol 1e-9, atol 1e-11, steps ≤ 2 ms):
/// the start and every accepted step. Weak gains with a tight barrier make the barrier term
/// carry the load, the loop stiff as `‖e1‖` creeps towards `κ_e`, and the explicit integrator's
/// step collapses (docs/theory.md, "Findings"): then the part computed is returned.
pub fn accepted_steps<P: Plant<M>, const M: usize>(
    sys: ContinuousClosedLoop<P, M>,
    mut y: Vec<f64>,
    t_final: f64,
) -> Vec<Accepted<M>> {
    let mut probe = Probe {
        inner: sys,
        steps: Vec::new(),
    };
    let mut dy = vec![0.0; y.len()];
    probe.rhs(0.0, &y, &mut dy).unwrap();
    probe.push(&y);
    let mut cfg = Dopri5Config::with_tolerances(1e-9, 1e-11);
    cfg.h_max_s = Some(2e-3);
    let mut integ = Integrator::Dopri5(Dopri5::new(y.len(), cfg).unwrap());
    match integ.advance(&mut probe, 0.0, &mut y, t_final) {
        Ok(()) => {}
        Err(SimError::StepTooSmall { t, .. }) => {
            eprintln!("stiff case: integration stopped at t = {t} s; checking the computed part")
        }
        Err(e) => panic!("the run failed: {e}"),
    }
    probe.steps
}
