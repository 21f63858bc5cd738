// Optimize / Predict / Suggest results mapped field by field onto snake_case JSON (non-finite numbers become null).
#include "server/codec/optimum_json.h"

#include <algorithm>
#include <cmath>

#include "core/optimize.h"
#include "server/codec/analysis_json.h"

namespace fieldtune {
namespace {

using nlohmann::json;

// Coded distance within which a setting counts as on a cube face or at a design point (as OptimizeOptions).
constexpr double kBoundaryTolerance = 1e-6;
constexpr double kSamePointDistance = 1e-3;

json Interval(double low, double high) { return json::array({JsonNumber(low), JsonNumber(high)}); }

json OptionalNumber(const std::optional<double>& v) { return v ? JsonNumber(*v) : json(nullptr); }

// The prediction fields shared by a prediction, a model optimum and a solution's response.
void AddPrediction(const Prediction& p, json* out) {
  (*out)["predicted"] = JsonNumber(p.mean);
  (*out)["se"] = JsonNumber(p.se_mean);
  (*out)["ci"] = Interval(p.ci_low, p.ci_high);
  (*out)["pi"] = Interval(p.pi_low, p.pi_high);
  (*out)["m"] = p.m;
  (*out)["leverage"] = JsonNumber(p.leverage);
}

json FlagsJson(const SolutionFlags& f) {
  return {{"on_boundary", f.on_boundary},
          {"outside_design_hull", f.outside_design_hull},
          {"unvisited_corner", f.unvisited_corner},
          {"desirability_capped", f.desirability_capped}};
}

json SolutionJson(const std::vector<Factor>& factors, const Solution& s) {
  json responses = json::array();
  for (const SolutionResponse& v : s.responses) {
    json r = {{"response", v.response}};
    AddPrediction(v.prediction, &r);
    r["desirability"] = JsonNumber(v.desirability);
    responses.push_back(std::move(r));
  }
  return {{"settings", SettingsJson(factors, s.coded)},
          {"desirability", JsonNumber(s.desirability)},
          {"leverage", JsonNumber(s.leverage)},
          {"responses", std::move(responses)},
          {"flags", FlagsJson(s.flags)}};
}

json ModelOptimumJson(const std::vector<Factor>& factors, const ModelOptimum& o) {
  json out = {{"response", o.response}, {"goal", GoalName(o.goal)}, {"settings", SettingsJson(factors, o.solution.coded)}};
  for (const SolutionResponse& v : o.solution.responses) {
    if (v.response != o.response) continue;
    AddPrediction(v.prediction, &out);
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

Region SphereThrough(const std::vector<std::vector<double>>& coded_points) {
  Region region;
  region.shape = RegionShape::kSphere;
  double radius = 0;
  for (const auto& p : coded_points) {
    double d2 = 0;
    for (double c : p) d2 += c * c;
    radius = std::max(radius, std::sqrt(d2));
  }
  region.radius = radius > 0 ? radius : 1.0;
  return region;
}

json SettingsJson(const std::vector<Factor>& factors, const std::vector<double>& coded) {
  json c = json::object(), a = json::object();
  for (std::size_t j = 0; j < factors.size() && j < coded.size(); ++j) {
    c[factors[j].key] = JsonNumber(coded[j]);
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
  for (const ModelOptimum& o : result->model_optima) optima.push_back(ModelOptimumJson(factors, o));
  for (const Solution& s : result->solutions) solutions.push_back(SolutionJson(factors, s));
  for (std::size_t i = 0; i < result->goals.size() && i < responses.size(); ++i) {
    resolved.push_back(GoalJson(responses[i].name, result->goals[i]));
  }
  json region = {{"shape", RegionShapeName(request.region.shape)}};
  if (request.region.shape == RegionShape::kSphere) region["radius"] = JsonNumber(request.region.radius);
  region["constraints"] = json::array();
  for (const LinearConstraint& c : request.region.constraints) {
    json terms = json::object();
    for (std::size_t j = 0; j < factors.size() && j < c.a.size(); ++j) {
      if (c.a[j] != 0.0) terms[factors[j].key] = JsonNumber(c.a[j]);
    }
    region["constraints"].push_back({{"terms", std::move(terms)}, {"op", "<="}, {"rhs", JsonNumber(c.b)}});
  }
  return json{{"region", std::move(region)},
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
                    double confidence) {
  const Prediction p = Predict(model, coded, m, confidence);
  json out = {{"response", response}, {"settings", SettingsJson(model.factors, coded)}};
  AddPrediction(p, &out);
  const bool on_boundary = std::any_of(coded.begin(), coded.end(), [](double c) {
    return std::abs(std::abs(c) - 1.0) <= kBoundaryTolerance;
  });
  const bool vertex = !coded.empty() && std::all_of(coded.begin(), coded.end(), [](double c) {
    return std::abs(std::abs(c) - 1.0) <= kBoundaryTolerance;
  });
  const bool visited = std::any_of(model.design_points.begin(), model.design_points.end(), [&](const auto& point) {
    double d2 = 0;
    for (std::size_t j = 0; j < point.size() && j < coded.size(); ++j) d2 += (point[j] - coded[j]) * (point[j] - coded[j]);
    return std::sqrt(d2) < kSamePointDistance;
  });
  const bool outside = p.leverage > model.max_design_leverage + 1e-9;
  out["flags"] = {{"on_boundary", on_boundary},
                  {"outside_design_hull", outside},
                  {"unvisited_corner", outside && vertex && !visited}};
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

json SuggestSummaryJson(const std::vector<Factor>& factors, const SuggestResult& result) {
  json recommended = nullptr, confirmation = nullptr;
  if (!result.recommended_coded.empty()) {
    recommended = {{"settings", SettingsJson(factors, result.recommended_coded)},
                   {"predicted", JsonNumber(result.recommended_predicted)},
                   {"on_boundary", result.recommended_on_boundary}};
  }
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
