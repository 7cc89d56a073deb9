//! Reading session MCAP files: strict (a complete session's file must be whole) or tolerant
//! (an interrupted session's file reads up to its last complete chunk), and repair.

use crate::chunked::ChunkedWriter;
use crate::recorder::{RecorderConfig, LIBRARY, PROFILE};
use crate::schema::{Action, Channel, EpisodeEnd, Percept, PlayEvent, PlayEventKind};
use crate::{SessionId, SessionStatus, Store, StoreError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How much damage a read accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadMode {
    /// The file must be a whole MCAP file (start and end magic, no torn record).
    Strict,
    /// Read every message up to the first torn or missing record, then stop without error.
    Tolerant,
}

impl ReadMode {
    /// The mode a session's status calls for: only complete sessions must be whole.
    pub fn for_status(status: SessionStatus) -> ReadMode {
        match status {
            SessionStatus::Complete => ReadMode::Strict,
            _ => ReadMode::Tolerant,
        }
    }
}

/// One message as read from a file.
#[derive(Debug, Clone)]
pub struct ReadMessage {
    /// Its channel's topic.
    pub topic: String,
    /// Its channel's schema name, encoding and text (the file's own copy), shared by every
    /// message of the channel: copying a schema per message was most of a read's time.
    pub schema: Option<Arc<(String, String, Vec<u8>)>>,
    /// The channel's message encoding.
    pub message_encoding: String,
    /// Sequence number as written.
    pub sequence: u32,
    /// Log time, ns.
    pub log_time_ns: u64,
    /// Publish time, ns.
    pub publish_time_ns: u64,
    /// The encoded message.
    pub data: Vec<u8>,
}

/// What a read found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadSummary {
    /// Messages read.
    pub messages: u64,
    /// `/percept` messages read (one per recorded cycle).
    pub cycles: u64,
    /// Why the read stopped early (tolerant reads of damaged files), naming the offset.
    pub stopped_early: Option<String>,
}

/// What [`scan_readable`] found about a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct FileScan {
    pub cycles: u64,
    pub file_size_bytes: u64,
    pub modified_ms: Option<i64>,
}

fn read_file(path: &Path) -> Result<Vec<u8>, StoreError> {
    std::fs::read(path).map_err(StoreError::io(path))
}

/// Reads every message of `path` in file order, calling `visit` for each.
pub fn for_each_message(
    path: &Path,
    mode: ReadMode,
    mut visit: impl FnMut(ReadMessage) -> Result<(), StoreError>,
) -> Result<ReadSummary, StoreError> {
    let bytes = read_file(path)?;
    if bytes.len() < mcap::MAGIC.len() || !bytes.starts_with(mcap::MAGIC) {
        return Err(StoreError::NotMcap {
            path: path.to_path_buf(),
        });
    }
    let options = match mode {
        ReadMode::Strict => Default::default(),
        ReadMode::Tolerant => mcap::read::Options::IgnoreEndMagic.into(),
    };
    let bad = |reason: String| StoreError::BadMcap {
        path: path.to_path_buf(),
        reason,
    };
    let stream =
        mcap::MessageStream::new_with_options(&bytes, options).map_err(|e| bad(format!("{e}")))?;
    let mut summary = ReadSummary {
        messages: 0,
        cycles: 0,
        stopped_early: None,
    };
    type SchemaText = Option<Arc<(String, String, Vec<u8>)>>;
    let mut schemas: BTreeMap<u16, SchemaText> = BTreeMap::new();
    for item in stream {
        let message = match item {
            Ok(m) => m,
            Err(e) => match mode {
                ReadMode::Strict => {
                    return Err(bad(format!(
                        "{e} after {} messages (the file is truncated or corrupt)",
                        summary.messages
                    )))
                }
                ReadMode::Tolerant => {
                    summary.stopped_early =
                        Some(format!("{e} after {} messages", summary.messages));
                    break;
                }
            },
        };
        summary.messages += 1;
        if message.channel.topic == Channel::Percept.topic() {
            summary.cycles += 1;
        }
        let schema = schemas
            .entry(message.channel.id)
            .or_insert_with(|| {
                message
                    .channel
                    .schema
                    .as_ref()
                    .map(|s| Arc::new((s.name.clone(), s.encoding.clone(), s.data.to_vec())))
            })
            .clone();
        visit(ReadMessage {
            topic: message.channel.topic.clone(),
            schema,
            message_encoding: message.channel.message_encoding.clone(),
            sequence: message.sequence,
            log_time_ns: message.log_time,
            publish_time_ns: message.publish_time,
            data: message.data.into_owned(),
        })?;
    }
    if mode == ReadMode::Strict
        && mcap::Summary::read(&bytes)
            .map_err(|e| bad(format!("{e}")))?
            .is_none()
    {
        return Err(bad(
            "the file has no summary section (it was never finished)".into(),
        ));
    }
    Ok(summary)
}

/// Counts the readable cycles of a possibly torn file.
pub(crate) fn scan_readable(path: &Path) -> Result<FileScan, StoreError> {
    let meta = std::fs::metadata(path).map_err(StoreError::io(path))?;
    let modified_ms = meta
        .modified()
        .ok()
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .and_then(|d| i64::try_from(d.as_millis()).ok());
    let summary = for_each_message(path, ReadMode::Tolerant, |_| Ok(()))?;
    Ok(FileScan {
        cycles: summary.cycles,
        file_size_bytes: meta.len(),
        modified_ms,
    })
}

/// One recorded cycle's percept and action, as datasets use them.
#[derive(Debug, Clone, PartialEq)]
pub struct PerceptAction {
    /// The percept.
    pub percept: Percept,
    /// The action chosen from it.
    pub action: Action,
}

fn decode<T: serde::de::DeserializeOwned>(
    path: &Path,
    message: &ReadMessage,
) -> Result<T, StoreError> {
    serde_json::from_slice(&message.data).map_err(|source| StoreError::BadMessage {
        path: path.to_path_buf(),
        topic: message.topic.clone(),
        sequence: u64::from(message.sequence),
        source,
    })
}

/// Reads the (percept, action) pairs of a file, paired by cycle, in cycle order.
pub fn read_percept_actions(path: &Path, mode: ReadMode) -> Result<Vec<PerceptAction>, StoreError> {
    let mut percepts: BTreeMap<u32, Percept> = BTreeMap::new();
    let mut actions: BTreeMap<u32, Action> = BTreeMap::new();
    for_each_message(path, mode, |message| {
        match Channel::from_topic(&message.topic) {
            Some(Channel::Percept) => {
                let p: Percept = decode(path, &message)?;
                percepts.insert(p.cycle, p);
            }
            Some(Channel::Action) => {
                let a: Action = decode(path, &message)?;
                actions.insert(a.cycle, a);
            }
            _ => {}
        }
        Ok(())
    })?;
    Ok(percepts
        .into_iter()
        .filter_map(|(cycle, percept)| {
            actions
                .remove(&cycle)
                .map(|action| PerceptAction { percept, action })
        })
        .collect())
}

/// One recorded cycle as data sets use it: the percept, the action chosen from it, the play
/// mode the action was executed in, and the episode it belongs to.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedCycle {
    /// The percept.
    pub percept: Percept,
    /// The action chosen from it.
    pub action: Action,
    /// The play mode when the action was decided (and executed in the step that followed):
    /// `/world`'s `play_mode` of the cycle when the file has ground truth, else the latest
    /// `/events` play-mode change, else the latest referee message that names a play mode
    /// (`goal_l_2` counts as `goal_l`). `None` when the file records none (imported data
    /// sets, external sessions before the first referee message).
    pub play_mode: Option<String>,
    /// 0-based episode within the session, from the `/episode` messages' cycle ranges; the
    /// cycles after the last `/episode` (an interrupted session's cut episode) make one more.
    pub episode: u32,
}

/// Only what data sets need of a `/world` message.
#[derive(serde::Deserialize)]
struct WorldMode {
    cycle: u32,
    play_mode: String,
}

/// The play mode a referee message announces, if it announces one: a play-mode name as the
/// server sends it (`play_on`, `kick_off_l`, ...), `goal_l_N` / `goal_r_N` (the after-goal
/// mode `goal_l` / `goal_r`), `time_up` (`time_over`) and `half_time` (`first_half_over`).
/// Other messages (cards, `time_extended`, ...) change nothing.
pub fn referee_play_mode(text: &str) -> Option<String> {
    const UNSIDED: [&str; 7] = [
        "before_kick_off",
        "time_over",
        "play_on",
        "drop_ball",
        "first_half_over",
        "pause",
        "human_judge",
    ];
    const SIDED: [&str; 22] = [
        "kick_off",
        "kick_in",
        "free_kick",
        "corner_kick",
        "goal_kick",
        "goal",
        "offside",
        "penalty_kick",
        "foul_charge",
        "foul_push",
        "foul_multiple_attack",
        "foul_ballout",
        "back_pass",
        "free_kick_fault",
        "catch_fault",
        "indirect_free_kick",
        "penalty_setup",
        "penalty_ready",
        "penalty_taken",
        "penalty_miss",
        "penalty_score",
        "illegal_defense",
    ];
    let text = text.trim();
    if UNSIDED.contains(&text) {
        return Some(text.to_string());
    }
    match text {
        "time_up" | "time_up_without_a_team" => return Some("time_over".into()),
        "half_time" => return Some("first_half_over".into()),
        _ => {}
    }
    for side in ["l", "r"] {
        if let Some(n) = text
            .strip_prefix("goal_")
            .and_then(|rest| rest.strip_prefix(side))
            .and_then(|rest| rest.strip_prefix('_'))
        {
            if !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) {
                return Some(format!("goal_{side}"));
            }
        }
        if let Some(base) = text.strip_suffix(side).and_then(|b| b.strip_suffix('_')) {
            if SIDED.contains(&base) {
                return Some(text.to_string());
            }
        }
    }
    None
}

/// Reads the recorded cycles of a file (cycles with both a percept and an action), in cycle
/// order, each with its play mode and episode (see [`RecordedCycle`]).
pub fn read_cycles(path: &Path, mode: ReadMode) -> Result<Vec<RecordedCycle>, StoreError> {
    let mut percepts: BTreeMap<u32, Percept> = BTreeMap::new();
    let mut actions: BTreeMap<u32, Action> = BTreeMap::new();
    let mut world_modes: BTreeMap<u32, String> = BTreeMap::new();
    // Per cycle: the latest play-mode event and the latest referee message naming a mode.
    let mut event_modes: BTreeMap<u32, String> = BTreeMap::new();
    let mut referee_modes: BTreeMap<u32, String> = BTreeMap::new();
    let mut episode_ends: Vec<u32> = Vec::new();
    for_each_message(path, mode, |message| {
        match Channel::from_topic(&message.topic) {
            Some(Channel::Percept) => {
                let p: Percept = decode(path, &message)?;
                percepts.insert(p.cycle, p);
            }
            Some(Channel::Action) => {
                let a: Action = decode(path, &message)?;
                actions.insert(a.cycle, a);
            }
            Some(Channel::World) => {
                let w: WorldMode = decode(path, &message)?;
                world_modes.insert(w.cycle, w.play_mode);
            }
            Some(Channel::Events) => {
                let e: PlayEvent = decode(path, &message)?;
                match e.kind {
                    PlayEventKind::PlayMode => {
                        event_modes.insert(e.cycle, e.text);
                    }
                    PlayEventKind::Referee => {
                        if let Some(m) = referee_play_mode(&e.text) {
                            referee_modes.insert(e.cycle, m);
                        }
                    }
                    PlayEventKind::Command => {}
                }
            }
            Some(Channel::Episode) => {
                let e: EpisodeEnd = decode(path, &message)?;
                episode_ends.push(e.last_cycle);
            }
            _ => {}
        }
        Ok(())
    })?;
    episode_ends.sort_unstable();
    let mut out = Vec::with_capacity(percepts.len());
    let mut event_mode: Option<&String> = None;
    let mut referee_mode: Option<&String> = None;
    let mut events = event_modes.iter().peekable();
    let mut referee = referee_modes.iter().peekable();
    for (cycle, percept) in percepts {
        while let Some((_, m)) = events.next_if(|(c, _)| **c <= cycle) {
            event_mode = Some(m);
        }
        while let Some((_, m)) = referee.next_if(|(c, _)| **c <= cycle) {
            referee_mode = Some(m);
        }
        let Some(action) = actions.remove(&cycle) else {
            continue;
        };
        let play_mode = world_modes
            .get(&cycle)
            .or(event_mode)
            .or(referee_mode)
            .cloned();
        // Episode k holds the cycles after the end of episode k - 1 up to its own end.
        let episode = episode_ends.partition_point(|&end| end < cycle);
        out.push(RecordedCycle {
            percept,
            action,
            play_mode,
            episode: u32::try_from(episode).unwrap_or(u32::MAX),
        });
    }
    Ok(out)
}

/// What a repair did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RepairReport {
    /// The session.
    pub id: SessionId,
    /// The rewritten file.
    pub path: PathBuf,
    /// Messages kept.
    pub messages: u64,
    /// Cycles kept.
    pub cycles: u64,
    /// Size before, bytes.
    pub size_before_bytes: u64,
    /// Size after, bytes.
    pub size_after_bytes: u64,
    /// Where the old file stopped being readable, if it did.
    pub stopped_early: Option<String>,
}

impl Store {
    /// Rewrites an interrupted session's file as a valid, indexed MCAP file holding every
    /// message up to its last complete chunk. Complete sessions are never rewritten.
    pub async fn repair_session(&self, id: SessionId) -> Result<RepairReport, StoreError> {
        let row = self.session(id).await?;
        match row.status {
            SessionStatus::Interrupted => {}
            SessionStatus::Complete => {
                return Err(StoreError::WrongStatus {
                    id,
                    status: row.status,
                    reason: "completed sessions are never rewritten",
                })
            }
            SessionStatus::Recording => {
                return Err(StoreError::WrongStatus {
                    id,
                    status: row.status,
                    reason: "it is still being recorded",
                })
            }
            SessionStatus::Deleted => {
                return Err(StoreError::WrongStatus {
                    id,
                    status: row.status,
                    reason: "deleted sessions are not repaired",
                })
            }
        }
        let path = row.mcap_path.clone();
        let mut messages = Vec::new();
        let (size_before_bytes, summary) = match std::fs::metadata(&path) {
            Ok(meta) => {
                let summary = for_each_message(&path, ReadMode::Tolerant, |m| {
                    messages.push(m);
                    Ok(())
                })?;
                (meta.len(), summary)
            }
            // The writer stopped between filing the session's row and creating its file (a
            // kill in that window): the file gets the description the row holds, no cycles.
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                messages.push(session_message(&row)?);
                let summary = ReadSummary {
                    messages: 1,
                    cycles: 0,
                    stopped_early: Some("the file was never created".into()),
                };
                (0, summary)
            }
            Err(e) => return Err(StoreError::io(&path)(e)),
        };
        let mut episodes = Vec::new();
        for message in &messages {
            if message.topic == Channel::Episode.topic() {
                episodes.push(decode::<EpisodeEnd>(&path, message)?);
            }
        }
        let tmp = path.with_extension("mcap.repair-tmp");
        let size_after_bytes = match write_messages(&tmp, &messages) {
            Ok(size) => size,
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                return Err(e);
            }
        };
        std::fs::rename(&tmp, &path).map_err(StoreError::io(&path))?;
        if let Some(dir) = path.parent() {
            // The rename is durable once the directory is synced; a failure leaves the file
            // whole under one of its two names, so it is logged, not returned.
            if let Err(e) = std::fs::File::open(dir).and_then(|d| d.sync_all()) {
                tracing::warn!(dir = %dir.display(), error = %e, "syncing the directory after a repair");
            }
        }
        for episode in &episodes {
            self.insert_episode(id, episode).await?;
        }
        self.mark_repaired(id, summary.cycles, size_after_bytes)
            .await?;
        Ok(RepairReport {
            id,
            path,
            messages: summary.messages,
            cycles: summary.cycles,
            size_before_bytes,
            size_after_bytes,
            stopped_early: summary.stopped_early,
        })
    }
}

/// The `/session` message of `row`, as its recorder would have written it first.
fn session_message(row: &crate::SessionRow) -> Result<ReadMessage, StoreError> {
    let metadata = crate::schema::SessionMetadata {
        schema_version: crate::schema::SCHEMA_VERSION,
        session_id: row.id,
        kind: row.kind,
        scenario: row.scenario.clone(),
        seed: row.seed,
        policy: row.policy.clone(),
        rule_set_version: row.rule_set_version,
        server: row.server.clone(),
        controlled: row.controlled,
        started_at_ms: row.started_at_ms,
        tags: row.tags.clone(),
        cycle_messages: true,
    };
    let data = serde_json::to_vec(&metadata).map_err(|e| StoreError::BadRecord {
        id: row.id,
        reason: format!("/session does not serialise: {e}"),
    })?;
    let channel = Channel::Session;
    Ok(ReadMessage {
        topic: channel.topic().to_string(),
        schema: Some(Arc::new((
            channel.schema_name().to_string(),
            "jsonschema".to_string(),
            channel.schema_text().as_bytes().to_vec(),
        ))),
        message_encoding: "json".to_string(),
        sequence: 0,
        log_time_ns: 0,
        publish_time_ns: 0,
        data,
    })
}

/// Writes `messages` (with their own schemas and channels) as a new finished MCAP file.
fn write_messages(path: &Path, messages: &[ReadMessage]) -> Result<u64, StoreError> {
    let file = std::fs::File::options()
        .write(true)
        .create(true)
        .truncate(true)
        .open(path)
        .map_err(StoreError::io(path))?;
    let config = RecorderConfig::default();
    let io = |e: std::io::Error| StoreError::io(path)(e);
    // The recorder's own writer: a repaired file is laid out as a recorded one.
    let mut writer = ChunkedWriter::new(
        std::io::BufWriter::new(file),
        PROFILE,
        LIBRARY,
        i32::try_from(config.zstd_level).unwrap_or(1),
        usize::try_from(config.chunk_size_bytes).unwrap_or(usize::MAX),
    )
    .map_err(&io)?;
    let mut channel_ids: BTreeMap<String, u16> = BTreeMap::new();
    for message in messages {
        let channel_id = match channel_ids.get(&message.topic) {
            Some(id) => *id,
            None => {
                let schema_id = match message.schema.as_deref() {
                    Some((name, encoding, data)) => {
                        writer.add_schema(name, encoding, data).map_err(&io)?
                    }
                    None => 0,
                };
                let id = writer
                    .add_channel(schema_id, &message.topic, &message.message_encoding)
                    .map_err(&io)?;
                channel_ids.insert(message.topic.clone(), id);
                id
            }
        };
        writer
            .write_message(
                &mcap::records::MessageHeader {
                    channel_id,
                    sequence: message.sequence,
                    log_time: message.log_time_ns,
                    publish_time: message.publish_time_ns,
                },
                &message.data,
            )
            .map_err(&io)?;
    }
    let file = writer
        .finish()
        .map_err(&io)?
        .into_inner()
        .map_err(|e| StoreError::io(path)(e.into_error()))?;
    file.sync_all().map_err(StoreError::io(path))?;
    Ok(file.metadata().map_err(StoreError::io(path))?.len())
}
