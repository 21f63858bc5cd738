// The store: every study, run, trial, token and audit entry, behind an interface (leveldb's DB / DBImpl): callers
// see this class and the domain types (types.h); the SQLite implementation and its threads are in sqlite_store.h.
// Thread-safe: every method may be called from any thread.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "server/store/types.h"

namespace fieldtune {

class Store {
 public:
  struct Options {
    int busy_timeout_ms = 5000;  // how long a connection waits for a lock held elsewhere: 0..3600000
    int max_batch = 256;         // writes committed together at most (group commit): 1..65536
    int read_connections = 8;    // the read pool (every read holds one while it runs): 1..256
    std::string vfs;             // the SQLite VFS by name (empty: SQLite's default); must be registered

    // OK when every field is usable; otherwise InvalidArgument naming the field, its value and the allowed range
    // (ceres' Options::IsValid, core's OptimizeOptions::Validate). Open() refuses options that do not validate.
    Status Validate() const;
  };
  using CommitListener = std::function<void(const std::vector<Change>&)>;

  // Validates `options`, then opens (creating) the database at `path` (":memory:" not supported: readers need the file), applies the
  // migrations, sets WAL, synchronous=FULL, foreign keys and the busy timeout, and starts the writer thread.
  // The SQLite implementation (sqlite_store.h).
  static StatusOr<std::unique_ptr<Store>> Open(const std::string& path, const Options& options);
  virtual ~Store() = default;  // finishes every queued write, then closes

  // Called on the publisher thread after each commit, in commit order, before any caller of that batch returns.
  // Set before writing.
  virtual void SetCommitListener(CommitListener listener) = 0;

  // Reads. NotFound when the study does not exist.
  virtual StatusOr<std::vector<Study>> ListStudies() = 0;
  virtual StatusOr<Study> GetStudy(std::int64_t study_id) = 0;
  virtual StatusOr<std::vector<PlannedRun>> ListRuns(std::int64_t study_id) = 0;
  // Trials whose latest row is after `after` (0: all), in id order; `*cursor` gets the latest row id of the study.
  virtual StatusOr<std::vector<Trial>> ListTrials(std::int64_t study_id, std::int64_t after, std::int64_t* cursor) = 0;
  virtual StatusOr<std::vector<TokenRecord>> ListTokens() = 0;

  // Writes; each returns after its transaction committed (or failed, changing nothing).
  virtual StatusOr<Study> CreateStudy(const NewStudy& study, const std::string& actor) = 0;
  virtual StatusOr<Study> UpdateStudy(std::int64_t study_id, const StudyPatch& patch, const std::string& actor) = 0;
  // All trials or none. A trial whose client_id is already stored with the same request returns the stored one
  // (replay = true); with another request nothing at all is stored and the answer is that one stored trial alone,
  // marked key_reused.
  // NotFound for a missing study or run.
  virtual StatusOr<std::vector<TrialWrite>> AddTrials(std::int64_t study_id, const std::vector<NewTrial>& trials,
                                              const std::string& actor) = 0;
  // Exclude (true) or include (false) with a reason. NotFound when the trial is not in the study. A trial already
  // so is returned as it is: nothing written, its version and reason unchanged (a retried exclusion is a no-op).
  virtual StatusOr<Trial> SetExcluded(std::int64_t study_id, std::int64_t trial_id, bool excluded, const std::string& reason,
                              const std::string& actor) = 0;
  // A correction: new settings and responses. Aborted when `expected_version` is not the current version
  // (kAnyVersion: whatever version is current, as If-Match: *).
  virtual StatusOr<Trial> CorrectTrial(std::int64_t study_id, std::int64_t trial_id, int expected_version,
                               const TrialData& data, const std::string& reason, const std::string& actor) = 0;
  // Appends a run to the plan (store_runs.cc): std_order and run_order one past the largest, the last run's block.
  // A client_id already used for a run of the study returns that run (replay = true) and writes nothing.
  // NotFound for a missing study, FailedPrecondition when it is archived.
  virtual StatusOr<RunWrite> AddRun(std::int64_t study_id, const NewRun& run, const std::string& actor) = 0;
  // Removes an added run that no trial names (store_runs.cc): an adopted suggestion nobody will run. Audited
  // "run.remove" with the run's settings, reason and run order (the audit log keeps it; no trial is ever deleted).
  // Returns the run as it was. NotFound when the run is not in the study; FailedPrecondition (naming why) when the
  // study is archived, the run is one of the design's, a trial names it, or a client holds an unexpired claim on it.
  virtual StatusOr<PlannedRun> RemoveRun(std::int64_t study_id, std::int64_t run_id, const std::string& actor) = 0;
  // The work queue (store_claims.cc). Every claim write first returns the study's expired leases to the pool
  // (audited "run.lease_expired"). ClaimRun: see ClaimRequest; a new claim is audited "run.claim" (and an adopted
  // fallback "run.create" as AddRun). NotFound for a missing study, FailedPrecondition when it is archived.
  virtual StatusOr<ClaimWrite> ClaimRun(std::int64_t study_id, const ClaimRequest& request, const std::string& actor) = 0;
  // Extends `client`'s lease on the run to now + lease_ms (audited "run.heartbeat" is not written: heartbeats are
  // frequent; the lease's end is on the run). NotFound when the run is not in the study.
  virtual StatusOr<LeaseWrite> HeartbeatRun(std::int64_t study_id, std::int64_t run_id, const std::string& client,
                                            int lease_ms, const std::string& actor) = 0;
  // Gives `client`'s claim back (audited "run.release"). NotFound when the run is not in the study.
  virtual StatusOr<LeaseWrite> ReleaseRun(std::int64_t study_id, std::int64_t run_id, const std::string& client,
                                          const std::string& actor) = 0;
  // Returns every expired lease of every study to the pool (the lease thread calls it when one is due).
  virtual Status ExpireLeases() = 0;
  // Stores a token (hash only). AlreadyExists when the same secret is stored.
  virtual StatusOr<TokenRecord> CreateToken(const std::string& name, const std::string& role, const Sha256Digest& hash,
                                    const std::string& actor) = 0;

  virtual StoreStats Stats() = 0;

  // An online backup (store_backup.cc): one consistent snapshot of the database, copied a few pages at a time
  // under one read transaction (WAL: writers go on committing), into a new file fieldtune-<UTC time>.db in `dir`
  // (created when missing; the name is the server's, never a caller's), fsynced and renamed into place, in
  // rollback-journal mode (one self-contained file). Audited as "backup.create". One backup at a time.
  virtual StatusOr<BackupInfo> Backup(const std::string& dir, const std::string& actor) = 0;
};

}  // namespace fieldtune
