//! One module per top-level subcommand; each exposes its clap `Args` and a `run` function.

pub mod agent;
pub mod dataset;
pub mod demo;
pub mod flaws;
pub mod paper;
pub mod retrain;
pub mod run;
pub mod serve;
pub mod sessions;
pub mod sim;
pub mod sim_serve;
#[cfg(test)]
pub mod test_support;
pub mod train;
pub mod view;
