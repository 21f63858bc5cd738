// Plain API GETs and HEADs past httplib's request parsing and response writing (plain_get.h). Each rule below is
// httplib 0.11.4's (Server::process_request, parse_request_line, detail::read_headers, parse_query_text,
// write_response_core, apply_ranges), narrowed to the requests where it has nothing to decode or decide.
#include "server/http/plain_get.h"

#include <array>
#include <string>
#include <utility>

#include "server/http/connection_gate.h"
#include "server/http/routes.h"

namespace fieldtune {
namespace {

// httplib's line buffer: a longer line takes its slower path, so it is left to httplib altogether.
constexpr std::size_t kMaxLine = 2048;

// Character classes, one table lookup per character (the target and every header line are scanned).
enum CharClass : unsigned char {
  kTarget = 1,  // passed through by httplib as it is: printable ASCII but '%' and '+' (it decodes those in a query,
                // '%' in a path too), '#' (a fragment it cuts off) and what a URI never holds unescaped
  kToken = 2,   // an RFC 9110 tchar (a field name)
  kValue = 4,   // a field value character httplib keeps as it is: printable ASCII, space or tab, but '%'
};

struct CharClasses {
  std::array<unsigned char, 256> of{};
  constexpr CharClasses() {
    for (int c = 0x21; c < 0x7f; ++c) {
      const std::string_view not_target = "%+#\"<>\\^`{|}";
      if (not_target.find(static_cast<char>(c)) == std::string_view::npos) of[c] |= kTarget;
      const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
      if (alnum || std::string_view("!#$&'*+-.^_`|~").find(static_cast<char>(c)) != std::string_view::npos) {
        of[c] |= kToken;
      }
      if (c != '%') of[c] |= kValue;
    }
    of[' '] |= kValue;
    of['\t'] |= kValue;
  }
  bool All(std::string_view s, CharClass k) const {
    for (char c : s) {
      if (!(of[static_cast<unsigned char>(c)] & k)) return false;
    }
    return true;
  }
};
constexpr CharClasses kChars;

// API GET routes whose answer httplib itself encodes: text it compresses when the client accepts gzip or br
// (the metrics, the OpenAPI document, the CSV export) and the chunked event stream.
bool HttplibEncodedRoute(std::string_view path) {
  const std::string_view rest = path.substr(std::string_view(kApiPrefix).size());  // path: MatchesApiRoute
  return rest == "/metrics" || rest == "/openapi.yaml" || rest.ends_with("/events") || rest.ends_with("/export.csv");
}

// Fields httplib acts on before the handler (Range, Expect, Connection but "keep-alive", HTTP/1.1's default, which
// browsers send) or that frame a body it would read.
bool FieldNeedsHttplib(std::string_view name, std::string_view value) {
  if (EqualsIgnoringCase(name, "connection")) return !EqualsIgnoringCase(value, "keep-alive");
  for (std::string_view field : {"range", "expect", "content-length", "transfer-encoding"}) {
    if (EqualsIgnoringCase(name, field)) return true;
  }
  return false;
}

// The query as parse_query_text reads it when every pair is "key", "key=" or "key=value" (a pair that repeats
// exactly is kept once, empty pairs are skipped); false for "=value" or "a=b=c", which it reads its own way.
bool ParsePlainQuery(std::string_view query, httplib::Params* params) {
  std::array<std::string_view, 16> seen{};
  std::size_t seen_count = 0;
  std::size_t start = 0;
  while (start <= query.size()) {
    std::size_t end = query.find('&', start);
    if (end == std::string_view::npos) end = query.size();
    const std::string_view pair = query.substr(start, end - start);
    start = end + 1;
    if (pair.empty()) continue;
    const std::size_t eq = pair.find('=');
    if (eq == 0 || (eq != std::string_view::npos && pair.find('=', eq + 1) != std::string_view::npos)) return false;
    bool repeated = false;
    for (std::size_t i = 0; i < seen_count; ++i) repeated = repeated || seen[i] == pair;
    if (repeated) continue;
    if (seen_count == seen.size()) return false;
    seen[seen_count++] = pair;
    if (eq == std::string_view::npos) {
      params->emplace(std::string(pair), std::string());
    } else {
      params->emplace(std::string(pair.substr(0, eq)), std::string(pair.substr(eq + 1)));
    }
  }
  return true;
}

// One header line (without its CRLF) as read_headers keeps it, when it is a token, ':', blanks and a value.
bool ParsePlainHeader(std::string_view line, httplib::Headers* headers) {
  const std::size_t colon = line.find(':');
  if (colon == 0 || colon == std::string_view::npos) return false;
  const std::string_view name = line.substr(0, colon);
  if (!kChars.All(name, kToken)) return false;
  std::size_t first = colon + 1;
  while (first < line.size() && (line[first] == ' ' || line[first] == '\t')) ++first;
  std::size_t last = line.size();
  while (last > first && (line[last - 1] == ' ' || line[last - 1] == '\t')) --last;
  if (first == last) return false;  // httplib skips an empty field
  const std::string_view value = line.substr(first, last - first);
  if (!kChars.All(value, kValue) || FieldNeedsHttplib(name, value)) return false;
  headers->emplace(std::string(name), std::string(value));
  return true;
}

}  // namespace

bool ParsePlainGet(std::string_view head, httplib::Request* req) {
  std::size_t eol = head.find("\r\n");
  if (eol == std::string_view::npos || eol > kMaxLine) return false;
  const std::string_view line = head.substr(0, eol);
  const std::size_t sp1 = line.find(' ');
  const std::size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos) return false;
  const std::string_view method = line.substr(0, sp1), target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  if ((method != "GET" && method != "HEAD") || line.substr(sp2 + 1) != "HTTP/1.1") return false;
  if (!kChars.All(target, kTarget)) return false;
  const std::size_t question = target.find('?');
  const std::string_view path = target.substr(0, question);
  if (!MatchesApiRoute(path) || EscapesRoot(path) || HttplibEncodedRoute(path)) return false;
  if (question != std::string_view::npos) {
    const std::string_view query = target.substr(question + 1);
    if (query.find('?') != std::string_view::npos || !ParsePlainQuery(query, &req->params)) return false;
  }
  std::size_t start = eol + 2;
  for (;;) {
    eol = head.find("\r\n", start);
    if (eol == std::string_view::npos || eol - start > kMaxLine) return false;
    if (eol == start) break;  // the blank line
    // (A CR or LF inside the line is not a kValue or kToken character: ParsePlainHeader refuses it.)
    if (!ParsePlainHeader(head.substr(start, eol - start), &req->headers)) return false;
    start = eol + 2;
  }
  if (start + 2 != head.size()) return false;  // something after the blank line
  req->method = std::string(method);
  req->target = std::string(target);
  req->version = "HTTP/1.1";
  req->path = std::string(path);
  return true;
}

void AnswerPlainGet(const PlainGetHandlers& handlers, const httplib::Request& req, httplib::Response& res,
                    bool close_connection) {
  res.version = "HTTP/1.1";
  try {
    handlers.dispatch(req, res);
  } catch (...) {
    handlers.on_exception(req, res, std::current_exception());
  }
  if (res.status == -1) res.status = 200;
  if (res.status >= 400 && handlers.on_error) handlers.on_error(req, res);
  // apply_ranges without ranges (and no httplib compression: HttplibEncodedRoute).
  if (!res.body.empty()) {
    res.set_header("Content-Length", std::to_string(res.body.size()));
  } else if (res.content_length_ > 0) {
    res.set_header("Content-Length", std::to_string(res.content_length_));
  }
  if (close_connection) {
    res.set_header("Connection", "close");
  } else {
    res.set_header("Keep-Alive", "timeout=" + std::to_string(handlers.keep_alive_timeout_s) +
                                     ", max=" + std::to_string(handlers.keep_alive_max_count));
  }
  if (!res.has_header("Content-Type") && (!res.body.empty() || res.content_length_ > 0 || res.content_provider_)) {
    res.set_header("Content-Type", "text/plain");
  }
  if (!res.has_header("Content-Length") && res.body.empty() && !res.content_length_ && !res.content_provider_) {
    res.set_header("Content-Length", "0");
  }
  if (!res.has_header("Accept-Ranges") && req.method == "HEAD") res.set_header("Accept-Ranges", "bytes");
  if (handlers.post_routing) handlers.post_routing(req, res);
}

std::string ResponseHead(const httplib::Response& res) {
  std::string head = "HTTP/1.1 " + std::to_string(res.status) + " " + StatusReason(res.status) + "\r\n";
  for (const auto& [name, value] : res.headers) {
    head += name;
    head += ": ";
    head += value;
    head += "\r\n";
  }
  head += "\r\n";
  return head;
}

const char* StatusReason(int status) {
  switch (status) {
    case 100: return "Continue";
    case 101: return "Switching Protocol";
    case 102: return "Processing";
    case 103: return "Early Hints";
    case 200: return "OK";
    case 201: return "Created";
    case 202: return "Accepted";
    case 203: return "Non-Authoritative Information";
    case 204: return "No Content";
    case 205: return "Reset Content";
    case 206: return "Partial Content";
    case 207: return "Multi-Status";
    case 208: return "Already Reported";
    case 226: return "IM Used";
    case 300: return "Multiple Choice";
    case 301: return "Moved Permanently";
    case 302: return "Found";
    case 303: return "See Other";
    case 304: return "Not Modified";
    case 305: return "Use Proxy";
    case 306: return "unused";
    case 307: return "Temporary Redirect";
    case 308: return "Permanent Redirect";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 402: return "Payment Required";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 406: return "Not Acceptable";
    case 407: return "Proxy Authentication Required";
    case 408: return "Request Timeout";
    case 409: return "Conflict";
    case 410: return "Gone";
    case 411: return "Length Required";
    case 412: return "Precondition Failed";
    case 413: return "Payload Too Large";
    case 414: return "URI Too Long";
    case 415: return "Unsupported Media Type";
    case 416: return "Range Not Satisfiable";
    case 417: return "Expectation Failed";
    case 418: return "I'm a teapot";
    case 421: return "Misdirected Request";
    case 422: return "Unprocessable Entity";
    case 423: return "Locked";
    case 424: return "Failed Dependency";
    case 425: return "Too Early";
    case 426: return "Upgrade Required";
    case 428: return "Precondition Required";
    case 429: return "Too Many Requests";
    case 431: return "Request Header Fields Too Large";
    case 451: return "Unavailable For Legal Reasons";
    case 501: return "Not Implemented";
    case 502: return "Bad Gateway";
    case 503: return "Service Unavailable";
    case 504: return "Gateway Timeout";
    case 505: return "HTTP Version Not Supported";
    case 506: return "Variant Also Negotiates";
    case 507: return "Insufficient Storage";
    case 508: return "Loop Detected";
    case 510: return "Not Extended";
    case 511: return "Network Authentication Required";
    default: return "Internal Server Error";
  }
}

}  // namespace fieldtune
