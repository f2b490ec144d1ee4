//! The replay of a study's runs (beyond the paper): what [`hri_replay`] draws, from each
//! scenario and its run's trace — the arm's skeleton at every row from the trace's joint
//! positions, the tool's and the plan's paths, the human's force, `B_r` and `C`.
//!
//! Which case is drawn solid: the adaptive ones (`outer.mode.kind = "adaptive"`), the others
//! as ghosts beside them; with no adaptive case, the first is solid.

use crate::error::ApiError;
use crate::study::{Scenario, StudyKind};
use hri_loop::{RunFailure, Trace};
pub use hri_replay::{Case, Replay, ReplayError, Role, Series, Shape, Solid, Stop};
use std::path::{Path, PathBuf};

/// One run to replay: its scenario, its trace and where it stopped, if it did.
#[derive(Debug, Clone)]
pub struct ReplayRun<'a> {
    /// The scenario as it ran.
    pub scenario: &'a Scenario,
    /// Its trace (the loop's channels, then the joint positions `q1 … qN`).
    pub trace: &'a Trace,
    /// Where it stopped at a fault, when it did.
    pub stop: Option<Stop>,
}

impl<'a> ReplayRun<'a> {
    /// A run of `scenario` with its `trace` and its `failure`, if any.
    pub fn new(scenario: &'a Scenario, trace: &'a Trace, failure: Option<&RunFailure>) -> Self {
        Self {
            scenario,
            trace,
            stop: failure.map(|f| Stop {
                t_s: f.t_s,
                message: f.message.clone(),
            }),
        }
    }

    /// A run driven outside the library, stopped at `stop` (`(t_s, message)`) if it did.
    pub fn driven(scenario: &'a Scenario, trace: &'a Trace, stop: Option<(f64, String)>) -> Self {
        Self {
            scenario,
            trace,
            stop: stop.map(|(t_s, message)| Stop { t_s, message }),
        }
    }
}

/// A trace from named columns, for a run driven outside the library (a MuJoCo loop): every
/// column as long as `t`, the units those the scenario's own runs record (`""` for a
/// channel they do not). What the replay draws needs `t`, `x*`, `x_d*`, `x_m*`, `f_h*` and the
/// joint positions `q1 … qN` (an error names the first missing); `b_r*` when there is one
/// (else the panel has no `B_r`), `cost_c` (else `C` from `f_h` by the trapezoid rule).
pub fn trace_from_columns(
    scenario: &Scenario,
    columns: &[(String, Vec<f64>)],
) -> Result<Trace, ApiError> {
    let rows = columns
        .iter()
        .find(|(n, _)| n == "t")
        .map(|(_, v)| v.len())
        .ok_or_else(|| ApiError::invalid("traces", "a run's traces need the time `t`"))?;
    if let Some((name, v)) = columns.iter().find(|(_, v)| v.len() != rows) {
        return Err(ApiError::Shape {
            name: name.clone(),
            len: v.len(),
            expected: rows,
            what: "one value per row, as `t`",
        });
    }
    let units = hri_loop::coupled::channels(scenario.task_dim());
    let unit_of = |name: &str| {
        units
            .iter()
            .find(|(n, _)| n == name)
            .map_or("", |(_, u)| *u)
    };
    let joint_unit = |name: &str| {
        let joint = name.strip_prefix('q')?.parse::<usize>().ok()?;
        (joint > 0).then_some("rad")
    };
    let channels: Vec<(&str, &str)> = columns
        .iter()
        .map(|(n, _)| {
            let u = unit_of(n);
            (
                n.as_str(),
                if u.is_empty() {
                    joint_unit(n).unwrap_or("")
                } else {
                    u
                },
            )
        })
        .collect();
    let mut trace = Trace::new(&channels, rows);
    for i in 0..rows {
        if let Some(row) = trace.next_row() {
            row.iter_mut()
                .zip(columns)
                .for_each(|(v, (_, c))| *v = c[i]);
        }
    }
    Ok(trace)
}

/// A replay's title from its runs' names: the stem of a study's pair (`panda` of
/// `panda-fixed` and `panda-adaptive`), else the names.
pub fn title_of(names: &[&str]) -> String {
    match crate::study::study_pairs(names).as_slice() {
        [(stem, ..)] if names.len() == 2 => stem.clone(),
        _ => names.join(", "),
    }
}

/// Write a replay's `html` (`Replay::to_html`) to `path` whole or not at all.
pub fn write_html(html: &str, path: &Path) -> Result<(), ApiError> {
    hri_output::write_atomic(path, |w| w.write_all(html.as_bytes()))
        .map(|_| ())
        .map_err(|e| ApiError::Run(format!("writing {}: {e}", path.display())))
}

/// The replay of a run folder as `cargo xtask reproduce` writes one: `summary.json`'s
/// scenarios (each exactly as it ran) and runs (where each stopped), each run's trace
/// `<name>.csv` or `<name>.incomplete.csv`. An error names the missing or unreadable file.
pub fn replay_dir(dir: &Path) -> Result<Replay, ApiError> {
    let summary_path = dir.join("summary.json");
    let text = read(&summary_path)?;
    let summary: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| ApiError::Run(format!("{}: {e}", summary_path.display())))?;
    let configs = summary["scenarios"].as_array().ok_or_else(|| {
        ApiError::Run(format!("{}: no `scenarios` array", summary_path.display()))
    })?;
    let mut scenarios = Vec::with_capacity(configs.len());
    let mut traces = Vec::with_capacity(configs.len());
    let mut stops = Vec::with_capacity(configs.len());
    for (k, config) in configs.iter().enumerate() {
        let toml_text = toml::to_string(&without_nulls(config.clone()))
            .map_err(|e| ApiError::Run(format!("{}: scenario {k}: {e}", summary_path.display())))?;
        let scenario = Scenario::from_toml_in(&toml_text, dir)?;
        let file = trace_file(dir, scenario.name())?;
        traces.push(
            hri_loop::read_trace(read(&file)?.as_bytes())
                .map_err(|e| ApiError::Run(format!("{}: {e}", file.display())))?,
        );
        stops.push(stop_in(&summary, scenario.name()));
        scenarios.push(scenario);
    }
    let runs: Vec<ReplayRun<'_>> = scenarios
        .iter()
        .zip(&traces)
        .zip(stops)
        .map(|((scenario, trace), stop)| ReplayRun {
            scenario,
            trace,
            stop,
        })
        .collect();
    let names: Vec<&str> = scenarios.iter().map(Scenario::name).collect();
    replay_of(&title_of(&names), &runs)
}

fn read(path: &Path) -> Result<String, ApiError> {
    std::fs::read_to_string(path)
        .map_err(|e| ApiError::Run(format!("cannot read {}: {e}", path.display())))
}

/// The trace of run `name` in `dir`: whole, else partial; an error names both.
fn trace_file(dir: &Path, name: &str) -> Result<PathBuf, ApiError> {
    let [whole, partial] = hri_loop::trace_file_names(name).map(|f| dir.join(f));
    [&whole, &partial]
        .into_iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or_else(|| {
            ApiError::Run(format!(
                "run `{name}` has no trace in {}: neither {} nor {} exists",
                dir.display(),
                whole.display(),
                partial.display()
            ))
        })
}

/// Where `summary.json` says run `name` stopped.
fn stop_in(summary: &serde_json::Value, name: &str) -> Option<Stop> {
    let run = summary["runs"]
        .as_array()?
        .iter()
        .find(|r| r["name"] == name)?;
    let f = &run["failure"];
    Some(Stop {
        t_s: f["t_s"].as_f64()?,
        message: f["message"].as_str()?.to_string(),
    })
}

/// JSON without its nulls (an absent option), which TOML has no word for.
fn without_nulls(v: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    match v {
        Value::Object(m) => Value::Object(
            m.into_iter()
                .filter(|(_, v)| !v.is_null())
                .map(|(k, v)| (k, without_nulls(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(without_nulls).collect()),
        other => other,
    }
}

/// The replay of `runs`, titled `title`: the header gives the first scenario's arm, inner law
/// and barrier, loop and final time; every case its own status.
pub fn replay_of(title: &str, runs: &[ReplayRun<'_>]) -> Result<Replay, ApiError> {
    let first = runs
        .first()
        .ok_or_else(|| ApiError::invalid("runs", "a replay needs at least one run"))?;
    let any_adaptive = runs.iter().any(|r| is_adaptive(r.scenario));
    let robots = runs
        .iter()
        .map(|r| robot_of(r.scenario))
        .collect::<Result<Vec<_>, _>>()?;
    let cases = runs
        .iter()
        .zip(&robots)
        .enumerate()
        .map(|(k, (r, robot))| {
            let primary = if any_adaptive {
                is_adaptive(r.scenario)
            } else {
                k == 0
            };
            case(
                r,
                robot.as_ref(),
                if primary { Role::Primary } else { Role::Ghost },
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let s = first.scenario;
    let mut replay = Replay::new(title, s.kind() == StudyKind::Planar, cases);
    replay.header = header(s);
    if let Some((_, v)) = &robots[0] {
        let meshes = match v.meshes.len() {
            0 => String::new(),
            n => format!("; the meshes of {n} links not drawn"),
        };
        replay.header.push((
            "visuals".to_string(),
            format!("{} primitives of the description{meshes}", v.shapes.len()),
        ));
    }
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

fn case(r: &ReplayRun<'_>, robot: Option<&Described>, role: Role) -> Result<Case, ApiError> {
    let (s, tr) = (r.scenario, r.trace);
    let planar = s.kind() == StudyKind::Planar;
    let pose = s.kind() == StudyKind::Pose;
    let solids = robot.map_or_else(Vec::new, |(_, v)| solids_of(v));
    let turned = solids.iter().any(|x| x.frame > 0);
    let loaded = robot.map(|(l, _)| l);
    let (skeleton_m, tool_rotation, body_rotations) = skeleton(s, tr, loaded, turned)?;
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
        stopped: r.stop.clone(),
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
        b_r: if tr.index("b_r1").is_some() {
            b_r(1..=s.task_dim().min(3))?
        } else {
            Vec::new()
        },
        b_r_rotational: if pose && tr.index("b_r4").is_some() {
            b_r(4..=6)?
        } else {
            Vec::new()
        },
        cost_n2s: match tr.column("cost_c") {
            Some(c) => c,
            None => cost_of(tr, planar)?,
        },
        solids,
        body_rotations,
    })
}

/// An arm scenario's robot description, loaded once, with its visual primitives.
type Described = (hri_arm::LoadedRobot, hri_urdf::Visuals);

/// The description of an arm scenario's robot; none for the planar arm, whose model has none.
fn robot_of(s: &Scenario) -> Result<Option<Described>, ApiError> {
    match s.arm_config() {
        Some(c) => {
            let loaded = c.robot.load()?;
            let visuals = loaded.visuals()?;
            Ok(Some((loaded, visuals)))
        }
        None => Ok(None),
    }
}

/// The description's primitives as solids, each on the frame of the body it moves with.
fn solids_of(visuals: &hri_urdf::Visuals) -> Vec<Solid> {
    visuals
        .shapes
        .iter()
        .map(|v| {
            let p = &v.placement;
            Solid {
                frame: v.body.map_or(0, |b| b + 1),
                translation_m: [p.translation.x, p.translation.y, p.translation.z],
                rotation: hri_so3::quaternion_wxyz(&p.rotation),
                shape: match v.shape {
                    hri_urdf::Primitive::Box { size_m } => Shape::Box { size_m },
                    hri_urdf::Primitive::Cylinder { radius_m, length_m } => {
                        Shape::Cylinder { radius_m, length_m }
                    }
                    hri_urdf::Primitive::Capsule { radius_m, length_m } => {
                        Shape::Capsule { radius_m, length_m }
                    }
                    hri_urdf::Primitive::Sphere { radius_m } => Shape::Sphere { radius_m },
                },
                rgba: v.rgba,
            }
        })
        .collect()
}

/// `C = ∫‖f_H‖² dt` of the force's position rows by the trapezoid rule over the trace's rows,
/// for a trace that does not carry it (a run driven outside the library).
fn cost_of(tr: &Trace, planar: bool) -> Result<Vec<f64>, ApiError> {
    let (t, f) = (col(tr, "t")?, points(tr, "f_h", 1, planar)?);
    let sq = |p: &[f64; 3]| p.iter().map(|v| v * v).sum::<f64>();
    let mut c = vec![0.0; t.len()];
    for i in 1..t.len() {
        c[i] = c[i - 1] + 0.5 * (t[i] - t[i - 1]) * (sq(&f[i]) + sq(&f[i - 1]));
    }
    Ok(c)
}

type Skeleton = (
    Vec<Vec<[f64; 3]>>,
    Option<Vec<[f64; 9]>>,
    Option<Vec<Vec<[f64; 4]>>>,
);

/// The arm's skeleton at every row (the base, each joint's frame, the tool point) from the
/// trace's joint positions, the tool frame's rotation on a pose task and, when `turned`, every
/// body's rotation; an arm scenario's chain from its `loaded` description. A row whose joint
/// positions are not finite (the row of a fault) is NaN, which ends the replay's case there.
fn skeleton(
    s: &Scenario,
    tr: &Trace,
    loaded: Option<&hri_arm::LoadedRobot>,
    turned: bool,
) -> Result<Skeleton, ApiError> {
    if let Some(c) = s.planar_config() {
        let arm = hri_manipulator::TwoLinkArm::new(c.robot.arm).map_err(ApiError::config)?;
        let (q1, q2, x) = (col(tr, "q1")?, col(tr, "q2")?, points(tr, "x", 1, true)?);
        let sk = (0..tr.rows())
            .map(|i| {
                let e = arm.elbow_position(&nalgebra::Vector2::new(q1[i], q2[i]));
                vec![[0.0; 3], [e[0], e[1], 0.0], x[i]]
            })
            .collect();
        return Ok((sk, None, None));
    }
    // The chain alone (the scenario's arm would also solve for its start posture).
    let (Some(config), Some(loaded)) = (s.arm_config(), loaded) else {
        return Err(ApiError::invalid(
            "robot",
            "a replay's arm needs an arm scenario",
        ));
    };
    let mut arm = crate::Arm::from_loaded(&config.robot, loaded)?;
    let n = arm.joints();
    let q = (1..=n)
        .map(|j| col(tr, &format!("q{j}")))
        .collect::<Result<Vec<_>, _>>()?;
    let pose = s.kind() == StudyKind::Pose;
    let (mut bodies, mut tool, mut rot, mut qi) =
        (vec![0.0; 3 * n], [0.0; 3], [0.0; 9], vec![0.0; n]);
    let mut body_rot = vec![0.0; 9 * n];
    let mut sk = Vec::with_capacity(tr.rows());
    let mut rotations = Vec::with_capacity(if pose { tr.rows() } else { 0 });
    let mut turns = Vec::with_capacity(if turned { tr.rows() } else { 0 });
    for i in 0..tr.rows() {
        qi.iter_mut().zip(&q).for_each(|(v, c)| *v = c[i]);
        if qi.iter().any(|v| !v.is_finite()) {
            sk.push(vec![[f64::NAN; 3]; n + 2]);
            if pose {
                rotations.push([f64::NAN; 9]);
            }
            if turned {
                turns.push(vec![[f64::NAN; 4]; n]);
            }
            continue;
        }
        if turned {
            arm.body_rotations(&qi, &mut body_rot)
                .map_err(ApiError::config)?;
            turns.push(
                body_rot
                    .chunks_exact(9)
                    .map(|m| hri_so3::quaternion_wxyz(&nalgebra::Matrix3::from_row_slice(m)))
                    .collect(),
            );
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
    Ok((sk, pose.then_some(rotations), turned.then_some(turns)))
}
