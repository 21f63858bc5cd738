// SqliteStore::AddRun: a run appended to a study's plan (an adopted suggestion or a manual run).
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

}  // namespace fieldtune
