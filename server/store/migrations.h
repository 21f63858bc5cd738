// Applies the embedded schema migrations (schema/NNN_*.sql) to a SQLite database by PRAGMA user_version.
// Not thread-safe: call once on a connection before the database is shared.
#pragma once

#include <sqlite3.h>

#include "core/status.h"

namespace fieldtune {

// Runs, each in its own transaction, every migration whose number is above the database's user_version,
// and sets user_version to it. Fails (changing nothing for that step) when a migration fails or when the
// database is newer than this binary.
Status ApplyMigrations(sqlite3* db);

// The highest migration number this binary knows.
int LatestSchemaVersion();

}  // namespace fieldtune
