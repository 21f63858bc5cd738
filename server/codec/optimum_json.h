// JSON of the optimum, predictions and suggestions (core/optimize.h, core/fitted_model.h, core/suggest.h), shared by
// the HTTP API and `fieldtune analyze`, so both emit the same fields. Pure functions; thread-safe.
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/desirability.h"
#include "core/factor.h"
#include "core/fitted_model.h"
#include "core/optimize.h"
#include "core/region.h"
#include "core/status.h"
#include "core/suggest.h"

namespace fieldtune {

// A response's physical bounds (ResponseDef min_value/max_value, e.g. 0 and 100 for a success rate in percent).
struct ResponseBounds {
  std::optional<double> min_value, max_value;
};

struct OptimumRequest {
  Region region;
  int m = 1;                 // new runs averaged in the prediction interval
  double confidence = 0.95;  // CI and PI
  // Physical bounds by response name: the quadratic's CI and PI are clipped to them (a least-squares interval is
  // symmetric on the response's own scale and can leave them; the surrogate's recommendation is bounded by
  // construction, core/bounded_interval.h).
  std::map<std::string, ResponseBounds> bounds;
};

// Runs Optimize and encodes its result as {region, model_optima[{response, goal, settings{coded, actual}, predicted,
// se, ci, pi, m, leverage, desirability, flags}], desirability{solutions[{settings, desirability, leverage,
// responses[...], flags}], capped, capped_responses, goals[...]}, starts, failed_starts}. Optimize's status on error.
StatusOr<nlohmann::json> OptimumJson(const std::vector<ResponseGoal>& responses, const OptimumRequest& request);

// {response, settings{coded, actual}, predicted, se, ci, pi, m, leverage, flags{on_boundary, outside_design_hull,
// unvisited_corner}} of `model` at coded settings; on_boundary is a face of the coded cube.
// The CI and PI are clipped to `bounds` ("clipped": true when either was).
nlohmann::json PredictionJson(const std::string& response, const FittedModel& model, const std::vector<double>& coded,
                              int m, double confidence, const ResponseBounds& bounds = {});

// The recommendation (core/suggest.h) for `response` (the response key, or "desirability" for the trials' overall
// desirability): {response, settings{coded, actual}, predicted, se, ci, pi, m, leverage, flags{on_boundary,
// outside_design_hull, unvisited_corner, extrapolated}, rule, trend, explanation}; null when empty. The same object in
// GET /optimum and GET /suggestions.
nlohmann::json RecommendationJson(const std::vector<Factor>& factors, const std::string& response,
                                  const Recommendation& recommendation);

// {shape, radius (sphere only), constraints[{terms{key: coefficient}, op "<=", rhs}]} in coded units.
nlohmann::json RegionJson(const std::vector<Factor>& factors, const Region& region);

// {coded{key: value}, actual{key: value}} in factor order.
nlohmann::json SettingsJson(const std::vector<Factor>& factors, const std::vector<double>& coded);

// One suggestion: {reason, run_order (planned only), settings{coded, actual}, predicted, se, ci, pi,
// expected_improvement, explanation}.
nlohmann::json SuggestionJson(const std::vector<Factor>& factors, const Suggestion& suggestion);

// The rest of a SuggestResult for `response` (as RecommendationJson): {model, quadratic_adequate, adequacy_note,
// recommended (null when none), confirmation (null when none)}.
nlohmann::json SuggestSummaryJson(const std::vector<Factor>& factors, const std::string& response,
                                  const SuggestResult& result);

}  // namespace fieldtune
