-- fieldtune schema, migration 001: studies, their design and runs, append-only trials, tokens, audit log.
-- Applied once, in a transaction, when PRAGMA user_version < 1. Every table is STRICT; foreign keys are on.

CREATE TABLE studies (
  id          INTEGER PRIMARY KEY,
  name        TEXT    NOT NULL CHECK (length(name) BETWEEN 1 AND 200),
  notes       TEXT    NOT NULL DEFAULT '',
  archived    INTEGER NOT NULL DEFAULT 0 CHECK (archived IN (0, 1)),
  model_order TEXT    NOT NULL DEFAULT 'quadratic',
  created_at  TEXT    NOT NULL,
  updated_at  TEXT    NOT NULL
) STRICT;

CREATE TABLE factors (
  study_id INTEGER NOT NULL REFERENCES studies (id),
  position INTEGER NOT NULL,
  key      TEXT    NOT NULL,
  label    TEXT    NOT NULL,
  unit     TEXT    NOT NULL,
  low      REAL    NOT NULL,
  high     REAL    NOT NULL CHECK (high > low),
  PRIMARY KEY (study_id, position),
  UNIQUE (study_id, key)
) STRICT;

CREATE TABLE responses (
  study_id   INTEGER NOT NULL REFERENCES studies (id),
  position   INTEGER NOT NULL,
  key        TEXT    NOT NULL,
  label      TEXT    NOT NULL,
  unit       TEXT    NOT NULL,
  goal       TEXT    NOT NULL CHECK (goal IN ('maximize', 'minimize', 'target', 'in_range', 'none')),
  lower      REAL,
  upper      REAL,
  target     REAL,
  weight     REAL    NOT NULL DEFAULT 1,
  importance INTEGER NOT NULL DEFAULT 3,
  min_value  REAL,   -- physical bounds (e.g. 0..100 for a success rate in percent)
  max_value  REAL,
  PRIMARY KEY (study_id, position),
  UNIQUE (study_id, key)
) STRICT;

CREATE TABLE designs (
  study_id INTEGER PRIMARY KEY REFERENCES studies (id),
  type     TEXT    NOT NULL,
  spec     TEXT    NOT NULL   -- the design request as JSON (centre points, seed, ...)
) STRICT;

CREATE TABLE runs (
  id        INTEGER PRIMARY KEY,
  study_id  INTEGER NOT NULL REFERENCES studies (id),
  std_order INTEGER NOT NULL,
  run_order INTEGER NOT NULL,
  block     INTEGER NOT NULL DEFAULT 1,
  settings  TEXT    NOT NULL,  -- JSON array of natural values in factor order
  UNIQUE (study_id, std_order)
) STRICT;

-- Append-only. kind 'result' is an original observation; 'correction', 'exclude' and 'include' rows
-- point at the original (target_id) and say who, when and why. Nothing is updated or deleted.
CREATE TABLE trials (
  id         INTEGER PRIMARY KEY,
  study_id   INTEGER NOT NULL REFERENCES studies (id),
  kind       TEXT    NOT NULL CHECK (kind IN ('result', 'correction', 'exclude', 'include')),
  target_id  INTEGER REFERENCES trials (id),
  run_id     INTEGER REFERENCES runs (id),
  settings   TEXT,     -- JSON array of natural values in factor order ('result', 'correction')
  responses  TEXT,     -- JSON object key -> value or {successes, attempts}
  outside    INTEGER NOT NULL DEFAULT 0 CHECK (outside IN (0, 1)),
  operator   TEXT    NOT NULL DEFAULT '',
  notes      TEXT    NOT NULL DEFAULT '',
  reason     TEXT    NOT NULL DEFAULT '',
  client_id  TEXT,
  created_by TEXT    NOT NULL,
  created_at TEXT    NOT NULL,
  CHECK ((kind = 'result') = (target_id IS NULL)),
  UNIQUE (study_id, client_id)
) STRICT;
CREATE INDEX trials_by_target ON trials (target_id);
CREATE INDEX trials_by_study ON trials (study_id, id);

CREATE TABLE tokens (
  id         INTEGER PRIMARY KEY,
  name       TEXT    NOT NULL,
  role       TEXT    NOT NULL CHECK (role IN ('admin', 'field', 'read')),
  hash       BLOB    NOT NULL UNIQUE,  -- SHA-256 of the secret; the secret itself is never stored
  created_at TEXT    NOT NULL
) STRICT;

CREATE TABLE audit_log (
  id       INTEGER PRIMARY KEY,
  at       TEXT    NOT NULL,
  actor    TEXT    NOT NULL,
  action   TEXT    NOT NULL,
  study_id INTEGER,
  detail   TEXT    NOT NULL DEFAULT ''
) STRICT;
