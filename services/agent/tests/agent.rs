//! Integration tests of the agent: attributes from captured see messages, localisation under
//! noise, policies, scenarios and placement reproducibility.

mod attributes_from_samples;
mod scenarios;
