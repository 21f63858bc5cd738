// The fault-injecting VFS (fault_vfs.h): a shim over SQLite's default VFS whose file methods forward to the real
// file after asking the control state whether this write, fsync or read should fail.
#include "server/store/fault_vfs.h"

#include <sqlite3.h>
#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "server/base/mutex.h"

namespace fieldtune {
namespace {

struct Control {
  std::string write_error = "full";
  double write_probability = 0, sync_probability = 0, read_probability = 0;
  std::uint64_t fail_write_at = 0, fail_sync_at = 0, fail_read_at = 0;
  std::uint64_t cap_pages = 0;
};

class FaultState {
 public:
  void SetFile(const std::string& path) EXCLUDES(mu_) {
    MutexLock lock(&mu_);
    path_ = path;
    loaded_mtime_ns_ = -1;
  }

  enum class Op { kWrite, kSync, kRead };
  // The SQLite error to inject for this operation, or SQLITE_OK.
  int Decide(Op op) EXCLUDES(mu_) {
    MutexLock lock(&mu_);
    Refresh();
    std::uint64_t* seen = op == Op::kWrite ? &writes_ : op == Op::kSync ? &syncs_ : &reads_;
    ++*seen;
    std::uint64_t at = op == Op::kWrite ? control_.fail_write_at : op == Op::kSync ? control_.fail_sync_at
                                                                                    : control_.fail_read_at;
    double p = op == Op::kWrite ? control_.write_probability : op == Op::kSync ? control_.sync_probability
                                                                                : control_.read_probability;
    std::uint64_t since_load = *seen - (op == Op::kWrite ? writes_at_load_ : op == Op::kSync ? syncs_at_load_
                                                                                            : reads_at_load_);
    bool fail = (at != 0 && since_load == at) || (p > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < p);
    if (!fail) return SQLITE_OK;
    switch (op) {
      case Op::kSync: ++sync_faults_; return SQLITE_IOERR_FSYNC;
      case Op::kRead: ++read_faults_; return SQLITE_IOERR_READ;
      case Op::kWrite: break;
    }
    ++write_faults_;
    bool full = control_.write_error == "full" ||
                (control_.write_error == "mixed" && std::uniform_int_distribution<int>(0, 1)(rng_) == 0);
    return full ? SQLITE_FULL : SQLITE_IOERR_WRITE;
  }

  // True (and counted) when a page numbered `page` may not be written.
  bool OverCap(std::uint64_t page) EXCLUDES(mu_) {
    MutexLock lock(&mu_);
    Refresh();
    if (control_.cap_pages == 0 || page <= control_.cap_pages) return false;
    ++cap_faults_;
    return true;
  }

  FaultVfsCounts Counts() EXCLUDES(mu_) {
    MutexLock lock(&mu_);
    return {writes_, syncs_, reads_, write_faults_, sync_faults_, read_faults_, cap_faults_};
  }

 private:
  // Re-reads the control file when it changed (stat at most every 10 ms).
  void Refresh() REQUIRES(mu_) {
    auto now = std::chrono::steady_clock::now();
    if (now - last_check_ < std::chrono::milliseconds(10)) return;
    last_check_ = now;
    struct stat st {};
    std::int64_t mtime_ns = 0, size = -1;
    if (::stat(path_.c_str(), &st) == 0) {
      mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
      size = st.st_size;
    }
    if (mtime_ns == loaded_mtime_ns_ && size == loaded_size_) return;
    loaded_mtime_ns_ = mtime_ns;
    loaded_size_ = size;
    Control c;
    std::uint64_t seed = 1;
    std::ifstream in(path_);
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string key;
      if (!(fields >> key) || key[0] == '#') continue;
      if (key == "write_error") fields >> c.write_error;
      else if (key == "write_probability") fields >> c.write_probability;
      else if (key == "sync_probability") fields >> c.sync_probability;
      else if (key == "read_probability") fields >> c.read_probability;
      else if (key == "fail_write_at") fields >> c.fail_write_at;
      else if (key == "fail_sync_at") fields >> c.fail_sync_at;
      else if (key == "fail_read_at") fields >> c.fail_read_at;
      else if (key == "cap_pages") fields >> c.cap_pages;
      else if (key == "seed") fields >> seed;
    }
    control_ = c;
    rng_.seed(seed);
    writes_at_load_ = writes_;
    syncs_at_load_ = syncs_;
    reads_at_load_ = reads_;
  }

  Mutex mu_;
  std::string path_ GUARDED_BY(mu_);
  Control control_ GUARDED_BY(mu_);
  std::mt19937_64 rng_ GUARDED_BY(mu_);
  std::chrono::steady_clock::time_point last_check_ GUARDED_BY(mu_);
  std::int64_t loaded_mtime_ns_ GUARDED_BY(mu_) = -1;
  std::int64_t loaded_size_ GUARDED_BY(mu_) = -1;
  std::uint64_t writes_ GUARDED_BY(mu_) = 0, syncs_ GUARDED_BY(mu_) = 0, reads_ GUARDED_BY(mu_) = 0;
  std::uint64_t writes_at_load_ GUARDED_BY(mu_) = 0, syncs_at_load_ GUARDED_BY(mu_) = 0;
  std::uint64_t reads_at_load_ GUARDED_BY(mu_) = 0;
  std::uint64_t write_faults_ GUARDED_BY(mu_) = 0, sync_faults_ GUARDED_BY(mu_) = 0;
  std::uint64_t read_faults_ GUARDED_BY(mu_) = 0, cap_faults_ GUARDED_BY(mu_) = 0;
};

FaultState& State() {
  static FaultState* state = new FaultState();  // never destroyed: SQLite may call in during exit
  return *state;
}

// Our file object: the methods pointer first (what SQLite sees), then the real file of the wrapped VFS.
struct FaultFile {
  sqlite3_file base;
  bool faulty;      // the main database or its WAL (journals, temp files and the like are left alone)
  bool wal;
  sqlite3_file* real;  // points just past this struct, inside the same allocation
};

sqlite3_vfs* g_real = nullptr;
sqlite3_vfs g_vfs;
std::atomic<bool> g_registered{false};

sqlite3_file* Real(sqlite3_file* f) { return reinterpret_cast<FaultFile*>(f)->real; }
FaultFile* Fault(sqlite3_file* f) { return reinterpret_cast<FaultFile*>(f); }

std::uint32_t BigEndian32(const void* p) {
  const unsigned char* b = static_cast<const unsigned char*>(p);
  return (std::uint32_t{b[0]} << 24) | (std::uint32_t{b[1]} << 16) | (std::uint32_t{b[2]} << 8) | b[3];
}

constexpr int kWalHeaderBytes = 32;
constexpr int kWalFrameHeaderBytes = 24;

int Close(sqlite3_file* f) {
  sqlite3_file* real = Real(f);
  int rc = real->pMethods ? real->pMethods->xClose(real) : SQLITE_OK;
  return rc;
}
int Read(sqlite3_file* f, void* buf, int amount, sqlite3_int64 offset) {
  if (Fault(f)->faulty) {
    int rc = State().Decide(FaultState::Op::kRead);
    if (rc != SQLITE_OK) return rc;
  }
  return Real(f)->pMethods->xRead(Real(f), buf, amount, offset);
}
int Write(sqlite3_file* f, const void* buf, int amount, sqlite3_int64 offset) {
  FaultFile* ff = Fault(f);
  if (ff->faulty) {
    int rc = State().Decide(FaultState::Op::kWrite);
    if (rc != SQLITE_OK) return rc;
    // The page this write stores: a WAL frame header names it; a database write at offset k * size is page k + 1.
    std::uint64_t page = 0;
    if (ff->wal && amount == kWalFrameHeaderBytes && offset >= kWalHeaderBytes) {
      page = BigEndian32(buf);
    } else if (!ff->wal && amount > 0) {
      page = static_cast<std::uint64_t>(offset / amount) + 1;
    }
    if (page != 0 && State().OverCap(page)) return SQLITE_FULL;
  }
  return Real(f)->pMethods->xWrite(Real(f), buf, amount, offset);
}
int Truncate(sqlite3_file* f, sqlite3_int64 size) { return Real(f)->pMethods->xTruncate(Real(f), size); }
int Sync(sqlite3_file* f, int flags) {
  if (Fault(f)->faulty) {
    int rc = State().Decide(FaultState::Op::kSync);
    if (rc != SQLITE_OK) return rc;
  }
  return Real(f)->pMethods->xSync(Real(f), flags);
}
int FileSize(sqlite3_file* f, sqlite3_int64* size) { return Real(f)->pMethods->xFileSize(Real(f), size); }
int Lock(sqlite3_file* f, int level) { return Real(f)->pMethods->xLock(Real(f), level); }
int Unlock(sqlite3_file* f, int level) { return Real(f)->pMethods->xUnlock(Real(f), level); }
int CheckReservedLock(sqlite3_file* f, int* out) { return Real(f)->pMethods->xCheckReservedLock(Real(f), out); }
int FileControl(sqlite3_file* f, int op, void* arg) { return Real(f)->pMethods->xFileControl(Real(f), op, arg); }
int SectorSize(sqlite3_file* f) { return Real(f)->pMethods->xSectorSize(Real(f)); }
int DeviceCharacteristics(sqlite3_file* f) { return Real(f)->pMethods->xDeviceCharacteristics(Real(f)); }
int ShmMap(sqlite3_file* f, int region, int size, int extend, void volatile** out) {
  return Real(f)->pMethods->xShmMap(Real(f), region, size, extend, out);
}
int ShmLock(sqlite3_file* f, int offset, int n, int flags) {
  return Real(f)->pMethods->xShmLock(Real(f), offset, n, flags);
}
void ShmBarrier(sqlite3_file* f) { Real(f)->pMethods->xShmBarrier(Real(f)); }
int ShmUnmap(sqlite3_file* f, int delete_flag) { return Real(f)->pMethods->xShmUnmap(Real(f), delete_flag); }
int Fetch(sqlite3_file* f, sqlite3_int64 offset, int amount, void** out) {
  return Real(f)->pMethods->xFetch(Real(f), offset, amount, out);
}
int Unfetch(sqlite3_file* f, sqlite3_int64 offset, void* p) { return Real(f)->pMethods->xUnfetch(Real(f), offset, p); }

const sqlite3_io_methods kMethods = {
    3,         Close,         Read,         Write,     Truncate,        Sync,      FileSize,
    Lock,      Unlock,        CheckReservedLock,       FileControl,     SectorSize, DeviceCharacteristics,
    ShmMap,    ShmLock,       ShmBarrier,   ShmUnmap,  Fetch,           Unfetch,
};

int Open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* f, int flags, int* out_flags) {
  FaultFile* ff = Fault(f);
  ff->real = reinterpret_cast<sqlite3_file*>(ff + 1);
  ff->faulty = (flags & (SQLITE_OPEN_MAIN_DB | SQLITE_OPEN_WAL)) != 0;
  ff->wal = (flags & SQLITE_OPEN_WAL) != 0;
  ff->base.pMethods = nullptr;
  int rc = g_real->xOpen(g_real, name, ff->real, flags, out_flags);
  // SQLite calls xClose when pMethods is set, even after a failed open; the real file's own pMethods says whether
  // it needs closing (Close checks it).
  if (ff->real->pMethods != nullptr) ff->base.pMethods = &kMethods;
  return rc;
}

int Delete(sqlite3_vfs*, const char* name, int sync_dir) { return g_real->xDelete(g_real, name, sync_dir); }
int Access(sqlite3_vfs*, const char* name, int flags, int* out) { return g_real->xAccess(g_real, name, flags, out); }
int FullPathname(sqlite3_vfs*, const char* name, int n, char* out) {
  return g_real->xFullPathname(g_real, name, n, out);
}
void* DlOpen(sqlite3_vfs*, const char* name) { return g_real->xDlOpen(g_real, name); }
void DlError(sqlite3_vfs*, int n, char* out) { g_real->xDlError(g_real, n, out); }
void (*DlSym(sqlite3_vfs*, void* handle, const char* symbol))(void) { return g_real->xDlSym(g_real, handle, symbol); }
void DlClose(sqlite3_vfs*, void* handle) { g_real->xDlClose(g_real, handle); }
int Randomness(sqlite3_vfs*, int n, char* out) { return g_real->xRandomness(g_real, n, out); }
int Sleep(sqlite3_vfs*, int us) { return g_real->xSleep(g_real, us); }
int CurrentTime(sqlite3_vfs*, double* out) { return g_real->xCurrentTime(g_real, out); }
int GetLastError(sqlite3_vfs*, int n, char* out) { return g_real->xGetLastError(g_real, n, out); }
int CurrentTimeInt64(sqlite3_vfs*, sqlite3_int64* out) { return g_real->xCurrentTimeInt64(g_real, out); }

}  // namespace

Status RegisterFaultVfs(const std::string& control_file) {
  static Mutex register_mu;
  MutexLock lock(&register_mu);
  State().SetFile(control_file);
  if (g_registered.load()) return Status::Ok();
  if (sqlite3_initialize() != SQLITE_OK) return InternalError("sqlite3_initialize failed");
  g_real = sqlite3_vfs_find(nullptr);
  if (g_real == nullptr || g_real->iVersion < 2) return InternalError("no default SQLite VFS to wrap");
  std::memset(&g_vfs, 0, sizeof g_vfs);
  g_vfs.iVersion = 2;
  g_vfs.szOsFile = static_cast<int>(sizeof(FaultFile)) + g_real->szOsFile;
  g_vfs.mxPathname = g_real->mxPathname;
  g_vfs.zName = kFaultVfsName;
  g_vfs.xOpen = Open;
  g_vfs.xDelete = Delete;
  g_vfs.xAccess = Access;
  g_vfs.xFullPathname = FullPathname;
  g_vfs.xDlOpen = DlOpen;
  g_vfs.xDlError = DlError;
  g_vfs.xDlSym = DlSym;
  g_vfs.xDlClose = DlClose;
  g_vfs.xRandomness = Randomness;
  g_vfs.xSleep = Sleep;
  g_vfs.xCurrentTime = CurrentTime;
  g_vfs.xGetLastError = GetLastError;
  g_vfs.xCurrentTimeInt64 = CurrentTimeInt64;
  int rc = sqlite3_vfs_register(&g_vfs, /*makeDflt=*/0);
  if (rc != SQLITE_OK) return InternalError(std::string("sqlite3_vfs_register: ") + sqlite3_errstr(rc));
  g_registered.store(true);
  return Status::Ok();
}

bool FaultVfsRegistered() { return g_registered.load(); }

FaultVfsCounts FaultVfsCountsNow() { return State().Counts(); }

}  // namespace fieldtune
