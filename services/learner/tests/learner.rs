//! Integration tests of touchline-learner: golden comparisons with Weka 3.6.14's PART, rule
//! text import/export, and property tests.
#![allow(clippy::unwrap_used)]

#[path = "learner/fixtures.rs"]
mod fixtures;
#[path = "learner/golden.rs"]
mod golden;
#[path = "learner/props.rs"]
mod props;
#[path = "learner/rules_io.rs"]
mod rules_io;
