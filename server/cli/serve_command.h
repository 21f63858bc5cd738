// `fieldtune serve`: opens the store, loads the live models, and serves the HTTP API until SIGINT/SIGTERM.
// Not thread-safe: call once from main().
#pragma once

#include <string>
#include <vector>

namespace fieldtune {

// `args` are the arguments after "serve". Flags (each also an environment variable, the flag wins):
//   --db PATH (FIELDTUNE_DB, default ./data/fieldtune.db; the folder is created), --bind ADDR (FIELDTUNE_BIND,
//   127.0.0.1), --port N (FIELDTUNE_PORT, 8080; 0 picks a free port), --web DIR (FIELDTUNE_WEB), --tokens FILE
//   (FIELDTUNE_TOKENS: lines "role name secret" loaded at start; the first-start admin token is appended when the
//   file is new), --threads N (FIELDTUNE_THREADS, 64), --open-reads (FIELDTUNE_OPEN_READS=1: reads without a token),
//   --demo FILE.csv (on an empty database, create the seed study with the results in FILE; see serve_demo.h),
//   --backup-dir DIR (FIELDTUNE_BACKUP_DIR, default <db folder>/backups: where POST /api/v1/admin/backup writes),
//   --cors-origin ORIGIN (FIELDTUNE_CORS_ORIGIN: the one origin allowed cross-origin API calls; default none),
//   --read-timeout S (FIELDTUNE_READ_TIMEOUT, 5: longest pause inside a request), --request-timeout S
//   (FIELDTUNE_REQUEST_TIMEOUT, 60: longest time to receive a whole request; slow clients get 408),
//   --auth-failure-limit N and --auth-failure-window S (FIELDTUNE_AUTH_FAILURE_LIMIT / _WINDOW, 20 per 60 s: failed
//   bearer tokens per client address before 429; 0: no limit),
//   --print-routes (print "METHOD /api/v1/path" per route and exit; --print-route-roles adds the least role).
// Prints the URL (and, on first start, the admin token) on stdout. Returns the process exit code.
int ServeCommand(const std::vector<std::string>& args);

}  // namespace fieldtune
