// What the HTTP API serves from: the store, the live models, the tokens and the counters, and the serve options the
// handlers read. No httplib here, so the commands that assemble a server (server/cli/serve_command.cc) see none.
// Thread-safe: every member object is; the struct itself is set up once before serving and then only read.
#pragma once

#include <string>

#include "server/base/metrics.h"
#include "server/http/auth.h"
#include "server/live/model_cache.h"
#include "server/store/store.h"

namespace fieldtune {

struct App {
  Store* store = nullptr;
  ModelCache* models = nullptr;
  Auth* auth = nullptr;
  Metrics* metrics = nullptr;
  bool open_reads = false;  // reads without a token; writes never
  std::string backup_dir;   // where POST /admin/backup writes (serve --backup-dir); empty: backups off
};

}  // namespace fieldtune
