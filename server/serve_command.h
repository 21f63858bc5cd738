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
//   --print-routes (print "METHOD /api/v1/path" per route and exit).
// Prints the URL (and, on first start, the admin token) on stdout. Returns the process exit code.
int ServeCommand(const std::vector<std::string>& args);

}  // namespace fieldtune
