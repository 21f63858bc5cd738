// fieldtune restore.
#include "server/cli/restore_command.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "server/store/store_backup.h"

namespace fieldtune {
namespace {

namespace fs = std::filesystem;

constexpr int kExitRestored = 0;
constexpr int kExitFailed = 1;    // TARGET in use, or an I/O error
constexpr int kExitBadInput = 2;  // usage, or a backup that cannot be installed

// SQLite's lock bytes (https://www.sqlite.org/fileformat2.html#the_lock_byte_page): the pending byte, the reserved
// byte and the 510-byte shared range. Every connection of a running server holds a read lock in the shared range
// (in WAL mode for as long as it is open), so a write lock over all of them succeeds only when no process has TARGET
// open, and, held, keeps a server that starts meanwhile from opening it.
constexpr off_t kSqlitePendingByte = 0x40000000;
constexpr off_t kSqliteLockBytes = 512;

constexpr const char* kUsage =
    "usage: fieldtune restore --from BACKUP --db TARGET [--force]\n"
    "  Installs BACKUP (a file written by POST /api/v1/admin/backup) as the database TARGET: the file is copied next\n"
    "  to TARGET, checked (SQLite, integrity_check ok, a schema version this fieldtune knows), fsynced and renamed\n"
    "  over TARGET, whose old -wal/-shm/-journal files are removed first.\n"
    "  --force  replace an existing TARGET (never one a running server holds open: stop the server first)\n"
    "  exit codes: 0 restored, 2 bad input (TARGET untouched), 1 TARGET in use or an I/O error (TARGET untouched)\n";

struct RestoreArgs {
  std::string from, db;
  bool force = false;
  bool help = false;
};

// Returns an error message, or "" when the arguments are good.
std::string ParseRestoreArgs(const std::vector<std::string>& args, RestoreArgs* out) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string* v) {
      if (i + 1 >= args.size()) return false;
      *v = args[++i];
      return true;
    };
    bool ok = true;
    if (a == "--from") ok = value(&out->from);
    else if (a == "--db") ok = value(&out->db);
    else if (a == "--force") out->force = true;
    else if (a == "--help" || a == "-h") out->help = true;
    else return "unknown option '" + a + "'";
    if (!ok) return "option " + a + " needs a value";
  }
  if (out->help) return "";
  if (out->from.empty()) return "--from BACKUP is required";
  if (out->db.empty()) return "--db TARGET is required";
  return "";
}

// True when `path` starts with the SQLite header string.
bool HasSqliteHeader(const std::string& path) {
  static constexpr char kHeader[] = "SQLite format 3";  // 16 bytes with its NUL
  char head[sizeof kHeader] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(head, sizeof head);
  return in.gcount() == static_cast<std::streamsize>(sizeof head) && std::memcmp(head, kHeader, sizeof head) == 0;
}

// Copies `from` to the new file `to`. Returns an error message or "".
std::string CopyFileBytes(const std::string& from, const std::string& to) {
  int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) return "cannot read " + from + ": " + std::strerror(errno);
  int out = ::open(to.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (out < 0) {
    std::string e = "cannot create " + to + ": " + std::strerror(errno);
    ::close(in);
    return e;
  }
  std::string error;
  std::vector<char> buffer(1 << 16);
  for (;;) {
    ssize_t n = ::read(in, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) error = "cannot read " + from + ": " + std::strerror(errno);
    if (n <= 0) break;
    for (ssize_t done = 0; done < n && error.empty();) {
      ssize_t w = ::write(out, buffer.data() + done, static_cast<std::size_t>(n - done));
      if (w < 0 && errno == EINTR) continue;
      if (w < 0) error = "cannot write " + to + ": " + std::strerror(errno);
      else done += w;
    }
    if (!error.empty()) break;
  }
  ::close(out);
  ::close(in);
  return error;
}

// fsync of a file or of a folder (for a rename in it to be durable).
bool SyncPath(const fs::path& path, bool directory) {
  const char* name = path.empty() ? "." : path.c_str();
  int fd = ::open(name, (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) return false;
  bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

void RemoveWithSidecars(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix, ec);
}

// An exclusive hold of TARGET's SQLite lock bytes for as long as it lives (no hold when TARGET does not exist).
class TargetLock {
 public:
  // False when another process holds TARGET open (or it cannot be opened: `*error` says which).
  bool Acquire(const std::string& path, std::string* error) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    if (fd_ < 0) {
      if (errno == ENOENT) return true;
      *error = "cannot open " + path + ": " + std::strerror(errno);
      return false;
    }
    struct flock lock {};
    lock.l_type = F_WRLCK;
    lock.l_whence = SEEK_SET;
    lock.l_start = kSqlitePendingByte;
    lock.l_len = kSqliteLockBytes;
    if (::fcntl(fd_, F_SETLK, &lock) != 0) {
      *error = path + " is open in another process (a running fieldtune serve?): stop it before restoring";
      return false;
    }
    return true;
  }
  ~TargetLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }

 private:
  int fd_ = -1;
};

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "fieldtune restore: %s\n", message.c_str());
  return code;
}

}  // namespace

int RestoreCommand(const std::vector<std::string>& args) {
  RestoreArgs a;
  std::string error = ParseRestoreArgs(args, &a);
  if (!error.empty()) {
    std::fprintf(stderr, "fieldtune restore: %s\n%s", error.c_str(), kUsage);
    return kExitBadInput;
  }
  if (a.help) {
    std::fputs(kUsage, stdout);
    return kExitRestored;
  }
  std::error_code ec;
  if (!fs::is_regular_file(a.from, ec)) return Fail(kExitBadInput, "backup " + a.from + " is not a readable file");
  if (!HasSqliteHeader(a.from)) return Fail(kExitBadInput, "backup " + a.from + " is not a SQLite database file");
  bool target_exists = fs::exists(a.db, ec);
  if (target_exists && !fs::is_regular_file(a.db, ec)) return Fail(kExitBadInput, "--db " + a.db + " is not a file");
  if (target_exists && fs::equivalent(a.from, a.db, ec)) {
    return Fail(kExitBadInput, "--from and --db are the same file");
  }
  if (target_exists && !a.force) {
    return Fail(kExitBadInput, a.db + " exists: pass --force to replace it (with its server stopped)");
  }

  fs::path target(a.db);
  fs::path dir = target.parent_path();
  if (!dir.empty()) fs::create_directories(dir, ec);
  if (ec) return Fail(kExitFailed, "cannot create folder " + dir.string() + ": " + ec.message());
  const std::string temp = a.db + ".restore-" + std::to_string(::getpid()) + ".tmp";
  RemoveWithSidecars(temp);  // a leftover of an earlier restore killed with this pid
  error = CopyFileBytes(a.from, temp);
  if (!error.empty()) {
    RemoveWithSidecars(temp);
    return Fail(kExitFailed, error);
  }
  // The copy is what gets installed, so the copy is what is checked.
  StatusOr<DatabaseCheck> check = VerifyDatabaseFile(temp);
  if (!check.ok()) {
    RemoveWithSidecars(temp);
    std::string message = check.status().message();
    for (std::size_t at = message.find(temp); at != std::string::npos; at = message.find(temp)) {
      message.replace(at, temp.size(), "backup " + a.from);
    }
    return Fail(kExitBadInput, message);
  }
  if (!SyncPath(temp, false)) {
    RemoveWithSidecars(temp);
    return Fail(kExitFailed, "fsync of " + temp + " failed");
  }

  TargetLock lock;
  if (!lock.Acquire(a.db, &error)) {
    RemoveWithSidecars(temp);
    return Fail(kExitFailed, error);
  }
  // The old database's WAL and journals would be replayed onto the new file: move them aside before the rename
  // (and back if it fails), then remove them.
  std::vector<std::pair<std::string, std::string>> moved;
  for (const char* suffix : {"-wal", "-shm", "-journal"}) {
    std::string from = a.db + suffix, aside = from + ".replaced-" + std::to_string(::getpid());
    if (!fs::exists(from, ec)) continue;
    fs::rename(from, aside, ec);
    if (!ec) moved.emplace_back(from, aside);
  }
  fs::rename(temp, target, ec);
  if (ec) {
    std::string message = "cannot rename " + temp + " to " + a.db + ": " + ec.message();
    for (const auto& [from, aside] : moved) fs::rename(aside, from, ec);
    RemoveWithSidecars(temp);
    return Fail(kExitFailed, message);
  }
  for (const auto& [from, aside] : moved) fs::remove(aside, ec);
  if (!SyncPath(dir, true)) return Fail(kExitFailed, "fsync of the folder of " + a.db + " failed");
  std::printf("fieldtune restore: %s -> %s (%lld studies, %lld trials, schema version %d)\n", a.from.c_str(),
              a.db.c_str(), static_cast<long long>(check->studies), static_cast<long long>(check->trials),
              check->schema_version);
  return kExitRestored;
}

}  // namespace fieldtune
