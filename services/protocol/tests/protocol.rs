//! Integration tests of the rcssserver codec: every captured sample parses, the verification
//! scenes give the numbers the reference states, format-then-parse is the identity, and no
//! input makes a parser panic.

// Helpers and strategies are test code too (clippy.toml only exempts `#[test]` bodies).
#![allow(clippy::unwrap_used)]

#[path = "protocol/fullstate.rs"]
mod fullstate;
#[path = "protocol/purity.rs"]
mod purity;
#[path = "protocol/rcg.rs"]
mod rcg;
#[path = "protocol/robustness.rs"]
mod robustness;
#[path = "protocol/roundtrip.rs"]
mod roundtrip;
#[path = "protocol/samples.rs"]
mod samples;
#[path = "protocol/strategies.rs"]
mod strategies;
#[path = "protocol/verify_scene.rs"]
mod verify_scene;

use std::path::PathBuf;

/// Reads a file under `tests/data/` (copied from `shared/reference/samples/`).
pub fn data(rel: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()))
}
