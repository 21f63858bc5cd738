// The JSON form of a BinomialAnalysis (the logit surface of a rate), for `fieldtune analyze --family binomial` and
// the HTTP API. Pure; thread-safe.
#pragma once

#include <nlohmann/json.hpp>

#include "core/binomial_glm.h"

namespace fieldtune {

// One object: response, family, model, n, attempts, successes, terms, aliased, coefficients (logit scale, coded),
// deviance_table (Type III, one row per term), lack_of_fit (null without replicated settings), fit, contribution,
// optimum (null when not searched; rates in %), separation, runs (observed and fitted rates, residuals), warnings,
// and read_me: a sentence on which analysis to read. Non-finite numbers become null.
nlohmann::json BinomialAnalysisToJson(const BinomialAnalysis& analysis);

// The rate's optimum of a study's response (GET /optimum?family=): {settings{coded, actual}, rate, ci_low, ci_high
// (percent, inside 0..100), eta, se_eta, flags{on_boundary, outside_design_hull, unvisited_corner}}.
nlohmann::json RateOptimumJson(const std::vector<Factor>& factors, const RateOptimum& optimum);

// The sentence on which to read, the binomial surface or the least-squares (Design-Expert) table.
std::string BinomialReadMe(const BinomialAnalysis& analysis);

}  // namespace fieldtune
