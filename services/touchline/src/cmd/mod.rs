//! One module per top-level subcommand; each exposes its clap `Args` and a `run` function.

pub mod agent;
pub mod dataset;
pub mod demo;
pub mod flaws;
pub mod paper;
pub mod rcg;
pub mod retrain;
pub mod run;
pub mod serve;
pub mod sessions;
pub mod sim;
pub mod sim_serve;
pub mod team;
#[cfg(test)]
pub mod test_support;
pub mod train;
pub mod view;
pub mod worker;

use anyhow::Context;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The largest rule-set file the commands read (the paper's biggest rule sets are under
/// 2 MB as JSON): past it the file is not a rule set, and reading on would only fill memory.
pub const MAX_RULES_BYTES: u64 = 64 << 20;
/// The largest ARFF data set `train` reads (the paper's are under 3 MB; a million-instance
/// Table 2 set is about 150 MB).
pub const MAX_ARFF_BYTES: u64 = 1 << 30;

/// Reads the text file `path` (called `what` in errors) of at most `max_bytes`: a longer one
/// (`/dev/zero`, a wrong file) is refused with its name and the limit, after reading only
/// `max_bytes + 1` bytes of it.
pub fn read_capped(path: &Path, max_bytes: u64, what: &str) -> anyhow::Result<String> {
    let file =
        std::fs::File::open(path).with_context(|| format!("reading {what} {}", path.display()))?;
    let mut bytes = Vec::new();
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("reading {what} {}", path.display()))?;
    anyhow::ensure!(
        bytes.len() as u64 <= max_bytes,
        "{what} {} is larger than {} MiB: not a {what} this command reads",
        path.display(),
        max_bytes >> 20
    );
    String::from_utf8(bytes).with_context(|| format!("{what} {} is not UTF-8 text", path.display()))
}

/// Reads and loads the rule file at `path` (Weka's PART text or Touchline's JSON), capped at
/// [`MAX_RULES_BYTES`].
pub fn load_rule_file(path: &str) -> anyhow::Result<touchline_agent::rules::LearnedRules> {
    let text = read_capped(Path::new(path), MAX_RULES_BYTES, "rule set")?;
    touchline_agent::rules::LearnedRules::from_text(&text)
        .with_context(|| format!("loading rule set {path}"))
}

/// `--data-dir` given before the subcommand (`touchline --data-dir DIR sessions list`).
static TOP_DATA_DIR: OnceLock<PathBuf> = OnceLock::new();

/// Records the `--data-dir` given before the subcommand.
pub fn set_top_data_dir(dir: PathBuf) {
    let _ = TOP_DATA_DIR.set(dir);
}

/// `--catalogue` and `--mcap-dir` (global flags: before or after the subcommand).
static STORE_FLAGS: OnceLock<(Option<String>, Option<PathBuf>)> = OnceLock::new();

/// Records `--catalogue` and `--mcap-dir`.
pub fn set_store_flags(catalogue: Option<String>, mcap_dir: Option<PathBuf>) {
    let _ = STORE_FLAGS.set((catalogue, mcap_dir));
}

/// `--catalogue`, else `$TOUCHLINE_CATALOGUE` (unparsed).
pub fn catalogue_flag() -> Option<String> {
    STORE_FLAGS.get().and_then(|(c, _)| c.clone())
}

/// `--mcap-dir`.
pub fn mcap_dir_flag() -> Option<PathBuf> {
    STORE_FLAGS.get().and_then(|(_, m)| m.clone())
}

/// Where the store of `data_dir` lives: `--catalogue` (else `$TOUCHLINE_CATALOGUE`, else the
/// SQLite file in `data_dir`) and `--mcap-dir` (else `$TOUCHLINE_MCAP_DIR`, else
/// `data_dir/mcap`).
pub fn store_location(data_dir: &Path) -> anyhow::Result<touchline_store::StoreLocation> {
    let env = touchline_daemon::ConfigEnv::from_process();
    let catalogue = match catalogue_flag().or(env.catalogue) {
        None => None,
        Some(text) => Some(touchline_store::Catalogue::parse(&text).context("--catalogue")?),
    };
    let mcap_dir = mcap_dir_flag().or(env.mcap_dir);
    Ok(touchline_store::StoreLocation::new(
        data_dir, catalogue, mcap_dir,
    ))
}

/// The subcommand's own `--data-dir`, else the one given before the subcommand. (Then
/// `$TOUCHLINE_DATA_DIR`, then `./touchline-data`, where the directory is resolved.)
pub fn data_dir_flag(own: Option<PathBuf>) -> Option<PathBuf> {
    own.or_else(|| TOP_DATA_DIR.get().cloned())
}
