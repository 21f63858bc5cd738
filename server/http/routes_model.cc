// GET /studies/{id}/model, /optimum, /suggestions, POST /predict, GET /surface, GET /events (server-sent events).
// Everything is answered from the live model snapshot alone (no SQL): /model from its rendered (and gzip) bodies,
// optimum, suggestions, predictions and surfaces by the core (Optimize, Recommend, Suggest, Predict, SurfaceGrid) on
// its complete analysis and trials, encoded by server/codec/optimum_json (the same fields as `fieldtune analyze`);
// /optimum and /suggestions answers are kept per snapshot and options.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "core/binomial_glm.h"
#include "core/suggest.h"
#include "core/surface_grid.h"
#include "server/base/decimal_text.h"
#include "server/codec/analysis_json.h"
#include "server/codec/binomial_json.h"
#include "server/codec/csv_reader.h"
#include "server/codec/gzip.h"
#include "server/codec/json_numbers.h"
#include "server/codec/json_request.h"
#include "server/codec/optimum_json.h"
#include "server/codec/study_json.h"
#include "server/http/routes.h"
#include "server/live/binomial_surface.h"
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

// A decimal that reads back as exactly `value` (for cache keys).
std::string ExactDecimal(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

Outcome ReplyCachedJson(Context& ctx, const std::string& body) {
  ctx.res.status = 200;
  ctx.res.set_content(body, kJsonContentType);
  return std::nullopt;
}

// Replies 200 with `body` and keeps its text with the snapshot under `key` for the next identical request.
Outcome ReplyAndRemember(Context& ctx, const ModelSnapshot& snapshot, const std::string& key,
                         const nlohmann::json& body) {
  std::string text = CanonicalJsonText(body);
  ReplyCachedJson(ctx, text);
  snapshot.RememberAnswer(key, std::move(text));
  return std::nullopt;
}

// The state of `target`'s suggestions for a request: without ?family= (`family_given` false) GET /suggestions' default
// (DefaultTargetState, which sets *family to the family it used and *fallback_detail to why it fell back), else the
// family asked for (*family; nullopt the Gaussian-process surrogate).
StatusOr<StudyState> RequestedTargetState(const ModelSnapshot& snapshot, const StudySuggestionTarget& target,
                                          bool family_given, std::optional<BinomialFamily>* family,
                                          std::string* fallback_detail = nullptr) {
  if (!family_given) return DefaultTargetState(snapshot, target, family, fallback_detail);
  return *family ? TargetState(snapshot, target, **family) : TargetState(snapshot, target);
}

// GET /optimum's `recommended`: Recommend on the study's suggestion target, the state GET /suggestions builds (null
// when the study has no response or no surrogate can be fitted yet). Without ?family= (`family_given` false) the
// state of GET /suggestions without it (DefaultTargetState: a proportion's logit surface once it can be fitted, else
// the Gaussian surrogate), whatever family the rest of /optimum defaults to, so the two defaults recommend the same.
// With an explicit binomial `family`, its logit surface is the surrogate (as GET /suggestions?family=), and null when
// the target has none (several responses, no fit yet); with an explicit gaussian (nullopt) the Gaussian surrogate.
StatusOr<nlohmann::json> RecommendedJson(const ModelSnapshot& snapshot, double confidence,
                                         std::optional<BinomialFamily> family, bool family_given) {
  StatusOr<StudySuggestionTarget> target = SuggestionTargetOf(*snapshot.study);
  if (!target.ok()) return target.status();
  if (target->responses.empty()) return nlohmann::json(nullptr);
  StatusOr<StudyState> state = RequestedTargetState(snapshot, *target, family_given, &family);
  if (family_given && family && !state.ok() && state.status().code() != StatusCode::kInternal) {
    return nlohmann::json(nullptr);
  }
  if (!state.ok()) return state.status();
  SuggestOptions options;
  options.confidence = confidence;
  StatusOr<Recommendation> recommendation = Recommend(*state, options);
  if (!recommendation.ok()) return recommendation.status();
  return RecommendationJson(snapshot.study->factors, state->response, *recommendation);
}

Problem BadParameter(std::string detail) { return Problem{ProblemKind::kInvalidParameter, std::move(detail), "", nullptr}; }

// ?response= as GET /model takes it: required when the study has several responses.
Outcome FindResponse(Context& ctx, const ModelSnapshot& snapshot, const ResponseModel** out) {
  std::string key = ctx.req.get_param_value("response");
  if (key.empty()) {
    if (snapshot.responses.size() != 1) return BadParameter("this study has several responses: give ?response=KEY");
    key = snapshot.responses[0].key;
  }
  *out = snapshot.Find(key);
  if (!*out) return NotFound("study " + std::to_string(snapshot.study_id) + " has no response '" + key + "'");
  return std::nullopt;
}

std::optional<int> FactorIndex(const std::vector<Factor>& factors, const std::string& key) {
  for (std::size_t i = 0; i < factors.size(); ++i) {
    if (factors[i].key == key) return static_cast<int>(i);
  }
  return std::nullopt;
}

// ?x=KEY&y=KEY (default the first two factors), ?fixed=KEY:coded,... (others at 0), ?n= and ?range= into `options`.
Outcome ParseSurfaceParams(Context& ctx, const std::vector<Factor>& factors, SurfaceGridOptions* options) {
  const int k = static_cast<int>(factors.size());
  if (k < 2) return BadParameter("a surface needs two factors; this study has " + std::to_string(k));
  for (const char* axis : {"x", "y"}) {
    if (!ctx.req.has_param(axis)) continue;
    std::optional<int> index = FactorIndex(factors, ctx.req.get_param_value(axis));
    if (!index) return BadParameter(std::string(axis) + " must be a factor key of the study");
    (axis[0] == 'x' ? options->x : options->y) = *index;
  }
  if (ctx.req.has_param("x") && !ctx.req.has_param("y") && options->x == options->y) options->y = options->x == 0 ? 1 : 0;
  if (options->x == options->y) return BadParameter("x and y must be different factors");
  options->held.assign(k, 0.0);
  const std::string fixed = ctx.req.get_param_value("fixed");
  std::size_t start = 0;
  while (!fixed.empty() && start <= fixed.size()) {
    std::size_t end = std::min(fixed.find(',', start), fixed.size());
    const std::string item = fixed.substr(start, end - start);
    const std::size_t colon = item.find(':');
    std::optional<int> index = colon == std::string::npos ? std::nullopt : FactorIndex(factors, item.substr(0, colon));
    double coded = 0;
    if (!index || !ParseFiniteNumber(item.substr(colon + 1), &coded)) {
      return BadParameter("fixed must be KEY:coded,... with factor keys of the study, not '" + item + "'");
    }
    if (*index == options->x || *index == options->y) {
      return BadParameter("fixed names '" + factors[*index].key + "', a factor on an axis");
    }
    if (std::abs(coded) > 10) return BadParameter("fixed values are coded, from -10 to 10");
    options->held[*index] = coded;
    start = end + 1;
  }
  if (ctx.req.has_param("n")) {
    std::int64_t n = 0;
    if (!ParseDecimalDigits(ctx.req.get_param_value("n"), 3, &n) || n < SurfaceGridOptions::kMinPoints ||
        n > SurfaceGridOptions::kMaxPoints) {
      return BadParameter("n must be an integer from 2 to 101");
    }
    options->points = static_cast<int>(n);
  }
  if (ctx.req.has_param("range")) {
    double range = 0;
    if (!ParseFiniteNumber(ctx.req.get_param_value("range"), &range) || !(range > 0 && range <= 10)) {
      return BadParameter("range must be a coded half-width above 0 and at most 10");
    }
    options->range = range;
  }
  return std::nullopt;
}

// ?family=gaussian (the least-squares, Design-Expert analysis), binomial or quasibinomial (the logit surface of a
// proportion); without it `fallback` (the response's default in this version, server/live/binomial_surface.h
// DefaultFamily).
// nullopt in *family for gaussian; *given whether the parameter was there.
std::optional<Problem> ParseFamily(Context& ctx, std::optional<BinomialFamily> fallback,
                                   std::optional<BinomialFamily>* family, bool* given = nullptr) {
  family->reset();
  if (given != nullptr) *given = ctx.req.has_param("family");
  if (!ctx.req.has_param("family")) {
    *family = fallback;
    return std::nullopt;
  }
  const std::string name = ctx.req.get_param_value("family");
  if (name == "gaussian") return std::nullopt;
  if (name == "binomial") {
    *family = BinomialFamily::kBinomial;
  } else if (name == "quasibinomial") {
    *family = BinomialFamily::kQuasiBinomial;
  } else {
    return BadParameter("family must be gaussian, binomial or quasibinomial");
  }
  return std::nullopt;
}

// The default family of GET /optimum: the quasi-binomial when every response of the study is a proportion in this
// version (declared, or every trial of it counts: DefaultResponseFamily; the binomial answer lists each one's rate
// optimum), else least squares (desirability needs every response's model).
std::optional<BinomialFamily> DefaultOptimumFamily(const ModelSnapshot& snapshot) {
  if (snapshot.study->responses.empty()) return std::nullopt;
  std::optional<BinomialFamily> family;
  for (const ResponseDef& r : snapshot.study->responses) {
    family = DefaultResponseFamily(snapshot, r.key);
    if (!family) return std::nullopt;
  }
  return family;
}

// The headers of a /model body rendered once per version: its ETag; no-cache (a client revalidates, as the next
// trial makes a new version); Vary, as the gzip form has its own ETag. Emplaced rather than set_header'ed: the values
// are ours (an ETag is digits, a response key and a family name: ValidKey), so there is no CR or LF to scan for.
// Then a 304, and true, when If-None-Match names `etag` or the other encoding's ETag (the same content; other_etag()
// is called only then).
template <typename OtherEtag>
bool RenderedNotModified(Context& ctx, const std::string& etag, OtherEtag other_etag) {
  static const std::string kEtag = "ETag", kCacheControl = "Cache-Control", kNoCache = "no-cache", kVary = "Vary";
  ctx.res.headers.emplace(kEtag, etag);
  ctx.res.headers.emplace(kCacheControl, kNoCache);
  ctx.res.headers.emplace(kVary, kAcceptEncodingHeader);
  const std::string_view if_none_match = HeaderView(ctx.req, kIfNoneMatchHeader);
  if (if_none_match.empty()) return false;
  if (!IfNoneMatchHits(if_none_match, etag) && !IfNoneMatchHits(if_none_match, other_etag())) return false;
  ctx.res.status = 304;
  return true;
}

// GET /model?family=binomial|quasibinomial: the response's binomial body of this version (rendered once).
Outcome ReplyBinomialModel(Context& ctx, const ResponseModel& m, BinomialFamily family) {
  const bool gzip = AcceptsGzip(HeaderView(ctx.req, kAcceptEncodingHeader));
  if (RenderedNotModified(ctx, m.BinomialEtag(family, gzip), [&] { return m.BinomialEtag(family, !gzip); })) {
    return std::nullopt;
  }
  if (gzip) ctx.res.set_header("Content-Encoding", "gzip");
  ctx.res.set_content(m.BinomialBody(family, gzip), kJsonContentType);
  return std::nullopt;
}

// GET /optimum?family=binomial|quasibinomial: each proportion response's rate optimum (its maximum, or minimum for
// goal minimize) over the region, with the CI on the logit scale (inside 0..100 %).
// `family_given`: whether ?family= was there (RecommendedJson).
Outcome ReplyBinomialOptimum(Context& ctx, const ModelSnapshot& snapshot, BinomialFamily family, bool family_given,
                             const OptimumRequest& request, const std::string& answer_key) {
  nlohmann::json optima = nlohmann::json::array(), missing = nlohmann::json::array();
  for (const ResponseDef& def : snapshot.study->responses) {
    const ResponseModel* m = snapshot.Find(def.key);
    const BinomialAnalysis* fit = m ? m->Binomial(family) : nullptr;
    if (!fit) {
      missing.push_back(def.key);
      continue;
    }
    OptimizeOptions options;
    options.region = request.region;
    options.confidence = request.confidence;
    StatusOr<RateOptimum> best = OptimizeRate(fit->model, MaximizesRate(def), options);
    if (!best.ok()) return ProblemFromStatus(best.status());
    nlohmann::json j = RateOptimumJson(snapshot.study->factors, *best);
    j["response"] = def.key;
    j["goal"] = MaximizesRate(def) ? "maximize" : "minimize";
    j["confidence"] = request.confidence;
    j["separation"] = fit->separation.detected;
    optima.push_back(std::move(j));
  }
  nlohmann::json body = {{"study_id", snapshot.study_id},
                         {"version", snapshot.version},
                         {"family", BinomialFamilyName(family)},
                         {"region", RegionJson(snapshot.study->factors, request.region)},
                         {"method", "NLopt SLSQP multi-start on the logit of the rate; CI on the logit scale"},
                         {"model_optima", std::move(optima)},
                         {"not_estimable", std::move(missing)}};
  // The recommendation: the suggestions' best setting under the same logit surface (GET /suggestions?family=), or
  // without ?family= GET /suggestions' own default.
  StatusOr<nlohmann::json> recommended = RecommendedJson(snapshot, request.confidence, family, family_given);
  if (!recommended.ok()) return ProblemFromStatus(recommended.status());
  body["recommended"] = std::move(recommended).value();
  return ReplyAndRemember(ctx, snapshot, answer_key, body);
}

nlohmann::json AxisJson(const Factor& f, const std::vector<double>& coded) {
  nlohmann::json actual = nlohmann::json::array();
  for (double c : coded) actual.push_back(f.ToNatural(c));
  return {{"key", f.key}, {"coded", coded}, {"actual", actual}};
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
  bool diagnostics = false;
  if (ctx.req.has_param("include")) {
    const std::string include = ctx.req.get_param_value("include");
    if (include != "diagnostics" && !include.empty()) {
      return Problem{ProblemKind::kInvalidParameter, "include must be diagnostics", "", nullptr};
    }
    diagnostics = include == "diagnostics";
  }
  const ResponseModel* m = snapshot->Find(key);
  if (!m) return NotFound("study " + std::to_string(snapshot->study_id) + " has no response '" + key + "'");
  std::optional<BinomialFamily> family;
  if (auto p = ParseFamily(ctx, m->default_family, &family)) return p;
  if (family) return ReplyBinomialModel(ctx, *m, *family);
  const bool gzip = AcceptsGzip(HeaderView(ctx.req, kAcceptEncodingHeader));
  if (RenderedNotModified(ctx, m->Etag(diagnostics, gzip), [&] { return m->Etag(diagnostics, !gzip); })) {
    return std::nullopt;
  }
  if (gzip) ctx.res.set_header("Content-Encoding", "gzip");
  const std::string* body = gzip ? &m->GzipBody(diagnostics) : &m->Body(diagnostics);
  ctx.res.set_content_provider(
      body->size(), kJsonContentType,
      [snapshot, body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        return sink.write(body->data() + offset, length);
      });
  return std::nullopt;
}

Outcome HandleOptimum(Context& ctx) {
  std::shared_ptr<const ModelSnapshot> snapshot;
  if (auto p = LoadSnapshot(ctx, &snapshot)) return p;
  OptimumRequest request;
  if (auto p = ParseRegion(ctx, *snapshot->study, &request.region)) return p;
  if (auto p = ParseIntervalParams(ctx, &request)) return p;
  std::optional<BinomialFamily> family;
  bool family_given = false;
  if (auto p = ParseFamily(ctx, DefaultOptimumFamily(*snapshot), &family, &family_given)) return p;
  // The default's `recommended` can differ from the explicit family's (RecommendedJson), so its own cache entry.
  const std::string answer_key = "optimum region=" + ctx.req.get_param_value("region") +
                                 " m=" + std::to_string(request.m) + " confidence=" + ExactDecimal(request.confidence) +
                                 (family ? std::string(" family=") + BinomialFamilyName(*family) : std::string()) +
                                 (family_given ? "" : " default");
  if (auto cached = snapshot->Answer(answer_key)) return ReplyCachedJson(ctx, *cached);
  if (family) return ReplyBinomialOptimum(ctx, *snapshot, *family, family_given, request, answer_key);
  std::vector<std::string> missing;
  StatusOr<std::vector<ResponseGoal>> responses = OptimumResponses(*snapshot, &missing);
  if (!responses.ok()) return ProblemFromStatus(responses.status());
  nlohmann::json body = {{"model_optima", nlohmann::json::array()},
                         {"desirability",
                          {{"solutions", nlohmann::json::array()},
                           {"capped", false},
                           {"capped_responses", nlohmann::json::array()},
                           {"goals", nlohmann::json::array()}}}};
  for (const ResponseDef& r : snapshot->study->responses) request.bounds[r.key] = {r.min_value, r.max_value};
  if (!responses->empty()) {
    StatusOr<nlohmann::json> optimum = OptimumJson(*responses, request);
    if (!optimum.ok()) return ProblemFromStatus(optimum.status());
    body = std::move(optimum).value();
  }
  body["study_id"] = snapshot->study_id;
  body["version"] = snapshot->version;
  body["method"] = "NLopt SLSQP multi-start from the design points and a fixed Halton set";
  body["not_estimable"] = missing;
  // The recommendation: the surrogate's best setting (the same object as GET /suggestions' `recommended`).
  StatusOr<nlohmann::json> recommended = RecommendedJson(*snapshot, request.confidence, family, family_given);
  if (!recommended.ok()) return ProblemFromStatus(recommended.status());
  body["recommended"] = std::move(recommended).value();
  return ReplyAndRemember(ctx, *snapshot, answer_key, body);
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
  StatusOr<StudySuggestionTarget> target = SuggestionTargetOf(study);
  if (!target.ok()) return ProblemFromStatus(target.status());
  if (target->responses.empty()) {
    return Problem{ProblemKind::kInvalidParameter, "this study has no response", "", nullptr};
  }
  std::optional<BinomialFamily> family;
  bool family_given = false;
  if (auto p = ParseFamily(ctx, DefaultTargetFamily(*snapshot, *target), &family, &family_given)) return p;
  const std::string answer_key = "suggestions count=" + std::to_string(count) + " family=" +
                                 (family ? BinomialFamilyName(*family) : "gaussian") + (family_given ? "" : " default");
  if (auto cached = snapshot->Answer(answer_key)) return ReplyCachedJson(ctx, *cached);
  // Several responses with goals: Suggest works on the trials' overall desirability; else on the one response. Both
  // from the snapshot: the trials its models were fitted on, never a newer state of them. With a binomial family the
  // response's logit surface of this version is the surrogate; the default (a proportion response) falls back to the
  // Gaussian process while that surface cannot be fitted (too few trials), saying why in family_detail; an explicit
  // family=binomial|quasibinomial is a 409 then (400 for a desirability target).
  std::string family_detail;
  StatusOr<StudyState> state = RequestedTargetState(*snapshot, *target, family_given, &family, &family_detail);
  if (!family_detail.empty()) family_detail += "; the Gaussian-process surrogate drives the suggestions meanwhile";
  if (family && !state.ok() && state.status().code() == StatusCode::kInvalidArgument) {
    return BadParameter(state.status().message());
  }
  if (!state.ok()) return ProblemFromStatus(state.status());  // FailedPrecondition: 409 conflict
  StatusOr<SuggestResult> result = Suggest(*state, static_cast<int>(count));
  if (!result.ok()) return ProblemFromStatus(result.status());
  nlohmann::json out = nlohmann::json::array();
  for (const Suggestion& s : result->suggestions) {
    nlohmann::json j = SuggestionJson(study.factors, s);
    if (s.reason == SuggestionReason::kPlanned) {
      for (const PlannedRun& r : study.runs) {
        if (r.run_order == s.run_order) j["run_id"] = r.id;
      }
    }
    out.push_back(std::move(j));
  }
  nlohmann::json body = SuggestSummaryJson(study.factors, state->response, *result);
  body["study_id"] = snapshot->study_id;
  body["version"] = snapshot->version;
  body["response"] = state->response;
  body["family"] = family ? BinomialFamilyName(*family) : "gaussian";
  if (!family_detail.empty()) body["family_detail"] = family_detail;
  body["responses"] = nlohmann::json::array();
  for (const ResponseDef* r : target->responses) body["responses"].push_back(r->key);
  body["suggestions"] = std::move(out);
  // The confirmation replicates are done: as many trials of runs adopted as "confirm" at the recommendation's setting
  // as Suggest asks for (`fieldtune tune` stops here).
  body["confirm_done"] = result->confirmation.has_value() &&
                         result->confirmation->m >= SuggestOptions{}.confirm_replicates;
  return ReplyAndRemember(ctx, *snapshot, answer_key, body);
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
  r.Finish();
  std::vector<Problem> problems = r.problems();  // the top level's and the settings' problems in one answer
  const Study& study = *snapshot->study;
  std::vector<double> natural;
  if (settings) {
    JsonReader sr(*settings, "/settings");
    for (const Factor& f : study.factors) {
      double x = 0;
      sr.Number(f.key.c_str(), &x, true, -kMaxMagnitude, kMaxMagnitude);
      natural.push_back(x);
    }
    sr.Finish();
    problems.insert(problems.end(), sr.problems().begin(), sr.problems().end());
  }
  if (!problems.empty()) return CombineProblems(problems);
  std::vector<double> coded = ToCoded(study.factors, natural);
  nlohmann::json predictions = nlohmann::json::array(), missing = nlohmann::json::array();
  for (const ResponseModel& rm : snapshot->responses) {
    if (!rm.estimable) {
      missing.push_back(rm.key);
      continue;
    }
    ResponseBounds bounds;
    for (const ResponseDef& def : study.responses) {
      if (def.key == rm.key) bounds = {def.min_value, def.max_value};
    }
    nlohmann::json prediction =
        PredictionJson(rm.key, rm.Full()->fitted, coded, static_cast<int>(m), confidence, bounds);
    // The settings as sent, not recomputed from the coded ones (3.39, not 3.3899999999999997).
    for (std::size_t j = 0; j < study.factors.size(); ++j) {
      prediction["settings"]["actual"][study.factors[j].key] = natural[j];
    }
    predictions.push_back(std::move(prediction));
  }
  return ReplyJson(ctx, 200,
                   {{"study_id", snapshot->study_id},
                    {"version", snapshot->version},
                    {"predictions", predictions},
                    {"not_estimable", missing}});
}

Outcome HandleSurface(Context& ctx) {
  std::shared_ptr<const ModelSnapshot> snapshot;
  if (auto p = LoadSnapshot(ctx, &snapshot)) return p;
  const ResponseModel* m = nullptr;
  if (auto p = FindResponse(ctx, *snapshot, &m)) return p;
  const std::vector<Factor>& factors = snapshot->study->factors;
  SurfaceGridOptions options;
  if (auto p = ParseSurfaceParams(ctx, factors, &options)) return p;
  if (!m->estimable) {
    return Problem{ProblemKind::kConflict, "the model of '" + m->key + "' cannot be fitted yet: " + m->detail, "",
                   nullptr};
  }
  ctx.res.set_header("ETag", m->etag);
  ctx.res.set_header("Cache-Control", "no-cache");
  if (IfNoneMatchHits(ctx.req.get_header_value("If-None-Match"), m->etag)) {
    ctx.res.status = 304;
    return std::nullopt;
  }
  StatusOr<SurfaceGrid> grid = PredictSurfaceGrid(m->Full()->fitted, options);
  if (!grid.ok()) return ProblemFromStatus(grid.status());
  nlohmann::json held = nlohmann::json::object();
  for (std::size_t i = 0; i < factors.size(); ++i) {
    if (static_cast<int>(i) == options.x || static_cast<int>(i) == options.y) continue;
    held[factors[i].key] = {{"coded", options.held[i]}, {"actual", factors[i].ToNatural(options.held[i])}};
  }
  return ReplyJson(ctx, 200,
                   {{"study_id", snapshot->study_id},
                    {"version", snapshot->version},
                    {"response", m->key},
                    {"x", AxisJson(factors[options.x], grid->x_coded)},
                    {"y", AxisJson(factors[options.y], grid->y_coded)},
                    {"held", held},
                    {"z", grid->mean}});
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
          chunk = "id: " + std::to_string(s->version) + "\nevent: model\ndata: " + CanonicalJsonText(data) + "\n\n";
        } else {
          chunk = ": keep-alive\n\n";
        }
        return sink.write(chunk.data(), chunk.size());
      });
  return std::nullopt;
}

}  // namespace fieldtune
