// The route table and the dispatcher.
#include "server/http/routes.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <string>

#include "server/codec/json_numbers.h"
#include "server/codec/json_request.h"
#include "server/http/http_server.h"

namespace fieldtune {
namespace {

// At most this many '/'-separated segments in a route's pattern (and so in a path that can match one).
constexpr std::size_t kMaxSegments = 8;
constexpr std::size_t kMaxParams = 4;

// Splits `s` (after the prefix, starting with '/') into its segments without allocating: "" has none, "/" one empty
// segment, "/a/" two ("a" and ""). Returns the count, or kMaxSegments + 1 when there are more.
std::size_t SplitSegments(std::string_view s, std::string_view (&out)[kMaxSegments]) {
  if (s.empty()) return 0;
  std::size_t count = 0, pos = 1;
  for (;;) {
    std::size_t end = s.find('/', pos);
    if (end == std::string_view::npos) end = s.size();
    if (count == kMaxSegments) return kMaxSegments + 1;
    out[count++] = s.substr(pos, end - pos);
    if (end == s.size()) return count;
    pos = end + 1;
  }
}

// One segment of a route's pattern: a literal, or a parameter ("{id}") with an optional literal suffix (":claim").
struct PatternSegment {
  bool parameter = false;
  std::string_view text;  // the literal, or the parameter's suffix
};

// A route with its pattern split once, at the first request (every request tries the routes in order).
struct CompiledRoute {
  const Route* route;
  std::size_t count;
  PatternSegment segments[kMaxSegments];
};

const std::vector<CompiledRoute>& CompiledRoutes() {
  static const std::vector<CompiledRoute> kCompiled = [] {
    std::vector<CompiledRoute> out;
    for (const Route& r : Routes()) {
      CompiledRoute c{&r, 0, {}};
      std::string_view split[kMaxSegments];
      c.count = SplitSegments(r.pattern, split);  // kMaxSegments + 1 (longer): Match never matches it
      for (std::size_t i = 0; i < std::min(c.count, kMaxSegments); ++i) {
        std::size_t open = split[i].find('{');
        c.segments[i] = open == std::string_view::npos
                            ? PatternSegment{false, split[i]}
                            : PatternSegment{true, split[i].substr(split[i].find('}') + 1)};
      }
      out.push_back(c);
    }
    return out;
  }();
  return kCompiled;
}

// Matches a path's `segments` against `route`'s; fills `params` only on a match. A parameter's value is a non-empty
// segment without ':' (so "{id}" never swallows "{id}:claim").
bool Match(const CompiledRoute& route, const std::string_view* segments, std::size_t count,
           std::vector<std::string>* params) {
  if (route.count != count || count > kMaxSegments) return false;
  std::string_view values[kMaxParams];
  std::size_t found = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const PatternSegment& p = route.segments[i];
    std::string_view x = segments[i];
    if (!p.parameter) {
      if (p.text != x) return false;
      continue;
    }
    if (x.size() <= p.text.size() || x.substr(x.size() - p.text.size()) != p.text) return false;
    std::string_view value = x.substr(0, x.size() - p.text.size());
    if (value.find(':') != std::string_view::npos || found == kMaxParams) return false;
    values[found++] = value;
  }
  params->assign(values, values + found);
  return true;
}

}  // namespace

const std::vector<Route>& Routes() {
  static const std::vector<Route> kRoutes = {
      {"GET", "/health", Role::kAnonymous, HandleHealth},
      {"GET", "/metrics", Role::kRead, HandleMetrics},
      {"GET", "/openapi.yaml", Role::kAnonymous, HandleOpenApi},
      {"GET", "/me", Role::kRead, HandleMe},
      {"POST", "/tokens", Role::kAdmin, HandleCreateToken},
      {"GET", "/tokens", Role::kAdmin, HandleListTokens},
      {"POST", "/studies", Role::kAdmin, HandleCreateStudy},
      {"GET", "/studies", Role::kRead, HandleListStudies},
      {"POST", "/designs:preview", Role::kRead, HandlePreviewDesign},  // stores nothing
      {"GET", "/studies/{id}", Role::kRead, HandleGetStudy},
      {"PATCH", "/studies/{id}", Role::kAdmin, HandlePatchStudy},
      {"GET", "/studies/{id}/runs", Role::kRead, HandleListRuns},
      {"POST", "/studies/{id}/runs", Role::kField, HandleAddRun},
      {"DELETE", "/studies/{id}/runs/{rid}", Role::kField, HandleRemoveRun},  // an added run without a trial
      {"POST", "/studies/{id}/runs:claim", Role::kField, HandleClaimRun},
      {"POST", "/studies/{id}/runs/{rid}:heartbeat", Role::kField, HandleHeartbeatRun},
      {"POST", "/studies/{id}/runs/{rid}:release", Role::kField, HandleReleaseRun},
      {"POST", "/studies/{id}/trials", Role::kField, HandleAddTrial},
      {"GET", "/studies/{id}/trials", Role::kRead, HandleListTrials},
      {"POST", "/studies/{id}/trials/{tid}:exclude", Role::kField, HandleExcludeTrial},
      {"POST", "/studies/{id}/trials/{tid}:include", Role::kField, HandleIncludeTrial},
      {"PUT", "/studies/{id}/trials/{tid}", Role::kField, HandleCorrectTrial},
      {"GET", "/studies/{id}/model", Role::kRead, HandleGetModel},
      {"GET", "/studies/{id}/optimum", Role::kRead, HandleOptimum},
      {"GET", "/studies/{id}/suggestions", Role::kRead, HandleSuggestions},
      {"POST", "/studies/{id}/predict", Role::kRead, HandlePredict},
      {"GET", "/studies/{id}/surface", Role::kRead, HandleSurface},
      {"GET", "/studies/{id}/events", Role::kRead, HandleEvents},
      {"GET", "/studies/{id}/export.csv", Role::kRead, HandleExportCsv},
      {"POST", "/studies/{id}/import", Role::kField, HandleImportCsv},
      {"POST", "/admin/backup", Role::kAdmin, HandleCreateBackup},
  };
  return kRoutes;
}

std::optional<std::int64_t> Context::Id(std::size_t i) const {
  if (i >= params.size() || params[i].empty() || params[i].size() > 18) return std::nullopt;
  std::int64_t v = 0;
  for (char c : params[i]) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v > 0 ? std::optional<std::int64_t>(v) : std::nullopt;
}

void WriteProblem(httplib::Response& res, const Problem& problem) {
  res.status = HttpStatus(problem.kind);
  if (problem.kind == ProblemKind::kUnauthorized) res.set_header("WWW-Authenticate", "Bearer realm=\"fieldtune\"");
  if (int seconds = RetryAfterSeconds(problem.kind); seconds > 0) res.set_header("Retry-After", std::to_string(seconds));
  res.set_content(ProblemBody(problem), "application/problem+json");
}

Outcome ReplyJson(Context& ctx, int status, const nlohmann::json& body) {
  ctx.res.status = status;
  ctx.res.set_content(CanonicalJsonText(body), kJsonContentType);
  return std::nullopt;
}

Outcome ReadJsonBody(const Context& ctx, nlohmann::json* out) {
  return ParseJsonBody(ctx.req.get_header_value("Content-Type"), ctx.req.body, out);
}

bool IfNoneMatchHits(std::string_view field, std::string_view etag) {
  auto opaque = [](std::string_view tag) { return tag.starts_with("W/") ? tag.substr(2) : tag; };
  const std::string_view mine = opaque(etag);
  std::size_t start = 0;
  while (start < field.size()) {
    std::size_t end = std::min(field.find(',', start), field.size());
    std::size_t first = field.find_first_not_of(" \t", start);
    std::size_t last = field.find_last_not_of(" \t", end - 1);
    if (first < end && last != std::string_view::npos && last >= first) {
      std::string_view tag = field.substr(first, last - first + 1);
      if (tag == "*" || opaque(tag) == mine) return true;
    }
    start = end + 1;
  }
  return false;
}

bool IsApiPath(std::string_view path) { return path.starts_with(kApiPrefix); }

bool MatchesApiRoute(std::string_view path) {
  const std::size_t n = std::string_view(kApiPrefix).size();
  return IsApiPath(path) && (path.size() == n || path[n] == '/');
}

bool EscapesRoot(std::string_view path) {
  if (path.find('\\') != std::string_view::npos || path.find('\0') != std::string_view::npos) return true;
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t end = path.find('/', start);
    if (end == std::string_view::npos) end = path.size();
    if (path.substr(start, end - start) == "..") return true;
    start = end + 1;
  }
  return false;
}

std::string_view HeaderView(const httplib::Request& req, const std::string& name) {
  auto it = req.headers.find(name);
  return it == req.headers.end() ? std::string_view() : std::string_view(it->second);
}

Problem NotFound(std::string what) { return Problem{ProblemKind::kNotFound, std::move(what), "", nullptr}; }

void Dispatch(App& app, const httplib::Request& req, httplib::Response& res) {
  auto start = std::chrono::steady_clock::now();
  std::string_view path = std::string_view(req.path).substr(std::string_view(kApiPrefix).size());
  const Route* route = nullptr;
  std::string allow;
  std::vector<std::string> params;
  std::string_view segments[kMaxSegments];
  const std::size_t count = SplitSegments(path, segments);
  for (const CompiledRoute& compiled : CompiledRoutes()) {
    const Route& r = *compiled.route;
    std::vector<std::string> p;
    if (!Match(compiled, segments, count, &p)) continue;
    // HEAD is GET without the body (RFC 9110 section 9.3.2): httplib sends the headers only.
    if (req.method == r.method || (req.method == "HEAD" && std::string_view(r.method) == "GET")) {
      route = &r;
      params = std::move(p);
      break;
    }
    allow += (allow.empty() ? "" : ", ") + std::string(r.method);
    if (std::string_view(r.method) == "GET") allow += ", HEAD";
  }
  const std::string_view route_name = route ? route->pattern : "unmatched";
  Outcome problem;
  if (!route && allow.empty()) {
    problem = NotFound("no endpoint " + req.path);
  } else if (!route) {
    res.set_header("Allow", allow);
    problem = Problem{ProblemKind::kMethodNotAllowed, req.method + " is not allowed on " + req.path + "; use " + allow,
                      "", nullptr};
  } else {
    Role needed = route->role;
    std::optional<Principal> who = needed == Role::kAnonymous
                                       ? Principal{}
                                       : app.auth->Authenticate(HeaderView(req, kAuthorizationHeader));
    if (needed == Role::kRead && app.open_reads) needed = Role::kAnonymous;
    int retry_after_s = 0;
    if (!who && app.auth->failures().Blocked(req.remote_addr, start, &retry_after_s)) {
      res.set_header("Retry-After", std::to_string(retry_after_s));
      problem = Problem{ProblemKind::kTooManyRequests,
                        "too many failed authentications from " + req.remote_addr + "; retry in " +
                            std::to_string(retry_after_s) + " s",
                        "", nullptr};
    } else if (!who) {
      app.auth->failures().RecordFailure(req.remote_addr, start);
      problem = Problem{ProblemKind::kUnauthorized, "the bearer token is not valid", "", nullptr};
    } else if (who->role < needed) {
      if (who->role == Role::kAnonymous) {
        problem = Problem{ProblemKind::kUnauthorized,
                          std::string("this endpoint needs a bearer token with role ") + RoleName(needed), "", nullptr};
      } else {
        problem = Problem{ProblemKind::kForbidden,
                          std::string("role ") + RoleName(who->role) + " may not " + req.method + " " + req.path +
                              " (needs " + RoleName(needed) + ")",
                          "", nullptr};
      }
    } else {
      Context ctx{app, req, res, *who, std::move(params)};
      try {
        problem = route->handler(ctx);
      } catch (const std::exception&) {
        problem = Problem{ProblemKind::kInternal, "the server could not complete the request", "", nullptr};
      }
    }
  }
  if (problem) WriteProblem(res, *problem);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  app.metrics->RecordRequest(req.method, route_name, res.status, seconds);
}

std::string DescribeRoutes(bool with_roles) {
  std::string out;
  for (const Route& r : Routes()) {
    out += std::string(r.method) + " " + kApiPrefix + r.pattern;
    if (with_roles) out += std::string(" ") + RoleName(r.role);
    out += "\n";
  }
  return out;
}

}  // namespace fieldtune
