// A fault-injecting SQLite VFS for tests: it wraps SQLite's default VFS and, as a control file says, fails writes,
// fsyncs or reads of the database and its WAL with SQLITE_FULL / SQLITE_IOERR (the N-th one, or each with a
// probability), or refuses pages beyond a cap as a full disk would. Registered only by RegisterFaultVfs (the hidden
// `fieldtune serve --fault-vfs FILE` and the store tests); a server that never calls it has no fault path at all.
// Thread-safe.
#pragma once

#include <cstdint>
#include <string>

#include "core/status.h"

namespace fieldtune {

inline constexpr const char* kFaultVfsName = "fieldtune-fault";

// Registers the VFS kFaultVfsName (not as the default) controlled by `control_file`; a second call only changes the
// file. The control file is re-read whenever its modification time or size changes (checked at most every 10 ms);
// a missing or empty file injects nothing. One `key value` per line ('#' comments):
//   write_error full|ioerr|mixed   what a failed write returns (default full; mixed: each fault picks at random)
//   write_probability P            each write of the database or WAL fails with probability P (0..1)
//   sync_probability P             each fsync of them fails (SQLITE_IOERR_FSYNC) with probability P
//   read_probability P             each read of them fails (SQLITE_IOERR_READ) with probability P
//   fail_write_at N                the N-th write after this file was loaded fails (1 = the next one)
//   fail_sync_at N / fail_read_at N
//   cap_pages N                    a page numbered above N is not written (database file or WAL frame): SQLITE_FULL,
//                                  as on a full disk where the file cannot grow (0: no cap)
//   seed S                         the random sequence (default 1)
Status RegisterFaultVfs(const std::string& control_file);
bool FaultVfsRegistered();

// What the VFS saw and injected since it was registered (database and WAL files only).
struct FaultVfsCounts {
  std::uint64_t writes = 0, syncs = 0, reads = 0;
  std::uint64_t write_faults = 0, sync_faults = 0, read_faults = 0, cap_faults = 0;
};
FaultVfsCounts FaultVfsCountsNow();

}  // namespace fieldtune
