// The plain-text section of `fieldtune analyze --family binomial`: the logit surface's coefficients, analysis of
// deviance, lack of fit, fit statistics, contribution rates, optimum and warnings, and which analysis to read.
// Pure; thread-safe.
#pragma once

#include <string>

#include "core/binomial_glm.h"

namespace fieldtune {

// The section as UTF-8 text, lines ending in '\n'; rates in %, undefined numbers as blank cells.
std::string BinomialTextReport(const BinomialAnalysis& analysis);

}  // namespace fieldtune
