-- Flaw statistics as views over sessions, episodes, flaws and flaw_rules.
--
-- A trial is an episode; a session without episode rows counts as one trial (episode -1), so
-- that free play still has a denominator. A flaw belongs to the trial whose cycle range holds
-- its first cycle (flaws.episode_index, filled when the flaw is stored; -1 when none).
-- Deleted sessions are left out. Every view keeps the session kind as a column, so a
-- query can select one kind or sum over all of them: counts add up across kinds because
-- sessions partition into kinds.

-- One row per counted session: its grouping columns, cycles and trials.
CREATE VIEW flaw_stat_sessions AS
SELECT s.id               AS session_id,
       s.kind             AS session_kind,
       s.scenario         AS scenario,
       s.rule_set_version AS rule_set_version,
       s.cycles           AS cycles,
       MAX(1, COALESCE(e.episodes, 0)) AS trials
FROM sessions s
LEFT JOIN (SELECT session_id, COUNT(*) AS episodes FROM episodes GROUP BY session_id) e
       ON e.session_id = s.id
WHERE s.status <> 'deleted';

-- One row per counted flaw with its session's grouping columns and its trial key.
CREATE VIEW flaw_stat_flaws AS
SELECT f.id                          AS flaw_id,
       f.session_id                  AS session_id,
       s.kind                        AS session_kind,
       s.scenario                    AS scenario,
       s.rule_set_version            AS rule_set_version,
       f.kind                        AS kind,
       COALESCE(f.episode_index, -1) AS trial
FROM flaws f
JOIN sessions s ON s.id = f.session_id
WHERE s.status <> 'deleted';

-- Grouped by the rule set the agent played (NULL: no rule set, e.g. human play).
CREATE VIEW flaw_stats_by_version AS
SELECT t.session_kind, t.rule_set_version, t.cycles, t.trials,
       COALESCE(f.flaws, 0) AS flaws, COALESCE(f.trials_with_flaw, 0) AS trials_with_flaw
FROM (SELECT session_kind, rule_set_version, SUM(cycles) AS cycles, SUM(trials) AS trials
      FROM flaw_stat_sessions GROUP BY session_kind, rule_set_version) t
LEFT JOIN (SELECT session_kind, rule_set_version, COUNT(*) AS flaws,
                  COUNT(DISTINCT session_id || ':' || trial) AS trials_with_flaw
           FROM flaw_stat_flaws GROUP BY session_kind, rule_set_version) f
       ON f.session_kind = t.session_kind AND f.rule_set_version IS t.rule_set_version;

-- Grouped by scenario.
CREATE VIEW flaw_stats_by_scenario AS
SELECT t.session_kind, t.scenario, t.cycles, t.trials,
       COALESCE(f.flaws, 0) AS flaws, COALESCE(f.trials_with_flaw, 0) AS trials_with_flaw
FROM (SELECT session_kind, scenario, SUM(cycles) AS cycles, SUM(trials) AS trials
      FROM flaw_stat_sessions GROUP BY session_kind, scenario) t
LEFT JOIN (SELECT session_kind, scenario, COUNT(*) AS flaws,
                  COUNT(DISTINCT session_id || ':' || trial) AS trials_with_flaw
           FROM flaw_stat_flaws GROUP BY session_kind, scenario) f
       ON f.session_kind = t.session_kind AND f.scenario = t.scenario;

-- Grouped by flaw kind: every kind appears, over all cycles and trials of the session kind.
CREATE VIEW flaw_stats_by_kind AS
WITH kinds (kind) AS (VALUES ('kick-forever'), ('turn-cycle'), ('collision-stuck'), ('no-effect'))
SELECT t.session_kind, k.kind, t.cycles, t.trials,
       COALESCE(f.flaws, 0) AS flaws, COALESCE(f.trials_with_flaw, 0) AS trials_with_flaw
FROM (SELECT session_kind, SUM(cycles) AS cycles, SUM(trials) AS trials
      FROM flaw_stat_sessions GROUP BY session_kind) t
CROSS JOIN kinds k
LEFT JOIN (SELECT session_kind, kind, COUNT(*) AS flaws,
                  COUNT(DISTINCT session_id || ':' || trial) AS trials_with_flaw
           FROM flaw_stat_flaws GROUP BY session_kind, kind) f
       ON f.session_kind = t.session_kind AND f.kind = k.kind;

-- Grouped by rule: the flaws whose window the rule fired in, over the cycles and trials of
-- the sessions that played its rule set. Only rules that fired inside some flaw appear.
CREATE VIEW flaw_stats_by_rule AS
SELECT f.session_kind, f.rule_set_version, f.rule_index,
       COALESCE(t.cycles, 0) AS cycles, COALESCE(t.trials, 0) AS trials,
       f.flaws, f.trials_with_flaw, f.fired_count
FROM (SELECT ff.session_kind, r.rule_set_version, r.rule_index, COUNT(*) AS flaws,
             COUNT(DISTINCT ff.session_id || ':' || ff.trial) AS trials_with_flaw,
             SUM(r.fired_count) AS fired_count
      FROM flaw_stat_flaws ff JOIN flaw_rules r ON r.flaw_id = ff.flaw_id
      GROUP BY ff.session_kind, r.rule_set_version, r.rule_index) f
LEFT JOIN (SELECT session_kind, rule_set_version, SUM(cycles) AS cycles, SUM(trials) AS trials
           FROM flaw_stat_sessions GROUP BY session_kind, rule_set_version) t
       ON t.session_kind = f.session_kind AND t.rule_set_version = f.rule_set_version;
