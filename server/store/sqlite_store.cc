// Store: connections, the writer thread with group commit, and every query.
#include "server/store/sqlite_store.h"

#include <sqlite3.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <optional>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "server/store/migrations.h"
#include "server/store/statement_cache.h"
#include "server/store/store_sql.h"
#include "server/store/store_tx.h"

namespace fieldtune {

using nlohmann::json;
using store_sql::Exec;
using store_sql::Stmt;

namespace {

std::string NowUtc() { return store_tx::UtcText(std::chrono::system_clock::now()); }

}  // namespace

std::string store_tx::UtcText(std::chrono::system_clock::time_point now) {
  std::time_t t = std::chrono::system_clock::to_time_t(now);
  auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

namespace {

std::string SettingsJson(const std::vector<double>& settings) { return json(settings).dump(); }

std::string ResponsesJson(const std::map<std::string, ResponseValue>& responses);

// The same result: run, settings, responses, operator and notes (not the derived outside flag).
bool SameResult(const TrialData& a, const TrialData& b) {
  return a.run_id == b.run_id && SettingsJson(a.settings) == SettingsJson(b.settings) &&
         ResponsesJson(a.responses) == ResponsesJson(b.responses) && a.operator_name == b.operator_name &&
         a.notes == b.notes;
}

std::string ResponsesJson(const std::map<std::string, ResponseValue>& responses) {
  json out = json::object();
  for (const auto& [key, v] : responses) {
    if (v.successes && v.attempts) {
      out[key] = {{"successes", *v.successes}, {"attempts", *v.attempts}};
    } else {
      out[key] = v.value;
    }
  }
  return out.dump();
}

// A stored column that does not read back as what the store wrote: DataLoss-like, reported as Internal naming the
// table, the row and the column (never a silent 0).
Status CorruptRow(const char* table, std::int64_t id, const char* column, const std::string& what) {
  return InternalError("corrupt row: " + std::string(table) + " row " + std::to_string(id) + ", column " + column +
                       ": " + what);
}

StatusOr<std::map<std::string, ResponseValue>> ParseResponses(const std::string& text, const char* table,
                                                             std::int64_t id) {
  std::map<std::string, ResponseValue> out;
  json j = json::parse(text, nullptr, false);
  if (!j.is_object()) return CorruptRow(table, id, "responses", "not a JSON object");
  for (const auto& [key, v] : j.items()) {
    ResponseValue r;
    if (v.is_object()) {
      auto s = v.find("successes"), a = v.find("attempts");
      if (v.size() != 2 || s == v.end() || a == v.end() || !s->is_number_integer() || !a->is_number_integer() ||
          s->get<std::int64_t>() < 0 || a->get<std::int64_t>() < 1 || s->get<std::int64_t>() > a->get<std::int64_t>()) {
        return CorruptRow(table, id, "responses", "'" + key + "' is not {successes, attempts} with 0 <= successes <= attempts");
      }
      r.successes = s->get<std::int64_t>();
      r.attempts = a->get<std::int64_t>();
      r.value = 100.0 * static_cast<double>(*r.successes) / static_cast<double>(*r.attempts);
    } else if (v.is_number()) {
      r.value = v.get<double>();
    } else {
      return CorruptRow(table, id, "responses", "'" + key + "' is neither a number nor {successes, attempts}");
    }
    out[key] = r;
  }
  return out;
}

StatusOr<std::vector<double>> ParseSettings(const std::string& text, const char* table, std::int64_t id) {
  json j = json::parse(text, nullptr, false);
  if (!j.is_array()) return CorruptRow(table, id, "settings", "not a JSON array");
  std::vector<double> out;
  for (const auto& v : j) {
    if (!v.is_number()) return CorruptRow(table, id, "settings", "element " + std::to_string(out.size()) + " is not a number");
    out.push_back(v.get<double>());
  }
  return out;
}

StatusOr<std::map<std::string, double>> ParseTerms(const std::string& text, std::int64_t id) {
  json j = json::parse(text, nullptr, false);
  if (!j.is_object()) return CorruptRow("study_constraints", id, "coefficients", "not a JSON object");
  std::map<std::string, double> out;
  for (const auto& [key, v] : j.items()) {
    if (!v.is_number()) return CorruptRow("study_constraints", id, "coefficients", "'" + key + "' is not a number");
    out[key] = v.get<double>();
  }
  return out;
}

// Reads the data columns (run_id 4, settings 5, responses 6, outside 7, operator 8, notes 9) of a trials row.
Status ReadTrialData(const Stmt& row, std::int64_t id, TrialData* data) {
  StatusOr<std::vector<double>> settings = ParseSettings(row.Text(5), "trials", id);
  if (!settings.ok()) return settings.status();
  StatusOr<std::map<std::string, ResponseValue>> responses = ParseResponses(row.Text(6), "trials", id);
  if (!responses.ok()) return responses.status();
  data->run_id = row.OptInt(4);
  data->settings = std::move(settings).value();
  data->responses = std::move(responses).value();
  data->outside = row.Int(7) != 0;
  data->operator_name = row.Text(8);
  data->notes = row.Text(9);
  return Status::Ok();
}

constexpr const char* kTrialColumns =
    "SELECT id, study_id, kind, target_id, run_id, settings, responses, outside, operator, notes, reason, client_id, "
    "created_by, created_at FROM trials ";

// Folds trial rows (in id order) into current trial states, in original-id order.
class TrialFolder {
 public:
  Status Add(const Stmt& row) {
    std::int64_t id = row.Int(0);
    std::string kind = row.Text(2);
    if (kind == "result") {
      Trial t;
      t.id = id;
      t.study_id = row.Int(1);
      t.cursor = id;
      FIELDTUNE_RETURN_IF_ERROR(ReadTrialData(row, id, &t.data));
      t.client_id = row.Text(11);
      t.created_by = row.Text(12);
      t.created_at = t.updated_at = row.Text(13);
      index_[id] = trials_.size();
      trials_.push_back(std::move(t));
      return Status::Ok();
    }
    auto it = index_.find(row.Int(3));
    if (it == index_.end()) return CorruptRow("trials", id, "target_id", "names no earlier result row");
    Trial& t = trials_[it->second];
    t.version += 1;
    t.cursor = id;
    t.updated_at = row.Text(13);
    if (kind == "correction") {
      FIELDTUNE_RETURN_IF_ERROR(ReadTrialData(row, id, &t.data));
      t.correction_reason = row.Text(10);
    } else {
      t.excluded = kind == "exclude";
      t.exclusion_reason = t.excluded ? row.Text(10) : "";
    }
    return Status::Ok();
  }
  std::vector<Trial>& trials() { return trials_; }

 private:
  std::vector<Trial> trials_;
  std::unordered_map<std::int64_t, std::size_t> index_;
};

StatusOr<std::vector<Trial>> Fold(Stmt& q) {
  TrialFolder folder;
  while (q.Step()) FIELDTUNE_RETURN_IF_ERROR(folder.Add(q));
  FIELDTUNE_RETURN_IF_ERROR(q.status());
  return std::move(folder.trials());
}

StatusOr<std::vector<Trial>> LoadTrials(sqlite3* db, std::int64_t study_id) {
  Stmt q(db, (std::string(kTrialColumns) + "WHERE study_id = ?1 ORDER BY id").c_str());
  q.Bind(1, study_id);
  return Fold(q);
}

StatusOr<Trial> LoadTrial(sqlite3* db, std::int64_t study_id, std::int64_t trial_id) {
  Stmt q(db, (std::string(kTrialColumns) + "WHERE (id = ?1 OR target_id = ?1) AND study_id = ?2 ORDER BY id").c_str());
  q.Bind(1, trial_id).Bind(2, study_id);
  StatusOr<std::vector<Trial>> folded = Fold(q);
  if (!folded.ok()) return folded.status();
  if (folded->empty() || (*folded)[0].id != trial_id) {
    return NotFoundError("trial " + std::to_string(trial_id) + " not found in study " + std::to_string(study_id));
  }
  return (*folded)[0];
}

// The study's runs in run order (only run `run_id` when it is not 0).
StatusOr<std::vector<PlannedRun>> ReadRunRows(sqlite3* db, std::int64_t study_id, std::int64_t run_id = 0) {
  std::vector<PlannedRun> runs;
  Stmt q(db, run_id == 0 ? "SELECT id, std_order, run_order, block, settings, source, reason, claimed_by, "
                           "lease_expires_at FROM runs WHERE study_id = ?1 ORDER BY run_order, id"
                         : "SELECT id, std_order, run_order, block, settings, source, reason, claimed_by, "
                           "lease_expires_at FROM runs WHERE id = ?2 AND study_id = ?1");
  q.Bind(1, study_id);
  if (run_id != 0) q.Bind(2, run_id);
  const std::string now = NowUtc();
  while (q.Step()) {
    PlannedRun r;
    r.id = q.Int(0);
    r.std_order = static_cast<int>(q.Int(1));
    r.run_order = static_cast<int>(q.Int(2));
    r.block = static_cast<int>(q.Int(3));
    StatusOr<std::vector<double>> settings = ParseSettings(q.Text(4), "runs", r.id);
    if (!settings.ok()) return settings.status();
    r.settings = std::move(settings).value();
    r.source = q.Text(5);
    r.reason = q.Text(6);
    if (!q.IsNull(7) && q.Text(8) > now) {  // a lease past its end: the run is free (the lease thread clears it)
      r.claimed_by = q.Text(7);
      r.lease_expires_at = q.Text(8);
    }
    runs.push_back(std::move(r));
  }
  FIELDTUNE_RETURN_IF_ERROR(q.status());
  return runs;
}

StatusOr<Study> LoadStudy(sqlite3* db, std::int64_t study_id) {
  Study s;
  {
    Stmt q(db,
           "SELECT s.id, s.name, s.notes, s.archived, s.model_order, s.created_at, s.updated_at, d.type, d.spec, s.region "
           "FROM studies s LEFT JOIN designs d ON d.study_id = s.id WHERE s.id = ?1");
    q.Bind(1, study_id);
    if (!q.Step()) {
      FIELDTUNE_RETURN_IF_ERROR(q.status());
      return NotFoundError("study " + std::to_string(study_id) + " does not exist");
    }
    s.id = q.Int(0);
    s.name = q.Text(1);
    s.notes = q.Text(2);
    s.archived = q.Int(3) != 0;
    s.model_order = q.Text(4);
    s.created_at = q.Text(5);
    s.updated_at = q.Text(6);
    s.design_type = q.Text(7);
    s.design_spec = q.Text(8);
    s.limits.region = q.Text(9);
  }
  {
    Stmt q(db, "SELECT key, label, unit, low, high, eng_low, eng_high, step FROM factors WHERE study_id = ?1 "
               "ORDER BY position");
    q.Bind(1, study_id);
    while (q.Step()) {
      Factor f;
      f.key = q.Text(0);
      f.label = q.Text(1);
      f.unit = q.Text(2);
      f.low = q.Double(3);
      f.high = q.Double(4);
      s.factors.push_back(f);
      s.limits.engineering_low.push_back(q.OptDouble(5));
      s.limits.engineering_high.push_back(q.OptDouble(6));
      s.limits.step.push_back(q.OptDouble(7));
    }
    FIELDTUNE_RETURN_IF_ERROR(q.status());
  }
  {
    Stmt q(db, "SELECT coefficients, op, rhs, rowid FROM study_constraints WHERE study_id = ?1 ORDER BY position");
    q.Bind(1, study_id);
    while (q.Step()) {
      StudyConstraint c;
      StatusOr<std::map<std::string, double>> terms = ParseTerms(q.Text(0), q.Int(3));
      if (!terms.ok()) return terms.status();
      c.terms = std::move(terms).value();
      c.op = q.Text(1);
      c.rhs = q.Double(2);
      s.limits.constraints.push_back(std::move(c));
    }
    FIELDTUNE_RETURN_IF_ERROR(q.status());
  }
  {
    Stmt q(db,
           "SELECT key, label, unit, goal, lower, upper, target, weight, importance, min_value, max_value, kind "
           "FROM responses WHERE study_id = ?1 ORDER BY position");
    q.Bind(1, study_id);
    while (q.Step()) {
      ResponseDef r;
      r.key = q.Text(0);
      r.label = q.Text(1);
      r.unit = q.Text(2);
      r.goal = q.Text(3);
      r.lower = q.OptDouble(4);
      r.upper = q.OptDouble(5);
      r.target = q.OptDouble(6);
      r.weight = q.Double(7);
      r.importance = static_cast<int>(q.Int(8));
      r.min_value = q.OptDouble(9);
      r.max_value = q.OptDouble(10);
      r.kind = q.Text(11);
      s.responses.push_back(r);
    }
    FIELDTUNE_RETURN_IF_ERROR(q.status());
  }
  StatusOr<std::vector<PlannedRun>> runs = ReadRunRows(db, study_id);
  if (!runs.ok()) return runs.status();
  s.runs = std::move(runs).value();
  return s;
}

Status Audit(sqlite3* db, const std::string& actor, const char* action, std::optional<std::int64_t> study_id,
             const std::string& detail) {
  Stmt q(db, "INSERT INTO audit_log (at, actor, action, study_id, detail) VALUES (?1, ?2, ?3, ?4, ?5)");
  q.Bind(1, NowUtc()).Bind(2, actor).Bind(3, action).Bind(4, study_id).Bind(5, detail);
  return q.Run();
}

Status CheckStudyWritable(sqlite3* db, std::int64_t study_id) {
  Stmt q(db, "SELECT archived FROM studies WHERE id = ?1");
  q.Bind(1, study_id);
  if (!q.Step()) {
    FIELDTUNE_RETURN_IF_ERROR(q.status());
    return NotFoundError("study " + std::to_string(study_id) + " does not exist");
  }
  if (q.Int(0) != 0) return FailedPreconditionError("study " + std::to_string(study_id) + " is archived");
  return Status::Ok();
}

Status CheckRun(sqlite3* db, std::int64_t study_id, std::optional<std::int64_t> run_id) {
  if (!run_id) return Status::Ok();
  Stmt q(db, "SELECT 1 FROM runs WHERE id = ?1 AND study_id = ?2");
  q.Bind(1, *run_id).Bind(2, study_id);
  if (!q.Step()) {
    FIELDTUNE_RETURN_IF_ERROR(q.status());
    return NotFoundError("run " + std::to_string(*run_id) + " is not a run of study " + std::to_string(study_id));
  }
  return Status::Ok();
}

}  // namespace

// ---- lifecycle ---------------------------------------------------------------------------------------------------

Status Store::Options::Validate() const {
  auto range = [](const char* field, int value, int low, int high) -> Status {
    if (value >= low && value <= high) return Status::Ok();
    return InvalidArgumentError("store options: " + std::string(field) + " must be in " + std::to_string(low) + ".." +
                                std::to_string(high) + ", not " + std::to_string(value));
  };
  FIELDTUNE_RETURN_IF_ERROR(range("busy_timeout_ms", busy_timeout_ms, 0, 3600000));
  FIELDTUNE_RETURN_IF_ERROR(range("max_batch", max_batch, 1, 65536));
  FIELDTUNE_RETURN_IF_ERROR(range("read_connections", read_connections, 1, 256));
  if (!vfs.empty() && sqlite3_vfs_find(vfs.c_str()) == nullptr) {
    return InvalidArgumentError("store options: vfs '" + vfs + "' is not a registered SQLite VFS");
  }
  return Status::Ok();
}

StatusOr<std::unique_ptr<Store>> Store::Open(const std::string& path, const Options& options) {
  FIELDTUNE_RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<SqliteStore> store(new SqliteStore());
  store->path_ = path;
  store->options_ = options;
  std::error_code ec;
  std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec) return UnavailableError("cannot create folder " + parent.string() + ": " + ec.message());
  StatusOr<sqlite3*> writer = store_sql::OpenDatabase(path, true, options);
  if (!writer.ok()) return writer.status();
  store->writer_db_ = *writer;
  store->writer_statements_ = std::make_unique<store_sql::StatementCache>();
  FIELDTUNE_RETURN_IF_ERROR(Exec(store->writer_db_, "PRAGMA journal_mode = WAL"));
  FIELDTUNE_RETURN_IF_ERROR(ApplyMigrations(store->writer_db_));
  FIELDTUNE_RETURN_IF_ERROR(Exec(store->writer_db_, "PRAGMA wal_autocheckpoint = 0"));
  StatusOr<sqlite3*> checkpoint = store_sql::OpenDatabase(path, true, options);
  if (!checkpoint.ok()) return checkpoint.status();
  store->checkpoint_db_ = *checkpoint;
  for (int i = 0; i < options.read_connections; ++i) {
    StatusOr<sqlite3*> db = store_sql::OpenDatabase(path, false, options);
    if (!db.ok()) return db.status();
    auto reader = std::make_unique<SqliteStore::Reader>();
    reader->db = *db;
    reader->statements = std::make_unique<store_sql::StatementCache>();
    store->all_readers_.push_back(std::move(reader));
    MutexLock lock(&store->readers_mu_);
    store->idle_readers_.push_back(store->all_readers_.back().get());
  }
  store->writer_ = std::thread([s = store.get()] { s->WriterLoop(); });
  store->checkpointer_ = std::thread([s = store.get()] { s->CheckpointLoop(); });
  FIELDTUNE_RETURN_IF_ERROR(store->LoadLeaseState());
  store->lease_thread_ = std::thread([s = store.get()] { s->LeaseLoop(); });
  store->publisher_ = std::thread([s = store.get()] { s->PublishLoop(); });
  return std::unique_ptr<Store>(std::move(store));
}

SqliteStore::~SqliteStore() {
  {
    MutexLock lock(&queue_mu_);
    stopping_ = true;
  }
  queue_cv_.SignalAll();
  checkpoint_cv_.SignalAll();
  lease_cv_.SignalAll();
  if (checkpointer_.joinable()) checkpointer_.join();
  if (lease_thread_.joinable()) lease_thread_.join();
  if (writer_.joinable()) writer_.join();
  {
    MutexLock lock(&publish_mu_);
    publish_stopping_ = true;
  }
  publish_cv_.SignalAll();
  if (publisher_.joinable()) publisher_.join();
  if (checkpoint_db_) store_sql::CloseDatabase(checkpoint_db_);
  for (const std::unique_ptr<Reader>& reader : all_readers_) {
    reader->statements->Clear();  // no lease is open any more: none of them is in use
    store_sql::CloseDatabase(reader->db);
  }
  if (writer_statements_) writer_statements_->Clear();
  if (writer_db_) store_sql::CloseDatabase(writer_db_);
}

void SqliteStore::SetCommitListener(CommitListener listener) {
  MutexLock lock(&queue_mu_);
  listener_ = std::move(listener);
}

void SqliteStore::SetAcknowledgedListener(AcknowledgedListener listener) {
  MutexLock lock(&queue_mu_);
  acknowledged_ = std::move(listener);
}

StoreStats SqliteStore::Stats() {
  MutexLock lock(&queue_mu_);
  return stats_;
}

// ---- readers ---------------------------------------------------------------------------------------------------------

// An idle read connection for the lease's lifetime, its prepared statements in use on this thread meanwhile
// (StatementCache::Use: every Stmt on db() takes its statement from them).
class SqliteStore::ReadLease {
 public:
  explicit ReadLease(SqliteStore* store) : store_(store), reader_(store->AcquireReader()) {
    statements_.emplace(reader_->statements.get(), reader_->db);
  }
  ~ReadLease() {
    statements_.reset();  // this thread is done with the statements before another thread can lease them
    store_->ReleaseReader(reader_);
  }
  ReadLease(const ReadLease&) = delete;
  ReadLease& operator=(const ReadLease&) = delete;
  sqlite3* db() const { return reader_->db; }

 private:
  SqliteStore* store_;
  Reader* reader_;
  std::optional<store_sql::StatementCache::Use> statements_;
};

SqliteStore::Reader* SqliteStore::AcquireReader() {
  MutexLock lock(&readers_mu_);
  while (idle_readers_.empty()) readers_cv_.Wait(&readers_mu_);
  Reader* reader = idle_readers_.back();
  idle_readers_.pop_back();
  return reader;
}

void SqliteStore::ReleaseReader(Reader* reader) {
  {
    MutexLock lock(&readers_mu_);
    idle_readers_.push_back(reader);
  }
  readers_cv_.Signal();
}

StatusOr<std::vector<Study>> SqliteStore::ListStudies() {
  ReadLease lease(this);
  std::vector<std::int64_t> ids;
  {
    Stmt q(lease.db(), "SELECT id FROM studies ORDER BY id");
    while (q.Step()) ids.push_back(q.Int(0));
    FIELDTUNE_RETURN_IF_ERROR(q.status());
  }
  std::vector<Study> out;
  for (std::int64_t id : ids) {
    StatusOr<Study> s = LoadStudy(lease.db(), id);
    if (!s.ok()) return s.status();
    out.push_back(std::move(s).value());
  }
  return out;
}

StatusOr<Study> SqliteStore::GetStudy(std::int64_t study_id) {
  ReadLease lease(this);
  return LoadStudy(lease.db(), study_id);
}

namespace {

StatusOr<std::vector<PlannedRun>> LoadRuns(sqlite3* db, std::int64_t study_id) {
  StatusOr<Study> study = LoadStudy(db, study_id);
  if (!study.ok()) return study.status();
  return study->runs;
}

}  // namespace

StatusOr<std::vector<PlannedRun>> SqliteStore::ListRuns(std::int64_t study_id) {
  ReadLease lease(this);
  StatusOr<std::vector<PlannedRun>> planned = LoadRuns(lease.db(), study_id);
  if (!planned.ok()) return planned.status();
  std::vector<PlannedRun>& runs = *planned;
  StatusOr<std::vector<Trial>> trials = LoadTrials(lease.db(), study_id);
  if (!trials.ok()) return trials.status();
  std::unordered_map<std::int64_t, std::pair<int, int>> counts;  // run id -> (active, excluded)
  for (const Trial& t : *trials) {
    if (!t.data.run_id) continue;
    auto& c = counts[*t.data.run_id];
    (t.excluded ? c.second : c.first) += 1;
  }
  for (PlannedRun& r : runs) {
    auto it = counts.find(r.id);
    r.status = it == counts.end() ? "pending" : it->second.first > 0 ? "done" : "excluded";
  }
  for (const Trial& t : *trials) {
    if (!t.data.run_id) continue;
    for (PlannedRun& r : runs) {
      if (r.id == *t.data.run_id) r.trial_ids.push_back(t.id);
    }
  }
  return runs;
}

StatusOr<std::vector<Trial>> SqliteStore::ListTrials(std::int64_t study_id, std::int64_t after, std::int64_t* cursor) {
  ReadLease lease(this);
  {
    StatusOr<Study> s = LoadStudy(lease.db(), study_id);
    if (!s.ok()) return s.status();
  }
  StatusOr<std::vector<Trial>> all = LoadTrials(lease.db(), study_id);
  if (!all.ok()) return all.status();
  std::int64_t latest = 0;
  std::vector<Trial> out;
  for (Trial& t : *all) {
    latest = std::max(latest, t.cursor);
    if (t.cursor > after) out.push_back(std::move(t));
  }
  if (cursor) *cursor = std::max(latest, after);
  return out;
}

StatusOr<std::vector<TokenRecord>> SqliteStore::ListTokens() {
  ReadLease lease(this);
  Stmt q(lease.db(), "SELECT id, name, role, hash, created_at FROM tokens ORDER BY id");
  std::vector<TokenRecord> out;
  while (q.Step()) {
    TokenRecord t;
    t.id = q.Int(0);
    t.name = q.Text(1);
    t.role = q.Text(2);
    std::string hash = q.Blob(3);
    if (hash.size() == t.hash.size()) std::copy(hash.begin(), hash.end(), t.hash.begin());
    t.created_at = q.Text(4);
    out.push_back(std::move(t));
  }
  FIELDTUNE_RETURN_IF_ERROR(q.status());
  return out;
}

// ---- writes ----------------------------------------------------------------------------------------------------------

StatusOr<Study> SqliteStore::CreateStudy(const NewStudy& study, const std::string& actor) {
  Study created;
  Status s = Submit([&](Tx& tx) -> Status {
    std::string now = NowUtc();
    Stmt ins(tx.db,
             "INSERT INTO studies (name, notes, model_order, created_at, updated_at, region) "
             "VALUES (?1, ?2, ?3, ?4, ?4, ?5)");
    ins.Bind(1, study.name).Bind(2, study.notes).Bind(3, study.model_order).Bind(4, now).Bind(5, study.limits.region);
    FIELDTUNE_RETURN_IF_ERROR(ins.Run());
    std::int64_t id = sqlite3_last_insert_rowid(tx.db);
    for (std::size_t i = 0; i < study.factors.size(); ++i) {
      const Factor& f = study.factors[i];
      const StudyLimits& limits = study.limits;
      Stmt q(tx.db,
             "INSERT INTO factors (study_id, position, key, label, unit, low, high, eng_low, eng_high, step) "
             "VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10)");
      q.Bind(1, id).Bind(2, static_cast<int>(i)).Bind(3, f.key).Bind(4, f.label).Bind(5, f.unit).Bind(6, f.low)
          .Bind(7, f.high)
          .Bind(8, i < limits.engineering_low.size() ? limits.engineering_low[i] : std::nullopt)
          .Bind(9, i < limits.engineering_high.size() ? limits.engineering_high[i] : std::nullopt)
          .Bind(10, i < limits.step.size() ? limits.step[i] : std::nullopt);
      FIELDTUNE_RETURN_IF_ERROR(q.Run());
    }
    for (std::size_t i = 0; i < study.limits.constraints.size(); ++i) {
      const StudyConstraint& c = study.limits.constraints[i];
      Stmt q(tx.db, "INSERT INTO study_constraints (study_id, position, coefficients, op, rhs) VALUES (?1,?2,?3,?4,?5)");
      q.Bind(1, id).Bind(2, static_cast<int>(i)).Bind(3, json(c.terms).dump()).Bind(4, c.op).Bind(5, c.rhs);
      FIELDTUNE_RETURN_IF_ERROR(q.Run());
    }
    for (std::size_t i = 0; i < study.responses.size(); ++i) {
      const ResponseDef& r = study.responses[i];
      Stmt q(tx.db,
             "INSERT INTO responses (study_id, position, key, label, unit, goal, lower, upper, target, weight, "
             "importance, min_value, max_value, kind) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14)");
      q.Bind(1, id).Bind(2, static_cast<int>(i)).Bind(3, r.key).Bind(4, r.label).Bind(5, r.unit).Bind(6, r.goal)
          .Bind(7, r.lower).Bind(8, r.upper).Bind(9, r.target).Bind(10, r.weight).Bind(11, r.importance)
          .Bind(12, r.min_value).Bind(13, r.max_value).Bind(14, r.kind);
      FIELDTUNE_RETURN_IF_ERROR(q.Run());
    }
    {
      Stmt q(tx.db, "INSERT INTO designs (study_id, type, spec) VALUES (?1, ?2, ?3)");
      q.Bind(1, id).Bind(2, study.design_type).Bind(3, study.design_spec);
      FIELDTUNE_RETURN_IF_ERROR(q.Run());
    }
    for (const PlannedRun& r : study.runs) {
      Stmt q(tx.db, "INSERT INTO runs (study_id, std_order, run_order, block, settings) VALUES (?1, ?2, ?3, ?4, ?5)");
      q.Bind(1, id).Bind(2, r.std_order).Bind(3, r.run_order).Bind(4, r.block).Bind(5, SettingsJson(r.settings));
      FIELDTUNE_RETURN_IF_ERROR(q.Run());
    }
    FIELDTUNE_RETURN_IF_ERROR(Audit(tx.db, actor, "study.create", id, json{{"name", study.name}}.dump()));
    StatusOr<Study> loaded = LoadStudy(tx.db, id);
    if (!loaded.ok()) return loaded.status();
    created = *loaded;
    tx.changes.push_back({id, created, {}});
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return created;
}

StatusOr<Study> SqliteStore::UpdateStudy(std::int64_t study_id, const StudyPatch& patch, const std::string& actor) {
  Study updated;
  Status s = Submit([&](Tx& tx) -> Status {
    StatusOr<Study> current = LoadStudy(tx.db, study_id);
    if (!current.ok()) return current.status();
    Stmt q(tx.db, "UPDATE studies SET name = ?2, notes = ?3, archived = ?4, updated_at = ?5 WHERE id = ?1");
    q.Bind(1, study_id).Bind(2, patch.name.value_or(current->name)).Bind(3, patch.notes.value_or(current->notes))
        .Bind(4, patch.archived.value_or(current->archived) ? 1 : 0).Bind(5, NowUtc());
    FIELDTUNE_RETURN_IF_ERROR(q.Run());
    json detail = json::object();
    if (patch.name) detail["name"] = *patch.name;
    if (patch.notes) detail["notes"] = *patch.notes;
    if (patch.archived) detail["archived"] = *patch.archived;
    FIELDTUNE_RETURN_IF_ERROR(Audit(tx.db, actor, "study.update", study_id, detail.dump()));
    StatusOr<Study> loaded = LoadStudy(tx.db, study_id);
    if (!loaded.ok()) return loaded.status();
    updated = *loaded;
    tx.changes.push_back({study_id, updated, {}});
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return updated;
}

StatusOr<std::vector<TrialWrite>> SqliteStore::AddTrials(std::int64_t study_id, const std::vector<NewTrial>& trials,
                                                   const std::string& actor) {
  std::vector<TrialWrite> written;
  std::optional<TrialWrite> reused;  // a client_id already stored with another request: nothing is stored
  Status s = Submit([&](Tx& tx) -> Status {
    written.clear();
    reused.reset();
    FIELDTUNE_RETURN_IF_ERROR(CheckStudyWritable(tx.db, study_id));
    Change change{study_id, std::nullopt, {}};
    std::string now = NowUtc();
    for (const NewTrial& t : trials) {
      if (t.same_as) {
        StatusOr<Trial> existing = LoadTrial(tx.db, study_id, *t.same_as);
        if (existing.ok()) {
          if (!SameResult(existing->data, t.data)) {
            reused = TrialWrite{*existing, false, true};
            return AbortedError("trial id reused with another result");  // rolls back the whole call
          }
          written.push_back({*existing, true});
          continue;
        }
        if (existing.status().code() != StatusCode::kNotFound) return existing.status();
      }
      if (!t.client_id.empty()) {
        Stmt q(tx.db, "SELECT id FROM trials WHERE study_id = ?1 AND client_id = ?2");
        q.Bind(1, study_id).Bind(2, t.client_id);
        if (q.Step()) {
          StatusOr<Trial> existing = LoadTrial(tx.db, study_id, q.Int(0));
          if (!existing.ok()) return existing.status();
          // A replay only when the original row holds this very request (run, settings, responses, operator,
          // notes); the same key with another request is refused (Stripe's rule), never silently dropped.
          Stmt same(tx.db,
                    "SELECT (run_id IS ?2) AND settings = ?3 AND responses = ?4 AND IFNULL(operator, '') = ?5 "
                    "AND IFNULL(notes, '') = ?6 FROM trials WHERE id = ?1");
          same.Bind(1, existing->id).Bind(2, t.data.run_id).Bind(3, SettingsJson(t.data.settings))
              .Bind(4, ResponsesJson(t.data.responses)).Bind(5, t.data.operator_name).Bind(6, t.data.notes);
          if (!same.Step()) return same.status().ok() ? InternalError("trial row vanished") : same.status();
          if (same.Int(0) == 0 && !SameResult(existing->data, t.data)) {  // nor its corrected state
            reused = TrialWrite{*existing, false, true};
            return AbortedError("idempotency key reused with another request");  // rolls back the whole call
          }
          written.push_back({*existing, true});
          continue;
        }
        FIELDTUNE_RETURN_IF_ERROR(q.status());
      }
      FIELDTUNE_RETURN_IF_ERROR(CheckRun(tx.db, study_id, t.data.run_id));
      std::string completes;  // the client whose claim on the run this trial completes
      if (t.data.run_id) {
        Stmt q(tx.db, "SELECT claimed_by, lease_expires_at FROM runs WHERE id = ?1 AND claimed_by IS NOT NULL");
        q.Bind(1, *t.data.run_id);
        if (q.Step()) {
          completes = q.Text(0);
          if (!t.claim_client.empty() && completes != t.claim_client && q.Text(1) > now) {
            return FailedPreconditionError("run " + std::to_string(*t.data.run_id) + " is claimed by '" + completes +
                                           "' until " + q.Text(1) + ", not by '" + t.claim_client + "'");
          }
        }
        FIELDTUNE_RETURN_IF_ERROR(q.status());
      }
      Stmt ins(tx.db,
               "INSERT INTO trials (study_id, kind, run_id, settings, responses, outside, operator, notes, client_id, "
               "created_by, created_at) VALUES (?1, 'result', ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
      ins.Bind(1, study_id).Bind(2, t.data.run_id).Bind(3, SettingsJson(t.data.settings))
          .Bind(4, ResponsesJson(t.data.responses)).Bind(5, t.data.outside ? 1 : 0).Bind(6, t.data.operator_name)
          .Bind(7, t.data.notes).Bind(9, actor).Bind(10, now);
      if (t.client_id.empty()) {
        ins.BindNull(8);
      } else {
        ins.Bind(8, t.client_id);
      }
      FIELDTUNE_RETURN_IF_ERROR(ins.Run());
      Trial stored;
      stored.id = stored.cursor = sqlite3_last_insert_rowid(tx.db);
      if (!completes.empty()) {  // the trial completes the claim: the run is done and held by nobody
        Stmt up(tx.db, "UPDATE runs SET claimed_by = NULL, lease_expires_at = NULL WHERE id = ?1");
        up.Bind(1, *t.data.run_id);
        FIELDTUNE_RETURN_IF_ERROR(up.Run());
        FIELDTUNE_RETURN_IF_ERROR(Audit(tx.db, actor, "run.complete", study_id,
                                        json{{"run", *t.data.run_id}, {"client", completes}, {"trial", stored.id}}.dump()));
        tx.leases.touched = true;
        tx.leases.active -= 1;
      }
      stored.study_id = study_id;
      stored.data = t.data;
      stored.client_id = t.client_id;
      stored.created_by = actor;
      stored.created_at = stored.updated_at = now;
      if (t.exclusion_reason) {
        Stmt ex(tx.db,
                "INSERT INTO trials (study_id, kind, target_id, reason, created_by, created_at) "
                "VALUES (?1, 'exclude', ?2, ?3, ?4, ?5)");
        ex.Bind(1, study_id).Bind(2, stored.id).Bind(3, *t.exclusion_reason).Bind(4, actor).Bind(5, now);
        FIELDTUNE_RETURN_IF_ERROR(ex.Run());
        stored.cursor = sqlite3_last_insert_rowid(tx.db);
        stored.version = 2;
        stored.excluded = true;
        stored.exclusion_reason = *t.exclusion_reason;
      }
      change.trials.push_back(stored);
      written.push_back({std::move(stored), false});
    }
    if (!change.trials.empty()) {
      FIELDTUNE_RETURN_IF_ERROR(Audit(tx.db, actor, "trial.create", study_id,
                                      json{{"trials", change.trials.size()}, {"first", change.trials[0].id}}.dump()));
      tx.changes.push_back(std::move(change));
    }
    return Status::Ok();
  });
  if (reused) return std::vector<TrialWrite>{*reused};
  if (!s.ok()) return s;
  return written;
}

StatusOr<Trial> SqliteStore::SetExcluded(std::int64_t study_id, std::int64_t trial_id, bool excluded,
                                   const std::string& reason, const std::string& actor) {
  Trial result;
  Status s = Submit([&](Tx& tx) -> Status {
    FIELDTUNE_RETURN_IF_ERROR(CheckStudyWritable(tx.db, study_id));
    StatusOr<Trial> current = LoadTrial(tx.db, study_id, trial_id);
    if (!current.ok()) return current.status();
    if (current->excluded == excluded) {  // already so: nothing written, the version unchanged (idempotent)
      result = *current;
      return Status::Ok();
    }
    Stmt ins(tx.db,
             "INSERT INTO trials (study_id, kind, target_id, reason, created_by, created_at) "
             "VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
    ins.Bind(1, study_id).Bind(2, excluded ? "exclude" : "include").Bind(3, trial_id).Bind(4, reason).Bind(5, actor)
        .Bind(6, NowUtc());
    FIELDTUNE_RETURN_IF_ERROR(ins.Run());
    FIELDTUNE_RETURN_IF_ERROR(Audit(tx.db, actor, excluded ? "trial.exclude" : "trial.include", study_id,
                                    json{{"trial", trial_id}, {"reason", reason}}.dump()));
    StatusOr<Trial> loaded = LoadTrial(tx.db, study_id, trial_id);
    if (!loaded.ok()) return loaded.status();
    result = *loaded;
    tx.changes.push_back({study_id, std::nullopt, {result}});
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return result;
}

StatusOr<Trial> SqliteStore::CorrectTrial(std::int64_t study_id, std::int64_t trial_id, int expected_version,
                                    const TrialData& data, const std::string& reason, const std::string& actor) {
  Trial result;
  Status s = Submit([&](Tx& tx) -> Status {
    FIELDTUNE_RETURN_IF_ERROR(CheckStudyWritable(tx.db, study_id));
    StatusOr<Trial> current = LoadTrial(tx.db, study_id, trial_id);
    if (!current.ok()) return current.status();
    if (expected_version != kAnyVersion && current->version != expected_version) {
      return AbortedError("trial " + std::to_string(trial_id) + " is at version " + std::to_string(current->version) +
                          ", not " + std::to_string(expected_version));
    }
    FIELDTUNE_RETURN_IF_ERROR(CheckRun(tx.db, study_id, data.run_id));
    Stmt ins(tx.db,
             "INSERT INTO trials (study_id, kind, target_id, run_id, settings, responses, outside, operator, notes, "
             "reason, created_by, created_at) VALUES (?1, 'correction', ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
    ins.Bind(1, study_id).Bind(2, trial_id).Bind(3, data.run_id).Bind(4, SettingsJson(data.settings))
        .Bind(5, ResponsesJson(data.responses)).Bind(6, data.outside ? 1 : 0).Bind(7, data.operator_name)
        .Bind(8, data.notes).Bind(9, reason).Bind(10, actor).Bind(11, NowUtc());
    FIELDTUNE_RETURN_IF_ERROR(ins.Run());
    FIELDTUNE_RETURN_IF_ERROR(
        Audit(tx.db, actor, "trial.correct", study_id, json{{"trial", trial_id}, {"reason", reason}}.dump()));
    StatusOr<Trial> loaded = LoadTrial(tx.db, study_id, trial_id);
    if (!loaded.ok()) return loaded.status();
    result = *loaded;
    tx.changes.push_back({study_id, std::nullopt, {result}});
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return result;
}

StatusOr<TokenRecord> SqliteStore::CreateToken(const std::string& name, const std::string& role, const Sha256Digest& hash,
                                         const std::string& actor) {
  TokenRecord record;
  Status s = Submit([&](Tx& tx) -> Status {
    record.name = name;
    record.role = role;
    record.hash = hash;
    record.created_at = NowUtc();
    Stmt ins(tx.db, "INSERT INTO tokens (name, role, hash, created_at) VALUES (?1, ?2, ?3, ?4)");
    ins.Bind(1, name).Bind(2, role).BindBlob(3, hash.data(), static_cast<int>(hash.size())).Bind(4, record.created_at);
    Status st = ins.Run();
    if (!st.ok()) return st.code() == StatusCode::kAlreadyExists ? AlreadyExistsError("token already stored") : st;
    record.id = sqlite3_last_insert_rowid(tx.db);
    return Audit(tx.db, actor, "token.create", std::nullopt, json{{"name", name}, {"role", role}}.dump());
  });
  if (!s.ok()) return s;
  return record;
}

// ---- helpers shared with the other store*.cc files (store_tx.h) -----------------------------------------------------

StatusOr<Study> store_tx::LoadStudy(sqlite3* db, std::int64_t study_id) { return fieldtune::LoadStudy(db, study_id); }

StatusOr<PlannedRun> store_tx::LoadRunRow(sqlite3* db, std::int64_t study_id, std::int64_t run_id) {
  StatusOr<std::vector<PlannedRun>> rows = ReadRunRows(db, study_id, run_id);
  if (!rows.ok()) return rows.status();
  if (rows->empty()) {
    return NotFoundError("run " + std::to_string(run_id) + " is not a run of study " + std::to_string(study_id));
  }
  return std::move(rows->front());
}

Status store_tx::CheckStudyWritable(sqlite3* db, std::int64_t study_id) {
  return fieldtune::CheckStudyWritable(db, study_id);
}

Status store_tx::Audit(sqlite3* db, const std::string& actor, const char* action, std::optional<std::int64_t> study_id,
                       const std::string& detail) {
  return fieldtune::Audit(db, actor, action, study_id, detail);
}

}  // namespace fieldtune
