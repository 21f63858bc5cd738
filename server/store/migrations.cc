// Migrations in user_version order; each step is one transaction including the user_version bump.
#include "server/store/migrations.h"

#include <string>

#include "schema/embedded.h"
#include "server/store/store_sql.h"

namespace fieldtune {
namespace {

using store_sql::Exec;


StatusOr<int> UserVersion(sqlite3* db) {
  store_sql::Stmt q(db, "PRAGMA user_version");
  if (!q.Step()) {
    FIELDTUNE_RETURN_IF_ERROR(q.status());
    return InternalError("cannot read user_version");
  }
  return static_cast<int>(q.Int(0));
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
      // The migration's own failure is the one to report; a failed ROLLBACK (SQLite may have rolled back already)
      // is added to it.
      Status rollback = sqlite3_get_autocommit(db) ? Status::Ok() : Exec(db, "ROLLBACK");
      return Status(step.code(), std::string("migration ") + m.name + " failed: " + step.message() +
                                     (rollback.ok() ? "" : "; rollback: " + rollback.message()));
    }
  }
  return Status::Ok();
}

}  // namespace fieldtune
