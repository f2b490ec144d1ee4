//! The whole pose on the Panda in the closed loop (beyond the paper): the six-axis scheme
//! (mode (b): the inner loop (24) with `κ_e` and `κ_o`, the outer loop adapting the rotational
//! `B_r` from the human's torque) and mode (a) (the scheme on the position, a fixed rotational
//! impedance about the plan), on `hri_loop`'s one runner with the chain's pose task
//! ([`ToolPose`] in a [`RedundantArm`]: the posture task in the null space of the whole pose),
//! the human's wrench of [`PoseLimb`] and a plan that moves the tool along a circle while
//! tilting it. Checked from the trace: every run completes, both errors stay inside their
//! bounds, the rotational `B_r` adapts only where it should, and mode (a) holds the orientation
//! to its plan within what its stiffness lets the person turn it.

use hri_blf::{ControlLaw, InnerLoop, InnerLoopConfig, OrientationLaw};
use hri_human::{PaperGains, PoseLimb, SimplifiedLimb};
use hri_impedance::{ImpedanceConfig, ImpedanceLoop, ImpedanceMode, OrientationReference};
use hri_loop::coupled::Interface;
use hri_loop::plant::{ArmPlant, Plan};
use hri_loop::{
    ClosedLoop, Desired, IntegratorConfig, LoopConfig, LoopParts, ScenarioRun, SimulationConfig,
    TimeConfig,
};
use hri_manipulator::{ChainData, PostureConfig, PostureTask, RedundantArm, SerialChain, ToolPose};
use hri_so3::Displaced;
use hri_urdf::FromUrdf;
use nalgebra::{SVector, Vector3};

type V6 = SVector<f64, 6>;

fn six(a: Vector3<f64>, b: Vector3<f64>) -> V6 {
    V6::from_fn(|i, _| if i < 3 { a[i] } else { b[i - 3] })
}

/// A circle of `radius` at `rate` in the horizontal plane through `p0 + offset`, and the tool
/// tilting from `δ` by `tilt` about axes that turn with it, in the chart of the start's
/// orientation: `x_d,o = φ(t) = δ + tilt (sin ωt, 1 − cos ωt, 0)`.
#[derive(Debug, Clone)]
struct PosePlan {
    p0: Vector3<f64>,
    radius: f64,
    rate: f64,
    tilt: f64,
    delta: Vector3<f64>,
}

impl Plan<6> for PosePlan {
    fn at(&self, t: f64) -> Desired<6> {
        let w = self.rate;
        let (s, c) = (w * t).sin_cos();
        let r = self.radius;
        let p = self.p0 + r * Vector3::new(c - 1.0, s, 0.0);
        let v = r * w * Vector3::new(-s, c, 0.0);
        let a = -r * w * w * Vector3::new(c, s, 0.0);
        let phi = self.delta + self.tilt * Vector3::new(s, 1.0 - c, 0.0);
        let phi_dot = self.tilt * w * Vector3::new(c, s, 0.0);
        let phi_ddot = self.tilt * w * w * Vector3::new(-s, c, 0.0);
        let d = Displaced::new(&phi, &phi_dot, &Vector3::zeros());
        Desired {
            p: six(p, phi),
            v: six(v, d.omega),
            a: six(a, d.omega_dot(&phi_ddot, &Vector3::zeros())),
        }
    }
}

type Limb = PoseLimb<SimplifiedLimb<PaperGains>, PaperGains>;
type PosePlant = ArmPlant<RedundantArm<ToolPose<7>, 7, 6>, Limb, PosePlan, 7, 6>;

const KAPPA_E_M: f64 = 0.2;
const KAPPA_O_RAD: f64 = 0.5;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    /// The scheme on all six axes, the impedance adapted.
    SixAxesAdaptive,
    /// The scheme on all six axes, the impedance frozen at the start.
    SixAxesFixed,
    /// The scheme on the position, a fixed rotational impedance about the plan.
    FixedOrientation,
}

fn inner(mode: Mode) -> InnerLoopConfig {
    let mut c = InnerLoopConfig::paper();
    c.law = ControlLaw::Barrier;
    c.k1 = vec![10.0; 6];
    c.ks = vec![200.0, 200.0, 200.0, 2.0, 2.0, 2.0];
    c.gamma = vec![1.0; 6];
    c.sigma = vec![0.02; 6];
    c.kappa_e_m = KAPPA_E_M;
    if mode == Mode::FixedOrientation {
        c.orientation_law = Some(OrientationLaw::FixedImpedance {
            stiffness_n_m_per_rad: vec![30.0; 3],
            damping_n_m_s_per_rad: vec![3.0; 3],
        });
    } else {
        c.kappa_o_rad = Some(KAPPA_O_RAD);
    }
    c
}

fn outer(mode: Mode) -> ImpedanceConfig {
    let mut c = ImpedanceConfig::paper_adaptive();
    if let ImpedanceMode::Adaptive { eta, .. } = &mut c.mode {
        *eta = vec![0.45; 6];
    }
    c.orientation = Some(match mode {
        Mode::FixedOrientation => OrientationReference::Plan,
        _ => OrientationReference::Model {
            m_r_kg_m2: 1.0,
            // Torques are about a tenth of the forces: their weight a hundred times r1's.
            r1: Some(100.0),
            r2: Some(500.0),
        },
    });
    c
}

fn parts(mode: Mode) -> LoopParts<PosePlant, 6> {
    let mut options = hri_urdf::panda_options();
    options.gravity_m_s2 = [0.0; 3];
    let chain = SerialChain::<7>::from_urdf_str(hri_urdf::PANDA_URDF, &options).unwrap();
    let q0 = SVector::<f64, 7>::from(hri_urdf::PANDA_HOME);
    let start = chain.tool_placement(&mut ChainData::new(), &q0);
    let limits = std::array::from_fn(|i| {
        let l = chain.joints()[i].limits;
        (l.lower, l.upper)
    });
    let posture = PostureTask::new(&PostureConfig {
        posture_rad: hri_urdf::PANDA_HOME.to_vec(),
        stiffness_nm_per_rad: 10.0,
        damping_nms_per_rad: 2.0,
    })
    .unwrap();
    let arm = RedundantArm::new(
        ToolPose::new(chain, &start.rotation).unwrap(),
        Some(posture),
    );
    let rotational = PaperGains {
        damping_offset_n_s_m: 2.1,
        damping_amplitude_n_s_m: 2.0,
        stiffness_offset_n_m: 20.1,
        stiffness_amplitude_n_m: 20.0,
        ..PaperGains::paper()
    };
    let human = PoseLimb {
        position: SimplifiedLimb::new(PaperGains::paper()),
        orientation: rotational,
    };
    // The plan starts 2 cm and 0.1 rad off the tool.
    let plan = PosePlan {
        p0: start.translation + Vector3::new(0.0, 0.0, 0.02),
        radius: 0.08,
        rate: 1.0,
        tilt: 0.25,
        delta: Vector3::new(0.0, 0.1, 0.0),
    };
    let plant = ArmPlant::new(arm, human, plan, limits);
    let plant0 = q0.iter().copied().chain([0.0; 7]).collect();
    let inner = InnerLoop::<6>::new(&inner(mode)).unwrap();
    let outer_cfg = outer(mode);
    let outer = match mode {
        Mode::SixAxesFixed => {
            let adaptive = ImpedanceLoop::<6>::new(&outer_cfg).unwrap();
            let state = adaptive.initial_state(&[0.0; 6], &[0.0; 6]).unwrap();
            let mut p = plant.clone();
            use hri_loop::plant::Plant;
            let (m, _) = p.sense(0.0, &plant0_of(&q0)).unwrap();
            let s = hri_impedance::OuterSignals {
                x: m.x,
                x_dot: m.x_dot,
                x_d: m.desired.p,
                x_d_dot: m.desired.v,
                x_d_ddot: m.desired.a,
                f_h: m.f_h,
            };
            adaptive.frozen(0.0, &state, &s).unwrap()
        }
        _ => ImpedanceLoop::<6>::new(&outer_cfg).unwrap(),
    };
    LoopParts {
        name: format!("panda-pose-{mode:?}"),
        plant,
        plant0,
        inner,
        outer,
        interface: Interface::ideal(),
        x_b0: [0.0; 6],
        x_b_dot0: [0.0; 6],
        time: TimeConfig {
            t_final_s: 12.0,
            output_interval_s: 0.005,
            settle_time_s: 2.0,
        },
        simulation: SimulationConfig {
            loop_kind: LoopConfig::Continuous,
            integrator: IntegratorConfig::Rk4 { dt_s: 0.001 },
        },
        start_drivers: String::new(),
    }
}

fn plant0_of(q0: &SVector<f64, 7>) -> Vec<f64> {
    q0.iter().copied().chain([0.0; 7]).collect()
}

fn run(mode: Mode) -> ScenarioRun<6> {
    let r = ClosedLoop::new(parts(mode)).unwrap().run();
    assert!(r.completed(), "{mode:?}: {:?}", r.failure);
    r
}

fn col(r: &ScenarioRun<6>, name: &str) -> Vec<f64> {
    r.trace
        .column(name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// The largest `‖e1_p‖` (m) and `‖e1_o‖` (rad) of the trace.
fn max_errors(r: &ScenarioRun<6>) -> [f64; 2] {
    let e: Vec<Vec<f64>> = (1..=6).map(|i| col(r, &format!("e1_{i}"))).collect();
    let norm = |k: usize, rows: std::ops::Range<usize>| {
        rows.map(|i| e[i][k] * e[i][k]).sum::<f64>().sqrt()
    };
    let n = e[0].len();
    [
        (0..n).map(|k| norm(k, 0..3)).fold(0.0, f64::max),
        (0..n).map(|k| norm(k, 3..6)).fold(0.0, f64::max),
    ]
}

/// `∫‖τ_H‖² dt` (N²·m²·s) over the trace, by the trapezoid rule.
fn torque_cost(r: &ScenarioRun<6>) -> f64 {
    let t = col(r, "t");
    let tau: Vec<Vec<f64>> = (4..=6).map(|i| col(r, &format!("f_h{i}"))).collect();
    let sq = |k: usize| tau.iter().map(|c| c[k] * c[k]).sum::<f64>();
    (1..t.len())
        .map(|k| 0.5 * (sq(k) + sq(k - 1)) * (t[k] - t[k - 1]))
        .sum()
}

#[test]
fn the_pose_task_on_the_panda_holds_both_bounds_and_adapts_the_rotational_impedance() {
    let adaptive = run(Mode::SixAxesAdaptive);
    let fixed = run(Mode::SixAxesFixed);
    for (name, r) in [("adaptive", &adaptive), ("fixed", &fixed)] {
        let [p, o] = max_errors(r);
        assert!(
            p < KAPPA_E_M && o < KAPPA_O_RAD,
            "{name}: ‖e1_p‖ ≤ {p} m, ‖e1_o‖ ≤ {o} rad"
        );
        // The start is 0.1 rad off: the orientation's error is real, and the loop reduces it.
        assert!(o > 0.05, "{name}: {o}");
        let last = |i: usize| *col(r, &format!("e1_{i}")).last().unwrap();
        let o_end = (last(4).powi(2) + last(5).powi(2) + last(6).powi(2)).sqrt();
        assert!(
            o_end < 0.5 * o,
            "{name}: the orientation error ends at {o_end} of {o}"
        );
    }
    // The fixed baseline's rotational B_r is constant; the adaptive one's moves (most on the
    // axes the plan tilts about, x and y).
    let mut moved = 0.0f64;
    for i in 4..=6 {
        let b = col(&fixed, &format!("b_r{i}"));
        assert!(b.iter().all(|&v| v == b[0]), "fixed B_r{i} moved");
        let b = col(&adaptive, &format!("b_r{i}"));
        let spread = b.iter().fold(0.0f64, |m, &v| m.max((v - b[0]).abs()));
        eprintln!(
            "adaptive B_r{i}: from {:.3}, moved by up to {spread:.3}",
            b[0]
        );
        assert!(spread > 0.0, "adaptive B_r{i} never moved");
        moved = moved.max(spread / b[0]);
    }
    assert!(moved > 0.01, "the rotational B_r moved by {moved} at most");
    let (ca, cf) = (torque_cost(&adaptive), torque_cost(&fixed));
    assert!(ca.is_finite() && cf.is_finite() && ca > 0.0 && cf > 0.0);
    eprintln!(
        "C of the torque: adaptive {ca:.4e}, fixed {cf:.4e} N²·m²·s (ratio {:.3})",
        ca / cf
    );
}

#[test]
fn mode_a_holds_the_orientation_to_its_plan_with_its_fixed_stiffness() {
    let r = run(Mode::FixedOrientation);
    let [p, o] = max_errors(&r);
    assert!(p < KAPPA_E_M, "‖e1_p‖ ≤ {p} m");
    // The reference orientation is the plan's: x_m's rotational rows are x_d's.
    for i in 4..=6 {
        let (m, d) = (col(&r, &format!("x_m{i}")), col(&r, &format!("x_d{i}")));
        assert!(
            m.iter().zip(&d).all(|(a, b)| (a - b).abs() < 1e-12),
            "x_m{i} left the plan"
        );
    }
    // The person turns the tool at most by what 30 N·m/rad lets a few N·m do, and the start's
    // 0.1 rad decays.
    assert!(o < 0.3, "‖e1_o‖ ≤ {o} rad");
    eprintln!(
        "mode (a): max ‖e1_p‖ {p:.4} m, max ‖e1_o‖ {o:.4} rad, C of the torque {:.4e}",
        torque_cost(&r)
    );
}
