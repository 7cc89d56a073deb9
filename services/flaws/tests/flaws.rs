//! Flaw detection end to end: scripted streams, scripted agents on the embedded simulator,
//! rescans of sessions in a real store, and the stats totals.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

#[path = "flaws/rescan.rs"]
mod rescan;
#[path = "flaws/sim_collisions.rs"]
mod sim_collisions;
#[path = "flaws/sim_runs.rs"]
mod sim_runs;
#[path = "flaws/stats.rs"]
mod stats;
#[path = "flaws/streams.rs"]
mod streams;
