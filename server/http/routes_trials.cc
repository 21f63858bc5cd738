// POST/GET /studies/{id}/trials, POST …/trials/{tid}:exclude and :include, PUT …/trials/{tid} (If-Match).
#include <algorithm>
#include <string>
#include <vector>

#include "server/base/decimal_text.h"
#include "server/codec/json_request.h"
#include "server/codec/study_json.h"
#include "server/http/paging.h"
#include "server/http/routes.h"

namespace fieldtune {
namespace {

constexpr std::size_t kMaxReasonLength = 2000;  // the reason of an exclusion, inclusion or correction

// A trial's strong ETag, its version in quotes (what If-Match on PUT …/trials/{tid} names). Appended piece by piece:
// GCC 12 reports a false -Wrestrict (its bug 105329) for a literal + std::string inlined into these handlers.
void SetTrialETag(Context& ctx, int version) {
  std::string etag = "\"";
  etag += std::to_string(version);
  etag += '"';
  ctx.res.set_header("ETag", etag);
}

nlohmann::json WithModelVersion(Context& ctx, nlohmann::json body, std::int64_t study_id) {
  if (auto snapshot = ctx.app.models->Get(study_id)) body["model_version"] = snapshot->version;
  return body;
}

Outcome SetExcluded(Context& ctx, bool excluded) {
  std::shared_ptr<const Study> study;
  if (auto p = LoadStudy(ctx, &study)) return p;
  std::optional<std::int64_t> tid = ctx.Id(1);
  if (!tid) return NotFound("trial " + ctx.params[1] + " does not exist");
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  JsonReader r(body, "");
  std::string reason;
  r.String("reason", &reason, true, kMaxReasonLength);
  if (!r.Finish()) return r.problem();
  if (reason.empty()) return Problem{ProblemKind::kInvalidValue, "reason must not be empty", "/reason", nullptr};
  StatusOr<Trial> trial = ctx.app.store->SetExcluded(study->id, *tid, excluded, reason, ctx.who.name);
  if (!trial.ok()) return ProblemFromStatus(trial.status());
  SetTrialETag(ctx, trial->version);
  return ReplyJson(ctx, 200, WithModelVersion(ctx, TrialJson(*study, *trial), study->id));
}

// If-Match (RFC 9110 section 13.1.1): "*" (any current version), or a list of entity tags compared strongly - "3"
// (or a bare 3) names version 3, a weak W/"3" never matches. nullopt when the field is not of that form.
struct IfMatch {
  bool any = false;
  std::vector<int> versions;  // the strong tags' versions
};

std::optional<int> ParseVersion(std::string value) {
  if (value.size() >= 2 && value.front() == '"' && value.back() == '"') value = value.substr(1, value.size() - 2);
  if (value.empty() || value.size() > 9) return std::nullopt;
  int v = 0;
  for (char c : value) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

std::optional<IfMatch> ParseIfMatch(const std::string& field) {
  IfMatch out;
  std::size_t start = 0;
  while (start <= field.size()) {
    std::size_t end = std::min(field.find(',', start), field.size());
    std::size_t first = field.find_first_not_of(" \t", start), last = field.find_last_not_of(" \t", end - 1);
    std::string tag = first < end && last != std::string::npos && last >= first ? field.substr(first, last - first + 1)
                                                                                  : "";
    if (tag == "*") {
      out.any = true;
    } else if (tag.rfind("W/", 0) == 0) {
      if (!ParseVersion(tag.substr(2))) return std::nullopt;  // weak: well-formed, never matches
    } else {
      std::optional<int> v = ParseVersion(tag);
      if (!v) return std::nullopt;
      out.versions.push_back(*v);
    }
    start = end + 1;
  }
  return out;
}

}  // namespace

Outcome LoadStudy(Context& ctx, std::shared_ptr<const Study>* out) {
  std::optional<std::int64_t> id = ctx.Id(0);
  std::shared_ptr<const ModelSnapshot> snapshot = id ? ctx.app.models->Get(*id) : nullptr;
  if (!snapshot) return NotFound("study " + ctx.params[0] + " does not exist");
  *out = snapshot->study;
  return std::nullopt;
}

Outcome HandleAddTrial(Context& ctx) {
  std::shared_ptr<const Study> study;
  if (auto p = LoadStudy(ctx, &study)) return p;
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  TrialRequest request;
  if (auto p = DecodeTrialRequest(body, *study, "", &request)) return p;
  std::string key = ctx.req.get_header_value("Idempotency-Key");
  if (request.trial.client_id.empty()) request.trial.client_id = key.substr(0, 200);
  if (auto p = ResolveTrial(*study, study->runs, "", &request)) return p;
  StatusOr<std::vector<TrialWrite>> written = ctx.app.store->AddTrials(study->id, {request.trial}, ctx.who.name);
  if (!written.ok()) return ProblemFromStatus(written.status());
  const TrialWrite& w = written->front();
  if (w.key_reused) return IdempotencyKeyReused(w.trial.client_id, w.trial.id);
  if (w.replay) ctx.res.set_header("Idempotent-Replayed", "true");
  SetTrialETag(ctx, w.trial.version);
  ctx.res.set_header("Location", std::string(kApiPrefix) + "/studies/" + std::to_string(study->id) + "/trials/" +
                                     std::to_string(w.trial.id));
  return ReplyJson(ctx, w.replay ? 200 : 201, WithModelVersion(ctx, TrialJson(*study, w.trial), study->id));
}

Outcome HandleListTrials(Context& ctx) {
  std::shared_ptr<const Study> study;
  if (auto p = LoadStudy(ctx, &study)) return p;
  std::int64_t after = 0;
  if (ctx.req.has_param("after")) {
    if (!ParseDecimalDigits(ctx.req.get_param_value("after"), 18, &after)) {
      return InvalidParameter("after", "after must be a non-negative integer (a cursor)");
    }
  }
  // Pages (AIP-158) in trial id order of the trials changed after `after`; a token is for that `after` only.
  const std::string scope = "trials/" + std::to_string(study->id) + "/after=" + std::to_string(after);
  PageRequest page;
  if (auto p = ParsePage(ctx, scope, &page)) return p;
  std::int64_t cursor = 0;
  StatusOr<std::vector<Trial>> trials = ctx.app.store->ListTrials(study->id, after, &cursor);
  if (!trials.ok()) return ProblemFromStatus(trials.status());
  std::vector<std::int64_t> ids;
  for (const Trial& t : *trials) ids.push_back(t.id);
  std::size_t first = 0, last = 0;
  std::string next = CutPage(page, scope, ids, &first, &last);
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = first; i < last; ++i) out.push_back(TrialJson(*study, (*trials)[i]));
  return ReplyJson(ctx, 200, {{"study_id", study->id}, {"after", after}, {"cursor", cursor}, {"trials", out},
                              {"next_page_token", next}});
}

Outcome HandleExcludeTrial(Context& ctx) { return SetExcluded(ctx, true); }
Outcome HandleIncludeTrial(Context& ctx) { return SetExcluded(ctx, false); }

Outcome HandleCorrectTrial(Context& ctx) {
  std::shared_ptr<const Study> study;
  if (auto p = LoadStudy(ctx, &study)) return p;
  std::optional<std::int64_t> tid = ctx.Id(1);
  if (!tid) return NotFound("trial " + ctx.params[1] + " does not exist");
  if (!ctx.req.has_header("If-Match")) {
    return Problem{ProblemKind::kPreconditionRequired, "a correction needs If-Match with the trial's version", "",
                   nullptr};
  }
  std::optional<IfMatch> if_match = ParseIfMatch(ctx.req.get_header_value("If-Match"));
  if (!if_match) {
    return Problem{ProblemKind::kInvalidParameter, "If-Match must be the trial's version, e.g. \"1\"", "", nullptr};
  }
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  std::string reason;
  bool has_reason = false;
  if (!body.is_object()) {
    return Problem{ProblemKind::kWrongType, std::string("expected an object, got ") + JsonTypeName(body), "/",
                   nullptr};
  }
  if (body.contains("reason")) {
    if (!body["reason"].is_string()) {
      return Problem{ProblemKind::kWrongType, "'reason' must be a string", "/reason", nullptr};
    }
    reason = body["reason"].get<std::string>();
    has_reason = true;
    body.erase("reason");
  }
  if (reason.size() > kMaxReasonLength) {
    return Problem{ProblemKind::kOutOfRange, "'reason' is longer than " + std::to_string(kMaxReasonLength) + " bytes",
                   "/reason", nullptr};
  }
  // The one rule (the document's info): absent is the body's shape (400), an empty string an invalid value (422).
  if (!has_reason) return Problem{ProblemKind::kMissingField, "a correction needs a reason", "/reason", nullptr};
  if (reason.empty()) return Problem{ProblemKind::kInvalidValue, "reason must not be empty", "/reason", nullptr};
  TrialRequest request;
  if (auto p = DecodeTrialRequest(body, *study, "", &request)) return p;
  if (auto p = ResolveTrial(*study, study->runs, "", &request)) return p;
  // Each listed version is a conditional write of its own (at most one can be current); "*" any current version.
  std::vector<int> versions = if_match->any ? std::vector<int>{kAnyVersion} : if_match->versions;
  StatusOr<Trial> trial = AbortedError("If-Match names no current version of trial " + std::to_string(*tid) +
                                       " (weak tags never match)");
  for (int version : versions) {
    trial = ctx.app.store->CorrectTrial(study->id, *tid, version, request.trial.data, reason, ctx.who.name);
    if (trial.ok() || trial.status().code() != StatusCode::kAborted) break;
  }
  if (!trial.ok()) return ProblemFromStatus(trial.status());
  SetTrialETag(ctx, trial->version);
  return ReplyJson(ctx, 200, WithModelVersion(ctx, TrialJson(*study, *trial), study->id));
}

}  // namespace fieldtune
