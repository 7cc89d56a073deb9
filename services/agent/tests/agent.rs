//! Integration tests of the agent: attributes from captured see messages, localisation under
//! noise, scenarios, policies and reproducibility.

mod attributes_from_samples;
mod localisation;
mod scenarios;
