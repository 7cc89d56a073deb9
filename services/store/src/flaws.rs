//! Flaw persistence and statistics: storing detected flaws with the rules that fired inside
//! them, replacing a session's flaws in one transaction (rescans), reading a session's cycles
//! back for a rescan, and the stats queries over the `flaw_stats_by_*` views (0003's semantics;
//! since `migrations/0005_flaw_stat_totals.sql` they read running totals that triggers keep
//! up to date on every session, episode, flaw and flaw-rule change, so a query costs a few
//! rows per group, not a pass over every session).
//!
//! The detectors themselves live in the pure `touchline-flaws` crate; this module knows only
//! the stored shape, so kinds travel as their stored names (checked against [`FLAW_KINDS`]).

use crate::reader::{for_each_message, ReadMessage, ReadMode, ReadSummary};
use crate::schema::{
    Action, Channel, CycleRecord, EpisodeEnd, Percept, PlayEvent, RuleFired, SessionKind,
    SessionMetadata, WorldState,
};
use crate::{time, RuleSetVersion, SessionId, SessionStatus, Store, StoreError};
use serde::Serialize;
use sqlx::{QueryBuilder, Sqlite};
use std::fmt;
use std::path::Path;

/// The stored flaw kinds, exactly as the `flaws.kind` CHECK constraint allows them.
pub const FLAW_KINDS: [&str; 4] = ["kick-forever", "turn-cycle", "collision-stuck", "no-effect"];

/// The catalogue id of one stored flaw (`flaws.id`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(transparent)]
pub struct FlawId(pub i64);

impl fmt::Display for FlawId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// How often one rule fired inside a flaw's window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub struct FlawRuleCount {
    /// The rule set of the rule.
    pub rule_set_version: RuleSetVersion,
    /// 0-based position of the rule in its list.
    pub rule_index: u32,
    /// Cycles of the window in which it fired.
    pub fired_count: u32,
}

/// A detected flaw, about to be stored.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NewFlaw {
    /// One of [`FLAW_KINDS`].
    pub kind: String,
    /// First cycle of the window.
    pub first_cycle: u32,
    /// Last cycle of the window (inclusive).
    pub last_cycle: u32,
    /// The rules that fired inside the window.
    pub rules: Vec<FlawRuleCount>,
}

/// A stored flaw.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FlawRow {
    /// Catalogue id.
    pub id: FlawId,
    /// Its session.
    pub session_id: SessionId,
    /// The episode (trial) holding its first cycle, when the session has one.
    pub episode_index: Option<u32>,
    /// One of [`FLAW_KINDS`].
    pub kind: String,
    /// First cycle of the window.
    pub first_cycle: u32,
    /// Last cycle of the window (inclusive).
    pub last_cycle: u32,
    /// Hash of the thresholds the detectors ran with.
    pub config_hash: Option<String>,
    /// When it was stored, Unix ms.
    pub detected_at_ms: i64,
    /// The rules that fired inside the window, ordered by rule.
    pub rules: Vec<FlawRuleCount>,
}

/// What a replacement did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ReplaceReport {
    /// The session.
    pub session_id: SessionId,
    /// Flaws removed.
    pub removed: u64,
    /// Flaws inserted.
    pub inserted: u64,
}

/// The grouping of a stats query.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlawGroupBy {
    /// By the rule set's version.
    Version,
    /// By scenario.
    Scenario,
    /// By flaw kind.
    Kind,
    /// By rule (rule set version and index) that fired inside the flaw.
    Rule,
}

impl FlawGroupBy {
    /// The command-line and JSON name.
    pub fn as_str(self) -> &'static str {
        match self {
            FlawGroupBy::Version => "version",
            FlawGroupBy::Scenario => "scenario",
            FlawGroupBy::Kind => "kind",
            FlawGroupBy::Rule => "rule",
        }
    }
}

/// Which flaws a stats query counts and how it groups them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FlawStatsQuery {
    /// The grouping.
    pub by: FlawGroupBy,
    /// Only sessions of this kind; `None` counts every kind.
    pub session_kind: Option<SessionKind>,
}

/// The key of one stats row.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(untagged)]
pub enum FlawGroupKey {
    /// A rule set version; `None` for sessions without a rule set.
    Version(Option<RuleSetVersion>),
    /// A scenario name.
    Scenario(String),
    /// A flaw kind name.
    Kind(String),
    /// A rule.
    Rule {
        /// Its rule set.
        rule_set_version: RuleSetVersion,
        /// Its position in the list.
        rule_index: u32,
    },
}

impl fmt::Display for FlawGroupKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FlawGroupKey::Version(Some(v)) => write!(f, "{v}"),
            FlawGroupKey::Version(None) => f.write_str("-"),
            FlawGroupKey::Scenario(s) | FlawGroupKey::Kind(s) => f.write_str(s),
            FlawGroupKey::Rule {
                rule_set_version,
                rule_index,
            } => write!(f, "{rule_set_version}:{rule_index}"),
        }
    }
}

/// One group of a stats query.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlawStatRow {
    /// The group.
    pub key: FlawGroupKey,
    /// Flaws in the group.
    pub flaws: u64,
    /// Cycles of the group's sessions.
    pub cycles: u64,
    /// Trials (episodes; a session without episodes is one trial) of the group's sessions.
    pub trials: u64,
    /// Trials with at least one of the group's flaws.
    pub trials_with_flaw: u64,
}

impl FlawStatRow {
    /// Flaws per 1,000 cycles (0 when there are no cycles).
    pub fn flaws_per_1000_cycles(&self) -> f64 {
        if self.cycles == 0 {
            0.0
        } else {
            self.flaws as f64 * 1000.0 / self.cycles as f64
        }
    }

    /// Share of trials with a flaw, in [0, 1] (0 when there are no trials).
    pub fn share_of_trials_with_flaw(&self) -> f64 {
        if self.trials == 0 {
            0.0
        } else {
            self.trials_with_flaw as f64 / self.trials as f64
        }
    }
}

/// A rule that fires inside flaw windows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct TopFlawRule {
    /// Its rule set.
    pub rule_set_version: RuleSetVersion,
    /// Its position in the list.
    pub rule_index: u32,
    /// Cycles inside flaw windows in which it fired.
    pub fired_count: u64,
    /// Flaws in whose window it fired.
    pub flaws: u64,
}

/// One item of a session file, in file order, as a rescan needs it.
#[derive(Debug, Clone, PartialEq)]
pub enum SessionItem {
    /// The `/session` message.
    Metadata(SessionMetadata),
    /// One whole cycle (its `/world`, `/percept`, `/action`, `/rule` and `/events`).
    Cycle(CycleRecord),
    /// An `/episode` message: the cycles before it (since the previous one) were a trial.
    EpisodeEnd(EpisodeEnd),
}

/// Runs detectors over a session's cycles for [`Store::rescan_session`]; the caller turns
/// its detectors' flaws into [`NewFlaw`]s.
pub trait SessionDetector {
    /// A session file starts.
    fn begin(&mut self, _metadata: &SessionMetadata) {}
    /// One cycle; returns the flaws it closed.
    fn cycle(&mut self, record: &CycleRecord) -> Vec<NewFlaw>;
    /// An episode or the file ended; returns the flaws still open.
    fn end_segment(&mut self) -> Vec<NewFlaw>;
    /// The hash of the thresholds, stored with every flaw.
    fn config_hash(&self) -> Option<String>;
}

/// What a rescan of one session did.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RescanReport {
    /// The session.
    pub session_id: SessionId,
    /// Cycles read.
    pub cycles: u64,
    /// Flaws removed.
    pub removed: u64,
    /// Flaws inserted.
    pub inserted: u64,
    /// Why a tolerant read of an interrupted session's file stopped early.
    pub stopped_early: Option<String>,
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

/// A cycle being assembled from its messages.
#[derive(Default)]
struct PartialCycle {
    cycle: u32,
    world: Option<WorldState>,
    percept: Option<Percept>,
    action: Option<Action>,
    rule: Option<RuleFired>,
    events: Vec<PlayEvent>,
}

impl PartialCycle {
    /// The whole cycle, when both its percept and action were read (a torn file may end
    /// between them; that cycle is dropped).
    fn into_record(self) -> Option<CycleRecord> {
        Some(CycleRecord {
            cycle: self.cycle,
            world: self.world,
            percept: self.percept?,
            action: self.action?,
            rule: self.rule,
            events: self.events,
        })
    }
}

/// Reads a session file item by item (metadata, whole cycles, episode ends) in file order.
pub fn for_each_session_item(
    path: &Path,
    mode: ReadMode,
    mut visit: impl FnMut(SessionItem) -> Result<(), StoreError>,
) -> Result<ReadSummary, StoreError> {
    let mut pending: Option<PartialCycle> = None;
    let flush = |pending: &mut Option<PartialCycle>,
                 visit: &mut dyn FnMut(SessionItem) -> Result<(), StoreError>|
     -> Result<(), StoreError> {
        match pending.take().and_then(PartialCycle::into_record) {
            Some(record) => visit(SessionItem::Cycle(record)),
            None => Ok(()),
        }
    };
    let summary = for_each_message(path, mode, |message| {
        let Some(channel) = Channel::from_topic(&message.topic) else {
            return Ok(());
        };
        let cycle = match channel {
            Channel::Session => {
                flush(&mut pending, &mut visit)?;
                return visit(SessionItem::Metadata(decode(path, &message)?));
            }
            Channel::Episode => {
                flush(&mut pending, &mut visit)?;
                return visit(SessionItem::EpisodeEnd(decode(path, &message)?));
            }
            // Every cycle message's log time is `cycle × 100 ms` (see the recorder).
            _ => u32::try_from(message.log_time_ns / crate::CYCLE_NS).unwrap_or(u32::MAX),
        };
        if pending.as_ref().is_some_and(|p| p.cycle != cycle) {
            flush(&mut pending, &mut visit)?;
        }
        let p = pending.get_or_insert_with(|| PartialCycle {
            cycle,
            ..PartialCycle::default()
        });
        match channel {
            Channel::World => p.world = Some(decode(path, &message)?),
            Channel::Percept => p.percept = Some(decode(path, &message)?),
            Channel::Action => p.action = Some(decode(path, &message)?),
            Channel::Rule => p.rule = Some(decode(path, &message)?),
            Channel::Events => p.events.push(decode(path, &message)?),
            Channel::Session | Channel::Episode => {}
        }
        Ok(())
    })?;
    flush(&mut pending, &mut visit)?;
    Ok(summary)
}

fn check_kind(kind: &str) -> Result<(), StoreError> {
    if FLAW_KINDS.contains(&kind) {
        Ok(())
    } else {
        Err(StoreError::BadName {
            what: "flaw kind",
            value: kind.to_string(),
            expected: "kick-forever, turn-cycle, collision-stuck, no-effect",
        })
    }
}

fn to_u32(id: SessionId, column: &'static str, value: i64) -> Result<u32, StoreError> {
    u32::try_from(value).map_err(|_| StoreError::BadRow {
        id,
        column,
        value: value.to_string(),
        expected: "a non-negative 32-bit integer",
    })
}

fn to_u64(value: i64) -> u64 {
    u64::try_from(value).unwrap_or(0)
}

#[derive(sqlx::FromRow)]
struct RawFlaw {
    id: i64,
    episode_index: Option<i64>,
    kind: String,
    first_cycle: i64,
    last_cycle: i64,
    config_hash: Option<String>,
    detected_at_ms: i64,
}

#[derive(sqlx::FromRow)]
struct RawStat {
    version: Option<i64>,
    name: Option<String>,
    rule_index: Option<i64>,
    flaws: i64,
    cycles: i64,
    trials: i64,
    trials_with_flaw: i64,
}

impl Store {
    async fn insert_flaws_in(
        &self,
        tx: &mut sqlx::Transaction<'_, Sqlite>,
        id: SessionId,
        config_hash: Option<&str>,
        flaws: &[NewFlaw],
    ) -> Result<Vec<FlawId>, StoreError> {
        let now = time::now_ms();
        let mut ids = Vec::with_capacity(flaws.len());
        for flaw in flaws {
            check_kind(&flaw.kind)?;
            let result = sqlx::query(
                "INSERT INTO flaws (session_id, episode_index, kind, first_cycle, last_cycle, \
                 config_hash, detected_at_ms) VALUES (?1, (SELECT episode_index FROM episodes \
                 WHERE session_id = ?1 AND first_cycle <= ?3 AND last_cycle >= ?3 \
                 ORDER BY episode_index LIMIT 1), ?2, ?3, ?4, ?5, ?6)",
            )
            .bind(id.0)
            .bind(&flaw.kind)
            .bind(i64::from(flaw.first_cycle))
            .bind(i64::from(flaw.last_cycle))
            .bind(config_hash)
            .bind(now)
            .execute(&mut **tx)
            .await
            .map_err(self.db_err())?;
            let flaw_id = result.last_insert_rowid();
            for rule in &flaw.rules {
                sqlx::query(
                    "INSERT INTO flaw_rules (flaw_id, rule_set_version, rule_index, fired_count) \
                     VALUES (?, ?, ?, ?) ON CONFLICT (flaw_id, rule_set_version, rule_index) \
                     DO UPDATE SET fired_count = fired_count + excluded.fired_count",
                )
                .bind(flaw_id)
                .bind(i64::from(rule.rule_set_version.0))
                .bind(i64::from(rule.rule_index))
                .bind(i64::from(rule.fired_count))
                .execute(&mut **tx)
                .await
                .map_err(self.db_err())?;
            }
            ids.push(FlawId(flaw_id));
        }
        Ok(ids)
    }

    /// Adds flaws to a session (live detection while it records). Each flaw is filed under
    /// the episode holding its first cycle when that episode's row exists already, so store
    /// flaws after ending their episode.
    pub async fn insert_flaws(
        &self,
        id: SessionId,
        config_hash: Option<&str>,
        flaws: &[NewFlaw],
    ) -> Result<Vec<FlawId>, StoreError> {
        self.session(id).await?;
        let mut tx = self.pool.begin().await.map_err(self.db_err())?;
        let ids = self
            .insert_flaws_in(&mut tx, id, config_hash, flaws)
            .await?;
        tx.commit().await.map_err(self.db_err())?;
        Ok(ids)
    }

    /// Replaces every flaw of a session by `flaws`, in one transaction: readers see either
    /// the old set or the new one, never a mix or none.
    pub async fn replace_flaws(
        &self,
        id: SessionId,
        config_hash: Option<&str>,
        flaws: &[NewFlaw],
    ) -> Result<ReplaceReport, StoreError> {
        self.session(id).await?;
        let mut tx = self.pool.begin().await.map_err(self.db_err())?;
        // flaw_rules rows go with their flaw (ON DELETE CASCADE; foreign keys are on).
        let removed = sqlx::query("DELETE FROM flaws WHERE session_id = ?")
            .bind(id.0)
            .execute(&mut *tx)
            .await
            .map_err(self.db_err())?
            .rows_affected();
        let ids = self
            .insert_flaws_in(&mut tx, id, config_hash, flaws)
            .await?;
        tx.commit().await.map_err(self.db_err())?;
        Ok(ReplaceReport {
            session_id: id,
            removed,
            inserted: ids.len() as u64,
        })
    }

    /// The flaws of a session, by first cycle.
    pub async fn flaws(&self, id: SessionId) -> Result<Vec<FlawRow>, StoreError> {
        self.session(id).await?;
        let raws: Vec<RawFlaw> = sqlx::query_as(
            "SELECT id, episode_index, kind, first_cycle, last_cycle, config_hash, \
             detected_at_ms FROM flaws WHERE session_id = ? ORDER BY first_cycle, kind, id",
        )
        .bind(id.0)
        .fetch_all(&self.pool)
        .await
        .map_err(self.db_err())?;
        let rules: Vec<(i64, i64, i64, i64)> = sqlx::query_as(
            "SELECT r.flaw_id, r.rule_set_version, r.rule_index, r.fired_count FROM flaw_rules r \
             JOIN flaws f ON f.id = r.flaw_id WHERE f.session_id = ? \
             ORDER BY r.flaw_id, r.rule_set_version, r.rule_index",
        )
        .bind(id.0)
        .fetch_all(&self.pool)
        .await
        .map_err(self.db_err())?;
        raws.into_iter()
            .map(|r| {
                let mut counts = Vec::new();
                for &(flaw_id, version, index, fired) in &rules {
                    if flaw_id == r.id {
                        counts.push(FlawRuleCount {
                            rule_set_version: RuleSetVersion(to_u32(
                                id,
                                "flaw_rules.rule_set_version",
                                version,
                            )?),
                            rule_index: to_u32(id, "flaw_rules.rule_index", index)?,
                            fired_count: to_u32(id, "flaw_rules.fired_count", fired)?,
                        });
                    }
                }
                Ok(FlawRow {
                    id: FlawId(r.id),
                    session_id: id,
                    episode_index: r
                        .episode_index
                        .map(|e| to_u32(id, "flaws.episode_index", e))
                        .transpose()?,
                    kind: r.kind,
                    first_cycle: to_u32(id, "flaws.first_cycle", r.first_cycle)?,
                    last_cycle: to_u32(id, "flaws.last_cycle", r.last_cycle)?,
                    config_hash: r.config_hash,
                    detected_at_ms: r.detected_at_ms,
                    rules: counts,
                })
            })
            .collect()
    }

    /// Flaws per 1,000 cycles and trials with a flaw, grouped as `query` says, from the
    /// `flaw_stats_by_*` views (over the totals of migration 0005); ordered by key.
    pub async fn flaw_stats(&self, query: &FlawStatsQuery) -> Result<Vec<FlawStatRow>, StoreError> {
        let (view, key_columns, group) = match query.by {
            FlawGroupBy::Version => (
                "flaw_stats_by_version",
                "rule_set_version AS version, NULL AS name, NULL AS rule_index",
                "rule_set_version",
            ),
            FlawGroupBy::Scenario => (
                "flaw_stats_by_scenario",
                "NULL AS version, scenario AS name, NULL AS rule_index",
                "scenario",
            ),
            FlawGroupBy::Kind => (
                "flaw_stats_by_kind",
                "NULL AS version, kind AS name, NULL AS rule_index",
                "kind",
            ),
            FlawGroupBy::Rule => (
                "flaw_stats_by_rule",
                "rule_set_version AS version, NULL AS name, rule_index",
                "rule_set_version, rule_index",
            ),
        };
        // Sums over session kinds: each view row is one session kind's share of a group.
        let mut sql: QueryBuilder<Sqlite> = QueryBuilder::new(format!(
            "SELECT {key_columns}, SUM(flaws) AS flaws, SUM(cycles) AS cycles, \
             SUM(trials) AS trials, SUM(trials_with_flaw) AS trials_with_flaw FROM {view}"
        ));
        if let Some(kind) = query.session_kind {
            sql.push(" WHERE session_kind = ").push_bind(kind.as_str());
        }
        sql.push(format!(" GROUP BY {group} ORDER BY {group}"));
        let raws: Vec<RawStat> = sql
            .build_query_as()
            .fetch_all(&self.pool)
            .await
            .map_err(self.db_err())?;
        let bad = |column: &'static str, value: i64| StoreError::BadRow {
            id: SessionId(0),
            column,
            value: value.to_string(),
            expected: "a non-negative 32-bit integer",
        };
        let version = |v: i64| {
            u32::try_from(v)
                .map(RuleSetVersion)
                .map_err(|_| bad("rule_set_version", v))
        };
        raws.into_iter()
            .map(|r| {
                let key = match query.by {
                    FlawGroupBy::Version => {
                        FlawGroupKey::Version(r.version.map(version).transpose()?)
                    }
                    FlawGroupBy::Scenario => FlawGroupKey::Scenario(r.name.unwrap_or_default()),
                    FlawGroupBy::Kind => FlawGroupKey::Kind(r.name.unwrap_or_default()),
                    FlawGroupBy::Rule => {
                        let index = r.rule_index.unwrap_or(-1);
                        FlawGroupKey::Rule {
                            rule_set_version: version(r.version.unwrap_or(-1))?,
                            rule_index: u32::try_from(index)
                                .map_err(|_| bad("rule_index", index))?,
                        }
                    }
                };
                Ok(FlawStatRow {
                    key,
                    flaws: to_u64(r.flaws),
                    cycles: to_u64(r.cycles),
                    trials: to_u64(r.trials),
                    trials_with_flaw: to_u64(r.trials_with_flaw),
                })
            })
            .collect()
    }

    /// The rules that fire most often inside flaw windows, most first (ties by rule).
    pub async fn top_flaw_rules(
        &self,
        session_kind: Option<SessionKind>,
        limit: u32,
    ) -> Result<Vec<TopFlawRule>, StoreError> {
        let mut sql: QueryBuilder<Sqlite> = QueryBuilder::new(
            "SELECT rule_set_version, rule_index, SUM(fired_count) AS fired, SUM(flaws) AS flaws \
             FROM flaw_stats_by_rule",
        );
        if let Some(kind) = session_kind {
            sql.push(" WHERE session_kind = ").push_bind(kind.as_str());
        }
        sql.push(" GROUP BY rule_set_version, rule_index ORDER BY fired DESC, rule_set_version, rule_index LIMIT ")
            .push_bind(i64::from(limit));
        let rows: Vec<(i64, i64, i64, i64)> = sql
            .build_query_as()
            .fetch_all(&self.pool)
            .await
            .map_err(self.db_err())?;
        Ok(rows
            .into_iter()
            .filter_map(|(version, index, fired, flaws)| {
                Some(TopFlawRule {
                    rule_set_version: RuleSetVersion(u32::try_from(version).ok()?),
                    rule_index: u32::try_from(index).ok()?,
                    fired_count: to_u64(fired),
                    flaws: to_u64(flaws),
                })
            })
            .collect())
    }

    /// Re-runs `detector` over a stored session's file and replaces the session's flaws with
    /// what it finds, in one transaction. Sessions still recording or whose file was purged
    /// are refused.
    pub async fn rescan_session(
        &self,
        id: SessionId,
        detector: &mut dyn SessionDetector,
    ) -> Result<RescanReport, StoreError> {
        let row = self.session(id).await?;
        if row.status == SessionStatus::Recording {
            return Err(StoreError::WrongStatus {
                id,
                status: row.status,
                reason: "it is still being recorded (its detectors run live)",
            });
        }
        if row.purged {
            return Err(StoreError::WrongStatus {
                id,
                status: row.status,
                reason: "its file was purged",
            });
        }
        let mut found = Vec::new();
        let mut summary_only = false;
        let summary =
            for_each_session_item(&row.mcap_path, ReadMode::for_status(row.status), |item| {
                match item {
                    SessionItem::Metadata(meta) if !meta.cycle_messages => summary_only = true,
                    SessionItem::Metadata(meta) => detector.begin(&meta),
                    SessionItem::Cycle(record) => found.extend(detector.cycle(&record)),
                    SessionItem::EpisodeEnd(_) => found.extend(detector.end_segment()),
                }
                Ok(())
            })?;
        // A summary's flaws were found live, on cycles the file does not hold: keep them.
        if summary_only {
            return Err(StoreError::SummaryOnly(id));
        }
        found.extend(detector.end_segment());
        let hash = detector.config_hash();
        let report = self.replace_flaws(id, hash.as_deref(), &found).await?;
        Ok(RescanReport {
            session_id: id,
            cycles: summary.cycles,
            removed: report.removed,
            inserted: report.inserted,
            stopped_early: summary.stopped_early,
        })
    }
}
