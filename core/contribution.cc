// Contribution rates K_j from the F values of each factor's linear, interaction and quadratic terms.
#include "core/contribution.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace fieldtune {
namespace {

// delta = 1 - 1/F for F >= 1, else 0 (an F that is missing or not a number contributes nothing).
double Delta(double f) { return (std::isfinite(f) && f >= 1.0) ? 1.0 - 1.0 / f : 0.0; }

double FOf(const std::vector<AnovaRow>& anova, const std::string& source) {
  for (const AnovaRow& row : anova) {
    if (row.source == source) return row.f;
  }
  return 0.0;
}

}  // namespace

std::vector<Contribution> ContributionRates(const std::vector<Factor>& factors, const std::vector<Term>& terms,
                                            const std::vector<AnovaRow>& anova) {
  const int k = static_cast<int>(factors.size());
  std::vector<Contribution> out(k);
  for (int j = 0; j < k; ++j) out[j].factor = factors[j].key;
  for (const Term& term : terms) {
    if (static_cast<int>(term.powers.size()) != k) continue;
    const int degree = term.Degree();
    if (degree < 1 || degree > 2) continue;  // the convention uses main effects, 2FIs and pure quadratics only
    const double delta = Delta(FOf(anova, term.Name()));
    for (int j = 0; j < k; ++j) {
      const int p = term.powers[j];
      if (p == 0) continue;
      // A (p=1, degree 1) and A^2 (p=2) count fully; an interaction AB (p=1, degree 2) counts half to each factor.
      out[j].k += (p == 1 && degree == 2) ? 0.5 * delta : delta;
    }
  }
  // Rank 1 = largest K; equal K share a rank (1, 1, 3).
  std::vector<int> order(k);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return out[a].k > out[b].k; });
  for (int pos = 0; pos < k; ++pos) {
    const int j = order[pos];
    out[j].rank = (pos > 0 && out[order[pos - 1]].k == out[j].k) ? out[order[pos - 1]].rank : pos + 1;
  }
  return out;
}

}  // namespace fieldtune
