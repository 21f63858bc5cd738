// SqliteStore::AddRun and RemoveRun: a run appended to a study's plan (an adopted suggestion or a manual run), and an
// added run nobody ran taken off it again.
#include <algorithm>

#include <nlohmann/json.hpp>

#include "server/store/sqlite_store.h"
#include "server/store/store_sql.h"
#include "server/store/store_tx.h"

namespace fieldtune {
namespace {

using nlohmann::json;
using store_sql::Stmt;

constexpr const char* kAuditAction = "run.create";

// The run an earlier AddRun with `client_id` created: its audit entry names it (the audit log is append-only and
// written in the same transaction as the run, so it is the run's idempotency record). 0 when there is none.
StatusOr<std::int64_t> RunOfClientId(sqlite3* db, std::int64_t study_id, const std::string& client_id) {
  Stmt q(db,
         "SELECT json_extract(detail, '$.run') FROM audit_log WHERE study_id = ?1 AND action = ?2 "
         "AND json_extract(detail, '$.client_id') = ?3 ORDER BY id LIMIT 1");
  q.Bind(1, study_id).Bind(2, kAuditAction).Bind(3, client_id);
  if (q.Step()) return q.Int(0);
  FIELDTUNE_RETURN_IF_ERROR(q.status());
  return std::int64_t{0};
}

}  // namespace

StatusOr<RunWrite> SqliteStore::AddRun(std::int64_t study_id, const NewRun& run, const std::string& actor) {
  RunWrite written;
  Status s = Submit([&](Tx& tx) -> Status {
    written = RunWrite{};
    StatusOr<Study> study = store_tx::LoadStudy(tx.db, study_id);
    if (!study.ok()) return study.status();
    if (!run.client_id.empty()) {
      StatusOr<std::int64_t> earlier = RunOfClientId(tx.db, study_id, run.client_id);
      if (!earlier.ok()) return earlier.status();
      auto found = std::find_if(study->runs.begin(), study->runs.end(),
                                [&](const PlannedRun& r) { return r.id == *earlier; });
      if (found != study->runs.end()) {
        written = {*found, true};
        return Status::Ok();
      }
    }
    if (study->archived) return FailedPreconditionError("study " + std::to_string(study_id) + " is archived");
    PlannedRun added;
    added.settings = run.settings;
    added.source = "added";
    added.reason = run.reason;
    for (const PlannedRun& r : study->runs) {
      added.std_order = std::max(added.std_order, r.std_order);
      added.run_order = std::max(added.run_order, r.run_order);
    }
    added.std_order += 1;
    added.run_order += 1;
    added.block = study->runs.empty() ? 1 : study->runs.back().block;  // runs come in run order
    Stmt ins(tx.db,
             "INSERT INTO runs (study_id, std_order, run_order, block, settings, source, reason) "
             "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
    ins.Bind(1, study_id).Bind(2, added.std_order).Bind(3, added.run_order).Bind(4, added.block)
        .Bind(5, json(run.settings).dump()).Bind(6, added.source).Bind(7, added.reason);
    FIELDTUNE_RETURN_IF_ERROR(ins.Run());
    added.id = sqlite3_last_insert_rowid(tx.db);
    json detail = {{"run", added.id}, {"run_order", added.run_order}, {"reason", run.reason}};
    if (!run.client_id.empty()) detail["client_id"] = run.client_id;
    FIELDTUNE_RETURN_IF_ERROR(store_tx::Audit(tx.db, actor, kAuditAction, study_id, detail.dump()));
    study->runs.push_back(added);  // Study::runs carry no status
    added.status = "pending";
    tx.changes.push_back({study_id, std::move(study).value(), {}});
    written = {std::move(added), false};
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return written;
}

StatusOr<PlannedRun> SqliteStore::RemoveRun(std::int64_t study_id, std::int64_t run_id, const std::string& actor) {
  PlannedRun removed;
  Status s = Submit([&](Tx& tx) -> Status {
    FIELDTUNE_RETURN_IF_ERROR(store_tx::CheckStudyWritable(tx.db, study_id));
    StatusOr<PlannedRun> run = store_tx::LoadRunRow(tx.db, study_id, run_id);
    if (!run.ok()) return run.status();
    const std::string name = "run " + std::to_string(run_id);
    if (run->source != "added") {
      return FailedPreconditionError(name + " is one of the design's runs; only an added run can be removed");
    }
    // Any row that names the run (a result, its corrections, exclusions): the run was run, and stays on the sheet.
    Stmt q(tx.db, "SELECT count(*) FROM trials WHERE run_id = ?1");
    q.Bind(1, run_id);
    if (!q.Step()) {
      FIELDTUNE_RETURN_IF_ERROR(q.status());
      return InternalError("cannot count the trials of " + name);
    }
    if (q.Int(0) > 0) return FailedPreconditionError(name + " has a trial; exclude the trial instead");
    if (!run->claimed_by.empty()) {
      return FailedPreconditionError(name + " is claimed by '" + run->claimed_by + "' until " + run->lease_expires_at +
                                     "; it can be removed once released");
    }
    Stmt del(tx.db, "DELETE FROM runs WHERE id = ?1 AND study_id = ?2");
    del.Bind(1, run_id).Bind(2, study_id);
    FIELDTUNE_RETURN_IF_ERROR(del.Run());
    const json detail = {{"run", run_id},           {"run_order", run->run_order}, {"std_order", run->std_order},
                         {"reason", run->reason},   {"settings", run->settings}};
    FIELDTUNE_RETURN_IF_ERROR(store_tx::Audit(tx.db, actor, "run.remove", study_id, detail.dump()));
    StatusOr<Study> study = store_tx::LoadStudy(tx.db, study_id);
    if (!study.ok()) return study.status();
    tx.changes.push_back({study_id, std::move(study).value(), {}});
    removed = std::move(run).value();
    removed.status = "pending";
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return removed;
}

}  // namespace fieldtune
