-- The session catalogue: one row per recorded session (its cycles live in one MCAP file),
-- its tags, and its episodes (trials). Times are Unix milliseconds (UTC). Seeds are u64 stored
-- bit for bit in SQLite's signed 64-bit INTEGER. Journal mode (WAL) is set by the connection,
-- since SQLite refuses to change it inside the migration's transaction.

CREATE TABLE sessions (
    id               INTEGER PRIMARY KEY AUTOINCREMENT,
    kind             TEXT    NOT NULL CHECK (kind IN ('human', 'agent', 'synthetic')),
    scenario         TEXT    NOT NULL,
    seed             INTEGER NOT NULL,
    policy           TEXT,
    rule_set_version INTEGER,
    server_mode      TEXT    NOT NULL CHECK (server_mode IN ('embedded', 'external')),
    server_address   TEXT,
    protocol_version INTEGER NOT NULL,
    controlled_side  TEXT    NOT NULL CHECK (controlled_side IN ('l', 'r')),
    controlled_unum  INTEGER NOT NULL,
    started_at_ms    INTEGER NOT NULL,
    ended_at_ms      INTEGER,
    cycles           INTEGER NOT NULL DEFAULT 0,
    result           TEXT,
    goals_for        INTEGER NOT NULL DEFAULT 0,
    goals_against    INTEGER NOT NULL DEFAULT 0,
    status           TEXT    NOT NULL CHECK (status IN ('recording', 'complete', 'interrupted', 'deleted')),
    mcap_path        TEXT    NOT NULL,
    mcap_size_bytes  INTEGER NOT NULL DEFAULT 0,
    repaired_at_ms   INTEGER,
    deleted_at_ms    INTEGER,
    purged           INTEGER NOT NULL DEFAULT 0 CHECK (purged IN (0, 1))
);

CREATE INDEX sessions_by_kind_started     ON sessions (kind, started_at_ms);
CREATE INDEX sessions_by_scenario_started ON sessions (scenario, started_at_ms);
CREATE INDEX sessions_by_status           ON sessions (status);
CREATE INDEX sessions_by_rule_set         ON sessions (rule_set_version, scenario);
CREATE INDEX sessions_by_started          ON sessions (started_at_ms);

CREATE TABLE session_tags (
    session_id INTEGER NOT NULL REFERENCES sessions (id),
    tag        TEXT    NOT NULL,
    PRIMARY KEY (session_id, tag)
) WITHOUT ROWID;

CREATE INDEX session_tags_by_tag ON session_tags (tag, session_id);

CREATE TABLE episodes (
    session_id    INTEGER NOT NULL REFERENCES sessions (id),
    episode_index INTEGER NOT NULL,
    first_cycle   INTEGER NOT NULL,
    last_cycle    INTEGER NOT NULL,
    result        TEXT    NOT NULL,
    goals_for     INTEGER NOT NULL DEFAULT 0,
    goals_against INTEGER NOT NULL DEFAULT 0,
    PRIMARY KEY (session_id, episode_index)
) WITHOUT ROWID;

CREATE INDEX episodes_by_result ON episodes (result, session_id);
