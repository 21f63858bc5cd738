// A plain API GET or HEAD (the common case: an HTTP/1.1 request line, well-formed header lines, no percent-escape,
// no body, no Range or Expect field, no Connection field but keep-alive) parsed from its received head and answered
// the way httplib 0.11's process_request and write_response_core would, without their byte-at-a-time reading and
// printf per header. Any other request, and the routes whose answers httplib itself encodes (text it may compress,
// an event stream), are left to httplib. Internal to server/http (names httplib types). Pure functions; thread-safe.
#pragma once

#include <cstddef>
#include <exception>
#include <functional>
#include <string>
#include <string_view>

#include "server/http/http.h"

namespace fieldtune {

// The handlers httplib is given (http_server.cc), for the plain path to call in httplib's order.
struct PlainGetHandlers {
  std::function<void(const httplib::Request&, httplib::Response&)> dispatch;      // the API (pre-routing)
  httplib::Server::HandlerWithResponse on_error;                                  // set_error_handler's
  std::function<void(const httplib::Request&, httplib::Response&, std::exception_ptr)> on_exception;
  std::function<void(const httplib::Request&, httplib::Response&)> post_routing;  // set_post_routing_handler's
  int keep_alive_timeout_s = 5;
  std::size_t keep_alive_max_count = 5;
};

// Fills `req`'s method, target, version, path, params and headers from `head` (the request line through the blank
// line that ends the headers) when the request is plain and for a route the plain path answers; false otherwise,
// with `req` to be discarded. The path and the query must be free of '%' and '+' (httplib would decode them), each
// header line a token, ':', optional blanks and a non-empty value of visible characters without '%' (httplib
// percent-decodes header values too).
bool ParsePlainGet(std::string_view head, httplib::Request* req);

// Dispatches `req` and completes `res` as httplib 0.11 does for a routed request without ranges: status 200 when the
// handler set none, the error handler for a status of 400 or more, Content-Length (of the body or the content
// provider's length, else 0), Connection: close or Keep-Alive, a default Content-Type, Accept-Ranges for HEAD, then
// the post-routing handler.
void AnswerPlainGet(const PlainGetHandlers& handlers, const httplib::Request& req, httplib::Response& res,
                    bool close_connection);

// The response's status line and header lines, then the blank line: httplib's bytes for the same response.
std::string ResponseHead(const httplib::Response& res);

// httplib 0.11's reason phrase for `status` ("Internal Server Error" for one it does not know).
const char* StatusReason(int status);

}  // namespace fieldtune
