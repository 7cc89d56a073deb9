//! The rule-set registry (migration 0002): versions by content hash, their rules, aliases
//! such as `champion`.

use super::*;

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

/// The columns of a row, as `concat!` takes them (static SQL: no query text is built at
/// run time). `string_agg(… ORDER BY …)` is PostgreSQL's and SQLite's (3.44 on) alike.
macro_rules! rule_set_columns {
    () => {
        "r.version, r.content_hash, r.learner_options, \
    r.dataset_fingerprint, r.dataset_sessions, r.instances, r.cv_accuracy, r.rule_count, \
    r.created_at_ms, r.job_id, (SELECT string_agg(a.alias, ',' ORDER BY a.alias) \
    FROM rule_set_aliases a WHERE a.rule_set_version = r.version) AS aliases"
    };
}

impl Registry {
    /// Registers a rule set under the next version number.
    pub async fn insert_rule_set(&self, new: &NewRuleSet) -> Result<RuleSetVersion, AppError> {
        let (v,): (i64,) = sqlx::query_as(
            "INSERT INTO rule_sets (version, content_hash, learner_options, dataset_fingerprint, \
             dataset_sessions, instances, cv_accuracy, rule_count, rules_text, rules_json, job_id, \
             created_at_ms) VALUES ((SELECT COALESCE(MAX(version), 0) + 1 FROM rule_sets), \
             $1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11) RETURNING version",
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
            "SELECT version FROM rule_sets WHERE content_hash = $1 ORDER BY version DESC LIMIT 1",
        )
        .bind(hash)
        .fetch_optional(self.pool())
        .await
        .map_err(db)?;
        Ok(row.map(|(v,)| version(v)))
    }

    /// Registry entries, newest first.
    pub async fn rule_sets(&self, page: Page) -> Result<Vec<RuleSetRow>, AppError> {
        let sql = concat!(
            "SELECT ",
            rule_set_columns!(),
            " FROM rule_sets r ORDER BY r.version DESC LIMIT $1 OFFSET $2"
        );
        let raws: Vec<RawRuleSet> = sqlx::query_as(sql)
            .bind(i64::from(page.limit))
            .bind(i64::from(page.offset))
            .fetch_all(self.pool())
            .await
            .map_err(db)?;
        Ok(raws.into_iter().map(RawRuleSet::into_row).collect())
    }

    /// One entry.
    pub async fn rule_set(&self, v: RuleSetVersion) -> Result<RuleSetRow, AppError> {
        let sql = concat!(
            "SELECT ",
            rule_set_columns!(),
            " FROM rule_sets r WHERE r.version = $1"
        );
        let raw: Option<RawRuleSet> = sqlx::query_as(sql)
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
            sqlx::query_as("SELECT rules_text, rules_json FROM rule_sets WHERE version = $1")
                .bind(i64::from(v.0))
                .fetch_optional(self.pool())
                .await
                .map_err(db)?;
        row.ok_or_else(|| AppError::NotFound(format!("rule set version {v}")))
    }

    /// The version an alias points at.
    pub async fn alias(&self, alias: &str) -> Result<Option<RuleSetVersion>, AppError> {
        let row: Option<(i64,)> =
            sqlx::query_as("SELECT rule_set_version FROM rule_set_aliases WHERE alias = $1")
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
            "INSERT INTO rule_set_aliases (alias, rule_set_version, updated_at_ms) VALUES ($1, $2, $3) \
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
}
