//! The recorder: appends each cycle to the session's MCAP file (zstd chunks), flushing a chunk
//! at least once per wall-clock second and at every episode end.
//!
//! The writer holds an exclusive `flock` on its MCAP file for its whole life. The kernel drops
//! that lock when the process dies however it dies (`kill -9` included), which is how
//! [`crate::Store::open`] tells a live writer from a dead one.

use crate::catalogue::{SessionMeta, SessionRow, SessionTotals};
use crate::schema::{Channel, CycleRecord, EpisodeEnd, Outcome, SessionMetadata, SCHEMA_VERSION};
use crate::{time, SessionId, Store, StoreError};
use mcap::records::MessageHeader;
use rustix::fs::FlockOperation;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Nanoseconds per server cycle (rcssserver's 100 ms simulation step), for message log times.
pub const CYCLE_NS: u64 = 100_000_000;

/// How the recorder writes.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderConfig {
    /// End the current chunk and write it out at least this often (wall clock).
    pub flush_interval: Duration,
    /// Also `fdatasync` the file at every flush, not only hand it to the kernel.
    pub fsync_on_flush: bool,
    /// zstd level of chunk compression (1 is fastest).
    pub zstd_level: u32,
    /// Target uncompressed chunk size, bytes.
    pub chunk_size_bytes: u64,
    /// zstd worker threads: 0 compresses on the recording thread (one core); 1 or more hands
    /// compression to zstd's own workers so the simulation thread only serialises.
    pub compression_threads: u32,
}

impl Default for RecorderConfig {
    fn default() -> Self {
        RecorderConfig {
            flush_interval: Duration::from_secs(1),
            fsync_on_flush: true,
            zstd_level: 1,
            chunk_size_bytes: 1024 * 1024,
            compression_threads: 0,
        }
    }
}

/// MCAP writer options shared by the recorder and repair.
pub(crate) fn write_options(config: &RecorderConfig) -> mcap::WriteOptions {
    mcap::WriteOptions::new()
        .profile("touchline")
        .library(concat!("touchline-store ", env!("CARGO_PKG_VERSION")))
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(config.zstd_level)
        .compression_threads(config.compression_threads)
        .chunk_size(Some(config.chunk_size_bytes))
}

/// Whether a live process holds the writer lock on `path` (false when the file is missing).
pub(crate) fn writer_alive(path: &Path) -> Result<bool, StoreError> {
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(StoreError::io(path)(e)),
    };
    match rustix::fs::flock(&file, FlockOperation::NonBlockingLockShared) {
        Ok(()) => Ok(false),
        Err(e) if e == rustix::io::Errno::WOULDBLOCK => Ok(true),
        Err(e) => Err(StoreError::io(path)(e.into())),
    }
}

/// What an episode's end adds to the record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeSummary {
    /// How it ended.
    pub outcome: Outcome,
    /// Goals scored by the controlled side.
    pub goals_for: u32,
    /// Goals conceded.
    pub goals_against: u32,
}

/// Writes one session: create it with [`Store::begin_session`], feed it every cycle, then
/// [`Recorder::finish`]. Dropping it unfinished leaves the session to be found `interrupted`.
pub struct Recorder {
    store: Store,
    id: SessionId,
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    /// A second handle on the same open file: holds the flock and is used to fsync.
    lock_file: File,
    channel_ids: BTreeMap<Channel, u16>,
    config: RecorderConfig,
    buf: Vec<u8>,
    sequence: u32,
    last_cycle: Option<u32>,
    cycles: u64,
    episode_first_cycle: Option<u32>,
    next_episode: u32,
    goals_for: u32,
    goals_against: u32,
    last_flush: Instant,
    unflushed: bool,
}

impl Store {
    /// Starts recording a new session with the default [`RecorderConfig`].
    pub async fn begin_session(&self, meta: SessionMeta) -> Result<Recorder, StoreError> {
        self.begin_session_with(meta, RecorderConfig::default())
            .await
    }

    /// Starts recording a new session: inserts its `recording` row, creates and locks its MCAP
    /// file, and writes the `/session` message.
    pub async fn begin_session_with(
        &self,
        meta: SessionMeta,
        config: RecorderConfig,
    ) -> Result<Recorder, StoreError> {
        let started_at_ms = time::now_ms();
        let (id, path) = self.insert_session(&meta, started_at_ms).await?;
        match Recorder::create(self.clone(), id, path, &meta, started_at_ms, config) {
            Ok(recorder) => Ok(recorder),
            Err(err) => {
                // Nothing was recorded: a row pointing at no file would only mislead.
                self.forget_session(id).await?;
                Err(err)
            }
        }
    }
}

impl Recorder {
    fn create(
        store: Store,
        id: SessionId,
        path: PathBuf,
        meta: &SessionMeta,
        started_at_ms: i64,
        config: RecorderConfig,
    ) -> Result<Recorder, StoreError> {
        let file = File::options()
            .write(true)
            .read(true)
            .create_new(true)
            .open(&path)
            .map_err(StoreError::io(&path))?;
        let lock_file = file.try_clone().map_err(StoreError::io(&path))?;
        rustix::fs::flock(&lock_file, FlockOperation::NonBlockingLockExclusive)
            .map_err(|e| StoreError::io(&path)(e.into()))?;
        let mcap_err = |source| StoreError::McapWrite {
            path: path.clone(),
            source,
        };
        let mut writer = write_options(&config)
            .create(BufWriter::with_capacity(256 * 1024, file))
            .map_err(mcap_err)?;
        let mut channel_ids = BTreeMap::new();
        for channel in Channel::ALL {
            let schema_id = writer
                .add_schema(
                    channel.schema_name(),
                    "jsonschema",
                    channel.schema_text().as_bytes(),
                )
                .map_err(mcap_err)?;
            let channel_id = writer
                .add_channel(schema_id, channel.topic(), "json", &BTreeMap::new())
                .map_err(mcap_err)?;
            channel_ids.insert(channel, channel_id);
        }
        let mut recorder = Recorder {
            store,
            id,
            path,
            writer,
            lock_file,
            channel_ids,
            config,
            buf: Vec::with_capacity(16 * 1024),
            sequence: 0,
            last_cycle: None,
            cycles: 0,
            episode_first_cycle: None,
            next_episode: 0,
            goals_for: 0,
            goals_against: 0,
            last_flush: Instant::now(),
            unflushed: false,
        };
        let metadata = SessionMetadata {
            schema_version: SCHEMA_VERSION,
            session_id: id,
            kind: meta.kind,
            scenario: meta.scenario.clone(),
            seed: meta.seed,
            policy: meta.policy.clone(),
            rule_set_version: meta.rule_set_version,
            server: meta.server.clone(),
            controlled: meta.controlled,
            started_at_ms,
            tags: meta.tags.clone(),
        };
        recorder.write_message(Channel::Session, 0, &metadata)?;
        recorder.flush()?;
        Ok(recorder)
    }

    /// The session being recorded.
    pub fn id(&self) -> SessionId {
        self.id
    }

    /// The MCAP file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Cycles recorded so far.
    pub fn cycles(&self) -> u64 {
        self.cycles
    }

    fn write_message<T: Serialize>(
        &mut self,
        channel: Channel,
        log_time_ns: u64,
        message: &T,
    ) -> Result<(), StoreError> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, message).map_err(|e| StoreError::BadRecord {
            id: self.id,
            reason: format!("{} does not serialise: {e}", channel.topic()),
        })?;
        let channel_id = self.channel_ids.get(&channel).copied().unwrap_or_default();
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.writer
            .write_to_known_channel(&header, &self.buf)
            .map_err(|source| StoreError::McapWrite {
                path: self.path.clone(),
                source,
            })?;
        self.unflushed = true;
        Ok(())
    }

    fn check(&self, record: &CycleRecord) -> Result<(), StoreError> {
        let reject = |reason: String| {
            Err(StoreError::BadRecord {
                id: self.id,
                reason,
            })
        };
        let cycle = record.cycle;
        if let Some(last) = self.last_cycle {
            if cycle <= last {
                return reject(format!(
                    "cycle {cycle} does not follow cycle {last} (cycles must increase)"
                ));
            }
        }
        let mismatched = [
            ("/world", record.world.as_ref().map(|w| w.cycle)),
            ("/percept", Some(record.percept.cycle)),
            ("/action", Some(record.action.cycle)),
            ("/rule", record.rule.as_ref().map(|r| r.cycle)),
        ]
        .into_iter()
        .chain(record.events.iter().map(|e| ("/events", Some(e.cycle))))
        .find(|(_, c)| c.is_some_and(|c| c != cycle));
        if let Some((topic, Some(other))) = mismatched {
            return reject(format!(
                "{topic} message says cycle {other}, the record says cycle {cycle}"
            ));
        }
        // serde_json would write NaN and infinities as `null`, which then fails to decode.
        let percept = &record.percept;
        if let Some((name, value)) = percept
            .attributes
            .iter()
            .chain(percept.memory.iter())
            .find(|(_, v)| !v.is_finite())
        {
            return reject(format!(
                "attribute `{name}` is {value}, expected a finite number"
            ));
        }
        Ok(())
    }

    /// Appends one cycle: one message per present channel, log time `cycle × 100 ms`.
    pub fn record_cycle(&mut self, record: &CycleRecord) -> Result<(), StoreError> {
        self.check(record)?;
        let log_time_ns = u64::from(record.cycle) * CYCLE_NS;
        if let Some(world) = &record.world {
            self.write_message(Channel::World, log_time_ns, world)?;
        }
        self.write_message(Channel::Percept, log_time_ns, &record.percept)?;
        self.write_message(Channel::Action, log_time_ns, &record.action)?;
        if let Some(rule) = &record.rule {
            self.write_message(Channel::Rule, log_time_ns, rule)?;
        }
        for event in &record.events {
            self.write_message(Channel::Events, log_time_ns, event)?;
        }
        self.last_cycle = Some(record.cycle);
        self.episode_first_cycle.get_or_insert(record.cycle);
        self.cycles += 1;
        if self.last_flush.elapsed() >= self.config.flush_interval {
            self.flush()?;
        }
        Ok(())
    }

    /// Ends the current chunk and writes it out (and fsyncs, when configured), so that a
    /// reader sees everything recorded so far even if this process dies next.
    pub fn flush(&mut self) -> Result<(), StoreError> {
        self.last_flush = Instant::now();
        if !self.unflushed {
            return Ok(());
        }
        self.writer
            .flush()
            .map_err(|source| StoreError::McapWrite {
                path: self.path.clone(),
                source,
            })?;
        if self.config.fsync_on_flush {
            self.lock_file
                .sync_data()
                .map_err(StoreError::io(&self.path))?;
        }
        self.unflushed = false;
        Ok(())
    }

    /// Ends the current episode (every cycle since the previous one): writes `/episode`,
    /// flushes, and adds the episode row.
    pub async fn end_episode(&mut self, summary: EpisodeSummary) -> Result<EpisodeEnd, StoreError> {
        let (Some(first_cycle), Some(last_cycle)) = (self.episode_first_cycle, self.last_cycle)
        else {
            return Err(StoreError::BadRecord {
                id: self.id,
                reason: format!(
                    "episode {} has no cycles: record cycles before ending it",
                    self.next_episode
                ),
            });
        };
        let episode = EpisodeEnd {
            index: self.next_episode,
            first_cycle,
            last_cycle,
            outcome: summary.outcome,
            goals_for: summary.goals_for,
            goals_against: summary.goals_against,
        };
        self.write_message(Channel::Episode, u64::from(last_cycle) * CYCLE_NS, &episode)?;
        self.flush()?;
        self.store.insert_episode(self.id, &episode).await?;
        self.next_episode += 1;
        self.episode_first_cycle = None;
        self.goals_for += summary.goals_for;
        self.goals_against += summary.goals_against;
        Ok(episode)
    }

    /// Finishes the file (summary and index), fsyncs it and marks the session `complete`.
    /// Goals are the sums over the ended episodes; `outcome` is `None` when none applies
    /// (imported data sets, synthetic sessions).
    pub async fn finish(mut self, outcome: Option<Outcome>) -> Result<SessionRow, StoreError> {
        let mcap_err = |source| StoreError::McapWrite {
            path: self.path.clone(),
            source,
        };
        self.writer.finish().map_err(mcap_err)?;
        let file = self
            .writer
            .into_inner()
            .into_inner()
            .map_err(|e| StoreError::io(&self.path)(e.into_error()))?;
        file.sync_all().map_err(StoreError::io(&self.path))?;
        let size = file.metadata().map_err(StoreError::io(&self.path))?.len();
        let totals = SessionTotals {
            ended_at_ms: time::now_ms(),
            cycles: self.cycles,
            outcome,
            goals_for: self.goals_for,
            goals_against: self.goals_against,
            mcap_size_bytes: size,
        };
        self.store.complete_session(self.id, &totals).await?;
        self.store.session(self.id).await
    }
}
