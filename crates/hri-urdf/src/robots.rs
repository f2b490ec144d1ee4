//! The bundled arms: the Franka Emika Panda (7 joints) and the Universal Robots UR5 (6 joints),
//! from the URDF files in `robots/` (see `robots/README.md` there for their source, version,
//! checksums and licences).

use crate::urdf::{ChainOptions, FromUrdf};
use hri_manipulator::SerialChain;
use std::collections::BTreeMap;

/// The Panda's description as bundled (`robots/panda/panda.urdf`, Apache-2.0).
pub const PANDA_URDF: &str = include_str!("../robots/panda/panda.urdf");
/// The UR5's description as bundled (`robots/ur5/ur5_robot.urdf`, BSD).
pub const UR5_URDF: &str = include_str!("../robots/ur5/ur5_robot.urdf");

/// The Panda's usual start posture (rad): `[0, −π/4, 0, −3π/4, 0, π/2, π/4]`, inside every
/// joint's limits and away from singularities.
pub const PANDA_HOME: [f64; 7] = [
    0.0,
    -std::f64::consts::FRAC_PI_4,
    0.0,
    -3.0 * std::f64::consts::FRAC_PI_4,
    0.0,
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_4,
];

/// A UR5 start posture (rad): shoulder lifted, elbow bent, wrist down,
/// `[0, −π/2, π/2, −π/2, −π/2, 0]`.
pub const UR5_HOME: [f64; 6] = [
    0.0,
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2,
    0.0,
];

/// How [`panda`] cuts the chain: to the hand's tool centre point `panda_hand_tcp` (10.34 cm past
/// the hand's flange), the two fingers locked closed (0 m) and folded into the hand, gravity
/// `−9.81 m/s²` along the base's `z`.
pub fn panda_options() -> ChainOptions {
    let mut options = ChainOptions::to_link("panda_hand_tcp");
    options.locked_joints = BTreeMap::from([
        ("panda_finger_joint1".to_owned(), 0.0),
        ("panda_finger_joint2".to_owned(), 0.0),
    ]);
    options
}

/// The Franka Emika Panda with its hand: 7 revolute joints, 3-D tool point at the hand's centre
/// point ([`panda_options`]), inertias of the bundled description.
pub fn panda() -> SerialChain<7> {
    // The bundled file and options are fixed and a test builds them: this cannot fail.
    SerialChain::from_urdf_str(PANDA_URDF, &panda_options())
        .expect("the bundled Panda description loads")
}

/// How [`ur5`] cuts the chain: to the tool flange `tool0`, gravity `−9.81 m/s²` along the base's
/// `z`.
pub fn ur5_options() -> ChainOptions {
    ChainOptions::to_link("tool0")
}

/// The Universal Robots UR5: 6 revolute joints, 3-D tool point at the flange `tool0`, inertias of
/// the bundled description.
pub fn ur5() -> SerialChain<6> {
    // The bundled file and options are fixed and a test builds them: this cannot fail.
    SerialChain::from_urdf_str(UR5_URDF, &ur5_options()).expect("the bundled UR5 description loads")
}
