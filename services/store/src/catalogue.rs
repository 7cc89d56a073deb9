//! The catalogue (sqlx's Any driver over SQLite in WAL mode or PostgreSQL): opening and
//! migrating it, session rows and queries.

use crate::location::{Backend, Catalogue, Sql, StoreLocation};
use crate::schema::{ControlledPlayer, Outcome, ServerInfo, ServerMode, SessionKind, Side};
use crate::{time, RuleSetVersion, SessionId, StoreError};
use serde::Serialize;
use sqlx::any::AnyPoolOptions;
use sqlx::AnyPool;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr as _;

/// Name of the catalogue file inside the data directory.
pub const CATALOGUE_FILE: &str = "touchline.sqlite";
/// Name of the folder of MCAP files inside the data directory.
pub const MCAP_DIR: &str = "mcap";

/// Where a session is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SessionStatus {
    /// A recorder is writing it now.
    Recording,
    /// Finished normally; its file is final and never rewritten.
    Complete,
    /// Its writer died; the file reads up to the last flushed chunk until repaired.
    Interrupted,
    /// Deleted by the operator; the row stays, the file may have been purged.
    Deleted,
}

impl SessionStatus {
    /// The stored name.
    pub fn as_str(self) -> &'static str {
        match self {
            SessionStatus::Recording => "recording",
            SessionStatus::Complete => "complete",
            SessionStatus::Interrupted => "interrupted",
            SessionStatus::Deleted => "deleted",
        }
    }

    /// Parses a stored or command-line name.
    pub fn parse(text: &str) -> Result<SessionStatus, StoreError> {
        match text {
            "recording" => Ok(SessionStatus::Recording),
            "complete" => Ok(SessionStatus::Complete),
            "interrupted" => Ok(SessionStatus::Interrupted),
            "deleted" => Ok(SessionStatus::Deleted),
            _ => Err(StoreError::BadName {
                what: "session status",
                value: text.to_string(),
                expected: "recording, complete, interrupted, deleted",
            }),
        }
    }
}

impl fmt::Display for SessionStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What the caller says about a session it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionMeta {
    /// Who plays.
    pub kind: SessionKind,
    /// Scenario name.
    pub scenario: String,
    /// Seed of every random source.
    pub seed: u64,
    /// Name of the controlling policy.
    pub policy: Option<String>,
    /// Rule set the agent uses.
    pub rule_set_version: Option<RuleSetVersion>,
    /// The server.
    pub server: ServerInfo,
    /// The controlled player.
    pub controlled: ControlledPlayer,
    /// Free-form tags (no control characters).
    pub tags: Vec<String>,
}

impl SessionMeta {
    /// A session on the embedded simulator (protocol 19), controlling left player 1, no tags.
    pub fn new(kind: SessionKind, scenario: impl Into<String>, seed: u64) -> SessionMeta {
        SessionMeta {
            kind,
            scenario: scenario.into(),
            seed,
            policy: None,
            rule_set_version: None,
            server: ServerInfo {
                mode: ServerMode::Embedded,
                address: None,
                protocol_version: 19,
            },
            controlled: ControlledPlayer {
                side: Side::Left,
                unum: 1,
            },
            tags: Vec::new(),
        }
    }
}

/// One session as the catalogue holds it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SessionRow {
    /// Catalogue id.
    pub id: SessionId,
    /// Who played.
    pub kind: SessionKind,
    /// Scenario name.
    pub scenario: String,
    /// Seed.
    pub seed: u64,
    /// Controlling policy.
    pub policy: Option<String>,
    /// Rule set used.
    pub rule_set_version: Option<RuleSetVersion>,
    /// Server.
    pub server: ServerInfo,
    /// Controlled player.
    pub controlled: ControlledPlayer,
    /// Wall-clock start, Unix ms.
    pub started_at_ms: i64,
    /// Wall-clock end, Unix ms (finish, or when found interrupted).
    pub ended_at_ms: Option<i64>,
    /// Cycles recorded (for interrupted sessions: cycles readable from the file).
    pub cycles: u64,
    /// How it ended.
    pub result: Option<Outcome>,
    /// Goals for over all episodes.
    pub goals_for: u32,
    /// Goals against over all episodes.
    pub goals_against: u32,
    /// Life-cycle status.
    pub status: SessionStatus,
    /// The MCAP file (absolute when the data directory was given absolute).
    pub mcap_path: PathBuf,
    /// Size of the MCAP file when last known, bytes.
    pub mcap_size_bytes: u64,
    /// When `sessions repair` last rewrote the file.
    pub repaired_at_ms: Option<i64>,
    /// Whether `delete --purge` removed the file.
    pub purged: bool,
    /// Tags, sorted.
    pub tags: Vec<String>,
}

/// One episode (trial) of a session.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct EpisodeRow {
    /// Its session.
    pub session_id: SessionId,
    /// 0-based index within the session.
    pub index: u32,
    /// First server cycle.
    pub first_cycle: u32,
    /// Last server cycle.
    pub last_cycle: u32,
    /// How it ended.
    pub outcome: Outcome,
    /// Goals for.
    pub goals_for: u32,
    /// Goals against.
    pub goals_against: u32,
}

/// Which sessions a query selects; every field narrows the selection.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SessionFilter {
    /// Only this kind.
    pub kind: Option<SessionKind>,
    /// Only this scenario.
    pub scenario: Option<String>,
    /// Only this status; `None` selects every status but `deleted`.
    pub status: Option<SessionStatus>,
    /// Started at or after this time, Unix ms.
    pub since_ms: Option<i64>,
    /// Started before this time, Unix ms.
    pub until_ms: Option<i64>,
    /// Only sessions with every one of these tags.
    pub tags: Vec<String>,
    /// At most this many rows.
    pub limit: Option<u32>,
    /// Skip this many rows first (paging).
    pub offset: Option<u32>,
}

/// Options of [`Store::delete_session`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DeleteOptions {
    /// Remove the MCAP file too (the row stays, marked purged).
    pub purge: bool,
}

#[derive(sqlx::FromRow)]
struct RawSession {
    id: i64,
    kind: String,
    scenario: String,
    seed: i64,
    policy: Option<String>,
    rule_set_version: Option<i64>,
    server_mode: String,
    server_address: Option<String>,
    protocol_version: i64,
    controlled_side: String,
    controlled_unum: i64,
    started_at_ms: i64,
    ended_at_ms: Option<i64>,
    cycles: i64,
    result: Option<String>,
    goals_for: i64,
    goals_against: i64,
    status: String,
    mcap_path: String,
    mcap_size_bytes: i64,
    repaired_at_ms: Option<i64>,
    purged: i64,
    tags: Option<String>,
}

const SESSION_COLUMNS: &str = "s.id, s.kind, s.scenario, s.seed, s.policy, s.rule_set_version, \
     s.server_mode, s.server_address, s.protocol_version, s.controlled_side, s.controlled_unum, \
     s.started_at_ms, s.ended_at_ms, s.cycles, s.result, s.goals_for, s.goals_against, s.status, \
     s.mcap_path, s.mcap_size_bytes, s.repaired_at_ms, s.purged";

/// The tags column: one string of a session's tags joined by [`TAG_SEPARATOR`] (SQLite's
/// `group_concat` is PostgreSQL's `string_agg`; the reader sorts them either way).
const SQLITE_TAGS: &str = "(SELECT group_concat(t.tag, char(31)) FROM (SELECT tag FROM \
     session_tags WHERE session_id = s.id ORDER BY tag) t) AS tags";
const POSTGRES_TAGS: &str =
    "(SELECT string_agg(t.tag, chr(31) ORDER BY t.tag) FROM session_tags t \
     WHERE t.session_id = s.id) AS tags";

/// Separator of tags inside one `group_concat` value; tags may not contain it.
const TAG_SEPARATOR: char = '\u{1f}';

fn to_u32(id: SessionId, column: &'static str, value: i64) -> Result<u32, StoreError> {
    u32::try_from(value).map_err(|_| StoreError::BadRow {
        id,
        column,
        value: value.to_string(),
        expected: "a non-negative 32-bit integer",
    })
}

fn to_u64(id: SessionId, column: &'static str, value: i64) -> Result<u64, StoreError> {
    u64::try_from(value).map_err(|_| StoreError::BadRow {
        id,
        column,
        value: value.to_string(),
        expected: "a non-negative integer",
    })
}

impl RawSession {
    fn into_row(self, store: &Store) -> Result<SessionRow, StoreError> {
        let id = SessionId(self.id);
        let bad = |column: &'static str, value: &str, expected: &'static str| StoreError::BadRow {
            id,
            column,
            value: value.to_string(),
            expected,
        };
        let kind = SessionKind::parse(&self.kind)
            .map_err(|_| bad("kind", &self.kind, "human, agent or synthetic"))?;
        let status = SessionStatus::parse(&self.status)
            .map_err(|_| bad("status", &self.status, "a session status"))?;
        let mode = match self.server_mode.as_str() {
            "embedded" => ServerMode::Embedded,
            "external" => ServerMode::External,
            other => return Err(bad("server_mode", other, "embedded or external")),
        };
        let side = match self.controlled_side.as_str() {
            "l" => Side::Left,
            "r" => Side::Right,
            other => return Err(bad("controlled_side", other, "l or r")),
        };
        let result = match self.result.as_deref() {
            None => None,
            Some(text) => {
                Some(Outcome::parse(text).ok_or_else(|| bad("result", text, "an outcome"))?)
            }
        };
        let unum = u8::try_from(self.controlled_unum).map_err(|_| {
            bad(
                "controlled_unum",
                &self.controlled_unum.to_string(),
                "1 to 11",
            )
        })?;
        let rule_set_version = match self.rule_set_version {
            None => None,
            Some(v) => Some(RuleSetVersion(to_u32(id, "rule_set_version", v)?)),
        };
        let mut tags: Vec<String> = match &self.tags {
            None => Vec::new(),
            Some(joined) => joined.split(TAG_SEPARATOR).map(str::to_string).collect(),
        };
        tags.sort();
        Ok(SessionRow {
            id,
            kind,
            scenario: self.scenario,
            // Seeds are stored bit for bit: u64 -> i64 -> u64 is the identity.
            seed: self.seed as u64,
            policy: self.policy,
            rule_set_version,
            server: ServerInfo {
                mode,
                address: self.server_address,
                protocol_version: to_u32(id, "protocol_version", self.protocol_version)?,
            },
            controlled: ControlledPlayer { side, unum },
            started_at_ms: self.started_at_ms,
            ended_at_ms: self.ended_at_ms,
            cycles: to_u64(id, "cycles", self.cycles)?,
            result,
            goals_for: to_u32(id, "goals_for", self.goals_for)?,
            goals_against: to_u32(id, "goals_against", self.goals_against)?,
            status,
            mcap_path: store.resolve_mcap(&self.mcap_path),
            mcap_size_bytes: to_u64(id, "mcap_size_bytes", self.mcap_size_bytes)?,
            repaired_at_ms: self.repaired_at_ms,
            purged: self.purged != 0,
            tags,
        })
    }
}

#[derive(sqlx::FromRow)]
struct RawEpisode {
    session_id: i64,
    episode_index: i64,
    first_cycle: i64,
    last_cycle: i64,
    result: String,
    goals_for: i64,
    goals_against: i64,
}

/// Creates and removes a file in the MCAP folder: recordings need it writable.
fn probe_mcap_dir(mcap_dir: &Path) -> Result<(), StoreError> {
    let probe = mcap_dir.join(".write-probe");
    std::fs::write(&probe, b"")
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(|e| StoreError::NotWritable {
            path: mcap_dir.to_path_buf(),
            reason: format!("cannot create a file in it: {e}"),
        })
}

/// A catalogue opened read-only (a read-only SQLite file or folder, a PostgreSQL hot standby
/// or a role without write rights) answers reads and fails every write: a write that changes
/// nothing finds out.
async fn probe_catalogue(
    pool: &AnyPool,
    backend: Backend,
    catalogue: &str,
) -> Result<(), StoreError> {
    let not_writable = |e: sqlx::Error| StoreError::NotWritable {
        path: PathBuf::from(catalogue),
        reason: e.to_string(),
    };
    match backend {
        Backend::Sqlite => {
            // Rewriting the schema version it already has.
            let version: i64 = sqlx::query_scalar("PRAGMA user_version")
                .fetch_one(pool)
                .await
                .map_err(|source| StoreError::Database {
                    catalogue: catalogue.to_string(),
                    source,
                })?;
            sqlx::query(&format!("PRAGMA user_version = {version}"))
                .execute(pool)
                .await
                .map_err(not_writable)?;
        }
        Backend::Postgres => {
            // An update of no row still needs a writable transaction and the right to write.
            sqlx::query("UPDATE _sqlx_migrations SET version = version WHERE version < 0")
                .execute(pool)
                .await
                .map_err(not_writable)?;
        }
    }
    Ok(())
}

/// The SQLite migrations (`migrations/`) and their PostgreSQL twins (`migrations/postgres/`).
static SQLITE_MIGRATIONS: sqlx::migrate::Migrator = sqlx::migrate!("../../migrations");
static POSTGRES_MIGRATIONS: sqlx::migrate::Migrator = sqlx::migrate!("../../migrations/postgres");

/// A SQLite file as an sqlx URL (`mode=rwc`: created when missing); `%`, `?` and `#` in the
/// path are percent-encoded so that they stay part of it.
fn sqlite_url(path: &Path) -> String {
    let path = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut url = String::from("sqlite://");
    for c in path.to_string_lossy().chars() {
        match c {
            '%' => url.push_str("%25"),
            '?' => url.push_str("%3F"),
            '#' => url.push_str("%23"),
            c => url.push(c),
        }
    }
    url.push_str("?mode=rwc");
    url
}

/// Opens the pool of a catalogue. SQLite gets the connection settings the store has always
/// had: WAL, `synchronous = NORMAL`, foreign keys, and a 10 s busy timeout (recorders and the
/// daemon write at once). A PostgreSQL database that does not exist yet is created.
async fn connect(catalogue: &Catalogue, name: &str) -> Result<AnyPool, StoreError> {
    sqlx::any::install_default_drivers();
    let db_err = |source| StoreError::Database {
        catalogue: name.to_string(),
        source,
    };
    match catalogue {
        Catalogue::Sqlite(path) => AnyPoolOptions::new()
            .max_connections(4)
            .after_connect(|conn, _meta| {
                Box::pin(async move {
                    // The busy timeout first: switching to WAL takes a lock another
                    // connection may hold.
                    sqlx::Executor::execute(
                        &mut *conn,
                        "PRAGMA busy_timeout = 10000; PRAGMA journal_mode = WAL; \
                         PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON;",
                    )
                    .await?;
                    Ok(())
                })
            })
            .connect(&sqlite_url(path))
            .await
            .map_err(db_err),
        Catalogue::Postgres(url) => {
            use sqlx::migrate::MigrateDatabase as _;
            if !sqlx::Postgres::database_exists(url).await.map_err(db_err)? {
                // Another process may create it at the same moment: what counts is that it
                // exists afterwards.
                if let Err(e) = create_postgres_database(url).await {
                    if !sqlx::Postgres::database_exists(url).await.map_err(db_err)? {
                        return Err(db_err(e));
                    }
                }
            }
            AnyPoolOptions::new()
                .max_connections(8)
                .connect(url)
                .await
                .map_err(db_err)
        }
    }
}

/// Creates the database a PostgreSQL URL names, ordering text by bytes (`C` collation) as
/// SQLite's BINARY collation does, so that every `ORDER BY` over names (scenarios, kinds,
/// aliases) lists them in the same order on both engines whatever the server's default.
async fn create_postgres_database(url: &str) -> Result<(), sqlx::Error> {
    use sqlx::{ConnectOptions as _, Executor as _};
    let options = sqlx::postgres::PgConnectOptions::from_str(url)?;
    let Some(name) = options.get_database().map(str::to_string) else {
        return Err(sqlx::Error::Configuration(
            "the URL names no database to create".into(),
        ));
    };
    let mut conn = options.database("postgres").connect().await?;
    let quoted = name.replace('"', "\"\"");
    conn.execute(
        format!(
            "CREATE DATABASE \"{quoted}\" TEMPLATE template0 ENCODING 'UTF8' \
             LC_COLLATE 'C' LC_CTYPE 'C'"
        )
        .as_str(),
    )
    .await?;
    Ok(())
}

/// The session store: a catalogue and a folder of MCAP files.
#[derive(Debug, Clone)]
pub struct Store {
    pub(crate) pool: AnyPool,
    backend: Backend,
    data_dir: PathBuf,
    mcap_dir: PathBuf,
    catalogue: Catalogue,
    /// The catalogue as errors name it (a URL's password redacted).
    catalogue_name: String,
}

impl Store {
    /// Opens (creating if needed) the embedded store in `data_dir` (see [`Store::open_at`]).
    pub async fn open(data_dir: impl AsRef<Path>) -> Result<Store, StoreError> {
        Store::open_at(&StoreLocation::in_data_dir(data_dir)).await
    }

    /// Opens (creating if needed) the store at `location`, applies pending migrations, and
    /// marks every `recording` session whose writer is gone as `interrupted`.
    pub async fn open_at(location: &StoreLocation) -> Result<Store, StoreError> {
        let data_dir = location.data_dir.clone();
        let mcap_dir = location.mcap_dir.clone();
        std::fs::create_dir_all(&mcap_dir).map_err(|e| StoreError::NotWritable {
            path: mcap_dir.clone(),
            reason: format!("cannot create it: {e}"),
        })?;
        // Every recording writes here: find out now, not at the first session.
        probe_mcap_dir(&mcap_dir)?;
        let catalogue = location.catalogue.clone();
        let backend = catalogue.backend();
        let name = catalogue.to_string();
        let pool = connect(&catalogue, &name).await?;
        let migrator = match backend {
            Backend::Sqlite => &SQLITE_MIGRATIONS,
            Backend::Postgres => &POSTGRES_MIGRATIONS,
        };
        migrator
            .run(&pool)
            .await
            .map_err(|source| StoreError::Migrate {
                catalogue: name.clone(),
                source,
            })?;
        probe_catalogue(&pool, backend, &name).await?;
        let sessions: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM sessions")
            .fetch_one(&pool)
            .await
            .map_err(|source| StoreError::Database {
                catalogue: name.clone(),
                source,
            })?;
        if sessions == 0 {
            let files = std::fs::read_dir(&mcap_dir)
                .map_err(StoreError::io(&mcap_dir))?
                .filter_map(Result::ok)
                .filter(|e| e.path().extension().is_some_and(|x| x == "mcap"))
                .count();
            if files > 0 {
                pool.close().await;
                return Err(StoreError::OrphanedRecordings {
                    catalogue: name,
                    mcap_dir,
                    files,
                });
            }
        }
        let store = Store {
            pool,
            backend,
            data_dir,
            mcap_dir,
            catalogue,
            catalogue_name: name,
        };
        store.mark_interrupted().await?;
        Ok(store)
    }

    /// Whether the store can still record: the MCAP folder takes a new file and the
    /// catalogue a write (the checks `open` makes, again, for a health check while running).
    pub async fn check_writable(&self) -> Result<(), StoreError> {
        probe_mcap_dir(&self.mcap_dir)?;
        probe_catalogue(&self.pool, self.backend, &self.catalogue_name).await
    }

    /// The data directory.
    pub fn data_dir(&self) -> &Path {
        &self.data_dir
    }

    /// The folder of MCAP files.
    pub fn mcap_dir(&self) -> &Path {
        &self.mcap_dir
    }

    /// The catalogue database.
    pub fn catalogue(&self) -> &Catalogue {
        &self.catalogue
    }

    /// The catalogue's engine, for the few statements that differ between them.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// The SQLite catalogue file, when the catalogue is one.
    pub fn catalogue_path(&self) -> Option<&Path> {
        match &self.catalogue {
            Catalogue::Sqlite(path) => Some(path),
            Catalogue::Postgres(_) => None,
        }
    }

    /// The connection pool, for the crates that add tables in later migrations. Queries on
    /// it are written once for both engines: numbered placeholders (`$1`), no SQLite-only
    /// functions, BIGINT results (see ARCHITECTURE.md's store notes).
    pub fn pool(&self) -> &AnyPool {
        &self.pool
    }

    pub(crate) fn db_err(&self) -> impl FnOnce(sqlx::Error) -> StoreError + '_ {
        move |source| StoreError::Database {
            catalogue: self.catalogue_name.clone(),
            source,
        }
    }

    /// The columns of a [`RawSession`] (`s` is the sessions table).
    fn session_columns(&self) -> String {
        let tags = match self.backend {
            Backend::Sqlite => SQLITE_TAGS,
            Backend::Postgres => POSTGRES_TAGS,
        };
        format!("{SESSION_COLUMNS}, {tags}")
    }

    /// The file of a stored MCAP path. Paths are stored as `mcap/session-NNNNNN.mcap` (relative
    /// to the data directory, as the embedded store always wrote them) and resolved against
    /// the MCAP folder, so that every machine sharing a catalogue finds the file under its
    /// own mount point.
    pub(crate) fn resolve_mcap(&self, stored: &str) -> PathBuf {
        let stored_path = Path::new(stored);
        if stored_path.is_absolute() {
            return stored_path.to_path_buf();
        }
        match stored_path.strip_prefix(MCAP_DIR) {
            Ok(rest) => self.mcap_dir.join(rest),
            Err(_) => self.data_dir.join(stored_path),
        }
    }

    /// Closes the pool, waiting for connections to finish (checkpoints the WAL).
    pub async fn close(&self) {
        self.pool.close().await;
    }

    /// Finds `recording` sessions whose writer no longer holds the file lock.
    async fn mark_interrupted(&self) -> Result<(), StoreError> {
        let rows: Vec<(i64, String)> =
            sqlx::query_as("SELECT id, mcap_path FROM sessions WHERE status = 'recording'")
                .fetch_all(&self.pool)
                .await
                .map_err(self.db_err())?;
        for (id, rel_path) in rows {
            let path = self.resolve_mcap(&rel_path);
            if crate::recorder::writer_alive(&path)? {
                continue;
            }
            let scan = crate::reader::scan_readable(&path);
            let (cycles, size, ended) = match &scan {
                Ok(s) => (s.cycles, s.file_size_bytes, s.modified_ms),
                Err(_) => (0, 0, None),
            };
            tracing::warn!(session = id, path = %path.display(), cycles, "session writer is gone: marking it interrupted");
            sqlx::query(
                "UPDATE sessions SET status = 'interrupted', cycles = $1, mcap_size_bytes = $2, \
                 ended_at_ms = COALESCE($3, ended_at_ms) WHERE id = $4 AND status = 'recording'",
            )
            .bind(i64::try_from(cycles).unwrap_or(i64::MAX))
            .bind(i64::try_from(size).unwrap_or(i64::MAX))
            .bind(ended)
            .bind(id)
            .execute(&self.pool)
            .await
            .map_err(self.db_err())?;
            // The trial the crash cut has cycles in the file but no `/episode` end: give it
            // its row, `aborted`, so episode counts and results add up (an episode that had
            // ended keeps its row: the insert ignores an existing one).
            if let Ok(cycles) = crate::reader::read_cycles(&path, crate::ReadMode::Tolerant) {
                if let Some(last) = cycles.last() {
                    let index = last.episode;
                    let first_cycle = cycles
                        .iter()
                        .find(|c| c.episode == index)
                        .map_or(last.percept.cycle, |c| c.percept.cycle);
                    self.insert_episode(
                        SessionId(id),
                        &crate::schema::EpisodeEnd {
                            index,
                            first_cycle,
                            last_cycle: last.percept.cycle,
                            outcome: crate::schema::Outcome::Aborted,
                            goals_for: 0,
                            goals_against: 0,
                        },
                    )
                    .await?;
                }
            }
        }
        Ok(())
    }

    /// Inserts the row of a new `recording` session and returns its id and MCAP path.
    pub(crate) async fn insert_session(
        &self,
        meta: &SessionMeta,
        started_at_ms: i64,
    ) -> Result<(SessionId, PathBuf), StoreError> {
        for tag in &meta.tags {
            if tag.is_empty() || tag.chars().any(char::is_control) {
                return Err(StoreError::BadName {
                    what: "tag",
                    value: tag.clone(),
                    expected: "a non-empty name without control characters",
                });
            }
        }
        let mut tx = self.pool.begin().await.map_err(self.db_err())?;
        let id: i64 = sqlx::query_scalar(
            "INSERT INTO sessions (kind, scenario, seed, policy, rule_set_version, server_mode, \
             server_address, protocol_version, controlled_side, controlled_unum, started_at_ms, \
             status, mcap_path) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, 'recording', '') \
             RETURNING id",
        )
        .bind(meta.kind.as_str())
        .bind(&meta.scenario)
        .bind(meta.seed as i64)
        .bind(&meta.policy)
        .bind(meta.rule_set_version.map(|v| i64::from(v.0)))
        .bind(meta.server.mode.as_str())
        .bind(&meta.server.address)
        .bind(i64::from(meta.server.protocol_version))
        .bind(meta.controlled.side.as_str())
        .bind(i64::from(meta.controlled.unum))
        .bind(started_at_ms)
        .fetch_one(&mut *tx)
        .await
        .map_err(self.db_err())?;
        let id = SessionId(id);
        let rel_path = format!("{MCAP_DIR}/session-{:06}.mcap", id.0);
        sqlx::query("UPDATE sessions SET mcap_path = $1 WHERE id = $2")
            .bind(&rel_path)
            .bind(id.0)
            .execute(&mut *tx)
            .await
            .map_err(self.db_err())?;
        let mut tags = meta.tags.clone();
        tags.sort();
        tags.dedup();
        for tag in &tags {
            sqlx::query("INSERT INTO session_tags (session_id, tag) VALUES ($1, $2)")
                .bind(id.0)
                .bind(tag)
                .execute(&mut *tx)
                .await
                .map_err(self.db_err())?;
        }
        tx.commit().await.map_err(self.db_err())?;
        Ok((id, self.resolve_mcap(&rel_path)))
    }

    /// Removes the row of a session whose file could not even be created.
    pub(crate) async fn forget_session(&self, id: SessionId) -> Result<(), StoreError> {
        let mut tx = self.pool.begin().await.map_err(self.db_err())?;
        sqlx::query("DELETE FROM session_tags WHERE session_id = $1")
            .bind(id.0)
            .execute(&mut *tx)
            .await
            .map_err(self.db_err())?;
        sqlx::query("DELETE FROM sessions WHERE id = $1")
            .bind(id.0)
            .execute(&mut *tx)
            .await
            .map_err(self.db_err())?;
        tx.commit().await.map_err(self.db_err())
    }

    /// One session; [`StoreError::UnknownSession`] when there is none with this id.
    pub async fn session(&self, id: SessionId) -> Result<SessionRow, StoreError> {
        let sql = format!(
            "SELECT {} FROM sessions s WHERE s.id = $1",
            self.session_columns()
        );
        let raw: Option<RawSession> = sqlx::query_as(&sql)
            .bind(id.0)
            .fetch_optional(&self.pool)
            .await
            .map_err(self.db_err())?;
        raw.ok_or(StoreError::UnknownSession(id))?.into_row(self)
    }

    /// The sessions a filter selects, oldest first.
    pub async fn sessions(&self, filter: &SessionFilter) -> Result<Vec<SessionRow>, StoreError> {
        let mut query = Sql::new(format!(
            "SELECT {} FROM sessions s WHERE 1 = 1",
            self.session_columns()
        ));
        if let Some(kind) = filter.kind {
            query.push(" AND s.kind = ").push_bind(kind.as_str());
        }
        if let Some(scenario) = &filter.scenario {
            query.push(" AND s.scenario = ").push_bind(scenario.clone());
        }
        match filter.status {
            Some(status) => {
                query.push(" AND s.status = ").push_bind(status.as_str());
            }
            None => {
                query.push(" AND s.status <> 'deleted'");
            }
        }
        if let Some(since) = filter.since_ms {
            query.push(" AND s.started_at_ms >= ").push_bind(since);
        }
        if let Some(until) = filter.until_ms {
            query.push(" AND s.started_at_ms < ").push_bind(until);
        }
        for tag in &filter.tags {
            query
                .push(" AND EXISTS (SELECT 1 FROM session_tags t WHERE t.session_id = s.id AND t.tag = ")
                .push_bind(tag.clone())
                .push(")");
        }
        query.push(" ORDER BY s.id");
        if let Some(limit) = filter.limit {
            query.push(" LIMIT ").push_bind(i64::from(limit));
            if let Some(offset) = filter.offset {
                query.push(" OFFSET ").push_bind(i64::from(offset));
            }
        } else if let Some(offset) = filter.offset {
            // No LIMIT both engines read as "all" (SQLite: -1, PostgreSQL: ALL): the largest.
            query
                .push(" LIMIT 9223372036854775807 OFFSET ")
                .push_bind(i64::from(offset));
        }
        let raws: Vec<RawSession> = query.fetch_all(&self.pool).await.map_err(self.db_err())?;
        raws.into_iter().map(|r| r.into_row(self)).collect()
    }

    /// The episodes of a session, in order.
    pub async fn episodes(&self, id: SessionId) -> Result<Vec<EpisodeRow>, StoreError> {
        self.session(id).await?;
        let raws: Vec<RawEpisode> = sqlx::query_as(
            "SELECT session_id, episode_index, first_cycle, last_cycle, result, goals_for, \
             goals_against FROM episodes WHERE session_id = $1 ORDER BY episode_index",
        )
        .bind(id.0)
        .fetch_all(&self.pool)
        .await
        .map_err(self.db_err())?;
        raws.into_iter()
            .map(|r| {
                Ok(EpisodeRow {
                    session_id: id,
                    index: to_u32(id, "episode_index", r.episode_index)?,
                    first_cycle: to_u32(id, "first_cycle", r.first_cycle)?,
                    last_cycle: to_u32(id, "last_cycle", r.last_cycle)?,
                    outcome: Outcome::parse(&r.result).ok_or_else(|| StoreError::BadRow {
                        id: SessionId(r.session_id),
                        column: "result",
                        value: r.result.clone(),
                        expected: "an outcome",
                    })?,
                    goals_for: to_u32(id, "goals_for", r.goals_for)?,
                    goals_against: to_u32(id, "goals_against", r.goals_against)?,
                })
            })
            .collect()
    }

    /// Inserts one episode row (ignored when the row exists, so that repair can re-add them).
    pub(crate) async fn insert_episode(
        &self,
        id: SessionId,
        episode: &crate::schema::EpisodeEnd,
    ) -> Result<(), StoreError> {
        sqlx::query(
            "INSERT INTO episodes (session_id, episode_index, first_cycle, last_cycle, \
             result, goals_for, goals_against) VALUES ($1, $2, $3, $4, $5, $6, $7) \
             ON CONFLICT (session_id, episode_index) DO NOTHING",
        )
        .bind(id.0)
        .bind(i64::from(episode.index))
        .bind(i64::from(episode.first_cycle))
        .bind(i64::from(episode.last_cycle))
        .bind(episode.outcome.as_str())
        .bind(i64::from(episode.goals_for))
        .bind(i64::from(episode.goals_against))
        .execute(&self.pool)
        .await
        .map_err(self.db_err())?;
        Ok(())
    }

    /// Marks a finished session complete with its totals.
    pub(crate) async fn complete_session(
        &self,
        id: SessionId,
        totals: &SessionTotals,
    ) -> Result<(), StoreError> {
        sqlx::query(
            "UPDATE sessions SET status = 'complete', ended_at_ms = $1, cycles = $2, result = $3, \
             goals_for = $4, goals_against = $5, mcap_size_bytes = $6 WHERE id = $7",
        )
        .bind(totals.ended_at_ms)
        .bind(i64::try_from(totals.cycles).unwrap_or(i64::MAX))
        .bind(totals.outcome.map(Outcome::as_str))
        .bind(i64::from(totals.goals_for))
        .bind(i64::from(totals.goals_against))
        .bind(i64::try_from(totals.mcap_size_bytes).unwrap_or(i64::MAX))
        .bind(id.0)
        .execute(&self.pool)
        .await
        .map_err(self.db_err())?;
        Ok(())
    }

    /// Marks a session deleted (its row stays); with `purge`, removes its MCAP file too.
    pub async fn delete_session(
        &self,
        id: SessionId,
        options: DeleteOptions,
    ) -> Result<SessionRow, StoreError> {
        let row = self.session(id).await?;
        if row.status == SessionStatus::Recording && crate::recorder::writer_alive(&row.mcap_path)?
        {
            return Err(StoreError::WrongStatus {
                id,
                status: row.status,
                reason: "it is still being recorded",
            });
        }
        if options.purge {
            match std::fs::remove_file(&row.mcap_path) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(StoreError::io(&row.mcap_path)(e)),
            }
        }
        sqlx::query(
            "UPDATE sessions SET status = 'deleted', deleted_at_ms = COALESCE(deleted_at_ms, $1), \
             purged = CASE WHEN purged > $2 THEN purged ELSE $2 END WHERE id = $3",
        )
        .bind(time::now_ms())
        .bind(i64::from(options.purge))
        .bind(id.0)
        .execute(&self.pool)
        .await
        .map_err(self.db_err())?;
        self.session(id).await
    }

    /// Records the outcome of a repair.
    pub(crate) async fn mark_repaired(
        &self,
        id: SessionId,
        cycles: u64,
        size_bytes: u64,
    ) -> Result<(), StoreError> {
        sqlx::query(
            "UPDATE sessions SET cycles = $1, mcap_size_bytes = $2, repaired_at_ms = $3 WHERE id = $4",
        )
        .bind(i64::try_from(cycles).unwrap_or(i64::MAX))
        .bind(i64::try_from(size_bytes).unwrap_or(i64::MAX))
        .bind(time::now_ms())
        .bind(id.0)
        .execute(&self.pool)
        .await
        .map_err(self.db_err())?;
        Ok(())
    }
}

/// What a finished session adds to its row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct SessionTotals {
    pub ended_at_ms: i64,
    pub cycles: u64,
    pub outcome: Option<Outcome>,
    pub goals_for: u32,
    pub goals_against: u32,
    pub mcap_size_bytes: u64,
}

/// How [`Store::export_session`] writes a session.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// A copy of the MCAP file.
    Mcap,
    /// One JSON object per message and line: `topic`, `sequence`, `log_time_ns`, `message`.
    Jsonl,
}

impl Store {
    /// Writes a session's recording to `out` (through a temporary file, so that `out` is either
    /// whole or untouched). Returns the bytes written.
    pub async fn export_session(
        &self,
        id: SessionId,
        out: &Path,
        format: ExportFormat,
    ) -> Result<u64, StoreError> {
        let row = self.session(id).await?;
        if row.purged {
            return Err(StoreError::WrongStatus {
                id,
                status: row.status,
                reason: "its file was purged",
            });
        }
        let tmp = out.with_extension("export-tmp");
        let result = match format {
            ExportFormat::Mcap => {
                // A copy of a damaged file would pass for a good one: it must read as its
                // status says (whole when complete; an interrupted one to its last chunk).
                crate::for_each_message(
                    &row.mcap_path,
                    crate::ReadMode::for_status(row.status),
                    |_| Ok(()),
                )
                .and_then(|_| {
                    std::fs::copy(&row.mcap_path, &tmp).map_err(StoreError::io(&row.mcap_path))
                })
            }
            ExportFormat::Jsonl => {
                use std::io::Write as _;
                let file = std::fs::File::create(&tmp).map_err(StoreError::io(&tmp))?;
                let mut w = std::io::BufWriter::new(file);
                let mode = crate::ReadMode::for_status(row.status);
                crate::for_each_message(&row.mcap_path, mode, |m| {
                    let message: serde_json::Value =
                        serde_json::from_slice(&m.data).map_err(|source| {
                            StoreError::BadMessage {
                                path: row.mcap_path.clone(),
                                topic: m.topic.clone(),
                                sequence: u64::from(m.sequence),
                                source,
                            }
                        })?;
                    let line = serde_json::json!({
                        "topic": m.topic,
                        "sequence": m.sequence,
                        "log_time_ns": m.log_time_ns,
                        "message": message,
                    });
                    writeln!(w, "{line}").map_err(StoreError::io(&tmp))
                })
                .and_then(|_| {
                    let file = w
                        .into_inner()
                        .map_err(|e| StoreError::io(&tmp)(e.into_error()))?;
                    file.sync_all().map_err(StoreError::io(&tmp))?;
                    file.metadata()
                        .map(|m| m.len())
                        .map_err(StoreError::io(&tmp))
                })
            }
        };
        match result {
            Ok(bytes) => {
                std::fs::rename(&tmp, out).map_err(StoreError::io(out))?;
                Ok(bytes)
            }
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(e)
            }
        }
    }
}
