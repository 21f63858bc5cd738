// Optimize / Predict / Suggest results mapped field by field onto snake_case JSON (non-finite numbers become null).
#include "server/codec/optimum_json.h"

#include <algorithm>
#include <cmath>

#include "core/optimize.h"
#include "core/point_class.h"
#include "server/codec/analysis_json.h"
#include "server/codec/json_numbers.h"

namespace fieldtune {
namespace {

using nlohmann::json;

json Interval(double low, double high) { return json::array({JsonNumber(low), JsonNumber(high)}); }

json OptionalNumber(const std::optional<double>& v) { return v ? JsonNumber(*v) : json(nullptr); }

double Clip(double v, const ResponseBounds& b, bool* clipped) {
  if (b.min_value && v < *b.min_value) {
    *clipped = true;
    return *b.min_value;
  }
  if (b.max_value && v > *b.max_value) {
    *clipped = true;
    return *b.max_value;
  }
  return v;
}

// The prediction fields shared by a prediction, a model optimum and a solution's response; the CI and PI clipped to
// the response's physical bounds.
void AddPrediction(const Prediction& p, const ResponseBounds& bounds, json* out) {
  bool clipped = false;
  (*out)["predicted"] = JsonNumber(p.mean);
  (*out)["se"] = JsonNumber(p.se_mean);
  (*out)["ci"] = Interval(Clip(p.ci_low, bounds, &clipped), Clip(p.ci_high, bounds, &clipped));
  (*out)["pi"] = Interval(Clip(p.pi_low, bounds, &clipped), Clip(p.pi_high, bounds, &clipped));
  (*out)["clipped"] = clipped;
  (*out)["m"] = p.m;
  (*out)["leverage"] = JsonNumber(p.leverage);
}

const ResponseBounds& BoundsOf(const OptimumRequest& request, const std::string& response) {
  static const ResponseBounds kNone;
  auto it = request.bounds.find(response);
  return it == request.bounds.end() ? kNone : it->second;
}

json FlagsJson(const SolutionFlags& f) {
  return {{"on_boundary", f.on_boundary},
          {"outside_design_hull", f.outside_design_hull},
          {"unvisited_corner", f.unvisited_corner},
          {"desirability_capped", f.desirability_capped}};
}

json SolutionJson(const std::vector<Factor>& factors, const Solution& s, const OptimumRequest& request) {
  json responses = json::array();
  for (const SolutionResponse& v : s.responses) {
    json r = {{"response", v.response}};
    AddPrediction(v.prediction, BoundsOf(request, v.response), &r);
    r["desirability"] = JsonNumber(v.desirability);
    responses.push_back(std::move(r));
  }
  return {{"settings", SettingsJson(factors, s.coded)},
          {"desirability", JsonNumber(s.desirability)},
          {"leverage", JsonNumber(s.leverage)},
          {"responses", std::move(responses)},
          {"flags", FlagsJson(s.flags)}};
}

json ModelOptimumJson(const std::vector<Factor>& factors, const ModelOptimum& o, const OptimumRequest& request) {
  json out = {{"response", o.response}, {"goal", GoalName(o.goal)}, {"settings", SettingsJson(factors, o.solution.coded)}};
  for (const SolutionResponse& v : o.solution.responses) {
    if (v.response != o.response) continue;
    AddPrediction(v.prediction, BoundsOf(request, o.response), &out);
    out["desirability"] = JsonNumber(v.desirability);
  }
  out["flags"] = FlagsJson(o.solution.flags);
  return out;
}

json GoalJson(const std::string& response, const DesirabilitySpec& g) {
  return {{"response", response},        {"goal", GoalName(g.goal)},
          {"lower", OptionalNumber(g.lower)}, {"upper", OptionalNumber(g.upper)},
          {"target", OptionalNumber(g.target)}, {"weight", JsonNumber(g.weight)},
          {"weight_upper", JsonNumber(g.weight_upper)}, {"importance", g.importance}};
}

}  // namespace

json RegionJson(const std::vector<Factor>& factors, const Region& r) {
  json region = {{"shape", RegionShapeName(r.shape)}};
  if (r.shape == RegionShape::kSphere) region["radius"] = JsonNumber(r.radius);
  region["constraints"] = json::array();
  for (const LinearConstraint& c : r.constraints) {
    json terms = json::object();
    for (std::size_t j = 0; j < factors.size() && j < c.a.size(); ++j) {
      if (c.a[j] != 0.0) terms[factors[j].key] = JsonNumber(c.a[j]);
    }
    region["constraints"].push_back({{"terms", std::move(terms)}, {"op", "<="}, {"rhs", JsonNumber(c.b)}});
  }
  return region;
}

json SettingsJson(const std::vector<Factor>& factors, const std::vector<double>& coded) {
  json c = json::object(), a = json::object();
  for (std::size_t j = 0; j < factors.size() && j < coded.size(); ++j) {
    c[factors[j].key] = CodedNumber(coded[j]);
    a[factors[j].key] = JsonNumber(factors[j].ToNatural(coded[j]));
  }
  return {{"coded", std::move(c)}, {"actual", std::move(a)}};
}

StatusOr<json> OptimumJson(const std::vector<ResponseGoal>& responses, const OptimumRequest& request) {
  OptimizeOptions options;
  options.region = request.region;
  options.m = request.m;
  options.confidence = request.confidence;
  StatusOr<OptimizationResult> result = Optimize(responses, options);
  if (!result.ok()) return result.status();
  const std::vector<Factor>& factors = responses.front().model.factors;
  json optima = json::array(), solutions = json::array(), resolved = json::array();
  for (const ModelOptimum& o : result->model_optima) optima.push_back(ModelOptimumJson(factors, o, request));
  for (const Solution& s : result->solutions) solutions.push_back(SolutionJson(factors, s, request));
  for (std::size_t i = 0; i < result->goals.size() && i < responses.size(); ++i) {
    resolved.push_back(GoalJson(responses[i].name, result->goals[i]));
  }
  return json{{"region", RegionJson(factors, request.region)},
              {"model_optima", std::move(optima)},
              {"desirability",
               {{"solutions", std::move(solutions)},
                {"capped", result->capped},
                {"capped_responses", result->capped_responses},
                {"goals", std::move(resolved)}}},
              {"starts", result->starts},
              {"failed_starts", result->failed_starts}};
}

json PredictionJson(const std::string& response, const FittedModel& model, const std::vector<double>& coded, int m,
                    double confidence, const ResponseBounds& bounds) {
  const Prediction p = Predict(model, coded, m, confidence);
  json out = {{"response", response}, {"settings", SettingsJson(model.factors, coded)}};
  AddPrediction(p, bounds, &out);
  // The same classification as the optimum's and the recommendation's flags (core/point_class.h), on the cube.
  const PointFlags f =
      PointClassifier(Region{}, model.factors, model.design_points, model.max_design_leverage).Classify(coded, p.leverage);
  out["flags"] = {{"on_boundary", f.on_boundary},
                  {"outside_design_hull", f.outside_design_hull},
                  {"unvisited_corner", f.unvisited_corner},
                  {"extrapolated", f.extrapolated}};
  return out;
}

json SuggestionJson(const std::vector<Factor>& factors, const Suggestion& s) {
  json out = {{"reason", SuggestionReasonName(s.reason)}};
  if (s.reason == SuggestionReason::kPlanned) out["run_order"] = s.run_order;
  out["settings"] = SettingsJson(factors, s.coded);
  out["predicted"] = JsonNumber(s.predicted);
  out["se"] = JsonNumber(s.se);
  out["ci"] = Interval(s.ci_low, s.ci_high);
  out["pi"] = Interval(s.pi_low, s.pi_high);
  out["expected_improvement"] = JsonNumber(s.expected_improvement);
  out["explanation"] = s.explanation;
  return out;
}

json RecommendationJson(const std::vector<Factor>& factors, const std::string& response, const Recommendation& r) {
  if (r.empty()) return nullptr;
  return {{"response", response},
          {"settings", SettingsJson(factors, r.coded)},
          {"predicted", JsonNumber(r.predicted)},
          {"se", JsonNumber(r.se)},
          {"ci", Interval(r.ci_low, r.ci_high)},
          {"pi", Interval(r.pi_low, r.pi_high)},
          {"m", r.m},
          {"leverage", JsonNumber(r.leverage)},
          {"flags",
           {{"on_boundary", r.flags.on_boundary},
            {"outside_design_hull", r.flags.outside_design_hull},
            {"unvisited_corner", r.flags.unvisited_corner},
            {"extrapolated", r.flags.extrapolated}}},
          {"rule", r.rule},
          {"trend", r.trend},
          {"explanation", r.explanation}};
}

json SuggestSummaryJson(const std::vector<Factor>& factors, const std::string& response, const SuggestResult& result) {
  json recommended = RecommendationJson(factors, response, result.recommendation), confirmation = nullptr;
  if (result.confirmation) {
    const ConfirmationReport& c = *result.confirmation;
    confirmation = {{"m", c.m},
                    {"mean", JsonNumber(c.mean)},
                    {"predicted", JsonNumber(c.predicted)},
                    {"pi", Interval(c.pi_low, c.pi_high)},
                    {"inside", c.inside}};
  }
  return {{"model", SuggestModelName(result.model)},
          {"quadratic_adequate", result.quadratic_adequate},
          {"adequacy_note", result.adequacy_note},
          {"recommended", std::move(recommended)},
          {"confirmation", std::move(confirmation)}};
}

}  // namespace fieldtune
