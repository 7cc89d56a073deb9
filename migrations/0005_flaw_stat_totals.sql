-- Flaw statistics kept as running totals, so that `touchline flaws stats` reads a few rows per
-- group instead of grouping every session, episode and flaw (0003's views took 0.4-0.6 s over
-- 100,000 sessions). The semantics are 0003's, unchanged:
--   a trial is an episode row, a session without episode rows is one trial (trial key -1);
--   a flaw belongs to the trial `COALESCE(flaws.episode_index, -1)`; deleted sessions are
--   left out; every total keeps the session kind so that a query selects one or sums them.
--
-- Layers, each maintained by the triggers below (and backfilled here for existing rows):
--   flaw_session_stats  one row per session: its episodes, flaws, trials with a flaw;
--   flaw_trial_kinds    flaws per (session, trial, flaw kind);
--   flaw_trial_rules    flaws and fired cycles per (session, trial, rule);
--   flaw_totals_sessions / _kinds / _rules
--                       the sums of the counted (not deleted) sessions' shares, per group.
-- A session's share of a group total is subtracted before anything it depends on changes and
-- added back afterwards, so every total always equals the sum over the current rows. The
-- `flaw_stats_by_*` views keep 0003's names and columns and read only the totals.
--
-- Rows whose identity a total depends on are fixed once stored: updating `flaws.session_id`,
-- `flaws.episode_index`, `flaws.kind`, `flaw_rules`' key or `episodes.session_id` is refused
-- (replace the row instead). `flaw_rules.fired_count` may change (the insert's upsert).

CREATE TABLE flaw_session_stats (
    session_id       INTEGER PRIMARY KEY,
    episodes         INTEGER NOT NULL DEFAULT 0,
    flaws            INTEGER NOT NULL DEFAULT 0,
    trials_with_flaw INTEGER NOT NULL DEFAULT 0
);

CREATE TABLE flaw_trial_kinds (
    session_id INTEGER NOT NULL,
    trial      INTEGER NOT NULL,
    kind       TEXT    NOT NULL,
    flaws      INTEGER NOT NULL,
    PRIMARY KEY (session_id, kind, trial)
) WITHOUT ROWID;

CREATE TABLE flaw_trial_rules (
    session_id       INTEGER NOT NULL,
    trial            INTEGER NOT NULL,
    rule_set_version INTEGER NOT NULL,
    rule_index       INTEGER NOT NULL,
    flaws            INTEGER NOT NULL,
    fired_count      INTEGER NOT NULL,
    PRIMARY KEY (session_id, rule_set_version, rule_index, trial)
) WITHOUT ROWID;

-- rule_set_key is the session's rule set version, -1 for none (a key column cannot be NULL
-- for the upserts to find it).
CREATE TABLE flaw_totals_sessions (
    session_kind     TEXT    NOT NULL,
    scenario         TEXT    NOT NULL,
    rule_set_key     INTEGER NOT NULL,
    sessions         INTEGER NOT NULL,
    cycles           INTEGER NOT NULL,
    trials           INTEGER NOT NULL,
    flaws            INTEGER NOT NULL,
    trials_with_flaw INTEGER NOT NULL,
    PRIMARY KEY (session_kind, rule_set_key, scenario)
) WITHOUT ROWID;

CREATE TABLE flaw_totals_kinds (
    session_kind     TEXT    NOT NULL,
    kind             TEXT    NOT NULL,
    flaws            INTEGER NOT NULL,
    trials_with_flaw INTEGER NOT NULL,
    PRIMARY KEY (session_kind, kind)
) WITHOUT ROWID;

CREATE TABLE flaw_totals_rules (
    session_kind     TEXT    NOT NULL,
    rule_set_version INTEGER NOT NULL,
    rule_index       INTEGER NOT NULL,
    flaws            INTEGER NOT NULL,
    trials_with_flaw INTEGER NOT NULL,
    fired_count      INTEGER NOT NULL,
    PRIMARY KEY (session_kind, rule_set_version, rule_index)
) WITHOUT ROWID;

-- Backfill from the rows stored so far.
INSERT INTO flaw_session_stats (session_id, episodes, flaws, trials_with_flaw)
SELECT s.id,
       (SELECT COUNT(*) FROM episodes e WHERE e.session_id = s.id),
       (SELECT COUNT(*) FROM flaws f WHERE f.session_id = s.id),
       (SELECT COUNT(DISTINCT COALESCE(f.episode_index, -1)) FROM flaws f WHERE f.session_id = s.id)
FROM sessions s;

INSERT INTO flaw_trial_kinds (session_id, trial, kind, flaws)
SELECT session_id, COALESCE(episode_index, -1), kind, COUNT(*)
FROM flaws GROUP BY session_id, COALESCE(episode_index, -1), kind;

INSERT INTO flaw_trial_rules (session_id, trial, rule_set_version, rule_index, flaws, fired_count)
SELECT f.session_id, COALESCE(f.episode_index, -1), r.rule_set_version, r.rule_index, COUNT(*),
       SUM(r.fired_count)
FROM flaw_rules r JOIN flaws f ON f.id = r.flaw_id
GROUP BY f.session_id, COALESCE(f.episode_index, -1), r.rule_set_version, r.rule_index;

INSERT INTO flaw_totals_sessions
    (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), COUNT(*), SUM(s.cycles),
       SUM(MAX(1, st.episodes)), SUM(st.flaws), SUM(st.trials_with_flaw)
FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
WHERE s.status <> 'deleted'
GROUP BY s.kind, s.scenario, COALESCE(s.rule_set_version, -1);

INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
SELECT s.kind, t.kind, SUM(t.flaws), COUNT(*)
FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
WHERE s.status <> 'deleted'
GROUP BY s.kind, t.kind;

INSERT INTO flaw_totals_rules
    (session_kind, rule_set_version, rule_index, flaws, trials_with_flaw, fired_count)
SELECT s.kind, t.rule_set_version, t.rule_index, SUM(t.flaws), COUNT(*), SUM(t.fired_count)
FROM flaw_trial_rules t JOIN sessions s ON s.id = t.session_id
WHERE s.status <> 'deleted'
GROUP BY s.kind, t.rule_set_version, t.rule_index;

-- Sessions: a session's shares leave the totals before its row changes and come back after.

CREATE TRIGGER flaw_stats_session_insert AFTER INSERT ON sessions
BEGIN
    INSERT INTO flaw_session_stats (session_id) VALUES (NEW.id)
    ON CONFLICT (session_id) DO NOTHING;
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 1, s.cycles,
           MAX(1, st.episodes), st.flaws, st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = NEW.id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        sessions = sessions + excluded.sessions, cycles = cycles + excluded.cycles,
        trials = trials + excluded.trials, flaws = flaws + excluded.flaws,
        trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
END;

CREATE TRIGGER flaw_stats_session_before_update
BEFORE UPDATE OF kind, scenario, rule_set_version, cycles, status ON sessions
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), -1, -s.cycles,
           -MAX(1, st.episodes), -st.flaws, -st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = OLD.id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        sessions = sessions + excluded.sessions, cycles = cycles + excluded.cycles,
        trials = trials + excluded.trials, flaws = flaws + excluded.flaws,
        trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, -SUM(t.flaws), -COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = OLD.id AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_rules
        (session_kind, rule_set_version, rule_index, flaws, trials_with_flaw, fired_count)
    SELECT s.kind, t.rule_set_version, t.rule_index, -SUM(t.flaws), -COUNT(*), -SUM(t.fired_count)
    FROM flaw_trial_rules t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = OLD.id AND s.status <> 'deleted'
    GROUP BY s.kind, t.rule_set_version, t.rule_index
    ON CONFLICT (session_kind, rule_set_version, rule_index) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw,
        fired_count = fired_count + excluded.fired_count;
END;

CREATE TRIGGER flaw_stats_session_after_update
AFTER UPDATE OF kind, scenario, rule_set_version, cycles, status ON sessions
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 1, s.cycles,
           MAX(1, st.episodes), st.flaws, st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = NEW.id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        sessions = sessions + excluded.sessions, cycles = cycles + excluded.cycles,
        trials = trials + excluded.trials, flaws = flaws + excluded.flaws,
        trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, SUM(t.flaws), COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = NEW.id AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_rules
        (session_kind, rule_set_version, rule_index, flaws, trials_with_flaw, fired_count)
    SELECT s.kind, t.rule_set_version, t.rule_index, SUM(t.flaws), COUNT(*), SUM(t.fired_count)
    FROM flaw_trial_rules t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = NEW.id AND s.status <> 'deleted'
    GROUP BY s.kind, t.rule_set_version, t.rule_index
    ON CONFLICT (session_kind, rule_set_version, rule_index) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw,
        fired_count = fired_count + excluded.fired_count;
END;

-- A session row can only go once nothing refers to it (episodes and flaws are foreign keys),
-- so only its own share is left to remove.
CREATE TRIGGER flaw_stats_session_delete BEFORE DELETE ON sessions
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), -1, -s.cycles,
           -MAX(1, st.episodes), -st.flaws, -st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = OLD.id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        sessions = sessions + excluded.sessions, cycles = cycles + excluded.cycles,
        trials = trials + excluded.trials, flaws = flaws + excluded.flaws,
        trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
    DELETE FROM flaw_session_stats WHERE session_id = OLD.id;
END;

-- Episodes: the trial count of their session.

CREATE TRIGGER flaw_stats_episode_insert AFTER INSERT ON episodes
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 0, 0,
           MAX(1, st.episodes + 1) - MAX(1, st.episodes), 0, 0
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = NEW.session_id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        trials = trials + excluded.trials;
    UPDATE flaw_session_stats SET episodes = episodes + 1 WHERE session_id = NEW.session_id;
END;

CREATE TRIGGER flaw_stats_episode_delete AFTER DELETE ON episodes
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 0, 0,
           MAX(1, st.episodes - 1) - MAX(1, st.episodes), 0, 0
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = OLD.session_id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        trials = trials + excluded.trials;
    UPDATE flaw_session_stats SET episodes = episodes - 1 WHERE session_id = OLD.session_id;
END;

CREATE TRIGGER flaw_stats_episode_fixed BEFORE UPDATE OF session_id ON episodes
WHEN NEW.session_id IS NOT OLD.session_id
BEGIN
    SELECT RAISE(ABORT, 'episodes.session_id is fixed once stored (delete and insert the episode instead)');
END;

-- Flaws: their session's counts and their kind's totals.

CREATE TRIGGER flaw_stats_flaw_insert AFTER INSERT ON flaws
BEGIN
    -- The session's and the kind's shares out ...
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 0, 0, 0, -st.flaws,
           -st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = NEW.session_id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, -SUM(t.flaws), -COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = NEW.session_id AND t.kind = NEW.kind AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
    -- ... the change ...
    INSERT INTO flaw_trial_kinds (session_id, trial, kind, flaws)
    VALUES (NEW.session_id, COALESCE(NEW.episode_index, -1), NEW.kind, 1)
    ON CONFLICT (session_id, kind, trial) DO UPDATE SET flaws = flaws + 1;
    UPDATE flaw_session_stats SET flaws = flaws + 1,
        trials_with_flaw = (SELECT COUNT(DISTINCT trial) FROM flaw_trial_kinds
                            WHERE session_id = NEW.session_id)
    WHERE session_id = NEW.session_id;
    -- ... and the shares back in.
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 0, 0, 0, st.flaws,
           st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = NEW.session_id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, SUM(t.flaws), COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = NEW.session_id AND t.kind = NEW.kind AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
END;

-- A flaw's rule counts leave first, while the flaw row still says where they were counted
-- (the ON DELETE CASCADE then finds nothing left to delete).
CREATE TRIGGER flaw_stats_flaw_before_delete BEFORE DELETE ON flaws
BEGIN
    DELETE FROM flaw_rules WHERE flaw_id = OLD.id;
END;

CREATE TRIGGER flaw_stats_flaw_delete AFTER DELETE ON flaws
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 0, 0, 0, -st.flaws,
           -st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = OLD.session_id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, -SUM(t.flaws), -COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = OLD.session_id AND t.kind = OLD.kind AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
    UPDATE flaw_trial_kinds SET flaws = flaws - 1
    WHERE session_id = OLD.session_id AND kind = OLD.kind AND trial = COALESCE(OLD.episode_index, -1);
    DELETE FROM flaw_trial_kinds
    WHERE session_id = OLD.session_id AND kind = OLD.kind AND trial = COALESCE(OLD.episode_index, -1)
      AND flaws <= 0;
    UPDATE flaw_session_stats SET flaws = flaws - 1,
        trials_with_flaw = (SELECT COUNT(DISTINCT trial) FROM flaw_trial_kinds
                            WHERE session_id = OLD.session_id)
    WHERE session_id = OLD.session_id;
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 0, 0, 0, st.flaws,
           st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = OLD.session_id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, SUM(t.flaws), COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = OLD.session_id AND t.kind = OLD.kind AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw;
END;

CREATE TRIGGER flaw_stats_flaw_fixed BEFORE UPDATE OF session_id, episode_index, kind ON flaws
WHEN NEW.session_id IS NOT OLD.session_id OR NEW.episode_index IS NOT OLD.episode_index
  OR NEW.kind IS NOT OLD.kind
BEGIN
    SELECT RAISE(ABORT, 'flaws.session_id, episode_index and kind are fixed once stored (replace the flaw instead)');
END;

-- Flaw rules: the rule's totals, counted in the trial of their flaw.

CREATE TRIGGER flaw_stats_rule_insert AFTER INSERT ON flaw_rules
BEGIN
    INSERT INTO flaw_totals_rules
        (session_kind, rule_set_version, rule_index, flaws, trials_with_flaw, fired_count)
    SELECT s.kind, t.rule_set_version, t.rule_index, -SUM(t.flaws), -COUNT(*), -SUM(t.fired_count)
    FROM flaws f
    JOIN flaw_trial_rules t ON t.session_id = f.session_id
    JOIN sessions s ON s.id = f.session_id
    WHERE f.id = NEW.flaw_id AND t.rule_set_version = NEW.rule_set_version
      AND t.rule_index = NEW.rule_index AND s.status <> 'deleted'
    GROUP BY s.kind, t.rule_set_version, t.rule_index
    ON CONFLICT (session_kind, rule_set_version, rule_index) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw,
        fired_count = fired_count + excluded.fired_count;
    INSERT INTO flaw_trial_rules (session_id, trial, rule_set_version, rule_index, flaws, fired_count)
    SELECT f.session_id, COALESCE(f.episode_index, -1), NEW.rule_set_version, NEW.rule_index, 1,
           NEW.fired_count
    FROM flaws f WHERE f.id = NEW.flaw_id
    ON CONFLICT (session_id, rule_set_version, rule_index, trial) DO UPDATE SET
        flaws = flaws + 1, fired_count = fired_count + excluded.fired_count;
    INSERT INTO flaw_totals_rules
        (session_kind, rule_set_version, rule_index, flaws, trials_with_flaw, fired_count)
    SELECT s.kind, t.rule_set_version, t.rule_index, SUM(t.flaws), COUNT(*), SUM(t.fired_count)
    FROM flaws f
    JOIN flaw_trial_rules t ON t.session_id = f.session_id
    JOIN sessions s ON s.id = f.session_id
    WHERE f.id = NEW.flaw_id AND t.rule_set_version = NEW.rule_set_version
      AND t.rule_index = NEW.rule_index AND s.status <> 'deleted'
    GROUP BY s.kind, t.rule_set_version, t.rule_index
    ON CONFLICT (session_kind, rule_set_version, rule_index) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw,
        fired_count = fired_count + excluded.fired_count;
END;

CREATE TRIGGER flaw_stats_rule_fired AFTER UPDATE OF fired_count ON flaw_rules
BEGIN
    UPDATE flaw_trial_rules SET fired_count = fired_count + NEW.fired_count - OLD.fired_count
    WHERE (session_id, trial) IN (SELECT session_id, COALESCE(episode_index, -1) FROM flaws
                                  WHERE id = NEW.flaw_id)
      AND rule_set_version = NEW.rule_set_version AND rule_index = NEW.rule_index;
    UPDATE flaw_totals_rules SET fired_count = fired_count + NEW.fired_count - OLD.fired_count
    WHERE session_kind = (SELECT s.kind FROM flaws f JOIN sessions s ON s.id = f.session_id
                          WHERE f.id = NEW.flaw_id AND s.status <> 'deleted')
      AND rule_set_version = NEW.rule_set_version AND rule_index = NEW.rule_index;
END;

CREATE TRIGGER flaw_stats_rule_delete AFTER DELETE ON flaw_rules
BEGIN
    INSERT INTO flaw_totals_rules
        (session_kind, rule_set_version, rule_index, flaws, trials_with_flaw, fired_count)
    SELECT s.kind, t.rule_set_version, t.rule_index, -SUM(t.flaws), -COUNT(*), -SUM(t.fired_count)
    FROM flaws f
    JOIN flaw_trial_rules t ON t.session_id = f.session_id
    JOIN sessions s ON s.id = f.session_id
    WHERE f.id = OLD.flaw_id AND t.rule_set_version = OLD.rule_set_version
      AND t.rule_index = OLD.rule_index AND s.status <> 'deleted'
    GROUP BY s.kind, t.rule_set_version, t.rule_index
    ON CONFLICT (session_kind, rule_set_version, rule_index) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw,
        fired_count = fired_count + excluded.fired_count;
    UPDATE flaw_trial_rules SET flaws = flaws - 1, fired_count = fired_count - OLD.fired_count
    WHERE (session_id, trial) IN (SELECT session_id, COALESCE(episode_index, -1) FROM flaws
                                  WHERE id = OLD.flaw_id)
      AND rule_set_version = OLD.rule_set_version AND rule_index = OLD.rule_index;
    DELETE FROM flaw_trial_rules
    WHERE (session_id, trial) IN (SELECT session_id, COALESCE(episode_index, -1) FROM flaws
                                  WHERE id = OLD.flaw_id)
      AND rule_set_version = OLD.rule_set_version AND rule_index = OLD.rule_index AND flaws <= 0;
    INSERT INTO flaw_totals_rules
        (session_kind, rule_set_version, rule_index, flaws, trials_with_flaw, fired_count)
    SELECT s.kind, t.rule_set_version, t.rule_index, SUM(t.flaws), COUNT(*), SUM(t.fired_count)
    FROM flaws f
    JOIN flaw_trial_rules t ON t.session_id = f.session_id
    JOIN sessions s ON s.id = f.session_id
    WHERE f.id = OLD.flaw_id AND t.rule_set_version = OLD.rule_set_version
      AND t.rule_index = OLD.rule_index AND s.status <> 'deleted'
    GROUP BY s.kind, t.rule_set_version, t.rule_index
    ON CONFLICT (session_kind, rule_set_version, rule_index) DO UPDATE SET
        flaws = flaws + excluded.flaws, trials_with_flaw = trials_with_flaw + excluded.trials_with_flaw,
        fired_count = fired_count + excluded.fired_count;
END;

CREATE TRIGGER flaw_stats_rule_fixed
BEFORE UPDATE OF flaw_id, rule_set_version, rule_index ON flaw_rules
WHEN NEW.flaw_id IS NOT OLD.flaw_id OR NEW.rule_set_version IS NOT OLD.rule_set_version
  OR NEW.rule_index IS NOT OLD.rule_index
BEGIN
    SELECT RAISE(ABORT, 'flaw_rules.flaw_id, rule_set_version and rule_index are fixed once stored (replace the row instead)');
END;

-- The views: 0003's names and columns, over the totals.

DROP VIEW flaw_stats_by_version;
DROP VIEW flaw_stats_by_scenario;
DROP VIEW flaw_stats_by_kind;
DROP VIEW flaw_stats_by_rule;

CREATE VIEW flaw_stats_by_version AS
SELECT session_kind, NULLIF(rule_set_key, -1) AS rule_set_version, SUM(cycles) AS cycles,
       SUM(trials) AS trials, SUM(flaws) AS flaws, SUM(trials_with_flaw) AS trials_with_flaw
FROM flaw_totals_sessions WHERE sessions > 0
GROUP BY session_kind, rule_set_key;

CREATE VIEW flaw_stats_by_scenario AS
SELECT session_kind, scenario, SUM(cycles) AS cycles, SUM(trials) AS trials,
       SUM(flaws) AS flaws, SUM(trials_with_flaw) AS trials_with_flaw
FROM flaw_totals_sessions WHERE sessions > 0
GROUP BY session_kind, scenario;

CREATE VIEW flaw_stats_by_kind AS
WITH kinds (kind) AS (VALUES ('kick-forever'), ('turn-cycle'), ('collision-stuck'), ('no-effect'))
SELECT t.session_kind, k.kind, t.cycles, t.trials,
       COALESCE(f.flaws, 0) AS flaws, COALESCE(f.trials_with_flaw, 0) AS trials_with_flaw
FROM (SELECT session_kind, SUM(cycles) AS cycles, SUM(trials) AS trials
      FROM flaw_totals_sessions WHERE sessions > 0 GROUP BY session_kind) t
CROSS JOIN kinds k
LEFT JOIN flaw_totals_kinds f ON f.session_kind = t.session_kind AND f.kind = k.kind;

CREATE VIEW flaw_stats_by_rule AS
SELECT f.session_kind, f.rule_set_version, f.rule_index,
       COALESCE(t.cycles, 0) AS cycles, COALESCE(t.trials, 0) AS trials,
       f.flaws, f.trials_with_flaw, f.fired_count
FROM flaw_totals_rules f
LEFT JOIN (SELECT session_kind, rule_set_key, SUM(cycles) AS cycles, SUM(trials) AS trials
           FROM flaw_totals_sessions WHERE sessions > 0 GROUP BY session_kind, rule_set_key) t
       ON t.session_kind = f.session_kind AND t.rule_set_key = f.rule_set_version
WHERE f.flaws > 0;
