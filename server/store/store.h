// The SQLite store: the only code with SQL. Reads use a pool of read connections (WAL: they never wait for the
// writer); every write is queued to one writer thread that commits concurrent submissions together (group commit);
// a publisher thread then runs the commit listener (the live refit) and only then returns to each caller of the
// batch, while the writer already commits the next batch. Thread-safe.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/factor.h"
#include "core/status.h"
#include "server/base/sha256.h"

struct sqlite3;

namespace fieldtune {

struct ResponseDef {
  std::string key, label, unit;
  std::string goal = "none";  // maximize, minimize, target, in_range, none
  std::optional<double> lower, upper, target;
  double weight = 1.0;
  int importance = 3;
  std::optional<double> min_value, max_value;  // physical bounds
};

struct PlannedRun {
  std::int64_t id = 0;
  int std_order = 0, run_order = 0, block = 1;
  std::vector<double> settings;  // natural values in factor order
  std::string status;            // "pending", "done", "excluded" (filled by ListRuns)
  std::vector<std::int64_t> trial_ids;
  std::string source = "design";  // "design" (the design's plan) or "added" (AddRun, after the design)
  std::string reason{};           // added runs: "manual" or the adopted suggestion's reason; "" for design runs
};

// A linear constraint over the factors in natural units: sum of terms[key] * x[key] `op` rhs (op "<=" or ">=").
struct StudyConstraint {
  std::map<std::string, double> terms;  // factor key -> coefficient
  std::string op = "<=";
  double rhs = 0;
};

// The optimisation region of a study and the limits beyond it (schema/002_constraints.sql).
struct StudyLimits {
  std::string region = "cube";                              // "cube" or "sphere" (through the farthest planned run)
  std::vector<StudyConstraint> constraints;                 // in the order given
  std::vector<std::optional<double>> engineering_low;       // per factor (factor order); unset: the design's low
  std::vector<std::optional<double>> engineering_high;      // per factor; unset: the design's high
};

struct Study {
  std::int64_t id = 0;
  std::string name, notes;
  bool archived = false;
  std::string model_order = "quadratic";
  std::vector<Factor> factors;
  std::vector<ResponseDef> responses;
  std::string design_type;  // "box_behnken", "custom", ...
  std::string design_spec;  // the design request as JSON text
  std::string created_at, updated_at;
  std::vector<PlannedRun> runs;  // the runs on the sheet in run order: design, then added (status not filled)
  StudyLimits limits;
};

struct NewStudy {
  std::string name, notes, model_order = "quadratic";
  std::vector<Factor> factors;
  std::vector<ResponseDef> responses;
  std::string design_type, design_spec;
  std::vector<PlannedRun> runs;  // id, status, source and reason ignored (all design runs)
  StudyLimits limits;            // engineering_low/high empty or one per factor
};

struct StudyPatch {
  std::optional<std::string> name, notes;
  std::optional<bool> archived;
};

// A response observation: a number, or successes out of attempts (value = 100 * successes / attempts, percent).
struct ResponseValue {
  double value = 0;
  std::optional<std::int64_t> successes, attempts;
};

struct TrialData {
  std::optional<std::int64_t> run_id;
  std::vector<double> settings;                  // natural values in factor order
  std::map<std::string, ResponseValue> responses;  // by response key
  bool outside = false;                          // settings outside the design region (accepted on request)
  std::string operator_name, notes;
};

// The current state of a trial: its original row folded with its corrections and exclusions.
struct Trial {
  std::int64_t id = 0;  // id of the original row; stable
  std::int64_t study_id = 0;
  int version = 1;      // 1 + the number of rows pointing at it
  std::int64_t cursor = 0;  // id of the latest row about this trial (for ?after=)
  TrialData data;
  bool excluded = false;
  std::string exclusion_reason, correction_reason;
  std::string client_id, created_by, created_at, updated_at;
};

struct NewTrial {
  TrialData data;
  std::string client_id;  // empty: no idempotency
};

struct TrialWrite {
  Trial trial;
  bool replay = false;  // an earlier trial with the same client_id was returned instead
};

// A run added to a study's plan after the design (e.g. an adopted suggestion).
struct NewRun {
  std::vector<double> settings;  // natural values in factor order
  std::string reason;            // why: a suggestion reason ("explore", ...) or "manual"
  std::string client_id;         // empty: no idempotency
};

struct RunWrite {
  PlannedRun run;       // status "pending" when new
  bool replay = false;  // an earlier run with the same client_id was returned instead
};

struct TokenRecord {
  std::int64_t id = 0;
  std::string name, role, created_at;
  Sha256Digest hash{};
};

struct AuditEntry {
  std::int64_t id = 0;
  std::string at, actor, action, detail;
  std::optional<std::int64_t> study_id;
};

// What one committed write changed; given to the commit listener (publisher thread) before the callers return.
struct Change {
  std::int64_t study_id = 0;
  std::optional<Study> study;  // set when the study itself was created or changed
  std::vector<Trial> trials;   // new states of the trials written
};

struct StoreStats {
  std::uint64_t commits = 0, writes = 0, trials_written = 0;
};

// What one online backup wrote (Store::Backup).
struct BackupInfo {
  std::string file;          // the file name inside the backup folder (chosen by the server)
  std::string path;          // the folder joined with `file`
  std::uint64_t bytes = 0;
  std::string sha256;        // hex SHA-256 of the file
  std::int64_t studies = 0;  // counted in the backup file itself
  std::int64_t trials = 0;   // result rows (trials) in the backup file
  std::string created_at;    // UTC time of the snapshot
};

class Store {
 public:
  struct Options {
    int busy_timeout_ms = 5000;
    int max_batch = 256;
    int read_connections = 8;
  };
  using CommitListener = std::function<void(const std::vector<Change>&)>;

  // Opens (creating) the database at `path` (":memory:" not supported: readers need the file), applies the
  // migrations, sets WAL, synchronous=FULL, foreign keys and the busy timeout, and starts the writer thread.
  static StatusOr<std::unique_ptr<Store>> Open(const std::string& path, const Options& options);
  ~Store();  // finishes every queued write, then closes
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Called on the publisher thread after each commit, in commit order, before any caller of that batch returns.
  // Set before writing.
  void SetCommitListener(CommitListener listener);

  // Reads. NotFound when the study does not exist.
  StatusOr<std::vector<Study>> ListStudies();
  StatusOr<Study> GetStudy(std::int64_t study_id);
  StatusOr<std::vector<PlannedRun>> ListRuns(std::int64_t study_id);
  // The planned runs without their status (cheap: no trials read).
  StatusOr<std::vector<PlannedRun>> ListPlannedRuns(std::int64_t study_id);
  // Trials whose latest row is after `after` (0: all), in id order; `*cursor` gets the latest row id of the study.
  StatusOr<std::vector<Trial>> ListTrials(std::int64_t study_id, std::int64_t after, std::int64_t* cursor);
  StatusOr<std::vector<TokenRecord>> ListTokens();
  StatusOr<std::vector<AuditEntry>> ListAudit(std::int64_t after, int limit);

  // Writes; each returns after its transaction committed (or failed, changing nothing).
  StatusOr<Study> CreateStudy(const NewStudy& study, const std::string& actor);
  StatusOr<Study> UpdateStudy(std::int64_t study_id, const StudyPatch& patch, const std::string& actor);
  // All trials or none. A trial whose client_id is already stored returns the stored one (replay = true).
  // NotFound for a missing study or run.
  StatusOr<std::vector<TrialWrite>> AddTrials(std::int64_t study_id, const std::vector<NewTrial>& trials,
                                              const std::string& actor);
  // Exclude (true) or include (false) with a reason. NotFound when the trial is not in the study.
  StatusOr<Trial> SetExcluded(std::int64_t study_id, std::int64_t trial_id, bool excluded, const std::string& reason,
                              const std::string& actor);
  // A correction: new settings and responses. Aborted when `expected_version` is not the current version.
  StatusOr<Trial> CorrectTrial(std::int64_t study_id, std::int64_t trial_id, int expected_version,
                               const TrialData& data, const std::string& reason, const std::string& actor);
  // Appends a run to the plan (store_runs.cc): std_order and run_order one past the largest, the last run's block.
  // A client_id already used for a run of the study returns that run (replay = true) and writes nothing.
  // NotFound for a missing study, FailedPrecondition when it is archived.
  StatusOr<RunWrite> AddRun(std::int64_t study_id, const NewRun& run, const std::string& actor);
  // Stores a token (hash only). AlreadyExists when the same secret is stored.
  StatusOr<TokenRecord> CreateToken(const std::string& name, const std::string& role, const Sha256Digest& hash,
                                    const std::string& actor);

  StoreStats Stats();

  // An online backup (store_backup.cc): one consistent snapshot of the database, copied a few pages at a time
  // under one read transaction (WAL: writers go on committing), into a new file fieldtune-<UTC time>.db in `dir`
  // (created when missing; the name is the server's, never a caller's), fsynced and renamed into place, in
  // rollback-journal mode (one self-contained file). Audited as "backup.create". One backup at a time.
  StatusOr<BackupInfo> Backup(const std::string& dir, const std::string& actor);

 private:
  struct Tx;
  struct WriteOp {
    std::function<Status(Tx&)> fn;
    Status result;
    bool done = false;
    std::condition_variable done_cv;  // its caller waits here (only the callers of a finished batch wake)
  };
  class ReadLease;

  Store() = default;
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
