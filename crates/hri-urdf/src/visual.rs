//! What a description says its links look like, for a viewer (**beyond the paper**; the
//! dynamics never read it): every `<visual>` whose geometry is a primitive — box, cylinder,
//! capsule, sphere — placed in the frame of the chain body it moves with, with its material's
//! colour. Meshes are not read: they are named in [`Visuals::meshes`] so that a viewer can say
//! what it did not draw.
//!
//! URDF's conventions, kept: a box is centred on its origin with edges `size` along the
//! origin's axes; a cylinder and a capsule are centred on it with their axis along its `z`, the
//! capsule's `length` being its cylinder's (the caps add a radius at each end).

use crate::urdf::{ChainError, ChainOptions, Description, MAX_LENGTH_M, graph, origin, placements};
use hri_manipulator::spatial::Placement;

/// A visual primitive's shape (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive {
    /// A box with these edge lengths along its frame's `x`, `y`, `z`.
    Box {
        /// Edge lengths (m).
        size_m: [f64; 3],
    },
    /// A cylinder along its frame's `z`.
    Cylinder {
        /// Radius (m).
        radius_m: f64,
        /// Length (m).
        length_m: f64,
    },
    /// A capsule along its frame's `z`: a cylinder of `length_m` with a half-sphere at each end.
    Capsule {
        /// Radius (m).
        radius_m: f64,
        /// The cylinder's length (m).
        length_m: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius_m: f64,
    },
}

/// One visual primitive of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct VisualShape {
    /// The link it belongs to.
    pub link: String,
    /// The chain body it moves with (an index into the chain's bodies), `None` when it is
    /// fixed to the root link (the base).
    pub body: Option<usize>,
    /// Its frame in that body's frame (in the root link's for `body = None`).
    pub placement: Placement,
    /// Its shape.
    pub shape: Primitive,
    /// Its material's colour (red, green, blue, alpha in [0, 1]), the link's own or the
    /// robot-level material it names; `None` when neither gives one.
    pub rgba: Option<[f64; 4]>,
}

/// A description's visual primitives along a chain, and the links whose meshes were not read.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Visuals {
    /// The primitives, in the description's order of links and visuals.
    pub shapes: Vec<VisualShape>,
    /// The links with a mesh visual (not drawn), each named once.
    pub meshes: Vec<String>,
}

impl Description {
    /// The visual primitives of every link placed along the chain that `options` cuts (the
    /// same graph, frames and locked joints as [`Description::chain`]); a size that is not a
    /// positive finite length within [`MAX_LENGTH_M`], or a colour component outside [0, 1],
    /// is [`ChainError::Visual`] naming the link.
    pub fn visuals(&self, options: &ChainOptions) -> Result<Visuals, ChainError> {
        let robot = &self.robot;
        let g = graph(robot, options)?;
        let (place, _) = placements(robot, &g, options)?;
        let mut out = Visuals::default();
        for (link, placed) in robot.links.iter().zip(&place) {
            // Unreachable from the root: only a cycle leaves a link unplaced (`chain` refuses it).
            let Some((body, at)) = placed else { continue };
            for v in &link.visual {
                let Some(shape) = primitive(&link.name, &v.geometry)? else {
                    if !out.meshes.contains(&link.name) {
                        out.meshes.push(link.name.clone());
                    }
                    continue;
                };
                out.shapes.push(VisualShape {
                    link: link.name.clone(),
                    body: *body,
                    placement: at.compose(&origin("visual of link", &link.name, &v.origin)?),
                    shape,
                    rgba: colour(robot, &link.name, v.material.as_ref())?,
                });
            }
        }
        Ok(out)
    }
}

/// The primitive of a geometry, checked; `None` for a mesh.
fn primitive(link: &str, g: &urdf_rs::Geometry) -> Result<Option<Primitive>, ChainError> {
    use urdf_rs::Geometry as G;
    let len = |field: &'static str, value: f64| {
        if value > 0.0 && value <= MAX_LENGTH_M {
            Ok(value)
        } else {
            Err(ChainError::Visual {
                link: link.to_owned(),
                field,
                value,
                problem: format!("must be a length > 0 and ≤ {MAX_LENGTH_M} m"),
            })
        }
    };
    Ok(Some(match g {
        G::Box { size } => Primitive::Box {
            size_m: [
                len("box size x", size[0])?,
                len("box size y", size[1])?,
                len("box size z", size[2])?,
            ],
        },
        G::Cylinder { radius, length } => Primitive::Cylinder {
            radius_m: len("cylinder radius", *radius)?,
            length_m: len("cylinder length", *length)?,
        },
        G::Capsule { radius, length } => Primitive::Capsule {
            radius_m: len("capsule radius", *radius)?,
            length_m: len("capsule length", *length)?,
        },
        G::Sphere { radius } => Primitive::Sphere {
            radius_m: len("sphere radius", *radius)?,
        },
        G::Mesh { .. } => return Ok(None),
    }))
}

/// A visual's colour: its material's own, else the robot-level material of that name.
fn colour(
    robot: &urdf_rs::Robot,
    link: &str,
    m: Option<&urdf_rs::Material>,
) -> Result<Option<[f64; 4]>, ChainError> {
    let Some(m) = m else { return Ok(None) };
    let rgba = match &m.color {
        Some(c) => Some(*c.rgba),
        None => robot
            .materials
            .iter()
            .find(|r| r.name == m.name)
            .and_then(|r| r.color.as_ref())
            .map(|c| *c.rgba),
    };
    if let Some(c) = rgba
        && let Some(&value) = c.iter().find(|v| !(0.0..=1.0).contains(*v))
    {
        return Err(ChainError::Visual {
            link: link.to_owned(),
            field: "material rgba",
            value,
            problem: "each component must lie in [0, 1]".into(),
        });
    }
    Ok(rgba)
}
