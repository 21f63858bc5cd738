// Small RAII helpers over the SQLite C API for the store (bound parameters only), and the one mapping from a SQLite
// result code to a Status (SqliteError). Private to store*.cc. A Stmt belongs to one connection and one thread.
#pragma once

#include <sqlite3.h>

#include <cassert>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/status.h"
#include "server/store/statement_cache.h"
#include "server/store/store.h"

namespace fieldtune::store_sql {

// The Status of a failed SQLite call (`rc` its extended result code, `message` sqlite3_errmsg or the like):
//   UNIQUE / PRIMARY KEY constraint        -> AlreadyExists (a real duplicate: 409)
//   FOREIGN KEY constraint                  -> NotFound (the row it refers to does not exist)
//   CHECK / NOT NULL / other constraints    -> InvalidArgument (a value the schema refuses)
//   SQLITE_FULL (disk or max_page_count)    -> ResourceExhausted (507 Insufficient Storage)
//   I/O errors, busy, locked, cannot open   -> Unavailable (503, retry later)
//   anything else (corrupt, misuse, nomem)  -> Internal
inline Status SqliteError(int rc, const std::string& message) {
  const std::string text = message + " (" + sqlite3_errstr(rc) + ")";
  switch (rc & 0xff) {
    case SQLITE_CONSTRAINT:
      if (rc == SQLITE_CONSTRAINT_UNIQUE || rc == SQLITE_CONSTRAINT_PRIMARYKEY) return AlreadyExistsError(text);
      if (rc == SQLITE_CONSTRAINT_FOREIGNKEY) return NotFoundError(text);
      return InvalidArgumentError(text);
    case SQLITE_FULL: return ResourceExhaustedError("storage full: " + text);
    case SQLITE_IOERR:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_CANTOPEN:
    case SQLITE_PROTOCOL: return UnavailableError("storage unavailable: " + text);
    default: return InternalError(text);
  }
}

// True for the failures of the storage itself (full, I/O): the write did not happen through no fault of its own and
// the same write may succeed later.
inline bool IsStorageFault(const Status& s) {
  return s.code() == StatusCode::kResourceExhausted || s.code() == StatusCode::kUnavailable;
}

class Stmt {
 public:
  // Takes the statement from the thread's StatementCache for `db` when there is one (StatementCache::Use), else
  // prepares its own.
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    if (StatementCache* cache = StatementCache::For(db)) {
      cached_ = cache->Acquire(db, sql);
      if (cached_) {
        stmt_ = cached_->stmt;
        return;
      }
    }
    int rc = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
    if (rc != SQLITE_OK) {
      error_ = SqliteError(sqlite3_extended_errcode(db), sqlite3_errmsg(db));
      sqlite3_finalize(stmt_);
      stmt_ = nullptr;
    }
  }
  ~Stmt() {
    if (cached_) {
      StatementCache::Release(cached_);
    } else {
      sqlite3_finalize(stmt_);
    }
  }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  // A failed bind is kept and reported by Step/Run/status() (the statement then never runs).
  Stmt& Bind(int i, std::int64_t v) { return Bound(stmt_ ? sqlite3_bind_int64(stmt_, i, v) : SQLITE_OK); }
  Stmt& Bind(int i, int v) { return Bind(i, static_cast<std::int64_t>(v)); }
  Stmt& Bind(int i, double v) { return Bound(stmt_ ? sqlite3_bind_double(stmt_, i, v) : SQLITE_OK); }
  Stmt& Bind(int i, std::string_view v) {
    return Bound(stmt_ ? sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT)
                       : SQLITE_OK);
  }
  Stmt& Bind(int i, const std::string& v) { return Bind(i, std::string_view(v)); }
  Stmt& Bind(int i, const char* v) { return Bind(i, std::string_view(v)); }
  Stmt& BindBlob(int i, const void* data, int size) {
    return Bound(stmt_ ? sqlite3_bind_blob(stmt_, i, data, size, SQLITE_TRANSIENT) : SQLITE_OK);
  }
  Stmt& BindNull(int i) { return Bound(stmt_ ? sqlite3_bind_null(stmt_, i) : SQLITE_OK); }
  template <typename T>
  Stmt& Bind(int i, const std::optional<T>& v) { return v ? Bind(i, *v) : BindNull(i); }

  // Steps once: true with a row, false when done; a failure is kept in status().
  bool Step() {
    if (!stmt_ || !error_.ok()) return false;
    int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) error_ = SqliteError(sqlite3_extended_errcode(db_), sqlite3_errmsg(db_));
    return false;
  }
  // Steps to the end (for statements without rows).
  Status Run() {
    while (Step()) {
    }
    return status();
  }
  Status status() const { return error_; }

  std::int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Double(int col) const { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::optional<double> OptDouble(int col) const {
    return IsNull(col) ? std::nullopt : std::optional<double>(Double(col));
  }
  std::optional<std::int64_t> OptInt(int col) const {
    return IsNull(col) ? std::nullopt : std::optional<std::int64_t>(Int(col));
  }
  std::string Text(int col) const {
    const unsigned char* p = sqlite3_column_text(stmt_, col);
    return p ? std::string(reinterpret_cast<const char*>(p), sqlite3_column_bytes(stmt_, col)) : std::string();
  }
  std::string Blob(int col) const {
    const void* p = sqlite3_column_blob(stmt_, col);
    return p ? std::string(static_cast<const char*>(p), sqlite3_column_bytes(stmt_, col)) : std::string();
  }

 private:
  Stmt& Bound(int rc) {
    if (rc != SQLITE_OK && error_.ok()) error_ = SqliteError(rc, std::string("bind: ") + sqlite3_errmsg(db_));
    return *this;
  }

  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  StatementCache::Entry* cached_ = nullptr;  // stmt_ belongs to a StatementCache
  Status error_;
};

inline Status Exec(sqlite3* db, const char* sql) {
  char* error = nullptr;
  int rc = sqlite3_exec(db, sql, nullptr, nullptr, &error);
  if (rc != SQLITE_OK) {
    std::string message = std::string(sql) + ": " + (error ? error : "unknown error");
    sqlite3_free(error);
    return SqliteError(sqlite3_extended_errcode(db), message);
  }
  return Status::Ok();
}

// Closes a connection (every statement of it finalized). A failure here is a programmer error (an open statement).
inline void CloseDatabase(sqlite3* db) {
  [[maybe_unused]] int rc = sqlite3_close(db);
  assert(rc == SQLITE_OK && "sqlite3_close with an unfinalized statement");
}

// Opens a connection to `path` (read-write and creating for the writer, read-only otherwise) through
// options.vfs, with foreign keys on, synchronous=FULL and the busy timeout.
inline StatusOr<sqlite3*> OpenDatabase(const std::string& path, bool writer, const Store::Options& options) {
  sqlite3* db = nullptr;
  int flags = SQLITE_OPEN_NOMUTEX | (writer ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE : SQLITE_OPEN_READONLY);
  int rc = sqlite3_open_v2(path.c_str(), &db, flags, options.vfs.empty() ? nullptr : options.vfs.c_str());
  if (rc != SQLITE_OK) {
    Status s = SqliteError(db ? sqlite3_extended_errcode(db) : rc,
                           "cannot open database " + path + ": " + (db ? sqlite3_errmsg(db) : "out of memory"));
    sqlite3_close(db);
    return s;
  }
  Status s = Status::Ok();
  rc = sqlite3_busy_timeout(db, options.busy_timeout_ms);
  if (rc != SQLITE_OK) s = SqliteError(rc, "busy_timeout");
  if (s.ok()) s = Exec(db, "PRAGMA foreign_keys = ON");
  if (s.ok()) s = Exec(db, "PRAGMA synchronous = FULL");
  if (!s.ok()) {
    CloseDatabase(db);
    return s;
  }
  return db;
}

}  // namespace fieldtune::store_sql
