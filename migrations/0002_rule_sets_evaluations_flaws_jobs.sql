-- Tables that later parts fill: the rule-set registry, the evaluation matches that judged each
-- rule set, detected flaws with the rules that fired inside them, and persisted jobs.
-- JSON columns hold serde-encoded config structs; times are Unix milliseconds (UTC).

CREATE TABLE rule_sets (
    version             INTEGER PRIMARY KEY,
    content_hash        TEXT    NOT NULL,
    learner_options     TEXT    NOT NULL,   -- JSON: the PART options used
    dataset_fingerprint TEXT    NOT NULL,   -- hash of the selected sessions and instances
    dataset_sessions    TEXT    NOT NULL DEFAULT '[]', -- JSON array of session ids
    instances           INTEGER NOT NULL,
    cv_accuracy         REAL,               -- fraction in [0, 1]; NULL when not cross-validated
    rule_count          INTEGER NOT NULL,
    rules_text          TEXT    NOT NULL,
    created_at_ms       INTEGER NOT NULL
);

CREATE INDEX rule_sets_by_hash ON rule_sets (content_hash);

CREATE TABLE rule_set_aliases (
    alias            TEXT    PRIMARY KEY,  -- e.g. champion
    rule_set_version INTEGER NOT NULL REFERENCES rule_sets (version),
    updated_at_ms    INTEGER NOT NULL
);

CREATE TABLE evaluations (
    id               INTEGER PRIMARY KEY AUTOINCREMENT,
    rule_set_version INTEGER NOT NULL REFERENCES rule_sets (version),
    baseline_version INTEGER REFERENCES rule_sets (version),
    job_id           INTEGER REFERENCES jobs (id),
    status           TEXT    NOT NULL CHECK (status IN ('running', 'complete', 'failed', 'cancelled')),
    summary          TEXT,                  -- JSON: means, confidence intervals, decision
    created_at_ms    INTEGER NOT NULL,
    finished_at_ms   INTEGER
);

CREATE INDEX evaluations_by_rule_set ON evaluations (rule_set_version, created_at_ms);

CREATE TABLE matches (
    id               INTEGER PRIMARY KEY AUTOINCREMENT,
    evaluation_id    INTEGER REFERENCES evaluations (id),
    rule_set_version INTEGER NOT NULL REFERENCES rule_sets (version),
    session_id       INTEGER REFERENCES sessions (id),
    scenario         TEXT    NOT NULL,
    seed             INTEGER NOT NULL,
    score            REAL    NOT NULL,      -- the evaluation's score of the match (goal difference by default)
    goals_for        INTEGER NOT NULL,
    goals_against    INTEGER NOT NULL,
    flaws            INTEGER NOT NULL DEFAULT 0,
    cycles           INTEGER NOT NULL DEFAULT 0,
    created_at_ms    INTEGER NOT NULL
);

CREATE INDEX matches_by_rule_set   ON matches (rule_set_version, scenario, seed);
CREATE INDEX matches_by_evaluation ON matches (evaluation_id);
CREATE INDEX matches_by_session    ON matches (session_id);

CREATE TABLE flaws (
    id            INTEGER PRIMARY KEY AUTOINCREMENT,
    session_id    INTEGER NOT NULL REFERENCES sessions (id),
    episode_index INTEGER,
    kind          TEXT    NOT NULL CHECK (kind IN ('kick-forever', 'turn-cycle', 'collision-stuck', 'no-effect')),
    first_cycle   INTEGER NOT NULL,
    last_cycle    INTEGER NOT NULL,
    config_hash   TEXT,                     -- thresholds the detector ran with
    detected_at_ms INTEGER NOT NULL
);

CREATE INDEX flaws_by_session ON flaws (session_id, first_cycle);
CREATE INDEX flaws_by_kind    ON flaws (kind, session_id);

CREATE TABLE flaw_rules (
    flaw_id          INTEGER NOT NULL REFERENCES flaws (id) ON DELETE CASCADE,
    rule_set_version INTEGER NOT NULL,
    rule_index       INTEGER NOT NULL,
    fired_count      INTEGER NOT NULL,
    PRIMARY KEY (flaw_id, rule_set_version, rule_index)
) WITHOUT ROWID;

CREATE INDEX flaw_rules_by_rule ON flaw_rules (rule_set_version, rule_index);

CREATE TABLE jobs (
    id             INTEGER PRIMARY KEY AUTOINCREMENT,
    kind           TEXT    NOT NULL,        -- retrain, evaluate, rescan, ...
    status         TEXT    NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    params         TEXT    NOT NULL DEFAULT '{}', -- JSON
    progress       REAL    NOT NULL DEFAULT 0,    -- fraction in [0, 1]
    message        TEXT,
    attempts       INTEGER NOT NULL DEFAULT 0,
    error          TEXT,
    created_at_ms  INTEGER NOT NULL,
    started_at_ms  INTEGER,
    updated_at_ms  INTEGER NOT NULL,
    finished_at_ms INTEGER
);

CREATE INDEX jobs_by_status ON jobs (status, created_at_ms);
CREATE INDEX jobs_by_kind   ON jobs (kind, created_at_ms);
