// SqliteStore's writer, publisher and checkpoint threads: group commit with every storage fault isolated to the
// writes it hit, every SQLite result checked.
//
// A batch first runs as one transaction with a SAVEPOINT per write; a write that fails for its content (not found,
// archived, a duplicate) is rolled back to its savepoint alone and the others commit together. When the group cannot
// commit (SQLITE_FULL, an I/O error, or SQLite rolled the whole transaction back on its own), nothing of it is on
// disk — SQLite commits a transaction entirely or not at all — and each write of the batch runs again alone in its
// own transaction: a write is then acknowledged only after its own COMMIT returned SQLITE_OK, a caller told of a
// failure has nothing on disk, and the commit listener hears of exactly the writes that committed. (One caveat, the
// same for every SQLite application: when the fsync of a COMMIT fails, its frames may already be in the WAL file
// unindexed; the next write overwrites them or restarts the WAL with new salts, so they never become visible while
// the server runs, and a retry with the same client_id is answered as a replay even if a crash revives them.)
#include <sqlite3.h>

#include <chrono>

#include "server/store/sqlite_store.h"
#include "server/store/store_sql.h"
#include "server/store/store_tx.h"

namespace fieldtune {

using store_sql::Exec;
using store_sql::IsStorageFault;

Status SqliteStore::Submit(std::function<Status(Tx&)> fn) {
  WriteOp op;
  op.fn = std::move(fn);
  bool inline_write = false;
  {
    // Nothing being written or waiting for publication (a lone client): this caller commits and publishes its write
    // itself, so its answer waits for no other thread's wake-up (two hand-offs and three wake-ups on a busy machine).
    // The publisher may still be busy (the previous write's acknowledged listener, or publishing an earlier batch):
    // the commit overlaps that, and RunInline waits for it before publishing.
    MutexLock publish_lock(&publish_mu_);
    MutexLock lock(&queue_mu_);
    if (stopping_) return UnavailableError("the server is shutting down");
    inline_write = !writer_busy_ && queue_.empty() && published_.empty();
    if (inline_write) writer_busy_ = true;
  }
  if (inline_write) return RunInline(op);
  MutexLock lock(&queue_mu_);
  if (stopping_) return UnavailableError("the server is shutting down");
  queue_.push_back(&op);
  queue_cv_.Signal();
  while (!op.done) op.done_cv.Wait(&queue_mu_);
  return op.result;
}

Status SqliteStore::RunInline(WriteOp& op) {
  Committed done = RunBatch({&op});
  {
    // What the publisher is doing was committed before this write (nothing can have been committed since: this caller
    // held writer_busy_), so it goes first; then this caller takes the publisher's turn. Only then may the writer
    // thread commit what queued meanwhile: its batches wait for this publication (publisher_busy_), so the listener
    // still hears every commit in commit order.
    MutexLock publish_lock(&publish_mu_);
    while (publisher_busy_) publisher_idle_cv_.Wait(&publish_mu_);
    publisher_busy_ = true;
    MutexLock lock(&queue_mu_);
    writer_busy_ = false;
    if (!queue_.empty() || stopping_) queue_cv_.SignalAll();
  }
  std::deque<Committed> ready;
  ready.push_back(std::move(done));
  PublishBatches(ready, false);
  {
    // The acknowledged listener's work follows on the publisher thread, while this caller answers.
    MutexLock publish_lock(&publish_mu_);
    publisher_busy_ = false;
    acknowledge_pending_ = true;
  }
  publish_cv_.SignalAll();
  return op.result;
}

void SqliteStore::WriterLoop() {
  for (;;) {
    std::vector<WriteOp*> batch;
    {
      MutexLock lock(&queue_mu_);
      // A caller writing inline has the connection (writer_busy_): wait for it, also when stopping.
      while (writer_busy_ || (!stopping_ && queue_.empty())) queue_cv_.Wait(&queue_mu_);
      if (queue_.empty()) return;  // stopping and drained
      writer_busy_ = true;
      while (!queue_.empty() && static_cast<int>(batch.size()) < options_.max_batch) {
        batch.push_back(queue_.front());
        queue_.pop_front();
      }
    }
    Committed done = RunBatch(std::move(batch));
    // Hand the finished batch to the publisher (refit, then acknowledge) and start on the next batch at once,
    // so the next commit's fsync overlaps this batch's refit. The writer counts as busy until the batch is queued for
    // publication: an inline write committed later must not publish before it.
    {
      MutexLock publish_lock(&publish_mu_);
      published_.push_back(std::move(done));
      MutexLock lock(&queue_mu_);
      writer_busy_ = false;
    }
    publish_cv_.Signal();
  }
}

SqliteStore::Committed SqliteStore::RunBatch(std::vector<WriteOp*> batch) {
  Committed out;
  out.batch = std::move(batch);
  if (out.batch.size() > 1 && RunGroup(out.batch, &out)) return out;
  // One write, or a group that could not commit (nothing of it is on disk): each write alone, in batch order.
  out.changes.clear();
  out.commits = 0;
  out.ok_ops = 0;
  out.leases = LeaseDelta{};
  for (WriteOp* op : out.batch) {
    std::vector<Change> changes;
    LeaseDelta leases;
    op->result = RunAlone(*op, &changes, &leases);
    if (!op->result.ok()) continue;
    out.leases.Merge(leases);
    out.commits += 1;
    out.ok_ops += 1;
    for (Change& c : changes) out.changes.push_back(std::move(c));
  }
  return out;
}

bool SqliteStore::RunGroup(const std::vector<WriteOp*>& batch, Committed* out) {
  store_sql::StatementCache::Use statements(writer_statements_.get(), writer_db_);
  if (!Exec(writer_db_, "BEGIN IMMEDIATE").ok()) {
    RollbackWriter();
    return false;  // each write alone reports its own failure
  }
  std::vector<Change> changes;
  LeaseDelta leases;
  std::size_t ok_ops = 0;
  for (WriteOp* op : batch) {
    if (!Exec(writer_db_, "SAVEPOINT op").ok()) {
      RollbackWriter();
      return false;
    }
    Tx op_tx{writer_db_, {}};
    Status s = op->fn(op_tx);
    if (s.ok()) {
      if (!Exec(writer_db_, "RELEASE op").ok()) {
        RollbackWriter();
        return false;
      }
      for (Change& c : op_tx.changes) changes.push_back(std::move(c));
      leases.Merge(op_tx.leases);
      ++ok_ops;
    } else if (IsStorageFault(s) || sqlite3_get_autocommit(writer_db_)) {
      // The storage failed under this write, or SQLite already rolled the whole transaction back: the group is
      // lost and every write runs again alone (this one may then succeed, or fail on its own).
      RollbackWriter();
      return false;
    } else {
      // A write refused for its content: undo it alone, keep the group.
      if (!Exec(writer_db_, "ROLLBACK TO op").ok() || !Exec(writer_db_, "RELEASE op").ok()) {
        RollbackWriter();
        return false;
      }
    }
    op->result = s;
  }
  Status commit = Exec(writer_db_, "COMMIT");
  if (!commit.ok()) {
    RecordWriteFailure(commit);
    RollbackWriter();
    return false;
  }
  RecordCommit();
  out->changes = std::move(changes);
  out->commits = 1;
  out->ok_ops = ok_ops;
  out->leases = leases;
  return true;
}

Status SqliteStore::RunAlone(WriteOp& op, std::vector<Change>* changes, LeaseDelta* leases) {
  store_sql::StatementCache::Use statements(writer_statements_.get(), writer_db_);
  Status begin = Exec(writer_db_, "BEGIN IMMEDIATE");
  if (!begin.ok()) {
    RecordWriteFailure(begin);
    RollbackWriter();
    return begin;
  }
  Tx tx{writer_db_, {}};
  Status s = op.fn(tx);
  if (!s.ok()) {
    if (IsStorageFault(s)) RecordWriteFailure(s);
    RollbackWriter();  // nothing of this write stays
    return s;
  }
  Status commit = Exec(writer_db_, "COMMIT");
  if (!commit.ok()) {
    RecordWriteFailure(commit);
    RollbackWriter();
    return commit;
  }
  RecordCommit();
  *changes = std::move(tx.changes);
  *leases = tx.leases;
  return Status::Ok();
}

void SqliteStore::RollbackWriter() {
  if (sqlite3_get_autocommit(writer_db_)) return;  // no transaction open (SQLite may have rolled it back itself)
  Status rollback = Exec(writer_db_, "ROLLBACK");
  if (rollback.ok() || sqlite3_get_autocommit(writer_db_)) return;
  // SQLite could not roll back (it keeps the transaction open): a fresh connection starts clean, and the rollback
  // journal of the stuck one is discarded with it (in WAL mode an uncommitted transaction was never visible).
  RecordWriteFailure(rollback);
  sqlite3* stuck = writer_db_;
  StatusOr<sqlite3*> fresh = store_sql::OpenDatabase(path_, true, options_);
  if (!fresh.ok()) return;  // keep the old one; the next write reports the failure
  if (!Exec(*fresh, "PRAGMA wal_autocheckpoint = 0").ok()) {
    store_sql::CloseDatabase(*fresh);
    return;
  }
  writer_db_ = *fresh;
  writer_statements_->Clear();  // they belong to the stuck connection (none is in use: every write's Stmts are gone)
  store_sql::CloseDatabase(stuck);
}

void SqliteStore::RecordWriteFailure(const Status& failure) {
  MutexLock lock(&queue_mu_);
  switch (failure.code()) {
    case StatusCode::kResourceExhausted: stats_.write_failures_full += 1; break;
    case StatusCode::kUnavailable: stats_.write_failures_io += 1; break;
    default: stats_.write_failures_other += 1; break;
  }
  stats_.degraded = true;
  stats_.last_write_failure = failure.message();
}

void SqliteStore::RecordCommit() {
  MutexLock lock(&queue_mu_);
  stats_.degraded = false;  // the storage takes writes again
}

void SqliteStore::PublishLoop() {
  for (;;) {
    // Every batch finished meanwhile is published together: one refit per study for all of them.
    std::deque<Committed> ready;
    bool acknowledge = false;
    {
      MutexLock lock(&publish_mu_);
      // An inline write publishing (publisher_busy_) goes first, also when stopping.
      while (publisher_busy_ || (!publish_stopping_ && published_.empty() && !acknowledge_pending_)) {
        publish_cv_.Wait(&publish_mu_);
      }
      if (published_.empty() && !acknowledge_pending_) return;  // stopping and drained
      ready.swap(published_);
      acknowledge = acknowledge_pending_;
      acknowledge_pending_ = false;
      publisher_busy_ = true;
    }
    if (!ready.empty()) {
      PublishBatches(ready, true);
    } else if (acknowledge) {
      AcknowledgedListener acknowledged;
      {
        MutexLock lock(&queue_mu_);
        acknowledged = acknowledged_;
      }
      if (acknowledged) acknowledged();
    }
    MutexLock lock(&publish_mu_);
    publisher_busy_ = false;
    publisher_idle_cv_.SignalAll();  // an inline write may wait to publish
  }
}

void SqliteStore::PublishBatches(std::deque<Committed>& ready, bool acknowledge_now) {
  CommitListener listener;
  AcknowledgedListener acknowledged;
  {
    MutexLock lock(&queue_mu_);
    listener = listener_;
    acknowledged = acknowledged_;
  }
  std::vector<Change> changes;
  for (Committed& c : ready) {
    for (Change& change : c.changes) changes.push_back(std::move(change));
  }
  if (listener && !changes.empty()) listener(changes);
  std::uint64_t trials = 0;
  for (const Change& change : changes) trials += change.trials.size();
  {
    MutexLock lock(&queue_mu_);
    stats_.trials_written += trials;
    bool lease_changed = false;
    for (const Committed& c : ready) {
      if (c.leases.touched) {
        stats_.claims += c.leases.claims;
        stats_.lease_expiries += c.leases.expiries;
        stats_.active_leases += c.leases.active;
        if (c.leases.due_exact) {
          lease_due_ms_ = c.leases.due_ms;
        } else if (c.leases.due_ms > 0 && (lease_due_ms_ == 0 || c.leases.due_ms < lease_due_ms_)) {
          lease_due_ms_ = c.leases.due_ms;
        }
        lease_changed = true;
      }
      stats_.commits += c.commits;
      stats_.writes += c.ok_ops;
      for (WriteOp* op : c.batch) {
        op->done = true;
        op->done_cv.Signal();  // under the lock: the op lives on its caller's stack until it sees done
      }
    }
    if (lease_changed) lease_cv_.Signal();
  }
  if (acknowledge_now && acknowledged && !changes.empty()) acknowledged();  // the callers are on their way
}

void SqliteStore::CheckpointLoop() {
  constexpr auto kCheckpointInterval = std::chrono::milliseconds(500);
  for (;;) {
    {
      MutexLock lock(&queue_mu_);
      if (!stopping_) checkpoint_cv_.WaitFor(&queue_mu_, kCheckpointInterval);
      if (stopping_) return;
    }
    int wal_frames = 0, checkpointed = 0;
    int rc = sqlite3_wal_checkpoint_v2(checkpoint_db_, nullptr, SQLITE_CHECKPOINT_PASSIVE, &wal_frames, &checkpointed);
    // A failed checkpoint loses nothing (the WAL keeps every page; the next one copies them); it is only counted.
    if (rc != SQLITE_OK && rc != SQLITE_BUSY) {
      MutexLock lock(&queue_mu_);
      stats_.checkpoint_failures += 1;
    }
  }
}

}  // namespace fieldtune
