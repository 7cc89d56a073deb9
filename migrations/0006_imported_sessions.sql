-- Sessions imported from rcssserver game logs (`touchline sessions import FILE.rcg`) are of
-- kind `imported`. SQLite cannot alter a CHECK constraint in place; widening the allowed set
-- changes no stored row, and SQLite's documentation allows such a change to be made by
-- editing the table's schema text ("Making Other Kinds Of Table Schema Changes", ALTER TABLE)
-- inside the migration's transaction. `writable_schema = RESET` makes this connection read
-- the new text; the index (a real one: listings filter by kind and status) changes the
-- schema cookie, so every other connection reads it too.
PRAGMA writable_schema = ON;
UPDATE sqlite_master
   SET sql = replace(sql, 'CHECK (kind IN (''human'', ''agent'', ''synthetic''))',
                          'CHECK (kind IN (''human'', ''agent'', ''synthetic'', ''imported''))')
 WHERE type = 'table' AND name = 'sessions';
PRAGMA writable_schema = RESET;
CREATE INDEX sessions_by_kind_status ON sessions (kind, status);
