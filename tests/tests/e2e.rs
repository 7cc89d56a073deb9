//! End-to-end and repository-wide checks: every Rust file documents its purpose, and the pure
//! crates stay pure; evaluation workers as real processes sharing a catalogue.

mod daemon;
mod fuzz;
mod tidy;
mod workers;
