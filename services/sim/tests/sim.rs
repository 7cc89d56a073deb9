//! Integration tests of the simulator: physics against hand-computed values, the examples of
//! `sim-script.md`, collisions, the catch, the referee, determinism and the script format.

// Test code only: a panic is how a helper reports a failed check.
#![allow(clippy::unwrap_used)]

#[path = "sim/attention.rs"]
mod attention;
#[path = "sim/common.rs"]
mod common;
#[path = "sim/determinism.rs"]
mod determinism;
#[path = "sim/penalty.rs"]
mod penalty;
#[path = "sim/physics.rs"]
mod physics;
#[path = "sim/referee.rs"]
mod referee;
#[path = "sim/script.rs"]
mod script;
#[path = "sim/types.rs"]
mod types;
mod vision;
