// StatementCache: the prepared statements of one SQLite connection, reused by store_sql::Stmt while a Use scope is
// open on the thread (server/store/store_sql.h). Private to store*.cc; confined like its connection (one thread at a
// time).
#pragma once

#include <sqlite3.h>

#include <cassert>
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace fieldtune::store_sql {

// The prepared statements of one connection, kept for the next Stmt of the same SQL text while a Use scope for that
// connection is open on the thread (the writer's: a trial's write runs the same few statements, and parsing them was
// most of the writer thread's CPU). Confined like its connection: one thread at a time, handed over with it.
// Clear() finalizes them all, before the connection closes (sqlite3_close refuses a connection with statements).
class StatementCache {
 public:
  StatementCache() = default;
  ~StatementCache() { assert(entries_.empty() && "StatementCache::Clear before the connection closes"); }
  StatementCache(const StatementCache&) = delete;
  StatementCache& operator=(const StatementCache&) = delete;

  // Makes `cache` the one Stmt(db, ...) uses on this thread while the scope lives.
  class Use {
   public:
    Use(StatementCache* cache, sqlite3* db) : saved_(active_) { active_ = {cache, db}; }
    ~Use() { active_ = saved_; }
    Use(const Use&) = delete;
    Use& operator=(const Use&) = delete;

   private:
    struct Active {
      StatementCache* cache;
      sqlite3* db;
    } saved_;
    friend class StatementCache;
  };

  // The cache in use on this thread for `db`, or null.
  static StatementCache* For(sqlite3* db) { return active_.db == db ? active_.cache : nullptr; }

  struct Entry {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;
  };
  // The statement of `sql` on `db`, reset and unbound, marked in use until Release; null when it is in use already
  // (a nested statement of the same text), the cache is full or the text does not prepare (the caller prepares its
  // own and reports the error).
  Entry* Acquire(sqlite3* db, const char* sql) {
    if (db != db_) {
      if (!Clear()) return nullptr;
      db_ = db;
    }
    auto it = entries_.find(std::string_view(sql));
    if (it == entries_.end()) {
      if (entries_.size() >= kMaxStatements) return nullptr;
      sqlite3_stmt* stmt = nullptr;
      if (sqlite3_prepare_v3(db, sql, -1, SQLITE_PREPARE_PERSISTENT, &stmt, nullptr) != SQLITE_OK) {
        sqlite3_finalize(stmt);
        return nullptr;
      }
      it = entries_.emplace(std::string(sql), Entry{stmt, false}).first;
    }
    if (it->second.in_use) return nullptr;
    it->second.in_use = true;
    return &it->second;
  }
  static void Release(Entry* e) {
    sqlite3_reset(e->stmt);  // its result was already read by the Stmt; this ends the statement and frees its locks
    sqlite3_clear_bindings(e->stmt);
    e->in_use = false;
  }
  // Finalizes every statement; false (and nothing done) while one is in use.
  bool Clear() {
    for (const auto& [sql, e] : entries_) {
      if (e.in_use) return false;
    }
    for (const auto& [sql, e] : entries_) sqlite3_finalize(e.stmt);
    entries_.clear();
    db_ = nullptr;
    return true;
  }

 private:
  static constexpr std::size_t kMaxStatements = 256;  // the store's SQL texts are literals: far fewer
  struct TextHash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>()(s); }
  };
  inline static thread_local Use::Active active_{nullptr, nullptr};
  sqlite3* db_ = nullptr;
  std::unordered_map<std::string, Entry, TextHash, std::equal_to<>> entries_;
};

}  // namespace fieldtune::store_sql
