//! Theorem 2 on the Panda in 3-D (beyond the paper's planar arm): for random admissible gains
//! and initial errors (within Theorem 2's precondition `‖e1(0)‖ < κ_e`), the closed loop of the
//! shipped `panda-adaptive` scenario is integrated accurately and, at every accepted step,
//!
//! * `‖e1(t)‖ < κ_e` under the barrier law (24);
//! * `V(t) ≤ V(0) + α2/α1` and the envelope of (23), with `V` of (25) (or (17) under law (14))
//!   and the *true* task-space inertia, here the operational-space `Λ = (J M̄⁻¹ Jᵀ)⁻¹`.
//!
//! On a redundant arm the task dynamics are `Λ ẍ + μ = τ + f_H` with
//! `μ = Λ (J M̄⁻¹ (C̄q̇ + Ḡ) − J̇q̇)` (the posture torque drops out: `J M̄⁻¹ (I − JᵀJ̄ᵀ) = 0`), and
//! `V̇` of (25) carries `e_sᵀ F` with `F = Λ ẍ_r + μ + ½ Λ̇ e_s` — on the planar arm, where
//! `Λ̇ − 2C` is skew, `e_sᵀ F = e_sᵀ (M ẍ_r + C ẋ_r + G)`, the target of `tests/lyapunov.rs`.
//! So `ε̄1 = max ‖F − W1*ᵀh1‖`, measured on the run with `Λ̇` by central differences along `q̇`,
//! for `W1* = 0` and the least-squares fit of `F`.
//!
//! `PROPTEST_CASES=N` scales the number of cases (default 8).

use crate::common;
use common::{bounds, probe};
use hri_arm::{Study, StudyConfig};

use hri_arm::{ArmScenario, ArmScenarioConfig, PANDA_ADAPTIVE_TOML};
use hri_blf::ControlLaw;
use hri_manipulator::{ChainData, OperationalSpace, SerialChain};

use nalgebra::{Matrix3, SVector, Vector3};
use proptest::prelude::*;

/// `Λ(q)`.
fn lambda(arm: &SerialChain<7>, q: &SVector<f64, 7>) -> Matrix3<f64> {
    let d = &mut ChainData::new();
    let m = arm.crba(d, q);
    let j = arm.tool_jacobian(d, q);
    *OperationalSpace::new(&m, &j).unwrap().task_inertia()
}

/// `(F, Λ, λ_max(Λ))` at an accepted step (see the module's docs).
fn target(arm: &SerialChain<7>, a: &probe::Accepted<3>) -> (Vector3<f64>, Matrix3<f64>, f64) {
    let (q, qd) = (
        SVector::<f64, 7>::from_column_slice(&a.y[..7]),
        SVector::<f64, 7>::from_column_slice(&a.y[7..14]),
    );
    let s = &a.s;
    let d = &mut ChainData::new();
    let m = arm.crba(d, &q);
    let j = arm.tool_jacobian(d, &q);
    let h = arm.nonlinear_effects(d, &q, &qd);
    let jdqd = arm.tool_acceleration_bias(d, &q, &qd);
    let lam = *OperationalSpace::new(&m, &j).unwrap().task_inertia();
    let mu = lam * (j * m.cholesky().unwrap().solve(&h) - jdqd);
    let eps = 1e-6;
    let lam_dot = (lambda(arm, &(q + qd * eps)) - lambda(arm, &(q - qd * eps))) / (2.0 * eps);
    let lam_max = lam.symmetric_eigenvalues().max();
    (lam * s.xr_ddot + mu + 0.5 * lam_dot * s.es, lam, lam_max)
}

#[derive(Debug, Clone)]
struct Case {
    law_barrier: bool,
    k1: [f64; 3],
    ks: [f64; 3],
    gamma: [f64; 3],
    sigma: [f64; 3],
    kappa_margin: f64,
    offset: [f64; 3],
}

fn case() -> impl Strategy<Value = Case> {
    (
        any::<bool>(),
        [2.0..20.0f64, 2.0..20.0, 2.0..20.0],
        [20.0..300.0f64, 20.0..300.0, 20.0..300.0],
        [0.2..5.0f64, 0.2..5.0, 0.2..5.0],
        [0.005..0.5f64, 0.005..0.5, 0.005..0.5],
        0.01..0.3f64,
        [-0.03..0.03f64, -0.03..0.03, -0.03..0.03],
    )
        .prop_map(
            |(law_barrier, k1, ks, gamma, sigma, kappa_margin, offset)| Case {
                law_barrier,
                k1,
                ks,
                gamma,
                sigma,
                kappa_margin,
                offset,
            },
        )
}

fn config(c: &Case, t_final: f64) -> ArmScenarioConfig {
    let mut cfg = ArmScenarioConfig::from_toml(PANDA_ADAPTIVE_TOML).unwrap();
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
    cfg.initial.offset_m = c.offset;
    cfg.initial.x_b_m = [0.0; 3];
    cfg.inner.kappa_e_m = Vector3::from(c.offset).norm() + c.kappa_margin;
    cfg
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(8)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), max_shrink_iters: 32, ..ProptestConfig::default() })]

    #[test]
    fn theorem_bounds_hold_on_the_panda(c in case()) {
        let t_final = 3.0;
        let s = ArmScenario::new(config(&c, t_final)).expect("admissible case");
        let (sys, y) = s.arm_loop::<7>().expect("a Panda scenario").continuous_system();
        let arm = sys.plant().arm().arm().clone();
        let w1 = sys.ranges().w1.clone();
        let steps = probe::accepted_steps(sys, y, t_final);
        prop_assert!(steps.len() > 50, "only {} samples", steps.len());
        let points = bounds::points(&steps, w1, |a| target(&arm, a));
        // W1* = 0, and the least-squares fit of F on this run's data.
        bounds::check_both(s.inner(), &points)?;
    }
}
