//! The serial-chain tests in one binary (one link step for all of them): the algorithms' own
//! identities and the two-link arm (`chain`), Pinocchio's values (`pinocchio`), the redundant
//! arm's map and the IK (`operational`), and the loader's errors (`urdf_errors`).

mod chain;
mod operational;
mod pinocchio;
mod pose;
mod urdf_errors;
