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

// The next '/'-separated segment of `s` from `*pos` (just after a '/'), advancing `*pos` past it; false when there is
// none (so "" has no segments, "/" one empty segment, and "/a/" two: "a" and "").
bool NextSegment(std::string_view s, std::size_t* pos, std::string_view* segment) {
  if (*pos > s.size()) return false;
  std::size_t end = s.find('/', *pos);
  if (end == std::string_view::npos) end = s.size();
  *segment = s.substr(*pos, end - *pos);
  *pos = end + 1;
  return true;
}

// Matches `path` (after the prefix) against `pattern`, segment by segment without allocating (every request tries
// the routes in order); fills `params` only on a match.
bool Match(std::string_view pattern, std::string_view path, std::vector<std::string>* params) {
  constexpr std::size_t kMaxParams = 4;
  std::string_view values[kMaxParams];
  std::size_t count = 0;
  std::size_t pi = 1, xi = 1;
  for (;;) {
    std::string_view p, x;
    bool more_p = NextSegment(pattern, &pi, &p);
    bool more_x = NextSegment(path, &xi, &x);
    if (!more_p || !more_x) {
      if (more_p || more_x) return false;  // a different number of segments
      break;
    }
    std::size_t open = p.find('{');
    if (open == std::string_view::npos) {
      if (p != x) return false;
      continue;
    }
    std::string_view suffix = p.substr(p.find('}') + 1);
    if (x.size() <= suffix.size() || x.substr(x.size() - suffix.size()) != suffix) return false;
    std::string_view value = x.substr(0, x.size() - suffix.size());
    if (value.find(':') != std::string_view::npos || count == kMaxParams) return false;
    values[count++] = value;
  }
  params->assign(values, values + count);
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

bool IfNoneMatchHits(const std::string& field, const std::string& etag) {
  auto opaque = [](std::string tag) { return tag.rfind("W/", 0) == 0 ? tag.substr(2) : tag; };
  const std::string mine = opaque(etag);
  std::size_t start = 0;
  while (start < field.size()) {
    std::size_t end = std::min(field.find(',', start), field.size());
    std::size_t first = field.find_first_not_of(" \t", start);
    std::size_t last = field.find_last_not_of(" \t", end - 1);
    if (first < end && last != std::string::npos && last >= first) {
      std::string tag = field.substr(first, last - first + 1);
      if (tag == "*" || opaque(tag) == mine) return true;
    }
    start = end + 1;
  }
  return false;
}

Problem NotFound(std::string what) { return Problem{ProblemKind::kNotFound, std::move(what), "", nullptr}; }

void Dispatch(App& app, const httplib::Request& req, httplib::Response& res) {
  auto start = std::chrono::steady_clock::now();
  std::string_view path = std::string_view(req.path).substr(std::string_view(kApiPrefix).size());
  const Route* route = nullptr;
  std::string allow;
  std::vector<std::string> params;
  for (const Route& r : Routes()) {
    std::vector<std::string> p;
    if (!Match(r.pattern, path, &p)) continue;
    // HEAD is GET without the body (RFC 9110 section 9.3.2): httplib sends the headers only.
    if (req.method == r.method || (req.method == "HEAD" && std::string_view(r.method) == "GET")) {
      route = &r;
      params = std::move(p);
      break;
    }
    allow += (allow.empty() ? "" : ", ") + std::string(r.method);
    if (std::string_view(r.method) == "GET") allow += ", HEAD";
  }
  std::string route_name = route ? route->pattern : "unmatched";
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
                                       : app.auth->Authenticate(req.get_header_value("Authorization"));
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
