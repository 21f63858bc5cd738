// The JSON form of an Analysis, shared by `fieldtune analyze --format json` and the HTTP API. Pure; thread-safe.
#pragma once

#include <nlohmann/json.hpp>

#include "core/analysis.h"

namespace fieldtune {

// One object with the keys response, model, n, factors, terms, coefficients, anova, fit, equation, contribution,
// canonical (null when the model has no full quadratic part), diagnostics, fit_summary, aliased, removed, warnings.
// Keys are snake_case; every non-finite number (NaN, +-Inf: undefined quantities) becomes null.
nlohmann::json AnalysisToJson(const Analysis& analysis);

// `value` as a JSON number, or null when it is NaN or infinite.
nlohmann::json JsonNumber(double value);

}  // namespace fieldtune
