-- fieldtune schema, migration 004: the work queue. A run on the sheet may be claimed by one client (a crew, a rig's
-- controller) for a lease; the claim ends with a trial for the run, a release, or the lease's expiry (the audit log
-- records each: run.claim, run.release, run.lease_expired). Applied once, in a transaction, when
-- PRAGMA user_version < 4.

-- Who holds the run ("" never: NULL when nobody does) and until when (UTC, the audit log's text format
-- YYYY-MM-DDTHH:MM:SS.mmmZ, which sorts as time). Both set or both NULL.
ALTER TABLE runs ADD COLUMN claimed_by TEXT CHECK (claimed_by IS NULL OR length(claimed_by) BETWEEN 1 AND 200);
ALTER TABLE runs ADD COLUMN lease_expires_at TEXT CHECK ((lease_expires_at IS NULL) = (claimed_by IS NULL));

-- A client's own claim, the leases to expire (only the leased rows: a sweep is O(leases)), the next free run in run
-- order, and a study's latest run (the claim's check that a suggestion was computed on the current plan).
CREATE INDEX runs_by_claim ON runs (study_id, claimed_by);
CREATE INDEX runs_by_lease ON runs (study_id, lease_expires_at) WHERE lease_expires_at IS NOT NULL;
CREATE INDEX runs_by_study ON runs (study_id, id);
CREATE INDEX runs_unclaimed ON runs (study_id, run_order, id) WHERE claimed_by IS NULL;
-- Whether a run has a trial (its status): the trials that name it.
CREATE INDEX trials_by_run ON trials (run_id) WHERE run_id IS NOT NULL;
