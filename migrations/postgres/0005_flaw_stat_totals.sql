-- PostgreSQL twin of ../0005_flaw_stat_totals.sql: flaw statistics kept as running totals,
-- with the same tables, the same semantics and the same refusals (read that file's notes on
-- the layers and on why a session's share leaves a total before its rows change and comes
-- back after). SQLite's triggers become PL/pgSQL trigger functions, one per SQLite trigger
-- and of the same name, FOR EACH ROW at the same time (BEFORE or AFTER) on the same columns.
-- The SQL is the SQLite triggers' statement for statement, with these translations:
--   MAX(a, b) is GREATEST(a, b); `x IS NOT y` is `x IS DISTINCT FROM y`;
--   the upserts' SET names the target table (`flaw_totals_sessions.flaws + excluded.flaws`):
--   PostgreSQL reads an unqualified column there as ambiguous;
--   RAISE(ABORT, msg) is flaw_stats_refuse(), which raises its argument;
--   sums are cast to BIGINT in the views (PostgreSQL sums BIGINT to NUMERIC).
-- A row-level AFTER trigger here runs at the end of its statement rather than after its own
-- row, as SQLite's does; each trigger reads only its own session's rows and the counts the
-- triggers keep (never COUNT(*) over the base tables), so a statement that changes several
-- rows leaves the same totals either way.

CREATE TABLE flaw_session_stats (
    session_id       BIGINT  PRIMARY KEY,
    episodes         BIGINT  NOT NULL DEFAULT 0,
    flaws            BIGINT  NOT NULL DEFAULT 0,
    trials_with_flaw BIGINT  NOT NULL DEFAULT 0
);

CREATE TABLE flaw_trial_kinds (
    session_id BIGINT  NOT NULL,
    trial      BIGINT  NOT NULL,
    kind       TEXT    NOT NULL,
    flaws      BIGINT  NOT NULL,
    PRIMARY KEY (session_id, kind, trial)
);

CREATE TABLE flaw_trial_rules (
    session_id       BIGINT  NOT NULL,
    trial            BIGINT  NOT NULL,
    rule_set_version BIGINT  NOT NULL,
    rule_index       BIGINT  NOT NULL,
    flaws            BIGINT  NOT NULL,
    fired_count      BIGINT  NOT NULL,
    PRIMARY KEY (session_id, rule_set_version, rule_index, trial)
);

-- rule_set_key is the session's rule set version, -1 for none (a key column cannot be NULL
-- for the upserts to find it).
CREATE TABLE flaw_totals_sessions (
    session_kind     TEXT    NOT NULL,
    scenario         TEXT    NOT NULL,
    rule_set_key     BIGINT  NOT NULL,
    sessions         BIGINT  NOT NULL,
    cycles           BIGINT  NOT NULL,
    trials           BIGINT  NOT NULL,
    flaws            BIGINT  NOT NULL,
    trials_with_flaw BIGINT  NOT NULL,
    PRIMARY KEY (session_kind, rule_set_key, scenario)
);

CREATE TABLE flaw_totals_kinds (
    session_kind     TEXT    NOT NULL,
    kind             TEXT    NOT NULL,
    flaws            BIGINT  NOT NULL,
    trials_with_flaw BIGINT  NOT NULL,
    PRIMARY KEY (session_kind, kind)
);

CREATE TABLE flaw_totals_rules (
    session_kind     TEXT    NOT NULL,
    rule_set_version BIGINT  NOT NULL,
    rule_index       BIGINT  NOT NULL,
    flaws            BIGINT  NOT NULL,
    trials_with_flaw BIGINT  NOT NULL,
    fired_count      BIGINT  NOT NULL,
    PRIMARY KEY (session_kind, rule_set_version, rule_index)
);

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
       SUM(GREATEST(1, st.episodes)), SUM(st.flaws), SUM(st.trials_with_flaw)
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
CREATE FUNCTION flaw_stats_session_insert() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    INSERT INTO flaw_session_stats (session_id) VALUES (NEW.id)
    ON CONFLICT (session_id) DO NOTHING;
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 1, s.cycles,
           GREATEST(1, st.episodes), st.flaws, st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = NEW.id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        sessions = flaw_totals_sessions.sessions + excluded.sessions,
        cycles = flaw_totals_sessions.cycles + excluded.cycles,
        trials = flaw_totals_sessions.trials + excluded.trials,
        flaws = flaw_totals_sessions.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_sessions.trials_with_flaw + excluded.trials_with_flaw;
    RETURN NULL;
END;
$$;
CREATE TRIGGER flaw_stats_session_insert AFTER INSERT ON sessions
FOR EACH ROW EXECUTE FUNCTION flaw_stats_session_insert();
CREATE FUNCTION flaw_stats_session_before_update() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), -1, -s.cycles,
           -GREATEST(1, st.episodes), -st.flaws, -st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = OLD.id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        sessions = flaw_totals_sessions.sessions + excluded.sessions,
        cycles = flaw_totals_sessions.cycles + excluded.cycles,
        trials = flaw_totals_sessions.trials + excluded.trials,
        flaws = flaw_totals_sessions.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_sessions.trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, -SUM(t.flaws), -COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = OLD.id AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaw_totals_kinds.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_kinds.trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_rules
        (session_kind, rule_set_version, rule_index, flaws, trials_with_flaw, fired_count)
    SELECT s.kind, t.rule_set_version, t.rule_index, -SUM(t.flaws), -COUNT(*), -SUM(t.fired_count)
    FROM flaw_trial_rules t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = OLD.id AND s.status <> 'deleted'
    GROUP BY s.kind, t.rule_set_version, t.rule_index
    ON CONFLICT (session_kind, rule_set_version, rule_index) DO UPDATE SET
        flaws = flaw_totals_rules.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_rules.trials_with_flaw + excluded.trials_with_flaw,
        fired_count = flaw_totals_rules.fired_count + excluded.fired_count;
    RETURN NEW;
END;
$$;
CREATE TRIGGER flaw_stats_session_before_update
BEFORE UPDATE OF kind, scenario, rule_set_version, cycles, status ON sessions
FOR EACH ROW EXECUTE FUNCTION flaw_stats_session_before_update();
CREATE FUNCTION flaw_stats_session_after_update() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 1, s.cycles,
           GREATEST(1, st.episodes), st.flaws, st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = NEW.id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        sessions = flaw_totals_sessions.sessions + excluded.sessions,
        cycles = flaw_totals_sessions.cycles + excluded.cycles,
        trials = flaw_totals_sessions.trials + excluded.trials,
        flaws = flaw_totals_sessions.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_sessions.trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, SUM(t.flaws), COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = NEW.id AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaw_totals_kinds.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_kinds.trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_rules
        (session_kind, rule_set_version, rule_index, flaws, trials_with_flaw, fired_count)
    SELECT s.kind, t.rule_set_version, t.rule_index, SUM(t.flaws), COUNT(*), SUM(t.fired_count)
    FROM flaw_trial_rules t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = NEW.id AND s.status <> 'deleted'
    GROUP BY s.kind, t.rule_set_version, t.rule_index
    ON CONFLICT (session_kind, rule_set_version, rule_index) DO UPDATE SET
        flaws = flaw_totals_rules.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_rules.trials_with_flaw + excluded.trials_with_flaw,
        fired_count = flaw_totals_rules.fired_count + excluded.fired_count;
    RETURN NULL;
END;
$$;
CREATE TRIGGER flaw_stats_session_after_update
AFTER UPDATE OF kind, scenario, rule_set_version, cycles, status ON sessions
FOR EACH ROW EXECUTE FUNCTION flaw_stats_session_after_update();
-- A session row can only go once nothing refers to it (episodes and flaws are foreign keys),
-- so only its own share is left to remove.
CREATE FUNCTION flaw_stats_session_delete() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), -1, -s.cycles,
           -GREATEST(1, st.episodes), -st.flaws, -st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = OLD.id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        sessions = flaw_totals_sessions.sessions + excluded.sessions,
        cycles = flaw_totals_sessions.cycles + excluded.cycles,
        trials = flaw_totals_sessions.trials + excluded.trials,
        flaws = flaw_totals_sessions.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_sessions.trials_with_flaw + excluded.trials_with_flaw;
    DELETE FROM flaw_session_stats WHERE session_id = OLD.id;
    RETURN OLD;
END;
$$;
CREATE TRIGGER flaw_stats_session_delete BEFORE DELETE ON sessions
FOR EACH ROW EXECUTE FUNCTION flaw_stats_session_delete();
-- Episodes: the trial count of their session.
CREATE FUNCTION flaw_stats_episode_insert() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 0, 0,
           GREATEST(1, st.episodes + 1) - GREATEST(1, st.episodes), 0, 0
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = NEW.session_id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        trials = flaw_totals_sessions.trials + excluded.trials;
    UPDATE flaw_session_stats SET episodes = episodes + 1 WHERE session_id = NEW.session_id;
    RETURN NULL;
END;
$$;
CREATE FUNCTION flaw_stats_episode_delete() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 0, 0,
           GREATEST(1, st.episodes - 1) - GREATEST(1, st.episodes), 0, 0
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = OLD.session_id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        trials = flaw_totals_sessions.trials + excluded.trials;
    UPDATE flaw_session_stats SET episodes = episodes - 1 WHERE session_id = OLD.session_id;
    RETURN NULL;
END;
$$;
CREATE TRIGGER flaw_stats_episode_insert AFTER INSERT ON episodes
FOR EACH ROW EXECUTE FUNCTION flaw_stats_episode_insert();
CREATE TRIGGER flaw_stats_episode_delete AFTER DELETE ON episodes
FOR EACH ROW EXECUTE FUNCTION flaw_stats_episode_delete();

-- The refused updates raise the message their trigger names, as SQLite's RAISE(ABORT) does.
CREATE FUNCTION flaw_stats_refuse() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    RAISE EXCEPTION '%', TG_ARGV[0];
END;
$$;

CREATE TRIGGER flaw_stats_episode_fixed BEFORE UPDATE OF session_id ON episodes
FOR EACH ROW WHEN (NEW.session_id IS DISTINCT FROM OLD.session_id)
EXECUTE FUNCTION flaw_stats_refuse('episodes.session_id is fixed once stored (delete and insert the episode instead)');

-- Flaws: their session's counts and their kind's totals.
CREATE FUNCTION flaw_stats_flaw_insert() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    -- The session's and the kind's shares out ...
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 0, 0, 0, -st.flaws,
           -st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = NEW.session_id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        flaws = flaw_totals_sessions.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_sessions.trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, -SUM(t.flaws), -COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = NEW.session_id AND t.kind = NEW.kind AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaw_totals_kinds.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_kinds.trials_with_flaw + excluded.trials_with_flaw;
    -- ... the change ...
    INSERT INTO flaw_trial_kinds (session_id, trial, kind, flaws)
    VALUES (NEW.session_id, COALESCE(NEW.episode_index, -1), NEW.kind, 1)
    ON CONFLICT (session_id, kind, trial) DO UPDATE SET flaws = flaw_trial_kinds.flaws + 1;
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
        flaws = flaw_totals_sessions.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_sessions.trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, SUM(t.flaws), COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = NEW.session_id AND t.kind = NEW.kind AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaw_totals_kinds.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_kinds.trials_with_flaw + excluded.trials_with_flaw;
    RETURN NULL;
END;
$$;
CREATE TRIGGER flaw_stats_flaw_insert AFTER INSERT ON flaws
FOR EACH ROW EXECUTE FUNCTION flaw_stats_flaw_insert();

-- A flaw's rule counts leave first, while the flaw row still says where they were counted
-- (the ON DELETE CASCADE then finds nothing left to delete).
CREATE FUNCTION flaw_stats_flaw_before_delete() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    DELETE FROM flaw_rules WHERE flaw_id = OLD.id;
    RETURN OLD;
END;
$$;
CREATE TRIGGER flaw_stats_flaw_before_delete BEFORE DELETE ON flaws
FOR EACH ROW EXECUTE FUNCTION flaw_stats_flaw_before_delete();
CREATE FUNCTION flaw_stats_flaw_delete() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    INSERT INTO flaw_totals_sessions
        (session_kind, scenario, rule_set_key, sessions, cycles, trials, flaws, trials_with_flaw)
    SELECT s.kind, s.scenario, COALESCE(s.rule_set_version, -1), 0, 0, 0, -st.flaws,
           -st.trials_with_flaw
    FROM sessions s JOIN flaw_session_stats st ON st.session_id = s.id
    WHERE s.id = OLD.session_id AND s.status <> 'deleted'
    ON CONFLICT (session_kind, rule_set_key, scenario) DO UPDATE SET
        flaws = flaw_totals_sessions.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_sessions.trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, -SUM(t.flaws), -COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = OLD.session_id AND t.kind = OLD.kind AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaw_totals_kinds.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_kinds.trials_with_flaw + excluded.trials_with_flaw;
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
        flaws = flaw_totals_sessions.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_sessions.trials_with_flaw + excluded.trials_with_flaw;
    INSERT INTO flaw_totals_kinds (session_kind, kind, flaws, trials_with_flaw)
    SELECT s.kind, t.kind, SUM(t.flaws), COUNT(*)
    FROM flaw_trial_kinds t JOIN sessions s ON s.id = t.session_id
    WHERE t.session_id = OLD.session_id AND t.kind = OLD.kind AND s.status <> 'deleted'
    GROUP BY s.kind, t.kind
    ON CONFLICT (session_kind, kind) DO UPDATE SET
        flaws = flaw_totals_kinds.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_kinds.trials_with_flaw + excluded.trials_with_flaw;
    RETURN NULL;
END;
$$;
CREATE TRIGGER flaw_stats_flaw_delete AFTER DELETE ON flaws
FOR EACH ROW EXECUTE FUNCTION flaw_stats_flaw_delete();

CREATE TRIGGER flaw_stats_flaw_fixed BEFORE UPDATE OF session_id, episode_index, kind ON flaws
FOR EACH ROW WHEN (NEW.session_id IS DISTINCT FROM OLD.session_id
  OR NEW.episode_index IS DISTINCT FROM OLD.episode_index OR NEW.kind IS DISTINCT FROM OLD.kind)
EXECUTE FUNCTION flaw_stats_refuse('flaws.session_id, episode_index and kind are fixed once stored (replace the flaw instead)');

-- Flaw rules: the rule's totals, counted in the trial of their flaw.
CREATE FUNCTION flaw_stats_rule_insert() RETURNS trigger LANGUAGE plpgsql AS $$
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
        flaws = flaw_totals_rules.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_rules.trials_with_flaw + excluded.trials_with_flaw,
        fired_count = flaw_totals_rules.fired_count + excluded.fired_count;
    INSERT INTO flaw_trial_rules (session_id, trial, rule_set_version, rule_index, flaws, fired_count)
    SELECT f.session_id, COALESCE(f.episode_index, -1), NEW.rule_set_version, NEW.rule_index, 1,
           NEW.fired_count
    FROM flaws f WHERE f.id = NEW.flaw_id
    ON CONFLICT (session_id, rule_set_version, rule_index, trial) DO UPDATE SET
        flaws = flaw_trial_rules.flaws + 1,
        fired_count = flaw_trial_rules.fired_count + excluded.fired_count;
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
        flaws = flaw_totals_rules.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_rules.trials_with_flaw + excluded.trials_with_flaw,
        fired_count = flaw_totals_rules.fired_count + excluded.fired_count;
    RETURN NULL;
END;
$$;
CREATE TRIGGER flaw_stats_rule_insert AFTER INSERT ON flaw_rules
FOR EACH ROW EXECUTE FUNCTION flaw_stats_rule_insert();
CREATE FUNCTION flaw_stats_rule_fired() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    UPDATE flaw_trial_rules SET fired_count = fired_count + NEW.fired_count - OLD.fired_count
    WHERE (session_id, trial) IN (SELECT session_id, COALESCE(episode_index, -1) FROM flaws
                                  WHERE id = NEW.flaw_id)
      AND rule_set_version = NEW.rule_set_version AND rule_index = NEW.rule_index;
    UPDATE flaw_totals_rules SET fired_count = fired_count + NEW.fired_count - OLD.fired_count
    WHERE session_kind = (SELECT s.kind FROM flaws f JOIN sessions s ON s.id = f.session_id
                          WHERE f.id = NEW.flaw_id AND s.status <> 'deleted')
      AND rule_set_version = NEW.rule_set_version AND rule_index = NEW.rule_index;
    RETURN NULL;
END;
$$;
CREATE TRIGGER flaw_stats_rule_fired AFTER UPDATE OF fired_count ON flaw_rules
FOR EACH ROW EXECUTE FUNCTION flaw_stats_rule_fired();
CREATE FUNCTION flaw_stats_rule_delete() RETURNS trigger LANGUAGE plpgsql AS $$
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
        flaws = flaw_totals_rules.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_rules.trials_with_flaw + excluded.trials_with_flaw,
        fired_count = flaw_totals_rules.fired_count + excluded.fired_count;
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
        flaws = flaw_totals_rules.flaws + excluded.flaws,
        trials_with_flaw = flaw_totals_rules.trials_with_flaw + excluded.trials_with_flaw,
        fired_count = flaw_totals_rules.fired_count + excluded.fired_count;
    RETURN NULL;
END;
$$;
CREATE TRIGGER flaw_stats_rule_delete AFTER DELETE ON flaw_rules
FOR EACH ROW EXECUTE FUNCTION flaw_stats_rule_delete();

CREATE TRIGGER flaw_stats_rule_fixed
BEFORE UPDATE OF flaw_id, rule_set_version, rule_index ON flaw_rules
FOR EACH ROW WHEN (NEW.flaw_id IS DISTINCT FROM OLD.flaw_id
  OR NEW.rule_set_version IS DISTINCT FROM OLD.rule_set_version
  OR NEW.rule_index IS DISTINCT FROM OLD.rule_index)
EXECUTE FUNCTION flaw_stats_refuse('flaw_rules.flaw_id, rule_set_version and rule_index are fixed once stored (replace the row instead)');

-- The views: 0003's names and columns, over the totals.

DROP VIEW flaw_stats_by_version;
DROP VIEW flaw_stats_by_scenario;
DROP VIEW flaw_stats_by_kind;
DROP VIEW flaw_stats_by_rule;

CREATE VIEW flaw_stats_by_version AS
SELECT session_kind, NULLIF(rule_set_key, -1) AS rule_set_version,
       CAST(SUM(cycles) AS BIGINT) AS cycles, CAST(SUM(trials) AS BIGINT) AS trials,
       CAST(SUM(flaws) AS BIGINT) AS flaws, CAST(SUM(trials_with_flaw) AS BIGINT) AS trials_with_flaw
FROM flaw_totals_sessions WHERE sessions > 0
GROUP BY session_kind, rule_set_key;

CREATE VIEW flaw_stats_by_scenario AS
SELECT session_kind, scenario, CAST(SUM(cycles) AS BIGINT) AS cycles,
       CAST(SUM(trials) AS BIGINT) AS trials, CAST(SUM(flaws) AS BIGINT) AS flaws,
       CAST(SUM(trials_with_flaw) AS BIGINT) AS trials_with_flaw
FROM flaw_totals_sessions WHERE sessions > 0
GROUP BY session_kind, scenario;

CREATE VIEW flaw_stats_by_kind AS
WITH kinds (kind) AS (VALUES ('kick-forever'), ('turn-cycle'), ('collision-stuck'), ('no-effect'))
SELECT t.session_kind, k.kind, t.cycles, t.trials,
       COALESCE(f.flaws, 0) AS flaws, COALESCE(f.trials_with_flaw, 0) AS trials_with_flaw
FROM (SELECT session_kind, CAST(SUM(cycles) AS BIGINT) AS cycles,
             CAST(SUM(trials) AS BIGINT) AS trials
      FROM flaw_totals_sessions WHERE sessions > 0 GROUP BY session_kind) t
CROSS JOIN kinds k
LEFT JOIN flaw_totals_kinds f ON f.session_kind = t.session_kind AND f.kind = k.kind;

CREATE VIEW flaw_stats_by_rule AS
SELECT f.session_kind, f.rule_set_version, f.rule_index,
       COALESCE(t.cycles, 0) AS cycles, COALESCE(t.trials, 0) AS trials,
       f.flaws, f.trials_with_flaw, f.fired_count
FROM flaw_totals_rules f
LEFT JOIN (SELECT session_kind, rule_set_key, CAST(SUM(cycles) AS BIGINT) AS cycles,
                  CAST(SUM(trials) AS BIGINT) AS trials
           FROM flaw_totals_sessions WHERE sessions > 0 GROUP BY session_kind, rule_set_key) t
       ON t.session_kind = f.session_kind AND t.rule_set_key = f.rule_set_version
WHERE f.flaws > 0;
