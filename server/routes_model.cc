// GET /studies/{id}/model, /optimum, /suggestions, POST /predict, GET /events (server-sent events).
// Optimum and suggestions are first versions answered from the live model (the optimisation issue replaces them):
// the optimum is the best prediction over a grid of the coded region plus the design points; suggestions are the
// pending planned runs in run order, then confirmation runs at that optimum.
#include <cmath>
#include <string>

#include "server/analysis_json.h"
#include "server/json_request.h"
#include "server/routes.h"
#include "server/routes_json.h"

namespace fieldtune {
namespace {

constexpr double kBoundaryTolerance = 1e-6;
constexpr auto kSseKeepAlive = std::chrono::seconds(15);

Outcome LoadSnapshot(Context& ctx, std::shared_ptr<const ModelSnapshot>* out) {
  std::optional<std::int64_t> id = ctx.Id(0);
  *out = id ? ctx.app.models->Get(*id) : nullptr;
  if (!*out) return NotFound("study " + ctx.params[0] + " does not exist");
  return std::nullopt;
}

nlohmann::json PredictionJson(const Study& study, const ResponseModel& m, const std::vector<double>& coded, int mruns,
                              double confidence) {
  const FittedModel& fm = m.analysis->fitted;
  Prediction p = Predict(fm, coded, mruns, confidence);
  nlohmann::json settings = nlohmann::json::object(), coded_json = nlohmann::json::object();
  bool on_boundary = false;
  for (std::size_t j = 0; j < study.factors.size(); ++j) {
    settings[study.factors[j].key] = study.factors[j].ToNatural(coded[j]);
    coded_json[study.factors[j].key] = coded[j];
    on_boundary = on_boundary || std::abs(std::abs(coded[j]) - 1.0) < kBoundaryTolerance;
  }
  return {{"response", m.key},
          {"settings", {{"coded", coded_json}, {"actual", settings}}},
          {"predicted", JsonNumber(p.mean)},
          {"se", JsonNumber(p.se_mean)},
          {"ci", {JsonNumber(p.ci_low), JsonNumber(p.ci_high)}},
          {"pi", {JsonNumber(p.pi_low), JsonNumber(p.pi_high)}},
          {"m", p.m},
          {"leverage", JsonNumber(p.leverage)},
          {"flags",
           {{"on_boundary", on_boundary}, {"outside_design_hull", p.leverage > fm.max_design_leverage + 1e-9}}}};
}

// The best coded point for `m` (maximum unless the goal is minimize) over a grid of the cube and the design points.
std::vector<double> BestPoint(const Study& study, const ResponseModel& m, const std::string& goal) {
  const int k = static_cast<int>(study.factors.size());
  const int levels = k <= 3 ? 21 : k == 4 ? 11 : k <= 6 ? 5 : 3;
  std::vector<std::vector<double>> candidates = m.analysis->fitted.design_points;
  std::vector<int> index(k, 0);
  long total = 1;
  for (int j = 0; j < k; ++j) total *= levels;
  for (long n = 0; n < total; ++n) {
    long rest = n;
    std::vector<double> x(k);
    for (int j = 0; j < k; ++j) {
      x[j] = -1.0 + 2.0 * static_cast<double>(rest % levels) / (levels - 1);
      rest /= levels;
    }
    candidates.push_back(std::move(x));
  }
  double sign = goal == "minimize" ? -1.0 : 1.0;
  std::vector<double> best;
  double best_value = -INFINITY;
  for (const auto& x : candidates) {
    double v = sign * Predict(m.analysis->fitted, x).mean;
    if (v > best_value) {
      best_value = v;
      best = x;
    }
  }
  return best;
}

const ResponseDef* Definition(const Study& study, const std::string& key) {
  for (const ResponseDef& r : study.responses) {
    if (r.key == key) return &r;
  }
  return nullptr;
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
  nlohmann::json optima = nlohmann::json::array(), missing = nlohmann::json::array();
  for (const ResponseModel& m : snapshot->responses) {
    const ResponseDef* def = Definition(*snapshot->study, m.key);
    if (!m.estimable) {
      missing.push_back(m.key);
      continue;
    }
    std::string goal = def ? def->goal : "maximize";
    nlohmann::json o = PredictionJson(*snapshot->study, m, BestPoint(*snapshot->study, m, goal), 1, 0.95);
    o["goal"] = goal == "minimize" ? "minimize" : "maximize";
    optima.push_back(std::move(o));
  }
  return ReplyJson(ctx, 200,
                   {{"study_id", snapshot->study_id},
                    {"version", snapshot->version},
                    {"method", "grid over the coded cube and the design points"},
                    {"model_optima", optima},
                    {"not_estimable", missing}});
}

Outcome HandleSuggestions(Context& ctx) {
  std::shared_ptr<const ModelSnapshot> snapshot;
  if (auto p = LoadSnapshot(ctx, &snapshot)) return p;
  std::int64_t count = 5;
  if (ctx.req.has_param("count")) {
    const std::string v = ctx.req.get_param_value("count");
    bool digits = !v.empty() && v.size() <= 3 && v.find_first_not_of("0123456789") == std::string::npos;
    count = digits ? std::stoll(v) : 0;
    if (count < 1 || count > 100) {
      return Problem{ProblemKind::kInvalidParameter, "count must be an integer from 1 to 100", "", nullptr};
    }
  }
  StatusOr<std::vector<PlannedRun>> runs = ctx.app.store->ListRuns(snapshot->study_id);
  if (!runs.ok()) return ProblemFromStatus(runs.status());
  const Study& study = *snapshot->study;
  nlohmann::json out = nlohmann::json::array();
  for (const PlannedRun& r : *runs) {
    if (static_cast<std::int64_t>(out.size()) >= count) break;
    if (r.status != "pending") continue;
    nlohmann::json s = RunJson(study, r);
    out.push_back({{"reason", "planned"},
                   {"run_id", r.id},
                   {"settings", s["settings"]},
                   {"explanation", "planned run " + std::to_string(r.run_order) + " of the design is not done yet"}});
  }
  if (static_cast<std::int64_t>(out.size()) < count && !snapshot->responses.empty() &&
      snapshot->responses[0].estimable) {
    const ResponseModel& m = snapshot->responses[0];
    const ResponseDef* def = Definition(study, m.key);
    nlohmann::json p = PredictionJson(study, m, BestPoint(study, m, def ? def->goal : "maximize"), 1, 0.95);
    while (static_cast<std::int64_t>(out.size()) < count) {
      out.push_back({{"reason", "confirm"},
                     {"settings", p["settings"]["actual"]},
                     {"predicted", p["predicted"]},
                     {"pi", p["pi"]},
                     {"explanation", "confirmation run at the model's best point for '" + m.key + "'"}});
    }
  }
  return ReplyJson(ctx, 200, {{"study_id", snapshot->study_id}, {"version", snapshot->version}, {"suggestions", out}});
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
    predictions.push_back(PredictionJson(study, rm, coded, static_cast<int>(m), confidence));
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
