//! The daemon's catalogue tables (migrations 0002 and 0004): the rule-set registry with its
//! aliases, evaluations and their matches, and persisted jobs.
//!
//! The store crate owns the connection and the migrations; it has no queries for these tables
//! yet, so they live here, all in this one module, until they move into the store.

use crate::error::AppError;
use serde::{Deserialize, Serialize};
use sqlx::SqlitePool;
use std::fmt;
use std::str::FromStr;
use touchline_store::time::now_ms;
use touchline_store::{RuleSetVersion, SessionId, Store};

/// The alias the best rule set so far carries.
pub const CHAMPION: &str = "champion";

/// The id of a persisted job (`jobs.id`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct JobId(pub i64);

impl fmt::Display for JobId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// The id of an evaluation (`evaluations.id`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct EvaluationId(pub i64);

impl fmt::Display for EvaluationId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// How a request names a rule set: a version number or an alias.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RuleSetRef {
    /// `3`.
    Version(RuleSetVersion),
    /// `champion`.
    Alias(String),
}

impl FromStr for RuleSetRef {
    type Err = AppError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if let Some(v) = touchline_store::parse_positive(s).and_then(|v| u32::try_from(v).ok()) {
            return Ok(RuleSetRef::Version(RuleSetVersion(v)));
        }
        // An alias starts with a letter, so nothing that reads like a number (`0x10`, `1e3`,
        // `+1`, `007`) can be one.
        if s.len() <= 64
            && s.starts_with(|c: char| c.is_ascii_alphabetic())
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Ok(RuleSetRef::Alias(s.to_string()));
        }
        Err(AppError::BadInput(format!(
            "rule set `{s}`: expected a version number (1, 2, ...) or an alias such as `champion` (a letter, then letters, digits, `-` or `_`)"
        )))
    }
}

impl fmt::Display for RuleSetRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RuleSetRef::Version(v) => write!(f, "{v}"),
            RuleSetRef::Alias(a) => f.write_str(a),
        }
    }
}

/// What a new registry entry records.
#[derive(Debug, Clone, PartialEq)]
pub struct NewRuleSet {
    /// sha256 of the rule set's canonical JSON.
    pub content_hash: String,
    /// The learner options, JSON.
    pub learner_options: serde_json::Value,
    /// The data set's fingerprint.
    pub dataset_fingerprint: String,
    /// The sessions of the data set.
    pub dataset_sessions: Vec<SessionId>,
    /// Instances trained on.
    pub instances: u64,
    /// Cross-validated accuracy, fraction in [0, 1].
    pub cv_accuracy: Option<f64>,
    /// Rules, the default rule included.
    pub rule_count: u32,
    /// Weka's text of the rules.
    pub rules_text: String,
    /// The rule set's JSON (learner format).
    pub rules_json: String,
    /// The job that trained it.
    pub job_id: Option<JobId>,
}

/// One registry entry.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleSetRow {
    /// Its version.
    pub version: RuleSetVersion,
    /// sha256 of its canonical JSON.
    pub content_hash: String,
    /// The learner options.
    pub learner_options: serde_json::Value,
    /// The data set's fingerprint.
    pub dataset_fingerprint: String,
    /// The data set's sessions.
    pub dataset_sessions: Vec<SessionId>,
    /// Instances trained on.
    pub instances: u64,
    /// Cross-validated accuracy, fraction.
    pub cv_accuracy: Option<f64>,
    /// Rules.
    pub rule_count: u32,
    /// When it was registered, Unix ms.
    pub created_at_ms: i64,
    /// The job that trained it.
    pub job_id: Option<JobId>,
    /// Aliases pointing at it (`champion`).
    pub aliases: Vec<String>,
}

#[derive(sqlx::FromRow)]
struct RawRuleSet {
    version: i64,
    content_hash: String,
    learner_options: String,
    dataset_fingerprint: String,
    dataset_sessions: String,
    instances: i64,
    cv_accuracy: Option<f64>,
    rule_count: i64,
    created_at_ms: i64,
    job_id: Option<i64>,
    aliases: Option<String>,
}

impl RawRuleSet {
    fn into_row(self) -> RuleSetRow {
        RuleSetRow {
            version: RuleSetVersion(u32::try_from(self.version).unwrap_or(0)),
            content_hash: self.content_hash,
            learner_options: serde_json::from_str(&self.learner_options)
                .unwrap_or(serde_json::Value::Null),
            dataset_fingerprint: self.dataset_fingerprint,
            dataset_sessions: serde_json::from_str(&self.dataset_sessions).unwrap_or_default(),
            instances: u64::try_from(self.instances).unwrap_or(0),
            cv_accuracy: self.cv_accuracy,
            rule_count: u32::try_from(self.rule_count).unwrap_or(0),
            created_at_ms: self.created_at_ms,
            job_id: self.job_id.map(JobId),
            aliases: self
                .aliases
                .map(|a| a.split(',').map(str::to_string).collect())
                .unwrap_or_default(),
        }
    }
}

const RULE_SET_COLUMNS: &str = "r.version, r.content_hash, r.learner_options, \
    r.dataset_fingerprint, r.dataset_sessions, r.instances, r.cv_accuracy, r.rule_count, \
    r.created_at_ms, r.job_id, (SELECT group_concat(a.alias, ',') FROM (SELECT alias FROM \
    rule_set_aliases WHERE rule_set_version = r.version ORDER BY alias) a) AS aliases";

/// An evaluation and its summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvaluationRow {
    /// Its id.
    pub id: EvaluationId,
    /// The rule set evaluated.
    pub rule_set_version: RuleSetVersion,
    /// The champion it was compared with.
    pub baseline_version: Option<RuleSetVersion>,
    /// The job that ran it.
    pub job_id: Option<JobId>,
    /// `running`, `complete`, `failed` or `cancelled`.
    pub status: String,
    /// Means, confidence intervals and the decision (JSON).
    pub summary: Option<serde_json::Value>,
    /// When it started, Unix ms.
    pub created_at_ms: i64,
    /// When it ended, Unix ms.
    pub finished_at_ms: Option<i64>,
}

#[derive(sqlx::FromRow)]
struct RawEvaluation {
    id: i64,
    rule_set_version: i64,
    baseline_version: Option<i64>,
    job_id: Option<i64>,
    status: String,
    summary: Option<String>,
    created_at_ms: i64,
    finished_at_ms: Option<i64>,
}

fn version(v: i64) -> RuleSetVersion {
    RuleSetVersion(u32::try_from(v).unwrap_or(0))
}

impl RawEvaluation {
    fn into_row(self) -> EvaluationRow {
        EvaluationRow {
            id: EvaluationId(self.id),
            rule_set_version: version(self.rule_set_version),
            baseline_version: self.baseline_version.map(version),
            job_id: self.job_id.map(JobId),
            status: self.status,
            summary: self.summary.and_then(|s| serde_json::from_str(&s).ok()),
            created_at_ms: self.created_at_ms,
            finished_at_ms: self.finished_at_ms,
        }
    }
}

/// One evaluation episode's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MatchRow {
    /// Its id.
    pub id: i64,
    /// The evaluation it belongs to.
    pub evaluation_id: Option<EvaluationId>,
    /// The rule set that played.
    pub rule_set_version: RuleSetVersion,
    /// The recorded session.
    pub session_id: Option<SessionId>,
    /// `match` or `dribble-static`.
    pub scenario: String,
    /// The seed.
    pub seed: u64,
    /// Goal difference.
    pub score: f64,
    /// Goals scored.
    pub goals_for: u32,
    /// Goals conceded.
    pub goals_against: u32,
    /// Flaws detected in the episode.
    pub flaws: u32,
    /// Cycles played.
    pub cycles: u32,
    /// How it ended (`goal`, `full-time`, ...).
    pub outcome: Option<String>,
    /// When it was stored, Unix ms.
    pub created_at_ms: i64,
}

#[derive(sqlx::FromRow)]
struct RawMatch {
    id: i64,
    evaluation_id: Option<i64>,
    rule_set_version: i64,
    session_id: Option<i64>,
    scenario: String,
    seed: i64,
    score: f64,
    goals_for: i64,
    goals_against: i64,
    flaws: i64,
    cycles: i64,
    outcome: Option<String>,
    created_at_ms: i64,
}

impl RawMatch {
    fn into_row(self) -> MatchRow {
        let u = |v: i64| u32::try_from(v).unwrap_or(0);
        MatchRow {
            id: self.id,
            evaluation_id: self.evaluation_id.map(EvaluationId),
            rule_set_version: version(self.rule_set_version),
            session_id: self.session_id.map(SessionId),
            scenario: self.scenario,
            // Seeds are stored bit for bit, as the store does.
            seed: self.seed as u64,
            score: self.score,
            goals_for: u(self.goals_for),
            goals_against: u(self.goals_against),
            flaws: u(self.flaws),
            cycles: u(self.cycles),
            outcome: self.outcome,
            created_at_ms: self.created_at_ms,
        }
    }
}

const MATCH_COLUMNS: &str = "id, evaluation_id, rule_set_version, session_id, scenario, seed, \
    score, goals_for, goals_against, flaws, cycles, outcome, created_at_ms";

/// What one finished evaluation episode adds.
#[derive(Debug, Clone, PartialEq)]
pub struct NewMatch {
    /// The evaluation.
    pub evaluation_id: EvaluationId,
    /// The rule set that played.
    pub rule_set_version: RuleSetVersion,
    /// The recorded session.
    pub session_id: Option<SessionId>,
    /// The scenario name.
    pub scenario: String,
    /// The seed.
    pub seed: u64,
    /// Goals scored.
    pub goals_for: u32,
    /// Goals conceded.
    pub goals_against: u32,
    /// Flaws detected.
    pub flaws: u32,
    /// Cycles played.
    pub cycles: u32,
    /// How it ended.
    pub outcome: String,
}

/// Where a job is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JobStatus {
    /// Waiting for the worker.
    Queued,
    /// The worker runs it.
    Running,
    /// Done.
    Succeeded,
    /// Gave up (the error says why).
    Failed,
    /// Cancelled by request.
    Cancelled,
}

impl JobStatus {
    /// The stored name.
    pub fn as_str(self) -> &'static str {
        match self {
            JobStatus::Queued => "queued",
            JobStatus::Running => "running",
            JobStatus::Succeeded => "succeeded",
            JobStatus::Failed => "failed",
            JobStatus::Cancelled => "cancelled",
        }
    }

    /// Parses a stored or query name.
    pub fn parse(s: &str) -> Option<JobStatus> {
        [
            JobStatus::Queued,
            JobStatus::Running,
            JobStatus::Succeeded,
            JobStatus::Failed,
            JobStatus::Cancelled,
        ]
        .into_iter()
        .find(|k| k.as_str() == s)
    }

    /// True once the job will never run again.
    pub fn is_final(self) -> bool {
        matches!(
            self,
            JobStatus::Succeeded | JobStatus::Failed | JobStatus::Cancelled
        )
    }
}

/// The kinds of job.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JobKind {
    /// Build a data set, train, evaluate, compare, maybe promote.
    Retrain,
}

impl JobKind {
    /// The stored name.
    pub fn as_str(self) -> &'static str {
        match self {
            JobKind::Retrain => "retrain",
        }
    }

    /// Parses a stored or request name.
    pub fn parse(s: &str) -> Option<JobKind> {
        (s == "retrain").then_some(JobKind::Retrain)
    }
}

/// One persisted job.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JobRow {
    /// Its id.
    pub id: JobId,
    /// Its kind.
    pub kind: JobKind,
    /// Its status.
    pub status: JobStatus,
    /// Its resolved parameters.
    pub params: serde_json::Value,
    /// Fraction done, [0, 1].
    pub progress: f64,
    /// What it is doing now, or how it ended.
    pub message: Option<String>,
    /// Times it was started (a crash and restart counts again).
    pub attempts: u32,
    /// Why it failed.
    pub error: Option<String>,
    /// How far it got.
    pub checkpoint: Option<serde_json::Value>,
    /// What it produced.
    pub result: Option<serde_json::Value>,
    /// A cancel was asked for.
    pub cancel_requested: bool,
    /// Unix ms.
    pub created_at_ms: i64,
    /// Unix ms.
    pub started_at_ms: Option<i64>,
    /// Unix ms.
    pub updated_at_ms: i64,
    /// Unix ms.
    pub finished_at_ms: Option<i64>,
}

#[derive(sqlx::FromRow)]
struct RawJob {
    id: i64,
    kind: String,
    status: String,
    params: String,
    progress: f64,
    message: Option<String>,
    attempts: i64,
    error: Option<String>,
    checkpoint: Option<String>,
    result: Option<String>,
    cancel_requested: i64,
    created_at_ms: i64,
    started_at_ms: Option<i64>,
    updated_at_ms: i64,
    finished_at_ms: Option<i64>,
}

const JOB_COLUMNS: &str = "id, kind, status, params, progress, message, attempts, error, \
    checkpoint, result, cancel_requested, created_at_ms, started_at_ms, updated_at_ms, \
    finished_at_ms";

impl RawJob {
    fn into_row(self) -> Result<JobRow, AppError> {
        let bad = |what: &str, v: &str| {
            AppError::Internal(format!("job {}: stored {what} `{v}` is unknown", self.id))
        };
        Ok(JobRow {
            id: JobId(self.id),
            kind: JobKind::parse(&self.kind).ok_or_else(|| bad("kind", &self.kind))?,
            status: JobStatus::parse(&self.status).ok_or_else(|| bad("status", &self.status))?,
            params: serde_json::from_str(&self.params).unwrap_or(serde_json::Value::Null),
            progress: self.progress,
            message: self.message,
            attempts: u32::try_from(self.attempts).unwrap_or(0),
            error: self.error,
            checkpoint: self.checkpoint.and_then(|s| serde_json::from_str(&s).ok()),
            result: self.result.and_then(|s| serde_json::from_str(&s).ok()),
            cancel_requested: self.cancel_requested != 0,
            created_at_ms: self.created_at_ms,
            started_at_ms: self.started_at_ms,
            updated_at_ms: self.updated_at_ms,
            finished_at_ms: self.finished_at_ms,
        })
    }
}

/// How the message of a job recorded as skipped begins (`Registry::record_skipped_job`).
pub const SKIPPED_PREFIX: &str = "skipped: ";

/// Paging of list queries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Page {
    /// At most this many rows.
    pub limit: u32,
    /// Skip this many first.
    pub offset: u32,
}

/// The registry over one store's catalogue.
#[derive(Debug, Clone)]
pub struct Registry {
    store: Store,
}

fn db(e: sqlx::Error) -> AppError {
    AppError::Database(e.to_string())
}

fn json(v: &impl Serialize) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}

impl Registry {
    /// The registry of `store`.
    pub fn new(store: Store) -> Registry {
        Registry { store }
    }

    /// The store.
    pub fn store(&self) -> &Store {
        &self.store
    }

    fn pool(&self) -> &SqlitePool {
        self.store.pool()
    }

    // ---- rule sets -------------------------------------------------------------------------

    /// Registers a rule set under the next version number.
    pub async fn insert_rule_set(&self, new: &NewRuleSet) -> Result<RuleSetVersion, AppError> {
        let (v,): (i64,) = sqlx::query_as(
            "INSERT INTO rule_sets (version, content_hash, learner_options, dataset_fingerprint, \
             dataset_sessions, instances, cv_accuracy, rule_count, rules_text, rules_json, job_id, \
             created_at_ms) VALUES ((SELECT COALESCE(MAX(version), 0) + 1 FROM rule_sets), \
             ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING version",
        )
        .bind(&new.content_hash)
        .bind(json(&new.learner_options))
        .bind(&new.dataset_fingerprint)
        .bind(json(&new.dataset_sessions))
        .bind(i64::try_from(new.instances).unwrap_or(i64::MAX))
        .bind(new.cv_accuracy)
        .bind(i64::from(new.rule_count))
        .bind(&new.rules_text)
        .bind(&new.rules_json)
        .bind(new.job_id.map(|j| j.0))
        .bind(now_ms())
        .fetch_one(self.pool())
        .await
        .map_err(db)?;
        Ok(version(v))
    }

    /// The version of a rule set given as a file (`--policy rules:FILE`): the registered one
    /// with the same content hash, else a new version recording where it came from, so its
    /// sessions record the rule that fired like any registered version's.
    pub async fn register_rule_file(
        &self,
        rules: &touchline_learner::RuleSet,
        source: &str,
    ) -> Result<RuleSetVersion, AppError> {
        let (v, _reused) = self
            .register(&NewRuleSet {
                content_hash: rules.content_hash().0,
                learner_options: serde_json::json!({ "source": "file", "path": source }),
                dataset_fingerprint: String::new(),
                dataset_sessions: Vec::new(),
                instances: 0,
                cv_accuracy: None,
                rule_count: u32::try_from(rules.rules.len()).unwrap_or(u32::MAX),
                rules_text: rules.to_weka_text(),
                rules_json: rules.to_json(),
                job_id: None,
            })
            .await?;
        Ok(v)
    }

    /// The version of `new`'s rules: the registered one with the same content hash (and
    /// true: reused), else a new version.
    pub async fn register(&self, new: &NewRuleSet) -> Result<(RuleSetVersion, bool), AppError> {
        match self.version_with_hash(&new.content_hash).await? {
            Some(v) => Ok((v, true)),
            None => Ok((self.insert_rule_set(new).await?, false)),
        }
    }

    /// The version whose rules have this content hash, if any (the newest).
    pub async fn version_with_hash(&self, hash: &str) -> Result<Option<RuleSetVersion>, AppError> {
        let row: Option<(i64,)> = sqlx::query_as(
            "SELECT version FROM rule_sets WHERE content_hash = ? ORDER BY version DESC LIMIT 1",
        )
        .bind(hash)
        .fetch_optional(self.pool())
        .await
        .map_err(db)?;
        Ok(row.map(|(v,)| version(v)))
    }

    /// Registry entries, newest first.
    pub async fn rule_sets(&self, page: Page) -> Result<Vec<RuleSetRow>, AppError> {
        let sql = format!(
            "SELECT {RULE_SET_COLUMNS} FROM rule_sets r ORDER BY r.version DESC LIMIT ? OFFSET ?"
        );
        let raws: Vec<RawRuleSet> = sqlx::query_as(&sql)
            .bind(i64::from(page.limit))
            .bind(i64::from(page.offset))
            .fetch_all(self.pool())
            .await
            .map_err(db)?;
        Ok(raws.into_iter().map(RawRuleSet::into_row).collect())
    }

    /// One entry.
    pub async fn rule_set(&self, v: RuleSetVersion) -> Result<RuleSetRow, AppError> {
        let sql = format!("SELECT {RULE_SET_COLUMNS} FROM rule_sets r WHERE r.version = ?");
        let raw: Option<RawRuleSet> = sqlx::query_as(&sql)
            .bind(i64::from(v.0))
            .fetch_optional(self.pool())
            .await
            .map_err(db)?;
        raw.map(RawRuleSet::into_row)
            .ok_or_else(|| AppError::NotFound(format!("rule set version {v}")))
    }

    /// Weka's text and the JSON of a rule set.
    pub async fn rule_set_rules(
        &self,
        v: RuleSetVersion,
    ) -> Result<(String, Option<String>), AppError> {
        let row: Option<(String, Option<String>)> =
            sqlx::query_as("SELECT rules_text, rules_json FROM rule_sets WHERE version = ?")
                .bind(i64::from(v.0))
                .fetch_optional(self.pool())
                .await
                .map_err(db)?;
        row.ok_or_else(|| AppError::NotFound(format!("rule set version {v}")))
    }

    /// The version an alias points at.
    pub async fn alias(&self, alias: &str) -> Result<Option<RuleSetVersion>, AppError> {
        let row: Option<(i64,)> =
            sqlx::query_as("SELECT rule_set_version FROM rule_set_aliases WHERE alias = ?")
                .bind(alias)
                .fetch_optional(self.pool())
                .await
                .map_err(db)?;
        Ok(row.map(|(v,)| version(v)))
    }

    /// Points `alias` at `v`.
    pub async fn set_alias(&self, alias: &str, v: RuleSetVersion) -> Result<(), AppError> {
        self.rule_set(v).await?;
        sqlx::query(
            "INSERT INTO rule_set_aliases (alias, rule_set_version, updated_at_ms) VALUES (?, ?, ?) \
             ON CONFLICT (alias) DO UPDATE SET rule_set_version = excluded.rule_set_version, \
             updated_at_ms = excluded.updated_at_ms",
        )
        .bind(alias)
        .bind(i64::from(v.0))
        .bind(now_ms())
        .execute(self.pool())
        .await
        .map_err(db)?;
        Ok(())
    }

    /// The version a reference names; unknown versions and aliases are [`AppError::NotFound`].
    pub async fn resolve(&self, r: &RuleSetRef) -> Result<RuleSetVersion, AppError> {
        match r {
            RuleSetRef::Version(v) => Ok(self.rule_set(*v).await?.version),
            RuleSetRef::Alias(a) => self
                .alias(a)
                .await?
                .ok_or_else(|| AppError::NotFound(format!("rule set alias `{a}`"))),
        }
    }

    // ---- evaluations and matches -----------------------------------------------------------

    /// Starts an evaluation.
    pub async fn create_evaluation(
        &self,
        v: RuleSetVersion,
        baseline: Option<RuleSetVersion>,
        job: Option<JobId>,
    ) -> Result<EvaluationId, AppError> {
        let (id,): (i64,) = sqlx::query_as(
            "INSERT INTO evaluations (rule_set_version, baseline_version, job_id, status, \
             created_at_ms) VALUES (?, ?, ?, 'running', ?) RETURNING id",
        )
        .bind(i64::from(v.0))
        .bind(baseline.map(|b| i64::from(b.0)))
        .bind(job.map(|j| j.0))
        .bind(now_ms())
        .fetch_one(self.pool())
        .await
        .map_err(db)?;
        Ok(EvaluationId(id))
    }

    /// Ends an evaluation with its summary.
    pub async fn finish_evaluation(
        &self,
        id: EvaluationId,
        status: &str,
        summary: Option<&serde_json::Value>,
    ) -> Result<(), AppError> {
        sqlx::query(
            "UPDATE evaluations SET status = ?, summary = ?, finished_at_ms = ? WHERE id = ?",
        )
        .bind(status)
        .bind(summary.map(json))
        .bind(now_ms())
        .bind(id.0)
        .execute(self.pool())
        .await
        .map_err(db)?;
        Ok(())
    }

    /// One evaluation.
    pub async fn evaluation(&self, id: EvaluationId) -> Result<EvaluationRow, AppError> {
        let raw: Option<RawEvaluation> = sqlx::query_as(
            "SELECT id, rule_set_version, baseline_version, job_id, status, summary, \
             created_at_ms, finished_at_ms FROM evaluations WHERE id = ?",
        )
        .bind(id.0)
        .fetch_optional(self.pool())
        .await
        .map_err(db)?;
        raw.map(RawEvaluation::into_row)
            .ok_or_else(|| AppError::NotFound(format!("evaluation {id}")))
    }

    /// Evaluations, newest first, optionally of one rule set.
    pub async fn evaluations(
        &self,
        of: Option<RuleSetVersion>,
        page: Page,
    ) -> Result<Vec<EvaluationRow>, AppError> {
        let raws: Vec<RawEvaluation> = sqlx::query_as(
            "SELECT id, rule_set_version, baseline_version, job_id, status, summary, \
             created_at_ms, finished_at_ms FROM evaluations WHERE (? IS NULL OR rule_set_version = ?) \
             ORDER BY id DESC LIMIT ? OFFSET ?",
        )
        .bind(of.map(|v| i64::from(v.0)))
        .bind(of.map(|v| i64::from(v.0)))
        .bind(i64::from(page.limit))
        .bind(i64::from(page.offset))
        .fetch_all(self.pool())
        .await
        .map_err(db)?;
        Ok(raws.into_iter().map(RawEvaluation::into_row).collect())
    }

    /// Stores one evaluation episode (once: a second insert of the same episode is ignored).
    pub async fn insert_match(&self, m: &NewMatch) -> Result<(), AppError> {
        sqlx::query(
            "INSERT OR IGNORE INTO matches (evaluation_id, rule_set_version, session_id, scenario, \
             seed, score, goals_for, goals_against, flaws, cycles, outcome, created_at_ms) \
             VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(m.evaluation_id.0)
        .bind(i64::from(m.rule_set_version.0))
        .bind(m.session_id.map(|s| s.0))
        .bind(&m.scenario)
        .bind(m.seed as i64)
        .bind(f64::from(m.goals_for) - f64::from(m.goals_against))
        .bind(i64::from(m.goals_for))
        .bind(i64::from(m.goals_against))
        .bind(i64::from(m.flaws))
        .bind(i64::from(m.cycles))
        .bind(&m.outcome)
        .bind(now_ms())
        .execute(self.pool())
        .await
        .map_err(db)?;
        Ok(())
    }

    /// Matches, oldest first, filtered by evaluation and/or rule set.
    pub async fn matches(
        &self,
        evaluation: Option<EvaluationId>,
        of: Option<RuleSetVersion>,
        page: Page,
    ) -> Result<Vec<MatchRow>, AppError> {
        let sql = format!(
            "SELECT {MATCH_COLUMNS} FROM matches WHERE (? IS NULL OR evaluation_id = ?) AND \
             (? IS NULL OR rule_set_version = ?) ORDER BY id LIMIT ? OFFSET ?"
        );
        let raws: Vec<RawMatch> = sqlx::query_as(&sql)
            .bind(evaluation.map(|e| e.0))
            .bind(evaluation.map(|e| e.0))
            .bind(of.map(|v| i64::from(v.0)))
            .bind(of.map(|v| i64::from(v.0)))
            .bind(i64::from(page.limit))
            .bind(i64::from(page.offset))
            .fetch_all(self.pool())
            .await
            .map_err(db)?;
        Ok(raws.into_iter().map(RawMatch::into_row).collect())
    }

    /// The newest stored episode of `v` in `scenario` with `seed` (any evaluation): the
    /// simulation is deterministic, so it can stand in for playing the episode again.
    pub async fn match_for(
        &self,
        v: RuleSetVersion,
        scenario: &str,
        seed: u64,
    ) -> Result<Option<MatchRow>, AppError> {
        let sql = format!(
            "SELECT {MATCH_COLUMNS} FROM matches WHERE rule_set_version = ? AND scenario = ? AND \
             seed = ? ORDER BY id DESC LIMIT 1"
        );
        let raw: Option<RawMatch> = sqlx::query_as(&sql)
            .bind(i64::from(v.0))
            .bind(scenario)
            .bind(seed as i64)
            .fetch_optional(self.pool())
            .await
            .map_err(db)?;
        Ok(raw.map(RawMatch::into_row))
    }

    // ---- jobs ------------------------------------------------------------------------------

    /// Queues a job.
    pub async fn enqueue_job(
        &self,
        kind: JobKind,
        params: &serde_json::Value,
    ) -> Result<JobRow, AppError> {
        self.insert_job(kind, JobStatus::Queued, params, None).await
    }

    /// Inserts a job row: queued (no message), or already finished with `message`. The row
    /// comes back as inserted, in the same statement: a worker may claim a queued job at
    /// once, and the answer describes the job created, not whatever it has become since.
    async fn insert_job(
        &self,
        kind: JobKind,
        status: JobStatus,
        params: &serde_json::Value,
        message: Option<&str>,
    ) -> Result<JobRow, AppError> {
        let now = now_ms();
        let finished = status.is_final();
        let sql = format!(
            "INSERT INTO jobs (kind, status, params, progress, message, created_at_ms, \
             updated_at_ms, finished_at_ms) VALUES (?, ?, ?, ?, ?, ?, ?, ?) \
             RETURNING {JOB_COLUMNS}"
        );
        let raw: RawJob = sqlx::query_as(&sql)
            .bind(kind.as_str())
            .bind(status.as_str())
            .bind(json(params))
            .bind(if finished { 1.0 } else { 0.0 })
            .bind(message)
            .bind(now)
            .bind(now)
            .bind(finished.then_some(now))
            .fetch_one(self.pool())
            .await
            .map_err(db)?;
        raw.into_row()
    }

    /// One job.
    pub async fn job(&self, id: JobId) -> Result<JobRow, AppError> {
        let sql = format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = ?");
        let raw: Option<RawJob> = sqlx::query_as(&sql)
            .bind(id.0)
            .fetch_optional(self.pool())
            .await
            .map_err(db)?;
        raw.ok_or_else(|| AppError::NotFound(format!("job {id}")))?
            .into_row()
    }

    /// Jobs, newest first, optionally in one status.
    pub async fn jobs(
        &self,
        status: Option<JobStatus>,
        page: Page,
    ) -> Result<Vec<JobRow>, AppError> {
        let sql = format!(
            "SELECT {JOB_COLUMNS} FROM jobs WHERE (? IS NULL OR status = ?) ORDER BY id DESC \
             LIMIT ? OFFSET ?"
        );
        let raws: Vec<RawJob> = sqlx::query_as(&sql)
            .bind(status.map(JobStatus::as_str))
            .bind(status.map(JobStatus::as_str))
            .bind(i64::from(page.limit))
            .bind(i64::from(page.offset))
            .fetch_all(self.pool())
            .await
            .map_err(db)?;
        raws.into_iter().map(RawJob::into_row).collect()
    }

    /// Takes the oldest queued job: marks it running and counts the attempt.
    pub async fn claim_next_job(&self) -> Result<Option<JobRow>, AppError> {
        let now = now_ms();
        let row: Option<(i64,)> = sqlx::query_as(
            "UPDATE jobs SET status = 'running', attempts = attempts + 1, \
             started_at_ms = COALESCE(started_at_ms, ?), updated_at_ms = ? \
             WHERE id = (SELECT id FROM jobs WHERE status = 'queued' ORDER BY id LIMIT 1) \
             AND status = 'queued' RETURNING id",
        )
        .bind(now)
        .bind(now)
        .fetch_optional(self.pool())
        .await
        .map_err(db)?;
        match row {
            None => Ok(None),
            Some((id,)) => Ok(Some(self.job(JobId(id)).await?)),
        }
    }

    /// Records progress and the checkpoint of a running job.
    pub async fn job_progress(
        &self,
        id: JobId,
        progress: f64,
        message: &str,
        checkpoint: Option<&serde_json::Value>,
    ) -> Result<(), AppError> {
        sqlx::query(
            "UPDATE jobs SET progress = ?, message = ?, checkpoint = COALESCE(?, checkpoint), \
             updated_at_ms = ? WHERE id = ?",
        )
        .bind(progress.clamp(0.0, 1.0))
        .bind(message)
        .bind(checkpoint.map(json))
        .bind(now_ms())
        .bind(id.0)
        .execute(self.pool())
        .await
        .map_err(db)?;
        Ok(())
    }

    /// Ends a job.
    pub async fn finish_job(
        &self,
        id: JobId,
        status: JobStatus,
        message: &str,
        result: Option<&serde_json::Value>,
        error: Option<&str>,
    ) -> Result<(), AppError> {
        let now = now_ms();
        sqlx::query(
            "UPDATE jobs SET status = ?, message = ?, result = COALESCE(?, result), error = ?, \
             progress = CASE WHEN ? = 'succeeded' THEN 1 ELSE progress END, \
             updated_at_ms = ?, finished_at_ms = ? WHERE id = ?",
        )
        .bind(status.as_str())
        .bind(message)
        .bind(result.map(json))
        .bind(error)
        .bind(status.as_str())
        .bind(now)
        .bind(now)
        .bind(id.0)
        .execute(self.pool())
        .await
        .map_err(db)?;
        Ok(())
    }

    /// Puts a running job back in the queue (after a crash): it resumes from its checkpoint.
    pub async fn requeue_job(&self, id: JobId, message: &str) -> Result<(), AppError> {
        self.requeue(id, message, false).await
    }

    /// Queues a job the daemon's own clean shutdown stopped, giving back the attempt its start
    /// took: `jobs.max_attempts` counts the starts a crash cut short, and a daemon restarted
    /// cleanly during a long job must not fail it.
    pub async fn requeue_after_shutdown(&self, id: JobId) -> Result<(), AppError> {
        self.requeue(
            id,
            "interrupted by shutdown: it resumes at the next start",
            true,
        )
        .await
    }

    async fn requeue(
        &self,
        id: JobId,
        message: &str,
        give_back_attempt: bool,
    ) -> Result<(), AppError> {
        sqlx::query(
            "UPDATE jobs SET status = 'queued', attempts = MAX(attempts - ?, 0), message = ?, \
             updated_at_ms = ? WHERE id = ? AND status = 'running'",
        )
        .bind(i64::from(give_back_attempt))
        .bind(message)
        .bind(now_ms())
        .bind(id.0)
        .execute(self.pool())
        .await
        .map_err(db)?;
        Ok(())
    }

    /// Cancels a job: a queued one at once, a running one at its next checkpoint.
    pub async fn cancel_job(&self, id: JobId) -> Result<JobRow, AppError> {
        let job = self.job(id).await?;
        let now = now_ms();
        match job.status {
            JobStatus::Queued => {
                sqlx::query(
                    "UPDATE jobs SET status = 'cancelled', cancel_requested = 1, \
                     message = 'cancelled before it started', updated_at_ms = ?, \
                     finished_at_ms = ? WHERE id = ? AND status = 'queued'",
                )
                .bind(now)
                .bind(now)
                .bind(id.0)
                .execute(self.pool())
                .await
                .map_err(db)?;
            }
            JobStatus::Running => {
                sqlx::query("UPDATE jobs SET cancel_requested = 1, updated_at_ms = ? WHERE id = ?")
                    .bind(now)
                    .bind(id.0)
                    .execute(self.pool())
                    .await
                    .map_err(db)?;
            }
            status => {
                return Err(AppError::Conflict(format!(
                    "job {id} is already {}: only queued or running jobs can be cancelled",
                    status.as_str()
                )))
            }
        }
        self.job(id).await
    }

    /// Whether a cancel was asked for.
    pub async fn cancel_requested(&self, id: JobId) -> Result<bool, AppError> {
        let row: Option<(i64,)> = sqlx::query_as("SELECT cancel_requested FROM jobs WHERE id = ?")
            .bind(id.0)
            .fetch_optional(self.pool())
            .await
            .map_err(db)?;
        Ok(row.is_some_and(|(c,)| c != 0))
    }

    /// After a crash: every job left `running` is queued again to resume from its checkpoint,
    /// or failed once it has been started `max_attempts` times. Returns (resumed, failed).
    pub async fn recover_jobs(
        &self,
        max_attempts: u32,
    ) -> Result<(Vec<JobId>, Vec<JobId>), AppError> {
        let rows: Vec<(i64, i64)> =
            sqlx::query_as("SELECT id, attempts FROM jobs WHERE status = 'running' ORDER BY id")
                .fetch_all(self.pool())
                .await
                .map_err(db)?;
        let (mut resumed, mut failed) = (Vec::new(), Vec::new());
        for (id, attempts) in rows {
            if attempts >= i64::from(max_attempts) {
                self.finish_job(
                    JobId(id),
                    JobStatus::Failed,
                    "gave up after repeated crashes",
                    None,
                    Some(&format!(
                        "the daemon stopped during this job {attempts} times"
                    )),
                )
                .await?;
                failed.push(JobId(id));
            } else {
                self.requeue_job(JobId(id), "the daemon stopped during this job: resuming")
                    .await?;
                resumed.push(JobId(id));
            }
        }
        Ok((resumed, failed))
    }

    /// The newest retrain that ran to its end (not one recorded as skipped): its id and when
    /// it was queued.
    pub async fn last_retrain(&self) -> Result<Option<(JobId, i64)>, AppError> {
        let row: Option<(i64, i64)> = sqlx::query_as(
            "SELECT id, created_at_ms FROM jobs WHERE kind = 'retrain' AND status = 'succeeded' \
             AND (message IS NULL OR substr(message, 1, length(?1)) != ?1) \
             ORDER BY id DESC LIMIT 1",
        )
        .bind(SKIPPED_PREFIX)
        .fetch_optional(self.pool())
        .await
        .map_err(db)?;
        Ok(row.map(|(id, ms)| (JobId(id), ms)))
    }

    /// How many sessions of `kind` started after `after_ms` (Unix milliseconds).
    pub async fn sessions_started_after(
        &self,
        kind: touchline_store::schema::SessionKind,
        after_ms: i64,
    ) -> Result<i64, AppError> {
        let (n,): (i64,) = sqlx::query_as(
            "SELECT COUNT(*) FROM sessions WHERE kind = ? AND started_at_ms > ? \
             AND status != 'deleted'",
        )
        .bind(kind.as_str())
        .bind(after_ms)
        .fetch_one(self.pool())
        .await
        .map_err(db)?;
        Ok(n)
    }

    /// Records a job that was not run, and why: it ends at once (`succeeded`, progress 1)
    /// with the message `skipped: REASON`, so the jobs list shows every firing.
    pub async fn record_skipped_job(
        &self,
        kind: JobKind,
        params: &serde_json::Value,
        reason: &str,
    ) -> Result<JobRow, AppError> {
        let message = format!("{SKIPPED_PREFIX}{reason}");
        self.insert_job(kind, JobStatus::Succeeded, params, Some(&message))
            .await
    }

    /// Whether a job of `kind` is queued or running.
    pub async fn job_pending(&self, kind: JobKind) -> Result<bool, AppError> {
        let (n,): (i64,) = sqlx::query_as(
            "SELECT COUNT(*) FROM jobs WHERE kind = ? AND status IN ('queued', 'running')",
        )
        .bind(kind.as_str())
        .fetch_one(self.pool())
        .await
        .map_err(db)?;
        Ok(n > 0)
    }

    /// Whether the catalogue answers (for `/health`).
    pub async fn ping(&self) -> Result<(), AppError> {
        sqlx::query("SELECT 1")
            .execute(self.pool())
            .await
            .map_err(db)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_set_refs_are_versions_or_aliases_that_start_with_a_letter() {
        assert_eq!(
            "7".parse::<RuleSetRef>().ok(),
            Some(RuleSetRef::Version(RuleSetVersion(7)))
        );
        assert_eq!(
            "champion".parse::<RuleSetRef>().ok(),
            Some(RuleSetRef::Alias("champion".into()))
        );
        assert_eq!(
            "paper-69_b".parse::<RuleSetRef>().ok(),
            Some(RuleSetRef::Alias("paper-69_b".into()))
        );
        for bad in ["0", "+1", "0x10", "1e3", "007x", "", "-x", "a b"] {
            let err = bad.parse::<RuleSetRef>().unwrap_err().to_string();
            assert!(err.contains(&format!("rule set `{bad}`")), "{bad:?}: {err}");
        }
    }
}
