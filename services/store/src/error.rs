//! The store's error type: every failure names the file, line, session or value at fault.

use crate::SessionId;
use std::path::PathBuf;

/// Everything that can go wrong in the store.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The catalogue database could not be opened, migrated or queried.
    #[error("catalogue {path}: {source}")]
    Database {
        /// The SQLite file.
        path: PathBuf,
        /// What SQLite or sqlx said.
        #[source]
        source: sqlx::Error,
    },
    /// The data directory or its catalogue cannot be written: nothing could be recorded.
    #[error("{path} is not writable: {reason}")]
    NotWritable {
        /// The directory or file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// The catalogue holds no session but the MCAP folder holds session files: a lost or
    /// emptied catalogue, which a new one would silently orphan.
    #[error(
        "catalogue {catalogue} holds no session but {mcap_dir} holds {files} session file(s): \
         the catalogue was lost or emptied; restore it from a backup, or move the MCAP files \
         away to start an empty store"
    )]
    OrphanedRecordings {
        /// The SQLite file.
        catalogue: PathBuf,
        /// The MCAP folder.
        mcap_dir: PathBuf,
        /// How many `.mcap` files it holds.
        files: usize,
    },
    /// A migration failed.
    #[error("catalogue {path}: migration failed: {source}")]
    Migrate {
        /// The SQLite file.
        path: PathBuf,
        /// What sqlx said.
        #[source]
        source: sqlx::migrate::MigrateError,
    },
    /// A file could not be read, written, synced or renamed.
    #[error("{path}: {source}")]
    Io {
        /// The file at fault.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A file is not an MCAP file at all.
    #[error("{path}: not an MCAP file (it does not start with the MCAP magic bytes)")]
    NotMcap {
        /// The file at fault.
        path: PathBuf,
    },
    /// An MCAP file is damaged where it should not be (a complete session, or its first chunk).
    #[error("{path}: damaged MCAP file: {reason}")]
    BadMcap {
        /// The file at fault.
        path: PathBuf,
        /// What is wrong, with the record or message at fault.
        reason: String,
    },
    /// A recorded message did not decode as its schema says.
    #[error("{path}: message {sequence} on {topic}: {source}")]
    BadMessage {
        /// The file at fault.
        path: PathBuf,
        /// The channel topic.
        topic: String,
        /// The message's sequence number within the file.
        sequence: u64,
        /// What serde_json said.
        #[source]
        source: serde_json::Error,
    },
    /// No session has this id.
    #[error("unknown session id {0}")]
    UnknownSession(SessionId),
    /// A session id did not parse.
    #[error("bad session id `{0}`: expected a positive integer")]
    BadSessionId(String),
    /// The operation is not allowed in the session's current status.
    #[error("session {id} is {status}: {reason}")]
    WrongStatus {
        /// The session.
        id: SessionId,
        /// Its status.
        status: crate::SessionStatus,
        /// Why that forbids the operation.
        reason: &'static str,
    },
    /// The session was recorded as a summary: its file holds no cycles to read.
    #[error("session {0} was recorded as a summary (its episodes and the flaws found while it played, no cycles): play it again from its seed to see its cycles")]
    SummaryOnly(SessionId),
    /// A catalogue value did not parse (a row written by something else, or a newer version).
    #[error(
        "catalogue row of session {id}: column `{column}` holds `{value}`, expected {expected}"
    )]
    BadRow {
        /// The session.
        id: SessionId,
        /// The column.
        column: &'static str,
        /// What it holds.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// A record handed to the recorder is inconsistent.
    #[error("session {id}: cycle record rejected: {reason}")]
    BadRecord {
        /// The session being recorded.
        id: SessionId,
        /// What is wrong with it.
        reason: String,
    },
    /// An ARFF file did not parse or does not fit a Touchline data set.
    #[error("{path} line {line}: {reason}")]
    Arff {
        /// The file.
        path: PathBuf,
        /// The 1-based line number.
        line: usize,
        /// What was expected and what was found.
        reason: String,
    },
    /// A date given to a filter did not parse.
    #[error("bad date `{0}`: expected YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ")]
    BadDate(String),
    /// A value given on the command line or in a config is not one of the allowed names.
    #[error("bad {what} `{value}`: expected one of {expected}")]
    BadName {
        /// What kind of name.
        what: &'static str,
        /// What was given.
        value: String,
        /// The allowed names.
        expected: &'static str,
    },
}

impl StoreError {
    /// Wraps an I/O error with the path it concerns.
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> StoreError {
        let path = path.into();
        move |source| StoreError::Io { path, source }
    }
}
