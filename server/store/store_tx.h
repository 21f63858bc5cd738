// The write transaction that SqliteStore::Submit hands to each write, and the store helpers that the store*.cc files
// share. Private to store*.cc. A Tx belongs to the writer thread while its write runs.
#pragma once

#include <sqlite3.h>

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
};

namespace store_tx {

// The study with its factors, responses and planned runs (run order). NotFound when it does not exist.
StatusOr<Study> LoadStudy(sqlite3* db, std::int64_t study_id);
// Appends one audit_log row (now, actor, action, study, detail JSON text).
Status Audit(sqlite3* db, const std::string& actor, const char* action, std::optional<std::int64_t> study_id,
             const std::string& detail);

}  // namespace store_tx
}  // namespace fieldtune
