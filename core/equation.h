// The fitted equation as text, in coded units and expanded into natural (actual) units. Pure; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/analysis.h"

namespace fieldtune {

// `estimates` are the coded coefficients of `terms` (intercept first). The actual-unit polynomial is the exact
// expansion of the coded one under coded = (x - mid) / half-range; its terms are named with factor keys
// ("omega", "omega*theta", "omega^2"). actual_terms and actual_coefficients are parallel: "Intercept" first, then
// the monomials of `terms` in model order, then any lower-order monomial a non-hierarchical model creates.
// Coded text: "success = +40.80 +6.63*A -3.13*B ... +9.25*AB ... +7.98*A^2" (>= 2 decimals, >= 3 significant digits,
// ties away from zero); actual text uses 6 significant digits.
Equation BuildEquation(const std::string& response, const std::vector<Factor>& factors, const std::vector<Term>& terms,
                       const std::vector<double>& estimates);

}  // namespace fieldtune
