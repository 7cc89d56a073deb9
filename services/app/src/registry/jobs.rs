//! Persisted jobs (migrations 0002 and 0004): queue, claim, progress, finish, cancel, recover.

use super::*;

/// The id of a persisted job (`jobs.id`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct JobId(pub i64);

impl fmt::Display for JobId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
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

/// The columns of a row, as `concat!` takes them (static SQL: no query text is built at
/// run time).
macro_rules! job_columns {
    () => {
        "id, kind, status, params, progress, message, attempts, error, \
    checkpoint, result, cancel_requested, created_at_ms, started_at_ms, updated_at_ms, \
    finished_at_ms"
    };
}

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

impl Registry {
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
        let sql = concat!(
            "INSERT INTO jobs (kind, status, params, progress, message, created_at_ms, \
             updated_at_ms, finished_at_ms) VALUES ($1, $2, $3, $4, $5, $6, $7, $8) \
             RETURNING ",
            job_columns!(),
            ""
        );
        let raw: RawJob = sqlx::query_as(sql)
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
        let sql = concat!("SELECT ", job_columns!(), " FROM jobs WHERE id = $1");
        let raw: Option<RawJob> = sqlx::query_as(sql)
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
        let sql = concat!(
            "SELECT ",
            job_columns!(),
            " FROM jobs WHERE ($1 IS NULL OR status = $2) ORDER BY id DESC \
             LIMIT $3 OFFSET $4"
        );
        let raws: Vec<RawJob> = sqlx::query_as(sql)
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
             started_at_ms = COALESCE(started_at_ms, $1), updated_at_ms = $2 \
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
            "UPDATE jobs SET progress = $1, message = $2, checkpoint = COALESCE($3, checkpoint), \
             updated_at_ms = $4 WHERE id = $5",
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
            "UPDATE jobs SET status = $1, message = $2, result = COALESCE($3, result), error = $4, \
             progress = CASE WHEN $5 = 'succeeded' THEN 1 ELSE progress END, \
             updated_at_ms = $6, finished_at_ms = $7 WHERE id = $8",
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
            "UPDATE jobs SET status = 'queued', attempts = CASE WHEN attempts > $1 THEN attempts - $1 ELSE 0 END, message = $2, \
             updated_at_ms = $3 WHERE id = $4 AND status = 'running'",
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
                     message = 'cancelled before it started', updated_at_ms = $1, \
                     finished_at_ms = $2 WHERE id = $3 AND status = 'queued'",
                )
                .bind(now)
                .bind(now)
                .bind(id.0)
                .execute(self.pool())
                .await
                .map_err(db)?;
            }
            JobStatus::Running => {
                sqlx::query(
                    "UPDATE jobs SET cancel_requested = 1, updated_at_ms = $1 WHERE id = $2",
                )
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
        let row: Option<(i64,)> = sqlx::query_as("SELECT cancel_requested FROM jobs WHERE id = $1")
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
             AND (message IS NULL OR substr(message, 1, length($1)) != $1) \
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
            "SELECT COUNT(*) FROM sessions WHERE kind = $1 AND started_at_ms > $2 \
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
            "SELECT COUNT(*) FROM jobs WHERE kind = $1 AND status IN ('queued', 'running')",
        )
        .bind(kind.as_str())
        .fetch_one(self.pool())
        .await
        .map_err(db)?;
        Ok(n > 0)
    }
}
