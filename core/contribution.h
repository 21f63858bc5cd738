// Contribution rate per factor, the convention of Chinese agricultural engineering:
// K_j = delta_j + 1/2 * sum_i delta_ij + delta_jj, delta = 1 - 1/F for a term with F >= 1, else 0. Pure; thread-safe.
#pragma once

#include <vector>

#include "core/analysis.h"

namespace fieldtune {

// Uses the F of every single-factor term (A), two-factor interaction (AB) and pure quadratic (A^2) found in `anova`
// (rows whose source is a term name of `terms`); terms absent from the model contribute 0. Ranks 1 = largest K.
std::vector<Contribution> ContributionRates(const std::vector<Factor>& factors, const std::vector<Term>& terms,
                                            const std::vector<AnovaRow>& anova);

}  // namespace fieldtune
