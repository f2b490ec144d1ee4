//! The measurements of a scenario's run, to replay into the sampled-data controller
//! ([`crate::Cascade`]) as a robot's control loop would feed it: at every sample, `x`, `ẋ`,
//! `f_H` from the run's trace and `x_d`, `ẋ_d`, `ẍ_d` from its trajectory. The
//! `controller_replay` benchmark and the `step_latency` example time the step this way, over
//! every peak position of the networks, the human's onset and modulation, the transient and
//! the steady state, instead of one fixed input.

use crate::{Cascade, CascadeState, Period, RunFailure, Scenario, ScenarioError, Study};
use hri_impedance::OuterSignals;
use hri_loop::channel;
use nalgebra::Vector2;

/// One sample: time (s) and the signals the controller measures then.
pub type Sample = (f64, OuterSignals<2>);

/// Why a replay could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The scenario, or the controller built from it, is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The run stopped before its end.
    #[error("the run to replay stopped at t = {} s: {}", .0.t_s, .0.message)]
    Run(RunFailure),
}

/// The paper's adaptive scenario's two loops as one sampled-data controller at 1 kHz, its
/// initial state, and `(t, signals)` at every millisecond of the adaptive run over
/// `[0, t_final_s]`.
pub fn paper_replay(
    t_final_s: f64,
) -> Result<(Cascade<2>, CascadeState, Vec<Sample>), ReplayError> {
    let mut cfg = crate::paper_adaptive_config();
    cfg.time.t_final_s = t_final_s;
    cfg.time.output_interval_s = 1e-3;
    // The settle time only splits the metrics, which a replay does not return: keep it inside
    // a short run so that any `t_final_s > 0` replays.
    cfg.time.settle_time_s = cfg.time.settle_time_s.min(0.5 * t_final_s);
    let scenario = Scenario::new(cfg.clone())?;
    let run = scenario.run();
    if let Some(failure) = run.failure {
        return Err(ReplayError::Run(failure));
    }
    let tr = &run.trace;
    let at = |name: &str| tr.index(name);
    let (Some(t), Some(x1), Some(x2), Some(v1), Some(v2), Some(f1), Some(f2)) = (
        at(channel::T),
        at(channel::X1),
        at(channel::X2),
        at(channel::X_DOT1),
        at(channel::X_DOT2),
        at(channel::F_H1),
        at(channel::F_H2),
    ) else {
        unreachable!("every closed-loop trace records the channels of `channel`")
    };
    let samples = (0..tr.rows())
        .map(|i| {
            let r = tr.row(i);
            let d = cfg.desired.at(r[t]);
            let s = OuterSignals {
                x: Vector2::new(r[x1], r[x2]),
                x_dot: Vector2::new(r[v1], r[v2]),
                x_d: d.p,
                x_d_dot: d.v,
                x_d_ddot: d.a,
                f_h: Vector2::new(r[f1], r[f2]),
            };
            (r[t], s)
        })
        .collect();
    let inner = hri_blf::InnerLoop::<2>::new(&cfg.inner).map_err(ScenarioError::Inner)?;
    let outer = hri_impedance::ImpedanceLoop::<2>::new(&cfg.outer).map_err(ScenarioError::Outer)?;
    let cascade = Cascade::new(outer, inner, Period::constant(1e-3));
    let st = cascade
        .initial_state(&cfg.initial.x_b_m, &cfg.initial.x_b_dot_m_s)
        .map_err(ScenarioError::OuterStart)?;
    Ok((cascade, st, samples))
}
