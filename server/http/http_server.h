// The HTTP server: cpp-httplib tuned for the API (TCP_NODELAY, a sized pool, keep-alive, timeouts, body limit),
// problem+json for every error it produces itself, an exception handler that reveals nothing, the API under /api/v1
// and the static dashboard at /; security headers on every response and CORS only for a configured origin.
// Connections are accepted and watched by the connection front (server/http/connection_gate.h): a pool worker is taken
// only by a request that has arrived, never by an idle or slow connection; deadlines for the headers, the body rate,
// the whole request and the keep-alive idle time (slow clients are cut with 408); limits on connections.
// Thread-safe: Stop() may be called from any thread while Listen() runs.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "server/http/app.h"

namespace fieldtune {

struct HttpOptions {
  std::string bind = "127.0.0.1";
  int port = 8080;  // 0: any free port
  int threads = 64;  // pool size: each request being handled (and each SSE stream) holds one thread
  std::size_t keep_alive_max_count = 10000;
  int keep_alive_timeout_s = 30;  // a connection with no request started (it costs a descriptor, not a thread)
  int header_timeout_s = 10;      // the request line and headers, from their first byte
  int min_body_rate = 500;        // bytes/s: the body's average rate after its first read_timeout_s
  int read_timeout_s = 5;         // the longest wait for the next bytes of a request
  int request_timeout_s = 60;     // the longest time to receive one whole request (line, headers, body)
  int write_timeout_s = 5;
  int max_connections = 4096;              // open at once (the oldest idle one is closed to make room)
  int max_connections_per_address = 256;   // open at once from one client address (idem, within the address)
  std::size_t payload_max_bytes = 1 << 20;
  int listen_backlog = 1024;  // cpp-httplib 0.11 listens with a backlog of 5: bursts of connects were reset
  std::string web_dir;  // mounted at / when set
  std::string cors_origin;  // the one origin allowed cross-origin API calls (exact match); empty: CORS off
};

// The API's routes, one line each: "METHOD /api/v1/pattern", and " role" after it when `with_roles` (serve
// --print-routes, --print-route-roles; the role matrix and OpenAPI tests read it).
std::string DescribeRoutes(bool with_roles);

class ListeningServer;  // httplib::Server serving one request at a time for the connection front (http_server.cc)
class ConnectionGate;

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
  std::atomic<bool> stopping_{false};
  std::mutex mu_;
  ConnectionGate* gate_ = nullptr;  // guarded by mu_: set while Listen() runs
  bool stop_requested_ = false;     // guarded by mu_
};

}  // namespace fieldtune
