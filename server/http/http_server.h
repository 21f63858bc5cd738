// The HTTP server: cpp-httplib tuned for the API (TCP_NODELAY, a sized pool, keep-alive, timeouts, body limit),
// problem+json for every error it produces itself, an exception handler that reveals nothing, the API under /api/v1
// and the static dashboard at /; a deadline for receiving each whole request (slow clients are cut with 408),
// security headers on every response and CORS only for a configured origin.
// Thread-safe: Stop() may be called from any thread while Listen() runs.
#pragma once

#include <memory>
#include <string>

#include "server/http/app.h"

namespace fieldtune {

struct HttpOptions {
  std::string bind = "127.0.0.1";
  int port = 8080;  // 0: any free port
  int threads = 64;  // pool size: each keep-alive connection (and each SSE stream) holds one thread
  std::size_t keep_alive_max_count = 10000;
  int keep_alive_timeout_s = 5;
  int read_timeout_s = 5;      // the longest wait for the next bytes of a request
  int request_timeout_s = 60;  // the longest time to receive one whole request (line, headers, body): slowloris
  int write_timeout_s = 5;
  std::size_t payload_max_bytes = 1 << 20;
  int listen_backlog = 1024;  // cpp-httplib 0.11 listens with a backlog of 5: bursts of connects were reset
  std::string web_dir;  // mounted at / when set
  std::string cors_origin;  // the one origin allowed cross-origin API calls (exact match); empty: CORS off
};

// The API's routes, one line each: "METHOD /api/v1/pattern", and " role" after it when `with_roles` (serve
// --print-routes, --print-route-roles; the role matrix and OpenAPI tests read it).
std::string DescribeRoutes(bool with_roles);

class ListeningServer;  // httplib::Server with a larger listen backlog (http_server.cc)

class HttpServer {
 public:
  HttpServer(App* app, HttpOptions options);
  ~HttpServer();

  // Binds; returns the port, or -1.
  int Bind();
  // Serves until Stop(). Returns false when serving failed.
  bool Listen();
  void Stop();

 private:
  App* app_;
  HttpOptions options_;
  std::unique_ptr<ListeningServer> server_;
};

}  // namespace fieldtune
