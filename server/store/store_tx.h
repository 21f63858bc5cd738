// The write transaction that SqliteStore::Submit hands to each write, and the store helpers that the store*.cc files
// share. Private to store*.cc. A Tx belongs to the writer thread while its write runs.
#pragma once

#include <sqlite3.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/status.h"
#include "server/store/sqlite_store.h"

namespace fieldtune {

struct SqliteStore::Tx {
  sqlite3* db;
  std::vector<Change> changes;
  LeaseDelta leases{};
};

namespace store_tx {

// `t` as the store's UTC text: YYYY-MM-DDTHH:MM:SS.mmmZ (sorts as time).
std::string UtcText(std::chrono::system_clock::time_point t);

// The study with its factors, responses and planned runs (run order). NotFound when it does not exist.
StatusOr<Study> LoadStudy(sqlite3* db, std::int64_t study_id);
// One run of the study (its claim as ReadRunRows reads it: a lease past its end reads as none; status not filled).
// NotFound when it is not a run of the study.
StatusOr<PlannedRun> LoadRunRow(sqlite3* db, std::int64_t study_id, std::int64_t run_id);
// NotFound for a missing study, FailedPrecondition when it is archived.
Status CheckStudyWritable(sqlite3* db, std::int64_t study_id);
// Appends one audit_log row (now, actor, action, study, detail JSON text).
Status Audit(sqlite3* db, const std::string& actor, const char* action, std::optional<std::int64_t> study_id,
             const std::string& detail);

}  // namespace store_tx
}  // namespace fieldtune
