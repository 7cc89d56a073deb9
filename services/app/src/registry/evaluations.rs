//! Evaluations (migrations 0002 and 0004) and the matches that judged each rule-set version.

use super::*;

/// The id of an evaluation (`evaluations.id`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct EvaluationId(pub i64);

impl fmt::Display for EvaluationId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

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

/// An evaluation row's columns, as `concat!` takes them.
macro_rules! evaluation_columns {
    () => {
        "id, rule_set_version, baseline_version, job_id, status, summary, created_at_ms, \
         finished_at_ms"
    };
}

/// The columns of a row, as `concat!` takes them (static SQL: no query text is built at
/// run time).
macro_rules! match_columns {
    () => {
        "id, evaluation_id, rule_set_version, session_id, scenario, seed, \
    score, goals_for, goals_against, flaws, cycles, outcome, created_at_ms"
    };
}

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

impl Registry {
    /// Starts an evaluation.
    pub async fn create_evaluation(
        &self,
        v: RuleSetVersion,
        baseline: Option<RuleSetVersion>,
        job: Option<JobId>,
    ) -> Result<EvaluationId, AppError> {
        let (id,): (i64,) = sqlx::query_as(
            "INSERT INTO evaluations (rule_set_version, baseline_version, job_id, status, \
             created_at_ms) VALUES ($1, $2, $3, 'running', $4) RETURNING id",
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
            "UPDATE evaluations SET status = $1, summary = $2, finished_at_ms = $3 WHERE id = $4",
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
        let raw: Option<RawEvaluation> = sqlx::query_as(concat!(
            "SELECT ",
            evaluation_columns!(),
            " FROM evaluations WHERE id = $1"
        ))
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
        let raws: Vec<RawEvaluation> = sqlx::query_as(concat!(
            "SELECT ",
            evaluation_columns!(),
            " FROM evaluations WHERE ($1 IS NULL OR rule_set_version = $2) \
             ORDER BY id DESC LIMIT $3 OFFSET $4"
        ))
        .bind(of.map(|v| i64::from(v.0)))
        .bind(of.map(|v| i64::from(v.0)))
        .bind(i64::from(page.limit))
        .bind(i64::from(page.offset))
        .fetch_all(self.pool())
        .await
        .map_err(db)?;
        Ok(raws.into_iter().map(RawEvaluation::into_row).collect())
    }

    /// Matches, oldest first, filtered by evaluation and/or rule set.
    pub async fn matches(
        &self,
        evaluation: Option<EvaluationId>,
        of: Option<RuleSetVersion>,
        page: Page,
    ) -> Result<Vec<MatchRow>, AppError> {
        let sql = concat!(
            "SELECT ",
            match_columns!(),
            " FROM matches WHERE ($1 IS NULL OR evaluation_id = $2) AND \
             ($3 IS NULL OR rule_set_version = $4) ORDER BY id LIMIT $5 OFFSET $6"
        );
        let raws: Vec<RawMatch> = sqlx::query_as(sql)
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
        let sql = concat!(
            "SELECT ",
            match_columns!(),
            " FROM matches WHERE rule_set_version = $1 AND scenario = $2 AND \
             seed = $3 ORDER BY id DESC LIMIT 1"
        );
        let raw: Option<RawMatch> = sqlx::query_as(sql)
            .bind(i64::from(v.0))
            .bind(scenario)
            .bind(seed as i64)
            .fetch_optional(self.pool())
            .await
            .map_err(db)?;
        Ok(raw.map(RawMatch::into_row))
    }
}
