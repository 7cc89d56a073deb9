-- The daemon's additions: each rule set's JSON (so it can be played again), the job that made
-- it, a job's checkpoint (how far it got, so that a restart resumes it), its result and a
-- cancel request another process can set, and each evaluation match's outcome.

ALTER TABLE rule_sets ADD COLUMN rules_json TEXT;
ALTER TABLE rule_sets ADD COLUMN job_id INTEGER REFERENCES jobs (id);

ALTER TABLE jobs ADD COLUMN checkpoint TEXT;  -- JSON, job-kind specific
ALTER TABLE jobs ADD COLUMN result TEXT;      -- JSON, job-kind specific
ALTER TABLE jobs ADD COLUMN cancel_requested INTEGER NOT NULL DEFAULT 0 CHECK (cancel_requested IN (0, 1));

ALTER TABLE matches ADD COLUMN outcome TEXT;  -- goal, conceded, out, timeout, full-time

CREATE UNIQUE INDEX matches_unique_in_evaluation ON matches (evaluation_id, rule_set_version, scenario, seed);
