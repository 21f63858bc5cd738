// cpp-httplib 0.11 setup (see STYLE.md: runtime setters only; the error handler must not overwrite bodies), and
// the request loop behind the connection front: httplib's process_request over a stream with the request's
// deadlines (httplib's read timeout is per read: a client sending a byte a second would hold a pool thread for hours).
#include "server/http/http_server.h"

#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>
#include <string_view>

#include "server/http/connection_gate.h"
#include "server/http/plain_get.h"
#include "server/http/raw_response.h"
#include "server/http/routes.h"
#include "server/codec/gzip.h"
#include "server/http/static_files.h"

namespace fieldtune {
namespace {

using Clock = std::chrono::steady_clock;

// Plotly (the dashboard's charts) positions its layers with inline styles.
constexpr const char* kDashboardCsp = "default-src 'self'; style-src 'self' 'unsafe-inline'; frame-ancestors 'none'";
constexpr const char* kCorsAllowMethods = "GET, POST, PUT, PATCH, DELETE";
constexpr const char* kCorsAllowHeaders = "Authorization, Content-Type, If-Match, If-None-Match, Idempotency-Key";
constexpr const char* kCorsExposeHeaders = "ETag, Location, Retry-After, Idempotent-Replayed";
constexpr int kCorsMaxAgeS = 600;
// How long a worker waits for a keep-alive connection's next request before giving the connection back to the front.
constexpr int kNextRequestWaitMs = 10;

constexpr std::size_t kGzipApiMinBytes = 1024;  // smaller answers fit a packet or two as they are

// One request's connection for httplib: first the bytes the front already received (the head, maybe the body),
// then the socket (non-blocking: every wait is a poll). A read fails, and marks the stream timed out, when it would
// wait past the per-read timeout, past the header deadline while the head is incomplete, past the body's minimum rate
// (after an allowance of the read timeout) or past the whole request's deadline.
class DeadlineStream : public httplib::Stream {
 public:
  DeadlineStream(const GateConnection& c, const GateOptions& o, int write_timeout_ms, Metrics* metrics)
      : connection_(c),
        metrics_(metrics),
        sock_(c.fd),
        read_timeout_ms_(o.read_timeout_ms),
        write_timeout_ms_(write_timeout_ms),
        in_(c.received) {
    deadline_ = c.head_started + std::chrono::milliseconds(o.request_timeout_ms);
    if (!c.head_complete) {
      deadline_ = std::min(deadline_, c.head_started + std::chrono::milliseconds(o.header_timeout_ms));
    } else {
      body_start_ = c.head_done + std::chrono::milliseconds(o.read_timeout_ms);
      body_bytes_ = c.received.size() - c.head_bytes;
      min_body_rate_ = o.min_body_rate;
    }
  }
  bool timed_out() const { return timed_out_; }
  std::size_t written() const { return written_; }
  bool buffered() const { return off_ < in_.size(); }
  // What was received and not consumed (the start of a pipelined request), for the front.
  std::string TakeUnread() { return in_.substr(off_); }
  // Marks the first `n` buffered bytes as read (a head the plain path parsed itself).
  void Consume(std::size_t n) { off_ = std::min(in_.size(), off_ + n); }
  // Writes all of `data` (httplib's detail::write_data); false when the connection failed.
  bool WriteAll(const char* data, std::size_t size) {
    while (size > 0) {
      const ssize_t n = write(data, size);
      if (n < 0) return false;
      data += n;
      size -= static_cast<std::size_t>(n);
    }
    return true;
  }

  bool is_readable() const override {
    if (buffered()) return true;
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(Deadline() - Clock::now()).count();
    if (left <= 0) {
      MarkTimedOut();
      return false;
    }
    int r = Poll(POLLIN, static_cast<int>(std::min<long long>(left, read_timeout_ms_)));
    if (r == 0) MarkTimedOut();
    return r > 0;
  }

  bool is_writable() const override {
    if (Poll(POLLOUT, write_timeout_ms_) <= 0) return false;
    // Alive: nothing to read yet, or something (not the end of the stream) to read.
    if (Poll(POLLIN, 0) == 0) return true;
    char c;
    return ::recv(sock_, &c, 1, MSG_PEEK) > 0;
  }

  // httplib reads the request line and headers a byte at a time: those are answered here from the buffer, and
  // everything else (a wait, a recv, a larger read) in ReadMore, kept out of line so this stays a few instructions.
  ssize_t read(char* ptr, size_t size) override {
    if (size == 1 && off_ < in_.size()) {
      *ptr = in_.data()[off_++];
      return 1;
    }
    return ReadMore(ptr, size);
  }

  // httplib writes a response's status line and headers in one call and its body in the next. A head that announces
  // a Content-Length (its body follows at once, whole) is held and goes out with the body in one sendmsg: one
  // segment and one wake-up of the client per response instead of two. Any other head (chunked: an event stream's
  // first chunk may come much later) is written at once; Flush sends a held head no body followed (304, HEAD).
  ssize_t write(const char* ptr, size_t size) override {
    if (!held_.empty()) return SendHeld(ptr, size) ? static_cast<ssize_t>(size) : -1;
    if (written_ == 0 && AnnouncesLength(ptr, size)) {
      held_.assign(ptr, size);
      return static_cast<ssize_t>(size);
    }
    for (;;) {
      if (!is_writable()) return -1;
      ssize_t n = ::send(sock_, ptr, size, MSG_NOSIGNAL);
      if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
      if (n > 0) written_ += static_cast<std::size_t>(n);
      return n;
    }
  }
  // Sends a held head (see write); false when the connection failed.
  bool Flush() { return held_.empty() || SendHeld(nullptr, 0); }

  // As the front recorded them when it accepted the connection (no system call per request).
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = connection_.address;
    port = connection_.port;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = connection_.local_address;
    port = connection_.local_port;
  }
  socket_t socket() const override { return sock_; }

 private:
  static constexpr std::size_t kReadChunk = 4096;

  // read's slow path: waits for and receives more when nothing is buffered, then copies what it can.
  [[gnu::noinline]] ssize_t ReadMore(char* ptr, size_t size) {
    while (!buffered()) {
      if (!is_readable()) return -1;
      in_.resize(kReadChunk);
      off_ = 0;
      ssize_t n = ::recv(sock_, in_.data(), in_.size(), 0);
      if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) n = 0, in_.clear();
      else if (n <= 0) {
        in_.clear();
        return n;
      } else {
        in_.resize(static_cast<std::size_t>(n));
        body_bytes_ += static_cast<std::size_t>(n);
      }
    }
    std::size_t n = std::min(size, in_.size() - off_);
    std::memcpy(ptr, in_.data() + off_, n);
    off_ += n;
    return static_cast<ssize_t>(n);
  }

  std::string held_;  // a response head waiting for its body (write)

  // Marks the stream timed out and counts it, once, before anything about it is written: a client that reads the
  // 408 and then /metrics finds it counted.
  void MarkTimedOut() const {
    if (timed_out_) return;
    timed_out_ = true;
    metrics_->RecordConnection(connection_.head_complete ? ConnectionEvent::kBodyTimeout
                                                         : ConnectionEvent::kHeaderTimeout);
  }

  Clock::time_point Deadline() const {
    if (min_body_rate_ <= 0) return deadline_;
    auto by_rate =
        body_start_ + std::chrono::milliseconds(static_cast<std::int64_t>(body_bytes_) * 1000 / min_body_rate_);
    return std::min(deadline_, by_rate);
  }

  // Whether `data` is a whole response head (a status line, ending with the blank line) with a Content-Length field.
  static bool AnnouncesLength(const char* data, std::size_t size) {
    const std::string_view head(data, size);
    if (head.size() < 9 || head.substr(0, 5) != "HTTP/" || head.substr(head.size() - 4) != "\r\n\r\n") return false;
    return head.find("\r\nContent-Length: ") != std::string_view::npos;
  }

  // Sends the held head, then `size` bytes of body (none: nullptr, 0), and holds nothing after.
  bool SendHeld(const char* body, std::size_t size) {
    const std::string head = std::move(held_);
    held_.clear();
    return SendAll(head.data(), head.size(), body, size);
  }

  // Writes a, then b, whole (one sendmsg of both while both remain), each wait a poll within the write timeout.
  bool SendAll(const char* a, std::size_t a_size, const char* b, std::size_t b_size) {
    while (a_size + b_size > 0) {
      if (!is_writable()) return false;
      iovec parts[2];
      std::size_t count = 0;
      if (a_size > 0) parts[count++] = {const_cast<char*>(a), a_size};
      if (b_size > 0) parts[count++] = {const_cast<char*>(b), b_size};
      msghdr message{};
      message.msg_iov = parts;
      message.msg_iovlen = count;
      const ssize_t n = ::sendmsg(sock_, &message, MSG_NOSIGNAL);
      if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
      if (n <= 0) return false;
      written_ += static_cast<std::size_t>(n);
      std::size_t sent = static_cast<std::size_t>(n);
      const std::size_t from_a = std::min(sent, a_size);
      a += from_a;
      a_size -= from_a;
      sent -= from_a;
      b += sent;
      b_size -= sent;
    }
    return true;
  }

  int Poll(short events, int ms) const {
    pollfd p{sock_, events, 0};
    int r;
    do {
      r = ::poll(&p, 1, ms);
    } while (r < 0 && errno == EINTR);
    return r;
  }

  const GateConnection& connection_;
  Metrics* metrics_;
  int sock_;
  int read_timeout_ms_;
  int write_timeout_ms_;
  Clock::time_point deadline_;     // the whole request's (and the head's, while incomplete)
  Clock::time_point body_start_;   // when the body's minimum rate starts to count
  std::size_t body_bytes_ = 0;     // of the body (and anything after it) received so far
  int min_body_rate_ = 0;          // bytes/s; 0: no rate deadline (the head is still coming)
  mutable bool timed_out_ = false;
  std::size_t written_ = 0;
  std::string in_;
  std::size_t off_ = 0;
};

// The stream of the request this pool thread is handling (for the error handler, which sees no stream).
thread_local const DeadlineStream* current_stream = nullptr;

GateOptions GateOptionsFor(const HttpOptions& o) {
  GateOptions g;
  g.request_timeout_ms = o.request_timeout_s * 1000;
  g.header_timeout_ms = std::min(o.header_timeout_s, o.request_timeout_s) * 1000;
  g.idle_timeout_ms = o.keep_alive_timeout_s * 1000;
  g.read_timeout_ms = o.read_timeout_s * 1000;
  g.min_body_rate = o.min_body_rate;
  g.max_connections = o.max_connections;
  g.max_connections_per_address = o.max_connections_per_address;
  return g;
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

// httplib's request handling, one request at a time for the connection front. The Debian build fixes
// CPPHTTPLIB_LISTEN_BACKLOG at 5; listen() again on the bound socket raises it (Linux updates the backlog of a
// listening socket).
class ListeningServer : public httplib::Server {
 public:
  ListeningServer(GateOptions gate_options, Metrics* metrics) : gate_options_(gate_options), metrics_(metrics) {}
  bool RaiseBacklog(int backlog) { return ::listen(svr_sock_, backlog) == 0; }
  socket_t listen_socket() const { return svr_sock_; }
  void CloseListenSocket() {
    socket_t sock = svr_sock_.exchange(INVALID_SOCKET);
    if (sock != INVALID_SOCKET) ::close(sock);
  }
  const GateOptions& gate_options() const { return gate_options_; }
  // The handlers httplib was given, for the requests ServeRequest answers on the plain path (plain_get.h).
  void set_plain_handlers(PlainGetHandlers handlers) {
    handlers.keep_alive_timeout_s = static_cast<int>(keep_alive_timeout_sec_);
    handlers.keep_alive_max_count = keep_alive_max_count_;
    plain_ = std::move(handlers);
  }

  // On a pool thread: serves the request that has arrived on `c`, and the next ones while each arrives whole within
  // kNextRequestWaitMs of the previous response (a client's next call usually follows at once, and a trip through
  // the front costs two thread wake-ups). Returns whether the connection stays open; then c->received holds the
  // start of its next request, as StartNextRequest left it.
  // It does not wait while other connections' requests are queued for a worker (`queued`).
  bool ServeConnection(GateConnection* c, const std::atomic<bool>& stopping, const std::atomic<int>& queued) {
    for (;;) {
      if (!ServeRequest(c, stopping)) return false;
      StartNextRequest(c, Clock::now());
      if (queued.load(std::memory_order_relaxed) > 0 || !AwaitNextRequest(c)) return true;
    }
  }

 private:
  // Serves the request that has arrived on `c` (what came after it left in c->received). Returns whether the
  // connection stays open for another request.
  bool ServeRequest(GateConnection* c, bool closing) {
    DeadlineStream stream(*c, gate_options_, static_cast<int>(write_timeout_sec_ * 1000 + write_timeout_usec_ / 1000),
                          metrics_);
    closing = closing || c->requests + 1 >= keep_alive_max_count_;
    bool connection_closed = false;
    current_stream = &stream;
    bool ret = false;
    if (!TryServePlainGet(stream, *c, closing, &ret)) ret = process_request(stream, closing, connection_closed, nullptr);
    ret = stream.Flush() && ret;
    current_stream = nullptr;
    ++c->requests;
    if (stream.timed_out()) {
      // Cut before the request line was complete: httplib wrote nothing, so say why here.
      if (stream.written() == 0) {
        std::string reply = RawProblemResponse(RequestTimeoutProblem(gate_options_));
        stream.write(reply.data(), reply.size());
        stream.Flush();
      }
      // (Counted when it timed out: MarkTimedOut. A head still incomplete here was one over the front's longest: the
      // header deadline cut it.)
      return false;
    }
    c->received = stream.TakeUnread();
    return ret && !connection_closed && !closing;
  }

  // Serves the request on `c` on the plain path when it is a plain API GET or HEAD (ParsePlainGet), setting *ok to
  // whether the connection held; false to leave it to httplib.
  bool TryServePlainGet(DeadlineStream& stream, const GateConnection& c, bool closing, bool* ok) {
    if (!plain_.dispatch || !c.head_complete) return false;
    httplib::Request req;
    if (!ParsePlainGet(std::string_view(c.received).substr(0, c.head_bytes), &req)) return false;
    stream.Consume(c.head_bytes);
    metrics_->RecordPlainRequest();
    *ok = ServePlainGet(stream, c, closing, req);
    return true;
  }

  // Answers a request ParsePlainGet read, as process_request would have (AnswerPlainGet), and writes the response:
  // its head, then the body or the content provider's bytes unless it is a HEAD. False when the connection failed.
  // (httplib would also have copied the addresses into REMOTE_ADDR-style pseudo-headers, which nothing here reads.)
  bool ServePlainGet(DeadlineStream& stream, const GateConnection& c, bool closing, httplib::Request& req) {
    req.remote_addr = c.address;
    req.remote_port = c.port;
    req.local_addr = c.local_address;
    req.local_port = c.local_port;
    httplib::Response res;
    AnswerPlainGet(plain_, req, res, closing);
    const std::string head = ResponseHead(res);
    if (!stream.WriteAll(head.data(), head.size())) return false;
    if (req.method == "HEAD") return true;
    if (!res.body.empty()) return stream.WriteAll(res.body.data(), res.body.size());
    if (!res.content_provider_ || res.content_length_ == 0) return true;
    // detail::write_content: the provider is called until it has written content_length_ bytes.
    ProviderWrite w{&stream};
    httplib::DataSink& sink = ThreadSink(&w);
    while (w.offset < res.content_length_) {
      if (!res.content_provider_(w.offset, res.content_length_ - w.offset, sink) || !w.ok) return false;
    }
    return true;
  }

  // A content provider's writes to the stream (ServePlainGet).
  struct ProviderWrite {
    DeadlineStream* stream;
    std::size_t offset = 0;
    bool ok = true;
  };
  // This thread's DataSink, pointed at `w`: made once per thread (a DataSink holds a std::ostream, whose
  // construction would cost more than the rest of a /model answer), its functions capturing one pointer.
  static httplib::DataSink& ThreadSink(ProviderWrite* w) {
    thread_local httplib::DataSink sink;
    thread_local ProviderWrite* current = nullptr;
    current = w;
    if (!sink.write) {
      sink.write = [](const char* data, std::size_t size) {
        ProviderWrite* p = current;
        p->ok = p->ok && p->stream->WriteAll(data, size);
        if (p->ok) p->offset += size;
        return p->ok;
      };
      sink.is_writable = [] { return current->ok && current->stream->is_writable(); };
    }
    return sink;
  }

  // Waits up to kNextRequestWaitMs for the rest of the next request; true when it has arrived (RequestArrived).
  // A client that is slower (or idle) goes back to the front with what it sent so far.
  bool AwaitNextRequest(GateConnection* c) const {
    const Clock::time_point until = Clock::now() + std::chrono::milliseconds(kNextRequestWaitMs);
    char buffer[4096];
    for (;;) {
      Clock::time_point now = Clock::now();
      if (!c->received.empty() && RequestArrived(c, gate_options_, now)) return true;
      auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - now).count();
      if (left <= 0) return false;
      pollfd p{c->fd, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left)) <= 0) return false;
      ssize_t n = ::recv(c->fd, buffer, sizeof buffer, MSG_DONTWAIT);
      if (n <= 0) return false;  // closed, reset or nothing after all: the front sees to it
      bool first = c->received.empty();
      c->received.append(buffer, static_cast<std::size_t>(n));
      if (first) StartNextRequest(c, Clock::now());  // its header deadline runs from its first byte
    }
  }

  bool process_and_close_socket(socket_t sock) override {  // not used: the front owns the accept loop
    ::close(sock);
    return false;
  }

  GateOptions gate_options_;
  Metrics* metrics_;
  PlainGetHandlers plain_;  // none: every request goes through httplib
};

HttpServer::HttpServer(App* app, HttpOptions options)
    : app_(app),
      options_(std::move(options)),
      server_(std::make_unique<ListeningServer>(GateOptionsFor(options_), app_->metrics)) {
  httplib::Server& s = *server_;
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
  const GateOptions gate_options = server_->gate_options();
  const httplib::Server::HandlerWithResponse on_error(
      [a, gate_options](const httplib::Request& req, httplib::Response& res) -> httplib::Server::HandlerResponse {
        if (current_stream && current_stream->timed_out()) {
          res.set_header("Connection", "close");
          if (res.status == 400) {  // httplib's "could not read": the deadline or the read timeout cut it
            WriteProblem(res, RequestTimeoutProblem(gate_options));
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
      });
  s.set_error_handler(on_error);
  // A decoded path with a ".." segment (or a NUL or backslash) is refused before the static mount or the API
  // see it; httplib would not serve it either, but this says why.
  // Dashboard files are answered here (precompressed gzip, immutable hashed names, ETag and 304: static_files.h);
  // what is not a regular file goes on to httplib's mount and the API. An API GET or HEAD (no body to read first) is
  // dispatched here too, as the API route below would: without httplib's regular-expression match of every path and,
  // when the dashboard is served, its stat() of the path under the web folder.
  s.set_pre_routing_handler([a, web_dir = options_.web_dir](const httplib::Request& req, httplib::Response& res) {
    if (!EscapesRoot(req.path)) {
      if (ServeStaticFile(web_dir, req, res)) return httplib::Server::HandlerResponse::Handled;
      if ((req.method == "GET" || req.method == "HEAD") && MatchesApiRoute(req.path)) {
        Dispatch(*a, req, res);
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    }
    res.set_header("Connection", "close");  // any body is left unread
    WriteProblem(res, {ProblemKind::kInvalidParameter,
                       "the path may not contain a '..' segment, a backslash or a NUL byte", "", nullptr});
    return httplib::Server::HandlerResponse::Handled;
  });
  // Nothing of an exception reaches the client (without this, what() would appear in a header).
  auto on_exception = [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    WriteProblem(res, {ProblemKind::kInternal, "the server could not complete the request", "", nullptr});
  };
  s.set_exception_handler(on_exception);
  // Every response (API, dashboard, errors): no MIME sniffing, no referrer, no framing; CORS for the one origin.
  auto post_routing = [cors_origin](const httplib::Request& req, httplib::Response& res) {
    bool is_api = IsApiPath(req.path);
    if (!res.has_header("X-Content-Type-Options")) res.set_header("X-Content-Type-Options", "nosniff");
    if (!res.has_header("Content-Security-Policy")) {
      res.set_header("Content-Security-Policy", is_api ? kApiCsp : kDashboardCsp);
    }
    res.set_header("Referrer-Policy", "no-referrer");
    res.set_header("X-Frame-Options", "DENY");
    // API answers are JSON with a charset, which httplib never compresses (it would pick brotli at quality 11):
    // gzip them here, after httplib set Content-Length for the plain body (it writes the headers after this).
    if (is_api && res.status == 200 && res.body.size() >= kGzipApiMinBytes && !res.has_header("Content-Encoding") &&
        res.get_header_value("Content-Type").find("json") != std::string::npos &&
        AcceptsGzip(req.get_header_value("Accept-Encoding"))) {
      std::string packed = GzipCompress(res.body);
      if (!packed.empty()) {
        res.body = std::move(packed);
        res.headers.erase("Content-Length");
        res.set_header("Content-Length", std::to_string(res.body.size()));
        res.set_header("Content-Encoding", "gzip");
        res.set_header("Vary", "Accept-Encoding");
      }
    }
    if (is_api && !cors_origin.empty()) {
      res.set_header("Vary", "Origin");
      if (req.get_header_value("Origin") == cors_origin) {
        res.set_header("Access-Control-Allow-Origin", cors_origin);
        res.set_header("Access-Control-Expose-Headers", kCorsExposeHeaders);
      }
    }
  };
  s.set_post_routing_handler(post_routing);
  // A plain API GET or HEAD is answered past httplib's parsing and writing, with the same handlers (plain_get.h).
  server_->set_plain_handlers({dispatch, on_error, on_exception, post_routing});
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

bool HttpServer::Listen() {
  if (server_->listen_socket() == INVALID_SOCKET) return false;
  httplib::ThreadPool pool(static_cast<std::size_t>(options_.threads));
  ListeningServer* s = server_.get();
  ConnectionGate* gate = nullptr;
  std::atomic<bool>* stopping = &stopping_;
  std::atomic<int> queued{0};  // requests dispatched that no worker has taken yet
  ConnectionGate front(server_->listen_socket(), server_->gate_options(), app_->metrics,
                       [&pool, &gate, &queued, s, stopping](GateConnection* c) {
                         ConnectionGate* g = gate;
                         std::atomic<int>* q = &queued;
                         q->fetch_add(1, std::memory_order_relaxed);
                         pool.enqueue([g, s, stopping, q, c] {
                           q->fetch_sub(1, std::memory_order_relaxed);
                           g->Return(c, s->ServeConnection(c, *stopping, *q));
                         });
                       });
  gate = &front;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stop_requested_) {
      pool.shutdown();
      return true;
    }
    gate_ = &front;
  }
  bool ok = front.Run();
  pool.shutdown();  // requests in progress finish; their connections close (the front has stopped)
  {
    std::lock_guard<std::mutex> lock(mu_);
    gate_ = nullptr;
  }
  server_->CloseListenSocket();
  return ok;
}

void HttpServer::Stop() {
  stopping_ = true;
  std::lock_guard<std::mutex> lock(mu_);
  stop_requested_ = true;
  if (gate_) gate_->Stop();
}

}  // namespace fieldtune
