-- fieldtune schema, migration 005: each factor's resolution, the finest setting the machine takes (e.g. 0.01 rad/s).
-- Suggestions, generated design runs and the dashboard's displays are rounded to it. Applied once, in a transaction,
-- when PRAGMA user_version < 5.

-- NULL: no resolution (settings as computed). The factor's low and high are multiples of it (checked by the API).
ALTER TABLE factors ADD COLUMN step REAL CHECK (step IS NULL OR step > 0);
