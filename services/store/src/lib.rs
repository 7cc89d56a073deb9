//! The session store: a catalogue (sqlx; embedded SQLite in WAL mode by default, or a shared
//! PostgreSQL server; `migrations/` and `migrations/postgres/`) and one MCAP file per session
//! whose channels are defined in `schema/`.
//!
//! Async API: [`Store::open`], [`Store::begin_session`] → [`Recorder`], [`Recorder::record_cycle`],
//! [`Recorder::end_episode`], [`Recorder::finish`], and the session queries. The [`blocking`]
//! module wraps the same API for synchronous simulation loops.

pub mod blocking;
mod catalogue;
mod chunked;
pub mod dataset;
mod error;
pub mod flaws;
mod ids;
mod json;
mod location;
mod reader;
mod recorder;
pub mod schema;
pub mod synthetic;
pub mod time;

pub use catalogue::{
    DeleteOptions, EpisodeRow, ExportFormat, SessionFilter, SessionMeta, SessionRow, SessionStatus,
    Store, CATALOGUE_FILE, MCAP_DIR,
};
pub use error::StoreError;
pub use ids::{parse_positive, RuleSetVersion, SessionId};
pub use location::{redact, testing, Backend, Catalogue, Sql, StoreLocation};
pub use reader::{
    for_each_message, read_cycles, read_percept_actions, referee_play_mode, PerceptAction,
    ReadMessage, ReadMode, ReadSummary, RecordedCycle, RepairReport,
};
pub use recorder::{EpisodeSummary, Recorder, RecorderConfig, CYCLE_NS};
pub use schema::CycleRecord;
