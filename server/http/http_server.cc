// cpp-httplib 0.11 setup (see STYLE.md: runtime setters only; the error handler must not overwrite bodies), and
// the connection loop with a per-request receive deadline (httplib's read timeout is per read: a client sending a
// byte a second would hold a pool thread for hours).
#include "server/http/http_server.h"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>

#include "server/http/routes.h"

namespace fieldtune {
namespace {

using Clock = std::chrono::steady_clock;

// API responses are data, never pages: nothing may load from them and nobody may frame them.
constexpr const char* kApiCsp = "default-src 'none'; frame-ancestors 'none'";
// Plotly (the dashboard's charts) positions its layers with inline styles.
constexpr const char* kDashboardCsp = "default-src 'self'; style-src 'self' 'unsafe-inline'; frame-ancestors 'none'";
constexpr const char* kCorsAllowMethods = "GET, POST, PUT, PATCH, DELETE";
constexpr const char* kCorsAllowHeaders = "Authorization, Content-Type, If-Match, If-None-Match, Idempotency-Key";
constexpr const char* kCorsExposeHeaders = "ETag, Location, Retry-After, Idempotent-Replayed";
constexpr int kCorsMaxAgeS = 600;
constexpr int kKeepAlivePollMs = 100;  // how often an idle keep-alive connection checks for shutdown

bool IsApiPath(const std::string& path) { return path.rfind(kApiPrefix, 0) == 0; }

// Whether a (percent-decoded) request path has a ".." segment, a backslash or a NUL.
bool EscapesRoot(const std::string& path) {
  if (path.find('\\') != std::string::npos || path.find('\0') != std::string::npos) return true;
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    if (path.compare(start, end - start, "..") == 0) return true;
    start = end + 1;
  }
  return false;
}

// One connection's socket, read through a buffer, with a deadline for the request being received. A read that
// waits past the per-read timeout or past the deadline fails and marks the stream timed out.
class DeadlineStream : public httplib::Stream {
 public:
  DeadlineStream(int sock, int read_timeout_ms, int write_timeout_ms)
      : sock_(sock), read_timeout_ms_(read_timeout_ms), write_timeout_ms_(write_timeout_ms) {}

  void StartRequest(Clock::time_point deadline) {
    deadline_ = deadline;
    timed_out_ = false;
    written_ = 0;
  }
  bool timed_out() const { return timed_out_; }
  std::size_t written() const { return written_; }
  bool buffered() const { return off_ < len_; }

  bool is_readable() const override {
    if (buffered()) return true;
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline_ - Clock::now()).count();
    if (left <= 0) {
      timed_out_ = true;
      return false;
    }
    int r = Poll(POLLIN, static_cast<int>(std::min<long long>(left, read_timeout_ms_)));
    if (r == 0) timed_out_ = true;
    return r > 0;
  }

  bool is_writable() const override {
    if (Poll(POLLOUT, write_timeout_ms_) <= 0) return false;
    // Alive: nothing to read yet, or something (not the end of the stream) to read.
    if (Poll(POLLIN, 0) == 0) return true;
    char c;
    return ::recv(sock_, &c, 1, MSG_PEEK) > 0;
  }

  ssize_t read(char* ptr, size_t size) override {
    if (!buffered()) {
      if (!is_readable()) return -1;
      ssize_t n;
      do {
        n = ::recv(sock_, buffer_, sizeof buffer_, 0);
      } while (n < 0 && errno == EINTR);
      if (n <= 0) return n;
      off_ = 0;
      len_ = static_cast<std::size_t>(n);
    }
    std::size_t n = std::min(size, len_ - off_);
    std::memcpy(ptr, buffer_ + off_, n);
    off_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    ssize_t n;
    do {
      n = ::send(sock_, ptr, size, MSG_NOSIGNAL);
    } while (n < 0 && errno == EINTR);
    if (n > 0) written_ += static_cast<std::size_t>(n);
    return n;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { Address(true, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { Address(false, ip, port); }
  socket_t socket() const override { return sock_; }

  // Waits up to `ms` for the first byte of the next request; false when none came (or the peer is gone).
  bool WaitForRequest(int ms, const std::atomic<socket_t>& server_socket) const {
    if (buffered()) return true;
    for (int waited = 0; waited <= ms && server_socket != INVALID_SOCKET; waited += kKeepAlivePollMs) {
      int r = Poll(POLLIN, std::min(kKeepAlivePollMs, ms - waited + 1));
      if (r != 0) return r > 0;
    }
    return false;
  }

 private:
  int Poll(short events, int ms) const {
    pollfd p{sock_, events, 0};
    int r;
    do {
      r = ::poll(&p, 1, ms);
    } while (r < 0 && errno == EINTR);
    return r;
  }

  void Address(bool remote, std::string& ip, int& port) const {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    int r = remote ? ::getpeername(sock_, reinterpret_cast<sockaddr*>(&addr), &len)
                   : ::getsockname(sock_, reinterpret_cast<sockaddr*>(&addr), &len);
    if (r != 0) return;
    char host[NI_MAXHOST], service[NI_MAXSERV];
    if (::getnameinfo(reinterpret_cast<sockaddr*>(&addr), len, host, sizeof host, service, sizeof service,
                      NI_NUMERICHOST | NI_NUMERICSERV) == 0) {
      ip = host;
      port = std::atoi(service);
    }
  }

  int sock_;
  int read_timeout_ms_;
  int write_timeout_ms_;
  Clock::time_point deadline_ = Clock::time_point::max();
  mutable bool timed_out_ = false;
  std::size_t written_ = 0;
  char buffer_[4096];
  std::size_t off_ = 0, len_ = 0;
};

// The stream of the request this pool thread is handling (for the error handler, which sees no stream).
thread_local const DeadlineStream* current_stream = nullptr;

Problem TimeoutProblem(int request_timeout_s) {
  return {ProblemKind::kRequestTimeout,
          "the request was not received in time (the whole request within " + std::to_string(request_timeout_s) +
              " s, no pause over the read timeout)",
          "", nullptr};
}

// A problem for a status httplib produced without a handler (413, 400, 404 of a static file, ...).
Problem ProblemForStatus(int status, const httplib::Request& req) {
  switch (status) {
    case 413: return {ProblemKind::kPayloadTooLarge, "the request body is over the server's limit", "", nullptr};
    case 404: return {ProblemKind::kNotFound, "nothing at " + req.path, "", nullptr};
    case 405: return {ProblemKind::kMethodNotAllowed, req.method + " is not allowed here", "", nullptr};
    case 415: return {ProblemKind::kUnsupportedMediaType, "unsupported media type", "", nullptr};
    case 503: return {ProblemKind::kUnavailable, "the server is busy", "", nullptr};
    default:
      if (status >= 500) return {ProblemKind::kInternal, "the server could not complete the request", "", nullptr};
      return {ProblemKind::kInvalidParameter, "the request could not be read", "", nullptr};
  }
}

}  // namespace

// The Debian build fixes CPPHTTPLIB_LISTEN_BACKLOG at 5; listen() again on the bound socket raises it (Linux
// updates the backlog of a listening socket). Connections are served by our loop (httplib's, with a deadline).
class ListeningServer : public httplib::Server {
 public:
  explicit ListeningServer(int request_timeout_s) : request_timeout_s_(request_timeout_s) {}
  bool RaiseBacklog(int backlog) { return ::listen(svr_sock_, backlog) == 0; }

 private:
  // httplib's keep-alive loop (detail::process_server_socket_core) over a DeadlineStream.
  bool process_and_close_socket(socket_t sock) override {
    DeadlineStream stream(sock, static_cast<int>(read_timeout_sec_ * 1000 + read_timeout_usec_ / 1000),
                          static_cast<int>(write_timeout_sec_ * 1000 + write_timeout_usec_ / 1000));
    bool ret = false;
    std::size_t count = keep_alive_max_count_;
    while (svr_sock_ != INVALID_SOCKET && count > 0 &&
           stream.WaitForRequest(static_cast<int>(keep_alive_timeout_sec_ * 1000), svr_sock_)) {
      bool connection_closed = false;
      stream.StartRequest(Clock::now() + std::chrono::seconds(request_timeout_s_));
      current_stream = &stream;
      ret = process_request(stream, count == 1, connection_closed, nullptr);
      current_stream = nullptr;
      if (stream.timed_out()) {
        // Cut before the request line was complete: httplib wrote nothing, so say why here.
        if (stream.written() == 0) WriteTimeout(stream);
        ret = false;
        break;
      }
      if (!ret || connection_closed) break;
      --count;
    }
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return ret;
  }

  void WriteTimeout(DeadlineStream& stream) const {
    std::string body = ProblemBody(TimeoutProblem(request_timeout_s_));
    std::string head = "HTTP/1.1 408 Request Timeout\r\nContent-Type: application/problem+json\r\nContent-Length: " +
                       std::to_string(body.size()) + "\r\nConnection: close\r\nX-Content-Type-Options: nosniff\r\n" +
                       "Content-Security-Policy: " + kApiCsp + "\r\n\r\n";
    std::string all = head + body;
    stream.write(all.data(), all.size());
  }

  int request_timeout_s_;
};

HttpServer::HttpServer(App* app, HttpOptions options)
    : app_(app), options_(std::move(options)), server_(std::make_unique<ListeningServer>(options_.request_timeout_s)) {
  httplib::Server& s = *server_;
  const int threads = options_.threads;
  s.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  s.set_tcp_nodelay(true);
  s.set_keep_alive_max_count(options_.keep_alive_max_count);
  s.set_keep_alive_timeout(options_.keep_alive_timeout_s);
  s.set_read_timeout(options_.read_timeout_s, 0);
  s.set_write_timeout(options_.write_timeout_s, 0);
  s.set_payload_max_length(options_.payload_max_bytes);

  std::string api = std::string(kApiPrefix) + "(/.*)?";
  App* a = app_;
  auto dispatch = [a](const httplib::Request& req, httplib::Response& res) { Dispatch(*a, req, res); };
  s.Get(api, dispatch);
  s.Post(api, dispatch);
  s.Put(api, dispatch);
  s.Patch(api, dispatch);
  s.Delete(api, dispatch);
  // A CORS preflight from the configured origin is answered here; any other OPTIONS is the API's 405.
  const std::string cors_origin = options_.cors_origin;
  s.Options(api, [a, cors_origin](const httplib::Request& req, httplib::Response& res) {
    if (!cors_origin.empty() && req.get_header_value("Origin") == cors_origin &&
        req.has_header("Access-Control-Request-Method")) {
      res.status = 204;
      res.set_header("Access-Control-Allow-Methods", kCorsAllowMethods);
      res.set_header("Access-Control-Allow-Headers", kCorsAllowHeaders);
      res.set_header("Access-Control-Max-Age", std::to_string(kCorsMaxAgeS));
      return;
    }
    Dispatch(*a, req, res);
  });

  // Only fills in bodies httplib left empty (wrapped as HandlerWithResponse so handler bodies stay).
  const int request_timeout_s = options_.request_timeout_s;
  s.set_error_handler(httplib::Server::HandlerWithResponse(
      [a, request_timeout_s](const httplib::Request& req, httplib::Response& res) -> httplib::Server::HandlerResponse {
        if (current_stream && current_stream->timed_out()) {
          res.set_header("Connection", "close");
          if (res.status == 400) {  // httplib's "could not read": the deadline or the read timeout cut it
            WriteProblem(res, TimeoutProblem(request_timeout_s));
            a->metrics->RecordRequest(req.method, "unmatched", 408, 0);
            return httplib::Server::HandlerResponse::Handled;
          }
        }
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        if (!IsApiPath(req.path) && res.status == 404) {
          res.set_content("not found\n", "text/plain");
          return httplib::Server::HandlerResponse::Handled;
        }
        WriteProblem(res, ProblemForStatus(res.status, req));
        if (res.status == 413) a->metrics->RecordRequest(req.method, "unmatched", 413, 0);
        return httplib::Server::HandlerResponse::Handled;
      }));
  // A decoded path with a ".." segment (or a NUL or backslash) is refused before the static mount or the API
  // see it; httplib would not serve it either, but this says why.
  s.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!EscapesRoot(req.path)) return httplib::Server::HandlerResponse::Unhandled;
    res.set_header("Connection", "close");  // any body is left unread
    WriteProblem(res, {ProblemKind::kInvalidParameter,
                       "the path may not contain a '..' segment, a backslash or a NUL byte", "", nullptr});
    return httplib::Server::HandlerResponse::Handled;
  });
  // Nothing of an exception reaches the client (without this, what() would appear in a header).
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    WriteProblem(res, {ProblemKind::kInternal, "the server could not complete the request", "", nullptr});
  });
  // Every response (API, dashboard, errors): no MIME sniffing, no referrer, no framing; CORS for the one origin.
  s.set_post_routing_handler([cors_origin](const httplib::Request& req, httplib::Response& res) {
    bool is_api = IsApiPath(req.path);
    if (!res.has_header("X-Content-Type-Options")) res.set_header("X-Content-Type-Options", "nosniff");
    if (!res.has_header("Content-Security-Policy")) {
      res.set_header("Content-Security-Policy", is_api ? kApiCsp : kDashboardCsp);
    }
    res.set_header("Referrer-Policy", "no-referrer");
    res.set_header("X-Frame-Options", "DENY");
    if (is_api && !cors_origin.empty()) {
      res.set_header("Vary", "Origin");
      if (req.get_header_value("Origin") == cors_origin) {
        res.set_header("Access-Control-Allow-Origin", cors_origin);
        res.set_header("Access-Control-Expose-Headers", kCorsExposeHeaders);
      }
    }
  });
  if (!options_.web_dir.empty()) {
    httplib::Headers headers = {{"X-Content-Type-Options", "nosniff"}, {"Content-Security-Policy", kDashboardCsp}};
    s.set_mount_point("/", options_.web_dir, headers);
    // httplib compresses every text/* or application/javascript file with brotli at quality 11 when the browser
    // accepts br: about 30 s of CPU for the dashboard's 4.8 MB plotly.min.js. application/x-javascript is a
    // JavaScript MIME type (WHATWG) that httplib does not compress, so scripts are sent as they are.
    s.set_file_extension_and_mimetype_mapping("js", "application/x-javascript");
  }
}

HttpServer::~HttpServer() = default;

int HttpServer::Bind() {
  int port = options_.port == 0 ? server_->bind_to_any_port(options_.bind)
                                : (server_->bind_to_port(options_.bind, options_.port) ? options_.port : -1);
  if (port >= 0 && !server_->RaiseBacklog(options_.listen_backlog)) return -1;
  return port;
}

bool HttpServer::Listen() { return server_->listen_after_bind(); }

void HttpServer::Stop() { server_->stop(); }

}  // namespace fieldtune
