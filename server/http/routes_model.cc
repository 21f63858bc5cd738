// GET /studies/{id}/model, /optimum, /suggestions, POST /predict, GET /events (server-sent events).
// Optimum, suggestions and predictions are answered from the live model snapshot by the core (Optimize, Suggest,
// Predict) and encoded by server/optimum_json (the same fields as `fieldtune analyze`).
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "core/suggest.h"
#include "server/base/decimal_text.h"
#include "server/codec/analysis_json.h"
#include "server/codec/csv_reader.h"
#include "server/codec/json_request.h"
#include "server/codec/optimum_json.h"
#include "server/codec/study_json.h"
#include "server/http/routes.h"
#include "server/live/study_state.h"

namespace fieldtune {
namespace {

constexpr auto kSseKeepAlive = std::chrono::seconds(15);

Outcome LoadSnapshot(Context& ctx, std::shared_ptr<const ModelSnapshot>* out) {
  std::optional<std::int64_t> id = ctx.Id(0);
  *out = id ? ctx.app.models->Get(*id) : nullptr;
  if (!*out) return NotFound("study " + ctx.params[0] + " does not exist");
  return std::nullopt;
}

constexpr std::int64_t kMaxM = 1000;  // as POST /predict
constexpr double kMinConfidence = 0.5, kMaxConfidence = 0.999;

// The region searched: the study's own (shape and constraints), or ?region=cube|sphere with the study's constraints.
// The sphere's radius is the largest coded distance of a planned run from the centre (the CCD's alpha; sqrt(2) for a
// Box-Behnken design).
std::optional<Problem> ParseRegion(Context& ctx, const Study& study, Region* region) {
  if (!ctx.req.has_param("region")) {
    *region = StudyRegion(study);
    return std::nullopt;
  }
  StatusOr<RegionShape> shape = ParseRegionShape(ctx.req.get_param_value("region"));
  if (!shape.ok()) return Problem{ProblemKind::kInvalidParameter, "region must be cube or sphere", "", nullptr};
  *region = StudyRegion(study, *shape);
  return std::nullopt;
}

// ?m= (new runs averaged in the prediction interval, 1..1000) and ?confidence= (0.5..0.999), as POST /predict takes.
std::optional<Problem> ParseIntervalParams(Context& ctx, OptimumRequest* request) {
  if (ctx.req.has_param("m")) {
    std::int64_t m = 0;
    if (!ParseDecimalDigits(ctx.req.get_param_value("m"), 4, &m) || m < 1 || m > kMaxM) {
      return Problem{ProblemKind::kInvalidParameter, "m must be an integer from 1 to 1000", "", nullptr};
    }
    request->m = static_cast<int>(m);
  }
  if (ctx.req.has_param("confidence")) {
    double c = 0;
    if (!ParseFiniteNumber(ctx.req.get_param_value("confidence"), &c) || c < kMinConfidence || c > kMaxConfidence) {
      return Problem{ProblemKind::kInvalidParameter, "confidence must be a number from 0.5 to 0.999", "", nullptr};
    }
    request->confidence = c;
  }
  return std::nullopt;
}

}  // namespace

Outcome HandleGetModel(Context& ctx) {
  std::shared_ptr<const ModelSnapshot> snapshot;
  if (auto p = LoadSnapshot(ctx, &snapshot)) return p;
  std::string key = ctx.req.get_param_value("response");
  if (key.empty()) {
    if (snapshot->responses.size() != 1) {
      return Problem{ProblemKind::kInvalidParameter, "this study has several responses: give ?response=KEY", "",
                     nullptr};
    }
    key = snapshot->responses[0].key;
  }
  const ResponseModel* m = snapshot->Find(key);
  if (!m) return NotFound("study " + std::to_string(snapshot->study_id) + " has no response '" + key + "'");
  ctx.res.set_header("ETag", m->etag);
  ctx.res.set_header("Cache-Control", "no-cache");
  if (ctx.req.get_header_value("If-None-Match") == m->etag) {
    ctx.res.status = 304;
    return std::nullopt;
  }
  ctx.res.set_content(m->Body(), kJsonContentType);
  return std::nullopt;
}

Outcome HandleOptimum(Context& ctx) {
  std::shared_ptr<const ModelSnapshot> snapshot;
  if (auto p = LoadSnapshot(ctx, &snapshot)) return p;
  OptimumRequest request;
  if (auto p = ParseRegion(ctx, *snapshot->study, &request.region)) return p;
  if (auto p = ParseIntervalParams(ctx, &request)) return p;
  std::vector<std::string> missing;
  StatusOr<std::vector<ResponseGoal>> responses = OptimumResponses(*snapshot, &missing);
  if (!responses.ok()) return ProblemFromStatus(responses.status());
  nlohmann::json body = {{"model_optima", nlohmann::json::array()},
                         {"desirability",
                          {{"solutions", nlohmann::json::array()},
                           {"capped", false},
                           {"capped_responses", nlohmann::json::array()},
                           {"goals", nlohmann::json::array()}}}};
  if (!responses->empty()) {
    StatusOr<nlohmann::json> optimum = OptimumJson(*responses, request);
    if (!optimum.ok()) return ProblemFromStatus(optimum.status());
    body = std::move(optimum).value();
  }
  body["study_id"] = snapshot->study_id;
  body["version"] = snapshot->version;
  body["method"] = "NLopt SLSQP multi-start from the design points and a fixed Halton set";
  body["not_estimable"] = missing;
  return ReplyJson(ctx, 200, body);
}

Outcome HandleSuggestions(Context& ctx) {
  std::shared_ptr<const ModelSnapshot> snapshot;
  if (auto p = LoadSnapshot(ctx, &snapshot)) return p;
  std::int64_t count = 5;
  if (ctx.req.has_param("count")) {
    if (!ParseDecimalDigits(ctx.req.get_param_value("count"), 3, &count)) count = 0;
    if (count < 1 || count > 100) {
      return Problem{ProblemKind::kInvalidParameter, "count must be an integer from 1 to 100", "", nullptr};
    }
  }
  const Study& study = *snapshot->study;
  const ResponseDef* response = SuggestResponse(study);
  if (!response) return Problem{ProblemKind::kInvalidParameter, "this study has no response", "", nullptr};
  StatusOr<std::vector<PlannedRun>> runs = ctx.app.store->ListRuns(snapshot->study_id);
  if (!runs.ok()) return ProblemFromStatus(runs.status());
  std::int64_t cursor = 0;
  StatusOr<std::vector<Trial>> trials = ctx.app.store->ListTrials(snapshot->study_id, 0, &cursor);
  if (!trials.ok()) return ProblemFromStatus(trials.status());
  // Several responses with goals: Suggest works on the trials' overall desirability; else on the one response.
  const std::vector<const ResponseDef*> goals = GoalResponses(study);
  StatusOr<StudyState> state = goals.size() >= 2 ? DesirabilitySuggestState(*snapshot, goals, *runs, *trials)
                                                 : StatusOr<StudyState>(SuggestState(*snapshot, *response, *runs, *trials));
  if (!state.ok()) return ProblemFromStatus(state.status());
  StatusOr<SuggestResult> result = Suggest(*state, static_cast<int>(count));
  if (!result.ok()) return ProblemFromStatus(result.status());
  nlohmann::json out = nlohmann::json::array();
  for (const Suggestion& s : result->suggestions) {
    nlohmann::json j = SuggestionJson(study.factors, s);
    if (s.reason == SuggestionReason::kPlanned) {
      for (const PlannedRun& r : *runs) {
        if (r.run_order == s.run_order) j["run_id"] = r.id;
      }
    }
    out.push_back(std::move(j));
  }
  nlohmann::json body = SuggestSummaryJson(study.factors, *result);
  body["study_id"] = snapshot->study_id;
  body["version"] = snapshot->version;
  body["response"] = state->response;
  body["responses"] = nlohmann::json::array();
  if (goals.size() >= 2) {
    for (const ResponseDef* g : goals) body["responses"].push_back(g->key);
  } else {
    body["responses"].push_back(response->key);
  }
  body["suggestions"] = std::move(out);
  return ReplyJson(ctx, 200, body);
}

Outcome HandlePredict(Context& ctx) {
  std::shared_ptr<const ModelSnapshot> snapshot;
  if (auto p = LoadSnapshot(ctx, &snapshot)) return p;
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  JsonReader r(body, "");
  const nlohmann::json* settings = r.Object("settings", true);
  std::int64_t m = 1;
  double confidence = 0.95;
  r.Integer("m", &m, false, 1, 1000);
  r.Number("confidence", &confidence, false, 0.5, 0.999);
  if (!r.Finish()) return r.problem();
  const Study& study = *snapshot->study;
  JsonReader sr(*settings, "/settings");
  std::vector<double> natural;
  for (const Factor& f : study.factors) {
    double x = 0;
    sr.Number(f.key.c_str(), &x, true, -1e15, 1e15);
    natural.push_back(x);
  }
  if (!sr.Finish()) return sr.problem();
  std::vector<double> coded = ToCoded(study.factors, natural);
  nlohmann::json predictions = nlohmann::json::array(), missing = nlohmann::json::array();
  for (const ResponseModel& rm : snapshot->responses) {
    if (!rm.estimable) {
      missing.push_back(rm.key);
      continue;
    }
    predictions.push_back(PredictionJson(rm.key, rm.analysis->fitted, coded, static_cast<int>(m), confidence));
  }
  return ReplyJson(ctx, 200,
                   {{"study_id", snapshot->study_id},
                    {"version", snapshot->version},
                    {"predictions", predictions},
                    {"not_estimable", missing}});
}

Outcome HandleEvents(Context& ctx) {
  std::shared_ptr<const ModelSnapshot> snapshot;
  if (auto p = LoadSnapshot(ctx, &snapshot)) return p;
  ModelCache* models = ctx.app.models;
  const std::int64_t study_id = snapshot->study_id;
  ctx.res.set_header("Cache-Control", "no-cache");
  ctx.res.set_header("X-Accel-Buffering", "no");
  // -1: the current version is sent first, then one event per new version.
  auto last = std::make_shared<std::int64_t>(-1);
  ctx.res.set_chunked_content_provider(
      "text/event-stream", [models, study_id, last](std::size_t, httplib::DataSink& sink) {
        std::shared_ptr<const ModelSnapshot> s =
            *last < 0 ? models->Get(study_id) : models->WaitNewer(study_id, *last, kSseKeepAlive);
        if (models->stopped()) {
          sink.done();
          return false;
        }
        std::string chunk;
        if (s) {
          *last = s->version;
          nlohmann::json data = {{"study_id", study_id}, {"version", s->version}, {"active_trials", s->active_trials}};
          chunk = "id: " + std::to_string(s->version) + "\nevent: model\ndata: " + data.dump() + "\n\n";
        } else {
          chunk = ": keep-alive\n\n";
        }
        return sink.write(chunk.data(), chunk.size());
      });
  return std::nullopt;
}

}  // namespace fieldtune
