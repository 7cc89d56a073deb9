//! Touchline's embedded 2D soccer simulator, faithful to rcssserver 19: pure, no I/O, no clock.
//!
//! The crate is a set of pure functions over plain data: the same seed and the same commands
//! give the same trajectory bit for bit.

pub mod rng;
