// A Design-Expert-style plain-text report of an Analysis (ANOVA, fit statistics, coefficients, equations,
// contribution ranking, canonical analysis, diagnostics, fit summary, warnings). Pure; thread-safe.
#pragma once

#include <string>

#include "core/analysis.h"

namespace fieldtune {

// The report as UTF-8 text, lines ending in '\n'. Factor names come from analysis.fitted.factors (letters only
// when that is empty). Undefined numbers (NaN) print as blank cells; p-values below 0.0001 print as "< 0.0001".
std::string TextReport(const Analysis& analysis);

}  // namespace fieldtune
