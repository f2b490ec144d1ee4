//! Serial arms from URDF robot descriptions, for `hri-manipulator`'s [`SerialChain`]: the
//! loader ([`FromUrdf::from_urdf_str`], [`FromUrdf::from_urdf_file`], [`ChainOptions`], every
//! bad model a named [`ChainError`]) and two bundled arms with their real inertial parameters,
//! the Franka Emika Panda ([`panda`]) and the Universal Robots UR5 ([`ur5`]).
//!
//! Beside the chain, what the description says its links look like: the visual primitives
//! along the chain ([`Description::visuals`]), for a viewer.
//!
//! The plant's dynamics live in `hri-manipulator`; this crate is the description format (and
//! its XML parser, `urdf-rs`), apart so that a build that needs only the planar arm does not
//! compile it.
//!
//! # Example
//!
//! The bundled Panda's joint-space inertia and gravity torques at its home posture, by CRBA and
//! RNEA on a reused scratch:
//!
//! ```
//! use hri_manipulator::ChainData;
//! use hri_urdf::PANDA_HOME;
//! use nalgebra::SVector;
//!
//! let panda = hri_urdf::panda();
//! let mut data = ChainData::new();
//! let q = SVector::<f64, 7>::from(PANDA_HOME);
//! let m = panda.crba(&mut data, &q);
//! let g = panda.gravity_torque(&mut data, &q);
//! println!("M(q) (kg·m²) ={m:.4}G(q) (N·m) ={g:.4}");
//! assert!(m.symmetric_eigenvalues().min() > 0.0);
//! assert!(g[0].abs() < 1e-12); // joint 1 turns about the vertical: gravity does no work on it
//! let x = panda.forward_kinematics(&mut data, &q).tool_position();
//! assert!(x[2] > 0.3); // the hand is above the base
//! ```
//!
//! Any other serial-chain URDF with inertias loads the same way:
//!
//! ```
//! use hri_manipulator::SerialChain;
//! use hri_urdf::{ChainOptions, FromUrdf};
//!
//! let ur5 = SerialChain::<6>::from_urdf_str(hri_urdf::UR5_URDF, &ChainOptions::to_link("tool0"))?;
//! assert_eq!(ur5.joints()[0].name, "shoulder_pan_joint");
//! # Ok::<(), hri_urdf::ChainError>(())
//! ```

mod numbers;
mod robots;
mod urdf;
mod visual;

pub use hri_manipulator::SerialChain;
pub use numbers::NumberError;
pub use robots::{
    PANDA_HOME, PANDA_URDF, UR5_HOME, UR5_URDF, panda, panda_options, ur5, ur5_options,
};
pub use urdf::{
    ChainError, ChainOptions, Description, FromUrdf, MAX_INERTIA_KG_M2, MAX_LENGTH_M, MAX_MASS_KG,
    MIN_MASS_KG, read_text,
};
pub use visual::{Primitive, VisualShape, Visuals};
