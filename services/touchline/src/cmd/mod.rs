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

use std::path::PathBuf;
use std::sync::OnceLock;

/// `--data-dir` given before the subcommand (`touchline --data-dir DIR sessions list`).
static TOP_DATA_DIR: OnceLock<PathBuf> = OnceLock::new();

/// Records the `--data-dir` given before the subcommand.
pub fn set_top_data_dir(dir: PathBuf) {
    let _ = TOP_DATA_DIR.set(dir);
}

/// The subcommand's own `--data-dir`, else the one given before the subcommand. (Then
/// `$TOUCHLINE_DATA_DIR`, then `./touchline-data`, where the directory is resolved.)
pub fn data_dir_flag(own: Option<PathBuf>) -> Option<PathBuf> {
    own.or_else(|| TOP_DATA_DIR.get().cloned())
}
