//! The measurements of the paper's adaptive study at 1 kHz, to replay into the sampled-data
//! controller ([`hri_scenarios::Cascade`]): the `controller_replay` benchmark and the
//! `step_latency` example time the controller step over the inputs of a real run instead of one
//! fixed input (every peak position of the networks, the human's onset and modulation, the
//! transient and the steady state).
use hri_scenarios::{Cascade, CascadeState, Scenario, paper_adaptive_config};
use nalgebra::Vector2;

/// One sample: time (s) and the signals the controller measures then.
pub type Sample = (f64, hri_impedance::OuterSignals<2>);

/// The paper's two loops (the adaptive scenario's controller) as one sampled-data controller at
/// 1 kHz, its initial state, and `(t, signals)` at every millisecond of the adaptive run over
/// `[0, t_final_s]` (the trace's `x`, `ẋ`, `f_H`; `x_d`, `ẋ_d`, `ẍ_d` from the scenario's
/// trajectory).
pub fn paper_replay(t_final_s: f64) -> (Cascade<2>, CascadeState, Vec<Sample>) {
    let mut cfg = paper_adaptive_config();
    cfg.time.t_final_s = t_final_s;
    cfg.time.output_interval_s = 1e-3;
    let run = Scenario::new(cfg.clone())
        .expect("the paper's scenario")
        .run();
    assert!(run.completed(), "the paper's run: {:?}", run.failure);
    let col = |name: &str| run.trace.column(name).expect("a trace channel");
    let (t, x1, x2) = (col("t"), col("x1"), col("x2"));
    let (v1, v2, f1, f2) = (col("x_dot1"), col("x_dot2"), col("f_h1"), col("f_h2"));
    let samples = (0..t.len())
        .map(|i| {
            let d = cfg.desired.at(t[i]);
            let s = hri_impedance::OuterSignals {
                x: Vector2::new(x1[i], x2[i]),
                x_dot: Vector2::new(v1[i], v2[i]),
                x_d: d.p,
                x_d_dot: d.v,
                x_d_ddot: d.a,
                f_h: Vector2::new(f1[i], f2[i]),
            };
            (t[i], s)
        })
        .collect();
    let inner = hri_blf::InnerLoop::<2>::new(&cfg.inner).expect("the paper's inner loop");
    let outer = hri_impedance::ImpedanceLoop::<2>::new(&cfg.outer).expect("the paper's outer loop");
    let cascade = Cascade::new(outer, inner, hri_scenarios::Period::constant(1e-3));
    let st = cascade
        .initial_state(&cfg.initial.x_b_m, &cfg.initial.x_b_dot_m_s)
        .expect("the paper's initial state");
    (cascade, st, samples)
}
