//! One module per top-level subcommand; each exposes its clap `Args` and a `run` function.

pub mod dataset;
pub mod sessions;
pub mod sim;
pub mod train;
