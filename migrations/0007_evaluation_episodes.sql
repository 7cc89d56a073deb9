-- The evaluation episode queue: every (rule set version, scenario, seed) episode an evaluation
-- still has to play, claimed by evaluation workers (the job's own process and any number of
-- `touchline worker` processes sharing the catalogue) under a lease. A worker that dies
-- mid-episode stops renewing its lease; once `lease_expires_at_ms` is past, another worker
-- claims the episode again (`attempts` counts the claims). The match an episode produces goes
-- into `matches` at most once (its unique index), in the same transaction that marks the row
-- `done`. Times are Unix milliseconds (UTC); `seed` holds the u64 seed bit for bit.
-- migrations/postgres/0007_evaluation_episodes.sql is the same table for PostgreSQL.

CREATE TABLE evaluation_episodes (
    id                  INTEGER PRIMARY KEY AUTOINCREMENT,
    job_id              INTEGER NOT NULL REFERENCES jobs (id),
    evaluation_id       INTEGER NOT NULL REFERENCES evaluations (id),
    rule_set_version    INTEGER NOT NULL REFERENCES rule_sets (version),
    scenario            TEXT    NOT NULL,
    seed                INTEGER NOT NULL,
    state               TEXT    NOT NULL DEFAULT 'queued'
                        CHECK (state IN ('queued', 'claimed', 'done', 'failed', 'cancelled')),
    lease_owner         TEXT,               -- host:pid:thread of the worker holding the claim
    lease_expires_at_ms INTEGER,            -- claimable again by anyone once past
    attempts            INTEGER NOT NULL DEFAULT 0,
    error               TEXT,               -- why a `failed` episode failed
    created_at_ms       INTEGER NOT NULL,
    claimed_at_ms       INTEGER,
    finished_at_ms      INTEGER,
    updated_at_ms       INTEGER NOT NULL
);

CREATE UNIQUE INDEX evaluation_episodes_unique ON evaluation_episodes (evaluation_id, rule_set_version, scenario, seed);
CREATE INDEX evaluation_episodes_by_state ON evaluation_episodes (state, id);
CREATE INDEX evaluation_episodes_by_job   ON evaluation_episodes (job_id);
