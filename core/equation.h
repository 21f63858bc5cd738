// The fitted equation as text, in coded units and expanded into natural (actual) units. Pure; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/analysis.h"

namespace fieldtune {

// `estimates` are the coded coefficients of `terms` (intercept first). The actual-unit polynomial is the exact
// expansion of the coded one under coded = (x - mid) / half-range; its terms are named with factor keys
// ("omega", "omega*theta", "omega^2").
Equation BuildEquation(const std::string& response, const std::vector<Factor>& factors, const std::vector<Term>& terms,
                       const std::vector<double>& estimates);

}  // namespace fieldtune
