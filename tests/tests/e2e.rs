//! End-to-end and repository-wide checks: every Rust file documents its purpose, and the pure
//! crates stay pure.

mod daemon;
mod fuzz;
mod tidy;
