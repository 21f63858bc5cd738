-- fieldtune schema, migration 005: what a response is (issue 15). 'value' is a measured number; 'proportion' is a
-- success rate whose trials are successes out of attempts (kept as counts in trials.responses), modelled by the
-- binomial (logit) surface beside the least-squares one. Applied once, in a transaction, when PRAGMA user_version < 5.
-- Studies from before are 'value': a response whose trials came as counts is still read as a proportion (implied).
ALTER TABLE responses ADD COLUMN kind TEXT NOT NULL DEFAULT 'value' CHECK (kind IN ('value', 'proportion'));
