//! The fixed-versus-adaptive study of any arm from its URDF file alone (**beyond the paper**):
//! every value the paper does not give for an arm is derived from the arm itself, by the rules
//! below, and reported ([`DerivedStudy::choices`]) so that nothing is guessed silently.
//!
//! - **Start posture**: the user's, or each joint's mid-range `(lower + upper)/2` (0 for a joint
//!   without limits); every joint at least [`LIMIT_MARGIN`] of its range from either limit.
//! - **Path**: a circle about the tool point `p₀` at the start posture, in the vertical plane
//!   facing the base (its normal the horizontal direction from the base's origin to `p₀`, the
//!   base's `x` when the tool is above the base; `θ = 0` along `z × n`), at 1 rad/s (the Panda
//!   study's). The radius is the largest of `0.25 L · 0.8ᵏ` (`L = ‖p₀‖`, the tool's distance
//!   from the base) down to `0.02 L` at which the inverse kinematics, continued from the start
//!   along [`CIRCLE_POINTS`] points of the circle and of the circle [`RADIUS_MARGIN`] times as
//!   large, stays within the joint limits with the Jacobian's least singular value at least
//!   [`MIN_SINGULAR_FRACTION`]` · L`: checked, not assumed.
//! - **Start offset** `x(0) − x_d(0) = (2/15) r (u − z)`, the Panda study's `[0, 0.02, −0.02]`
//!   m at `r = 0.15` m; **κ_e** `= (4/3) r`, the Panda study's 0.2 m at 0.15 m.
//! - **Posture task** (more than 3 joints) toward the start posture, with the Panda study's
//!   gains (10 N·m/rad, 2 N·m·s/rad) scaled by `min(1, m/m_Panda)`, `m` the arm's least
//!   joint-space inertia at the start and `m_Panda` = [`PANDA_LEAST_INERTIA_KG_M2`], so that a
//!   light arm's posture mode is no faster than the Panda's.
//! - **Everything else** (the human's gains, the two loops' gains and networks, times, the
//!   integrator) is the shipped Panda study's: the paper's values.

use crate::{ArmRobotConfig, ArmScenarioConfig, PathConfig, PostureConfig, ScenarioError};
use hri_manipulator::{ChainData, SerialChain};
use nalgebra::{Matrix3, SVector, Vector3};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// How close to a limit a start posture may put a joint, as a fraction of the joint's range.
pub const LIMIT_MARGIN: f64 = 0.1;
/// The points of the circle at which its reachability is checked.
pub const CIRCLE_POINTS: usize = 72;
/// The circle is also checked at this multiple of its radius: room for the reference model's
/// departure from the plan under the human's force.
pub const RADIUS_MARGIN: f64 = 1.25;
/// The least singular value of the tool Jacobian along the circle, as a fraction of the tool's
/// distance from the base (m per rad): below it the path passes near a singularity.
pub const MIN_SINGULAR_FRACTION: f64 = 0.02;
/// The Panda's least joint-space inertia at its home posture (kg·m²), from the bundled model:
/// the reference of the posture gains' scale (a test holds it against the model).
pub const PANDA_LEAST_INERTIA_KG_M2: f64 = 0.006_504;

/// What the study of an arm is built from: the file and how to cut the chain, the rest derived.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmStudyOptions {
    /// The URDF file.
    pub urdf: PathBuf,
    /// The link that carries the tool point.
    pub end_link: String,
    /// Joints held rigid at a position (rad or m): fingers, branches, joints beyond seven.
    pub locked_joints: BTreeMap<String, f64>,
    /// The tool point in `end_link`'s frame (m).
    pub tool_offset_m: [f64; 3],
    /// The start posture (rad or m, one per chain joint); the mid-range posture when `None`.
    pub start_posture_rad: Option<Vec<f64>>,
    /// Whether the robot's controller compensates gravity (as the Panda's and the UR's torque
    /// interfaces do); `true` in [`ArmStudyOptions::new`].
    pub gravity_compensation: bool,
    /// Gravity in the base frame (m/s², `robot.gravity_m_s2`): `[0, 0, −9.81]` when `None`.
    /// The derived path and start are kinematic and do not depend on it.
    pub gravity_m_s2: Option<[f64; 3]>,
    /// The stem of the scenarios' names (`<name>-fixed`, `<name>-adaptive`); the robot's name
    /// in the file when `None`.
    pub name: Option<String>,
    /// Derive the pose study instead (**beyond the paper**; [`PoseScenario`](crate::PoseScenario)):
    /// the tool's whole pose on six axes, the shipped Panda pose study's `[pose]`, `[inner]` and
    /// `[outer]` (the scenarios `<name>-pose-fixed`, `<name>-pose-adaptive`); six or seven
    /// joints, and on six no posture task (no null space is left for one).
    pub pose: bool,
}

impl ArmStudyOptions {
    /// The study of the chain of `urdf` to `end_link`, everything else derived.
    pub fn new(urdf: impl Into<PathBuf>, end_link: impl Into<String>) -> Self {
        Self {
            urdf: urdf.into(),
            end_link: end_link.into(),
            locked_joints: BTreeMap::new(),
            tool_offset_m: [0.0; 3],
            start_posture_rad: None,
            gravity_compensation: true,
            gravity_m_s2: None,
            name: None,
            pose: false,
        }
    }
}

/// One value the derivation chose, with the rule that gave it.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    /// The scenario field (dotted path).
    pub field: String,
    /// The value, as written in the scenario file.
    pub value: String,
    /// Why this value.
    pub why: String,
}

/// The derived study: the pair of scenarios and what was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct DerivedStudy {
    /// The fixed-impedance baseline.
    pub fixed: ArmScenarioConfig,
    /// The adaptive case.
    pub adaptive: ArmScenarioConfig,
    /// The chain's joints, root to tool.
    pub joints: Vec<String>,
    /// Every derived value, in the order of the rules.
    pub choices: Vec<Choice>,
}

/// Why no study of the arm could be derived; [`DeriveError::option`] names the option that
/// would change the outcome.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DeriveError {
    /// The description, or the scenario built from it, is refused (the source names the field:
    /// `robot.locked_joints` for a branch off the chain that is not locked, `robot.end_link`
    /// for an unknown link).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The chain has too few joints for a 3-D task, or more than the supported count.
    #[error(
        "the chain to `{end_link}` has {found} movable joints {joints:?}; a study in 3-D needs {} to {}: {}",
        crate::MIN_JOINTS, crate::MAX_JOINTS,
        if *found < crate::MIN_JOINTS { "choose an end link further out (end_link) or unlock joints (locked_joints)" }
        else { "lock the joints the study does not use (locked_joints)" }
    )]
    JointCount {
        /// The end link.
        end_link: String,
        /// The count.
        found: usize,
        /// The chain's joints.
        joints: Vec<String>,
    },
    /// A pose study asked of a chain with fewer joints than the whole pose has axes.
    #[error(
        "the chain to `{end_link}` has {found} movable joints {joints:?}: the whole pose has six axes, so a pose study needs six joints at least; choose an end link further out (end_link) or unlock joints (locked_joints), or derive the study of the tool point (without --pose)"
    )]
    PoseJoints {
        /// The end link.
        end_link: String,
        /// The count.
        found: usize,
        /// The chain's joints.
        joints: Vec<String>,
    },
    /// A start posture of another length than the chain.
    #[error("start_posture_rad has {found} values, the chain has {} joints {joints:?}", joints.len())]
    StartLength {
        /// Values given.
        found: usize,
        /// The chain's joints.
        joints: Vec<String>,
    },
    /// A start posture that puts a joint at or near a limit.
    #[error(
        "start_posture_rad puts joint `{joint}` at {value}, outside [{:.6}, {:.6}]: its limits [{lower}, {upper}] less {LIMIT_MARGIN} of the range at each end; give a start posture away from the limits (start_posture_rad)",
        lower + LIMIT_MARGIN * (upper - lower),
        upper - LIMIT_MARGIN * (upper - lower)
    )]
    NearLimit {
        /// The joint.
        joint: String,
        /// Its start position.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// The study's name leaves no room for its scenarios' suffixes.
    #[error(
        "the study's name {name:?} is {len} characters long, more than {most}: its scenarios are `<name>-fixed` and `<name>-adaptive`, names of at most {} characters",
        hri_loop::MAX_NAME_LEN
    )]
    NameTooLong {
        /// The name asked for.
        name: String,
        /// Its length (characters).
        len: usize,
        /// The most it may have.
        most: usize,
    },
    /// The arm has no reach: its tool point stays at the base whatever the posture.
    #[error(
        "the arm has no reach: its tool point stays within {reach_m:e} m of the base at every posture tried (each joint moved by ±1 from the start): the description's joint origins and the tool offset are all at the base; check the file's <origin xyz>, or give a tool offset (tool_offset_m)"
    )]
    NoReach {
        /// The farthest the tool point came from the base (m).
        reach_m: f64,
    },
    /// The tool point at the start posture is at the base: no scale for the path.
    #[error(
        "the tool point at the start posture is {distance_m:e} m from the base: give a start posture that reaches out (start_posture_rad)"
    )]
    AtBase {
        /// Its distance (m).
        distance_m: f64,
    },
    /// No circle about the tool point is reachable from the start posture.
    #[error(
        "no circle about the tool point {centre_m:?} m is reachable from the start posture {start:?}: at the smallest radius tried, {radius_m:.4} m, {why}; give another start posture (start_posture_rad)"
    )]
    Unreachable {
        /// The tool point at the start posture (m).
        centre_m: [f64; 3],
        /// The start posture.
        start: Vec<f64>,
        /// The smallest radius tried (m).
        radius_m: f64,
        /// What failed there.
        why: String,
    },
}

impl DeriveError {
    /// The option of [`ArmStudyOptions`] that would change the outcome: `"start_posture_rad"`,
    /// `"locked_joints"`, `"end_link"`, `"tool_offset_m"` or `"name"`; `None` when the file itself must
    /// change.
    pub fn option(&self) -> Option<&'static str> {
        match self {
            DeriveError::StartLength { .. }
            | DeriveError::NearLimit { .. }
            | DeriveError::AtBase { .. }
            | DeriveError::Unreachable { .. } => Some("start_posture_rad"),
            DeriveError::NoReach { .. } => Some("tool_offset_m"),
            DeriveError::JointCount { found, .. } => Some(if *found < crate::MIN_JOINTS {
                "end_link"
            } else {
                "locked_joints"
            }),
            DeriveError::Scenario(ScenarioError::Description { field, .. }) => {
                match field.as_str() {
                    "robot.locked_joints" => Some("locked_joints"),
                    "robot.end_link" => Some("end_link"),
                    "robot.tool_offset_m" => Some("tool_offset_m"),
                    _ => None,
                }
            }
            DeriveError::NameTooLong { .. } => Some("name"),
            DeriveError::PoseJoints { .. } => Some("end_link"),
            DeriveError::Scenario(_) => None,
        }
    }
}

/// The study of the arm `options` describe: a fixed and an adaptive scenario whose values the
/// paper does not give are derived from the arm (the module's rules), both validated.
pub fn study_of(options: &ArmStudyOptions) -> Result<DerivedStudy, DeriveError> {
    check_name_room(options)?;
    let path = std::path::absolute(&options.urdf).unwrap_or_else(|_| options.urdf.clone());
    let mut robot = ArmRobotConfig {
        tool_offset_m: (options.tool_offset_m != [0.0; 3]).then_some(options.tool_offset_m),
        locked_joints: (!options.locked_joints.is_empty()).then(|| options.locked_joints.clone()),
        gravity_compensation: options.gravity_compensation,
        gravity_m_s2: options.gravity_m_s2,
        ..ArmRobotConfig::urdf(path, options.end_link.clone())
    };
    let loaded = robot.load()?;
    // The study is derived for the file's bytes as they were read: recorded, so that a rerun
    // of its scenario files on an edited (or another) file is refused.
    robot.urdf_sha256 = loaded.urdf_sha256().map(str::to_owned);
    let joints = loaded.joint_names().to_vec();
    let stem = options
        .name
        .clone()
        .unwrap_or_else(|| file_stem(loaded.name()));
    if options.pose && joints.len() < crate::POSE_MIN_JOINTS {
        return Err(DeriveError::PoseJoints {
            end_link: options.end_link.clone(),
            found: joints.len(),
            joints,
        });
    }
    // The shipped Panda pair: the paper's gains, networks and times (and its pose study's).
    let pair = if options.pose {
        crate::BundledArm::Panda.pose_study()
    } else {
        crate::BundledArm::Panda.study()
    };
    let pose = pair[0].pose.as_ref();
    let derived = with_joints!(joints.len(), N => {
        derive::<N>(&loaded.weighed_chain::<N>()?, options, robot, &joints, pose)?
    }, {
        return Err(DeriveError::JointCount {
            end_link: options.end_link.clone(),
            found: joints.len(),
            joints,
        });
    });
    let (mut robot, desired, offset, kappa, mut choices) = derived;
    if options.pose {
        pose_choices(&joints, &mut robot, &mut choices);
    }
    let [fixed, adaptive] = pair.map(|mut c| {
        let case = c.name.strip_prefix("panda-").unwrap_or("run").to_owned();
        c.name = format!("{stem}-{case}");
        c.description = format!(
            "{}, circle about the tool point facing the base, {} impedance (derived from {})",
            loaded.name(),
            case,
            options.urdf.display()
        );
        c.robot = robot.clone();
        c.desired = desired;
        c.initial.offset_m = offset;
        c.inner.kappa_e_m = kappa;
        c
    });
    choices.insert(0, name_choice(options, loaded.name(), [&fixed, &adaptive]));
    // Each validated by its study (the tool point's, or with [pose] the whole pose's).
    for c in [&fixed, &adaptive] {
        hri_loop::sweep::Sweepable::check(c)?;
    }
    Ok(DerivedStudy {
        fixed,
        adaptive,
        joints,
        choices,
    })
}

/// The choice of the circle `walk` reached at `radius`, with the last radius refused and why.
fn circle_choice<const N: usize>(
    walk: &Walk<'_, N>,
    radius: f64,
    refused: Option<(f64, String)>,
) -> Choice {
    described(
        "desired",
        format!(
            "circle, centre {:?} m, normal {:?}, in_plane_x {:?}, radius {radius:.4} m, 1 rad/s",
            <[f64; 3]>::from(walk.centre),
            <[f64; 3]>::from(walk.normal),
            <[f64; 3]>::from(walk.u)
        ),
        format!(
            "about the tool point at the start, in the vertical plane facing the base; the \
             largest radius 0.25·0.8^k of its distance {:.4} m from the base that the IK \
             reaches around the circle (and at {RADIUS_MARGIN}× it) within the limits, away from \
             singularities{}",
            walk.centre.norm(),
            refused.map_or(String::new(), |(r, why)| format!(
                " ({r:.4} m refused: {why})"
            ))
        ),
    )
}

/// The choice of the scenarios' names: as asked, or the robot's in the file.
fn name_choice(options: &ArmStudyOptions, robot: &str, pair: [&ArmScenarioConfig; 2]) -> Choice {
    described(
        "name",
        format!("{:?} / {:?}", pair[0].name, pair[1].name),
        if options.name.is_some() {
            "as asked".into()
        } else {
            format!("the robot's name in the file, {robot:?}")
        },
    )
}

/// A name asked for leaves room for its scenarios' suffixes.
fn check_name_room(options: &ArmStudyOptions) -> Result<(), DeriveError> {
    if let Some(name) = &options.name {
        let most = hri_loop::MAX_NAME_LEN - "-adaptive".len();
        let len = name.chars().count();
        if len > most {
            return Err(DeriveError::NameTooLong {
                name: name.clone(),
                len,
                most,
            });
        }
    }
    Ok(())
}

/// What a pose study changes of the derived arm: on six joints, no posture task (the whole pose
/// takes every joint).
fn pose_choices(joints: &[String], robot: &mut ArmRobotConfig, choices: &mut Vec<Choice>) {
    if joints.len() == crate::POSE_MIN_JOINTS && robot.posture.take().is_some() {
        choices.retain(|c| !c.field.starts_with("robot.posture"));
        choices.push(described(
            "robot.posture",
            "none".into(),
            "six joints and the six axes of the whole pose: no null space is left for a \
             posture task",
        ));
    }
    choices.push(described(
        "pose",
        "the shipped Panda pose study's [pose], [inner] and [outer]".into(),
        "the tool rocking ±15° about the world's y axis, its start 0.1 rad off the plan, the \
         human's torque a tenth as stiff as the force's, κ_o = 0.5 rad; the circle's radius \
         the largest at which the whole pose's IK follows the rocking tool around it",
    ));
}

/// A robot's name as a file stem: ASCII letters, digits, `-`, `_`, the rest `-`.
fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    let s = s
        .trim_matches(|c: char| !c.is_ascii_alphanumeric())
        .to_owned();
    if s.is_empty() { "arm".into() } else { s }
}

type Derived = (ArmRobotConfig, PathConfig, [f64; 3], f64, Vec<Choice>);

/// A choice whose value is shown as `Debug` shows it (numbers, arrays).
fn choice(field: &str, value: impl std::fmt::Debug, why: impl Into<String>) -> Choice {
    described(field, format!("{value:?}"), why)
}

/// A choice whose value is described in words.
fn described(field: &str, value: String, why: impl Into<String>) -> Choice {
    Choice {
        field: field.into(),
        value,
        why: why.into(),
    }
}

fn derive<const N: usize>(
    chain: &SerialChain<N>,
    options: &ArmStudyOptions,
    mut robot: ArmRobotConfig,
    joints: &[String],
    pose: Option<&crate::PoseConfig>,
) -> Result<Derived, DeriveError> {
    let mut choices = Vec::new();
    let mut data = ChainData::<N>::new();
    let start = start_posture(chain, options, joints, &mut choices)?;
    // The plane facing the base.
    let p0 = chain.tool_position(&mut data, &start);
    let scale = p0.norm();
    if !(scale > 1e-3) {
        // At the base here: at every posture (no reach at all), or at this one only.
        let reach = (0..N)
            .flat_map(|i| {
                [-1.0, 1.0].map(|d| {
                    let mut q = start;
                    q[i] += d;
                    chain.tool_position(&mut data, &q).norm()
                })
            })
            .fold(scale, f64::max);
        if !(reach > 1e-3) {
            return Err(DeriveError::NoReach { reach_m: reach });
        }
        return Err(DeriveError::AtBase { distance_m: scale });
    }
    scale_ik(&mut robot, scale, &mut choices);
    let horizontal = Vector3::new(p0.x, p0.y, 0.0);
    let normal = if horizontal.norm() > 1e-3 * scale {
        horizontal.normalize()
    } else {
        Vector3::x()
    };
    let u = Vector3::z().cross(&normal);
    let circle = |r: f64| PathConfig::Circle {
        centre_m: p0.into(),
        normal: normal.into(),
        in_plane_x: Some(u.into()),
        radius_m: r,
        angular_rate_rad_s: 1.0,
        phase_rad: 0.0,
    };
    let offset = |r: f64| ((2.0 / 15.0) * r * (u - Vector3::z())).into();
    let walk = Walk {
        robot: &robot,
        start,
        centre: p0,
        normal,
        u,
        pose: pose.map(PoseWalk::of).transpose()?,
    };
    let (radius, refused) = largest_radius(chain, &mut data, &walk, offset)?;
    choices.push(circle_choice(&walk, radius, refused));
    let kappa = 4.0 / 3.0 * radius;
    choices.push(choice(
        "initial.offset_m",
        offset(radius),
        "(2/15)·r·(u − z): the Panda study's start off the plan, scaled to the radius",
    ));
    choices.push(choice(
        "inner.kappa_e_m",
        kappa,
        "(4/3)·r: the Panda study's barrier bound, scaled to the radius",
    ));
    robot.start_posture_rad = start.as_slice().to_vec();
    robot.posture = posture_task(chain, &start, &mut choices);
    Ok((robot, circle(radius), offset(radius), kappa, choices))
}

/// The start posture: as asked, or each joint's mid-range; refused within [`LIMIT_MARGIN`] of a
/// limit.
/// The band of tool distances from the base (m) for which the IK's defaults (damping 0.05 m,
/// tolerance 1e-10 m) serve, and the distance they were made for: arms of table-top to
/// industrial size.
const IK_DEFAULTS_SERVE_M: (f64, f64) = (0.1, 2.5);

/// The IK's defaults scaled to an arm outside [`IK_DEFAULTS_SERVE_M`]: a damping of 0.1 `d` (the
/// defaults' ratio at half a metre; a fixed 0.05 m stalls a millimetre arm's iteration and is
/// nothing to a kilometre one) and a tolerance of 1e-10 · max(1, `d`) m (round-off grows with
/// the lengths), `d` the tool's distance from the base at the start. IK options given by the
/// user are kept. Said among the choices. Beyond the paper.
fn scale_ik(robot: &mut ArmRobotConfig, d: f64, choices: &mut Vec<Choice>) {
    let defaults = hri_manipulator::IkOptions::default();
    let (lo, hi) = IK_DEFAULTS_SERVE_M;
    if robot.ik != defaults || (lo..=hi).contains(&d) {
        return;
    }
    robot.ik.damping_m = 0.1 * d;
    robot.ik.tolerance_m = defaults.tolerance_m * d.max(1.0);
    choices.push(choice(
        "robot.ik",
        (robot.ik.damping_m, robot.ik.tolerance_m),
        format!(
            "damping 0.1·d and tolerance 1e-10·max(1, d) m for an arm whose tool is d = {d:.4e} m \
             from the base, outside the {lo}-{hi} m its defaults serve"
        ),
    ));
}

fn start_posture<const N: usize>(
    chain: &SerialChain<N>,
    options: &ArmStudyOptions,
    joints: &[String],
    choices: &mut Vec<Choice>,
) -> Result<SVector<f64, N>, DeriveError> {
    let start: SVector<f64, N> = match &options.start_posture_rad {
        Some(q) if q.len() != N => {
            return Err(DeriveError::StartLength {
                found: q.len(),
                joints: joints.to_vec(),
            });
        }
        Some(q) => {
            choices.push(choice("robot.start_posture_rad", q, "as asked"));
            SVector::from_column_slice(q)
        }
        None => {
            let q = SVector::<f64, N>::from_fn(|i, _| {
                let l = &chain.joints()[i].limits;
                if l.lower.is_finite() && l.upper.is_finite() {
                    0.5 * (l.lower + l.upper)
                } else {
                    0.0
                }
            });
            choices.push(choice(
                "robot.start_posture_rad",
                q.as_slice(),
                "each joint's mid-range (0 for a joint without limits)",
            ));
            q
        }
    };
    for (i, j) in chain.joints().iter().enumerate() {
        let (v, l) = (start[i], &j.limits);
        let margin = LIMIT_MARGIN * (l.upper - l.lower);
        let near = if margin.is_finite() {
            !(v >= l.lower + margin && v <= l.upper - margin)
        } else {
            !v.is_finite()
        };
        if near {
            return Err(DeriveError::NearLimit {
                joint: j.name.clone(),
                value: v,
                lower: l.lower,
                upper: l.upper,
            });
        }
    }
    Ok(start)
}

/// The circle the derivation walks: about `centre`, in the plane of `u` and `normal × u`, from
/// the arm's `start` posture, with `robot`'s IK options; on a pose study the orientation walked
/// beside it.
struct Walk<'a, const N: usize> {
    robot: &'a ArmRobotConfig,
    start: SVector<f64, N>,
    centre: Vector3<f64>,
    normal: Vector3<f64>,
    u: Vector3<f64>,
    pose: Option<PoseWalk>,
}

/// The orientation a pose study's tool follows around the derived circle (at 1 rad/s, so that
/// the plan's time is the circle's angle): its plan's `φ(t)` (`pose.orientation`, as the pose
/// study has it) about the start's orientation turned by `delta` (`pose.start_offset_rad`).
#[derive(Debug, Clone, Copy)]
struct PoseWalk {
    delta: Vector3<f64>,
    plan: crate::pose::PlanOrientation,
}

impl PoseWalk {
    /// Of a pose scenario's `[pose]`, checked.
    fn of(pose: &crate::PoseConfig) -> Result<Self, ScenarioError> {
        Ok(Self {
            delta: Vector3::from(pose.start_offset_rad),
            plan: crate::pose::PlanOrientation::of(pose)?,
        })
    }

    /// The plan's rotation at time `t` from the start's orientation `r0`.
    fn rotation(&self, r0: &Matrix3<f64>, t: f64) -> Matrix3<f64> {
        hri_so3::exp(&self.plan.phi(t)[0]) * (hri_so3::exp(&self.delta) * r0)
    }
}

/// The largest radius `0.25 · 0.8^k` of the tool's distance from the base that the arm reaches
/// around the circle ([`reach`]), with the last radius refused and why.
fn largest_radius<const N: usize>(
    chain: &SerialChain<N>,
    data: &mut ChainData<N>,
    walk: &Walk<'_, N>,
    offset: impl Fn(f64) -> [f64; 3],
) -> Result<(f64, Option<(f64, String)>), DeriveError> {
    let scale = walk.centre.norm();
    let mut r = 0.25 * scale;
    let mut refused: Option<(f64, String)> = None;
    loop {
        let why = match reach(chain, data, walk, r, offset(r)) {
            Ok(()) => return Ok((r, refused)),
            Err(why) => why,
        };
        refused = Some((r, why.clone()));
        if 0.8 * r < 0.02 * scale {
            return Err(DeriveError::Unreachable {
                centre_m: walk.centre.into(),
                start: walk.start.as_slice().to_vec(),
                radius_m: r,
                why,
            });
        }
        r *= 0.8;
    }
}

/// The posture task of a redundant arm: toward the start, the Panda study's gains scaled by
/// `min(1, m/m_Panda)` of the least joint-space inertia there; none for 3 joints.
fn posture_task<const N: usize>(
    chain: &SerialChain<N>,
    start: &SVector<f64, N>,
    choices: &mut Vec<Choice>,
) -> Option<PostureConfig> {
    if N <= 3 {
        return None;
    }
    let m = crate::least_inertia(chain, start);
    let s = (m / PANDA_LEAST_INERTIA_KG_M2).min(1.0);
    let posture = PostureConfig {
        posture_rad: start.as_slice().to_vec(),
        stiffness_nm_per_rad: 10.0 * s,
        damping_nms_per_rad: 2.0 * s,
    };
    choices.push(described(
        "robot.posture",
        format!(
            "toward the start posture, K_p = {} N·m/rad, K_d = {} N·m·s/rad",
            posture.stiffness_nm_per_rad, posture.damping_nms_per_rad
        ),
        format!(
            "the Panda study's 10 and 2 scaled by min(1, m/m_Panda) = {s:.4} (least \
             joint-space inertia {m:.4e} kg·m² at the start)"
        ),
    ));
    Some(posture)
}

/// `Ok` when the IK, continued from the start, reaches the circle of radius `r` (and
/// [`RADIUS_MARGIN`] times it) within the limits and away from singularities; else why not. On
/// a pose study the IK is the whole pose's ([`SerialChain::pose_inverse_kinematics`], the
/// orientation of [`PoseWalk`]) and the whole frame's Jacobian, its linear rows over `L`, must
/// keep its least singular value at least [`MIN_SINGULAR_FRACTION`] too.
fn reach<const N: usize>(
    chain: &SerialChain<N>,
    data: &mut ChainData<N>,
    walk: &Walk<'_, N>,
    r: f64,
    offset: [f64; 3],
) -> Result<(), String> {
    let Walk {
        robot,
        centre,
        normal,
        u,
        ..
    } = walk;
    let v = normal.cross(u);
    let least = MIN_SINGULAR_FRACTION * centre.norm();
    // The start as the scenario places it, then around each circle.
    let first = centre + r * u + Vector3::from(offset);
    let mut q = chain
        .inverse_kinematics(data, &first, &walk.start, &robot.ik)
        .map_err(|e| format!("the start: {e}"))?;
    let r0 = chain.tool_placement(data, &q).rotation;
    for scale in [1.0, RADIUS_MARGIN] {
        for k in 0..=CIRCLE_POINTS {
            let th = std::f64::consts::TAU * k as f64 / CIRCLE_POINTS as f64;
            let target = centre + scale * r * (th.cos() * u + th.sin() * v);
            q = match &walk.pose {
                None => chain.inverse_kinematics(data, &target, &q, &robot.ik),
                Some(p) => {
                    let rotation = p.rotation(&r0, th);
                    chain.pose_inverse_kinematics(data, &target, &rotation, &q, &robot.ik)
                }
            }
            .map_err(|e| e.to_string())?;
            let j = chain.tool_jacobian(data, &q);
            let sigma = (j * j.transpose())
                .symmetric_eigenvalues()
                .min()
                .max(0.0)
                .sqrt();
            if !(sigma >= least) {
                return Err(format!(
                    "the tool Jacobian's least singular value is {sigma:.4e} m/rad at {:?} m, \
                     below {least:.4e} (near a singularity)",
                    <[f64; 3]>::from(target)
                ));
            }
            if walk.pose.is_some() {
                let mut j = chain.tool_jacobian6(data, &q);
                j.fixed_rows_mut::<3>(0).scale_mut(1.0 / centre.norm());
                let jjt = (j * j.transpose()).resize(6, 6, 0.0);
                let sigma = jjt.symmetric_eigenvalues().min().max(0.0).sqrt();
                if !(sigma >= MIN_SINGULAR_FRACTION) {
                    return Err(format!(
                        "the whole frame's Jacobian (its linear rows over {:.4} m) has its least \
                         singular value {sigma:.4e} at {:?} m, below {MIN_SINGULAR_FRACTION} \
                         (near a singularity of the pose)",
                        centre.norm(),
                        <[f64; 3]>::from(target)
                    ));
                }
            }
        }
    }
    Ok(())
}
