-- fieldtune schema, migration 002: a study's optimisation region, its linear factor constraints and the factors'
-- engineering limits. Applied once, in a transaction, when PRAGMA user_version < 2. Every table is STRICT.

-- The region the optimiser and the suggestions search: the coded cube, or the sphere through the farthest planned run.
ALTER TABLE studies ADD COLUMN region TEXT NOT NULL DEFAULT 'cube' CHECK (region IN ('cube', 'sphere'));

-- Engineering limits in natural units (NULL: the design's low/high is the limit). A relocation may step outside the
-- design region up to these; they enclose the design's low..high.
ALTER TABLE factors ADD COLUMN eng_low REAL;
ALTER TABLE factors ADD COLUMN eng_high REAL;

-- Linear constraints over the factors in natural units: sum over keys of coefficients[key] * x[key] op rhs.
CREATE TABLE study_constraints (
  study_id     INTEGER NOT NULL REFERENCES studies (id),
  position     INTEGER NOT NULL,
  coefficients TEXT    NOT NULL,  -- JSON object factor key -> coefficient
  op           TEXT    NOT NULL CHECK (op IN ('<=', '>=')),
  rhs          REAL    NOT NULL,
  PRIMARY KEY (study_id, position)
) STRICT;
