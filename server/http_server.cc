// cpp-httplib 0.11 setup (see STYLE.md: runtime setters only; the error handler must not overwrite bodies).
#include "server/http_server.h"

#include <sys/socket.h>

#include <exception>

namespace fieldtune {
namespace {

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
// updates the backlog of a listening socket).
class ListeningServer : public httplib::Server {
 public:
  bool RaiseBacklog(int backlog) { return ::listen(svr_sock_, backlog) == 0; }
};

HttpServer::HttpServer(App* app, HttpOptions options)
    : app_(app), options_(std::move(options)), server_(std::make_unique<ListeningServer>()) {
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
  s.Options(api, dispatch);

  // Only fills in bodies httplib left empty (wrapped as HandlerWithResponse so handler bodies stay).
  s.set_error_handler(httplib::Server::HandlerWithResponse(
      [a](const httplib::Request& req, httplib::Response& res) -> httplib::Server::HandlerResponse {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        if (req.path.rfind(kApiPrefix, 0) != 0 && res.status == 404) {
          res.set_content("not found\n", "text/plain");
          return httplib::Server::HandlerResponse::Handled;
        }
        WriteProblem(res, ProblemForStatus(res.status, req));
        if (res.status == 413) a->metrics->RecordRequest(req.method, "unmatched", 413, 0);
        return httplib::Server::HandlerResponse::Handled;
      }));
  // Nothing of an exception reaches the client (without this, what() would appear in a header).
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    WriteProblem(res, {ProblemKind::kInternal, "the server could not complete the request", "", nullptr});
  });
  if (!options_.web_dir.empty()) {
    httplib::Headers headers = {{"X-Content-Type-Options", "nosniff"},
                                {"Content-Security-Policy",
                                 // Plotly (the dashboard's charts) positions its layers with inline styles.
                                 "default-src 'self'; style-src 'self' 'unsafe-inline'; frame-ancestors 'none'"}};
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
