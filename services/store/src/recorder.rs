//! The recorder: appends each cycle to the session's MCAP file (zstd chunks), flushing a chunk
//! at least once per wall-clock second and at every episode end.
//!
//! The writer holds an exclusive `flock` on its MCAP file for its whole life. The kernel drops
//! that lock when the process dies however it dies (`kill -9` included), which is how
//! [`crate::Store::open`] tells a live writer from a dead one.
//!
//! By default ([`RecorderConfig::writer_thread`]) compression and file I/O run on a writer
//! thread per recorder: `record_cycle` checks and serialises the cycle into a batch, and full
//! batches (64 KB) go over a bounded channel, so a session's simulation and its compression use
//! two cores. The file is written by [`crate::chunked::ChunkedWriter`], which compresses each
//! chunk in one zstd call. Explicit flushes, episode ends and `finish` wait for the writer thread.

use crate::catalogue::{SessionMeta, SessionRow, SessionTotals};
use crate::chunked::ChunkedWriter;
use crate::schema::{Channel, CycleRecord, EpisodeEnd, Outcome, SessionMetadata, SCHEMA_VERSION};
use crate::{json, time, SessionId, Store, StoreError};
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
    /// zstd level of chunk compression (1 is the fastest positive level).
    pub zstd_level: u32,
    /// Target uncompressed chunk size, bytes.
    pub chunk_size_bytes: u64,
    /// Compress and write on a dedicated writer thread: the recording thread only checks and
    /// serialises each cycle into a buffer, handed over a bounded channel. Flushes requested
    /// by [`Recorder::flush`], `end_episode` and `finish` wait for the writer; the once-a-second
    /// flush of `record_cycle` does not.
    pub writer_thread: bool,
    /// Write every cycle's messages. `false` records a summary: the session's description,
    /// its episode ends and the catalogue rows (cycles, episodes, flaws), without a message
    /// per cycle; for evaluation episodes, which replay identically from their seed.
    pub cycle_messages: bool,
}

impl Default for RecorderConfig {
    fn default() -> Self {
        RecorderConfig {
            flush_interval: Duration::from_secs(1),
            fsync_on_flush: true,
            zstd_level: 1,
            chunk_size_bytes: 1024 * 1024,
            writer_thread: true,
            cycle_messages: true,
        }
    }
}

/// The MCAP header's profile and library of every file the store writes.
pub(crate) const PROFILE: &str = "touchline";
pub(crate) const LIBRARY: &str = concat!("touchline-store ", env!("CARGO_PKG_VERSION"));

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
    /// Where serialised messages go: `None` once finished.
    sink: Option<Sink>,
    channel_ids: BTreeMap<Channel, u16>,
    config: RecorderConfig,
    /// The messages serialised since the last hand-over to the sink.
    batch: Batch,
    sequence: u32,
    last_cycle: Option<u32>,
    cycles: u64,
    episode_first_cycle: Option<u32>,
    next_episode: u32,
    goals_for: u32,
    goals_against: u32,
    last_flush: Instant,
    unflushed: bool,
    /// A flush was handed to the writer thread without waiting for it.
    unconfirmed: bool,
}

/// Serialised messages: their bytes back to back, and each one's header and byte range.
struct Batch {
    data: Vec<u8>,
    messages: Vec<(MessageHeader, std::ops::Range<usize>)>,
}

impl Batch {
    fn with_capacity() -> Batch {
        Batch {
            data: Vec::with_capacity(BATCH_BYTES + 16 * 1024),
            messages: Vec::with_capacity(256),
        }
    }

    fn clear(&mut self) {
        self.data.clear();
        self.messages.clear();
    }
}

/// A batch is handed to the writer thread once it holds this many bytes.
const BATCH_BYTES: usize = 64 * 1024;
/// Batches in flight to the writer thread before `record_cycle` waits (back-pressure).
const BATCHES_IN_FLIGHT: usize = 16;

/// The MCAP writer with its file: compression, chunking, flushing and fsync.
struct FileWriter {
    path: PathBuf,
    writer: ChunkedWriter<BufWriter<File>>,
    /// A second handle on the same open file: holds the flock and is used to fsync.
    lock_file: File,
}

impl FileWriter {
    fn write_batch(&mut self, batch: &Batch) -> Result<(), StoreError> {
        for (header, range) in &batch.messages {
            let bytes = batch.data.get(range.clone()).unwrap_or_default();
            self.writer
                .write_message(header, bytes)
                .map_err(StoreError::io(&self.path))?;
        }
        Ok(())
    }

    fn flush(&mut self, fsync: bool) -> Result<(), StoreError> {
        self.writer.flush().map_err(StoreError::io(&self.path))?;
        if fsync {
            self.lock_file
                .sync_data()
                .map_err(StoreError::io(&self.path))?;
        }
        Ok(())
    }

    /// Writes the summary and index, fsyncs, and returns the file's size.
    fn finish(self) -> Result<u64, StoreError> {
        let path = self.path;
        let file = self
            .writer
            .finish()
            .map_err(StoreError::io(&path))?
            .into_inner()
            .map_err(|e| StoreError::io(&path)(e.into_error()))?;
        file.sync_all().map_err(StoreError::io(&path))?;
        Ok(file.metadata().map_err(StoreError::io(&path))?.len())
    }
}

/// What the recording thread asks of the writer thread.
enum Command {
    Write(Batch),
    Flush {
        fsync: bool,
        done: Option<std::sync::mpsc::SyncSender<Result<(), StoreError>>>,
    },
    Finish(std::sync::mpsc::SyncSender<Result<u64, StoreError>>),
}

/// Where the recorder's messages go.
enum Sink {
    /// Compressed and written on the recording thread.
    Inline(Box<FileWriter>),
    /// Handed to a writer thread.
    Thread {
        commands: std::sync::mpsc::SyncSender<Command>,
        /// Emptied batches coming back for reuse.
        spares: std::sync::mpsc::Receiver<Batch>,
        /// The first error the writer thread met (it then drops everything after it).
        failed: std::sync::Arc<std::sync::Mutex<Option<StoreError>>>,
        thread: Option<std::thread::JoinHandle<()>>,
    },
}

fn writer_thread_main(
    mut file: FileWriter,
    commands: std::sync::mpsc::Receiver<Command>,
    spares: std::sync::mpsc::Sender<Batch>,
    failed: std::sync::Arc<std::sync::Mutex<Option<StoreError>>>,
) {
    let mut broken = false;
    let fail = |e: StoreError, broken: &mut bool| {
        *broken = true;
        if let Ok(mut slot) = failed.lock() {
            slot.get_or_insert(e);
        }
    };
    while let Ok(command) = commands.recv() {
        match command {
            Command::Write(mut batch) => {
                if !broken {
                    if let Err(e) = file.write_batch(&batch) {
                        fail(e, &mut broken);
                    }
                }
                batch.clear();
                let _ = spares.send(batch);
            }
            Command::Flush { fsync, done } => {
                // After an error, the recorder finds it in `failed` once the flush is answered.
                let result = if broken { Ok(()) } else { file.flush(fsync) };
                match done {
                    Some(done) => {
                        let _ = done.send(result);
                    }
                    None => {
                        if let Err(e) = result {
                            fail(e, &mut broken);
                        }
                    }
                }
            }
            Command::Finish(done) => {
                let _ = done.send(file.finish());
                return;
            }
        }
    }
    // The recorder was dropped unfinished: dropping the MCAP writer writes out its open chunk.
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
        let mut writer = ChunkedWriter::new(
            BufWriter::with_capacity(256 * 1024, file),
            PROFILE,
            LIBRARY,
            i32::try_from(config.zstd_level).unwrap_or(1),
            usize::try_from(config.chunk_size_bytes).unwrap_or(usize::MAX),
        )
        .map_err(StoreError::io(&path))?;
        let mut channel_ids = BTreeMap::new();
        for channel in Channel::ALL {
            let schema_id = writer
                .add_schema(
                    channel.schema_name(),
                    "jsonschema",
                    channel.schema_text().as_bytes(),
                )
                .map_err(StoreError::io(&path))?;
            let channel_id = writer
                .add_channel(schema_id, channel.topic(), "json")
                .map_err(StoreError::io(&path))?;
            channel_ids.insert(channel, channel_id);
        }
        let file_writer = FileWriter {
            path: path.clone(),
            writer,
            lock_file,
        };
        let sink = if config.writer_thread {
            let (commands, command_rx) = std::sync::mpsc::sync_channel(BATCHES_IN_FLIGHT);
            let (spare_tx, spares) = std::sync::mpsc::channel();
            let failed = std::sync::Arc::new(std::sync::Mutex::new(None));
            let thread_failed = std::sync::Arc::clone(&failed);
            let thread = std::thread::Builder::new()
                .name(format!("mcap-writer-{id}"))
                .spawn(move || writer_thread_main(file_writer, command_rx, spare_tx, thread_failed))
                .map_err(StoreError::io(&path))?;
            Sink::Thread {
                commands,
                spares,
                failed,
                thread: Some(thread),
            }
        } else {
            Sink::Inline(Box::new(file_writer))
        };
        let mut recorder = Recorder {
            store,
            id,
            path,
            sink: Some(sink),
            channel_ids,
            config,
            batch: Batch::with_capacity(),
            sequence: 0,
            last_cycle: None,
            cycles: 0,
            episode_first_cycle: None,
            next_episode: 0,
            goals_for: 0,
            goals_against: 0,
            last_flush: Instant::now(),
            unflushed: false,
            unconfirmed: false,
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
            cycle_messages: recorder.config.cycle_messages,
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
        let start = self.batch.data.len();
        if let Err(e) = serde_json::to_writer(&mut self.batch.data, message) {
            self.batch.data.truncate(start);
            return Err(StoreError::BadRecord {
                id: self.id,
                reason: format!("{} does not serialise: {e}", channel.topic()),
            });
        }
        self.push_header(channel, log_time_ns, start);
        Ok(())
    }

    /// Appends a message written by one of [`crate::json`]'s infallible writers.
    fn write_json<T>(
        &mut self,
        channel: Channel,
        log_time_ns: u64,
        message: &T,
        write: fn(&mut Vec<u8>, &T),
    ) {
        let start = self.batch.data.len();
        write(&mut self.batch.data, message);
        self.push_header(channel, log_time_ns, start);
    }

    /// Indexes the message serialised from `start` to the end of the batch.
    fn push_header(&mut self, channel: Channel, log_time_ns: u64, start: usize) {
        let channel_id = self.channel_ids.get(&channel).copied().unwrap_or_default();
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        let end = self.batch.data.len();
        self.batch.messages.push((header, start..end));
        self.unflushed = true;
    }

    /// The writer thread's first error, if it met one.
    fn writer_error(&mut self) -> Option<StoreError> {
        match &self.sink {
            Some(Sink::Thread { failed, .. }) => failed.lock().ok().and_then(|mut e| e.take()),
            _ => None,
        }
    }

    fn writer_gone(&self) -> StoreError {
        StoreError::Io {
            path: self.path.clone(),
            source: std::io::Error::other("the MCAP writer thread has stopped"),
        }
    }

    /// Hands the serialised messages to the sink (written out at once when inline).
    fn hand_over(&mut self) -> Result<(), StoreError> {
        if self.batch.messages.is_empty() {
            return Ok(());
        }
        if let Some(e) = self.writer_error() {
            return Err(e);
        }
        match self.sink.as_mut() {
            None => Err(self.writer_gone()),
            Some(Sink::Inline(file)) => {
                let result = file.write_batch(&self.batch);
                self.batch.clear();
                result
            }
            Some(Sink::Thread {
                commands, spares, ..
            }) => {
                let spare = spares.try_recv().unwrap_or_else(|_| Batch::with_capacity());
                let full = std::mem::replace(&mut self.batch, spare);
                if commands.send(Command::Write(full)).is_err() {
                    return Err(self.writer_gone());
                }
                Ok(())
            }
        }
    }

    /// Ends the current chunk and writes it out; `wait` makes the call return only once it is
    /// written (and fsynced, when configured).
    fn flush_sink(&mut self, wait: bool) -> Result<(), StoreError> {
        self.hand_over()?;
        let fsync = self.config.fsync_on_flush;
        match self.sink.as_mut() {
            None => return Err(self.writer_gone()),
            Some(Sink::Inline(file)) => file.flush(fsync)?,
            Some(Sink::Thread { commands, .. }) => {
                if wait {
                    let (done, answer) = std::sync::mpsc::sync_channel(1);
                    if commands
                        .send(Command::Flush {
                            fsync,
                            done: Some(done),
                        })
                        .is_err()
                    {
                        return Err(self.writer_gone());
                    }
                    match answer.recv() {
                        Ok(result) => result?,
                        Err(_) => return Err(self.writer_gone()),
                    }
                } else if commands.send(Command::Flush { fsync, done: None }).is_err() {
                    return Err(self.writer_gone());
                }
            }
        }
        match self.writer_error() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    fn check(&self, record: &CycleRecord) -> Result<(), StoreError> {
        let reject = |reason: String| {
            Err(StoreError::BadRecord {
                id: self.id,
                reason,
            })
        };
        let cycle = record.cycle;
        self.check_follows(cycle)?;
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
        if !self.config.cycle_messages {
            self.note_cycle(record.cycle);
            return Ok(());
        }
        let log_time_ns = u64::from(record.cycle) * CYCLE_NS;
        if let Some(world) = &record.world {
            self.write_json(Channel::World, log_time_ns, world, json::world);
        }
        self.write_json(
            Channel::Percept,
            log_time_ns,
            &record.percept,
            json::percept,
        );
        self.write_json(Channel::Action, log_time_ns, &record.action, json::action);
        if let Some(rule) = &record.rule {
            self.write_json(Channel::Rule, log_time_ns, rule, json::rule);
        }
        for event in &record.events {
            self.write_message(Channel::Events, log_time_ns, event)?;
        }
        self.note_cycle(record.cycle);
        if self.last_flush.elapsed() >= self.config.flush_interval {
            self.last_flush = Instant::now();
            self.unflushed = false;
            self.unconfirmed = matches!(self.sink, Some(Sink::Thread { .. }));
            self.flush_sink(false)?;
        } else if self.batch.data.len() >= BATCH_BYTES {
            self.hand_over()?;
        }
        Ok(())
    }

    /// Whether this recorder writes each cycle's messages (see
    /// [`RecorderConfig::cycle_messages`]); when not, [`Recorder::count_cycle`] is all a
    /// cycle needs.
    pub fn records_cycle_messages(&self) -> bool {
        self.config.cycle_messages
    }

    /// Counts a cycle of a summary recording (nothing is written for it): the session's
    /// cycle total and the episode's cycle range come out as if it were recorded.
    pub fn count_cycle(&mut self, cycle: u32) -> Result<(), StoreError> {
        self.check_follows(cycle)?;
        self.note_cycle(cycle);
        Ok(())
    }

    /// Cycles must increase within a session.
    fn check_follows(&self, cycle: u32) -> Result<(), StoreError> {
        match self.last_cycle.filter(|&last| cycle <= last) {
            Some(last) => Err(StoreError::BadRecord {
                id: self.id,
                reason: format!(
                    "cycle {cycle} does not follow cycle {last} (cycles must increase)"
                ),
            }),
            None => Ok(()),
        }
    }

    /// The session's cycle total and the episode's range, for a cycle recorded or counted.
    fn note_cycle(&mut self, cycle: u32) {
        self.last_cycle = Some(cycle);
        self.episode_first_cycle.get_or_insert(cycle);
        self.cycles += 1;
    }

    /// Ends the current chunk and writes it out (and fsyncs, when configured), so that a
    /// reader sees everything recorded so far even if this process dies next.
    pub fn flush(&mut self) -> Result<(), StoreError> {
        self.last_flush = Instant::now();
        if !self.unflushed && !self.unconfirmed {
            return Ok(());
        }
        self.flush_sink(true)?;
        self.unflushed = false;
        self.unconfirmed = false;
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
        self.hand_over()?;
        let size = match self.sink.take() {
            None => return Err(self.writer_gone()),
            Some(Sink::Inline(file)) => (*file).finish()?,
            Some(Sink::Thread {
                commands,
                failed,
                mut thread,
                ..
            }) => {
                let (done, answer) = std::sync::mpsc::sync_channel(1);
                let sent = commands.send(Command::Finish(done)).is_ok();
                let result = if sent { answer.recv().ok() } else { None };
                if let Some(t) = thread.take() {
                    if t.join().is_err() {
                        tracing::error!(session = %self.id, "the MCAP writer thread panicked");
                    }
                }
                if let Some(e) = failed.lock().ok().and_then(|mut e| e.take()) {
                    return Err(e);
                }
                match result {
                    Some(r) => r?,
                    None => return Err(self.writer_gone()),
                }
            }
        };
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

impl Drop for Recorder {
    /// Unfinished: what was handed over is written and the writer thread ends (its MCAP
    /// writer writes out the open chunk, without a summary); the session stays `recording`
    /// until found `interrupted`.
    fn drop(&mut self) {
        if let Err(e) = self.hand_over() {
            tracing::warn!(session = %self.id, error = %e, "the last cycles of an unfinished session were not handed to its writer");
        }
        if let Some(Sink::Thread {
            commands,
            mut thread,
            ..
        }) = self.sink.take()
        {
            drop(commands);
            if let Some(t) = thread.take() {
                if t.join().is_err() {
                    tracing::error!(session = %self.id, "the MCAP writer thread panicked");
                }
            }
        }
    }
}
