// Migrations in user_version order; each step is one transaction including the user_version bump.
#include "server/store/migrations.h"

#include <string>

#include "schema/embedded.h"
#include "server/store/store_sql.h"

namespace fieldtune {
namespace {

using store_sql::Exec;


StatusOr<int> UserVersion(sqlite3* db) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &stmt, nullptr) != SQLITE_OK) {
    return InternalError(sqlite3_errmsg(db));
  }
  int version = sqlite3_step(stmt) == SQLITE_ROW ? sqlite3_column_int(stmt, 0) : -1;
  sqlite3_finalize(stmt);
  if (version < 0) return InternalError("cannot read user_version");
  return version;
}

}  // namespace

int LatestSchemaVersion() {
  const auto& all = schema::Migrations();
  return all.empty() ? 0 : all.back().version;
}

Status ApplyMigrations(sqlite3* db) {
  StatusOr<int> current = UserVersion(db);
  if (!current.ok()) return current.status();
  if (*current > LatestSchemaVersion()) {
    return FailedPreconditionError("database schema version " + std::to_string(*current) +
                                   " is newer than this fieldtune (" + std::to_string(LatestSchemaVersion()) + ")");
  }
  for (const schema::Migration& m : schema::Migrations()) {
    if (m.version <= *current) continue;
    FIELDTUNE_RETURN_IF_ERROR(Exec(db, "BEGIN IMMEDIATE"));
    Status step = Exec(db, m.sql);
    if (step.ok()) step = Exec(db, ("PRAGMA user_version = " + std::to_string(m.version)).c_str());
    if (step.ok()) step = Exec(db, "COMMIT");
    if (!step.ok()) {
      (void)Exec(db, "ROLLBACK");
      return InternalError(std::string("migration ") + m.name + " failed: " + step.message());
    }
  }
  return Status::Ok();
}

}  // namespace fieldtune
