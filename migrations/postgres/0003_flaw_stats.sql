-- PostgreSQL twin of ../0003_flaw_stats.sql: flaw statistics as views, with 0003's semantics
-- (read that file's notes). SQLite's scalar MAX(a, b) is GREATEST, its null-safe `IS` is
-- IS NOT DISTINCT FROM, and sums are cast back to BIGINT (PostgreSQL sums BIGINT to NUMERIC,
-- which the store does not decode). 0005 replaces the four flaw_stats_by_* views.

CREATE VIEW flaw_stat_sessions AS
SELECT s.id               AS session_id,
       s.kind             AS session_kind,
       s.scenario         AS scenario,
       s.rule_set_version AS rule_set_version,
       s.cycles           AS cycles,
       GREATEST(1, COALESCE(e.episodes, 0)) AS trials
FROM sessions s
LEFT JOIN (SELECT session_id, COUNT(*) AS episodes FROM episodes GROUP BY session_id) e
       ON e.session_id = s.id
WHERE s.status <> 'deleted';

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

CREATE VIEW flaw_stats_by_version AS
SELECT t.session_kind, t.rule_set_version, t.cycles, t.trials,
       COALESCE(f.flaws, 0) AS flaws, COALESCE(f.trials_with_flaw, 0) AS trials_with_flaw
FROM (SELECT session_kind, rule_set_version, CAST(SUM(cycles) AS BIGINT) AS cycles,
             CAST(SUM(trials) AS BIGINT) AS trials
      FROM flaw_stat_sessions GROUP BY session_kind, rule_set_version) t
LEFT JOIN (SELECT session_kind, rule_set_version, COUNT(*) AS flaws,
                  COUNT(DISTINCT session_id || ':' || trial) AS trials_with_flaw
           FROM flaw_stat_flaws GROUP BY session_kind, rule_set_version) f
       ON f.session_kind = t.session_kind
      AND f.rule_set_version IS NOT DISTINCT FROM t.rule_set_version;

CREATE VIEW flaw_stats_by_scenario AS
SELECT t.session_kind, t.scenario, t.cycles, t.trials,
       COALESCE(f.flaws, 0) AS flaws, COALESCE(f.trials_with_flaw, 0) AS trials_with_flaw
FROM (SELECT session_kind, scenario, CAST(SUM(cycles) AS BIGINT) AS cycles,
             CAST(SUM(trials) AS BIGINT) AS trials
      FROM flaw_stat_sessions GROUP BY session_kind, scenario) t
LEFT JOIN (SELECT session_kind, scenario, COUNT(*) AS flaws,
                  COUNT(DISTINCT session_id || ':' || trial) AS trials_with_flaw
           FROM flaw_stat_flaws GROUP BY session_kind, scenario) f
       ON f.session_kind = t.session_kind AND f.scenario = t.scenario;

CREATE VIEW flaw_stats_by_kind AS
WITH kinds (kind) AS (VALUES ('kick-forever'), ('turn-cycle'), ('collision-stuck'), ('no-effect'))
SELECT t.session_kind, k.kind, t.cycles, t.trials,
       COALESCE(f.flaws, 0) AS flaws, COALESCE(f.trials_with_flaw, 0) AS trials_with_flaw
FROM (SELECT session_kind, CAST(SUM(cycles) AS BIGINT) AS cycles,
             CAST(SUM(trials) AS BIGINT) AS trials
      FROM flaw_stat_sessions GROUP BY session_kind) t
CROSS JOIN kinds k
LEFT JOIN (SELECT session_kind, kind, COUNT(*) AS flaws,
                  COUNT(DISTINCT session_id || ':' || trial) AS trials_with_flaw
           FROM flaw_stat_flaws GROUP BY session_kind, kind) f
       ON f.session_kind = t.session_kind AND f.kind = k.kind;

CREATE VIEW flaw_stats_by_rule AS
SELECT f.session_kind, f.rule_set_version, f.rule_index,
       COALESCE(t.cycles, 0) AS cycles, COALESCE(t.trials, 0) AS trials,
       f.flaws, f.trials_with_flaw, f.fired_count
FROM (SELECT ff.session_kind, r.rule_set_version, r.rule_index, COUNT(*) AS flaws,
             COUNT(DISTINCT ff.session_id || ':' || ff.trial) AS trials_with_flaw,
             CAST(SUM(r.fired_count) AS BIGINT) AS fired_count
      FROM flaw_stat_flaws ff JOIN flaw_rules r ON r.flaw_id = ff.flaw_id
      GROUP BY ff.session_kind, r.rule_set_version, r.rule_index) f
LEFT JOIN (SELECT session_kind, rule_set_version, CAST(SUM(cycles) AS BIGINT) AS cycles,
                  CAST(SUM(trials) AS BIGINT) AS trials
           FROM flaw_stat_sessions GROUP BY session_kind, rule_set_version) t
       ON t.session_kind = f.session_kind AND t.rule_set_version = f.rule_set_version;
