// Checking a database file before `fieldtune restore` installs it (the SQL is in store_backup.cc; Store::Backup,
// which writes such files, is declared in store.h). Thread-safe: no shared state.
#pragma once

#include <cstdint>
#include <string>

#include "core/status.h"

namespace fieldtune {

// What VerifyDatabaseFile found.
struct DatabaseCheck {
  int schema_version = 0;
  std::int64_t studies = 0;
  std::int64_t trials = 0;  // result rows
};

// Opens `path` (read-write: it must be a copy the caller owns; it is not otherwise changed) and checks that it is a
// fieldtune database this binary can serve: a SQLite file, PRAGMA integrity_check "ok", schema version (PRAGMA
// user_version) from 1 up to the newest this binary knows. InvalidArgument with one line naming the problem
// otherwise.
StatusOr<DatabaseCheck> VerifyDatabaseFile(const std::string& path);

}  // namespace fieldtune
