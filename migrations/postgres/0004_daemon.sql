-- PostgreSQL twin of ../0004_daemon.sql: each rule set's JSON and the job that made it, a
-- job's checkpoint, result and cancel request, and each evaluation match's outcome.

ALTER TABLE rule_sets ADD COLUMN rules_json TEXT;
ALTER TABLE rule_sets ADD COLUMN job_id BIGINT REFERENCES jobs (id);

ALTER TABLE jobs ADD COLUMN checkpoint TEXT;
ALTER TABLE jobs ADD COLUMN result TEXT;
ALTER TABLE jobs ADD COLUMN cancel_requested BIGINT NOT NULL DEFAULT 0 CHECK (cancel_requested IN (0, 1));

ALTER TABLE matches ADD COLUMN outcome TEXT;

CREATE UNIQUE INDEX matches_unique_in_evaluation ON matches (evaluation_id, rule_set_version, scenario, seed);
