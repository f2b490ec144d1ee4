//! A run watched offline (**beyond the paper**): one self-contained HTML file, `replay.html`,
//! that draws the arm moving along its path in 3-D beside a synced 2-D panel of the human's
//! force, the adapted damping `B_r` and the running cost `C`.
//!
//! What it shows, per case of a study (the adaptive run solid, the fixed one as a ghost): the
//! arm's skeleton (capsules between the base, the joints' frames and the tool point) and the
//! robot description's visual primitives on its bodies ([`Solid`]), the tool
//! frame's axes on a pose task, the desired path `x_d`, the reference trajectory `x_m` with the
//! barrier `κ_e` as a translucent tube around it, the tool's path `x`, the human's force (and
//! torque) as arrows at the tool; a time slider, play/pause and speed, camera orbit, pan and
//! zoom; a header with the study's name, its key values and whether each run completed or
//! where it stopped at a fault.
//!
//! The renderer is three.js 0.188.0 (MIT), vendored unmodified in `assets/` with its checksums
//! and inlined, deflated, into every file: nothing is fetched when the file is opened. The
//! frames are the trace's rows (its output interval), at most [`Replay::max_frames`] of them
//! (every k-th row beyond), each channel quantised to 16 bits over its range, differenced and
//! deflated.
//!
//! The crate knows nothing of arms or scenarios: a caller fills a [`Replay`] with what to draw
//! (`hri-api` builds it from a study's runs) and [`Replay::write_html`] writes it.

mod assets;
mod encode;

use serde::Serialize;
use std::io::{self, Write};

/// The default ceiling on the frames of one case (see [`Replay::max_frames`]).
pub const DEFAULT_MAX_FRAMES: usize = 6000;

/// Why a replay could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// A case's signal has another length than its times, or is of the wrong width.
    #[error("replay case `{case}`: signal `{signal}` has {got} values, expected {expected}")]
    Length {
        /// The case.
        case: String,
        /// The signal.
        signal: String,
        /// Its length.
        got: usize,
        /// The case's frame count (or the width asked for).
        expected: usize,
    },
    /// A replay with no case, or a case with no finite frame.
    #[error("replay: {0}")]
    Empty(String),
    /// A value that cannot be drawn (a negative barrier radius, a non-finite scale).
    #[error("replay: `{field}` is {value}: {why}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        why: &'static str,
    },
    /// Writing failed.
    #[error("replay: writing: {0}")]
    Io(#[from] io::Error),
}

/// How a case is drawn beside the others.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Drawn solid.
    Primary,
    /// Drawn as a translucent ghost (the fixed-impedance run beside the adaptive one).
    Ghost,
}

/// Where a run stopped before its final time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stop {
    /// When (s).
    pub t_s: f64,
    /// Why, in words.
    pub message: String,
}

/// One run to draw: its signals at the frame times `t_s`, all of one length. A frame whose
/// values are not all finite (a run that stopped at a fault records NaN there) ends the case:
/// it is drawn up to the frame before and marked stopped.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Case {
    /// The run's name.
    pub name: String,
    /// Solid or ghost (solid by default).
    pub role: Option<Role>,
    /// Where the run stopped at a fault, when it did.
    pub stopped: Option<Stop>,
    /// Frame times (s).
    pub t_s: Vec<f64>,
    /// The arm's skeleton per frame: the base, the joints' frames and the tool point (m,
    /// world), the same number of points in every frame.
    pub skeleton_m: Vec<Vec<[f64; 3]>>,
    /// The tool frame's rotation per frame (row-major), on a pose task.
    pub tool_rotation: Option<Vec<[f64; 9]>>,
    /// The tool point `x` (m).
    pub x_m: Vec<[f64; 3]>,
    /// The desired path `x_d` (m).
    pub x_d_m: Vec<[f64; 3]>,
    /// The reference trajectory `x_m` (m).
    pub x_ref_m: Vec<[f64; 3]>,
    /// The human's force at the tool `f_H` (N).
    pub force_n: Vec<[f64; 3]>,
    /// The human's torque about the tool (N·m), on a pose task.
    pub torque_nm: Option<Vec<[f64; 3]>>,
    /// `B_r` per axis, with each axis's label and unit (the panel's lines).
    pub b_r: Vec<Series>,
    /// The rotational `B_r` per axis on a pose task (a panel row of its own: other units).
    pub b_r_rotational: Vec<Series>,
    /// The running cost `C = ∫‖f_H‖² dt` (N²·s).
    pub cost_n2s: Vec<f64>,
    /// The arm's visual primitives (the robot description's boxes, cylinders, capsules and
    /// spheres), each on a frame of the skeleton.
    pub solids: Vec<Solid>,
    /// Each body's rotation per frame, a unit quaternion `[w, x, y, z]` in the world (body `b`
    /// is the frame at the skeleton's point `b + 1`); needed when a solid is on a body.
    pub body_rotations: Option<Vec<Vec<[f64; 4]>>>,
}

/// A visual primitive's shape (m), URDF's conventions: a box centred on its frame with its
/// edges along the frame's axes, a cylinder and a capsule centred on it along its `z`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Shape {
    /// A box with these edge lengths.
    Box {
        /// Edge lengths along `x`, `y`, `z` (m).
        size_m: [f64; 3],
    },
    /// A cylinder along `z`.
    Cylinder {
        /// Radius (m).
        radius_m: f64,
        /// Length (m).
        length_m: f64,
    },
    /// A capsule along `z`: a cylinder of `length_m` capped by half-spheres.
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

/// A solid drawn with the arm: a shape placed in a frame of the skeleton.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Solid {
    /// The frame it is fixed in: 0 the base (the world), `b + 1` body `b` (at the skeleton's
    /// point `b + 1`, turned by [`Case::body_rotations`]).
    pub frame: usize,
    /// Its origin in that frame (m).
    pub translation_m: [f64; 3],
    /// Its rotation in that frame, a unit quaternion `[w, x, y, z]`.
    pub rotation: [f64; 4],
    /// Its shape.
    pub shape: Shape,
    /// Its colour (red, green, blue, alpha in [0, 1]); the arm's own when `None`.
    pub rgba: Option<[f64; 4]>,
}

/// A named signal of the 2-D panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Its label (`B_r,1`).
    pub label: String,
    /// Its unit.
    pub unit: String,
    /// Its values, one per frame.
    pub values: Vec<f64>,
}

/// What a replay shows: a title, the header's key values, the barrier's radius and the cases.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// The study's name (the page's title).
    pub title: String,
    /// Key values for the header, `(label, value with its unit)`.
    pub header: Vec<(String, String)>,
    /// Whether the task is planar (the camera looks down the z axis).
    pub planar: bool,
    /// The barrier's radius `κ_e` (m) around `x_m`, when the inner loop has one.
    pub kappa_e_m: Option<f64>,
    /// The cases, drawn together.
    pub cases: Vec<Case>,
    /// At most this many frames per case: beyond, every k-th frame (the smallest k that fits),
    /// the last always kept. [`DEFAULT_MAX_FRAMES`] unless set.
    pub max_frames: usize,
}

impl Replay {
    /// A replay titled `title` of `cases`, with no header values and no barrier.
    pub fn new(title: impl Into<String>, planar: bool, cases: Vec<Case>) -> Self {
        Self {
            title: title.into(),
            header: Vec::new(),
            planar,
            kappa_e_m: None,
            cases,
            max_frames: DEFAULT_MAX_FRAMES,
        }
    }

    /// The whole file into `w`. Checks everything before writing anything: on an error `w` has
    /// received nothing.
    pub fn write_html(&self, w: &mut impl Write) -> Result<(), ReplayError> {
        let data = encode::scene(self)?;
        let page = assets::page(&self.title, &data)?;
        w.write_all(page.as_bytes())?;
        Ok(())
    }

    /// The whole file as a string (for a notebook's inline frame).
    pub fn to_html(&self) -> Result<String, ReplayError> {
        let data = encode::scene(self)?;
        assets::page(&self.title, &data)
    }
}

#[cfg(test)]
mod tests;
