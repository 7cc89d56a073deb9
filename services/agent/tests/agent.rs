//! Integration tests of the agent: attributes from captured see messages, localisation under
//! noise, scenarios, the rule-set policy and reproducibility.

// Test code: fixtures and helpers may unwrap (the workspace denies it outside tests).
#![allow(clippy::unwrap_used)]

mod attributes_from_samples;
mod localisation;
mod rule_policy;
mod scenarios;
