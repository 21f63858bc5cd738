// fieldtune serve.
#include "server/cli/serve_command.h"

#include <malloc.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "server/base/decimal_text.h"
#include "server/base/metrics.h"
#include "server/cli/serve_demo.h"
#include "server/http/auth.h"
#include "server/http/http_server.h"
#include "server/live/model_cache.h"
#include "server/store/store.h"

namespace fieldtune {
namespace {

struct ServeOptions {
  std::string db = "./data/fieldtune.db";
  std::string tokens_file;
  std::string demo_csv;
  std::string backup_dir;  // empty: <db folder>/backups
  bool open_reads = false;
  bool print_routes = false;
  bool print_route_roles = false;  // a third column: the least role of the route
  int auth_failure_limit = AuthRateLimit::Options{}.max_failures;
  int auth_failure_window_s = static_cast<int>(AuthRateLimit::Options{}.window.count());
  HttpOptions http;
};

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

bool ParseInt(const std::string& s, int min, int max, int* out) {
  std::int64_t v = 0;
  if (!ParseDecimalDigits(s, 9, &v) || v < min || v > max) return false;
  *out = static_cast<int>(v);
  return true;
}

// Returns an error message, or "" when the options are good.
std::string ParseOptions(const std::vector<std::string>& args, ServeOptions* o) {
  if (!Env("FIELDTUNE_DB").empty()) o->db = Env("FIELDTUNE_DB");
  if (!Env("FIELDTUNE_BIND").empty()) o->http.bind = Env("FIELDTUNE_BIND");
  if (!Env("FIELDTUNE_WEB").empty()) o->http.web_dir = Env("FIELDTUNE_WEB");
  if (!Env("FIELDTUNE_TOKENS").empty()) o->tokens_file = Env("FIELDTUNE_TOKENS");
  if (!Env("FIELDTUNE_BACKUP_DIR").empty()) o->backup_dir = Env("FIELDTUNE_BACKUP_DIR");
  o->open_reads = Env("FIELDTUNE_OPEN_READS") == "1" || Env("FIELDTUNE_OPEN_READS") == "true";
  std::string port = Env("FIELDTUNE_PORT"), threads = Env("FIELDTUNE_THREADS");
  if (!Env("FIELDTUNE_CORS_ORIGIN").empty()) o->http.cors_origin = Env("FIELDTUNE_CORS_ORIGIN");
  std::string read_timeout = Env("FIELDTUNE_READ_TIMEOUT"), request_timeout = Env("FIELDTUNE_REQUEST_TIMEOUT");
  std::string auth_failures = Env("FIELDTUNE_AUTH_FAILURE_LIMIT"), auth_window = Env("FIELDTUNE_AUTH_FAILURE_WINDOW");
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= args.size()) return false;
      *out = args[++i];
      return true;
    };
    bool ok = true;
    if (a == "--db") ok = value(&o->db);
    else if (a == "--bind") ok = value(&o->http.bind);
    else if (a == "--port") ok = value(&port);
    else if (a == "--web") ok = value(&o->http.web_dir);
    else if (a == "--tokens") ok = value(&o->tokens_file);
    else if (a == "--threads") ok = value(&threads);
    else if (a == "--demo") ok = value(&o->demo_csv);
    else if (a == "--backup-dir") ok = value(&o->backup_dir);
    else if (a == "--cors-origin") ok = value(&o->http.cors_origin);
    else if (a == "--read-timeout") ok = value(&read_timeout);
    else if (a == "--request-timeout") ok = value(&request_timeout);
    else if (a == "--auth-failure-limit") ok = value(&auth_failures);
    else if (a == "--auth-failure-window") ok = value(&auth_window);
    else if (a == "--open-reads") o->open_reads = true;
    else if (a == "--print-routes") o->print_routes = true;
    else if (a == "--print-route-roles") o->print_routes = o->print_route_roles = true;
    else return "unknown option '" + a + "'";
    if (!ok) return "option " + a + " needs a value";
  }
  if (!port.empty() && !ParseInt(port, 0, 65535, &o->http.port)) return "--port must be 0..65535";
  if (!threads.empty() && !ParseInt(threads, 2, 1024, &o->http.threads)) return "--threads must be 2..1024";
  if (!read_timeout.empty() && !ParseInt(read_timeout, 1, 3600, &o->http.read_timeout_s)) {
    return "--read-timeout must be 1..3600 (seconds)";
  }
  if (!request_timeout.empty() && !ParseInt(request_timeout, 1, 3600, &o->http.request_timeout_s)) {
    return "--request-timeout must be 1..3600 (seconds)";
  }
  if (!auth_failures.empty() && !ParseInt(auth_failures, 0, 1000000, &o->auth_failure_limit)) {
    return "--auth-failure-limit must be 0..1000000 (0: no limit)";
  }
  if (!auth_window.empty() && !ParseInt(auth_window, 1, 86400, &o->auth_failure_window_s)) {
    return "--auth-failure-window must be 1..86400 (seconds)";
  }
  if (!o->http.cors_origin.empty() && (o->http.cors_origin.rfind("http://", 0) != 0 &&
                                       o->http.cors_origin.rfind("https://", 0) != 0)) {
    return "--cors-origin must be an origin such as https://example.org";
  }
  if (!o->http.web_dir.empty() && !std::filesystem::is_directory(o->http.web_dir)) {
    return "--web " + o->http.web_dir + " is not a folder";
  }
  return "";
}

// Loads "role name secret" lines into the store (once) and the authenticator.
Status LoadTokensFile(const std::string& path, Store& store, Auth& auth) {
  std::ifstream in(path);
  if (!in) return Status::Ok();  // a new file: the admin token is written to it later
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string role_name, name, secret;
    fields >> role_name >> name >> secret;
    std::optional<Role> role = ParseRole(role_name);
    if (!role || name.empty() || secret.size() < 16) {
      return InvalidArgumentError(path + ":" + std::to_string(number) +
                                  ": expected 'admin|field|read NAME SECRET' (secret of 16+ characters)");
    }
    Sha256Digest hash = Sha256(secret);
    StatusOr<TokenRecord> r = store.CreateToken(name, role_name, hash, "tokens-file");
    if (!r.ok() && r.status().code() != StatusCode::kAlreadyExists) return r.status();
    auth.Add(name, *role, hash);
  }
  return Status::Ok();
}

}  // namespace

int ServeCommand(const std::vector<std::string>& args) {
  ServeOptions options;
  std::string error = ParseOptions(args, &options);
  if (!error.empty()) {
    std::fprintf(stderr, "fieldtune serve: %s\n", error.c_str());
    return 2;
  }
  if (options.print_routes) {
    std::fputs(DescribeRoutes(options.print_route_roles).c_str(), stdout);
    return 0;
  }
  // Signals go to one thread (sigwait); block them before any other thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);
#ifdef M_ARENA_MAX
  // glibc gives every allocating thread its own arena (up to 8 per core) and keeps what a request freed in it: with
  // the worker pool, RSS kept one large answer's peak per thread (+460 MB after 16 listings of 6000 trials;
  // tests/reliability/memory_test.py). Two arenas keep it to about two.
  mallopt(M_ARENA_MAX, 2);
#endif

  Metrics metrics;
  ModelCache models(&metrics);
  Auth auth;
  AuthRateLimit::Options limit;
  limit.max_failures = options.auth_failure_limit;
  limit.window = std::chrono::seconds(options.auth_failure_window_s);
  auth.failures().SetOptions(limit);
  StatusOr<std::unique_ptr<Store>> opened = Store::Open(options.db, Store::Options{});
  if (!opened.ok()) {
    std::fprintf(stderr, "fieldtune serve: %s\n", opened.status().message().c_str());
    return 1;
  }
  Store& store = **opened;
  if (!options.demo_csv.empty()) {
    Status demo = LoadDemoStudy(store, options.demo_csv);
    if (!demo.ok()) {
      std::fprintf(stderr, "fieldtune serve: --demo: %s\n", demo.message().c_str());
      return 1;
    }
  }
  // Load every study and its trials into the live models, then refit on every commit.
  StatusOr<std::vector<Study>> studies = store.ListStudies();
  if (!studies.ok()) {
    std::fprintf(stderr, "fieldtune serve: %s\n", studies.status().message().c_str());
    return 1;
  }
  for (const Study& s : *studies) {
    std::int64_t cursor = 0;
    StatusOr<std::vector<Trial>> trials = store.ListTrials(s.id, 0, &cursor);
    if (!trials.ok()) {
      std::fprintf(stderr, "fieldtune serve: %s\n", trials.status().message().c_str());
      return 1;
    }
    models.Load(s, *trials);
  }
  store.SetCommitListener([&models](const std::vector<Change>& changes) { models.Apply(changes); });

  StatusOr<std::vector<TokenRecord>> tokens = store.ListTokens();
  if (!tokens.ok()) {
    std::fprintf(stderr, "fieldtune serve: %s\n", tokens.status().message().c_str());
    return 1;
  }
  for (const TokenRecord& t : *tokens) {
    if (std::optional<Role> role = ParseRole(t.role)) auth.Add(t.name, *role, t.hash);
  }
  if (!options.tokens_file.empty()) {
    Status s = LoadTokensFile(options.tokens_file, store, auth);
    if (!s.ok()) {
      std::fprintf(stderr, "fieldtune serve: %s\n", s.message().c_str());
      return 2;
    }
  }
  std::string new_admin_token;
  if (auth.empty()) {
    StatusOr<std::string> secret = Auth::NewSecret();
    if (!secret.ok()) {
      std::fprintf(stderr, "fieldtune serve: %s\n", secret.status().message().c_str());
      return 1;
    }
    Sha256Digest hash = Sha256(*secret);
    StatusOr<TokenRecord> r = store.CreateToken("admin", "admin", hash, "first-start");
    if (!r.ok()) {
      std::fprintf(stderr, "fieldtune serve: %s\n", r.status().message().c_str());
      return 1;
    }
    auth.Add("admin", Role::kAdmin, hash);
    new_admin_token = *secret;
    if (!options.tokens_file.empty() && !std::filesystem::exists(options.tokens_file)) {
      std::error_code ec;
      std::filesystem::path parent = std::filesystem::path(options.tokens_file).parent_path();
      if (!parent.empty()) std::filesystem::create_directories(parent, ec);
      std::ofstream out(options.tokens_file);
      out << "# fieldtune tokens: role name secret\nadmin admin " << new_admin_token << "\n";
      out.close();
      ::chmod(options.tokens_file.c_str(), 0600);
    }
  }

  std::string backup_dir = !options.backup_dir.empty()
                               ? options.backup_dir
                               : (std::filesystem::path(options.db).parent_path() / "backups").string();
  App app{&store, &models, &auth, &metrics, options.open_reads, backup_dir};
  HttpServer server(&app, options.http);
  int port = server.Bind();
  if (port < 0) {
    std::fprintf(stderr, "fieldtune serve: cannot bind %s:%d\n", options.http.bind.c_str(), options.http.port);
    return 1;
  }
  std::printf("fieldtune serving http://%s:%d/ (API at /api/v1, database %s)\n", options.http.bind.c_str(), port,
              options.db.c_str());
  if (!new_admin_token.empty()) std::printf("admin token (shown once): %s\n", new_admin_token.c_str());
  std::fflush(stdout);

  std::thread watcher([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    models.Stop();
    server.Stop();
  });
  bool ok = server.Listen();
  pthread_kill(watcher.native_handle(), SIGTERM);  // wakes the watcher when the server stopped by itself
  watcher.join();
  std::printf("fieldtune: stopped\n");
  std::fflush(stdout);
  return ok ? 0 : 1;
}

}  // namespace fieldtune
