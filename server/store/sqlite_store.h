// The SQLite store (Store's implementation): the only code with SQL. Reads use a pool of read connections (WAL:
// they never wait for the writer); every write is queued to one writer thread that commits concurrent submissions
// together (group commit); a publisher thread then runs the commit listener (the live refit) and only then returns
// to each caller of the batch, while the writer already commits the next batch. Internal to server/store/.
// Thread-safe.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/store/store.h"

struct sqlite3;

namespace fieldtune {

class SqliteStore final : public Store {
 public:
  ~SqliteStore() override;  // finishes every queued write, then closes
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  void SetCommitListener(CommitListener listener) override;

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
  StatusOr<TokenRecord> CreateToken(const std::string& name, const std::string& role, const Sha256Digest& hash,
                                    const std::string& actor) override;

  StoreStats Stats() override;

  StatusOr<BackupInfo> Backup(const std::string& dir, const std::string& actor) override;

 private:
  struct Tx;
  struct WriteOp {
    std::function<Status(Tx&)> fn;
    Status result;
    bool done = false;
    std::condition_variable done_cv;  // its caller waits here (only the callers of a finished batch wake)
  };
  class ReadLease;

  friend class Store;  // Store::Open constructs it
  SqliteStore() = default;
  Status Submit(std::function<Status(Tx&)> fn);
  void WriterLoop();
  void CheckpointLoop();
  void PublishLoop();
  sqlite3* AcquireReader();
  void ReleaseReader(sqlite3* db);

  std::string path_;
  Options options_;
  sqlite3* writer_db_ = nullptr;

  std::mutex queue_mu_;
  std::condition_variable queue_cv_;   // the writer waits for work
  std::deque<WriteOp*> queue_;
  bool stopping_ = false;
  StoreStats stats_;
  CommitListener listener_;
  std::thread writer_;
  // WAL checkpoints run here (PASSIVE, every kCheckpointInterval), not inside a writer's COMMIT, so a checkpoint's
  // fsyncs never stall a group commit.
  sqlite3* checkpoint_db_ = nullptr;
  // Committed batches wait here for the publisher thread, which runs the commit listener (in commit order) and then
  // wakes the batch's callers.
  struct Committed {
    std::vector<WriteOp*> batch;
    std::vector<Change> changes;
    bool committed = false;
    std::size_t ok_ops = 0;
  };
  std::mutex publish_mu_;
  std::condition_variable publish_cv_;
  std::deque<Committed> published_;
  bool publish_stopping_ = false;
  std::thread publisher_;
  std::thread checkpointer_;
  std::condition_variable checkpoint_cv_;

  std::mutex readers_mu_;
  std::condition_variable readers_cv_;
  std::vector<sqlite3*> idle_readers_;
  std::vector<sqlite3*> all_readers_;
};

}  // namespace fieldtune
