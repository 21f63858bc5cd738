-- fieldtune schema, migration 003: where a run on the sheet came from. Applied once, in a transaction, when
-- PRAGMA user_version < 3.

-- 'design': one of the design's planned runs; 'added': appended later by POST /studies/{id}/runs (an adopted
-- suggestion or a manual run).
ALTER TABLE runs ADD COLUMN source TEXT NOT NULL DEFAULT 'design' CHECK (source IN ('design', 'added'));

-- Why an added run was added: "manual" or the adopted suggestion's reason ("explore", "confirm", ...); '' for design runs.
ALTER TABLE runs ADD COLUMN reason TEXT NOT NULL DEFAULT '';

-- Runs added before this migration: their run.create audit entry (written in the same transaction as the run) names
-- the run and its reason. (Details that are not JSON read as NULL, whatever order SQLite evaluates the terms in.)
CREATE TEMP TABLE added_runs AS
  SELECT study_id, json_extract(CASE WHEN json_valid(detail) THEN detail END, '$.run') AS run_id,
         json_extract(CASE WHEN json_valid(detail) THEN detail END, '$.reason') AS reason
  FROM audit_log WHERE action = 'run.create' ORDER BY id;
UPDATE runs SET source = 'added',
                reason = coalesce((SELECT a.reason FROM added_runs a WHERE a.study_id = runs.study_id
                                   AND a.run_id = runs.id LIMIT 1), 'manual')
WHERE EXISTS (SELECT 1 FROM added_runs a WHERE a.study_id = runs.study_id AND a.run_id = runs.id);
DROP TABLE added_runs;
