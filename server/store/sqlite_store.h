// The SQLite store (Store's implementation): the only code with SQL. Reads use a pool of read connections (WAL:
// they never wait for the writer); every write is queued to one writer thread that commits concurrent submissions
// together (group commit); a publisher thread then runs the commit listener (the live refit) and only then returns
// to each caller of the batch, while the writer already commits the next batch. A write that finds nothing queued,
// being written or waiting for publication commits and publishes on its caller's thread (no hand-off for a lone
// client; its commit overlaps the previous write's acknowledged work); the
// acknowledged listener always runs on the publisher thread. Internal to server/store/.
// Thread-safe.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "server/base/mutex.h"
#include "server/base/thread_annotations.h"
#include "server/store/store.h"

struct sqlite3;

namespace fieldtune {
namespace store_sql {
class StatementCache;
}  // namespace store_sql

// What the claim writes of one transaction did to the work queue's counters (applied after it committed).
struct LeaseDelta {
  std::uint64_t claims = 0, expiries = 0;
  std::int64_t active = 0;  // change in the number of leases held
  // The earliest lease end this write knows of (ms since the epoch, 0: none): `due_exact` when it is the minimum over
  // every lease held (after a sweep), else a lease this write set, which can only bring the due time forward.
  std::int64_t due_ms = 0;
  bool due_exact = false;
  bool touched = false;

  // Folds `later` (a write committed after this one) into this.
  void Merge(const LeaseDelta& later) {
    if (!later.touched) return;
    claims += later.claims;
    expiries += later.expiries;
    active += later.active;
    if (later.due_exact) {
      due_ms = later.due_ms;
      due_exact = true;
    } else if (later.due_ms > 0 && (due_ms == 0 || later.due_ms < due_ms)) {
      due_ms = later.due_ms;
    }
    touched = true;
  }
};

class SqliteStore final : public Store {
 public:
  ~SqliteStore() override;  // finishes every queued write, then closes
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  void SetCommitListener(CommitListener listener) override;
  void SetAcknowledgedListener(AcknowledgedListener listener) override;

  StatusOr<std::vector<Study>> ListStudies() override;
  StatusOr<Study> GetStudy(std::int64_t study_id) override;
  StatusOr<std::vector<PlannedRun>> ListRuns(std::int64_t study_id) override;
  StatusOr<std::vector<Trial>> ListTrials(std::int64_t study_id, std::int64_t after, std::int64_t* cursor) override;
  StatusOr<std::vector<TokenRecord>> ListTokens() override;

  StatusOr<Study> CreateStudy(const NewStudy& study, const std::string& actor) override;
  StatusOr<Study> UpdateStudy(std::int64_t study_id, const StudyPatch& patch, const std::string& actor) override;
  StatusOr<std::vector<TrialWrite>> AddTrials(std::int64_t study_id, const std::vector<NewTrial>& trials,
                                              const std::string& actor) override;
  StatusOr<Trial> SetExcluded(std::int64_t study_id, std::int64_t trial_id, bool excluded, const std::string& reason,
                              const std::string& actor) override;
  StatusOr<Trial> CorrectTrial(std::int64_t study_id, std::int64_t trial_id, int expected_version,
                               const TrialData& data, const std::string& reason, const std::string& actor) override;
  StatusOr<RunWrite> AddRun(std::int64_t study_id, const NewRun& run, const std::string& actor) override;
  StatusOr<PlannedRun> RemoveRun(std::int64_t study_id, std::int64_t run_id, const std::string& actor) override;
  StatusOr<TokenRecord> CreateToken(const std::string& name, const std::string& role, const Sha256Digest& hash,
                                    const std::string& actor) override;
  StatusOr<ClaimWrite> ClaimRun(std::int64_t study_id, const ClaimRequest& request, const std::string& actor) override;
  StatusOr<LeaseWrite> HeartbeatRun(std::int64_t study_id, std::int64_t run_id, const std::string& client, int lease_ms,
                                    const std::string& actor) override;
  StatusOr<LeaseWrite> ReleaseRun(std::int64_t study_id, std::int64_t run_id, const std::string& client,
                                  const std::string& actor) override;
  Status ExpireLeases() override;

  StoreStats Stats() override;

  StatusOr<BackupInfo> Backup(const std::string& dir, const std::string& actor) override;

 private:
  struct Tx;
  struct WriteOp {
    std::function<Status(Tx&)> fn;
    Status result;     // set by the writer thread before the op is handed to the publisher
    bool done = false;  // under queue_mu_ (a member of the enclosing store: not expressible as GUARDED_BY here)
    CondVar done_cv;    // its caller waits here (only the callers of a finished batch wake)
  };
  // A batch the writer finished: what committed (changes, in commit order) and every op with its exact result.
  struct Committed {
    std::vector<WriteOp*> batch;
    std::vector<Change> changes;
    std::uint64_t commits = 0;  // transactions committed for this batch (1 as a group; up to one per op alone)
    std::size_t ok_ops = 0;
    LeaseDelta leases;  // of the writes that committed, in commit order
  };
  class ReadLease;
  // One read connection and its prepared statements (a study's read runs the same dozen statements every time, and
  // parsing them was 42 % of GET /studies/{id}'s instructions). Used by one ReadLease at a time.
  struct Reader {
    sqlite3* db = nullptr;
    std::unique_ptr<store_sql::StatementCache> statements;
  };

  friend class Store;  // Store::Open constructs it
  SqliteStore() = default;
  Status Submit(std::function<Status(Tx&)> fn) EXCLUDES(queue_mu_, publish_mu_);
  void WriterLoop() EXCLUDES(queue_mu_, publish_mu_);
  // The writer thread's work on one batch (store_writer.cc): the group in one transaction with a SAVEPOINT per op;
  // when the group cannot commit (a storage fault, or SQLite rolled the transaction back), nothing of it is on disk
  // and every op runs again alone in its own transaction, so each caller gets the exact fate of its own write.
  Committed RunBatch(std::vector<WriteOp*> batch) EXCLUDES(queue_mu_);
  bool RunGroup(const std::vector<WriteOp*>& batch, Committed* out) EXCLUDES(queue_mu_);
  Status RunAlone(WriteOp& op, std::vector<Change>* changes, LeaseDelta* leases) EXCLUDES(queue_mu_);
  // Ends the writer's open transaction, if any; reopens the writer connection when SQLite cannot roll it back.
  void RollbackWriter() EXCLUDES(queue_mu_);
  // Counts a failed write by kind (full, io, other) and marks the store degraded until the next commit.
  void RecordWriteFailure(const Status& failure) EXCLUDES(queue_mu_);
  void RecordCommit() EXCLUDES(queue_mu_);  // clears degraded
  void CheckpointLoop() EXCLUDES(queue_mu_);
  // Wakes when the earliest lease is due (lease_due_ms_) and runs ExpireLeases (store_claims.cc).
  void LeaseLoop() EXCLUDES(queue_mu_);
  // At Open: the leases held and the earliest lease's end, from the database (store_claims.cc).
  Status LoadLeaseState() EXCLUDES(queue_mu_);
  void PublishLoop() EXCLUDES(queue_mu_, publish_mu_);
  // The commit listener on `ready` (in order), the stats, every op of them marked done and its caller woken, then
  // the acknowledged listener when `acknowledge_now`. Only by the holder of publisher_busy_.
  void PublishBatches(std::deque<Committed>& ready, bool acknowledge_now) EXCLUDES(queue_mu_, publish_mu_);
  // A write with nothing else being written or waiting for publication (Submit claimed writer_busy_ for it):
  // committed on the caller's thread, then published there once the publisher has finished what it was doing
  // (publisher_busy_, taken before writer_busy_ is given back); the acknowledged listener follows on the publisher
  // thread.
  Status RunInline(WriteOp& op) EXCLUDES(queue_mu_, publish_mu_);
  Reader* AcquireReader() EXCLUDES(readers_mu_);
  void ReleaseReader(Reader* reader) EXCLUDES(readers_mu_);

  std::string path_;
  Options options_;
  // Used by whoever holds writer_busy_ (the writer thread, or a caller writing inline), and Open/the destructor
  // before/after the writer thread runs.
  sqlite3* writer_db_ = nullptr;
  // writer_db_'s prepared statements, with the same confinement (StatementCache::Use while a batch runs).
  std::unique_ptr<store_sql::StatementCache> writer_statements_;

  Mutex queue_mu_;
  CondVar queue_cv_;  // the writer waits for work
  std::deque<WriteOp*> queue_ GUARDED_BY(queue_mu_);
  bool writer_busy_ GUARDED_BY(queue_mu_) = false;  // a batch is being written (writer_db_ is taken)
  bool stopping_ GUARDED_BY(queue_mu_) = false;
  StoreStats stats_ GUARDED_BY(queue_mu_);
  CommitListener listener_ GUARDED_BY(queue_mu_);
  AcknowledgedListener acknowledged_ GUARDED_BY(queue_mu_);
  std::thread writer_;
  // WAL checkpoints run here (PASSIVE, every kCheckpointInterval), not inside a writer's COMMIT, so a checkpoint's
  // fsyncs never stall a group commit.
  sqlite3* checkpoint_db_ = nullptr;  // the checkpoint thread's alone
  CondVar checkpoint_cv_;             // with queue_mu_
  // Finished batches wait here for the publisher thread, which runs the commit listener (in commit order) and then
  // wakes the batch's callers.
  Mutex publish_mu_ ACQUIRED_BEFORE(queue_mu_);
  CondVar publish_cv_;
  std::deque<Committed> published_ GUARDED_BY(publish_mu_);
  // The commit listener is running (on the publisher thread, or on an inline writer's): one at a time, in order.
  bool publisher_busy_ GUARDED_BY(publish_mu_) = false;
  CondVar publisher_idle_cv_;  // with publish_mu_: publisher_busy_ became false (a committed inline write waits)
  bool acknowledge_pending_ GUARDED_BY(publish_mu_) = false;  // an inline write's acknowledged listener is due
  bool publish_stopping_ GUARDED_BY(publish_mu_) = false;
  std::thread publisher_;
  std::thread checkpointer_;
  std::thread lease_thread_;
  CondVar lease_cv_;  // with queue_mu_
  // Milliseconds since the epoch when the earliest lease ends (0: none held), as of the latest claim write.
  std::int64_t lease_due_ms_ GUARDED_BY(queue_mu_) = 0;

  Mutex readers_mu_;
  CondVar readers_cv_;
  std::vector<Reader*> idle_readers_ GUARDED_BY(readers_mu_);
  std::vector<std::unique_ptr<Reader>> all_readers_;  // filled by Open, then only read (closed by the destructor)
};

}  // namespace fieldtune
