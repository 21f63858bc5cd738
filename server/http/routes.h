// The HTTP API under /api/v1: the route table (one line per endpoint, each with its role), the dispatcher that
// matches, authenticates, runs the handler and renders problems, and the helpers handlers share.
// Thread-safe: handlers run concurrently on the server's pool; App members are thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/codec/problem.h"
#include "server/http/app.h"
#include "server/http/http.h"

namespace fieldtune {

inline constexpr const char* kApiPrefix = "/api/v1";
// With the charset parameter cpp-httplib 0.11 does not compress the body: it would use brotli at quality 11 for
// any client that accepts br (milliseconds per model document, seconds for a large one).
inline constexpr const char* kJsonContentType = "application/json; charset=utf-8";


// One request being handled.
struct Context {
  App& app;
  const httplib::Request& req;
  httplib::Response& res;
  Principal who;
  std::vector<std::string> params;  // the {placeholders} of the route, in order

  // The path parameter `i` as a positive id; nullopt when it is not one.
  std::optional<std::int64_t> Id(std::size_t i) const;
};

// A handler writes the response on success, or returns the problem to render.
using Outcome = std::optional<Problem>;
using Handler = Outcome (*)(Context&);

struct Route {
  const char* method;   // "GET", "POST", ...
  const char* pattern;  // after /api/v1, e.g. "/studies/{id}/trials/{tid}:exclude"
  Role role;            // the least role allowed (kAnonymous: public); kRead routes open with --open-reads
  Handler handler;
};

// Every route of the API.
const std::vector<Route>& Routes();

// Handles any request under /api/v1: 404 for an unknown path, 405 (with Allow) for a known path with another
// method, 401 / 403 by role, the handler's problem as problem+json, and metrics for all of them.
void Dispatch(App& app, const httplib::Request& req, httplib::Response& res);

// Writes `problem` as application/problem+json.
void WriteProblem(httplib::Response& res, const Problem& problem);

// Helpers for handlers.
Outcome ReplyJson(Context& ctx, int status, const nlohmann::json& body);
// Parses the JSON body strictly (see json_request.h).
Outcome ReadJsonBody(const Context& ctx, nlohmann::json* out);
Problem NotFound(std::string what);
// Whether an If-None-Match field matches `etag` (RFC 9110 section 13.1.2): "*", or any listed tag by weak
// comparison (W/"x" and "x" are the same tag).
bool IfNoneMatchHits(std::string_view field, std::string_view etag);
// Whether `path` starts with kApiPrefix.
bool IsApiPath(std::string_view path);
// Whether `path` is one the API route (kApiPrefix + "(/.*)?") matches: the prefix alone or followed by '/'.
bool MatchesApiRoute(std::string_view path);
// Whether a (percent-decoded) request path has a ".." segment, a backslash or a NUL.
bool EscapesRoot(std::string_view path);
// Header names the hot paths look up, made once (httplib takes a name as a std::string).
inline const std::string kAuthorizationHeader = "Authorization";
inline const std::string kAcceptEncodingHeader = "Accept-Encoding";
inline const std::string kIfNoneMatchHeader = "If-None-Match";
// The first value of the request's header `name` ("" when absent), without the copy get_header_value makes. Valid
// while the request is.
std::string_view HeaderView(const httplib::Request& req, const std::string& name);
// The study of path parameter 0 from the live snapshot (no database read), or a 404 problem (routes_trials.cc).
Outcome LoadStudy(Context& ctx, std::shared_ptr<const Study>* out);

// Handlers, by resource (routes_<resource>.cc).
Outcome HandleHealth(Context& ctx);
Outcome HandleMetrics(Context& ctx);
Outcome HandleOpenApi(Context& ctx);
Outcome HandleMe(Context& ctx);
Outcome HandleCreateToken(Context& ctx);
Outcome HandleListTokens(Context& ctx);
Outcome HandleCreateStudy(Context& ctx);
Outcome HandlePreviewDesign(Context& ctx);
Outcome HandleListStudies(Context& ctx);
Outcome HandleGetStudy(Context& ctx);
Outcome HandlePatchStudy(Context& ctx);
Outcome HandleListRuns(Context& ctx);
Outcome HandleAddRun(Context& ctx);
Outcome HandleRemoveRun(Context& ctx);
Outcome HandleClaimRun(Context& ctx);
Outcome HandleHeartbeatRun(Context& ctx);
Outcome HandleReleaseRun(Context& ctx);
Outcome HandleAddTrial(Context& ctx);
Outcome HandleListTrials(Context& ctx);
Outcome HandleExcludeTrial(Context& ctx);
Outcome HandleIncludeTrial(Context& ctx);
Outcome HandleCorrectTrial(Context& ctx);
Outcome HandleGetModel(Context& ctx);
Outcome HandleOptimum(Context& ctx);
Outcome HandleSuggestions(Context& ctx);
Outcome HandlePredict(Context& ctx);
Outcome HandleSurface(Context& ctx);
Outcome HandleEvents(Context& ctx);
Outcome HandleExportCsv(Context& ctx);
Outcome HandleImportCsv(Context& ctx);
Outcome HandleCreateBackup(Context& ctx);

}  // namespace fieldtune
