//! The evaluation episode queue (migration 0007): enqueue an evaluation's episodes, claim one
//! under a lease, renew, release, finish it together with its match, cancel a job's, count.
//!
//! Every statement is portable between SQLite and PostgreSQL (`$n` placeholders, `ON
//! CONFLICT`, `RETURNING`, integers bound as i64, aggregates cast to BIGINT); only the claim
//! differs, and both variants sit side by side in [`QueueDialect`].

use super::*;
use touchline_agent::scenario::ScenarioKind;

/// The id of a queued episode (`evaluation_episodes.id`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct EpisodeId(pub i64);

impl fmt::Display for EpisodeId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// Where a queued episode is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EpisodeState {
    /// Waiting for a worker.
    Queued,
    /// A worker holds it under a lease (claimable again once the lease is past).
    Claimed,
    /// Its match is stored.
    Done,
    /// Playing it failed (the error says why); its job fails.
    Failed,
    /// Its job was cancelled or failed before it was played.
    Cancelled,
}

impl EpisodeState {
    /// The stored name.
    pub fn as_str(self) -> &'static str {
        match self {
            EpisodeState::Queued => "queued",
            EpisodeState::Claimed => "claimed",
            EpisodeState::Done => "done",
            EpisodeState::Failed => "failed",
            EpisodeState::Cancelled => "cancelled",
        }
    }

    /// Parses a stored name.
    pub fn parse(s: &str) -> Option<EpisodeState> {
        [
            EpisodeState::Queued,
            EpisodeState::Claimed,
            EpisodeState::Done,
            EpisodeState::Failed,
            EpisodeState::Cancelled,
        ]
        .into_iter()
        .find(|k| k.as_str() == s)
    }
}

/// One episode to enqueue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NewEpisode {
    /// The rule set that plays.
    pub rule_set_version: RuleSetVersion,
    /// The scenario.
    pub scenario: ScenarioKind,
    /// The seed.
    pub seed: u64,
}

/// A row of the queue.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpisodeRow {
    /// Its id.
    pub id: EpisodeId,
    /// The job whose evaluation it belongs to (its params say how to play it).
    pub job_id: JobId,
    /// The evaluation.
    pub evaluation_id: EvaluationId,
    /// The rule set that plays.
    pub rule_set_version: RuleSetVersion,
    /// The scenario name.
    pub scenario: String,
    /// The seed.
    pub seed: u64,
    /// Its state.
    pub state: EpisodeState,
    /// `host:pid:thread` of the worker that holds (or last held) it.
    pub lease_owner: Option<String>,
    /// When the lease runs out, Unix ms.
    pub lease_expires_at_ms: Option<i64>,
    /// Claims so far (a killed worker's episode is claimed again: 2).
    pub attempts: u32,
    /// Why it failed.
    pub error: Option<String>,
}

#[derive(sqlx::FromRow)]
struct RawEpisode {
    id: i64,
    job_id: i64,
    evaluation_id: i64,
    rule_set_version: i64,
    scenario: String,
    seed: i64,
    state: String,
    lease_owner: Option<String>,
    lease_expires_at_ms: Option<i64>,
    attempts: i64,
    error: Option<String>,
}

impl RawEpisode {
    fn into_row(self) -> Result<EpisodeRow, AppError> {
        let state = EpisodeState::parse(&self.state).ok_or_else(|| {
            AppError::Internal(format!(
                "episode {}: stored state `{}` is unknown",
                self.id, self.state
            ))
        })?;
        Ok(EpisodeRow {
            id: EpisodeId(self.id),
            job_id: JobId(self.job_id),
            evaluation_id: EvaluationId(self.evaluation_id),
            rule_set_version: version(self.rule_set_version),
            scenario: self.scenario,
            // Seeds are stored bit for bit, as the store does.
            seed: self.seed as u64,
            state,
            lease_owner: self.lease_owner,
            lease_expires_at_ms: self.lease_expires_at_ms,
            attempts: u32::try_from(self.attempts).unwrap_or(0),
            error: self.error,
        })
    }
}

/// The columns of a row, as `concat!` takes them (static SQL).
macro_rules! episode_columns {
    () => {
        "id, job_id, evaluation_id, rule_set_version, scenario, seed, state, lease_owner, \
         lease_expires_at_ms, attempts, error"
    };
}

/// Which database's claim statement to use. The rest of the queue's SQL is the same on both.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QueueDialect {
    /// SQLite serialises writers: the claim's `UPDATE … WHERE id = (SELECT … LIMIT 1)` is one
    /// write statement, so no two workers can pick the same row between the select and the
    /// update.
    Sqlite,
    /// PostgreSQL runs claims concurrently: `FOR UPDATE SKIP LOCKED` locks the chosen row for
    /// the statement and makes every other claim pass over it to the next one.
    Postgres,
}

/// What a claim may take: a queued row, or a claimed one whose lease is past and that has
/// not yet been claimed [`MAX_EPISODE_ATTEMPTS`] times; of one evaluation, or of any.
macro_rules! claimable {
    () => {
        "(state = 'queued' OR (state = 'claimed' AND lease_expires_at_ms < $3 AND attempts < $4)) \
         AND ($5 IS NULL OR evaluation_id = $5)"
    };
}

macro_rules! claim_head {
    () => {
        "UPDATE evaluation_episodes SET state = 'claimed', lease_owner = $1, \
         lease_expires_at_ms = $2, attempts = attempts + 1, claimed_at_ms = $3, \
         updated_at_ms = $3 WHERE id = (SELECT id FROM evaluation_episodes WHERE "
    };
}

const CLAIM_SQLITE: &str = concat!(
    claim_head!(),
    claimable!(),
    " ORDER BY id LIMIT 1) RETURNING ",
    episode_columns!()
);

const CLAIM_POSTGRES: &str = concat!(
    claim_head!(),
    claimable!(),
    " ORDER BY id LIMIT 1 FOR UPDATE SKIP LOCKED) RETURNING ",
    episode_columns!()
);

impl QueueDialect {
    /// The claim statement: `$1` owner, `$2` lease expiry, `$3` now, `$4` attempt limit, `$5`
    /// the evaluation or NULL.
    pub fn claim_sql(self) -> &'static str {
        match self {
            QueueDialect::Sqlite => CLAIM_SQLITE,
            QueueDialect::Postgres => CLAIM_POSTGRES,
        }
    }
}

/// Claims an episode may take: past this, an episode whose workers keep dying (one that
/// crashes the process, say) is not handed out again, and its job fails instead of looping.
pub const MAX_EPISODE_ATTEMPTS: u32 = 5;

/// The counts of one evaluation's queued episodes by state.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct EpisodeCounts {
    /// Waiting.
    pub queued: u64,
    /// Held by a worker (leases past included).
    pub claimed: u64,
    /// Played and stored.
    pub done: u64,
    /// Failed.
    pub failed: u64,
    /// Cancelled.
    pub cancelled: u64,
}

impl EpisodeCounts {
    /// Every row.
    pub fn total(&self) -> u64 {
        self.queued + self.claimed + self.done + self.failed + self.cancelled
    }
}

impl Registry {
    /// The claim statement this catalogue's database takes.
    pub fn queue_dialect(&self) -> QueueDialect {
        match self.store().backend() {
            touchline_store::Backend::Sqlite => QueueDialect::Sqlite,
            touchline_store::Backend::Postgres => QueueDialect::Postgres,
        }
    }

    /// Queues `episodes` of `evaluation` (of `job`); an episode already in the queue stays as
    /// it is, so a resumed job enqueues again without doubling anything.
    pub async fn enqueue_episodes(
        &self,
        job: JobId,
        evaluation: EvaluationId,
        episodes: &[NewEpisode],
    ) -> Result<(), AppError> {
        let now = now_ms();
        let mut tx = self.pool().begin().await.map_err(db)?;
        for e in episodes {
            sqlx::query(
                "INSERT INTO evaluation_episodes (job_id, evaluation_id, rule_set_version, \
                 scenario, seed, state, attempts, created_at_ms, updated_at_ms) \
                 VALUES ($1, $2, $3, $4, $5, 'queued', 0, $6, $6) \
                 ON CONFLICT (evaluation_id, rule_set_version, scenario, seed) DO NOTHING",
            )
            .bind(job.0)
            .bind(evaluation.0)
            .bind(i64::from(e.rule_set_version.0))
            .bind(e.scenario.name())
            .bind(e.seed as i64)
            .bind(now)
            .execute(&mut *tx)
            .await
            .map_err(db)?;
        }
        tx.commit().await.map_err(db)?;
        Ok(())
    }

    /// Claims the oldest claimable episode (of `evaluation`, or of any) for `owner` until
    /// `lease_ms` from now, counting the attempt.
    pub async fn claim_episode(
        &self,
        owner: &str,
        lease_ms: i64,
        evaluation: Option<EvaluationId>,
    ) -> Result<Option<EpisodeRow>, AppError> {
        let now = now_ms();
        let raw: Option<RawEpisode> = sqlx::query_as(self.queue_dialect().claim_sql())
            .bind(owner)
            .bind(now.saturating_add(lease_ms))
            .bind(now)
            .bind(i64::from(MAX_EPISODE_ATTEMPTS))
            .bind(evaluation.map(|e| e.0))
            .fetch_optional(self.pool())
            .await
            .map_err(db)?;
        raw.map(RawEpisode::into_row).transpose()
    }

    /// Extends `owner`'s lease of `id` to `lease_ms` from now; false when the lease is no
    /// longer its own (it ran out and another worker took the episode, or it was cancelled).
    pub async fn renew_episode_lease(
        &self,
        id: EpisodeId,
        owner: &str,
        lease_ms: i64,
    ) -> Result<bool, AppError> {
        let now = now_ms();
        let done = sqlx::query(
            "UPDATE evaluation_episodes SET lease_expires_at_ms = $1, updated_at_ms = $2 \
             WHERE id = $3 AND lease_owner = $4 AND state = 'claimed'",
        )
        .bind(now.saturating_add(lease_ms))
        .bind(now)
        .bind(id.0)
        .bind(owner)
        .execute(self.pool())
        .await
        .map_err(db)?;
        Ok(done.rows_affected() > 0)
    }

    /// Gives back `owner`'s claim of `id` unplayed (a worker stopping): it is queued again at
    /// once, and the attempt it took is given back, since nothing went wrong with it.
    pub async fn release_episode(&self, id: EpisodeId, owner: &str) -> Result<(), AppError> {
        sqlx::query(
            "UPDATE evaluation_episodes SET state = 'queued', lease_owner = NULL, \
             lease_expires_at_ms = NULL, attempts = CASE WHEN attempts > 0 THEN attempts - 1 \
             ELSE 0 END, updated_at_ms = $1 WHERE id = $2 AND lease_owner = $3 \
             AND state = 'claimed'",
        )
        .bind(now_ms())
        .bind(id.0)
        .bind(owner)
        .execute(self.pool())
        .await
        .map_err(db)?;
        Ok(())
    }

    /// Stores a played episode's match and marks the episode done, in one transaction. The
    /// match goes in once: an episode played again after its lease ran out (its first worker
    /// was only slow) finds the match there and adds nothing.
    pub async fn finish_episode(&self, id: EpisodeId, m: &NewMatch) -> Result<(), AppError> {
        let now = now_ms();
        let mut tx = self.pool().begin().await.map_err(db)?;
        sqlx::query(
            "INSERT INTO matches (evaluation_id, rule_set_version, session_id, scenario, \
             seed, score, goals_for, goals_against, flaws, cycles, outcome, created_at_ms) \
             VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12) \
             ON CONFLICT (evaluation_id, rule_set_version, scenario, seed) DO NOTHING",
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
        .bind(now)
        .execute(&mut *tx)
        .await
        .map_err(db)?;
        sqlx::query(
            "UPDATE evaluation_episodes SET state = 'done', finished_at_ms = $1, \
             updated_at_ms = $1 WHERE id = $2 AND state IN ('queued', 'claimed')",
        )
        .bind(now)
        .bind(id.0)
        .execute(&mut *tx)
        .await
        .map_err(db)?;
        tx.commit().await.map_err(db)?;
        Ok(())
    }

    /// Marks an episode failed with `error` (playing it failed; its job fails with it).
    pub async fn fail_episode(&self, id: EpisodeId, error: &str) -> Result<(), AppError> {
        let now = now_ms();
        sqlx::query(
            "UPDATE evaluation_episodes SET state = 'failed', error = $1, finished_at_ms = $2, \
             updated_at_ms = $2 WHERE id = $3 AND state IN ('queued', 'claimed')",
        )
        .bind(error)
        .bind(now)
        .bind(id.0)
        .execute(self.pool())
        .await
        .map_err(db)?;
        Ok(())
    }

    /// Fails `evaluation`'s episodes that were claimed [`MAX_EPISODE_ATTEMPTS`] times and
    /// whose last lease ran out too: no worker will take them again.
    pub async fn fail_abandoned_episodes(&self, evaluation: EvaluationId) -> Result<u64, AppError> {
        let now = now_ms();
        let done = sqlx::query(
            "UPDATE evaluation_episodes SET state = 'failed', error = $1, finished_at_ms = $2, \
             updated_at_ms = $2 WHERE evaluation_id = $3 AND state = 'claimed' \
             AND lease_expires_at_ms < $2 AND attempts >= $4",
        )
        .bind(format!(
            "claimed {MAX_EPISODE_ATTEMPTS} times and never finished: every worker that took it stopped"
        ))
        .bind(now)
        .bind(evaluation.0)
        .bind(i64::from(MAX_EPISODE_ATTEMPTS))
        .execute(self.pool())
        .await
        .map_err(db)?;
        Ok(done.rows_affected())
    }

    /// Cancels `job`'s episodes not yet played (the job was cancelled or failed). A worker
    /// playing one finishes it, and its match is stored, but nobody takes another.
    pub async fn cancel_episodes(&self, job: JobId) -> Result<u64, AppError> {
        let now = now_ms();
        let done = sqlx::query(
            "UPDATE evaluation_episodes SET state = 'cancelled', finished_at_ms = $1, \
             updated_at_ms = $1 WHERE job_id = $2 AND state IN ('queued', 'claimed')",
        )
        .bind(now)
        .bind(job.0)
        .execute(self.pool())
        .await
        .map_err(db)?;
        Ok(done.rows_affected())
    }

    /// Gives back, queued, the claims of `evaluation` whose owner `is_dead` says is gone (a
    /// restarted job frees what its own killed process held without waiting for the leases).
    pub async fn release_dead_claims(
        &self,
        evaluation: EvaluationId,
        is_dead: &(dyn Fn(&str) -> bool + Sync),
    ) -> Result<u64, AppError> {
        let held: Vec<(i64, String)> = sqlx::query_as(
            "SELECT id, lease_owner FROM evaluation_episodes WHERE evaluation_id = $1 \
             AND state = 'claimed' AND lease_owner IS NOT NULL ORDER BY id",
        )
        .bind(evaluation.0)
        .fetch_all(self.pool())
        .await
        .map_err(db)?;
        let mut released = 0;
        for (id, owner) in held {
            if is_dead(&owner) {
                // The claim was taken, not used: give it back like a clean stop.
                self.release_episode(EpisodeId(id), &owner).await?;
                released += 1;
            }
        }
        Ok(released)
    }

    /// The counts by state of `evaluation`'s episodes.
    pub async fn episode_counts(
        &self,
        evaluation: EvaluationId,
    ) -> Result<EpisodeCounts, AppError> {
        let rows: Vec<(String, i64)> = sqlx::query_as(
            "SELECT state, CAST(COUNT(*) AS BIGINT) FROM evaluation_episodes \
             WHERE evaluation_id = $1 GROUP BY state",
        )
        .bind(evaluation.0)
        .fetch_all(self.pool())
        .await
        .map_err(db)?;
        let mut c = EpisodeCounts::default();
        for (state, n) in rows {
            let n = u64::try_from(n).unwrap_or(0);
            match EpisodeState::parse(&state) {
                Some(EpisodeState::Queued) => c.queued = n,
                Some(EpisodeState::Claimed) => c.claimed = n,
                Some(EpisodeState::Done) => c.done = n,
                Some(EpisodeState::Failed) => c.failed = n,
                Some(EpisodeState::Cancelled) => c.cancelled = n,
                None => {}
            }
        }
        Ok(c)
    }

    /// Episodes queued or claimed anywhere (what a worker may still get to play).
    pub async fn pending_episodes(&self) -> Result<u64, AppError> {
        let (n,): (i64,) = sqlx::query_as(
            "SELECT CAST(COUNT(*) AS BIGINT) FROM evaluation_episodes \
             WHERE state IN ('queued', 'claimed')",
        )
        .fetch_one(self.pool())
        .await
        .map_err(db)?;
        Ok(u64::try_from(n).unwrap_or(0))
    }

    /// The first failed episode's error of `evaluation`, if any failed.
    pub async fn episode_failure(
        &self,
        evaluation: EvaluationId,
    ) -> Result<Option<EpisodeRow>, AppError> {
        let sql = concat!(
            "SELECT ",
            episode_columns!(),
            " FROM evaluation_episodes WHERE evaluation_id = $1 AND state = 'failed' \
             ORDER BY id LIMIT 1"
        );
        let raw: Option<RawEpisode> = sqlx::query_as(sql)
            .bind(evaluation.0)
            .fetch_optional(self.pool())
            .await
            .map_err(db)?;
        raw.map(RawEpisode::into_row).transpose()
    }

    /// `evaluation`'s episodes (every one, or those of `job` when no evaluation is given),
    /// oldest first.
    pub async fn episodes(
        &self,
        evaluation: Option<EvaluationId>,
        job: Option<JobId>,
    ) -> Result<Vec<EpisodeRow>, AppError> {
        let sql = concat!(
            "SELECT ",
            episode_columns!(),
            " FROM evaluation_episodes WHERE ($1 IS NULL OR evaluation_id = $1) \
             AND ($2 IS NULL OR job_id = $2) ORDER BY id"
        );
        let raws: Vec<RawEpisode> = sqlx::query_as(sql)
            .bind(evaluation.map(|e| e.0))
            .bind(job.map(|j| j.0))
            .fetch_all(self.pool())
            .await
            .map_err(db)?;
        raws.into_iter().map(RawEpisode::into_row).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_two_claims_differ_only_in_the_row_lock() {
        let sqlite = QueueDialect::Sqlite.claim_sql();
        let pg = QueueDialect::Postgres.claim_sql();
        assert_eq!(pg.replace(" FOR UPDATE SKIP LOCKED", ""), sqlite);
        assert!(
            pg.contains("LIMIT 1 FOR UPDATE SKIP LOCKED) RETURNING"),
            "{pg}"
        );
    }

    /// A registry in a temp dir with one job, one rule set and one evaluation to queue for.
    async fn queue_fixture(dir: &std::path::Path) -> (Registry, JobId, EvaluationId) {
        let store = match Store::open(dir).await {
            Ok(s) => s,
            Err(e) => panic!("{e}"),
        };
        let r = Registry::new(store);
        let job = match r
            .enqueue_job(JobKind::Retrain, &serde_json::json!({}))
            .await
        {
            Ok(j) => j.id,
            Err(e) => panic!("{e}"),
        };
        let (v, _) = match r
            .register(&NewRuleSet {
                content_hash: "h".into(),
                learner_options: serde_json::json!({}),
                dataset_fingerprint: "f".into(),
                dataset_sessions: vec![],
                instances: 1,
                cv_accuracy: None,
                rule_count: 1,
                rules_text: String::new(),
                rules_json: String::new(),
                job_id: Some(job),
            })
            .await
        {
            Ok(v) => v,
            Err(e) => panic!("{e}"),
        };
        let e = match r.create_evaluation(v, None, Some(job)).await {
            Ok(e) => e,
            Err(e) => panic!("{e}"),
        };
        (r, job, e)
    }

    fn check_counts(r: &Registry, rt: &tokio::runtime::Runtime, e: EvaluationId, want: [u64; 5]) {
        let c = rt.block_on(r.episode_counts(e)).unwrap_or_default();
        assert_eq!(
            [c.queued, c.claimed, c.done, c.failed, c.cancelled],
            want,
            "{c:?}"
        );
    }

    /// The queue's rules on a real SQLite catalogue: enqueueing twice adds nothing, two claims
    /// take two rows, an expired lease is claimed again (attempt 2), a clean release gives the
    /// attempt back, and an episode finished twice stores one match.
    #[test]
    fn claims_leases_and_finishing_twice_on_sqlite() {
        let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap_or_else(|e| panic!("{e}"));
        let (r, job, e) = rt.block_on(queue_fixture(dir.path()));
        let v = RuleSetVersion(1);
        let eps: Vec<NewEpisode> = (1..=3)
            .map(|seed| NewEpisode {
                rule_set_version: v,
                scenario: ScenarioKind::DribbleStatic,
                seed,
            })
            .collect();
        for _ in 0..2 {
            rt.block_on(r.enqueue_episodes(job, e, &eps))
                .unwrap_or_else(|e| panic!("{e}"));
        }
        check_counts(&r, &rt, e, [3, 0, 0, 0, 0]);
        let claim = |owner: &str, lease_ms: i64| {
            rt.block_on(r.claim_episode(owner, lease_ms, Some(e)))
                .unwrap_or_else(|e| panic!("{e}"))
        };
        let a = claim("h:1:0", 60_000).unwrap_or_else(|| panic!("nothing to claim"));
        // An expired lease at once (negative: already past).
        let b = claim("h:2:0", -1).unwrap_or_else(|| panic!("nothing to claim"));
        assert_ne!(a.id, b.id);
        assert_eq!((a.seed, b.seed, a.attempts, b.attempts), (1, 2, 1, 1));
        // b's lease is past: the next claim takes it again before the queued seed 3.
        let b2 = claim("h:3:0", 60_000).unwrap_or_else(|| panic!("nothing to claim"));
        assert_eq!((b2.id, b2.attempts), (b.id, 2));
        assert!(!rt
            .block_on(r.renew_episode_lease(b.id, "h:2:0", 60_000))
            .unwrap_or(true));
        assert!(rt
            .block_on(r.renew_episode_lease(b.id, "h:3:0", 60_000))
            .unwrap_or(false));
        // A clean release: queued again with its attempt back.
        rt.block_on(r.release_episode(a.id, "h:1:0"))
            .unwrap_or_else(|e| panic!("{e}"));
        let a2 = claim("h:4:0", 60_000).unwrap_or_else(|| panic!("nothing to claim"));
        assert_eq!((a2.id, a2.attempts), (a.id, 1));
        // Both of b's workers finish it: one match.
        let m = NewMatch {
            evaluation_id: e,
            rule_set_version: v,
            session_id: None,
            scenario: "dribble-static".into(),
            seed: 2,
            goals_for: 1,
            goals_against: 0,
            flaws: 0,
            cycles: 100,
            outcome: "goal".into(),
        };
        for _ in 0..2 {
            rt.block_on(r.finish_episode(b.id, &m))
                .unwrap_or_else(|e| panic!("{e}"));
        }
        let page = Page {
            limit: 10,
            offset: 0,
        };
        let stored = rt
            .block_on(r.matches(Some(e), None, page))
            .unwrap_or_default();
        assert_eq!(stored.len(), 1);
        check_counts(&r, &rt, e, [1, 1, 1, 0, 0]);
        // Cancelling the job cancels what is not done.
        assert_eq!(rt.block_on(r.cancel_episodes(job)).unwrap_or(0), 2);
        check_counts(&r, &rt, e, [0, 0, 1, 0, 2]);
        assert!(claim("h:5:0", 60_000).is_none());
        rt.block_on(r.store().close());
    }

    #[test]
    fn states_round_trip() {
        for s in ["queued", "claimed", "done", "failed", "cancelled"] {
            assert_eq!(EpisodeState::parse(s).map(EpisodeState::as_str), Some(s));
        }
        assert_eq!(EpisodeState::parse("running"), None);
    }
}
