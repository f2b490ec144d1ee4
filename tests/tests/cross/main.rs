//! The cross-crate tests, one test binary (one link of the whole workspace instead of one per
//! file): the paper study end to end, both arms' studies, checkpoints, the Lyapunov bounds,
//! configuration errors, hostile values, strict inputs, and the tidy checks of
//! docs/architecture.md. The allocation-counting test is a binary of its own
//! (`tests/tests/no_allocation.rs`): its global allocator must count nothing else.

mod common;

mod api;
mod arm_study;
mod chain_energy;
mod checkpoint;
mod config_errors;
mod hostile_values;
mod lyapunov;
mod lyapunov_panda;
mod own_arm;
mod paper_study;
mod pose_panda;
mod pose_study;
mod replay;
mod sensing;
mod strict_inputs;
mod tidy;
