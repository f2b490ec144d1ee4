//! The replay of a study's runs (beyond the paper): what [`hri_replay`] draws, from each
//! scenario and its run's trace — the arm's skeleton at every row from the trace's joint
//! positions, the tool's and the plan's paths, the human's force, `B_r` and `C`.
//!
//! Which case is drawn solid: the adaptive ones (`outer.mode.kind = "adaptive"`), the others
//! as ghosts beside them; with no adaptive case, the first is solid.

use crate::error::ApiError;
use crate::study::{Scenario, StudyKind};
use hri_loop::{RunFailure, Trace};
pub use hri_replay::{Case, Replay, ReplayError, Role, Series, Stop};

/// One run to replay: its scenario, its trace and where it stopped, if it did.
#[derive(Debug, Clone, Copy)]
pub struct ReplayRun<'a> {
    /// The scenario as it ran.
    pub scenario: &'a Scenario,
    /// Its trace (the loop's channels, then the joint positions `q1 … qN`).
    pub trace: &'a Trace,
    /// Its fault, when it stopped at one.
    pub failure: Option<&'a RunFailure>,
}

/// The replay of `runs`, titled `title`: the header gives the first scenario's arm, inner law
/// and barrier, loop and final time; every case its own status.
pub fn replay_of(title: &str, runs: &[ReplayRun<'_>]) -> Result<Replay, ApiError> {
    let first = runs
        .first()
        .ok_or_else(|| ApiError::invalid("runs", "a replay needs at least one run"))?;
    let any_adaptive = runs.iter().any(|r| is_adaptive(r.scenario));
    let cases = runs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let primary = if any_adaptive {
                is_adaptive(r.scenario)
            } else {
                k == 0
            };
            case(r, if primary { Role::Primary } else { Role::Ghost })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let s = first.scenario;
    let mut replay = Replay::new(title, s.kind() == StudyKind::Planar, cases);
    replay.header = header(s);
    let barrier = s
        .value_at("inner.law")
        .and_then(|v| v.as_str().map(str::to_owned));
    if barrier.as_deref() == Some("barrier") {
        replay.kappa_e_m = s.value_at("inner.kappa_e_m").and_then(|v| v.as_float());
    }
    Ok(replay)
}

fn is_adaptive(s: &Scenario) -> bool {
    s.value_at("outer.mode.kind")
        .is_some_and(|v| v.as_str() == Some("adaptive"))
}

/// The header's key values, those the scenario has.
fn header(s: &Scenario) -> Vec<(String, String)> {
    let text = |v: toml::Value| match v {
        toml::Value::String(s) => s,
        other => other.to_string(),
    };
    let mut out = vec![("task".to_string(), task_name(s.kind()).to_string())];
    for (label, path, unit) in [
        ("arm", "robot.model", ""),
        ("arm", "robot.urdf", ""),
        ("inner law", "inner.law", ""),
        ("κ_e", "inner.kappa_e_m", " m"),
        ("κ_o", "pose.kappa_o_rad", " rad"),
        ("loop", "simulation.loop.kind", ""),
        ("rate", "simulation.loop.rate_hz", " Hz"),
        ("t_final", "time.t_final_s", " s"),
        ("sensing", "sensing.kind", ""),
    ] {
        if let Some(v) = s.value_at(path) {
            out.push((label.to_string(), format!("{}{unit}", text(v))));
        }
    }
    out
}

fn task_name(kind: StudyKind) -> &'static str {
    match kind {
        StudyKind::Planar => "planar two-link arm, tool point (2 axes)",
        StudyKind::Arm => "arm in 3-D, tool point (3 axes)",
        StudyKind::Pose => "arm in 3-D, the tool's whole pose (6 axes)",
    }
}

/// A channel of the trace by name (an error names it when the trace lacks it).
fn col(trace: &Trace, name: &str) -> Result<Vec<f64>, ApiError> {
    trace.column(name).ok_or_else(|| {
        ApiError::invalid(
            "trace",
            format!("the trace has no channel `{name}` (a replay needs it)"),
        )
    })
}

/// Channels `<prefix>1 … <prefix>3` from `from` on as points (`z = 0` on a planar task).
fn points(
    trace: &Trace,
    prefix: &str,
    from: usize,
    planar: bool,
) -> Result<Vec<[f64; 3]>, ApiError> {
    let axes = if planar { 2 } else { 3 };
    let cols = (0..axes)
        .map(|k| col(trace, &format!("{prefix}{}", from + k)))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((0..trace.rows())
        .map(|i| std::array::from_fn(|k| cols.get(k).map_or(0.0, |c| c[i])))
        .collect())
}

fn case(r: &ReplayRun<'_>, role: Role) -> Result<Case, ApiError> {
    let (s, tr) = (r.scenario, r.trace);
    let planar = s.kind() == StudyKind::Planar;
    let pose = s.kind() == StudyKind::Pose;
    let (skeleton_m, tool_rotation) = skeleton(s, tr)?;
    let b_r = |axes: std::ops::RangeInclusive<usize>| {
        axes.map(|i| {
            let name = format!("b_r{i}");
            let unit = tr
                .index(&name)
                .map_or(String::new(), |k| tr.units()[k].clone());
            Ok(Series {
                label: format!("B_r,{i}"),
                unit,
                values: col(tr, &name)?,
            })
        })
        .collect::<Result<Vec<_>, ApiError>>()
    };
    Ok(Case {
        name: s.name().to_string(),
        role: Some(role),
        stopped: r.failure.map(|f| Stop {
            t_s: f.t_s,
            message: f.message.clone(),
        }),
        t_s: col(tr, "t")?,
        skeleton_m,
        tool_rotation,
        x_m: points(tr, "x", 1, planar)?,
        x_d_m: points(tr, "x_d", 1, planar)?,
        x_ref_m: points(tr, "x_m", 1, planar)?,
        force_n: points(tr, "f_h", 1, planar)?,
        torque_nm: if pose {
            Some(points(tr, "f_h", 4, false)?)
        } else {
            None
        },
        b_r: b_r(1..=s.task_dim().min(3))?,
        b_r_rotational: if pose { b_r(4..=6)? } else { Vec::new() },
        cost_n2s: col(tr, "cost_c")?,
    })
}

type Skeleton = (Vec<Vec<[f64; 3]>>, Option<Vec<[f64; 9]>>);

/// The arm's skeleton at every row (the base, each joint's frame, the tool point) from the
/// trace's joint positions, and the tool frame's rotation on a pose task. A row whose joint
/// positions are not finite (the row of a fault) is NaN, which ends the replay's case there.
fn skeleton(s: &Scenario, tr: &Trace) -> Result<Skeleton, ApiError> {
    if let Some(c) = s.planar_config() {
        let arm = hri_manipulator::TwoLinkArm::new(c.robot.arm).map_err(ApiError::config)?;
        let (q1, q2, x) = (col(tr, "q1")?, col(tr, "q2")?, points(tr, "x", 1, true)?);
        let sk = (0..tr.rows())
            .map(|i| {
                let e = arm.elbow_position(&nalgebra::Vector2::new(q1[i], q2[i]));
                vec![[0.0; 3], [e[0], e[1], 0.0], x[i]]
            })
            .collect();
        return Ok((sk, None));
    }
    let mut arm = s.arm()?;
    let n = arm.joints();
    let q = (1..=n)
        .map(|j| col(tr, &format!("q{j}")))
        .collect::<Result<Vec<_>, _>>()?;
    let pose = s.kind() == StudyKind::Pose;
    let (mut bodies, mut tool, mut rot, mut qi) =
        (vec![0.0; 3 * n], [0.0; 3], [0.0; 9], vec![0.0; n]);
    let mut sk = Vec::with_capacity(tr.rows());
    let mut rotations = Vec::with_capacity(if pose { tr.rows() } else { 0 });
    for i in 0..tr.rows() {
        qi.iter_mut().zip(&q).for_each(|(v, c)| *v = c[i]);
        if qi.iter().any(|v| !v.is_finite()) {
            sk.push(vec![[f64::NAN; 3]; n + 2]);
            rotations.push([f64::NAN; 9]);
            continue;
        }
        arm.body_positions(&qi, &mut bodies)
            .map_err(ApiError::config)?;
        arm.tool_position(&qi, &mut tool)
            .map_err(ApiError::config)?;
        let mut frame = vec![[0.0; 3]];
        frame.extend(bodies.chunks_exact(3).map(|b| [b[0], b[1], b[2]]));
        frame.push(tool);
        sk.push(frame);
        if pose {
            arm.tool_rotation(&qi, &mut rot).map_err(ApiError::config)?;
            rotations.push(rot);
        }
    }
    Ok((sk, pose.then_some(rotations)))
}
