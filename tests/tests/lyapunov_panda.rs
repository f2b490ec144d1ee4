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

use hri_blf::{ControlLaw, InnerLoop};
use hri_manipulator::{ChainData, OperationalSpace, SerialChain};
use hri_scenarios::arm::{ArmScenario, ArmScenarioConfig, PANDA_ADAPTIVE_TOML};
use hri_scenarios::{ConfiguredHuman, Path3, coupled::ContinuousClosedLoop, plant::ArmPlant};
use hri_sim::{Dopri5, Dopri5Config, Integrator, OdeSystem, SimError};
use nalgebra::{Matrix3, SVector, Vector3};
use proptest::prelude::*;

type Plant = ArmPlant<SerialChain<7>, ConfiguredHuman<3>, Path3, 7, 3>;
type Loop = ContinuousClosedLoop<Plant, 3>;

#[derive(Clone)]
struct Sample {
    t: f64,
    q: SVector<f64, 7>,
    qd: SVector<f64, 7>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    e1_dot: Vector3<f64>,
    es: Vector3<f64>,
    xr_dot: Vector3<f64>,
    xr_ddot: Vector3<f64>,
    w1: Vec<f64>,
}

struct Probe {
    inner: Loop,
    samples: Vec<Sample>,
}

impl Probe {
    fn push(&mut self, y: &[f64]) {
        let s = *self.inner.last();
        let w1 = self.inner.ranges().w1.clone();
        self.samples.push(Sample {
            t: s.t,
            q: SVector::from_column_slice(&y[..7]),
            qd: SVector::from_column_slice(&y[7..14]),
            e1: s.e1,
            e2: s.e2,
            e1_dot: s.e1_dot,
            es: s.es,
            xr_dot: s.xr_dot,
            xr_ddot: s.xr_ddot,
            w1: y[w1].to_vec(),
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

/// `Λ(q)`.
fn lambda(arm: &SerialChain<7>, q: &SVector<f64, 7>) -> Matrix3<f64> {
    let d = &mut ChainData::new();
    let m = arm.crba(d, q);
    let j = arm.tool_jacobian(d, q);
    *OperationalSpace::new(&m, &j).unwrap().task_inertia()
}

/// `(F, Λ)` at a sample (see the module's docs).
fn target(arm: &SerialChain<7>, s: &Sample) -> (Vector3<f64>, Matrix3<f64>) {
    let d = &mut ChainData::new();
    let m = arm.crba(d, &s.q);
    let j = arm.tool_jacobian(d, &s.q);
    let h = arm.nonlinear_effects(d, &s.q, &s.qd);
    let jdqd = arm.tool_acceleration_bias(d, &s.q, &s.qd);
    let lam = *OperationalSpace::new(&m, &j).unwrap().task_inertia();
    let mu = lam * (j * m.cholesky().unwrap().solve(&h) - jdqd);
    let eps = 1e-6;
    let lam_dot =
        (lambda(arm, &(s.q + s.qd * eps)) - lambda(arm, &(s.q - s.qd * eps))) / (2.0 * eps);
    (lam * s.xr_ddot + mu + 0.5 * lam_dot * s.es, lam)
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

fn simulate(s: &ArmScenario, t_final: f64) -> Vec<Sample> {
    let (sys, mut y) = s.panda_continuous_system().expect("a Panda scenario");
    let mut probe = Probe {
        inner: sys,
        samples: Vec::new(),
    };
    let mut dy = vec![0.0; y.len()];
    probe.rhs(0.0, &y, &mut dy).unwrap();
    probe.push(&y);
    let mut cfg = Dopri5Config::with_tolerances(1e-9, 1e-11);
    cfg.h_max_s = Some(2e-3);
    let mut integ = Integrator::Dopri5(Dopri5::new(y.len(), cfg).unwrap());
    match integ.advance(&mut probe, 0.0, &mut y, t_final) {
        Ok(()) => {}
        // As on the planar arm: a weak gain with a tight barrier makes the loop stiff; the
        // bounds must hold on the part computed.
        Err(SimError::StepTooSmall { t, .. }) => {
            eprintln!("stiff case: integration stopped at t = {t} s; checking the computed part")
        }
        Err(e) => panic!("the run failed: {e}"),
    }
    probe.samples
}

fn check_bounds(
    inner: &InnerLoop<3>,
    arm: &SerialChain<7>,
    samples: &[Sample],
    targets: &[(Vector3<f64>, Matrix3<f64>)],
    w_star: &[f64],
) -> Result<(), TestCaseError> {
    let net = inner.network();
    let sn = net.nodes();
    let mut eps_bar = 0.0f64;
    let mut lmax = 0.0f64;
    for (s, (f, m)) in samples.iter().zip(targets) {
        let mut approx = Vector3::zeros();
        for j in 0..3 {
            let h = net.activations(&z1(s, j)).unwrap();
            approx[j] = hri_rbf::dot(&w_star[j * sn..(j + 1) * sn], &h);
        }
        eps_bar = eps_bar.max((f - approx).norm());
        lmax = lmax.max(m.symmetric_eigenvalues().max());
    }
    let _ = arm;
    let k = inner.lyapunov_constants(lmax, w_star, eps_bar);
    let v0 = inner.lyapunov(
        &samples[0].w1,
        w_star,
        &samples[0].e1,
        &samples[0].es,
        &targets[0].1,
    );
    let bound = v0 + k.ultimate_bound();
    for (s, (_, m)) in samples.iter().zip(targets) {
        let v = inner.lyapunov(&s.w1, w_star, &s.e1, &s.es, m);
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
        .unwrap_or(8)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), max_shrink_iters: 32, ..ProptestConfig::default() })]

    #[test]
    fn theorem_bounds_hold_on_the_panda(c in case()) {
        let t_final = 3.0;
        let s = ArmScenario::new(config(&c, t_final)).expect("admissible case");
        let samples = simulate(&s, t_final);
        prop_assert!(samples.len() > 50, "only {} samples", samples.len());
        let (sys, _) = s.panda_continuous_system().unwrap();
        let arm = sys.plant().arm().clone();
        let targets: Vec<_> = samples.iter().map(|smp| target(&arm, smp)).collect();
        let inner = s.inner();
        let zero = vec![0.0; inner.weight_len()];
        check_bounds(inner, &arm, &samples, &targets, &zero)?;
        let sn = inner.network().nodes();
        let mut w_star = vec![0.0; inner.weight_len()];
        for j in 0..3 {
            let mut inputs = Vec::with_capacity(samples.len() * 6);
            let mut ys = Vec::with_capacity(samples.len());
            for (smp, (f, _)) in samples.iter().zip(&targets) {
                inputs.extend(z1(smp, j));
                ys.push(f[j]);
            }
            let fit = hri_rbf::fit_least_squares(inner.network(), &inputs, &ys, 1e-1 * samples.len() as f64).unwrap();
            w_star[j * sn..(j + 1) * sn].copy_from_slice(&fit.weights);
        }
        check_bounds(inner, &arm, &samples, &targets, &w_star)?;
    }
}
