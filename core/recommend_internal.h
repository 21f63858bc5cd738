// Private to core/suggest.cc and core/recommend.cc: the study's surrogate, estimates at a setting (inside the physical
// bounds, with flags) and the recommendation from a fitted surrogate. Thread-safe (pure functions).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/suggest.h"
#include "core/suggest_search.h"
#include "core/surrogate.h"

namespace fieldtune::suggest_internal {

// InvalidArgument for bad factors, region, options, settings of the wrong size, non-finite values or negative
// attempts (what Suggest and Recommend both check).
Status ValidateStudy(const StudyState& state, const SuggestOptions& options);

// The study's surrogate with `trend` (its name in *trend_name), or the first of linear and mean the trials can
// estimate when they cannot estimate `trend`; nullopt when none can.
std::optional<Surrogate> FitStudySurrogate(const StudyState& state, const SuggestOptions& options,
                                           const std::vector<Term>& trend, std::string* trend_name);

// The trend Recommend uses: the analysis' terms when it has no aliased terms, else the full quadratic.
std::vector<Term> StudyTrend(const StudyState& state);

// Everything a suggestion or the recommendation reports about coded setting `x` under `surrogate`: mean, SE, CI and
// PI (for the mean of m runs) inside the physical bounds, leverage, flags. `explanation`, `rule`, `trend` and
// `hyperparameters` are left for the caller.
Recommendation EstimateAt(const Surrogate& surrogate, const StudyState& state, const Point& x, int m);

// The recommendation under `surrogate`: the maximum of sign * posterior mean over the region (sign -1 to minimise).
Recommendation RecommendFrom(const Surrogate& surrogate, const StudyState& state, const SuggestOptions& options,
                             const std::string& trend_name);

// "omega 3.39, theta 140, lM 40".
std::string SettingText(const std::vector<Factor>& factors, const Point& actual);

}  // namespace fieldtune::suggest_internal
