//! The model: a chain's joints, bodies, frames and tool, immutable once built.

use super::Identity;
use crate::spatial::{CentredInertia, Force, Inertia, Motion, Placement, rotation_about};
use nalgebra::{Matrix3, Vector3};

/// What a joint does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` or `continuous`); position in rad.
    Revolute,
    /// Translation along the axis (URDF `prismatic`); position in m.
    Prismatic,
}

/// A joint's limits as the robot description gives them. Kept on the model for the layers
/// that enforce them; the dynamics algorithms do not read them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position (rad or m); `−∞` for a continuous joint.
    pub lower: f64,
    /// Highest position (rad or m); `+∞` for a continuous joint.
    pub upper: f64,
    /// Largest speed (rad/s or m/s); `+∞` when not given.
    pub velocity: f64,
    /// Largest effort (N·m or N); `+∞` when not given.
    pub effort: f64,
}

/// One joint of a chain: its name in the robot description, kind, axis and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    /// Joint name.
    pub name: String,
    /// Name of the link it moves (whose frame is the body's frame).
    pub child_link: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint's frame.
    pub axis: Vector3<f64>,
    /// Limits.
    pub limits: JointLimits,
}

/// A named link frame: which body carries it and where on that body it sits.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkFrame {
    /// Link name.
    pub name: String,
    /// The body it is fixed to; `None` for a link fixed to the base (the world).
    pub body: Option<usize>,
    /// Its placement in that body's frame (or in the world for `body = None`).
    pub placement: Placement,
}

/// The parts of a chain the algorithms read, per joint, by value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Link {
    pub(crate) kind: JointKind,
    pub(crate) axis: Vector3<f64>,
    /// The joint's frame at zero position, in the parent body's frame (the world for joint 0).
    pub(crate) parent_placement: Placement,
    /// The body's inertia about its frame (everything rigidly attached is folded in).
    pub(crate) inertia: Inertia,
    /// The same inertia about its centre of mass, for the transforms to the world.
    pub(crate) at_com: CentredInertia,
}

impl Link {
    /// A revolute joint about its frame's own z (the usual URDF axis, every joint of the Panda
    /// and the UR arms): the algorithms take columns where a general axis needs products.
    #[inline]
    pub(crate) fn turns_about_own_z(&self) -> bool {
        self.kind == JointKind::Revolute && self.axis == Vector3::z()
    }
}

/// One body of a chain as a description gives it: the joint that moves it, that joint's frame
/// at zero position in the previous body's frame (the world's for the first), and the body's
/// inertia about its frame, with everything rigidly attached folded in.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainBody {
    /// The joint (its axis is normalised by [`SerialChain::from_parts`]).
    pub joint: ChainJoint,
    /// The joint's frame at zero position in the parent body's frame.
    pub parent_placement: Placement,
    /// The body's inertia about its frame.
    pub inertia: Inertia,
}

/// Everything a [`SerialChain`] is made of, for [`SerialChain::from_parts`].
#[derive(Debug, Clone, PartialEq)]
pub struct ChainParts<const N: usize> {
    /// The robot's name.
    pub name: String,
    /// The bodies, base to tip.
    pub bodies: [ChainBody; N],
    /// Every link frame worth naming (FK gives all of them).
    pub frames: Vec<LinkFrame>,
    /// The tool point in the last body's frame (m).
    pub tool_in_last_body_m: Vector3<f64>,
    /// The tool frame's axes in the last body's frame (a rotation): those of the link frame
    /// the tool point is given in, so that the tool's orientation is that link's.
    pub tool_rotation_in_last_body: Matrix3<f64>,
    /// The name of the frame the tool point was given in, and the offset given in it (m), as
    /// the user asked (kept for [`SerialChain::tool`]).
    pub tool_frame: String,
    /// See `tool_frame`.
    pub tool_offset_m: Vector3<f64>,
    /// Gravitational acceleration in the world frame (m/s²).
    pub gravity_m_s2: Vector3<f64>,
}

/// An `N`-joint serial chain with a tool point: joint dynamics of eq. (1) and the kinematics of
/// a 3-D point task. Built by [`SerialChain::from_parts`] (from URDF by `hri-urdf`); immutable.
#[derive(Debug, Clone, PartialEq)]
pub struct SerialChain<const N: usize> {
    pub(crate) name: String,
    pub(crate) links: [Link; N],
    pub(crate) joints: [ChainJoint; N],
    pub(crate) frames: Vec<LinkFrame>,
    /// Tool point in the last body's frame (m).
    pub(crate) tool: Vector3<f64>,
    /// The tool frame's axes in the last body's frame.
    pub(crate) tool_rotation: Matrix3<f64>,
    /// The frame the tool point is given in, and the offset the user asked for.
    pub(crate) tool_frame: String,
    pub(crate) tool_offset: Vector3<f64>,
    /// Gravitational acceleration in the world frame (m/s²).
    pub(crate) gravity: Vector3<f64>,
    pub(crate) singularity_tol: f64,
    /// Which chain a [`ChainData`]'s placements were computed for.
    pub(crate) identity: Identity,
}

pub(super) fn bad(field: String, problem: hri_config::Problem) -> hri_config::ValueError {
    hri_config::ValueError::new(field, problem)
}

pub(super) fn finite3(field: String, v: &Vector3<f64>) -> Result<(), hri_config::ValueError> {
    for (i, x) in v.iter().enumerate() {
        hri_config::finite(&format!("{field}[{i}]"), *x)?;
    }
    Ok(())
}

impl<const N: usize> SerialChain<N> {
    /// A chain from its parts, checked: at least one body; every placement, axis, inertia and
    /// the gravity finite; every axis non-zero (normalised here); every body with a positive
    /// mass. A description's loader names its own elements in its errors before it gets here;
    /// these errors name the part (`bodies[2].inertia.mass`).
    pub fn from_parts(parts: ChainParts<N>) -> Result<Self, hri_config::ValueError> {
        use hri_config::Problem;
        if N == 0 {
            return Err(bad("bodies".into(), Problem::Empty));
        }
        finite3("gravity_m_s2".into(), &parts.gravity_m_s2)?;
        finite3("tool_in_last_body_m".into(), &parts.tool_in_last_body_m)?;
        let r = &parts.tool_rotation_in_last_body;
        let tool_rotation = hri_so3::rotation(
            "tool_rotation_in_last_body",
            std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])),
        )?;
        let mut bodies = parts.bodies;
        for (i, b) in bodies.iter_mut().enumerate() {
            let at = |f: &str| format!("bodies[{i}].{f}");
            finite3(
                at("parent_placement.translation"),
                &b.parent_placement.translation,
            )?;
            for (k, x) in b.parent_placement.rotation.iter().enumerate() {
                hri_config::finite(&format!("{}[{k}]", at("parent_placement.rotation")), *x)?;
            }
            // Normalised at any scale: an axis written [0, 0, 1e200] is the z axis.
            let axis = hri_config::direction(&at("joint.axis"), b.joint.axis.into())?;
            b.joint.axis = Vector3::from(axis);
            hri_config::positive(&at("inertia.mass"), b.inertia.mass)?;
            finite3(at("inertia.first_moment"), &b.inertia.first_moment)?;
            for (k, x) in b.inertia.rotational.iter().enumerate() {
                hri_config::finite(&format!("{}[{k}]", at("inertia.rotational")), *x)?;
            }
        }
        let links = bodies.each_ref().map(|b| Link {
            kind: b.joint.kind,
            axis: b.joint.axis,
            parent_placement: b.parent_placement,
            inertia: b.inertia,
            at_com: CentredInertia::new(&b.inertia),
        });
        Ok(SerialChain {
            name: parts.name,
            links,
            joints: bodies.map(|b| b.joint),
            frames: parts.frames,
            tool: parts.tool_in_last_body_m,
            tool_rotation,
            tool_frame: parts.tool_frame,
            tool_offset: parts.tool_offset_m,
            gravity: parts.gravity_m_s2,
            singularity_tol: crate::DEFAULT_SINGULARITY_TOL,
            identity: Identity::next(),
        })
    }

    /// The robot's name in its description.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The joints, base to tip.
    pub fn joints(&self) -> &[ChainJoint; N] {
        &self.joints
    }

    /// Every link frame of the description (links fixed to the base and links folded into a
    /// body included), in the description's order.
    pub fn frames(&self) -> &[LinkFrame] {
        &self.frames
    }

    /// Index of a link frame by name, for [`Kinematics::frame`](super::Kinematics::frame).
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// The link frame that carries the tool point, and the point's offset in it (m).
    pub fn tool(&self) -> (&str, Vector3<f64>) {
        (&self.tool_frame, self.tool_offset)
    }

    /// Gravitational acceleration in the world frame (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Body `i`'s mass (kg), with everything rigidly attached to it.
    ///
    /// # Panics
    /// If `i >= N`.
    #[track_caller]
    pub fn body_mass(&self, i: usize) -> f64 {
        self.links[i].inertia.mass
    }

    /// The total moving mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.inertia.mass).sum()
    }

    /// The motion subspace of joint `i` in its body's frame.
    #[inline]
    pub(super) fn subspace(&self, i: usize) -> Motion {
        let l = &self.links[i];
        match l.kind {
            JointKind::Revolute => Motion {
                angular: l.axis,
                linear: Vector3::zeros(),
            },
            JointKind::Prismatic => Motion {
                angular: Vector3::zeros(),
                linear: l.axis,
            },
        }
    }

    /// `Sᵢᵀ f`: the joint-space component of a body force.
    #[inline]
    pub(super) fn project(&self, i: usize, f: &Force) -> f64 {
        let l = &self.links[i];
        match l.kind {
            JointKind::Revolute => l.axis.dot(&f.angular),
            JointKind::Prismatic => l.axis.dot(&f.linear),
        }
    }

    /// Joint `i`'s placement in its parent body at position `qi`, given `(sin qi, cos qi)`
    /// (computed for every joint at once by [`Self::fill_local`]; unused by a prismatic joint).
    #[inline]
    pub(super) fn local_placement(&self, i: usize, qi: f64, (s, c): (f64, f64)) -> Placement {
        let l = &self.links[i];
        let p = &l.parent_placement;
        match l.kind {
            // `R_p R_z(q)` by its columns, without the general rotation product.
            JointKind::Revolute if l.turns_about_own_z() => {
                let r = &p.rotation;
                let (c0, c1) = (r.column(0), r.column(1));
                Placement {
                    rotation: Matrix3::from_columns(&[
                        c0 * c + c1 * s,
                        c1 * c - c0 * s,
                        r.column(2).into_owned(),
                    ]),
                    translation: p.translation,
                }
            }
            JointKind::Revolute => Placement {
                rotation: p.rotation * rotation_about(&l.axis, s, c),
                translation: p.translation,
            },
            JointKind::Prismatic => Placement {
                rotation: p.rotation,
                translation: p.translation + p.rotation * (l.axis * qi),
            },
        }
    }

    /// The base's spatial acceleration that stands for gravity (`−g`, linear).
    #[inline]
    pub(super) fn base_acceleration(&self) -> Motion {
        Motion {
            angular: Vector3::zeros(),
            linear: -self.gravity,
        }
    }
}
