// POST/GET /studies/{id}/trials, POST …/trials/{tid}:exclude and :include, PUT …/trials/{tid} (If-Match).
#include <string>

#include "server/base/decimal_text.h"
#include "server/codec/json_request.h"
#include "server/codec/study_json.h"
#include "server/http/routes.h"

namespace fieldtune {
namespace {

constexpr std::size_t kMaxReasonLength = 2000;  // the reason of an exclusion, inclusion or correction

// The study from the live snapshot (no database read), or a 404 problem.
Outcome LoadStudy(Context& ctx, std::shared_ptr<const Study>* out) {
  std::optional<std::int64_t> id = ctx.Id(0);
  std::shared_ptr<const ModelSnapshot> snapshot = id ? ctx.app.models->Get(*id) : nullptr;
  if (!snapshot) return NotFound("study " + ctx.params[0] + " does not exist");
  *out = snapshot->study;
  return std::nullopt;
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
  if (reason.empty()) return Problem{ProblemKind::kInvalidValue, "a reason is required", "/reason", nullptr};
  StatusOr<Trial> trial = ctx.app.store->SetExcluded(study->id, *tid, excluded, reason, ctx.who.name);
  if (!trial.ok()) return ProblemFromStatus(trial.status());
  ctx.res.set_header("ETag", "\"" + std::to_string(trial->version) + "\"");
  return ReplyJson(ctx, 200, WithModelVersion(ctx, TrialJson(*study, *trial), study->id));
}

// If-Match: "3", W/"3" or 3 -> 3.
std::optional<int> ParseIfMatch(std::string value) {
  if (value.rfind("W/", 0) == 0) value = value.substr(2);
  if (value.size() >= 2 && value.front() == '"' && value.back() == '"') value = value.substr(1, value.size() - 2);
  if (value.empty() || value.size() > 9) return std::nullopt;
  int v = 0;
  for (char c : value) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

}  // namespace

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
  if (w.replay) ctx.res.set_header("Idempotent-Replayed", "true");
  ctx.res.set_header("ETag", "\"" + std::to_string(w.trial.version) + "\"");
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
      return Problem{ProblemKind::kInvalidParameter, "after must be a non-negative integer (a cursor)", "", nullptr};
    }
  }
  std::int64_t cursor = 0;
  StatusOr<std::vector<Trial>> trials = ctx.app.store->ListTrials(study->id, after, &cursor);
  if (!trials.ok()) return ProblemFromStatus(trials.status());
  nlohmann::json out = nlohmann::json::array();
  for (const Trial& t : *trials) out.push_back(TrialJson(*study, t));
  return ReplyJson(ctx, 200, {{"study_id", study->id}, {"after", after}, {"cursor", cursor}, {"trials", out}});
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
  std::optional<int> version = ParseIfMatch(ctx.req.get_header_value("If-Match"));
  if (!version) {
    return Problem{ProblemKind::kInvalidParameter, "If-Match must be the trial's version, e.g. \"1\"", "", nullptr};
  }
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  std::string reason;
  if (!body.is_object()) {
    return Problem{ProblemKind::kWrongType, std::string("expected an object, got ") + JsonTypeName(body), "/",
                   nullptr};
  }
  if (body.contains("reason")) {
    if (!body["reason"].is_string()) {
      return Problem{ProblemKind::kWrongType, "'reason' must be a string", "/reason", nullptr};
    }
    reason = body["reason"].get<std::string>();
    body.erase("reason");
  }
  if (reason.size() > kMaxReasonLength) {
    return Problem{ProblemKind::kOutOfRange, "'reason' is longer than " + std::to_string(kMaxReasonLength) + " bytes",
                   "/reason", nullptr};
  }
  if (reason.empty()) return Problem{ProblemKind::kMissingField, "a correction needs a reason", "/reason", nullptr};
  TrialRequest request;
  if (auto p = DecodeTrialRequest(body, *study, "", &request)) return p;
  if (auto p = ResolveTrial(*study, study->runs, "", &request)) return p;
  StatusOr<Trial> trial =
      ctx.app.store->CorrectTrial(study->id, *tid, *version, request.trial.data, reason, ctx.who.name);
  if (!trial.ok()) return ProblemFromStatus(trial.status());
  ctx.res.set_header("ETag", "\"" + std::to_string(trial->version) + "\"");
  return ReplyJson(ctx, 200, WithModelVersion(ctx, TrialJson(*study, *trial), study->id));
}

}  // namespace fieldtune
