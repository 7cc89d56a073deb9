//! Flaw detection end to end: scripted streams, scripted agents on the embedded simulator,
//! and rescans of sessions in a real store.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

#[path = "flaws/rescan.rs"]
mod rescan;
#[path = "flaws/sim_runs.rs"]
mod sim_runs;
#[path = "flaws/streams.rs"]
mod streams;
