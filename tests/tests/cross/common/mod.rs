//! Helpers shared by test files (each test file includes this module).

#![allow(dead_code)]

pub mod bounds;
pub mod probe;
