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

use crate::common;
use common::{bounds, probe};
use hri_scenarios::Study;

use hri_blf::ControlLaw;
use hri_manipulator::CartesianModel;
use hri_scenarios::{
    HumanConfig, IntegratorConfig, Scenario, ScenarioConfig, TrajectoryConfig, paper_fixed_config,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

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
        max_steps: None,
    };
    cfg
}

/// `(M ẍ_r + C ẋ_r + G, M, λ_max(M))` with the true plant at an accepted step.
fn target(
    arm: &hri_manipulator::TwoLinkArm,
    a: &probe::Accepted<2>,
) -> (Vector2<f64>, Matrix2<f64>, f64) {
    let (q, qd) = (Vector2::new(a.y[0], a.y[1]), Vector2::new(a.y[2], a.y[3]));
    let cd = arm.cartesian_dynamics(&q, &qd).unwrap();
    (
        cd.inertia * a.s.xr_ddot + cd.coriolis * a.s.xr_dot + cd.gravity,
        cd.inertia,
        cd.inertia.symmetric_eigenvalues().max(),
    )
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
        let (sys, y) = s.continuous_system();
        let w1 = sys.ranges().w1.clone();
        let steps = probe::accepted_steps(sys, y, t_final);
        prop_assert!(steps.len() > 50, "only {} samples", steps.len());
        let points = bounds::points(&steps, w1, |a| target(s.arm(), a));
        // W1* = 0, and the least-squares fit of M ẍ_r + C ẋ_r + G on this run's data.
        bounds::check_both(s.inner(), &points)?;
    }
}
