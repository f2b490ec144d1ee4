//! Closed-loop checks of Theorems 1 and 2 (issue: Lyapunov bounds).
//!
//! For random admissible gains, initial conditions, desired circles and human gains, the closed
//! loop is integrated accurately and, at every accepted step:
//!
//! * Theorem 2: `‖e1(t)‖ < κ_e` under the barrier law (24);
//! * `V(t) ≤ V(0) + α2/α1` and the envelope `V(t) ≤ (V(0) − α2/α1)e^{−α1 t} + α2/α1` of (23),
//!   with `V` of (25) (barrier law) or (17) (law (14)), the *true* Cartesian inertia `M(q)`, and
//!   `α1`, `α2` of (22) for two constant `W1*`: zero, and the least-squares fit of
//!   `M ẍ_r + C ẋ_r + G` on the same run's samples; `ε̄1 = max ‖M ẍ_r + C ẋ_r + G − W1*ᵀh1‖` and
//!   `λ_max(M)` are measured on the same run. The derivation is in `docs/theory.md`.
//!
//! `PROPTEST_CASES=N` scales the number of random cases (default 16); the long version is
//! `PROPTEST_CASES=500 cargo test --release -p hri-tests --test lyapunov`.

use hri_blf::{ControlLaw, InnerLoop};
use hri_manipulator::CartesianModel;
use hri_scenarios::{
    HumanConfig, IntegratorConfig, PlanarLoop, Scenario, ScenarioConfig, TrajectoryConfig,
    paper_fixed_config,
};
use hri_sim::{Dopri5, Dopri5Config, Integrator, OdeSystem, SimError};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

type Loop = PlanarLoop;

/// What the check needs at one accepted step.
#[derive(Clone)]
struct Sample {
    t: f64,
    q: Vector2<f64>,
    qd: Vector2<f64>,
    e1: Vector2<f64>,
    e2: Vector2<f64>,
    e1_dot: Vector2<f64>,
    es: Vector2<f64>,
    xr_dot: Vector2<f64>,
    xr_ddot: Vector2<f64>,
    w1: Vec<f64>,
}

struct Probe {
    inner: Loop,
    samples: Vec<Sample>,
    w1: std::ops::Range<usize>,
}

impl Probe {
    fn push(&mut self, y: &[f64]) {
        let s = *self.inner.last();
        self.samples.push(Sample {
            t: s.t,
            q: Vector2::new(y[0], y[1]),
            qd: Vector2::new(y[2], y[3]),
            e1: s.e1,
            e2: s.e2,
            e1_dot: s.e1_dot,
            es: s.es,
            xr_dot: s.xr_dot,
            xr_ddot: s.xr_ddot,
            w1: y[self.w1.clone()].to_vec(),
        });
    }
}

impl OdeSystem for Probe {
    type Fault = hri_scenarios::LoopFault;
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Fault> {
        self.inner.rhs(t, y, dy)
    }
    fn after_step(&mut self, t: f64, y: &[f64]) -> Result<(), Self::Fault> {
        self.inner.after_step(t, y)?;
        self.push(y);
        Ok(())
    }
}

/// The per-axis input `Z1` of the paper, from a sample.
fn z1(s: &Sample, j: usize) -> [f64; 6] {
    [
        s.e1[j],
        s.e2[j],
        s.e1_dot[j],
        s.xr_dot[j],
        s.xr_ddot[j],
        s.es[j],
    ]
}

#[derive(Debug, Clone)]
struct Case {
    law_barrier: bool,
    k1: [f64; 2],
    ks: [f64; 2],
    gamma: [f64; 2],
    sigma: [f64; 2],
    kappa_margin: f64,
    centre: [f64; 2],
    radius: f64,
    omega: f64,
    offset: [f64; 2],
    human_scale: f64,
}

fn case() -> impl Strategy<Value = Case> {
    (
        any::<bool>(),
        [2.0..20.0f64, 2.0..20.0],
        [1.0..300.0f64, 1.0..300.0],
        [0.2..5.0f64, 0.2..5.0],
        [0.005..0.5f64, 0.005..0.5],
        0.05..1.0f64,
        [0.7..1.0f64, 0.7..1.0],
        0.1..0.4f64,
        0.3..1.5f64,
        [-0.25..0.25f64, -0.25..0.25],
        0.2..3.0f64,
    )
        .prop_map(
            |(
                law_barrier,
                k1,
                ks,
                gamma,
                sigma,
                kappa_margin,
                centre,
                radius,
                omega,
                offset,
                human_scale,
            )| Case {
                law_barrier,
                k1,
                ks,
                gamma,
                sigma,
                kappa_margin,
                centre,
                radius,
                omega,
                offset,
                human_scale,
            },
        )
}

fn config(c: &Case, t_final: f64) -> ScenarioConfig {
    let mut cfg = paper_fixed_config();
    cfg.time.t_final_s = t_final;
    cfg.time.settle_time_s = 0.5 * t_final;
    cfg.inner.law = if c.law_barrier {
        ControlLaw::Barrier
    } else {
        ControlLaw::Quadratic
    };
    cfg.inner.k1 = c.k1.to_vec();
    cfg.inner.ks = c.ks.to_vec();
    cfg.inner.gamma = c.gamma.to_vec();
    cfg.inner.sigma = c.sigma.to_vec();
    cfg.desired = TrajectoryConfig::Circle {
        centre_m: c.centre,
        radius_m: c.radius,
        angular_rate_rad_s: c.omega,
        phase_rad: 0.0,
    };
    let xd0 = cfg.desired.at(0.0).p;
    cfg.initial.x_m = [xd0[0] + c.offset[0], xd0[1] + c.offset[1]];
    let e10 = (c.offset[0].powi(2) + c.offset[1].powi(2)).sqrt();
    cfg.inner.kappa_e_m = e10 + c.kappa_margin;
    if let HumanConfig::Paper { gains, .. } = &mut cfg.human {
        gains.gain_scale = c.human_scale;
    }
    cfg.simulation.integrator = IntegratorConfig::Dopri5 {
        rtol: 1e-9,
        atol: 1e-11,
        h_max_s: Some(2e-3),
    };
    cfg
}

/// Simulate and return the samples at every accepted step (and t = 0).
fn simulate(s: &Scenario, t_final: f64) -> Vec<Sample> {
    let (sys, mut y) = s.continuous_system();
    let w1 = sys.ranges().w1.clone();
    let mut probe = Probe {
        inner: sys,
        samples: Vec::new(),
        w1,
    };
    let mut dy = vec![0.0; y.len()];
    probe.rhs(0.0, &y, &mut dy).unwrap();
    probe.push(&y);
    let mut cfg = Dopri5Config::with_tolerances(1e-9, 1e-11);
    cfg.h_max_s = Some(2e-3);
    let mut integ = Integrator::Dopri5(Dopri5::new(y.len(), cfg).unwrap());
    match integ.advance(&mut probe, 0.0, &mut y, t_final) {
        Ok(()) => {}
        // Weak gains with a tight barrier make the barrier term carry the load: the closed loop
        // becomes stiff as ‖e1‖ creeps towards κ_e and the explicit integrator's step collapses
        // (docs/theory.md, "Findings"). The bounds must still hold on the part computed.
        Err(SimError::StepTooSmall { t, .. }) => {
            eprintln!("stiff case: integration stopped at t = {t} s; checking the computed part")
        }
        Err(e) => panic!("the run failed: {e}"),
    }
    probe.samples
}

/// `M ẍ_r + C ẋ_r + G` with the true plant.
fn target(arm: &hri_manipulator::TwoLinkArm, s: &Sample) -> (Vector2<f64>, Matrix2<f64>) {
    let cd = arm.cartesian_dynamics(&s.q, &s.qd).unwrap();
    (
        cd.inertia * s.xr_ddot + cd.coriolis * s.xr_dot + cd.gravity,
        cd.inertia,
    )
}

fn check_bounds(
    inner: &InnerLoop<2>,
    arm: &hri_manipulator::TwoLinkArm,
    samples: &[Sample],
    w_star: &[f64],
) -> Result<(), TestCaseError> {
    let net = inner.network();
    let sn = net.nodes();
    let mut eps_bar = 0.0f64;
    let mut lmax = 0.0f64;
    let mut ms = Vec::with_capacity(samples.len());
    for s in samples {
        let (f, m) = target(arm, s);
        let mut approx = Vector2::zeros();
        for j in 0..2 {
            let h = net.activations(&z1(s, j)).unwrap();
            approx[j] = hri_rbf::dot(&w_star[j * sn..(j + 1) * sn], &h);
        }
        eps_bar = eps_bar.max((f - approx).norm());
        lmax = lmax.max(m.symmetric_eigenvalues().max());
        ms.push(m);
    }
    let k = inner.lyapunov_constants(lmax, w_star, eps_bar);
    let v0 = inner.lyapunov(
        &samples[0].w1,
        w_star,
        &samples[0].e1,
        &samples[0].es,
        &ms[0],
    );
    let bound = v0 + k.ultimate_bound();
    for (s, m) in samples.iter().zip(&ms) {
        let v = inner.lyapunov(&s.w1, w_star, &s.e1, &s.es, m);
        // Slack for integration error only (rtol 1e-9 on the state).
        let slack = 1e-7 * (1.0 + bound.abs());
        prop_assert!(
            v <= bound + slack,
            "t = {}: V = {v} > V(0) + α2/α1 = {bound}",
            s.t
        );
        let env = k.envelope(v0, s.t);
        prop_assert!(
            v <= env + slack,
            "t = {}: V = {v} above the envelope (23) {env} (α1 = {}, α2 = {})",
            s.t,
            k.alpha1,
            k.alpha2
        );
        if inner.law() == ControlLaw::Barrier {
            prop_assert!(
                s.e1.norm() < inner.kappa_e(),
                "t = {}: ‖e1‖ = {} ≥ κ_e",
                s.t,
                s.e1.norm()
            );
        }
    }
    Ok(())
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(16)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), max_shrink_iters: 64, ..ProptestConfig::default() })]

    #[test]
    fn theorem_bounds_hold_along_trajectories(c in case()) {
        let t_final = 4.0;
        // Keep x(0) inside the workspace and away from full extension (|x| = 2 m is singular).
        let x0 = [c.centre[0] + c.radius + c.offset[0], c.centre[1] + c.offset[1]];
        prop_assume!((x0[0] * x0[0] + x0[1] * x0[1]).sqrt() < 1.9);
        let s = Scenario::new(config(&c, t_final)).expect("admissible case");
        let samples = simulate(&s, t_final);
        prop_assert!(samples.len() > 50, "only {} samples", samples.len());
        let inner = s.inner();
        let arm = s.arm();
        // W1* = 0.
        let zero = vec![0.0; inner.weight_len()];
        check_bounds(inner, arm, &samples, &zero)?;
        // W1* = least-squares fit of M ẍ_r + C ẋ_r + G on this run's data, axis by axis.
        let sn = inner.network().nodes();
        let mut w_star = vec![0.0; inner.weight_len()];
        for j in 0..2 {
            let mut inputs = Vec::with_capacity(samples.len() * 6);
            let mut targets = Vec::with_capacity(samples.len());
            for smp in &samples {
                inputs.extend(z1(smp, j));
                targets.push(target(arm, smp).0[j]);
            }
            let fit = hri_rbf::fit_least_squares(inner.network(), &inputs, &targets, 1e-1 * samples.len() as f64).unwrap();
            w_star[j * sn..(j + 1) * sn].copy_from_slice(&fit.weights);
        }
        check_bounds(inner, arm, &samples, &w_star)?;
    }
}
