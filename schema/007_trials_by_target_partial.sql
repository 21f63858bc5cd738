-- fieldtune schema, migration 007: trials_by_target indexes only the rows that have a target (corrections,
-- exclusions and inclusions). Every result row has target_id NULL, and the full index gave each result insert one more
-- b-tree page to write to the WAL before its commit's fsync: 4.1 WAL frames per result insert with it, 3.1 without
-- (1000 one-row transactions on this schema, PRAGMA wal_checkpoint's frame count). Its queries ("target_id = ?")
-- imply target_id IS NOT NULL, so SQLite's planner still uses it. Applied once, in a transaction, when PRAGMA
-- user_version < 7.
DROP INDEX trials_by_target;
CREATE INDEX trials_by_target ON trials (target_id) WHERE target_id IS NOT NULL;
