//! Building a [`SerialChain`] from a URDF robot description (parsed by `urdf-rs`).
//!
//! The chain runs from the description's root link to [`ChainOptions::end_link`]. Its joints
//! are the movable (`revolute`, `continuous`, `prismatic`) joints on that path; `fixed` joints,
//! and movable joints listed in [`ChainOptions::locked_joints`], are rigid: the links they
//! carry are folded into the body they hang from (mass, centre of mass and inertia by the
//! parallel-axis theorem) and keep their frames ([`SerialChain::frames`]). A movable joint off
//! the path that is not locked is an error: its motion would be ignored otherwise.
//!
//! What goes beyond URDF and is said here: a joint axis is normalised; an `<inertial>` whose
//! mass and tensor are all zero marks a massless frame (as in the Panda's and the UR5's
//! descriptions); a body that moves must have mass; continuous joints have infinite position
//! limits; limits not given in a URDF ≥ 1.2 file are infinite.

use crate::numbers::{NumberError, Unread};
use hri_config::{ValueError, finite};
use hri_manipulator::spatial::{Inertia, Placement, axis_angle};
use hri_manipulator::{
    ChainBody, ChainJoint, ChainParts, JointKind, JointLimits, LinkFrame, SerialChain,
};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

/// How to cut a chain out of a robot description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainOptions {
    /// The link whose frame carries the tool point; the chain's joints are the movable joints
    /// from the root link to it.
    pub end_link: String,
    /// The tool point in `end_link`'s frame (m); the origin of that frame by default.
    #[serde(default)]
    pub tool_offset_m: [f64; 3],
    /// Gravitational acceleration in the root link's frame (m/s²); `[0, 0, −9.81]` by default
    /// (URDF's `z` up).
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: [f64; 3],
    /// Movable joints held at a position (rad or m) and treated as rigid, e.g. the fingers of a
    /// gripper. Empty by default.
    #[serde(default)]
    pub locked_joints: BTreeMap<String, f64>,
}

impl ChainOptions {
    /// A chain to `end_link`'s origin, gravity `−9.81 m/s²` along `z`, nothing locked.
    pub fn to_link(end_link: impl Into<String>) -> Self {
        Self {
            end_link: end_link.into(),
            tool_offset_m: [0.0; 3],
            gravity_m_s2: default_gravity(),
            locked_joints: BTreeMap::new(),
        }
    }
}

/// Why a robot description does not give a valid serial chain. Every variant names the link or
/// joint and the value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ChainError {
    /// The file could not be read.
    #[error("cannot read the robot description {path}")]
    Read {
        /// The path.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Malformed XML, or URDF that `urdf-rs` rejects.
    #[error("malformed URDF")]
    Urdf(#[source] urdf_rs::UrdfError),
    /// An attribute that holds numbers holds something else, or another count of them.
    #[error(transparent)]
    Number(NumberError),
    /// The description still holds xacro macros.
    #[error(
        "the robot description holds xacro ({what}): expand it first, `xacro robot.urdf.xacro > robot.urdf`"
    )]
    Xacro {
        /// The first xacro construct found.
        what: String,
    },
    /// A joint type URDF does not have.
    #[error(
        "joint `{joint}` has the type `{kind}`, which URDF does not have (revolute, continuous, prismatic, fixed, floating, planar, spherical)"
    )]
    JointType {
        /// The joint.
        joint: String,
        /// The type written.
        kind: String,
    },
    /// Two links, or two joints, with one name.
    #[error("the {what} name `{name}` is used twice")]
    Duplicate {
        /// `"link"` or `"joint"`.
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A joint names a link the description does not have.
    #[error("joint `{joint}` names the {role} link `{link}`, which is not in the description")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The link it names.
        link: String,
    },
    /// A link is the child of two joints: the description is not a tree.
    #[error("link `{link}` is the child of both `{first}` and `{second}`: not a tree")]
    TwoParents {
        /// The link.
        link: String,
        /// One joint.
        first: String,
        /// The other.
        second: String,
    },
    /// Not exactly one root link (a link that is no joint's child).
    #[error("the description needs exactly one root link, it has {roots:?}")]
    Roots {
        /// The links that are no joint's child (empty when the joints form a cycle).
        roots: Vec<String>,
    },
    /// The tool frame, or a locked joint, names nothing in the description.
    #[error("{what} `{name}` is not in the description")]
    Unknown {
        /// `"end link"` or `"locked joint"`.
        what: &'static str,
        /// The name.
        name: String,
    },
    /// The path to the end link has another number of movable joints than the chain's `N`.
    #[error("the chain to `{end_link}` has {found} movable joints {joints:?}, expected {expected}")]
    JointCount {
        /// The end link.
        end_link: String,
        /// `N`.
        expected: usize,
        /// The count on the path.
        found: usize,
        /// Their names.
        joints: Vec<String>,
    },
    /// A movable joint off the path to the end link, not locked.
    #[error(
        "joint `{joint}` moves link `{link}`, which is not on the chain to `{end_link}`: lock it (locked_joints) or choose another end link"
    )]
    OffChain {
        /// The joint.
        joint: String,
        /// The link it moves.
        link: String,
        /// The end link.
        end_link: String,
    },
    /// A joint type a serial chain of 1-DOF joints cannot hold (`floating`, `planar`,
    /// `spherical`), or a `mimic` joint in the chain.
    #[error("joint `{joint}` is {kind}: not supported in a serial chain ({advice})")]
    Unsupported {
        /// The joint.
        joint: String,
        /// What it is.
        kind: String,
        /// What to do.
        advice: &'static str,
    },
    /// A movable joint whose axis is zero or not finite.
    #[error("joint `{joint}` has the axis {axis:?}: it must be a finite, non-zero vector")]
    Axis {
        /// The joint.
        joint: String,
        /// The axis given.
        axis: [f64; 3],
    },
    /// A non-finite number in an origin, or an offset beyond [`MAX_LENGTH_M`].
    #[error(
        "{owner} `{name}`: origin {field} = {value:?} must be finite (xyz within ±{MAX_LENGTH_M} m)"
    )]
    Origin {
        /// `"joint"` or `"link"` (its inertial origin).
        owner: &'static str,
        /// Its name.
        name: String,
        /// `"xyz"` or `"rpy"`.
        field: &'static str,
        /// The value.
        value: [f64; 3],
    },
    /// A mass that is not finite, or outside [`MIN_MASS_KG`]..=[`MAX_MASS_KG`] (a massless frame
    /// gives mass and tensor all zero).
    #[error(
        "link `{link}`: mass {value} kg must be finite, at least {MIN_MASS_KG:e} and at most \
         {MAX_MASS_KG} kg (a massless frame: mass 0 with an all-zero inertia tensor)"
    )]
    Mass {
        /// The link.
        link: String,
        /// The mass.
        value: f64,
    },
    /// An inertia tensor that is not positive definite (or has an entry that is not finite or
    /// beyond [`MAX_INERTIA_KG_M2`]; its principal moments are NaN then).
    #[error(
        "link `{link}`: inertia tensor (ixx, ixy, ixz, iyy, iyz, izz) = {tensor:?} kg·m² is not positive definite with entries within ±{MAX_INERTIA_KG_M2} (principal moments {principal:?})"
    )]
    NotPositiveDefinite {
        /// The link.
        link: String,
        /// The tensor as written.
        tensor: [f64; 6],
        /// Its eigenvalues.
        principal: [f64; 3],
    },
    /// Principal moments that no rigid body has (`I₁ + I₂ ≥ I₃` for every order).
    #[error(
        "link `{link}`: principal moments {principal:?} kg·m² break the triangle inequality (each must not exceed the sum of the other two)"
    )]
    Triangle {
        /// The link.
        link: String,
        /// The principal moments.
        principal: [f64; 3],
    },
    /// A body that moves with a joint but has no mass (no `<inertial>` on it or on anything
    /// fixed to it).
    #[error(
        "link `{link}` moves with joint `{joint}` but neither it nor anything fixed to it has an <inertial> with mass"
    )]
    NoInertia {
        /// The body's link.
        link: String,
        /// The joint that moves it.
        joint: String,
    },
    /// A joint limit that is not a number, or an empty position range.
    #[error("joint `{joint}`: limit {field} = {value} {problem}")]
    Limit {
        /// The joint.
        joint: String,
        /// `"lower"`, `"upper"`, `"velocity"` or `"effort"`.
        field: &'static str,
        /// The value.
        value: f64,
        /// What is wrong.
        problem: &'static str,
    },
    /// A locked joint's position outside its limits.
    #[error("locked joint `{joint}`: position {value} outside its limits [{lower}, {upper}]")]
    LockedOutOfRange {
        /// The joint.
        joint: String,
        /// The position asked for.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A joint asked to be locked that is fixed: it has no position to lock.
    #[error(
        "locked joint `{joint}` is fixed in the description: it has no position to lock (drop it from the locked joints)"
    )]
    LockedFixed {
        /// The joint.
        joint: String,
    },
    /// A locked `<mimic>` joint against its rule `q = multiplier · q_leader + offset`.
    #[error(
        "locked joint `{joint}` mimics `{leader}` (q = {multiplier} · q_{leader} + {offset}): {problem}"
    )]
    MimicRule {
        /// The mimic joint.
        joint: String,
        /// The joint it follows.
        leader: String,
        /// The rule's multiplier.
        multiplier: f64,
        /// The rule's offset.
        offset: f64,
        /// What is wrong, with the values.
        problem: String,
    },
    /// A visual shape's size that is not a finite length in (0, [`MAX_LENGTH_M`]], or a colour
    /// component outside [0, 1].
    #[error("link `{link}`: visual {field} = {value} {problem}")]
    Visual {
        /// The link.
        link: String,
        /// The attribute (`box size`, `cylinder radius`, `material rgba`, ...).
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        problem: String,
    },
    /// An option out of range (tool offset, gravity, a locked position), or a part of the chain
    /// that `SerialChain::from_parts` refuses.
    #[error(transparent)]
    Value(#[from] ValueError),
}

/// A [`SerialChain`] from URDF: `SerialChain::<N>::from_urdf_str(text, &options)` with this trait
/// in scope.
pub trait FromUrdf: Sized {
    /// Build the chain from URDF text.
    fn from_urdf_str(urdf: &str, options: &ChainOptions) -> Result<Self, ChainError>;

    /// Build the chain from a URDF file (meshes are not read).
    fn from_urdf_file(path: impl AsRef<Path>, options: &ChainOptions) -> Result<Self, ChainError> {
        Self::from_urdf_str(&read_text(path.as_ref())?, options)
    }
}

impl<const N: usize> FromUrdf for SerialChain<N> {
    fn from_urdf_str(urdf: &str, options: &ChainOptions) -> Result<Self, ChainError> {
        Description::parse(urdf)?.chain(options)
    }
}

/// The text of a description file: a regular file of at most
/// [`hri_config::MAX_TEXT_FILE_BYTES`] ([`ChainError::Read`] naming it when it cannot be read).
pub fn read_text(path: &Path) -> Result<String, ChainError> {
    hri_config::read_text_file(path, hri_config::MAX_TEXT_FILE_BYTES).map_err(|source| {
        ChainError::Read {
            path: path.to_path_buf(),
            source,
        }
    })
}

/// A robot description, parsed once, from which chains are cut: the joint count of the chain
/// to a link is known at run time ([`Description::chain_joints`]) before a chain of that count
/// is built ([`Description::chain`]).
///
/// ```
/// use hri_urdf::{ChainOptions, Description};
///
/// let ur5 = Description::parse(hri_urdf::UR5_URDF)?;
/// let options = ChainOptions::to_link("tool0");
/// assert_eq!(ur5.chain_joints(&options)?.len(), 6);
/// let chain = ur5.chain::<6>(&options)?;
/// assert_eq!(chain.joints()[5].name, "wrist_3_joint");
/// # Ok::<(), hri_urdf::ChainError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Description {
    pub(crate) robot: urdf_rs::Robot,
}

impl Description {
    /// Parse URDF text (malformed XML, joint types URDF does not have, an attribute whose
    /// numbers do not read whole and unexpanded xacro are named errors).
    pub fn parse(urdf: &str) -> Result<Self, ChainError> {
        crate::numbers::check_numbers(urdf).map_err(|u| match u {
            Unread::Number(n) => ChainError::Number(n),
            Unread::Xacro(what) => ChainError::Xacro { what },
        })?;
        let robot = urdf_rs::read_from_string(urdf).map_err(|e| diagnose(urdf, e))?;
        Ok(Self { robot })
    }

    /// Read and parse a URDF file (meshes are not read).
    pub fn read(path: impl AsRef<Path>) -> Result<Self, ChainError> {
        Self::parse(&read_text(path.as_ref())?)
    }

    /// The robot's name in the file.
    pub fn name(&self) -> &str {
        &self.robot.name
    }

    /// The names of the chain's joints, root to tool: the movable joints on the path from the
    /// root link to `options.end_link` that are not locked. The description's graph, the end
    /// link and the locked joints' names are checked; what depends on the bodies (inertias,
    /// joints off the path) is checked by [`Description::chain`].
    pub fn chain_joints(&self, options: &ChainOptions) -> Result<Vec<String>, ChainError> {
        let g = graph(&self.robot, options)?;
        Ok(g.chain_joints
            .iter()
            .map(|&j| self.robot.joints[j].name.clone())
            .collect())
    }

    /// The chain of `N` joints to `options.end_link` ([`ChainError::JointCount`] when the path
    /// has another count).
    pub fn chain<const N: usize>(
        &self,
        options: &ChainOptions,
    ) -> Result<SerialChain<N>, ChainError> {
        build(&self.robot, options)
    }
}

/// A parse error of `urdf-rs`, made specific where it can be: a joint of an unknown type is
/// named (`urdf-rs` names the type only).
fn diagnose(urdf: &str, e: urdf_rs::UrdfError) -> ChainError {
    const TYPES: [&str; 7] = [
        "revolute",
        "continuous",
        "prismatic",
        "fixed",
        "floating",
        "planar",
        "spherical",
    ];
    if let Ok(doc) = roxmltree::Document::parse(urdf) {
        for joint in doc
            .root_element()
            .children()
            .filter(|n| n.has_tag_name("joint"))
        {
            if let Some(kind) = joint.attribute("type")
                && !TYPES.contains(&kind)
            {
                return ChainError::JointType {
                    joint: joint.attribute("name").unwrap_or("").to_owned(),
                    kind: kind.to_owned(),
                };
            }
        }
    }
    ChainError::Urdf(e)
}

/// The largest offset a description may give (m): beyond it no robot is described, and the
/// products of such lengths and masses could overflow to infinity in the dynamics. Also the
/// bound on [`ChainOptions::tool_offset_m`].
pub const MAX_LENGTH_M: f64 = 1e3;
/// The largest mass of one link (kg); see [`MAX_LENGTH_M`].
pub const MAX_MASS_KG: f64 = 1e6;
/// The smallest mass of a link that has one (kg), a microgram: the joint-space inertia of
/// lighter bodies (a subnormal mass above all) is lost to rounding and its inverse overflows,
/// so that the run would fail with a singular inertia instead of naming the mass.
pub const MIN_MASS_KG: f64 = 1e-9;
/// The largest entry of an inertia tensor (kg·m²); see [`MAX_LENGTH_M`].
pub const MAX_INERTIA_KG_M2: f64 = 1e9;

pub(crate) fn origin(
    owner: &'static str,
    name: &str,
    pose: &urdf_rs::Pose,
) -> Result<Placement, ChainError> {
    for (field, v) in [("xyz", *pose.xyz), ("rpy", *pose.rpy)] {
        let bound = if field == "xyz" {
            MAX_LENGTH_M
        } else {
            f64::MAX
        };
        if v.iter().any(|x| !(x.abs() <= bound)) {
            return Err(ChainError::Origin {
                owner,
                name: name.to_owned(),
                field,
                value: v,
            });
        }
    }
    Ok(Placement::from_xyz_rpy(*pose.xyz, *pose.rpy))
}

/// A link's inertia in its own frame, or `None` for a massless frame.
fn link_inertia(link: &urdf_rs::Link) -> Result<Option<Inertia>, ChainError> {
    let i = &link.inertial;
    let t = &i.inertia;
    let tensor = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    let m = i.mass.value;
    if m == 0.0 && tensor.iter().all(|&x| x == 0.0) {
        return Ok(None);
    }
    if !(MIN_MASS_KG..=MAX_MASS_KG).contains(&m) {
        return Err(ChainError::Mass {
            link: link.name.clone(),
            value: m,
        });
    }
    let at = origin("link", &link.name, &i.origin)?;
    let ic = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let mut principal = [f64::NAN; 3];
    if tensor.iter().all(|x| x.abs() <= MAX_INERTIA_KG_M2) {
        let mut e: Vec<f64> = ic.symmetric_eigenvalues().iter().copied().collect();
        e.sort_by(f64::total_cmp);
        principal = [e[0], e[1], e[2]];
    }
    if !(principal[0] > 0.0) {
        return Err(ChainError::NotPositiveDefinite {
            link: link.name.clone(),
            tensor,
            principal,
        });
    }
    // Sorted: only the largest can exceed the sum of the others. A relative slack of 1e-9
    // admits tensors rounded to a few digits (the UR5's wrists sit within 2 % of the bound).
    if principal[2] > (principal[0] + principal[1]) * (1.0 + 1e-9) {
        return Err(ChainError::Triangle {
            link: link.name.clone(),
            principal,
        });
    }
    let r = at.rotation;
    Ok(Some(Inertia::from_com(
        m,
        at.translation,
        r * ic * r.transpose(),
    )))
}

enum Motion1 {
    Revolute,
    Continuous,
    Prismatic,
}

fn movable(joint: &urdf_rs::Joint) -> Result<Option<Motion1>, ChainError> {
    use urdf_rs::JointType as T;
    let unsupported = |kind: &str| ChainError::Unsupported {
        joint: joint.name.clone(),
        kind: kind.to_owned(),
        advice: "a joint of more than one degree of freedom cannot be locked: make it `fixed` in \
                 the description, or remove it",
    };
    match joint.joint_type {
        T::Fixed => Ok(None),
        T::Revolute => Ok(Some(Motion1::Revolute)),
        T::Continuous => Ok(Some(Motion1::Continuous)),
        T::Prismatic => Ok(Some(Motion1::Prismatic)),
        T::Floating => Err(unsupported("floating")),
        T::Planar => Err(unsupported("planar")),
        T::Spherical => Err(unsupported("spherical")),
    }
}

fn unit_axis(joint: &urdf_rs::Joint) -> Result<Vector3<f64>, ChainError> {
    let a = *joint.axis.xyz;
    // Normalised at any scale: `xyz="0 0 1e200"` is the z axis.
    hri_config::direction("axis", a)
        .map(Vector3::from)
        .map_err(|_| ChainError::Axis {
            joint: joint.name.clone(),
            axis: a,
        })
}

fn limits(joint: &urdf_rs::Joint, kind: &Motion1) -> Result<JointLimits, ChainError> {
    let l = &joint.limit;
    let bad = |field, value, problem| ChainError::Limit {
        joint: joint.name.clone(),
        field,
        value,
        problem,
    };
    for (field, value) in [("velocity", l.velocity), ("effort", l.effort)] {
        if !(value >= 0.0) {
            return Err(bad(field, value, "must be a non-negative number"));
        }
    }
    let (lower, upper) = match kind {
        Motion1::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
        _ => {
            if l.lower.is_nan() {
                return Err(bad("lower", l.lower, "must be a number"));
            }
            if l.upper.is_nan() {
                return Err(bad("upper", l.upper, "must be a number"));
            }
            if !(l.lower < l.upper) {
                return Err(bad(
                    "upper",
                    l.upper,
                    "must exceed lower (a revolute or prismatic joint needs <limit lower upper>; use type continuous for none)",
                ));
            }
            (l.lower, l.upper)
        }
    };
    Ok(JointLimits {
        lower,
        upper,
        velocity: l.velocity,
        effort: l.effort,
    })
}

/// The rigid placement of a joint's child in its parent at a fixed position (a fixed joint,
/// or a locked movable one).
fn rigid_joint(
    joint: &urdf_rs::Joint,
    locked: Option<f64>,
    kind: Option<&Motion1>,
) -> Result<Placement, ChainError> {
    let o = origin("joint", &joint.name, &joint.origin)?;
    let (Some(q), Some(kind)) = (locked, kind) else {
        return Ok(o);
    };
    let axis = unit_axis(joint)?;
    let motion = match kind {
        Motion1::Prismatic => Placement {
            rotation: Matrix3::identity(),
            translation: axis * q,
        },
        _ => Placement {
            rotation: axis_angle(&axis, q),
            translation: Vector3::zeros(),
        },
    };
    Ok(o.compose(&motion))
}

/// The description's graph and the chain's movable joints, checked (everything of the chain
/// that does not depend on its joint count).
pub(crate) struct Graph<'a> {
    link_index: HashMap<&'a str, usize>,
    joint_names: HashMap<&'a str, usize>,
    root: usize,
    end: usize,
    chain_joints: Vec<usize>,
    chain_kinds: Vec<Motion1>,
}

pub(crate) fn graph<'a>(
    robot: &'a urdf_rs::Robot,
    options: &ChainOptions,
) -> Result<Graph<'a>, ChainError> {
    check_options(options)?;
    let (link_index, joint_names, parent_joint) = links_and_parents(robot)?;
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint[i].is_none())
        .collect();
    if roots.len() != 1 {
        return Err(ChainError::Roots {
            roots: roots.iter().map(|&i| robot.links[i].name.clone()).collect(),
        });
    }
    let root = roots[0];
    for name in options.locked_joints.keys() {
        if !joint_names.contains_key(name.as_str()) {
            return Err(ChainError::Unknown {
                what: "locked joint",
                name: name.clone(),
            });
        }
    }
    let Some(&end) = link_index.get(options.end_link.as_str()) else {
        return Err(ChainError::Unknown {
            what: "end link",
            name: options.end_link.clone(),
        });
    };
    // With one root and one parent per link, walking up ends at the root unless the joints
    // form a cycle; a cycle leaves no root for its links, so `roots` above caught it unless
    // the cycle is disconnected from the root, which the step count catches.
    let mut path = Vec::new();
    let mut link = end;
    while let Some(j) = parent_joint[link] {
        path.push(j);
        if path.len() > robot.joints.len() {
            return Err(ChainError::Roots { roots: Vec::new() });
        }
        link = link_index[robot.joints[j].parent.link.as_str()];
    }
    path.reverse();
    let (chain_joints, chain_kinds) = movable_joints(robot, options, &path)?;
    Ok(Graph {
        link_index,
        joint_names,
        root,
        end,
        chain_joints,
        chain_kinds,
    })
}

/// The options' numbers: finite, the tool offset within [`MAX_LENGTH_M`].
fn check_options(options: &ChainOptions) -> Result<(), ChainError> {
    for (k, v) in options.tool_offset_m.iter().enumerate() {
        let field = format!("tool_offset_m[{k}]");
        finite(&field, *v)?;
        if v.abs() > MAX_LENGTH_M {
            return Err(ValueError::new(
                field,
                hri_config::Problem::Beyond {
                    limit: MAX_LENGTH_M,
                    value: *v,
                },
            )
            .into());
        }
    }
    for (k, v) in options.gravity_m_s2.iter().enumerate() {
        finite(&format!("gravity_m_s2[{k}]"), *v)?;
    }
    for (name, v) in &options.locked_joints {
        finite(&format!("locked_joints.{name}"), *v)?;
    }
    Ok(())
}

/// Links by name, joints by name and each link's parent joint: names unique, every joint
/// between known links, one parent per link.
#[allow(clippy::type_complexity)]
fn links_and_parents(
    robot: &urdf_rs::Robot,
) -> Result<
    (
        HashMap<&str, usize>,
        HashMap<&str, usize>,
        Vec<Option<usize>>,
    ),
    ChainError,
> {
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(&l.name, i).is_some() {
            return Err(ChainError::Duplicate {
                what: "link",
                name: l.name.clone(),
            });
        }
    }
    let mut joint_names: HashMap<&str, usize> = HashMap::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        if joint_names.insert(&joint.name, j).is_some() {
            return Err(ChainError::Duplicate {
                what: "joint",
                name: joint.name.clone(),
            });
        }
        for (role, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
            if !link_index.contains_key(link.as_str()) {
                return Err(ChainError::UnknownLink {
                    joint: joint.name.clone(),
                    role,
                    link: link.clone(),
                });
            }
        }
        let child = link_index[joint.child.link.as_str()];
        if let Some(first) = parent_joint[child] {
            return Err(ChainError::TwoParents {
                link: joint.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
        parent_joint[child] = Some(j);
    }
    Ok((link_index, joint_names, parent_joint))
}

/// The movable, unlocked joints on `path` (root to end) and their kinds; a mimic joint among
/// them is refused.
fn movable_joints(
    robot: &urdf_rs::Robot,
    options: &ChainOptions,
    path: &[usize],
) -> Result<(Vec<usize>, Vec<Motion1>), ChainError> {
    let mut chain_joints = Vec::new();
    let mut chain_kinds = Vec::new();
    for &j in path {
        let joint = &robot.joints[j];
        if let Some(kind) = movable(joint)?
            && !options.locked_joints.contains_key(&joint.name)
        {
            if joint.mimic.is_some() {
                return Err(ChainError::Unsupported {
                    joint: joint.name.clone(),
                    kind: "a mimic joint".to_owned(),
                    advice: "lock it with the joint it follows, or remove it",
                });
            }
            chain_joints.push(j);
            chain_kinds.push(kind);
        }
    }
    Ok((chain_joints, chain_kinds))
}

fn build<const N: usize>(
    robot: &urdf_rs::Robot,
    options: &ChainOptions,
) -> Result<SerialChain<N>, ChainError> {
    let g = graph(robot, options)?;
    if N == 0 || g.chain_joints.len() != N {
        return Err(ChainError::JointCount {
            end_link: options.end_link.clone(),
            expected: N,
            found: g.chain_joints.len(),
            joints: g
                .chain_joints
                .iter()
                .map(|&j| robot.joints[j].name.clone())
                .collect(),
        });
    }
    let (place, chain_parent) = placements(robot, &g, options)?;
    check_locked(robot, &g, options)?;
    // Bodies: inertias folded in, frames kept.
    let mut inertia = [Inertia::ZERO; N];
    let mut frames = Vec::with_capacity(robot.links.len());
    for (l, link) in robot.links.iter().enumerate() {
        let Some((body, at)) = place[l] else {
            // Unreachable from the root: only a cycle leaves a link unplaced.
            return Err(ChainError::Roots { roots: Vec::new() });
        };
        let own = link_inertia(link)?;
        if let (Some(b), Some(i)) = (body, own) {
            inertia[b] += i.act(&at);
        }
        frames.push(LinkFrame {
            name: link.name.clone(),
            body,
            placement: at,
        });
    }
    let bodies = chain_bodies::<N>(robot, &g, options, &inertia, &chain_parent)?;
    let (_, end_at) = place[g.end].unwrap_or((None, Placement::IDENTITY));
    let offset = Vector3::from(options.tool_offset_m);
    Ok(SerialChain::from_parts(ChainParts {
        name: robot.name.clone(),
        bodies,
        frames,
        tool_in_last_body_m: end_at.transform_point(&offset),
        tool_rotation_in_last_body: end_at.rotation,
        tool_frame: options.end_link.clone(),
        tool_offset_m: offset,
        gravity_m_s2: Vector3::from(options.gravity_m_s2),
    })?)
}

/// Where a link is: the body it is fixed to (`None`: the world) and its placement in that
/// body's frame; `None` before it is reached.
pub(crate) type Placed = Option<(Option<usize>, Placement)>;

/// Every link's body and placement in that body's frame, by walking from the root; and each
/// chain joint's parent body with the joint's placement in it.
pub(crate) fn placements(
    robot: &urdf_rs::Robot,
    g: &Graph<'_>,
    options: &ChainOptions,
) -> Result<(Vec<Placed>, Vec<Placed>), ChainError> {
    let body_of_joint: HashMap<usize, usize> = g
        .chain_joints
        .iter()
        .enumerate()
        .map(|(b, &j)| (j, b))
        .collect();
    let mut place: Vec<Placed> = vec![None; robot.links.len()];
    place[g.root] = Some((None, Placement::IDENTITY));
    let mut chain_parent: Vec<Placed> = vec![None; g.chain_joints.len()];
    let mut order: Vec<usize> = vec![g.root];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        children[g.link_index[joint.parent.link.as_str()]].push(j);
    }
    let mut k = 0;
    while k < order.len() {
        let link = order[k];
        k += 1;
        let Some((body, at)) = place[link] else {
            continue;
        };
        for &j in &children[link] {
            let joint = &robot.joints[j];
            let child = g.link_index[joint.child.link.as_str()];
            let kind = movable(joint)?;
            let placed = if let Some(&b) = body_of_joint.get(&j) {
                chain_parent[b] = Some((
                    body,
                    at.compose(&origin("joint", &joint.name, &joint.origin)?),
                ));
                (Some(b), Placement::IDENTITY)
            } else {
                let locked = options.locked_joints.get(&joint.name).copied();
                if kind.is_some() && locked.is_none() {
                    return Err(ChainError::OffChain {
                        joint: joint.name.clone(),
                        link: joint.child.link.clone(),
                        end_link: options.end_link.clone(),
                    });
                }
                (
                    body,
                    at.compose(&rigid_joint(joint, locked, kind.as_ref())?),
                )
            };
            place[child] = Some(placed);
            order.push(child);
        }
    }
    Ok((place, chain_parent))
}

/// Locked positions within their joints' limits.
fn check_locked(
    robot: &urdf_rs::Robot,
    g: &Graph<'_>,
    options: &ChainOptions,
) -> Result<(), ChainError> {
    for (name, &value) in &options.locked_joints {
        let joint = &robot.joints[g.joint_names[name.as_str()]];
        let Some(kind) = movable(joint)? else {
            return Err(ChainError::LockedFixed {
                joint: name.clone(),
            });
        };
        let l = limits(joint, &kind)?;
        if value < l.lower || value > l.upper {
            return Err(ChainError::LockedOutOfRange {
                joint: name.clone(),
                value,
                lower: l.lower,
                upper: l.upper,
            });
        }
        if let Some(m) = &joint.mimic {
            check_mimic(name, value, m, options)?;
        }
    }
    Ok(())
}

/// A locked mimic joint: its leader locked too, at the position the rule gives it.
fn check_mimic(
    name: &str,
    value: f64,
    m: &urdf_rs::Mimic,
    options: &ChainOptions,
) -> Result<(), ChainError> {
    let (multiplier, offset) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
    let problem = match options.locked_joints.get(&m.joint) {
        None => format!(
            "`{}` is not locked, so the rule cannot hold: lock it too (at {})",
            m.joint,
            (value - offset) / multiplier
        ),
        Some(&leader) => {
            let expected = multiplier * leader + offset;
            if (value - expected).abs() <= 1e-9 * expected.abs().max(1.0) {
                return Ok(());
            }
            format!(
                "locked at {value}, the rule gives {expected} for `{}` at {leader}",
                m.joint
            )
        }
    };
    Err(ChainError::MimicRule {
        joint: name.to_owned(),
        leader: m.joint.clone(),
        multiplier,
        offset,
        problem,
    })
}

/// The chain's bodies: each joint (kind, axis, limits), its placement in the previous body and
/// the body's folded inertia, which must have a mass.
fn chain_bodies<const N: usize>(
    robot: &urdf_rs::Robot,
    g: &Graph<'_>,
    options: &ChainOptions,
    inertia: &[Inertia; N],
    chain_parent: &[Placed],
) -> Result<[ChainBody; N], ChainError> {
    let mut bodies = Vec::with_capacity(N);
    for (b, (&j, m)) in g.chain_joints.iter().zip(&g.chain_kinds).enumerate() {
        let joint = &robot.joints[j];
        let axis = unit_axis(joint)?;
        let lim = limits(joint, m)?;
        if !(inertia[b].mass > 0.0) {
            return Err(ChainError::NoInertia {
                link: joint.child.link.clone(),
                joint: joint.name.clone(),
            });
        }
        // A chain joint's parent is the previous body (or the world for the first).
        let (_, parent_placement) = chain_parent[b].unwrap_or((None, Placement::IDENTITY));
        let kind = match m {
            Motion1::Prismatic => JointKind::Prismatic,
            _ => JointKind::Revolute,
        };
        bodies.push(ChainBody {
            joint: ChainJoint {
                name: joint.name.clone(),
                child_link: joint.child.link.clone(),
                kind,
                axis,
                limits: lim,
            },
            parent_placement,
            inertia: inertia[b],
        });
    }
    <[ChainBody; N]>::try_from(bodies).map_err(|_| {
        // It holds exactly the N chain joints counted above.
        ChainError::JointCount {
            end_link: options.end_link.clone(),
            expected: N,
            found: g.chain_joints.len(),
            joints: Vec::new(),
        }
    })
}
