//! A synchronous face of the store for simulation loops that are not async: each call runs
//! the async API to completion on a small runtime the wrapper owns.
//!
//! Do not call these from inside an async runtime (tokio refuses nested `block_on`); async
//! code uses [`crate::Store`] directly.

use crate::dataset::{Dataset, DatasetOptions};
use crate::schema::{CycleRecord, EpisodeEnd, Outcome};
use crate::{
    DeleteOptions, EpisodeRow, EpisodeSummary, RecorderConfig, RepairReport, SessionFilter,
    SessionId, SessionMeta, SessionRow, StoreError,
};
use std::path::Path;
use std::sync::Arc;

/// The blocking store.
#[derive(Debug, Clone)]
pub struct Store {
    inner: crate::Store,
    runtime: Arc<tokio::runtime::Runtime>,
}

/// The blocking recorder; [`Recorder::record_cycle`] never touches the runtime.
pub struct Recorder {
    inner: crate::Recorder,
    runtime: Arc<tokio::runtime::Runtime>,
}

impl Store {
    /// Opens the store in `data_dir` (see [`crate::Store::open`]).
    pub fn open(data_dir: impl AsRef<Path>) -> Result<Store, StoreError> {
        Store::open_at(&crate::StoreLocation::in_data_dir(data_dir))
    }

    /// Opens the store at `location` (see [`crate::Store::open_at`]).
    pub fn open_at(location: &crate::StoreLocation) -> Result<Store, StoreError> {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(StoreError::io(&location.data_dir))?;
        let inner = runtime.block_on(crate::Store::open_at(location))?;
        Ok(Store {
            inner,
            runtime: Arc::new(runtime),
        })
    }

    /// The async store inside.
    pub fn inner(&self) -> &crate::Store {
        &self.inner
    }

    /// Runs `future` (an async call on [`Store::inner`], or on something built over it) to
    /// completion on this store's runtime.
    pub fn block_on<F: std::future::Future>(&self, future: F) -> F::Output {
        self.runtime.block_on(future)
    }

    /// The data directory.
    pub fn data_dir(&self) -> &Path {
        self.inner.data_dir()
    }

    /// Starts a session with the default recorder configuration.
    pub fn begin_session(&self, meta: SessionMeta) -> Result<Recorder, StoreError> {
        self.begin_session_with(meta, RecorderConfig::default())
    }

    /// Starts a session with `config`.
    pub fn begin_session_with(
        &self,
        meta: SessionMeta,
        config: RecorderConfig,
    ) -> Result<Recorder, StoreError> {
        let inner = self
            .runtime
            .block_on(self.inner.begin_session_with(meta, config))?;
        Ok(Recorder {
            inner,
            runtime: Arc::clone(&self.runtime),
        })
    }

    /// One session.
    pub fn session(&self, id: SessionId) -> Result<SessionRow, StoreError> {
        self.runtime.block_on(self.inner.session(id))
    }

    /// The sessions a filter selects.
    pub fn sessions(&self, filter: &SessionFilter) -> Result<Vec<SessionRow>, StoreError> {
        self.runtime.block_on(self.inner.sessions(filter))
    }

    /// A session's episodes.
    pub fn episodes(&self, id: SessionId) -> Result<Vec<EpisodeRow>, StoreError> {
        self.runtime.block_on(self.inner.episodes(id))
    }

    /// Marks a session deleted (see [`crate::Store::delete_session`]).
    pub fn delete_session(
        &self,
        id: SessionId,
        options: DeleteOptions,
    ) -> Result<SessionRow, StoreError> {
        self.runtime
            .block_on(self.inner.delete_session(id, options))
    }

    /// Repairs an interrupted session's file (see [`crate::Store::repair_session`]).
    pub fn repair_session(&self, id: SessionId) -> Result<RepairReport, StoreError> {
        self.runtime.block_on(self.inner.repair_session(id))
    }

    /// Builds a data set (see [`crate::Store::build_dataset`]).
    pub fn build_dataset(
        &self,
        filter: &SessionFilter,
        options: &DatasetOptions,
    ) -> Result<Dataset, StoreError> {
        self.runtime
            .block_on(self.inner.build_dataset(filter, options))
    }

    /// [`Self::build_dataset`] with progress (see [`crate::Store::build_dataset_with_progress`]).
    pub fn build_dataset_with_progress(
        &self,
        filter: &SessionFilter,
        options: &DatasetOptions,
        progress: &(dyn Fn(usize, usize) + Send + Sync),
    ) -> Result<Dataset, StoreError> {
        self.runtime.block_on(
            self.inner
                .build_dataset_with_progress(filter, options, progress),
        )
    }

    /// Imports an ARFF file as a session (see [`crate::Store::import_arff`]).
    pub fn import_arff(&self, path: &Path, meta: SessionMeta) -> Result<SessionRow, StoreError> {
        self.runtime.block_on(self.inner.import_arff(path, meta))
    }

    /// Exports a session (see [`crate::Store::export_session`]).
    pub fn export_session(
        &self,
        id: SessionId,
        out: &Path,
        format: crate::ExportFormat,
    ) -> Result<u64, StoreError> {
        self.runtime
            .block_on(self.inner.export_session(id, out, format))
    }

    /// Closes the pool (checkpoints the WAL).
    pub fn close(&self) {
        self.runtime.block_on(self.inner.close());
    }
}

impl Recorder {
    /// The session being recorded.
    pub fn id(&self) -> SessionId {
        self.inner.id()
    }

    /// The MCAP file being written.
    pub fn path(&self) -> &Path {
        self.inner.path()
    }

    /// Appends one cycle (see [`crate::Recorder::record_cycle`]).
    pub fn record_cycle(&mut self, record: &CycleRecord) -> Result<(), StoreError> {
        self.inner.record_cycle(record)
    }

    /// Ends the current chunk and writes it out.
    pub fn flush(&mut self) -> Result<(), StoreError> {
        self.inner.flush()
    }

    /// Ends the current episode.
    pub fn end_episode(&mut self, summary: EpisodeSummary) -> Result<EpisodeEnd, StoreError> {
        self.runtime.block_on(self.inner.end_episode(summary))
    }

    /// Finishes the session.
    pub fn finish(self, outcome: Option<Outcome>) -> Result<SessionRow, StoreError> {
        self.runtime.block_on(self.inner.finish(outcome))
    }
}
