// `fieldtune restore --from BACKUP --db TARGET [--force]`: installs a backup file as a server's database.
// Not thread-safe: call once from main().
#pragma once

#include <string>
#include <vector>

namespace fieldtune {

// `args` are the arguments after "restore". Copies BACKUP next to TARGET (TARGET.restore-<pid>.tmp), checks the copy
// (a SQLite file, integrity_check ok, schema version 1..this binary's) and fsyncs it, moves TARGET's -wal, -shm and
// -journal files aside (they belong to the old database and would be replayed onto the new one; they are put back
// if the rename fails, removed after it), renames the copy over TARGET and fsyncs the folder: TARGET is the old
// database or the new one, never a mix.
// An existing TARGET is replaced only with --force, and never while a process (a running `fieldtune serve`) holds
// it open: overwriting a database under a live server would corrupt both, so --force cannot override that.
// Exit codes: 0 restored; 2 bad input (usage, a backup that is missing, not SQLite, damaged, not fieldtune's or too
// new; TARGET exists without --force); 1 TARGET is in use or an I/O error. TARGET is untouched unless 0.
int RestoreCommand(const std::vector<std::string>& args);

}  // namespace fieldtune
