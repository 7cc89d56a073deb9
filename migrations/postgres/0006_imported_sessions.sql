-- PostgreSQL twin of ../0006_imported_sessions.sql: sessions imported from rcssserver game
-- logs are of kind `imported`. PostgreSQL alters the CHECK constraint in place (0001 let it
-- take its default name, sessions_kind_check); the index is the SQLite migration's.

ALTER TABLE sessions DROP CONSTRAINT sessions_kind_check;
ALTER TABLE sessions ADD CONSTRAINT sessions_kind_check
    CHECK (kind IN ('human', 'agent', 'synthetic', 'imported'));
CREATE INDEX sessions_by_kind_status ON sessions (kind, status);
