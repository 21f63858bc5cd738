// SqliteStore::Backup: an online SQLite backup (sqlite3_backup_* in steps) of one read snapshot into a new file.
#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "server/base/sha256.h"
#include "server/store/migrations.h"
#include "server/store/sqlite_store.h"
#include "server/store/store_backup.h"
#include "server/store/store_sql.h"
#include "server/store/store_tx.h"

namespace fieldtune {

using store_sql::Exec;
using store_sql::Stmt;

namespace {

constexpr int kPagesPerStep = 256;       // 1 MiB of 4 KiB pages per step, then other threads get the CPU
constexpr int kBusyRetries = 200;        // a step that finds the source busy is retried after kBusyPauseMs
constexpr int kBusyPauseMs = 10;

// Closes a connection when it goes out of scope.
struct Connection {
  sqlite3* db = nullptr;
  ~Connection() { sqlite3_close(db); }
};

Status OpenDb(const std::string& path, int flags, Connection* out) {
  if (sqlite3_open_v2(path.c_str(), &out->db, flags | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
    return UnavailableError("cannot open " + path + ": " + (out->db ? sqlite3_errmsg(out->db) : "out of memory"));
  }
  return Status::Ok();
}

// The first column of the first row of `sql`, read with `get` (&Stmt::Int, &Stmt::Text).
template <typename T>
StatusOr<T> QueryOne(sqlite3* db, const char* sql, T (Stmt::*get)(int) const) {
  Stmt q(db, sql);
  if (!q.Step()) {
    FIELDTUNE_RETURN_IF_ERROR(q.status());
    return InternalError(std::string("no row from ") + sql);
  }
  return (q.*get)(0);
}

// The studies and the trials (result rows) in a database.
Status CountRows(sqlite3* db, std::int64_t* studies, std::int64_t* trials) {
  StatusOr<std::int64_t> s = QueryOne(db, "SELECT count(*) FROM studies", &Stmt::Int);
  if (!s.ok()) return s.status();
  StatusOr<std::int64_t> t = QueryOne(db, "SELECT count(*) FROM trials WHERE kind = 'result'", &Stmt::Int);
  if (!t.ok()) return t.status();
  *studies = *s;
  *trials = *t;
  return Status::Ok();
}

// fsync of a file or a folder (for a rename to be durable).
Status SyncPath(const std::string& path, bool directory) {
  int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return UnavailableError("cannot open " + path + " to sync it");
  int rc = ::fsync(fd);
  ::close(fd);
  return rc == 0 ? Status::Ok() : UnavailableError("fsync of " + path + " failed");
}

// Copies every page of `src` (inside its open read transaction) into `dest`, kPagesPerStep at a time.
Status CopyPages(sqlite3* src, sqlite3* dest) {
  sqlite3_backup* backup = sqlite3_backup_init(dest, "main", src, "main");
  if (!backup) return InternalError(std::string("backup init: ") + sqlite3_errmsg(dest));
  int rc = SQLITE_OK;
  int busy = 0;
  for (;;) {
    rc = sqlite3_backup_step(backup, kPagesPerStep);
    if (rc == SQLITE_DONE) break;
    if (rc == SQLITE_OK) {
      std::this_thread::yield();
      continue;
    }
    if ((rc == SQLITE_BUSY || rc == SQLITE_LOCKED) && ++busy < kBusyRetries) {
      sqlite3_sleep(kBusyPauseMs);
      continue;
    }
    break;
  }
  int finish = sqlite3_backup_finish(backup);
  if (rc != SQLITE_DONE) return UnavailableError(std::string("backup step failed: ") + sqlite3_errstr(rc));
  if (finish != SQLITE_OK) return UnavailableError(std::string("backup failed: ") + sqlite3_errstr(finish));
  return Status::Ok();
}

// A file name in `dir` that does not exist yet: fieldtune-<stamp>.db, then fieldtune-<stamp>-2.db, ...
std::string FreeName(const std::filesystem::path& dir, const std::string& stamp) {
  std::string name = "fieldtune-" + stamp + ".db";
  for (int n = 2; std::filesystem::exists(dir / name) || std::filesystem::exists(dir / (name + ".partial")); ++n) {
    name = "fieldtune-" + stamp + "-" + std::to_string(n) + ".db";
  }
  return name;
}

}  // namespace

StatusOr<DatabaseCheck> VerifyDatabaseFile(const std::string& path) {
  Connection c;
  if (sqlite3_open_v2(path.c_str(), &c.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
    return InvalidArgumentError("cannot open " + path + " as SQLite: " + (c.db ? sqlite3_errmsg(c.db) : "no memory"));
  }
  std::string problems;
  {
    Stmt q(c.db, "PRAGMA integrity_check");
    while (q.Step()) {
      std::string line = q.Text(0);
      if (line != "ok") problems += (problems.empty() ? "" : "; ") + line;
    }
    if (!q.status().ok()) return InvalidArgumentError(path + " is not a usable SQLite database: " + q.status().message());
  }
  if (!problems.empty()) return InvalidArgumentError(path + " fails the integrity check: " + problems);
  DatabaseCheck check;
  StatusOr<std::int64_t> version = QueryOne(c.db, "PRAGMA user_version", &Stmt::Int);
  if (!version.ok()) return InvalidArgumentError(path + ": " + version.status().message());
  check.schema_version = static_cast<int>(*version);
  if (check.schema_version < 1) {
    return InvalidArgumentError(path + " is a SQLite database but not a fieldtune one (schema version 0)");
  }
  if (check.schema_version > LatestSchemaVersion()) {
    return InvalidArgumentError(path + " has schema version " + std::to_string(check.schema_version) +
                                ", newer than this fieldtune's " + std::to_string(LatestSchemaVersion()));
  }
  Status counted = CountRows(c.db, &check.studies, &check.trials);
  if (!counted.ok()) return InvalidArgumentError(path + " lacks the fieldtune tables: " + counted.message());
  return check;
}

StatusOr<BackupInfo> SqliteStore::Backup(const std::string& dir, const std::string& actor) {
  static std::mutex backup_mu;  // one backup at a time (names are picked, then created)
  std::lock_guard<std::mutex> lock(backup_mu);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    return UnavailableError("cannot create the backup folder " + dir + (ec ? ": " + ec.message() : ""));
  }

  // The snapshot: a read transaction on a connection of its own, held for the whole copy. In WAL mode it never
  // blocks the writer, and no commit made meanwhile can restart the copy.
  Connection src;
  FIELDTUNE_RETURN_IF_ERROR(OpenDb(path_, SQLITE_OPEN_READONLY, &src));
  sqlite3_busy_timeout(src.db, options_.busy_timeout_ms);
  FIELDTUNE_RETURN_IF_ERROR(Exec(src.db, "BEGIN"));
  StatusOr<std::string> created_at = QueryOne(
      src.db, "SELECT strftime('%Y-%m-%dT%H:%M:%fZ', 'now') FROM (SELECT count(*) FROM sqlite_schema)", &Stmt::Text);
  if (!created_at.ok()) return created_at.status();
  std::string stamp;
  for (char c : *created_at) {
    if (c != '-' && c != ':') stamp += c;  // 20261214T205510.123Z
  }
  BackupInfo info;
  info.created_at = *created_at;
  info.file = FreeName(dir, stamp);
  info.path = (std::filesystem::path(dir) / info.file).string();
  const std::string partial = info.path + ".partial";

  Status copied = [&]() -> Status {
    Connection dest;
    FIELDTUNE_RETURN_IF_ERROR(OpenDb(partial, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, &dest));
    FIELDTUNE_RETURN_IF_ERROR(CopyPages(src.db, dest.db));
    FIELDTUNE_RETURN_IF_ERROR(Exec(src.db, "COMMIT"));
    // The copied header says WAL; a backup is one self-contained file.
    FIELDTUNE_RETURN_IF_ERROR(Exec(dest.db, "PRAGMA journal_mode = DELETE"));
    return CountRows(dest.db, &info.studies, &info.trials);
  }();
  if (copied.ok()) copied = SyncPath(partial, false);
  if (copied.ok()) {
    std::ifstream in(partial, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) copied = UnavailableError("cannot read back " + partial);
    info.bytes = bytes.size();
    info.sha256 = ToHex(Sha256(bytes));
  }
  if (copied.ok()) {
    std::filesystem::rename(partial, info.path, ec);
    if (ec) copied = UnavailableError("cannot rename " + partial + ": " + ec.message());
  }
  if (copied.ok()) copied = SyncPath(dir, true);
  if (!copied.ok()) {
    std::filesystem::remove(partial, ec);
    return copied;
  }

  // The audit row goes through the writer queue like every write.
  std::string detail = nlohmann::json{{"file", info.file}, {"bytes", info.bytes}, {"sha256", info.sha256},
                                      {"trials", info.trials}}.dump();
  FIELDTUNE_RETURN_IF_ERROR(Submit([&actor, &detail](Tx& tx) {
    return store_tx::Audit(tx.db, actor, "backup.create", std::nullopt, detail);
  }));
  return info;
}

}  // namespace fieldtune
