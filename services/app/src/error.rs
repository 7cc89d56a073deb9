//! The application error: what can go wrong in playing, recording, judging and retraining,
//! classified so that a front end (the daemon's HTTP API, the binary) can answer it without
//! guessing (a status code, an exit line).

use touchline_store::StoreError;

/// Everything that can go wrong in the application's work.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The caller's input is wrong (the message says how).
    #[error("{0}")]
    BadInput(String),
    /// Nothing has this id.
    #[error("unknown {0}")]
    NotFound(String),
    /// The request conflicts with the current state.
    #[error("{0}")]
    Conflict(String),
    /// The work cannot be done with what is stored (no sessions to train on, ...).
    #[error("{0}")]
    Unprocessable(String),
    /// The daemon is shutting down or at its limit.
    #[error("{0}")]
    Unavailable(String),
    /// A catalogue query failed.
    #[error("catalogue: {0}")]
    Database(#[source] sqlx::Error),
    /// The store failed.
    #[error("store: {0}")]
    Store(#[from] StoreError),
    /// The job was cancelled or the daemon is stopping (not a failure).
    #[error("stopped: {0}")]
    Stopped(String),
    /// A bug or an unexpected state.
    #[error("internal: {0}")]
    Internal(String),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
}

impl AppError {
    /// Wraps an I/O error with its path.
    pub fn io(path: impl Into<std::path::PathBuf>) -> impl FnOnce(std::io::Error) -> AppError {
        let path = path.into();
        move |source| AppError::Io { path, source }
    }
}
