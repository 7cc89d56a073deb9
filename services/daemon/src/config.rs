//! The daemon's configuration: what `touchline serve` was given ([`ServeArgs`]) and the optional
//! TOML file, validated into a [`Config`] before anything starts.

use crate::cron::{CronError, CronSchedule};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use touchline_app::settings::{InvalidSetting, RetrainConfig};
use touchline_store::{Catalogue, StoreLocation};

/// The address `serve` binds when given none.
pub const DEFAULT_BIND: &str = "127.0.0.1:7878";
/// The data directory when neither `--data-dir` nor [`DATA_DIR_ENV`] names one.
pub const DEFAULT_DATA_DIR: &str = "touchline-data";
/// The environment variable naming the data directory.
pub const DATA_DIR_ENV: &str = "TOUCHLINE_DATA_DIR";
/// The environment variable naming the catalogue (`postgres://…` or a SQLite file): a URL
/// with a password is better kept out of the command line, which other users can read.
pub const CATALOGUE_ENV: &str = "TOUCHLINE_CATALOGUE";
/// The environment variable naming the MCAP folder.
pub const MCAP_DIR_ENV: &str = "TOUCHLINE_MCAP_DIR";

/// Everything that can be wrong with the configuration.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// `--bind` is not `ADDR:PORT`.
    #[error("--bind `{0}`: expected ADDR:PORT, for example 127.0.0.1:7878")]
    BadBind(String),
    /// A non-loopback address without a token.
    #[error(
        "refusing to listen on {0} without an API token: binding to an address other than \
         loopback exposes the write endpoints to the network; pass --token-file FILE (a file \
         holding the token) or bind 127.0.0.1"
    )]
    TokenRequired(SocketAddr),
    /// The token file could not be read.
    #[error("--token-file {path}: {source}")]
    TokenFile {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The token file holds no usable token.
    #[error(
        "--token-file {0}: expected one line holding a token of at least 16 printable characters"
    )]
    BadToken(PathBuf),
    /// The config file could not be read.
    #[error("--config {path}: {source}")]
    ConfigFile {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The config file is not valid TOML for this schema.
    #[error("--config {path}: {message}")]
    ConfigSyntax {
        /// The file.
        path: PathBuf,
        /// What the TOML reader said, with the line.
        message: String,
    },
    /// The nightly schedule does not parse.
    #[error("--config {path}: [schedule] nightly: {source}")]
    Cron {
        /// The file.
        path: PathBuf,
        /// The cron error.
        #[source]
        source: CronError,
    },
    /// A value is out of its range.
    #[error("{field}: {reason}")]
    Invalid {
        /// The setting.
        field: &'static str,
        /// What was expected.
        reason: String,
    },
}

impl From<InvalidSetting> for ConfigError {
    fn from(e: InvalidSetting) -> Self {
        ConfigError::Invalid {
            field: e.field,
            reason: e.reason,
        }
    }
}

/// What `touchline serve` was given on the command line, before validation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ServeArgs {
    /// `--bind ADDR:PORT`.
    pub bind: Option<String>,
    /// `--data-dir DIR`.
    pub data_dir: Option<PathBuf>,
    /// `--token-file FILE`.
    pub token_file: Option<PathBuf>,
    /// `--config FILE`.
    pub config_file: Option<PathBuf>,
    /// `--catalogue URL`.
    pub catalogue: Option<String>,
    /// `--mcap-dir DIR`.
    pub mcap_dir: Option<PathBuf>,
}

/// The environment variables the configuration reads, passed in so that tests need not
/// touch the process environment ([`ConfigEnv::from_process`] reads the real ones).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConfigEnv {
    /// [`DATA_DIR_ENV`].
    pub data_dir: Option<PathBuf>,
    /// [`CATALOGUE_ENV`].
    pub catalogue: Option<String>,
    /// [`MCAP_DIR_ENV`].
    pub mcap_dir: Option<PathBuf>,
}

impl ConfigEnv {
    /// The process's variables (an empty one counts as unset).
    pub fn from_process() -> ConfigEnv {
        let path = |name: &str| {
            std::env::var_os(name)
                .filter(|v| !v.is_empty())
                .map(PathBuf::from)
        };
        ConfigEnv {
            data_dir: path(DATA_DIR_ENV),
            catalogue: std::env::var(CATALOGUE_ENV).ok().filter(|v| !v.is_empty()),
            mcap_dir: path(MCAP_DIR_ENV),
        }
    }
}

/// The API token that write endpoints require (never printed).
#[derive(Clone, PartialEq, Eq)]
pub struct ApiToken(String);

impl ApiToken {
    /// A token from its text (trimmed); `None` when shorter than 16 printable characters.
    pub fn new(text: &str) -> Option<ApiToken> {
        let t = text.trim();
        (t.len() >= 16 && t.chars().all(|c| c.is_ascii_graphic())).then(|| ApiToken(t.into()))
    }

    /// Compares in time independent of where the texts differ.
    pub fn matches(&self, given: &str) -> bool {
        let (a, b) = (self.0.as_bytes(), given.as_bytes());
        let mut diff = a.len() ^ b.len();
        for (i, x) in a.iter().enumerate() {
            diff |= usize::from(x ^ b.get(i).copied().unwrap_or(0));
        }
        diff == 0
    }
}

impl fmt::Debug for ApiToken {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("ApiToken(<redacted>)")
    }
}

/// Human sessions over WebSocket.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HumanConfig {
    /// Cycle length when the client asks for none, ms (rcssserver's 100 ms).
    pub default_cycle_ms: u32,
    /// Shortest cycle a client may ask for, ms.
    pub min_cycle_ms: u32,
    /// Longest cycle a client may ask for, ms (slow play for beginners).
    pub max_cycle_ms: u32,
    /// More client messages than this within one cycle closes the socket (flood).
    pub max_messages_per_cycle: u32,
    /// Largest client message, bytes.
    pub max_message_bytes: usize,
    /// Trials a human session plays before it ends by itself.
    pub max_episodes: u32,
}

impl Default for HumanConfig {
    fn default() -> Self {
        HumanConfig {
            default_cycle_ms: 100,
            min_cycle_ms: 5,
            max_cycle_ms: 2000,
            max_messages_per_cycle: 4,
            max_message_bytes: 1024,
            max_episodes: 1000,
        }
    }
}

/// Persisted jobs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JobsConfig {
    /// A job that crashed the daemon this many times is failed instead of retried.
    pub max_attempts: u32,
    /// How often the worker looks for jobs queued by other processes, ms.
    pub poll_interval_ms: u64,
}

impl Default for JobsConfig {
    fn default() -> Self {
        JobsConfig {
            max_attempts: 3,
            poll_interval_ms: 1000,
        }
    }
}

/// Request limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitsConfig {
    /// Largest request body, bytes.
    pub max_body_bytes: usize,
    /// Most rows one list request returns.
    pub max_page_size: u32,
    /// Most live sessions at once.
    pub max_live_sessions: u32,
    /// Most HTTP connections open at once; past it a new connection is closed on accept.
    pub max_connections: u32,
    /// Seconds a connection may stay silent before it has been answered once (a client that
    /// never finishes its headers is closed after it).
    pub header_timeout_s: u32,
    /// Seconds a connection may stay silent after that (keep-alive, WebSocket).
    pub idle_timeout_s: u32,
}

impl Default for LimitsConfig {
    fn default() -> Self {
        LimitsConfig {
            max_body_bytes: 64 * 1024,
            max_page_size: 500,
            max_live_sessions: 16,
            max_connections: 256,
            header_timeout_s: 15,
            idle_timeout_s: 300,
        }
    }
}

/// The nightly retrain's schedule when the config file names none: 03:00 UTC every day.
pub const DEFAULT_NIGHTLY: &str = "0 3 * * *";

/// The schedule section of the config file (`nightly = "MIN HOUR DOM MON DOW"` in UTC, or
/// `"off"`).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct ScheduleFile {
    nightly: Option<String>,
}

/// The config file (`--config FILE`, TOML); every section is optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct ConfigFile {
    bind: Option<String>,
    data_dir: Option<PathBuf>,
    /// `postgres://…` (a catalogue several machines share) or a SQLite file.
    catalogue: Option<String>,
    /// The MCAP folder (every machine sharing the catalogue mounts it).
    mcap_dir: Option<PathBuf>,
    token_file: Option<PathBuf>,
    schedule: ScheduleFile,
    human: HumanConfig,
    retrain: RetrainConfig,
    jobs: JobsConfig,
    limits: LimitsConfig,
}

/// The validated configuration the daemon runs with.
#[derive(Debug, Clone)]
pub struct Config {
    /// Where to listen.
    pub bind: SocketAddr,
    /// The data directory (the embedded catalogue and MCAP folder unless
    /// [`Config::catalogue`] and [`Config::mcap_dir`] say otherwise; the lock file).
    pub data_dir: PathBuf,
    /// The catalogue; `None` is the embedded SQLite file in the data directory.
    pub catalogue: Option<Catalogue>,
    /// The MCAP folder; `None` is `mcap/` in the data directory.
    pub mcap_dir: Option<PathBuf>,
    /// The token write endpoints require, when set.
    pub token: Option<ApiToken>,
    /// When the nightly retrain runs (UTC); `None` runs it only on demand. `from_args`
    /// defaults it to [`DEFAULT_NIGHTLY`] (`nightly = "off"` turns it off);
    /// `for_data_dir` (tests, embedding) leaves it off.
    pub nightly: Option<CronSchedule>,
    /// Human sessions.
    pub human: HumanConfig,
    /// The retrain job's defaults.
    pub retrain: RetrainConfig,
    /// Jobs.
    pub jobs: JobsConfig,
    /// Limits.
    pub limits: LimitsConfig,
    /// Writes `.rrd` files and streams sessions to rerun viewers; `None` (a daemon built
    /// without the viewer) answers those endpoints with 501. The binary sets it.
    pub viewer: Option<std::sync::Arc<dyn crate::viewing::SessionViewer>>,
}

impl Config {
    /// The defaults for `data_dir`, listening on loopback without a token.
    pub fn for_data_dir(data_dir: impl Into<PathBuf>) -> Config {
        Config {
            bind: SocketAddr::from(([127, 0, 0, 1], 7878)),
            data_dir: data_dir.into(),
            catalogue: None,
            mcap_dir: None,
            token: None,
            nightly: None,
            human: HumanConfig::default(),
            retrain: RetrainConfig::default(),
            jobs: JobsConfig::default(),
            limits: LimitsConfig::default(),
            viewer: None,
        }
    }

    /// Where the store lives: the catalogue and MCAP folder set, or the data directory's.
    pub fn store_location(&self) -> StoreLocation {
        StoreLocation::new(
            &self.data_dir,
            self.catalogue.clone(),
            self.mcap_dir.clone(),
        )
    }

    /// Validates the command line (over the config file, over the defaults). `env_data_dir`
    /// is the value of [`DATA_DIR_ENV`], passed in so that tests need not touch the process
    /// environment.
    pub fn from_args(
        args: &ServeArgs,
        env_data_dir: Option<PathBuf>,
    ) -> Result<Config, ConfigError> {
        let env = ConfigEnv {
            data_dir: env_data_dir,
            ..ConfigEnv::default()
        };
        Config::from_args_and_env(args, &env)
    }

    /// Validates the command line, over the environment, over the config file, over the
    /// defaults.
    pub fn from_args_and_env(args: &ServeArgs, env: &ConfigEnv) -> Result<Config, ConfigError> {
        let env_data_dir = env.data_dir.clone();
        let file = match &args.config_file {
            None => ConfigFile::default(),
            Some(path) => read_config_file(path)?,
        };
        // On unless the file says `nightly = "off"`: nightly retrain-and-evaluate is one of the
        // daemon's jobs, and a daemon nobody configured should do it.
        let nightly = match file.schedule.nightly.as_deref().map(str::trim) {
            Some("off") => None,
            None => {
                Some(
                    CronSchedule::parse(DEFAULT_NIGHTLY).map_err(|source| ConfigError::Cron {
                        path: PathBuf::from("(the default)"),
                        source,
                    })?,
                )
            }
            Some(expr) => Some(
                CronSchedule::parse(expr).map_err(|source| ConfigError::Cron {
                    path: args.config_file.clone().unwrap_or_default(),
                    source,
                })?,
            ),
        };
        let bind_text = args
            .bind
            .clone()
            .or(file.bind.clone())
            .unwrap_or_else(|| DEFAULT_BIND.to_string());
        let bind: SocketAddr = bind_text
            .parse()
            .map_err(|_| ConfigError::BadBind(bind_text.clone()))?;
        let data_dir = args
            .data_dir
            .clone()
            .or(env_data_dir.filter(|p| !p.as_os_str().is_empty()))
            .or(file.data_dir.clone())
            .unwrap_or_else(|| PathBuf::from(DEFAULT_DATA_DIR));
        let catalogue = match args
            .catalogue
            .as_ref()
            .or(env.catalogue.as_ref())
            .or(file.catalogue.as_ref())
        {
            None => None,
            Some(text) => Some(Catalogue::parse(text).map_err(|e| ConfigError::Invalid {
                field: "catalogue",
                // The store's message names the catalogue itself; said once here.
                reason: match e {
                    touchline_store::StoreError::BadCatalogue { value, reason } => {
                        format!("`{value}`: {reason}")
                    }
                    other => other.to_string(),
                },
            })?),
        };
        let mcap_dir = args
            .mcap_dir
            .clone()
            .or(env.mcap_dir.clone())
            .or(file.mcap_dir.clone())
            .filter(|p| !p.as_os_str().is_empty());
        let token = match args.token_file.as_ref().or(file.token_file.as_ref()) {
            None => None,
            Some(path) => Some(read_token(path)?),
        };
        if token.is_none() && !bind.ip().is_loopback() {
            return Err(ConfigError::TokenRequired(bind));
        }
        let config = Config {
            bind,
            data_dir,
            catalogue,
            mcap_dir,
            token,
            nightly,
            human: file.human,
            retrain: file.retrain,
            jobs: file.jobs,
            limits: file.limits,
            viewer: None,
        };
        config.validate()?;
        Ok(config)
    }

    /// Checks the ranges of every setting.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let h = &self.human;
        if h.min_cycle_ms == 0
            || h.min_cycle_ms > h.default_cycle_ms
            || h.default_cycle_ms > h.max_cycle_ms
        {
            return Err(ConfigError::Invalid {
                field: "[human] cycle lengths",
                reason: format!(
                    "expected 0 < min_cycle_ms <= default_cycle_ms <= max_cycle_ms, got {} <= {} <= {}",
                    h.min_cycle_ms, h.default_cycle_ms, h.max_cycle_ms
                ),
            });
        }
        if h.max_messages_per_cycle == 0 || h.max_message_bytes < 64 {
            return Err(ConfigError::Invalid {
                field: "[human] max_messages_per_cycle / max_message_bytes",
                reason: "expected at least 1 message per cycle and 64 bytes per message".into(),
            });
        }
        self.retrain.validate()?;
        if self.limits.max_body_bytes < 1024 || self.limits.max_page_size == 0 {
            return Err(ConfigError::Invalid {
                field: "[limits]",
                reason: "expected max_body_bytes >= 1024 and max_page_size >= 1".into(),
            });
        }
        let l = &self.limits;
        if !(1..=65_536).contains(&l.max_connections)
            || !(1..=3_600).contains(&l.header_timeout_s)
            || !(1..=86_400).contains(&l.idle_timeout_s)
        {
            return Err(ConfigError::Invalid {
                field: "[limits]",
                reason: format!(
                    "expected max_connections 1..=65536, header_timeout_s 1..=3600 and \
                     idle_timeout_s 1..=86400, got {}, {} and {}",
                    l.max_connections, l.header_timeout_s, l.idle_timeout_s
                ),
            });
        }
        Ok(())
    }
}

fn read_token(path: &Path) -> Result<ApiToken, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::TokenFile {
        path: path.to_path_buf(),
        source,
    })?;
    ApiToken::new(&text).ok_or_else(|| ConfigError::BadToken(path.to_path_buf()))
}

fn read_config_file(path: &Path) -> Result<ConfigFile, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::ConfigFile {
        path: path.to_path_buf(),
        source,
    })?;
    parse_config_text(path, &text)
}

fn parse_config_text(path: &Path, text: &str) -> Result<ConfigFile, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError::ConfigSyntax {
        path: path.to_path_buf(),
        message: e.to_string().trim_end().replace('\n', " "),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_app::settings::SessionKindName;

    fn args(bind: &str) -> ServeArgs {
        ServeArgs {
            bind: Some(bind.into()),
            ..ServeArgs::default()
        }
    }

    #[test]
    fn defaults_and_token_rule() {
        let c = Config::from_args(&ServeArgs::default(), None).unwrap();
        assert_eq!(c.bind.to_string(), "127.0.0.1:7878");
        assert_eq!(c.data_dir, PathBuf::from("touchline-data"));
        let c = Config::from_args(&ServeArgs::default(), Some("/tmp/x".into())).unwrap();
        assert_eq!(c.data_dir, PathBuf::from("/tmp/x"));
        let err = Config::from_args(&args("0.0.0.0:7878"), None).unwrap_err();
        assert!(err
            .to_string()
            .starts_with("refusing to listen on 0.0.0.0:7878 without an API token"));
        assert_eq!(
            Config::from_args(&args("localhost"), None)
                .unwrap_err()
                .to_string(),
            "--bind `localhost`: expected ADDR:PORT, for example 127.0.0.1:7878"
        );
        assert!(Config::from_args(&args("[::1]:9000"), None).is_ok());
    }

    #[test]
    fn the_nightly_retrain_is_on_at_three_unless_the_file_says_off() {
        let c = Config::from_args(&ServeArgs::default(), None).unwrap();
        assert_eq!(
            c.nightly.map(|n| n.to_string()).as_deref(),
            Some("0 3 * * *")
        );
        let dir = tempfile::tempdir().unwrap();
        let with = |text: &str| {
            let path = dir.path().join("c.toml");
            std::fs::write(&path, text).unwrap();
            let args = ServeArgs {
                config_file: Some(path),
                ..ServeArgs::default()
            };
            Config::from_args(&args, None).map(|c| c.nightly.map(|n| n.to_string()))
        };
        assert_eq!(with("[schedule]\nnightly = \"off\"\n").unwrap(), None);
        assert_eq!(
            with("[schedule]\nnightly = \"30 1 * * 1\"\n")
                .unwrap()
                .as_deref(),
            Some("30 1 * * 1")
        );
        assert_eq!(with("").unwrap().as_deref(), Some("0 3 * * *"));
        assert!(Config::for_data_dir("d").nightly.is_none());
    }

    #[test]
    fn catalogue_and_mcap_dir_take_the_flag_over_the_env_over_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.toml");
        std::fs::write(
            &path,
            "data_dir = \"/srv/d\"\ncatalogue = \"postgres://file:pw@db/t\"\nmcap_dir = \"/mnt/mcap\"\n",
        )
        .unwrap();
        let file_only = ServeArgs {
            config_file: Some(path.clone()),
            ..ServeArgs::default()
        };
        let c = Config::from_args(&file_only, None).unwrap();
        assert_eq!(
            c.catalogue,
            Some(Catalogue::Postgres("postgres://file:pw@db/t".into()))
        );
        assert_eq!(c.mcap_dir, Some(PathBuf::from("/mnt/mcap")));
        let location = c.store_location();
        assert_eq!(location.mcap_dir, PathBuf::from("/mnt/mcap"));
        assert_eq!(location.data_dir, PathBuf::from("/srv/d"));
        let env = ConfigEnv {
            catalogue: Some("postgres://env@db/t".into()),
            mcap_dir: Some("/env/mcap".into()),
            ..ConfigEnv::default()
        };
        let c = Config::from_args_and_env(&file_only, &env).unwrap();
        assert_eq!(
            c.catalogue,
            Some(Catalogue::Postgres("postgres://env@db/t".into()))
        );
        assert_eq!(c.mcap_dir, Some(PathBuf::from("/env/mcap")));
        let flags = ServeArgs {
            catalogue: Some("sqlite:/x/cat.sqlite".into()),
            mcap_dir: Some("/flag/mcap".into()),
            ..file_only.clone()
        };
        let c = Config::from_args_and_env(&flags, &env).unwrap();
        assert_eq!(c.catalogue, Some(Catalogue::Sqlite("/x/cat.sqlite".into())));
        assert_eq!(c.mcap_dir, Some(PathBuf::from("/flag/mcap")));
        // The defaults: the embedded catalogue and MCAP folder of the data directory.
        let c = Config::from_args(&ServeArgs::default(), Some("/tmp/x".into())).unwrap();
        assert_eq!((c.catalogue.clone(), c.mcap_dir.clone()), (None, None));
        assert_eq!(c.store_location(), StoreLocation::in_data_dir("/tmp/x"));
        // A catalogue the store cannot open is refused by name, its password not shown.
        let bad = ServeArgs {
            catalogue: Some("mysql://me:secret@db/t".into()),
            ..ServeArgs::default()
        };
        let err = Config::from_args(&bad, None).unwrap_err().to_string();
        assert!(
            err.starts_with("catalogue: `mysql://me:***@db/t`: unknown kind"),
            "{err}"
        );
        assert!(!err.contains("secret"), "{err}");
    }

    #[test]
    fn seeds_that_would_wrap_are_refused() {
        let mut c = RetrainConfig::default();
        c.evaluation.first_seed = u64::MAX - 3;
        let err = c.validate().unwrap_err().to_string();
        assert!(err.contains("retrain.evaluation.first_seed"), "{err}");
        assert!(err.contains("wrap"), "{err}");
        c.evaluation.first_seed = u64::MAX - 50;
        assert!(c.validate().is_ok());
    }

    #[test]
    fn token_compare() {
        let t = ApiToken::new("0123456789abcdef\n").unwrap();
        assert!(t.matches("0123456789abcdef"));
        assert!(!t.matches("0123456789abcdeX"));
        assert!(!t.matches("0123456789abcdef0"));
        assert!(ApiToken::new("short").is_none());
        assert_eq!(format!("{t:?}"), "ApiToken(<redacted>)");
    }

    #[test]
    fn config_file_sections() {
        let file = parse_config_text(
            Path::new("c.toml"),
            "[schedule]\nnightly = \"0 3 * * *\"\n[retrain]\nsession_kind = \"synthetic\"\n[retrain.evaluation]\nmatches = 4\n",
        )
        .unwrap();
        assert_eq!(file.schedule.nightly.as_deref(), Some("0 3 * * *"));
        assert_eq!(file.retrain.session_kind, SessionKindName::Synthetic);
        assert_eq!(file.retrain.evaluation.matches, 4);
        assert_eq!(file.retrain.evaluation.trials, 50);
        let err =
            parse_config_text(Path::new("c.toml"), "[retrain]\nsesion_kind = 1\n").unwrap_err();
        assert!(
            err.to_string().contains("unknown field `sesion_kind`"),
            "{err}"
        );
    }
}
